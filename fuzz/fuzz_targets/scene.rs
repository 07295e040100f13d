//! Scene files: any text. Parse and validate; a valid scene must evaluate to finite,
//! unit-rotation poses at any time.
#![no_main]

use kinema_anim::{Pose, Scene, parse_scene};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(spec) = parse_scene(text, "fuzz.ron") else { return };
    // Keep huge swarms out of the fuzzer's memory budget; they are valid, just slow.
    if spec.objects.iter().map(|o| o.copies.as_ref().map_or(1, |c| c.count as usize)).sum::<usize>() > 2000 {
        return;
    }
    let Ok(mut scene) = Scene::build(&spec, "fuzz.ron", std::path::Path::new("/nonexistent")) else { return };
    let mut poses = vec![Pose::default(); scene.objects.len()];
    for t in [-1.0, 0.0, 0.37, 5.0, 1e7] {
        scene.poses(t, &mut poses);
        for p in &poses {
            assert!(p.translation.is_finite(), "{p:?}");
            assert!((p.rotation.length() - 1.0).abs() < 1e-6, "{p:?}");
        }
        let c = scene.camera(t);
        assert!(c.eye.is_finite() && c.target.is_finite());
    }
});
