//! Timing: how clip time maps to the curve parameter `u`.
//!
//! Every mode maps the first key time `t_0` to `u = 0` (the first key's position) and the last
//! key time `t_n` to `u = n` (the last key's position; for a closed path, the start again).
//! Times outside `[t_0, t_n]` are clamped (playback decides what happens there).
//!
//! - [`Timing::Keyed`] (default): `u(t)` is the monotone C1 cubic (Steffen) through
//!   `(t_i, i)`, so the object is at `D_i` exactly at `t_i`, its speed has no jumps at keys and
//!   never runs backwards; evenly spaced key times give exactly `u = (t - t_0) / Δt`. On a
//!   closed path the slope wraps around the seam, so the speed is continuous across laps.
//! - [`Timing::KeyedLinear`]: piecewise linear `u(t)` through `(t_i, i)` — exact keys, but the
//!   speed jumps at keys where the intervals differ (the textbook default).
//! - The rest move by arc length `s` over the total length `L`, with `τ = (t - t_0)/(t_n - t_0)`:
//!   [`Timing::ConstantSpeed`] `s = L τ`; [`Timing::EaseSine`] `s = L (1 - cos πτ) / 2`;
//!   [`Timing::EaseSineConstant`] sinusoidal ease-in on `[0, k1]`, constant speed, ease-out
//!   on `[k2, 1]`; [`Timing::EaseParabolic`] constant acceleration on `[0, t1]`, constant speed,
//!   constant deceleration on `[t2, 1]` (Parent, *Computer Animation*, §3.2); a general
//!   monotone distance–time curve [`Timing::Distance`] through `(time, fraction of L)` keys;
//!   and [`Timing::Speed`], piecewise-linear speed keys `(time, speed)` integrated to a
//!   distance (the object stops at the end of an open path, and wraps on a closed one).
//!   Intermediate keys are passed, but not at their key times.

use std::f64::consts::{FRAC_PI_2, PI};

use kinema_curve::LengthCursor;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::error::Problem;
use crate::monotone::MonotoneCubic;
use crate::path::MotionPath;

/// How an object's clip time maps to its path parameter.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum Timing {
    /// Exact keys, monotone C1 `u(t)`.
    #[default]
    Keyed,
    /// Exact keys, piecewise linear `u(t)`.
    KeyedLinear,
    /// Constant speed along the path.
    ConstantSpeed,
    /// Sine ease-in/ease-out over the whole clip.
    EaseSine,
    /// Sine ease-in until fraction `k1` of the clip, constant speed, sine ease-out after `k2`.
    EaseSineConstant {
        /// End of the ease-in, as a fraction of the clip (0..=k2).
        k1: f64,
        /// Start of the ease-out (k1..=1).
        k2: f64,
    },
    /// Constant acceleration until `t1`, constant speed, constant deceleration after `t2`
    /// (fractions of the clip).
    EaseParabolic {
        /// End of the acceleration (0..=t2).
        t1: f64,
        /// Start of the deceleration (t1..=1).
        t2: f64,
    },
    /// A monotone distance–time curve through `(time, fraction of the path length)` keys.
    Distance(Vec<(f64, f64)>),
    /// Speed keys `(time, speed in length units per second)`, linear between keys, integrated.
    Speed(Vec<(f64, f64)>),
}

/// The validated, precomputed form of a [`Timing`].
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum TimeMap {
    Keyed,
    KeyedLinear,
    Length(Profile),
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Profile {
    Constant,
    Sine,
    SineConstant { k1: f64, k2: f64 },
    Parabolic { t1: f64, t2: f64 },
    Distance(MonotoneCubic),
    Speed { times: Vec<f64>, speeds: Vec<f64>, dist: Vec<f64> },
}

/// Per-object search state, so steady playback finds its interval without searching.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TimeCursor {
    key: usize,
    length: LengthCursor,
}

fn problem(at: &str, message: impl Into<String>) -> Problem {
    Problem { at: at.to_string(), message: message.into() }
}

fn check_keys(keys: &[(f64, f64)], at: &str, what: &str, problems: &mut Vec<Problem>) {
    if keys.len() < 2 {
        problems.push(problem(at, format!("needs at least 2 keys (time, {what}), got {}", keys.len())));
    }
    for (i, (t, v)) in keys.iter().enumerate() {
        if !t.is_finite() || !v.is_finite() {
            problems.push(problem(&format!("{at}[{i}]"), "not a finite number"));
        } else if i > 0 && *t <= keys[i - 1].0 {
            problems.push(problem(
                &format!("{at}[{i}]"),
                format!("times must increase ({t} after {})", keys[i - 1].0),
            ));
        }
    }
}

impl Timing {
    /// Validates and precomputes. `at` prefixes problem paths (e.g. `objects[0].timing`).
    pub(crate) fn build(&self, at: &str) -> Result<TimeMap, Vec<Problem>> {
        let mut problems = Vec::new();
        let unit = |x: f64| (0.0..=1.0).contains(&x);
        let map = match self {
            Timing::Keyed => TimeMap::Keyed,
            Timing::KeyedLinear => TimeMap::KeyedLinear,
            Timing::ConstantSpeed => TimeMap::Length(Profile::Constant),
            Timing::EaseSine => TimeMap::Length(Profile::Sine),
            &Timing::EaseSineConstant { k1, k2 } => {
                if !(unit(k1) && unit(k2) && k1 <= k2) {
                    problems.push(problem(at, format!("needs 0 <= k1 <= k2 <= 1, got k1 = {k1}, k2 = {k2}")));
                }
                TimeMap::Length(Profile::SineConstant { k1, k2 })
            }
            &Timing::EaseParabolic { t1, t2 } => {
                if !(unit(t1) && unit(t2) && t1 <= t2) {
                    problems.push(problem(at, format!("needs 0 <= t1 <= t2 <= 1, got t1 = {t1}, t2 = {t2}")));
                }
                TimeMap::Length(Profile::Parabolic { t1, t2 })
            }
            Timing::Distance(keys) => {
                check_keys(keys, at, "fraction", &mut problems);
                for (i, (_, f)) in keys.iter().enumerate() {
                    if !unit(*f) {
                        problems
                            .push(problem(&format!("{at}[{i}]"), format!("fraction {f} is outside 0..=1")));
                    } else if i > 0 && *f < keys[i - 1].1 {
                        problems.push(problem(&format!("{at}[{i}]"), "fractions must not decrease"));
                    }
                }
                if !problems.is_empty() {
                    return Err(problems);
                }
                let (x, y) = keys.iter().copied().unzip();
                TimeMap::Length(Profile::Distance(MonotoneCubic::new(x, y, false)))
            }
            Timing::Speed(keys) => {
                check_keys(keys, at, "speed", &mut problems);
                if let Some(i) = keys.iter().position(|k| k.1 < 0.0) {
                    problems.push(problem(&format!("{at}[{i}]"), "speeds must not be negative"));
                }
                if !problems.is_empty() {
                    return Err(problems);
                }
                let (times, speeds): (Vec<f64>, Vec<f64>) = keys.iter().copied().unzip();
                let mut dist = vec![0.0];
                for k in 1..times.len() {
                    let d = dist[k - 1] + 0.5 * (speeds[k] + speeds[k - 1]) * (times[k] - times[k - 1]);
                    dist.push(d);
                }
                TimeMap::Length(Profile::Speed { times, speeds, dist })
            }
        };
        if problems.is_empty() { Ok(map) } else { Err(problems) }
    }
}

impl Profile {
    /// `(s or fraction, derivative wrt time)`; `true` in the third place when the first value
    /// is a length rather than a fraction of the path length.
    #[inline]
    fn eval(&self, t: f64, t0: f64, dur: f64, hint: &mut usize) -> (f64, f64, bool) {
        let tau = ((t - t0) / dur).clamp(0.0, 1.0);
        let (f, df) = match *self {
            Profile::Constant => (tau, 1.0),
            Profile::Sine => ((1.0 - (PI * tau).cos()) * 0.5, FRAC_PI_2 * (PI * tau).sin()),
            Profile::SineConstant { k1, k2 } => {
                let d = 2.0 * k1 / PI + k2 - k1 + 2.0 * (1.0 - k2) / PI;
                if tau < k1 {
                    let a = FRAC_PI_2 * tau / k1;
                    (k1 * 2.0 / PI * (1.0 - a.cos()) / d, a.sin() / d)
                } else if tau <= k2 {
                    ((2.0 * k1 / PI + tau - k1) / d, 1.0 / d)
                } else {
                    let a = FRAC_PI_2 * (tau - k2) / (1.0 - k2);
                    ((2.0 * k1 / PI + k2 - k1 + (1.0 - k2) * 2.0 / PI * a.sin()) / d, a.cos() / d)
                }
            }
            Profile::Parabolic { t1, t2 } => {
                let v0 = 2.0 / (1.0 + t2 - t1);
                if tau < t1 {
                    (v0 * tau * tau / (2.0 * t1), v0 * tau / t1)
                } else if tau <= t2 {
                    (v0 * t1 / 2.0 + v0 * (tau - t1), v0)
                } else {
                    let x = tau - t2;
                    (
                        v0 * t1 / 2.0 + v0 * (t2 - t1) + v0 * x - v0 * x * x / (2.0 * (1.0 - t2)),
                        v0 - v0 * x / (1.0 - t2),
                    )
                }
            }
            Profile::Distance(ref c) => {
                let (f, df) = c.eval(t, hint);
                return (f, df, false);
            }
            Profile::Speed { ref times, ref speeds, ref dist } => {
                let n = times.len() - 1;
                if t <= times[0] {
                    return (0.0, 0.0, true);
                }
                if t >= times[n] {
                    return (dist[n] + speeds[n] * (t - times[n]), speeds[n], true);
                }
                let k = times.partition_point(|&x| x <= t).clamp(1, n) - 1;
                let h = times[k + 1] - times[k];
                let x = t - times[k];
                let a = (speeds[k + 1] - speeds[k]) / h;
                return (dist[k] + speeds[k] * x + 0.5 * a * x * x, speeds[k] + a * x, true);
            }
        };
        (f, df / dur, false)
    }
}

impl TimeMap {
    /// `(u, du/dt)` at clip time `t` on `path`.
    #[inline]
    pub(crate) fn eval(&self, path: &MotionPath, t: f64, cursor: &mut TimeCursor) -> (f64, f64) {
        let (u, du, _) = self.eval_with_velocity(path, t, cursor);
        (u, du)
    }

    /// `(u, rate, by_length)` at clip time `t`: for the keyed modes `rate = du/dt`; for the
    /// arc-length modes (`by_length`) `rate = ds/dt`, and `du/dt = rate / |S'(u)|` needs the
    /// curve's speed at `u` — which the caller computes along with the position, once.
    #[inline]
    pub(crate) fn eval_param(&self, path: &MotionPath, t: f64, cursor: &mut TimeCursor) -> (f64, f64, bool) {
        let (t0, t1) = (path.start(), path.end());
        let t = if t.is_nan() { t0 } else { t.clamp(t0, t1) };
        match self {
            TimeMap::Keyed => {
                let (u, du) = path.keyed().eval(t, &mut cursor.key);
                (u, du, false)
            }
            TimeMap::KeyedLinear => {
                let times = path.times();
                let k = path.keyed().interval(t, &mut cursor.key);
                let h = times[k + 1] - times[k];
                (k as f64 + (t - times[k]) / h, 1.0 / h, false)
            }
            TimeMap::Length(p) => {
                let table = path.arc_length();
                let (x, dx, is_length) = p.eval(t, t0, t1 - t0, &mut cursor.key);
                let (s, ds) = if is_length { (x, dx) } else { (x * table.length(), dx * table.length()) };
                (table.param_at_length_cached(s, &mut cursor.length), ds, true)
            }
        }
    }

    /// `(u, du/dt, T(u))` at clip time `t`; the unit tangent `S'(u)/|S'(u)|` comes along
    /// where the timing computes the velocity anyway (the arc-length modes), so orientation
    /// can reuse it.
    #[inline]
    pub(crate) fn eval_with_velocity(
        &self,
        path: &MotionPath,
        t: f64,
        cursor: &mut TimeCursor,
    ) -> (f64, f64, Option<glam::DVec3>) {
        let (u, rate, by_length) = self.eval_param(path, t, cursor);
        if !by_length {
            return (u, rate, None);
        }
        let (du, tangent) = per_length(rate, path.curve().velocity(u), path.curve().noise_floor());
        (u, du, tangent)
    }
}

/// For the arc-length timings: `du/dt = (ds/dt) / |S'(u)|` from `rate = ds/dt` and the
/// velocity `v = S'(u)`, and the unit tangent `v / |v|` where `|v|` is above the curve's
/// rounding noise `floor` (below it the direction is noise). One reciprocal serves both.
#[inline]
pub(crate) fn per_length(rate: f64, v: glam::DVec3, floor: f64) -> (f64, Option<glam::DVec3>) {
    let speed = v.length();
    if speed > 1e-300 {
        let inv = speed.recip();
        (rate * inv, (speed > floor).then(|| v * inv))
    } else {
        (0.0, None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn path(times: &[f64], closed: bool) -> MotionPath {
        let pts =
            [DVec3::ZERO, DVec3::new(1.0, 0.0, 2.0), DVec3::new(3.0, 1.0, 3.0), DVec3::new(4.0, 0.0, 0.0)];
        let mut keys: Vec<(f64, DVec3)> =
            times.iter().zip(pts.iter().cycle()).map(|(t, p)| (*t, *p)).collect();
        if closed {
            let last = keys.len() - 1;
            keys[last].1 = keys[0].1;
        }
        MotionPath::new(&keys, closed, DVec3::Y).unwrap()
    }

    #[test]
    fn keyed_hits_every_key_and_even_times_are_linear() {
        let p = path(&[0.0, 0.3, 1.7, 2.0], false);
        let m = Timing::Keyed.build("t").unwrap();
        let mut c = TimeCursor::default();
        for (i, t) in p.times().iter().enumerate() {
            let (u, _) = m.eval(&p, *t, &mut c);
            assert!((u - i as f64).abs() < 1e-12);
            assert!((p.curve().position(u) - p.curve().position(i as f64)).length() < 1e-12);
        }
        let even = path(&[1.0, 2.0, 3.0, 4.0], false);
        for k in 0..=300 {
            let t = 1.0 + k as f64 * 0.01;
            let (u, du) = m.eval(&even, t, &mut c);
            assert!((u - (t - 1.0)).abs() < 1e-12 && (du - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn constant_speed_is_constant() {
        let p = path(&[0.0, 1.0, 2.0, 5.0], false);
        let m = Timing::ConstantSpeed.build("t").unwrap();
        let mut c = TimeCursor::default();
        let l = p.arc_length().length();
        let h = 1e-4;
        for k in 1..500 {
            let t = k as f64 * 0.01;
            let (u0, _) = m.eval(&p, t - h, &mut c);
            let (u1, du) = m.eval(&p, t + h, &mut c);
            let v = (p.curve().position(u1) - p.curve().position(u0)).length() / (2.0 * h);
            assert!((v - l / 5.0).abs() < 1e-4 * l / 5.0, "t = {t}: {v} vs {}", l / 5.0);
            assert!(du > 0.0);
        }
        let (u, _) = m.eval(&p, 5.0, &mut c);
        assert!((u - 3.0).abs() < 1e-9);
    }

    #[test]
    fn eases_are_monotone_with_right_ends() {
        let modes = [
            Timing::EaseSine,
            Timing::EaseSineConstant { k1: 0.2, k2: 0.7 },
            Timing::EaseParabolic { t1: 0.3, t2: 0.6 },
            Timing::Distance(vec![(0.0, 0.0), (1.0, 0.1), (3.0, 0.9), (4.0, 1.0)]),
        ];
        for mode in modes {
            let m = mode.build("t").unwrap();
            let TimeMap::Length(prof) = &m else { unreachable!() };
            let mut h = 0;
            let (f0, d0, _) = prof.eval(0.0, 0.0, 4.0, &mut h);
            let (f1, d1, _) = prof.eval(4.0, 0.0, 4.0, &mut h);
            assert!(f0.abs() < 1e-12 && (f1 - 1.0).abs() < 1e-12, "{mode:?}");
            if !matches!(mode, Timing::Distance(_)) {
                assert!(d0.abs() < 1e-12 && d1.abs() < 1e-12, "{mode:?}: ease ends at rest");
            }
            let mut prev = -1.0;
            for k in 0..=4000 {
                let t = k as f64 * 0.001;
                let (f, df, _) = prof.eval(t, 0.0, 4.0, &mut h);
                assert!(f >= prev - 1e-15 && df >= -1e-12, "{mode:?} at {t}");
                // The derivative is the derivative.
                let (fh, _, _) = prof.eval(t + 1e-7, 0.0, 4.0, &mut h);
                if t < 3.99 && k % 10 == 3 {
                    assert!(((fh - f) / 1e-7 - df).abs() < 1e-4, "{mode:?} at {t}");
                }
                prev = f;
            }
        }
    }

    /// The constant-speed time → u map on the benchmark's 1000-segment path, against an
    /// independent arc length (composite Simpson on `|S'|`, 256 intervals per segment): the
    /// length reached at `u(t)` is within the path's stated accuracy of `L (t - t0) / T`, both
    /// through a playback-like cursor and with cold lookups.
    #[test]
    fn constant_speed_u_meets_the_stated_accuracy() {
        let keys = crate::path::bench_keys();
        let p = MotionPath::new(&keys, false, DVec3::Y).unwrap();
        let curve = p.curve();
        let simpson = |a: f64, b: f64, m: usize| {
            let h = (b - a) / m as f64;
            let f = |u: f64| curve.velocity(u).length();
            let mut sum = f(a) + f(b);
            for k in 1..m {
                sum += f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
            }
            sum * h / 3.0
        };
        let n = curve.segment_count();
        let mut prefix = vec![0.0];
        for i in 0..n {
            let l = simpson(i as f64, i as f64 + 1.0, 256);
            // The reference is far more accurate than what it checks.
            assert!((l - simpson(i as f64, i as f64 + 1.0, 512)).abs() < 1e-11);
            prefix.push(prefix[i] + l);
        }
        let total = prefix[n];
        let s_ref = |u: f64| {
            let i = (u as usize).min(n - 1);
            prefix[i] + simpson(i as f64, u, 256)
        };
        let accuracy = p.arc_length().accuracy();
        assert!((p.arc_length().length() - total).abs() < accuracy);
        let m = Timing::ConstantSpeed.build("t").unwrap();
        let (t0, t1) = (p.start(), p.end());
        let mut cursor = TimeCursor::default();
        let (mut worst_s, mut worst_u) = (0.0f64, 0.0f64);
        let samples = 20_000;
        for k in 0..=samples {
            // Forward playback with a cursor, then a scattered order without one.
            let t = t0 + (t1 - t0) * k as f64 / samples as f64;
            let scattered = t0 + (t1 - t0) * ((k * 7919) % (samples + 1)) as f64 / samples as f64;
            for (t, cursor) in [(t, &mut cursor), (scattered, &mut TimeCursor::default())] {
                let (u, _) = m.eval(&p, t, cursor);
                let want = total * (t - t0) / (t1 - t0);
                let err = s_ref(u) - want;
                worst_s = worst_s.max(err.abs());
                worst_u = worst_u.max(err.abs() / curve.velocity(u).length());
            }
        }
        eprintln!(
            "constant speed on 1000 segments: length error {worst_s:.2e} (accuracy {accuracy:.2e}, \
             length {total:.3}), u error {worst_u:.2e}"
        );
        assert!(worst_s <= accuracy, "{worst_s:e} > {accuracy:e}");
    }

    #[test]
    fn speed_keys_integrate() {
        let p = path(&[0.0, 1.0, 2.0, 3.0], false);
        let m = Timing::Speed(vec![(0.0, 0.0), (1.0, 2.0)]).build("t").unwrap();
        let mut c = TimeCursor::default();
        let (u, _) = m.eval(&p, 0.5, &mut c);
        // s(0.5) = 0.5 * 1.0 * 0.5 = 0.25 (speed rises linearly to 1 at t = 0.5).
        assert!((p.arc_length().length_at(u) - 0.25).abs() < 1e-6);
    }

    #[test]
    fn invalid_parameters_are_reported() {
        let e = Timing::EaseSineConstant { k1: 0.8, k2: 0.2 }.build("objects[1].timing").unwrap_err();
        assert_eq!(e[0].to_string(), "objects[1].timing: needs 0 <= k1 <= k2 <= 1, got k1 = 0.8, k2 = 0.2");
        let e = Timing::Distance(vec![(0.0, 0.0), (0.0, 2.0)]).build("x").unwrap_err();
        assert_eq!(e.len(), 2);
        assert!(Timing::Speed(vec![(0.0, -1.0), (1.0, 1.0)]).build("x").is_err());
    }
}
