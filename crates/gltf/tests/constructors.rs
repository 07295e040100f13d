//! The public constructors take arbitrary data without panicking: they either refuse it with
//! an error or build a value whose every accessor and sampler is then safe to call.

use kinema_gltf::{Channel, Clip, Interpolation, Property};
use proptest::prelude::*;

fn interpolation() -> impl Strategy<Value = Interpolation> {
    prop_oneof![Just(Interpolation::Step), Just(Interpolation::Linear), Just(Interpolation::CubicSpline)]
}

fn property() -> impl Strategy<Value = Property> {
    prop_oneof![
        Just(Property::Translation),
        Just(Property::Rotation),
        Just(Property::Scale),
        Just(Property::Weights)
    ]
}

/// Floats including the awkward ones.
fn float() -> impl Strategy<Value = f32> {
    prop_oneof![
        8 => -1e3f32..1e3,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(-0.0f32),
        1 => Just(f32::MAX),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn channels_refuse_or_sample(
        node in 0usize..5,
        property in property(),
        interpolation in interpolation(),
        times in proptest::collection::vec(float(), 0..8),
        values in proptest::collection::vec(float(), 0..40),
        width in 0usize..6,
        at in proptest::collection::vec(-10.0f64..1e3, 1..6),
    ) {
        let Ok(ch) = Channel::new(node, property, interpolation, times, values, width) else {
            return Ok(());
        };
        // Accepted: consistent by construction.
        prop_assert!(!ch.times().is_empty() && ch.width() == width);
        let mut out = vec![0.0f32; width];
        for k in 0..ch.times().len() {
            prop_assert_eq!(ch.value(k).len(), width);
        }
        for t in at {
            ch.sample(t, &mut out);
            prop_assert!(out.iter().all(|x| x.is_finite()), "{out:?} at {t}");
        }
        let clip = Clip::new("c".into(), vec![ch]);
        prop_assert!(clip.start() <= clip.end());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Well-formed keys (increasing times, the right number of finite values) are accepted
    /// and sample to finite values anywhere, inside or outside the keys.
    #[test]
    fn well_formed_channels_are_accepted(
        interpolation in interpolation(),
        steps in proptest::collection::vec(1e-3f32..2.0, 1..10),
        width in 1usize..5,
        seed in proptest::collection::vec(-1e3f32..1e3, 200),
        at in proptest::collection::vec(-10.0f64..30.0, 1..8),
    ) {
        let times: Vec<f32> = steps.iter().scan(0.0f32, |t, d| { *t += d; Some(*t) }).collect();
        let per_key = if interpolation == Interpolation::CubicSpline { 3 * width } else { width };
        let values: Vec<f32> = seed.iter().cycle().take(times.len() * per_key).copied().collect();
        let ch = Channel::new(0, Property::Weights, interpolation, times, values, width);
        prop_assert!(ch.is_ok(), "{ch:?}");
        let ch = ch.unwrap();
        let mut out = vec![0.0f32; width];
        for t in at {
            ch.sample(t, &mut out);
            prop_assert!(out.iter().all(|x| x.is_finite()));
        }
    }
}

#[test]
fn a_clip_without_channels_is_empty_not_a_panic() {
    let clip = Clip::new("empty".into(), Vec::new());
    assert_eq!((clip.start(), clip.end(), clip.channels().len()), (0.0, 0.0, 0));
}
