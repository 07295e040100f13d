//! What an export writes besides the animation: the meshes and materials of built-in shapes,
//! and the meshes, materials, textures, images and node hierarchy of copied model files, all
//! as gltf-json's typed structs.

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
use crate::load::read_gltf;
use crate::mesh::read_primitive;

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

/// Copies a model file's meshes (positions, normals, UVs, colours, indices, base colour
/// factor and texture) and its default scene's node hierarchy.
pub(crate) fn copy_model(
    doc: &mut Document,
    assets: &mut Assets,
    path: &Path,
) -> Result<ModelNodes, GltfError> {
    if let Some(m) = assets.models.get(path) {
        return Ok(m.clone());
    }
    let g = read_gltf(path)?;
    // Images and textures.
    let mut image_map = HashMap::new();
    for img in g.document.images() {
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
    for tex in g.document.textures() {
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
    for mat in g.document.materials() {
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
    let mut mesh_map = HashMap::new();
    for m in g.document.meshes() {
        let mut prims = Vec::new();
        for prim in m.primitives() {
            let data = read_primitive(&g, m.index(), &prim)?;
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
            let indices = data.indices.as_ref().map(|idx| doc.indices(idx, n));
            let material = data.material.and_then(|i| material_map.get(&i).copied());
            prims.push(primitive(attributes, indices, material, data.mode));
        }
        mesh_map.insert(m.index(), doc.root.push(mesh(m.name().map(str::to_string), prims)));
    }
    let scene = g.document.default_scene().or_else(|| g.document.scenes().next());
    let mut nodes = Vec::new();
    let mut roots = Vec::new();
    if let Some(scene) = scene {
        for n in scene.nodes() {
            roots.push(walk(n, &mesh_map, &mut nodes, 0));
        }
    }
    let m = ModelNodes { nodes, roots };
    assets.models.insert(path.to_path_buf(), m.clone());
    Ok(m)
}

/// Copies `node` and (to a depth of 64) its children as templates; returns its index.
fn walk(
    node: gltf::Node,
    mesh_map: &HashMap<usize, Index<gj::Mesh>>,
    nodes: &mut Vec<(gj::Node, Vec<usize>)>,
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
    if depth < 64 {
        let kids: Vec<usize> = node.children().map(|c| walk(c, mesh_map, nodes, depth + 1)).collect();
        nodes[me].1 = kids;
    }
    me
}
