//! Blender as a second glTF player: every scene's `--interpolation linear` export, imported
//! by Blender's own glTF add-on (Debian's `blender` 3.4, background mode), plays the scene's
//! world transforms over its whole cycle within the export's tolerances.
//!
//! Blender drops CUBICSPLINE tangents and interpolates quaternion keys component by
//! component; the linear export is made for exactly that (see `KeyInterpolation::Linear`).
//! Without `blender` on the PATH the test is skipped, except under CI (`CI=true`), where a
//! missing Blender is a failure.

use std::path::{Path, PathBuf};
use std::process::Command;

use glam::{DQuat, DVec3};
use kinema::anim::{Pose, Scene};
use kinema::gltf::{ExportOptions, KeyInterpolation, export_scene};

fn blender() -> Option<PathBuf> {
    let found = std::env::var_os("PATH")
        .and_then(|p| std::env::split_paths(&p).map(|d| d.join("blender")).find(|b| b.is_file()));
    if found.is_none() && std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!(
            "CI=true but `blender` is not installed (.ci/run installs Debian's blender and python3-numpy)"
        );
    }
    found
}

#[test]
fn blender_replays_every_scene_linear_export() {
    let Some(blender) = blender() else {
        eprintln!("blender not found: skipping the Blender replay (CI installs it)");
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let script = root.join("tests/blender/replay.py");
    let out_dir = std::env::temp_dir().join(format!("kinema-blender-{}", std::process::id()));
    std::fs::create_dir_all(&out_dir).unwrap();
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(root.join("assets/scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    scenes.sort();
    for path in scenes {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let mut scene = Scene::load(&path).unwrap();
        let options = ExportOptions { interpolation: KeyInterpolation::Linear, ..ExportOptions::default() };
        let exported = export_scene(&scene, &options).unwrap();
        let glb = out_dir.join(format!("{name}.glb"));
        std::fs::write(&glb, exported.glb()).unwrap();
        let report = &exported.report;
        // Times over the whole exported cycle, off the key grid.
        let n = 48;
        let times: Vec<f64> = (0..n).map(|k| report.duration * (k as f64 + 0.37) / n as f64).collect();
        // A swarm is checked on a sample of its copies (Blender imports all of them).
        let step = (scene.objects.len() / 40).max(1);
        let picked: Vec<usize> = (0..scene.objects.len()).step_by(step).collect();
        let names: Vec<String> = picked.iter().map(|&i| scene.objects[i].name.clone()).collect();
        let json = out_dir.join(format!("{name}.json"));
        let time_list = times.iter().map(|t| format!("{t}")).collect::<Vec<_>>().join(",");
        let run = Command::new(&blender)
            .args(["-b", "--factory-startup", "--python"])
            .arg(&script)
            .arg("--")
            .arg(&glb)
            .arg(&json)
            .arg(&time_list)
            .arg(names.join(","))
            .output()
            .expect("blender runs");
        assert!(
            run.status.success() && json.is_file(),
            "{name}: blender failed:\n{}\n{}",
            String::from_utf8_lossy(&run.stdout),
            String::from_utf8_lossy(&run.stderr)
        );
        let replay: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        let mut poses = vec![Pose::default(); scene.objects.len()];
        let (mut worst_d, mut worst_a) = (0.0f64, 0.0f64);
        for (k, &t) in times.iter().enumerate() {
            scene.poses(t, &mut poses);
            for (&i, obj) in picked.iter().zip(&names) {
                let got = &replay["objects"][obj.as_str()][k];
                let v = |key: &str| -> Vec<f64> {
                    got[key].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
                };
                let p = v("translation");
                let q = v("rotation");
                let d = (DVec3::new(p[0], p[1], p[2]) - poses[i].translation).length();
                let a = DQuat::from_xyzw(q[0], q[1], q[2], q[3]).normalize().angle_between(poses[i].rotation);
                worst_d = worst_d.max(d);
                worst_a = worst_a.max(a.to_degrees());
                // f32 keys and Blender's f32 evaluation add a little to the export's bounds.
                let d_tol = report.tolerance + 1e-5 * (1.0 + poses[i].translation.length());
                assert!(d <= d_tol, "{name} {obj} at t = {t}: Blender is {d} away (tolerance {d_tol})");
                assert!(
                    a.to_degrees() <= report.angle_deg + 0.01,
                    "{name} {obj} at t = {t}: Blender is {}° off (tolerance {}°)",
                    a.to_degrees(),
                    report.angle_deg
                );
            }
        }
        eprintln!(
            "{name}: Blender within {worst_d:.2e} (tolerance {:.2e}) and {worst_a:.4}° over {:.2} s, {} objects",
            report.tolerance,
            report.duration,
            names.len()
        );
    }
    let _ = std::fs::remove_dir_all(&out_dir);
}
