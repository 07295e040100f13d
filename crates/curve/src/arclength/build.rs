//! Cutting a curve's segments into the pieces of an [`ArcLengthTable`](super::ArcLengthTable).
//!
//! Every segment is first tried whole, four segments side by side in SIMD lanes: the 9 speed
//! samples, the Chebyshev rule's length and error estimate, the inverse sextic and its two
//! checks are straight-line arithmetic, the same for every segment, so the lanes share every
//! instruction (two `f64` lanes per SSE2 register on the default target). Only a segment that fails
//! is bisected, depth first so that the pieces come out in order of `u`; both halves are
//! evaluated together, in two lanes. The lanes compute the same bits scalar code would (see
//! [`Lanes`]), so the table does not depend on which lanes evaluated a piece.

use std::ops::RangeInclusive;

use wide::{f64x2, f64x4};

use super::inverse::{inverse_sextic, sextic};
use super::{MAX_DEPTH, Piece};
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
    /// The segments' squared speeds.
    pub(super) quartics: Vec<SpeedQuartic>,
    /// Within a small factor of the largest squared coefficient of any segment (see
    /// [`magnitude`]).
    pub(super) squared: f64,
}

/// Within a small factor of the largest `|a_k|²` of the segment with squared speed `q`,
/// whatever the signs.
#[inline(always)]
fn magnitude(q: &SpeedQuartic) -> f64 {
    q.0[0] + q.0[2].abs() + q.0[4]
}

/// Cuts `n` segments, the squared speed of segment `i` being `quartic(i)`, into pieces whose
/// length error estimates sum to at most `accuracy / 2` and whose inverses meet `accuracy / 4`
/// at their check nodes.
///
/// One pass in order of `u`: every segment's squared speed is computed and the segment
/// evaluated whole, four at a time (the squared speeds come from the segments' coefficients
/// in the same loop, so their loads overlap the arithmetic), and kept as one piece when its
/// inverse passes and its estimate fits the budget left ([`Budget`]); otherwise it is
/// bisected there and then, until every piece's estimate is at most the segment's per-unit
/// tolerance times its width. Each piece is written once, in place.
///
/// Returns `None`, having stopped early, as soon as a segment's [`magnitude`] is beyond `range`
/// or NaN, or the largest so far is below it and not 0: the caller measures such a curve again
/// at a scale (a curve near unit size is never given up; one far from it is given up at its
/// first segments).
///
/// Fails with [`CurveError::LengthOverflow`] when the total length is not finite (a speed or
/// the sum overflowed; the caller scales a curve far from unit size so this is only a length
/// beyond the largest `f64`).
pub(super) fn cut(
    n: usize,
    quartic: impl Fn(usize) -> SpeedQuartic,
    accuracy: f64,
    range: RangeInclusive<f64>,
) -> Result<Option<Cut>, CurveError> {
    let mut cutter = Cutter::new(n, accuracy);
    // In one AVX register a block of four where the processor has AVX, else in two SSE2
    // registers (the same bits).
    #[cfg(target_arch = "x86_64")]
    let done = crate::avx::dispatch(
        (&mut cutter, quartic),
        #[inline(always)]
        |(c, q)| c.whole_segments::<crate::avx::F64x4>(n, q, &range),
        |(c, q)| c.whole_segments::<f64x4>(n, q, &range),
    );
    #[cfg(not(target_arch = "x86_64"))]
    let done = cutter.whole_segments::<f64x4>(n, quartic, &range);
    if !done {
        return Ok(None);
    }
    let Cutter { mut pieces, mut seg_first, s: total, quartics, squared, .. } = cutter;
    if !total.is_finite() {
        // The piece before the first start that is not finite has the length that overflowed.
        let first = pieces.iter().position(|p| !p.s0.is_finite()).unwrap_or(pieces.len());
        let segment = (pieces[first - 1].u0 as usize).min(n - 1);
        let magnitude = quartics[segment].0.iter().map(|c| c.abs()).sum::<f64>().sqrt();
        return Err(CurveError::LengthOverflow { segment, magnitude });
    }
    seg_first.push(pieces.len() as u32);
    pieces.push(Piece { s0: total, u0: n as f64, h: [0.0; 6] });
    Ok(Some(Cut { pieces, seg_first, total, quartics, squared }))
}

/// The length error budget, spent in order of `u`.
///
/// Segment `i` (from 0) may bring the estimates spent so far up to its allowance
/// `(i + 1) · share`, `share = budget / n`: a segment kept whole spends its estimate `e`, a cut
/// one the estimates of its pieces, each at most its width times the segment's per-unit
/// tolerance `τ = allowance - spent`. The allowance grows by `share` a segment and the spent
/// never passes it, so the whole curve spends at most the budget. What a segment leaves
/// unspent is there for the ones after it: a segment whose estimate is several shares is kept
/// whole when the segments before it left room (with a tolerance of one share for every
/// segment, `τ` never above `budget / n`, 3–6% more pieces were cut on the benchmark's curve).
/// Pieces kept at the depth limit may spend more than their tolerance; `τ` stays at least one
/// share.
#[derive(Clone, Copy, Debug)]
struct Budget {
    /// `budget / n`.
    share: f64,
    /// The estimates of the pieces kept so far.
    spent: f64,
}

impl Budget {
    fn new(budget: f64, n: usize) -> Self {
        Self { share: budget / n as f64, spent: 0.0 }
    }

    /// Segment `seg`'s allowance.
    #[inline]
    fn allowance(&self, seg: usize) -> f64 {
        // (Through u32, exact: one conversion instruction, where `usize` takes several.)
        self.share * f64::from(seg as u32 + 1)
    }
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
        let lanes = Lanewise::of(self);
        std::array::from_fn(|l| lanes.outcome(l))
    }
}

/// A [`Verdict`]'s lanes as arrays, from which one lane's [`Outcome`] is read at a time (an
/// array of four outcomes built at once is kept in memory and copied).
struct Lanewise {
    len: [f64; 4],
    err: [f64; 4],
    h: [[f64; 4]; 6],
    length_ok: u32,
    inverse_ok: u32,
    scaled_ok: u32,
}

impl Lanewise {
    #[inline(always)]
    fn of<L: Lanes>(v: &Verdict<L>) -> Self {
        Self {
            len: v.len.to_array4(),
            err: v.err.to_array4(),
            h: [
                v.h[0].to_array4(),
                v.h[1].to_array4(),
                v.h[2].to_array4(),
                v.h[3].to_array4(),
                v.h[4].to_array4(),
                v.h[5].to_array4(),
            ],
            length_ok: v.length_ok,
            inverse_ok: v.inverse_ok,
            scaled_ok: v.scaled_ok,
        }
    }

    /// Lane `l`'s outcome.
    #[inline(always)]
    fn outcome(&self, l: usize) -> Outcome {
        Outcome {
            len: self.len[l],
            err: self.err[l],
            h: std::array::from_fn(|k| self.h[k][l]),
            length_ok: self.length_ok >> l & 1 == 1,
            inverse_ok: self.inverse_ok >> l & 1 == 1,
            scaled_ok: self.scaled_ok >> l & 1 == 1,
        }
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

struct Cutter {
    /// The squared speeds of the segments evaluated so far.
    quartics: Vec<SpeedQuartic>,
    /// The largest [`magnitude`] so far.
    squared: f64,
    tolerance: Tolerance,
    budget: Budget,
    pieces: Vec<Piece>,
    /// First piece of each segment settled so far.
    seg_first: Vec<u32>,
    /// Arc length at the end of the last piece pushed.
    s: f64,
}

impl Cutter {
    /// A cutter of `n` segments to `accuracy`, none evaluated yet.
    fn new(n: usize, accuracy: f64) -> Self {
        let budget = Budget::new(0.5 * accuracy, n);
        Cutter {
            quartics: Vec::with_capacity(n),
            squared: 0.0,
            tolerance: Tolerance { quadrature: budget.share, inverse: 0.25 * accuracy },
            budget,
            // (A few segments in a hundred are cut on everyday curves, 15% at 1e-6 on the
            // benchmark's; beyond that the vector grows.)
            pieces: Vec::with_capacity(n + n / 4 + 1),
            seg_first: Vec::with_capacity(n + 1),
            s: 0.0,
        }
    }

    /// Every segment (`n`, the squared speed of segment `i` being `quartic(i)`) evaluated
    /// whole, four at a time in `L`'s lanes (the rest one at a time), and settled in order
    /// ([`Cutter::settle_whole`]). False, stopped early, where [`Cutter::measured`] is.
    #[inline(always)]
    fn whole_segments<L: Lanes>(
        &mut self,
        n: usize,
        quartic: impl Fn(usize) -> SpeedQuartic,
        range: &RangeInclusive<f64>,
    ) -> bool {
        let blocks = n / L::LANES;
        for b in 0..blocks {
            let first = L::LANES * b;
            // (A loop, not `from_fn`: a closure left as a call would leave the pass's
            // arithmetic as calls too, see `dispatch`.)
            let mut block = [SpeedQuartic([0.0; 5]); 4];
            for (l, q) in block.iter_mut().take(L::LANES).enumerate() {
                *q = quartic(first + l);
            }
            if !self.settle_block::<L>(first, &block, range) {
                return false;
            }
        }
        for seg in L::LANES * blocks..n {
            let block =
                [quartic(seg), SpeedQuartic([0.0; 5]), SpeedQuartic([0.0; 5]), SpeedQuartic([0.0; 5])];
            if !self.settle_block::<f64>(seg, &block, range) {
                return false;
            }
        }
        true
    }

    /// Segments `first..first + L::LANES`, whose squared speeds lead `block`, evaluated whole
    /// side by side and settled in order; false where [`Cutter::measured`] is.
    #[inline(always)]
    fn settle_block<L: Lanes>(
        &mut self,
        first: usize,
        block: &[SpeedQuartic; 4],
        range: &RangeInclusive<f64>,
    ) -> bool {
        for q in &block[..L::LANES] {
            if !self.measured(q, range) {
                return false;
            }
        }
        self.quartics.extend_from_slice(&block[..L::LANES]);
        let coefficient = |k: usize| L::from_fn(|l| block[l].0[k]);
        let segments = Candidates::<L> {
            q: [coefficient(0), coefficient(1), coefficient(2), coefficient(3), coefficient(4)],
            ta: L::splat(0.0),
            tb: L::splat(1.0),
            inv_dt: L::splat(1.0),
        };
        let lanes = Lanewise::of(&self.evaluate(&segments, true));
        for lane in 0..L::LANES {
            self.settle_whole(first + lane, &lanes.outcome(lane));
        }
        true
    }

    /// Takes `q`'s [`magnitude`] into the largest so far; false where it is beyond `range`
    /// or NaN (products that overflowed), or where the largest so far is below `range` and not
    /// 0.
    #[inline(always)]
    fn measured(&mut self, q: &SpeedQuartic, range: &RangeInclusive<f64>) -> bool {
        let m = magnitude(q);
        self.squared = self.squared.max(m);
        m <= *range.end() && (self.squared == 0.0 || self.squared >= *range.start())
    }

    /// Keeps segment `seg` as one piece, evaluated whole as `outcome`, when its inverse passes
    /// and its estimate fits its allowance ([`Budget`]); else bisects it.
    #[inline]
    fn settle_whole(&mut self, seg: usize, outcome: &Outcome) {
        self.seg_first.push(self.pieces.len() as u32);
        let (allowance, spent) = (self.budget.allowance(seg), self.budget.spent);
        let span = Span { seg, ta: 0.0, tb: 1.0, depth: 0 };
        if outcome.inverse_ok && spent + outcome.err <= allowance {
            self.keep(span, outcome);
        } else {
            self.tolerance.quadrature = (allowance - spent).max(self.budget.share);
            self.bisect(span);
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
        let Outcome { len, err, h, inverse_ok, scaled_ok, .. } = *outcome;
        // At the depth limit a piece is kept either way; without a usable sextic it is
        // inverted exactly, marked by NaN coefficients.
        let h = if inverse_ok && scaled_ok { h } else { [f64::NAN; 6] };
        let u0 = f64::from(span.seg as u32) + span.ta;
        self.pieces.push(Piece { s0: self.s, u0, h });
        self.s += len;
        self.budget.spent += err;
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
        // (The rule is a constant: its weights and nodes are the pass's operands.)
        let (rule, s) = (ChebyshevRule::get(), L::splat);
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
        // (Arrays written out and loops, not `map`, `from_fn` or `fold`: inside the AVX pass a
        // closure left as a call leaves its arithmetic as calls, see `avx::dispatch`.)
        let [p0, p1, p2, p3, p4] = m.partial;
        let sigma = [scale * p0, scale * p1, scale * p2, scale * p3, scale * p4];
        // Below a few ulps of the piece's length, as for the length, the check would measure
        // rounding (and refine without end for an accuracy too fine for the curve's size).
        let inverse_tol = s(self.tolerance.inverse).max(s(32.0 * f64::EPSILON) * len);
        let node = |i: usize| (sigma[i], rule.nodes[CHEB_CHECKS[i]]);
        let (h, monotone) = inverse_sextic(len * c.inv_dt, [f[0], f[CHEB_N]], [node(0), node(2), node(4)]);
        let mut checked = monotone;
        for i in [1, 3] {
            let k = CHEB_CHECKS[i];
            let e = (sextic(&h, sigma[i]) - s(rule.nodes[k])).abs() * f[k];
            checked = checked.and((dt * e).le(inverse_tol));
        }
        let inverse_ok = tiny.or(length_ok.or(L::mask(inverse_regardless)).and(checked));
        // A piece of no length keeps the identity (its σ is always 0).
        let identity = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        // The sextic in the length from the piece's start, `x = σ len`: coefficient `k` times
        // `dt / len^k`. Those powers overflow on a piece shorter than about 1e-51, which is
        // then inverted exactly, as a piece without a usable sextic is.
        let (mut scale, mut scaled, mut scaled_ok) = (dt, h, L::mask(true));
        for k in 0..6 {
            scale = scale * inv_len;
            scaled[k] = tiny.select(s(identity[k]), h[k]) * scale;
            scaled_ok = scaled_ok.and(scaled[k].finite());
        }
        let h = scaled;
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

#[cfg(test)]
mod tests;
