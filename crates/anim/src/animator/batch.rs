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
//! ([`Animator::pose_at`]) computes them, in `f64`. The frame of a rotation-minimizing
//! `Follow` track, banking included, is computed in `f32` (the output's precision) from the
//! path's adaptive normal table (within 1e-7 rad of the full interpolant), so its matrix
//! agrees with the one-track code to about 1e-6. Every other track (Frenet, fixed, keyed,
//! look-at rotations) and the rare degenerate cases (stops, tangents below the curve's noise floor
//! or too fast for `f32` squares) take the one-track orientation code with the stages' `u`,
//! `du/dt` and position.

use glam::{Affine3A, DVec3, Mat3A, Vec3A};

use super::{Animator, Kind, affine};
use crate::orientation::{BankRule, OrientMap, PathPoint};
use crate::timing::{TimeCursor, per_length};

/// Tracks per block: large enough to fill the out-of-order window with independent work,
/// small enough that the scratch arrays (about 8 KiB) stay in L1.
pub const BLOCK: usize = 64;

impl Animator {
    /// Tracks `first .. first + out.len()` block by block (see [`Self::evaluate_block`]).
    pub(super) fn evaluate_blocks(
        &self,
        first: usize,
        wall: f64,
        out: &mut [Affine3A],
        cursors: &mut [TimeCursor],
    ) {
        for (block, (o, c)) in out.chunks_mut(BLOCK).zip(cursors.chunks_mut(BLOCK)).enumerate() {
            self.evaluate_block(first + block * BLOCK, wall, o, c);
        }
    }

    /// Tracks `first .. first + out.len()` (at most [`BLOCK`]) at wall time `wall`, into `out`,
    /// with their cursors `cursors`. Tracks looking at another object are written with the
    /// others' positions as zero, and tracks with a parent in its frame; [`Animator::finish_affines`]
    /// redoes them.
    fn evaluate_block(&self, first: usize, wall: f64, out: &mut [Affine3A], cursors: &mut [TimeCursor]) {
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
        // they bank, the acceleration averaged over the banking window and `du/dt` (up to the speed's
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
                // S''(u) from the segment at hand, as `UniformBSpline::acceleration` computes it.
                let here = a2 + a2 + a3 * (6.0 * t);
                let a = BankRule::mean_acceleration(curve, uk, here);
                (ax[k], ay[k], az[k]) = (a.x as f32, a.y as f32, a.z as f32);
                du_num[k] = (rate[k] * track.playback.speed.abs()) as f32;
                per_speed[k] = if by_length[k] { 1.0 } else { 0.0 };
            }
        }

        // Stage 3, in `f32` over the arrays (it vectorizes): unit tangents `T = ±v / |v|` (the
        // sign of travel), unit normals `N = r / |r|` with `r = h - T (T · h)`, the side
        // `B = T × N`, and for banking `a_lat = (A · B) (du/dt)²`. No branches:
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
            lat[k] = (ax[k] * sx + ay[k] * sy + az[k] * sz) * du * du;
            (tx[k], ty[k], tz[k]) = (a, b, c);
            (nx[k], ny[k], nz[k]) = (p, q, r);
            (bx[k], by[k], bz[k]) = (sx, sy, sz);
            r2[k] = rr;
            h2[k] = hx[k] * hx[k] + hy[k] * hy[k] + hz[k] * hz[k];
        }

        // Stage 4: matrices. Banking rolls the normal about the tangent by
        // the banking rule's roll. The general code, in `f64`, where the fast frame
        // does not apply: other orientations, stops, and a hint within 1e-3 rad of the tangent
        // (never on a rotation-minimizing frame, whose normal is perpendicular to the tangent).
        for k in 0..n {
            let track = &tracks[k];
            let path = self.path_of(track);
            let orient = self.orient_of(track);
            let s = self.scale_of(track, clip[k]);
            out[k] = match orient {
                OrientMap::Follow { model_t32, bank, .. }
                    if track.kind != Kind::General && moving[k] && r2[k] > 1e-6 * h2[k] =>
                {
                    let t = Vec3A::new(tx[k], ty[k], tz[k]);
                    let mut nrm = Vec3A::new(nx[k], ny[k], nz[k]);
                    if let Some(rule) = *bank {
                        let roll = rule.roll_f32(lat[k]);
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
                    let at = PathPoint {
                        t: clip[k],
                        u: u[k],
                        du_dt: du * speed_abs,
                        pos: pos[k],
                        tangent_hint: hint,
                    };
                    let m = orient.matrix(path, at, &|_| DVec3::ZERO);
                    let m = match self.roll_at(track, clip[k]) {
                        Some(roll) => m * glam::DMat3::from_quat(roll),
                        None => m,
                    };
                    affine(&m, s, pos[k])
                }
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::{DQuat, DVec3};

    use super::*;
    use crate::animator::{Playhead, Pose, Track, TrackSpec};
    use crate::orientation::{Bank, FrameKind, Orientation, Target};
    use crate::path::MotionPath;
    use crate::playback::{LoopMode, Playback};
    use crate::roll_keys::RollKey;
    use crate::scale_keys::{ScaleKey, ScaleValue};
    use crate::timing::Timing;

    /// Every kind of track on every kind of path, over several blocks (one partial): the
    /// staged `evaluate` against `poses` (the one-track `f64` code) to `f32` rounding, and the
    /// rayon variant bit for bit.
    #[test]
    fn staged_evaluation_equals_the_one_track_code() {
        let wavy: Vec<(f64, DVec3)> = (0..30)
            .map(|i| {
                let x = i as f64;
                (x * 0.5, DVec3::new(x.sin() * 6.0 + x, (x * 0.3).cos() * 2.0, (x * 0.7).cos() * 5.0))
            })
            .collect();
        // Out and back along a line (the velocity passes through zero and reverses), a
        // vertical run (tangent parallel to up), a repeated key, and a closed loop.
        let back = [
            (0.0, DVec3::ZERO),
            (1.0, DVec3::new(2.0, 0.0, 0.0)),
            (2.0, DVec3::new(3.0, 0.0, 0.0)),
            (3.0, DVec3::new(1.0, 0.0, 0.0)),
            (4.0, DVec3::new(0.0, 0.0, 0.0)),
        ];
        let up = [
            (0.0, DVec3::ZERO),
            (1.0, DVec3::new(0.0, 2.0, 0.0)),
            (2.0, DVec3::new(0.0, 2.0, 0.0)),
            (3.0, DVec3::new(0.0, 5.0, 0.0)),
            (4.0, DVec3::new(1.0, 6.0, 0.0)),
        ];
        let ring: Vec<(f64, DVec3)> = (0..=8)
            .map(|i| {
                let a = std::f64::consts::TAU * (i % 8) as f64 / 8.0;
                (i as f64 * 0.75, DVec3::new(a.cos() * 4.0, (2.0 * a).sin(), a.sin() * 4.0))
            })
            .collect();
        let mut a = Animator::builder();
        let paths = [
            a.add_path(MotionPath::new(&wavy, false, DVec3::Y).unwrap()),
            a.add_path(MotionPath::new(&back, false, DVec3::Z).unwrap()),
            a.add_path(MotionPath::new(&ring, true, DVec3::Y).unwrap()),
            a.add_path(MotionPath::new(&up, false, DVec3::Y).unwrap()),
        ];
        assert!(!a.paths()[1].reversals().is_empty(), "the line path doubles back");
        let timings = [
            Timing::ConstantSpeed,
            Timing::Keyed,
            Timing::KeyedLinear,
            Timing::EaseSine,
            Timing::Speed(vec![(0.0, 0.5), (2.0, 3.0), (6.0, 1.0)]),
        ];
        let rmf = |forward, model_up| Orientation::Follow {
            up: DVec3::Y,
            frame: FrameKind::RotationMinimizing,
            bank: None,
            forward,
            model_up,
        };
        let orientations = [
            Orientation::default(),
            rmf(DVec3::X, DVec3::Z),
            rmf(-DVec3::Y, DVec3::X),
            Orientation::Follow {
                up: DVec3::Y,
                frame: FrameKind::RotationMinimizing,
                bank: Some(Bank { max_deg: 40.0, strength: 1.0 }),
                forward: DVec3::Z,
                model_up: DVec3::Y,
            },
            Orientation::Follow {
                up: DVec3::Y,
                frame: FrameKind::Frenet,
                bank: None,
                forward: DVec3::Z,
                model_up: DVec3::Y,
            },
            Orientation::Fixed(DQuat::from_rotation_z(0.4)),
            Orientation::Keyed {
                keys: vec![(0.0, DQuat::IDENTITY), (3.0, DQuat::from_rotation_y(2.0))],
                smooth: true,
            },
            Orientation::LookAt {
                target: Target::Point(DVec3::new(1.0, 9.0, 2.0)),
                up: DVec3::Y,
                forward: DVec3::Z,
                model_up: DVec3::Y,
            },
            Orientation::LookAt {
                target: Target::Track(crate::TrackId::new(0)),
                up: DVec3::Y,
                forward: DVec3::Z,
                model_up: DVec3::Y,
            },
        ];
        let modes = [LoopMode::Loop, LoopMode::PingPong, LoopMode::Once];
        let count = 3 * BLOCK + 37;
        for k in 0..count {
            let spec = TrackSpec {
                timing: timings[k % timings.len()].clone(),
                orientation: orientations[(k / 3) % orientations.len()].clone(),
                playback: Playback {
                    speed: if k % 7 == 3 { -1.5 } else { 1.0 + (k % 4) as f64 * 0.25 },
                    offset: -(k as f64) * 0.173,
                    mode: modes[k % modes.len()],
                    repeat: (k % 11 == 5).then_some(3),
                },
                scale: DVec3::new(1.0, 1.0 + (k % 3) as f64, 0.5),
                offset: DVec3::new((k % 5) as f64, 0.0, -((k % 2) as f64)),
                // Keyed scale on every fourth track: the staged code applies it as poses do.
                scale_keys: if k % 4 == 1 {
                    vec![
                        ScaleKey { time: 0.0, scale: ScaleValue::Uniform(0.5) },
                        ScaleKey { time: 1.5, scale: ScaleValue::Axes(DVec3::new(2.0, 1.0, 3.0)) },
                    ]
                } else {
                    Vec::new()
                },
                // Keyed roll on every fifth: the staged code takes the one-track rotation.
                roll_keys: if k % 5 == 2 {
                    vec![RollKey { time: 0.0, deg: -20.0 }, RollKey { time: 2.0, deg: 200.0 }]
                } else {
                    Vec::new()
                },
            };
            a.add_track(paths[k % paths.len()], &spec).unwrap();
        }
        let a = a.build().unwrap();
        let mut playhead = Playhead::new(&a);
        let mut poses = vec![Pose::default(); count];
        let mut staged = vec![Affine3A::IDENTITY; count];
        let mut worst = (0.0f32, 0.0f32);
        for step in 0..240 {
            let t = step as f64 * 0.0417 - 0.5;
            a.poses(&mut playhead, t, &mut poses);
            a.evaluate(&mut playhead, t, &mut staged);
            #[cfg(feature = "rayon")]
            {
                let mut par = vec![Affine3A::IDENTITY; count];
                a.evaluate_par(&mut playhead, t, &mut par);
                assert_eq!(par, staged, "t = {t}");
            }
            for (i, (p, m)) in poses.iter().zip(&staged).enumerate() {
                let want = p.to_affine();
                let dt = (want.translation - m.translation).abs().max_element();
                let dm = (0..3)
                    .map(|c| (want.matrix3.col(c) - m.matrix3.col(c)).abs().max_element())
                    .fold(0.0f32, f32::max);
                worst = (worst.0.max(dt), worst.1.max(dm));
                assert!(dt <= 2e-5 && dm <= 2e-6 * 3.0, "track {i} at t = {t}: {want:?} vs {m:?}");
            }
        }
        // The comparison is not vacuous: the two differ by f32 rounding, not by nothing.
        eprintln!("worst translation, matrix difference: {worst:?}");
        assert!(worst.1 > 0.0, "{worst:?}");
    }

    #[test]
    fn tracks_are_compact() {
        assert!(std::mem::size_of::<Track>() <= 96, "{}", std::mem::size_of::<Track>());
    }

    /// Paths that barely move, or at extreme scales, through the staged evaluation: finite
    /// transforms equal to the one-track code's.
    #[test]
    fn staged_evaluation_of_degenerate_paths_is_finite() {
        let p = DVec3::new(1.0, 2.0, 3.0);
        let cases: Vec<(Vec<(f64, DVec3)>, bool)> = vec![
            (vec![(0.0, p), (1.0, p)], false),
            (vec![(0.0, p), (1.0, p), (2.0, p), (3.0, p)], true),
            (vec![(0.0, DVec3::ZERO), (1.0, DVec3::X * 1e-200), (2.0, DVec3::Y * 1e-200)], false),
            // Speeds whose squares overflow f32 (positions still within it).
            (vec![(0.0, DVec3::ZERO), (1.0, DVec3::X * 1e30), (2.0, DVec3::Y * 1e30)], false),
            (vec![(0.0, DVec3::ZERO), (1.0, DVec3::X * 1e14), (2.0, DVec3::Y * 1e14)], false),
            (vec![(0.0, DVec3::ZERO), (1e-9, DVec3::Y), (3e9, DVec3::new(0.0, 2.0, 1e-12))], false),
        ];
        for (keys, closed) in cases {
            let mut a = Animator::builder();
            let path = a.add_path(MotionPath::new(&keys, closed, DVec3::Y).unwrap());
            for timing in [Timing::ConstantSpeed, Timing::Keyed] {
                let spec = TrackSpec { timing, ..TrackSpec::default() };
                a.add_track(path, &spec).unwrap();
            }
            let a = a.build().unwrap();
            let mut playhead = Playhead::new(&a);
            let mut out = vec![Affine3A::IDENTITY; a.len()];
            let mut poses = vec![Pose::default(); a.len()];
            for k in 0..50 {
                let t = keys[keys.len() - 1].0 * k as f64 / 37.0;
                a.evaluate(&mut playhead, t, &mut out);
                a.poses(&mut playhead, t, &mut poses);
                for (m, p) in out.iter().zip(&poses) {
                    assert!(m.is_finite(), "{keys:?} at {t}: {m:?}");
                    let want = p.to_affine();
                    let tol = 1e-5 * want.translation.abs().max_element().max(1.0);
                    assert!((want.translation - m.translation).abs().max_element() <= tol);
                    assert!(want.matrix3.abs_diff_eq(m.matrix3, 1e-5), "{keys:?} at {t}: {want:?} vs {m:?}");
                }
            }
        }
    }
}
