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
