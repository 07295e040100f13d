//! The small vector abstraction the curve is generic over.
//!
//! A [`UniformBSpline`](crate::UniformBSpline) only needs a vector space with a dot product:
//! addition, subtraction, scaling by its scalar and `dot`. [`Vector`] is implemented for
//! `f32`, `f64` and glam's `Vec2`, `Vec3`, `Vec3A`, `Vec4`, `DVec2`, `DVec3`. Frames
//! (tangent, normal, binormal) need a cross product and are offered for the 3-D types that
//! implement [`Vector3`].

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

use glam::{DVec2, DVec3, Vec2, Vec3, Vec3A, Vec4};

/// A floating-point scalar: `f32` or `f64`.
pub trait Scalar:
    Copy
    + Debug
    + PartialOrd
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// Machine epsilon of the type.
    const EPSILON: Self;
    /// Converts from `f64` (rounding to nearest).
    fn from_f64(x: f64) -> Self;
    /// Converts to `f64` (exact).
    fn to_f64(self) -> f64;
    /// Converts from a segment index (exact for the indices a curve can hold).
    fn from_usize(i: usize) -> Self;
    /// Truncates a non-negative value below `2^63` to an index. Through `i64`: one conversion
    /// instruction on x86-64 (`as usize` adds a second conversion and fix-ups for values past
    /// `2^63`; `floor` is a library call on the baseline target).
    fn trunc_to_usize(self) -> usize;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Euclidean remainder, in `[0, m)` for positive `m` (up to rounding, which can give `m`).
    fn rem_euclid(self, m: Self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// `true` when neither infinite nor NaN.
    fn is_finite(self) -> bool;
    /// `true` for NaN.
    fn is_nan(self) -> bool;
}

macro_rules! impl_scalar {
    ($t:ty) => {
        impl Scalar for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const EPSILON: Self = <$t>::EPSILON;
            #[inline]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn from_usize(i: usize) -> Self {
                i as $t
            }
            #[inline]
            fn trunc_to_usize(self) -> usize {
                self as i64 as usize
            }
            #[inline]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline]
            fn rem_euclid(self, m: Self) -> Self {
                <$t>::rem_euclid(self, m)
            }
            #[inline]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }
        }
    };
}
impl_scalar!(f32);
impl_scalar!(f64);

/// A point or vector of a curve: a finite-dimensional real vector space with a dot product.
pub trait Vector:
    Copy
    + Debug
    + PartialEq
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
{
    /// The scalar type of the components.
    type Scalar: Scalar;
    /// Number of components.
    const DIM: usize;
    /// The zero vector.
    const ZERO: Self;
    /// `self * s`.
    fn scale(self, s: Self::Scalar) -> Self;
    /// Dot product.
    fn dot(self, other: Self) -> Self::Scalar;
    /// Component `i` (`i < DIM`).
    fn component(self, i: usize) -> Self::Scalar;
    /// Builds a vector from its first `DIM` components; missing ones are zero.
    fn from_components(c: &[Self::Scalar]) -> Self;
    /// Squared Euclidean length.
    #[inline]
    fn length_squared(self) -> Self::Scalar {
        self.dot(self)
    }
    /// Euclidean length.
    #[inline]
    fn length(self) -> Self::Scalar {
        self.dot(self).sqrt()
    }
    /// `true` when every component is finite.
    #[inline]
    fn is_finite(self) -> bool {
        (0..Self::DIM).all(|i| self.component(i).is_finite())
    }
    /// The largest absolute component (the infinity norm).
    #[inline]
    fn max_abs(self) -> Self::Scalar {
        let mut m = Self::Scalar::ZERO;
        for i in 0..Self::DIM {
            let c = self.component(i).abs();
            if c > m {
                m = c;
            }
        }
        m
    }
}

/// A 3-D vector: adds the cross product and axis construction needed for frames.
pub trait Vector3: Vector {
    /// Builds `(x, y, z)`.
    fn new(x: Self::Scalar, y: Self::Scalar, z: Self::Scalar) -> Self;
    /// Cross product `self × other`.
    fn cross(self, other: Self) -> Self;
    /// Converts to `DVec3`.
    #[inline]
    fn to_dvec3(self) -> DVec3 {
        DVec3::new(self.component(0).to_f64(), self.component(1).to_f64(), self.component(2).to_f64())
    }
    /// Converts from `DVec3`.
    #[inline]
    fn from_dvec3(v: DVec3) -> Self {
        Self::new(Self::Scalar::from_f64(v.x), Self::Scalar::from_f64(v.y), Self::Scalar::from_f64(v.z))
    }
}

macro_rules! impl_float_vector {
    ($t:ty) => {
        impl Vector for $t {
            type Scalar = $t;
            const DIM: usize = 1;
            const ZERO: Self = 0.0;
            #[inline]
            fn scale(self, s: $t) -> Self {
                self * s
            }
            #[inline]
            fn dot(self, other: Self) -> $t {
                self * other
            }
            #[inline]
            fn component(self, _i: usize) -> $t {
                self
            }
            #[inline]
            fn from_components(c: &[$t]) -> Self {
                c.first().copied().unwrap_or(0.0)
            }
        }
    };
}
impl_float_vector!(f32);
impl_float_vector!(f64);

macro_rules! impl_glam_vector {
    ($t:ty, $s:ty, $dim:expr) => {
        impl Vector for $t {
            type Scalar = $s;
            const DIM: usize = $dim;
            const ZERO: Self = <$t>::ZERO;
            #[inline]
            fn scale(self, s: $s) -> Self {
                self * s
            }
            #[inline]
            fn dot(self, other: Self) -> $s {
                <$t>::dot(self, other)
            }
            #[inline]
            fn component(self, i: usize) -> $s {
                self[i]
            }
            #[inline]
            fn from_components(c: &[$s]) -> Self {
                let mut v = <$t>::ZERO;
                for (i, x) in c.iter().take($dim).enumerate() {
                    v[i] = *x;
                }
                v
            }
            #[inline]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
        }
    };
}
impl_glam_vector!(Vec2, f32, 2);
impl_glam_vector!(Vec3, f32, 3);
impl_glam_vector!(Vec3A, f32, 3);
impl_glam_vector!(Vec4, f32, 4);
impl_glam_vector!(DVec2, f64, 2);
impl_glam_vector!(DVec3, f64, 3);

macro_rules! impl_vector3 {
    ($t:ty, $s:ty) => {
        impl Vector3 for $t {
            #[inline]
            fn new(x: $s, y: $s, z: $s) -> Self {
                <$t>::new(x, y, z)
            }
            #[inline]
            fn cross(self, other: Self) -> Self {
                <$t>::cross(self, other)
            }
        }
    };
}
impl_vector3!(Vec3, f32);
impl_vector3!(Vec3A, f32);
impl_vector3!(DVec3, f64);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_round_trip() {
        let v = DVec3::from_components(&[1.0, 2.0, 3.0]);
        assert_eq!(v, DVec3::new(1.0, 2.0, 3.0));
        assert_eq!(Vec2::from_components(&[1.0]), Vec2::new(1.0, 0.0));
        assert_eq!(Vec4::DIM, 4);
        assert_eq!(v.component(2), 3.0);
        assert_eq!(v.max_abs(), 3.0);
        assert!(!Vec3A::new(0.0, f32::NAN, 0.0).is_finite());
        assert_eq!((-2.5f64).max_abs(), 2.5);
    }

    #[test]
    fn truncation_is_floor_for_non_negative() {
        assert_eq!(2.999f32.trunc_to_usize(), 2);
        assert_eq!(0.0f64.trunc_to_usize(), 0);
        assert_eq!(7.0f64.trunc_to_usize(), 7);
    }
}
