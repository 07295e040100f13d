//! Skeletons: a file's node hierarchy and skins in a compact runtime form, from node-local
//! poses to model-space matrices and skinning matrices, as glTF 2.0 §3.7.3 defines them.
//!
//! For skin `s` with joints `j_0..j_{k-1}` and inverse bind matrices `B_0..B_{k-1}`, joint
//! `i`'s skinning matrix is `M_i = W(j_i) · B_i`, where `W` is a node's world matrix (its
//! parents' local matrices composed root first). A skinned vertex is
//! `v' = Σ_i w_i M_{J_i} v` over its JOINTS_n/WEIGHTS_n pairs, in world space: the
//! transform of the skinned mesh's own node does not apply (the specification says to ignore
//! it), so a mesh skinned under a moved parent is placed by its joints alone.
//!
//! Validated when built, never failing after: joint indices name nodes of the file, each
//! skin's inverse bind matrices are finite `MAT4` floats, at least one a joint (identity when
//! the accessor is absent), a skin has at most [`MAX_JOINTS`] joints, and the hierarchy has
//! no cycle and no node with two parents. Defined behaviours for the rest of what a file can
//! hold: joints outside the displayed scene still get their world matrices from the hierarchy;
//! a skin on a node without a mesh is recorded ([`Skeleton::node_skin`]) and skins nothing; a
//! vertex whose weights sum to zero keeps its bind position ([`skin_point`], and the viewer's
//! shader alike); JOINTS/WEIGHTS that are not VEC4, or whose count differs from POSITION's, or
//! that name a joint beyond the skin with a non-zero weight, are located errors
//! ([`read_influences`]).

use glam::{Affine3A, Mat4, Vec3, Vec4};

use crate::clip::NodePose;
use crate::error::GltfError;
use crate::joint_matrix::JointMatrix;
use crate::load::GltfFile;

/// The most joints one skin may have (the viewer's joint buffer is sized from it).
pub const MAX_JOINTS: usize = 1024;

/// One skin: its joints (node indices) and their inverse bind matrices.
#[derive(Clone, Debug, PartialEq)]
pub struct Skin {
    /// The skin's name (`skin<INDEX>` when it has none).
    pub name: String,
    /// Joint node indices.
    pub joints: Vec<u32>,
    /// Inverse bind matrices, one a joint.
    pub inverse_bind: Vec<Mat4>,
    /// The skeleton root the file names, if any (informative: skinning does not need it).
    pub skeleton: Option<u32>,
}

/// A file's node hierarchy and skins.
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    /// Each node's parent, indexed like the file's nodes.
    pub parents: Vec<Option<u32>>,
    /// Every node, parents before children (roots in file order, then depth first).
    pub order: Vec<u32>,
    /// The skins, in file order.
    pub skins: Vec<Skin>,
    /// For each node, the skin its mesh is bound to.
    pub node_skin: Vec<Option<u32>>,
}

impl Skeleton {
    /// Reads and validates the hierarchy and skins of `g`.
    pub fn from_gltf(g: &GltfFile) -> Result<Skeleton, GltfError> {
        let file = g.file();
        let n = g.document().nodes().len();
        let mut parents: Vec<Option<u32>> = vec![None; n];
        for node in g.document().nodes() {
            for c in node.children() {
                if let Some(p) = parents[c.index()] {
                    return Err(GltfError::invalid(
                        file,
                        format!("nodes[{}].children", node.index()),
                        format!(
                            "nodes[{}] is already a child of nodes[{p}]: a node has one parent",
                            c.index()
                        ),
                    ));
                }
                parents[c.index()] = Some(node.index() as u32);
            }
        }
        // Parents first; a node never reached from a root is on a cycle.
        let mut children: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (i, p) in parents.iter().enumerate() {
            if let Some(p) = p {
                children[*p as usize].push(i as u32);
            }
        }
        let mut order = Vec::with_capacity(n);
        let mut stack: Vec<u32> = (0..n as u32).rev().filter(|&i| parents[i as usize].is_none()).collect();
        while let Some(i) = stack.pop() {
            order.push(i);
            stack.extend(children[i as usize].iter().rev());
        }
        if order.len() != n {
            let mut seen = vec![false; n];
            order.iter().for_each(|&i| seen[i as usize] = true);
            let first = seen.iter().position(|s| !s).unwrap_or(0);
            return Err(GltfError::invalid(
                file,
                format!("nodes[{first}]"),
                "is on a cycle of the node hierarchy (its own ancestor)",
            ));
        }
        let mut skins = Vec::new();
        for skin in g.document().skins() {
            let at = format!("skins[{}]", skin.index());
            let joints: Vec<u32> = skin.joints().map(|j| j.index() as u32).collect();
            if joints.is_empty() || joints.len() > MAX_JOINTS {
                return Err(GltfError::invalid(
                    file,
                    format!("{at}.joints"),
                    format!("has {} joints; 1 to {MAX_JOINTS} are supported", joints.len()),
                ));
            }
            let inverse_bind = match skin.inverse_bind_matrices() {
                None => vec![Mat4::IDENTITY; joints.len()],
                Some(acc) => {
                    let at = format!("{at}.inverseBindMatrices");
                    if acc.dimensions() != gltf::accessor::Dimensions::Mat4
                        || acc.data_type() != gltf::accessor::DataType::F32
                    {
                        return Err(GltfError::invalid(file, at, "must be an accessor of MAT4 floats"));
                    }
                    if acc.count() < joints.len() {
                        return Err(GltfError::invalid(
                            file,
                            at,
                            format!("has {} matrices for {} joints", acc.count(), joints.len()),
                        ));
                    }
                    let m: Vec<Mat4> = g
                        .read_floats(&acc)
                        .chunks_exact(16)
                        .take(joints.len())
                        .map(Mat4::from_cols_slice)
                        .collect();
                    if let Some(k) = m.iter().position(|m| !m.is_finite()) {
                        return Err(GltfError::invalid(file, at, format!("matrix {k} is not finite")));
                    }
                    // Skinning is affine (the validator's ACCESSOR_INVALID_IBM): a last row
                    // other than 0 0 0 1 would skin nothing sensible. Rounding noise passes
                    // (and is dropped: skinning matrices keep the top three rows).
                    if let Some(k) = m.iter().position(|m| !m.row(3).abs_diff_eq(Vec4::W, 1e-5)) {
                        return Err(GltfError::invalid(
                            file,
                            at,
                            format!("matrix {k} has the last row {}; glTF requires 0 0 0 1", m[k].row(3)),
                        ));
                    }
                    m
                }
            };
            skins.push(Skin {
                name: skin.name().map_or_else(|| format!("skin{}", skin.index()), str::to_string),
                joints,
                inverse_bind,
                skeleton: skin.skeleton().map(|s| s.index() as u32),
            });
        }
        let node_skin = g.document().nodes().map(|nd| nd.skin().map(|s| s.index() as u32)).collect();
        Ok(Skeleton { parents, order, skins, node_skin })
    }

    /// World matrices of every node given their local poses (`local[i]` for node `i`), into
    /// `world` (one per node). No allocation.
    ///
    /// # Panics
    /// If `local` or `world` is not one per node.
    pub fn world_matrices(&self, local: &[NodePose], world: &mut [Mat4]) {
        assert!(local.len() == self.parents.len() && world.len() == self.parents.len(), "one pose per node");
        for &i in &self.order {
            let i = i as usize;
            let p = &local[i];
            // TRS matrices are affine: composed as 3×4 (a quarter fewer products than 4×4).
            let m = Affine3A::from_scale_rotation_translation(p.scale, p.rotation, p.translation);
            world[i] = Mat4::from(match self.parents[i] {
                Some(parent) => Affine3A::from_mat4(world[parent as usize]) * m,
                None => m,
            });
        }
    }

    /// Skin `skin`'s skinning matrices `W(j_i) · B_i` from the nodes' world matrices, into
    /// `out` (one per joint). No allocation.
    ///
    /// # Panics
    /// If `out` is not one per joint of the skin.
    pub fn skinning_matrices(&self, skin: usize, world: &[Mat4], out: &mut [JointMatrix]) {
        let s = &self.skins[skin];
        assert_eq!(out.len(), s.joints.len(), "one matrix per joint");
        for ((o, &j), b) in out.iter_mut().zip(&s.joints).zip(&s.inverse_bind) {
            *o = JointMatrix::from_mat4(&(world[j as usize] * *b));
        }
    }
}

/// One vertex's joints and weights (all JOINTS_n/WEIGHTS_n sets), as the skinning reference
/// reads them.
#[derive(Clone, Debug, PartialEq)]
pub struct VertexInfluences {
    /// Joint indices (into the skin's joints), four per set.
    pub joints: Vec<[u32; 4]>,
    /// Weights, four per set, as stored.
    pub weights: Vec<[f32; 4]>,
}

/// The CPU skinning reference: `Σ w_i M_{J_i} v` with the weights renormalized to sum to
/// one (a vertex whose weights sum to zero keeps its bind position, transformed by nothing).
#[must_use]
pub fn skin_point(v: Vec3, influences: &VertexInfluences, matrices: &[JointMatrix]) -> Vec3 {
    let total: f32 = influences.weights.iter().flatten().sum();
    if total <= 0.0 || !total.is_finite() {
        return v;
    }
    let mut out = Vec3::ZERO;
    for (js, ws) in influences.joints.iter().zip(&influences.weights) {
        for (&j, &w) in js.iter().zip(ws) {
            if w != 0.0 {
                out += matrices[j as usize].transform_point3(v) * (w / total);
            }
        }
    }
    out
}

/// Reads the influences (every JOINTS_n/WEIGHTS_n pair) of primitive `prim`, one per vertex;
/// joints index the skin's joint list and are checked against `joint_count`.
pub fn read_influences(
    g: &GltfFile,
    mesh: usize,
    prim: &gltf::Primitive,
    joint_count: usize,
) -> Result<Vec<VertexInfluences>, GltfError> {
    let at = format!("meshes[{mesh}].primitives[{}]", prim.index());
    let n = prim.get(&gltf::Semantic::Positions).map_or(0, |a| a.count());
    let mut out = vec![VertexInfluences { joints: Vec::new(), weights: Vec::new() }; n];
    for set in 0.. {
        let (Some(j), Some(w)) =
            (prim.get(&gltf::Semantic::Joints(set)), prim.get(&gltf::Semantic::Weights(set)))
        else {
            break;
        };
        let vec4 = gltf::accessor::Dimensions::Vec4;
        if j.dimensions() != vec4 || w.dimensions() != vec4 {
            return Err(GltfError::invalid(
                g.file(),
                format!("{at}.attributes.JOINTS_{set}"),
                "JOINTS and WEIGHTS must be VEC4",
            ));
        }
        if j.count() != n || w.count() != n {
            return Err(GltfError::invalid(
                g.file(),
                format!("{at}.attributes.JOINTS_{set}"),
                "JOINTS/WEIGHTS counts differ from POSITION's",
            ));
        }
        let (jv, wv) = (g.read_floats(&j), g.read_floats(&w));
        for (k, v) in out.iter_mut().enumerate() {
            let js = [0, 1, 2, 3].map(|c| jv[4 * k + c] as u32);
            let ws = [0, 1, 2, 3].map(|c| wv[4 * k + c]);
            if let Some(bad) = js.iter().zip(&ws).find(|(j, w)| **w != 0.0 && **j as usize >= joint_count) {
                return Err(GltfError::invalid(
                    g.file(),
                    format!("{at}.attributes.JOINTS_{set}"),
                    format!("vertex {k} uses joint {} of a skin with {joint_count} joints", bad.0),
                ));
            }
            v.joints.push(js);
            v.weights.push(ws);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse_gltf;
    use std::path::Path;

    /// A document with `nodes` and `skins` (JSON text) and one buffer holding two identity
    /// matrices and then a matrix of NaNs (accessor 0: 2 matrices, accessor 1: the NaN one).
    fn doc(nodes: &str, skins: &str) -> Result<Skeleton, String> {
        use base64::Engine as _;
        let mut bytes = Vec::new();
        // A projective matrix last: its last row is 0.5 0 0 1.
        let projective = Mat4::from_cols(Vec4::new(1.0, 0.0, 0.0, 0.5), Vec4::Y, Vec4::Z, Vec4::W);
        for m in [Mat4::IDENTITY, Mat4::IDENTITY, Mat4::from_cols_array(&[f32::NAN; 16]), projective] {
            for f in m.to_cols_array() {
                bytes.extend_from_slice(&f.to_le_bytes());
            }
        }
        let b64 = base64::engine::general_purpose::STANDARD.encode(&bytes);
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"nodes":{nodes},"skins":{skins},
            "buffers":[{{"byteLength":256,"uri":"data:application/octet-stream;base64,{b64}"}}],
            "bufferViews":[{{"buffer":0,"byteLength":128}},{{"buffer":0,"byteOffset":128,"byteLength":64}},
                           {{"buffer":0,"byteOffset":192,"byteLength":64}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":2,"type":"MAT4"}},
                         {{"bufferView":1,"componentType":5126,"count":1,"type":"MAT4"}},
                         {{"bufferView":2,"componentType":5126,"count":1,"type":"MAT4"}}]}}"#
        );
        let g = parse_gltf(json.as_bytes(), "s.gltf", Path::new("")).map_err(|e| e.to_string())?;
        Skeleton::from_gltf(&g).map_err(|e| e.to_string())
    }

    #[test]
    fn hierarchy_and_skinning_matrices() {
        let s = doc(
            r#"[{"children":[1],"translation":[1,0,0]},{"translation":[0,2,0]},{"skin":0}]"#,
            r#"[{"joints":[0,1],"inverseBindMatrices":0}]"#,
        )
        .unwrap();
        assert_eq!(s.order, vec![0, 1, 2]);
        assert_eq!(s.node_skin, vec![None, None, Some(0)]);
        let set_pose = |t: Vec3| NodePose { translation: t, ..NodePose::default() };
        let local = [set_pose(Vec3::X), set_pose(Vec3::new(0.0, 2.0, 0.0)), NodePose::default()];
        let mut world = [Mat4::IDENTITY; 3];
        s.world_matrices(&local, &mut world);
        assert_eq!(world[1].transform_point3(Vec3::ZERO), Vec3::new(1.0, 2.0, 0.0));
        let mut m = [JointMatrix::IDENTITY; 2];
        s.skinning_matrices(0, &world, &mut m);
        // Half on each joint: the midpoint of their translations (weights renormalized).
        let inf = VertexInfluences { joints: vec![[0, 1, 0, 0]], weights: vec![[2.0, 2.0, 0.0, 0.0]] };
        assert_eq!(skin_point(Vec3::ZERO, &inf, &m), Vec3::new(1.0, 1.0, 0.0));
        let none = VertexInfluences { joints: vec![[0; 4]], weights: vec![[0.0; 4]] };
        assert_eq!(skin_point(Vec3::ONE, &none, &m), Vec3::ONE);
    }

    #[test]
    fn hostile_skeletons_are_located_errors() {
        let cases = [
            (r#"[{"children":[1]},{"children":[0]}]"#, r#"[{"joints":[0]}]"#, "cycle"),
            (r#"[{"children":[2]},{"children":[2]},{}]"#, r#"[{"joints":[0]}]"#, "one parent"),
            (r#"[{}]"#, r#"[{"joints":[]}]"#, "skins[0].joints"),
            (r#"[{},{},{}]"#, r#"[{"joints":[0,1,2],"inverseBindMatrices":0}]"#, "2 matrices for 3 joints"),
            (r#"[{}]"#, r#"[{"joints":[0],"inverseBindMatrices":1}]"#, "matrix 0 is not finite"),
            (
                r#"[{}]"#,
                r#"[{"joints":[0],"inverseBindMatrices":2}]"#,
                "matrix 0 has the last row [0.5, 0, 0, 1]",
            ),
        ];
        for (nodes, skins, want) in cases {
            let e = doc(nodes, skins).unwrap_err();
            assert!(e.contains(want), "{nodes} {skins}: `{e}` lacks `{want}`");
        }
        // Over the joint limit.
        let n = MAX_JOINTS + 1;
        let nodes = format!("[{}]", vec!["{}"; n].join(","));
        let joints: Vec<String> = (0..n).map(|j| j.to_string()).collect();
        let e = doc(&nodes, &format!(r#"[{{"joints":[{}]}}]"#, joints.join(","))).unwrap_err();
        assert!(e.contains("skins[0]") && e.contains("1025"), "{e}");
        // Defined behaviours: a skin on a node without a mesh is recorded and skins nothing;
        // a joint outside every scene still gets its world matrix from the hierarchy.
        let s =
            doc(r#"[{"skin":0},{"children":[2]},{"translation":[0,1,0]}]"#, r#"[{"joints":[2]}]"#).unwrap();
        assert_eq!(s.node_skin[0], Some(0));
        let mut world = [Mat4::IDENTITY; 3];
        let rest = [
            NodePose::default(),
            NodePose::default(),
            NodePose { translation: Vec3::Y, ..NodePose::default() },
        ];
        s.world_matrices(&rest, &mut world);
        assert_eq!(world[2].transform_point3(Vec3::ZERO), Vec3::Y);
    }
}
