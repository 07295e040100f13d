//! Arc length `s(u) = ∫_0^u |S'(v)| dv` and its inverse, tabulated once per curve.
//!
//! [`ArcLengthTable::new`] cuts every segment adaptively into *pieces* `[t0, t1]` on which
//!
//! 1. the length is known to within the accuracy: the speed is sampled at the 9
//!    Chebyshev–Lobatto nodes of the piece, and the error estimates of the interpolants
//!    ([`ChebyshevRule`](crate::quadrature::ChebyshevRule): the last two Chebyshev coefficients)
//!    of all pieces sum to at most `accuracy / 2`, so the accumulated length has error below
//!    `accuracy / 2` (as far as the estimates hold). The budget is shared, not split evenly: it
//!    is spent in order of `u`, and a segment with a larger error keeps it whole when the
//!    segments before it left room (see `build::Budget`);
//! 2. the inverse `u(s)` is a monotone sextic in `σ = (s - s0) / L`: through `(0, t0)` and
//!    `(1, t1)` with the slopes `dt/ds = 1 / |S'|` there, and through the nodes `t_2`, `t_4`
//!    and `t_6` of the piece (`t = 0.15, 0.5, 0.85`), whose lengths come from the same samples
//!    (partial integrals of the interpolant). Its derivative has non-negative Bernstein
//!    coefficients, which makes it monotone, and its error at the nodes `t_3` and `t_5` (near
//!    the peaks of the two large lobes of the interpolation remainder
//!    `∝ σ²(1-σ)²(σ-σ_2)(σ-σ_4)(σ-σ_6)`; its two outer lobes are a seventh of their height) is
//!    below `accuracy / 4` in length, i.e. `|S'| · |Δu| <= accuracy / 4`. This is a check at
//!    two points, not a proof for every `s`; the tests measure the worst error over dense
//!    samples of random curves (up to 3% above `accuracy / 4`, so within the accuracy with
//!    room to spare). The remainder's largest lobe is a twentieth of that of a quintic through
//!    two interior nodes, the inverse this table used before: at accuracy 1e-6 on the
//!    benchmark's curve, 8% of the segments fail it where 22% failed the quintic. The piece
//!    stores the sextic in the length from its start, its coefficients scaled by the powers of
//!    `1 / L`, so a query needs no division and no clamp.
//!
//! One piece costs 9 speed samples (a quartic and a square root each), and a well-sampled
//! curve needs one piece per segment at everyday accuracies. Whole segments are evaluated four
//! at a time in SIMD lanes, and only the ones that fail are bisected (`build`).
//!
//! Pieces next to a point where the speed vanishes (a cusp, a stop) never meet condition 2;
//! below `2^-16` of a segment they are kept and inverted exactly instead (bisection guarded
//! Newton on the quadrature). A query finds its piece through a uniform index over length
//! with twice as many buckets as pieces, where all but a few buckets hold at most one piece
//! start: one comparison, no search (a search among the few starts of a crowded bucket
//! otherwise), then one sextic, evaluated by Estrin's scheme for a short dependency chain.

mod build;
mod inverse;

use crate::bspline::{UniformBSpline, locate};
use crate::error::CurveError;
use crate::quadrature::SpeedQuartic;
use crate::vector::{Scalar, Vector};
use inverse::sextic;

/// Deepest bisection of a segment into pieces (`2^-16` of a segment).
const MAX_DEPTH: u32 = 16;

/// One piece: what a query needs, in one 64-byte cache line. Its length and parameter width
/// are the differences to the next piece's `s0` and `u0` (a sentinel follows the last piece).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(align(64))]
struct Piece {
    /// Arc length at the start of the piece.
    s0: f64,
    /// Curve parameter at the start of the piece.
    u0: f64,
    /// Inverse sextic in the measured length from the piece's start, `x = (s - s0) / scale`
    /// (the table's `length_scale`): `u = u0 + x (h1 + x (h2 + … + x h6))`, the sextic in the
    /// length fraction `σ = x / len` with coefficient `k` scaled by `du / len^k`. NaN on a
    /// piece inverted exactly instead.
    h: [f64; 6],
}

/// The arc-length parametrisation of one curve: lengths at any `u` and the parameter at any
/// length, to a stated absolute accuracy.
///
/// ```
/// use glam::DVec2;
/// use kinema_curve::{ArcLengthTable, UniformBSpline};
///
/// let line = UniformBSpline::fit(&[DVec2::ZERO, DVec2::new(3.0, 4.0)])?;
/// let table = ArcLengthTable::new(&line, 1e-9)?;
/// assert!((table.length() - 5.0).abs() < 1e-9);
/// assert!((table.param_at_length(2.5) - 0.5).abs() < 1e-9);
/// # Ok::<(), kinema_curve::CurveError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ArcLengthTable {
    closed: bool,
    accuracy: f64,
    total: f64,
    /// The segments' squared speeds, measured at the scale `1 / length_scale`.
    quartics: Vec<SpeedQuartic>,
    /// True length per measured length (a power of two; 1 for a curve near unit size).
    length_scale: f64,
    /// `1 / length_scale` (exact).
    measure: f64,
    pieces: Vec<Piece>,
    /// First piece of each segment; `segments + 1` entries.
    seg_first: Vec<u32>,
    /// The length index: `B` equal buckets of length ([`Bucket`]).
    buckets: Vec<Bucket>,
    /// `B / total`.
    bucket_scale: f64,
}

/// One bucket `b` of the length index, the lengths `s` with `⌊s · B / total⌋ = b` (clamped
/// to the last bucket): `first`, the last piece starting in an earlier bucket (the piece
/// holding the bucket's start), and `count`, how many pieces start inside the bucket after it.
/// With `count <= 1` (all but a few buckets, with twice as many buckets as pieces) the piece
/// of `s` is `first + (s >= split)`, `split` the start of the one piece inside (`+∞` if none):
/// a comparison, not a search.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Bucket {
    split: f64,
    first: u32,
    count: u32,
}

/// A per-caller hint for [`ArcLengthTable::param_at_length_cached`]: the last piece found, so
/// steady playback finds the next one in one or two comparisons.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LengthCursor(u32);

impl ArcLengthTable {
    /// Builds the table of `curve` with absolute `accuracy` in the curve's length units:
    /// [`length_at`](Self::length_at) is within `accuracy` of the true length and
    /// [`param_at_length`](Self::param_at_length) returns a `u` whose true length is within
    /// `accuracy` of the request. Accuracies below the rounding error of the lengths
    /// themselves (about `1e-15` of the total) cannot be delivered: a piece is not refined
    /// further once its errors are within a few ulps of its own length, so such a request costs
    /// a bounded number of pieces per segment (114 on a smooth test curve at 1e-17 of its
    /// length; at most 3,389 over 3,000 random curves with stops, back-and-forth lines and
    /// rounding-noise shapes at accuracies from 1e-30 to 1e10), where it once cost the depth
    /// limit's 2^16.
    ///
    /// A curve far from unit size (coordinates beyond `2^±40`, say `1e200` or `1e-160`) is
    /// measured at a power-of-two scale near 1 and its lengths scaled back exactly, so its
    /// squared speeds neither overflow nor lose their precision in subnormals.
    ///
    /// Fails with [`CurveError::LengthOverflow`] when the curve's length exceeds the largest
    /// `f64`, and [`CurveError::InvalidAccuracy`] for an accuracy that is not positive and
    /// finite.
    pub fn new<V: Vector>(curve: &UniformBSpline<V>, accuracy: f64) -> Result<Self, CurveError> {
        if !(accuracy > 0.0 && accuracy.is_finite()) {
            return Err(CurveError::InvalidAccuracy { accuracy });
        }
        // Squared speeds are products of the segments' coefficients: far from unit size they
        // overflow or sink into subnormals and lose their precision. Such a curve (its squared
        // coefficients beyond 2^±80, seen in the pass that computes them, which stops there)
        // is measured again at a power-of-two scale `k` that brings its largest coefficient
        // near 1, and its lengths are scaled back exactly.
        let segments = curve.segments();
        let (n, range) = (segments.len(), 2f64.powi(-80)..=2f64.powi(80));
        let unit = build::cut(n, |i| SpeedQuartic::new(&segments[i]), accuracy, range.clone())?;
        // (A squared speed of 0 may be a stationary curve or one so small its squares
        // underflow: `scale_exponent` tells them apart.)
        let exponent = match &unit {
            Some(cut) if range.contains(&cut.squared) => 0,
            _ => scale_exponent(segments),
        };
        let (k, length_scale) = (2f64.powi(-exponent), 2f64.powi(exponent));
        let mut cut = match unit {
            Some(cut) if exponent == 0 => cut,
            // Measured at a scale, only a NaN squared speed is given up: a curve that is not
            // finite.
            _ => build::cut(n, |i| SpeedQuartic::scaled(&segments[i], k), accuracy * k, 0.0..=f64::INFINITY)?
                .ok_or(CurveError::LengthOverflow { segment: 0, magnitude: f64::INFINITY })?,
        };
        if exponent != 0 {
            // The sextics stay in measured lengths (`invert` measures `s - s0` again).
            for p in &mut cut.pieces {
                p.s0 *= length_scale;
            }
            cut.total *= length_scale;
            if !cut.total.is_finite() {
                let first = cut.pieces.iter().position(|p| !p.s0.is_finite()).unwrap_or(1);
                let segment = (cut.pieces[first.saturating_sub(1)].u0 as usize).min(n - 1);
                let magnitude =
                    cut.quartics[segment].0.iter().map(|c| c.abs()).sum::<f64>().sqrt() * length_scale;
                return Err(CurveError::LengthOverflow { segment, magnitude });
            }
        }
        let mut table = Self {
            closed: curve.is_closed(),
            accuracy,
            total: cut.total,
            quartics: cut.quartics,
            length_scale,
            measure: k,
            pieces: cut.pieces,
            seg_first: cut.seg_first,
            buckets: Vec::new(),
            bucket_scale: 0.0,
        };
        table.build_buckets();
        Ok(table)
    }

    fn build_buckets(&mut self) {
        let n = self.piece_count();
        let nb = (2 * n).max(1);
        // (A total too short for its reciprocal puts every piece in the first bucket, searched.)
        let scale = nb as f64 / self.total;
        self.bucket_scale = if self.total > 0.0 && scale.is_finite() { scale } else { 0.0 };
        // One sweep over the pieces: their buckets (as `find_piece` computes them, rounding
        // included) never decrease. A bucket is written when the first piece beyond it is met;
        // the empty buckets skipped on the way hold the piece before (it spans them).
        let scale = self.bucket_scale;
        let pieces = &self.pieces[..n];
        let mut buckets = Vec::with_capacity(nb);
        let mut open = Bucket { split: f64::INFINITY, first: 0, count: 0 };
        let mut open_index = 0;
        for (j, p) in pieces.iter().enumerate().skip(1) {
            let b = bucket_of(p.s0, scale, nb);
            if b == open_index {
                if open.count == 0 {
                    open.split = p.s0;
                }
                open.count += 1;
                continue;
            }
            buckets.push(open);
            // Usually none or one (twice as many buckets as pieces).
            while buckets.len() < b {
                buckets.push(Bucket { split: f64::INFINITY, first: j as u32 - 1, count: 0 });
            }
            (open, open_index) = (Bucket { split: p.s0, first: j as u32 - 1, count: 1 }, b);
        }
        buckets.push(open);
        buckets.resize(nb, Bucket { split: f64::INFINITY, first: n.saturating_sub(1) as u32, count: 0 });
        self.buckets = buckets;
    }

    /// Total length of the curve over `[0, n]`.
    pub fn length(&self) -> f64 {
        self.total
    }

    /// The accuracy the table was built for.
    pub fn accuracy(&self) -> f64 {
        self.accuracy
    }

    /// Number of pieces the segments were cut into (a measure of the table's size).
    pub fn piece_count(&self) -> usize {
        self.pieces.len() - 1
    }

    /// Arc length from `u = 0` to `u` (clamped or wrapped like the curve; a closed curve's
    /// length is the length within the current lap, in `[0, length())`).
    pub fn length_at(&self, u: f64) -> f64 {
        let n = self.quartics.len();
        let (i, t) = locate(u, n, self.closed);
        let (a, b) = (self.seg_first[i] as usize, self.seg_first[i + 1] as usize);
        let u = i as f64 + t;
        let k = a + self.pieces[a..b].partition_point(|p| p.u0 <= u).saturating_sub(1);
        let p = &self.pieces[k];
        let t0 = p.u0 - i as f64;
        p.s0 + self.quartics[i].gauss8(t0, t) * self.length_scale
    }

    /// The parameter `u` at arc length `s`: `length_at(param_at_length(s)) ≈ s` within the
    /// accuracy, monotone in `s`. An open curve clamps `s` to `[0, length()]`; a closed curve
    /// wraps it. A curve of zero length answers 0.
    pub fn param_at_length(&self, s: f64) -> f64 {
        if self.total == 0.0 {
            return 0.0;
        }
        let s = self.wrap(s);
        self.invert(self.find_piece(s), s)
    }

    /// [`param_at_length`](Self::param_at_length) with a cursor remembered between calls:
    /// when `s` lies in the cursor's piece or the next one, no search is made.
    #[inline]
    pub fn param_at_length_cached(&self, s: f64, cursor: &mut LengthCursor) -> f64 {
        let s = self.wrap(s);
        let c = cursor.0 as usize;
        let k = if self.holds(c, s) {
            c
        } else if self.holds(c + 1, s) {
            c + 1
        } else {
            self.find_piece(s)
        };
        cursor.0 = k as u32;
        self.invert(k, s)
    }

    /// Whether piece `k` (not the sentinel) holds length `s`.
    #[inline]
    fn holds(&self, k: usize, s: f64) -> bool {
        match (self.pieces.get(k), self.pieces.get(k + 1)) {
            (Some(p), Some(next)) => p.s0 <= s && s <= next.s0,
            _ => false,
        }
    }

    #[inline]
    fn wrap(&self, s: f64) -> f64 {
        if s >= 0.0 && s <= self.total {
            s
        } else if self.closed && s.is_finite() && self.total > 0.0 {
            s.rem_euclid(self.total).min(self.total)
        } else if s > self.total {
            self.total
        } else {
            0.0
        }
    }

    /// The piece holding length `s` (in `[0, total]`): the last one starting at or before it.
    #[inline]
    fn find_piece(&self, s: f64) -> usize {
        let e = self.buckets[bucket_of(s, self.bucket_scale, self.buckets.len())];
        let first = e.first as usize;
        if e.count <= 1 {
            return first + usize::from(s >= e.split);
        }
        let inside = &self.pieces[first..=first + e.count as usize];
        first + inside.partition_point(|p| p.s0 <= s).saturating_sub(1)
    }

    /// The parameter at length `s` in piece `k`.
    #[inline]
    fn invert(&self, k: usize, s: f64) -> f64 {
        let p = &self.pieces[k];
        // `s >= s0` (the piece starts at or before `s`); `measure` is a power of two, exact.
        let x = (s - p.s0) * self.measure;
        let u = p.u0 + sextic(&p.h, x);
        // (x is finite, so only a piece without a sextic gives NaN.)
        if u.is_nan() { self.invert_exact(k, s) } else { u }
    }

    #[cold]
    fn invert_exact(&self, k: usize, s: f64) -> f64 {
        let (p, next) = (&self.pieces[k], &self.pieces[k + 1]);
        let du = next.u0 - p.u0;
        let i = (p.u0 as usize).min(self.quartics.len() - 1);
        let q = &self.quartics[i];
        let t0 = p.u0 - i as f64;
        // In measured lengths (see `length_scale`).
        let target = (s - p.s0) / self.length_scale;
        let tolerance = 0.25 * self.accuracy / self.length_scale;
        let (mut lo, mut hi) = (t0, t0 + du);
        let len = next.s0 - p.s0;
        let sigma = if len > 0.0 { ((s - p.s0) / len).clamp(0.0, 1.0) } else { 0.0 };
        let mut t = t0 + du * sigma;
        for _ in 0..100 {
            let f = q.gauss8(t0, t) - target;
            if f.abs() <= tolerance {
                break;
            }
            if f > 0.0 {
                hi = t;
            } else {
                lo = t;
            }
            let v = q.speed(t);
            let newton = t - f / v;
            t = if v > 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
            if hi - lo <= f64::EPSILON * (1.0 + hi.abs()) {
                break;
            }
        }
        i as f64 + t
    }
}

/// The power-of-two exponent of the largest derivative coefficient of `segments` (0 when all
/// are 0): the scale a curve far from unit size is measured at.
fn scale_exponent<V: Vector>(segments: &[[V; 4]]) -> i32 {
    let mut largest = 0.0f64;
    for seg in segments {
        for a in &seg[1..] {
            for i in 0..V::DIM {
                largest = largest.max(a.component(i).to_f64().abs());
            }
        }
    }
    if largest > 0.0 { (largest.log2().floor() as i32).clamp(-1022, 1023) } else { 0 }
}

/// The bucket of length `s` among `count` buckets of `1 / scale` each, the last one taking
/// what rounds beyond it.
#[inline]
fn bucket_of(s: f64, scale: f64, count: usize) -> usize {
    // Through i64: one conversion instruction (`as usize` takes several on x86-64).
    ((s * scale) as i64).clamp(0, count as i64 - 1) as usize
}

#[cfg(test)]
mod tests;
