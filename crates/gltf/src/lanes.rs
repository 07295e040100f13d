//! World and skinning matrices of four characters at once, one character per SIMD lane.
//!
//! Structure of arrays, as ozz-animation's local-to-model job keeps its SoA transforms: every
//! entry of a matrix is one `Vec4` holding that entry for four characters, so a TRS → matrix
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
//! rows ([`JointMatrix`]).

use glam::{Mat4, Quat, Vec3, Vec4};
use kinema_curve::rotation::nlerp_f32x4;

use crate::clip::NodePose;
use crate::joint_matrix::JointMatrix;

/// Four affine transforms entry by entry: `rows[r][c]` is row `r`, column `c` (column 3 the
/// translation) of each lane's matrix; the last row `0 0 0 1` is implied.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Affine4 {
    rows: [[Vec4; 4]; 3],
}

impl Affine4 {
    /// Four identities.
    pub(crate) const IDENTITY: Affine4 = Affine4 {
        rows: [
            [Vec4::ONE, Vec4::ZERO, Vec4::ZERO, Vec4::ZERO],
            [Vec4::ZERO, Vec4::ONE, Vec4::ZERO, Vec4::ZERO],
            [Vec4::ZERO, Vec4::ZERO, Vec4::ONE, Vec4::ZERO],
        ],
    };

    /// The local matrices `T · R(q) · S` of four node poses (lane `l` from `poses[l]`).
    #[cfg(test)]
    pub(crate) fn from_poses(poses: [&NodePose; 4]) -> Affine4 {
        Affine4::from_trs::<false>(&TrsLanes::from_poses(poses))
    }

    /// The local matrices `T · R(q) · S` of four poses in lanes; with `UNIT_SCALE` the scale
    /// is known to be 1 and not read (`T · R(q)`).
    #[inline]
    pub(crate) fn from_trs<const UNIT_SCALE: bool>(p: &TrsLanes) -> Affine4 {
        let [x, y, z, w] = p.rotation;
        let (x2, y2, z2) = (x + x, y + y, z + z);
        let (xx, xy, xz) = (x * x2, x * y2, x * z2);
        let (yy, yz, zz) = (y * y2, y * z2, z * z2);
        let (wx, wy, wz) = (w * x2, w * y2, w * z2);
        let t = p.translation;
        let one = Vec4::ONE;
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
        Affine4 { rows }
    }

    /// `self · m`, lane by lane.
    #[inline]
    pub(crate) fn mul(&self, m: &Affine4) -> Affine4 {
        let (p, m) = (&self.rows, &m.rows);
        let mut rows = [[Vec4::ZERO; 4]; 3];
        for (out, p) in rows.iter_mut().zip(p) {
            for c in 0..4 {
                out[c] = p[0] * m[0][c] + p[1] * m[1][c] + p[2] * m[2][c];
            }
            out[3] += p[3];
        }
        Affine4 { rows }
    }

    /// `self · b` for one affine matrix `b` shared by the lanes (prepared once: [`LaneBind`]),
    /// lane by lane.
    #[inline]
    pub(crate) fn mul_bind(&self, b: &LaneBind) -> [JointMatrix; 4] {
        let mut rows = [[Vec4::ZERO; 4]; 3];
        for (out, p) in rows.iter_mut().zip(&self.rows) {
            for (o, col) in out.iter_mut().zip(&b.cols) {
                *o = p[0] * col[0] + p[1] * col[1] + p[2] * col[2];
            }
            // `b`'s last row is `0 0 0 1`: only the translation column gains `p[3]`.
            out[3] += p[3];
        }
        // Row r of every lane: the transpose of row r's four entries.
        let [r0, r1, r2] = rows.map(in_lanes);
        [0, 1, 2, 3].map(|l| JointMatrix { rows: [r0[l], r1[l], r2[l]] })
    }

    /// `put(l, matrix)` for each of the first `lanes` lanes.
    #[inline]
    pub(crate) fn store(&self, lanes: usize, mut put: impl FnMut(usize, Mat4)) {
        let (rows, last) = (&self.rows, [Vec4::ZERO, Vec4::ZERO, Vec4::ZERO, Vec4::ONE]);
        // Column c of every lane: the transpose of (row 0, row 1, row 2, last row) at column c.
        let cols: [Mat4; 4] =
            std::array::from_fn(|c| Mat4::from_cols(rows[0][c], rows[1][c], rows[2][c], last[c]).transpose());
        for l in 0..lanes.min(4) {
            put(l, Mat4::from_cols(cols[0].col(l), cols[1].col(l), cols[2].col(l), cols[3].col(l)));
        }
    }
}

/// Four node poses component by component: `translation[0]` holds the four `x`s, and so on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TrsLanes {
    /// Translation `x, y, z`.
    pub(crate) translation: [Vec4; 3],
    /// Rotation `x, y, z, w` (unit quaternions).
    pub(crate) rotation: [Vec4; 4],
    /// Scale `x, y, z`.
    pub(crate) scale: [Vec4; 3],
}

impl TrsLanes {
    /// Zero everywhere (a placeholder to write into).
    pub(crate) const ZERO: TrsLanes =
        TrsLanes { translation: [Vec4::ZERO; 3], rotation: [Vec4::ZERO; 4], scale: [Vec4::ZERO; 3] };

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
        let t = in_lanes(poses.map(|p| p.translation.extend(0.0)));
        let q = in_lanes(poses.map(|p| p.rotation.into()));
        let s = in_lanes(poses.map(|p| p.scale.extend(0.0)));
        TrsLanes { translation: [t[0], t[1], t[2]], rotation: q, scale: [s[0], s[1], s[2]] }
    }

    /// Each lane's translation, rotation and scale (three transposes).
    #[inline]
    pub(crate) fn lanes(&self) -> [(Vec3, Quat, Vec3); 4] {
        let xyz = |v: &[Vec4; 3]| in_lanes([v[0], v[1], v[2], Vec4::ZERO]);
        let (t, q, s) = (xyz(&self.translation), in_lanes(self.rotation), xyz(&self.scale));
        [0, 1, 2, 3].map(|l| (t[l].truncate(), Quat::from_vec4(q[l]), s[l].truncate()))
    }

    /// `self ← mix(self, other, w)` lane by lane: translations and scales lerped, rotations
    /// nlerped on the shorter arc ([`nlerp_f32x4`]).
    #[inline]
    pub(crate) fn mix(&mut self, other: &TrsLanes, w: Vec4) {
        for (a, b) in self.translation.iter_mut().zip(&other.translation) {
            *a += (*b - *a) * w;
        }
        for (a, b) in self.scale.iter_mut().zip(&other.scale) {
            *a += (*b - *a) * w;
        }
        self.rotation = nlerp_f32x4(&self.rotation, &other.rotation, w);
    }
}

/// Four vectors side by side, transposed: `[x0 x1 x2 x3], [y0 …], [z0 …], [w0 …]`.
#[inline]
pub(crate) fn in_lanes(v: [Vec4; 4]) -> [Vec4; 4] {
    let m = Mat4::from_cols(v[0], v[1], v[2], v[3]).transpose();
    [m.x_axis, m.y_axis, m.z_axis, m.w_axis]
}

/// An affine matrix `B` shared by every lane, its entries splatted across the lanes once (not
/// once per product): `cols[c][r]` is entry `(r, c)`, `r < 3` (the last row `0 0 0 1` implied).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LaneBind {
    cols: [[Vec4; 3]; 4],
}

impl LaneBind {
    /// `b` prepared for [`Affine4::mul_bind`] (its last row taken as `0 0 0 1`).
    pub(crate) fn new(b: &Mat4) -> LaneBind {
        LaneBind { cols: b.to_cols_array_2d().map(|col| [col[0], col[1], col[2]].map(Vec4::splat)) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
        let a = Affine4::from_poses([&poses[0], &poses[1], &poses[2], &poses[3]]);
        let b = Affine4::from_poses([&poses[4], &poses[5], &poses[6], &poses[7]]);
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
            let m = skinned[l].to_mat4();
            assert!(near(&m, &(trs(&poses[l]) * bind)), "lane {l}: {m}");
        }
        let mut one = Mat4::ZERO;
        Affine4::IDENTITY.store(1, |_, m| one = m);
        assert_eq!(one, Mat4::IDENTITY);
    }
}
