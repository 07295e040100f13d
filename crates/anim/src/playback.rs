//! Playback: from wall-clock time to clip time.
//!
//! With clip range `[start, end]` of duration `D`, speed `v`, offset `o` and
//! `x = (wall - o) · |v|` (the distance played so far):
//!
//! - `Once`: `x` clamped to `[0, D]` — before the offset the first pose, after the end the
//!   last pose is held;
//! - `Loop`: `x mod D`, after `repeat` laps (if set) the last pose is held;
//! - `PingPong`: a triangle wave `0 → D → 0 → ...`, each leg counting as one repeat.
//!
//! **The offset of an endless loop is a phase.** A `Loop` or `PingPong` without a repeat
//! count is periodic for all wall times: before `o` it is already playing (`x < 0` wraps like
//! any other `x`), so a swarm of copies with staggered offsets starts spread along its path
//! and the scene is periodic from `t = 0` (as Unity's SplineAnimate start offset behaves, and
//! as a looping glTF clip can show). With `Once` or a repeat count the offset is a delay:
//! the first pose is held until `o`.
//!
//! A negative speed plays the clip backwards: clip time is `end - x'` instead of
//! `start + x'`. All arithmetic is in `f64`; a lap is taken exactly (the value of
//! `rem_euclid`, by an error-free product instead of the slow software `fmod`), so
//! `t = 1e7 s` gives the same pose as `t mod D`.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// How a clip repeats.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum LoopMode {
    /// Play once and hold the last pose.
    Once,
    /// Start over at the end.
    #[default]
    Loop,
    /// Play forward, then backward, and so on.
    PingPong,
}

impl LoopMode {
    /// The mode's name as a scene writes it (`"Loop"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            LoopMode::Once => "Once",
            LoopMode::Loop => "Loop",
            LoopMode::PingPong => "PingPong",
        }
    }
}

/// Playback settings of one animated object.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Playback {
    /// Clip seconds per wall second; negative plays backwards. Default 1.
    #[cfg_attr(feature = "serde", serde(default = "crate::serde_defaults::one"))]
    pub speed: f64,
    /// Wall time at which the clip starts. Default 0.
    #[cfg_attr(feature = "serde", serde(default))]
    pub offset: f64,
    /// Repeat mode. Default `Loop`.
    #[cfg_attr(feature = "serde", serde(default))]
    pub mode: LoopMode,
    /// Number of laps (legs for `PingPong`) before holding; `None` repeats forever.
    #[cfg_attr(feature = "serde", serde(default))]
    pub repeat: Option<u32>,
}

impl Default for Playback {
    fn default() -> Self {
        Playback { speed: 1.0, offset: 0.0, mode: LoopMode::Loop, repeat: None }
    }
}

impl Playback {
    /// Clip time in `[start, end]` at wall time `wall`.
    #[inline(always)]
    #[must_use]
    pub fn clip_time(&self, wall: f64, start: f64, end: f64) -> f64 {
        let d = end - start;
        if d.is_nan() || d <= 0.0 || !wall.is_finite() {
            return start;
        }
        let x = (wall - self.offset) * self.speed.abs();
        // Endless loops are periodic in x (the offset is a phase); the others wait at 0.
        let x = if self.is_periodic() { x } else { x.max(0.0) };
        let laps = x / d;
        let held = self.repeat.is_some_and(|r| laps >= r as f64);
        let local = match self.mode {
            LoopMode::Once => x.min(d),
            LoopMode::Loop if held => d,
            LoopMode::Loop => wrap(x, d),
            LoopMode::PingPong => {
                if held {
                    // Hold where the last leg ended: at the end after an odd count of legs.
                    if self.repeat.unwrap_or(0) % 2 == 1 { d } else { 0.0 }
                } else {
                    let y = wrap(x, 2.0 * d);
                    if y <= d { y } else { 2.0 * d - y }
                }
            }
        };
        if self.speed < 0.0 { end - local } else { start + local }
    }

    /// Whether the motion repeats forever (`Loop` or `PingPong` without a repeat count): then
    /// it is periodic in wall time for all times, the offset being a phase.
    #[inline]
    #[must_use]
    pub fn is_periodic(&self) -> bool {
        self.repeat.is_none() && !matches!(self.mode, LoopMode::Once)
    }

    /// How many legs (laps; ping-pong legs) it plays before holding: 1 for `Once`, the repeat
    /// count for the others, `None` when it repeats forever ([`is_periodic`](Self::is_periodic)).
    #[inline]
    #[must_use]
    pub fn legs(&self) -> Option<u32> {
        match (self.mode, self.repeat) {
            (LoopMode::Once, _) => Some(1),
            (_, r) => r,
        }
    }

    /// The wall-time period of a clip of `[start, end]` played this way: one lap `D / |v|`
    /// for `Loop`, two (there and back) for `PingPong`; `None` when the motion is not
    /// periodic (`Once`, a repeat count, zero speed, an empty clip).
    #[must_use]
    pub fn period(&self, start: f64, end: f64) -> Option<f64> {
        let (d, v) = (end - start, self.speed.abs());
        if !(self.is_periodic() && d > 0.0 && v > 0.0) {
            return None;
        }
        let lap = d / v;
        let period = if self.mode == LoopMode::PingPong { 2.0 * lap } else { lap };
        period.is_finite().then_some(period)
    }

    /// The wall times in `(0, until)` at which a clip of `[start, end]` starts, wraps, turns
    /// or stops: between two of them clip time is affine in wall time (what an export must
    /// put a key at). At most [`MAX_LAPS`]` + 1` times are listed.
    #[must_use]
    pub fn breaks(&self, start: f64, end: f64, until: f64) -> Vec<f64> {
        let d = end - start;
        let v = self.speed.abs();
        let mut out = Vec::new();
        if d.is_nan() || d <= 0.0 || v == 0.0 {
            return out;
        }
        let o = self.offset;
        let lap = d / v;
        // Laps are counted from the offset; an endless loop also wrapped before it.
        let (first, laps) = match (self.mode, self.repeat) {
            (LoopMode::Once, _) => (0, 1),
            (_, Some(r)) => (0, r as i64),
            (_, None) => {
                let first = (-o / lap).floor() as i64;
                (first, ((until - o) / lap).ceil().max(0.0) as i64 + 1)
            }
        };
        for k in first..=laps {
            let w = o + k as f64 * lap;
            if w >= until || out.len() > MAX_LAPS {
                break;
            }
            if w > 0.0 {
                out.push(w);
            }
        }
        out
    }
}

/// The most laps [`Playback::breaks`] lists; an export of more laps than this is refused
/// (the file would be huge).
pub const MAX_LAPS: usize = 100_000;

/// `x mod d` in `[0, d)` for any finite `x` (an endless loop before its offset has `x < 0`).
#[inline(always)]
fn wrap(x: f64, d: f64) -> f64 {
    if x >= 0.0 {
        rem(x, d)
    } else {
        let r = x.rem_euclid(d);
        if r >= d { 0.0 } else { r }
    }
}

/// `x mod d` for `x >= 0` and `d > 0`, finite: exactly `x.rem_euclid(d)`, without the bit-by-bit
/// long division of the software `fmod` behind `%` (its cost grows with `log2(x / d)`).
///
/// With `q = floor(x / d)` (possibly one off after rounding), `q d = p + e` exactly (Dekker's
/// error-free product, no FMA needed), and `r = (x - p) - e`: `x - p` is exact by Sterbenz's
/// lemma (`p` is within a factor 2 of `x` once `q >= 1`), and `x - q d` is a multiple of
/// `ulp(d)` below `d` in magnitude, hence representable, so the last subtraction is exact too.
/// A one-off `q` is corrected by adding or subtracting `d`, again exactly. Quotients beyond
/// `2^52` (where `q` itself may not be the integer intended) take `rem_euclid`.
#[inline(always)]
pub(crate) fn rem(x: f64, d: f64) -> f64 {
    if x < d {
        return x;
    }
    let q = (x / d).floor();
    if !(q < 4_503_599_627_370_496.0 && x < 1e290 && d > 1e-290) {
        return x.rem_euclid(d);
    }
    let p = q * d;
    let split = |a: f64| {
        let c = 134_217_729.0 * a; // 2^27 + 1
        let hi = c - (c - a);
        (hi, a - hi)
    };
    let ((qh, ql), (dh, dl)) = (split(q), split(d));
    let e = ((qh * dh - p) + qh * dl + ql * dh) + ql * dl;
    let r = (x - p) - e;
    if r < 0.0 {
        r + d
    } else if r >= d {
        r - d
    } else {
        r
    }
}

/// A playhead: wall time advanced by frame deltas, with play/pause and a rate.
///
/// The time is accumulated with compensated (Kahan) summation, so a million frames of
/// `1/60 s` add up to `16666.666…` to within a few ulps instead of drifting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Player {
    time: f64,
    compensation: f64,
    /// Whether `advance` moves the playhead.
    pub playing: bool,
    /// Wall seconds per real second (the viewer's speed control).
    pub rate: f64,
}

impl Default for Player {
    fn default() -> Self {
        Player { time: 0.0, compensation: 0.0, playing: true, rate: 1.0 }
    }
}

impl Player {
    /// The current wall time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Moves the playhead by `dt · rate` when playing.
    pub fn advance(&mut self, dt: f64) {
        if self.playing && dt.is_finite() {
            let y = dt * self.rate - self.compensation;
            let t = self.time + y;
            self.compensation = (t - self.time) - y;
            self.time = t;
        }
    }

    /// Jumps to wall time `t`.
    pub fn seek(&mut self, t: f64) {
        if t.is_finite() {
            self.time = t;
            self.compensation = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pb(speed: f64, mode: LoopMode, repeat: Option<u32>) -> Playback {
        Playback { speed, offset: 0.0, mode, repeat }
    }

    #[test]
    fn modes() {
        let once = pb(1.0, LoopMode::Once, None);
        assert_eq!(once.clip_time(-1.0, 2.0, 4.0), 2.0);
        assert_eq!(once.clip_time(1.0, 2.0, 4.0), 3.0);
        assert_eq!(once.clip_time(9.0, 2.0, 4.0), 4.0);
        let lp = pb(1.0, LoopMode::Loop, None);
        assert_eq!(lp.clip_time(5.0, 0.0, 2.0), 1.0);
        let lp2 = pb(1.0, LoopMode::Loop, Some(2));
        assert_eq!(lp2.clip_time(3.0, 0.0, 2.0), 1.0);
        assert_eq!(lp2.clip_time(5.0, 0.0, 2.0), 2.0);
        let pp = pb(1.0, LoopMode::PingPong, None);
        assert_eq!(pp.clip_time(1.5, 0.0, 2.0), 1.5);
        assert_eq!(pp.clip_time(2.5, 0.0, 2.0), 1.5);
        assert_eq!(pp.clip_time(4.5, 0.0, 2.0), 0.5);
        let back = pb(-2.0, LoopMode::Loop, None);
        assert_eq!(back.clip_time(0.25, 0.0, 2.0), 1.5);
        let off = Playback { offset: 10.0, ..pb(1.0, LoopMode::Once, None) };
        assert_eq!(off.clip_time(10.5, 0.0, 2.0), 0.5);
        assert_eq!(off.clip_time(3.0, 0.0, 2.0), 0.0); // a delay: waits at the start
    }

    #[test]
    fn an_endless_loop_offset_is_a_phase() {
        // Loop of 2 s offset by 0.5 s: at t = 0 it is 1.5 s into its lap (already playing).
        let lp = Playback { offset: 0.5, ..pb(1.0, LoopMode::Loop, None) };
        assert_eq!(lp.clip_time(0.0, 0.0, 2.0), 1.5);
        assert_eq!(lp.clip_time(0.25, 0.0, 2.0), 1.75);
        assert_eq!(lp.clip_time(0.5, 0.0, 2.0), 0.0);
        let pp = Playback { offset: 1.0, ..pb(2.0, LoopMode::PingPong, None) };
        // x = (t - 1) · 2; at t = 0, x = -2 ≡ 6 (mod 8 = 2 legs of 4): 8 - 6 = 2 on the way back.
        assert_eq!(pp.clip_time(0.0, 0.0, 4.0), 2.0);
        // Periodic from t = 0 with the period the mode gives.
        for (p, start, end) in [(lp, 0.0, 2.0), (pp, 0.0, 4.0)] {
            let period = p.period(start, end).unwrap();
            for k in 0..40 {
                let t = k as f64 * 0.173;
                assert!((p.clip_time(t, start, end) - p.clip_time(t + period, start, end)).abs() < 1e-12);
            }
        }
        assert_eq!(lp.period(0.0, 2.0), Some(2.0));
        assert_eq!(pp.period(0.0, 4.0), Some(4.0)); // two legs of 2 s
        // Repeats and Once keep the delay meaning and have no period.
        let counted = Playback { offset: 3.0, ..pb(1.0, LoopMode::Loop, Some(2)) };
        assert_eq!(counted.clip_time(1.0, 0.0, 2.0), 0.0);
        assert_eq!(counted.period(0.0, 2.0), None);
        assert_eq!(pb(1.0, LoopMode::Once, None).period(0.0, 2.0), None);
    }

    #[test]
    fn breaks_of_a_phased_loop_include_wraps_before_the_offset() {
        let lp = Playback { offset: 2.5, ..pb(1.0, LoopMode::Loop, None) };
        assert_eq!(lp.breaks(0.0, 1.0, 4.0), vec![0.5, 1.5, 2.5, 3.5]);
        let delayed = Playback { offset: 2.5, ..pb(1.0, LoopMode::Loop, Some(1)) };
        assert_eq!(delayed.breaks(0.0, 1.0, 4.0), vec![2.5, 3.5]);
    }

    #[test]
    fn long_playback_is_exact() {
        let lp = pb(1.0, LoopMode::Loop, None);
        let t = lp.clip_time(1e7 + 0.25, 0.0, 2.0);
        assert!((t - 0.25).abs() < 1e-8, "{t}");
        let t = lp.clip_time(1e9 + 0.5, 0.0, 3.0);
        assert!((t - (1e9f64 + 0.5).rem_euclid(3.0)).abs() < 1e-12);
    }

    proptest::proptest! {
        #[test]
        fn rem_is_rem_euclid(x in 0.0..1e12f64, d in 1e-6..1e4f64, scale in -20i32..20) {
            let x = x * 2f64.powi(scale);
            proptest::prop_assert_eq!(rem(x, d), x.rem_euclid(d), "x = {:e}, d = {:e}", x, d);
        }
    }

    #[test]
    fn rem_at_the_edges() {
        // Quotients that round up to an integer, exact multiples, huge and tiny ratios.
        let d = 0.1;
        for k in 1..100_000u32 {
            let x = k as f64 * d;
            for x in [x, f64::from_bits(x.to_bits() - 1), f64::from_bits(x.to_bits() + 1)] {
                assert_eq!(rem(x, d), x.rem_euclid(d), "x = {x:e}");
            }
        }
        for (x, d) in [(1e300, 3.0), (5e15, 1e-300), (1e20, 0.7), (2.0, 2.0), (0.0, 1.0), (1e-310, 1e-308)] {
            assert_eq!(rem(x, d), x.rem_euclid(d), "x = {x:e}, d = {d:e}");
        }
    }

    #[test]
    fn player_accumulates_without_drift() {
        let mut p = Player::default();
        for _ in 0..1_000_000 {
            p.advance(1.0 / 60.0);
        }
        assert!((p.time() - 1_000_000.0 / 60.0).abs() < 1e-9, "{}", p.time());
        p.playing = false;
        p.advance(1.0);
        assert!((p.time() - 1_000_000.0 / 60.0).abs() < 1e-9);
        p.seek(3.0);
        assert_eq!(p.time(), 3.0);
    }
}
