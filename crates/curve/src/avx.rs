//! Work compiled for AVX where the processor has it, chosen at run time ([`dispatch`]), and
//! four `f64` lanes in one AVX register for the arc-length build.
//!
//! The builder's formulas are written once over `Lanes`; on the default x86-64 target its
//! four-lane type is `wide`'s `f64x4`, two SSE2 registers. `F64x4` is the same arithmetic in
//! one 256-bit register, and [`dispatch`] runs a pass compiled for AVX when the processor has
//! it. Every operation is the IEEE one lane by lane, with the same NaN rules as the SSE2
//! instructions (`max`/`min` return their second operand on NaN), and no multiply-add is
//! fused: the tables are the same bits either way (tested).
//!
//! # Safety
//! This module holds the crate's only `unsafe` code: AVX instructions, which the processor
//! must support. `F64x4` is private to the crate and only made and used inside the closure
//! [`dispatch`] runs after detecting AVX: the invariant every `unsafe` block relies on.
#![allow(unsafe_code)]

use std::arch::x86_64::{
    __m256d, _CMP_GT_OS, _CMP_LE_OS, _mm256_add_pd, _mm256_and_pd, _mm256_andnot_pd, _mm256_blendv_pd,
    _mm256_cmp_pd, _mm256_div_pd, _mm256_max_pd, _mm256_min_pd, _mm256_movemask_pd, _mm256_mul_pd,
    _mm256_or_pd, _mm256_set1_pd, _mm256_sqrt_pd, _mm256_sub_pd,
};
use std::ops::{Add, Div, Mul, Sub};

use crate::lanes::Lanes;

/// Four `f64` lanes in an AVX register (only inside [`dispatch`]'s AVX pass).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F64x4(__m256d);

/// `avx(args)` compiled for AVX where the processor has it, else `sse(args)`: the one home of
/// the run-time choice, used by this crate's arc-length build and by kinema-gltf's
/// characters. `avx` must be inlinable as a whole (no closures left as calls inside it, which
/// array `map` and `from_fn` can leave) to be compiled for AVX.
#[inline(always)]
pub fn dispatch<A, R>(args: A, avx: impl FnOnce(A) -> R, sse: impl FnOnce(A) -> R) -> R {
    #[target_feature(enable = "avx")]
    fn run<A, R>(args: A, f: impl FnOnce(A) -> R) -> R {
        f(args)
    }
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the processor has AVX (just checked), the one feature `run` is compiled for.
        unsafe { run(args, avx) }
    } else {
        sse(args)
    }
}

macro_rules! binary {
    ($op:ident, $f:ident, $intrinsic:ident) => {
        impl $op for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $f(self, o: F64x4) -> F64x4 {
                // SAFETY: see the module's documentation (an `F64x4` pass runs only with AVX).
                F64x4(unsafe { $intrinsic(self.0, o.0) })
            }
        }
    };
}

binary!(Add, add, _mm256_add_pd);
binary!(Sub, sub, _mm256_sub_pd);
binary!(Mul, mul, _mm256_mul_pd);
binary!(Div, div, _mm256_div_pd);

impl Lanes for F64x4 {
    const LANES: usize = 4;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_set1_pd(x) })
    }

    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        F64x4(bytemuck::cast([f(0), f(1), f(2), f(3)]))
    }

    #[inline(always)]
    fn to_array4(self) -> [f64; 4] {
        bytemuck::cast(self.0)
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_sqrt_pd(self.0) })
    }

    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
    }

    #[inline(always)]
    fn max(self, other: Self) -> Self {
        // SAFETY: see the module's documentation. The second operand where either is NaN.
        F64x4(unsafe { _mm256_max_pd(self.0, other.0) })
    }

    #[inline(always)]
    fn min(self, other: Self) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_min_pd(self.0, other.0) })
    }

    #[inline(always)]
    fn max_or_nan(self, other: Self) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_max_pd(other.0, self.0) })
    }

    #[inline(always)]
    fn le(self, other: Self) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_cmp_pd::<_CMP_LE_OS>(self.0, other.0) })
    }

    #[inline(always)]
    fn gt(self, other: Self) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_cmp_pd::<_CMP_GT_OS>(self.0, other.0) })
    }

    #[inline(always)]
    fn finite(self) -> Self {
        self.abs().le(F64x4::splat(f64::MAX))
    }

    #[inline(always)]
    fn and(self, other: Self) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_and_pd(self.0, other.0) })
    }

    #[inline(always)]
    fn or(self, other: Self) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_or_pd(self.0, other.0) })
    }

    #[inline(always)]
    fn select(self, if_true: Self, if_false: Self) -> Self {
        // SAFETY: see the module's documentation (masks are all ones or all zeros a lane).
        F64x4(unsafe { _mm256_blendv_pd(if_false.0, if_true.0, self.0) })
    }

    #[inline(always)]
    fn bits(self) -> u32 {
        // SAFETY: see the module's documentation.
        unsafe { _mm256_movemask_pd(self.0) as u32 }
    }
}
