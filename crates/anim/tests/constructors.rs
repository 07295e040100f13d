//! The runtime's public constructors take arbitrary data without panicking: a path or track
//! is refused with located problems, or built into an animator whose evaluation is finite.

use glam::{Affine3A, DVec3};
use kinema_anim::{Animator, LoopMode, MotionPath, Playback, Playhead, Pose, Timing, TrackSpec};
use proptest::prelude::*;

fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        40 => -50.0f64..50.0,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(0.0),
        1 => Just(1e300),
    ]
}

/// Coordinates: finite but for one in forty.
fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![39 => -50.0f64..50.0, 1 => Just(f64::NAN)]
}

fn timing() -> impl Strategy<Value = Timing> {
    prop_oneof![
        3 => Just(Timing::Keyed),
        3 => Just(Timing::KeyedLinear),
        3 => Just(Timing::ConstantSpeed),
        3 => Just(Timing::EaseSine),
        1 => (0.0f64..1.0, 0.0f64..1.0).prop_map(|(k1, k2)| Timing::EaseSineConstant { k1, k2 }),
        1 => (float(), float()).prop_map(|(t1, t2)| Timing::EaseParabolic { t1, t2 }),
        1 => proptest::collection::vec((float(), float()), 0..4).prop_map(Timing::Speed),
        1 => proptest::collection::vec((float(), float()), 0..4).prop_map(Timing::Distance),
    ]
}

fn mode() -> impl Strategy<Value = LoopMode> {
    prop_oneof![Just(LoopMode::Loop), Just(LoopMode::Once), Just(LoopMode::PingPong)]
}

thread_local! {
    /// How many cases of this thread's run got as far as evaluating.
    static EVALUATED: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn paths_and_tracks_refuse_or_evaluate(
        keys in proptest::collection::vec((float(), coordinate(), coordinate(), coordinate()), 0..8),
        closed in any::<bool>(),
        timing in timing(),
        speed in float(),
        offset in float(),
        mode in mode(),
        scale in float(),
        at in proptest::collection::vec(-100.0f64..100.0, 1..5),
    ) {
        // Half the cases with increasing times, so most paths are valid ones.
        let mut t = 0.0;
        let keys: Vec<(f64, DVec3)> = keys
            .iter()
            .enumerate()
            .map(|(i, &(time, x, y, z))| {
                t += if i % 7 == 6 { time } else { time.abs().min(5.0) + 0.1 };
                (t, DVec3::new(x, y, z))
            })
            .collect();
        let Ok(path) = MotionPath::new(&keys, closed, DVec3::Y) else { return Ok(()) };
        let mut builder = Animator::builder();
        let p = builder.add_path(path);
        let spec = TrackSpec {
            timing,
            playback: Playback { speed, offset, mode, repeat: None },
            scale: DVec3::splat(scale),
            ..TrackSpec::default()
        };
        let Ok(_) = builder.add_track(p, &spec) else { return Ok(()) };
        let animator = builder.build().expect("no look-at targets to miss");
        EVALUATED.with(|n| n.set(n.get() + 1));
        let mut playhead = Playhead::new(&animator);
        let (mut poses, mut out) = ([Pose::default()], [Affine3A::IDENTITY]);
        for wall in at {
            animator.poses(&mut playhead, wall, &mut poses);
            animator.evaluate(&mut playhead, wall, &mut out);
            prop_assert!(poses[0].translation.is_finite() && poses[0].rotation.is_finite(), "{poses:?}");
            prop_assert!(out[0].is_finite(), "{out:?}");
        }
    }
}

#[test]
fn most_generated_cases_are_evaluated() {
    paths_and_tracks_refuse_or_evaluate();
    let n = EVALUATED.with(std::cell::Cell::get);
    assert!(n >= 20, "only {n} of 200 cases built an animator");
}
