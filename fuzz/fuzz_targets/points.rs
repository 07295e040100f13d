//! Point files: any bytes, every format. Must return points or an error, never panic; the
//! points it returns must fit (or fail with a CurveError), never panic either.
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
            }
            let _ = kinema::curve::UniformBSpline::fit_closed(&pts);
        }
    }
});
