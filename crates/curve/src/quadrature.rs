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
//!
//! Two rules integrate it: [`SpeedQuartic::gauss8`] (8-point Gauss–Legendre, for single
//! queries) and [`ChebyshevRule`] (9 Chebyshev–Lobatto points, for building tables: one set of
//! samples gives the length, partial lengths at interior nodes and an error estimate).

use crate::lanes::Lanes;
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
        Self::from_products(d, a1, a2, a3)
    }

    /// The squared speed of the segment scaled by `k` (a power of two, so the scaling is
    /// exact), `k² |C'(t)|²`, with the products taken in `f64` whatever the curve's scalar: a
    /// curve far from unit size is measured at a scale where its squared speeds neither
    /// overflow nor sink into subnormals.
    pub fn scaled<V: Vector>(seg: &[V; 4], k: f64) -> Self {
        let d = |a: V, b: V| {
            (0..V::DIM)
                .fold(0.0, |acc, i| acc + (a.component(i).to_f64() * k) * (b.component(i).to_f64() * k))
        };
        let [_, a1, a2, a3] = *seg;
        Self::from_products(d, a1, a2, a3)
    }

    fn from_products<V: Vector>(d: impl Fn(V, V) -> f64, a1: V, a2: V, a3: V) -> Self {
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
    #[cfg(test)]
    pub fn integrate(&self, a: f64, b: f64, tol: f64) -> f64 {
        self.integrate_rec(a, b, self.gauss8(a, b), tol, 0)
    }

    #[cfg(test)]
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

/// Degree `N` of the Chebyshev interpolant behind [`ChebyshevRule`] (`N + 1` nodes).
pub const CHEB_N: usize = 8;

/// A 9-point Clenshaw–Curtis rule on `[0, 1]` with what a table builder needs from the same
/// samples `f_j = f(t_j)` at the Chebyshev–Lobatto nodes `t_j = (1 - cos(jπ/8)) / 2`
/// (increasing, `t_0 = 0`, `t_4 = 1/2`, `t_8 = 1`):
///
/// - the integral `∫_0^1 p` of the degree-8 interpolant `p` of `f`, `Σ w_j f_j` (exact for
///   polynomials of degree 9);
/// - the partial integrals `∫_0^{t_k} p` at the interior nodes `k = 2, …, 6`
///   (`t = 0.146, 0.309, 0.5, 0.691, 0.854`), `Σ W_kj f_j` (exact for degree 8);
/// - an estimate of `‖f - p‖∞`: for a function analytic around the interval the Chebyshev
///   coefficients `c_k` of `f` decay geometrically, `|c_k| ≈ A r^k`, and
///   `‖f - p‖∞ <= 2 Σ_{k>8} |c_k|`. With `T = |c_7| + |c_8|` and `H = |c_5| + |c_6|` the decay
///   per coefficient is `r ≈ √(T/H)`, the tail is `T r² / (1 - r²)` (times `1 / (1 + r)`), and
///   the estimate is `2 T · min(1, 4 r²)`: three times the tail for `r <= 1/2`, and `2 T` (no
///   credit for decay) when the coefficients decay slowly or not at all, as they do near a
///   point where the speed vanishes. An integral over a part of the interval is then within
///   its width times the estimate.
///
/// This is an estimate, as every adaptive quadrature's is: a feature narrower than the node
/// spacing can hide from it. The tables built with it are measured against independent fine
/// quadrature in the tests.
#[derive(Clone, Debug, PartialEq)]
pub struct ChebyshevRule {
    /// The nodes `t_j`.
    pub nodes: [f64; CHEB_N + 1],
    /// The weights of the sums `f_j + f_{8-j}` (`j < 4`) and `f_4`: in the integral, the
    /// symmetric parts of the partial integrals to `t_3` and `t_2`, `c_6` and `c_8`.
    even: [[f64; 5]; 5],
    /// The weights of the differences `f_j - f_{8-j}` (`j < 4`): in the antisymmetric parts
    /// of the partial integrals to `t_3`, `t_4` and `t_2`, `c_5` and `c_7`.
    odd: [[f64; 5]; 4],
}

/// What [`ChebyshevRule::apply`] gives for one set of samples (on `[0, 1]`; scale by a piece's
/// width); `L` is `f64`, or SIMD lanes inside the crate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChebyshevMoments<L = f64> {
    /// `∫_0^1 p`.
    pub integral: L,
    /// `∫_0^{t_k} p` for `k` in [`CHEB_CHECKS`].
    pub partial: [L; 5],
    /// The estimate `2 T min(1, 4 r²)` of `‖f - p‖∞` (see [`ChebyshevRule`]).
    pub error: L,
}

/// The interior nodes whose partial integrals [`ChebyshevMoments::partial`] holds.
pub const CHEB_CHECKS: [usize; 5] = [2, 3, 4, 5, 6];

/// The rule, written out: the bits its definition gives (`ChebyshevRule::derive`, on x86-64
/// with glibc's `cos`; the test `the_written_rule_is_the_derived_one` checks every value).
/// Constants, not values computed at run time: the table builder's SIMD pass takes them as
/// operands (no broadcast of a loaded value), and every platform builds the same tables
/// whatever its `cos`.
const RULE: ChebyshevRule = ChebyshevRule {
    nodes: [
        f64::from_bits(0x0000000000000000),
        f64::from_bits(0x3fa37ca1866b95d0),
        f64::from_bits(0x3fc2bec333018866),
        f64::from_bits(0x3fd3c10eaca8ab4e),
        f64::from_bits(0x3fdfffffffffffff),
        f64::from_bits(0x3fe61f78a9abaa58),
        f64::from_bits(0x3feb504f333f9de6),
        f64::from_bits(0x3feec835e79946a3),
        f64::from_bits(0x3ff0000000000000),
    ],
    even: [
        [
            f64::from_bits(0x3f80410410410432),
            f64::from_bits(0x3f76795e22347c57),
            f64::from_bits(0x3f530aeeeebc7a78),
            f64::from_bits(0x3fc0000000000000),
            f64::from_bits(0x3fb0000000000000),
        ],
        [
            f64::from_bits(0x3fb2b74aee395b21),
            f64::from_bits(0x3fa0dfbb156b1036),
            f64::from_bits(0x3fa68c675fe73d45),
            f64::from_bits(0xbfc6a09e667f3bcc),
            f64::from_bits(0xbfc0000000000000),
        ],
        [
            f64::from_bits(0x3fc1e11e11e11e12),
            f64::from_bits(0x3fb38b02e1d8feb9),
            f64::from_bits(0x3fa081e962e77558),
            f64::from_bits(0xbc8a79394c9e8a0a),
            f64::from_bits(0x3fc0000000000000),
        ],
        [
            f64::from_bits(0x3fc72662a9655a91),
            f64::from_bits(0x3fa809f826098e28),
            f64::from_bits(0xbf7c0bc3895617b2),
            f64::from_bits(0x3fc6a09e667f3bce),
            f64::from_bits(0xbfc0000000000000),
        ],
        [
            f64::from_bits(0x3fc931931931931a),
            f64::from_bits(0xbf8e55508653f105),
            f64::from_bits(0x3f758569ce93d50a),
            f64::from_bits(0xbfd0000000000000),
            f64::from_bits(0x3fc0000000000000),
        ],
    ],
    odd: [
        [
            f64::from_bits(0x3f80000000000005),
            f64::from_bits(0x3c74000000000000),
            f64::from_bits(0x3c6a800000000000),
            f64::from_bits(0x3fc0000000000000),
            f64::from_bits(0x3fc0000000000000),
        ],
        [
            f64::from_bits(0x3f9cb7ff9dc73c99),
            f64::from_bits(0x3fa7174dfa79a0c3),
            f64::from_bits(0x3fa7ca9850942511),
            f64::from_bits(0xbfb87de2a6aea962),
            f64::from_bits(0xbfcd906bcf328d46),
        ],
        [
            f64::from_bits(0x3fb5099deefa50bf),
            f64::from_bits(0x3fae2b7dddfefa62),
            f64::from_bits(0x3f9e2b7dddfefa63),
            f64::from_bits(0xbfc6a09e667f3bce),
            f64::from_bits(0x3fc6a09e667f3bcb),
        ],
        [
            f64::from_bits(0x3fa3e26fca52ff44),
            f64::from_bits(0x3fbbdf936c5bebfa),
            f64::from_bits(0xbf6b0d862d6a14b9),
            f64::from_bits(0x3fcd906bcf328d44),
            f64::from_bits(0xbfb87de2a6aea965),
        ],
    ],
};

impl ChebyshevRule {
    /// The rule.
    pub fn get() -> &'static Self {
        &RULE
    }

    /// The rule computed from its definition (what [`RULE`] writes out).
    #[cfg(test)]
    fn derive() -> Self {
        let n = CHEB_N as f64;
        let nodes: [f64; CHEB_N + 1] =
            std::array::from_fn(|j| 0.5 * (1.0 - (j as f64 * std::f64::consts::PI / n).cos()));
        // Lagrange basis ℓ_j, integrated exactly by Gauss–Legendre (degree 8 <= 15).
        let basis = |j: usize, t: f64| {
            let mut v = 1.0;
            for (m, &tm) in nodes.iter().enumerate() {
                if m != j {
                    v *= (t - tm) / (nodes[j] - tm);
                }
            }
            v
        };
        let integral = |j: usize, b: f64| GL8.iter().map(|&(x, w)| w * basis(j, b * x)).sum::<f64>() * b;
        // c_k = (2/N) Σ'' f_j cos(k j π / N), Σ'' halving the end terms; c_N halved again.
        let coefficient = |k: usize, j: usize| {
            let scale = if k == CHEB_N { 1.0 / n } else { 2.0 / n };
            let half = if j == 0 || j == CHEB_N { 0.5 } else { 1.0 };
            scale * half * ((k * j) as f64 * std::f64::consts::PI / n).cos()
        };
        // The nodes are symmetric (t_{8-j} = 1 - t_j): the integral and the even coefficients
        // weigh f_j and f_{8-j} alike, the odd coefficients oppositely (and f_4 not at all),
        // and reflection turns the partial integral to t_{8-k} into the whole minus the partial
        // integral to t_k of the reflected samples. So every sum runs over the four sums and
        // four differences of mirrored samples (and f_4): half the products.
        let (t2, t3, t4) = (nodes[2], nodes[3], nodes[4]);
        let even = std::array::from_fn(|j| {
            let mirror = CHEB_N - j;
            let half = |a: f64, b: f64| if j == 4 { a } else { 0.5 * (a + b) };
            [
                integral(j, 1.0),
                half(integral(j, t3), integral(mirror, t3)),
                half(integral(j, t2), integral(mirror, t2)),
                coefficient(CHEB_N - 2, j),
                coefficient(CHEB_N, j),
            ]
        });
        let odd = std::array::from_fn(|j| {
            let mirror = CHEB_N - j;
            [
                0.5 * (integral(j, t3) - integral(mirror, t3)),
                0.5 * (integral(j, t4) - integral(mirror, t4)),
                0.5 * (integral(j, t2) - integral(mirror, t2)),
                coefficient(CHEB_N - 3, j),
                coefficient(CHEB_N - 1, j),
            ]
        });
        Self { nodes, even, odd }
    }

    /// The integral, the partial integrals and the error estimate of the samples
    /// `f[j] = f(t_j)`, in one pass (eight independent sums over the mirrored pairs).
    #[inline]
    #[cfg(test)]
    pub fn apply(&self, f: &[f64; CHEB_N + 1]) -> ChebyshevMoments {
        self.apply_lanes(f)
    }

    /// [`apply`](Self::apply) on several sets of samples at once, one per lane.
    #[inline(always)]
    pub(crate) fn apply_lanes<L: Lanes>(&self, f: &[L; CHEB_N + 1]) -> ChebyshevMoments<L> {
        let (mut even, mut odd) = ([L::splat(0.0); 5], [L::splat(0.0); 5]);
        for j in 0..4 {
            let (sum, diff) = (f[j] + f[CHEB_N - j], f[j] - f[CHEB_N - j]);
            for k in 0..5 {
                even[k] = even[k] + L::splat(self.even[j][k]) * sum;
                odd[k] = odd[k] + L::splat(self.odd[j][k]) * diff;
            }
        }
        for (e, w) in even.iter_mut().zip(self.even[4]) {
            *e = *e + L::splat(w) * f[4];
        }
        let [integral, sym3, sym2, c6, c8] = even;
        let [anti3, anti4, anti2, c5, c7] = odd;
        ChebyshevMoments {
            integral,
            // ∫_0^{t_{8-k}} p = ∫_0^1 p - (∫_0^{t_k} p of the mirrored samples); ∫_0^{1/2} p is
            // half the whole plus the antisymmetric part.
            partial: [
                sym2 + anti2,
                sym3 + anti3,
                L::splat(0.5) * integral + anti4,
                integral - sym3 + anti3,
                integral - sym2 + anti2,
            ],
            error: tail_estimate(c5.abs() + c6.abs(), c7.abs() + c8.abs()),
        }
    }
}

/// `2 T min(1, 4 r²)` with `r² = T / H` (see [`ChebyshevRule`]).
#[inline(always)]
fn tail_estimate<L: Lanes>(h: L, t: L) -> L {
    let (zero, one) = (L::splat(0.0), L::splat(1.0));
    // Where `h` is 0, `r² = 1`: no credit for decay.
    let r2 = h.gt(zero).select(t / h, one);
    L::splat(2.0) * t * (L::splat(4.0) * r2).min(one)
}

#[cfg(test)]
mod chebyshev_tests {
    use super::*;

    #[test]
    fn the_written_rule_is_the_derived_one() {
        let (written, derived) = (ChebyshevRule::get(), ChebyshevRule::derive());
        let values = |r: &ChebyshevRule| -> Vec<f64> {
            r.nodes.iter().chain(r.even.iter().flatten()).chain(r.odd.iter().flatten()).copied().collect()
        };
        for (i, (w, d)) in values(written).into_iter().zip(values(&derived)).enumerate() {
            // To the bit where `cos` rounds as glibc's does; within an ulp elsewhere.
            let ulps = (w.to_bits() as i64 - d.to_bits() as i64).abs();
            assert!(w.signum() == d.signum() && ulps <= 1, "value {i}: {w:e} written, {d:e} derived");
        }
        #[cfg(all(target_arch = "x86_64", target_env = "gnu"))]
        assert_eq!(written, &derived);
    }

    #[test]
    fn rule_is_exact_for_polynomials_and_estimates_its_error() {
        let r = ChebyshevRule::get();
        assert!((r.apply(&[1.0; CHEB_N + 1]).integral - 1.0).abs() < 1e-15);
        // ∫_0^1 t^9 = 1/10 (Clenshaw–Curtis with an even N is exact to degree N + 1).
        let m = r.apply(&r.nodes.map(|t| t.powi(9)));
        assert!((m.integral - 0.1).abs() < 1e-15);
        // Partial integrals of t^8 to the check nodes.
        let m = r.apply(&r.nodes.map(|t| t.powi(8)));
        for (i, &k) in CHEB_CHECKS.iter().enumerate() {
            let want = r.nodes[k].powi(9) / 9.0;
            assert!((m.partial[i] - want).abs() < 1e-15, "node {k}");
        }
        assert!((r.nodes[4] - 0.5).abs() < 1e-16 && r.nodes[0] == 0.0 && r.nodes[8] == 1.0);
        // A polynomial of degree 6 has no c_7, c_8; T_8 itself is all c_8 (no decay: 2 |c_8|).
        assert!(r.apply(&r.nodes.map(|t| (2.0 * t - 1.0).powi(6))).error < 1e-14);
        let m = r.apply(&r.nodes.map(|t| (8.0 * (1.0 - 2.0 * t).acos()).cos()));
        assert!((m.error - 2.0).abs() < 1e-12);
        // Functions with known interpolation error: the estimate is above the true sup-norm
        // error of the interpolant (measured on a fine grid) and within 100 times it.
        let interpolant_error = |f: &dyn Fn(f64) -> f64| {
            let fs = r.nodes.map(f);
            let p = |t: f64| {
                (0..=CHEB_N)
                    .map(|j| {
                        let l: f64 = (0..=CHEB_N)
                            .filter(|&m| m != j)
                            .map(|m| (t - r.nodes[m]) / (r.nodes[j] - r.nodes[m]))
                            .product();
                        l * fs[j]
                    })
                    .sum::<f64>()
            };
            (
                (0..=2000).map(|k| (p(k as f64 / 2000.0) - f(k as f64 / 2000.0)).abs()).fold(0.0, f64::max),
                r.apply(&fs).error,
            )
        };
        for (name, f) in [
            ("exp(3t)", &(|t: f64| (3.0 * t).exp()) as &dyn Fn(f64) -> f64),
            ("1/(1+t)", &|t: f64| 1.0 / (1.0 + t)),
            ("sqrt(0.04+(t-0.3)^2)", &|t: f64| (0.04 + (t - 0.3) * (t - 0.3)).sqrt()),
            ("sin(5t)", &|t: f64| (5.0 * t).sin()),
        ] {
            let (truth, est) = interpolant_error(f);
            assert!(est >= truth && est <= 100.0 * truth, "{name}: estimate {est:e}, error {truth:e}");
        }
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
