//! The glTF export against the runtime: every scene round-trips within its tolerances.
#![cfg(feature = "export")]

use std::path::{Path, PathBuf};

use glam::{DQuat, DVec3};
use kinema_anim::{Pose, Scene, parse_scene};
use kinema_gltf::{
    AnimationSet, ExportOptions, Interpolation, NodePose, Property, Skeleton, export_scene, parse_gltf,
};

fn scenes() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    v.sort();
    assert!(v.len() >= 5, "scenes in {}", dir.display());
    v
}

fn reload(glb: &[u8]) -> AnimationSet {
    let g = parse_gltf(glb, "export.glb", Path::new("")).unwrap_or_else(|e| panic!("{e}"));
    AnimationSet::from_gltf(&g).unwrap_or_else(|e| panic!("{e}"))
}

/// Samples the scene and its export at `n` times in `[0, duration]` and checks every object
/// within the tolerance (plus f32 rounding); returns the largest distance error over exact
/// objects and over all objects.
fn round_trip(scene: &mut Scene, options: &ExportOptions, n: usize) -> (f64, f64) {
    let exported = export_scene(scene, options).unwrap_or_else(|e| panic!("{e}"));
    let report = exported.report.clone();
    let glb = exported.glb();
    let set = reload(&glb);
    // Objects ride on objects as nodes under nodes: compare world transforms.
    let g = parse_gltf(&glb, "export.glb", Path::new("")).unwrap();
    let skeleton = Skeleton::from_gltf(&g).unwrap_or_else(|e| panic!("{e}"));
    let nodes: Vec<usize> = scene
        .objects
        .iter()
        .map(|o| {
            set.node_names.iter().position(|x| *x == o.name).unwrap_or_else(|| panic!("node {}", o.name))
        })
        .collect();
    let mut poses = vec![Pose::default(); scene.objects.len()];
    let (mut ahead, mut behind) = (poses.clone(), poses.clone());
    let mut nodes_pose = vec![NodePose::default(); set.rest.len()];
    let (mut exact_err, mut all_err) = (0.0f64, 0.0f64);
    for k in 0..n {
        // Irrational steps keep clear of key times and of the f32-wide jump gaps.
        let t = report.duration * ((k as f64 + 0.5) / n as f64 + 1e-4 * (k as f64 * 0.618).fract()).min(1.0);
        // Speeds, for the f32 rounding of key times (an error of speed × ulp(t)).
        let h = 1e-4;
        scene.poses(t + h, &mut ahead);
        scene.poses(t - h, &mut behind);
        scene.poses(t, &mut poses);
        set.sample_into(&[0], t, &mut nodes_pose);
        for (i, (p, &node)) in poses.iter().zip(&nodes).enumerate() {
            let got = world_pose(&skeleton, &nodes_pose, node);
            let d = (got.translation - p.translation).length();
            // Exact in the world when its keys are and all it rides on has exact translation
            // keys and a fixed rotation (rotation keys within the angle tolerance swing it).
            let mut exact = report.nodes[i].exact;
            let mut up = scene.animator.parent(scene.objects[i].track);
            while let Some(p) = up {
                let n = &report.nodes[p.index()];
                exact &= n.exact && n.rotation_keys == 0;
                up = scene.animator.parent(p);
            }
            let speed = ((ahead[i].translation - behind[i].translation).length() / (2.0 * h)).min(1e6);
            let slack = 4e-7 * (1.0 + p.translation.length()) + 2.4e-7 * (1.0 + t) * speed;
            let limit = if exact { slack } else { report.tolerance + slack };
            assert!(d <= limit, "{} t = {t}: distance {d} > {limit}", scene.objects[i].name);
            let a = 2.0 * got.rotation.dot(p.rotation).abs().min(1.0).acos();
            assert!(
                a.to_degrees() <= report.angle_deg + 1e-3,
                "{} t = {t}: angle {}°",
                scene.objects[i].name,
                a.to_degrees()
            );
            // Keyed scale is exported as linear keys within the scale tolerance (1e-4).
            let keyed = scene.animator.tracks()[scene.objects[i].track.index()].has_scale_keys();
            let scale_tol = if keyed { 1.2e-4 } else { 1e-6 } * (1.0 + p.scale.max_element());
            assert!(
                got.scale.abs_diff_eq(p.scale, scale_tol),
                "{} t = {t}: scale {} vs {}",
                scene.objects[i].name,
                got.scale,
                p.scale
            );
            if exact {
                exact_err = exact_err.max(d);
            }
            all_err = all_err.max(d);
        }
    }
    (exact_err, all_err)
}

/// Node `node`'s world transform in `f64` (a parent's scale as a per-axis factor: the export's
/// frame nodes have none, so this is exact for them).
fn world_pose(skeleton: &Skeleton, local: &[NodePose], node: usize) -> Pose {
    let pose = |k: usize| Pose {
        translation: local[k].translation.as_dvec3(),
        rotation: local[k].rotation.as_dquat(),
        scale: local[k].scale.as_dvec3(),
    };
    let mut world = pose(node);
    let mut next = skeleton.parents[node];
    while let Some(p) = next {
        let parent = pose(p as usize);
        world = Pose {
            translation: parent.translation + parent.rotation * (parent.scale * world.translation),
            rotation: parent.rotation * world.rotation,
            scale: parent.scale * world.scale,
        };
        next = skeleton.parents[p as usize];
    }
    world
}

/// A camera riding on a car is a node under the car's frame node, keyed in that frame: its
/// world pose, composed as a player composes it, follows the scene's camera.
#[test]
fn a_riding_camera_is_a_child_node_that_follows_the_scene_camera() {
    let ron = r#"(camera: (parent: "car", position: (0, 2, -4), target: Object("car")),
        objects: [(name: "car", scale: 2, timing: ConstantSpeed,
            path: (closed: true, keys: [(time: 0, position: (5, 0, 0)), (time: 2, position: (0, 1, 5)),
                (time: 4, position: (-5, 0, 0)), (time: 6, position: (0, -1, -5)), (time: 8, position: (5, 0, 0))]))])"#;
    let scene = Scene::build(&parse_scene(ron, "c.ron").unwrap(), "c.ron", Path::new(".")).unwrap();
    let exported = export_scene(&scene, &ExportOptions::default()).unwrap();
    let glb = exported.glb();
    let set = reload(&glb);
    let g = parse_gltf(&glb, "export.glb", Path::new("")).unwrap();
    let skeleton = Skeleton::from_gltf(&g).unwrap();
    let node = |name: &str| set.node_names.iter().position(|x| x == name).unwrap();
    let (camera, frame) = (node("camera"), node("car frame"));
    assert_eq!(skeleton.parents[camera], Some(frame as u32), "the camera rides under the car's frame node");
    let tol = exported.report.tolerance;
    let mut local = vec![NodePose::default(); set.rest.len()];
    for k in 0..200 {
        let t = 8.0 * (k as f64 + 0.37) / 200.0;
        set.sample_into(&[0], t, &mut local);
        let got = world_pose(&skeleton, &local, camera);
        let want = scene.camera(t);
        let d = (got.translation - want.eye).length();
        assert!(d <= tol + 1e-5, "t = {t}: eye off by {d} (tolerance {tol})");
        let look = got.rotation * DVec3::NEG_Z;
        let to = (want.target - want.eye).normalize();
        let a = look.dot(to).clamp(-1.0, 1.0).acos().to_degrees();
        assert!(a <= exported.report.angle_deg + 0.01, "t = {t}: looks {a}° off");
    }
}

#[test]
fn every_scene_round_trips_within_its_tolerance() {
    for path in scenes() {
        let mut scene = Scene::load(&path).unwrap();
        round_trip(&mut scene, &ExportOptions::default(), 600);
    }
}

#[test]
fn events_are_written_to_the_animation_extras() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/coaster.ron");
    let scene = Scene::load(&file).unwrap();
    let exported = export_scene(&scene, &ExportOptions::default()).unwrap();
    let bytes = exported.glb();
    let glb = gltf::Glb::from_slice(&bytes).unwrap();
    let json: serde_json::Value = serde_json::from_slice(&glb.json).unwrap();
    let events = json["animations"][0]["extras"]["kinema_events"].as_array().unwrap();
    let mut want = Vec::new();
    scene.events_between(0.0, exported.report.duration, &mut want);
    assert_eq!(events.len(), want.len());
    assert_eq!(events.len(), 3, "{events:?}");
    for (e, w) in events.iter().zip(&want) {
        assert_eq!(e["event"], scene.event_name(w));
        assert_eq!(e["time"].as_f64().unwrap(), w.crossing.wall);
        let node = e["node"].as_u64().unwrap() as usize;
        assert_eq!(json["nodes"][node]["name"], "rmf_car");
    }
}

#[test]
fn a_tighter_tolerance_is_honoured() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/timing.ron");
    let mut scene = Scene::load(&path).unwrap();
    let loose = export_scene(&scene, &ExportOptions::default()).unwrap().report;
    let tight_opts = ExportOptions { tolerance: Some(1e-5), angle_deg: 0.01, ..ExportOptions::default() };
    let tight = export_scene(&scene, &tight_opts).unwrap().report;
    let keys =
        |r: &kinema_gltf::export::ExportReport| r.nodes.iter().map(|n| n.translation_keys).sum::<usize>();
    assert!(keys(&tight) > keys(&loose), "{} vs {}", keys(&tight), keys(&loose));
    for n in &tight.nodes {
        assert!(n.max_distance <= 1e-5 + 1e-6, "{}: {}", n.name, n.max_distance);
    }
    round_trip(&mut scene, &tight_opts, 400);
}

const UNEVEN: &str = r#"(
    objects: [(
        name: "a",
        path: (keys: [
            (time: 0, position: (0, 0, 0)), (time: 0.5, position: (2, 1, 0)),
            (time: 2, position: (3, 0, 2)), (time: 2.25, position: (5, 1, 1)), (time: 4, position: (6, 0, 0)),
        ]),
        timing: KeyedLinear,
        orientation: Fixed((0, 0, 0, 1)),
        playback: (mode: Once),
    )],
)"#;

#[test]
fn keyed_linear_exports_exact_cubic_splines_with_uneven_tangents() {
    let spec = parse_scene(UNEVEN, "uneven.ron").unwrap();
    let mut scene = Scene::build(&spec, "uneven.ron", Path::new(".")).unwrap();
    let exported = export_scene(&scene, &ExportOptions::default()).unwrap();
    assert!(exported.report.nodes[0].exact);
    assert_eq!(exported.report.nodes[0].translation_keys, 5, "one key per data point");
    assert_eq!(exported.report.nodes[0].rotation_keys, 0, "a fixed rotation is the node's rotation");
    let set = reload(&exported.glb());
    let ch = &set.clips[0].channels()[0];
    assert_eq!((ch.property(), ch.interpolation()), (Property::Translation, Interpolation::CubicSpline));
    // Keys are the data points D_i, at the key times.
    for (k, key) in spec.objects[0].path.keys.iter().enumerate() {
        assert_eq!(ch.times()[k], key.time as f32);
        let v = ch.value(k);
        assert!(DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64).abs_diff_eq(key.position, 1e-6));
    }
    let (exact, _) = round_trip(&mut scene, &ExportOptions::default(), 500);
    assert!(exact < 1e-5, "{exact}");
}

#[test]
fn spec_tangents_differ_across_uneven_intervals() {
    // At D_1 the curve's dS/du is shared, but du/dt is 1/0.5 before and 1/1.5 after, so the
    // in-tangent (per second) is three times the out-tangent.
    let spec = parse_scene(UNEVEN, "uneven.ron").unwrap();
    let scene = Scene::build(&spec, "uneven.ron", Path::new(".")).unwrap();
    let exported = export_scene(&scene, &ExportOptions::default()).unwrap();
    // Read the raw values: in-tangent, value, out-tangent per key.
    let g = parse_gltf(&exported.glb(), "x", Path::new("")).unwrap();
    let out = g.document().animations().next().unwrap().channels().next().unwrap().sampler().output();
    let v = g.read_floats(&out);
    let tin = DVec3::new(v[9] as f64, v[10] as f64, v[11] as f64);
    let tout = DVec3::new(v[15] as f64, v[16] as f64, v[17] as f64);
    assert!((tin - tout * 3.0).length() < 1e-5 * tin.length(), "{tin} vs {tout}");
    let curve_speed = scene.animator.paths()[0].curve().velocity(1.0);
    assert!((tout - curve_speed / 1.5).length() < 1e-5 * tout.length());
}

#[test]
fn closed_loops_repeat_the_first_pose_at_the_seam() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/seed_closed.ron");
    let scene = Scene::load(&path).unwrap();
    let exported = export_scene(&scene, &ExportOptions::default()).unwrap();
    let g = parse_gltf(&exported.glb(), "x", Path::new("")).unwrap();
    let ch = g.document().animations().next().unwrap().channels().next().unwrap();
    let v = g.read_floats(&ch.sampler().output());
    let n = v.len() / 9;
    let key = |k: usize, part: usize| {
        DVec3::new(v[9 * k + 3 * part] as f64, v[9 * k + 3 * part + 1] as f64, v[9 * k + 3 * part + 2] as f64)
    };
    assert!(key(0, 1).abs_diff_eq(key(n - 1, 1), 1e-6), "seam value");
    assert!(key(0, 2).abs_diff_eq(key(n - 1, 0), 1e-5 * key(0, 2).length()), "seam tangents");
}

#[test]
fn an_open_path_restarting_jumps_between_two_keys() {
    let text = r#"(objects: [(name: "a", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0)), (time: 2, position: (3, 1, 0))]))])"#;
    let spec = parse_scene(text, "jump.ron").unwrap();
    let mut scene = Scene::build(&spec, "jump.ron", Path::new(".")).unwrap();
    let options = ExportOptions { duration: Some(5.0), ..ExportOptions::default() };
    let exported = export_scene(&scene, &options).unwrap();
    let set = reload(&exported.glb());
    let mut p = vec![NodePose::default(); set.rest.len()];
    set.sample_into(&[0], 2.0 - 1e-3, &mut p);
    assert!(p[0].translation.distance(glam::Vec3::new(3.0, 1.0, 0.0)) < 0.01);
    set.sample_into(&[0], 2.0 + 1e-3, &mut p);
    assert!(p[0].translation.length() < 0.01, "{:?}", p[0].translation);
    round_trip(&mut scene, &options, 500);
}

#[test]
fn text_variants_load_too() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/default.ron");
    let scene = Scene::load(&path).unwrap();
    let e = export_scene(&scene, &ExportOptions::default()).unwrap();
    let a = reload(&e.glb());
    let g = parse_gltf(&e.gltf_embedded(), "x.gltf", Path::new("")).unwrap();
    assert_eq!(AnimationSet::from_gltf(&g).unwrap(), a);
    let dir = std::env::temp_dir().join(format!("kinema-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (json, bin) = e.gltf_with_bin("my scene.bin");
    std::fs::write(dir.join("my scene.bin"), bin).unwrap();
    let g = parse_gltf(&json, "x.gltf", &dir).unwrap();
    assert_eq!(AnimationSet::from_gltf(&g).unwrap(), a);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn rotations_are_unit_and_in_one_hemisphere() {
    for path in scenes() {
        let scene = Scene::load(&path).unwrap();
        let e = export_scene(&scene, &ExportOptions::default()).unwrap();
        let g = parse_gltf(&e.glb(), "x", Path::new("")).unwrap();
        for ch in g.document().animations().flat_map(|a| a.channels().collect::<Vec<_>>()) {
            if ch.target().property() != gltf::animation::Property::Rotation {
                continue;
            }
            let v = g.read_floats(&ch.sampler().output());
            let qs: Vec<DQuat> = v
                .chunks(4)
                .map(|c| DQuat::from_xyzw(c[0] as f64, c[1] as f64, c[2] as f64, c[3] as f64))
                .collect();
            for (k, q) in qs.iter().enumerate() {
                assert!((q.length() - 1.0).abs() < 1e-6, "{}: key {k}", path.display());
                if k > 0 {
                    assert!(
                        q.dot(qs[k - 1]) >= 0.0,
                        "{}: keys {} and {k} in opposite hemispheres",
                        path.display(),
                        k - 1
                    );
                }
            }
        }
    }
}

#[test]
fn bad_export_settings_are_errors() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/default.ron");
    let scene = Scene::load(&path).unwrap();
    for (opts, what) in [
        (ExportOptions { duration: Some(-1.0), ..Default::default() }, "duration"),
        (ExportOptions { duration: Some(f64::NAN), ..Default::default() }, "duration"),
        (ExportOptions { tolerance: Some(0.0), ..Default::default() }, "tolerance"),
        (ExportOptions { angle_deg: -1.0, ..Default::default() }, "angle"),
    ] {
        let e = export_scene(&scene, &opts).unwrap_err().to_string();
        assert!(e.contains(what), "{e}");
    }
}

// ---- the loader against bad files ----

#[test]
fn model_files_are_copied_into_the_export() {
    let dir = kinema_testkit::khronos("");
    let text = r#"(objects: [
        (name: "box", model: File("BoxTextured/glTF/BoxTextured.gltf"),
         path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0)), (time: 2, position: (2, 1, 0))])),
        (name: "truck", model: File("CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb"),
         path: (keys: [(time: 0, position: (0, 0, 3)), (time: 1, position: (1, 0, 3)), (time: 2, position: (2, 1, 3))])),
        (name: "truck2", model: File("CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb"),
         path: (keys: [(time: 0, position: (0, 0, 6)), (time: 1, position: (1, 0, 6)), (time: 2, position: (2, 1, 6))])),
    ])"#;
    let spec = parse_scene(text, "models.ron").unwrap();
    let scene = Scene::build(&spec, "models.ron", &dir).unwrap();
    let e = export_scene(&scene, &ExportOptions::default()).unwrap();
    let g = parse_gltf(&e.glb(), "models.glb", Path::new("")).unwrap();
    let doc = g.document();
    // The box's texture and the truck's meshes came along; the truck's meshes are shared by
    // both truck objects.
    assert!(doc.images().count() >= 2, "images: {}", doc.images().count());
    assert!(doc.textures().count() >= 2);
    let truck = gltf::Gltf::open(dir.join("CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb")).unwrap();
    assert_eq!(doc.meshes().count(), 1 + truck.meshes().count());
    let named = |n: &str| doc.nodes().find(|x| x.name() == Some(n)).unwrap();
    for n in ["box", "truck", "truck2"] {
        assert!(named(n).children().count() > 0, "{n} has its model's nodes as children");
    }
    let mesh_of = |n: &str| -> Vec<usize> {
        let mut v = Vec::new();
        let mut stack: Vec<gltf::Node> = named(n).children().collect();
        while let Some(x) = stack.pop() {
            v.extend(x.mesh().map(|m| m.index()));
            stack.extend(x.children());
        }
        v.sort();
        v
    };
    assert_eq!(mesh_of("truck"), mesh_of("truck2"));
    // Base colour texture reference survives.
    let textured = doc.materials().any(|m| m.pbr_metallic_roughness().base_color_texture().is_some());
    assert!(textured);
}

mod properties {
    use super::*;
    use kinema_anim::{
        CameraSpec, KeySpec, LightSpec, ModelSource, ObjectSpec, Orientation, PathSpec, Playback, SceneSpec,
        Shape, Timing,
    };
    use proptest::prelude::*;

    fn scene_strategy() -> impl Strategy<Value = SceneSpec> {
        let key = (0.2f64..2.0, -10.0f64..10.0, -3.0f64..3.0, -10.0f64..10.0);
        let object = (
            prop::collection::vec(key, 3..8),
            any::<bool>(),
            0usize..4,
            any::<bool>(),
            -1.5f64..1.5,
            0usize..3,
        );
        prop::collection::vec(object, 1..4).prop_map(|objects| SceneSpec {
            camera: CameraSpec::default(),
            light: LightSpec::default(),
            objects: objects
                .into_iter()
                .enumerate()
                .map(|(i, (keys, closed, timing, fixed, offset, rides))| {
                    let mut t = 0.0;
                    let mut keys: Vec<KeySpec> = keys
                        .into_iter()
                        .map(|(dt, x, y, z)| {
                            t += dt;
                            KeySpec { time: t, position: DVec3::new(x, y, z) }
                        })
                        .collect();
                    if closed {
                        let first = keys[0].position;
                        keys.push(KeySpec { time: t + 1.0, position: first });
                    }
                    ObjectSpec {
                        name: format!("o{i}"),
                        model: ModelSource::Builtin(Shape::Arrow),
                        scale: 1.0,
                        color: None,
                        path: PathSpec { keys, closed },
                        timing: [Timing::Keyed, Timing::KeyedLinear, Timing::ConstantSpeed, Timing::EaseSine]
                            [timing]
                            .clone(),
                        orientation: if fixed {
                            Orientation::Fixed(DQuat::from_rotation_y(0.7))
                        } else {
                            Orientation::default()
                        },
                        playback: Playback { offset, ..Playback::default() },
                        copies: None,
                        clip: None,
                        events: Vec::new(),
                        // Some ride on an earlier object (so never in a cycle).
                        parent: (rides < i).then(|| format!("o{rides}")),
                        scale_keys: Vec::new(),
                        roll_keys: Vec::new(),
                    }
                })
                .collect(),
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// sample(export(scene)) == sample(scene) within the export's tolerance (exactly, to
        /// f32 rounding, where the translation is exact), with unit rotations throughout.
        #[test]
        fn export_round_trips(spec in scene_strategy()) {
            let mut scene = Scene::build(&spec, "prop.ron", Path::new(".")).unwrap();
            round_trip(&mut scene, &ExportOptions::default(), 120);
        }
    }
}
