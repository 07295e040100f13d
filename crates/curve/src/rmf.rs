//! Rotation-minimizing frames by double reflection, and the normal interpolant in compact
//! power-form pieces for batch evaluation.

use glam::DVec3;

use crate::bspline::UniformBSpline;
use crate::frame::{Frame, perpendicular};
use crate::vector::{Scalar, Vector3};

/// Rotation-minimizing frames along a curve by the double-reflection method (Wang, Jüttler,
/// Zheng and Liu, "Computation of rotation minimizing frames", ACM TOG 2008).
///
/// The frame is propagated through `per_segment` samples per segment; between samples one
/// more double reflection carries the frame from the sample below to the exact point, so
/// the frame is continuous in `u` and its error is that of the method, O(h⁴) in the sample
/// spacing `h = 1 / per_segment`. On a closed curve the frame that comes back to the start
/// is in general rotated about the tangent (the curve's total torsion); that angle is spread
/// evenly over the loop (a rotation of `angle · u / n`), so the frames close exactly.
#[derive(Clone, Debug, PartialEq)]
pub struct RotationMinimizingFrames {
    per_segment: usize,
    closed: bool,
    /// `[position, tangent, normal]` at `u = k / per_segment`.
    samples: Vec<[DVec3; 3]>,
    /// `[w, dw/du]` at the same samples: the normal with the closing twist applied, and its
    /// exact derivative, for [`Self::normal_interpolated`].
    smooth: Vec<[DVec3; 2]>,
    closing_angle: f64,
    segments: usize,
}

/// One double-reflection step: carries the normal `r0` at `(x0, t0)` to the point `x1` with
/// tangent `t1`. Both reflections degrade gracefully: a zero step is no reflection.
fn double_reflect(x0: DVec3, t0: DVec3, r0: DVec3, x1: DVec3, t1: DVec3) -> DVec3 {
    let v1 = x1 - x0;
    let c1 = v1.length_squared();
    let (r_l, t_l) = if c1 > 0.0 {
        (r0 - v1 * (2.0 / c1 * v1.dot(r0)), t0 - v1 * (2.0 / c1 * v1.dot(t0)))
    } else {
        (r0, t0)
    };
    let v2 = t1 - t_l;
    let c2 = v2.length_squared();
    let r1 = if c2 > 0.0 { r_l - v2 * (2.0 / c2 * v2.dot(r_l)) } else { r_l };
    perpendicular(t1, r1)
}

/// The Hermite interpolant of two samples `[value, derivative]` in power form.
fn hermite_power([w0, d0]: [DVec3; 2], [w1, d1]: [DVec3; 2], h: f64) -> [DVec3; 4] {
    crate::hermite::hermite_power(w0, d0, w1, d1, h)
}

/// The rotation-minimizing normal interpolant in power-form pieces, a variable number per
/// segment (see [`RotationMinimizingFrames::normal_pieces`]).
#[derive(Clone, Debug, PartialEq)]
pub struct NormalPieces {
    /// Segment `i`'s pieces are `polys[first[i] .. first[i + 1]]`.
    first: Vec<u32>,
    polys: Vec<[DVec3; 4]>,
}

impl NormalPieces {
    /// Segment `i`'s pieces, in order, equal widths; piece `j` of `m` covers local `t` in
    /// `[j / m, (j + 1) / m]` and is evaluated at `s = t m - j`.
    pub fn segment(&self, i: usize) -> &[[DVec3; 4]] {
        &self.polys[self.first[i] as usize..self.first[i + 1] as usize]
    }

    /// Number of segments.
    pub fn segment_count(&self) -> usize {
        self.first.len() - 1
    }

    /// Number of pieces in all.
    pub fn len(&self) -> usize {
        self.polys.len()
    }

    /// `true` when there are no pieces (a curve with no segments).
    pub fn is_empty(&self) -> bool {
        self.polys.is_empty()
    }

    /// The interpolated (not yet orthonormalised) normal at segment `i`, local `t` in `[0, 1]`.
    pub fn eval(&self, i: usize, t: f64) -> DVec3 {
        let p = self.segment(i);
        let x = t * p.len() as f64;
        let j = (x.max(0.0) as usize).min(p.len() - 1);
        let s = x - j as f64;
        let [c0, c1, c2, c3] = p[j];
        c0 + (c1 + (c2 + c3 * s) * s) * s
    }
}

impl RotationMinimizingFrames {
    /// Propagates frames along `curve` starting from the normal nearest to `up` at `u = 0`,
    /// with `per_segment` samples per segment (at least 1; 8 keeps the angular error below
    /// about 1e-6 rad on typical paths).
    pub fn new<V: Vector3>(curve: &UniformBSpline<V>, up: V, per_segment: usize) -> Self {
        let per_segment = per_segment.max(1);
        let n = curve.segment_count();
        let m = n * per_segment;
        let mut samples = Vec::with_capacity(m + 1);
        let at = |k: usize| {
            let u = V::Scalar::from_f64(k as f64 / per_segment as f64);
            (curve.position(u).to_dvec3(), curve.tangent(u).to_dvec3())
        };
        let (x0, t0) = at(0);
        let mut r = perpendicular(t0, up.to_dvec3());
        samples.push([x0, t0, r]);
        for k in 1..=m {
            let [xp, tp, rp] = samples[k - 1];
            let (x, t) = if k == m && curve.is_closed() { (x0, t0) } else { at(k) };
            r = double_reflect(xp, tp, rp, x, t);
            samples.push([x, t, r]);
        }
        let closing_angle = if curve.is_closed() {
            let r0 = samples[0][2];
            r.cross(r0).dot(t0).atan2(r.dot(r0))
        } else {
            0.0
        };
        // The twisted normal w(u) = rot_T(φ(u)) r(u), φ = α u / n, and its derivative. A
        // rotation-minimizing normal obeys r' = -(r · T') T; the twist adds φ' T × w. With
        // T' = (S'' - T (T · S'')) / |S'| both are exact at the samples.
        let rate = if n > 0 { closing_angle / n as f64 } else { 0.0 };
        let smooth = samples
            .iter()
            .enumerate()
            .map(|(k, &[_, t, r])| {
                let u = k as f64 / per_segment as f64;
                let (sn, cs) = (rate * u).sin_cos();
                let w = r * cs + t.cross(r) * sn;
                let uu = V::Scalar::from_f64(u);
                let v = curve.velocity(uu).to_dvec3();
                let a = curve.acceleration(uu).to_dvec3();
                let speed = v.length();
                let dt = if speed > 1e-300 { (a - t * t.dot(a)) / speed } else { DVec3::ZERO };
                let dw = -t * w.dot(dt) + t.cross(w) * rate;
                [w, dw]
            })
            .collect();
        Self { per_segment, closed: curve.is_closed(), samples, smooth, closing_angle, segments: n }
    }

    /// The frame's unit normal at `u` (already clamped or wrapped into `[0, n]`) given the
    /// unit tangent there, by cubic Hermite interpolation of the sampled normals and their
    /// exact derivatives, made perpendicular to `tangent`. No reflection and no trigonometry:
    /// the fast path for per-frame evaluation. Its error against [`Self::normal_at`] is
    /// O(h⁴) in the sample spacing (below 1e-6 rad at 16 samples per segment on the tests'
    /// curves); it is continuous in `u`.
    #[inline]
    pub fn normal_interpolated(&self, u: f64, tangent: DVec3) -> DVec3 {
        perpendicular(tangent, self.normal_hint(u))
    }

    /// The Hermite interpolant of the sampled normals at `u` (already clamped or wrapped into
    /// `[0, n]`) before it is made perpendicular to the tangent: nearly unit and nearly
    /// perpendicular (within the O(h⁴) interpolation error). For batch callers that
    /// orthonormalise many of them at once; [`Self::normal_interpolated`] is
    /// `perpendicular(tangent, normal_hint(u))`.
    #[inline]
    pub fn normal_hint(&self, u: f64) -> DVec3 {
        let m = self.smooth.len() - 1;
        let x = u * self.per_segment as f64;
        let k = (x.max(0.0) as usize).min(m - 1);
        let s = x - k as f64;
        let h = 1.0 / self.per_segment as f64;
        let [w0, d0] = self.smooth[k];
        let [w1, d1] = self.smooth[k + 1];
        crate::hermite::hermite(w0, d0, w1, d1, h, s)
    }

    /// Number of sample intervals, `per_segment · n`.
    pub fn interval_count(&self) -> usize {
        self.smooth.len() - 1
    }

    /// The normal interpolant cut into as few power-form pieces per segment as keep it within
    /// `tolerance` of [`Self::normal_hint`]: for batch evaluation, where a smaller table
    /// means fewer cache misses. Segment `i` gets `2^j` equal pieces (the smallest `j` that
    /// passes, at most the sample count), each the cubic Hermite interpolant of the sampled
    /// normals and their exact derivatives at its ends; the test compares it with the full
    /// interpolant at every sample and at every sample interval's quarter points. Since the
    /// vectors are unit length to within the interpolation error, `tolerance` is also the
    /// angle in radians.
    pub fn normal_pieces(&self, tolerance: f64) -> NormalPieces {
        let per = self.per_segment;
        // Candidate piece counts: the powers of two that divide the sample count, then every
        // sample interval.
        let counts: Vec<usize> = (0..usize::BITS)
            .map(|j| 1usize << j)
            .take_while(|&c| c < per)
            .filter(|&c| per.is_multiple_of(c))
            .chain([per])
            .collect();
        let piece = |i: usize, count: usize, j: usize| {
            let stride = per / count;
            let k0 = i * per + j * stride;
            hermite_power(self.smooth[k0], self.smooth[k0 + stride], stride as f64 / per as f64)
        };
        let mut first = Vec::with_capacity(self.segments + 1);
        let mut polys = Vec::with_capacity(self.segments * 4);
        for i in 0..self.segments {
            first.push(polys.len() as u32);
            let fits = |count: usize| {
                let stride = per / count;
                (0..count).all(|j| {
                    let c = piece(i, count, j);
                    (0..stride).all(|f| {
                        [0.0, 0.25, 0.5, 0.75].iter().all(|&q| {
                            let s = (f as f64 + q) / stride as f64;
                            let coarse = c[0] + (c[1] + (c[2] + c[3] * s) * s) * s;
                            let u = ((i * per + j * stride + f) as f64 + q) / per as f64;
                            (coarse - self.normal_hint(u)).length() <= tolerance
                        })
                    })
                })
            };
            let count = counts.iter().copied().find(|&c| c == per || fits(c)).unwrap_or(per);
            polys.extend((0..count).map(|j| piece(i, count, j)));
        }
        first.push(polys.len() as u32);
        NormalPieces { first, polys }
    }

    /// The angle (radians) by which the propagated frame came back rotated about the tangent
    /// at the seam of a closed curve, before it was spread over the loop; 0 for open curves.
    pub fn closing_angle(&self) -> f64 {
        self.closing_angle
    }

    /// The rotation-minimizing frame at `u` of the curve these frames were built from.
    pub fn frame<V: Vector3>(&self, curve: &UniformBSpline<V>, u: V::Scalar) -> Frame<V> {
        debug_assert_eq!(curve.segment_count(), self.segments, "frames of another curve");
        let (i, t) = curve.locate(u);
        let x = curve.position(u).to_dvec3();
        let tan = curve.tangent(u).to_dvec3();
        let r = self.normal_at(i as f64 + t.to_f64(), x, tan);
        Frame::from_dvec3(tan, r)
    }

    /// The frame's unit normal at parameter `u` (already clamped or wrapped into `[0, n]`),
    /// given the curve's position and unit tangent there — for callers that have computed
    /// them anyway. `binormal = tangent × normal`.
    #[inline]
    pub fn normal_at(&self, u: f64, position: DVec3, tangent: DVec3) -> DVec3 {
        let m = self.samples.len() - 1;
        let k = ((u * self.per_segment as f64) as usize).min(m - 1);
        let [xk, tk, rk] = self.samples[k];
        let mut r = double_reflect(xk, tk, rk, position, tangent);
        if self.closed && self.closing_angle != 0.0 {
            let phi = self.closing_angle * u / self.segments as f64;
            let (s, c) = phi.sin_cos();
            r = perpendicular(tangent, r * c + tangent.cross(r) * s);
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::test_util::{assert_orthonormal, helix};

    #[test]
    fn normal_pieces_stay_within_the_tolerance_and_are_fewer() {
        let c = UniformBSpline::fit(&helix(40, 3.0)).unwrap();
        let f = RotationMinimizingFrames::new(&c, DVec3::Z, 16);
        for tol in [1e-5, 1e-7, 1e-9] {
            let p = f.normal_pieces(tol);
            assert_eq!(p.segment_count(), 39);
            let mut worst = 0.0f64;
            for k in 0..=39 * 200 {
                let u = k as f64 / 200.0;
                let (i, t) = c.locate(u);
                worst = worst.max((p.eval(i, t) - f.normal_hint(i as f64 + t)).length());
            }
            assert!(worst <= tol * 1.05, "tolerance {tol}: {worst}");
            assert!(p.len() <= f.interval_count(), "{}", p.len());
            eprintln!("tolerance {tol:e}: {} pieces of {}, worst {worst:.2e}", p.len(), f.interval_count());
        }
        // Coarse tolerances really merge samples; a tolerance of 0 keeps every one.
        assert!(f.normal_pieces(1e-5).len() < f.interval_count() / 2);
        assert_eq!(f.normal_pieces(0.0).len(), f.interval_count());
    }

    #[test]
    fn hermite_power_form_is_the_normal_interpolant() {
        let c = UniformBSpline::fit(&helix(9, 1.5)).unwrap();
        let f = RotationMinimizingFrames::new(&c, DVec3::Z, 4);
        assert_eq!(f.interval_count(), 8 * 4);
        for k in 0..f.interval_count() {
            let [c0, c1, c2, c3] = hermite_power(f.smooth[k], f.smooth[k + 1], 0.25);
            for s in [0.0, 0.3, 0.75, 1.0] {
                let u = (k as f64 + s) / 4.0;
                let p = c0 + (c1 + (c2 + c3 * s) * s) * s;
                assert!((p - f.normal_hint(u)).length() < 1e-13, "k = {k}, s = {s}");
            }
        }
    }
    #[test]
    fn interpolated_normals_match_the_double_reflection() {
        for (closed, pts) in [
            (false, helix(12, 1.5)),
            (true, {
                let mut v: Vec<DVec3> = (0..9)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / 9.0;
                        DVec3::new(3.0 * a.cos(), (2.0 * a).sin(), 2.0 * a.sin())
                    })
                    .collect();
                v.push(v[0]);
                v
            }),
        ] {
            let c = if closed {
                UniformBSpline::fit_closed(&pts).unwrap()
            } else {
                UniformBSpline::fit(&pts).unwrap()
            };
            let f = RotationMinimizingFrames::new(&c, DVec3::Y, 16);
            let n = c.segment_count() as f64;
            let mut worst = 0.0f64;
            let mut prev: Option<DVec3> = None;
            for k in 0..=4000 {
                let u = n * k as f64 / 4000.0;
                let (i, t) = c.locate(u);
                let tan = c.tangent(u);
                let a = f.normal_at(i as f64 + t, c.position(u), tan);
                let b = f.normal_interpolated(u, tan);
                assert!((b.length() - 1.0).abs() < 1e-12 && b.dot(tan).abs() < 1e-12);
                worst = worst.max(a.angle_between(b));
                if let Some(p) = prev {
                    assert!(p.angle_between(b) < 0.05, "continuous at u = {u}");
                }
                prev = Some(b);
            }
            assert!(worst < 1e-6, "closed = {closed}: {worst} rad");
        }
    }

    #[test]
    fn rmf_is_rotation_minimizing_and_continuous() {
        let c = UniformBSpline::fit(&helix(40, 2.0)).unwrap();
        let rmf = RotationMinimizingFrames::new(&c, DVec3::Z, 8);
        let mut prev = rmf.frame(&c, 0.0);
        let h = 1e-3;
        for k in 1..=39_000 {
            let u = k as f64 * h;
            let f = rmf.frame(&c, u);
            assert_orthonormal(&f);
            // Rotation-minimizing: the normal's derivative has no binormal component
            // (the frame does not spin about the tangent): dr/du · b = 0.
            let dr = (f.normal - prev.normal) / h;
            assert!(dr.dot(f.binormal).abs() < 1e-3, "u = {u}: {}", dr.dot(f.binormal));
            assert!((f.normal - prev.normal).length() < 0.01, "jump at u = {u}");
            prev = f;
        }
    }

    #[test]
    fn closed_rmf_closes_at_the_seam() {
        // A closed curve with torsion (a "tennis ball" seam) has a nonzero closing angle.
        let n = 32;
        let d: Vec<DVec3> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                DVec3::new(a.cos(), a.sin(), 0.5 * (2.0 * a).sin())
            })
            .collect();
        let c = UniformBSpline::fit_closed(&d).unwrap();
        let rmf = RotationMinimizingFrames::new(&c, DVec3::Z, 8);
        let start = rmf.frame(&c, 0.0);
        let end = rmf.frame(&c, n as f64 - 1e-9);
        assert!((start.normal - end.normal).length() < 1e-6);
        // Planar loop: RMF closes on its own.
        let flat: Vec<DVec3> = d.iter().map(|p| DVec3::new(p.x, p.y, 0.0)).collect();
        let c = UniformBSpline::fit_closed(&flat).unwrap();
        let rmf = RotationMinimizingFrames::new(&c, DVec3::Z, 8);
        assert!(rmf.closing_angle().abs() < 1e-9, "{}", rmf.closing_angle());
    }
}
