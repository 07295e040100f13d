//! Skinning against three.js: for every skinned model of the test data, the vertices our
//! skeleton runtime places (clip sampled per channel, world matrices, `W(j) · B` skinning
//! matrices, weights renormalized) match three.js's `SkinnedMesh.getVertexPosition` after
//! its AnimationMixer plays the same clip to the same time.
//!
//! three.js comes from npm (`$TMPDIR/kinema-ci-node/node_modules`, or `KINEMA_NODE_MODULES`);
//! without it the test is skipped, except under CI (`CI=true`) where it fails.

use std::path::Path;
use std::process::Command;

use glam::{Mat4, Vec3};
use kinema_gltf::{
    AnimationSet, JointMatrix, NodePose, Skeleton, read_gltf, read_influences, read_primitive, skin_point,
};

use kinema_testkit::khronos as data;

/// Our world-space positions of node `node`'s primitive `(mesh, prim)`, vertices `vertices`,
/// at time `t`.
fn ours(
    path: &Path,
    clip: Option<usize>,
    t: f64,
    (node, mesh, prim): (usize, usize, usize),
    vertices: &[usize],
) -> Vec<Vec3> {
    let g = read_gltf(path).unwrap();
    let set = AnimationSet::from_gltf(&g).unwrap();
    let skeleton = Skeleton::from_gltf(&g).unwrap();
    let mut local = vec![NodePose::default(); set.rest.len()];
    let clips: Vec<usize> = clip.into_iter().collect();
    set.sample_into(&clips, t, &mut local);
    let mut world = vec![Mat4::IDENTITY; local.len()];
    skeleton.world_matrices(&local, &mut world);
    let skin = skeleton.node_skin[node].expect("a skinned node") as usize;
    let mut matrices = vec![JointMatrix::IDENTITY; skeleton.skins[skin].joints.len()];
    skeleton.skinning_matrices(skin, &world, &mut matrices);
    let m = g.document().meshes().nth(mesh).unwrap();
    let p = m.primitives().nth(prim).unwrap();
    let data = read_primitive(&g, mesh, &p).unwrap();
    let influences = read_influences(&g, mesh, &p, matrices.len()).unwrap();
    vertices.iter().map(|&i| skin_point(Vec3::from(data.positions[i]), &influences[i], &matrices)).collect()
}

#[test]
fn skinned_vertices_match_threejs() {
    let Some(modules) = kinema_testkit::node_modules() else {
        eprintln!("three.js not found: skipping");
        return;
    };
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/threejs/skin.mjs");
    let models = [
        ("Fox/glTF-Binary/Fox.glb", vec![0, 1, 2]),
        ("CesiumMan/glTF-Binary/CesiumMan.glb", vec![0]),
        ("RiggedSimple/glTF-Binary/RiggedSimple.glb", vec![0]),
        ("SimpleSkin/glTF-Embedded/SimpleSkin.gltf", vec![0]),
        ("RiggedFigure/glTF-Binary/RiggedFigure.glb", vec![0]),
        ("RecursiveSkeletons/glTF-Binary/RecursiveSkeletons.glb", vec![0]),
    ];
    // Fractions of each clip (three.js loops a clip past its end; the glTF sampler holds).
    let fractions = [0.0, 0.21, 0.5, 0.93];
    for (rel, clips) in models {
        let path = data(rel);
        let set = AnimationSet::from_gltf(&read_gltf(&path).unwrap()).unwrap();
        for clip in clips {
            let c = &set.clips[clip];
            let times: Vec<f64> =
                fractions.iter().map(|f| c.start() as f64 + f * (c.end() - c.start()) as f64).collect();
            let list = times.iter().map(|t| t.to_string()).collect::<Vec<_>>().join(",");
            let run = Command::new("node")
                .arg(&script)
                .arg(&modules)
                .arg(&path)
                .arg(clip.to_string())
                .arg(&list)
                .arg("7")
                .output()
                .expect("node runs");
            assert!(run.status.success(), "{rel}: {}", String::from_utf8_lossy(&run.stderr));
            let three: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
            let prims = three["primitives"].as_array().unwrap();
            assert!(!prims.is_empty(), "{rel}: three.js found no skinned mesh");
            let mut worst = 0.0f32;
            let mut size = 0.0f32;
            for p in prims {
                let id = |k: &str| p[k].as_u64().unwrap_or_else(|| panic!("{rel}: no {k} in {p}")) as usize;
                let which = (id("node"), id("mesh"), id("primitive"));
                let vertices: Vec<usize> =
                    p["vertices"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
                for (k, &t) in times.iter().enumerate() {
                    let mine = ours(&path, Some(clip), t, which, &vertices);
                    for (a, b) in mine.iter().zip(p["positions"][k].as_array().unwrap()) {
                        let b = Vec3::new(
                            b[0].as_f64().unwrap() as f32,
                            b[1].as_f64().unwrap() as f32,
                            b[2].as_f64().unwrap() as f32,
                        );
                        worst = worst.max((*a - b).length());
                        size = size.max(b.length());
                    }
                }
            }
            eprintln!("{rel} clip {clip}: within {worst:.2e} of three.js (model size {size:.2})");
            // SimpleSkin's rotation keys are up to 2.3e-4 off unit length (0.383, 0.924): we
            // normalize them, three.js composes its matrices from them as they are (a scale of
            // |q|² ≈ 0.9997), so there the two differ by that much.
            let allowed = if rel.contains("SimpleSkin") { 5e-4 } else { 1e-4 };
            assert!(worst <= allowed * size.max(1.0), "{rel} clip {clip}: {worst} from three.js");
        }
    }
}
