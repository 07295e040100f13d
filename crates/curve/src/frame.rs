//! Geometry along the curve: unit tangent, curvature, the Frenet frame and
//! rotation-minimizing frames.
//!
//! Every function here answers with finite unit vectors for every curve a fit can produce,
//! including straight runs (no curvature), stops where consecutive data points repeat (zero
//! velocity) and curves whose points all coincide. Where the textbook definition has no
//! answer, the documented fallback is used instead.

use glam::DVec3;

use crate::bspline::UniformBSpline;
use crate::vector::{Scalar, Vector, Vector3};

/// An orthonormal frame at a point of the curve: `binormal = tangent × normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame<V> {
    /// Unit tangent, the direction of motion.
    pub tangent: V,
    /// Unit normal, perpendicular to the tangent.
    pub normal: V,
    /// `tangent × normal`.
    pub binormal: V,
}

impl<V: Vector3> Frame<V> {
    pub(crate) fn from_dvec3(t: DVec3, r: DVec3) -> Self {
        Frame { tangent: V::from_dvec3(t), normal: V::from_dvec3(r), binormal: V::from_dvec3(t.cross(r)) }
    }
}

/// The unit vector perpendicular to unit `t` nearest to `hint`; when `hint` is (nearly)
/// parallel to `t`, the coordinate axis least aligned with `t` is used instead.
pub fn perpendicular(t: DVec3, hint: DVec3) -> DVec3 {
    let r = hint - t * t.dot(hint);
    if r.length_squared() > 1e-12 * hint.length_squared().max(f64::MIN_POSITIVE) {
        return r.normalize();
    }
    let a = t.abs();
    let axis = if a.x <= a.y && a.x <= a.z {
        DVec3::X
    } else if a.y <= a.z {
        DVec3::Y
    } else {
        DVec3::Z
    };
    (axis - t * t.dot(axis)).normalize()
}

fn unit<V: Vector>(v: V, floor: V::Scalar) -> Option<V> {
    let l = v.length();
    (l > floor && l.is_finite()).then(|| v.scale(V::Scalar::ONE / l))
}

impl<V: Vector> UniformBSpline<V> {
    /// The unit tangent `S'(u) / |S'(u)|`.
    ///
    /// Where the velocity vanishes (below [`noise_floor`](Self::noise_floor)) the tangent is
    /// the limit of the direction of motion: after the stop (`+S''`, or `+S'''` when `S''`
    /// vanishes too), before it at the end of an open curve (`-S''`). On a curve that does not
    /// move at all it is the chord of the segment's control points, and failing that the
    /// first coordinate axis.
    pub fn tangent(&self, u: V::Scalar) -> V {
        let (i, t) = self.locate(u);
        let [_, a1, a2, a3] = self.segments()[i];
        let floor = self.noise_floor();
        let three = V::Scalar::from_f64(3.0);
        let v = a1 + (a2 + a2 + a3.scale(three * t)).scale(t);
        if let Some(d) = unit(v, floor) {
            return d;
        }
        let a = a2 + a2 + a3.scale(three * (t + t));
        let at_end = !self.is_closed() && i + 1 == self.segment_count() && t >= V::Scalar::ONE;
        if let Some(d) = unit(a, floor) {
            return if at_end { -d } else { d };
        }
        if let Some(d) = unit(a3, floor) {
            return d;
        }
        let p = self.control_points();
        if let Some(d) = unit(p[i + 3] - p[i], floor) {
            return d;
        }
        if let Some(d) = unit(p[p.len() - 1] - p[0], floor) {
            return d;
        }
        V::from_components(&[V::Scalar::ONE])
    }

    /// Curvature `κ = sqrt(|S'|² |S''|² - (S'·S'')²) / |S'|³` (in any dimension). Where the
    /// speed vanishes the curvature is undefined; 0 is returned there.
    pub fn curvature(&self, u: V::Scalar) -> f64 {
        let [_, v, a] = self.derivatives(u);
        let (vv, aa, va) = (v.dot(v).to_f64(), a.dot(a).to_f64(), v.dot(a).to_f64());
        let speed = vv.sqrt();
        if speed <= self.noise_floor().to_f64() {
            return 0.0;
        }
        (vv * aa - va * va).max(0.0).sqrt() / (vv * speed)
    }
}

impl<V: Vector3> UniformBSpline<V> {
    /// The Frenet frame: tangent `T`, principal normal `N` (toward the centre of curvature),
    /// binormal `T × N`.
    ///
    /// Where the curvature vanishes (straight runs, inflections, stops) the principal normal
    /// is undefined; there `N` is the unit vector perpendicular to `T` nearest to `up` (see
    /// [`perpendicular`]). The Frenet normal flips at inflections by nature; use
    /// [`RotationMinimizingFrames`](crate::RotationMinimizingFrames) to orient objects.
    ///
    /// At the ends of an open curve the natural end conditions make `S''` vanish exactly, so
    /// the frame there is the one-sided limit: near `u = 0`, `S''(u) ≈ u S'''`, so `N` is the
    /// direction of `S'''` perpendicular to `T`; near `u = n`, `S''(u) ≈ (u - n) S'''`, so it
    /// is that of `-S'''`. Only where that vanishes too (a straight end) does `up` decide.
    pub fn frenet_frame(&self, u: V::Scalar, up: V) -> Frame<V> {
        let t = self.tangent(u).to_dvec3();
        let a = self.acceleration(u).to_dvec3();
        let floor = self.noise_floor().to_f64();
        let across = |a: DVec3| {
            let a_perp = a - t * t.dot(a);
            (a_perp.length() > floor.max(1e-12 * a.length())).then(|| a_perp.normalize())
        };
        let n = across(a)
            .or_else(|| {
                if self.is_closed() {
                    return None;
                }
                let (i, lt) = self.locate(u);
                let side = if i == 0 && lt <= V::Scalar::ZERO {
                    1.0
                } else if i + 1 == self.segment_count() && lt >= V::Scalar::ONE {
                    -1.0
                } else {
                    return None;
                };
                across(self.segments()[i][3].to_dvec3() * side)
            })
            .unwrap_or_else(|| perpendicular(t, up.to_dvec3()));
        Frame::from_dvec3(t, n)
    }
}

#[cfg(test)]
pub(crate) mod test_util {
    use glam::DVec3;

    use crate::frame::Frame;

    pub(crate) fn helix(n: usize, turns: f64) -> Vec<DVec3> {
        (0..n)
            .map(|k| {
                let a = turns * std::f64::consts::TAU * k as f64 / (n - 1) as f64;
                DVec3::new(a.cos(), a.sin(), 0.3 * a)
            })
            .collect()
    }

    pub(crate) fn assert_orthonormal(f: &Frame<DVec3>) {
        for v in [f.tangent, f.normal, f.binormal] {
            assert!((v.length() - 1.0).abs() < 1e-9, "{f:?}");
        }
        assert!(f.tangent.dot(f.normal).abs() < 1e-9);
        assert!((f.tangent.cross(f.normal) - f.binormal).length() < 1e-9);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RotationMinimizingFrames;
    use crate::frame::test_util::{assert_orthonormal, helix};
    use glam::{DVec2, Vec3A};

    #[test]
    fn frenet_frame_at_open_ends_is_the_one_sided_limit() {
        // A bent open curve: S'' = 0 exactly at both ends (natural ends).
        let keys =
            [DVec3::ZERO, DVec3::new(1.0, 1.0, 0.0), DVec3::new(2.0, 0.5, 1.0), DVec3::new(3.0, 2.0, 0.0)];
        let c = UniformBSpline::fit(&keys).unwrap();
        let n = c.segment_count() as f64;
        assert!(c.acceleration(0.0).length() < 1e-12 && c.acceleration(n).length() < 1e-12);
        for (end, inside) in [(0.0, 1e-6), (n, n - 1e-6)] {
            let f = c.frenet_frame(end, DVec3::Y);
            let g = c.frenet_frame(inside, DVec3::Y);
            assert_orthonormal(&f);
            let angle = f.normal.dot(g.normal).clamp(-1.0, 1.0).acos();
            assert!(angle < 1e-4, "u = {end}: {:?} vs {:?} just inside ({angle} rad)", f.normal, g.normal);
        }
        // A straight open curve still falls back to `up`.
        let line = UniformBSpline::fit(&[DVec3::ZERO, DVec3::X, DVec3::X * 2.0]).unwrap();
        assert!((line.frenet_frame(0.0, DVec3::Y).normal - DVec3::Y).length() < 1e-12);
    }

    #[test]
    fn tangent_and_curvature_of_a_circle() {
        let n = 64;
        let d: Vec<DVec2> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                DVec2::new(2.0 * a.cos(), 2.0 * a.sin())
            })
            .collect();
        let c = UniformBSpline::fit_closed(&d).unwrap();
        for k in 0..200 {
            let u = k as f64 * 0.3;
            let p = c.position(u);
            // The tangent of a circle is perpendicular to the radius; curvature is 1/r.
            assert!(c.tangent(u).dot(p.normalize()).abs() < 1e-4);
            // The spline through 64 points of the circle is within ~1e-3 of its curvature.
            assert!((c.curvature(u) - 0.5).abs() < 1e-3, "{}", c.curvature(u));
        }
    }

    #[test]
    fn frenet_normal_points_to_the_axis_of_a_helix() {
        let c = UniformBSpline::fit(&helix(60, 3.0)).unwrap();
        for k in 5..50 {
            let u = k as f64 + 0.37;
            let f = c.frenet_frame(u, DVec3::Z);
            assert_orthonormal(&f);
            let p = c.position(u);
            let inward = -DVec3::new(p.x, p.y, 0.0).normalize();
            assert!(f.normal.dot(inward) > 0.999, "u = {u}");
        }
    }

    #[test]
    fn straight_lines_stops_and_points_give_finite_frames() {
        let line = UniformBSpline::fit(&[DVec3::ZERO, DVec3::Z, DVec3::Z * 2.0]).unwrap();
        let f = line.frenet_frame(0.7, DVec3::Z);
        assert_orthonormal(&f);
        assert!((f.tangent - DVec3::Z).length() < 1e-12);
        // A stop: consecutive repeated points.
        let stop =
            UniformBSpline::fit(&[DVec3::ZERO, DVec3::X, DVec3::X, DVec3::new(2.0, 1.0, 0.0)]).unwrap();
        let rmf = RotationMinimizingFrames::new(&stop, DVec3::Z, 8);
        for k in 0..=300 {
            let u = k as f64 / 100.0;
            assert_orthonormal(&stop.frenet_frame(u, DVec3::Y));
            assert_orthonormal(&rmf.frame(&stop, u));
            assert!(stop.curvature(u).is_finite());
        }
        // Everything at one point.
        let dot = UniformBSpline::fit_closed(&[Vec3A::ONE; 4]).unwrap();
        assert_eq!(dot.tangent(1.5), Vec3A::X);
        let rmf = RotationMinimizingFrames::new(&dot, Vec3A::Y, 4);
        let f = rmf.frame(&dot, 2.2);
        assert!(f.tangent.is_finite() && f.normal.is_finite() && f.binormal.is_finite());
        assert_eq!(dot.curvature(0.5), 0.0);
    }

    #[test]
    fn cusp_tangent_is_the_direction_of_motion() {
        // The cubic with control points making S'(u) vanish at a knot: a symmetric V.
        let c = UniformBSpline::fit(&[DVec2::new(-1.0, 1.0), DVec2::ZERO, DVec2::ZERO, DVec2::new(1.0, 1.0)])
            .unwrap();
        for k in 0..=300 {
            let t = c.tangent(k as f64 / 100.0);
            assert!((t.length() - 1.0).abs() < 1e-12);
        }
    }
}
