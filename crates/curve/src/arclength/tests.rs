use super::*;
use glam::{DVec2, DVec3, Vec3A};

#[test]
fn stated_reference_lengths() {
    let d = [DVec3::ZERO, DVec3::new(1.0, 2.0, 0.0), DVec3::new(3.0, 3.0, 1.0), DVec3::new(4.0, 0.0, 2.0)];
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
            assert!((back - s).abs() <= acc || (closed && (back - (s - l)).abs() <= acc), "s = {s}: {back}");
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
        let pieces = &t.pieces[..t.piece_count()];
        let search = |s: f64| pieces.partition_point(|p| p.s0 <= s).saturating_sub(1);
        let mut queries: Vec<f64> = (0..=10_000).map(|k| t.length() * k as f64 / 10_000.0).collect();
        for p in pieces {
            // Every boundary and its neighbours in the last bit.
            queries.extend([p.s0, p.s0.next_down(), p.s0.next_up()].map(|s| s.clamp(0.0, t.length())));
        }
        for s in queries {
            assert_eq!(t.find_piece(s), search(s), "accuracy {acc}, s = {s:e}");
        }
        assert!(pieces.len() > 6, "{}", pieces.len());
    }
}

#[test]
fn huge_curves_fail_clearly_and_unreachable_accuracies_stay_bounded() {
    let shape = |scale: f64| -> Vec<DVec3> {
        (0..40).map(|i| DVec3::new((i as f64).sin(), (i as f64 * 0.3).cos(), i as f64) * scale).collect()
    };
    // Far from unit size the curve is measured at a power-of-two scale: the lengths are the
    // unit curve's, scaled (to the rounding of the different fits), where squared speeds
    // would overflow (1e200) or sink into subnormals (1e-160).
    let unit = ArcLengthTable::new(&UniformBSpline::fit(&shape(1.0)).unwrap(), 1e-9).unwrap();
    for scale in [1e200, 1e-160, 1e-300] {
        let c = UniformBSpline::fit(&shape(scale)).unwrap();
        let t = ArcLengthTable::new(&c, 1e-9 * scale).unwrap();
        assert!(
            (t.length() / scale - unit.length()).abs() <= 1e-9 * unit.length(),
            "{scale:e}: {}",
            t.length()
        );
        assert!(t.piece_count() <= 2 * unit.piece_count(), "{scale:e}: {} pieces", t.piece_count());
        for k in 0..=100 {
            let s = t.length() * k as f64 / 100.0;
            let u = t.param_at_length(s);
            assert!((u - unit.param_at_length(s / scale)).abs() < 1e-6, "{scale:e}, s = {s:e}");
            assert!((t.length_at(u) - s).abs() <= 1e-8 * t.length(), "{scale:e}, s = {s:e}");
        }
    }
    // A length beyond the largest f64: an error naming a segment, not an infinity.
    let zigzag: Vec<DVec3> =
        (0..200).map(|i| DVec3::new(if i % 2 == 0 { 1e306 } else { -1e306 }, 0.0, 0.0)).collect();
    let c = UniformBSpline::fit(&zigzag).unwrap();
    let e = ArcLengthTable::new(&c, 1.0).unwrap_err();
    assert!(matches!(e, CurveError::LengthOverflow { .. }), "{e:?}");
    assert!(e.to_string().contains("segment"), "{e}");
    // Accuracies far below the rounding of the lengths (1e-6 on a length of 1e151, 1e-12 on
    // 1e7): at most a few hundred pieces per segment (a sextic within a few ulps), not 2^16,
    // and the answer as good as rounding allows.
    for (scale, acc) in [(1e150, 1e-6), (1e6, 1e-12)] {
        let c = UniformBSpline::fit(&shape(scale)).unwrap();
        let t = ArcLengthTable::new(&c, acc).unwrap();
        let n = c.segment_count();
        assert!(t.piece_count() <= 256 * n, "scale {scale:e}: {} pieces for {n} segments", t.piece_count());
        let reference: f64 = c.segments().iter().map(|s| SpeedQuartic::new(s).integrate(0.0, 1.0, 0.0)).sum();
        assert!((t.length() - reference).abs() <= 1e-13 * reference, "{} vs {reference}", t.length());
        let mut prev = -1.0;
        for k in 0..=1000 {
            let s = t.length() * k as f64 / 1000.0;
            let u = t.param_at_length(s);
            assert!(u.is_finite() && u >= prev, "scale {scale:e}, s = {s:e}: {u}");
            prev = u;
            assert!((t.length_at(u) - s).abs() <= 1e-12 * t.length(), "scale {scale:e}, s = {s:e}");
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
    /// Any size from 1e-300 to 1e300, stops, back-and-forth runs and rounding-noise wiggles,
    /// any accuracy from 1e-30 to 1e10 of the size: the table is built (or refused as too
    /// long) with a bounded number of pieces, and its queries are finite and monotone.
    #[test]
    fn hostile_curves_build_bounded_tables(
        exp in -300i32..=300,
        rel in -30i32..=10,
        raw in proptest::collection::vec((0u8..4, -1.0f64..1.0, -1.0f64..1.0), 2..24),
    ) {
        let scale = 10f64.powi(exp);
        let mut p = DVec2::ZERO;
        let points: Vec<DVec2> = raw
            .iter()
            .map(|&(kind, x, y)| {
                p = match kind {
                    0 => p,                                  // a stop
                    1 => -p,                                 // back and forth
                    2 => p + DVec2::new(x, y) * 1e-15,       // rounding noise
                    _ => p + DVec2::new(x, y),
                };
                p * scale
            })
            .collect();
        let c = UniformBSpline::fit(&points).unwrap();
        // (Underflowing to 0 or overflowing it is refused, as `outside_and_bad_accuracy` tests.)
        let acc = scale * 10f64.powi(rel);
        proptest::prop_assume!(acc > 0.0 && acc.is_finite());
        match ArcLengthTable::new(&c, acc) {
            Err(e) => proptest::prop_assert!(matches!(e, CurveError::LengthOverflow { .. }), "{e}"),
            Ok(t) => {
                proptest::prop_assert!(t.length().is_finite() && t.length() >= 0.0);
                let per_segment = t.piece_count() as f64 / c.segment_count() as f64;
                proptest::prop_assert!(per_segment <= 4096.0, "{per_segment} pieces per segment");
                let mut prev = 0.0;
                for k in 0..=64 {
                    let u = t.param_at_length(t.length() * k as f64 / 64.0);
                    proptest::prop_assert!(u.is_finite() && u >= prev, "{u} after {prev}");
                    prev = u;
                    proptest::prop_assert!(t.length_at(u).is_finite());
                }
            }
        }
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
