//! Interpolating rotations: the one home of slerp and nlerp on unit quaternions.
//!
//! Both take the shorter arc (`b` is negated when `a · b < 0`) and return unit quaternions.
//! `slerp` moves at a constant angular rate, as glTF's Appendix C defines `LINEAR` rotation
//! sampling; `nlerp` (component-wise lerp, then normalize) is what importers that interpolate
//! quaternion keys component by component (Blender) play, so an exporter writing for them
//! checks its keys against both.

use glam::DQuat;

/// Below this angle between the inputs (radians) slerp is taken as a normalized lerp: the two
/// agree to far below `f64` rounding of the sine ratio there.
const SLERP_LINEAR_BELOW: f64 = 1e-6;

/// Spherical linear interpolation from `a` (at `s = 0`) to `b` (at `s = 1`) on the shorter
/// arc, normalized: `(sin((1-s)θ) a + sin(sθ) b') / sin θ` with `b' = ±b`, `cos θ = |a · b|`.
#[inline]
#[must_use]
pub fn slerp(a: DQuat, b: DQuat, s: f64) -> DQuat {
    let d = a.dot(b);
    let b = if d < 0.0 { -b } else { b };
    let angle = d.abs().min(1.0).acos();
    let (wa, wb) = if angle < SLERP_LINEAR_BELOW {
        (1.0 - s, s)
    } else {
        let sa = angle.sin();
        ((angle * (1.0 - s)).sin() / sa, (angle * s).sin() / sa)
    };
    normalized(a * wa + b * wb, a)
}

/// Normalized linear interpolation on the shorter arc: `normalize((1-s) a + s b')`.
#[inline]
#[must_use]
pub fn nlerp(a: DQuat, b: DQuat, s: f64) -> DQuat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    normalized(a * (1.0 - s) + b * s, a)
}

/// The angle of the rotation taking `a` to `b`, radians in `[0, π]` (`q` and `-q` are the
/// same rotation).
#[inline]
#[must_use]
pub fn angle_between(a: DQuat, b: DQuat) -> f64 {
    2.0 * a.dot(b).abs().min(1.0).acos()
}

fn normalized(q: DQuat, fallback: DQuat) -> DQuat {
    let n = q.length();
    if n > 0.0 { q / n } else { fallback }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    /// `q` and `p` are the same rotation, to `f64` rounding (acos near 1 is too coarse).
    fn same(q: DQuat, p: DQuat) -> bool {
        (q - p).length().min((q + p).length()) < 1e-12
    }

    #[test]
    fn slerp_has_constant_rate_on_the_short_arc() {
        let a = DQuat::from_axis_angle(DVec3::Z, 0.2);
        let b = -DQuat::from_axis_angle(DVec3::Z, 1.4); // the same rotation, other hemisphere
        for k in 0..=10 {
            let s = k as f64 / 10.0;
            let q = slerp(a, b, s);
            let want = DQuat::from_axis_angle(DVec3::Z, 0.2 + 1.2 * s);
            assert!(same(q, want), "s = {s}");
            assert!((q.length() - 1.0).abs() < 1e-15);
        }
        assert!(same(slerp(a, a, 0.3), a));
    }

    #[test]
    fn nlerp_matches_ends_and_lags_slerp_between() {
        let a = DQuat::from_axis_angle(DVec3::Y, 0.0);
        let b = DQuat::from_axis_angle(DVec3::Y, 2.0);
        assert!(same(nlerp(a, b, 0.0), a));
        assert!(same(nlerp(a, b, 1.0), b));
        assert!(same(nlerp(a, b, 0.5), slerp(a, b, 0.5))); // symmetric midpoint
        // At s = 1/4 nlerp's angle is atan2(sin(θ)/4 ..): below slerp's θ/4 for θ = 2 rad.
        let q = nlerp(a, b, 0.25);
        let got = angle_between(a, q);
        let want = (0.25 * 1.0f64.sin()).atan2(0.75 + 0.25 * 1.0f64.cos()) * 2.0;
        assert!((got - want).abs() < 1e-7);
        assert!(got < 0.5 - 1e-3);
    }
}
