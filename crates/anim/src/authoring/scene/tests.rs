use super::*;

const GOOD: &str = r#"
// a comment
(
    camera: (position: (0, 5, 10), target: Object("a")),
    objects: [
        (
            name: "a",
            path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0)), (time: 2, position: (2, 1, 0))]),
            timing: ConstantSpeed,
            orientation: Follow(bank: (max_deg: 30)),
            playback: (mode: PingPong),
        ),
        (
            name: "b",
            model: Builtin(Cube),
            path: (closed: true, keys: [
                (time: 0, position: (1, 0, 0)), (time: 1, position: (0, 0, 1)),
                (time: 2, position: (-1, 0, 0)), (time: 4, position: (1, 0, 0)),
            ]),
            orientation: LookAt(target: Object("a")),
        ),
    ],
)"#;

#[test]
fn parses_builds_and_evaluates() {
    let spec = parse_scene(GOOD, "good.ron").unwrap();
    let mut scene = Scene::build(&spec, "good.ron", Path::new(".")).unwrap();
    let mut poses = vec![Pose::default(); 2];
    scene.poses(0.5, &mut poses);
    assert!(poses.iter().all(|p| p.translation.is_finite() && (p.rotation.length() - 1.0).abs() < 1e-9));
    // b looks at a.
    let fwd = poses[1].rotation * DVec3::Z;
    let to_a = (poses[0].translation - poses[1].translation).normalize();
    assert!((fwd - to_a).length() < 1e-9);
    let cam = scene.camera(0.5);
    assert!((cam.target - poses[0].translation).length() < 1e-9);
    assert_eq!(scene.duration(), 4.0);
}

#[test]
fn events_from_a_scene_in_playback_order() {
    let ron = r#"(objects: [
            (name: "a", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0)), (time: 2, position: (2, 0, 0))]),
             playback: (mode: Once), events: [(at_key: 1, name: "middle"), (time: 0.25, name: "early")]),
            (name: "b", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (0, 1, 0))]),
             events: [(time: 0.5, name: "half")]),
        ])"#;
    let spec = parse_scene(ron, "e.ron").unwrap();
    let scene = Scene::build(&spec, "e.ron", Path::new(".")).unwrap();
    let mut out = Vec::new();
    let listed = |out: &[SceneEvent]| -> Vec<(String, f64)> {
        out.iter()
            .map(|e| (format!("{}.{}", scene.objects[e.object].name, scene.event_name(e)), e.crossing.wall))
            .collect()
    };
    scene.events_between(0.0, 2.5, &mut out);
    let want = [
        ("a.early", 0.25),
        ("b.half", 0.5),
        ("a.middle", 1.0),
        ("b.half", 1.5),
        ("a.finished", 2.0),
        ("b.half", 2.5),
    ];
    let got = listed(&out);
    assert_eq!(got.len(), want.len(), "{got:?}");
    for ((n, w), (wn, ww)) in got.iter().zip(want) {
        assert_eq!(n, wn);
        assert!((w - ww).abs() < 1e-12, "{n} at {w}");
    }
    scene.events_between(2.5, 0.0, &mut out);
    let back: Vec<String> = listed(&out).into_iter().map(|(n, _)| n).collect();
    assert_eq!(back, ["b.half", "b.half", "a.middle", "b.half", "a.early"]);
    // At a key under constant-speed timing: when the object passes the key's position.
    let ron = r#"(objects: [(name: "c", timing: ConstantSpeed, playback: (mode: Once),
            path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0)), (time: 2, position: (5, 0, 0))]),
            events: [(at_key: 1, name: "key1")])])"#;
    let mut scene = Scene::build(&parse_scene(ron, "c.ron").unwrap(), "c.ron", Path::new(".")).unwrap();
    scene.events_between(0.0, 3.0, &mut out);
    assert_eq!(scene.event_name(&out[0]), "key1");
    let w = out[0].crossing.wall;
    assert!((w - 0.4).abs() < 0.05, "a fifth of the length is passed at 0.4 s, not 1 s: {w}");
    let mut poses = [Pose::default()];
    scene.poses(w, &mut poses);
    assert!((poses[0].translation - DVec3::X).length() < 1e-6, "{:?}", poses[0].translation);
    // Bad events are located problems of the scene.
    let ron = r#"(objects: [(name: "a", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))]),
            events: [(at_key: 2, name: "gate"), (time: -1, name: "x"), (name: "both", time: 0.5, at_key: 0)])])"#;
    let spec = parse_scene(ron, "e.ron").unwrap();
    let e = Scene::build(&spec, "e.ron", Path::new(".")).unwrap_err().to_string();
    assert!(e.contains("objects[0].events[0].at_key: the path has 2 keys (0..=1), there is no key 2"), "{e}");
    assert!(e.contains("objects[0].events[1].time: -1 is outside the clip"), "{e}");
    assert!(e.contains("objects[0].events[2]: give `time` or `at_key`, not both"), "{e}");
}

#[test]
fn keyed_scale_reaches_poses_and_bad_keys_are_located() {
    let ron = r#"(objects: [(name: "a", scale: 2, path: (keys: [(time: 0, position: (0, 0, 0)), (time: 2, position: (1, 0, 0))]),
            scale_keys: [(time: 0, scale: 1.0), (time: 1, scale: (1, 3, 0.5))])])"#;
    let mut scene = Scene::build(&parse_scene(ron, "s.ron").unwrap(), "s.ron", Path::new(".")).unwrap();
    let mut poses = [Pose::default()];
    scene.poses(1.0, &mut poses);
    assert!((poses[0].scale - DVec3::new(2.0, 6.0, 1.0)).length() < 1e-12, "{}", poses[0].scale);
    let ron = r#"(objects: [(name: "a", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 2, position: (1, 0, 0))]),
            scale_keys: [(time: 0, scale: 1.0), (time: 0, scale: -1.0)])])"#;
    let e =
        Scene::build(&parse_scene(ron, "s.ron").unwrap(), "s.ron", Path::new(".")).unwrap_err().to_string();
    assert!(e.contains("objects[0].scale_keys[1].time: times must increase"), "{e}");
    assert!(
        e.contains("objects[0].scale_keys[1].scale: must be positive on every axis, got [-1.0, -1.0, -1.0]"),
        "{e}"
    );
}

#[test]
fn objects_and_the_camera_ride_on_objects() {
    // A cart moving along x at 1 unit/s, facing +x (Follow turns +z to the tangent); a
    // flag 1 up and 1 behind it in its frame, and the camera 2 above it.
    let ron = r#"(camera: (parent: "cart", position: (0, 2, 0), target: Object("flag")),
            objects: [
            (name: "flag", parent: "cart", orientation: Fixed((0, 0, 0, 1)),
             path: (keys: [(time: 0, position: (0, 1, -1)), (time: 4, position: (0, 1, -1.000001))])),
            (name: "cart", scale: 5, timing: KeyedLinear,
             path: (keys: [(time: 0, position: (0, 0, 0)), (time: 4, position: (4, 0, 0))])),
        ])"#;
    let mut scene = Scene::build(&parse_scene(ron, "r.ron").unwrap(), "r.ron", Path::new(".")).unwrap();
    let mut poses = [Pose::default(); 2];
    scene.poses(2.0, &mut poses);
    // The cart's +z is world +x: "behind" (-z) is -x, and the cart's scale 5 stays its own.
    let want = DVec3::new(1.0, 1.0, 0.0);
    assert!((poses[0].translation - want).length() < 1e-5, "{}", poses[0].translation);
    let cam = scene.camera(2.0);
    assert!((cam.eye - DVec3::new(2.0, 2.0, 0.0)).length() < 1e-9, "{}", cam.eye);
    assert!((cam.target - poses[0].translation).length() < 1e-12);
    // The camera's kinks include its parent's (the cart's wrap at 4 s).
    assert!(scene.camera_breaks(8.0).contains(&4.0), "{:?}", scene.camera_breaks(8.0));
    // Unknown, self and circular parents are located problems that name the ring.
    let ron = r#"(camera: (parent: "ghost"), objects: [
            (name: "a", parent: "b", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))])),
            (name: "b", parent: "a", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))])),
            (name: "c", parent: "c", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))])),
            (name: "d", parent: "nobody", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))])),
        ])"#;
    let e =
        Scene::build(&parse_scene(ron, "p.ron").unwrap(), "p.ron", Path::new(".")).unwrap_err().to_string();
    assert!(e.contains("objects[2].parent: `c` cannot ride on itself"), "{e}");
    assert!(e.contains("objects[3].parent: no object named `nobody`"), "{e}");
    assert!(e.contains("camera.parent: no object named `ghost`"), "{e}");
    let ron = r#"(objects: [
            (name: "a", parent: "b", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))])),
            (name: "b", parent: "a", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))])),
            (name: "eye", orientation: LookAt(target: Object("pupil")),
             path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))])),
            (name: "pupil", parent: "eye", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))])),
        ])"#;
    let e =
        Scene::build(&parse_scene(ron, "p.ron").unwrap(), "p.ron", Path::new(".")).unwrap_err().to_string();
    assert!(e.contains("objects[0].parent: a cycle: `a` rides on `b`, `b` rides on `a`"), "{e}");
    let ron = ron.replace(r#"parent: "b","#, "").replace(r#"parent: "a","#, "");
    let e =
        Scene::build(&parse_scene(&ron, "p.ron").unwrap(), "p.ron", Path::new(".")).unwrap_err().to_string();
    assert!(
        e.contains("objects[2].orientation.target: a cycle: `eye` looks at `pupil`, which rides on `eye`"),
        "{e}"
    );
}

#[test]
fn roll_keys_turn_the_model_about_its_forward_axis() {
    // Along +x under Follow: the model's +z points along +x and its +y up. A quarter roll
    // (halfway from 0 to 180° at t = 1) turns its up to world +z: right-handed about +x.
    let ron = r#"(objects: [(name: "a", timing: KeyedLinear,
            path: (keys: [(time: 0, position: (0, 0, 0)), (time: 2, position: (2, 0, 0))]),
            roll_keys: [(time: 0, deg: 0), (time: 2, deg: 180)])])"#;
    let mut scene = Scene::build(&parse_scene(ron, "r.ron").unwrap(), "r.ron", Path::new(".")).unwrap();
    let mut poses = [Pose::default()];
    scene.poses(1.0, &mut poses);
    let r = poses[0].rotation;
    assert!((r * DVec3::Z - DVec3::X).length() < 1e-6, "{}", r * DVec3::Z);
    assert!((r * DVec3::Y - DVec3::Z).length() < 1e-6, "{}", r * DVec3::Y);
    let ron = r#"(objects: [(name: "a", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 2, position: (2, 0, 0))]),
            roll_keys: [(time: 1, deg: 0), (time: 0.5, deg: inf)])])"#;
    let e =
        Scene::build(&parse_scene(ron, "r.ron").unwrap(), "r.ron", Path::new(".")).unwrap_err().to_string();
    assert!(
        e.contains("objects[0].roll_keys[1].time: times must increase (0.5 does not come after 1)"),
        "{e}"
    );
    assert!(e.contains("objects[0].roll_keys[1].deg: not finite"), "{e}");
}

#[test]
fn clips_are_validated_with_their_place() {
    let ron = r#"(objects: [(name: "a", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))]),
            clip: (name: "Walk", rate: MatchSpeed(stride: 0)))])"#;
    let spec = parse_scene(ron, "c.ron").unwrap();
    let e = Scene::build(&spec, "c.ron", Path::new(".")).unwrap_err().to_string();
    assert!(e.contains("objects[0].clip.rate.stride: must be positive, got 0"), "{e}");
    assert!(e.contains("objects[0].clip: a built-in shape has no clips"), "{e}");
}

#[test]
fn syntax_errors_have_line_and_column() {
    let e = parse_scene("(\n  objects: [\n    (name: \"a\", pathh: ()),\n  ],\n)", "s.ron").unwrap_err();
    let s = e.to_string();
    assert!(s.starts_with("s.ron:3:"), "{s}");
    assert!(s.contains("pathh"), "{s}");
}

#[test]
fn validation_collects_every_problem_with_its_path() {
    let text = r#"(
            camera: (target: Object("ghost")),
            objects: [
                (name: "a", path: (keys: [(time: 0, position: (0,0,0)), (time: 0, position: (1,0,0))])),
                (name: "a", scale: -1, path: (keys: [(time: 0, position: (0,0,0)), (time: 1, position: (1,0,0))]),
                 timing: EaseSineConstant(k1: 0.9, k2: 0.1), model: File("missing.glb")),
                (name: "c", path: (closed: true, keys: [(time: 0, position: (0,0,0)), (time: 1, position: (1,0,0))])),
            ],
        )"#;
    let spec = parse_scene(text, "bad.ron").unwrap();
    let AnimError::Invalid { problems, .. } =
        Scene::build(&spec, "bad.ron", Path::new("/nonexistent")).unwrap_err()
    else {
        panic!()
    };
    let got: Vec<String> = problems.iter().map(|p| p.at.clone()).collect();
    assert_eq!(
        got,
        [
            "objects[1].name",
            "objects[0].path.keys[1].time",
            "objects[1].model",
            "objects[1].scale",
            "objects[1].timing",
            "objects[2].path.keys",
            "camera.target"
        ]
    );
    assert_eq!(problems[1].message, "times must increase (0 does not come after 0)");
}

#[test]
fn light_settings_are_checked() {
    let text = r#"(light: (intensity: -1, exposure: 0, environment: 0.5, shadows: false),
            objects: [(name: "a", path: (keys: [(time: 0, position: (0,0,0)), (time: 1, position: (1,0,0))]))])"#;
    let spec = parse_scene(text, "l.ron").unwrap();
    assert!((spec.light.environment, spec.light.shadows) == (0.5, false));
    let Err(AnimError::Invalid { problems, .. }) = Scene::build(&spec, "l.ron", Path::new(".")) else {
        panic!("bad light accepted")
    };
    let at: Vec<&str> = problems.iter().map(|p| p.at.as_str()).collect();
    assert_eq!(at, ["light.intensity", "light.exposure"]);
    assert!(problems[1].message.contains("positive"), "{}", problems[1].message);
    // The defaults: a 3 lux key light with shadows, the environment at 1, exposure 1.
    let d = LightSpec::default();
    assert_eq!((d.intensity, d.environment, d.shadows, d.exposure), (3.0, 1.0, true, 1.0));
}
