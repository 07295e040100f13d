//! The per-frame hot paths allocate nothing once warm: a frame of paper planes (follow +
//! banking, every overlay drawn), a frame of Foxes walking and running along a path (speed
//! blend, stride matching, joint matrices), the Foxes' rig on its own, and the animator.
//!
//! Allocations are counted on this thread by `allocation-counter` (its allocator wraps the
//! system one in this test binary only), so the single-threaded paths are the ones measured:
//! the scenes stay under the size where `build_frame` goes to rayon.

#[allow(dead_code)] // (the headless renderer is not needed here)
mod common;

#[path = "common/crowds.rs"]
mod crowds;

use glam::Affine3A;
use kinema_gltf::{Rig, read_gltf};
use kinema_viewer::{FrameData, Overlays};

const ALL: Overlays =
    Overlays { curve: true, keys: true, control: true, frames: true, speed: true, grid: true };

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
    let text = crowds::planes(500, 0.01);
    let mut c = crowds::content(&text);
    let mut frame = FrameData::default();
    // Playback forwards, then jumping back and around (cursors reset), every overlay on.
    let times = |k: usize| if k % 7 == 6 { 11.9 - k as f64 * 0.37 % 12.0 } else { k as f64 / 60.0 };
    let n = allocations_after_warm_up(3, 240, |k| c.build_frame(times(k), ALL, &mut frame));
    assert!(!frame.instances.is_empty() && !frame.lines.is_empty());
    assert_eq!(n, 0, "allocations in 240 frames of 500 planes");
    // The animator alone.
    let planes = crowds::scene(&text);
    let mut playhead = kinema_anim::Playhead::new(&planes.animator);
    let mut out = vec![Affine3A::IDENTITY; planes.animator.len()];
    let n =
        allocations_after_warm_up(1, 240, |k| planes.animator.evaluate(&mut playhead, times(k), &mut out));
    assert_eq!(n, 0, "allocations in 240 animator frames");
}

#[test]
fn a_frame_of_foxes_allocates_nothing() {
    let fox = common::khronos("Fox/glTF-Binary/Fox.glb");
    let mut c = crowds::content(&crowds::foxes(&fox, 100));
    let mut frame = FrameData::default();
    let times = |k: usize| if k % 5 == 4 { 8.0 - k as f64 * 0.61 % 8.0 } else { k as f64 / 60.0 };
    let n = allocations_after_warm_up(3, 240, |k| c.build_frame(times(k), ALL, &mut frame));
    assert!(!frame.joints.is_empty());
    assert_eq!(n, 0, "allocations in 240 frames of 100 Foxes");
    // The rig alone: every Fox at its own time in one of the three clips.
    let rig = Rig::from_gltf(&read_gltf(&fox).unwrap()).unwrap();
    let mut chars: Vec<_> =
        (0..64).map(|k| rig.character(k % rig.animations().clips.len(), k as f64 * 0.618 % 3.0)).collect();
    let n = allocations_after_warm_up(1, 240, |_| {
        for ch in &mut chars {
            ch.time += 1.0 / 60.0;
        }
        rig.evaluate_all(&mut chars);
    });
    assert_eq!(n, 0, "allocations in 240 rig frames of 64 Foxes");
}
