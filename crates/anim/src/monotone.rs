//! Monotone piecewise-cubic interpolation (Steffen 1990).
//!
//! Through points `(x_k, y_k)` with increasing `x` and non-decreasing `y`, Steffen's slopes
//!
//! ```text
//! s_k = (y_{k+1} - y_k) / h_k,   p_k = (s_{k-1} h_k + s_k h_{k-1}) / (h_{k-1} + h_k)
//! m_k = (sign s_{k-1} + sign s_k) · min(|s_{k-1}|, |s_k|, |p_k| / 2)
//! ```
//!
//! make the Hermite cubic on every interval monotone with no overshoot, and C1. Where all
//! secants are equal (evenly spaced keys of a linear map) every slope equals the secant and
//! the interpolant is exactly linear. Open ends take the secant of the end interval; a
//! periodic interpolant wraps the neighbours around.

use crate::error::Problem;

/// A C1 monotone cubic through `(x_k, y_k)`.
#[derive(Clone, Debug, PartialEq)]
pub struct MonotoneCubic {
    x: Vec<f64>,
    y: Vec<f64>,
    m: Vec<f64>,
}

/// Checks key times (`field[k].time`): each finite and after the one before, appending a
/// located problem for each that is not. What every keyed curve's validation shares.
pub(crate) fn check_increasing(times: impl Iterator<Item = f64>, field: &str, problems: &mut Vec<Problem>) {
    let mut prev: Option<f64> = None;
    for (k, t) in times.enumerate() {
        let at = format!("{field}[{k}].time");
        if !t.is_finite() {
            problems.push(Problem { at, message: "not finite".into() });
            continue;
        }
        if let Some(p) = prev.filter(|&p| t <= p) {
            problems
                .push(Problem { at, message: format!("times must increase ({t} does not come after {p})") });
        }
        prev = Some(t);
    }
}

fn steffen(s0: f64, s1: f64, h0: f64, h1: f64) -> f64 {
    let p = (s0 * h1 + s1 * h0) / (h0 + h1);
    (s0.signum() + s1.signum()) * s0.abs().min(s1.abs()).min(0.5 * p.abs())
}

impl MonotoneCubic {
    /// Through the points, with `x` strictly increasing and at least two points (checked by
    /// the caller). `periodic` makes the slope at both ends the Steffen slope across the seam
    /// (for loops, where the last point is the first one a period later).
    pub fn new(x: Vec<f64>, y: Vec<f64>, periodic: bool) -> Self {
        let n = x.len() - 1;
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let s: Vec<f64> = (0..n).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
        let mut m = vec![0.0; n + 1];
        for k in 1..n {
            m[k] = steffen(s[k - 1], s[k], h[k - 1], h[k]);
        }
        if periodic && n >= 2 {
            m[0] = steffen(s[n - 1], s[0], h[n - 1], h[0]);
            m[n] = m[0];
        } else {
            m[0] = s[0];
            m[n] = s[n - 1];
        }
        Self { x, y, m }
    }

    /// Index of the interval holding `x` (clamped), found by binary search, or by the hint
    /// when `x` lies in the hint's interval or the next one.
    #[inline]
    pub fn interval(&self, x: f64, hint: &mut usize) -> usize {
        let n = self.x.len() - 1;
        let h = (*hint).min(n - 1);
        let k = if self.x[h] <= x && x <= self.x[h + 1] {
            h
        } else if h + 2 <= n && self.x[h + 1] <= x && x <= self.x[h + 2] {
            h + 1
        } else {
            self.x.partition_point(|&v| v <= x).clamp(1, n) - 1
        };
        *hint = k;
        k
    }

    /// Value and derivative at `x`, clamped to the ends (derivative 0 outside).
    #[inline]
    pub fn eval(&self, x: f64, hint: &mut usize) -> (f64, f64) {
        let n = self.x.len() - 1;
        if x <= self.x[0] {
            return (self.y[0], if x == self.x[0] { self.m[0] } else { 0.0 });
        }
        if x >= self.x[n] {
            return (self.y[n], if x == self.x[n] { self.m[n] } else { 0.0 });
        }
        let k = self.interval(x, hint);
        let h = self.x[k + 1] - self.x[k];
        let t = (x - self.x[k]) / h;
        let (y0, y1, m0, m1) = (self.y[k], self.y[k + 1], self.m[k] * h, self.m[k + 1] * h);
        let t2 = t * t;
        let t3 = t2 * t;
        let v = (2.0 * t3 - 3.0 * t2 + 1.0) * y0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * y1
            + (t3 - t2) * m1;
        let d = ((6.0 * t2 - 6.0 * t) * y0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * y1
            + (3.0 * t2 - 2.0 * t) * m1)
            / h;
        (v, d)
    }

    /// The knots' `x`.
    pub fn xs(&self) -> &[f64] {
        &self.x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evenly_spaced_linear_data_stays_linear() {
        let c = MonotoneCubic::new(vec![0.0, 1.0, 2.0, 3.0], vec![0.0, 1.0, 2.0, 3.0], false);
        let mut h = 0;
        for k in 0..=300 {
            let x = k as f64 / 100.0;
            let (v, d) = c.eval(x, &mut h);
            assert!((v - x).abs() < 1e-14 && (d - 1.0).abs() < 1e-12, "{x}: {v} {d}");
        }
    }

    #[test]
    fn uneven_keys_are_monotone_c1_and_exact() {
        let xs = vec![0.0, 0.1, 0.5, 2.0, 2.1, 5.0];
        let ys: Vec<f64> = (0..6).map(f64::from).collect();
        let c = MonotoneCubic::new(xs.clone(), ys.clone(), false);
        let mut h = 0;
        for (x, y) in xs.iter().zip(&ys) {
            assert!((c.eval(*x, &mut h).0 - y).abs() < 1e-14);
        }
        let mut prev = -1.0;
        for k in 0..=5000 {
            let x = k as f64 * 0.001;
            let (v, d) = c.eval(x, &mut h);
            assert!(v >= prev - 1e-15 && d >= -1e-12, "x = {x}");
            prev = v;
        }
        // C1 at the knots: left and right derivatives agree.
        for x in &xs[1..5] {
            let (_, dl) = c.eval(x - 1e-9, &mut h);
            let (_, dr) = c.eval(x + 1e-9, &mut h);
            assert!((dl - dr).abs() < 1e-5 * (1.0 + dl.abs()), "{x}: {dl} {dr}");
        }
    }
}
