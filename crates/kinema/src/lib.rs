//! # kinema
//!
//! A keyframe animation runtime: fit a uniform cubic B-spline through keyframe positions and
//! evaluate it. This facade re-exports the workspace crates and holds what the command line
//! shares with library users.
//!
//! - [`curve`] (`kinema-curve`): the curve fit, evaluation, arc length and frames.
//! - [`anim`] (`kinema-anim`): timing, orientation, playback, RON scenes.
//! - [`points`]: reading point lists from CSV, JSON or RON files with located errors.
//! - [`plot`]: SVG figures of a fit.
//! - [`output`]: atomic writes that never clobber an input.

pub use kinema_anim as anim;
pub use kinema_curve as curve;

pub mod output;
pub mod plot;
pub mod points;

// Compile and run the README's code as a doctest so it cannot rot.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
