//! A joint's skinning matrix in the form runtimes upload: the affine `3 × 4`, row by row.
//!
//! A skinning matrix `W(j) · B` (the joint's world matrix times its inverse bind matrix) is
//! affine: glTF requires the last row of every inverse bind matrix to be `0 0 0 1` (the Khronos
//! validator's `ACCESSOR_INVALID_IBM`), and world matrices of TRS nodes have it. So it is kept
//! as its top three rows, 48 bytes where a `Mat4` takes 64: a quarter less to write per frame
//! and to upload. In WGSL the same bytes are a `mat3x4<f32>` whose columns are these rows, and
//! `vec4(p, 1.0) * m` transforms a point.

use glam::{Mat4, Vec3, Vec4};

/// The top three rows of an affine `4 × 4` matrix (the last row `0 0 0 1` implied):
/// `rows[r]` is row `r`, its `w` the translation's component `r`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct JointMatrix {
    /// Rows 0, 1, 2.
    pub rows: [Vec4; 3],
}

impl Default for JointMatrix {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl JointMatrix {
    /// The identity.
    pub const IDENTITY: JointMatrix = JointMatrix { rows: [Vec4::X, Vec4::Y, Vec4::Z] };

    /// The top three rows of `m` (its last row is taken as `0 0 0 1`).
    #[must_use]
    pub fn from_mat4(m: &Mat4) -> JointMatrix {
        JointMatrix { rows: [m.row(0), m.row(1), m.row(2)] }
    }

    /// The full `4 × 4` matrix.
    #[must_use]
    pub fn to_mat4(&self) -> Mat4 {
        Mat4::from_cols(self.rows[0], self.rows[1], self.rows[2], Vec4::W).transpose()
    }

    /// `M · (p, 1)`.
    #[must_use]
    pub fn transform_point3(&self, p: Vec3) -> Vec3 {
        let p = p.extend(1.0);
        Vec3::new(self.rows[0].dot(p), self.rows[1].dot(p), self.rows[2].dot(p))
    }

    /// `M · (v, 0)`.
    #[must_use]
    pub fn transform_vector3(&self, v: Vec3) -> Vec3 {
        let v = v.extend(0.0);
        Vec3::new(self.rows[0].dot(v), self.rows[1].dot(v), self.rows[2].dot(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Affine3A, Quat};

    #[test]
    fn rows_round_trip_and_transform_as_the_matrix_does() {
        let m = Mat4::from(Affine3A::from_scale_rotation_translation(
            Vec3::new(1.5, 0.5, 2.0),
            Quat::from_axis_angle(Vec3::new(1.0, 2.0, -0.5).normalize(), 0.8),
            Vec3::new(-3.0, 4.0, 0.25),
        ));
        let j = JointMatrix::from_mat4(&m);
        assert_eq!(j.to_mat4(), m);
        let p = Vec3::new(0.3, -1.2, 2.5);
        assert!(j.transform_point3(p).abs_diff_eq(m.transform_point3(p), 1e-6));
        assert!(j.transform_vector3(p).abs_diff_eq(m.transform_vector3(p), 1e-6));
        assert_eq!(JointMatrix::IDENTITY.to_mat4(), Mat4::IDENTITY);
        // The GPU reads 48 bytes a matrix.
        assert_eq!(std::mem::size_of::<JointMatrix>(), 48);
    }
}
