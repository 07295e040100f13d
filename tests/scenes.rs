//! Every scene in assets/scenes parses, validates and plays without NaN, flips or seams.

use std::path::PathBuf;

use kinema::anim::{AnimError, Pose, Scene};

mod common;

fn scenes() -> Vec<PathBuf> {
    common::scene_files()
}

fn poses(scene: &mut Scene, t: f64) -> Vec<Pose> {
    let mut out = vec![Pose::default(); scene.objects.len()];
    scene.poses(t, &mut out);
    out
}

#[test]
fn every_scene_loads_and_has_a_comment_header() {
    for path in scenes() {
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("//"), "{} needs a comment header saying what to look at", path.display());
        Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn motion_is_finite_continuous_and_unit() {
    for path in scenes() {
        let mut scene = Scene::load(&path).unwrap();
        let dt = 1.0 / 240.0;
        let steps = (scene.duration() / dt) as usize + 10;
        let mut prev = poses(&mut scene, 0.0);
        for k in 1..steps {
            let now = poses(&mut scene, k as f64 * dt);
            for (i, (a, b)) in prev.iter().zip(&now).enumerate() {
                assert!(b.translation.is_finite(), "{}: object {i} at step {k}", path.display());
                assert!((b.rotation.length() - 1.0).abs() < 1e-9);
                // No sudden flips: at 240 Hz a smooth object turns by well under 0.1 rad a step
                // (the Frenet car is allowed its inherent flips: that is what it demonstrates).
                let name = &scene.objects[i].name;
                if name != "frenet_car" {
                    let angle = a.rotation.angle_between(b.rotation);
                    assert!(
                        angle < 0.1,
                        "{} {name}: turned {angle} rad in one step at t = {}",
                        path.display(),
                        k as f64 * dt
                    );
                }
                // No jumps in position: bounded by a generous speed limit.
                assert!(
                    (a.translation - b.translation).length() < 60.0 * dt,
                    "{} {name} jumps",
                    path.display()
                );
            }
            prev = now;
        }
    }
}

#[test]
fn loops_close_and_long_playback_is_exact() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/default.ron");
    let mut scene = Scene::load(&path).unwrap();
    let start = poses(&mut scene, 0.0)[0];
    let lap = poses(&mut scene, 12.0)[0];
    assert!((start.translation - lap.translation).length() < 1e-9);
    assert!(start.rotation.angle_between(lap.rotation) < 1e-6, "the frames close at the seam");
    let a = poses(&mut scene, 3.7)[0];
    let far = poses(&mut scene, 12.0 * 833_333.0 + 3.7)[0]; // t ≈ 1e7 s
    assert!((a.translation - far.translation).length() < 1e-6);
    assert!(a.rotation.angle_between(far.rotation) < 1e-6);
}

#[test]
fn keyed_timing_hits_keys_in_scenes() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/timing.ron");
    let mut scene = Scene::load(&path).unwrap();
    let keys =
        [(0.0, [0.0, 0.0]), (1.0, [2.0, 2.0]), (1.5, [4.0, 2.5]), (4.0, [6.0, 0.0]), (5.0, [9.0, 1.0])];
    for (t, [x, y]) in keys {
        let p = poses(&mut scene, t);
        for (pose, info) in p.iter().zip(&scene.objects).take(2) {
            let tr = pose.translation;
            assert!((tr.x - x).abs() < 1e-12 && (tr.y - y).abs() < 1e-12, "{} at {t}: {tr}", info.name);
        }
    }
}

#[test]
fn invalid_scene_reports_every_problem() {
    let dir = std::env::temp_dir().join(format!("kinema-scenes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.ron");
    std::fs::write(&bad, "(objects: [(name: \"x\", path: (keys: [(time: 1, position: (0,0,0)), (time: 0.5, position: (1,0,0))]))])").unwrap();
    let err = Scene::load(&bad).unwrap_err();
    assert!(matches!(err, AnimError::Invalid { .. }));
    assert_eq!(
        err.to_string(),
        format!(
            "{}: objects[0].path.keys[1].time: times must increase (0.5 does not come after 1)",
            bad.display()
        )
    );
    std::fs::write(&bad, "(objects: [(name: \"x\", path: (keys: []), colour: (1, 0, 0))])").unwrap();
    let err = Scene::load(&bad).unwrap_err().to_string();
    assert!(err.starts_with(&format!("{}:1:", bad.display())) && err.contains("colour"), "{err}");
}

/// The first RON scene example of a Markdown file, built.
fn documented_scene(file: &str) -> Scene {
    let text = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file)).unwrap();
    let start =
        text.find("```ron").unwrap_or_else(|| panic!("{file} has a RON scene example")) + "```ron".len();
    let end = start + text[start..].find("```").unwrap();
    let spec = kinema::anim::parse_scene(&text[start..end], file).unwrap_or_else(|e| panic!("{e}"));
    Scene::build(&spec, file, std::path::Path::new(".")).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_documented_scene_examples_are_valid() {
    // The complete example of the scene format: keyed timing passes each key at its time.
    let mut scene = documented_scene("docs/scene-format.md");
    let p = poses(&mut scene, 6.0);
    assert!(
        (p[0].translation - glam::DVec3::new(-8.0, 2.0, -2.0)).length() < 1e-9,
        "keyed: at the key at its time"
    );
    // The README's short one: at constant speed it starts at the first key and returns to it.
    let mut scene = documented_scene("README.md");
    for t in [0.0, 12.0] {
        let p = poses(&mut scene, t);
        assert!((p[0].translation - glam::DVec3::new(8.0, 2.0, 0.0)).length() < 1e-6, "t = {t}: {p:?}");
    }
}

#[test]
fn copies_expand_into_named_offset_objects() {
    let text = r#"(objects: [(
        name: "p",
        path: (closed: true, keys: [(time: 0, position: (1, 0, 0)), (time: 1, position: (0, 0, 1)), (time: 2, position: (-1, 0, 0)), (time: 3, position: (1, 0, 0))]),
        copies: (count: 50, time_step: 0.1, spread: (1, 2, 3)),
    )])"#;
    let spec = kinema::anim::parse_scene(text, "c.ron").unwrap();
    let mut scene = kinema::anim::Scene::build(&spec, "c.ron", std::path::Path::new(".")).unwrap();
    assert_eq!(scene.objects.len(), 50);
    assert_eq!(scene.objects[7].name, "p.7");
    let copies = spec.objects[0].copies.as_ref().unwrap();
    let mut poses = vec![kinema::anim::Pose::default(); 50];
    // Copy k at wall time 0.1 k is where copy 0 is at 0, shifted by its offset.
    scene.poses(0.0, &mut poses);
    let p0 = poses[0].translation - copies.offset(0);
    for k in [1u32, 13, 49] {
        scene.poses(0.1 * k as f64, &mut poses);
        let pk = poses[k as usize].translation - copies.offset(k);
        assert!((pk - p0).length() < 1e-9, "copy {k}: {pk} vs {p0}");
        let o = copies.offset(k);
        assert!(o.x.abs() <= 1.0 && o.y.abs() <= 2.0 && o.z.abs() <= 3.0);
    }
    // Offsets are distinct and fill the box (mean near zero).
    let mean = (0..50).map(|k| copies.offset(k)).sum::<glam::DVec3>() / 50.0;
    assert!(mean.abs().max_element() < 0.3, "{mean}");
    for (text, want) in [("count: 0", "objects[0].copies"), ("count: 200000", "objects[0].copies")] {
        let bad = format!(
            r#"(objects: [(name: "p", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))]), copies: ({text}))])"#
        );
        let spec = kinema::anim::parse_scene(&bad, "c.ron").unwrap();
        let e =
            kinema::anim::Scene::build(&spec, "c.ron", std::path::Path::new(".")).unwrap_err().to_string();
        assert!(e.contains(want), "{e}");
    }
}

#[test]
fn committed_models_are_reproducible() {
    // The same table as examples/make_models.rs.
    #[path = "../examples/make_models.rs"]
    #[allow(dead_code)]
    mod make_models;
    for (shape, name, color) in make_models::MODELS {
        let path = format!("{}/assets/models/{name}", env!("CARGO_MANIFEST_DIR"));
        let committed = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        assert!(
            committed == kinema::gltf::shape_glb(shape, color),
            "{name} differs: run `cargo run --example make_models`"
        );
        let g = kinema::gltf::parse_gltf(&committed, name, std::path::Path::new("")).unwrap();
        assert_eq!(g.document().meshes().count(), 1);
    }
}

#[test]
fn numerical_edge_cases_stay_finite_and_continuous() {
    let cases = [
        // Far from the origin, keys 1e-3 apart.
        r#"(objects: [(name: "far", timing: ConstantSpeed, path: (keys: [(time: 0, position: (1e7, 1e7, -1e7)), (time: 1, position: (10000000.001, 1e7, -1e7)), (time: 2, position: (10000000.001, 10000000.001, -1e7))]))])"#,
        // Keys 1e-9 apart.
        r#"(objects: [(name: "tiny", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1e-9, 0, 0)), (time: 2, position: (1e-9, 1e-9, 0))]))])"#,
        // Repeated consecutive points (a stop) and collinear points.
        r#"(objects: [(name: "stop", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0)), (time: 2, position: (1, 0, 0)), (time: 3, position: (2, 0, 0)), (time: 4, position: (3, 0, 0))]))])"#,
        // Straight up: the tangent is parallel to the up vector.
        r#"(objects: [(name: "up", orientation: Follow(up: (0, 1, 0), bank: (max_deg: 30)), path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (0, 1, 0)), (time: 2, position: (0, 2, 0))]))])"#,
        // A closed curve whose points all coincide; zero-length path with constant speed.
        r#"(objects: [(name: "point", timing: ConstantSpeed, path: (closed: true, keys: [(time: 0, position: (2, 2, 2)), (time: 1, position: (2, 2, 2)), (time: 2, position: (2, 2, 2)), (time: 3, position: (2, 2, 2))]))])"#,
        // Negative speed, ping-pong, far in time.
        r#"(objects: [(name: "back", playback: (speed: -2.5, mode: PingPong), path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 2, 0)), (time: 2, position: (3, 1, 1))]))])"#,
    ];
    for text in cases {
        let spec = kinema::anim::parse_scene(text, "edge.ron").unwrap();
        let mut scene = kinema::anim::Scene::build(&spec, "edge.ron", std::path::Path::new(".")).unwrap();
        let mut poses = vec![kinema::anim::Pose::default(); 1];
        let mut prev: Option<kinema::anim::Pose> = None;
        // Within the first lap (a loop restarting or a ping-pong turning is a jump by design).
        let track = &scene.animator.tracks()[0];
        let path = &scene.animator.paths()[track.path()];
        let lap = (path.end() - path.start()) / track.playback().speed.abs();
        for k in 0..2000 {
            let t = k as f64 * 0.002;
            if t >= lap {
                break;
            }
            scene.poses(t, &mut poses);
            let p = poses[0];
            assert!(p.translation.is_finite() && p.rotation.is_finite(), "{text}: t = {t}: {p:?}");
            assert!((p.rotation.length() - 1.0).abs() < 1e-9, "{text}: t = {t}");
            if let Some(q) = prev {
                // No flips: consecutive rotations 2 ms apart differ by less than 10°.
                let angle = 2.0 * q.rotation.dot(p.rotation).abs().min(1.0).acos();
                assert!(angle < 10f64.to_radians(), "{text}: t = {t}: jump of {}°", angle.to_degrees());
            }
            prev = Some(p);
        }
        for t in [1e9, -1e9, 1e7 + 0.25] {
            scene.poses(t, &mut poses);
            assert!(poses[0].translation.is_finite() && (poses[0].rotation.length() - 1.0).abs() < 1e-9);
        }
    }
}

#[test]
fn look_at_cycles_and_deep_nesting_are_handled() {
    // Two objects looking at each other: both resolve, evaluation is finite.
    let text = r#"(objects: [
        (name: "a", orientation: LookAt(target: Object("b")), path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))])),
        (name: "b", orientation: LookAt(target: Object("a")), path: (keys: [(time: 0, position: (0, 0, 5)), (time: 1, position: (1, 1, 5))])),
    ])"#;
    let spec = kinema::anim::parse_scene(text, "c.ron").unwrap();
    let mut scene = kinema::anim::Scene::build(&spec, "c.ron", std::path::Path::new(".")).unwrap();
    let p = poses(&mut scene, 0.5);
    for q in &p {
        assert!(q.rotation.is_finite() && (q.rotation.length() - 1.0).abs() < 1e-9);
    }
    // a's forward (+Z) points at b.
    let fwd = p[0].rotation * glam::DVec3::Z;
    assert!(fwd.dot((p[1].translation - p[0].translation).normalize()) > 0.999);
    // Deeply nested input is a located error, not a stack overflow.
    let deep = format!("{}{}", "(".repeat(100_000), ")".repeat(100_000));
    let e = kinema::anim::parse_scene(&deep, "deep.ron").unwrap_err().to_string();
    assert!(e.starts_with("deep.ron:1:"), "{e}");
    let deep = format!("(objects: [{}]) ", "[".repeat(50_000));
    assert!(kinema::anim::parse_scene(&deep, "deep.ron").is_err());
}

/// At every key time and every wrap or turn of every object (ping-pong turns at the ends of
/// an open path included), each pose equals the limit of the poses beside it: no fallback
/// frame at an end where `S'' = 0` (the Frenet car at coaster.ron's turn at 10.4 s was 39° off).
#[test]
fn poses_at_key_times_and_turns_are_the_limits_beside_them() {
    for path in scenes() {
        let scene = Scene::load(&path).unwrap();
        let a = &scene.animator;
        let until = scene.duration();
        for (i, (id, track)) in a.track_ids().zip(a.tracks()).enumerate() {
            let p = &a.paths()[track.path()];
            let pb = track.playback();
            let mut times: Vec<f64> = pb.breaks(p.start(), p.end(), until);
            // Wall times at which the clip is at a key time (first lap, forward or back).
            let v = pb.speed.abs().max(1e-9);
            times.extend(p.times().iter().map(|&k| {
                let x = if pb.speed < 0.0 { p.end() - k } else { k - p.start() };
                pb.offset.max(0.0) + x / v
            }));
            let name = &scene.objects[i].name;
            for &t in times.iter().filter(|&&t| t > 1e-3 && t < until - 1e-3) {
                let here = a.pose_at(id, t);
                for side in [-1e-7, 1e-7] {
                    let near = a.pose_at(id, t + side);
                    if (near.translation - here.translation).length() > 1e-4 {
                        continue; // an open loop restarting: the jump is the motion
                    }
                    let angle = near.rotation.angle_between(here.rotation);
                    assert!(
                        angle < 1e-3,
                        "{} {name}: at t = {t} the pose is {angle} rad from t {side:+e}",
                        path.display()
                    );
                }
            }
        }
    }
}
