//! The per-frame hot paths allocate nothing once warm: a frame of paper planes (follow +
//! banking, every overlay drawn), a frame of Foxes walking and running along a path (speed
//! blend, stride matching, joint matrices), the Foxes' rig on its own, and the animator.
//!
//! Allocations are counted on this thread by `allocation-counter` (its allocator wraps the
//! system one in this test binary only), so the single-threaded paths are the ones measured:
//! the scenes stay under the size where `build_frame` goes to rayon.

#[allow(dead_code)] // (the headless renderer is not needed here)
mod common;

use std::path::Path;

use glam::Affine3A;
use kinema_anim::{Scene, parse_scene};
use kinema_gltf::{Rig, read_gltf};
use kinema_viewer::content::SceneContent;
use kinema_viewer::{Content, FrameData, Overlays};

const ALL: Overlays =
    Overlays { curve: true, keys: true, control: true, frames: true, speed: true, grid: true };

fn scene(text: &str) -> Scene {
    let spec = parse_scene(text, "test").unwrap();
    Scene::build(&spec, "test", Path::new(".")).unwrap()
}

fn content(scene: Scene) -> Content {
    Content::Scene(Box::new(SceneContent::new(scene, Path::new("test")).unwrap()))
}

const PLANES: &str = r#"(objects: [(
    name: "p", model: Builtin(PaperPlane), scale: 0.5,
    path: (closed: true, keys: [
        (time: 0, position: (12, 3, 0)), (time: 2, position: (6, 5, 9)), (time: 4, position: (-6, 3, 9)),
        (time: 6, position: (-12, 1, 0)), (time: 8, position: (-6, 3, -9)), (time: 10, position: (6, 1, -9)),
        (time: 12, position: (12, 3, 0))]),
    timing: ConstantSpeed, orientation: Follow(bank: (max_deg: 35)),
    copies: (count: 500, time_step: 0.01, spread: (2.5, 1.5, 2.5)),
)])"#;

/// Allocations made by `frames` calls of `step` after `warm` calls (which may grow buffers).
fn allocations_after_warm_up(warm: usize, frames: usize, mut step: impl FnMut(usize)) -> u64 {
    // The counter counts (so a zero below means something).
    let one = allocation_counter::measure(|| drop(std::hint::black_box(vec![0u8; 16])));
    assert_eq!(one.count_total, 1);
    for k in 0..warm {
        step(k);
    }
    allocation_counter::measure(|| {
        for k in warm..warm + frames {
            step(k);
        }
    })
    .count_total
}

#[test]
fn a_frame_of_planes_allocates_nothing() {
    let mut c = content(scene(PLANES));
    let mut frame = FrameData::default();
    // Playback forwards, then jumping back and around (cursors reset), every overlay on.
    let times = |k: usize| if k % 7 == 6 { 11.9 - k as f64 * 0.37 % 12.0 } else { k as f64 / 60.0 };
    let n = allocations_after_warm_up(3, 240, |k| c.build_frame(times(k), ALL, &mut frame));
    assert!(!frame.instances.is_empty() && !frame.lines.is_empty());
    assert_eq!(n, 0, "allocations in 240 frames of 500 planes");
    // The animator alone.
    let mut planes = scene(PLANES);
    let mut out = vec![Affine3A::IDENTITY; planes.animator.len()];
    let n = allocations_after_warm_up(1, 240, |k| planes.animator.evaluate(times(k), &mut out));
    assert_eq!(n, 0, "allocations in 240 animator frames");
}

#[test]
fn a_frame_of_foxes_allocates_nothing() {
    let Some(fox) = common::testdata("gltf-samples/Fox/glTF-Binary/Fox.glb") else { return };
    let text = format!(
        r#"(objects: [(
            name: "fox", model: File("{}"), scale: 0.02, timing: Keyed, orientation: Follow(),
            path: (closed: true, keys: [
                (time: 0, position: (-4, 0, 1.5)), (time: 2.2, position: (0, 0, 2.5)), (time: 3.6, position: (4, 0, 1.5)),
                (time: 4.4, position: (4.5, 0, -1.5)), (time: 5.2, position: (0, 0, -2.5)), (time: 6.6, position: (-4.5, 0, -1.5)),
                (time: 8.4, position: (-4, 0, 1.5))]),
            clip: (blend: [("Walk", 3.25), ("Run", 5.2)], rate: MatchSpeed()),
            copies: (count: 100, time_step: 0.0084, spread: (3, 0, 3)),
        )])"#,
        fox.display()
    );
    let mut c = content(scene(&text));
    let mut frame = FrameData::default();
    let times = |k: usize| if k % 5 == 4 { 8.0 - k as f64 * 0.61 % 8.0 } else { k as f64 / 60.0 };
    let n = allocations_after_warm_up(3, 240, |k| c.build_frame(times(k), ALL, &mut frame));
    assert!(!frame.joints.is_empty());
    assert_eq!(n, 0, "allocations in 240 frames of 100 Foxes");
    // The rig alone: every Fox at its own time in one of the three clips.
    let rig = Rig::from_gltf(&read_gltf(&fox).unwrap()).unwrap();
    let mut chars: Vec<_> =
        (0..64).map(|k| rig.character(k % rig.animations.clips.len(), k as f64 * 0.618 % 3.0)).collect();
    let n = allocations_after_warm_up(1, 240, |_| {
        for ch in &mut chars {
            ch.time += 1.0 / 60.0;
        }
        rig.evaluate_all(&mut chars);
    });
    assert_eq!(n, 0, "allocations in 240 rig frames of 64 Foxes");
}
