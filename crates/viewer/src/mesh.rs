//! Models on the CPU: triangle primitives with materials, a node hierarchy and images, from
//! glTF files or kinema's built-in shapes. Nothing here needs a GPU.
//!
//! glTF meshes keep their node hierarchy (so a file's own animations can move the nodes);
//! triangle strips and fans become lists; missing normals are computed flat, as the
//! specification asks; points and lines are skipped (noted). Skinned vertices carry their
//! joints and weights (JOINTS_0/WEIGHTS_0 and JOINTS_1/WEIGHTS_1, weights renormalized to sum
//! to one) and primitives their morph targets' POSITION, NORMAL and TANGENT deltas, for the
//! shader. Tangents come from the file, or are generated with MikkTSpace (as the
//! specification asks) when a normal-mapped primitive has none. An image that cannot be
//! read or decoded (missing, corrupt, KTX2/Basis, WebP) is one note naming the file and the
//! image; the textures using it fall back to their neutral value and the rest is drawn.

use std::path::Path;

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Quat, Vec3};
use kinema_anim::Shape;
use kinema_gltf::{GltfFile, NodePose, read_gltf};

use crate::error::ViewerError;
use crate::material::Material;

/// One vertex as the shaders read it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Position.
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
    /// Texture coordinate set 0.
    pub uv: [f32; 2],
    /// Texture coordinate set 1.
    pub uv1: [f32; 2],
    /// Tangent (xyz) and bitangent sign (w); zero when the primitive has none.
    pub tangent: [f32; 4],
    /// Vertex colour (linear RGBA), white when the file has none.
    pub color: [f32; 4],
    /// Joints of the first four influences (indices into the skin's joints).
    pub joints0: [u32; 4],
    /// Their weights (all zero: not skinned).
    pub weights0: [f32; 4],
    /// Joints of the next four influences.
    pub joints1: [u32; 4],
    /// Their weights.
    pub weights1: [f32; 4],
}

impl Vertex {
    /// The vertex's joints and weights as the CPU skinning reference reads them.
    #[must_use]
    pub fn influences(&self) -> kinema_gltf::VertexInfluences {
        kinema_gltf::VertexInfluences {
            joints: vec![self.joints0, self.joints1],
            weights: vec![self.weights0, self.weights1],
        }
    }
}

/// A primitive's morph targets: `deltas[3 (v · targets + t)]` is target `t`'s POSITION delta
/// of vertex `v` and the two entries after it its NORMAL and TANGENT deltas (xyz; w unused).
#[derive(Clone, Debug, PartialEq)]
pub struct Morphs {
    /// Number of targets.
    pub targets: u32,
    /// Interleaved deltas, vertex-major.
    pub deltas: Vec<[f32; 4]>,
}

/// A triangle list with one material.
#[derive(Clone, Debug, PartialEq)]
pub struct Primitive {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Triangle list.
    pub indices: Vec<u32>,
    /// Material.
    pub material: Material,
    /// Morph targets, when the primitive has any.
    pub morphs: Option<Morphs>,
}

impl Primitive {
    /// Vertex `i`'s position with the morph targets applied at `weights` (what the shader
    /// computes; the rest position when the primitive has no targets).
    #[must_use]
    pub fn morphed_position(&self, i: usize, weights: &[f32]) -> Vec3 {
        let mut pos = Vec3::from(self.vertices[i].position);
        if let Some(m) = &self.morphs {
            let t = m.targets as usize;
            for (k, w) in weights.iter().enumerate().take(t) {
                pos += Vec3::from_slice(&m.deltas[MORPH_STRIDE * (i * t + k)][..3]) * *w;
            }
        }
        pos
    }
}

/// A node of a model: its rest transform, parent and primitives.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelNode {
    /// Name (`node<INDEX>` when unnamed).
    pub name: String,
    /// Parent node, `None` for a root.
    pub parent: Option<usize>,
    /// Rest pose.
    pub rest: NodePose,
    /// Indices into [`Model::primitives`].
    pub primitives: Vec<usize>,
    /// The skin the node's mesh is bound to.
    pub skin: Option<usize>,
}

/// A drawable model.
#[derive(Clone, Debug)]
pub struct Model {
    /// Name (file name or shape name).
    pub name: String,
    /// Triangle primitives.
    pub primitives: Vec<Primitive>,
    /// Nodes, indexed like the glTF file's nodes.
    pub nodes: Vec<ModelNode>,
    /// Nodes of the displayed scene, parents before children.
    pub order: Vec<usize>,
    /// Decoded images (RGBA8; how each is sampled is its [`crate::material::TextureRef`]'s business).
    pub images: Vec<image::RgbaImage>,
    /// What was left out while loading (skipped primitives, ...).
    pub notes: Vec<String>,
}

/// Where each primitive's morph deltas start (in `[f32; 4]` entries) when every model's
/// deltas are concatenated in model and primitive order: the layout of the renderer's delta
/// buffer, which instances index.
pub fn morph_offsets(models: &[&Model]) -> Vec<Vec<u32>> {
    let mut at = 0u32;
    models
        .iter()
        .map(|m| {
            m.primitives
                .iter()
                .map(|p| {
                    let here = at;
                    at += p.morphs.as_ref().map_or(0, |d| d.deltas.len() as u32);
                    here
                })
                .collect()
        })
        .collect()
}

/// A node's local matrix from its pose.
pub fn local_matrix(p: &NodePose) -> Mat4 {
    Mat4::from_scale_rotation_translation(p.scale, p.rotation, p.translation)
}

impl Model {
    /// A built-in shape as a one-node model of colour `color` (linear RGB).
    pub fn from_shape(shape: Shape, color: Vec3) -> Model {
        let mesh = shape.mesh();
        let vertices = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .map(|(p, n)| Vertex { position: *p, normal: *n, color: [1.0; 4], ..Vertex::default() })
            .collect();
        Model {
            name: shape.name().to_string(),
            primitives: vec![Primitive {
                vertices,
                indices: mesh.indices,
                material: Material::plastic(color),
                morphs: None,
            }],
            nodes: vec![ModelNode {
                name: shape.name().to_string(),
                parent: None,
                rest: NodePose::default(),
                primitives: vec![0],
                skin: None,
            }],
            order: vec![0],
            images: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// Loads a `.gltf`/`.glb` file's meshes, materials, images and default scene.
    pub fn load(path: &Path) -> Result<Model, ViewerError> {
        let g = read_gltf(path)?;
        Model::from_gltf(&g)
    }

    /// The model of a loaded glTF file.
    pub fn from_gltf(g: &GltfFile) -> Result<Model, ViewerError> {
        let file = g.file().to_string();
        let invalid = |at: String, m: String| {
            ViewerError::Gltf(kinema_gltf::GltfError::Invalid { file: file.clone(), at, message: m })
        };
        let mut images = Vec::new();
        let mut notes = Vec::new();
        let mut image_of_gltf = vec![None; g.document().images().len()];
        for img in g.document().images() {
            match decode_image(g, &img) {
                Ok(decoded) => {
                    image_of_gltf[img.index()] = Some(images.len());
                    images.push(decoded);
                }
                Err(why) => {
                    let name = img.name().map_or(String::new(), |n| format!(" (`{n}`)"));
                    notes.push(format!(
                        "images[{}]{name}: {why}; its textures are drawn neutral (white base colour, flat normal)",
                        img.index()
                    ));
                }
            }
        }
        let materials: Vec<Material> =
            g.document().materials().map(|m| Material::from_gltf(&m, &image_of_gltf)).collect();
        // A mesh's joint indices must fit every skin it is bound with.
        let mut mesh_joints: Vec<Option<usize>> = vec![None; g.document().meshes().len()];
        for node in g.document().nodes() {
            if let (Some(m), Some(skin)) = (node.mesh(), node.skin()) {
                let n = skin.joints().len();
                let e = &mut mesh_joints[m.index()];
                *e = Some(e.map_or(n, |k| k.min(n)));
            }
        }
        let mut primitives = Vec::new();
        let mut mesh_prims: Vec<Vec<usize>> = Vec::new();
        for mesh in g.document().meshes() {
            let mut list = Vec::new();
            for prim in mesh.primitives() {
                let at = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
                use gltf::mesh::Mode;
                let mode = prim.mode();
                if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
                    notes.push(format!("{at}: {mode:?} primitives are not drawn"));
                    continue;
                }
                let data = kinema_gltf::read_primitive(g, mesh.index(), &prim)?;
                let normals = data.normals.as_ref();
                let mut vertices: Vec<Vertex> = data
                    .positions
                    .iter()
                    .enumerate()
                    .map(|(i, &position)| Vertex {
                        position,
                        normal: normals.map_or([0.0; 3], |v| v[i]),
                        uv: data.uvs[0].as_ref().map_or([0.0; 2], |v| v[i]),
                        uv1: data.uvs[1].as_ref().map_or([0.0; 2], |v| v[i]),
                        tangent: data.tangents.as_ref().map_or([0.0; 4], |v| v[i]),
                        color: data.colors.as_ref().map_or([1.0; 4], |v| v[i]),
                        ..Vertex::default()
                    })
                    .collect();
                if let Some(joints) = mesh_joints[mesh.index()] {
                    let influences = kinema_gltf::read_influences(g, mesh.index(), &prim, joints)?;
                    if influences.iter().any(|v| v.joints.len() > 2) {
                        notes.push(format!("{at}: influences beyond JOINTS_1/WEIGHTS_1 are left out"));
                    }
                    for (v, inf) in vertices.iter_mut().zip(&influences) {
                        let total: f32 = inf.weights.iter().take(2).flatten().sum();
                        let scale = if total > 0.0 && total.is_finite() { 1.0 / total } else { 0.0 };
                        if let (Some(j), Some(w)) = (inf.joints.first(), inf.weights.first()) {
                            (v.joints0, v.weights0) = (*j, w.map(|x| x * scale));
                        }
                        if let (Some(j), Some(w)) = (inf.joints.get(1), inf.weights.get(1)) {
                            (v.joints1, v.weights1) = (*j, w.map(|x| x * scale));
                        }
                    }
                }
                let mut morphs = morphs_of(&data.targets, vertices.len());
                let raw: Vec<u32> =
                    data.indices.clone().unwrap_or_else(|| (0..vertices.len() as u32).collect());
                let mut indices = triangulate(mode, &raw);
                if normals.is_none() {
                    // Flat normals: every triangle gets its own corners (and their deltas).
                    if let Some(m) = &mut morphs {
                        let t = m.targets as usize;
                        m.deltas = indices
                            .iter()
                            .flat_map(|&i| {
                                let i = i as usize;
                                m.deltas[MORPH_STRIDE * i * t..MORPH_STRIDE * (i + 1) * t].to_vec()
                            })
                            .collect();
                    }
                    let mut flat = Vec::with_capacity(indices.len());
                    for t in indices.chunks(3) {
                        let [a, b, c] = [t[0], t[1], t[2]].map(|i| vertices[i as usize]);
                        let nrm = (Vec3::from(b.position) - Vec3::from(a.position))
                            .cross(Vec3::from(c.position) - Vec3::from(a.position))
                            .try_normalize()
                            .unwrap_or(Vec3::Y);
                        for mut v in [a, b, c] {
                            v.normal = nrm.to_array();
                            flat.push(v);
                        }
                    }
                    indices = (0..flat.len() as u32).collect();
                    vertices = flat;
                }
                let material =
                    prim.material().index().map_or_else(Material::default, |i| materials[i].clone());
                if let Some(normal_map) = material.normal_texture
                    && data.tangents.is_none()
                {
                    let set = normal_map.texcoord as usize;
                    if data.uvs[set].is_some() {
                        generate_tangents(&mut vertices, &indices, set);
                    } else {
                        notes.push(format!("{at}: a normal map without TEXCOORD_{set} is not drawn"));
                    }
                }
                list.push(primitives.len());
                primitives.push(Primitive { vertices, indices, material, morphs });
            }
            mesh_prims.push(list);
        }
        let mut nodes = Vec::new();
        for node in g.document().nodes() {
            let (t, r, s) = node.transform().decomposed();
            nodes.push(ModelNode {
                name: node.name().map_or_else(|| format!("node{}", node.index()), str::to_string),
                parent: None,
                rest: NodePose {
                    translation: Vec3::from(t),
                    rotation: Quat::from_array(r).normalize(),
                    scale: Vec3::from(s),
                    weights: Vec::new(),
                },
                primitives: node.mesh().map(|m| mesh_prims[m.index()].clone()).unwrap_or_default(),
                skin: node.skin().filter(|_| node.mesh().is_some()).map(|s| s.index()),
            });
        }
        for node in g.document().nodes() {
            for c in node.children() {
                nodes[c.index()].parent = Some(node.index());
            }
        }
        let mut order = Vec::new();
        let mut seen = vec![false; nodes.len()];
        if let Some(scene) = g.document().default_scene().or_else(|| g.document().scenes().next()) {
            let mut stack: Vec<gltf::Node> = scene.nodes().collect();
            stack.reverse();
            while let Some(n) = stack.pop() {
                if std::mem::replace(&mut seen[n.index()], true) {
                    return Err(invalid(
                        format!("nodes[{}]", n.index()),
                        "node appears twice in the scene hierarchy".into(),
                    ));
                }
                order.push(n.index());
                let mut kids: Vec<gltf::Node> = n.children().collect();
                kids.reverse();
                stack.extend(kids);
            }
        }
        let name =
            Path::new(&file).file_name().map_or_else(|| file.clone(), |n| n.to_string_lossy().into_owned());
        Ok(Model { name, primitives, nodes, order, images, notes })
    }

    /// World matrices of the nodes given their local poses (`poses[i]` for node `i`), into
    /// `out` (resized to the node count; nodes outside the scene get the identity).
    pub fn world_matrices(&self, poses: &[NodePose], out: &mut Vec<Mat4>) {
        out.clear();
        out.resize(self.nodes.len(), Mat4::IDENTITY);
        for &i in &self.order {
            let local = local_matrix(&poses[i]);
            out[i] = match self.nodes[i].parent {
                Some(p) => out[p] * local,
                None => local,
            };
        }
    }

    /// Rest poses of all nodes.
    pub fn rest_poses(&self) -> Vec<NodePose> {
        self.nodes.iter().map(|n| n.rest.clone()).collect()
    }

    /// Bounds `(min, max)` of the drawn geometry at rest.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut world = Vec::new();
        self.world_matrices(&self.rest_poses(), &mut world);
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for &i in &self.order {
            for &p in &self.nodes[i].primitives {
                for v in &self.primitives[p].vertices {
                    let q = world[i].transform_point3(Vec3::from(v.position));
                    lo = lo.min(q);
                    hi = hi.max(q);
                }
            }
        }
        if lo.is_finite() { (lo, hi) } else { (Vec3::ZERO, Vec3::ZERO) }
    }

    /// Number of triangles drawn once.
    pub fn triangle_count(&self) -> usize {
        self.order
            .iter()
            .flat_map(|&i| &self.nodes[i].primitives)
            .map(|&p| self.primitives[p].indices.len() / 3)
            .sum()
    }
}

/// Entries per vertex and target in [`Morphs::deltas`]: POSITION, NORMAL, TANGENT.
pub const MORPH_STRIDE: usize = 3;

/// An image's RGBA8 pixels, or why there are none: unreadable, a format kinema does not
/// decode (named), or corrupt.
fn decode_image(g: &GltfFile, img: &gltf::Image) -> Result<image::RgbaImage, String> {
    let (bytes, mime) = g.image_bytes(img).map_err(|e| e.to_string())?;
    let format = image::guess_format(&bytes).ok();
    let undecoded = if bytes.starts_with(b"\xABKTX 20\xBB") || mime == "image/ktx2" {
        Some("KTX2/Basis")
    } else if matches!(format, Some(image::ImageFormat::WebP)) || mime == "image/webp" {
        Some("WebP")
    } else {
        None
    };
    if let Some(what) = undecoded {
        return Err(format!("{what} images are not decoded by kinema"));
    }
    image::load_from_memory(&bytes)
        .map(|d| d.to_rgba8())
        .map_err(|e| format!("cannot decode the image ({mime}): {e}"))
}

/// Fills the tangents of a triangle list with MikkTSpace (the `bevy_mikktspace` port of
/// the reference implementation) from positions, normals and UV set `set`.
fn generate_tangents(vertices: &mut [Vertex], indices: &[u32], set: usize) {
    struct Geometry<'a> {
        vertices: &'a mut [Vertex],
        indices: &'a [u32],
        set: usize,
    }
    impl Geometry<'_> {
        fn vertex(&self, face: usize, vert: usize) -> &Vertex {
            &self.vertices[self.indices[face * 3 + vert] as usize]
        }
    }
    impl bevy_mikktspace::Geometry for Geometry<'_> {
        fn num_faces(&self) -> usize {
            self.indices.len() / 3
        }
        fn num_vertices_of_face(&self, _face: usize) -> usize {
            3
        }
        fn position(&self, face: usize, vert: usize) -> [f32; 3] {
            self.vertex(face, vert).position
        }
        fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
            self.vertex(face, vert).normal
        }
        fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
            let v = self.vertex(face, vert);
            if self.set == 1 { v.uv1 } else { v.uv }
        }
        fn set_tangent(&mut self, space: Option<bevy_mikktspace::TangentSpace>, face: usize, vert: usize) {
            let i = self.indices[face * 3 + vert] as usize;
            if let Some(s) = space {
                self.vertices[i].tangent = s.tangent_encoded();
            }
        }
    }
    // The generator cannot fail (its error type is empty); vertices it leaves (degenerate
    // faces) keep a zero tangent, which the shader treats as "no normal map".
    let _ = bevy_mikktspace::generate_tangents(&mut Geometry { vertices, indices, set });
}

/// The POSITION, NORMAL and TANGENT deltas of a primitive's morph targets, vertex-major (see
/// [`Morphs`]); a target without an attribute contributes zero deltas.
fn morphs_of(targets: &[kinema_gltf::MorphTarget], n: usize) -> Option<Morphs> {
    if targets.is_empty() {
        return None;
    }
    let t = targets.len();
    let mut deltas = vec![[0.0f32; 4]; MORPH_STRIDE * n * t];
    for (k, target) in targets.iter().enumerate() {
        for (slot, values) in [(0, &target.positions), (1, &target.normals), (2, &target.tangents)] {
            for (v, d) in values.iter().flatten().enumerate().take(n) {
                deltas[MORPH_STRIDE * (v * t + k) + slot] = [d[0], d[1], d[2], 0.0];
            }
        }
    }
    Some(Morphs { targets: t as u32, deltas })
}

/// A triangle list from `indices` drawn with `mode` (strips alternate their winding).
fn triangulate(mode: gltf::mesh::Mode, idx: &[u32]) -> Vec<u32> {
    use gltf::mesh::Mode;
    match mode {
        Mode::TriangleStrip => (0..idx.len().saturating_sub(2))
            .flat_map(|i| {
                if i % 2 == 0 { [idx[i], idx[i + 1], idx[i + 2]] } else { [idx[i + 1], idx[i], idx[i + 2]] }
            })
            .collect(),
        Mode::TriangleFan => {
            (1..idx.len().saturating_sub(1)).flat_map(|i| [idx[0], idx[i], idx[i + 1]]).collect()
        }
        _ => idx[..idx.len() / 3 * 3].to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_become_one_node_models() {
        let m = Model::from_shape(Shape::Cube, Vec3::new(1.0, 0.0, 0.0));
        assert_eq!(m.triangle_count(), 12);
        let (lo, hi) = m.bounds();
        assert_eq!((lo, hi), (Vec3::splat(-0.5), Vec3::splat(0.5)));
        assert_eq!(m.primitives[0].material.base_color, [1.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn generated_tangents_follow_increasing_u() {
        // A quad in the XY plane facing +Z; u along +X (then mirrored, along −X), v down −Y.
        let mut signs = Vec::new();
        for (flip, want) in [(1.0f32, Vec3::X), (-1.0, Vec3::NEG_X)] {
            let corners = [(-1.0, 1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)];
            let mut vertices: Vec<Vertex> = corners
                .iter()
                .map(|&(x, y)| Vertex {
                    position: [x, y, 0.0],
                    normal: [0.0, 0.0, 1.0],
                    uv: [(flip * x + 1.0) / 2.0, (1.0 - y) / 2.0],
                    ..Vertex::default()
                })
                .collect();
            generate_tangents(&mut vertices, &[0, 3, 2, 0, 2, 1], 0);
            for v in &vertices {
                let t = Vec3::from_slice(&v.tangent[..3]);
                assert!(t.abs_diff_eq(want, 1e-5), "{t} for flip {flip}");
                assert_eq!(v.tangent[3].abs(), 1.0);
            }
            signs.push(vertices[0].tangent[3]);
        }
        // Mirroring the map flips the handedness (the bitangent keeps following v).
        assert_eq!(signs[0], -signs[1]);
    }

    #[test]
    fn strips_and_fans_triangulate() {
        use gltf::mesh::Mode;
        assert_eq!(triangulate(Mode::TriangleStrip, &[0, 1, 2, 3]), vec![0, 1, 2, 2, 1, 3]);
        assert_eq!(triangulate(Mode::TriangleFan, &[0, 1, 2, 3]), vec![0, 1, 2, 0, 2, 3]);
        assert_eq!(triangulate(Mode::Triangles, &[0, 1, 2, 3]), vec![0, 1, 2]);
        assert!(triangulate(Mode::TriangleStrip, &[0, 1]).is_empty());
    }

    #[test]
    fn hierarchy_composes_parent_first() {
        let mut m = Model::from_shape(Shape::Cube, Vec3::ONE);
        m.nodes.push(ModelNode {
            name: "child".into(),
            parent: Some(0),
            rest: NodePose { translation: Vec3::X, ..NodePose::default() },
            primitives: vec![0],
            skin: None,
        });
        m.order.push(1);
        let mut poses = m.rest_poses();
        poses[0].translation = Vec3::Y;
        let mut world = Vec::new();
        m.world_matrices(&poses, &mut world);
        assert!(world[1].transform_point3(Vec3::ZERO).abs_diff_eq(Vec3::new(1.0, 1.0, 0.0), 1e-6));
    }
}
