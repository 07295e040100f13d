//! The arc-length table's stated accuracy, measured densely on random curves against an
//! independent fine quadrature, at several accuracies, on curves that include stops (repeated
//! points) and closed loops.

use glam::DVec3;
use kinema_curve::{ArcLengthTable, UniformBSpline};

mod common;
use common::speed_quartic::SpeedQuartic;

/// `∫_a^b |C'|` by the 5-point Gauss–Legendre rule, halves compared with the whole and
/// bisected until they agree within `tol` (or at a few ulps of the value, or 40 deep).
fn integrate(q: &SpeedQuartic, a: f64, b: f64, tol: f64) -> f64 {
    fn gl5(q: &SpeedQuartic, a: f64, b: f64) -> f64 {
        const X: [f64; 5] = [
            0.0,
            -0.538_469_310_105_683,
            0.538_469_310_105_683,
            -0.906_179_845_938_664,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.568_888_888_888_889,
            0.478_628_670_499_366,
            0.478_628_670_499_366,
            0.236_926_885_056_189,
            0.236_926_885_056_189,
        ];
        let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
        h * X.iter().zip(W).map(|(&x, w)| w * q.speed(m + h * x)).sum::<f64>()
    }
    fn rec(q: &SpeedQuartic, a: f64, b: f64, whole: f64, tol: f64, depth: u32) -> f64 {
        let m = 0.5 * (a + b);
        let (l, r) = (gl5(q, a, m), gl5(q, m, b));
        if (l + r - whole).abs() <= tol.max(8.0 * f64::EPSILON * (l + r).abs()) || depth >= 40 {
            return l + r;
        }
        rec(q, a, m, l, 0.5 * tol, depth + 1) + rec(q, m, b, r, 0.5 * tol, depth + 1)
    }
    rec(q, a, b, gl5(q, a, b), tol, 0)
}

/// `∫_0^t |C'|`, integrated adaptively to 1e-14 in parts cut at the segment's sharpest dip
/// of speed. Adaptive bisection alone can be fooled near a near-stop, where the speed dips
/// sharply between the rule's nodes and a coarse rule agrees with its halves by chance (seen:
/// 1.4e-7 off, confirmed by a 2·10⁶-point midpoint sum); cut at the dip, each part is monotone
/// in speed and smooth.
fn reference(q: &SpeedQuartic, t: f64) -> f64 {
    let m = 1024;
    let coarse =
        (0..=m).map(|k| k as f64 / m as f64).min_by(|a, b| q.speed(*a).total_cmp(&q.speed(*b))).unwrap();
    // Golden-section search of |C'|² (smooth) around the coarse minimum.
    let (mut a, mut b) = ((coarse - 1.0 / m as f64).max(0.0), (coarse + 1.0 / m as f64).min(1.0));
    let squared = |x: f64| q.0.iter().rev().fold(0.0, |acc, c| acc * x + c);
    for _ in 0..80 {
        let (c, d) = (b - 0.618_033_988_75 * (b - a), a + 0.618_033_988_75 * (b - a));
        if squared(c) < squared(d) { b = d } else { a = c }
    }
    let dip = 0.5 * (a + b);
    let parts = |lo: f64, hi: f64| -> f64 {
        (0..4)
            .map(|k| {
                let h = (hi - lo) / 4.0;
                integrate(q, lo + h * k as f64, lo + h * (k + 1) as f64, 1e-12)
            })
            .sum()
    };
    if dip > 0.0 && dip < t { parts(0.0, dip) + parts(dip, t) } else { parts(0.0, t) }
}

/// A deterministic xorshift sequence in `[0, 1)` from `seed`.
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut x = seed;
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn inverse_and_length_are_within_the_stated_accuracy() {
    let mut unit = uniform(12345);
    let mut rnd = || unit() * 200.0 - 100.0;
    for acc in [1e-3, 1e-6, 1e-9] {
        let (mut worst_inv, mut worst_len) = (0.0f64, 0.0f64);
        for curve in 0..100 {
            let n = 3 + (rnd().abs() as usize % 24);
            let mut d: Vec<DVec3> = (0..n).map(|_| DVec3::new(rnd(), rnd(), rnd())).collect();
            if curve % 5 == 0 {
                // A stop: the same point twice.
                d[n / 2] = d[n / 2 - 1];
            }
            let closed = curve % 3 == 0;
            let c = if closed { UniformBSpline::fit_closed(&d) } else { UniformBSpline::fit(&d) }.unwrap();
            let t = ArcLengthTable::new(&c, acc).unwrap();
            let mut prefix = vec![0.0];
            for sg in c.segments() {
                prefix.push(prefix.last().unwrap() + reference(&SpeedQuartic::new(sg), 1.0));
            }
            worst_len = worst_len.max((t.length() - prefix.last().unwrap()).abs());
            for k in 0..100 {
                let s = t.length() * k as f64 / 99.0;
                let u = t.param_at_length(s);
                let i = (u as usize).min(c.segment_count() - 1);
                let truth = prefix[i] + reference(&SpeedQuartic::new(&c.segments()[i]), u - i as f64);
                // A closed curve's length at its end wraps to the start.
                let err = (truth - s).abs().min((truth - s + t.length()).abs());
                worst_inv = worst_inv.max(err);
                if u < c.segment_count() as f64 {
                    worst_len = worst_len.max((t.length_at(u) - truth).abs());
                }
            }
        }
        println!("accuracy {acc:e}: worst inverse error {worst_inv:e}, worst length error {worst_len:e}");
        assert!(worst_inv <= acc, "param_at_length error {worst_inv:e} exceeds the accuracy {acc:e}");
        assert!(worst_len <= acc, "length error {worst_len:e} exceeds the accuracy {acc:e}");
    }
}

/// Near-stops: two consecutive points 1e-4 to 1e-1 apart on a curve of size 10, so the speed
/// dips sharply inside a segment, between the rule's nodes (where an interpolant's error
/// estimate can miss a kink). The table still meets its accuracy, from 1e-1 to 1e-6.
#[test]
fn near_stops_are_within_the_stated_accuracy() {
    let mut rnd = uniform(777);
    for acc in [1e-1, 1e-3, 1e-6] {
        let mut worst = 0.0f64;
        for _ in 0..40 {
            let n = 4 + (rnd() * 8.0) as usize;
            let mut d: Vec<DVec3> = (0..n).map(|_| DVec3::new(rnd(), rnd(), rnd()) * 10.0).collect();
            let k = 1 + (rnd() * (n - 3) as f64) as usize;
            let gap = 10f64.powf(-1.0 - 3.0 * rnd());
            d[k + 1] = d[k] + DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize() * gap;
            let c = UniformBSpline::fit(&d).unwrap();
            let t = ArcLengthTable::new(&c, acc).unwrap();
            let quartics: Vec<SpeedQuartic> = c.segments().iter().map(SpeedQuartic::new).collect();
            let mut prefix = vec![0.0];
            for q in &quartics {
                prefix.push(prefix.last().unwrap() + reference(q, 1.0));
            }
            worst = worst.max((t.length() - prefix.last().unwrap()).abs());
            for j in 0..50 {
                let s = t.length() * j as f64 / 49.0;
                let u = t.param_at_length(s);
                let i = (u as usize).min(c.segment_count() - 1);
                worst = worst.max((prefix[i] + reference(&quartics[i], u - i as f64) - s).abs());
            }
        }
        println!("near-stops, accuracy {acc:e}: worst error {worst:e}");
        assert!(worst <= acc, "error {worst:e} exceeds the accuracy {acc:e}");
    }
}
