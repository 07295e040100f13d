//! A path built from keyframes: the fitted curve with its arc-length table and frames.

use glam::{DVec3, Vec3A};
use kinema_curve::{ArcLengthTable, RotationMinimizingFrames, UniformBSpline};

use crate::error::Problem;
use crate::monotone::MonotoneCubic;

/// The largest key coordinate accepted: far inside `f32` (the output transforms, glTF), with
/// room for the curve's overshoot between keys.
pub const MAX_COORDINATE: f64 = 1e30;

/// Samples per segment of the rotation-minimizing frames.
const FRAMES_PER_SEGMENT: usize = 16;

/// How far (radians) the batch evaluation's coarser normal pieces may stray from the full
/// interpolant of the frames: below the interpolant's own error (about 3e-7 rad at 16 samples
/// per segment) and near `f32` resolution.
const NORMAL_PIECE_TOLERANCE: f64 = 1e-7;

/// A keyframed path: keys `(t_i, D_i)` with strictly increasing times, the uniform cubic
/// B-spline through the positions (`S(i) = D_i`), its arc-length table and its
/// rotation-minimizing frames. Built once; evaluation never fails.
///
/// A closed path's last key returns to the first position; its time is the loop period
/// (the curve is the closed C2 loop through the distinct positions).
#[derive(Clone, Debug)]
pub struct MotionPath {
    times: Vec<f64>,
    closed: bool,
    curve: UniformBSpline<DVec3>,
    table: ArcLengthTable,
    frames: RotationMinimizingFrames,
    keyed: MonotoneCubic,
    /// Parameters where the direction of travel reverses (`S'` passes through zero and
    /// points back: the curve doubles back, e.g. at repeated keys), sorted.
    reversals: Vec<f64>,
    /// The frames' normal interpolant in power-form pieces, as few per segment as keep it
    /// within [`NORMAL_PIECE_TOLERANCE`] (in `f32`, one 64-byte line each): what the batch
    /// evaluation reads. A smaller table than one piece per sample interval (a quarter of it
    /// on the benchmark's path) means fewer cache misses for objects spread along a long path.
    normal_poly: Vec<[Vec3A; 4]>,
    /// Per segment, its first piece in `normal_poly` and its number of pieces.
    normal_seg: Vec<(u32, u32)>,
    /// `max(noise_floor², 1e-30)`: squared speeds above it have a direction worth taking, and
    /// one in `f32` that neither underflows nor loses precision.
    speed_floor2: f64,
}

/// Where the curve's velocity reverses: between samples whose velocities point opposite
/// ways, the zero of `S'(u) · S'(a)` found by bisection.
fn find_reversals(curve: &UniformBSpline<DVec3>) -> Vec<f64> {
    const PER_SEGMENT: usize = 32;
    let n = curve.segment_count();
    let mut out = Vec::new();
    let steps = n * PER_SEGMENT;
    // Velocities at the rounding noise of a degenerate curve point nowhere in particular.
    let floor = curve.noise_floor();
    let moving = |v: DVec3| v.length() > floor;
    let mut prev = curve.velocity(0.0);
    for k in 1..=steps {
        let b = n as f64 * k as f64 / steps as f64;
        let v = curve.velocity(b);
        if moving(v) && moving(prev) && prev.dot(v) < 0.0 {
            let (mut lo, mut hi) = (n as f64 * (k - 1) as f64 / steps as f64, b);
            let reference = prev;
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if curve.velocity(mid).dot(reference) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            out.push(0.5 * (lo + hi));
        }
        if moving(v) {
            prev = v;
        }
    }
    out
}

fn problem(at: impl Into<String>, message: impl Into<String>) -> Problem {
    Problem { at: at.into(), message: message.into() }
}

impl MotionPath {
    /// Builds the path. `up` seeds the rotation-minimizing frames (the frame's normal at
    /// the start is the direction perpendicular to the path nearest to `up`). Problems are
    /// reported relative to the path (`keys[3].time`).
    pub fn new(keys: &[(f64, DVec3)], closed: bool, up: DVec3) -> Result<Self, Vec<Problem>> {
        let mut problems = Vec::new();
        let needed = if closed { 4 } else { 2 };
        if keys.len() < needed {
            let what = if closed {
                "a closed path needs at least 4 keys (3 distinct positions, then the return to the first)"
            } else {
                "a path needs at least 2 keys"
            };
            problems.push(problem("keys", format!("{what}, got {}", keys.len())));
            return Err(problems);
        }
        for (i, (t, p)) in keys.iter().enumerate() {
            if !t.is_finite() {
                problems.push(problem(format!("keys[{i}].time"), "not a finite number"));
            } else if i > 0 && keys[i - 1].0.is_finite() && *t <= keys[i - 1].0 {
                problems.push(problem(
                    format!("keys[{i}].time"),
                    format!("times must increase ({t} does not come after {})", keys[i - 1].0),
                ));
            }
            if !p.is_finite() {
                problems.push(problem(format!("keys[{i}].position"), "not a finite position"));
            } else if p.abs().max_element() > MAX_COORDINATE {
                problems.push(problem(
                    format!("keys[{i}].position"),
                    format!(
                        "{p} is beyond ±{MAX_COORDINATE:e}: transforms and glTF are f32 (at most 3.4e38), \
                         and the curve may overshoot its keys"
                    ),
                ));
            }
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        let mut positions: Vec<DVec3> = keys.iter().map(|k| k.1).collect();
        let extent = positions.iter().fold(0.0f64, |m, p| m.max((*p - positions[0]).abs().max_element()));
        if closed {
            let last = positions.len() - 1;
            if (positions[last] - positions[0]).abs().max_element() > 1e-9 * extent.max(1.0) {
                problems.push(problem(
                    format!("keys[{last}].position"),
                    "a closed path's last key must return to the first position (its time is the loop period)",
                ));
                return Err(problems);
            }
            positions[last] = positions[0];
        }
        let fitted =
            if closed { UniformBSpline::fit_closed(&positions) } else { UniformBSpline::fit(&positions) };
        let curve = fitted.map_err(|e| vec![problem("keys", e.to_string())])?;
        let accuracy = (1e-7 * extent).max(1e-12);
        let table =
            ArcLengthTable::new(&curve, accuracy).map_err(|e| vec![problem("keys", e.to_string())])?;
        let frames = RotationMinimizingFrames::new(&curve, up, FRAMES_PER_SEGMENT);
        let times: Vec<f64> = keys.iter().map(|k| k.0).collect();
        let keyed = MonotoneCubic::new(times.clone(), (0..keys.len()).map(|i| i as f64).collect(), closed);
        let reversals = find_reversals(&curve);
        let pieces = frames.normal_pieces(NORMAL_PIECE_TOLERANCE);
        let mut normal_poly = Vec::with_capacity(pieces.len());
        let mut normal_seg = Vec::with_capacity(pieces.segment_count());
        for i in 0..pieces.segment_count() {
            let seg = pieces.segment(i);
            normal_seg.push((normal_poly.len() as u32, seg.len() as u32));
            normal_poly.extend(seg.iter().map(|p| p.map(|c| Vec3A::from(c.as_vec3()))));
        }
        let speed_floor2 = (curve.noise_floor() * curve.noise_floor()).max(1e-30);
        Ok(MotionPath {
            times,
            closed,
            curve,
            table,
            frames,
            keyed,
            reversals,
            normal_poly,
            normal_seg,
            speed_floor2,
        })
    }

    /// `+1`, or `-1` after an odd number of reversals of the direction of travel below `u`
    /// (where the curve doubles back): multiplying the tangent by it gives the direction the
    /// object faces, continuous through the reversal (it backs up instead of turning round).
    #[inline]
    pub fn travel_sign(&self, u: f64) -> f64 {
        if self.reversals.is_empty() {
            return 1.0;
        }
        let count = self.reversals.partition_point(|&r| r < u);
        if count % 2 == 0 { 1.0 } else { -1.0 }
    }

    /// Parameters where the direction of travel reverses.
    pub fn reversals(&self) -> &[f64] {
        &self.reversals
    }

    /// The key times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// First key time.
    pub fn start(&self) -> f64 {
        self.times[0]
    }

    /// Last key time (for a closed path, the start plus the loop period).
    pub fn end(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// `true` for a closed loop.
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// The fitted curve.
    pub fn curve(&self) -> &UniformBSpline<DVec3> {
        &self.curve
    }

    /// Its arc-length table.
    pub fn arc_length(&self) -> &ArcLengthTable {
        &self.table
    }

    /// Its rotation-minimizing frames.
    pub fn frames(&self) -> &RotationMinimizingFrames {
        &self.frames
    }

    pub(crate) fn keyed(&self) -> &MonotoneCubic {
        &self.keyed
    }

    /// [`RotationMinimizingFrames::normal_hint`] in `f32` from the power-form pieces, at
    /// segment `i`, local `t` (as [`UniformBSpline::locate`] gives them).
    #[inline]
    pub(crate) fn normal_hint_f32(&self, i: usize, t: f64) -> Vec3A {
        let (first, count) = self.normal_seg[i];
        let x = t * count as f64;
        let j = (x.max(0.0) as u32).min(count - 1);
        let s = (x - j as f64) as f32;
        let [c0, c1, c2, c3] = self.normal_poly[(first + j) as usize];
        c0 + (c1 + (c2 + c3 * s) * s) * s
    }

    /// See the field: squared speeds above it give the batch evaluation's `f32` tangent.
    #[inline]
    pub(crate) fn speed_floor2(&self) -> f64 {
        self.speed_floor2
    }
}

/// The keys of the benchmark's path (`benches/anim.rs`): 1001 keys 0.1 s apart, 1000
/// segments, a wavy 3-D line about 980 units long.
#[cfg(test)]
pub(crate) fn bench_keys() -> Vec<(f64, DVec3)> {
    (0..=1000)
        .map(|i| {
            let x = i as f64;
            let p = DVec3::new(
                (x * 0.1).sin() * 10.0 + x * 0.05,
                (x * 0.037).cos() * 3.0,
                (x * 0.13).cos() * 8.0,
            );
            (x * 0.1, p)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_lists_every_problem() {
        let keys = [(0.0, DVec3::ZERO), (1.0, DVec3::X), (1.0, DVec3::Y), (f64::NAN, DVec3::Z)];
        let p = MotionPath::new(&keys, false, DVec3::Y).unwrap_err();
        assert_eq!(p.len(), 2);
        assert_eq!(p[0].to_string(), "keys[2].time: times must increase (1 does not come after 1)");
        assert_eq!(p[1].to_string(), "keys[3].time: not a finite number");
        let far = [(0.0, DVec3::ZERO), (1.0, DVec3::X * 1e31)];
        let p = MotionPath::new(&far, false, DVec3::Y).unwrap_err();
        assert_eq!(p[0].at, "keys[1].position");
        assert!(p[0].message.contains("beyond ±1e30"), "{}", p[0].message);
        let p = MotionPath::new(&keys[..3], true, DVec3::Y).unwrap_err();
        assert!(p[0].message.starts_with("a closed path needs at least 4 keys"));
        let keys = [(0.0, DVec3::ZERO), (1.0, DVec3::X), (2.0, DVec3::Y), (3.0, DVec3::Z)];
        let p = MotionPath::new(&keys, true, DVec3::Y).unwrap_err();
        assert_eq!(p[0].at, "keys[3].position");
    }

    #[test]
    fn batch_normal_table_matches_the_frames() {
        let keys = bench_keys();
        let p = MotionPath::new(&keys, false, DVec3::Y).unwrap();
        let mut worst = 0.0f64;
        for k in 0..=100_000 {
            let u = k as f64 * 0.01;
            let (i, t) = p.curve().locate(u);
            let tan = p.curve().tangent(u);
            let fast = kinema_curve::perpendicular(tan, p.normal_hint_f32(i, t).as_dvec3());
            worst = worst.max(fast.angle_between(p.frames().normal_interpolated(i as f64 + t, tan)));
        }
        eprintln!(
            "{} normal pieces for {} sample intervals; worst {worst:.2e} rad",
            p.normal_poly.len(),
            p.frames().interval_count()
        );
        // The tolerance plus f32 rounding.
        assert!(worst < NORMAL_PIECE_TOLERANCE + 1e-7, "{worst}");
        assert!(p.normal_poly.len() < p.frames().interval_count() / 2);
    }

    #[test]
    fn closed_path_interpolates_and_loops() {
        let keys = [(0.0, DVec3::X), (1.0, DVec3::Z), (2.0, -DVec3::X), (3.0, -DVec3::Z), (4.0, DVec3::X)];
        let p = MotionPath::new(&keys, true, DVec3::Y).unwrap();
        assert_eq!(p.curve().segment_count(), 4);
        assert_eq!((p.start(), p.end()), (0.0, 4.0));
        assert!((p.curve().position(3.0) + DVec3::Z).length() < 1e-12);
    }
}
