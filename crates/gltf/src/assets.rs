//! What an export writes besides the animation: the meshes and materials of built-in shapes,
//! and the meshes (with their skinning attributes and morph targets), materials, textures,
//! images, skins and node hierarchy of copied model files, all as gltf-json's typed structs.
//!
//! A model's buffers are written once however many objects use it; each object gets its own
//! copy of the model's nodes and skins (a skin names its joints by node index), through
//! [`ModelNodes::instantiate`].

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use gltf::json::accessor::Type;
use gltf::json::buffer::Target;
use gltf::json::material::{PbrBaseColorFactor, PbrMetallicRoughness, StrengthFactor};
use gltf::json::mesh::{Mode, Primitive, Semantic};
use gltf::json::texture::{MagFilter, MinFilter, WrappingMode};
use gltf::json::validation::Checked::Valid;
use gltf::json::{self as gj, Index};
use kinema_anim::Shape;

use crate::error::GltfError;
use crate::export::document::Document;
use crate::load::{GltfFile, read_gltf};
use crate::mesh::{MorphTarget, read_primitive};
use crate::skin::{Skeleton, VertexInfluences, read_influences};

/// JOINTS_n (as `u16`) and WEIGHTS_n of each influence set, the weights renormalized to sum
/// to one over all sets (what players do; the validator checks it). A vertex with no weight
/// keeps all-zero weights.
fn skin_attributes(influences: &[VertexInfluences]) -> Vec<(Vec<[u16; 4]>, Vec<f32>)> {
    let sets = influences.iter().map(|v| v.joints.len()).max().unwrap_or(0);
    let mut out =
        vec![(Vec::with_capacity(influences.len()), Vec::with_capacity(4 * influences.len())); sets];
    for v in influences {
        let total: f32 = v.weights.iter().flatten().filter(|w| w.is_finite() && **w > 0.0).sum();
        for (set, (joints, weights)) in out.iter_mut().enumerate() {
            let (mut j, mut w) = ([0u16; 4], [0.0f32; 4]);
            if let (Some(js), Some(ws)) = (v.joints.get(set), v.weights.get(set)) {
                for c in 0..4 {
                    if ws[c].is_finite() && ws[c] > 0.0 && total > 0.0 {
                        (j[c], w[c]) = (js[c] as u16, ws[c] / total);
                    }
                }
            }
            joints.push(j);
            weights.extend_from_slice(&w);
        }
    }
    out
}

/// A morph target's accessors (POSITION deltas with their bounds, as the format requires).
fn morph_target(doc: &mut Document, t: &MorphTarget, n: usize) -> gj::mesh::MorphTarget {
    let mut write = |v: &Vec<[f32; 3]>, bounds: bool| {
        let flat: Vec<f32> = v.iter().flatten().copied().collect();
        doc.floats(&flat, Type::Vec3, Some(Target::ArrayBuffer), bounds)
    };
    // A target needs at least one attribute: one without any gets zero POSITION deltas.
    let none = t.positions.is_none() && t.normals.is_none() && t.tangents.is_none();
    let positions = if none { Some(vec![[0.0f32; 3]; n]) } else { t.positions.clone() };
    gj::mesh::MorphTarget {
        positions: positions.as_ref().map(|v| write(v, true)),
        normals: t.normals.as_ref().map(|v| write(v, false)),
        tangents: t.tangents.as_ref().map(|v| write(v, false)),
    }
}

/// Meshes written so far, shared between objects: a built-in shape of one colour, or a model
/// file, is written once.
#[derive(Default)]
pub(crate) struct Assets {
    builtin: HashMap<(Shape, [u32; 3]), Index<gj::Mesh>>,
    models: HashMap<PathBuf, ModelNodes>,
    sampler: Option<Index<gj::texture::Sampler>>,
}

/// A copied model: its node templates (with children as indices into `nodes`), roots first.
#[derive(Clone)]
pub(crate) struct ModelNodes {
    pub(crate) nodes: Vec<(gj::Node, Vec<usize>)>,
    pub(crate) roots: Vec<usize>,
    /// The file's node index of each template.
    pub(crate) file_nodes: Vec<usize>,
    /// Nodes in the file.
    file_node_count: usize,
    /// Each template's skin, an index into `skins`.
    node_skin: Vec<Option<usize>>,
    skins: Vec<SkinTemplate>,
}

/// A skin of a copied model: joints as template indices, the inverse bind matrices written.
#[derive(Clone)]
struct SkinTemplate {
    name: Option<String>,
    joints: Vec<usize>,
    inverse_bind: Option<Index<gj::Accessor>>,
    skeleton: Option<usize>,
}

/// One object's copy of a model's nodes.
pub(crate) struct Instance {
    /// The copied roots (the object's node's children).
    pub(crate) roots: Vec<Index<gj::Node>>,
    /// Skinned mesh nodes, which belong at the scene's root.
    pub(crate) scene_roots: Vec<Index<gj::Node>>,
    /// The document node of each file node of the model (`None`: not in its default scene).
    pub(crate) of_file_node: Vec<Option<Index<gj::Node>>>,
}

impl ModelNodes {
    /// Pushes a copy of the nodes and skins; nodes named in `taken` are renamed `NAME
    /// (model)` (players that look nodes up by name would find the object instead).
    pub(crate) fn instantiate(
        &self,
        doc: &mut Document,
        taken: &std::collections::HashSet<&str>,
    ) -> Instance {
        let base = doc.root.nodes.len() as u32;
        let at = |t: usize| Index::new(base + t as u32);
        let skin_base = doc.root.skins.len() as u32;
        // A skinned mesh's node goes to the scene's root: parent transforms do not move a
        // skinned mesh (its joints do, and they stay under the object), and the validator
        // warns of one that is not a root.
        let skinned = |k: usize| self.node_skin[k].is_some() && self.nodes[k].0.mesh.is_some();
        let mut scene_roots = Vec::new();
        for (k, (template, kids)) in self.nodes.iter().enumerate() {
            let mut n = template.clone();
            if let Some(name) = &mut n.name
                && taken.contains(name.as_str())
            {
                name.push_str(" (model)");
            }
            let kids: Vec<Index<gj::Node>> = kids.iter().filter(|&&c| !skinned(c)).map(|&c| at(c)).collect();
            if !kids.is_empty() {
                n.children = Some(kids);
            }
            if skinned(k) {
                scene_roots.push(at(k));
            }
            n.skin = self.node_skin[k].map(|s| Index::new(skin_base + s as u32));
            doc.root.push(n);
        }
        for s in &self.skins {
            doc.root.push(gj::Skin {
                extensions: None,
                extras: Default::default(),
                inverse_bind_matrices: s.inverse_bind,
                joints: s.joints.iter().map(|&j| at(j)).collect(),
                name: s.name.clone(),
                skeleton: s.skeleton.map(at),
            });
        }
        let mut of_file_node = vec![None; self.file_node_count];
        for (t, &f) in self.file_nodes.iter().enumerate() {
            if let Some(slot) = of_file_node.get_mut(f) {
                *slot = Some(at(t));
            }
        }
        let roots = self.roots.iter().filter(|&&r| !skinned(r)).map(|&r| at(r)).collect();
        Instance { roots, scene_roots, of_file_node }
    }
}

fn material(
    name: Option<String>,
    base: [f32; 4],
    metallic: f32,
    roughness: f32,
    double_sided: bool,
) -> gj::Material {
    gj::Material {
        name,
        pbr_metallic_roughness: PbrMetallicRoughness {
            base_color_factor: PbrBaseColorFactor(base),
            metallic_factor: StrengthFactor(metallic),
            roughness_factor: StrengthFactor(roughness),
            ..Default::default()
        },
        double_sided,
        ..Default::default()
    }
}

fn mesh(name: Option<String>, primitives: Vec<Primitive>) -> gj::Mesh {
    gj::Mesh { extensions: None, extras: Default::default(), name, primitives, weights: None }
}

fn primitive(
    attributes: BTreeMap<gj::validation::Checked<Semantic>, Index<gj::Accessor>>,
    indices: Option<Index<gj::Accessor>>,
    material: Option<Index<gj::Material>>,
    mode: Mode,
) -> Primitive {
    Primitive {
        attributes,
        extensions: None,
        extras: Default::default(),
        indices,
        material,
        mode: Valid(mode),
        targets: None,
    }
}

/// The mesh of built-in `shape` in linear colour `color` (written once per shape and colour).
pub(crate) fn builtin_mesh(
    doc: &mut Document,
    assets: &mut Assets,
    shape: Shape,
    color: [f32; 3],
) -> Index<gj::Mesh> {
    let key = (shape, color.map(f32::to_bits));
    if let Some(&m) = assets.builtin.get(&key) {
        return m;
    }
    let data = shape.mesh();
    let pos: Vec<f32> = data.positions.iter().flatten().copied().collect();
    let nrm: Vec<f32> = data.normals.iter().flatten().copied().collect();
    let p = doc.floats(&pos, Type::Vec3, Some(Target::ArrayBuffer), true);
    let n = doc.floats(&nrm, Type::Vec3, Some(Target::ArrayBuffer), false);
    let i = doc.indices(&data.indices, data.positions.len());
    let mat = doc.root.push(material(
        Some(format!("{} colour", shape.name())),
        [color[0], color[1], color[2], 1.0],
        0.0,
        0.6,
        false,
    ));
    let attributes = BTreeMap::from([(Valid(Semantic::Positions), p), (Valid(Semantic::Normals), n)]);
    let m = doc.root.push(mesh(
        Some(shape.name().to_string()),
        vec![primitive(attributes, Some(i), Some(mat), Mode::Triangles)],
    ));
    assets.builtin.insert(key, m);
    m
}

/// Copies a model file's meshes (positions, normals, tangents, UVs, colours, joints and
/// weights, morph targets and default weights, indices, base colour factor and texture), its
/// skins and its default scene's node hierarchy. `read` is the file already read, when the
/// caller has it (a character's rig was built from it); otherwise the file is read here.
pub(crate) fn copy_model(
    doc: &mut Document,
    assets: &mut Assets,
    path: &Path,
    read: Option<&GltfFile>,
) -> Result<ModelNodes, GltfError> {
    if let Some(m) = assets.models.get(path) {
        return Ok(m.clone());
    }
    let owned;
    let g = match read {
        Some(g) => g,
        None => {
            owned = read_gltf(path)?;
            &owned
        }
    };
    let material_map = copy_materials(doc, assets, g)?;
    let skeleton = Skeleton::from_gltf(g)?;
    let mesh_map = copy_meshes(doc, g, &skeleton, &material_map)?;
    let scene = g.document().default_scene().or_else(|| g.document().scenes().next());
    let mut nodes = Vec::new();
    let mut roots = Vec::new();
    let mut file_nodes = Vec::new();
    if let Some(scene) = scene {
        for n in scene.nodes() {
            roots.push(walk(n, &mesh_map, &mut nodes, &mut file_nodes, 0));
        }
    }
    let mut template_of = vec![None; g.document().nodes().count()];
    for (t, &f) in file_nodes.iter().enumerate() {
        template_of[f] = Some(t);
    }
    let mut skins = Vec::new();
    for (k, skin) in g.document().skins().enumerate() {
        let mut joints = Vec::new();
        for (j, node) in skin.joints().enumerate() {
            let Some(t) = template_of[node.index()] else {
                return Err(GltfError::invalid(
                    g.file(),
                    format!("skins[{k}].joints[{j}]"),
                    format!(
                        "node {} is not in the default scene, which is what an export copies",
                        node.index()
                    ),
                ));
            };
            joints.push(t);
        }
        let ibm: Vec<f32> = skeleton.skins[k].inverse_bind.iter().flat_map(|m| m.to_cols_array()).collect();
        skins.push(SkinTemplate {
            name: skin.name().map(str::to_string),
            joints,
            inverse_bind: Some(doc.floats(&ibm, Type::Mat4, None, false)),
            skeleton: skin.skeleton().and_then(|n| template_of[n.index()]),
        });
    }
    let node_skin = file_nodes.iter().map(|&f| skeleton.node_skin[f].map(|s| s as usize)).collect();
    let file_node_count = g.document().nodes().count();
    let m = ModelNodes { nodes, roots, file_nodes, file_node_count, node_skin, skins };
    assets.models.insert(path.to_path_buf(), m.clone());
    Ok(m)
}

/// Copies a file's images (embedded), textures (with one shared sampler) and materials into
/// `doc`; returns the copied material of each of the file's materials.
fn copy_materials(
    doc: &mut Document,
    assets: &mut Assets,
    g: &GltfFile,
) -> Result<HashMap<usize, Index<gj::Material>>, GltfError> {
    // Images and textures.
    let mut image_map = HashMap::new();
    for img in g.document().images() {
        let (bytes, mime) = g.image_bytes(&img)?;
        let view = doc.bytes(&bytes);
        let image = doc.root.push(gj::Image {
            buffer_view: Some(view),
            mime_type: Some(gj::image::MimeType(mime)),
            name: img.name().map(str::to_string),
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
        image_map.insert(img.index(), image);
    }
    let mut texture_map = HashMap::new();
    for tex in g.document().textures() {
        let Some(&source) = image_map.get(&tex.source().index()) else { continue };
        let sampler = *assets.sampler.get_or_insert_with(|| {
            doc.root.push(gj::texture::Sampler {
                mag_filter: Some(Valid(MagFilter::Linear)),
                min_filter: Some(Valid(MinFilter::LinearMipmapLinear)),
                wrap_s: Valid(WrappingMode::Repeat),
                wrap_t: Valid(WrappingMode::Repeat),
                ..Default::default()
            })
        });
        let t = doc.root.push(gj::Texture {
            name: None,
            sampler: Some(sampler),
            source,
            extensions: None,
            extras: Default::default(),
        });
        texture_map.insert(tex.index(), t);
    }
    let mut material_map = HashMap::new();
    for mat in g.document().materials() {
        let pbr = mat.pbr_metallic_roughness();
        let mut m = material(
            mat.name().map(str::to_string),
            pbr.base_color_factor(),
            pbr.metallic_factor(),
            pbr.roughness_factor(),
            mat.double_sided(),
        );
        if let Some(info) = pbr.base_color_texture()
            && let Some(&t) = texture_map.get(&info.texture().index())
        {
            m.pbr_metallic_roughness.base_color_texture = Some(gj::texture::Info {
                index: t,
                tex_coord: info.tex_coord(),
                extensions: None,
                extras: Default::default(),
            });
        }
        let copied = doc.root.push(m);
        if let Some(idx) = mat.index() {
            material_map.insert(idx, copied);
        }
    }
    Ok(material_map)
}

/// Copies a file's meshes into `doc` (every attribute, joints and weights within the range of
/// the skin each is drawn with, morph targets, default weights, indices, materials mapped by
/// `materials`); returns the copied mesh of each of the file's meshes.
fn copy_meshes(
    doc: &mut Document,
    g: &GltfFile,
    skeleton: &Skeleton,
    materials: &HashMap<usize, Index<gj::Material>>,
) -> Result<HashMap<usize, Index<gj::Mesh>>, GltfError> {
    // The skin each mesh is drawn with (the first node's), for its joint indices' range.
    let mut mesh_joints: HashMap<usize, usize> = HashMap::new();
    for node in g.document().nodes() {
        if let (Some(m), Some(s)) = (node.mesh(), skeleton.node_skin[node.index()]) {
            mesh_joints.entry(m.index()).or_insert(skeleton.skins[s as usize].joints.len());
        }
    }
    let mut mesh_map = HashMap::new();
    for m in g.document().meshes() {
        let mut prims = Vec::new();
        for prim in m.primitives() {
            let data = read_primitive(g, m.index(), &prim)?;
            let n = data.positions.len();
            let vertex = Some(Target::ArrayBuffer);
            let mut attributes = BTreeMap::new();
            let flat = |v: &[[f32; 3]]| v.iter().flatten().copied().collect::<Vec<f32>>();
            attributes.insert(
                Valid(Semantic::Positions),
                doc.floats(&flat(&data.positions), Type::Vec3, vertex, true),
            );
            if let Some(normals) = &data.normals {
                attributes
                    .insert(Valid(Semantic::Normals), doc.floats(&flat(normals), Type::Vec3, vertex, false));
            }
            for (set, uv) in data.uvs.iter().enumerate() {
                if let Some(uv) = uv {
                    let uv: Vec<f32> = uv.iter().flatten().copied().collect();
                    attributes.insert(
                        Valid(Semantic::TexCoords(set as u32)),
                        doc.floats(&uv, Type::Vec2, vertex, false),
                    );
                }
            }
            if let Some(colors) = &data.colors {
                let c: Vec<f32> = colors.iter().flatten().copied().collect();
                attributes.insert(Valid(Semantic::Colors(0)), doc.floats(&c, Type::Vec4, vertex, false));
            }
            if let Some(t) = &data.tangents {
                let t: Vec<f32> = t.iter().flatten().copied().collect();
                attributes.insert(Valid(Semantic::Tangents), doc.floats(&t, Type::Vec4, vertex, false));
            }
            if let Some(&joints) = mesh_joints.get(&m.index()) {
                let influences = read_influences(g, m.index(), &prim, joints)?;
                for (set, (j, w)) in skin_attributes(&influences).into_iter().enumerate() {
                    attributes.insert(Valid(Semantic::Joints(set as u32)), doc.joints(&j));
                    attributes.insert(
                        Valid(Semantic::Weights(set as u32)),
                        doc.floats(&w, Type::Vec4, vertex, false),
                    );
                }
            }
            let mut p =
                primitive(attributes, data.indices.as_ref().map(|idx| doc.indices(idx, n)), None, data.mode);
            p.material = data.material.and_then(|i| materials.get(&i).copied());
            if !data.targets.is_empty() {
                p.targets = Some(data.targets.iter().map(|t| morph_target(doc, t, n)).collect());
            }
            prims.push(p);
        }
        let mut copied = mesh(m.name().map(str::to_string), prims);
        copied.weights = m.weights().map(<[f32]>::to_vec);
        mesh_map.insert(m.index(), doc.root.push(copied));
    }
    Ok(mesh_map)
}

/// Copies `node` and (to a depth of 64) its children as templates; returns its index.
fn walk(
    node: gltf::Node,
    mesh_map: &HashMap<usize, Index<gj::Mesh>>,
    nodes: &mut Vec<(gj::Node, Vec<usize>)>,
    file_nodes: &mut Vec<usize>,
    depth: usize,
) -> usize {
    let (t, r, s) = node.transform().decomposed();
    let v = gj::Node {
        name: node.name().map(str::to_string),
        translation: Some(t),
        rotation: Some(gj::scene::UnitQuaternion(glam::Quat::from_array(r).normalize().to_array())),
        scale: Some(s),
        mesh: node.mesh().and_then(|m| mesh_map.get(&m.index()).copied()),
        ..Default::default()
    };
    let me = nodes.len();
    nodes.push((v, Vec::new()));
    file_nodes.push(node.index());
    if depth < 64 {
        let kids: Vec<usize> =
            node.children().map(|c| walk(c, mesh_map, nodes, file_nodes, depth + 1)).collect();
        nodes[me].1 = kids;
    }
    me
}
