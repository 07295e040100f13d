//! Keyed roll: a turn about the model's forward axis over the clip, on top of its
//! orientation (a plane's barrel roll along a `Follow` path, a camera's dutch angle).
//!
//! Keys `(time, deg)` give the roll angle at clip times; between them the angle follows the
//! monotone C1 cubic through the keys ([`MonotoneCubic`], Steffen): time exact, smooth, and
//! never past its neighbouring keys (a roll keyed from 0 to 360° turns once, one way). Before
//! the first key the first angle holds, after the last the last's. The rotation is
//! `R = R_o · R(f, θ)`: the orientation's `R_o` with the model first turned by `θ` about its
//! own forward axis `f` (which `R_o` then points along the path, or at the target).

use glam::{DQuat, DVec3};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::error::Problem;
use crate::monotone::{MonotoneCubic, check_increasing};

/// One roll key as a scene writes it: `(time: 2.0, deg: 90)`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct RollKey {
    /// Clip time, seconds.
    pub time: f64,
    /// Roll angle, degrees (right-handed about the model's forward axis).
    pub deg: f64,
}

/// Validated roll keys: the angle over clip time and the axis it turns about.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyedRoll {
    angle: MonotoneCubic,
    axis: DVec3,
}

impl KeyedRoll {
    /// Validates `keys` (at least one; times finite and strictly increasing; angles finite)
    /// for a model whose forward axis is `forward` (non-zero). Problems are located as
    /// `roll_keys[k].time` / `.deg`.
    pub fn new(keys: &[RollKey], forward: DVec3) -> Result<Self, Vec<Problem>> {
        let mut problems = Vec::new();
        if keys.is_empty() {
            problems.push(Problem { at: "roll_keys".into(), message: "needs at least one key".into() });
        }
        check_increasing(keys.iter().map(|k| k.time), "roll_keys", &mut problems);
        for (k, key) in keys.iter().enumerate() {
            if !key.deg.is_finite() {
                problems.push(Problem { at: format!("roll_keys[{k}].deg"), message: "not finite".into() });
            }
        }
        let axis = forward.normalize_or_zero();
        if axis == DVec3::ZERO {
            problems
                .push(Problem { at: "roll_keys".into(), message: "the model's forward axis is zero".into() });
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        let mut times: Vec<f64> = keys.iter().map(|k| k.time).collect();
        let mut angles: Vec<f64> = keys.iter().map(|k| k.deg.to_radians()).collect();
        if keys.len() == 1 {
            times.push(times[0] + 1.0);
            angles.push(angles[0]);
        }
        Ok(Self { angle: MonotoneCubic::new(times, angles, false), axis })
    }

    /// The roll angle at clip time `clip`, radians (clamped to the keys).
    #[inline]
    pub fn angle(&self, clip: f64) -> f64 {
        self.angle.eval(clip, &mut 0).0
    }

    /// The roll at clip time `clip` as a rotation of the model (applied before its
    /// orientation: `R_o · roll`).
    #[inline]
    pub fn rotation(&self, clip: f64) -> DQuat {
        DQuat::from_axis_angle(self.axis, self.angle(clip))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_exact_one_way_and_about_the_forward_axis() {
        let keys = [
            RollKey { time: 0.0, deg: 0.0 },
            RollKey { time: 1.0, deg: 90.0 },
            RollKey { time: 2.0, deg: 360.0 },
            RollKey { time: 3.0, deg: 360.0 },
        ];
        let r = KeyedRoll::new(&keys, DVec3::new(0.0, 0.0, 2.0)).unwrap();
        for k in &keys {
            assert!((r.angle(k.time) - k.deg.to_radians()).abs() < 1e-12);
        }
        // Monotone: one turn, one way, and still after the last rise.
        let mut prev = r.angle(0.0);
        for i in 1..=3000 {
            let a = r.angle(i as f64 * 0.001);
            assert!(a >= prev - 1e-12 && a <= std::f64::consts::TAU + 1e-12, "{a}");
            prev = a;
        }
        // A quarter roll about +z takes the model's +x to +y and keeps +z.
        let q = r.rotation(1.0);
        assert!((q * DVec3::X - DVec3::Y).length() < 1e-12 && (q * DVec3::Z - DVec3::Z).length() < 1e-12);
        assert_eq!(r.angle(-1.0), 0.0);
    }

    #[test]
    fn bad_keys_are_located() {
        let e = KeyedRoll::new(
            &[RollKey { time: 1.0, deg: f64::NAN }, RollKey { time: 1.0, deg: 3.0 }],
            DVec3::Z,
        )
        .unwrap_err();
        let e: Vec<String> = e.iter().map(ToString::to_string).collect();
        assert_eq!(
            e,
            [
                "roll_keys[1].time: times must increase (1 does not come after 1)",
                "roll_keys[0].deg: not finite"
            ]
        );
        assert!(KeyedRoll::new(&[], DVec3::Z).is_err());
    }
}
