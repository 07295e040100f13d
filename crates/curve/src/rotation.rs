//! Interpolating rotations: the one home of slerp and nlerp on unit quaternions.
//!
//! Both take the shorter arc (`b` is negated when `a · b < 0`) and return unit quaternions.
//! `slerp` moves at a constant angular rate, as glTF's Appendix C defines `LINEAR` rotation
//! sampling; `nlerp` (component-wise lerp, then normalize) is what importers that interpolate
//! quaternion keys component by component (Blender) play, so an exporter writing for them
//! checks its keys against both.

use glam::{BVec4A, DQuat, Mat4, Quat, Vec4};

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

/// Slerp without trigonometry, for batch sampling: David Eberly's polynomial form ("A Fast
/// and Accurate Algorithm for Computing SLERP", 2011). With `x = cos θ = |a · b|`, the weights
/// `sin(sθ)/sin θ` and `sin((1-s)θ)/sin θ` are series in `x - 1` whose terms are
/// `c_i = (u_i s² - v_i)(x - 1)`, `u_i = 1/(i(2i+1))`, `v_i = i/(2i+1)`, truncated after eight
/// terms with the last scaled by `μ = 1.85298109240830` to absorb the tail. The series is
/// accurate to 5e-7 for keys up to 2 rad of rotation apart (`x ≥ cos 1`); keys farther apart
/// (rare in clips) take [`slerp`] itself. Within 1e-6 rad of [`slerp`] everywhere (tested),
/// and normalized.
#[inline]
#[must_use]
pub fn slerp_poly(a: DQuat, b: DQuat, s: f64) -> DQuat {
    const MU: f64 = 1.852_981_092_408_30;
    const U: [f64; 8] =
        [1.0 / 3.0, 1.0 / 10.0, 1.0 / 21.0, 1.0 / 36.0, 1.0 / 55.0, 1.0 / 78.0, 1.0 / 105.0, MU / 136.0];
    const V: [f64; 8] =
        [1.0 / 3.0, 2.0 / 5.0, 3.0 / 7.0, 4.0 / 9.0, 5.0 / 11.0, 6.0 / 13.0, 7.0 / 15.0, MU * 8.0 / 17.0];
    let d = a.dot(b);
    if d.abs() < 0.540_302_305_868_139_8 {
        return slerp(a, b, s);
    }
    let b = if d < 0.0 { -b } else { b };
    let xm1 = d.abs().min(1.0) - 1.0;
    let weight = |t: f64| {
        let t2 = t * t;
        let mut acc = 1.0;
        for i in (0..8).rev() {
            acc = 1.0 + (U[i] * t2 - V[i]) * xm1 * acc;
        }
        t * acc
    };
    normalized(a * weight(1.0 - s) + b * weight(s), a)
}

/// Normalized linear interpolation on the shorter arc: `normalize((1-s) a + s b')`.
#[inline]
#[must_use]
pub fn nlerp(a: DQuat, b: DQuat, s: f64) -> DQuat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    normalized(a * (1.0 - s) + b * s, a)
}

/// [`nlerp`] in `f32` (blending poses).
#[inline]
#[must_use]
pub fn nlerp_f32(a: Quat, b: Quat, s: f32) -> Quat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    let q = a * (1.0 - s) + b * s;
    let n = q.length();
    if n > 0.0 { q / n } else { a }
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

/// The series of [`slerp_poly`] in `f32`: its `u_i`, `v_i` (the eighth scaled by `μ`), and
/// how many terms keys `x - 1` apart need. A truncated term is below `|x - 1|^n / 2`, so
/// keys close together (most of a clip's: `|x - 1| < 2e-3` is 0.13 rad apart) need 3 terms
/// for `f32` accuracy rather than 8.
mod series32 {
    pub(super) const MU: f32 = 1.852_981_1;
    pub(super) const U: [f32; 8] =
        [1.0 / 3.0, 1.0 / 10.0, 1.0 / 21.0, 1.0 / 36.0, 1.0 / 55.0, 1.0 / 78.0, 1.0 / 105.0, MU / 136.0];
    pub(super) const V: [f32; 8] =
        [1.0 / 3.0, 2.0 / 5.0, 3.0 / 7.0, 4.0 / 9.0, 5.0 / 11.0, 6.0 / 13.0, 7.0 / 15.0, MU * 8.0 / 17.0];
    /// Terms needed for `|x - 1| <= m`.
    #[inline]
    pub(super) fn terms(m: f32) -> usize {
        if m < 1e-4 {
            2
        } else if m < 2e-3 {
            3
        } else if m < 3e-2 {
            5
        } else {
            8
        }
    }
}

/// [`slerp_poly`] in `f32`, for sampling many characters' clips: the same series, evaluated
/// in single precision and cut short for keys close together (within 2e-6 rad of [`slerp`]
/// for unit keys, tested); keys more than 2 rad apart take [`slerp`] in `f64`.
#[inline]
#[must_use]
pub fn slerp_poly_f32(a: Quat, b: Quat, s: f32) -> Quat {
    use series32::{U, V, terms};
    let d = a.dot(b);
    if d.abs() < 0.540_302_3 {
        return slerp(a.as_dquat(), b.as_dquat(), s as f64).as_quat();
    }
    let b = if d < 0.0 { -b } else { b };
    let xm1 = d.abs().min(1.0) - 1.0;
    let n = terms(-xm1);
    let weight = |t: f32| {
        let t2 = t * t;
        let mut acc = 1.0;
        for i in (0..n).rev() {
            acc = 1.0 + (U[i] * t2 - V[i]) * xm1 * acc;
        }
        t * acc
    };
    let q = a * weight(1.0 - s) + b * weight(s);
    let n = q.length();
    if n > 0.0 { q / n } else { a }
}

/// Four [`slerp_poly_f32`]s at once, lane by lane (structure of arrays inside: the series'
/// dependent multiply-adds of four rotations overlap), with the same results to `f32`
/// rounding.
#[must_use]
pub fn slerp_poly_f32x4(a: [Quat; 4], b: [Quat; 4], s: [f32; 4]) -> [Quat; 4] {
    use series32::{U, V, terms};
    // Transposed: one vector per component, a lane per rotation.
    let soa = |q: &[Quat; 4]| Mat4::from_cols(q[0].into(), q[1].into(), q[2].into(), q[3].into()).transpose();
    let (ma, mb) = (soa(&a), soa(&b));
    let (ax, ay, az, aw) = (ma.x_axis, ma.y_axis, ma.z_axis, ma.w_axis);
    let (bx, by, bz, bw) = (mb.x_axis, mb.y_axis, mb.z_axis, mb.w_axis);
    let d = ax * bx + ay * by + az * bz + aw * bw;
    let sign = Vec4::select(d.cmplt(Vec4::ZERO), Vec4::splat(-1.0), Vec4::ONE);
    let xm1 = d.abs().min(Vec4::ONE) - Vec4::ONE;
    let sv = Vec4::from_array(s);
    let (t0, t1) = (Vec4::ONE - sv, sv);
    let (t0sq, t1sq) = (t0 * t0, t1 * t1);
    let (mut w0, mut w1) = (Vec4::ONE, Vec4::ONE);
    // As many terms as the farthest-apart lane needs (the lanes beyond 2 rad are redone below).
    let n = terms(-Vec4::select(d.abs().cmplt(Vec4::splat(0.540_302_3)), Vec4::ZERO, xm1).min_element());
    for i in (0..n).rev() {
        w0 = Vec4::ONE + (t0sq * U[i] - Vec4::splat(V[i])) * xm1 * w0;
        w1 = Vec4::ONE + (t1sq * U[i] - Vec4::splat(V[i])) * xm1 * w1;
    }
    let (w0, w1) = (t0 * w0, t1 * w1 * sign);
    let (x, y, z, w) = (ax * w0 + bx * w1, ay * w0 + by * w1, az * w0 + bz * w1, aw * w0 + bw * w1);
    let inv = (x * x + y * y + z * z + w * w).sqrt().recip();
    let far: BVec4A = d.abs().cmplt(Vec4::splat(0.540_302_3));
    let out = Mat4::from_cols(x * inv, y * inv, z * inv, w * inv).transpose();
    let mut out = [out.x_axis, out.y_axis, out.z_axis, out.w_axis].map(Quat::from_vec4);
    if far.any() || !inv.is_finite() {
        for (l, o) in out.iter_mut().enumerate() {
            if far.test(l) || !inv[l].is_finite() {
                *o = slerp_poly_f32(a[l], b[l], s[l]);
            }
        }
    }
    out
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
    fn polynomial_slerp_is_within_1e6_rad_of_slerp() {
        let mut worst = 0.0f64;
        for k in 0..=200 {
            // Angles between the keys from 0 to nearly π (the shorter arc's largest).
            let theta = 0.999 * std::f64::consts::PI * k as f64 / 200.0;
            let a = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 0.3);
            let b = a * DQuat::from_axis_angle(DVec3::new(-0.2, 0.4, 1.0).normalize(), theta);
            for j in 0..=16 {
                let s = j as f64 / 16.0;
                let (p, q) = (slerp_poly(a, b, s), slerp(a, b, s));
                worst = worst.max(2.0 * (q - p).length().min((q + p).length()));
            }
        }
        assert!(worst < 1e-6, "{worst}");
    }

    #[test]
    fn f32_polynomial_slerp_is_within_2e6_rad_of_slerp() {
        let mut worst = 0.0f64;
        for k in 0..=400 {
            let angle = 3.0 * k as f64 / 400.0; // up to 3 rad apart (the fallback beyond 2)
            let a = DQuat::from_axis_angle(DVec3::new(0.3, 1.0, -0.2).normalize(), 0.4);
            let b = a * DQuat::from_axis_angle(DVec3::new(-1.0, 0.5, 0.7).normalize(), angle);
            for j in 0..=16 {
                let s = j as f64 / 16.0;
                let got = slerp_poly_f32(a.as_quat(), b.as_quat(), s as f32).as_dquat();
                let want = slerp(a, b, s);
                // The f32 inputs are themselves rotations a few 1e-8 rad from a and b.
                let q = if got.dot(want) < 0.0 { -got } else { got };
                worst = worst.max(2.0 * (q - want).length());
            }
        }
        assert!(worst < 2e-6, "{worst}");
    }

    #[test]
    fn four_lanes_equal_four_calls() {
        let q = |k: usize, angle: f32| {
            Quat::from_axis_angle(glam::Vec3::new(0.3, 1.0, -0.2 * k as f32).normalize(), angle)
        };
        // Near, opposite hemispheres, beyond the series' 2 rad, and equal keys.
        let a = [q(0, 0.1), q(1, 0.5), q(2, 0.0), q(3, 1.0)];
        let b = [q(0, 0.4), -q(1, 1.5), q(2, 2.8), q(3, 1.0)];
        let s = [0.3, 0.7, 0.5, 0.0];
        let four = slerp_poly_f32x4(a, b, s);
        for l in 0..4 {
            let one = slerp_poly_f32(a[l], b[l], s[l]);
            assert!((four[l] - one).length() < 1e-6 || (four[l] + one).length() < 1e-6, "lane {l}");
        }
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
