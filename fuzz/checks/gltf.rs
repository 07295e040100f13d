//! What the `gltf` fuzz target checks of any input, shared with its regression replay
//! (`tests/fuzz_regressions.rs`): load, read every animation, sample it, build the skeleton,
//! evaluate characters playing its clips. Nothing may panic; sampled values must be finite.

use kinema::gltf::{AnimationSet, JointMatrix, NodePose, Rig, Skeleton, parse_gltf};

/// Runs every check on `data` (a `.gltf` or `.glb` file's bytes); panics where one fails.
pub fn check(data: &[u8]) {
    let Ok(file) = parse_gltf(data, "fuzz.glb", std::path::Path::new("/nonexistent")) else { return };
    let Ok(set) = AnimationSet::from_gltf(&file) else { return };
    let mut poses = vec![NodePose::default(); set.rest.len()];
    let all: Vec<usize> = (0..set.clips.len()).collect();
    for t in [-1.0, 0.0, 0.5, 1.0, 3.3, 1e9] {
        set.sample_into(&all, t, &mut poses);
        for p in &poses {
            assert!(p.translation.is_finite() && p.scale.is_finite());
            assert!(p.weights.iter().all(|w| w.is_finite()));
        }
    }
    for acc in file.document().accessors() {
        let _ = file.read_floats(&acc);
    }
    // Skeletons: world and skinning matrices of the sampled poses.
    if let Ok(skeleton) = Skeleton::from_gltf(&file) {
        let mut world = vec![glam::Mat4::IDENTITY; poses.len()];
        skeleton.world_matrices(&poses, &mut world);
        for s in 0..skeleton.skins.len() {
            let mut m = vec![JointMatrix::IDENTITY; skeleton.skins[s].joints.len()];
            skeleton.skinning_matrices(s, &world, &mut m);
        }
    }
    // Characters four to a quad: every clip (up to eight), each blended with the next, every
    // other one in place, forward, back and past the end.
    if let Ok(rig) = Rig::from_gltf(&file) {
        let n = rig.animations().clips.len();
        let mut chars: Vec<_> = (0..n.min(8))
            .map(|c| {
                let mut ch = rig.character(c, 0.0);
                ch.in_place = c % 2 == 1;
                let mut layer = rig.blend_layer((c + 1) % n, 0.3);
                layer.weight = 0.5;
                ch.blend = Some(layer);
                ch
            })
            .collect();
        for t in [0.0, 0.4, 0.2, 5.0] {
            for ch in &mut chars {
                ch.time = t;
            }
            rig.evaluate_all(&mut chars);
        }
    }
}
