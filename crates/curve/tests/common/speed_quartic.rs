//! The squared-speed quartic of a segment, written again for the tests and benches apart from
//! the crate's own (private) one, so the references depend on nothing they measure. Shared by
//! `tests/arc_accuracy.rs` and `benches/curve.rs` (by path).

use glam::DVec3;

/// `|C'(t)|²` of one segment as a quartic in `t`, coefficients `q0..q4`, from its Horner
/// coefficients.
pub struct SpeedQuartic(pub [f64; 5]);

impl SpeedQuartic {
    /// From a segment's Horner coefficients `[a0, a1, a2, a3]`.
    pub fn new(seg: &[DVec3; 4]) -> Self {
        let [_, a1, a2, a3] = *seg;
        Self([
            a1.dot(a1),
            4.0 * a1.dot(a2),
            4.0 * a2.dot(a2) + 6.0 * a1.dot(a3),
            12.0 * a2.dot(a3),
            9.0 * a3.dot(a3),
        ])
    }

    /// `|C'(t)|`.
    #[inline]
    pub fn speed(&self, t: f64) -> f64 {
        let [q0, q1, q2, q3, q4] = self.0;
        (q0 + t * (q1 + t * (q2 + t * (q3 + t * q4)))).max(0.0).sqrt()
    }
}
