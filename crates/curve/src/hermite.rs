//! The cubic Hermite basis: the one home of the interpolant every part of kinema uses (the
//! frames' normal interpolant, glTF's `CUBICSPLINE` sampler, the export's key fitting).
//!
//! On an interval of width `h` with end values `p0`, `p1` and end derivatives `m0`, `m1`
//! (per unit of the interval's own parameter), at `s` in `[0, 1]`:
//!
//! ```text
//! p(s) = h00(s) p0 + h10(s) h m0 + h01(s) p1 + h11(s) h m1
//! h00 = 2s³ - 3s² + 1,  h10 = s³ - 2s² + s,  h01 = -2s³ + 3s²,  h11 = s³ - s²
//! ```
//!
//! In power form `p(s) = c0 + c1 s + c2 s² + c3 s³` with `c0 = p0`, `c1 = h m0`,
//! `c2 = 3 (p1 - p0) - h (2 m0 + m1)`, `c3 = 2 (p0 - p1) + h (m0 + m1)`.

use std::ops::{Add, Mul, Sub};

/// The four Hermite basis functions `[h00, h10, h01, h11]` at `s`.
#[inline]
#[must_use]
pub fn hermite_basis(s: f64) -> [f64; 4] {
    let (s2, s3) = (s * s, s * s * s);
    [2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, 3.0 * s2 - 2.0 * s3, s3 - s2]
}

/// The cubic Hermite interpolant through `(p0, m0)` and `(p1, m1)` over an interval of width
/// `h`, at `s` in `[0, 1]` (see the module docs). Works for scalars and glam vectors alike.
#[inline]
#[must_use]
pub fn hermite<V>(p0: V, m0: V, p1: V, m1: V, h: f64, s: f64) -> V
where
    V: Copy + Add<Output = V> + Mul<f64, Output = V>,
{
    let [h00, h10, h01, h11] = hermite_basis(s);
    p0 * h00 + m0 * (h * h10) + p1 * h01 + m1 * (h * h11)
}

/// The same interpolant in power form `[c0, c1, c2, c3]` in `s` (for Horner evaluation).
#[inline]
#[must_use]
pub fn hermite_power<V>(p0: V, m0: V, p1: V, m1: V, h: f64) -> [V; 4]
where
    V: Copy + Add<Output = V> + Sub<Output = V> + Mul<f64, Output = V>,
{
    let (hm0, hm1) = (m0 * h, m1 * h);
    [p0, hm0, (p1 - p0) * 3.0 - hm0 * 2.0 - hm1, (p0 - p1) * 2.0 + hm0 + hm1]
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn basis_interpolates_ends_and_derivatives() {
        assert_eq!(hermite_basis(0.0), [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(hermite_basis(1.0), [0.0, 0.0, 1.0, 0.0]);
        // Partition of unity of the value functions.
        for k in 0..=10 {
            let [a, _, c, _] = hermite_basis(k as f64 / 10.0);
            assert!((a + c - 1.0).abs() < 1e-15);
        }
        // Derivatives at the ends by central differences.
        let e = 1e-6;
        let d = |s: f64| hermite(1.0, 2.0, 4.0, -3.0, 0.5, s);
        assert!(((d(e) - d(0.0)) / e / 0.5 - 2.0).abs() < 1e-4);
        assert!(((d(1.0) - d(1.0 - e)) / e / 0.5 + 3.0).abs() < 1e-4);
    }

    #[test]
    fn reproduces_any_cubic_and_power_form_agrees() {
        // p(x) = 1 - 2x + 0.5x² + 3x³ on [0.5, 2]: the Hermite interpolant of its ends is p.
        let p = |x: f64| 1.0 - 2.0 * x + 0.5 * x * x + 3.0 * x * x * x;
        let dp = |x: f64| -2.0 + x + 9.0 * x * x;
        let (a, b) = (0.5, 2.0);
        let h = b - a;
        let c = hermite_power(p(a), dp(a), p(b), dp(b), h);
        for k in 0..=8 {
            let s = k as f64 / 8.0;
            let exact = p(a + s * h);
            assert!((hermite(p(a), dp(a), p(b), dp(b), h, s) - exact).abs() < 1e-12);
            assert!((c[0] + (c[1] + (c[2] + c[3] * s) * s) * s - exact).abs() < 1e-12);
        }
        let v = hermite(DVec3::X, DVec3::Y, DVec3::Z, DVec3::ONE, 2.0, 0.5);
        // h00 = h01 = 1/2, h10 = -h11 = 1/8, h = 2.
        assert!((v - DVec3::new(0.25, 0.0, 0.25)).length() < 1e-15);
    }
}
