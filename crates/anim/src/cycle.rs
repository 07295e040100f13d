//! How long a scene's motion lasts before it repeats: the span a looping player (a glTF
//! viewer, the window's timeline) must show for the loop to be seamless.
//!
//! Each track repeating forever has a period ([`Playback::period`]: one lap for `Loop`, there
//! and back for `PingPong`); the scene's cycle is the least common multiple of those periods,
//! found among the multiples of the longest one up to [`MAX_CYCLE`]. Tracks that stop
//! (`Once`, a repeat count) end at their offset plus their laps; the cycle is stretched to a
//! multiple of the periodic part that covers them too, and the scene is then not periodic
//! (a looping player restarts those tracks).

use crate::playback::{LoopMode, Playback};

/// The longest cycle looked for, seconds (10 minutes); periods without a common multiple
/// within it give the longest period instead, and the cycle says so.
pub const MAX_CYCLE: f64 = 600.0;

/// The length of a scene's motion and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Cycle {
    /// Seconds.
    pub duration: f64,
    /// Whether the motion on `[0, duration]`, looped, is the scene's motion for all times.
    pub periodic: bool,
    /// Why this duration, in words (for reports).
    pub reason: String,
}

/// The cycle of tracks given as `(playback, clip length)`.
pub(crate) fn cycle_of(tracks: impl IntoIterator<Item = (Playback, f64)>) -> Cycle {
    let mut periods: Vec<f64> = Vec::new();
    let mut end = 0.0f64;
    for (pb, d) in tracks {
        if let Some(p) = pb.period(0.0, d) {
            periods.push(p);
        } else if pb.speed != 0.0 && d > 0.0 {
            let lap = d / pb.speed.abs();
            let laps = match (pb.mode, pb.repeat) {
                (LoopMode::Once, _) => 1.0,
                (_, Some(r)) => r as f64,
                (_, None) => 1.0,
            };
            let e = pb.offset.max(0.0) + lap * laps;
            if e.is_finite() {
                end = end.max(e);
            }
        }
    }
    periods.sort_by(f64::total_cmp);
    periods.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
    let finite =
        if end > 0.0 { format!("; the last stopping track ends at {}", secs(end)) } else { String::new() };
    let Some(&longest) = periods.last() else {
        return if end > 0.0 {
            Cycle { duration: end, periodic: false, reason: format!("no track repeats forever{finite}") }
        } else {
            Cycle { duration: 1.0, periodic: true, reason: "nothing moves".into() }
        };
    };
    let list = periods.iter().take(6).map(|&p| secs(p)).collect::<Vec<_>>().join(", ");
    let more = if periods.len() > 6 { format!(" and {} more", periods.len() - 6) } else { String::new() };
    let lcm = common_multiple(&periods, longest);
    let (base, why) = match lcm {
        Some(l) if periods.len() == 1 => (l, format!("one period ({list})")),
        Some(l) => (l, format!("the least common multiple of the periods {list}{more}")),
        None => (
            longest,
            format!("the longest period: {list}{more} have no common multiple within {}", secs(MAX_CYCLE)),
        ),
    };
    if end > base {
        let k = (end / base - 1e-9).ceil();
        Cycle {
            duration: k * base,
            periodic: false,
            reason: format!("{k} × {}, {why}, covering the tracks that stop{finite}", secs(base)),
        }
    } else {
        Cycle {
            duration: base,
            periodic: lcm.is_some() && end == 0.0,
            reason: format!("{}: {why}{finite}", secs(base)),
        }
    }
}

/// The smallest multiple of `longest` up to [`MAX_CYCLE`] that every period divides (to a
/// relative 1e-9).
fn common_multiple(periods: &[f64], longest: f64) -> Option<f64> {
    let most = (MAX_CYCLE / longest).floor().max(1.0) as u64;
    (1..=most.min(1_000_000)).map(|m| m as f64 * longest).find(|&l| {
        periods.iter().all(|&p| {
            let q = l / p;
            (q - q.round()).abs() <= 1e-9 * q.max(1.0)
        })
    })
}

fn secs(x: f64) -> String {
    format!("{} s", (x * 1e6).round() / 1e6)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pb(mode: LoopMode, speed: f64, offset: f64, repeat: Option<u32>) -> Playback {
        Playback { speed, offset, mode, repeat }
    }

    #[test]
    fn ping_pong_needs_two_laps_and_mixed_periods_their_lcm() {
        let c = cycle_of([(pb(LoopMode::PingPong, 1.0, 0.0, None), 5.0)]);
        assert_eq!(c.duration, 10.0);
        assert!(c.periodic, "{c:?}");
        let c =
            cycle_of([(pb(LoopMode::Loop, 1.0, 0.0, None), 4.0), (pb(LoopMode::Loop, 2.0, 0.3, None), 12.0)]);
        assert_eq!(c.duration, 12.0, "{c:?}"); // 4 and 6
        let c = cycle_of([
            (pb(LoopMode::Loop, 1.0, 0.0, None), 1.5),
            (pb(LoopMode::PingPong, 1.0, 0.0, None), 1.0),
        ]);
        assert_eq!(c.duration, 6.0, "{c:?}"); // 1.5 and 2
        assert!(c.reason.contains("least common multiple"), "{}", c.reason);
    }

    #[test]
    fn incommensurable_periods_fall_back_to_the_longest() {
        let c = cycle_of([
            (pb(LoopMode::Loop, 1.0, 0.0, None), 1.0),
            (pb(LoopMode::Loop, 1.0, 0.0, None), 2f64.sqrt()),
        ]);
        assert_eq!(c.duration, 2f64.sqrt());
        assert!(!c.periodic);
        assert!(c.reason.contains("no common multiple"), "{}", c.reason);
    }

    #[test]
    fn stopping_tracks_stretch_the_cycle() {
        let c =
            cycle_of([(pb(LoopMode::Loop, 1.0, 0.0, None), 2.0), (pb(LoopMode::Once, 1.0, 3.0, None), 4.0)]);
        assert_eq!(c.duration, 8.0, "{c:?}"); // ends at 7: four laps of 2
        assert!(!c.periodic);
        let c = cycle_of([(pb(LoopMode::Once, 2.0, 1.0, None), 4.0)]);
        assert_eq!(c.duration, 3.0);
        let c = cycle_of([(pb(LoopMode::Loop, 0.0, 0.0, None), 4.0)]);
        assert_eq!(c.reason, "nothing moves");
    }
}
