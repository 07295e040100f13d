//! Blender as a second glTF player: every scene's `--interpolation linear` export, imported
//! by Blender's own glTF add-on (Debian's `blender` 3.4, background mode), plays the scene's
//! world transforms over its whole cycle within the export's tolerances.
//!
//! Blender drops CUBICSPLINE tangents and interpolates quaternion keys component by
//! component; the linear export is made for exactly that (see `KeyInterpolation::Linear`).
//! Without `blender` on the PATH the test is skipped, except under CI (`CI=true`), where a
//! missing Blender is a failure.

use std::path::{Path, PathBuf};

mod common;
use std::process::Command;

use kinema::anim::Scene;
use kinema::gltf::{ExportOptions, KeyInterpolation, export_scene};

fn blender() -> Option<PathBuf> {
    let found = std::env::var_os("PATH")
        .and_then(|p| std::env::split_paths(&p).map(|d| d.join("blender")).find(|b| b.is_file()));
    let hint = ".ci/run installs Debian's blender and python3-numpy";
    kinema_testkit::tool(found.is_some(), "blender", hint);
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
    for path in common::scene_files() {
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
        let picked = common::picked_objects(&scene);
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
        let (worst_d, worst_a) =
            common::check_replay("Blender", &mut scene, report, &picked, &times, &replay);
        eprintln!(
            "{name}: Blender within {worst_d:.2e} (tolerance {:.2e}) and {worst_a:.4}° over {:.2} s, {} objects",
            report.tolerance,
            report.duration,
            names.len()
        );
    }
    let _ = std::fs::remove_dir_all(&out_dir);
}
