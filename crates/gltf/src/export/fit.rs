//! Key fitting, offline: the keys of each exported channel, placed by bisection until the
//! format's interpolation of them is within the tolerance of the scene's motion.
//!
//! Every channel gets keys at the wall times where its motion is not smooth: the playback's
//! starts, wraps, turns and stops ([`Playback::breaks`](kinema_anim::Playback::breaks), a
//! look-at target's included) and the key times of the path. Between them:
//!
//! - **exact cubic** translations where `u` is linear in time on a key interval: the
//!   segment's ends and `dS/dt` there (cubic Hermite reproduces any cubic);
//! - **adaptive cubic** translations (Hermite with analytic tangents) elsewhere;
//! - **adaptive linear** translations and rotations, bisected until the straight line (for
//!   rotations: slerp, and nlerp too when asked, for importers that interpolate quaternion
//!   components) is within tolerance at the probe points.

use glam::{DQuat, DVec3};
use kinema_anim::{LoopMode, MAX_LAPS, Scene};
use kinema_curve::hermite::hermite;
use kinema_curve::rotation::{nlerp, slerp};

use crate::error::GltfError;

/// One key of a channel being built: time, value, in- and out-tangent (per second).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Key<const N: usize> {
    pub(crate) time: f64,
    pub(crate) value: [f64; N],
    pub(crate) tan_in: [f64; N],
    pub(crate) tan_out: [f64; N],
}

/// A translation key with its tangents.
fn k3(t: f64, p: DVec3, vin: DVec3, vout: DVec3) -> Key<3> {
    Key { time: t, value: p.to_array(), tan_in: vin.to_array(), tan_out: vout.to_array() }
}

/// A rotation (or linear) key.
fn k4(t: f64, q: DQuat) -> Key<4> {
    Key { time: t, value: q.to_array(), tan_in: [0.0; 4], tan_out: [0.0; 4] }
}

/// How translations are keyed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum KeyInterpolation {
    /// `CUBICSPLINE` translations (exact where the motion is a cubic in time), slerp
    /// rotations: the smallest files, for importers that follow glTF's Appendix C.
    #[default]
    Cubic,
    /// `LINEAR` translations, and rotation keys close enough that slerp and component-wise
    /// nlerp both stay within the angle: for importers that drop cubic tangents or
    /// interpolate quaternions component by component (Blender 3.4).
    Linear,
}

/// Appends the keys of one smooth interval; merges with the previous key when the value is
/// continuous there, or keeps both (a jump) when it is not.
pub(crate) fn append<const N: usize>(keys: &mut Vec<Key<N>>, new: &[Key<N>]) {
    let mut new = new;
    if let (Some(last), Some(first)) = (keys.last_mut(), new.first())
        && last.time == first.time
    {
        let scale = last.value.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let same = last.value.iter().zip(&first.value).all(|(a, b)| (a - b).abs() <= 1e-9 * scale);
        if same {
            last.tan_out = first.tan_out;
            new = &new[1..];
        }
    }
    keys.extend_from_slice(new);
}

/// Probe points of a bisection, as fractions of the interval.
const PROBES: [f64; 5] = [0.125, 0.3125, 0.5, 0.6875, 0.875];
/// The bisection aims below the tolerance, since the error between probes can exceed the
/// error at them; the measured maximum is reported.
pub(crate) const MARGIN: f64 = 0.6;
const MAX_DEPTH: u32 = 24;

/// A bisection: the truth `f` and a test of whether the interpolant of two keys is within
/// tolerance of the truth at a probe.
struct Bisect<'a, T> {
    f: &'a dyn Fn(f64) -> T,
    /// `fits(a, va, b, vb, s, truth at a + s (b - a))`.
    fits: &'a dyn Fn(&Ends<T>, f64, &T) -> bool,
}

/// An interval and the truth at its ends.
struct Ends<T> {
    a: f64,
    va: T,
    b: f64,
    vb: T,
}

impl<T: Clone> Bisect<'_, T> {
    /// Pushes the keys after `a` up to and including `b`.
    fn run(&self, a: f64, b: f64, out: &mut Vec<(f64, T)>) {
        self.split(Ends { a, va: (self.f)(a), b, vb: (self.f)(b) }, 0, out);
    }

    fn split(&self, e: Ends<T>, depth: u32, out: &mut Vec<(f64, T)>) {
        let h = e.b - e.a;
        let ok = PROBES.iter().all(|&s| (self.fits)(&e, s, &(self.f)(e.a + s * h)));
        if ok || depth >= MAX_DEPTH || h < 1e-6 {
            out.push((e.b, e.vb.clone()));
            return;
        }
        let m = e.a + 0.5 * h;
        let vm = (self.f)(m);
        self.split(Ends { a: e.a, va: e.va, b: m, vb: vm.clone() }, depth + 1, out);
        self.split(Ends { a: m, va: vm, b: e.b, vb: e.vb }, depth + 1, out);
    }
}

/// Adaptive cubic Hermite keys for `f(t) = (position, velocity)` on `[a, b]`, starting with
/// the key at `a`.
fn hermite_keys(f: &dyn Fn(f64) -> (DVec3, DVec3), a: f64, b: f64, tol: f64) -> Vec<Key<3>> {
    let fits = |e: &Ends<(DVec3, DVec3)>, s: f64, t: &(DVec3, DVec3)| {
        (hermite(e.va.0, e.va.1, e.vb.0, e.vb.1, e.b - e.a, s) - t.0).length() <= tol
    };
    let mut out = vec![(a, f(a))];
    Bisect { f, fits: &fits }.run(a, b, &mut out);
    out.into_iter().map(|(t, (p, v))| k3(t, p, v, v)).collect()
}

/// Adaptive linear keys for positions `f` on `[a, b]`, starting with the key at `a`.
pub(crate) fn linear_keys(f: &dyn Fn(f64) -> DVec3, a: f64, b: f64, tol: f64) -> Vec<Key<3>> {
    let fits = |e: &Ends<DVec3>, s: f64, t: &DVec3| (e.va.lerp(e.vb, s) - *t).length() <= tol;
    let mut out = vec![(a, f(a))];
    Bisect { f, fits: &fits }.run(a, b, &mut out);
    out.into_iter().map(|(t, p)| k3(t, p, DVec3::ZERO, DVec3::ZERO)).collect()
}

/// Adaptive linear keys for values `f` of any width on `[a, b]` (starting with the key at
/// `a`), each component within `tol` (morph weights).
pub(crate) fn vector_keys(f: &dyn Fn(f64) -> Vec<f64>, a: f64, b: f64, tol: f64) -> Vec<(f64, Vec<f64>)> {
    let fits = |e: &Ends<Vec<f64>>, s: f64, t: &Vec<f64>| {
        e.va.iter().zip(&e.vb).zip(t).all(|((x, y), z)| (x + (y - x) * s - z).abs() <= tol)
    };
    let mut out = vec![(a, f(a))];
    Bisect { f, fits: &fits }.run(a, b, &mut out);
    out
}

/// Adaptive rotation keys for `f` on `[a, b]` (starting with the key at `a`) within the angle
/// `tol` under slerp, and under nlerp too when `nlerp_too`.
pub(crate) fn rotation_keys(
    f: &dyn Fn(f64) -> DQuat,
    a: f64,
    b: f64,
    tol: f64,
    nlerp_too: bool,
) -> Vec<Key<4>> {
    // angle ≤ tol  ⇔  |q · p| ≥ cos(tol / 2): no acos per probe.
    let min_dot = (0.5 * tol).cos();
    let fits = |e: &Ends<DQuat>, s: f64, t: &DQuat| {
        slerp(e.va, e.vb, s).dot(*t).abs() >= min_dot
            && (!nlerp_too || nlerp(e.va, e.vb, s).dot(*t).abs() >= min_dot)
    };
    let mut out = vec![(a, f(a))];
    Bisect { f, fits: &fits }.run(a, b, &mut out);
    out.into_iter().map(|(t, q)| k4(t, q)).collect()
}

/// Flips quaternion keys so consecutive ones are in one hemisphere (no `q, -q` neighbours).
pub(crate) fn one_hemisphere(keys: &mut [Key<4>]) {
    for k in 1..keys.len() {
        let prev = DQuat::from_array(keys[k - 1].value);
        let q = DQuat::from_array(keys[k].value);
        if prev.dot(q) < 0.0 {
            keys[k].value = (-q).to_array();
        }
    }
}

/// Sorted, deduplicated breakpoints in `[0, until]` including both ends.
pub(crate) fn breakpoints(mut b: Vec<f64>, until: f64) -> Vec<f64> {
    b.push(0.0);
    b.push(until);
    b.retain(|t| (0.0..=until).contains(t));
    b.sort_by(f64::total_cmp);
    b.dedup_by(|x, y| (*x - *y).abs() <= 1e-9 * until.max(1.0));
    b
}

/// Key times in `f32`, strictly increasing (a jump's second key is the next `f32`).
pub(crate) fn times_f32<const N: usize>(keys: &[Key<N>]) -> Vec<f32> {
    increasing_f32(keys.iter().map(|k| k.time))
}

/// Times in `f32`, strictly increasing: a time that rounds onto (or before) the previous one
/// becomes the next `f32` after it (a jump's second key).
pub(crate) fn increasing_f32(times: impl ExactSizeIterator<Item = f64>) -> Vec<f32> {
    let mut out: Vec<f32> = Vec::with_capacity(times.len());
    for time in times {
        let mut t = time as f32;
        if let Some(&p) = out.last()
            && t <= p
        {
            t = p.next_up();
        }
        out.push(t);
    }
    out
}

/// What a channel fit aims for.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Targets {
    /// Export length, seconds.
    pub(crate) duration: f64,
    /// Distance tolerance.
    pub(crate) tol: f64,
    /// Angle tolerance, radians.
    pub(crate) angle: f64,
    /// How translations and rotations are keyed.
    pub(crate) interpolation: KeyInterpolation,
}

/// The keys of one object: translation (exact or adaptive) and rotation (adaptive; none
/// when fixed).
pub(crate) struct ObjectKeys {
    pub(crate) tkeys: Vec<Key<3>>,
    pub(crate) rkeys: Vec<Key<4>>,
    /// Whether the translation is written exactly (cubic segments as cubic splines).
    pub(crate) exact: bool,
    pub(crate) fixed: Option<DQuat>,
    /// Linear scale keys, for an object with keyed scale (empty otherwise).
    pub(crate) skeys: Vec<Key<3>>,
}

/// How close the exported linear scale keys stay to a keyed scale (scale units): keyed scale
/// is smooth, not piecewise linear, so it is sampled adaptively.
pub(crate) const SCALE_TOLERANCE: f64 = 1e-4;

/// Fits the keys of object `object` of `scene` over `[0, duration]`.
pub(crate) fn object_keys(scene: &Scene, object: usize, targets: Targets) -> Result<ObjectKeys, GltfError> {
    let Targets { duration, tol, angle, interpolation } = targets;
    let linear = interpolation == KeyInterpolation::Linear;
    let anim = &scene.animator;
    let info = &scene.objects[object];
    let id = info.track;
    let track = &anim.tracks()[id.index()];
    let path = &anim.paths()[track.path()];
    let pb = *track.playback();
    let (start, end) = (path.start(), path.end());
    let laps = (duration - pb.offset.max(0.0)) * pb.speed.abs() / (end - start);
    if laps > MAX_LAPS as f64
        && !matches!(pb.mode, LoopMode::Once)
        && pb.repeat.is_none_or(|r| r as usize > MAX_LAPS)
    {
        return Err(GltfError::invalid(
            "<export>",
            format!("objects[{object}]"),
            format!("`{}` plays {laps:.0} laps in {duration} s; export a shorter duration", info.name),
        ));
    }
    let mut breaks = pb.breaks(start, end, duration);
    // A look-at target's own wraps are kinks of this object's rotation.
    // (Its world position's kinks, that is: the target's and all it rides on.)
    if let Some(j) = anim.look_at_track(id).filter(|&j| j != id) {
        scene.track_breaks(j, duration, &mut breaks);
    }
    // A look-at rotation in a parent's frame is the world one turned back by the parent's:
    // the parent's kinks are kinks of it.
    let look_in_frame = anim.looks_at_target(id) && anim.parent(id).is_some();
    if let Some(p) = anim.parent(id).filter(|_| look_in_frame) {
        scene.track_breaks(p, duration, &mut breaks);
    }
    let breaks = breakpoints(breaks, duration);
    let exact = anim.piecewise_linear_u(id) && !linear;
    let fixed = anim.fixed_rotation(id);
    let others = |w: f64| move |j| anim.position(j, w);
    let mut tkeys: Vec<Key<3>> = Vec::new();
    let mut rkeys: Vec<Key<4>> = Vec::new();
    let mut skeys: Vec<Key<3>> = Vec::new();
    let keyed_scale = track.has_scale_keys();
    let times = path.times();
    for piece in breaks.windows(2) {
        let (wa, wb) = (piece[0], piece[1]);
        let wm = 0.5 * (wa + wb);
        let cm = pb.clip_time(wm, start, end);
        let q = 0.25 * (wb - wa);
        let raw = (pb.clip_time(wm + q, start, end) - pb.clip_time(wm - q, start, end)) / (2.0 * q);
        let v = pb.speed.abs();
        let slope = if raw.abs() < 0.5 * v { 0.0 } else { raw.signum() * v };
        let clip = |w: f64| (cm + slope * (w - wm)).clamp(start, end);
        // Sub-intervals split at key times.
        let mut cuts = vec![wa];
        if slope != 0.0 {
            let mut inner: Vec<f64> = times
                .iter()
                .map(|&t| wm + (t - cm) / slope)
                .filter(|&w| w > wa + 1e-9 * duration && w < wb - 1e-9 * duration)
                .collect();
            inner.sort_by(f64::total_cmp);
            cuts.extend(inner);
        }
        cuts.push(wb);
        for sub in cuts.windows(2) {
            let (a, b) = (sub[0], sub[1]);
            let truth = |w: f64| anim.at_clip(id, clip(w), slope, &others(w));
            // Translation.
            let seg = if slope == 0.0 {
                let p = truth(a).position;
                vec![k3(a, p, DVec3::ZERO, DVec3::ZERO), k3(b, p, DVec3::ZERO, DVec3::ZERO)]
            } else if linear {
                linear_keys(&|w| truth(w).position, a, b, MARGIN * tol)
            } else if exact {
                // u linear on this key interval: evaluate the segment with its own du/dt
                // at both ends (one-sided at the key).
                let cmid = clip(0.5 * (a + b));
                let k = times.partition_point(|&t| t <= cmid).saturating_sub(1).min(times.len() - 2);
                let h = times[k + 1] - times[k];
                let curve = path.curve();
                let at = |w: f64| {
                    let u = k as f64 + (clip(w) - times[k]) / h;
                    (curve.position(u) + track.offset(), curve.velocity(u) * (slope / h))
                };
                let ((pa, va), (pb, vb)) = (at(a), at(b));
                vec![k3(a, pa, va, va), k3(b, pb, vb, vb)]
            } else {
                hermite_keys(
                    &|w| {
                        let m = truth(w);
                        (m.position, m.velocity)
                    },
                    a,
                    b,
                    MARGIN * tol,
                )
            };
            append(&mut tkeys, &seg);
            if keyed_scale {
                let scale = |w: f64| anim.scale_at_clip(id, clip(w));
                let seg = if slope == 0.0 {
                    let s = scale(a);
                    vec![k3(a, s, DVec3::ZERO, DVec3::ZERO), k3(b, s, DVec3::ZERO, DVec3::ZERO)]
                } else {
                    linear_keys(&scale, a, b, MARGIN * SCALE_TOLERANCE)
                };
                append(&mut skeys, &seg);
            }
            // Rotation.
            if fixed.is_none() {
                let rotation = |w: f64| {
                    if look_in_frame { anim.local_pose_at(id, w).rotation } else { truth(w).rotation }
                };
                append(&mut rkeys, &rotation_keys(&rotation, a, b, MARGIN * angle, linear));
            }
        }
    }
    one_hemisphere(&mut rkeys);
    Ok(ObjectKeys { tkeys, rkeys, exact, fixed, skeys })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_keys_for_nlerp_players_are_denser_and_hold_both_rules() {
        // A steady spin about Y by 3 rad over 1 s.
        let f = |t: f64| DQuat::from_axis_angle(DVec3::Y, 3.0 * t);
        let tol = 0.05f64.to_radians();
        let slerp_only = rotation_keys(&f, 0.0, 1.0, tol, false);
        let both = rotation_keys(&f, 0.0, 1.0, tol, true);
        // Slerp reproduces a steady spin exactly: two keys. Nlerp needs more.
        assert_eq!(slerp_only.len(), 2);
        assert!(both.len() > 8, "{}", both.len());
        for w in both.windows(2) {
            let (a, b) = (DQuat::from_array(w[0].value), DQuat::from_array(w[1].value));
            for k in 1..20 {
                let s = k as f64 / 20.0;
                let t = w[0].time + s * (w[1].time - w[0].time);
                let angle = kinema_curve::rotation::angle_between(nlerp(a, b, s), f(t));
                assert!(angle <= tol, "nlerp {angle} rad off at t = {t}");
            }
        }
    }

    #[test]
    fn linear_keys_follow_a_parabola_within_tolerance() {
        let f = |t: f64| DVec3::new(t, t * t, 0.0);
        let keys = linear_keys(&f, 0.0, 2.0, 1e-3);
        for w in keys.windows(2) {
            let (a, b) = (DVec3::from_array(w[0].value), DVec3::from_array(w[1].value));
            // The chord's largest error on a parabola is h²/4 at the middle.
            let h = w[1].time - w[0].time;
            assert!(h * h / 4.0 <= 1e-3 + 1e-12, "{h}");
            assert!((a.lerp(b, 0.5) - f(0.5 * (w[0].time + w[1].time))).length() <= 1e-3);
        }
        assert!(keys.len() > 10);
    }
}
