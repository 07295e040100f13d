//! Reading a glTF primitive's vertex data: the one mesh reader behind the viewer's drawable
//! models and the export's copies of model files.
//!
//! Attributes are read in any accessor type the file uses (`KHR_mesh_quantization`
//! included) into `f32`; an attribute whose count differs from POSITION's, or whose type is
//! not the one the specification gives it, is left out rather than misread. Normals are made
//! unit length (a zero normal becomes +Y); colours are RGBA (alpha 1 for RGB).

use gltf::accessor::Dimensions;
use gltf::mesh::Mode;

use crate::error::GltfError;
use crate::load::GltfFile;

/// One primitive's vertex data, in the file's own topology.
#[derive(Clone, Debug, PartialEq)]
pub struct PrimitiveData {
    /// Topology (triangles, strips, fans, lines, points).
    pub mode: Mode,
    /// POSITION.
    pub positions: Vec<[f32; 3]>,
    /// NORMAL, unit length.
    pub normals: Option<Vec<[f32; 3]>>,
    /// TEXCOORD_0 and TEXCOORD_1.
    pub uvs: [Option<Vec<[f32; 2]>>; 2],
    /// COLOR_0 as linear RGBA.
    pub colors: Option<Vec<[f32; 4]>>,
    /// TANGENT (xyz and the bitangent sign w).
    pub tangents: Option<Vec<[f32; 4]>>,
    /// Morph targets, in the file's order.
    pub targets: Vec<MorphTarget>,
    /// Vertex indices, checked against the vertex count; `None` for non-indexed geometry.
    pub indices: Option<Vec<u32>>,
    /// The material's index in the file, if any.
    pub material: Option<usize>,
}

/// One morph target's deltas (each attribute absent when the target has none, or one of
/// another count or type).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MorphTarget {
    /// POSITION deltas.
    pub positions: Option<Vec<[f32; 3]>>,
    /// NORMAL deltas.
    pub normals: Option<Vec<[f32; 3]>>,
    /// TANGENT deltas (xyz).
    pub tangents: Option<Vec<[f32; 3]>>,
}

/// Reads primitive `prim` of mesh `mesh` of `g`.
pub fn read_primitive(g: &GltfFile, mesh: usize, prim: &gltf::Primitive) -> Result<PrimitiveData, GltfError> {
    let at = format!("meshes[{mesh}].primitives[{}]", prim.index());
    let Some(pos) = prim.get(&gltf::Semantic::Positions) else {
        return Err(GltfError::invalid(g.file(), at, "has no POSITION"));
    };
    if pos.dimensions() != Dimensions::Vec3 {
        return Err(GltfError::invalid(g.file(), at, "POSITION must be VEC3"));
    }
    let positions: Vec<[f32; 3]> = g.read_floats(&pos).chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let n = positions.len();
    let attr = |s: gltf::Semantic, dims: Dimensions| {
        prim.get(&s).filter(|a| a.count() == n && a.dimensions() == dims).map(|a| g.read_floats(&a))
    };
    let normals = attr(gltf::Semantic::Normals, Dimensions::Vec3).map(|v| {
        v.chunks_exact(3)
            .map(|c| glam::Vec3::from_slice(c).try_normalize().unwrap_or(glam::Vec3::Y).to_array())
            .collect()
    });
    let uv = |set| {
        attr(gltf::Semantic::TexCoords(set), Dimensions::Vec2)
            .map(|v| v.chunks_exact(2).map(|c| [c[0], c[1]]).collect())
    };
    let colors = prim
        .get(&gltf::Semantic::Colors(0))
        .filter(|a| a.count() == n && matches!(a.dimensions(), Dimensions::Vec3 | Dimensions::Vec4))
        .map(|a| {
            let w = a.dimensions().multiplicity();
            g.read_floats(&a)
                .chunks_exact(w)
                .map(|c| [c[0], c[1], c[2], if w == 4 { c[3] } else { 1.0 }])
                .collect()
        });
    let vec3s = |a: Option<gltf::Accessor>| {
        a.filter(|a| a.count() == n && a.dimensions() == Dimensions::Vec3)
            .map(|a| g.read_floats(&a).chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
    };
    let tangents = attr(gltf::Semantic::Tangents, Dimensions::Vec4)
        .map(|v| v.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect());
    let targets = prim
        .morph_targets()
        .map(|t| MorphTarget {
            positions: vec3s(t.positions()),
            normals: vec3s(t.normals()),
            tangents: vec3s(t.tangents()),
        })
        .collect();
    let indices = match prim.indices() {
        Some(acc) => Some(g.read_indices(&acc, n, &format!("{at}.indices"))?),
        None => None,
    };
    Ok(PrimitiveData {
        mode: prim.mode(),
        positions,
        normals,
        uvs: [uv(0), uv(1)],
        colors,
        tangents,
        targets,
        indices,
        material: prim.material().index(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn reads_the_projects_cube() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/models/cube.glb");
        let g = crate::read_gltf(&path).unwrap();
        let mesh = g.document().meshes().next().unwrap();
        let prim = mesh.primitives().next().unwrap();
        let p = read_primitive(&g, 0, &prim).unwrap();
        assert_eq!(p.mode, Mode::Triangles);
        assert_eq!(p.indices.as_ref().unwrap().len(), 36);
        let normals = p.normals.as_ref().unwrap();
        assert_eq!(normals.len(), p.positions.len());
        assert!(normals.iter().all(|n| (glam::Vec3::from(*n).length() - 1.0).abs() < 1e-6));
        assert!(p.positions.iter().all(|q| q.iter().all(|c| c.abs() == 0.5)));
        assert_eq!(p.material, Some(0));
    }
}
