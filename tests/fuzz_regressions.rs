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

#[path = "../fuzz/checks/gltf.rs"]
mod gltf_checks;

#[test]
fn gltf_regressions() {
    for f in inputs("gltf") {
        let bytes = std::fs::read(&f).unwrap();
        let r = std::panic::catch_unwind(|| gltf_checks::check(&bytes));
        assert!(r.is_ok(), "{} panics", f.display());
    }
}
