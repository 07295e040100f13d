//! Orientation: the rotation of an object at a point of its path.
//!
//! Every mode yields a unit quaternion for every input — also on vertical tangents parallel
//! to `up`, straight runs, stops at repeated keys and closed seams (the frames underneath
//! come from `kinema-curve`, which never returns a NaN frame).
//!
//! Models are authored facing different ways: `forward` and `model_up` name the model's
//! own axes (glTF models face `+Z` with `+Y` up, the defaults), and the rotation maps them
//! onto the path's frame.

use glam::{DMat3, DQuat, DVec3, Mat3A};
use kinema_curve::rotation::slerp;
use kinema_curve::{UniformBSpline, perpendicular};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::error::Problem;
use crate::path::MotionPath;

/// Which frame a following object uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum FrameKind {
    /// Rotation-minimizing frames (no twist about the tangent; the default).
    #[default]
    RotationMinimizing,
    /// The Frenet frame: the model's up axis points to the centre of curvature, and flips at
    /// inflections (shown for comparison).
    Frenet,
}

/// Banking into turns: a roll about the tangent of `atan(a_lat / g)` scaled by `strength`,
/// where `a_lat` is the lateral acceleration of the motion ([`GRAVITY`] is `g`), limited to
/// `max_deg`. The lateral acceleration is averaged over `u ± `[`BANK_WINDOW`] to smooth the
/// roll.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Bank {
    /// The largest roll, in degrees.
    pub max_deg: f64,
    /// Scale of the physical roll angle (1 = a coordinated turn at g = 9.81).
    #[cfg_attr(feature = "serde", serde(default = "crate::serde_defaults::one"))]
    pub strength: f64,
}

/// The `g` of banking's coordinated-turn angle `atan(a_lat / g)`, in scene units per second²
/// (9.81: metres and seconds).
pub const GRAVITY: f64 = 9.81;

/// Banking averages the path's acceleration `S''` at `u - BANK_WINDOW`, `u` and
/// `u + BANK_WINDOW`.
pub const BANK_WINDOW: f64 = 0.1;

/// A validated [`Bank`]: the one implementation of the banking rule, used by the per-track
/// and the staged batch evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BankRule {
    /// The largest roll, radians.
    max: f64,
    strength: f64,
}

impl BankRule {
    /// `S''` averaged over the banking window around `u`, given `S''(u)` (which callers
    /// usually have at hand).
    #[inline]
    pub(crate) fn mean_acceleration(curve: &UniformBSpline<DVec3>, u: f64, here: DVec3) -> DVec3 {
        (curve.acceleration(u - BANK_WINDOW) + here + curve.acceleration(u + BANK_WINDOW)) / 3.0
    }

    /// The roll angle (radians) for a lateral acceleration of `a_lat`.
    #[inline]
    pub(crate) fn roll(&self, a_lat: f64) -> f64 {
        (self.strength * (a_lat / GRAVITY).atan()).clamp(-self.max, self.max)
    }

    /// [`Self::roll`] in `f32`, for the batch stages: `a_lat` and the result in `f32`.
    #[inline]
    pub(crate) fn roll_f32(&self, a_lat: f32) -> f32 {
        let max = self.max as f32;
        (self.strength as f32 * (a_lat * (1.0 / GRAVITY as f32)).atan()).clamp(-max, max)
    }
}

/// What a `LookAt` object looks at.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum Target {
    /// A fixed point.
    Point(DVec3),
    /// Another object of the scene, by name (a scene resolves it to the object's track).
    Object(String),
    /// Another track of the animator, by handle: how code names a target (scene files name
    /// objects).
    #[cfg_attr(feature = "serde", serde(skip))]
    Track(crate::TrackId),
}

/// How an object is oriented.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum Orientation {
    /// A fixed rotation, quaternion `(x, y, z, w)` (normalised on load).
    Fixed(DQuat),
    /// Rotation keys `(time, quaternion)`: slerp on the shortest arc, or with `smooth` the C1
    /// spherical spline `squad`.
    Keyed {
        /// Keys with increasing times.
        keys: Vec<(f64, DQuat)>,
        /// Use squad instead of slerp.
        #[cfg_attr(feature = "serde", serde(default))]
        smooth: bool,
    },
    /// Face along the path.
    Follow {
        /// World up, used to seed the frames and where the tangent is vertical.
        #[cfg_attr(feature = "serde", serde(default = "crate::serde_defaults::y"))]
        up: DVec3,
        /// Rotation-minimizing (default) or Frenet.
        #[cfg_attr(feature = "serde", serde(default))]
        frame: FrameKind,
        /// Optional banking into turns.
        #[cfg_attr(feature = "serde", serde(default))]
        bank: Option<Bank>,
        /// The model's forward axis (default `+Z`).
        #[cfg_attr(feature = "serde", serde(default = "crate::serde_defaults::z"))]
        forward: DVec3,
        /// The model's up axis (default `+Y`).
        #[cfg_attr(feature = "serde", serde(default = "crate::serde_defaults::y"))]
        model_up: DVec3,
    },
    /// Face a point or another object (a centre of interest).
    LookAt {
        /// What to look at.
        target: Target,
        /// World up.
        #[cfg_attr(feature = "serde", serde(default = "crate::serde_defaults::y"))]
        up: DVec3,
        /// The model's forward axis (default `+Z`).
        #[cfg_attr(feature = "serde", serde(default = "crate::serde_defaults::z"))]
        forward: DVec3,
        /// The model's up axis (default `+Y`).
        #[cfg_attr(feature = "serde", serde(default = "crate::serde_defaults::y"))]
        model_up: DVec3,
    },
}

impl Default for Orientation {
    fn default() -> Self {
        Orientation::Follow {
            up: DVec3::Y,
            frame: FrameKind::default(),
            bank: None,
            forward: DVec3::Z,
            model_up: DVec3::Y,
        }
    }
}

/// The validated form of an [`Orientation`]; `LookAt` targets resolved to object indices.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum OrientMap {
    Fixed(DQuat),
    Keyed { times: Vec<f64>, quats: Vec<DQuat>, controls: Option<Vec<DQuat>> },
    Follow { up: DVec3, frame: FrameKind, bank: Option<BankRule>, model_t: DMat3, model_t32: Mat3A },
    LookAt { target: TargetRef, up: DVec3, model_t: DMat3 },
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) enum TargetRef {
    Point(DVec3),
    Object(usize),
}

/// The transpose of the model basis `[forward, up, forward × up]` (orthonormalised).
fn model_basis(forward: DVec3, up: DVec3, at: &str, problems: &mut Vec<Problem>) -> DMat3 {
    let f = forward.normalize_or_zero();
    let u = up - f * f.dot(up);
    if f == DVec3::ZERO || !f.is_finite() || u.length() < 1e-6 * up.length().max(1e-300) || !u.is_finite() {
        problems.push(Problem {
            at: at.to_string(),
            message: format!("forward {forward} and model_up {up} must be non-zero and not parallel"),
        });
        return DMat3::IDENTITY;
    }
    let u = u.normalize();
    DMat3::from_cols(f, u, f.cross(u)).transpose()
}

fn unit_quat(q: DQuat, at: String, problems: &mut Vec<Problem>) -> DQuat {
    let l = q.length();
    if !(l > 1e-12 && l.is_finite()) {
        problems.push(Problem { at, message: format!("{q} is not a rotation (zero or non-finite)") });
        return DQuat::IDENTITY;
    }
    q / l
}

/// The rotation matrix taking the model basis onto `[a, b, a × b]` (a, b orthonormal).
#[inline]
fn rotation(a: DVec3, b: DVec3, model_t: &DMat3) -> DMat3 {
    DMat3::from_cols(a, b, a.cross(b)) * *model_t
}

impl Orientation {
    /// The model's forward axis as this orientation sees it (`forward` of `Follow` and
    /// `LookAt`; `+Z` otherwise): what a keyed roll turns about.
    pub fn model_forward(&self) -> DVec3 {
        match self {
            Orientation::Follow { forward, .. } | Orientation::LookAt { forward, .. } => *forward,
            _ => DVec3::Z,
        }
    }

    /// Validates. A `LookAt` target names a track by handle; an object name left unresolved
    /// (no such object in the scene) is a problem.
    pub(crate) fn build(&self, at: &str) -> Result<OrientMap, Vec<Problem>> {
        let mut problems = Vec::new();
        let map = match self {
            Orientation::Fixed(q) => OrientMap::Fixed(unit_quat(*q, at.to_string(), &mut problems)),
            Orientation::Keyed { keys, smooth } => {
                if keys.is_empty() {
                    problems
                        .push(Problem { at: format!("{at}.keys"), message: "needs at least one key".into() });
                }
                let mut quats: Vec<DQuat> = Vec::with_capacity(keys.len());
                for (i, (t, q)) in keys.iter().enumerate() {
                    if !t.is_finite() || (i > 0 && *t <= keys[i - 1].0) {
                        problems.push(Problem {
                            at: format!("{at}.keys[{i}]"),
                            message: "times must be finite and increase".into(),
                        });
                    }
                    let mut q = unit_quat(*q, format!("{at}.keys[{i}]"), &mut problems);
                    // Consistent hemisphere: interpolate along the shortest arc.
                    if quats.last().is_some_and(|p| p.dot(q) < 0.0) {
                        q = -q;
                    }
                    quats.push(q);
                }
                let controls = smooth.then(|| squad_controls(&quats));
                OrientMap::Keyed { times: keys.iter().map(|k| k.0).collect(), quats, controls }
            }
            Orientation::Follow { up, frame, bank, forward, model_up } => {
                let model_t = model_basis(*forward, *model_up, at, &mut problems);
                if let Some(b) = bank
                    && !(b.max_deg.is_finite()
                        && b.max_deg >= 0.0
                        && b.max_deg <= 90.0
                        && b.strength.is_finite())
                {
                    problems.push(Problem {
                        at: format!("{at}.bank"),
                        message: "max_deg must be in 0..=90 and strength finite".into(),
                    });
                }
                OrientMap::Follow {
                    up: up.normalize_or(DVec3::Y),
                    frame: *frame,
                    bank: bank.map(|b| BankRule { max: b.max_deg.to_radians(), strength: b.strength }),
                    model_t,
                    model_t32: model_t.as_mat3().into(),
                }
            }
            Orientation::LookAt { target, up, forward, model_up } => {
                let model_t = model_basis(*forward, *model_up, at, &mut problems);
                let target = match target {
                    Target::Point(p) => TargetRef::Point(*p),
                    Target::Track(t) => TargetRef::Object(t.index()),
                    Target::Object(name) => {
                        problems.push(Problem {
                            at: format!("{at}.target"),
                            message: format!("no object named `{name}`"),
                        });
                        TargetRef::Point(DVec3::ZERO)
                    }
                };
                OrientMap::LookAt { target, up: up.normalize_or(DVec3::Y), model_t }
            }
        };
        if problems.is_empty() { Ok(map) } else { Err(problems) }
    }
}

/// Squad's inner control points `s_i = q_i exp(-(log(q_i⁻¹ q_{i+1}) + log(q_i⁻¹ q_{i-1})) / 4)`,
/// ends repeated.
fn squad_controls(q: &[DQuat]) -> Vec<DQuat> {
    let n = q.len();
    (0..n)
        .map(|i| {
            if i == 0 || i + 1 == n {
                return q[i];
            }
            let inv = q[i].inverse();
            let a = (inv * q[i + 1]).to_scaled_axis();
            let b = (inv * q[i - 1]).to_scaled_axis();
            (q[i] * DQuat::from_scaled_axis(-(a + b) * 0.25)).normalize()
        })
        .collect()
}

/// Where an object is on its path when its rotation is evaluated.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PathPoint {
    /// Clip time.
    pub(crate) t: f64,
    /// Curve parameter.
    pub(crate) u: f64,
    /// `du/dt` per wall second (banking's lateral acceleration needs it).
    pub(crate) du_dt: f64,
    /// World position.
    pub(crate) pos: DVec3,
    /// The timing's unit tangent, when it has one (saves evaluating it again).
    pub(crate) tangent_hint: Option<DVec3>,
}

impl OrientMap {
    /// The rotation at `at`; `positions` holds the other objects' current positions (for
    /// `LookAt` an object).
    pub(crate) fn eval(&self, path: &MotionPath, at: PathPoint, positions: &dyn Fn(usize) -> DVec3) -> DQuat {
        match self {
            OrientMap::Fixed(q) => *q,
            OrientMap::Keyed { .. } => self.keyed(at.t),
            _ => DQuat::from_mat3(&self.matrix(path, at, positions)).normalize(),
        }
    }

    /// The rotation as a matrix: what the batch evaluation writes, with no quaternion round
    /// trip for the frame-based modes.
    #[inline]
    pub(crate) fn matrix(
        &self,
        path: &MotionPath,
        at: PathPoint,
        positions: &dyn Fn(usize) -> DVec3,
    ) -> DMat3 {
        let PathPoint { t, u, du_dt, pos, tangent_hint } = at;
        match self {
            OrientMap::Fixed(q) => DMat3::from_quat(*q),
            OrientMap::Keyed { .. } => DMat3::from_quat(self.keyed(t)),
            OrientMap::Follow { up, frame, bank, model_t, .. } => {
                let curve = path.curve();
                let (tan, mut nrm) = match frame {
                    FrameKind::RotationMinimizing => {
                        // The timing's unit tangent when it has one (no second evaluation);
                        // the curve's own tangent, with its limits at stops, otherwise.
                        let tan = tangent_hint.unwrap_or_else(|| curve.tangent(u));
                        let (i, lt) = curve.locate(u);
                        (tan, path.frames().normal_interpolated(i as f64 + lt, tan))
                    }
                    FrameKind::Frenet => {
                        let f = curve.frenet_frame(u, *up);
                        (f.tangent, f.normal)
                    }
                };
                // Through a reversal the object backs up: the facing direction stays
                // continuous (the curve's tangent flips there).
                let tan = tan * path.travel_sign(u);
                if let Some(rule) = bank {
                    let side = tan.cross(nrm);
                    // Lateral acceleration (mean S'' · side)(du/dt)².
                    let mean = BankRule::mean_acceleration(curve, u, curve.acceleration(u));
                    let roll = rule.roll(mean.dot(side) * du_dt * du_dt);
                    nrm = nrm * roll.cos() + side * roll.sin();
                }
                rotation(tan, nrm, model_t)
            }
            OrientMap::LookAt { target, up, model_t } => {
                let goal = match target {
                    TargetRef::Point(p) => *p,
                    TargetRef::Object(i) => positions(*i),
                };
                let d = goal - pos;
                let f = if d.length_squared() > 1e-24 { d.normalize() } else { path.curve().tangent(u) };
                rotation(f, perpendicular(f, *up), model_t)
            }
        }
    }

    /// Keyed rotations at clip time `t` (identity for the other modes).
    fn keyed(&self, t: f64) -> DQuat {
        let OrientMap::Keyed { times, quats, controls } = self else {
            return DQuat::IDENTITY;
        };
        let n = times.len();
        if n == 1 || t <= times[0] {
            return quats[0];
        }
        if t >= times[n - 1] {
            return quats[n - 1];
        }
        let k = times.partition_point(|&x| x <= t).clamp(1, n - 1) - 1;
        let tau = (t - times[k]) / (times[k + 1] - times[k]);
        let q = slerp(quats[k], quats[k + 1], tau);
        match controls {
            None => q,
            Some(s) => slerp(q, slerp(s[k], s[k + 1], tau), 2.0 * tau * (1.0 - tau)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys_path() -> MotionPath {
        let k = [
            (0.0, DVec3::ZERO),
            (1.0, DVec3::new(1.0, 0.0, 1.0)),
            (2.0, DVec3::new(2.0, 0.0, 0.0)),
            (3.0, DVec3::new(3.0, 0.0, 1.0)),
        ];
        MotionPath::new(&k, false, DVec3::Y).unwrap()
    }

    #[test]
    fn follow_maps_forward_to_the_tangent_and_up_to_the_normal() {
        let p = keys_path();
        let m = Orientation::default().build("o").unwrap();
        for k in 0..=30 {
            let u = k as f64 * 0.1;
            let q = m.eval(
                &p,
                PathPoint { t: 0.0, u, du_dt: 1.0, pos: p.curve().position(u), tangent_hint: None },
                &|_| DVec3::ZERO,
            );
            assert!((q.length() - 1.0).abs() < 1e-12);
            let f = p.frames().frame(p.curve(), u);
            assert!((q * DVec3::Z - f.tangent).length() < 1e-9);
            assert!((q * DVec3::Y - f.normal).length() < 1e-9);
            // A flat path in the XZ plane keeps its RMF normal vertical.
            assert!((f.normal - DVec3::Y).length() < 1e-6, "{}", f.normal);
        }
    }

    #[test]
    fn vertical_tangent_and_look_at_stay_finite() {
        let k = [(0.0, DVec3::ZERO), (1.0, DVec3::Y), (2.0, DVec3::Y * 2.0)];
        let p = MotionPath::new(&k, false, DVec3::Y).unwrap();
        let m = Orientation::default().build("o").unwrap();
        let q =
            m.eval(&p, PathPoint { t: 0.0, u: 1.0, du_dt: 1.0, pos: DVec3::Y, tangent_hint: None }, &|_| {
                DVec3::ZERO
            });
        assert!(q.is_finite() && (q * DVec3::Z - DVec3::Y).length() < 1e-9);
        let look = Orientation::LookAt {
            target: Target::Point(DVec3::Y * 5.0),
            up: DVec3::Y,
            forward: DVec3::Z,
            model_up: DVec3::Y,
        };
        let m = look.build("o").unwrap();
        let q = m.eval(
            &p,
            PathPoint { t: 0.0, u: 0.5, du_dt: 1.0, pos: DVec3::ZERO, tangent_hint: None },
            &|_| DVec3::ZERO,
        );
        assert!(q.is_finite() && (q * DVec3::Z - DVec3::Y).length() < 1e-9);
        // Looking at itself: falls back to the tangent.
        let q = m.eval(
            &p,
            PathPoint { t: 0.0, u: 0.5, du_dt: 1.0, pos: DVec3::Y * 5.0, tangent_hint: None },
            &|_| DVec3::ZERO,
        );
        assert!(q.is_finite());
    }

    #[test]
    fn keyed_rotations_slerp_and_squad() {
        let q1 = DQuat::from_rotation_y(1.0);
        let keys = vec![(0.0, DQuat::IDENTITY), (1.0, -q1), (2.0, DQuat::from_rotation_y(2.0))];
        let p = keys_path();
        for smooth in [false, true] {
            let m = Orientation::Keyed { keys: keys.clone(), smooth }.build("o").unwrap();
            let at = |t: f64| {
                m.eval(&p, PathPoint { t, u: 0.0, du_dt: 0.0, pos: DVec3::ZERO, tangent_hint: None }, &|_| {
                    DVec3::ZERO
                })
            };
            // -q1 is the same rotation: the hemisphere is fixed so the arc is the short one.
            assert!(at(0.5).angle_between(DQuat::from_rotation_y(0.5)) < 0.02, "smooth = {smooth}");
            assert!(at(1.0).angle_between(q1) < 1e-9);
            let mut prev = at(0.0);
            for k in 1..=200 {
                let q = at(k as f64 * 0.01);
                assert!(q.angle_between(prev) < 0.02);
                prev = q;
            }
        }
    }

    #[test]
    fn bad_axes_and_targets_are_reported() {
        let o = Orientation::Follow {
            up: DVec3::Y,
            frame: FrameKind::Frenet,
            bank: None,
            forward: DVec3::Z,
            model_up: DVec3::Z * 2.0,
        };
        assert!(o.build("objects[0].orientation").unwrap_err()[0].message.contains("not parallel"));
        let o = Orientation::LookAt {
            target: Target::Object("nope".into()),
            up: DVec3::Y,
            forward: DVec3::Z,
            model_up: DVec3::Y,
        };
        assert_eq!(o.build("o").unwrap_err()[0].to_string(), "o.target: no object named `nope`");
    }
}
