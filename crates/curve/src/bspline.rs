//! The uniform cubic B-spline: construction by interpolation or from control points, and
//! evaluation of position and derivatives.
//!
//! Segment `C_{i+1}` of the curve uses the control points `P_i..P_{i+3}`; for `0 <= t <= 1`
//!
//! ```text
//! C(t) = [ (1-t)^3 P0 + (3t^3 - 6t^2 + 4) P1 + (-3t^3 + 3t^2 + 3t + 1) P2 + t^3 P3 ] / 6
//! ```
//!
//! and the curve is `S(u) = C_{i+1}(u - i)` for `i <= u <= i + 1`. Expanding in powers of `t`
//! gives the Horner coefficients stored per segment:
//!
//! ```text
//! a0 = (P0 + 4 P1 + P2) / 6      a1 = (P2 - P0) / 2
//! a2 = (P0 - 2 P1 + P2) / 2      a3 = (P3 - P0 + 3 (P1 - P2)) / 6
//! C(t) = a0 + t (a1 + t (a2 + t a3))
//! ```
//!
//! so a position costs three multiply-adds per component after an O(1) segment lookup.

use crate::error::CurveError;
use crate::solve;
use crate::vector::{Scalar, Vector};

/// A uniform cubic B-spline curve over the parameter domain `[0, n]` with `n` segments.
///
/// Build it with [`fit`](Self::fit) (open curve through the points, natural ends),
/// [`fit_closed`](Self::fit_closed) (closed loop through the points, C2 at the seam) or
/// [`from_control_points`](Self::from_control_points) (approximating: the curve follows but
/// does not pass through the points). Construction validates; evaluation never fails.
///
/// **Outside the domain** an open curve is clamped (`S(u) = S(0)` for `u < 0`, `S(n)` for
/// `u > n`, and the derivatives are those of the end point), a closed curve wraps
/// (`S(u) = S(u mod n)`). A NaN parameter evaluates as `u = 0`.
///
/// ```
/// use glam::DVec3;
/// use kinema_curve::UniformBSpline;
///
/// let d = [DVec3::ZERO, DVec3::new(1.0, 2.0, 0.0), DVec3::new(3.0, 3.0, 1.0), DVec3::new(4.0, 0.0, 2.0)];
/// let curve = UniformBSpline::fit(&d)?;
/// assert_eq!(curve.segment_count(), 3);
/// assert!((curve.position(2.0) - d[2]).length() < 1e-12);
/// assert!(curve.acceleration(0.0).length() < 1e-12); // natural end
/// # Ok::<(), kinema_curve::CurveError>(())
/// ```
#[derive(Clone, Debug)]
pub struct UniformBSpline<V: Vector> {
    control_points: Vec<V>,
    segments: Vec<[V; 4]>,
    closed: bool,
    noise: V::Scalar,
    /// [`refit`](Self::refit)'s solve buffer: the previous control points' memory, kept so a
    /// failed refit leaves the curve as it was. Not part of the curve's value.
    spare: Vec<V>,
}

/// Two curves are equal when their control points and closedness are (the coefficients and
/// the noise floor follow from those).
impl<V: Vector> PartialEq for UniformBSpline<V> {
    fn eq(&self, other: &Self) -> bool {
        self.closed == other.closed && self.control_points == other.control_points
    }
}

/// Maps `u` to `(segment, local t)` for a curve of `n >= 1` segments (see
/// [`UniformBSpline`] for the rules outside `[0, n]`).
///
/// An open curve clamps without a branch: the two comparisons below compile to one `max` and
/// one `min` instruction (a NaN fails `u > 0` and becomes 0), so a lookup costs what a plain
/// clamped Horner loop's does. A closed curve branches to the wrap only outside `[0, n)`.
#[inline]
pub(crate) fn locate<S: Scalar>(u: S, n: usize, closed: bool) -> (usize, S) {
    let nf = S::from_usize(n);
    let u = if closed {
        if u >= S::ZERO && u < nf { u } else { wrap(u, nf) }
    } else {
        let u = if u > S::ZERO { u } else { S::ZERO };
        if u < nf { u } else { nf }
    };
    // `u` is in `[0, n]` here: the index is in `[0, n]`, and only `u = n` needs the clamp.
    let i = u.trunc_to_usize().min(n - 1);
    (i, u - S::from_usize(i))
}

#[cold]
fn wrap<S: Scalar>(u: S, nf: S) -> S {
    if u.is_finite() {
        let w = u.rem_euclid(nf);
        if w < nf { w } else { S::ZERO }
    } else {
        // NaN and -∞ evaluate at the start, +∞ at the end (which is the start again).
        S::ZERO
    }
}

/// The power-basis coefficients `[a0, a1, a2, a3]` of the segment over control points
/// `P_i..P_{i+3}`: `S(i + t) = a0 + a1 t + a2 t² + a3 t³`, the uniform cubic B-spline basis
/// `(1/6) [[1, 4, 1, 0], [-3, 0, 3, 0], [3, -6, 3, 0], [-1, 3, -3, 1]]` applied to them.
#[inline]
#[must_use]
pub fn segment_coefficients<V: Vector>(p: [V; 4]) -> [V; 4] {
    let h = V::Scalar::from_f64(0.5);
    let sixth = V::Scalar::from_f64(1.0 / 6.0);
    let two = V::Scalar::from_f64(2.0);
    let three = V::Scalar::from_f64(3.0);
    let four = V::Scalar::from_f64(4.0);
    [
        (p[0] + p[1].scale(four) + p[2]).scale(sixth),
        (p[2] - p[0]).scale(h),
        (p[0] - p[1].scale(two) + p[2]).scale(h),
        (p[3] - p[0] + (p[1] - p[2]).scale(three)).scale(sixth),
    ]
}

/// Position, first and second derivative at `u` of the curve with `control_points` (`n + 3`
/// of them for `n` segments, as [`UniformBSpline::control_points`] gives), without building
/// the curve: for a caller that keeps only the control points (a fit of millions of points
/// evaluated at a few places). The same values as [`UniformBSpline::derivatives`].
///
/// # Panics
/// If there are fewer than 4 control points.
#[must_use]
pub fn derivatives_from_control_points<V: Vector>(
    control_points: &[V],
    closed: bool,
    u: V::Scalar,
) -> [V; 3] {
    assert!(control_points.len() >= 4, "a curve has at least 4 control points");
    let (i, t) = locate(u, control_points.len() - 3, closed);
    let p = &control_points[i..i + 4];
    let [a0, a1, a2, a3] = segment_coefficients([p[0], p[1], p[2], p[3]]);
    let three = V::Scalar::from_f64(3.0);
    let (b2, b3) = (a2 + a2, a3.scale(three));
    [
        a0 + (a1 + (a2 + a3.scale(t)).scale(t)).scale(t),
        a1 + (b2 + b3.scale(t)).scale(t),
        b2 + (b3 + b3).scale(t),
    ]
}

/// The `k`-th of `count` evenly spaced parameters over a curve of `segments` segments,
/// `k · segments / (count - 1)` from 0 to `segments` inclusive (a single sample is at 0): what
/// [`UniformBSpline::samples`] visits.
#[must_use]
pub fn sample_param(segments: usize, k: usize, count: usize) -> f64 {
    if count <= 1 {
        return 0.0;
    }
    segments as f64 * k as f64 / (count - 1) as f64
}

impl<V: Vector> UniformBSpline<V> {
    /// Fits the open curve through `points` (`D_0..D_n`, at least two) with natural ends
    /// `S''(0) = S''(n) = 0`, so `S(i) = D_i`. This is the natural cubic spline through
    /// `(i, D_i)`. O(n).
    pub fn fit(points: &[V]) -> Result<Self, CurveError> {
        let mut cps = vec![V::ZERO; solve::open_control_count(points.len()).max(3)];
        solve::fit_open_into(points, &mut cps)?;
        Ok(Self::from_raw(cps, false))
    }

    /// Fits the closed curve through `points`: `S(i) = D_i`, periodic with period `n`, C2
    /// everywhere including the seam. `points` may end with a repeat of the first point (as
    /// the seed writes closed data) or not; at least three distinct points are needed. This is
    /// the periodic cubic spline through `(i, D_i)`. O(n).
    pub fn fit_closed(points: &[V]) -> Result<Self, CurveError> {
        let d = solve::closed_points(points);
        let mut cps = vec![V::ZERO; d.len() + 3];
        solve::fit_closed_into(d, &mut cps)?;
        Ok(Self::from_raw(cps, true))
    }

    /// An approximating curve from given control points: local control (moving `P_j` only
    /// changes `u` in `(j - 3, j + 1)` of an open curve), and the curve does not pass through
    /// the points. Open: at least four points, `points.len() - 3` segments. Closed: at least
    /// three distinct points `P_0..P_{n-1}`, `n` segments, wrapped so `P_{n+k} = P_k`.
    pub fn from_control_points(points: &[V], closed: bool) -> Result<Self, CurveError> {
        let (needed, kind) = if closed { (3, "closed") } else { (4, "open") };
        if points.len() < needed {
            return Err(CurveError::TooFewPoints { kind, needed, given: points.len() });
        }
        if let Some(index) = points.iter().position(|p| !p.is_finite()) {
            return Err(CurveError::NonFinite { index });
        }
        let mut cps = points.to_vec();
        if closed {
            cps.extend_from_slice(&points[..3]);
        }
        let curve = Self::from_raw(cps, closed);
        if let Some(i) = curve.segments.iter().position(|s| s.iter().any(|a| !a.is_finite())) {
            let magnitude = points[i].max_abs().to_f64();
            return Err(CurveError::Overflow { index: i, magnitude });
        }
        Ok(curve)
    }

    fn from_raw(control_points: Vec<V>, closed: bool) -> Self {
        let mut curve =
            Self { control_points, segments: Vec::new(), closed, noise: V::Scalar::ZERO, spare: Vec::new() };
        curve.build_segments();
        curve
    }

    /// The Horner coefficients and the noise floor from the control points, into the
    /// segment buffer's existing memory.
    fn build_segments(&mut self) {
        let mut max_abs = V::Scalar::ZERO;
        let cps = &self.control_points;
        self.segments.clear();
        self.segments.extend(cps.windows(4).map(|p| {
            let m = p[0].max_abs();
            if m > max_abs {
                max_abs = m;
            }
            segment_coefficients([p[0], p[1], p[2], p[3]])
        }));
        for p in &cps[cps.len().saturating_sub(3)..] {
            let m = p.max_abs();
            if m > max_abs {
                max_abs = m;
            }
        }
        self.noise = max_abs * V::Scalar::EPSILON * V::Scalar::from_f64(64.0);
    }

    /// Refits this curve, open, through new `points` in place: the same curve
    /// [`fit`](Self::fit) would build, into this curve's memory. For a player that refits every
    /// frame (a path being dragged), this skips the allocation and the first-touch cost of
    /// fresh pages, which dominate a fresh fit of a long curve. On error the curve is left as
    /// it was.
    pub fn refit(&mut self, points: &[V]) -> Result<(), CurveError> {
        let mut cps = std::mem::take(&mut self.spare);
        cps.clear();
        cps.resize(solve::open_control_count(points.len()).max(3), V::ZERO);
        self.finish_refit(solve::fit_open_into(points, &mut cps), cps, false)
    }

    /// Refits this curve, closed, through new `points` in place (see [`refit`](Self::refit)
    /// and [`fit_closed`](Self::fit_closed)). On error the curve is left as it was.
    pub fn refit_closed(&mut self, points: &[V]) -> Result<(), CurveError> {
        let d = solve::closed_points(points);
        let mut cps = std::mem::take(&mut self.spare);
        cps.clear();
        cps.resize(d.len() + 3, V::ZERO);
        self.finish_refit(solve::fit_closed_into(d, &mut cps), cps, true)
    }

    fn finish_refit(
        &mut self,
        solved: Result<(), CurveError>,
        cps: Vec<V>,
        closed: bool,
    ) -> Result<(), CurveError> {
        if let Err(e) = solved {
            self.spare = cps;
            return Err(e);
        }
        self.spare = std::mem::replace(&mut self.control_points, cps);
        self.closed = closed;
        self.build_segments();
        Ok(())
    }

    /// The control points `P_0..P_{n+2}` (a closed curve's last three repeat its first three).
    pub fn control_points(&self) -> &[V] {
        &self.control_points
    }

    /// The per-segment Horner coefficients `[a0, a1, a2, a3]` (see the module docs).
    pub fn segments(&self) -> &[[V; 4]] {
        &self.segments
    }

    /// Number of segments `n`; the parameter domain is `[0, n]`.
    pub fn segment_count(&self) -> usize {
        self.segments.len()
    }

    /// The end of the domain, `n`, as a scalar.
    pub fn domain_end(&self) -> V::Scalar {
        V::Scalar::from_usize(self.segments.len())
    }

    /// `true` for a closed (periodic) curve.
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// The size below which a derivative is indistinguishable from rounding noise of this
    /// curve's coordinates (64 ulps of its largest coordinate).
    pub fn noise_floor(&self) -> V::Scalar {
        self.noise
    }

    /// `(segment index, local t in [0, 1])` for parameter `u`, after clamping or wrapping.
    #[inline]
    pub fn locate(&self, u: V::Scalar) -> (usize, V::Scalar) {
        locate(u, self.segments.len(), self.closed)
    }

    /// `S(u)`.
    #[inline]
    pub fn position(&self, u: V::Scalar) -> V {
        let (i, t) = self.locate(u);
        let [a0, a1, a2, a3] = self.segments[i];
        a0 + (a1 + (a2 + a3.scale(t)).scale(t)).scale(t)
    }

    /// `dS/du` (on a clamped open curve, the end's derivative outside the domain).
    #[inline]
    pub fn velocity(&self, u: V::Scalar) -> V {
        let (i, t) = self.locate(u);
        let [_, a1, a2, a3] = self.segments[i];
        let three = V::Scalar::from_f64(3.0);
        a1 + (a2 + a2 + a3.scale(three * t)).scale(t)
    }

    /// `d²S/du²`.
    #[inline]
    pub fn acceleration(&self, u: V::Scalar) -> V {
        let (i, t) = self.locate(u);
        let [_, _, a2, a3] = self.segments[i];
        let six = V::Scalar::from_f64(6.0);
        a2 + a2 + a3.scale(six * t)
    }

    /// Position, velocity and acceleration at `u` with one lookup.
    #[inline]
    pub fn derivatives(&self, u: V::Scalar) -> [V; 3] {
        let (i, t) = self.locate(u);
        let [a0, a1, a2, a3] = self.segments[i];
        let three = V::Scalar::from_f64(3.0);
        let b2 = a2 + a2;
        let b3 = a3.scale(three);
        [
            a0 + (a1 + (a2 + a3.scale(t)).scale(t)).scale(t),
            a1 + (b2 + b3.scale(t)).scale(t),
            b2 + (b3 + b3).scale(t),
        ]
    }

    /// Writes `S(us[k])` into `out[k]`. No allocation.
    ///
    /// # Panics
    /// If the slices differ in length.
    pub fn positions_into(&self, us: &[V::Scalar], out: &mut [V]) {
        assert_eq!(us.len(), out.len(), "positions_into: slices differ in length");
        for (o, &u) in out.iter_mut().zip(us) {
            *o = self.position(u);
        }
    }

    /// Writes `dS/du` at `us[k]` into `out[k]`.
    ///
    /// # Panics
    /// If the slices differ in length.
    pub fn velocities_into(&self, us: &[V::Scalar], out: &mut [V]) {
        assert_eq!(us.len(), out.len(), "velocities_into: slices differ in length");
        for (o, &u) in out.iter_mut().zip(us) {
            *o = self.velocity(u);
        }
    }

    /// `count` evenly spaced samples `(u, S(u))` from `u = 0` to `u = n` inclusive (a single
    /// sample is at `u = 0`).
    pub fn samples(&self, count: usize) -> Samples<'_, V> {
        Samples { curve: self, next: 0, count }
    }

    /// The evenly spaced parameter `k · n / (count - 1)`.
    fn sample_param(&self, k: usize, count: usize) -> V::Scalar {
        V::Scalar::from_f64(sample_param(self.segments.len(), k, count))
    }
}

/// Iterator of evenly spaced samples, from [`UniformBSpline::samples`].
#[derive(Clone, Debug)]
pub struct Samples<'a, V: Vector> {
    curve: &'a UniformBSpline<V>,
    next: usize,
    count: usize,
}

impl<V: Vector> Iterator for Samples<'_, V> {
    type Item = (V::Scalar, V);
    fn next(&mut self) -> Option<Self::Item> {
        if self.next >= self.count {
            return None;
        }
        let u = self.curve.sample_param(self.next, self.count);
        self.next += 1;
        Some((u, self.curve.position(u)))
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = self.count - self.next;
        (left, Some(left))
    }
}

impl<V: Vector> ExactSizeIterator for Samples<'_, V> {}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec2, DVec3, Vec2, Vec3A};

    fn seed_open() -> [DVec3; 4] {
        [DVec3::ZERO, DVec3::new(1.0, 2.0, 0.0), DVec3::new(3.0, 3.0, 1.0), DVec3::new(4.0, 0.0, 2.0)]
    }

    fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
        (a - b).abs().max_element() <= tol
    }

    #[test]
    fn control_points_alone_evaluate_as_the_curve_does() {
        let d: Vec<DVec3> =
            (0..9).map(|k| DVec3::new(k as f64, (k as f64).sin(), (k * k) as f64 * 0.1)).collect();
        for closed in [false, true] {
            let curve =
                if closed { UniformBSpline::fit_closed(&d) } else { UniformBSpline::fit(&d) }.unwrap();
            for k in -10..100 {
                let u = k as f64 * 0.113;
                let want = curve.derivatives(u);
                let got = derivatives_from_control_points(curve.control_points(), closed, u);
                assert_eq!(got, want, "closed {closed} at {u}");
            }
        }
    }

    #[test]
    fn refit_equals_a_fresh_fit_and_keeps_the_curve_on_error() {
        let d: Vec<DVec3> = (0..50).map(|k| DVec3::new(k as f64, (k as f64).cos(), 0.5 * k as f64)).collect();
        let mut curve = UniformBSpline::fit(&d[..10]).unwrap();
        for (n, closed) in [(50, false), (7, true), (3, false), (30, true), (50, false)] {
            let fresh =
                if closed { UniformBSpline::fit_closed(&d[..n]) } else { UniformBSpline::fit(&d[..n]) };
            let fresh = fresh.unwrap();
            if closed { curve.refit_closed(&d[..n]) } else { curve.refit(&d[..n]) }.unwrap();
            assert_eq!(curve, fresh);
            assert_eq!(curve.segments(), fresh.segments());
            assert_eq!(curve.noise_floor(), fresh.noise_floor());
            assert_eq!(curve.is_closed(), closed);
        }
        let before = curve.clone();
        let mut bad = d.clone();
        bad[4].y = f64::NAN;
        assert_eq!(curve.refit(&bad), Err(CurveError::NonFinite { index: 4 }));
        assert!(matches!(curve.refit_closed(&d[..2]), Err(CurveError::TooFewPoints { .. })));
        let huge = [DVec3::ZERO, DVec3::splat(f64::MAX), DVec3::splat(-f64::MAX), DVec3::ZERO];
        assert!(matches!(curve.refit(&huge), Err(CurveError::Overflow { .. })));
        assert_eq!(curve, before);
        assert_eq!(curve.segments(), before.segments());
        assert_eq!(curve.position(12.5), before.position(12.5));
    }

    #[test]
    fn stated_reference_values() {
        let c = UniformBSpline::fit(&seed_open()).unwrap();
        assert!(close(c.position(0.5), DVec3::new(0.375, 1.0, -0.1), 1e-14));
        assert!(close(c.velocity(0.0), DVec3::new(2.0 / 3.0, 2.0, -4.0 / 15.0), 1e-14));
        let d = [DVec3::X, DVec3::Y, -DVec3::X, -DVec3::Y];
        let c = UniformBSpline::fit_closed(&d).unwrap();
        assert!(close(c.position(0.5), DVec3::new(0.6875, 0.6875, 0.0), 1e-14));
    }

    #[test]
    fn basis_form_equals_horner_form() {
        let c = UniformBSpline::fit(&seed_open()).unwrap();
        let p = c.control_points();
        for k in 0..=30 {
            let u = k as f64 * 0.1;
            let (i, t) = c.locate(u);
            let s = 1.0 - t;
            let b = (s * s * s * p[i]
                + (3.0 * t * t * t - 6.0 * t * t + 4.0) * p[i + 1]
                + (-3.0 * t * t * t + 3.0 * t * t + 3.0 * t + 1.0) * p[i + 2]
                + t * t * t * p[i + 3])
                / 6.0;
            assert!(close(b, c.position(u), 1e-13), "u = {u}");
        }
    }

    #[test]
    fn outside_the_domain() {
        let c = UniformBSpline::fit(&seed_open()).unwrap();
        assert_eq!(c.position(-1.0), c.position(0.0));
        assert_eq!(c.position(7.0), c.position(3.0));
        assert_eq!(c.position(f64::NAN), c.position(0.0));
        assert_eq!(c.position(f64::INFINITY), c.position(3.0));
        let d = [DVec3::X, DVec3::Y, -DVec3::X, -DVec3::Y];
        let c = UniformBSpline::fit_closed(&d).unwrap();
        assert!(close(c.position(-0.5), c.position(3.5), 1e-14));
        assert!(close(c.position(4.25), c.position(0.25), 1e-14));
        assert!(close(c.position(4.0e6 + 0.25), c.position(0.25), 1e-9));
        assert_eq!(c.position(f64::NEG_INFINITY), c.position(0.0));
    }

    #[test]
    fn small_open_curves() {
        // Two points: a straight line at constant speed.
        let c = UniformBSpline::fit(&[DVec2::ZERO, DVec2::new(2.0, 1.0)]).unwrap();
        assert_eq!(c.segment_count(), 1);
        assert!((c.position(0.5) - DVec2::new(1.0, 0.5)).length() < 1e-15);
        assert!((c.velocity(0.3) - DVec2::new(2.0, 1.0)).length() < 1e-14);
        // Three points.
        let d = [DVec2::ZERO, DVec2::new(1.0, 1.0), DVec2::new(2.0, 0.0)];
        let c = UniformBSpline::fit(&d).unwrap();
        for (i, p) in d.iter().enumerate() {
            assert!((c.position(i as f64) - *p).length() < 1e-15);
        }
        assert!(c.acceleration(0.0).length() < 1e-15);
        assert!(c.acceleration(2.0).length() < 1e-15);
    }

    #[test]
    fn control_point_curves_and_errors() {
        let p = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y, Vec2::ZERO];
        let c = UniformBSpline::from_control_points(&p, false).unwrap();
        assert_eq!(c.segment_count(), 2);
        // The curve starts at (P0 + 4 P1 + P2) / 6, not at P0.
        assert!((c.position(0.0) - (p[0] + 4.0 * p[1] + p[2]) / 6.0).length() < 1e-6);
        let c = UniformBSpline::from_control_points(&p[..4], true).unwrap();
        assert_eq!(c.segment_count(), 4);
        assert!((c.position(0.0) - c.position(4.0)).length() < 1e-6);
        assert!(matches!(
            UniformBSpline::from_control_points(&p[..3], false),
            Err(CurveError::TooFewPoints { needed: 4, given: 3, .. })
        ));
        let bad = [Vec2::ZERO, Vec2::X, Vec2::new(f32::NAN, 0.0), Vec2::Y];
        assert_eq!(UniformBSpline::from_control_points(&bad, false), Err(CurveError::NonFinite { index: 2 }));
        assert!(matches!(
            UniformBSpline::fit_closed(&[Vec2::ZERO, Vec2::X, Vec2::ZERO]),
            Err(CurveError::TooFewPoints { needed: 3, given: 2, .. })
        ));
    }

    #[test]
    fn batch_and_samples_agree_with_single_evaluation() {
        let d: Vec<Vec3A> = (0..20).map(|i| Vec3A::new(i as f32, (i as f32).sin(), 0.0)).collect();
        let c = UniformBSpline::fit(&d).unwrap();
        let us: Vec<f32> = (0..100).map(|k| k as f32 * 0.2 - 0.5).collect();
        let mut out = vec![Vec3A::ZERO; us.len()];
        c.positions_into(&us, &mut out);
        for (u, p) in us.iter().zip(&out) {
            assert_eq!(*p, c.position(*u));
        }
        c.velocities_into(&us, &mut out);
        assert_eq!(out[7], c.velocity(us[7]));
        let s: Vec<_> = c.samples(39).collect();
        assert_eq!(s.len(), 39);
        assert_eq!(s[0].0, 0.0);
        assert_eq!(s[38].0, 19.0);
        assert_eq!(s[2].1, c.position(1.0));
        assert_eq!(c.samples(1).count(), 1);
        assert_eq!(c.samples(0).count(), 0);
        let [p, v, a] = c.derivatives(3.3);
        assert_eq!(p, c.position(3.3));
        assert!((v - c.velocity(3.3)).length() < 1e-5);
        assert!((a - c.acceleration(3.3)).length() < 1e-5);
    }
}
