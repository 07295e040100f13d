//! # kinema
//!
//! A keyframe animation runtime: fit a uniform cubic B-spline through keyframe positions and
//! evaluate it. This facade re-exports the workspace crates and holds what the command line
//! shares with library users.
//!
//! - [`curve`] (`kinema-curve`): the curve fit, evaluation, arc length and frames.
//! - [`anim`] (`kinema-anim`): the runtime: timing, orientation, playback, RON scenes.
//! - [`gltf`] (`kinema-gltf`): glTF files: checked reading, animation sampling, export.
//! - `viewer` (`kinema-viewer`, default feature `viewer`): the wgpu renderer, window and
//!   headless rendering.
//! - [`points`]: reading point lists from CSV, JSON or RON files with located errors.
//! - [`plot`]: SVG figures of a fit.
//! - [`output`]: atomic writes that never clobber an input.
//!
//! ```
//! use glam::DVec3;
//! use kinema::curve::UniformBSpline;
//!
//! let data = [DVec3::ZERO, DVec3::new(1.0, 2.0, 0.0), DVec3::new(3.0, 3.0, 0.0), DVec3::new(4.0, 0.0, 0.0)];
//! let curve = UniformBSpline::fit(&data)?;
//! assert!((curve.position(1.0) - data[1]).length() < 1e-12);
//! # Ok::<(), kinema::curve::CurveError>(())
//! ```

pub use kinema_anim as anim;
pub use kinema_curve as curve;
pub use kinema_gltf as gltf;
#[cfg(feature = "viewer")]
pub use kinema_viewer as viewer;

pub mod output;
pub mod plot;
pub mod points;

// Compile and run the code of the README and the library guide as doctests so it cannot rot.
#[doc = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))]
#[cfg(doctest)]
pub struct ReadmeDoctests;

#[doc = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/library.md"))]
#[cfg(doctest)]
pub struct LibraryGuideDoctests;

#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct CrateReadmeDoctests;
