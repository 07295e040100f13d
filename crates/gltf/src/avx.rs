//! Eight characters at once where the processor has AVX, chosen at run time.
//!
//! The character passes are written once over [`F32Lanes`]; on the default x86-64 target
//! they run on glam's `Vec4` (four lanes, SSE). [`F32x8`] is the same arithmetic in a 256-bit
//! AVX register, and [`dispatch`] (kinema-curve's, the one home of the choice) runs a pass
//! compiled for AVX when the processor has it (checked once per call; the check is a cached
//! load). Each operation is the IEEE one, lane
//! by lane, and no multiply-add is fused, so eight lanes give exactly the bits four give: the
//! results do not depend on the machine (tested).
//!
//! # Safety
//! This module holds the crate's only `unsafe` code: AVX instructions, which the processor
//! must support. [`F32x8`] is private to the crate and is only made and used inside the
//! closure [`dispatch`] runs after detecting AVX (the character passes it is given): that is
//! the invariant every `unsafe` block below relies on.
#![allow(unsafe_code)]

use std::arch::x86_64::{
    __m256, _CMP_EQ_OQ, _CMP_LT_OQ, _mm256_add_ps, _mm256_blendv_ps, _mm256_castps256_ps128, _mm256_cmp_ps,
    _mm256_div_ps, _mm256_extractf128_ps, _mm256_mul_ps, _mm256_set_m128, _mm256_set1_ps, _mm256_setzero_ps,
    _mm256_shuffle_ps, _mm256_sqrt_ps, _mm256_sub_ps, _mm256_unpackhi_ps, _mm256_unpacklo_ps, _mm256_xor_ps,
};
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use glam::Vec4;
pub(crate) use kinema_curve::avx::dispatch;
use kinema_curve::f32_lanes::F32Lanes;

/// Eight `f32` lanes in an AVX register (only inside [`dispatch`]'s AVX pass).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F32x8(__m256);

impl F32x8 {
    /// The lanes as values.
    #[inline(always)]
    fn lanes(self) -> [f32; 8] {
        bytemuck::cast(self.0)
    }

    /// Lanes `v`.
    #[inline(always)]
    fn new(v: [f32; 8]) -> F32x8 {
        F32x8(bytemuck::cast(v))
    }

    /// Lanes 0–3 from `lo`, 4–7 from `hi`.
    #[inline(always)]
    fn halves(lo: Vec4, hi: Vec4) -> F32x8 {
        // SAFETY: see the module's documentation.
        F32x8(unsafe { _mm256_set_m128(hi.into(), lo.into()) })
    }

    /// The 4 × 4 transpose of `rows` within each 128-bit half (the same shuffles as
    /// a 4 × 4 transpose of `Vec4`s, both halves at once; no array `map`s here or in the
    /// passes: the closures they make were left as calls inside the AVX pass).
    #[inline(always)]
    fn transpose_halves(rows: [F32x8; 4]) -> [F32x8; 4] {
        let [F32x8(a), F32x8(b), F32x8(c), F32x8(d)] = rows;
        // SAFETY: see the module's documentation.
        unsafe {
            let (ab_lo, ab_hi) = (_mm256_unpacklo_ps(a, b), _mm256_unpackhi_ps(a, b));
            let (cd_lo, cd_hi) = (_mm256_unpacklo_ps(c, d), _mm256_unpackhi_ps(c, d));
            [
                F32x8(_mm256_shuffle_ps::<0x44>(ab_lo, cd_lo)),
                F32x8(_mm256_shuffle_ps::<0xEE>(ab_lo, cd_lo)),
                F32x8(_mm256_shuffle_ps::<0x44>(ab_hi, cd_hi)),
                F32x8(_mm256_shuffle_ps::<0xEE>(ab_hi, cd_hi)),
            ]
        }
    }

    /// Lanes 0–3 and 4–7.
    #[inline(always)]
    fn split(self) -> (Vec4, Vec4) {
        // SAFETY: see the module's documentation.
        unsafe { (_mm256_castps256_ps128(self.0).into(), _mm256_extractf128_ps::<1>(self.0).into()) }
    }
}

macro_rules! binary {
    ($op:ident, $f:ident, $assign:ident, $fa:ident, $intrinsic:ident) => {
        impl $op for F32x8 {
            type Output = F32x8;
            #[inline(always)]
            fn $f(self, o: F32x8) -> F32x8 {
                // SAFETY: see the module's documentation (an `F32x8` pass runs only with AVX).
                F32x8(unsafe { $intrinsic(self.0, o.0) })
            }
        }
        impl $assign for F32x8 {
            #[inline(always)]
            fn $fa(&mut self, o: F32x8) {
                *self = $op::$f(*self, o);
            }
        }
    };
}

binary!(Add, add, AddAssign, add_assign, _mm256_add_ps);
binary!(Sub, sub, SubAssign, sub_assign, _mm256_sub_ps);
binary!(Mul, mul, MulAssign, mul_assign, _mm256_mul_ps);

impl Div for F32x8 {
    type Output = F32x8;
    #[inline(always)]
    fn div(self, o: F32x8) -> F32x8 {
        // SAFETY: see the module's documentation.
        F32x8(unsafe { _mm256_div_ps(self.0, o.0) })
    }
}

impl Neg for F32x8 {
    type Output = F32x8;
    /// The sign bit flipped, as glam's `Vec4` does.
    #[inline(always)]
    fn neg(self) -> F32x8 {
        // SAFETY: see the module's documentation.
        F32x8(unsafe { _mm256_xor_ps(self.0, F32x8::splat(-0.0).0) })
    }
}

impl F32Lanes for F32x8 {
    const LANES: usize = 8;
    type Vec4s = [Vec4; 8];

    #[inline(always)]
    fn splat(x: f32) -> Self {
        // SAFETY: see the module's documentation.
        F32x8(unsafe { _mm256_set1_ps(x) })
    }

    #[inline(always)]
    fn widen(v: Vec4) -> Self {
        F32x8::halves(v, v)
    }

    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f32) -> Self {
        F32x8::new([f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7)])
    }

    #[inline(always)]
    fn load(v: &[f32; 8]) -> Self {
        F32x8::new(*v)
    }

    #[inline(always)]
    fn gather4(mut v: impl FnMut(usize) -> Vec4) -> [Self; 4] {
        // Lane l's vector in the low half of row l, lane l + 4's in the high half: then one
        // 4 × 4 transpose in each half at once.
        let (v0, v1, v2, v3, v4, v5, v6, v7) = (v(0), v(1), v(2), v(3), v(4), v(5), v(6), v(7));
        F32x8::transpose_halves([
            F32x8::halves(v0, v4),
            F32x8::halves(v1, v5),
            F32x8::halves(v2, v6),
            F32x8::halves(v3, v7),
        ])
    }

    #[inline(always)]
    fn scatter4(v: [Self; 4]) -> [Vec4; 8] {
        // Row l: lane l's vector in the low half, lane l + 4's in the high half.
        let [r0, r1, r2, r3] = F32x8::transpose_halves(v);
        let ((l0, l4), (l1, l5), (l2, l6), (l3, l7)) = (r0.split(), r1.split(), r2.split(), r3.split());
        [l0, l1, l2, l3, l4, l5, l6, l7]
    }

    #[inline(always)]
    fn to_array8(self) -> [f32; 8] {
        self.lanes()
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: see the module's documentation.
        F32x8(unsafe { _mm256_sqrt_ps(self.0) })
    }

    #[inline(always)]
    fn select_negative(self, if_negative: Self, otherwise: Self) -> Self {
        // SAFETY: see the module's documentation.
        F32x8(unsafe {
            let mask = _mm256_cmp_ps::<_CMP_LT_OQ>(self.0, _mm256_setzero_ps());
            _mm256_blendv_ps(otherwise.0, if_negative.0, mask)
        })
    }

    #[inline(always)]
    fn select_zero(self, if_zero: Self, otherwise: Self) -> Self {
        // SAFETY: see the module's documentation.
        F32x8(unsafe {
            let mask = _mm256_cmp_ps::<_CMP_EQ_OQ>(self.0, _mm256_setzero_ps());
            _mm256_blendv_ps(otherwise.0, if_zero.0, mask)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each operation on eight lanes gives the bits of the same operation on four.
    #[test]
    fn eight_lanes_compute_the_bits_of_four() {
        let values: Vec<f32> = (0..64).map(|k| ((k as f32) * 0.731).sin() * 3.0 - 0.5).collect();
        let (eight, four) = dispatch(
            (),
            |()| {
                let a = F32x8::load(values[..8].try_into().unwrap());
                let b = F32x8::load(values[8..16].try_into().unwrap());
                let q = F32x8::gather4(|l| Vec4::from_slice(&values[16 + 4 * l..]));
                let mut m = a * b - a / b + (-a);
                m += b;
                m -= a;
                m *= b;
                let sel = [a.select_negative(a, b), a.select_zero(a, b), m, (a * a).sqrt()];
                let out: Vec<[f32; 8]> = sel.iter().map(|v| v.to_array8()).collect();
                let scattered = F32x8::scatter4(q);
                (Some((out, scattered, F32x8::widen(Vec4::splat(2.5)).to_array8())), None::<()>)
            },
            |()| (None, Some(())),
        );
        let Some((out, scattered, widened)) = eight else {
            assert!(four.is_some());
            eprintln!("no AVX on this processor: only the four-lane passes run");
            return;
        };
        assert_eq!(widened, [2.5; 8]);
        for half in 0..2 {
            let a = Vec4::from_slice(&values[4 * half..]);
            let b = Vec4::from_slice(&values[8 + 4 * half..]);
            let mut m = a * b - a / b + (-a);
            m += b;
            m -= a;
            m *= b;
            let want = [a.select_negative(a, b), a.select_zero(a, b), m, (a * a).sqrt()];
            for (o, w) in out.iter().zip(want) {
                assert_eq!(
                    o[4 * half..4 * half + 4].iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    w.to_array().iter().map(|x| x.to_bits()).collect::<Vec<_>>()
                );
            }
        }
        for (l, v) in scattered.iter().enumerate() {
            assert_eq!(*v, Vec4::from_slice(&values[16 + 4 * l..]));
        }
    }
}
