//! What the end-to-end tests share: the example scenes, and the check of another player's
//! replay of an export against the scene.

#![allow(dead_code)] // each test binary uses its own part

use std::path::PathBuf;

use glam::{DQuat, DVec3};
use kinema::anim::{Pose, Scene};
use kinema::gltf::ExportReport;

/// The scenes in assets/scenes, sorted.
pub fn scene_files() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    v.sort();
    assert!(v.len() >= 6, "expected the example scenes in {}", dir.display());
    v
}

/// Up to about 40 objects of a scene, evenly picked (a swarm is checked on a sample).
pub fn picked_objects(scene: &Scene) -> Vec<usize> {
    (0..scene.objects.len()).step_by((scene.objects.len() / 40).max(1)).collect()
}

/// Checks a player's replay (`{"objects": {NAME: [{"translation", "rotation", "scale"}, ...]}}`, one
/// entry per time) against the scene's world poses, within the export's tolerances (plus
/// `f32` rounding); returns the largest distance and angle (degrees) seen.
pub fn check_replay(
    player: &str,
    scene: &mut Scene,
    report: &ExportReport,
    objects: &[usize],
    times: &[f64],
    replay: &serde_json::Value,
) -> (f64, f64) {
    let mut poses = vec![Pose::default(); scene.objects.len()];
    let (mut worst_d, mut worst_a) = (0.0f64, 0.0f64);
    for (k, &t) in times.iter().enumerate() {
        scene.poses(t, &mut poses);
        for &i in objects {
            let name = &scene.objects[i].name;
            let got = &replay["objects"][name.as_str()][k];
            let v = |key: &str| -> Vec<f64> {
                got[key]
                    .as_array()
                    .unwrap_or_else(|| panic!("{player}: no {key} for {name} at {t}"))
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            };
            let (p, q, s) = (v("translation"), v("rotation"), v("scale"));
            // Scale: exact for constant scale, within 1e-4 (the export's scale tolerance) for
            // keyed scale, plus f32 rounding.
            let ds = (DVec3::new(s[0], s[1], s[2]) - poses[i].scale).abs().max_element();
            let s_tol = 1.2e-4 * (1.0 + poses[i].scale.max_element());
            assert!(ds <= s_tol, "{player}: {name} at t = {t} has scale {s:?}, not {}", poses[i].scale);
            let d = (DVec3::new(p[0], p[1], p[2]) - poses[i].translation).length();
            let a = DQuat::from_xyzw(q[0], q[1], q[2], q[3])
                .normalize()
                .angle_between(poses[i].rotation)
                .to_degrees();
            worst_d = worst_d.max(d);
            worst_a = worst_a.max(a);
            let d_tol = report.tolerance + 1e-5 * (1.0 + poses[i].translation.length());
            assert!(d <= d_tol, "{player}: {name} at t = {t} is {d} away (tolerance {d_tol})");
            assert!(
                a <= report.angle_deg + 0.01,
                "{player}: {name} at t = {t} is {a}° off (tolerance {}°)",
                report.angle_deg
            );
        }
    }
    (worst_d, worst_a)
}
