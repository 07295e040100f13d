use super::*;
use glam::Vec3;
use std::path::Path;

/// The rig of a test model under `assets/models/khronos`.
fn model(relative: &str) -> Rig {
    let path = kinema_testkit::khronos(relative);
    Rig::from_gltf(&crate::read_gltf(&path).unwrap_or_else(|e| panic!("{e}"))).unwrap()
}

/// Models whose clips share one timeline (Fox), have a timeline per channel or several
/// (CesiumMan, RiggedFigure, RecursiveSkeletons), step and cubic-spline channels
/// (InterpolationTest) and morph weights (AnimatedMorphCube).
const MODELS: [&str; 6] = [
    "Fox/glTF-Binary/Fox.glb",
    "CesiumMan/glTF-Binary/CesiumMan.glb",
    "RiggedFigure/glTF-Binary/RiggedFigure.glb",
    "RecursiveSkeletons/glTF-Binary/RecursiveSkeletons.glb",
    "InterpolationTest/glTF-Binary/InterpolationTest.glb",
    "AnimatedMorphCube/glTF-Binary/AnimatedMorphCube.glb",
];

#[test]
fn compiled_evaluation_matches_the_plain_sampler() {
    for m in MODELS {
        compiled_matches_plain(&model(m));
    }
    // Both copies of the quad passes are among them: the Fox never scales, one of
    // InterpolationTest's cubes animates its scale.
    let (fox, scaled) = (model(MODELS[0]), model(MODELS[4]));
    assert!(fox.unit_scale && !scaled.unit_scale);
}

fn compiled_matches_plain(rig: &Rig) {
    // One character switching clips: nothing of the previous clip may stay in its pose.
    let mut c = rig.character(0, 0.0);
    for clip in 0..rig.animations.clips.len() {
        c.clip = clip;
        let mut poses = rig.animations.rest.clone();
        let mut world = vec![Mat4::IDENTITY; poses.len()];
        let mut skin = vec![JointMatrix::IDENTITY; rig.joint_count()];
        // Forward by 1/60 s, a jump back, and forward again through the loop's wrap.
        let steps =
            (0..200).map(|k| k as f64 / 60.0).chain([0.5, 0.1]).chain((0..50).map(|k| 7.0 + k as f64 * 0.05));
        for t in steps {
            c.time = t;
            rig.evaluate(&mut c);
            let clip_t = c.playback.clip_time(
                t,
                rig.animations.clips[clip].start() as f64,
                rig.animations.clips[clip].end() as f64,
            );
            rig.animations.sample_into(&[clip], clip_t, &mut poses);
            rig.skeleton.world_matrices(&poses, &mut world);
            for s in 0..rig.skeleton.skins.len() {
                rig.skeleton.skinning_matrices(s, &world, &mut skin[rig.skin_range(s)]);
            }
            // The compiled f32 sampler against the f64 reference: rotations within 2e-6 rad
            // (1e-5 of the specification's slerp is the bound), translations to f32 rounding.
            for (a, b) in c.local.iter().zip(&poses) {
                let unit = |q: glam::Quat| q.as_dquat().normalize();
                let angle = kinema_curve::rotation::angle_between(unit(a.rotation), unit(b.rotation));
                assert!(angle < 2e-6, "clip {clip} at {t}: {angle} rad");
                assert!((a.translation - b.translation).length() <= 2e-6 * (1.0 + b.translation.length()));
                assert!((a.scale - b.scale).length() <= 2e-6 * b.scale.length());
                assert_eq!(a.weights, b.weights);
            }
            for (a, b) in c.skinning.iter().zip(&skin) {
                let d =
                    (a.to_mat4() - b.to_mat4()).to_cols_array().iter().fold(0.0f32, |m, x| m.max(x.abs()));
                // A rotation off by 2e-6 rad moves a point as far as the model is big.
                let size = world.iter().map(|m| m.w_axis.truncate().length()).fold(1.0, f32::max);
                assert!(d <= 4e-6 * size, "clip {clip} at {t}: {d} (model size {size})");
            }
        }
    }
}

#[test]
fn each_lane_is_its_own_character() {
    // Seven characters, each with its own clip, time and playback, one blending, two not
    // storing world matrices and one not storing local poses: evaluated together (in
    // quads by clip), each gets exactly the bits it gets evaluated alone, and those
    // without world matrices or local poses the skinning matrices of those with.
    for m in MODELS {
        let rig = model(m);
        let clips = rig.animations.clips.len();
        let mut together: Vec<CharacterState> = (0..7)
            .map(|k| {
                let mut c = rig.character(k % clips, 0.37 * k as f64);
                c.in_place = k % 2 == 1;
                if k == 5 {
                    let mut layer = rig.blend_layer((k + 1) % clips, 0.2);
                    layer.weight = 0.4;
                    c.blend = Some(layer);
                }
                c
            })
            .collect();
        let mut with_world = together.clone();
        for k in [2, 6] {
            together[k].world = Vec::new();
        }
        together[3].local = Vec::new();
        let mut alone = together.clone();
        // Skinning matrices written into one flat buffer instead of each character's.
        let mut into = together.clone();
        for c in &mut into {
            c.skinning = Vec::new();
        }
        let joints = rig.joint_count();
        let mut flat = vec![JointMatrix::IDENTITY; into.len() * joints];
        for frame in 0..3 {
            for ((a, b), c) in together.iter_mut().zip(&mut alone).zip(&mut with_world) {
                a.time += 0.05 * frame as f64;
                (b.time, c.time) = (a.time, a.time);
            }
            for (c, a) in into.iter_mut().zip(&together) {
                c.time = a.time;
            }
            rig.evaluate_all(&mut together);
            rig.evaluate_all(&mut with_world);
            rig.evaluate_each_into(into.iter_mut(), &mut flat);
            for (k, a) in together.iter().enumerate() {
                assert_eq!(&flat[k * joints..(k + 1) * joints], &a.skinning[..], "{m}: character {k}");
                assert!(into[k].skinning.is_empty() && into[k].local == a.local);
            }
            for b in &mut alone {
                rig.evaluate(b);
            }
            assert!(together[3].local.is_empty());
            for (k, (a, b)) in together.iter().zip(&alone).enumerate() {
                assert_eq!(a.local, b.local, "{m}: character {k}");
                if k != 3 {
                    assert_eq!(a.local, with_world[k].local, "{m}: character {k}");
                }
                assert_eq!((&a.world, &a.skinning), (&b.world, &b.skinning), "{m}: character {k}");
                assert_eq!(a.skinning, with_world[k].skinning, "{m}: character {k}");
            }
            assert!(together[2].world.is_empty() && together[6].world.is_empty());
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[test]
fn eight_lanes_give_the_bits_of_four() {
    // The AVX passes (eight characters a group) against the SSE ones (four): the same
    // crowd over a few frames, with blends, in place or not, buffers kept or not, and
    // groups left partly empty (19 characters).
    for m in MODELS {
        let rig = model(m);
        let clips = rig.animations.clips.len();
        let mut four: Vec<CharacterState> = (0..19)
            .map(|k| {
                let mut c = rig.character(k % clips, 0.29 * k as f64);
                c.in_place = k % 3 == 1;
                if k % 5 == 2 {
                    let mut layer = rig.blend_layer((k + 1) % clips, 0.1 * k as f64);
                    layer.weight = 0.15 * (k % 7) as f32;
                    c.blend = Some(layer);
                }
                if k % 4 == 3 {
                    c.world = Vec::new();
                }
                if k % 6 == 5 {
                    c.local = Vec::new();
                }
                c
            })
            .collect();
        let mut eight = four.clone();
        let joints = rig.joint_count();
        let (mut flat4, mut flat8) =
            (vec![JointMatrix::IDENTITY; 19 * joints], vec![JointMatrix::IDENTITY; 19 * joints]);
        for frame in 0..4 {
            for c in four.iter_mut().chain(&mut eight) {
                c.time += 0.07 * frame as f64;
            }
            rig.evaluate_as::<glam::Vec4>(four.iter_mut(), None);
            rig.evaluate_as::<glam::Vec4>(four.iter_mut(), Some(&mut flat4));
            let eights = |(rig, eight, flat8): (&Rig, &mut Vec<CharacterState>, &mut Vec<JointMatrix>)| {
                rig.evaluate_as::<crate::avx::F32x8>(eight.iter_mut(), None);
                rig.evaluate_as::<crate::avx::F32x8>(eight.iter_mut(), Some(flat8));
                true
            };
            if !crate::avx::dispatch((&rig, &mut eight, &mut flat8), eights, |_| false) {
                eprintln!("no AVX on this processor: the four-lane passes alone run");
                return;
            }
            assert_eq!(flat4, flat8, "{m}: frame {frame}");
            for (k, (a, b)) in four.iter().zip(&eight).enumerate() {
                assert_eq!(
                    (&a.local, &a.world, &a.skinning),
                    (&b.local, &b.world, &b.skinning),
                    "{m}: character {k}"
                );
            }
        }
    }
}

#[test]
fn more_clip_pairs_than_open_quads() {
    // Fox's three clips, alone and each blended with each: twelve pairs, more than the
    // four quads filling at once, interleaved; evaluated together, every character as alone.
    let rig = model(MODELS[0]);
    let mut together: Vec<CharacterState> = (0..40)
        .map(|k| {
            let mut c = rig.character(k % 3, 0.1 * k as f64);
            if k % 4 != 0 {
                let mut layer = rig.blend_layer((k / 3) % 3, 0.05 * k as f64);
                layer.weight = 0.3;
                c.blend = Some(layer);
            }
            c
        })
        .collect();
    let mut alone = together.clone();
    rig.evaluate_all(&mut together);
    for (k, (a, b)) in together.iter().zip(&mut alone).enumerate() {
        rig.evaluate(b);
        assert_eq!((&a.local, &a.skinning), (&b.local, &b.skinning), "character {k}");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
    /// Any crowd (clips, blends of any weight, in place or not, any times, buffers kept or
    /// not, in any order), evaluated together over a few frames: every character gets the
    /// bits it gets evaluated alone.
    #[test]
    fn any_crowd_evaluates_as_each_character_alone(
        crowd in proptest::collection::vec(
            (0usize..3, proptest::option::of((0usize..3, -0.5f32..1.5)), proptest::bool::ANY,
             -2.0f64..10.0, proptest::bool::ANY, proptest::bool::ANY),
            1..24,
        ),
        step in -0.3f64..0.3,
    ) {
        let rig = model(MODELS[0]);
        let mut together: Vec<CharacterState> = crowd
            .iter()
            .map(|&(clip, blend, in_place, time, world, local)| {
                let mut c = rig.character(clip, time);
                c.in_place = in_place;
                c.blend = blend.map(|(b, w)| {
                    let mut layer = rig.blend_layer(b, time * 0.7);
                    layer.weight = w;
                    layer
                });
                if !world {
                    c.world = Vec::new();
                }
                if !local {
                    c.local = Vec::new();
                }
                c
            })
            .collect();
        let mut alone = together.clone();
        for _ in 0..3 {
            for c in together.iter_mut().chain(&mut alone) {
                c.time += step;
                if let Some(b) = &mut c.blend {
                    b.time += step;
                }
            }
            rig.evaluate_all(&mut together);
            for c in &mut alone {
                rig.evaluate(c);
            }
            for (k, (a, b)) in together.iter().zip(&alone).enumerate() {
                proptest::prop_assert_eq!(&a.skinning, &b.skinning, "character {}", k);
                proptest::prop_assert_eq!(&a.world, &b.world, "character {}", k);
                proptest::prop_assert_eq!(&a.local, &b.local, "character {}", k);
                proptest::prop_assert!(a.skinning.iter().all(|m| m.rows.iter().all(|r| r.is_finite())));
            }
        }
    }
}

#[test]
fn an_evaluation_inside_the_characters_iterator_gets_its_own_scratch() {
    let rig = model(MODELS[0]);
    let mut outer: Vec<CharacterState> = (0..5).map(|k| rig.character(0, 0.1 * k as f64)).collect();
    let mut inner = rig.character(1, 0.3);
    let mut alone = outer.clone();
    rig.evaluate_all(&mut alone);
    rig.evaluate_each(outer.iter_mut().inspect(|_| rig.evaluate(&mut inner)));
    for (a, b) in outer.iter().zip(&alone) {
        assert_eq!(a.skinning, b.skinning);
    }
    let mut fresh = rig.character(1, 0.3);
    rig.evaluate(&mut fresh);
    assert_eq!(inner.skinning, fresh.skinning);
}

/// A two-node file whose root `hips` moves 2 forward (+Z) and 0.2 up over its one-second
/// clip.
fn walking_hips() -> Rig {
    use base64::Engine as _;
    let mut bin = Vec::new();
    for f in [0.0f32, 1.0, 0.0, 1.0, 0.0, 0.0, 1.2, 2.0] {
        bin.extend_from_slice(&f.to_le_bytes());
    }
    let uri = base64::engine::general_purpose::STANDARD.encode(&bin);
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
        "nodes": [{{"name": "hips", "children": [1]}}, {{"name": "foot", "translation": [0, -1, 0]}}],
        "buffers": [{{"byteLength": 32, "uri": "data:application/octet-stream;base64,{uri}"}}],
        "bufferViews": [{{"buffer": 0, "byteLength": 8}}, {{"buffer": 0, "byteOffset": 8, "byteLength": 24}}],
        "accessors": [
            {{"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]}},
            {{"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"}}],
        "animations": [{{"name": "Walk", "samplers": [{{"input": 0, "output": 1}}],
            "channels": [{{"sampler": 0, "target": {{"node": 0, "path": "translation"}}}}]}}]}}"#
    );
    let g = crate::parse_gltf(json.as_bytes(), "hips.gltf", Path::new("")).unwrap();
    Rig::from_gltf(&g).unwrap()
}

#[test]
fn in_place_removes_the_roots_progression_and_keeps_its_bob() {
    let rig = walking_hips();
    let rm = rig.root_motion(0).unwrap();
    assert_eq!((rm.node, rm.per_cycle), (0, Vec3::new(0.0, 0.0, 2.0)));
    assert!((rig.root_stride(0) - 2.0).abs() < 1e-6);
    let mut c = rig.character(0, 0.5);
    c.playback.mode = LoopMode::Once;
    rig.evaluate(&mut c);
    assert!((c.local[0].translation - Vec3::new(0.0, 1.1, 1.0)).length() < 1e-6);
    c.in_place = true;
    for t in [0.0, 0.25, 0.5, 1.0] {
        c.time = t;
        rig.evaluate(&mut c);
        let want = Vec3::new(0.0, 1.0 + 0.2 * t as f32, 0.0);
        assert!((c.local[0].translation - want).length() < 1e-6, "at {t}: {}", c.local[0].translation);
    }
}

#[test]
fn a_blend_layer_mixes_the_two_poses() {
    let rig = walking_hips();
    let mut c = rig.character(0, 0.0);
    c.playback.mode = LoopMode::Once;
    let mut layer = rig.blend_layer(0, 1.0);
    layer.weight = 0.25;
    c.blend = Some(layer);
    rig.evaluate(&mut c);
    // A quarter of the way from the pose at 0 to the pose at 1.
    assert!((c.local[0].translation - Vec3::new(0.0, 1.05, 0.5)).length() < 1e-6);
    // Weight 0: the character's own clip alone, from rest again (no trace of the mix).
    c.blend.as_mut().unwrap().weight = 0.0;
    rig.evaluate(&mut c);
    assert!((c.local[0].translation - Vec3::new(0.0, 1.0, 0.0)).length() < 1e-6);
}
