//! Keyed scale: an object's scale over its clip, on top of its constant `scale`.
//!
//! Keys `(time, scale)` give the scale at clip times, uniform (`scale: 2.0`) or per axis
//! (`scale: (1, 2, 1)`). Between keys each axis follows the monotone C1 cubic through its
//! values ([`MonotoneCubic`], Steffen): time exact (the key's value at the key's time),
//! smooth, and with no overshoot, so it never leaves the range of its neighbouring keys — a
//! scale keyed positive stays positive. Before the first key the first key's scale holds,
//! after the last the last's.

use glam::DVec3;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::error::Problem;
use crate::monotone::{MonotoneCubic, check_increasing};

/// A scale value: uniform or per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(untagged))]
pub enum ScaleValue {
    /// The same on every axis.
    Uniform(f64),
    /// Per axis.
    Axes(DVec3),
}

impl ScaleValue {
    /// As a per-axis vector.
    pub fn to_vec(self) -> DVec3 {
        match self {
            ScaleValue::Uniform(s) => DVec3::splat(s),
            ScaleValue::Axes(v) => v,
        }
    }
}

/// One scale key as a scene writes it: `(time: 1.0, scale: 2.0)` or
/// `(time: 1.0, scale: (1, 2, 1))`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ScaleKey {
    /// Clip time, seconds.
    pub time: f64,
    /// The scale at that time (multiplies the object's `scale`).
    pub scale: ScaleValue,
}

/// Validated scale keys: one monotone cubic per axis over clip time.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyedScale {
    axes: [MonotoneCubic; 3],
}

impl KeyedScale {
    /// Validates `keys` (at least one; times finite and strictly increasing; every scale
    /// finite and positive). Problems are located as `scale_keys[k].time` / `.scale`.
    pub fn new(keys: &[ScaleKey]) -> Result<Self, Vec<Problem>> {
        let mut problems = Vec::new();
        if keys.is_empty() {
            problems.push(Problem { at: "scale_keys".into(), message: "needs at least one key".into() });
        }
        check_increasing(keys.iter().map(|k| k.time), "scale_keys", &mut problems);
        for (k, key) in keys.iter().enumerate() {
            let v = key.scale.to_vec();
            if !(v.is_finite() && v.min_element() > 0.0) {
                problems.push(Problem {
                    at: format!("scale_keys[{k}].scale"),
                    message: format!("must be positive on every axis, got {:?}", v.to_array()),
                });
            }
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        // One key: a constant (a cubic through the key and a copy of it a second later).
        let mut times: Vec<f64> = keys.iter().map(|k| k.time).collect();
        let mut values: Vec<DVec3> = keys.iter().map(|k| k.scale.to_vec()).collect();
        if keys.len() == 1 {
            times.push(times[0] + 1.0);
            values.push(values[0]);
        }
        let axis = |a: usize| MonotoneCubic::new(times.clone(), values.iter().map(|v| v[a]).collect(), false);
        Ok(Self { axes: [axis(0), axis(1), axis(2)] })
    }

    /// The keyed scale at clip time `clip` (clamped to the keys).
    #[inline]
    pub fn eval(&self, clip: f64) -> DVec3 {
        let mut hint = 0;
        let v = |a: usize, hint: &mut usize| self.axes[a].eval(clip, hint).0;
        DVec3::new(v(0, &mut hint), v(1, &mut hint), v(2, &mut hint))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_exact_smooth_and_never_past_its_keys() {
        let keys = [
            ScaleKey { time: 0.0, scale: ScaleValue::Uniform(1.0) },
            ScaleKey { time: 1.0, scale: ScaleValue::Axes(DVec3::new(2.0, 0.5, 1.0)) },
            ScaleKey { time: 3.0, scale: ScaleValue::Uniform(0.25) },
        ];
        let s = KeyedScale::new(&keys).unwrap();
        for k in &keys {
            assert!((s.eval(k.time) - k.scale.to_vec()).length() < 1e-12);
        }
        assert_eq!(s.eval(-5.0), DVec3::ONE);
        assert_eq!(s.eval(9.0), DVec3::splat(0.25));
        // Dense samples: within the neighbouring keys' range on every axis (no overshoot),
        // and continuous.
        let mut prev = s.eval(0.0);
        for i in 1..=3000 {
            let t = i as f64 * 0.001;
            let v = s.eval(t);
            let (a, b) = if t <= 1.0 { (keys[0], keys[1]) } else { (keys[1], keys[2]) };
            let (lo, hi) = (a.scale.to_vec().min(b.scale.to_vec()), a.scale.to_vec().max(b.scale.to_vec()));
            assert!(v.cmpge(lo - 1e-12).all() && v.cmple(hi + 1e-12).all(), "t = {t}: {v}");
            assert!((v - prev).length() < 0.01, "jump at {t}");
            prev = v;
        }
        let one = KeyedScale::new(&[ScaleKey { time: 2.0, scale: ScaleValue::Uniform(3.0) }]).unwrap();
        assert_eq!(one.eval(0.0), DVec3::splat(3.0));
        assert_eq!(one.eval(7.0), DVec3::splat(3.0));
    }

    #[test]
    fn bad_keys_are_located() {
        let e = KeyedScale::new(&[
            ScaleKey { time: 1.0, scale: ScaleValue::Uniform(0.0) },
            ScaleKey { time: 0.5, scale: ScaleValue::Axes(DVec3::new(1.0, -2.0, 1.0)) },
        ])
        .unwrap_err();
        let e: Vec<String> = e.iter().map(ToString::to_string).collect();
        assert_eq!(e[0], "scale_keys[1].time: times must increase (0.5 does not come after 1)");
        assert_eq!(e[1], "scale_keys[0].scale: must be positive on every axis, got [0.0, 0.0, 0.0]");
        assert_eq!(e[2], "scale_keys[1].scale: must be positive on every axis, got [1.0, -2.0, 1.0]");
    }
}
