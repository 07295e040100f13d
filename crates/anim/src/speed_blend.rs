//! Clips blended by path speed, their phases synchronized.
//!
//! A speed blend lists clips with the path speed each belongs to, `[("Walk", 1.5),
//! ("Run", 4.0)]`: at speed `v` the two neighbouring entries `i, i+1` are mixed with weight
//! `w = (v - v_i) / (v_{i+1} - v_i)` for the second (clamped: below the first speed the first
//! clip plays alone, above the last the last). The speed is the path speed averaged over
//! `± `[`SPEED_WINDOW`] seconds, so the weights change smoothly where keyed timing changes
//! speed abruptly at a key.
//!
//! All clips play at one normalized phase `φ` (clip `i` at `start_i + frac(φ) · d_i`), so
//! their cycles stay in step through the cross-fade — a foot that is down in the walk is down
//! in the run — and the rate is matched to the blend: `dφ/dt = rate(v̄, v)`. For
//! `MatchSpeed` that rate is `v / S(v̄)` with the blended stride `S = Σ w_i s_i`, where each
//! clip's stride `s_i = v_i · d_i` is the ground it covers in one cycle at its own speed
//! (what Unreal's speed-warped blend spaces assume); for `Fixed(r)` it is `r / Σ w_i d_i`.
//!
//! `φ(t)` is an integral over time; [`PhaseTable`] tabulates it once per object (the
//! distance covered on each step is exact, the rate taken at the step's middle) and extends it
//! by the motion's period, so any wall time is a lookup, scrubbing backwards included.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::animator::{Animator, TrackId};

/// Half-width, seconds, of the window over which the path speed that weights a blend is
/// averaged.
pub const SPEED_WINDOW: f64 = 0.2;

/// One clip of a speed blend: the clip's name and the path speed at which it plays alone
/// (scene units per second; for `MatchSpeed`, the speed at which its feet do not slide when
/// it plays at its own rate: its stride over its duration).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct BlendClip(pub String, pub f64);

/// Which two clips of a blend play at speed `v`, and the second's weight: `(i, i + 1, w)`
/// with `w` in `[0, 1]` (`i + 1` is `i` for a blend of one clip or outside its speeds).
#[must_use]
pub fn blend_weights(speeds: &[f64], v: f64) -> (usize, usize, f64) {
    let n = speeds.len();
    if n < 2 || v.is_nan() || v <= speeds[0] {
        return (0, 0, 0.0);
    }
    if v >= speeds[n - 1] {
        return (n - 1, n - 1, 0.0);
    }
    let i = speeds.partition_point(|&s| s <= v) - 1;
    let w = (v - speeds[i]) / (speeds[i + 1] - speeds[i]);
    (i, i + 1, w.clamp(0.0, 1.0))
}

/// Steps per second of a [`PhaseTable`].
const PHASE_RATE: f64 = 240.0;
/// The most steps one table holds (a longer motion gets longer steps).
const MAX_STEPS: usize = 1 << 20;

/// A tabulated phase `φ(t)`: cycles played by wall time `t`, for a rate that depends on the
/// averaged and the instantaneous path speed.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseTable {
    t0: f64,
    step: f64,
    /// `φ` and the averaged speed ([`Animator::averaged_speed`]) at `t0 + k · step`, side by
    /// side: a frame's lookup of both reads one cache line.
    samples: Vec<[f64; 2]>,
    /// The motion's period and the phase gained over one, for periodic motion.
    period: Option<(f64, f64)>,
    /// The rate where the object stands still (outside a non-periodic motion).
    still: f64,
}

impl PhaseTable {
    /// Tabulates the phase of track `track` of `animator` for `rate(averaged speed, speed)`
    /// in cycles per wall second.
    #[must_use]
    pub fn build(animator: &Animator, track: TrackId, rate: &dyn Fn(f64, f64) -> f64) -> PhaseTable {
        let tr = &animator.tracks()[track.index()];
        let path = &animator.paths()[tr.path()];
        let pb = tr.playback();
        let (start, end) = (path.start(), path.end());
        let still = rate(0.0, 0.0);
        let lap = (end - start) / pb.speed.abs();
        let (t0, span, period) = match pb.period(start, end) {
            Some(p) => (0.0, p, Some(p)),
            None if lap.is_finite() && lap > 0.0 => {
                let legs = match pb.repeat {
                    _ if pb.mode == crate::LoopMode::Once => 1.0,
                    Some(r) => f64::from(r),
                    None => 1.0,
                };
                // From before the start to after the end by the averaging window, where the
                // averaged speed still sees the motion.
                let t0 = pb.offset.min(0.0) - SPEED_WINDOW;
                (t0, pb.offset + legs * lap + SPEED_WINDOW - t0, None)
            }
            _ => (0.0, 0.0, None),
        };
        if !(span.is_finite() && span > 0.0) {
            return PhaseTable { t0: 0.0, step: 1.0, samples: vec![[0.0; 2]], period: None, still };
        }
        let steps = ((span * PHASE_RATE).ceil() as usize).clamp(1, MAX_STEPS);
        let step = span / steps as f64;
        let w = (SPEED_WINDOW / step).ceil().max(1.0) as usize;
        let s: Vec<f64> = (0..steps + 1 + 2 * w)
            .map(|k| animator.distance_travelled(track, t0 + (k as f64 - w as f64) * step))
            .collect();
        let averaged = |k: usize| (s[k + 2 * w] - s[k]) / (2 * w) as f64 / step;
        let mut samples = Vec::with_capacity(steps + 1);
        let mut acc = 0.0;
        samples.push([acc, averaged(0)]);
        for k in 0..steps {
            let v = (s[k + w + 1] - s[k + w]) / step;
            let vbar = 0.5 * (averaged(k) + averaged(k + 1));
            let r = rate(vbar, v);
            acc += if r.is_finite() { r * step } else { 0.0 };
            samples.push([acc, averaged(k + 1)]);
        }
        let period = period.map(|p| (p, acc));
        PhaseTable { t0, step, samples, period, still: if still.is_finite() { still } else { 0.0 } }
    }

    /// Cycles played by wall time `wall` (0 at the table's start: at wall time 0 for a
    /// periodic motion).
    #[must_use]
    pub fn phase(&self, wall: f64) -> f64 {
        self.phase_and_speed(wall).0
    }

    /// The averaged path speed at wall time `wall` (within the table's step of
    /// [`Animator::averaged_speed`]; 0 outside a motion that stops).
    #[must_use]
    pub fn averaged_speed(&self, wall: f64) -> f64 {
        self.phase_and_speed(wall).1
    }

    /// [`Self::phase`] and [`Self::averaged_speed`] at once (one lookup).
    #[must_use]
    pub fn phase_and_speed(&self, wall: f64) -> (f64, f64) {
        let Some((k, f, base, beyond)) = self.locate(wall) else { return (0.0, 0.0) };
        let [p0, v0] = self.samples[k];
        let [p1, v1] = self.samples[(k + 1).min(self.samples.len() - 1)];
        let phase = base + (p0 + f * (p1 - p0)) + beyond * self.still;
        let speed = if self.period.is_none() && beyond != 0.0 { 0.0 } else { v0 + f * (v1 - v0) };
        (phase, speed)
    }

    /// The table interval of `wall`: index, fraction, the phase of the whole periods before
    /// it, and the time beyond the table's ends (outside a non-periodic motion).
    fn locate(&self, wall: f64) -> Option<(usize, f64, f64, f64)> {
        let (mut t, mut base) = (wall - self.t0, 0.0);
        if let Some((p, gain)) = self.period {
            let laps = (t / p).floor();
            (t, base) = (t - laps * p, laps * gain);
        }
        let last = self.samples.len() - 1;
        let x = t / self.step;
        if !x.is_finite() {
            return None;
        }
        if x <= 0.0 {
            return Some((0, 0.0, base, t));
        }
        if x >= last as f64 {
            return Some((last, 0.0, base, t - last as f64 * self.step));
        }
        let k = x as usize;
        Some((k, x - k as f64, base, 0.0))
    }
}

impl Animator {
    /// Track `i`'s path speed at wall time `wall` averaged over `± `[`SPEED_WINDOW`]: the
    /// distance covered in the window over its length (what weights a speed blend).
    #[must_use]
    pub fn averaged_speed(&self, track: TrackId, wall: f64) -> f64 {
        let h = SPEED_WINDOW;
        (self.distance_travelled(track, wall + h) - self.distance_travelled(track, wall - h)) / (2.0 * h)
    }
}

#[cfg(all(test, feature = "scene"))]
mod tests {
    use super::*;
    use crate::Scene;

    #[test]
    fn weights_interpolate_between_neighbouring_speeds() {
        let s = [1.0, 2.0, 4.0];
        assert_eq!(blend_weights(&s, 0.5), (0, 0, 0.0));
        assert_eq!(blend_weights(&s, 1.5), (0, 1, 0.5));
        assert_eq!(blend_weights(&s, 3.0), (1, 2, 0.5));
        assert_eq!(blend_weights(&s, 2.0), (1, 2, 0.0));
        assert_eq!(blend_weights(&s, 9.0), (2, 2, 0.0));
        assert_eq!(blend_weights(&[3.0], 9.0), (0, 0, 0.0));
    }

    fn scene(timing: &str, playback: &str) -> Scene {
        let text = format!(
            r#"(objects: [(name: "a", model: Builtin(Cube), path: (closed: false, keys: [
                (time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0)),
                (time: 3, position: (2, 0, 2)), (time: 4, position: (5, 0, 2))]),
                timing: {timing}, playback: {playback})])"#
        );
        let spec = crate::parse_scene(&text, "t.ron").unwrap();
        Scene::build(&spec, "t.ron", std::path::Path::new(".")).unwrap()
    }

    #[test]
    fn a_constant_stride_gives_distance_over_stride_for_every_playback() {
        for playback in
            ["(mode: PingPong)", "(mode: Loop, speed: -1.5, offset: 0.7)", "(mode: Once, offset: 1)"]
        {
            let s = scene("Keyed", playback);
            let table = PhaseTable::build(&s.animator, TrackId::new(0), &|_, v| v / 0.8);
            for k in -30..200 {
                let t = k as f64 * 0.073;
                let want = (s.animator.distance_travelled(TrackId::new(0), t)
                    - s.animator.distance_travelled(TrackId::new(0), 0.0))
                    / 0.8;
                assert!(
                    (table.phase(t) - want).abs() < 1e-3,
                    "{playback} at {t}: {} vs {want}",
                    table.phase(t)
                );
            }
        }
    }

    #[test]
    fn the_table_holds_the_averaged_speed() {
        for playback in ["(mode: PingPong)", "(mode: Once, offset: 1)"] {
            let s = scene("Keyed", playback);
            let table = PhaseTable::build(&s.animator, TrackId::new(0), &|_, v| v);
            for k in 0..300 {
                let t = -1.0 + k as f64 * 0.0337;
                let want = s.animator.averaged_speed(TrackId::new(0), t);
                let got = table.averaged_speed(t);
                assert!(
                    (got - want).abs() < 0.02 * want.abs().max(1.0),
                    "{playback} at {t}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn a_speed_dependent_rate_matches_a_fine_quadrature() {
        let s = scene("Keyed", "(mode: Loop)");
        let rate = |vbar: f64, v: f64| v / (0.5 + 0.25 * vbar);
        let table = PhaseTable::build(&s.animator, TrackId::new(0), &rate);
        // Reference: the same integral with 100x finer steps, summed directly.
        let n = 400_000;
        let (mut acc, h) = (0.0, 4.0 / n as f64);
        let mut checks = vec![];
        for k in 0..n {
            let (a, b) = (k as f64 * h, (k + 1) as f64 * h);
            let v = (s.animator.distance_travelled(TrackId::new(0), b)
                - s.animator.distance_travelled(TrackId::new(0), a))
                / h;
            let vbar = s.animator.averaged_speed(TrackId::new(0), 0.5 * (a + b));
            acc += rate(vbar, v) * h;
            if (k + 1) % 40_000 == 0 {
                checks.push((b, acc));
            }
        }
        for (t, want) in checks {
            assert!(
                (table.phase(t) - want).abs() < 2e-3 * want.max(1.0),
                "at {t}: {} vs {want}",
                table.phase(t)
            );
            // One period on, one period's gain more.
            let (_, gain) = table.period.unwrap();
            assert!((table.phase(t + 4.0) - want - gain).abs() < 2e-3 * want.max(1.0));
        }
    }
}
