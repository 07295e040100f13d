//! World and skinning matrices of several characters at once (four or eight), one character
//! per SIMD lane of an [`F32Lanes`] type.
//!
//! Structure of arrays, as ozz-animation's local-to-model job keeps its SoA transforms: every
//! entry of a matrix is one lane vector holding that entry for each character, so a TRS → matrix
//! conversion and a matrix product are straight multiply-adds, with no shuffles inside them
//! (the array-of-structures form spends most of its time moving quaternion components between
//! lanes). The characters' poses are transposed into lanes once per node and their matrices
//! transposed back once per output.
//!
//! With a node's local rotation `q = (x, y, z, w)`, scale `s` and translation `t`, its local
//! matrix is `R(q) · diag(s)` with `t` as the last column, where
//!
//! ```text
//!        ⎡ 1 − 2(y² + z²)   2(xy − wz)       2(xz + wy)     ⎤
//! R(q) = ⎢ 2(xy + wz)       1 − 2(x² + z²)   2(yz − wx)     ⎥
//!        ⎣ 2(xz − wy)       2(yz + wx)       1 − 2(x² + y²) ⎦
//! ```
//!
//! (glTF 2.0 §3.5.3; the quaternion is unit, so no normalization is needed). A node's world
//! matrix is its parent's times its local one (both affine: the last row `0 0 0 1` is implied
//! and never computed), and a joint's skinning matrix is `W(j) · B` with the inverse bind
//! matrix `B`, affine too (glTF requires it; the loader checks it), stored as its top three
//! rows ([`JointMatrix`](crate::joint_matrix::JointMatrix)).

use glam::{Mat4, Quat, Vec3, Vec4};
use kinema_curve::f32_lanes::F32Lanes;
use kinema_curve::rotation::nlerp_lanes;

use crate::clip::NodePose;

/// Several affine transforms (four, eight: one per lane of `L`) entry by entry: `rows[r][c]`
/// is row `r`, column `c` (column 3 the translation) of each lane's matrix; the last row
/// `0 0 0 1` is implied.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AffineLanes<L = Vec4> {
    rows: [[L; 4]; 3],
}

impl<L: F32Lanes> AffineLanes<L> {
    /// Identities.
    #[inline(always)]
    pub(crate) fn identity() -> AffineLanes<L> {
        let (one, zero) = (L::splat(1.0), L::splat(0.0));
        AffineLanes { rows: [[one, zero, zero, zero], [zero, one, zero, zero], [zero, zero, one, zero]] }
    }

    /// The local matrices `T · R(q) · S` of the poses in lanes; with `UNIT_SCALE` the scale
    /// is known to be 1 and not read (`T · R(q)`).
    #[inline(always)]
    pub(crate) fn from_trs<const UNIT_SCALE: bool>(p: &TrsLanes<L>) -> AffineLanes<L> {
        let [x, y, z, w] = p.rotation;
        let (x2, y2, z2) = (x + x, y + y, z + z);
        let (xx, xy, xz) = (x * x2, x * y2, x * z2);
        let (yy, yz, zz) = (y * y2, y * z2, z * z2);
        let (wx, wy, wz) = (w * x2, w * y2, w * z2);
        let t = p.translation;
        let one = L::splat(1.0);
        let mut rows = [
            [one - (yy + zz), xy - wz, xz + wy, t[0]],
            [xy + wz, one - (xx + zz), yz - wx, t[1]],
            [xz - wy, yz + wx, one - (xx + yy), t[2]],
        ];
        if !UNIT_SCALE {
            // Column c of R(q) times the scale's c-th component.
            for row in &mut rows {
                for (e, &s) in row.iter_mut().zip(&p.scale) {
                    *e *= s;
                }
            }
        }
        AffineLanes { rows }
    }

    /// `self · m`, lane by lane.
    #[inline(always)]
    pub(crate) fn mul(&self, m: &AffineLanes<L>) -> AffineLanes<L> {
        let (p, m) = (&self.rows, &m.rows);
        // Loops rather than closures over arrays, here and below: inside the AVX pass nothing
        // may stay a call.
        let mut rows = [[L::splat(0.0); 4]; 3];
        for (out, p) in rows.iter_mut().zip(p) {
            for c in 0..4 {
                out[c] = p[0] * m[0][c] + p[1] * m[1][c] + p[2] * m[2][c];
            }
            out[3] += p[3];
        }
        AffineLanes { rows }
    }

    /// `self · b` for one affine matrix `b` shared by the lanes (prepared once: [`LaneBind`]),
    /// lane by lane: row `r` of lane `l`'s product is `[r].as_ref()[l]`.
    #[inline(always)]
    pub(crate) fn mul_bind(&self, b: &LaneBind) -> [L::Vec4s; 3] {
        [self.bind_row(b, 0), self.bind_row(b, 1), self.bind_row(b, 2)]
    }

    /// Row `r` of [`Self::mul_bind`] alone: lane `l`'s is `.as_ref()[l]` (a row at a time, the
    /// four products and their transpose fit in registers).
    #[inline(always)]
    pub(crate) fn bind_row(&self, b: &LaneBind, r: usize) -> L::Vec4s {
        let p = &self.rows[r];
        let mut out = [L::splat(0.0); 4];
        for (o, col) in out.iter_mut().zip(&b.cols) {
            *o = p[0] * L::load(&col[0]) + p[1] * L::load(&col[1]) + p[2] * L::load(&col[2]);
        }
        // `b`'s last row is `0 0 0 1`: only the translation column gains `p[3]`.
        out[3] += p[3];
        // Row r of every lane: the transpose of its four entries.
        L::scatter4(out)
    }

    /// `put(l, matrix)` for each of the first `lanes` lanes.
    #[inline(always)]
    pub(crate) fn store(&self, lanes: usize, mut put: impl FnMut(usize, Mat4)) {
        let rows = &self.rows;
        let (zero, one) = (L::splat(0.0), L::splat(1.0));
        // Column c of every lane: the transpose of (row 0, row 1, row 2, last row) at column c.
        let col = |c: usize, last: L| L::scatter4([rows[0][c], rows[1][c], rows[2][c], last]);
        let cols: [L::Vec4s; 4] = [col(0, zero), col(1, zero), col(2, zero), col(3, one)];
        for l in 0..lanes.min(L::LANES) {
            let col = |c: usize| cols[c].as_ref()[l];
            put(l, Mat4::from_cols(col(0), col(1), col(2), col(3)));
        }
    }
}

#[cfg(test)]
impl AffineLanes {
    /// The local matrices `T · R(q) · S` of four node poses (lane `l` from `poses[l]`).
    pub(crate) fn from_poses(poses: [&NodePose; 4]) -> AffineLanes {
        AffineLanes::from_trs::<false>(&TrsLanes::from_poses(poses))
    }
}

/// Node poses component by component, one per lane of `L`: `translation[0]` holds the lanes'
/// `x`s, and so on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TrsLanes<L = Vec4> {
    /// Translation `x, y, z`.
    pub(crate) translation: [L; 3],
    /// Rotation `x, y, z, w` (unit quaternions).
    pub(crate) rotation: [L; 4],
    /// Scale `x, y, z`.
    pub(crate) scale: [L; 3],
}

impl TrsLanes {
    /// One pose in every lane.
    pub(crate) fn splat(p: &NodePose) -> TrsLanes {
        TrsLanes {
            translation: p.translation.to_array().map(Vec4::splat),
            rotation: p.rotation.to_array().map(Vec4::splat),
            scale: p.scale.to_array().map(Vec4::splat),
        }
    }

    /// Lane `l` from `poses[l]`.
    #[cfg(test)]
    pub(crate) fn from_poses(poses: [&NodePose; 4]) -> TrsLanes {
        use kinema_curve::f32_lanes::transpose4;
        let t = transpose4(poses.map(|p| p.translation.extend(0.0)));
        let q = transpose4(poses.map(|p| p.rotation.into()));
        let s = transpose4(poses.map(|p| p.scale.extend(0.0)));
        TrsLanes { translation: [t[0], t[1], t[2]], rotation: q, scale: [s[0], s[1], s[2]] }
    }
}

impl<L: F32Lanes> TrsLanes<L> {
    /// Zero everywhere (a placeholder to write into).
    #[inline(always)]
    pub(crate) fn zero() -> TrsLanes<L> {
        let z = L::splat(0.0);
        TrsLanes { translation: [z; 3], rotation: [z; 4], scale: [z; 3] }
    }

    /// Each lane's translation, rotation and scale (three transposes), in lane order.
    #[inline(always)]
    pub(crate) fn lanes(&self) -> impl Iterator<Item = (Vec3, Quat, Vec3)> {
        let zero = L::splat(0.0);
        let xyz = |v: &[L; 3]| L::scatter4([v[0], v[1], v[2], zero]);
        let (t, q, s) = (xyz(&self.translation), L::scatter4(self.rotation), xyz(&self.scale));
        (0..L::LANES).map(move |l| {
            (t.as_ref()[l].truncate(), Quat::from_vec4(q.as_ref()[l]), s.as_ref()[l].truncate())
        })
    }

    /// `self ← mix(self, other, w)` lane by lane: translations and scales lerped, rotations
    /// nlerped on the shorter arc ([`nlerp_lanes`]).
    #[inline(always)]
    pub(crate) fn mix(&mut self, other: &TrsLanes<L>, w: L) {
        for (a, b) in self.translation.iter_mut().zip(&other.translation) {
            *a += (*b - *a) * w;
        }
        for (a, b) in self.scale.iter_mut().zip(&other.scale) {
            *a += (*b - *a) * w;
        }
        self.rotation = nlerp_lanes(&self.rotation, &other.rotation, w);
    }
}

/// An affine matrix `B` shared by every lane, its entries splatted across eight lanes once (not
/// once per product; the AVX pass reads them as memory operands, the four-lane pass the first
/// four): `cols[c][r]` is entry `(r, c)`, `r < 3` (the last row `0 0 0 1` implied).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LaneBind {
    cols: [[[f32; 8]; 3]; 4],
}

impl LaneBind {
    /// `b` prepared for [`AffineLanes::mul_bind`] (its last row taken as `0 0 0 1`).
    pub(crate) fn new(b: &Mat4) -> LaneBind {
        LaneBind { cols: b.to_cols_array_2d().map(|col| [col[0], col[1], col[2]].map(|x| [x; 8])) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::joint_matrix::JointMatrix;
    use glam::{Affine3A, Quat, Vec3};

    fn pose(k: f32) -> NodePose {
        NodePose {
            translation: Vec3::new(k, 2.0 - k, 0.5 * k),
            rotation: Quat::from_axis_angle(Vec3::new(1.0, k, -0.5).normalize(), 0.3 + k),
            scale: Vec3::new(1.0 + 0.1 * k, 0.7, 1.3 - 0.2 * k),
            weights: Vec::new(),
        }
    }

    fn near(a: &Mat4, b: &Mat4) -> bool {
        a.abs_diff_eq(*b, 1e-5)
    }

    #[test]
    fn lanes_match_the_affine_products_of_each_pose() {
        let poses: Vec<NodePose> = (0..8).map(|k| pose(k as f32 * 0.37)).collect();
        let trs = |p: &NodePose| {
            Mat4::from(Affine3A::from_scale_rotation_translation(p.scale, p.rotation, p.translation))
        };
        let a = AffineLanes::from_poses([&poses[0], &poses[1], &poses[2], &poses[3]]);
        let b = AffineLanes::from_poses([&poses[4], &poses[5], &poses[6], &poses[7]]);
        let bind = Mat4::from_cols_array(&[
            0.9, 0.1, 0.0, 0.0, -0.1, 0.9, 0.2, 0.0, 0.0, -0.2, 1.1, 0.0, 0.3, -0.4, 0.5, 1.0,
        ]);
        let mut out = [Mat4::ZERO; 4];
        a.mul(&b).store(4, |l, m| out[l] = m);
        for l in 0..4 {
            assert!(near(&out[l], &(trs(&poses[l]) * trs(&poses[l + 4]))), "lane {l}: {}", out[l]);
        }
        let skinned = a.mul_bind(&LaneBind::new(&bind));
        for l in 0..4 {
            let m = JointMatrix { rows: skinned.map(|r| r[l]) }.to_mat4();
            assert!(near(&m, &(trs(&poses[l]) * bind)), "lane {l}: {m}");
        }
        let mut one = Mat4::ZERO;
        AffineLanes::<Vec4>::identity().store(1, |_, m| one = m);
        assert_eq!(one, Mat4::IDENTITY);
    }
}
