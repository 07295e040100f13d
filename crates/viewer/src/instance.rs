//! Per-instance data: one model transform and where its deformation data lies, per drawn copy.
//!
//! Objects that share a model share its GPU buffers; every copy is one [`InstanceRaw`] in a
//! single instance buffer, and each `(model, primitive)` pair is one instanced draw over a
//! contiguous [`Batch`] of that buffer.

use bytemuck::{Pod, Zeroable};
use glam::Mat4;

/// What the vertex shader reads per instance (80 bytes). The shader derives the normal
/// matrix from the model matrix ([`normal_matrix`] is the same on the CPU).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct InstanceRaw {
    /// Model matrix, columns.
    pub model: [[f32; 4]; 4],
    /// Deformation: `[first joint matrix + 1 (0: not skinned), first morph delta, first
    /// morph weight, morph target count (0: none)]`, indices into the frame's joint and
    /// weight buffers and the renderer's delta buffer.
    pub deform: [u32; 4],
}

/// The normal matrix mesh.wgsl derives from a model matrix: the cofactor matrix of the upper
/// 3×3, `[c1×c2, c2×c0, c0×c1]`, which is `det · (M⁻¹)ᵀ`, times the sign of the determinant
/// (the shader normalizes, so only the direction matters, and mirroring transforms keep outward
/// normals outward). Three cross products instead of an inverse.
#[must_use]
pub fn normal_matrix(model: &Mat4) -> glam::Mat3 {
    let (c0, c1, c2) = (model.x_axis.truncate(), model.y_axis.truncate(), model.z_axis.truncate());
    let (n0, n1, n2) = (c1.cross(c2), c2.cross(c0), c0.cross(c1));
    let sign = if c0.dot(n0) < 0.0 { -1.0 } else { 1.0 };
    glam::Mat3::from_cols(n0 * sign, n1 * sign, n2 * sign)
}

impl InstanceRaw {
    /// The instance of a world matrix.
    #[inline]
    pub fn new(model: Mat4) -> InstanceRaw {
        InstanceRaw { model: model.to_cols_array_2d(), deform: [0; 4] }
    }

    /// The same, deformed: skinned with the joint matrices from `joints` (index of the first in
    /// the frame's joint buffer), morphed by `targets` weights from `weights` applied to the
    /// deltas from `deltas`.
    #[inline]
    pub fn deformed(model: Mat4, joints: Option<u32>, morph: Option<Morph>) -> InstanceRaw {
        let mut raw = InstanceRaw::new(model);
        raw.deform[0] = joints.map_or(0, |j| j + 1);
        if let Some(m) = morph {
            raw.deform[1..].copy_from_slice(&[m.deltas, m.weights, m.targets]);
        }
        raw
    }
}

/// Where an instance's morph data lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Morph {
    /// First delta of the primitive in the renderer's delta buffer.
    pub deltas: u32,
    /// First weight in the frame's weight buffer.
    pub weights: u32,
    /// Number of targets.
    pub targets: u32,
}

/// A run of instances drawn with one primitive of one model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Batch {
    /// Index of the model in the renderer's model list.
    pub model: usize,
    /// Primitive index within the model.
    pub primitive: usize,
    /// First instance in the instance buffer.
    pub start: u32,
    /// Number of instances.
    pub count: u32,
    /// Whether the instances' transforms mirror (a negative determinant): their front faces
    /// wind clockwise on screen, as glTF 2.0 §3.7.4 says.
    pub mirrored: bool,
}

/// Whether `m` mirrors: its upper 3×3 has a negative determinant.
#[must_use]
pub fn mirrors(m: &Mat4) -> bool {
    glam::Mat3::from_mat4(*m).determinant() < 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Mat3, Quat, Vec3};

    #[test]
    fn normal_matrix_keeps_normals_perpendicular() {
        let m = Mat4::from_scale_rotation_translation(
            Vec3::new(1.0, 3.0, 0.5),
            Quat::from_rotation_z(0.4),
            Vec3::ONE,
        );
        let n = normal_matrix(&m);
        // A surface tangent t and normal nrm stay perpendicular after transforming.
        let (t, nrm) = (Vec3::new(1.0, 1.0, 0.0), Vec3::new(1.0, -1.0, 0.0));
        let t2 = Mat3::from_mat4(m) * t;
        let n2 = n * nrm;
        assert!(t2.dot(n2).abs() < 1e-5);
        // Same direction as the inverse transpose.
        let want = Mat3::from_mat4(m).inverse().transpose() * nrm;
        assert!(n2.normalize().dot(want.normalize()) > 1.0 - 1e-5);
        // A mirror keeps outward normals outward.
        let mirror = normal_matrix(&Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        assert_eq!(mirror.x_axis.x, -1.0);
        assert_eq!(std::mem::size_of::<InstanceRaw>(), 80);
    }
}
