//! Gauss–Legendre quadrature of the speed `|S'(t)|` of one cubic segment.
//!
//! On a segment `C(t) = a0 + a1 t + a2 t^2 + a3 t^3` the squared speed is the quartic
//!
//! ```text
//! |C'(t)|^2 = |a1 + 2 a2 t + 3 a3 t^2|^2 = q0 + q1 t + q2 t^2 + q3 t^3 + q4 t^4
//! q0 = a1·a1   q1 = 4 a1·a2   q2 = 4 a2·a2 + 6 a1·a3   q3 = 12 a2·a3   q4 = 9 a3·a3
//! ```
//!
//! so a speed sample is four multiply-adds and a square root, in `f64` whatever the curve's
//! scalar.

use crate::vector::{Scalar, Vector};

/// 8-point Gauss–Legendre abscissae on `[0, 1]` (`(1 + x_k) / 2`) and weights (`w_k / 2`).
const GL8: [(f64, f64); 8] = [
    (0.019_855_071_751_231_856, 0.050_614_268_145_188_13),
    (0.101_666_761_293_186_63, 0.111_190_517_226_687_24),
    (0.237_233_795_041_835_5, 0.156_853_322_938_943_64),
    (0.408_282_678_752_175_1, 0.181_341_891_689_181),
    (0.591_717_321_247_825, 0.181_341_891_689_181),
    (0.762_766_204_958_164_5, 0.156_853_322_938_943_64),
    (0.898_333_238_706_813_4, 0.111_190_517_226_687_24),
    (0.980_144_928_248_768_1, 0.050_614_268_145_188_13),
];

/// The squared-speed quartic of one segment, coefficients `q0..q4` (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedQuartic(pub [f64; 5]);

impl SpeedQuartic {
    /// From a segment's Horner coefficients `[a0, a1, a2, a3]`.
    pub fn new<V: Vector>(seg: &[V; 4]) -> Self {
        let d = |a: V, b: V| a.dot(b).to_f64();
        let [_, a1, a2, a3] = *seg;
        Self([
            d(a1, a1),
            4.0 * d(a1, a2),
            4.0 * d(a2, a2) + 6.0 * d(a1, a3),
            12.0 * d(a2, a3),
            9.0 * d(a3, a3),
        ])
    }

    /// `|C'(t)|`.
    #[inline]
    pub fn speed(&self, t: f64) -> f64 {
        let [q0, q1, q2, q3, q4] = self.0;
        // Rounding can push a true zero slightly negative: clamp before the root.
        (q0 + t * (q1 + t * (q2 + t * (q3 + t * q4)))).max(0.0).sqrt()
    }

    /// `∫_a^b |C'(t)| dt` by the 8-point Gauss–Legendre rule (exact for polynomial integrands
    /// of degree 15; the speed is a square root of a quartic, so this is an approximation
    /// whose error [`SpeedQuartic::integrate`] controls).
    #[inline]
    pub fn gauss8(&self, a: f64, b: f64) -> f64 {
        let h = b - a;
        let mut sum = 0.0;
        for (x, w) in GL8 {
            sum += w * self.speed(a + h * x);
        }
        sum * h
    }

    /// `∫_a^b |C'(t)| dt` to within `tol` (absolute), by adaptive bisection: the 8-point rule
    /// on `[a, b]` is compared with the sum over the two halves, and the halves are accepted
    /// when they differ by at most `tol` (which bounds the error of the coarser value; the
    /// halves are far more accurate). A `tol` below the rounding error of the value is raised
    /// to a few ulps of it; recursion stops at depth 30 in any case.
    pub fn integrate(&self, a: f64, b: f64, tol: f64) -> f64 {
        self.integrate_rec(a, b, self.gauss8(a, b), tol, 0)
    }

    fn integrate_rec(&self, a: f64, b: f64, whole: f64, tol: f64, depth: u32) -> f64 {
        let m = 0.5 * (a + b);
        let (l, r) = (self.gauss8(a, m), self.gauss8(m, b));
        // The floor of a few ulps of the value stops a tolerance below rounding from
        // recursing to the depth limit (2^30 evaluations).
        if (l + r - whole).abs() <= tol.max(8.0 * f64::EPSILON * (l + r).abs()) || depth >= 30 {
            return l + r;
        }
        self.integrate_rec(a, m, l, 0.5 * tol, depth + 1) + self.integrate_rec(m, b, r, 0.5 * tol, depth + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn weights_sum_to_one_and_rule_is_exact_for_degree_15() {
        let s: f64 = GL8.iter().map(|(_, w)| w).sum();
        assert!((s - 1.0).abs() < 1e-15);
        // ∫_0^1 x^15 dx = 1/16.
        let i: f64 = GL8.iter().map(|(x, w)| w * x.powi(15)).sum();
        assert!((i - 1.0 / 16.0).abs() < 1e-15);
    }

    #[test]
    fn parabola_length_matches_closed_form() {
        // C(t) = (t, t^2) on [0, 1]: length = sqrt(5)/2 + asinh(2)/4.
        let seg = [DVec2::ZERO, DVec2::X, DVec2::Y, DVec2::ZERO];
        let q = SpeedQuartic::new(&seg);
        let exact = 5f64.sqrt() / 2.0 + 2f64.asinh() / 4.0;
        assert!((q.integrate(0.0, 1.0, 1e-14) - exact).abs() < 1e-14);
        assert!((q.gauss8(0.0, 1.0) - exact).abs() < 1e-8);
    }
}

#[cfg(test)]
mod floor_tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn a_tolerance_below_rounding_still_returns_quickly() {
        let seg = [
            DVec3::ZERO,
            DVec3::new(30.0, -20.0, 5.0),
            DVec3::new(-40.0, 60.0, 10.0),
            DVec3::new(25.0, -30.0, 7.0),
        ];
        let q = SpeedQuartic::new(&seg);
        let start = std::time::Instant::now();
        let l = q.integrate(0.0, 1.0, 0.0);
        assert!(l.is_finite() && l > 0.0);
        assert!(start.elapsed().as_secs_f64() < 0.5, "took {:?}", start.elapsed());
        assert!((l - q.integrate(0.0, 1.0, 1e-9)).abs() < 1e-9);
    }
}
