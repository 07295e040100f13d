//! A character on a path keeps its feet planted: the Fox's Walk played with `MatchSpeed` at
//! the clip's own stride, along a path whose speed doubles and halves again, slides its
//! stance foot no more than the clip itself does (about 16% of the travel: the Fox's Walk is
//! not perfectly planted even at its best stride, which this test measured as 2.2–2.4 scene
//! units at scale 0.02), while a fixed clip rate or a wrong stride slides far more.

use std::path::Path;

use glam::{DVec3, Vec3};
use kinema::anim::{ClipRate, ClipSpec, Scene, parse_scene};
use kinema::gltf::{Rig, read_gltf};

fn fox() -> Option<std::path::PathBuf> {
    let p =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/testdata/gltf-samples/Fox/glTF-Binary/Fox.glb");
    if !p.is_file() {
        assert!(std::env::var("CI").is_err(), "test data missing under CI: {}", p.display());
        return None;
    }
    Some(p)
}

/// The share of the body's travel that a stance foot slides in world space, for the Fox
/// walking a straight line at uneven speed with the given stride.
fn slip(rig: &Rig, foot: usize, scene: &Scene, rate: ClipRate) -> f64 {
    let walk = rig.animations.find("Walk").unwrap();
    let clip = &rig.animations.clips[walk];
    let stride = match rate {
        ClipRate::MatchSpeed { stride } => stride.unwrap(),
        ClipRate::Fixed(_) => 1.0,
    };
    let spec = ClipSpec { name: "Walk".into(), rate };
    let mut c = rig.character(walk, 0.0);
    let track = scene.objects[0].track.index();
    let (mut slid, mut moved) = (0.0, 0.0);
    let mut last: Option<(DVec3, DVec3)> = None;
    for k in 0..3000 {
        let t = 0.5 + k as f64 * 0.002;
        let pose = scene.animator.pose_at(track, t);
        let travelled = scene.animator.distance_travelled(track, t);
        c.time = spec.clip_time(t, travelled, stride, clip.start as f64, clip.end as f64);
        rig.evaluate(&mut c);
        let local = c.world[foot].transform_point3(Vec3::ZERO).as_dvec3();
        let world = pose.translation + pose.rotation * (local * pose.scale);
        let grounded = local.y < 1.0; // model units: the toe within 1 of the ground
        if let Some((lw, lb)) = last
            && grounded
        {
            let flat = |v: DVec3| DVec3::new(v.x, 0.0, v.z);
            slid += flat(world - lw).length();
            moved += flat(pose.translation - lb).length();
        }
        last = grounded.then_some((world, pose.translation));
    }
    slid / moved
}

#[test]
fn stride_matched_feet_stay_planted_at_any_speed() {
    let Some(path) = fox() else { return };
    let rig = Rig::from_gltf(&read_gltf(&path).unwrap()).unwrap();
    let foot = rig.animations.node_names.iter().position(|n| n == "b_LeftFoot02_018").unwrap();
    // A straight line walked slowly, then twice as fast, then slowly (keyed timing).
    let ron = r#"(objects: [(name: "fox", scale: 0.02,
        path: (keys: [(time: 0, position: (0, 0, 0)), (time: 3, position: (0, 0, 3)),
                      (time: 4.5, position: (0, 0, 6)), (time: 7.5, position: (0, 0, 9))]),
        timing: KeyedLinear, playback: (mode: Once))])"#;
    let scene = Scene::build(&parse_scene(ron, "fox.ron").unwrap(), "fox.ron", Path::new(".")).unwrap();
    let matched = |stride: f64| slip(&rig, foot, &scene, ClipRate::MatchSpeed { stride: Some(stride) });
    let right = matched(2.3);
    let wrong = matched(2.3 * 1.5);
    // The clip's natural rate at the path's mean speed (9 units in 7.5 s, 2.3 per cycle).
    let fixed = slip(&rig, foot, &scene, ClipRate::Fixed(9.0 / 7.5 / 2.3 * 0.7083));
    eprintln!(
        "stance foot slides {:.1}% of the body's travel stride-matched, {:.1}% with a 1.5× stride, {:.1}% at a fixed rate",
        right * 100.0,
        wrong * 100.0,
        fixed * 100.0
    );
    assert!(right < 0.2, "feet slide {right} of the travel with the clip's own stride");
    assert!(wrong > 1.5 * right, "a wrong stride should slide more ({wrong} vs {right})");
    assert!(fixed > 1.5 * right, "a fixed rate on a changing speed should slide more ({fixed} vs {right})");
}

fn kinema(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_kinema")).args(args).output().expect("run kinema")
}

/// `kinema sample --joints`: the joints of a character, named as in the model, at the clip
/// time its rate gives; bad clips are located errors.
#[test]
fn sample_prints_a_characters_joints() {
    let Some(fox) = fox() else { return };
    let scene = format!("{}/assets/scenes/fox.ron", env!("CARGO_MANIFEST_DIR"));
    let out = kinema(&["sample", &scene, "--times", "0,1.3", "--joints"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let joints = v["joints"]["fox"].as_object().unwrap();
    assert_eq!(joints.len(), 24);
    // The same as the library's evaluation at the clip time the binding gives.
    let rig = Rig::from_gltf(&read_gltf(&fox).unwrap()).unwrap();
    let scene_ = Scene::load(Path::new(&scene)).unwrap();
    let spec = scene_.objects[0].clip.clone().unwrap();
    let binding = kinema::gltf::ClipBinding::bind(&rig, &spec, 0.02).unwrap();
    let mut c = rig.character(binding.clip, 0.0);
    c.time = binding.clip_time(&rig, &spec, &scene_, 0, 1.3);
    rig.evaluate(&mut c);
    let hip = rig.animations.node_names.iter().position(|n| n == "b_Hip_01").unwrap();
    let got: Vec<f64> =
        joints["b_Hip_01"][1]["rotation"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let want = c.local[hip].rotation.as_dquat().to_array();
    assert!(got.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-6), "{got:?} vs {want:?}");
    // A clip the model does not have, and an in-place clip asked to measure its stride.
    let dir = std::env::temp_dir().join(format!("kinema-characters-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (clip, want) in [
        (r#"(name: "Swim")"#, "objects[0].clip: no animation `Swim` (has Survey, Walk, Run)"),
        (r#"(name: "Walk", rate: MatchSpeed())"#, "`Walk` is an in-place clip"),
    ] {
        let ron = format!(
            r#"(objects: [(name: "f", model: File("{}"), path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))]), clip: {clip})])"#,
            fox.display()
        );
        let p = dir.join("bad.ron");
        std::fs::write(&p, ron).unwrap();
        let out = kinema(&["sample", p.to_str().unwrap(), "--times", "0", "--joints"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(want), "`{err}` lacks `{want}`");
    }
}
