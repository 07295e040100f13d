//! Staged batch evaluation of a block of tracks.
//!
//! One track's transform is a long chain of dependent operations: clip time, arc length, the
//! inverse cubic for `u`, the segment polynomial, `|S'(u)|` (a square root), its reciprocal,
//! the frame normal made unit (another square root and reciprocal), the matrix. Evaluated one
//! track at a time, the core waits on that chain. Here a block of [`BLOCK`] tracks goes
//! through it stage by stage, each stage a short loop with independent iterations, so the
//! latencies of many tracks overlap and the arithmetic stages vectorize. The scratch arrays
//! live on the stack: no allocation.
//!
//! Clip time, `u`, `du/dt` and the position are computed exactly as the one-track path
//! ([`Animator::affine_of`]) computes them, in `f64`. The frame of a rotation-minimizing
//! `Follow` track, banking included, is computed in `f32` (the output's precision) from the
//! path's adaptive normal table (within 1e-7 rad of the full interpolant), so its matrix
//! agrees with the one-track code to about 1e-6. Every other track (Frenet, fixed, keyed,
//! look-at rotations) and the rare degenerate cases (stops, tangents below the curve's noise floor
//! or too fast for `f32` squares) take the one-track orientation code with the stages' `u`,
//! `du/dt` and position.

use glam::{Affine3A, DVec3, Mat3A, Vec3A};

use super::{Animator, Kind, affine};
use crate::orientation::OrientMap;
use crate::timing::{TimeCursor, per_length};

/// Tracks per block: large enough to fill the out-of-order window with independent work,
/// small enough that the scratch arrays (about 8 KiB) stay in L1.
pub const BLOCK: usize = 64;

impl Animator {
    /// Tracks `first .. first + out.len()` (at most [`BLOCK`]) at wall time `wall`, into `out`,
    /// with their cursors `cursors`. Tracks looking at another object are written with the
    /// others' positions as zero; [`Animator::finish_deferred`] redoes them.
    pub(super) fn evaluate_block(
        &self,
        first: usize,
        wall: f64,
        out: &mut [Affine3A],
        cursors: &mut [TimeCursor],
    ) {
        let n = out.len();
        assert!(n <= BLOCK && cursors.len() == n, "evaluate_block: a block of at most {BLOCK}");
        let tracks = &self.tracks[first..first + n];

        // Stage 1: wall time → clip time → u, and du/dt or ds/dt.
        let mut clip = [0.0f64; BLOCK];
        let mut u = [0.0f64; BLOCK];
        let mut rate = [0.0f64; BLOCK];
        let mut by_length = [false; BLOCK];
        for k in 0..n {
            let track = &tracks[k];
            let path = self.path_of(track);
            let c = track.playback.clip_time(wall, path.start(), path.end());
            let (uk, r, l) = self.timing_of(track).eval_param(path, c, &mut cursors[k]);
            (clip[k], u[k], rate[k], by_length[k]) = (c, uk, r, l);
        }

        // Stage 2: one segment lookup per track for the position and velocity; for tracks on
        // the fast frame, the frames' interpolated normal, the direction of travel and, when
        // they bank, the acceleration averaged over ±0.1 in u and `du/dt` (up to the speed's
        // reciprocal, applied in stage 3). These go into structure-of-arrays `f32` scratch.
        let mut pos = [DVec3::ZERO; BLOCK];
        let mut vel = [DVec3::ZERO; BLOCK];
        let mut moving = [false; BLOCK];
        let [mut vx, mut vy, mut vz] = [[0.0f32; BLOCK]; 3];
        let [mut hx, mut hy, mut hz] = [[0.0f32; BLOCK]; 3];
        let [mut ax, mut ay, mut az] = [[0.0f32; BLOCK]; 3];
        let [mut sign, mut du_num, mut per_speed] = [[0.0f32; BLOCK]; 3];
        for k in 0..n {
            let track = &tracks[k];
            let path = self.path_of(track);
            let curve = path.curve();
            let (i, t) = curve.locate(u[k]);
            let [a0, a1, a2, a3] = curve.segments()[i];
            pos[k] = a0 + (a1 + (a2 + a3 * t) * t) * t + track.offset;
            let v = a1 + (a2 + a2 + a3 * (3.0 * t)) * t;
            vel[k] = v;
            // A direction worth taking, and one whose square fits `f32` (beyond 1e15 units
            // per u the general code normalises in `f64`).
            let s2 = v.length_squared();
            moving[k] = s2 > path.speed_floor2() && s2 < 1e30;
            (vx[k], vy[k], vz[k]) = (v.x as f32, v.y as f32, v.z as f32);
            if track.kind != Kind::General {
                let h = path.normal_hint_f32(i, t);
                (hx[k], hy[k], hz[k]) = (h.x, h.y, h.z);
                sign[k] = path.travel_sign(u[k]) as f32;
            }
            if track.kind == Kind::FollowRmfBank {
                let uk = u[k];
                let a =
                    (curve.acceleration(uk - 0.1) + curve.acceleration(uk) + curve.acceleration(uk + 0.1))
                        / 3.0;
                (ax[k], ay[k], az[k]) = (a.x as f32, a.y as f32, a.z as f32);
                du_num[k] = (rate[k] * track.playback.speed.abs()) as f32;
                per_speed[k] = if by_length[k] { 1.0 } else { 0.0 };
            }
        }

        // Stage 3, in `f32` over the arrays (it vectorizes): unit tangents `T = ±v / |v|` (the
        // sign of travel), unit normals `N = r / |r|` with `r = h - T (T · h)`, the side
        // `B = T × N`, and for banking `y = a_lat / g = (A · B) (du/dt)² / 9.81`. No branches:
        // lanes that are not usable (no hint, a stop) come out as NaN or are caught by
        // stage 4's tests.
        let [mut tx, mut ty, mut tz] = [[0.0f32; BLOCK]; 3];
        let [mut nx, mut ny, mut nz] = [[0.0f32; BLOCK]; 3];
        let [mut bx, mut by, mut bz] = [[0.0f32; BLOCK]; 3];
        let [mut r2, mut h2, mut lat] = [[0.0f32; BLOCK]; 3];
        for k in 0..BLOCK {
            let inv = (vx[k] * vx[k] + vy[k] * vy[k] + vz[k] * vz[k]).sqrt().recip();
            let si = sign[k] * inv;
            let (a, b, c) = (vx[k] * si, vy[k] * si, vz[k] * si);
            let d = a * hx[k] + b * hy[k] + c * hz[k];
            let (rx, ry, rz) = (hx[k] - a * d, hy[k] - b * d, hz[k] - c * d);
            let rr = rx * rx + ry * ry + rz * rz;
            let ir = rr.sqrt().recip();
            let (p, q, r) = (rx * ir, ry * ir, rz * ir);
            let (sx, sy, sz) = (b * r - c * q, c * p - a * r, a * q - b * p);
            // du/dt = rate · |speed| / |S'| for the arc-length timings, rate · |speed| else.
            let du = du_num[k] * (per_speed[k] * inv + (1.0 - per_speed[k]));
            lat[k] = (ax[k] * sx + ay[k] * sy + az[k] * sz) * du * du * (1.0 / 9.81);
            (tx[k], ty[k], tz[k]) = (a, b, c);
            (nx[k], ny[k], nz[k]) = (p, q, r);
            (bx[k], by[k], bz[k]) = (sx, sy, sz);
            r2[k] = rr;
            h2[k] = hx[k] * hx[k] + hy[k] * hy[k] + hz[k] * hz[k];
        }

        // Stage 4: matrices. Banking rolls the normal about the tangent by
        // `clamp(strength · atan(y), ±max)`. The general code, in `f64`, where the fast frame
        // does not apply: other orientations, stops, and a hint within 1e-3 rad of the tangent
        // (never on a rotation-minimizing frame, whose normal is perpendicular to the tangent).
        for k in 0..n {
            let track = &tracks[k];
            let path = self.path_of(track);
            let orient = self.orient_of(track);
            let s = track.scale;
            out[k] = match orient {
                OrientMap::Follow { model_t32, bank, .. }
                    if track.kind != Kind::General && moving[k] && r2[k] > 1e-6 * h2[k] =>
                {
                    let t = Vec3A::new(tx[k], ty[k], tz[k]);
                    let mut nrm = Vec3A::new(nx[k], ny[k], nz[k]);
                    if let Some((max, strength)) = *bank {
                        let max = max as f32;
                        let roll = (strength as f32 * lat[k].atan()).clamp(-max, max);
                        let (sn, cs) = roll.sin_cos();
                        nrm = nrm * cs + Vec3A::new(bx[k], by[k], bz[k]) * sn;
                    }
                    let m = Mat3A::from_cols(t, nrm, t.cross(nrm)) * *model_t32;
                    let p = pos[k];
                    Affine3A {
                        matrix3: Mat3A::from_cols(
                            m.x_axis * s.x as f32,
                            m.y_axis * s.y as f32,
                            m.z_axis * s.z as f32,
                        ),
                        translation: Vec3A::new(p.x as f32, p.y as f32, p.z as f32),
                    }
                }
                _ => {
                    let (du, hint) = if by_length[k] {
                        per_length(rate[k], vel[k], path.curve().noise_floor())
                    } else {
                        (rate[k], None)
                    };
                    let speed_abs = track.playback.speed.abs();
                    let m =
                        orient.matrix(path, clip[k], u[k], du * speed_abs, pos[k], hint, &|_| DVec3::ZERO);
                    affine(&m, s, pos[k])
                }
            };
        }
    }
}
