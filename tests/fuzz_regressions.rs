//! Every input the fuzzers (fuzz/, `cargo fuzz`) ever crashed on, replayed through the same
//! checks as the fuzz targets: each must now give a result or an error, never a panic.

use std::path::{Path, PathBuf};

fn inputs(kind: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions").join(kind);
    let mut v: Vec<PathBuf> =
        std::fs::read_dir(&dir).map_or(Vec::new(), |d| d.map(|e| e.unwrap().path()).collect());
    v.sort();
    v
}

#[test]
fn point_parser_regressions() {
    use kinema::points::{Format, parse_points};
    for f in inputs("points") {
        let bytes = std::fs::read(&f).unwrap();
        let Ok(text) = std::str::from_utf8(&bytes) else { continue };
        for format in [Format::Csv, Format::Json, Format::Ron] {
            let r = std::panic::catch_unwind(|| parse_points(text, format, "fuzz").map(|s| s.points.len()));
            assert!(r.is_ok(), "{} ({format:?}) panics", f.display());
        }
    }
}

#[test]
fn scene_regressions() {
    use kinema::anim::{Pose, Scene, parse_scene};
    for f in inputs("scene") {
        let bytes = std::fs::read(&f).unwrap();
        let Ok(text) = std::str::from_utf8(&bytes) else { continue };
        let r = std::panic::catch_unwind(|| {
            let Ok(spec) = parse_scene(text, "fuzz.ron") else { return };
            let Ok(mut scene) = Scene::build(&spec, "fuzz.ron", Path::new("/nonexistent")) else { return };
            let mut poses = vec![Pose::default(); scene.objects.len()];
            for t in [-1.0, 0.0, 0.37, 5.0, 1e7] {
                scene.poses(t, &mut poses);
                assert!(
                    poses
                        .iter()
                        .all(|p| p.translation.is_finite() && (p.rotation.length() - 1.0).abs() < 1e-6)
                );
            }
        });
        assert!(r.is_ok(), "{} panics", f.display());
    }
}

#[test]
fn gltf_regressions() {
    use kinema::gltf::{AnimationSet, NodePose, parse_gltf};
    for f in inputs("gltf") {
        let bytes = std::fs::read(&f).unwrap();
        let r = std::panic::catch_unwind(|| {
            let Ok(file) = parse_gltf(&bytes, "fuzz.glb", Path::new("/nonexistent")) else { return };
            let Ok(set) = AnimationSet::from_gltf(&file) else { return };
            let mut poses = vec![NodePose::default(); set.rest.len()];
            let all: Vec<usize> = (0..set.clips.len()).collect();
            for t in [-1.0, 0.0, 0.5, 3.3, 1e9] {
                set.sample_into(&all, t, &mut poses);
                assert!(poses.iter().all(|p| p.translation.is_finite() && p.scale.is_finite()));
            }
            if let Ok(skeleton) = kinema::gltf::Skeleton::from_gltf(&file) {
                let mut world = vec![glam::Mat4::IDENTITY; poses.len()];
                skeleton.world_matrices(&poses, &mut world);
                for s in 0..skeleton.skins.len() {
                    let mut m = vec![kinema::gltf::JointMatrix::IDENTITY; skeleton.skins[s].joints.len()];
                    skeleton.skinning_matrices(s, &world, &mut m);
                }
            }
            // Characters, as the fuzz target evaluates them.
            if let Ok(rig) = kinema::gltf::Rig::from_gltf(&file) {
                let n = rig.animations.clips.len();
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
        });
        assert!(r.is_ok(), "{} panics", f.display());
    }
}
