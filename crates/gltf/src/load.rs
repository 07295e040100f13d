//! Reading a `.gltf`/`.glb` file and its buffers, checked before any data is touched.
//!
//! The `gltf` crate parses the JSON and the GLB container and validates indices. On top of
//! that this module
//!
//! - refuses required extensions kinema does not implement, naming them (Draco, meshopt, ...);
//! - resolves buffer URIs: `data:` URIs are decoded, relative paths are read from the model's
//!   folder, and any URI that would leave that folder (`../`, absolute paths, other schemes)
//!   is refused;
//! - checks every buffer against its `byteLength`, every buffer view against its buffer and
//!   every accessor (including sparse indices and values) against its buffer view, with
//!   checked arithmetic, so a header claiming a huge count is an error before anything is
//!   allocated and no reader can run out of bounds later.

use std::path::{Component, Path, PathBuf};

use ::gltf::accessor::DataType;
use base64::Engine as _;

use crate::check::{check_accessors, check_views, component_size, validate_json};
use crate::error::GltfError;

/// Required extensions that kinema reads.
/// (`KHR_mesh_quantization` only widens the accessor types allowed for attributes, and
/// [`GltfFile::read_floats`] reads every type; the material and light extensions are drawn by
/// the viewer's renderer.)
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_mesh_quantization",
    "KHR_materials_emissive_strength",
    "KHR_texture_transform",
    "KHR_materials_unlit",
    "KHR_lights_punctual",
];

/// A glTF document with its buffers loaded and validated.
#[derive(Clone, Debug)]
pub struct GltfFile {
    document: ::gltf::Document,
    buffers: Vec<Vec<u8>>,
    file: String,
    dir: PathBuf,
}

impl GltfFile {
    /// The parsed document, every accessor of which was checked against its buffer.
    pub fn document(&self) -> &::gltf::Document {
        &self.document
    }

    /// Buffer contents, indexed like `document().buffers()`.
    pub fn buffers(&self) -> &[Vec<u8>] {
        &self.buffers
    }

    /// The file's name as given (for messages).
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The folder external resources are read from.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

/// Reads a `.gltf` or `.glb` file and its buffers, validating everything the samplers and
/// mesh readers rely on.
pub fn read_gltf(path: &Path) -> Result<GltfFile, GltfError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| GltfError::Io { file: file.clone(), source })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    parse_gltf(&bytes, &file, &dir)
}

/// The external files a `.gltf`/`.glb` file at `path` reads (its buffers' and images' URIs,
/// resolved as loading resolves them), without reading them: what a live reload watches
/// besides the file itself. A file that cannot be read or parsed, and URIs loading would
/// refuse, give nothing (loading reports them).
pub fn external_files(path: &Path) -> Vec<PathBuf> {
    let Ok(bytes) = std::fs::read(path) else { return Vec::new() };
    let Ok(gltf) = ::gltf::Gltf::from_slice_without_validation(&bytes) else { return Vec::new() };
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let file = path.display().to_string();
    let buffers = gltf.document.buffers().filter_map(|b| match b.source() {
        ::gltf::buffer::Source::Uri(uri) => Some(uri.to_string()),
        ::gltf::buffer::Source::Bin => None,
    });
    let images = gltf.document.images().filter_map(|i| match i.source() {
        ::gltf::image::Source::Uri { uri, .. } => Some(uri.to_string()),
        ::gltf::image::Source::View { .. } => None,
    });
    let mut out: Vec<PathBuf> = Vec::new();
    for uri in buffers.chain(images).filter(|u| !u.starts_with("data:")) {
        if let Ok(p) = resolve_uri(&uri, &dir, &file, "uri")
            && !out.contains(&p)
        {
            out.push(p);
        }
    }
    out
}

/// Parses glTF bytes (JSON or GLB); `file` names it in errors, `dir` resolves relative URIs.
pub fn parse_gltf(bytes: &[u8], file: &str, dir: &Path) -> Result<GltfFile, GltfError> {
    check_glb_header(bytes, file)?;
    let gltf = ::gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| parse_error(file, e))?;
    let root = gltf.document.as_json();
    for (i, ext) in root.extensions_required.iter().enumerate() {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            let what = match ext.as_str() {
                "KHR_draco_mesh_compression" => " (Draco-compressed meshes)",
                "EXT_meshopt_compression" => " (meshopt-compressed buffers)",
                "KHR_mesh_quantization" => " (quantized vertex attributes)",
                _ => "",
            };
            return Err(GltfError::invalid(
                file,
                format!("extensionsRequired[{i}]"),
                format!("required extension `{ext}`{what} is not supported by kinema"),
            ));
        }
    }
    validate_json(root, file)?;
    let buffers = load_buffers(&gltf.document, gltf.blob, file, dir)?;
    check_views(&gltf.document, &buffers, file)?;
    check_accessors(&gltf.document, &buffers, file)?;
    Ok(GltfFile { document: gltf.document, buffers, file: file.to_string(), dir: dir.to_path_buf() })
}

/// The GLB header's checks the `gltf` crate does not make before using it: a declared length
/// under the 12-byte header makes gltf 1.4.1 subtract with overflow (found by fuzzing).
fn check_glb_header(bytes: &[u8], file: &str) -> Result<(), GltfError> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let Some(header) = bytes.get(..12) else {
        return Err(GltfError::invalid(
            file,
            "GLB container",
            format!("{} bytes, shorter than the 12-byte header", bytes.len()),
        ));
    };
    let word = |i: usize| u32::from_le_bytes([header[i], header[i + 1], header[i + 2], header[i + 3]]);
    let (version, length) = (word(4), word(8));
    if version != 2 {
        return Err(GltfError::invalid(
            file,
            "GLB container",
            format!("version {version}, only 2 is supported"),
        ));
    }
    if length < 12 {
        return Err(GltfError::invalid(
            file,
            "GLB container",
            format!("declared length {length} is shorter than the 12-byte header"),
        ));
    }
    Ok(())
}

/// Checks a document about to be written, as [`parse_gltf`] checks one read: `json` (the
/// `gltf` crate's validation and kinema's) and every view and accessor against `bin`, the
/// one buffer, without copying it.
#[cfg(feature = "export")]
pub(crate) fn check_written(json: &[u8], bin: &[u8], file: &str) -> Result<(), GltfError> {
    let gltf = ::gltf::Gltf::from_slice_without_validation(json).map_err(|e| parse_error(file, e))?;
    validate_json(gltf.document.as_json(), file)?;
    check_views(&gltf.document, &[bin], file)?;
    check_accessors(&gltf.document, &[bin], file)
}

fn parse_error(file: &str, e: ::gltf::Error) -> GltfError {
    match e {
        ::gltf::Error::Deserialize(e) => {
            GltfError::invalid(file, format!("line {} column {}", e.line(), e.column()), e.to_string())
        }
        ::gltf::Error::Binary(e) => GltfError::invalid(file, "GLB container", e.to_string()),
        ::gltf::Error::Io(e) => {
            GltfError::invalid(file, "GLB container", format!("truncated or unreadable: {e}"))
        }
        other => GltfError::invalid(file, "document", other.to_string()),
    }
}

/// Resolves a relative URI inside `dir`, refusing anything that would leave it (`at` names
/// the JSON path in errors).
pub fn resolve_uri(uri: &str, dir: &Path, file: &str, at: &str) -> Result<PathBuf, GltfError> {
    let decoded = percent_encoding::percent_decode_str(uri).decode_utf8().map_err(|_| {
        GltfError::invalid(file, at, format!("URI `{uri}` is not valid UTF-8 after decoding"))
    })?;
    let refuse = |why: &str| GltfError::invalid(file, at, format!("URI `{uri}` {why}; refused"));
    if decoded.contains(':') || decoded.starts_with('/') || decoded.starts_with('\\') {
        return Err(refuse(
            "is absolute or names a scheme kinema does not read (only relative paths and data: URIs)",
        ));
    }
    let rel = Path::new(decoded.as_ref());
    for c in rel.components() {
        match c {
            Component::Normal(_) | Component::CurDir => {}
            _ => return Err(refuse("leaves the model's folder")),
        }
    }
    if decoded.contains('\\') {
        return Err(refuse("contains a backslash (URIs use `/`)"));
    }
    Ok(dir.join(rel))
}

/// Decodes a `data:` URI's payload (base64 or percent-encoded).
pub fn decode_data_uri(uri: &str, file: &str, at: &str) -> Result<Vec<u8>, GltfError> {
    let Some(rest) = uri.strip_prefix("data:") else {
        return Err(GltfError::invalid(file, at, "not a data URI (it does not start with `data:`)"));
    };
    let Some((meta, payload)) = rest.split_once(',') else {
        return Err(GltfError::invalid(file, at, "data URI without a `,`"));
    };
    if meta.ends_with(";base64") {
        base64::engine::general_purpose::STANDARD
            .decode(payload.trim())
            .map_err(|e| GltfError::invalid(file, at, format!("data URI: bad base64: {e}")))
    } else {
        Ok(percent_encoding::percent_decode_str(payload).collect())
    }
}

fn load_buffers(
    doc: &::gltf::Document,
    mut blob: Option<Vec<u8>>,
    file: &str,
    dir: &Path,
) -> Result<Vec<Vec<u8>>, GltfError> {
    let mut out = Vec::with_capacity(doc.buffers().len());
    for buffer in doc.buffers() {
        let at = format!("buffers[{}]", buffer.index());
        let data = match buffer.source() {
            ::gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                GltfError::invalid(file, &at, "refers to the GLB binary chunk, which is missing")
            })?,
            ::gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => decode_data_uri(uri, file, &at)?,
            ::gltf::buffer::Source::Uri(uri) => {
                let path = resolve_uri(uri, dir, file, &format!("{at}.uri"))?;
                std::fs::read(&path).map_err(|e| {
                    GltfError::invalid(
                        file,
                        format!("{at}.uri"),
                        format!("cannot read {}: {e}", path.display()),
                    )
                })?
            }
        };
        if data.len() < buffer.length() {
            return Err(GltfError::invalid(
                file,
                format!("{at}.byteLength"),
                format!("says {} bytes but the data has only {}", buffer.length(), data.len()),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// One component at `b` as `f32`: normalized integers map to `[0, 1]` / `[-1, 1]` as the
/// specification's §3.11 table says (`max(c / 127, -1)` for `i8`, `c / 255` for `u8`, ...).
fn component(b: &[u8], t: DataType, normalized: bool) -> f32 {
    match (t, normalized) {
        (DataType::F32, _) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        (DataType::I8, true) => (b[0] as i8 as f32 / 127.0).max(-1.0),
        (DataType::U8, true) => b[0] as f32 / 255.0,
        (DataType::I16, true) => (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0),
        (DataType::U16, true) => u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
        (DataType::I8, false) => b[0] as i8 as f32,
        (DataType::U8, false) => b[0] as f32,
        (DataType::I16, false) => i16::from_le_bytes([b[0], b[1]]) as f32,
        (DataType::U16, false) => u16::from_le_bytes([b[0], b[1]]) as f32,
        (DataType::U32, _) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
    }
}

impl GltfFile {
    /// An image's encoded bytes and MIME type, from a buffer view, a `data:` URI or a file
    /// beside the model (never outside its folder).
    pub fn image_bytes(&self, img: &::gltf::Image) -> Result<(Vec<u8>, String), GltfError> {
        let at = format!("images[{}]", img.index());
        match img.source() {
            ::gltf::image::Source::View { view, mime_type } => {
                let b = &self.buffers[view.buffer().index()][view.offset()..view.offset() + view.length()];
                Ok((b.to_vec(), mime_type.to_string()))
            }
            ::gltf::image::Source::Uri { uri, mime_type } => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let mime = rest.split([';', ',']).next().unwrap_or("image/png").to_string();
                    Ok((decode_data_uri(uri, &self.file, &at)?, mime_type.map_or(mime, str::to_string)))
                } else {
                    let uri_at = format!("{at}.uri");
                    let p = resolve_uri(uri, &self.dir, &self.file, &uri_at)?;
                    let bytes = std::fs::read(&p).map_err(|e| {
                        GltfError::invalid(&self.file, &uri_at, format!("cannot read {}: {e}", p.display()))
                    })?;
                    let mime =
                        if uri.to_ascii_lowercase().ends_with(".png") { "image/png" } else { "image/jpeg" };
                    Ok((bytes, mime_type.map_or(mime.to_string(), str::to_string)))
                }
            }
        }
    }

    /// Every component of an accessor as `f32` (`count × components` values), whatever its
    /// component type, stride or sparse substitution. Bounds were checked at load.
    pub fn read_floats(&self, acc: &::gltf::Accessor) -> Vec<f32> {
        let width = acc.dimensions().multiplicity();
        let csize = component_size(acc.data_type());
        let count = acc.count();
        let norm = acc.normalized();
        let mut out = vec![0.0f32; count * width];
        if let Some(view) = acc.view() {
            let stride = view.stride().unwrap_or(acc.size());
            let data = &self.buffers[view.buffer().index()][view.offset() + acc.offset()..];
            for (i, o) in out.chunks_mut(width).enumerate() {
                for (j, v) in o.iter_mut().enumerate() {
                    *v = component(&data[i * stride + j * csize..], acc.data_type(), norm);
                }
            }
        }
        if let Some(sparse) = acc.sparse() {
            let iv = sparse.indices();
            let idata = &self.buffers[iv.view().buffer().index()][iv.view().offset() + iv.offset()..];
            let vv = sparse.values();
            let vdata = &self.buffers[vv.view().buffer().index()][vv.view().offset() + vv.offset()..];
            for k in 0..sparse.count() {
                let i = match iv.index_type() {
                    ::gltf::accessor::sparse::IndexType::U8 => idata[k] as usize,
                    ::gltf::accessor::sparse::IndexType::U16 => {
                        u16::from_le_bytes([idata[2 * k], idata[2 * k + 1]]) as usize
                    }
                    ::gltf::accessor::sparse::IndexType::U32 => u32::from_le_bytes([
                        idata[4 * k],
                        idata[4 * k + 1],
                        idata[4 * k + 2],
                        idata[4 * k + 3],
                    ]) as usize,
                };
                for j in 0..width {
                    out[i * width + j] = component(&vdata[(k * width + j) * csize..], acc.data_type(), norm);
                }
            }
        }
        out
    }

    /// An index accessor's values (`u8`/`u16`/`u32` scalars), checked against
    /// `vertex_count`; `at` names it in errors.
    pub fn read_indices(
        &self,
        acc: &::gltf::Accessor,
        vertex_count: usize,
        at: &str,
    ) -> Result<Vec<u32>, GltfError> {
        if acc.dimensions() != ::gltf::accessor::Dimensions::Scalar
            || !matches!(acc.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
        {
            return Err(GltfError::invalid(&self.file, at, "indices must be unsigned integer scalars"));
        }
        let csize = component_size(acc.data_type());
        let mut out = Vec::with_capacity(acc.count());
        let view =
            acc.view().ok_or_else(|| GltfError::invalid(&self.file, at, "indices without a buffer view"))?;
        let stride = view.stride().unwrap_or(csize);
        let data = &self.buffers[view.buffer().index()][view.offset() + acc.offset()..];
        for i in 0..acc.count() {
            let b = &data[i * stride..];
            let v = match acc.data_type() {
                DataType::U8 => b[0] as u32,
                DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as u32,
                _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            };
            if v as usize >= vertex_count {
                return Err(GltfError::invalid(
                    &self.file,
                    format!("{at}[{i}]"),
                    format!("index {v} is beyond the {vertex_count} vertices"),
                ));
            }
            out.push(v);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glb_header_shorter_than_itself_is_refused() {
        // `glTF`, version 55, length 0: the fuzzer's input, and the same with version 2.
        let mut bytes = *b"glTF\x37\0\0\0\0\0\0\0";
        let e = parse_gltf(&bytes, "f.glb", Path::new("")).unwrap_err().to_string();
        assert!(e.contains("GLB container") && e.contains("version 55"), "{e}");
        bytes[4] = 2;
        let e = parse_gltf(&bytes, "f.glb", Path::new("")).unwrap_err().to_string();
        assert!(e.contains("declared length 0"), "{e}");
        let e = parse_gltf(b"glTF\x02\0", "f.glb", Path::new("")).unwrap_err().to_string();
        assert!(e.contains("6 bytes"), "{e}");
    }

    #[test]
    fn external_files_are_the_buffers_and_images_a_gltf_reads() {
        let dir = std::env::temp_dir().join(format!("kinema-external-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let json = r#"{"asset": {"version": "2.0"},
            "buffers": [{"uri": "mesh.bin", "byteLength": 4}, {"uri": "data:application/octet-stream;base64,AAAA", "byteLength": 3}],
            "images": [{"uri": "tex%20ture.png"}, {"uri": "../outside.png"}, {"uri": "mesh.bin"}]}"#;
        let path = dir.join("m.gltf");
        std::fs::write(&path, json).unwrap();
        // Data URIs and refused URIs are not files to watch; duplicates once.
        assert_eq!(external_files(&path), [dir.join("mesh.bin"), dir.join("tex ture.png")]);
        assert!(external_files(&dir.join("missing.gltf")).is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn uris_that_leave_the_folder_are_refused() {
        let dir = Path::new("/models/a");
        assert_eq!(resolve_uri("b%20c.bin", dir, "f", "x").unwrap(), Path::new("/models/a/b c.bin"));
        assert_eq!(resolve_uri("sub/b.bin", dir, "f", "x").unwrap(), Path::new("/models/a/sub/b.bin"));
        for bad in [
            "../b.bin",
            "sub/../../b.bin",
            "/etc/passwd",
            "%2e%2e/b.bin",
            "file:///etc/passwd",
            "C:/x.bin",
            "http://h/x",
        ] {
            let e = resolve_uri(bad, dir, "f.gltf", "buffers[0].uri").unwrap_err().to_string();
            assert!(e.starts_with("f.gltf: buffers[0].uri: URI"), "{bad}: {e}");
            assert!(e.contains("refused"), "{e}");
        }
    }

    #[test]
    fn data_uris_decode() {
        assert_eq!(
            decode_data_uri("data:application/octet-stream;base64,AAEC", "f", "x").unwrap(),
            vec![0, 1, 2]
        );
        assert!(decode_data_uri("data:application/octet-stream;base64,@@", "f", "x").is_err());
        assert!(decode_data_uri("data:nocomma", "f", "x").is_err());
    }
}
