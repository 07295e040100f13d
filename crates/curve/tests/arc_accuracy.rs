//! The arc-length table's stated accuracy, measured densely on random curves against an
//! independent fine quadrature (adaptive Gauss–Legendre to 1e-12).

use glam::DVec3;
use kinema_curve::{ArcLengthTable, UniformBSpline, quadrature::SpeedQuartic};
#[test]
fn inverse_and_length_are_within_the_stated_accuracy() {
    let mut x = 12345u64;
    let mut rnd = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 200.0 - 100.0
    };
    let (mut worst_inv, mut worst_len) = (0.0f64, 0.0f64);
    for _ in 0..300 {
        let n = 2 + (rnd().abs() as usize % 24);
        let d: Vec<DVec3> = (0..n).map(|_| DVec3::new(rnd(), rnd(), rnd())).collect();
        let c = UniformBSpline::fit(&d).unwrap();
        let t = ArcLengthTable::new(&c, 1e-6).unwrap();
        let mut prefix = vec![0.0];
        for sg in c.segments() {
            prefix.push(prefix.last().unwrap() + SpeedQuartic::new(sg).integrate(0.0, 1.0, 1e-12));
        }
        for k in 0..200 {
            let s = t.length() * k as f64 / 199.0;
            let u = t.param_at_length(s);
            let i = (u as usize).min(c.segment_count() - 1);
            let prior = prefix[i];
            let truth = prior + SpeedQuartic::new(&c.segments()[i]).integrate(0.0, u - i as f64, 1e-12);
            worst_inv = worst_inv.max((truth - s).abs());
            worst_len = worst_len.max((t.length_at(u) - truth).abs());
        }
    }
    println!("worst inverse error {worst_inv:e}, worst length_at error {worst_len:e}");
    assert!(worst_inv <= 1e-6, "param_at_length error {worst_inv:e} exceeds the accuracy 1e-6");
    assert!(worst_len <= 1e-6, "length_at error {worst_len:e} exceeds the accuracy 1e-6");
}
