//! Interpolating rotations: the one home of slerp and nlerp on unit quaternions.
//!
//! Both take the shorter arc (`b` is negated when `a · b < 0`) and return unit quaternions.
//! `slerp` moves at a constant angular rate, as glTF's Appendix C defines `LINEAR` rotation
//! sampling; `nlerp` (component-wise lerp, then normalize) is what importers that interpolate
//! quaternion keys component by component (Blender) play, so an exporter writing for them
//! checks its keys against both.

use glam::{DQuat, Quat};

use crate::f32_lanes::F32Lanes;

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

/// [`nlerp_f32`] of several pairs at once (four, eight: any [`F32Lanes`]), structure of
/// arrays: `a` and `b` hold the `x, y, z, w` components of one quaternion per lane, `s` the
/// parameters. Lane by lane the same formula: `b` flipped onto `a`'s hemisphere,
/// `a (1 − s) + b s` normalized (`a` where that is zero).
#[inline(always)]
#[must_use]
pub fn nlerp_lanes<L: F32Lanes>(a: &[L; 4], b: &[L; 4], s: L) -> [L; 4] {
    let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    // `-s` where the dot is negative: `b` taken on the shorter arc.
    let sb = dot.select_negative(-s, s);
    let sa = L::splat(1.0) - s;
    // Written out component by component, here and below: a batch kernel compiled for
    // wider registers at run time must inline everything (no closures left as calls).
    let q = [a[0] * sa + b[0] * sb, a[1] * sa + b[1] * sb, a[2] * sa + b[2] * sb, a[3] * sa + b[3] * sb];
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    let safe = n.select_zero(L::splat(1.0), n);
    let unit = |j: usize| n.select_zero(a[j], q[j] / safe);
    [unit(0), unit(1), unit(2), unit(3)]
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

/// A slerp's arc, prepared once for many evaluations (a clip's key interval, sampled frame
/// after frame): with `b' = ±b` on the shorter arc, `d = a · b'`, the unit quaternion
/// `c = (b' − d a) / |b' − d a|` orthogonal to `a` and `θ = atan2(|b' − d a|, d)` (in
/// `[0, π/2]`),
///
/// `slerp(a, b, s) = a cos(sθ) + c sin(sθ)`
///
/// exactly (the two forms are the same great circle at the same rate), without a division.
/// Keys closer than `1e-12` give `c = 0`, `θ = 0`: the arc stays at `a`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlerpArc {
    /// The start, `a`.
    pub from: DQuat,
    /// The unit quaternion orthogonal to `a` toward `b'`.
    pub toward: DQuat,
    /// The arc's angle `θ` in quaternion space (half the rotation angle), radians.
    pub angle: f64,
}

impl SlerpArc {
    /// The arc from unit `a` to unit `b`.
    #[must_use]
    pub fn new(a: DQuat, b: DQuat) -> SlerpArc {
        let d = a.dot(b);
        let (b, d) = if d < 0.0 { (-b, -d) } else { (b, d) };
        let c = b - a * d;
        let len = c.length();
        if len < 1e-12 {
            return SlerpArc { from: a, toward: DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0), angle: 0.0 };
        }
        SlerpArc { from: a, toward: c / len, angle: len.atan2(d) }
    }

    /// The direction times the angle, `c θ`: what [`slerp_arcs_lanes`] takes (its length is
    /// the angle).
    #[must_use]
    pub fn scaled_toward(&self) -> DQuat {
        self.toward * self.angle
    }

    /// The point at `s` (0 at `a`, 1 at `b`).
    #[must_use]
    pub fn at(&self, s: f64) -> DQuat {
        let (sin, cos) = (s * self.angle).sin_cos();
        self.from * cos + self.toward * sin
    }
}

/// Several [`SlerpArc`]s at `s` (four, eight: any [`F32Lanes`]), lane by lane in `f32`,
/// structure of arrays: `from` holds the `x, y, z, w` components of one arc's start per lane,
/// `scaled` its direction times its angle, `c θ` ([`SlerpArc::scaled_toward`]; at most `π/2`
/// long), so an arc is two quaternions (32 bytes) and `θ² = |c θ|²` needs no square root:
///
/// `a cos(sθ) + c sin(sθ) = a cos(x) + (c θ) s sin(x)/x`, `x = sθ`, `x² = s² |c θ|²`.
///
/// `sin(x)/x` and `cos x` for `x ∈ [0, π/2]` are polynomials in `x²` fitted for the least
/// largest error on that interval (minimax, by linear programming on 40,001 points; `sin` in
/// `x, x³, …, x⁹` with the `x` coefficient 1, `cos` in `1, x², …, x⁸` with the constant 1, so
/// a key is met exactly at `s = 0`): their errors are below 8e-8 and 7e-8 with the `f32`
/// coefficients, about `f32` rounding. Taylor polynomials need two more terms for the same
/// error at `π/2` (to `x¹¹` and `x¹²`: three multiply-adds more per lane). The result is within
/// 2e-7 of unit length and 5e-7 rad of [`slerp`] (tested: 4.1e-7 at worst), with no square
/// root, division or branch.
#[inline(always)]
#[must_use]
pub fn slerp_arcs_lanes<L: F32Lanes>(from: &[L; 4], scaled: &[L; 4], s: L) -> [L; 4] {
    const SIN: [f32; 4] = [-0.166_666_67, 0.008_333_249, -0.000_198_235_97, 2.638_426_6e-6];
    const COS: [f32; 4] = [-0.499_999_23, 0.041_663_848, -0.001_385_510_3, 2.317_849_2e-5];
    let angle2 =
        scaled[0] * scaled[0] + scaled[1] * scaled[1] + scaled[2] * scaled[2] + scaled[3] * scaled[3];
    let x2 = s * s * angle2;
    let mut sin = L::splat(SIN[3]);
    for &k in SIN[..3].iter().rev() {
        sin = sin * x2 + L::splat(k);
    }
    // `s sin(x)/x`: the factor of `c θ`.
    let sin = s + s * x2 * sin;
    let mut cos = L::splat(COS[3]);
    for &k in COS[..3].iter().rev() {
        cos = cos * x2 + L::splat(k);
    }
    let cos = L::splat(1.0) + x2 * cos;
    let at = |j: usize| from[j] * cos + scaled[j] * sin;
    [at(0), at(1), at(2), at(3)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec3, Vec4};

    /// `q` and `p` are the same rotation, to `f64` rounding (acos near 1 is too coarse).
    fn same(q: DQuat, p: DQuat) -> bool {
        (q - p).length().min((q + p).length()) < 1e-12
    }

    #[test]
    fn nlerp_in_lanes_is_nlerp_in_each_lane() {
        let q = |k: f32| Quat::from_axis_angle(glam::Vec3::new(1.0, k, -0.5).normalize(), 0.4 + 1.7 * k);
        // Lane 1 across hemispheres, lane 2 toward its own antipode (the same rotation).
        let a = [q(0.1), q(0.7), Quat::from_xyzw(0.0, 0.0, 0.6, 0.8), q(-0.4)];
        let b = [q(0.5), -q(1.9), Quat::from_xyzw(0.0, 0.0, -0.6, -0.8), q(-0.4)];
        let s = Vec4::new(0.25, 0.6, 0.5, 1.0);
        let lanes =
            |v: [Quat; 4]| -> [Vec4; 4] { std::array::from_fn(|j| Vec4::from(v.map(|q| q.to_array()[j]))) };
        let out = nlerp_lanes(&lanes(a), &lanes(b), s);
        for l in 0..4 {
            let got = Quat::from_xyzw(out[0][l], out[1][l], out[2][l], out[3][l]);
            let want = nlerp_f32(a[l], b[l], s[l]);
            assert!((got - want).length() < 1e-6, "lane {l}: {got} against {want}");
        }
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
    fn slerp_arcs_are_slerp() {
        let mut worst = (0.0f64, 0.0f64);
        for k in 0..=200 {
            // Angles between the keys from 0 to nearly 2π: both arcs of the sign flip.
            let theta = 1.999 * std::f64::consts::PI * k as f64 / 200.0;
            let a = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 0.3);
            let b = a * DQuat::from_axis_angle(DVec3::new(-0.2, 0.4, 1.0).normalize(), theta);
            let arc = SlerpArc::new(a, b);
            let lanes = |q: DQuat| q.as_quat().to_array().map(Vec4::splat);
            for j in 0..=16 {
                let s = j as f64 / 16.0;
                let want = slerp(a, b, s);
                let exact = arc.at(s);
                worst.0 = worst.0.max(2.0 * (exact - want).length().min((exact + want).length()));
                let q =
                    slerp_arcs_lanes(&lanes(arc.from), &lanes(arc.scaled_toward()), Vec4::splat(s as f32));
                let q = DQuat::from_xyzw(q[0].x as f64, q[1].y as f64, q[2].z as f64, q[3].w as f64);
                assert!((q.length() - 1.0).abs() < 2e-7, "{}", q.length());
                worst.1 = worst.1.max(angle_between(q.normalize(), want));
            }
        }
        println!("slerp arcs: worst {worst:?}");
        assert!(worst.0 < 1e-12 && worst.1 < 5e-7, "{worst:?}");
        // Equal and opposite keys: the arc stays put.
        let a = DQuat::from_rotation_y(0.4);
        for b in [a, -a] {
            let arc = SlerpArc::new(a, b);
            assert_eq!((arc.angle, arc.at(0.7)), (0.0, a));
        }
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
