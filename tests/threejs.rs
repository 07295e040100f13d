//! three.js as an independent glTF player: every scene's default export, loaded by
//! three.js's GLTFLoader and played by its AnimationMixer (in Node), shows the scene's world
//! transforms over the whole cycle and, looped, over a second cycle too (the export covers
//! the scene's period: ping-pong laps, phased swarms).
//!
//! three.js comes from npm (`npm install three` into `$TMPDIR/kinema-ci-node`, or the folder
//! `KINEMA_NODE_MODULES` names). Without it the test is skipped, except under CI
//! (`CI=true`), where it is a failure.

use std::path::Path;

mod common;
use std::process::Command;

use kinema::anim::Scene;
use kinema::gltf::{ExportOptions, export_scene};

#[test]
fn threejs_replays_every_scene_export_over_two_cycles() {
    let Some(modules) = common::node::node_modules() else {
        eprintln!("three.js not found: skipping the three.js replay (CI installs it)");
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let script = root.join("tests/threejs/replay.mjs");
    let out_dir = std::env::temp_dir().join(format!("kinema-three-{}", std::process::id()));
    std::fs::create_dir_all(&out_dir).unwrap();
    for path in common::scene_files() {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let mut scene = Scene::load(&path).unwrap();
        let exported = export_scene(&scene, &ExportOptions::default()).unwrap();
        let glb = out_dir.join(format!("{name}.glb"));
        std::fs::write(&glb, exported.glb()).unwrap();
        let report = &exported.report;
        let cycle = scene.cycle();
        // A periodic scene is checked over a second, looped cycle as well.
        let span = if cycle.periodic { 2.0 * report.duration } else { report.duration };
        let n = 96;
        let times: Vec<f64> = (0..n).map(|k| span * (k as f64 + 0.37) / n as f64).collect();
        let picked = common::picked_objects(&scene);
        let names: Vec<String> = picked.iter().map(|&i| scene.objects[i].name.clone()).collect();
        let time_list = times.iter().map(|t| format!("{t}")).collect::<Vec<_>>().join(",");
        let run = Command::new("node")
            .arg(&script)
            .arg(&modules)
            .arg(&glb)
            .arg(&time_list)
            .arg(names.join(","))
            .output()
            .expect("node runs");
        assert!(
            run.status.success(),
            "{name}: three.js replay failed:\n{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let replay: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
        let (worst_d, worst_a) =
            common::check_replay("three.js", &mut scene, report, &picked, &times, &replay);
        eprintln!(
            "{name}: three.js within {worst_d:.2e} (tolerance {:.2e}) and {worst_a:.4}° over {span:.2} s ({}), {} objects",
            report.tolerance,
            cycle.reason,
            names.len()
        );
    }
    let _ = std::fs::remove_dir_all(&out_dir);
}
