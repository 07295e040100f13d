//! SVG figures of a fit in the style of the seed's slides: the data points `D_i` (labelled),
//! the control polygon `P_i` and the fitted curve. 3-D input is projected onto the plane of
//! its two largest extents.

use std::fmt::Write;

use glam::DVec3;
use kinema_curve::UniformBSpline;

/// What to draw.
#[derive(Clone, Debug)]
pub struct PlotInput<'a> {
    /// The data points (interpolated).
    pub data: &'a [DVec3],
    /// The fitted curve.
    pub curve: &'a UniformBSpline<DVec3>,
    /// Number of curve samples (at least 2).
    pub samples: usize,
    /// A title line.
    pub title: String,
}

/// The two axes with the largest extents, in increasing index order.
fn plane(points: &[DVec3]) -> (usize, usize) {
    let (lo, hi) =
        points.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), p| (a.min(*p), b.max(*p)));
    let e = hi - lo;
    let smallest = if e.x <= e.y && e.x <= e.z {
        0
    } else if e.y <= e.z {
        1
    } else {
        2
    };
    match smallest {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// Renders the figure as SVG text.
pub fn plot_svg(input: &PlotInput) -> String {
    let cps = input.curve.control_points();
    let cps = if input.curve.is_closed() { &cps[..cps.len() - 3] } else { cps };
    let curve: Vec<DVec3> = input.curve.samples(input.samples.max(2)).map(|(_, p)| p).collect();
    let all: Vec<DVec3> = input.data.iter().chain(cps).chain(&curve).copied().collect();
    let (a, b) = plane(&all);
    let name = ["x", "y", "z"];
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &all {
        for (k, axis) in [a, b].into_iter().enumerate() {
            lo[k] = lo[k].min(p[axis]);
            hi[k] = hi[k].max(p[axis]);
        }
    }
    let span = [(hi[0] - lo[0]).max(1e-12), (hi[1] - lo[1]).max(1e-12)];
    let (width, margin, top) = (800.0, 50.0, 40.0);
    let scale = (width - 2.0 * margin) / span[0].max(span[1] * 0.75);
    let height = (span[1] * scale + 2.0 * margin + top).max(300.0);
    let x0 = (width - span[0] * scale) / 2.0;
    let y0 = height - margin;
    let map = |p: &DVec3| (x0 + (p[a] - lo[0]) * scale, y0 - (p[b] - lo[1]) * scale);
    let poly = |pts: &[DVec3], closed: bool| {
        let mut s = String::new();
        for p in pts.iter().chain(if closed { &pts[..1] } else { &[][..] }) {
            let (x, y) = map(p);
            let _ = write!(s, "{x:.2},{y:.2} ");
        }
        s
    };
    let labels = input.data.len() <= 60;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height:.0}" viewBox="0 0 {width} {height:.0}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(svg, r#"<text x="{margin}" y="24" font-size="15">{}</text>"#, escape(&input.title));
    let _ = writeln!(
        svg,
        r##"<text x="{margin}" y="{:.0}" fill="#555">axes {} → right, {} → up</text>"##,
        height - 14.0,
        name[a],
        name[b]
    );
    let _ = writeln!(
        svg,
        r##"<polyline points="{}" fill="none" stroke="#888" stroke-width="1.2" stroke-dasharray="5,4"/>"##,
        poly(cps, input.curve.is_closed())
    );
    for (i, p) in cps.iter().enumerate() {
        let (x, y) = map(p);
        let _ = writeln!(
            svg,
            r##"<rect x="{:.2}" y="{:.2}" width="7" height="7" fill="#888"/>"##,
            x - 3.5,
            y - 3.5
        );
        if labels {
            let _ =
                writeln!(svg, r##"<text x="{:.2}" y="{:.2}" fill="#666">P{i}</text>"##, x + 6.0, y + 14.0);
        }
    }
    let _ = writeln!(
        svg,
        r##"<polyline points="{}" fill="none" stroke="#1f5fbf" stroke-width="2.2"/>"##,
        poly(&curve, false)
    );
    for (i, p) in input.data.iter().enumerate() {
        let (x, y) = map(p);
        let _ = writeln!(svg, r##"<circle cx="{x:.2}" cy="{y:.2}" r="4.5" fill="#d62728"/>"##);
        if labels {
            let _ = writeln!(
                svg,
                r##"<text x="{:.2}" y="{:.2}" fill="#d62728" font-weight="bold">D{i}</text>"##,
                x + 7.0,
                y - 7.0
            );
        }
    }
    svg.push_str("</svg>\n");
    svg
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svg_has_every_element() {
        let data =
            [DVec3::ZERO, DVec3::new(1.0, 0.0, 2.0), DVec3::new(3.0, 0.0, 3.0), DVec3::new(4.0, 0.0, 0.0)];
        let curve = UniformBSpline::fit(&data).unwrap();
        let svg = plot_svg(&PlotInput { data: &data, curve: &curve, samples: 50, title: "a <b>".into() });
        assert!(svg.starts_with("<svg"));
        assert_eq!(svg.matches("<circle").count(), 4);
        assert_eq!(svg.matches("<rect x=").count(), 6);
        assert!(svg.contains(">D3<") && svg.contains(">P5<"));
        assert!(svg.contains("axes x → right, z → up"), "y has no extent, so x-z is the plane");
        assert!(svg.contains("a &lt;b&gt;"));
    }
}
