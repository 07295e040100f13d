//! Errors of curve construction. Evaluation never fails.

use thiserror::Error;

/// Why a curve or one of its tables could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CurveError {
    /// Fewer points than the curve kind needs.
    #[error("{kind} curve: too few points, need at least {needed}, got {given}")]
    TooFewPoints {
        /// `"open"` or `"closed"`.
        kind: &'static str,
        /// The minimum number of points.
        needed: usize,
        /// The number given (for a closed curve, after dropping a repeated first point).
        given: usize,
    },
    /// A point has a NaN or infinite coordinate.
    #[error("point {index} has a non-finite coordinate")]
    NonFinite {
        /// Index of the offending point in the input.
        index: usize,
    },
    /// The input is finite but so large that the fit overflows.
    #[error(
        "point {index} is too large to fit without overflow (largest coordinate magnitude {magnitude:e})"
    )]
    Overflow {
        /// Index of the largest input point.
        index: usize,
        /// Its largest absolute coordinate.
        magnitude: f64,
    },
    /// A curve too long to measure: its length passes the largest `f64`.
    #[error(
        "the curve is too long to measure: its length passes the largest f64 at segment {segment} (speed up to about {magnitude:e})"
    )]
    LengthOverflow {
        /// Index of the segment where the length overflows.
        segment: usize,
        /// About the segment's largest speed, `sqrt` of the sum of its squared-speed
        /// coefficients' magnitudes (infinite when those overflowed).
        magnitude: f64,
    },
    /// An accuracy argument that is not a positive finite number.
    #[error("accuracy must be positive and finite, got {accuracy}")]
    InvalidAccuracy {
        /// The value given.
        accuracy: f64,
    },
    /// The output slice of a `*_into` solver has the wrong length.
    #[error("output holds {given} control points, {needed} are needed")]
    OutputLength {
        /// Required length (`n + 3`).
        needed: usize,
        /// Length given.
        given: usize,
    },
}
