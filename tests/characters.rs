//! A character on a path keeps its feet planted: the Fox's Walk played with `MatchSpeed` at
//! the clip's own stride, along a path whose speed doubles and halves again, slides its
//! stance foot no more than the clip itself does (about 16% of the travel: the Fox's Walk is
//! not perfectly planted even at its best stride, which this test measured as 2.2–2.4 scene
//! units at scale 0.02), while a fixed clip rate or a wrong stride slides far more.

use std::path::Path;

use glam::{DVec3, Vec3};
use kinema::anim::{Scene, parse_scene};
use kinema::gltf::{ClipBinding, Rig, read_gltf};

fn fox() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/khronos/Fox/glTF-Binary/Fox.glb")
}

/// A scene of the Fox at scale 0.02 on `path` with `timing`, playing `clip` (RON).
fn fox_scene(fox: &Path, path: &str, timing: &str, clip: &str) -> Scene {
    let ron = format!(
        r#"(objects: [(name: "fox", scale: 0.02, model: File("{}"), path: {path}, timing: {timing},
            playback: (mode: Once), clip: {clip})])"#,
        fox.display()
    );
    Scene::build(&parse_scene(&ron, "fox.ron").unwrap(), "fox.ron", Path::new(".")).unwrap()
}

/// The share of the body's travel that a stance foot slides in world space, for the Fox of
/// `scene` (object 0) between wall times `from` and `to`, posed as the viewer poses it.
fn slip(rig: &Rig, foot: usize, scene: &Scene, (from, to): (f64, f64)) -> f64 {
    let spec = scene.objects[0].clip.clone().unwrap();
    let binding = ClipBinding::bind(rig, &spec, scene, 0).unwrap();
    let mut c = binding.character(rig);
    let track = scene.objects[0].track;
    let (mut slid, mut moved) = (0.0, 0.0);
    let mut last: Option<(DVec3, DVec3)> = None;
    let steps = ((to - from) / 0.002) as usize;
    for k in 0..steps {
        let t = from + k as f64 * 0.002;
        let pose = scene.animator.pose_at(track, t);
        binding.set(scene, t, &mut c);
        rig.evaluate(&mut c);
        let local = c.world().unwrap()[foot].transform_point3(Vec3::ZERO).as_dvec3();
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

/// A straight line walked slowly, then twice as fast, then slowly (keyed timing).
const UNEVEN: &str = "(keys: [(time: 0, position: (0, 0, 0)), (time: 3, position: (0, 0, 3)),
    (time: 4.5, position: (0, 0, 6)), (time: 7.5, position: (0, 0, 9))])";

#[test]
fn stride_matched_feet_stay_planted_at_any_speed() {
    let path = fox();
    let rig = Rig::from_gltf(&read_gltf(&path).unwrap()).unwrap();
    let foot = rig.animations().node_names.iter().position(|n| n == "b_LeftFoot02_018").unwrap();
    let walk = |clip: &str| slip(&rig, foot, &fox_scene(&path, UNEVEN, "KeyedLinear", clip), (0.5, 6.5));
    let right = walk(r#"(name: "Walk", rate: MatchSpeed(stride: 2.3))"#);
    let wrong = walk(r#"(name: "Walk", rate: MatchSpeed(stride: 3.45))"#);
    // The clip's natural rate at the path's mean speed (9 units in 7.5 s, 2.3 per cycle).
    let fixed = walk(&format!(r#"(name: "Walk", rate: Fixed({}))"#, 9.0 / 7.5 / 2.3 * 0.7083));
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

/// Walking pace, a run twice as fast, walking again (keyed timing).
const WALK_RUN_WALK: &str = "(keys: [(time: 0, position: (0, 0, 0)), (time: 3, position: (0, 0, 9)),
    (time: 6, position: (0, 0, 27)), (time: 9, position: (0, 0, 36))])";

/// The Fox's Walk and Run cross-faded by speed, at their ground speeds (the strides at which
/// each slides least, measured with `slip`: Walk 2.3, Run 6.0 scene units a cycle at scale
/// 0.02, over cycles of 0.708 and 1.158 s), keep the feet about as planted as the one clip
/// that fits each pace does.
#[test]
fn a_walk_run_blend_keeps_the_feet_planted_through_the_crossfade() {
    let path = fox();
    let rig = Rig::from_gltf(&read_gltf(&path).unwrap()).unwrap();
    let foot = rig.animations().node_names.iter().position(|n| n == "b_LeftFoot02_018").unwrap();
    let run =
        |clip: &str| slip(&rig, foot, &fox_scene(&path, WALK_RUN_WALK, "KeyedLinear", clip), (0.5, 8.5));
    let blend = run(r#"(blend: [("Walk", 3.25), ("Run", 5.2)], rate: MatchSpeed())"#);
    let walk = run(r#"(name: "Walk", rate: MatchSpeed(stride: 2.3))"#);
    let fixed_walk = run(r#"(name: "Walk", rate: Fixed(1.0))"#);
    eprintln!(
        "walk-run-walk: stance foot slides {:.1}% blended, {:.1}% Walk alone stride-matched, {:.1}% Walk at its own rate",
        blend * 100.0,
        walk * 100.0,
        fixed_walk * 100.0
    );
    assert!(blend < 0.3, "the blend slides {blend} of the travel");
    assert!(fixed_walk > 1.5 * blend, "a fixed rate should slide more ({fixed_walk} vs {blend})");
}

fn kinema(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_kinema")).args(args).output().expect("run kinema")
}

/// `kinema sample --joints`: the joints of a character, named as in the model, at the clip
/// time its rate gives; bad clips are located errors.
#[test]
fn sample_prints_a_characters_joints() {
    let fox = fox();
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
    let binding = ClipBinding::bind(&rig, &spec, &scene_, 0).unwrap();
    let mut c = binding.character(&rig);
    binding.set(&scene_, 1.3, &mut c);
    rig.evaluate(&mut c);
    let hip = rig.animations().node_names.iter().position(|n| n == "b_Hip_01").unwrap();
    let got: Vec<f64> =
        joints["b_Hip_01"][1]["rotation"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let want = c.local().unwrap()[hip].rotation.as_dquat().to_array();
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
