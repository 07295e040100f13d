//! A model's own clip played while its object follows a path, and the rate it plays at.
//!
//! `Fixed(r)` plays the clip at `r` clip seconds per wall second, looping. `MatchSpeed` ties
//! the clip's phase to the distance travelled along the path: one cycle of the clip per
//! `stride` scene units, so the playback rate is the path speed divided by the clip's ground
//! speed (`stride / clip duration`) at every instant, whatever the timing (keyed, eased,
//! constant speed), and the feet do not slide. The distance is the path length covered so
//! far ([`Animator::distance_travelled`](crate::Animator::distance_travelled)): it grows on
//! the way back of a ping-pong too, so the walk cycle keeps going forward.

use serde::{Deserialize, Serialize};

use crate::error::Problem;

/// How fast a clip plays.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ClipRate {
    /// Clip seconds per wall second.
    Fixed(f64),
    /// One clip cycle per `stride` scene units travelled along the path. `None` measures
    /// the stride from the clip's root motion (the root's horizontal displacement over one
    /// cycle); an in-place clip needs it given.
    MatchSpeed {
        /// Scene units per clip cycle.
        #[serde(default)]
        stride: Option<f64>,
    },
}

/// A clip of the object's model to play while it moves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClipSpec {
    /// The model's animation, by name (or index, as text).
    pub name: String,
    /// How fast it plays; default `Fixed(1.0)`.
    #[serde(default = "fixed_one")]
    pub rate: ClipRate,
}

fn fixed_one() -> ClipRate {
    ClipRate::Fixed(1.0)
}

impl ClipSpec {
    /// Checks the values (the clip's name is checked against the model by whoever loads it).
    pub(crate) fn problems(&self, at: &str) -> Vec<Problem> {
        let mut out = Vec::new();
        if self.name.trim().is_empty() {
            out.push(Problem {
                at: format!("{at}.name"),
                message: "must name an animation of the model".into(),
            });
        }
        match self.rate {
            ClipRate::Fixed(r) if !r.is_finite() => {
                out.push(Problem { at: format!("{at}.rate"), message: format!("must be finite, got {r}") })
            }
            ClipRate::MatchSpeed { stride: Some(s) } if !(s.is_finite() && s > 0.0) => out.push(Problem {
                at: format!("{at}.rate.stride"),
                message: format!("must be positive, got {s}"),
            }),
            _ => {}
        }
        out
    }

    /// The clip time in `[start, end]` (a clip of that range, looping) at wall time `wall`
    /// for an object that has travelled `travelled` along its path; `stride` is the one to
    /// use for `MatchSpeed` (given or measured).
    #[must_use]
    pub fn clip_time(&self, wall: f64, travelled: f64, stride: f64, start: f64, end: f64) -> f64 {
        let d = end - start;
        if d.is_nan() || d <= 0.0 {
            return start;
        }
        let cycles = match self.rate {
            ClipRate::Fixed(r) => wall * r / d,
            ClipRate::MatchSpeed { .. } => travelled / stride,
        };
        let phase = cycles.rem_euclid(1.0);
        start + if phase.is_finite() { phase * d } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_rates_loop_and_strides_follow_distance() {
        let walk = ClipSpec { name: "Walk".into(), rate: ClipRate::MatchSpeed { stride: Some(1.2) } };
        // 0.3 units into a 1.2-unit stride is a quarter of the cycle, whatever the wall time.
        assert!((walk.clip_time(5.0, 0.3, 1.2, 0.0, 0.8) - 0.2).abs() < 1e-12);
        assert!((walk.clip_time(99.0, 1.5, 1.2, 0.0, 0.8) - 0.2).abs() < 1e-12);
        let fixed = ClipSpec { name: "Walk".into(), rate: ClipRate::Fixed(2.0) };
        assert!((fixed.clip_time(0.5, 0.0, 1.0, 1.0, 2.0) - 1.0).abs() < 1e-12); // one whole cycle
        assert!((fixed.clip_time(0.25, 0.0, 1.0, 1.0, 2.0) - 1.5).abs() < 1e-12);
        let bad = ClipSpec { name: " ".into(), rate: ClipRate::MatchSpeed { stride: Some(-1.0) } };
        let p = bad.problems("objects[0].clip");
        assert_eq!(p.len(), 2);
        assert_eq!(p[1].at, "objects[0].clip.rate.stride");
    }
}
