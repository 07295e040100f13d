//! Characters in the export: skins, morph targets and clips as played come along, the clip
//! copied exactly where one clip plays at a constant rate and fitted within tolerance where
//! rate matching or a blend warps it. (three.js replays the Fox's export in the workspace's
//! `tests/threejs.rs`.)
#![cfg(feature = "export")]

use std::path::Path;

use kinema_anim::{Scene, parse_scene};
use kinema_curve::rotation::angle_between;
use kinema_gltf::{
    AnimationSet, ClipBinding, ExportOptions, Property, Rig, Skeleton, export_scene, parse_gltf, read_gltf,
};

use kinema_testkit::khronos as data;

const FOX: &str = "Fox/glTF-Binary/Fox.glb";

fn scene_with(model: &Path, scale: f64, clip: &str, timing: &str) -> Scene {
    let ron = format!(
        r#"(objects: [(name: "obj", model: File("{}"), scale: {scale}, timing: {timing},
            path: (closed: true, keys: [(time: 0, position: (0, 0, 0)), (time: 2, position: (4, 0, 1)),
                (time: 3, position: (6, 0, -2)), (time: 5.5, position: (1, 0, -3)), (time: 7, position: (0, 0, 0))]),
            clip: {clip})])"#,
        model.display()
    );
    Scene::build(&parse_scene(&ron, "t.ron").unwrap(), "t.ron", Path::new("."))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The exported file's animation set, skeleton and the index of each of its nodes named
/// like node `n` of the model.
fn reload(glb: &[u8]) -> (AnimationSet, Skeleton) {
    let g = parse_gltf(glb, "export.glb", Path::new("")).unwrap_or_else(|e| panic!("{e}"));
    (AnimationSet::from_gltf(&g).unwrap(), Skeleton::from_gltf(&g).unwrap())
}

#[test]
fn every_interpolation_of_a_fixed_rate_clip_is_copied_exactly() {
    let model = data("InterpolationTest/glTF-Binary/InterpolationTest.glb");
    let source = AnimationSet::from_gltf(&read_gltf(&model).unwrap()).unwrap();
    for clip in &source.clips {
        let rate = 1.3;
        let scene =
            scene_with(&model, 1.0, &format!(r#"(name: "{}", rate: Fixed({rate}))"#, clip.name), "Keyed");
        let exported = export_scene(&scene, &ExportOptions::default()).unwrap();
        let report = &exported.report.characters[0];
        assert!(report.exact, "{}: {report:?}", clip.name);
        let (set, _) = reload(&exported.glb());
        let (start, d) = (clip.start() as f64, (clip.end() - clip.start()) as f64);
        for ch in clip.channels() {
            let name = &source.node_names[ch.node()];
            let node = set.node_names.iter().position(|n| n == name).unwrap();
            let out = set.clips[0]
                .channels()
                .iter()
                .find(|c| c.node() == node && c.property() == ch.property())
                .unwrap();
            assert_eq!(out.interpolation(), ch.interpolation(), "{}", clip.name);
            // Key times map to wall w = k d / r + (t - start) / r; keep clear of them (f32
            // rounding moves a step by an ulp) and compare in between.
            let keys: Vec<f64> = ch.times().iter().map(|&t| (t as f64 - start) / rate).collect();
            let duration = exported.report.duration;
            let (mut a, mut b) = (vec![0.0f32; ch.width()], vec![0.0f32; ch.width()]);
            for k in 0..997 {
                let w = duration * (k as f64 + 0.5) / 997.0;
                let local = (w * rate / d).fract() * d / rate;
                if keys.iter().any(|&x| (x - local).abs() < 1e-4) {
                    continue;
                }
                out.sample(w, &mut a);
                ch.sample(start + (w * rate / d).fract() * d, &mut b);
                for (x, y) in a.iter().zip(&b) {
                    assert!(
                        (x - y).abs() <= 2e-5 * (1.0 + y.abs()),
                        "{} node {name} at {w}: {a:?} vs {b:?}",
                        clip.name
                    );
                }
            }
        }
    }
}

#[test]
fn a_stride_matched_fox_exports_skins_and_its_played_clip() {
    let fox = data(FOX);
    let scene = scene_with(&fox, 0.02, r#"(name: "Walk", rate: MatchSpeed(stride: 2.3))"#, "Keyed");
    let exported = export_scene(&scene, &ExportOptions::default()).unwrap();
    let report = exported.report.clone();
    let ch = &report.characters[0];
    eprintln!("{ch:?}");
    assert!(!ch.exact && ch.keys > 0);
    assert!(ch.max_angle_deg <= report.angle_deg, "{ch:?}");
    assert!(ch.max_distance <= report.tolerance, "{ch:?}");
    let (set, skeleton) = reload(&exported.glb());
    // The skin came along: 24 joints, the mesh skinned.
    assert_eq!(skeleton.skins.len(), 1);
    assert_eq!(skeleton.skins[0].joints.len(), 24);
    assert!(skeleton.node_skin.iter().any(Option::is_some));
    // Every joint's exported rotation follows the played clip within the angle.
    let rig = Rig::from_gltf(&read_gltf(&fox).unwrap()).unwrap();
    let binding = ClipBinding::bind(&rig, scene.objects[0].clip.as_ref().unwrap(), &scene, 0).unwrap();
    let mut c = binding.character(&rig);
    let mut exported_pose = set.rest.clone();
    let mut worst = 0.0f64;
    for k in 0..400 {
        let w = report.duration * (k as f64 + 0.37) / 400.0;
        binding.set(&scene, w, &mut c);
        rig.evaluate(&mut c);
        set.sample_into(&[0], w, &mut exported_pose);
        for &j in &rig.skeleton().skins[0].joints {
            let name = &rig.animations().node_names[j as usize];
            let node = set.node_names.iter().position(|n| n == name).unwrap();
            let a = angle_between(
                exported_pose[node].rotation.as_dquat(),
                c.local().unwrap()[j as usize].rotation.as_dquat(),
            );
            worst = worst.max(a.to_degrees());
        }
    }
    eprintln!("worst joint rotation error {worst:.4}° (tolerance {}°)", report.angle_deg);
    assert!(worst <= 1.5 * report.angle_deg, "{worst}");
}

#[test]
fn morph_targets_and_their_weights_come_along() {
    let cube = data("AnimatedMorphCube/glTF-Binary/AnimatedMorphCube.glb");
    let source = AnimationSet::from_gltf(&read_gltf(&cube).unwrap()).unwrap();
    let scene = scene_with(&cube, 1.0, r#"(name: "0", rate: Fixed(0.5))"#, "Keyed");
    let exported = export_scene(&scene, &ExportOptions::default()).unwrap();
    let glb = exported.glb();
    let g = parse_gltf(&glb, "export.glb", Path::new("")).unwrap();
    let mesh = g.document().meshes().find(|m| m.primitives().any(|p| p.morph_targets().count() > 0)).unwrap();
    assert_eq!(mesh.primitives().next().unwrap().morph_targets().count(), 2);
    let set = AnimationSet::from_gltf(&g).unwrap();
    let w = set.clips[0].channels().iter().find(|c| c.property() == Property::Weights).unwrap();
    let src = source.clips[0].channels().iter().find(|c| c.property() == Property::Weights).unwrap();
    let (mut a, mut b) = ([0.0f32; 2], [0.0f32; 2]);
    let d = (source.clips[0].end() - source.clips[0].start()) as f64;
    for k in 0..100 {
        let t = exported.report.duration * (k as f64 + 0.5) / 100.0;
        w.sample(t, &mut a);
        src.sample(source.clips[0].start() as f64 + (t * 0.5 / d).fract() * d, &mut b);
        assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-5), "at {t}: {a:?} vs {b:?}");
    }
}

#[test]
fn a_speed_blend_crossfades_in_step_and_exports_within_tolerance() {
    let fox = data(FOX);
    let clip = r#"(blend: [("Walk", 2.5), ("Run", 6.0)], rate: MatchSpeed())"#;
    let scene = scene_with(&fox, 0.02, clip, "Keyed");
    let rig = Rig::from_gltf(&read_gltf(&fox).unwrap()).unwrap();
    let binding = ClipBinding::bind(&rig, scene.objects[0].clip.as_ref().unwrap(), &scene, 0).unwrap();
    let mut c = binding.character(&rig);
    // Both clips at one phase: each layer's clip time is the same fraction of its duration.
    let mut mixed = 0;
    for k in 0..200 {
        let w = k as f64 * 0.0275;
        binding.set(&scene, w, &mut c);
        let layer = c.blend.as_ref().unwrap();
        if layer.weight > 0.0 && layer.weight < 1.0 {
            mixed += 1;
            let frac = |clip: usize, t: f64| {
                let cl = &rig.animations().clips[clip];
                (t - cl.start() as f64) / (cl.end() - cl.start()) as f64
            };
            assert!((frac(c.clip, c.time) - frac(layer.clip, layer.time)).abs() < 1e-9);
        }
    }
    assert!(mixed > 10, "the path's speeds should cross the blend ({mixed} mixed frames)");
    // The closed path's period (7 s) holds a whole number of cycles: the loop is seamless.
    let gain = binding.phase(&scene, 7.0) - binding.phase(&scene, 0.0);
    assert!((gain - gain.round()).abs() < 1e-9 && gain >= 1.0, "{gain} cycles a period");
    let exported = export_scene(&scene, &ExportOptions::default()).unwrap();
    let ch = &exported.report.characters[0];
    eprintln!("blend export: {ch:?}");
    assert!(ch.max_angle_deg <= exported.report.angle_deg, "{ch:?}");
}

#[test]
fn a_skin_whose_joints_are_outside_the_scene_is_a_located_export_error() {
    let dir = std::env::temp_dir().join(format!("kinema-skin-out-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("outside.gltf");
    std::fs::write(
        &model,
        r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
            "nodes": [{"name": "skinned", "skin": 0}, {"name": "elsewhere"}], "skins": [{"joints": [1]}]}"#,
    )
    .unwrap();
    let ron = format!(
        r#"(objects: [(name: "obj", model: File("{}"), path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))]))])"#,
        model.display()
    );
    let scene = Scene::build(&parse_scene(&ron, "t.ron").unwrap(), "t.ron", Path::new(".")).unwrap();
    let e = export_scene(&scene, &ExportOptions::default()).unwrap_err().to_string();
    assert!(
        e.contains("outside.gltf")
            && e.contains("skins[0].joints[0]")
            && e.contains("not in the default scene"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
