//! Timing and orientation in code: an object that moves at constant speed along a fitted
//! path, faces along it with rotation-minimizing frames and banks into turns.
//!
//! `cargo run --example follow_path`

use glam::DVec3;
use kinema::anim::{
    Animator, Bank, FrameKind, LoopMode, MotionPath, Orientation, Playback, Playhead, Pose, Timing, TrackSpec,
};

fn main() {
    let keys = [
        (0.0, DVec3::new(0.0, 0.0, 0.0)),
        (1.0, DVec3::new(4.0, 1.0, 0.0)),
        (3.0, DVec3::new(6.0, 2.0, 4.0)),
        (4.0, DVec3::new(2.0, 1.0, 6.0)),
    ];
    let mut builder = Animator::builder();
    let path = builder.add_path(MotionPath::new(&keys, false, DVec3::Y).expect("valid keys"));
    let follow = Orientation::Follow {
        up: DVec3::Y,
        frame: FrameKind::RotationMinimizing,
        bank: Some(Bank { max_deg: 30.0, strength: 1.0 }),
        forward: DVec3::Z,
        model_up: DVec3::Y,
    };
    for (name, timing) in
        [("keyed", Timing::Keyed), ("constant speed", Timing::ConstantSpeed), ("ease", Timing::EaseSine)]
    {
        // Play once and hold the last pose (the default loops).
        let playback = Playback { mode: LoopMode::Once, ..Playback::default() };
        let spec = TrackSpec { timing, orientation: follow.clone(), playback, ..TrackSpec::default() };
        builder.add_track(path, &spec).unwrap_or_else(|e| panic!("{name}: {e:?}"));
    }
    let animator = builder.build().expect("every LookAt target exists");
    let mut playhead = Playhead::new(&animator);
    let mut poses = vec![Pose::default(); animator.len()];
    for step in 0..=8 {
        let t = step as f64 * 0.5;
        animator.poses(&mut playhead, t, &mut poses);
        let line: Vec<String> = poses
            .iter()
            .map(|p| {
                let fwd = p.rotation * DVec3::Z;
                format!(
                    "({:5.2} {:5.2} {:5.2}) fwd ({:4.2} {:4.2} {:4.2})",
                    p.translation.x, p.translation.y, p.translation.z, fwd.x, fwd.y, fwd.z
                )
            })
            .collect();
        println!("t = {t:.1}  keyed {}  |  constant {}  |  ease {}", line[0], line[1], line[2]);
    }
    // Keyed timing passes every key at its key time.
    animator.poses(&mut playhead, 3.0, &mut poses);
    assert!((poses[0].translation - keys[2].1).length() < 1e-9);
}
