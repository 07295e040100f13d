//! Point files: any bytes, every format. Must return points or an error, never panic; the
//! points it returns must fit (or fail with a CurveError), never panic either, and a fitted
//! curve's arc-length table must build (or fail with a CurveError) and answer finite,
//! monotone parameters.
#![no_main]

use kinema::points::{Format, parse_points};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    for format in [Format::Csv, Format::Json, Format::Ron] {
        if let Ok(set) = parse_points(text, format, "fuzz") {
            assert!(!set.points.is_empty());
            assert_eq!(set.points.len(), set.locations.len());
            let pts: Vec<glam::DVec3> = set.points.iter().map(|p| glam::DVec3::from_array(*p)).collect();
            if let Ok(c) = kinema::curve::UniformBSpline::fit(&pts) {
                let p = c.position(0.5 * c.domain_end());
                assert!(p.is_finite());
                arc_length(&c);
            }
            if let Ok(c) = kinema::curve::UniformBSpline::fit_closed(&pts) {
                arc_length(&c);
            }
        }
    }
});

/// The arc-length table at a relative accuracy: built or refused, never a panic, a hang or a
/// NaN.
fn arc_length(c: &kinema::curve::UniformBSpline<glam::DVec3>) {
    let extent = c.segments().iter().map(|s| s[0].abs().max_element()).fold(1.0, f64::max);
    let Ok(t) = kinema::curve::ArcLengthTable::new(c, 1e-6 * extent) else { return };
    assert!(t.length().is_finite() && t.length() >= 0.0);
    let mut prev = f64::NEG_INFINITY;
    for k in 0..=16 {
        let u = t.param_at_length(t.length() * f64::from(k) / 16.0);
        assert!(u.is_finite() && u >= prev, "{u} after {prev}");
        prev = u;
    }
}
