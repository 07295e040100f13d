//! `f32` arithmetic written once for four or more SIMD lanes.
//!
//! Batch kernels that work on many values side by side (four characters' rotations, say) are
//! written against [`F32Lanes`]: glam's [`Vec4`] gives four lanes in an SSE register on the
//! default x86-64 target; a wider type (eight lanes in an AVX register, chosen at run time by
//! the caller) implements the same trait. Every operation is the IEEE one, lane by lane and in
//! the order written, so a lane computes exactly the bits whatever the width: a kernel may pick
//! the width at run time and its results do not depend on the machine.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use glam::{Mat4, Vec4};

/// Several `f32` lanes (a multiple of four).
///
/// The four-component helpers ([`gather4`](Self::gather4), [`scatter4`](Self::scatter4),
/// [`widen`](Self::widen)) move between lanes and glam's `Vec4`s: lane `l` of result `j` is
/// component `j` of the `l`-th vector.
pub trait F32Lanes:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// How many lanes.
    const LANES: usize;
    /// One `Vec4` per lane, in lane order (`[Vec4; LANES]`).
    type Vec4s: Copy + AsRef<[Vec4]>;
    /// Every lane `x`.
    fn splat(x: f32) -> Self;
    /// Every lane `v`'s first component, where `v` holds one value four times (a splatted
    /// `Vec4`, as prepared tables keep them): no shuffle needed.
    fn widen(v: Vec4) -> Self;
    /// Lane `l` is `f(l)`.
    fn from_fn(f: impl FnMut(usize) -> f32) -> Self;
    /// Lane `l` is `v[l]` (the lanes beyond [`Self::LANES`] ignored).
    fn load(v: &[f32; 8]) -> Self;
    /// The components of `v(0) … v(LANES − 1)`, transposed: result `j`'s lane `l` is
    /// component `j` of `v(l)`.
    fn gather4(v: impl FnMut(usize) -> Vec4) -> [Self; 4];
    /// The inverse of [`Self::gather4`]: lane `l`'s four components as one `Vec4`.
    fn scatter4(v: [Self; 4]) -> Self::Vec4s;
    /// The lanes in order, then zeros up to eight.
    fn to_array8(self) -> [f32; 8];
    /// Square root.
    fn sqrt(self) -> Self;
    /// `if_negative` where `self < 0`, `otherwise` elsewhere (NaN counts as not negative).
    fn select_negative(self, if_negative: Self, otherwise: Self) -> Self;
    /// `if_zero` where `self == 0`, `otherwise` elsewhere.
    fn select_zero(self, if_zero: Self, otherwise: Self) -> Self;
}

impl F32Lanes for Vec4 {
    const LANES: usize = 4;
    type Vec4s = [Vec4; 4];

    #[inline(always)]
    fn splat(x: f32) -> Self {
        Vec4::splat(x)
    }

    #[inline(always)]
    fn widen(v: Vec4) -> Self {
        v
    }

    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f32) -> Self {
        Vec4::new(f(0), f(1), f(2), f(3))
    }

    #[inline(always)]
    fn load(v: &[f32; 8]) -> Self {
        Vec4::from_slice(v)
    }

    #[inline(always)]
    fn gather4(mut v: impl FnMut(usize) -> Vec4) -> [Self; 4] {
        transpose4([v(0), v(1), v(2), v(3)])
    }

    #[inline(always)]
    fn scatter4(v: [Self; 4]) -> [Vec4; 4] {
        transpose4(v)
    }

    #[inline(always)]
    fn to_array8(self) -> [f32; 8] {
        let [a, b, c, d] = self.to_array();
        [a, b, c, d, 0.0, 0.0, 0.0, 0.0]
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        Vec4::sqrt(self)
    }

    #[inline(always)]
    fn select_negative(self, if_negative: Self, otherwise: Self) -> Self {
        Vec4::select(self.cmplt(Vec4::ZERO), if_negative, otherwise)
    }

    #[inline(always)]
    fn select_zero(self, if_zero: Self, otherwise: Self) -> Self {
        Vec4::select(self.cmpeq(Vec4::ZERO), if_zero, otherwise)
    }
}

/// Four vectors side by side, transposed: `[x0 x1 x2 x3], [y0 …], [z0 …], [w0 …]` (its own
/// inverse).
#[inline(always)]
#[must_use]
pub fn transpose4(v: [Vec4; 4]) -> [Vec4; 4] {
    let m = Mat4::from_cols(v[0], v[1], v[2], v[3]).transpose();
    [m.x_axis, m.y_axis, m.z_axis, m.w_axis]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_lanes_gather_scatter_and_select_lane_by_lane() {
        let v = |l: usize| Vec4::new(l as f32, 10.0 + l as f32, 20.0 + l as f32, 30.0 + l as f32);
        let g = Vec4::gather4(v);
        assert_eq!(g[2], Vec4::new(20.0, 21.0, 22.0, 23.0));
        let back = Vec4::scatter4(g);
        for (l, b) in back.iter().enumerate() {
            assert_eq!(*b, v(l));
        }
        let c = Vec4::new(-1.0, 0.0, f32::NAN, 2.0);
        assert_eq!(c.select_negative(Vec4::ONE, Vec4::ZERO), Vec4::new(1.0, 0.0, 0.0, 0.0));
        assert_eq!(c.select_zero(Vec4::ONE, Vec4::ZERO), Vec4::new(0.0, 1.0, 0.0, 0.0));
        assert_eq!(
            <Vec4 as F32Lanes>::load(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]),
            Vec4::new(1.0, 2.0, 3.0, 4.0)
        );
        assert_eq!(Vec4::new(1.0, 2.0, 3.0, 4.0).to_array8(), [1.0, 2.0, 3.0, 4.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(<Vec4 as F32Lanes>::from_fn(|l| l as f32), Vec4::new(0.0, 1.0, 2.0, 3.0));
        assert_eq!(<Vec4 as F32Lanes>::widen(Vec4::splat(3.0)), Vec4::splat(3.0));
    }
}
