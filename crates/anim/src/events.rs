//! Events: named marks on an object's clip ("foot down", "gate", "lap complete") and the
//! playback's end, reported for each step of wall time as the playhead crosses them.
//!
//! An event sits at a clip time `e` in `[start, end]`. With the notation of
//! [`Playback`](crate::Playback) (`D = end - start`, `x = (wall - offset) · |speed|` the
//! distance played), the playhead's position in the clip is a sawtooth (`Loop`), a triangle
//! wave (`PingPong`) or a ramp that stops (`Once`, or a repeat count) in `x`. Cut `x` into
//! *legs* of length `D`: leg `j` covers `[jD, (j+1)D]`, and its local position runs forwards
//! (`Loop`, `Once`, the even legs of `PingPong`) or backwards (the odd legs of `PingPong`). A
//! negative speed mirrors the clip (`l = end - e` instead of `e - start`).
//!
//! An event at local position `l` is crossed in leg `j` at `x = jD + δ`, with `δ = l` on a
//! forward leg and `D - l` on a backward one. Crossings at `δ = 0` (the leg's first instant)
//! count only where the playhead *arrives* there: on the first leg, and on every lap of a
//! `Loop` (the wrap jumps from the end to the start, so the clip's start is reached anew);
//! at a ping-pong turn the instant that ends one leg begins the next, and an event exactly
//! at the turn is crossed once. A step from wall time `t0` to `t1` reports the crossings with
//! `x` in `(x(t0), x(t1)]` — so consecutive steps report each crossing exactly once — in
//! playback order (reversed for a step back in time). A stopping playback reports
//! [`EventKind::Finished`] when a forward step reaches its end; an event at the very start
//! of a stopping playback is crossed when the first step leaves the start (a step from before
//! or at the offset).

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::error::Problem;
use crate::playback::{LoopMode, Playback};

/// The most legs (laps, or ping-pong legs) one step reports crossings for; a step longer than
/// this (a jump of thousands of laps) reports the first [`MAX_EVENT_LEGS`] legs' crossings.
pub const MAX_EVENT_LEGS: u64 = 100_000;

/// An event as a scene writes it: `(time: 2.0, name: "land")` at a clip time, or
/// `(at_key: 3, name: "gate")` at the time of a key of the object's path.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct EventSpec {
    /// The event's name, reported with every crossing.
    pub name: String,
    /// Clip time, seconds (within the path's first and last key times).
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub time: Option<f64>,
    /// Index of a key of the path: the event sits at that key's time.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub at_key: Option<usize>,
}

/// What was crossed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// The event with this index in the object's event list (as written).
    Marker(usize),
    /// A stopping playback (`Once`, or a repeat count) reached its end.
    Finished,
}

/// One crossing: what, and the wall time at which the playhead crossed it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// What was crossed.
    pub kind: EventKind,
    /// The wall time of the crossing, in `(t0, t1]` of the step (`(t1, t0]` for a step back).
    pub wall: f64,
}

/// An object's events, validated against its clip: clip times, sorted for the legs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EventTrack {
    /// `(clip time, index as written)`, sorted by time (stable).
    sorted: Vec<(f64, usize)>,
    names: Vec<String>,
}

impl EventTrack {
    /// Validates `specs` against a clip of `[first, last]` (its first and last key times)
    /// whose path has `keys` keys, the clip time at which the object reaches key `k` being
    /// `key_time(k)` (the key's own time under keyed timing; see
    /// [`Animator::clip_time_at_key`](crate::Animator::clip_time_at_key)). Problems are
    /// located as `events[k]...`.
    pub fn new(
        specs: &[EventSpec],
        [first, last]: [f64; 2],
        keys: usize,
        key_time: &dyn Fn(usize) -> f64,
    ) -> Result<Self, Vec<Problem>> {
        let mut problems = Vec::new();
        let mut sorted = Vec::with_capacity(specs.len());
        for (k, e) in specs.iter().enumerate() {
            let at = |field: &str| format!("events[{k}]{field}");
            if e.name.trim().is_empty() {
                problems.push(Problem { at: at(".name"), message: "must not be empty".into() });
            }
            let time = match (e.time, e.at_key) {
                (Some(_), Some(_)) => {
                    problems
                        .push(Problem { at: at(""), message: "give `time` or `at_key`, not both".into() });
                    continue;
                }
                (None, None) => {
                    problems.push(Problem { at: at(""), message: "needs `time` or `at_key`".into() });
                    continue;
                }
                (Some(t), None) => {
                    if !(t.is_finite() && t >= first && t <= last) {
                        problems.push(Problem {
                            at: at(".time"),
                            message: format!(
                                "{t} is outside the clip, whose keys run from {first} to {last} s"
                            ),
                        });
                        continue;
                    }
                    t
                }
                (None, Some(i)) if i < keys => key_time(i),
                (None, Some(i)) => {
                    problems.push(Problem {
                        at: at(".at_key"),
                        message: format!(
                            "the path has {keys} keys (0..={}), there is no key {i}",
                            keys.saturating_sub(1)
                        ),
                    });
                    continue;
                }
            };
            sorted.push((time, k));
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(Self { sorted, names: specs.iter().map(|e| e.name.clone()).collect() })
    }

    /// The name of event `index` (as written).
    pub fn name(&self, index: usize) -> &str {
        &self.names[index]
    }

    /// Number of events.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// `true` without events.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Appends to `out` every crossing of a step of wall time from `t0` to `t1` by a clip of
    /// `[start, end]` played by `playback`, in playback order (see the module docs). No
    /// allocation beyond `out`'s growth.
    pub fn crossings(
        &self,
        playback: &Playback,
        start: f64,
        end: f64,
        t0: f64,
        t1: f64,
        out: &mut Vec<Crossing>,
    ) {
        self.crossings_with(playback, [start, end], [t0, t1], out, |c| c);
    }

    /// [`crossings`](Self::crossings), each wrapped by `wrap` on its way into `out`.
    pub(crate) fn crossings_with<T>(
        &self,
        playback: &Playback,
        [start, end]: [f64; 2],
        [t0, t1]: [f64; 2],
        out: &mut Vec<T>,
        wrap: impl Fn(Crossing) -> T,
    ) {
        let d = end - start;
        let v = playback.speed.abs();
        if !(d > 0.0 && v > 0.0 && t0.is_finite() && t1.is_finite()) || t0 == t1 {
            return;
        }
        let first = out.len();
        let x_of = |w: f64| (w - playback.offset) * v;
        let (lo, hi) = if t0 < t1 { (x_of(t0), x_of(t1)) } else { (x_of(t1), x_of(t0)) };
        // A stopping playback plays `legs` legs and holds; the others repeat forever.
        let legs = playback.legs();
        let stops = legs.is_some();
        let x_end = legs.map(|n| f64::from(n) * d);
        let (lo, hi) = match x_end {
            Some(xe) => (lo.clamp(0.0, xe), hi.clamp(0.0, xe)),
            None => (lo, hi),
        };
        let wall = |x: f64| playback.offset + x / v;
        let pingpong = playback.mode == LoopMode::PingPong;
        if !self.sorted.is_empty() && hi > lo {
            // (A stopping playback's `lo` is clamped to 0 above, so its first leg is 0.)
            let mut j = (lo / d).floor() as i64;
            let j_last = (hi / d).floor() as i64;
            let j_last = match legs {
                Some(n) => j_last.min(n as i64 - 1),
                None => j_last,
            };
            let mut visited = 0u64;
            while j <= j_last && visited < MAX_EVENT_LEGS {
                let base = j as f64 * d;
                let backward = pingpong && j.rem_euclid(2) == 1;
                let local = |e: f64| if playback.speed < 0.0 { end - e } else { e - start };
                let mut visit = |(e, k): (f64, usize)| {
                    let l = local(e).clamp(0.0, d);
                    let delta = if backward { d - l } else { l };
                    let x = base + delta;
                    // A leg's first instant is an arrival on the first leg and on every lap
                    // of a Loop (after the wrap); at a ping-pong turn it ended the leg before.
                    let arrives = delta > 0.0 || j == 0 || playback.mode == LoopMode::Loop;
                    let inside =
                        (lo < x && x <= hi) || (delta == 0.0 && j == 0 && stops && lo <= 0.0 && hi > 0.0);
                    if arrives && inside {
                        out.push(wrap(Crossing { kind: EventKind::Marker(k), wall: wall(x) }));
                    }
                };
                // In playback order within the leg: by δ ascending.
                let forward_in_clip = (playback.speed >= 0.0) != backward;
                if forward_in_clip {
                    self.sorted.iter().copied().for_each(&mut visit);
                } else {
                    self.sorted.iter().rev().copied().for_each(&mut visit);
                }
                j += 1;
                visited += 1;
            }
        }
        if let Some(xe) = x_end
            && t1 > t0
            && lo < xe
            && xe <= hi
        {
            out.push(wrap(Crossing { kind: EventKind::Finished, wall: wall(xe) }));
        }
        if t1 < t0 {
            out[first..].reverse();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn track(times: &[f64]) -> EventTrack {
        let specs: Vec<EventSpec> = times
            .iter()
            .enumerate()
            .map(|(k, &t)| EventSpec { name: format!("e{k}"), time: Some(t), at_key: None })
            .collect();
        EventTrack::new(&specs, [0.0, 2.0], 3, &|k| k as f64).unwrap()
    }

    fn hits(t: &EventTrack, p: &Playback, t0: f64, t1: f64) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        t.crossings(p, 0.0, 2.0, t0, t1, &mut out);
        out.iter()
            .map(|c| {
                let name = match c.kind {
                    EventKind::Marker(k) => t.name(k).to_string(),
                    EventKind::Finished => "finished".to_string(),
                };
                (name, (c.wall * 1e9).round() / 1e9)
            })
            .collect()
    }

    fn names(v: &[(String, f64)]) -> Vec<&str> {
        v.iter().map(|(n, _)| n.as_str()).collect()
    }

    #[test]
    fn loops_turns_ends_and_reverse() {
        let t = track(&[0.0, 0.5, 2.0]);
        let looped = Playback::default();
        // Two laps in one step: every event of each lap, the end before the next start.
        let h = hits(&t, &looped, 0.25, 4.25);
        assert_eq!(names(&h), ["e1", "e2", "e0", "e1", "e2", "e0"]);
        assert_eq!(h[1].1, 2.0);
        assert_eq!(h[2].1, 2.0);
        // The same steps cut finely give the same crossings.
        let mut fine = Vec::new();
        for k in 0..400 {
            fine.extend(hits(&t, &looped, 0.25 + k as f64 * 0.01, 0.25 + (k + 1) as f64 * 0.01));
        }
        assert_eq!(names(&fine), names(&h));
        // Backwards in time: the reverse order.
        let back = hits(&t, &looped, 4.25, 0.25);
        assert_eq!(names(&back), ["e0", "e2", "e1", "e0", "e2", "e1"]);
        // Ping-pong: the event at the turn (clip end) once per turn.
        let pp = Playback { mode: LoopMode::PingPong, ..Playback::default() };
        assert_eq!(names(&hits(&t, &pp, 0.25, 4.25)), ["e1", "e2", "e1", "e0"]);
        assert_eq!(names(&hits(&t, &pp, 4.25, 4.5)), ["e1"]);
        // Once: the start when leaving it, then the rest, then finished, then nothing.
        let once = Playback { mode: LoopMode::Once, ..Playback::default() };
        assert_eq!(names(&hits(&t, &once, 0.0, 0.1)), ["e0"]);
        assert_eq!(names(&hits(&t, &once, 0.1, 5.0)), ["e1", "e2", "finished"]);
        assert!(hits(&t, &once, 5.0, 9.0).is_empty());
        // Negative speed plays the clip backwards: the end first.
        let reverse = Playback { speed: -1.0, mode: LoopMode::Once, ..Playback::default() };
        assert_eq!(names(&hits(&t, &reverse, -1.0, 3.0)), ["e2", "e1", "e0", "finished"]);
        // A repeat count: two laps at double speed, then finished at wall 2.
        let twice = Playback { speed: 2.0, repeat: Some(2), ..Playback::default() };
        let h = hits(&t, &twice, -1.0, 9.0);
        assert_eq!(names(&h), ["e0", "e1", "e2", "e0", "e1", "e2", "finished"]);
        assert_eq!(h.last().unwrap().1, 2.0);
    }

    #[test]
    fn bad_events_are_located() {
        let spec = |time, at_key| EventSpec { name: "x".into(), time, at_key };
        let e = EventTrack::new(
            &[spec(Some(3.0), None), spec(None, Some(7)), spec(None, None)],
            [0.0, 2.0],
            3,
            &|k| k as f64,
        )
        .unwrap_err();
        assert_eq!(e[0].to_string(), "events[0].time: 3 is outside the clip, whose keys run from 0 to 2 s");
        assert_eq!(e[1].to_string(), "events[1].at_key: the path has 3 keys (0..=2), there is no key 7");
        assert_eq!(e[2].to_string(), "events[2]: needs `time` or `at_key`");
        let ok = EventTrack::new(&[spec(None, Some(1))], [0.0, 2.0], 3, &|k| [0.0, 1.5, 2.0][k]).unwrap();
        assert_eq!(ok.sorted, vec![(1.5, 0)]);
    }

    /// The brute-force reference: the step cut into substeps far shorter than a leg, the
    /// playhead's clip position taken from [`Playback::clip_time`] at each, and every event
    /// between consecutive positions found by sweeping them (split at a wrap or a turn).
    fn brute(times: &[f64], p: &Playback, t0: f64, t1: f64) -> Vec<usize> {
        let (start, end) = (0.0, 2.0);
        let d = end - start;
        let v = p.speed.abs();
        let leg_of = |w: f64| {
            let x = (w - p.offset) * v;
            let x = if p.is_periodic() { x } else { x.max(0.0) };
            (x / d).floor() as i64
        };
        let n = (((t1 - t0).abs() * v / (d / 16.0)).ceil() as usize).max(1) * 4;
        let mut out = Vec::new();
        for s in 0..n {
            let wa = t0 + (t1 - t0) * s as f64 / n as f64;
            let wb = t0 + (t1 - t0) * (s + 1) as f64 / n as f64;
            let (ca, cb) = (p.clip_time(wa, start, end), p.clip_time(wb, start, end));
            let (la, lb) = (leg_of(wa), leg_of(wb));
            // Clip-time sweeps [from, to) in time order.
            let mut sweeps: Vec<(f64, f64)> = Vec::new();
            let held = |w: f64| {
                let legs = match (p.mode, p.repeat) {
                    (LoopMode::Once, _) => 1.0,
                    (_, Some(r)) => r as f64,
                    (_, None) => f64::INFINITY,
                };
                (w - p.offset) * v >= legs * d
            };
            if la == lb || ca == cb || held(wa) || held(wb) {
                sweeps.push((ca, cb));
            } else {
                // One boundary between the samples: a wrap (Loop) or a turn (PingPong).
                let forward = wb > wa;
                let turn_at = if p.mode == LoopMode::PingPong {
                    // The clip end reached between the samples (or the start).
                    let mid_leg = la.max(lb);
                    let turn_is_end = (mid_leg.rem_euclid(2) == 1) == (p.speed >= 0.0);
                    if turn_is_end { end } else { start }
                } else {
                    f64::NAN
                };
                if turn_at.is_nan() {
                    // Loop wrap: forward in time plays to the end and jumps to the start.
                    let (edge_a, edge_b) =
                        if (p.speed >= 0.0) == forward { (end, start) } else { (start, end) };
                    sweeps.push((ca, edge_a));
                    sweeps.push((edge_b, cb));
                } else {
                    sweeps.push((ca, turn_at));
                    sweeps.push((turn_at, cb));
                }
            }
            for (a, b) in sweeps {
                if a == b {
                    continue;
                }
                let mut crossed: Vec<(f64, usize)> = times
                    .iter()
                    .enumerate()
                    .filter(|&(_, &e)| if b > a { a < e && e <= b } else { b <= e && e < a })
                    .map(|(k, &e)| (e, k))
                    .collect();
                crossed.sort_by(|x, y| if b > a { x.0.total_cmp(&y.0) } else { y.0.total_cmp(&x.0) });
                out.extend(crossed.iter().map(|c| c.1));
            }
        }
        out
    }

    proptest! {
        #[test]
        fn crossings_match_a_brute_force_sweep(
            times in prop::collection::vec(0.01..1.99f64, 1..5),
            speed in prop_oneof![0.3..3.0f64, -3.0..-0.3f64],
            offset in -3.0..3.0f64,
            mode in prop_oneof![Just(LoopMode::Loop), Just(LoopMode::PingPong), Just(LoopMode::Once)],
            repeat in prop_oneof![Just(None), (1..4u32).prop_map(Some)],
            t0 in -4.0..8.0f64,
            steps in prop::collection::vec(-0.5..3.0f64, 1..12),
        ) {
            let p = Playback { speed, offset, mode, repeat };
            let t = track(&times);
            let mut w = t0;
            for dt in steps {
                let mut got = Vec::new();
                t.crossings(&p, 0.0, 2.0, w, w + dt, &mut got);
                let got: Vec<usize> = got.iter().filter_map(|c| match c.kind {
                    EventKind::Marker(k) => Some(k),
                    EventKind::Finished => None,
                }).collect();
                let want = brute(&times, &p, w, w + dt);
                prop_assert_eq!(&got, &want, "step {} -> {} with {:?}", w, w + dt, p);
                w += dt;
            }
        }
    }
}
