//! The defaults the spec types' `serde` derives fill missing fields with (feature `serde`):
//! one home for them all.

use glam::DVec3;

use crate::clip_rate::ClipRate;

/// `1.0`.
pub(crate) fn one() -> f64 {
    1.0
}

/// `1.0_f32`.
#[cfg(feature = "scene")]
pub(crate) fn one_f32() -> f32 {
    1.0
}

/// `true`.
#[cfg(feature = "scene")]
pub(crate) fn yes() -> bool {
    true
}

/// `+Y`.
pub(crate) fn y() -> DVec3 {
    DVec3::Y
}

/// `+Z`.
pub(crate) fn z() -> DVec3 {
    DVec3::Z
}

/// A clip at its own rate.
pub(crate) fn fixed_one() -> ClipRate {
    ClipRate::Fixed(1.0)
}
