//! A piece's inverse `τ(σ)`, its parameter fraction at its length fraction: the monotone
//! sextic the builder fits (in SIMD lanes) and the evaluation a query runs.

use crate::lanes::Lanes;

/// `x (h1 + h2 x + h3 x² + h4 x³ + h5 x⁴ + h6 x⁵)`, by Estrin's scheme:
/// `x ((h1 + h2 x) + x² (h3 + h4 x) + x⁴ (h5 + h6 x))` has a dependency chain of five
/// operations where Horner's has twelve (a query's latency is mostly this chain).
/// The builder's checks evaluate the same form, in the length fraction, in SIMD lanes.
#[inline(always)]
pub(super) fn sextic<L: Lanes>(h: &[L; 6], x: L) -> L {
    let [h1, h2, h3, h4, h5, h6] = *h;
    let x2 = x * x;
    x * ((h1 + h2 * x) + x2 * (h3 + h4 * x) + (x2 * x2) * (h5 + h6 * x))
}

/// The inverse of a piece with `k = len / dt` and end speeds `f`, a sextic `τ(σ)`: the piece's
/// parameter fraction at its length fraction `σ`, through `(0, 0)` and `(1, 1)` with the slopes
/// `dτ/dσ = k / |C'|` there, and through the three interior points `through` (`(σ, τ)`).
///
/// With the cubic Hermite `C(σ) = α σ + (3 - 2α - β) σ² + (α + β - 2) σ³` of the ends, the
/// sextic is `C + σ² (1 - σ)² g(σ)`, `g = a + b σ + c σ²` the quadratic through the three
/// points' `(τ - C) / (σ² (1 - σ)²)` (Newton's divided differences): in the basis `σ, …, σ⁶`
/// the coefficients are `[α, 3 - 2α - β + a, α + β - 2 + b - 2a, a - 2b + c, b - 2c, c]`. Its
/// error vanishes twice at each end and once at each interior point, so it is spread in four
/// lobes. The mask is set where the sextic is finite and provably monotone: its derivative, a
/// quintic, has non-negative Bernstein coefficients (sufficient, by the convex hull property).
/// It is clear where an end speed is zero.
#[inline(always)]
pub(super) fn inverse_sextic<L: Lanes>(k: L, f: [L; 2], through: [(L, f64); 3]) -> ([L; 6], L) {
    let s = L::splat;
    let one = s(1.0);
    // Two divisions, each at the head of its own chain (a query-time table is built from
    // long dependency chains; the divisions are their slowest links).
    let k_over = k / (f[0] * f[1]);
    let (alpha, beta) = (k_over * f[1], k_over * f[0]);
    let (c2, c3) = (s(3.0) - s(2.0) * alpha - beta, alpha + beta - s(2.0));
    // At each point, τ - C(σ) = W g(σ) with W = σ² (1 - σ)²: `r` and `W`.
    // A function forced inline, not a closure over an array `map`: inside the AVX pass a
    // closure kept as a call would leave its arithmetic as calls too.
    #[inline(always)]
    fn residual<L: Lanes>((x, tau): (L, f64), [alpha, c2, c3]: [L; 3]) -> (L, L) {
        let cubic = x * (alpha + x * (c2 + x * c3));
        let w = x * (L::splat(1.0) - x);
        (L::splat(tau) - cubic, w * w)
    }
    let [(x0, _), (x1, _), (x2, _)] = through;
    let cubic = [alpha, c2, c3];
    let ((r0, w0), (r1, w1), (r2, w2)) =
        (residual(through[0], cubic), residual(through[1], cubic), residual(through[2], cubic));
    // g_i = r_i / W_i and the divided differences over the gaps, from one division:
    // g_i = r_i W_j W_k / P with P = W0 W1 W2, and the gaps over G = d01 d12 d02.
    let (w01, w12) = (w0 * w1, w1 * w2);
    let (d01, d12, d02) = (x1 - x0, x2 - x1, x2 - x0);
    let (p, g) = (w01 * w2, d01 * d12 * d02);
    let inv = one / (p * g);
    let (inv_p, inv_gaps) = (inv * g, inv * p);
    let (g0, g1, g2) = (r0 * w12 * inv_p, r1 * (w0 * w2) * inv_p, r2 * w01 * inv_p);
    let f01 = (g1 - g0) * (d12 * d02) * inv_gaps;
    let f12 = (g2 - g1) * (d01 * d02) * inv_gaps;
    let c = (f12 - f01) * (d01 * d12) * inv_gaps;
    let b = f01 - c * (x0 + x1);
    let a = g0 - x0 * (f01 - c * x1);
    let h = [alpha, c2 + a, c3 + b - s(2.0) * a, a - s(2.0) * b + c, b - s(2.0) * c, c];
    // h' = Σ d_j σ^j (j = 0..5) in the Bernstein basis of degree 5: the i-th coefficient is
    // Σ_{j<=i} C(i, j) / C(5, j) d_j.
    let d = [h[0], s(2.0) * h[1], s(3.0) * h[2], s(4.0) * h[3], s(5.0) * h[4], s(6.0) * h[5]];
    let bernstein = [
        d[0],
        d[0] + s(0.2) * d[1],
        d[0] + s(0.4) * d[1] + s(0.1) * d[2],
        d[0] + s(0.6) * d[1] + s(0.3) * d[2] + s(0.1) * d[3],
        d[0] + s(0.8) * d[1] + s(0.6) * d[2] + s(0.4) * d[3] + s(0.2) * d[4],
        d[0] + d[1] + d[2] + d[3] + d[4] + d[5],
    ];
    let mut monotone = L::mask(true);
    for k in 0..6 {
        monotone = monotone.and(h[k].finite()).and(s(0.0).le(bernstein[k]));
    }
    (h, monotone)
}
