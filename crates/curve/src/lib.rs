//! # kinema-curve
//!
//! Uniform cubic B-spline curves that pass through given points, as in the classic space
//! curve construction of keyframe animation: given data points `D_0..D_n`, find control
//! points `P_0..P_{n+2}` such that the uniform cubic B-spline `S(u)` on `[0, n]` satisfies
//! `S(i) = D_i`.
//!
//! - [`UniformBSpline::fit`]: open curve, natural ends `S''(0) = S''(n) = 0`;
//!   [`UniformBSpline::fit_closed`]: closed loop, C2 at the seam;
//!   [`UniformBSpline::from_control_points`]: the approximating curve of given control points.
//!   The O(n) solvers are in [`solve`].
//! - Evaluation: [`position`](UniformBSpline::position), [`velocity`](UniformBSpline::velocity)
//!   (`dS/du`), [`acceleration`](UniformBSpline::acceleration) (`d²S/du²`), batch
//!   [`positions_into`](UniformBSpline::positions_into), [`samples`](UniformBSpline::samples).
//! - Arc length: [`ArcLengthTable`] (`length_at(u)`, `param_at_length(s)`, explicit accuracy).
//! - Geometry: [`tangent`](UniformBSpline::tangent), [`curvature`](UniformBSpline::curvature),
//!   [`frenet_frame`](UniformBSpline::frenet_frame), [`RotationMinimizingFrames`].
//! - Shared interpolation math, one home each: [`hermite`] (the cubic Hermite basis) and
//!   [`rotation`] (slerp, nlerp, the angle between rotations), with [`f32_lanes`] for the
//!   batch forms that run on several SIMD lanes, and (x86-64) `avx::dispatch`, the run-time
//!   choice of AVX for batch passes.
//!
//! The curve is generic over [`Vector`]: `f32`, `f64`, and glam's `Vec2`, `Vec3`, `Vec3A`,
//! `Vec4`, `DVec2`, `DVec3`. Naming: `u` is the curve parameter (domain `[0, n]`), `t` only
//! ever a segment's local coordinate in `[0, 1]`, `s` an arc length.
//!
//! ```
//! use glam::DVec3;
//! use kinema_curve::{ArcLengthTable, RotationMinimizingFrames, UniformBSpline};
//!
//! let keys = [DVec3::ZERO, DVec3::new(1.0, 2.0, 0.0), DVec3::new(3.0, 3.0, 1.0), DVec3::new(4.0, 0.0, 2.0)];
//! let curve = UniformBSpline::fit(&keys)?;
//! assert!((curve.position(0.5) - DVec3::new(0.375, 1.0, -0.1)).length() < 1e-12);
//!
//! let table = ArcLengthTable::new(&curve, 1e-9)?;
//! let halfway = table.param_at_length(0.5 * table.length());
//! let frames = RotationMinimizingFrames::new(&curve, DVec3::Z, 8);
//! let frame = frames.frame(&curve, halfway);
//! assert!((frame.tangent.length() - 1.0).abs() < 1e-12);
//! # Ok::<(), kinema_curve::CurveError>(())
//! ```

mod arclength;
#[cfg(target_arch = "x86_64")]
#[doc(hidden)] // SIMD plumbing shared with kinema-gltf; not part of the API.
pub mod avx;
mod bspline;
mod error;
#[doc(hidden)] // SIMD plumbing shared with kinema-gltf; not part of the API.
pub mod f32_lanes;
mod frame;
pub mod hermite;
mod lanes;
mod quadrature;
mod rmf;
pub mod rotation;
pub mod solve;
mod vector;

pub use arclength::{ArcLengthTable, LengthCursor};
pub use bspline::{
    Samples, UniformBSpline, derivatives_from_control_points, sample_param, segment_coefficients,
};
pub use error::CurveError;
pub use frame::{Frame, perpendicular};
pub use rmf::{NormalPieces, RotationMinimizingFrames};
pub use vector::{Scalar, Vector, Vector3};

// The crate README's example, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
