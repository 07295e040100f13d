use super::*;
use crate::orientation::{Bank, Orientation, Target};
use crate::playback::{LoopMode, Playback};
use crate::timing::Timing;

#[test]
fn distance_travelled_counts_laps_legs_and_direction() {
    let keys = [(0.0, DVec3::ZERO), (1.0, DVec3::X), (2.0, DVec3::X * 2.0)];
    let mut a = Animator::builder();
    let p = a.add_path(MotionPath::new(&keys, false, DVec3::Y).unwrap());
    let track = |a: &mut AnimatorBuilder, mode, speed, repeat| {
        let spec = TrackSpec {
            timing: Timing::ConstantSpeed,
            playback: Playback { mode, speed, offset: 0.0, repeat },
            ..TrackSpec::default()
        };
        a.add_track(p, &spec).unwrap()
    };
    let lp = track(&mut a, LoopMode::Loop, 1.0, None);
    let pp = track(&mut a, LoopMode::PingPong, 1.0, None);
    let back = track(&mut a, LoopMode::Loop, -1.0, None);
    let once = track(&mut a, LoopMode::Once, 1.0, None);
    let a = a.build().unwrap();
    let close = |x: f64, y: f64| (x - y).abs() < 1e-4;
    assert!(close(a.distance_travelled(lp, 0.5), 0.5));
    assert!(close(a.distance_travelled(lp, 2.5), 2.5));
    assert!(close(a.distance_travelled(pp, 3.0), 3.0)); // one leg out, one unit back
    assert!(close(a.distance_travelled(back, 0.5), 0.5));
    assert!(close(a.distance_travelled(once, 9.0), 2.0));
    // Never decreasing while moving, through the ping-pong's turns.
    let mut last = -1.0;
    for k in 0..=800 {
        let d = a.distance_travelled(pp, k as f64 * 0.01);
        assert!(d >= last - 1e-9, "{d} after {last} at {}", k as f64 * 0.01);
        last = d;
    }
}

#[test]
fn typed_handles_forward_targets_and_relative_problems() {
    let keys = [(0.0, DVec3::ZERO), (1.0, DVec3::X), (2.0, DVec3::new(2.0, 1.0, 0.0))];
    let mut a = Animator::builder();
    let p = a.add_path(MotionPath::new(&keys, false, DVec3::Y).unwrap());
    let look_at = |target| TrackSpec {
        orientation: Orientation::LookAt { target, up: DVec3::Y, forward: DVec3::Z, model_up: DVec3::Y },
        ..TrackSpec::default()
    };
    // The target is named before its track exists (a scene's forward reference).
    let look = look_at(Target::Track(TrackId::new(1)));
    let first = a.add_track(p, &look).unwrap();
    assert_eq!(first, TrackId::new(0));
    // Built before the target is added: refused, naming the track and its target.
    let missing = a.clone().build().unwrap_err();
    assert_eq!(missing[0].at, "tracks[0].orientation.target");
    assert!(missing[0].message.contains("looks at track 1, but the animator has 1 tracks"), "{missing:?}");
    let later = a.add_track(p, &TrackSpec::default()).unwrap();
    assert_eq!(later, TrackId::new(1));
    let built = a.clone().build().unwrap(); // now fine
    assert_eq!(built.look_at_track(first), Some(later));
    let mut out = vec![Pose::default(); 2];
    built.poses(&mut Playhead::new(&built), 0.5, &mut out);
    // Problems are relative to the track; the caller prefixes its place.
    let bad = TrackSpec { timing: Timing::EaseSineConstant { k1: 0.8, k2: 0.2 }, ..TrackSpec::default() };
    let problems = a.add_track(p, &bad).unwrap_err();
    assert!(problems.iter().all(|q| q.at.starts_with("timing")), "{problems:?}");
    // A name is a scene's: an animator's track looks at a handle.
    let unknown = a.add_track(p, &look_at(Target::Object("later".into()))).unwrap_err();
    assert_eq!(unknown[0].to_string(), "orientation.target: no object named `later`");
}

#[test]
fn affine_batch_equals_poses() {
    let keys: Vec<(f64, DVec3)> = (0..12)
        .map(|i| (i as f64 * 0.7, DVec3::new((i as f64).sin() * 4.0, i as f64 * 0.3, (i as f64).cos() * 3.0)))
        .collect();
    let mut a = Animator::builder();
    let p = a.add_path(MotionPath::new(&keys, false, DVec3::Y).unwrap());
    let follow = Orientation::Follow {
        up: DVec3::Y,
        frame: crate::FrameKind::RotationMinimizing,
        bank: Some(Bank { max_deg: 30.0, strength: 1.0 }),
        forward: DVec3::X,
        model_up: DVec3::Z,
    };
    for (k, o) in [Orientation::default(), follow, Orientation::Fixed(DQuat::from_rotation_x(0.3))]
        .into_iter()
        .enumerate()
    {
        let spec = TrackSpec {
            timing: Timing::ConstantSpeed,
            orientation: o,
            playback: Playback { offset: k as f64, ..Playback::default() },
            scale: DVec3::new(1.0, 2.0, 0.5),
            offset: DVec3::ZERO,
            scale_keys: Vec::new(),
            roll_keys: Vec::new(),
        };
        a.add_track(p, &spec).unwrap();
    }
    let a = a.build().unwrap();
    // Two playheads of one animator: each keeps its own cursors.
    let (mut first, mut second) = (Playhead::new(&a), Playhead::default());
    let mut poses = vec![Pose::default(); 3];
    let mut affines = vec![Affine3A::IDENTITY; 3];
    for step in 0..100 {
        let t = step as f64 * 0.09;
        a.poses(&mut first, t, &mut poses);
        a.evaluate(&mut second, t, &mut affines);
        for (p, m) in poses.iter().zip(&affines) {
            let want = p.to_affine();
            assert!(want.abs_diff_eq(*m, 1e-5), "t = {t}: {want:?} vs {m:?}");
        }
    }
}

#[test]
fn one_animator_serves_many_playheads_on_many_threads() {
    let keys: Vec<(f64, DVec3)> =
        (0..20).map(|i| (i as f64, DVec3::new((i as f64 * 0.6).sin() * 5.0, 0.0, i as f64))).collect();
    let mut b = Animator::builder();
    let p = b.add_path(MotionPath::new(&keys, false, DVec3::Y).unwrap());
    for k in 0..100 {
        let spec = TrackSpec {
            timing: Timing::ConstantSpeed,
            playback: Playback { offset: k as f64 * 0.1, ..Playback::default() },
            ..TrackSpec::default()
        };
        b.add_track(p, &spec).unwrap();
    }
    let animator = b.build().unwrap();
    // A playhead that played forwards, one that jumps around, and a fresh one agree exactly:
    // the cursors are search hints only.
    let reference = |t: f64| {
        let mut out = vec![Affine3A::IDENTITY; animator.len()];
        animator.evaluate(&mut Playhead::new(&animator), t, &mut out);
        out
    };
    std::thread::scope(|scope| {
        for thread in 0..3 {
            let (animator, reference) = (&animator, &reference);
            scope.spawn(move || {
                let mut playhead = Playhead::new(animator);
                let mut out = vec![Affine3A::IDENTITY; animator.len()];
                for step in 0..60 {
                    let t = if thread == 1 { ((step * 37) % 60) as f64 * 0.3 } else { step as f64 * 0.3 };
                    animator.evaluate(&mut playhead, t, &mut out);
                    assert_eq!(out, reference(t), "thread {thread}, t = {t}");
                }
            });
        }
    });
}
