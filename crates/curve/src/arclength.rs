//! Arc length `s(u) = ∫_0^u |S'(v)| dv` and its inverse, tabulated once per curve.
//!
//! [`ArcLengthTable::new`] cuts every segment adaptively into *pieces* `[t0, t1]` on which
//!
//! 1. the length is known to within the accuracy: the speed is sampled at the 9
//!    Chebyshev–Lobatto nodes of the piece, and the error estimate of its interpolant
//!    ([`ChebyshevRule`](crate::quadrature::ChebyshevRule): the last two Chebyshev coefficients)
//!    is below `accuracy / 2` times the piece's share of the parameter domain, so the
//!    accumulated length has error below `accuracy / 2` (as far as the estimate holds);
//! 2. the inverse `u(s)` is a monotone quintic: the Hermite quintic in `σ = (s - s0) / L`
//!    through `(0, t0)` and `(1, t1)` with the first and second derivatives of `t(s)` at both
//!    ends (from `|S'|` and the derivative of `|S'|²`). Its derivative has non-negative
//!    Bernstein coefficients, which makes it monotone, and its error at three interior nodes
//!    around the midpoint (where the Hermite remainder `f⁽⁶⁾(ξ) σ³(1-σ)³/6!` peaks when
//!    `f⁽⁶⁾` keeps its sign) is below `accuracy / 4` in length,
//!    i.e. `|S'| · |Δu| <= accuracy / 4`, the true lengths there coming from the same samples.
//!    This is a check at three points, not a proof for every `s`; the tests measure the worst
//!    error over dense samples of random curves.
//!
//! One piece costs 9 speed samples (a quartic and a square root each), and a well-sampled
//! curve needs one piece per segment at everyday accuracies.
//!
//! Pieces next to a point where the speed vanishes (a cusp, a stop) never meet condition 2;
//! below `2^-16` of a segment they are kept and inverted exactly instead (bisection guarded
//! Newton on the quadrature). A query finds its piece through a uniform index over length
//! with twice as many buckets as pieces, where all but a few buckets hold at most one piece
//! start: one comparison, no search (a search among the few starts of a crowded bucket
//! otherwise), then one quintic, evaluated by Estrin's scheme for a short dependency chain.

use crate::bspline::{UniformBSpline, locate};
use crate::error::CurveError;
use crate::quadrature::{CHEB_CHECKS, CHEB_N, ChebyshevRule, SpeedQuartic};
use crate::vector::Vector;

/// Deepest bisection of a segment into pieces (`2^-16` of a segment).
const MAX_DEPTH: u32 = 16;

#[derive(Clone, Copy, Debug, PartialEq)]
struct Piece {
    /// Arc length at the start of the piece.
    s0: f64,
    /// Arc length of the piece.
    len: f64,
    /// `1 / len` (0 for a piece of zero length).
    inv_len: f64,
    /// Curve parameter at the start of the piece.
    u0: f64,
    /// Parameter width of the piece.
    du: f64,
    /// Inverse quintic `h(σ) = σ (h1 + σ (h2 + σ (h3 + σ (h4 + σ h5))))`, `u = u0 + du · h(σ)`.
    h: [f64; 5],
    /// Inverted exactly instead of by `h`.
    exact: bool,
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
    quartics: Vec<SpeedQuartic>,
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
    /// themselves (about `1e-15` of the total) cannot be delivered.
    pub fn new<V: Vector>(curve: &UniformBSpline<V>, accuracy: f64) -> Result<Self, CurveError> {
        if !(accuracy > 0.0 && accuracy.is_finite()) {
            return Err(CurveError::InvalidAccuracy { accuracy });
        }
        let n = curve.segment_count();
        let quartics: Vec<SpeedQuartic> = curve.segments().iter().map(SpeedQuartic::new).collect();
        let mut table = Self {
            closed: curve.is_closed(),
            accuracy,
            total: 0.0,
            quartics,
            pieces: Vec::with_capacity(n + n / 2),
            seg_first: Vec::with_capacity(n + 1),
            buckets: Vec::new(),
            bucket_scale: 0.0,
        };
        let quad_tol = 0.5 * accuracy / n as f64;
        let inv_tol = 0.25 * accuracy;
        let rule = ChebyshevRule::get();
        let mut s = 0.0;
        for i in 0..n {
            table.seg_first.push(table.pieces.len() as u32);
            let q = table.quartics[i];
            let splitter = Splitter { q: &q, rule, seg: i as f64, quad_tol, inv_tol };
            s = splitter.split(0.0, 1.0, s, 0, &mut table.pieces);
        }
        table.seg_first.push(table.pieces.len() as u32);
        table.total = s;
        table.build_buckets();
        Ok(table)
    }

    fn build_buckets(&mut self) {
        let n = self.pieces.len();
        let nb = (2 * n).max(1);
        self.bucket_scale = if self.total > 0.0 { nb as f64 / self.total } else { 0.0 };
        self.buckets = Vec::with_capacity(nb);
        // One sweep: the pieces' buckets (as `find_piece` computes them, rounding included)
        // never decrease, so each piece after the first is met once, in the bucket it starts in.
        let scale = self.bucket_scale;
        let bucket = |j: usize| self.pieces.get(j).map_or(usize::MAX, |p| bucket_of(p.s0, scale, nb));
        let (mut next, mut next_bucket) = (1, bucket(1));
        for b in 0..nb {
            // `next - 1` is the last piece starting in an earlier bucket.
            let (first, start) = (next - 1, next);
            while next_bucket == b {
                next += 1;
                next_bucket = bucket(next);
            }
            let inside = next - start;
            let split = if inside > 0 { self.pieces[start].s0 } else { f64::INFINITY };
            self.buckets.push(Bucket { split, first: first as u32, count: inside as u32 });
        }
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
        self.pieces.len()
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
        p.s0 + self.quartics[i].gauss8(t0, t)
    }

    /// The parameter `u` at arc length `s`: `length_at(param_at_length(s)) ≈ s` within the
    /// accuracy, monotone in `s`. An open curve clamps `s` to `[0, length()]`; a closed curve
    /// wraps it. A curve of zero length answers 0.
    pub fn param_at_length(&self, s: f64) -> f64 {
        if self.total == 0.0 {
            return 0.0;
        }
        let s = self.wrap(s);
        self.invert(&self.pieces[self.find_piece(s)], s)
    }

    /// [`param_at_length`](Self::param_at_length) with a cursor remembered between calls:
    /// when `s` lies in the cursor's piece or the next one, no search is made.
    #[inline]
    pub fn param_at_length_cached(&self, s: f64, cursor: &mut LengthCursor) -> f64 {
        let s = self.wrap(s);
        let c = cursor.0 as usize;
        let k = match self.pieces.get(c) {
            Some(p) if p.s0 <= s && s <= p.s0 + p.len => c,
            _ => match self.pieces.get(c + 1) {
                Some(p) if p.s0 <= s && s <= p.s0 + p.len => c + 1,
                _ => self.find_piece(s),
            },
        };
        cursor.0 = k as u32;
        self.invert(&self.pieces[k], s)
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

    #[inline]
    fn invert(&self, p: &Piece, s: f64) -> f64 {
        if p.exact {
            return self.invert_exact(p, s);
        }
        let sigma = ((s - p.s0) * p.inv_len).clamp(0.0, 1.0);
        p.u0 + p.du * quintic(&p.h, sigma)
    }

    #[cold]
    fn invert_exact(&self, p: &Piece, s: f64) -> f64 {
        let i = (p.u0 as usize).min(self.quartics.len() - 1);
        let q = &self.quartics[i];
        let t0 = p.u0 - i as f64;
        let target = s - p.s0;
        let (mut lo, mut hi) = (t0, t0 + p.du);
        let mut t = t0 + p.du * ((target * p.inv_len).clamp(0.0, 1.0));
        for _ in 0..100 {
            let f = q.gauss8(t0, t) - target;
            if f.abs() <= 0.25 * self.accuracy {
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

/// One segment's arc-length speed and the accuracy its pieces must meet.
struct Splitter<'a> {
    q: &'a SpeedQuartic,
    rule: &'a ChebyshevRule,
    seg: f64,
    quad_tol: f64,
    inv_tol: f64,
}

impl Splitter<'_> {
    /// Cuts `[ta, tb]` of the segment into accepted pieces starting at arc length `s0`,
    /// appended to `out` in order; returns the arc length at `tb`.
    ///
    /// One set of 9 speed samples per piece gives everything: the length, its error estimate,
    /// the end slopes of the inverse quintic, and the true lengths and speeds at the three check
    /// nodes (see [`ChebyshevRule`]).
    fn split(&self, ta: f64, tb: f64, s0: f64, depth: u32, out: &mut Vec<Piece>) -> f64 {
        let Splitter { q, rule, seg, quad_tol, inv_tol } = *self;
        let dt = tb - ta;
        let mut f = [0.0; CHEB_N + 1];
        for (fj, &tj) in f.iter_mut().zip(&rule.nodes) {
            *fj = q.speed(ta + dt * tj);
        }
        let m = rule.apply(&f);
        let len = dt * m.integral;
        // Below a few ulps of the length, the estimate measures rounding, not error.
        let err = dt * m.error;
        let quad_ok = err <= (quad_tol * dt).max(8.0 * f64::EPSILON * len) || len <= 1e-300;
        let mut piece = Piece {
            s0,
            len,
            inv_len: if len > 0.0 { 1.0 / len } else { 0.0 },
            u0: seg + ta,
            du: dt,
            h: [1.0, 0.0, 0.0, 0.0, 0.0],
            exact: false,
        };
        // The inverse is only worth building on a piece whose length is accepted (or at the
        // depth limit, where the piece is kept either way).
        let inv_ok = len <= 1e-300
            || (quad_ok || depth >= MAX_DEPTH) && {
                match inverse_quintic(q, ta, tb, len, [f[0], f[CHEB_N]]) {
                    Some(h) => {
                        piece.h = h;
                        // Check the quintic where the true length is known: at three interior
                        // nodes (t = 0.31, 0.5, 0.69 of the piece). Where the speed's variation
                        // changes the remainder's sign inside the piece, the midpoint alone can
                        // sit near a zero of the error.
                        // Three independent evaluations, no early exit (they overlap).
                        let scale = dt * piece.inv_len;
                        let err = |i: usize| {
                            let k = CHEB_CHECKS[i];
                            (quintic(&h, scale * m.partial[i]) - rule.nodes[k]).abs() * f[k]
                        };
                        // (A NaN fails the comparison, so it is never accepted.)
                        [err(0), err(1), err(2)].iter().all(|&e| dt * e <= inv_tol)
                    }
                    None => false,
                }
            };
        if quad_ok && inv_ok {
            out.push(piece);
            return s0 + len;
        }
        if depth >= MAX_DEPTH {
            piece.exact = !inv_ok;
            out.push(piece);
            return s0 + len;
        }
        let tm = 0.5 * (ta + tb);
        let sm = self.split(ta, tm, s0, depth + 1, out);
        self.split(tm, tb, sm, depth + 1, out)
    }
}

/// The bucket of length `s` among `count` buckets of `1 / scale` each, the last one taking
/// what rounds beyond it.
#[inline]
fn bucket_of(s: f64, scale: f64, count: usize) -> usize {
    // Through i64: one conversion instruction (`as usize` takes several on x86-64).
    ((s * scale) as i64).clamp(0, count as i64 - 1) as usize
}

/// `σ (h1 + h2 σ + h3 σ² + h4 σ³ + h5 σ⁴)`, by Estrin's scheme: `σ ((h1 + h2 σ) + σ² (h3 +
/// h4 σ) + σ⁴ h5)` has a dependency chain of five operations where Horner's has ten (a query's
/// latency is mostly this chain).
#[inline]
fn quintic(h: &[f64; 5], sigma: f64) -> f64 {
    let [h1, h2, h3, h4, h5] = *h;
    let s2 = sigma * sigma;
    sigma * ((h1 + h2 * sigma) + s2 * (h3 + h4 * sigma) + (s2 * s2) * h5)
}

/// The quintic Hermite inverse of a piece `[ta, tb]` of length `len` with end speeds `f`:
/// `τ(σ)`, the piece's parameter fraction at its length fraction `σ`, matching `τ`, `dτ/dσ`
/// and `d²τ/dσ²` at both ends. With `Q = |C'|²`,
///
/// ```text
/// dτ/dσ = (L / Δt) / |C'|        d²τ/dσ² = -(L² / Δt) Q' / (2 Q²)
/// ```
///
/// In the basis `1, σ, …, σ⁵` with end slopes `α, β` and curvatures `γ0, γ1` the coefficients
/// are `[α, γ0/2, 10 - 6α - 4β - 3γ0/2 + γ1/2, -15 + 8α + 7β + 3γ0/2 - γ1,
/// 6 - 3α - 3β - γ0/2 + γ1/2]`. `None` when an end speed is zero or the quintic is not
/// provably monotone: its derivative, a quartic, must have non-negative Bernstein coefficients
/// (sufficient, by the convex hull property).
#[inline]
fn inverse_quintic(q: &SpeedQuartic, ta: f64, tb: f64, len: f64, f: [f64; 2]) -> Option<[f64; 5]> {
    // Three divisions (independent: they overlap), not five.
    let k = len / (tb - ta);
    let (r0, r1) = (1.0 / f[0], 1.0 / f[1]);
    let (alpha, beta) = (k * r0, k * r1);
    let curvature = |t: f64, r: f64| {
        let r2 = r * r;
        -0.5 * (len * k) * q.squared_speed_derivative(t) * (r2 * r2)
    };
    let (g0, g1) = (curvature(ta, r0), curvature(tb, r1));
    let h = [
        alpha,
        0.5 * g0,
        10.0 - 6.0 * alpha - 4.0 * beta - 1.5 * g0 + 0.5 * g1,
        -15.0 + 8.0 * alpha + 7.0 * beta + 1.5 * g0 - g1,
        6.0 - 3.0 * alpha - 3.0 * beta - 0.5 * g0 + 0.5 * g1,
    ];
    // h' = a0 + a1 σ + a2 σ² + a3 σ³ + a4 σ⁴ in the Bernstein basis of degree 4.
    let [a0, a1, a2, a3, a4] = [h[0], 2.0 * h[1], 3.0 * h[2], 4.0 * h[3], 5.0 * h[4]];
    let bernstein = [
        a0,
        a0 + 0.25 * a1,
        a0 + 0.5 * a1 + a2 / 6.0,
        a0 + 0.75 * a1 + 0.5 * a2 + 0.25 * a3,
        a0 + a1 + a2 + a3 + a4,
    ];
    let finite = h.iter().all(|c| c.is_finite());
    (finite && bernstein.iter().all(|&b| b >= 0.0)).then_some(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec2, DVec3, Vec3A};

    #[test]
    fn issue_reference_lengths() {
        let d =
            [DVec3::ZERO, DVec3::new(1.0, 2.0, 0.0), DVec3::new(3.0, 3.0, 1.0), DVec3::new(4.0, 0.0, 2.0)];
        let t = ArcLengthTable::new(&UniformBSpline::fit(&d).unwrap(), 1e-10).unwrap();
        assert!((t.length() - 8.261_722_4).abs() < 1e-7, "{}", t.length());
        let d = [DVec3::X, DVec3::Y, -DVec3::X, -DVec3::Y];
        let t = ArcLengthTable::new(&UniformBSpline::fit_closed(&d).unwrap(), 1e-10).unwrap();
        assert!((t.length() - 6.195_472_0).abs() < 1e-7, "{}", t.length());
    }

    #[test]
    fn circle_sampled_densely_approaches_two_pi() {
        let n = 256;
        let d: Vec<DVec2> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                DVec2::new(a.cos(), a.sin())
            })
            .collect();
        let t = ArcLengthTable::new(&UniformBSpline::fit_closed(&d).unwrap(), 1e-12).unwrap();
        // The periodic spline through 256 points of a circle deviates by O(h^4) ≈ 4e-9.
        assert!((t.length() - std::f64::consts::TAU).abs() < 1e-8, "{}", t.length());
    }

    #[test]
    fn inverse_inverts_and_is_monotone() {
        let d: Vec<DVec3> = (0..40)
            .map(|i| {
                let x = i as f64;
                DVec3::new(x.cos() * 3.0, (x * 0.7).sin() * 2.0, x * 0.2)
            })
            .collect();
        for closed in [false, true] {
            let c = if closed { UniformBSpline::fit_closed(&d) } else { UniformBSpline::fit(&d) }.unwrap();
            let acc = 1e-7;
            let t = ArcLengthTable::new(&c, acc).unwrap();
            let l = t.length();
            // Independent reference length by a very fine quadrature.
            let reference: f64 =
                c.segments().iter().map(|s| SpeedQuartic::new(s).integrate(0.0, 1.0, 1e-14)).sum();
            assert!((l - reference).abs() < acc, "{l} vs {reference}");
            let mut prev = -1.0;
            let mut cursor = LengthCursor::default();
            for k in 0..=5000 {
                let s = l * k as f64 / 5000.0;
                let u = t.param_at_length(s);
                assert_eq!(u, t.param_at_length_cached(s, &mut cursor));
                assert!(u >= prev, "not monotone at s = {s}");
                prev = u;
                let back = t.length_at(u);
                assert!(
                    (back - s).abs() <= acc || (closed && (back - (s - l)).abs() <= acc),
                    "s = {s}: {back}"
                );
            }
        }
    }

    #[test]
    fn stops_and_degenerate_curves_stay_finite() {
        // Repeated point: the curve stops (zero speed) near the repeat.
        let d = [DVec3::ZERO, DVec3::X, DVec3::X, DVec3::new(2.0, 1.0, 0.0), DVec3::Y];
        let c = UniformBSpline::fit(&d).unwrap();
        let t = ArcLengthTable::new(&c, 1e-8).unwrap();
        for k in 0..=1000 {
            let s = t.length() * k as f64 / 1000.0;
            let u = t.param_at_length(s);
            assert!(u.is_finite());
            assert!((t.length_at(u) - s).abs() < 1e-8, "k = {k}");
        }
        // All points coincide: (almost) zero length, every query answers a finite parameter.
        let c = UniformBSpline::fit_closed(&[Vec3A::ONE; 5]).unwrap();
        let t = ArcLengthTable::new(&c, 1e-6).unwrap();
        assert!(t.length() < 1e-5, "{}", t.length());
        assert!(t.param_at_length(1.0).is_finite());
        assert!(t.length_at(2.5) < 1e-5);
        let c = UniformBSpline::fit(&[DVec2::splat(3.0); 4]).unwrap();
        let t = ArcLengthTable::new(&c, 1e-6).unwrap();
        assert_eq!(t.length(), 0.0);
        assert_eq!(t.param_at_length(1.0), 0.0);
    }

    #[test]
    fn the_bucket_index_finds_the_piece_a_search_finds() {
        // Many pieces of very different lengths (a stop, tight accuracy) and a zero-length run.
        let d = [DVec3::ZERO, DVec3::X, DVec3::X, DVec3::new(2.0, 1.0, 0.0), DVec3::Y, DVec3::Y, DVec3::Y];
        for acc in [1e-3, 1e-10] {
            let t = ArcLengthTable::new(&UniformBSpline::fit(&d).unwrap(), acc).unwrap();
            let search = |s: f64| t.pieces.partition_point(|p| p.s0 <= s).saturating_sub(1);
            let mut queries: Vec<f64> = (0..=10_000).map(|k| t.length() * k as f64 / 10_000.0).collect();
            for p in &t.pieces {
                // Every boundary and its neighbours in the last bit.
                queries.extend([p.s0, p.s0.next_down(), p.s0.next_up()].map(|s| s.clamp(0.0, t.length())));
            }
            for s in queries {
                assert_eq!(t.find_piece(s), search(s), "accuracy {acc}, s = {s:e}");
            }
            assert!(t.pieces.len() > 6, "{}", t.pieces.len());
        }
    }

    #[test]
    fn outside_and_bad_accuracy() {
        let c = UniformBSpline::fit(&[DVec2::ZERO, DVec2::new(3.0, 4.0), DVec2::new(6.0, 8.0)]).unwrap();
        let t = ArcLengthTable::new(&c, 1e-9).unwrap();
        assert_eq!(t.param_at_length(-3.0), 0.0);
        assert!((t.param_at_length(99.0) - 2.0).abs() < 1e-12);
        assert_eq!(t.param_at_length(f64::NAN), 0.0);
        assert!((t.length_at(5.0) - 10.0).abs() < 1e-9);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(ArcLengthTable::new(&c, bad), Err(CurveError::InvalidAccuracy { .. })));
        }
        let closed = UniformBSpline::fit_closed(&[DVec2::X, DVec2::Y, -DVec2::X, -DVec2::Y]).unwrap();
        let t = ArcLengthTable::new(&closed, 1e-9).unwrap();
        let u = t.param_at_length(t.length() * 2.25);
        assert!((u - t.param_at_length(t.length() * 0.25)).abs() < 1e-12);
        assert!((u - 1.0).abs() < 1e-6, "by symmetry a quarter of the loop is one segment: {u}");
    }
}
