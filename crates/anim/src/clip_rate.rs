//! A model's own clip played while its object follows a path, and the rate it plays at.
//!
//! `Fixed(r)` plays the clip at `r` clip seconds per wall second, looping. `MatchSpeed` ties
//! the clip's phase to the distance travelled along the path: one cycle of the clip per
//! `stride` scene units, so the playback rate is the path speed divided by the clip's ground
//! speed (`stride / clip duration`) at every instant, whatever the timing (keyed, eased,
//! constant speed), and the feet do not slide. The distance is the path length covered so
//! far ([`Animator::distance_travelled`](crate::Animator::distance_travelled)): it grows on
//! the way back of a ping-pong too, so the walk cycle keeps going forward.
//!
//! Instead of one clip, `blend` lists clips by path speed (a walk and a run), cross-faded as
//! the speed changes, with their phases in step ([`crate::speed_blend`]).

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

#[cfg(any(feature = "scene", test))]
use crate::error::Problem;
use crate::speed_blend::BlendClip;

/// How fast a clip plays.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum ClipRate {
    /// Clip seconds per wall second.
    Fixed(f64),
    /// One clip cycle per `stride` scene units travelled along the path. `None` measures
    /// the stride from the clip's root motion (the root's horizontal displacement over one
    /// cycle); an in-place clip needs it given.
    MatchSpeed {
        /// Scene units per clip cycle.
        #[cfg_attr(feature = "serde", serde(default))]
        stride: Option<f64>,
    },
}

/// A clip of the object's model to play while it moves.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ClipSpec {
    /// The model's animation, by name (or index, as text); empty when `blend` is given.
    #[cfg_attr(feature = "serde", serde(default))]
    pub name: String,
    /// How fast it plays; default `Fixed(1.0)`.
    #[cfg_attr(feature = "serde", serde(default = "crate::serde_defaults::fixed_one"))]
    pub rate: ClipRate,
    /// Clips cross-faded by path speed, each with the speed it plays alone at, speeds
    /// increasing: `[("Walk", 1.5), ("Run", 4.0)]`. Instead of `name`.
    #[cfg_attr(feature = "serde", serde(default))]
    pub blend: Vec<BlendClip>,
}

impl ClipSpec {
    /// Checks the values (the clip's name is checked against the model by whoever loads it).
    #[cfg(any(feature = "scene", test))]
    pub(crate) fn problems(&self, at: &str) -> Vec<Problem> {
        let mut out = Vec::new();
        let problem = |at: String, message: String| Problem { at, message };
        match (self.name.trim().is_empty(), self.blend.is_empty()) {
            (true, true) => out.push(problem(
                format!("{at}.name"),
                "must name an animation of the model (or give `blend`)".into(),
            )),
            (false, false) => {
                out.push(problem(format!("{at}.blend"), "give `name` or `blend`, not both".into()))
            }
            _ => {}
        }
        let matched = matches!(self.rate, ClipRate::MatchSpeed { .. });
        for (k, BlendClip(name, speed)) in self.blend.iter().enumerate() {
            let here = format!("{at}.blend[{k}]");
            if name.trim().is_empty() {
                out.push(problem(here.clone(), "must name an animation of the model".into()));
            }
            if !(speed.is_finite() && *speed >= 0.0) {
                out.push(problem(here.clone(), format!("speed must be finite and >= 0, got {speed}")));
            } else if matched && *speed <= 0.0 {
                out.push(problem(
                    here.clone(),
                    "under MatchSpeed a clip's speed is its ground speed and must be positive (an idle clip cannot be speed-matched)".into(),
                ));
            }
            if k > 0 && self.blend[k - 1].1.partial_cmp(speed) != Some(std::cmp::Ordering::Less) {
                out.push(problem(
                    here,
                    format!("speeds must increase: {speed} follows {}", self.blend[k - 1].1),
                ));
            }
        }
        if !self.blend.is_empty() && matches!(self.rate, ClipRate::MatchSpeed { stride: Some(_) }) {
            out.push(problem(
                format!("{at}.rate.stride"),
                "a blend's strides come from its speeds (speed x clip duration); leave it out".into(),
            ));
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
        let phase = Self::cycles(self.rate, wall, travelled, stride, d).rem_euclid(1.0);
        start + if phase.is_finite() { phase * d } else { 0.0 }
    }

    /// Cycles of a clip of duration `duration` played at `rate` by wall time `wall`, after
    /// travelling `travelled` (`MatchSpeed`: `travelled / stride`; `Fixed(r)`:
    /// `wall · r / duration`). Continuous: the clip wraps where it crosses an integer.
    #[must_use]
    pub fn cycles(rate: ClipRate, wall: f64, travelled: f64, stride: f64, duration: f64) -> f64 {
        if duration.is_nan() || duration <= 0.0 {
            return 0.0;
        }
        let c = match rate {
            ClipRate::Fixed(r) => wall * r / duration,
            ClipRate::MatchSpeed { .. } => travelled / stride,
        };
        if c.is_finite() { c } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_rates_loop_and_strides_follow_distance() {
        let walk =
            ClipSpec { name: "Walk".into(), rate: ClipRate::MatchSpeed { stride: Some(1.2) }, blend: vec![] };
        // 0.3 units into a 1.2-unit stride is a quarter of the cycle, whatever the wall time.
        assert!((walk.clip_time(5.0, 0.3, 1.2, 0.0, 0.8) - 0.2).abs() < 1e-12);
        assert!((walk.clip_time(99.0, 1.5, 1.2, 0.0, 0.8) - 0.2).abs() < 1e-12);
        let fixed = ClipSpec { name: "Walk".into(), rate: ClipRate::Fixed(2.0), blend: vec![] };
        assert!((fixed.clip_time(0.5, 0.0, 1.0, 1.0, 2.0) - 1.0).abs() < 1e-12); // one whole cycle
        assert!((fixed.clip_time(0.25, 0.0, 1.0, 1.0, 2.0) - 1.5).abs() < 1e-12);
        let bad =
            ClipSpec { name: " ".into(), rate: ClipRate::MatchSpeed { stride: Some(-1.0) }, blend: vec![] };
        let p = bad.problems("objects[0].clip");
        assert_eq!(p.len(), 2);
        assert_eq!(p[1].at, "objects[0].clip.rate.stride");
        let blend = |b: Vec<(&str, f64)>, rate| ClipSpec {
            name: String::new(),
            rate,
            blend: b.into_iter().map(|(n, s)| BlendClip(n.into(), s)).collect(),
        };
        let matched = ClipRate::MatchSpeed { stride: None };
        assert!(blend(vec![("Walk", 1.0), ("Run", 3.0)], matched).problems("c").is_empty());
        assert!(blend(vec![("Idle", 0.0), ("Walk", 1.0)], ClipRate::Fixed(1.0)).problems("c").is_empty());
        let p = blend(vec![("Idle", 0.0), ("Walk", 1.0), ("Run", 1.0)], matched).problems("c");
        let text: Vec<String> = p.iter().map(|p| format!("{}: {}", p.at, p.message)).collect();
        assert_eq!(text.len(), 2, "{text:?}");
        assert!(text[0].starts_with("c.blend[0]: under MatchSpeed"), "{text:?}");
        assert!(text[1].starts_with("c.blend[2]: speeds must increase: 1 follows 1"), "{text:?}");
        let both = ClipSpec { name: "Walk".into(), ..blend(vec![("Run", 1.0)], matched) };
        assert_eq!(both.problems("c")[0].message, "give `name` or `blend`, not both");
    }
}
