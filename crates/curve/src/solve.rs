//! O(n) solvers for the interpolation systems of the uniform cubic B-spline.
//!
//! Interpolating the data points `D_i` at the knots, `S(i) = D_i`, gives one equation per
//! point,
//!
//! ```text
//! P_i + 4 P_{i+1} + P_{i+2} = 6 D_i
//! ```
//!
//! **Open curve, natural ends.** `S''(0) = S''(n) = 0` fixes `P_1 = D_0`, `P_{n+1} = D_n`; the
//! remaining unknowns `P_2..P_n` solve the tridiagonal system
//!
//! ```text
//! 4 P_2 + P_3                 = 6 D_1 - D_0
//! P_i + 4 P_{i+1} + P_{i+2}   = 6 D_i            (i = 2..n-2)
//! P_{n-1} + 4 P_n             = 6 D_{n-1} - D_n
//! ```
//!
//! and finally `P_0 = 2 P_1 - P_2`, `P_{n+2} = 2 P_{n+1} - P_n`. It is solved by the Thomas
//! algorithm. Its pivots `c_1 = 1/4`, `c_k = 1 / (4 - c_{k-1})` converge to `2 - √3` at the
//! rate `(2 - √3)^2 ≈ 0.072` per row, so after a few dozen rows they equal the limit to the
//! last bit; from there on the forward and backward sweeps are first-order recursive filters
//! with a constant pole, which `causal` and `anticausal` evaluate four rows per step of
//! the loop-carried dependency chain.
//!
//! **Closed curve.** With `P_0 = P_n`, `P_1 = P_{n+1}`, `P_2 = P_{n+2}` the equations for
//! `i = 0..n-1` (indices mod n) form the circulant system `Q_{j-1} + 4 Q_j + Q_{j+1} = 6 D_j`
//! with `Q_j = P_{j+1}`. Its symbol factors as
//! `z^{-1} + 4 + z = -(1/ρ) (1 - ρ z^{-1}) (1 - ρ z)` with `ρ = √3 - 2`, so
//! `Q = -ρ · anticausal(causal(6 D))`, each filter started from its exact periodic initial
//! value `Σ_k ρ^k x_{-k} / (1 - ρ^n)` (the sum is cut where `|ρ|^k` drops below the scalar's
//! epsilon). This is the recursive-filter form of periodic spline prefiltering (Unser 1999):
//! two sweeps, O(n), no pivoting, and well conditioned (the eigenvalues
//! `4 + 2 cos(2πk/n)` are all at least 2).
//!
//! Both solvers write into the caller's slice and use no other memory.

use crate::error::CurveError;
use crate::vector::{Scalar, Vector};

/// Most pivots before `c_k` has converged, for any supported scalar.
const MAX_PIVOTS: usize = 64;

/// The Thomas pivots `c_1, c_2, ...` until they stop changing. `c[0]` is unused.
/// Returns the table and `K`, the index of the first converged pivot.
fn pivots<S: Scalar>() -> ([S; MAX_PIVOTS], usize) {
    let four = S::from_f64(4.0);
    let mut c = [S::ZERO; MAX_PIVOTS];
    c[1] = S::ONE / four;
    let mut k = 1;
    while k + 1 < MAX_PIVOTS {
        let next = S::ONE / (four - c[k]);
        c[k + 1] = next;
        k += 1;
        if next == c[k - 1] {
            break;
        }
    }
    (c, k)
}

/// The causal first-order recursion `dst[j] = g·src[j] + ρ·dst[j-1]` with `dst[-1] = prev`.
/// Returns the last value written (or `prev` when empty).
///
/// The loop-carried chain advances four rows per step: with the partial sums
/// `p_k = Σ_{i<=k} ρ^{k-i} g src[j+i]` (independent of the chain), `dst[j+k] = p_k + ρ^{k+1} y`.
#[inline]
pub(crate) fn causal<V: Vector>(src: &[V], dst: &mut [V], g: V::Scalar, rho: V::Scalar, prev: V) -> V {
    debug_assert_eq!(src.len(), dst.len());
    let (r2, r3) = (rho * rho, rho * rho * rho);
    let r4 = r2 * r2;
    let mut y = prev;
    let mut s4 = src.chunks_exact(4);
    let mut d4 = dst.chunks_exact_mut(4);
    for (s, d) in (&mut s4).zip(&mut d4) {
        let p0 = s[0].scale(g);
        let p1 = s[1].scale(g) + p0.scale(rho);
        let p2 = s[2].scale(g) + p1.scale(rho);
        let p3 = s[3].scale(g) + p2.scale(rho);
        d[0] = p0 + y.scale(rho);
        d[1] = p1 + y.scale(r2);
        d[2] = p2 + y.scale(r3);
        y = p3 + y.scale(r4);
        d[3] = y;
    }
    for (s, d) in s4.remainder().iter().zip(d4.into_remainder()) {
        y = s.scale(g) + y.scale(rho);
        *d = y;
    }
    y
}

/// The anticausal recursion in place: `buf[j] = g·buf[j] + ρ·buf[j+1]` with
/// `buf[len] = next`, from the last element down. Returns the first value written.
#[inline]
pub(crate) fn anticausal<V: Vector>(buf: &mut [V], g: V::Scalar, rho: V::Scalar, next: V) -> V {
    let (r2, r3) = (rho * rho, rho * rho * rho);
    let r4 = r2 * r2;
    let mut x = next;
    let mut c4 = buf.rchunks_exact_mut(4);
    for c in &mut c4 {
        let p3 = c[3].scale(g);
        let p2 = c[2].scale(g) + p3.scale(rho);
        let p1 = c[1].scale(g) + p2.scale(rho);
        let p0 = c[0].scale(g) + p1.scale(rho);
        c[3] = p3 + x.scale(rho);
        c[2] = p2 + x.scale(r2);
        c[1] = p1 + x.scale(r3);
        x = p0 + x.scale(r4);
        c[0] = x;
    }
    for v in c4.into_remainder().iter_mut().rev() {
        x = v.scale(g) + x.scale(rho);
        *v = x;
    }
    x
}

/// Checks the result of a solve. A NaN or infinity anywhere in a sweep spreads to every
/// later value of that sweep (nothing multiplies by zero), and each sweep feeds the next, so
/// the outermost control points are non-finite whenever any is; the input is scanned only
/// on failure, to name the culprit.
fn check<V: Vector>(data: &[V], out: &[V]) -> Result<(), CurveError> {
    let last = out.len() - 1;
    if [out[0], out[1], out[last - 1], out[last]].iter().all(|p| p.is_finite()) {
        return Ok(());
    }
    if let Some(index) = data.iter().position(|d| !d.is_finite()) {
        return Err(CurveError::NonFinite { index });
    }
    let (index, magnitude) = data
        .iter()
        .enumerate()
        .map(|(i, d)| (i, d.max_abs().to_f64()))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    Err(CurveError::Overflow { index, magnitude })
}

/// Number of control points of the open interpolating curve through `point_count` points.
pub fn open_control_count(point_count: usize) -> usize {
    point_count + 2
}

/// Fits the open interpolating curve with natural ends through `data` (`D_0..D_n`, at least
/// two points) and writes its `n + 3` control points `P_0..P_{n+2}` into `out`.
///
/// Errors: fewer than two points, `out.len() != n + 3`, a non-finite point, or overflow.
pub fn fit_open_into<V: Vector>(data: &[V], out: &mut [V]) -> Result<(), CurveError> {
    if data.len() < 2 {
        return Err(CurveError::TooFewPoints { kind: "open", needed: 2, given: data.len() });
    }
    let n = data.len() - 1;
    if out.len() != n + 3 {
        return Err(CurveError::OutputLength { needed: n + 3, given: out.len() });
    }
    let six = V::Scalar::from_f64(6.0);
    out[1] = data[0];
    out[n + 1] = data[n];
    // Unknowns P_2..P_n, numbered j = 1..m, live at out[j + 1].
    let m = n - 1;
    if m >= 1 {
        let (c, k) = pivots::<V::Scalar>();
        let pivot = |j: usize| if j <= k { c[j] } else { c[k] };
        // Forward sweep: y_j = (rhs_j - y_{j-1}) c_j.
        let mut y = (data[1].scale(six) - data[0]).scale(c[1]);
        out[2] = y;
        for j in 2..=m.min(k) {
            y = (data[j].scale(six) - y).scale(c[j]);
            out[j + 1] = y;
        }
        if m > k {
            let ck = c[k];
            causal(&data[k + 1..=m], &mut out[k + 2..=m + 1], six * ck, -ck, y);
        }
        // The last row's right-hand side also loses D_n.
        out[m + 1] -= data[n].scale(pivot(m));
        // Backward sweep: x_m = y_m, x_j = y_j - c_j x_{j+1}.
        let mut x = out[m + 1];
        if m > k + 1 {
            x = anticausal(&mut out[k + 2..=m], V::Scalar::ONE, -c[k], x);
        }
        for j in (1..=(m - 1).min(k)).rev() {
            x = out[j + 1] - x.scale(c[j]);
            out[j + 1] = x;
        }
    }
    let two = V::Scalar::from_f64(2.0);
    out[0] = out[1].scale(two) - out[2];
    out[n + 2] = out[n + 1].scale(two) - out[n];
    check(data, out)
}

/// The distinct points of a closed curve's input: `data` without its last point when that
/// repeats the first (the seed writes closed data as `D_0..D_n` with `D_n = D_0`).
pub fn closed_points<V: Vector>(data: &[V]) -> &[V] {
    match data {
        [first, .., last] if data.len() >= 2 && first == last => &data[..data.len() - 1],
        _ => data,
    }
}

/// Fits the closed (periodic, C2 at the seam) interpolating curve through the distinct
/// points `data` (`D_0..D_{n-1}`, at least three; see [`closed_points`] for input with the
/// repeated first point) and writes its `n + 3` control points `P_0..P_{n+2}` into `out`,
/// the last three repeating the first three.
pub fn fit_closed_into<V: Vector>(data: &[V], out: &mut [V]) -> Result<(), CurveError> {
    let n = data.len();
    if n < 3 {
        return Err(CurveError::TooFewPoints { kind: "closed", needed: 3, given: n });
    }
    if out.len() != n + 3 {
        return Err(CurveError::OutputLength { needed: n + 3, given: out.len() });
    }
    let six = V::Scalar::from_f64(6.0);
    let rho = V::Scalar::from_f64(3f64.sqrt() - 2.0);
    let eps = V::Scalar::EPSILON;
    // Periodic initial value of a first-order filter with pole ρ over a ring read backwards
    // (or forwards) from `at`: Σ_k ρ^k x_{at ∓ k} / (1 - ρ^n).
    let periodic_sum = |x: &dyn Fn(usize) -> V| -> V {
        let mut sum = V::ZERO;
        let mut pow = V::Scalar::ONE;
        let mut k = 0;
        while k < n && pow.abs() > eps * eps {
            sum += x(k).scale(pow);
            pow = pow * rho;
            k += 1;
        }
        let rho_n = if k == n { pow } else { V::Scalar::ZERO };
        sum.scale(V::Scalar::ONE / (V::Scalar::ONE - rho_n))
    };
    // Causal sweep y_j = 6 D_j + ρ y_{j-1} into out[1..=n].
    let y0 = periodic_sum(&|k| data[(n - k) % n].scale(six));
    out[1] = y0;
    causal(&data[1..n], &mut out[2..=n], six, rho, y0);
    // Anticausal sweep w_j = y_j + ρ w_{j+1}, and Q_j = -ρ w_j, in place.
    let w_last = {
        let ys = &out[1..=n];
        periodic_sum(&|k| ys[(n - 1 + k) % n])
    };
    let q_last = w_last.scale(-rho);
    out[n] = q_last;
    anticausal(&mut out[1..n], -rho, rho, q_last);
    out[0] = out[n];
    out[n + 1] = out[1];
    out[n + 2] = out[2];
    check(data, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec2, DVec3, Vec3A};

    /// Residual of `P_i + 4 P_{i+1} + P_{i+2} = 6 D_i` for i in `rows`.
    fn max_residual(p: &[DVec3], d: &[DVec3]) -> f64 {
        (0..d.len())
            .map(|i| (p[i] + 4.0 * p[i + 1] + p[i + 2] - 6.0 * d[i]).abs().max_element())
            .fold(0.0, f64::max)
    }

    fn wavy(n: usize) -> Vec<DVec3> {
        (0..n)
            .map(|i| {
                let x = i as f64;
                DVec3::new(x.sin() * 3.0 + x * 0.1, (x * 0.37).cos() * 2.0, (x * 1.3).sin())
            })
            .collect()
    }

    #[test]
    fn pivots_converge_to_two_minus_sqrt3() {
        let (c, k) = pivots::<f64>();
        assert!(k < 40, "k = {k}");
        assert!((c[k] - (2.0 - 3f64.sqrt())).abs() < 1e-15);
        let (c32, k32) = pivots::<f32>();
        assert!(k32 < 20);
        assert!((c32[k32] - 0.267_949_2).abs() < 1e-6);
    }

    #[test]
    fn open_residuals_and_natural_ends_for_many_sizes() {
        for n_points in [2, 3, 4, 5, 6, 7, 8, 9, 33, 34, 35, 36, 37, 38, 39, 40, 41, 100, 1001] {
            let d = wavy(n_points);
            let mut p = vec![DVec3::ZERO; n_points + 2];
            fit_open_into(&d, &mut p).unwrap();
            assert!(max_residual(&p, &d) < 1e-12, "n_points = {n_points}");
            let n = n_points - 1;
            // S''(0) = P_0 - 2 P_1 + P_2, S''(n) = P_n - 2 P_{n+1} + P_{n+2}.
            assert!((p[0] - 2.0 * p[1] + p[2]).length() < 1e-12);
            assert!((p[n] - 2.0 * p[n + 1] + p[n + 2]).length() < 1e-12);
        }
    }

    #[test]
    fn closed_residuals_wrap_for_many_sizes() {
        for n in [3, 4, 5, 7, 8, 13, 29, 30, 31, 32, 33, 64, 65, 1000] {
            let d = wavy(n);
            let mut p = vec![DVec3::ZERO; n + 3];
            fit_closed_into(&d, &mut p).unwrap();
            for i in 0..n {
                let r = p[i] + 4.0 * p[i + 1] + p[i + 2] - 6.0 * d[i];
                assert!(r.abs().max_element() < 1e-12, "n = {n}, row {i}: {r}");
            }
            assert_eq!(p[0], p[n]);
            assert_eq!(p[1], p[n + 1]);
            assert_eq!(p[2], p[n + 2]);
        }
    }

    #[test]
    fn f32_simd_vectors_solve_too() {
        let d: Vec<Vec3A> = wavy(500).iter().map(|v| v.as_vec3a()).collect();
        let mut p = vec![Vec3A::ZERO; 502];
        fit_open_into(&d, &mut p).unwrap();
        for i in 0..d.len() {
            let r = p[i] + 4.0 * p[i + 1] + p[i + 2] - 6.0 * d[i];
            // f32: relative to the right-hand side's magnitude (6 |D| <= 300 here).
            assert!(r.abs().max_element() < 300.0 * 4.0 * f32::EPSILON, "row {i}: {r}");
        }
    }

    #[test]
    fn closed_points_drops_repeated_first() {
        let d = [DVec2::ZERO, DVec2::X, DVec2::Y, DVec2::ZERO];
        assert_eq!(closed_points(&d).len(), 3);
        assert_eq!(closed_points(&d[..3]).len(), 3);
        assert_eq!(closed_points::<DVec2>(&[]).len(), 0);
    }

    #[test]
    fn errors_name_the_point() {
        let mut d = wavy(50);
        let mut p = vec![DVec3::ZERO; 52];
        for bad in [0, 1, 17, 48, 49] {
            d[bad].y = f64::NAN;
            assert_eq!(fit_open_into(&d, &mut p), Err(CurveError::NonFinite { index: bad }));
            let mut pc = vec![DVec3::ZERO; 53];
            assert_eq!(fit_closed_into(&d, &mut pc), Err(CurveError::NonFinite { index: bad }));
            d[bad].y = f64::INFINITY;
            assert_eq!(fit_open_into(&d, &mut p), Err(CurveError::NonFinite { index: bad }));
            d[bad].y = 0.0;
        }
        // 1e308 in the middle still fits (the sweeps scale by 6(2 - √3) < 2, not by 6) ...
        d[20].x = 1e308;
        fit_open_into(&d, &mut p).unwrap();
        assert!(p.iter().all(|q| q.is_finite()));
        // ... but the end extrapolation P_0 = 2 D_0 - P_2 overflows.
        d[0].x = 1.7e308;
        assert!(matches!(fit_open_into(&d, &mut p), Err(CurveError::Overflow { index: 0, .. })));
        assert!(matches!(
            fit_open_into(&d[..1], &mut p),
            Err(CurveError::TooFewPoints { needed: 2, given: 1, .. })
        ));
        assert!(matches!(fit_open_into(&d, &mut p[..3]), Err(CurveError::OutputLength { .. })));
    }
}
