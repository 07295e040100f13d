//! Cutting a curve's segments into the pieces of an [`ArcLengthTable`](super::ArcLengthTable).
//!
//! Every segment is first tried whole, four segments side by side in SIMD lanes: the 9 speed
//! samples, the Chebyshev rule's length and error estimate, the inverse sextic and its two
//! checks are straight-line arithmetic, the same for every segment, so the lanes share every
//! instruction (two `f64` lanes per SSE2 register on the default target). Only a segment that fails
//! is bisected, depth first so that the pieces come out in order of `u`; both halves are
//! evaluated together, in two lanes. The lanes compute the same bits scalar code would (see
//! [`Lanes`]), so the table does not depend on which lanes evaluated a piece.

use wide::{f64x2, f64x4};

use super::{MAX_DEPTH, Piece, sextic};
use crate::error::CurveError;
use crate::lanes::Lanes;
use crate::quadrature::{CHEB_CHECKS, CHEB_N, ChebyshevRule, SpeedQuartic};

/// What the pieces of a bisected segment must meet (see the module docs of [`super`]).
#[derive(Clone, Copy, Debug)]
struct Tolerance {
    /// The largest length error estimate per unit of parameter (`τ`).
    quadrature: f64,
    /// The largest length error of the inverse at a check node: `accuracy / 4`.
    inverse: f64,
}

/// The pieces of a table and where each segment's pieces start.
pub(super) struct Cut {
    /// The pieces in order of `u`, then a sentinel starting at the total length and `u = n`.
    pub(super) pieces: Vec<Piece>,
    /// First piece of each segment; `segments + 1` entries (the last one the sentinel's).
    pub(super) seg_first: Vec<u32>,
    /// The total length.
    pub(super) total: f64,
}

/// Cuts the segments with squared speeds `quartics` into pieces whose length error estimates
/// sum to at most `accuracy / 2` and whose inverses meet `accuracy / 4` at their check nodes.
///
/// First every segment is evaluated whole, four at a time. When their error estimates fit the
/// budget and every inverse passes, those are the pieces. Otherwise a per-unit tolerance `τ` is
/// chosen ([`per_unit_tolerance`]) and the segments whose estimate exceeds it (or whose inverse
/// fails) are bisected until every piece's estimate is at most `τ` times its width.
///
/// Fails with [`CurveError::LengthOverflow`] when the total length is not finite (a speed or
/// the sum overflowed; the caller scales a curve far from unit size so this is only a length
/// beyond the largest `f64`).
pub(super) fn cut(quartics: &[SpeedQuartic], accuracy: f64) -> Result<Cut, CurveError> {
    let n = quartics.len();
    let budget = 0.5 * accuracy;
    let mut cutter = Cutter {
        quartics,
        rule: ChebyshevRule::get(),
        tolerance: Tolerance { quadrature: budget / n as f64, inverse: 0.25 * accuracy },
        pieces: Vec::with_capacity(n + 1),
        s: 0.0,
    };
    // Each segment's length and error estimate (+∞ where its inverse fails): in one AVX
    // register a block of four where the processor has AVX, else in two SSE2 registers (the
    // same bits).
    let mut whole: Vec<[f64; 2]> = Vec::with_capacity(n);
    #[cfg(target_arch = "x86_64")]
    crate::avx::dispatch(
        (&mut cutter, &mut whole),
        #[inline(always)]
        |(c, w)| c.whole_segments::<crate::avx::F64x4>(w),
        |(c, w)| c.whole_segments::<f64x4>(w),
    );
    #[cfg(not(target_arch = "x86_64"))]
    cutter.whole_segments::<f64x4>(&mut whole);
    if !cutter.s.is_finite() {
        let segment = whole.iter().position(|w| !w[0].is_finite()).unwrap_or(0);
        let magnitude = quartics[segment].0.iter().map(|c| c.abs()).sum::<f64>().sqrt();
        return Err(CurveError::LengthOverflow { segment, magnitude });
    }
    let seg_first = match per_unit_tolerance(&whole, budget, n) {
        None => (0..=n as u32).collect(),
        Some(tau) => {
            cutter.tolerance.quadrature = tau;
            let first = std::mem::replace(&mut cutter.pieces, Vec::with_capacity(n + n / 2 + 1));
            cutter.s = 0.0;
            let mut seg_first = Vec::with_capacity(n + 1);
            for (seg, (&[len, err], piece)) in whole.iter().zip(&first).enumerate() {
                seg_first.push(cutter.pieces.len() as u32);
                if err <= tau {
                    cutter.pieces.push(Piece { s0: cutter.s, ..*piece });
                    cutter.s += len;
                } else {
                    cutter.bisect(Span { seg, ta: 0.0, tb: 1.0, depth: 0 });
                }
            }
            seg_first.push(cutter.pieces.len() as u32);
            seg_first
        }
    };
    let total = cutter.s;
    cutter.pieces.push(Piece { s0: total, u0: n as f64, h: [0.0; 6] });
    Ok(Cut { pieces: cutter.pieces, seg_first, total })
}

/// Steps per octave of the per-unit tolerance `τ` (as bits: `2^3 = 8` steps).
const TOLERANCE_STEP_BITS: u32 = 3;

/// The per-unit tolerance `τ` for bisecting the segments whose `[length, error estimate]` are
/// `whole` (estimate `+∞` where the inverse failed), or `None` when the whole segments already
/// fit `budget`.
///
/// A segment whose estimate `e` is at most `τ` is kept whole; any other is cut into pieces each
/// within `τ` times its width, so it contributes at most `τ`: the total is at most
/// `f(τ) = Σ min(e_i, τ)`, which grows with `τ`. `τ` is the largest value on a grid of eight
/// steps per octave (a float with only three mantissa bits) with `f(τ) <= budget`, found from a
/// histogram of the estimates on that grid (their exponents and top mantissa bits) in one
/// pass, and never below `budget / n`, where `f <= budget` holds whatever the estimates. (A
/// grid of octaves alone can leave `τ` almost half of what the budget allows, and every cut
/// piece then twice as fine as it needs to be.)
fn per_unit_tolerance(whole: &[[f64; 2]], budget: f64, n: usize) -> Option<f64> {
    const OCTAVES: usize = 64;
    const BINS: usize = OCTAVES << TOLERANCE_STEP_BITS;
    const SHIFT: u32 = 52 - TOLERANCE_STEP_BITS;
    let floor = budget / n as f64;
    // Bin 0 starts at the grid value at or below the floor; 64 octaves above it every estimate
    // exceeds the budget (n < 2^64), so it is cut whatever `τ`.
    let origin = (floor.to_bits() >> SHIFT) as i64;
    let (mut sum, mut count) = ([0.0f64; BINS], [0u32; BINS]);
    // The estimates below bin 0 (always kept; those beyond the bins and the failed inverses
    // are always cut).
    let (mut below, mut below_count) = (0.0, 0u32);
    // (`total` only decides whether to cut at all.)
    let (mut total, mut failed) = (0.0, false);
    for &[_, e] in whole {
        if e.is_finite() {
            total += e;
            match usize::try_from((e.to_bits() >> SHIFT) as i64 - origin) {
                Ok(bin) if bin < BINS => {
                    sum[bin] += e;
                    count[bin] += 1;
                }
                Ok(_) => {}
                Err(_) => {
                    below += e;
                    below_count += 1;
                }
            }
        } else {
            failed = true;
        }
    }
    if !failed && total <= budget {
        return None;
    }
    // τ = the lower edge of bin b: bins below b are kept (their sums, added from the smallest
    // up), bins from b up are cut (τ each). The bound grows with b: scan upwards and stop at
    // the first that does not fit.
    let (mut kept_sum, mut kept, mut best) = (below, below_count, floor);
    for b in 1..BINS {
        kept_sum += sum[b - 1];
        kept += count[b - 1];
        let tau = f64::from_bits(((origin + b as i64) as u64) << SHIFT);
        if tau < floor {
            continue;
        }
        if kept_sum + tau * f64::from(whole.len() as u32 - kept) > budget {
            break;
        }
        best = tau;
    }
    Some(best)
}

/// Pieces side by side, one per lane: the lane's segment's squared-speed coefficients and the
/// piece `[ta, tb]` of it, with `1 / (tb - ta)` (exact: the widths are powers of two).
struct Candidates<L> {
    q: [L; 5],
    ta: L,
    tb: L,
    inv_dt: L,
}

/// What [`Cutter::evaluate`] finds for each lane's piece.
struct Verdict<L> {
    len: L,
    /// The length's error estimate (0 where it is below rounding).
    err: L,
    /// The inverse sextic in the length from the piece's start (see `Piece`'s `h`).
    h: [L; 6],
    /// Bit `lane`: the length meets the tolerance.
    length_ok: u32,
    /// Bit `lane`: the inverse is monotone and meets the tolerance at the check nodes.
    inverse_ok: u32,
    /// Bit `lane`: the sextic's scaled coefficients are finite.
    scaled_ok: u32,
}

impl<L: Lanes> Verdict<L> {
    /// Lane by lane (the first `L::LANES` entries).
    #[inline(always)]
    fn outcomes(&self) -> [Outcome; 4] {
        let (len, err) = (self.len.to_array4(), self.err.to_array4());
        let h = self.h.map(Lanes::to_array4);
        std::array::from_fn(|l| Outcome {
            len: len[l],
            err: err[l],
            h: std::array::from_fn(|k| h[k][l]),
            length_ok: self.length_ok >> l & 1 == 1,
            inverse_ok: self.inverse_ok >> l & 1 == 1,
            scaled_ok: self.scaled_ok >> l & 1 == 1,
        })
    }
}

/// One lane of a [`Verdict`].
#[derive(Clone, Copy, Debug, Default)]
struct Outcome {
    len: f64,
    err: f64,
    h: [f64; 6],
    length_ok: bool,
    inverse_ok: bool,
    scaled_ok: bool,
}

/// A piece `[ta, tb]` of segment `seg`, bisected `depth` times.
#[derive(Clone, Copy, Debug)]
struct Span {
    seg: usize,
    ta: f64,
    tb: f64,
    depth: u32,
}

struct Cutter<'a> {
    quartics: &'a [SpeedQuartic],
    rule: &'static ChebyshevRule,
    tolerance: Tolerance,
    pieces: Vec<Piece>,
    /// Arc length at the end of the last piece pushed.
    s: f64,
}

impl Cutter<'_> {
    /// Every segment evaluated whole, four at a time in `L`'s lanes (the rest one at a time),
    /// kept as a piece, its `[length, error estimate]` (+∞ where its inverse fails) pushed to
    /// `whole`.
    #[inline(always)]
    fn whole_segments<L: Lanes>(&mut self, whole: &mut Vec<[f64; 2]>) {
        let quartics = self.quartics;
        let mut keep = |cutter: &mut Cutter, seg: usize, outcome: &Outcome| {
            cutter.keep(Span { seg, ta: 0.0, tb: 1.0, depth: 0 }, outcome);
            whole.push([outcome.len, if outcome.inverse_ok { outcome.err } else { f64::INFINITY }]);
        };
        let mut blocks = quartics.chunks_exact(L::LANES);
        for (b, block) in blocks.by_ref().enumerate() {
            let coefficient = |k: usize| L::from_fn(|l| block[l].0[k]);
            let segments = Candidates::<L> {
                q: [coefficient(0), coefficient(1), coefficient(2), coefficient(3), coefficient(4)],
                ta: L::splat(0.0),
                tb: L::splat(1.0),
                inv_dt: L::splat(1.0),
            };
            let outcomes = self.evaluate(&segments, true).outcomes();
            for (lane, outcome) in outcomes.iter().take(L::LANES).enumerate() {
                keep(self, L::LANES * b + lane, outcome);
            }
        }
        let rest = quartics.len() - blocks.remainder().len();
        for (i, q) in blocks.remainder().iter().enumerate() {
            let [outcome, ..] =
                self.evaluate(&Candidates::<f64> { q: q.0, ta: 0.0, tb: 1.0, inv_dt: 1.0 }, true).outcomes();
            keep(self, rest + i, &outcome);
        }
    }

    /// Keeps the piece of `span` or bisects it.
    #[inline]
    fn settle(&mut self, span: Span, outcome: &Outcome) {
        if outcome.length_ok && outcome.inverse_ok || span.depth >= MAX_DEPTH {
            self.keep(span, outcome);
        } else {
            self.bisect(span);
        }
    }

    /// Appends the piece of `span`.
    #[inline]
    fn keep(&mut self, span: Span, outcome: &Outcome) {
        let Outcome { len, h, inverse_ok, scaled_ok, .. } = *outcome;
        // At the depth limit a piece is kept either way; without a usable sextic it is
        // inverted exactly, marked by NaN coefficients.
        let h = if inverse_ok && scaled_ok { h } else { [f64::NAN; 6] };
        let u0 = span.seg as f64 + span.ta;
        self.pieces.push(Piece { s0: self.s, u0, h });
        self.s += len;
    }

    /// Evaluates both halves of `span` (in two lanes) and settles each, left first.
    fn bisect(&mut self, span: Span) {
        let Span { seg, ta, tb, depth } = span;
        let tm = 0.5 * (ta + tb);
        let halves = Candidates::<f64x2> {
            q: self.quartics[seg].0.map(f64x2::splat),
            ta: f64x2::from_array([ta, tm]),
            tb: f64x2::from_array([tm, tb]),
            inv_dt: f64x2::splat(1.0 / (tm - ta)),
        };
        let [left, right, ..] = self.evaluate(&halves, depth + 1 >= MAX_DEPTH).outcomes();
        self.settle(Span { seg, ta, tb: tm, depth: depth + 1 }, &left);
        self.settle(Span { seg, ta: tm, tb, depth: depth + 1 }, &right);
    }

    /// Decides each lane's piece from one set of 9 speed samples: the length, its error
    /// estimate, the end slopes of the inverse sextic, and the true lengths and speeds at the
    /// five interior nodes (see [`ChebyshevRule`]). The inverse counts only on a
    /// piece whose length is accepted unless `inverse_regardless` (a whole segment, whose
    /// length is judged against the budget later, or a piece at the depth limit).
    #[inline(always)]
    fn evaluate<L: Lanes>(&self, c: &Candidates<L>, inverse_regardless: bool) -> Verdict<L> {
        let (rule, s) = (self.rule, L::splat);
        let (zero, one) = (s(0.0), s(1.0));
        let dt = c.tb - c.ta;
        // The samples in mirrored pairs about the midpoint: Q(±y) = E(y²) ± y O(y²).
        let [p0, p1, p2, p3, p4] = midpoint_quartic(&c.q, c.ta, dt);
        // Rounding can push a true zero slightly negative: clamp before the root, but let an
        // overflow (NaN) through, to be reported.
        let root = |x: L| x.max_or_nan(zero).sqrt();
        let mut f = [root(p0); CHEB_N + 1];
        for j in 0..CHEB_N / 2 {
            let y = rule.nodes[j] - 0.5;
            let yy = s(y * y);
            let (even, odd) = (p0 + yy * (p2 + yy * p4), s(y) * (p1 + yy * p3));
            (f[j], f[CHEB_N - j]) = (root(even + odd), root(even - odd));
        }
        let m = rule.apply_lanes(&f);
        let len = dt * m.integral;
        // Below a few ulps of the length, the estimate measures rounding, not error.
        let err = dt * m.error;
        let tiny = len.le(s(1e-300));
        let err = err.le(s(8.0 * f64::EPSILON) * len).or(tiny).select(zero, err);
        let length_ok = err.le(s(self.tolerance.quadrature) * dt);
        let inv_len = len.gt(zero).select(one / len, zero);
        // The sextic through the piece's ends with their slopes and through the nodes t_2, t_4
        // and t_6, whose lengths are known; checked at t_3 and t_5, near the peaks of its
        // error's two large lobes (the two outer lobes are a seventh of their size). A NaN
        // fails the comparison, so it is never accepted.
        let scale = dt * inv_len;
        let sigma = m.partial.map(|p| scale * p);
        // Below a few ulps of the piece's length, as for the length, the check would measure
        // rounding (and refine without end for an accuracy too fine for the curve's size).
        let inverse_tol = s(self.tolerance.inverse).max(s(32.0 * f64::EPSILON) * len);
        let (through, checks) = ([0, 2, 4], [1, 3]);
        let (h, monotone) = inverse_sextic(
            len * c.inv_dt,
            [f[0], f[CHEB_N]],
            through.map(|i| (sigma[i], rule.nodes[CHEB_CHECKS[i]])),
        );
        let checked = checks.iter().fold(monotone, |ok, &i| {
            let k = CHEB_CHECKS[i];
            let e = (sextic(&h, sigma[i]) - s(rule.nodes[k])).abs() * f[k];
            ok.and((dt * e).le(inverse_tol))
        });
        let inverse_ok = tiny.or(length_ok.or(L::mask(inverse_regardless)).and(checked));
        // A piece of no length keeps the identity (its σ is always 0).
        let identity = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        // The sextic in the length from the piece's start, `x = σ len`: coefficient `k` times
        // `dt / len^k`. Those powers overflow on a piece shorter than about 1e-51, which is
        // then inverted exactly, as a piece without a usable sextic is.
        let mut scale = dt;
        let h: [L; 6] = std::array::from_fn(|k| {
            scale = scale * inv_len;
            tiny.select(s(identity[k]), h[k]) * scale
        });
        let scaled_ok = h.iter().fold(L::mask(true), |ok, c| ok.and(c.finite()));
        Verdict {
            len,
            err,
            h,
            length_ok: length_ok.bits(),
            inverse_ok: inverse_ok.bits(),
            scaled_ok: scaled_ok.bits(),
        }
    }
}

/// The squared speed of the piece `[ta, ta + dt]` about its midpoint `m`: the coefficients
/// `p_k` of `Q(m + dt y) = Σ p_k y^k`, `y` in `[-1/2, 1/2]` (a Taylor shift,
/// `p_k = dt^k Q⁽ᵏ⁾(m) / k!`). Symmetric sample pairs `±y` then share the even and odd parts.
#[inline(always)]
fn midpoint_quartic<L: Lanes>(q: &[L; 5], ta: L, dt: L) -> [L; 5] {
    let s = L::splat;
    let [q0, q1, q2, q3, q4] = *q;
    let m = ta + s(0.5) * dt;
    let c0 = q0 + m * (q1 + m * (q2 + m * (q3 + m * q4)));
    let c1 = q1 + m * (s(2.0) * q2 + m * (s(3.0) * q3 + m * (s(4.0) * q4)));
    let c2 = q2 + m * (s(3.0) * q3 + m * (s(6.0) * q4));
    let c3 = q3 + m * (s(4.0) * q4);
    let dt2 = dt * dt;
    [c0, c1 * dt, c2 * dt2, c3 * (dt2 * dt), q4 * (dt2 * dt2)]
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
fn inverse_sextic<L: Lanes>(k: L, f: [L; 2], through: [(L, f64); 3]) -> ([L; 6], L) {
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
    let finite = h.iter().fold(L::mask(true), |ok, c| ok.and(c.finite()));
    let monotone = bernstein.iter().fold(finite, |ok, &b| ok.and(s(0.0).le(b)));
    (h, monotone)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::UniformBSpline;
    use glam::DVec3;

    fn quartics() -> Vec<SpeedQuartic> {
        let d: Vec<DVec3> = (0..12)
            .map(|i| {
                let x = i as f64;
                DVec3::new((x * 0.9).sin() * 4.0, (x * 0.4).cos() * 3.0, x * x * 0.05)
            })
            .collect();
        UniformBSpline::fit(&d).unwrap().segments().iter().map(SpeedQuartic::new).collect()
    }

    fn cutter(quartics: &[SpeedQuartic]) -> Cutter<'_> {
        let tolerance = Tolerance { quadrature: 1e-9, inverse: 1e-7 };
        Cutter { quartics, rule: ChebyshevRule::get(), tolerance, pieces: Vec::new(), s: 0.0 }
    }

    #[test]
    fn the_midpoint_quartic_is_the_squared_speed() {
        for q in quartics() {
            for (ta, tb) in [(0.0, 1.0), (0.25, 0.5), (0.75, 0.875)] {
                let p = midpoint_quartic(&q.0, ta, tb - ta);
                for k in 0..=10 {
                    let y = k as f64 / 10.0 - 0.5;
                    let shifted = p.iter().rev().fold(0.0, |acc, c| acc * y + c);
                    let t = ta + (tb - ta) * (0.5 + y);
                    let direct = q.speed(t).powi(2);
                    assert!((shifted - direct).abs() <= 1e-12 * direct.max(1.0), "{shifted} vs {direct}");
                }
            }
        }
    }

    #[test]
    fn the_inverse_reproduces_a_monotone_sextic() {
        // τ(σ) = σ + σ²(1 - σ)²(0.3 - 0.4σ + 0.2σ²): its slopes at the ends and three interior
        // points determine it, so the interpolant is exact (and monotone: τ' > 0 on [0, 1]).
        let tau = |x: f64| x + x * x * (1.0 - x) * (1.0 - x) * (0.3 - 0.4 * x + 0.2 * x * x);
        let slope = |x: f64| (tau(x + 1e-7) - tau(x - 1e-7)) / 2e-7;
        let xs = [0.15, 0.5, 0.85];
        let (h, monotone) =
            inverse_sextic(1.0, [1.0 / slope(0.0), 1.0 / slope(1.0)], xs.map(|x| (x, tau(x))));
        assert_eq!(monotone.bits(), 1);
        for k in 0..=20 {
            let x = k as f64 / 20.0;
            assert!((sextic(&h, x) - tau(x)).abs() < 1e-8, "σ = {x}");
        }
        // A sextic that doubles back is refused.
        let (_, monotone) = inverse_sextic(1.0, [1.0, 1.0], [(0.2, 0.3), (0.5, 0.7), (0.8, 0.4)]);
        assert_eq!(monotone.bits(), 0);
    }

    #[test]
    fn every_lane_width_decides_the_same_bits() {
        let quartics = quartics();
        let cutter = cutter(&quartics);
        let bits = |o: &Outcome| {
            let mut v = vec![o.len.to_bits(), o.err.to_bits()];
            v.extend(o.h.map(f64::to_bits));
            v.extend([u64::from(o.length_ok), u64::from(o.inverse_ok), u64::from(o.scaled_ok)]);
            v
        };
        for block in quartics.chunks_exact(4) {
            let four = Candidates::<f64x4> {
                q: std::array::from_fn(|k| f64x4::from_fn(|l| block[l].0[k])),
                ta: f64x4::splat(0.0),
                tb: f64x4::splat(1.0),
                inv_dt: f64x4::splat(1.0),
            };
            let wide = cutter.evaluate(&four, true).outcomes();
            for (l, q) in block.iter().enumerate() {
                let [one, ..] = cutter
                    .evaluate(&Candidates::<f64> { q: q.0, ta: 0.0, tb: 1.0, inv_dt: 1.0 }, true)
                    .outcomes();
                assert_eq!(bits(&wide[l]), bits(&one), "lane {l}");
                // And as either half of a pair of lanes, on a piece of the segment.
                let two = Candidates::<f64x2> {
                    q: q.0.map(f64x2::splat),
                    ta: f64x2::from_array([0.25, 0.5]),
                    tb: f64x2::from_array([0.5, 0.75]),
                    inv_dt: f64x2::splat(4.0),
                };
                let pair = cutter.evaluate(&two, false).outcomes();
                for (i, (ta, tb)) in [(0.25, 0.5), (0.5, 0.75)].into_iter().enumerate() {
                    let [one, ..] =
                        cutter.evaluate(&Candidates::<f64> { q: q.0, ta, tb, inv_dt: 4.0 }, false).outcomes();
                    assert_eq!(bits(&pair[i]), bits(&one), "half {i}");
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx_pass_gives_the_bits_of_the_sse2_pass() {
        // 4k + 3 segments: whole blocks and a remainder.
        let quartics: Vec<SpeedQuartic> = quartics().into_iter().cycle().take(4 * 37 + 3).collect();
        let bits = |c: &Cutter, w: &[[f64; 2]]| {
            let mut v: Vec<u64> = w.iter().flat_map(|e| e.map(f64::to_bits)).collect();
            for p in &c.pieces {
                v.extend([p.s0.to_bits(), p.u0.to_bits()]);
                v.extend(p.h.map(f64::to_bits));
            }
            v.push(c.s.to_bits());
            v
        };
        let (mut sse, mut avx) = (cutter(&quartics), cutter(&quartics));
        let (mut sse_whole, mut avx_whole) = (Vec::new(), Vec::new());
        sse.whole_segments::<f64x4>(&mut sse_whole);
        let ran = crate::avx::dispatch(
            (&mut avx, &mut avx_whole),
            |(c, w)| {
                c.whole_segments::<crate::avx::F64x4>(w);
                true
            },
            |_| false,
        );
        if !ran {
            eprintln!("no AVX on this processor: the SSE2 pass alone runs");
            return;
        }
        assert_eq!(sse.pieces.len(), quartics.len());
        assert_eq!(bits(&sse, &sse_whole), bits(&avx, &avx_whole));
    }

    /// The error bound `Σ min(e_i, τ)` of keeping the segments within `τ` and cutting the rest.
    fn bound(whole: &[[f64; 2]], tau: f64) -> f64 {
        whole.iter().map(|&[_, e]| e.min(tau)).sum()
    }

    #[test]
    fn whole_segments_within_the_budget_are_kept() {
        let whole = vec![[1.0, 1e-4]; 10];
        assert_eq!(per_unit_tolerance(&whole, 1.001e-3, 10), None);
        assert!(per_unit_tolerance(&whole, 0.9e-3, 10).is_some());
        // A failed inverse is cut whatever the budget.
        let mut failed = whole.clone();
        failed[3][1] = f64::INFINITY;
        assert!(per_unit_tolerance(&failed, 1.0, 10).is_some());
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// Estimates over twenty decades, zeros, and now and then a failed inverse.
        #[test]
        fn the_tolerance_is_the_largest_grid_value_within_the_budget(
            estimates in proptest::collection::vec(
                proptest::prop_oneof![
                    1 => proptest::strategy::Just(f64::INFINITY),
                    1 => proptest::strategy::Just(0.0),
                    18 => proptest::strategy::Strategy::prop_map(0.0f64..1.0, |r| 10f64.powf(-20.0 * r)),
                ],
                1..1400,
            ),
            decades in 0.0f64..12.0,
        ) {
            use proptest::prelude::*;
            let whole: Vec<[f64; 2]> = estimates.iter().map(|&e| [1.0, e]).collect();
            let (n, budget) = (whole.len(), 10f64.powf(-decades));
            let Some(tau) = per_unit_tolerance(&whole, budget, n) else {
                prop_assert!(whole.iter().all(|w| w[1].is_finite()) && bound(&whole, f64::INFINITY) <= budget);
                return Ok(());
            };
            let floor = budget / n as f64;
            prop_assert!(tau >= floor, "{tau:e} below {floor:e}");
            prop_assert!(bound(&whole, tau) <= budget * (1.0 + 1e-12), "{tau:e}");
            if tau > floor {
                let step = 1u64 << (52 - TOLERANCE_STEP_BITS);
                prop_assert_eq!(tau.to_bits() % step, 0, "{:e} is on the grid", tau);
                let next = f64::from_bits(tau.to_bits() + step);
                prop_assert!(bound(&whole, next) > budget, "{tau:e} is not the largest");
            }
        }
    }
}
