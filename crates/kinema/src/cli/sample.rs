//! `kinema sample`: poses of a scene or a glTF file's animations at given times, as JSON.

use std::path::Path;

use kinema::gltf::{AnimationSet, NodePose, read_gltf};
use serde::Serialize;

use crate::Failure;

/// Parses `--times`: `T1,T2,...` or `START:END:STEP` (inclusive of END within rounding).
pub(crate) fn parse_times(text: &str) -> Result<Vec<f64>, Failure> {
    let bad = |m: String| Failure::input(anyhow::anyhow!("--times: {m}"));
    let num = |s: &str| -> Result<f64, Failure> {
        let v: f64 = s.trim().parse().map_err(|_| bad(format!("`{}` is not a number", s.trim())))?;
        if v.is_finite() { Ok(v) } else { Err(bad(format!("`{}` is not a finite number", s.trim()))) }
    };
    if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        let [a, b, step] = parts[..] else {
            return Err(bad(format!("a range is START:END:STEP, got `{text}`")));
        };
        let (a, b, step) = (num(a)?, num(b)?, num(step)?);
        if step <= 0.0 || b < a {
            return Err(bad(format!("a range needs STEP > 0 and END >= START, got `{text}`")));
        }
        let count = ((b - a) / step + 1e-9).floor() as u64 + 1;
        if count > 10_000_000 {
            return Err(bad(format!("the range `{text}` has {count} times; at most 10^7")));
        }
        return Ok((0..count).map(|k| a + k as f64 * step).collect());
    }
    text.split(',').map(num).collect()
}

#[derive(Serialize)]
struct SampledPose {
    time: f64,
    translation: [f64; 3],
    rotation: [f64; 4],
    scale: [f64; 3],
}

/// One event crossed while sampling, as `kinema sample --events` prints it.
#[derive(Serialize)]
struct SampledEvent<'a> {
    time: f64,
    object: &'a str,
    event: &'a str,
}

pub(crate) fn sample(file: &Path, times: &str, joints: bool, events: bool) -> Result<(), Failure> {
    let times = parse_times(times)?;
    let mut scene = kinema::anim::Scene::load(file).map_err(Failure::input)?;
    let joint_tracks = if joints { sample_joints(file, &scene, &times)? } else { serde_json::Map::new() };
    let mut poses = vec![kinema::anim::Pose::default(); scene.objects.len()];
    let mut tracks: Vec<Vec<SampledPose>> =
        (0..poses.len()).map(|_| Vec::with_capacity(times.len())).collect();
    for &t in &times {
        scene.poses(t, &mut poses);
        for (track, p) in tracks.iter_mut().zip(&poses) {
            track.push(SampledPose {
                time: t,
                translation: p.translation.to_array(),
                rotation: p.rotation.to_array(),
                scale: p.scale.to_array(),
            });
        }
    }
    let mut objects = serde_json::Map::new();
    for (info, track) in scene.objects.iter().zip(tracks) {
        objects.insert(
            info.name.clone(),
            serde_json::to_value(track).map_err(|e| Failure { code: 1, error: e.into() })?,
        );
    }
    let mut out = serde_json::Map::new();
    out.insert("objects".into(), objects.into());
    if joints {
        out.insert("joints".into(), joint_tracks.into());
    }
    if events {
        let mut crossed = Vec::new();
        let mut listed = Vec::new();
        for w in times.windows(2) {
            scene.events_between(w[0], w[1], &mut crossed);
            listed.extend(crossed.iter().map(|e| SampledEvent {
                time: e.crossing.wall,
                object: &scene.objects[e.object].name,
                event: scene.event_name(e),
            }));
        }
        out.insert(
            "events".into(),
            serde_json::to_value(listed).map_err(|e| Failure { code: 1, error: e.into() })?,
        );
    }
    println!("{}", serde_json::Value::Object(out));
    Ok(())
}

/// For every object playing a clip of its model, the local transform of each joint of the
/// model's skins (named as in the model) at `times`: `{OBJECT: {JOINT: [pose, ...]}}`.
fn sample_joints(
    file: &Path,
    scene: &kinema::anim::Scene,
    times: &[f64],
) -> Result<serde_json::Map<String, serde_json::Value>, Failure> {
    use kinema::anim::ModelSource;
    use kinema::gltf::{ClipBinding, Rig};
    let mut out = serde_json::Map::new();
    for (i, info) in scene.objects.iter().enumerate() {
        let Some(spec) = &info.clip else { continue };
        let at = format!("{}: objects[{i}].clip", file.display());
        let ModelSource::File(rel) = &info.model else {
            return Err(Failure::input(anyhow::anyhow!(
                "{at}: a built-in shape has no clips; use a glTF model"
            )));
        };
        let g = read_gltf(&scene.base_dir.join(rel)).map_err(Failure::input)?;
        let rig = Rig::from_gltf(&g).map_err(Failure::input)?;
        let binding = ClipBinding::bind(&rig, spec, scene, i)
            .map_err(|e| Failure::input(anyhow::anyhow!("{at}: {e}")))?;
        let mut joints: Vec<u32> =
            rig.skeleton().skins.iter().flat_map(|s| s.joints.iter().copied()).collect();
        joints.sort_unstable();
        joints.dedup();
        let mut state = binding.character(&rig);
        let mut tracks: Vec<Vec<SampledPose>> =
            joints.iter().map(|_| Vec::with_capacity(times.len())).collect();
        for &t in times {
            binding.set(scene, t, &mut state);
            rig.evaluate(&mut state);
            for (track, &j) in tracks.iter_mut().zip(&joints) {
                let p = &state.local().expect("made with every output")[j as usize];
                track.push(SampledPose {
                    time: t,
                    translation: p.translation.as_dvec3().to_array(),
                    rotation: p.rotation.as_dquat().to_array(),
                    scale: p.scale.as_dvec3().to_array(),
                });
            }
        }
        let mut by_name = serde_json::Map::new();
        for (track, &j) in tracks.into_iter().zip(&joints) {
            let name = rig.animations().node_names[j as usize].clone();
            by_name
                .insert(name, serde_json::to_value(track).map_err(|e| Failure { code: 1, error: e.into() })?);
        }
        out.insert(info.name.clone(), serde_json::Value::Object(by_name));
    }
    Ok(out)
}

#[derive(Serialize)]
struct NodeSample {
    time: f64,
    translation: [f32; 3],
    rotation: [f32; 4],
    scale: [f32; 3],
    #[serde(skip_serializing_if = "Vec::is_empty")]
    weights: Vec<f32>,
}

pub(crate) fn sample_gltf(file: &Path, times: &str, animation: Option<&str>) -> Result<(), Failure> {
    let times = parse_times(times)?;
    let g = read_gltf(file).map_err(Failure::input)?;
    let set = AnimationSet::from_gltf(&g).map_err(Failure::input)?;
    let clips: Vec<usize> = match animation {
        Some(a) => vec![set.find(a).ok_or_else(|| {
            let names: Vec<&str> = set.clips.iter().map(|c| c.name.as_str()).collect();
            Failure::input(anyhow::anyhow!(
                "{}: no animation named or numbered `{a}` (it has {}: {})",
                file.display(),
                names.len(),
                names.join(", ")
            ))
        })?],
        None => (0..set.clips.len()).collect(),
    };
    let nodes = set.animated_nodes(&clips);
    let mut poses = vec![NodePose::default(); set.rest.len()];
    let mut tracks: Vec<Vec<NodeSample>> = nodes.iter().map(|_| Vec::with_capacity(times.len())).collect();
    for &t in &times {
        set.sample_into(&clips, t, &mut poses);
        for (track, &n) in tracks.iter_mut().zip(&nodes) {
            let p = &poses[n];
            track.push(NodeSample {
                time: t,
                translation: p.translation.to_array(),
                rotation: p.rotation.to_array(),
                scale: p.scale.to_array(),
                weights: p.weights.clone(),
            });
        }
    }
    let mut objects = serde_json::Map::new();
    let mut seen = std::collections::HashSet::new();
    for (&n, track) in nodes.iter().zip(tracks) {
        let mut name = set.node_names[n].clone();
        if !seen.insert(name.clone()) {
            name = format!("{name} (node{n})");
        }
        objects.insert(name, serde_json::to_value(track).map_err(|e| Failure { code: 1, error: e.into() })?);
    }
    println!("{}", serde_json::json!({ "objects": objects }));
    Ok(())
}
