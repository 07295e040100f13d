//! Batch evaluation: 100 000 objects on one shared path, each at its own time, written into
//! one slice of affine matrices per frame without allocating.
//!
//! `cargo run --release --example many_objects`

use std::time::Instant;

use glam::{Affine3A, DVec3};
use kinema::anim::{Animator, MotionPath, Orientation, Playback, Playhead, Timing, TrackSpec};

fn main() {
    let keys: Vec<(f64, DVec3)> = (0..=200)
        .map(|i| {
            let a = i as f64 * 0.1;
            (a, DVec3::new(a.cos() * 10.0, (a * 0.3).sin() * 2.0, a.sin() * 10.0))
        })
        .collect();
    let mut builder = Animator::builder();
    let path = builder.add_path(MotionPath::new(&keys, false, DVec3::Y).expect("valid keys"));
    let n = 100_000;
    for k in 0..n {
        let spec = TrackSpec {
            timing: Timing::ConstantSpeed,
            orientation: Orientation::default(),
            playback: Playback { offset: -(k as f64) * 20.0 / n as f64, ..Playback::default() },
            scale: DVec3::ONE,
            offset: DVec3::ZERO,
            scale_keys: Vec::new(),
            roll_keys: Vec::new(),
        };
        builder.add_track(path, &spec).expect("valid track");
    }
    let animator = builder.build().expect("valid animator");
    let mut playhead = Playhead::new(&animator);
    let mut out = vec![Affine3A::IDENTITY; n];
    let frames = 30;
    let start = Instant::now();
    for f in 0..frames {
        animator.evaluate(&mut playhead, f as f64 / 60.0, &mut out);
    }
    let per_frame = start.elapsed().as_secs_f64() / frames as f64;
    println!(
        "{n} objects: {:.2} ms per frame ({:.0} ns per object)",
        per_frame * 1e3,
        per_frame / n as f64 * 1e9
    );
    println!("object 0 at {:?}", out[0].translation);
}
