//! The glTF runtime against the Khronos sample models in `assets/models/khronos`.
//!
//! The expectations are computed here from the raw JSON and the `.bin` bytes, with the
//! specification's formulas written out again (Appendix C), independently of the crate's
//! reader and sampler: values at key times equal the stored keys, and between keys they follow
//! STEP / LINEAR (slerp on the shortest arc for rotations) / CUBICSPLINE (Hermite with the
//! tangents times the interval).

use std::path::{Path, PathBuf};

use kinema_gltf::{AnimationSet, NodePose, read_gltf};
use serde_json::Value;

/// The folder of the Khronos sample models.
fn samples_dir() -> PathBuf {
    kinema_testkit::khronos("")
}

/// The independent reference: accessor data straight from the JSON and the bytes.
struct Raw {
    json: Value,
    buffers: Vec<Vec<u8>>,
}

impl Raw {
    fn open(path: &Path) -> Raw {
        let json: Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
        let dir = path.parent().unwrap();
        let buffers = json["buffers"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| {
                let uri = b["uri"].as_str().unwrap();
                let name = uri.replace("%20", " ");
                std::fs::read(dir.join(name)).unwrap()
            })
            .collect();
        Raw { json, buffers }
    }

    /// Floats of an accessor (float or normalized integer components, no sparse).
    fn floats(&self, index: usize) -> (Vec<f64>, usize) {
        let a = &self.json["accessors"][index];
        let width = match a["type"].as_str().unwrap() {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" => 4,
            t => panic!("type {t}"),
        };
        let count = a["count"].as_u64().unwrap() as usize;
        let ct = a["componentType"].as_u64().unwrap();
        let csize = match ct {
            5120 | 5121 => 1,
            5122 | 5123 => 2,
            _ => 4,
        };
        let v = &self.json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
        let data = &self.buffers[v["buffer"].as_u64().unwrap() as usize];
        let start =
            v["byteOffset"].as_u64().unwrap_or(0) as usize + a["byteOffset"].as_u64().unwrap_or(0) as usize;
        let stride = v["byteStride"].as_u64().map_or(width * csize, |s| s as usize);
        let mut out = Vec::with_capacity(count * width);
        for i in 0..count {
            for j in 0..width {
                let b = &data[start + i * stride + j * csize..];
                out.push(match ct {
                    5126 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    5121 => b[0] as f64 / 255.0,
                    5123 => u16::from_le_bytes([b[0], b[1]]) as f64 / 65535.0,
                    5120 => (b[0] as i8 as f64 / 127.0).max(-1.0),
                    5122 => (i16::from_le_bytes([b[0], b[1]]) as f64 / 32767.0).max(-1.0),
                    _ => panic!("component type {ct}"),
                });
            }
        }
        (out, width)
    }
}

/// The spec's sampler, written from Appendix C.
fn reference(interp: &str, rotation: bool, times: &[f64], vals: &[f64], w: usize, t: f64) -> Vec<f64> {
    let cubic = interp == "CUBICSPLINE";
    let value = |k: usize| -> Vec<f64> {
        if cubic {
            vals[(3 * k + 1) * w..(3 * k + 2) * w].to_vec()
        } else {
            vals[k * w..(k + 1) * w].to_vec()
        }
    };
    let n = times.len();
    if t <= times[0] {
        return value(0);
    }
    if t >= times[n - 1] {
        return value(n - 1);
    }
    let k = (0..n - 1).find(|&k| times[k] <= t && t < times[k + 1]).unwrap();
    let td = times[k + 1] - times[k];
    let s = (t - times[k]) / td;
    let (a, b) = (value(k), value(k + 1));
    let mut out = match interp {
        "STEP" => a,
        "LINEAR" if rotation => {
            let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            let theta = dot.abs().min(1.0).acos();
            if theta < 1e-6 {
                // Nearly equal keys: the weights tend to (1 - s, s); normalized below.
                a.iter().zip(&b).map(|(x, y)| (1.0 - s) * x + dot.signum() * s * y).collect()
            } else {
                let sign = dot.signum();
                let (wa, wb) =
                    (((1.0 - s) * theta).sin() / theta.sin(), sign * (s * theta).sin() / theta.sin());
                a.iter().zip(&b).map(|(x, y)| wa * x + wb * y).collect()
            }
        }
        "LINEAR" => a.iter().zip(&b).map(|(x, y)| (1.0 - s) * x + s * y).collect(),
        "CUBICSPLINE" => {
            let bk = &vals[(3 * k + 2) * w..(3 * k + 3) * w];
            let ak1 = &vals[(3 * (k + 1)) * w..(3 * (k + 1) + 1) * w];
            (0..w)
                .map(|j| {
                    (2.0 * s.powi(3) - 3.0 * s * s + 1.0) * a[j]
                        + td * (s.powi(3) - 2.0 * s * s + s) * bk[j]
                        + (-2.0 * s.powi(3) + 3.0 * s * s) * b[j]
                        + td * (s.powi(3) - s * s) * ak1[j]
                })
                .collect()
        }
        other => panic!("interpolation {other}"),
    };
    if rotation {
        let n = out.iter().map(|x| x * x).sum::<f64>().sqrt();
        out.iter_mut().for_each(|x| *x /= n);
    }
    out
}

fn pose_values(p: &NodePose, path: &str) -> Vec<f64> {
    match path {
        "translation" => p.translation.to_array().iter().map(|&x| x as f64).collect(),
        "rotation" => p.rotation.to_array().iter().map(|&x| x as f64).collect(),
        "scale" => p.scale.to_array().iter().map(|&x| x as f64).collect(),
        _ => p.weights.iter().map(|&x| x as f64).collect(),
    }
}

fn close(a: &[f64], b: &[f64], rotation: bool) -> bool {
    let d = |sign: f64| a.iter().zip(b).map(|(x, y)| (x - sign * y).abs()).fold(0.0, f64::max);
    let err = if rotation { d(1.0).min(d(-1.0)) } else { d(1.0) };
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    a.len() == b.len() && err <= 2e-6 * scale
}

/// Checks every channel of every animation of `model/glTF/model.gltf` at keys and between.
fn check_model(dir: &Path, model: &str) -> usize {
    let path = dir.join(model).join("glTF").join(format!("{model}.gltf"));
    let raw = Raw::open(&path);
    let g = read_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    let set = AnimationSet::from_gltf(&g).unwrap_or_else(|e| panic!("{e}"));
    let mut checked = 0;
    let mut poses = vec![NodePose::default(); set.rest.len()];
    for (ai, anim) in raw.json["animations"].as_array().unwrap().iter().enumerate() {
        for ch in anim["channels"].as_array().unwrap() {
            let sampler = &anim["samplers"][ch["sampler"].as_u64().unwrap() as usize];
            let interp = sampler["interpolation"].as_str().unwrap_or("LINEAR");
            let node = ch["target"]["node"].as_u64().unwrap() as usize;
            let prop = ch["target"]["path"].as_str().unwrap();
            let (times, _) = raw.floats(sampler["input"].as_u64().unwrap() as usize);
            let (vals, comp) = raw.floats(sampler["output"].as_u64().unwrap() as usize);
            let per = if interp == "CUBICSPLINE" { 3 } else { 1 };
            let w = if prop == "weights" { vals.len() / (times.len() * per) } else { comp };
            let rotation = prop == "rotation";
            let mut probe = |t: f64| {
                // Sample this animation alone; other channels on the same node and property
                // do not exist in these files, so the node's value is this channel's.
                set.sample_into(&[ai], t, &mut poses);
                let got = pose_values(&poses[node], prop);
                let want = reference(interp, rotation, &times, &vals, w, t);
                assert!(
                    close(&got, &want, rotation),
                    "{model} anim {ai} node {node} {prop} {interp} t={t}: {got:?} vs {want:?}"
                );
                checked += 1;
            };
            for k in 0..times.len() {
                probe(times[k]);
                if k + 1 < times.len() {
                    for s in [0.25, 0.5, 0.8] {
                        probe(times[k] + s * (times[k + 1] - times[k]));
                    }
                }
            }
            probe(times[0] - 1.0);
            probe(times[times.len() - 1] + 1.0);
        }
    }
    checked
}

#[test]
fn khronos_animations_follow_the_spec() {
    let dir = samples_dir();
    for model in [
        "InterpolationTest",
        "BoxAnimated",
        "AnimatedCube",
        "AnimatedTriangle",
        "AnimatedMorphCube",
        "SimpleSkin",
        "RiggedSimple",
        "CesiumMan",
        "Fox",
        "SimpleMorph",
        "AnimatedMorphSphere",
    ] {
        let n = check_model(&dir, model);
        assert!(n > 10, "{model}: only {n} probes");
    }
}

#[test]
fn interpolation_test_has_all_three_modes() {
    let dir = samples_dir();
    let g = read_gltf(&dir.join("InterpolationTest/glTF-Binary/InterpolationTest.glb")).unwrap();
    let set = AnimationSet::from_gltf(&g).unwrap();
    use kinema_gltf::Interpolation::*;
    for mode in [Step, Linear, CubicSpline] {
        assert!(set.clips.iter().flat_map(|c| c.channels()).any(|c| c.interpolation() == mode), "{mode:?}");
    }
}

#[test]
fn variants_of_a_model_sample_alike() {
    let dir = samples_dir();
    for (model, variants) in [
        (
            "BoxAnimated",
            &["glTF/BoxAnimated.gltf", "glTF-Binary/BoxAnimated.glb", "glTF-Embedded/BoxAnimated.gltf"][..],
        ),
        // (CesiumMan's embedded variant holds different key data, 46 keys instead of 48.)
        ("CesiumMan", &["glTF/CesiumMan.gltf", "glTF-Binary/CesiumMan.glb"]),
        // Quantized: the weights are normalized unsigned bytes (KHR_mesh_quantization).
        ("AnimatedMorphCube", &["glTF/AnimatedMorphCube.gltf", "glTF-Binary/AnimatedMorphCube.glb"]),
    ] {
        let sets: Vec<AnimationSet> = variants
            .iter()
            .map(|v| AnimationSet::from_gltf(&read_gltf(&dir.join(model).join(v)).unwrap()).unwrap())
            .collect();
        for (v, s) in variants[1..].iter().zip(&sets[1..]) {
            assert_eq!(s.clips.len(), sets[0].clips.len(), "{model} {v}");
            assert_eq!(s.node_names, sets[0].node_names, "{model} {v}");
            let (mut a, mut b) =
                (vec![NodePose::default(); s.rest.len()], vec![NodePose::default(); s.rest.len()]);
            let all: Vec<usize> = (0..s.clips.len()).collect();
            for k in 0..40 {
                let t = k as f64 * 0.07;
                s.sample_into(&all, t, &mut a);
                sets[0].sample_into(&all, t, &mut b);
                for (n, (x, y)) in a.iter().zip(&b).enumerate() {
                    let ok = x.translation.abs_diff_eq(y.translation, 1e-5)
                        && (x.rotation.dot(y.rotation).abs() > 1.0 - 1e-6)
                        && x.scale.abs_diff_eq(y.scale, 1e-5);
                    assert!(ok, "{model} {v}: node {n} at t = {t} differs from {}", variants[0]);
                }
            }
        }
    }
    // The quantized cube's weights equal the float ones to within a byte's resolution.
    let f = AnimationSet::from_gltf(
        &read_gltf(&dir.join("AnimatedMorphCube/glTF/AnimatedMorphCube.gltf")).unwrap(),
    )
    .unwrap();
    let q = AnimationSet::from_gltf(
        &read_gltf(&dir.join("AnimatedMorphCube/glTF-Quantized/AnimatedMorphCube.gltf")).unwrap(),
    )
    .unwrap();
    let (mut pf, mut pq) = (vec![NodePose::default(); f.rest.len()], vec![NodePose::default(); q.rest.len()]);
    for k in 0..50 {
        let t = k as f64 * 0.1;
        f.sample_into(&[0], t, &mut pf);
        q.sample_into(&[0], t, &mut pq);
        for (a, b) in pf.iter().zip(&pq) {
            for (x, y) in a.weights.iter().zip(&b.weights) {
                assert!((x - y).abs() <= 1.0 / 255.0 + 1e-6, "t={t}: {x} vs {y}");
            }
        }
    }
}

#[test]
fn compressed_models_are_refused_by_name() {
    let dir = samples_dir();
    for (file, ext) in [
        ("Box/glTF-Draco/Box.gltf", "KHR_draco_mesh_compression"),
        ("generated/BoxAnimated.meshopt.glb", "EXT_meshopt_compression"),
    ] {
        let e = read_gltf(&dir.join(file)).unwrap_err().to_string();
        assert!(e.contains(ext) && e.contains("extensionsRequired"), "{file}: {e}");
    }
}

#[test]
fn sparse_accessors_read() {
    let dir = samples_dir();
    let g = read_gltf(&dir.join("SimpleSparseAccessor/glTF/SimpleSparseAccessor.gltf")).unwrap();
    let acc = g.document().accessors().find(|a| a.sparse().is_some()).unwrap();
    let v = g.read_floats(&acc);
    let raw = Raw::open(&dir.join("SimpleSparseAccessor/glTF/SimpleSparseAccessor.gltf"));
    let (base, _) = raw.floats(acc.index());
    let sparse = &raw.json["accessors"][acc.index()]["sparse"];
    let n = sparse["count"].as_u64().unwrap() as usize;
    // The substituted entries differ from the base data, the others are equal.
    let differing = v
        .chunks(3)
        .zip(base.chunks(3))
        .filter(|(a, b)| a.iter().zip(*b).any(|(x, y)| *x as f64 != *y))
        .count();
    assert_eq!(differing, n);
}
