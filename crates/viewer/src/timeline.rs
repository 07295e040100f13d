//! The window's timeline: how the playhead maps to display time over the content's duration
//! (repeating as a clip would, by kinema-anim's [`Playback`] rule), and how one frame's
//! playhead step splits into steps of display time (for the events crossed).

use std::time::Duration;

use kinema_anim::{LoopMode, Playback};

/// The viewer's own timeline repeats as a clip of the scene's duration would, by
/// kinema-anim's [`Playback`] rule; `L` steps through the modes.
pub(crate) fn next_mode(mode: LoopMode) -> LoopMode {
    match mode {
        LoopMode::Loop => LoopMode::Once,
        LoopMode::Once => LoopMode::PingPong,
        LoopMode::PingPong => LoopMode::Loop,
    }
}

/// Display time for playhead time `t` over `[0, d]`.
pub(crate) fn timeline_time(mode: LoopMode, t: f64, d: f64) -> f64 {
    Playback { mode, ..Playback::default() }.clip_time(t, 0.0, d)
}

/// The steps of display time a playhead step `p0 → p1` makes over a timeline of `[0, d]`
/// repeating by `mode` (the display time being [`timeline_time`]): one per leg crossed, each
/// within one leg, so a wrap from the end to the start is two steps (to `d`, then from 0) and
/// a ping-pong turn is a step up to `d` and one back down. At most 8 legs (a frame does not
/// skip more; a longer jump reports its first 8).
pub(crate) fn timeline_steps(mode: LoopMode, p0: f64, p1: f64, d: f64, out: &mut Vec<(f64, f64)>) {
    out.clear();
    if !(d > 0.0 && p0.is_finite() && p1.is_finite()) || p0 == p1 {
        return;
    }
    let (lo, hi) = (p0.min(p1), p0.max(p1));
    let local = |x: f64, leg: f64| {
        let y = x - leg * d;
        match mode {
            LoopMode::Once => x.clamp(0.0, d),
            LoopMode::Loop => y,
            LoopMode::PingPong if leg.rem_euclid(2.0) == 1.0 => d - y,
            LoopMode::PingPong => y,
        }
    };
    let mut leg = (lo / d).floor();
    while leg * d < hi && out.len() < 8 {
        let (a, b) = (lo.max(leg * d), hi.min((leg + 1.0) * d));
        let step = (local(a, leg), local(b, leg));
        if step.0 != step.1 {
            out.push(if p1 > p0 { step } else { (step.1, step.0) });
        }
        leg += 1.0;
    }
    if p1 < p0 {
        out.reverse();
    }
}

/// How long an event stays lit on the timeline panel.
pub(crate) const EVENT_FLASH: Duration = Duration::from_millis(1500);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn playhead_steps_split_at_wraps_and_turns() {
        let mut out = Vec::new();
        timeline_steps(LoopMode::Loop, 0.5, 0.7, 2.0, &mut out);
        assert_eq!(out, [(0.5, 0.7)]);
        timeline_steps(LoopMode::Loop, 1.9, 2.3, 2.0, &mut out);
        assert_eq!(out.len(), 2);
        assert!(
            (out[0].0 - 1.9).abs() < 1e-12
                && out[0].1 == 2.0
                && out[1].0 == 0.0
                && (out[1].1 - 0.3).abs() < 1e-12
        );
        timeline_steps(LoopMode::PingPong, 1.9, 2.3, 2.0, &mut out);
        assert!(out[0].1 == 2.0 && out[1].0 == 2.0 && (out[1].1 - 1.7).abs() < 1e-12, "{out:?}");
        timeline_steps(LoopMode::Once, 1.9, 5.0, 2.0, &mut out);
        assert_eq!(out.len(), 1);
        assert!((out[0].0 - 1.9).abs() < 1e-12 && out[0].1 == 2.0);
        // Backwards (a negative rate): the same steps reversed.
        timeline_steps(LoopMode::Loop, 2.3, 1.9, 2.0, &mut out);
        assert!((out[0].0 - 0.3).abs() < 1e-12 && out[0].1 == 0.0 && out[1].0 == 2.0);
        // Every step's display times agree with the timeline's own mapping at its ends.
        for mode in [LoopMode::Loop, LoopMode::PingPong, LoopMode::Once] {
            timeline_steps(mode, 0.3, 5.1, 2.0, &mut out);
            assert!((out[0].0 - timeline_time(mode, 0.3, 2.0)).abs() < 1e-12);
            assert!(
                (out.last().unwrap().1 - timeline_time(mode, 5.1, 2.0)).abs() < 1e-12,
                "{mode:?} {out:?}"
            );
        }
    }

    #[test]
    fn loop_modes_wrap_the_timeline() {
        assert_eq!(timeline_time(LoopMode::Loop, 5.5, 2.0), 1.5);
        assert_eq!(timeline_time(LoopMode::Once, 5.5, 2.0), 2.0);
        assert_eq!(timeline_time(LoopMode::PingPong, 3.5, 2.0), 0.5);
        assert_eq!(next_mode(next_mode(next_mode(LoopMode::Loop))), LoopMode::Loop);
    }
}
