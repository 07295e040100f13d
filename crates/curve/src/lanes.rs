//! `f64` arithmetic written once for one value or several SIMD lanes.
//!
//! The arc-length builder evaluates the same formulas (speed samples, the Chebyshev rule, the
//! inverse sextic) on one piece or on several pieces side by side; [`Lanes`] lets each
//! formula have one definition, run on `f64` for a single value and on `wide`'s `f64x2` /
//! `f64x4` (SSE2 registers on the default x86-64 target) for two or four. Every operation is
//! the IEEE one, lane by lane, so a lane computes exactly the bits the scalar code computes.

use std::ops::{Add, Div, Mul, Sub};

use wide::{f64x2, f64x4};

/// Values of one or more lanes; comparisons give masks of the same type (all bits set where
/// true), combined by [`Lanes::and`] and [`Lanes::or`] and consumed by [`Lanes::select`] and
/// [`Lanes::bits`].
pub(crate) trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// How many lanes.
    const LANES: usize;
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// Lane `i` is `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// The lanes in order, then zeros up to four.
    fn to_array4(self) -> [f64; 4];
    /// Square root.
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// The larger; `other` where `self` is NaN, as [`f64::max`] (`other` must not be NaN).
    fn max(self, other: Self) -> Self;
    /// The smaller; `other` where `self` is NaN, as [`f64::min`] (`other` must not be NaN).
    fn min(self, other: Self) -> Self;
    /// The larger, but NaN where `self` is NaN (`other` must not be NaN): a clamp that lets an
    /// overflow show.
    fn max_or_nan(self, other: Self) -> Self;
    /// Mask of `self <= other` (false for NaN).
    fn le(self, other: Self) -> Self;
    /// Mask of `self > other` (false for NaN).
    fn gt(self, other: Self) -> Self;
    /// Mask of finite lanes.
    fn finite(self) -> Self;
    /// Mask of lanes set in both masks.
    fn and(self, other: Self) -> Self;
    /// Mask of lanes set in either mask.
    fn or(self, other: Self) -> Self;
    /// The mask set in every lane where `b`, clear in every lane where not.
    fn mask(b: bool) -> Self {
        Self::splat(mask(b))
    }
    /// `if_true` where the mask `self` is set, `if_false` elsewhere.
    fn select(self, if_true: Self, if_false: Self) -> Self;
    /// Bit `i` set where lane `i` of the mask `self` is set.
    fn bits(self) -> u32;
}

/// All bits set or clear, as a mask lane.
#[inline]
fn mask(b: bool) -> f64 {
    f64::from_bits(if b { u64::MAX } else { 0 })
}

impl Lanes for f64 {
    const LANES: usize = 1;
    #[inline]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline]
    fn to_array4(self) -> [f64; 4] {
        [self, 0.0, 0.0, 0.0]
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline]
    fn max_or_nan(self, other: Self) -> Self {
        if self < other { other } else { self }
    }
    #[inline]
    fn le(self, other: Self) -> Self {
        mask(self <= other)
    }
    #[inline]
    fn gt(self, other: Self) -> Self {
        mask(self > other)
    }
    #[inline]
    fn finite(self) -> Self {
        mask(self.is_finite())
    }
    #[inline]
    fn and(self, other: Self) -> Self {
        f64::from_bits(self.to_bits() & other.to_bits())
    }
    #[inline]
    fn or(self, other: Self) -> Self {
        f64::from_bits(self.to_bits() | other.to_bits())
    }
    #[inline]
    fn select(self, if_true: Self, if_false: Self) -> Self {
        if self.to_bits() != 0 { if_true } else { if_false }
    }
    #[inline]
    fn bits(self) -> u32 {
        u32::from(self.to_bits() != 0)
    }
}

macro_rules! wide_lanes {
    ($t:ty, $n:expr) => {
        impl Lanes for $t {
            const LANES: usize = $n;
            #[inline]
            fn splat(x: f64) -> Self {
                <$t>::splat(x)
            }
            #[inline]
            fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
                <$t>::from_array(std::array::from_fn(f))
            }
            #[inline]
            fn to_array4(self) -> [f64; 4] {
                let mut out = [0.0; 4];
                out[..$n].copy_from_slice(self.as_array());
                out
            }
            #[inline]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline]
            fn max(self, other: Self) -> Self {
                // The hardware max returns its second operand when either is NaN.
                <$t>::fast_max(self, other)
            }
            #[inline]
            fn min(self, other: Self) -> Self {
                <$t>::fast_min(self, other)
            }
            #[inline]
            fn max_or_nan(self, other: Self) -> Self {
                // The second operand where either is NaN.
                <$t>::fast_max(other, self)
            }
            #[inline]
            fn le(self, other: Self) -> Self {
                self.simd_le(other)
            }
            #[inline]
            fn gt(self, other: Self) -> Self {
                self.simd_gt(other)
            }
            #[inline]
            fn finite(self) -> Self {
                // Two instructions; `wide`'s `is_finite` compares 64-bit integers, which SSE2
                // does lane by lane.
                self.abs().simd_le(<$t>::splat(f64::MAX))
            }
            #[inline]
            fn and(self, other: Self) -> Self {
                self & other
            }
            #[inline]
            fn or(self, other: Self) -> Self {
                self | other
            }
            #[inline]
            fn select(self, if_true: Self, if_false: Self) -> Self {
                <$t>::select(self, if_true, if_false)
            }
            #[inline]
            fn bits(self) -> u32 {
                self.to_bitmask() as u32
            }
        }
    };
}

wide_lanes!(f64x2, 2);
wide_lanes!(f64x4, 4);

#[cfg(test)]
mod tests {
    use super::*;

    fn same<L: Lanes>(x: [f64; 4], y: [f64; 4]) {
        trait Lane {
            fn lane(self, i: usize) -> f64;
        }
        impl<L: Lanes> Lane for L {
            fn lane(self, i: usize) -> f64 {
                self.to_array4()[i]
            }
        }
        let (a, b) = (L::from_fn(|i| x[i]), L::from_fn(|i| y[i]));
        for i in 0..L::LANES {
            let (p, q) = (x[i], y[i]);
            assert_eq!((a + b).lane(i).to_bits(), (p + q).to_bits());
            assert_eq!((a / b).lane(i).to_bits(), (p / q).to_bits());
            assert_eq!(a.sqrt().lane(i).to_bits(), p.sqrt().to_bits());
            if !q.is_nan() {
                let kept = if p.is_nan() { p } else { p.max(q) };
                assert_eq!(a.max_or_nan(b).lane(i).to_bits(), kept.to_bits(), "max_or_nan({p}, {q})");
                assert_eq!(a.max(b).lane(i).to_bits(), p.max(q).to_bits(), "max({p}, {q})");
                assert_eq!(a.min(b).lane(i).to_bits(), p.min(q).to_bits(), "min({p}, {q})");
            }
            assert_eq!(a.le(b).bits() >> i & 1 == 1, p <= q);
            assert_eq!(a.gt(b).bits() >> i & 1 == 1, p > q);
            assert_eq!(a.finite().bits() >> i & 1 == 1, p.is_finite());
            assert_eq!(a.le(b).select(a, b).lane(i).to_bits(), if p <= q { p } else { q }.to_bits());
            assert_eq!(a.le(b).and(a.finite()).bits() >> i & 1 == 1, p <= q && p.is_finite());
            assert_eq!(a.le(b).or(a.finite()).bits() >> i & 1 == 1, p <= q || p.is_finite());
            assert_eq!(L::mask(true).bits() >> i & 1, 1);
        }
    }

    #[test]
    fn every_lane_type_computes_the_scalar_bits() {
        let cases = [
            ([1.5, -2.0, f64::NAN, 3.0], [0.5, 7.0, 1.0, f64::NAN]),
            ([f64::INFINITY, 0.0, -0.5, 1e-300], [2.0, 0.0, -0.25, 1e300]),
        ];
        for (x, y) in cases {
            same::<f64>(x, y);
            same::<f64x2>(x, y);
            same::<f64x4>(x, y);
            same::<f64x2>([x[2], x[3], 0.0, 0.0], [y[2], y[3], 0.0, 0.0]);
            // One AVX register, where the processor has AVX.
            #[cfg(target_arch = "x86_64")]
            crate::avx::dispatch((x, y), |(x, y)| same::<crate::avx::F64x4>(x, y), |_| ());
        }
    }
}
