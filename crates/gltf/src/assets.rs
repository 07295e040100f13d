//! What an export writes besides the animation: the binary buffer with its views and
//! accessors, and the meshes, materials, textures and images of built-in shapes and copied
//! model files.

use std::collections::HashMap;

use serde_json::{Value, json};

use crate::error::GltfError;
use crate::load::read_gltf;
use kinema_anim::Shape;

/// Pads `v` with `byte` to a multiple of 4 bytes (glTF alignment).
pub(crate) fn pad4(v: &mut Vec<u8>, byte: u8) {
    while !v.len().is_multiple_of(4) {
        v.push(byte);
    }
}

#[derive(Default)]
pub(crate) struct Bin {
    pub(crate) data: Vec<u8>,
    pub(crate) views: Vec<Value>,
    pub(crate) accessors: Vec<Value>,
}

impl Bin {
    pub(crate) fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        pad4(&mut self.data, 0);
        let mut v = json!({ "buffer": 0, "byteOffset": self.data.len(), "byteLength": bytes.len() });
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.data.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    pub(crate) fn floats(
        &mut self,
        data: &[f32],
        ty: &str,
        width: usize,
        target: Option<u32>,
        min_max: bool,
    ) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes, target);
        let mut acc = json!({
            "bufferView": view, "componentType": 5126, "count": data.len() / width, "type": ty,
        });
        if min_max {
            let mut lo = vec![f32::INFINITY; width];
            let mut hi = vec![f32::NEG_INFINITY; width];
            for c in data.chunks(width) {
                for j in 0..width {
                    lo[j] = lo[j].min(c[j]);
                    hi[j] = hi[j].max(c[j]);
                }
            }
            acc["min"] = json!(lo);
            acc["max"] = json!(hi);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    pub(crate) fn indices(&mut self, idx: &[u32], vertex_count: usize) -> usize {
        let (bytes, ct): (Vec<u8>, u32) = if vertex_count <= u16::MAX as usize {
            (idx.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(), 5123)
        } else {
            (idx.iter().flat_map(|&i| i.to_le_bytes()).collect(), 5125)
        };
        let view = self.view(&bytes, Some(34963));
        self.accessors
            .push(json!({ "bufferView": view, "componentType": ct, "count": idx.len(), "type": "SCALAR" }));
        self.accessors.len() - 1
    }
}

/// Meshes, materials, textures and images written so far, shared between objects.
#[derive(Default)]
pub(crate) struct Assets {
    pub(crate) meshes: Vec<Value>,
    pub(crate) materials: Vec<Value>,
    pub(crate) textures: Vec<Value>,
    pub(crate) images: Vec<Value>,
    pub(crate) samplers: Vec<Value>,
    builtin: HashMap<(Shape, [u32; 3]), usize>,
    models: HashMap<std::path::PathBuf, ModelNodes>,
}

/// A copied model: its node templates (mesh, TRS, children), roots first.
#[derive(Clone)]
pub(crate) struct ModelNodes {
    pub(crate) nodes: Vec<(Value, Vec<usize>)>,
    pub(crate) roots: Vec<usize>,
}

pub(crate) fn builtin_mesh(bin: &mut Bin, assets: &mut Assets, shape: Shape, color: [f32; 3]) -> usize {
    let key = (shape, color.map(f32::to_bits));
    if let Some(&m) = assets.builtin.get(&key) {
        return m;
    }
    let mesh = shape.mesh();
    let pos: Vec<f32> = mesh.positions.iter().flatten().copied().collect();
    let nrm: Vec<f32> = mesh.normals.iter().flatten().copied().collect();
    let p = bin.floats(&pos, "VEC3", 3, Some(34962), true);
    let n = bin.floats(&nrm, "VEC3", 3, Some(34962), false);
    let i = bin.indices(&mesh.indices, mesh.positions.len());
    assets.materials.push(json!({
        "name": format!("{} colour", shape.name()),
        "pbrMetallicRoughness": {
            "baseColorFactor": [color[0], color[1], color[2], 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.6
        }
    }));
    let material = assets.materials.len() - 1;
    assets.meshes.push(json!({
        "name": shape.name(),
        "primitives": [{ "attributes": { "POSITION": p, "NORMAL": n }, "indices": i, "material": material }]
    }));
    let m = assets.meshes.len() - 1;
    assets.builtin.insert(key, m);
    m
}

/// Copies a model file's meshes (positions, normals, UVs, colours, indices, base colour
/// factor and texture) and its default scene's node hierarchy.
pub(crate) fn copy_model(
    bin: &mut Bin,
    assets: &mut Assets,
    path: &std::path::Path,
) -> Result<ModelNodes, GltfError> {
    if let Some(m) = assets.models.get(path) {
        return Ok(m.clone());
    }
    let g = read_gltf(path)?;
    let file = g.file.clone();
    // Images and textures.
    let mut image_map = HashMap::new();
    for img in g.document.images() {
        let (bytes, mime) = g.image_bytes(&img)?;
        let view = bin.view(&bytes, None);
        assets.images.push(json!({ "bufferView": view, "mimeType": mime }));
        image_map.insert(img.index(), assets.images.len() - 1);
    }
    let mut texture_map = HashMap::new();
    for tex in g.document.textures() {
        let Some(&image) = image_map.get(&tex.source().index()) else { continue };
        assets.textures.push(json!({ "source": image, "sampler": 0 }));
        texture_map.insert(tex.index(), assets.textures.len() - 1);
    }
    if !texture_map.is_empty() && assets.samplers.is_empty() {
        assets.samplers.push(json!({ "magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497 }));
    }
    let mut material_map = HashMap::new();
    for mat in g.document.materials() {
        let pbr = mat.pbr_metallic_roughness();
        let mut m = json!({
            "pbrMetallicRoughness": {
                "baseColorFactor": pbr.base_color_factor(),
                "metallicFactor": pbr.metallic_factor(),
                "roughnessFactor": pbr.roughness_factor(),
            },
            "doubleSided": mat.double_sided(),
        });
        if let Some(name) = mat.name() {
            m["name"] = json!(name);
        }
        if let Some(info) = pbr.base_color_texture()
            && let Some(&t) = texture_map.get(&info.texture().index())
        {
            m["pbrMetallicRoughness"]["baseColorTexture"] =
                json!({ "index": t, "texCoord": info.tex_coord() });
        }
        assets.materials.push(m);
        if let Some(idx) = mat.index() {
            material_map.insert(idx, assets.materials.len() - 1);
        }
    }
    let mut mesh_map = HashMap::new();
    for mesh in g.document.meshes() {
        let mut prims = Vec::new();
        for prim in mesh.primitives() {
            let at = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
            let Some(pos) = prim.get(&::gltf::Semantic::Positions) else {
                return Err(GltfError::invalid(&file, at, "has no POSITION"));
            };
            if pos.dimensions() != ::gltf::accessor::Dimensions::Vec3 {
                return Err(GltfError::invalid(&file, at, "POSITION must be VEC3"));
            }
            let pos = g.read_floats(&pos);
            let n = pos.len() / 3;
            let mut attributes = serde_json::Map::new();
            attributes.insert("POSITION".into(), json!(bin.floats(&pos, "VEC3", 3, Some(34962), true)));
            if let Some(acc) = prim.get(&::gltf::Semantic::Normals).filter(|a| a.count() == n) {
                let n: Vec<f32> = g
                    .read_floats(&acc)
                    .chunks(3)
                    .flat_map(|c| {
                        glam::Vec3::from_slice(c).try_normalize().unwrap_or(glam::Vec3::Y).to_array()
                    })
                    .collect();
                attributes.insert("NORMAL".into(), json!(bin.floats(&n, "VEC3", 3, Some(34962), false)));
            }
            for set in 0..2 {
                if let Some(acc) = prim.get(&::gltf::Semantic::TexCoords(set)).filter(|a| a.count() == n) {
                    let uv = g.read_floats(&acc);
                    attributes.insert(
                        format!("TEXCOORD_{set}"),
                        json!(bin.floats(&uv, "VEC2", 2, Some(34962), false)),
                    );
                }
            }
            if let Some(acc) = prim.get(&::gltf::Semantic::Colors(0)).filter(|a| a.count() == n) {
                let w = acc.dimensions().multiplicity();
                let c: Vec<f32> = g
                    .read_floats(&acc)
                    .chunks(w)
                    .flat_map(|c| [c[0], c[1], c[2], if w == 4 { c[3] } else { 1.0 }])
                    .collect();
                attributes.insert("COLOR_0".into(), json!(bin.floats(&c, "VEC4", 4, Some(34962), false)));
            }
            let mut p = json!({ "attributes": attributes, "mode": prim.mode().as_gl_enum() });
            if let Some(acc) = prim.indices() {
                let idx = g.read_indices(&acc, n, &format!("{at}.indices"))?;
                p["indices"] = json!(bin.indices(&idx, n));
            }
            if let Some(m) = prim.material().index().and_then(|i| material_map.get(&i)) {
                p["material"] = json!(m);
            }
            prims.push(p);
        }
        let mut m = json!({ "primitives": prims });
        if let Some(name) = mesh.name() {
            m["name"] = json!(name);
        }
        assets.meshes.push(m);
        mesh_map.insert(mesh.index(), assets.meshes.len() - 1);
    }
    let scene = g.document.default_scene().or_else(|| g.document.scenes().next());
    let mut nodes = Vec::new();
    let mut roots = Vec::new();
    fn walk(
        node: ::gltf::Node,
        mesh_map: &HashMap<usize, usize>,
        nodes: &mut Vec<(Value, Vec<usize>)>,
        depth: usize,
    ) -> usize {
        let (t, r, s) = node.transform().decomposed();
        let mut v = json!({ "translation": t, "rotation": glam::Quat::from_array(r).normalize().to_array(), "scale": s });
        if let Some(name) = node.name() {
            v["name"] = json!(name);
        }
        if let Some(m) = node.mesh().and_then(|m| mesh_map.get(&m.index())) {
            v["mesh"] = json!(m);
        }
        let me = nodes.len();
        nodes.push((v, Vec::new()));
        if depth < 64 {
            let kids: Vec<usize> = node.children().map(|c| walk(c, mesh_map, nodes, depth + 1)).collect();
            nodes[me].1 = kids;
        }
        me
    }
    if let Some(scene) = scene {
        for n in scene.nodes() {
            roots.push(walk(n, &mesh_map, &mut nodes, 0));
        }
    }
    let m = ModelNodes { nodes, roots };
    assets.models.insert(path.to_path_buf(), m.clone());
    Ok(m)
}
