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

use glam::{DQuat, DVec3};
use kinema::anim::{ModelSource, Scene};
use kinema::curve::rotation::angle_between;
use kinema::gltf::{ClipBinding, ExportOptions, Rig, export_scene, read_gltf};

#[test]
fn threejs_replays_every_scene_export_over_two_cycles() {
    let Some(modules) = kinema_testkit::node_modules() else {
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

/// A character's export in three.js: the Fox of `fox.ron` (Walk and Run cross-faded by path
/// speed), its joints' local transforms as three.js plays them over two cycles against
/// kinema's own posing of the same joints at the same times.
#[test]
fn threejs_plays_a_characters_clip_as_kinema_poses_it() {
    let Some(modules) = kinema_testkit::node_modules() else {
        eprintln!("three.js not found: skipping the three.js replay (CI installs it)");
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("assets/scenes/fox.ron");
    let scene = Scene::load(&path).unwrap();
    let ModelSource::File(rel) = &scene.objects[0].model else { panic!("the fox is a model") };
    let model = scene.base_dir.join(rel);
    let exported = export_scene(&scene, &ExportOptions::default()).unwrap();
    let report = exported.report.clone();
    let glb = std::env::temp_dir().join(format!("kinema-three-fox-{}.glb", std::process::id()));
    std::fs::write(&glb, exported.glb()).unwrap();
    let rig = Rig::from_gltf(&read_gltf(&model).unwrap()).unwrap();
    let joints: Vec<u32> = rig.skeleton().skins[0].joints.clone();
    let names: Vec<&str> = joints.iter().map(|&j| rig.animations().node_names[j as usize].as_str()).collect();
    let n = 64;
    let times: Vec<f64> = (0..n).map(|k| 2.0 * report.duration * (k as f64 + 0.37) / n as f64).collect();
    let time_list = times.iter().map(|t| format!("{t}")).collect::<Vec<_>>().join(",");
    let run = Command::new("node")
        .arg(root.join("tests/threejs/replay.mjs"))
        .arg(&modules)
        .arg(&glb)
        .arg(&time_list)
        .arg(names.join(","))
        .arg("local")
        .output()
        .expect("node runs");
    let _ = std::fs::remove_file(&glb);
    assert!(run.status.success(), "three.js replay failed:\n{}", String::from_utf8_lossy(&run.stderr));
    let replay: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let binding = ClipBinding::bind(&rig, scene.objects[0].clip.as_ref().unwrap(), &scene, 0).unwrap();
    let mut c = binding.character(&rig);
    let (mut worst_a, mut worst_d) = (0.0f64, 0.0f64);
    let v = |x: &serde_json::Value| -> Vec<f64> {
        x.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
    };
    for (k, &t) in times.iter().enumerate() {
        binding.set(&scene, t, &mut c);
        rig.evaluate(&mut c);
        for (&j, name) in joints.iter().zip(&names) {
            let pose = &replay["objects"][name][k];
            let p = &c.local().unwrap()[j as usize];
            let q = DQuat::from_slice(&v(&pose["rotation"])).normalize();
            worst_a = worst_a.max(angle_between(q, p.rotation.as_dquat().normalize()).to_degrees());
            worst_d = worst_d
                .max((DVec3::from_slice(&v(&pose["translation"])) - p.translation.as_dvec3()).length());
        }
    }
    // Model units at scale 0.02: the distance tolerance is 50 times larger there.
    let tol_local = report.tolerance / 0.02;
    eprintln!(
        "fox joints in three.js over two cycles: within {worst_a:.4}° (tolerance {}°) and {worst_d:.2e} model units (tolerance {tol_local:.2e})",
        report.angle_deg
    );
    assert!(worst_a <= report.angle_deg * 1.2, "{worst_a}°");
    assert!(worst_d <= tol_local * 1.2, "{worst_d}");
}
