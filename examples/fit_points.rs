//! Fit a uniform cubic B-spline through points and sample it.
//!
//! `cargo run --example fit_points`

use glam::DVec3;
use kinema::curve::{ArcLengthTable, UniformBSpline};

fn main() {
    // The data points D_0..D_5 of the seed's figure (z = 0).
    let data = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 2.0, 0.0),
        DVec3::new(3.0, 3.0, 0.0),
        DVec3::new(4.0, 1.0, 0.0),
        DVec3::new(6.0, 0.5, 0.0),
        DVec3::new(7.0, 2.5, 0.0),
    ];
    // Open curve with natural ends: n + 3 = 8 control points P_0..P_7, C2 everywhere.
    let curve = UniformBSpline::fit(&data).expect("finite points");
    println!("{} control points:", curve.control_points().len());
    for (i, p) in curve.control_points().iter().enumerate() {
        println!("  P_{i} = ({:.4}, {:.4})", p.x, p.y);
    }
    // The curve passes through every data point at u = i.
    for (i, d) in data.iter().enumerate() {
        assert!((curve.position(i as f64) - *d).length() < 1e-12);
    }
    // Sample position and velocity; measure the arc length to 1e-9.
    for (u, p) in curve.samples(6) {
        let v = curve.velocity(u);
        println!("  u = {u:.2}: position ({:.3}, {:.3}), speed {:.3}", p.x, p.y, v.length());
    }
    let table = ArcLengthTable::new(&curve, 1e-9).expect("a positive accuracy");
    let half = table.param_at_length(table.length() / 2.0);
    println!("length {:.6}; half-way by arc length at u = {half:.6}", table.length());

    // A closed loop (C2 at the seam): the last point returns to the first.
    let square = [DVec3::X, DVec3::Z, -DVec3::X, -DVec3::Z, DVec3::X];
    let loop_curve = UniformBSpline::fit_closed(&square).expect("a loop");
    assert!((loop_curve.position(0.0) - loop_curve.position(4.0)).length() < 1e-12);
    println!("closed loop through 4 points: {} segments", loop_curve.segment_count());
}
