//! Property tests of the fit on random data: interpolation, end conditions, continuity,
//! derivatives against finite differences, arc-length inversion; and a 10^7-point solve.

use glam::{DVec3, Vec3A};
use kinema_curve::{ArcLengthTable, RotationMinimizingFrames, UniformBSpline, solve};
use proptest::prelude::*;

fn points(min: usize, max: usize) -> impl Strategy<Value = Vec<DVec3>> {
    prop::collection::vec((-100.0..100.0f64, -100.0..100.0f64, -100.0..100.0f64), min..max)
        .prop_map(|v| v.into_iter().map(|(x, y, z)| DVec3::new(x, y, z)).collect())
}

fn fit(d: &[DVec3], closed: bool) -> UniformBSpline<DVec3> {
    if closed { UniformBSpline::fit_closed(d) } else { UniformBSpline::fit(d) }.unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn interpolates_every_point(d in points(2, 80), closed in any::<bool>()) {
        prop_assume!(!closed || d.len() >= 3);
        let c = fit(&d, closed);
        for (i, p) in d.iter().enumerate() {
            prop_assert!((c.position(i as f64) - *p).length() <= 1e-12 * 100.0 * 4.0, "i = {}", i);
        }
        if closed {
            prop_assert!((c.position(d.len() as f64) - d[0]).length() <= 1e-10);
        } else {
            let n = (d.len() - 1) as f64;
            prop_assert!(c.acceleration(0.0).length() <= 1e-10);
            prop_assert!(c.acceleration(n).length() <= 1e-10);
        }
    }

    #[test]
    fn f32_fit_interpolates(d in points(2, 60)) {
        let d32: Vec<Vec3A> = d.iter().map(|p| p.as_vec3a()).collect();
        let c = UniformBSpline::fit(&d32).unwrap();
        for (i, p) in d32.iter().enumerate() {
            prop_assert!((c.position(i as f32) - *p).abs().max_element() <= 1e-5 * 100.0);
        }
    }

    #[test]
    fn c2_at_every_knot_and_across_the_seam(d in points(3, 40), closed in any::<bool>()) {
        let c = fit(&d, closed);
        let n = c.segment_count();
        let segs = c.segments();
        for k in 1..=n {
            if !closed && k == n { break; }
            // End of segment k-1 (t = 1) against start of segment k (t = 0), wrapping.
            let [a0, a1, a2, a3] = segs[k - 1];
            let next = segs[k % n];
            let end = [a0 + a1 + a2 + a3, a1 + 2.0 * a2 + 3.0 * a3, 2.0 * a2 + 6.0 * a3];
            let start = [next[0], next[1], 2.0 * next[2]];
            for (order, (e, s)) in end.iter().zip(start).enumerate() {
                prop_assert!((*e - s).length() <= 1e-9, "C{} broken at knot {}", order, k);
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences(d in points(2, 30), closed in any::<bool>(), f in 0.0..1.0f64) {
        prop_assume!(!closed || d.len() >= 3);
        let c = fit(&d, closed);
        let u = f * c.segment_count() as f64;
        let h = 1e-5;
        // Stay inside one segment so the difference quotient sees one polynomial.
        let (_, t) = c.locate(u);
        prop_assume!(t > 2.0 * h && t < 1.0 - 2.0 * h);
        let fd_v = (c.position(u + h) - c.position(u - h)) / (2.0 * h);
        let fd_a = (c.velocity(u + h) - c.velocity(u - h)) / (2.0 * h);
        let scale = 1.0 + c.velocity(u).length();
        prop_assert!((fd_v - c.velocity(u)).length() <= 1e-5 * scale);
        prop_assert!((fd_a - c.acceleration(u)).length() <= 1e-4 * (1.0 + c.acceleration(u).length()));
    }

    #[test]
    fn param_at_length_inverts_length_at(d in points(2, 25), closed in any::<bool>(), f in 0.0..1.0f64) {
        prop_assume!(!closed || d.len() >= 3);
        let c = fit(&d, closed);
        let acc = 1e-6;
        let t = ArcLengthTable::new(&c, acc).unwrap();
        let s = f * t.length();
        let u = t.param_at_length(s);
        prop_assert!((t.length_at(u) - s).abs() <= acc);
        let u2 = t.param_at_length(s + 0.01 * t.length());
        prop_assert!(closed || u2 >= u);
    }

    #[test]
    fn frames_are_finite_and_orthonormal(d in points(2, 20), closed in any::<bool>(), f in 0.0..1.0f64) {
        prop_assume!(!closed || d.len() >= 3);
        let c = fit(&d, closed);
        let rmf = RotationMinimizingFrames::new(&c, DVec3::Z, 8);
        let u = f * c.segment_count() as f64;
        for fr in [rmf.frame(&c, u), c.frenet_frame(u, DVec3::Z)] {
            prop_assert!((fr.tangent.length() - 1.0).abs() < 1e-9);
            prop_assert!((fr.normal.length() - 1.0).abs() < 1e-9);
            prop_assert!(fr.tangent.dot(fr.normal).abs() < 1e-9);
        }
    }
}

#[test]
fn ten_million_points_solve_stably() {
    let n = 10_000_000;
    let d: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.001).sin() * 50.0 + (i % 7) as f64).collect();
    let mut p = vec![0.0; n + 2];
    solve::fit_open_into(&d, &mut p).unwrap();
    for i in (0..n).step_by(99_991).chain([n - 1]) {
        let r = p[i] + 4.0 * p[i + 1] + p[i + 2] - 6.0 * d[i];
        assert!(r.abs() < 1e-11, "row {i}: {r}");
    }
    let mut pc = vec![0.0; n + 3];
    solve::fit_closed_into(&d, &mut pc).unwrap();
    for i in (0..n).step_by(99_991).chain([n - 1]) {
        let r = pc[i] + 4.0 * pc[i + 1] + pc[i + 2] - 6.0 * d[i];
        assert!(r.abs() < 1e-11, "closed row {i}: {r}");
    }
}
