//! What is checked of a glTF document before any of its data is read: the JSON beyond what
//! the `gltf` crate validates, every buffer view against its buffer and every accessor
//! (sparse parts included) against its view, with checked arithmetic.

use ::gltf::accessor::DataType;
use ::gltf::json;

use crate::error::GltfError;

pub(crate) fn validate_json(root: &json::Root, file: &str) -> Result<(), GltfError> {
    use json::validation::Validate;
    // gltf-json 1.4 indexes a primitive's POSITION accessor before checking the index
    // (a panic, found by fuzzing): check every attribute index first.
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &prim.attributes {
                if index.value() >= root.accessors.len() {
                    let name = match semantic {
                        json::validation::Checked::Valid(s) => s.to_string(),
                        json::validation::Checked::Invalid => "?".into(),
                    };
                    return Err(GltfError::invalid(
                        file,
                        format!("meshes[{m}].primitives[{p}].attributes.{name}"),
                        format!(
                            "accessor {} does not exist ({} accessors)",
                            index.value(),
                            root.accessors.len()
                        ),
                    ));
                }
            }
        }
    }
    let mut first: Option<(String, String)> = None;
    let mut count = 0usize;
    root.validate(root, json::Path::new, &mut |path, error| {
        // Required extensions were checked against kinema's own list above.
        if path().to_string().starts_with("extensionsRequired") {
            return;
        }
        count += 1;
        if first.is_none() {
            first = Some((path().to_string(), error.to_string()));
        }
    });
    // gltf-json 1.4 does not check animation targets; the document accessors unwrap them.
    for (a, anim) in root.animations.iter().enumerate() {
        for (c, ch) in anim.channels.iter().enumerate() {
            if matches!(ch.target.path, json::validation::Checked::Invalid) && first.is_none() {
                // Found by fuzzing: the document accessor unwraps an unknown path.
                count += 1;
                first = Some((
                    format!("animations[{a}].channels[{c}].target.path"),
                    "not one of translation, rotation, scale, weights".into(),
                ));
            }
            if ch.target.node.value() >= root.nodes.len() && first.is_none() {
                count += 1;
                first = Some((
                    format!("animations[{a}].channels[{c}].target.node"),
                    format!("node {} does not exist ({} nodes)", ch.target.node.value(), root.nodes.len()),
                ));
            }
        }
    }
    match first {
        None => Ok(()),
        Some((at, message)) => {
            let more = if count > 1 { format!(" (and {} more problems)", count - 1) } else { String::new() };
            Err(GltfError::invalid(file, at, format!("{message}{more}")))
        }
    }
}

pub(crate) fn check_views<B: AsRef<[u8]>>(
    doc: &::gltf::Document,
    buffers: &[B],
    file: &str,
) -> Result<(), GltfError> {
    for view in doc.views() {
        let len = buffers[view.buffer().index()].as_ref().len().min(view.buffer().length());
        let end = view.offset().checked_add(view.length());
        if end.is_none_or(|e| e > len) {
            return Err(GltfError::invalid(
                file,
                format!("bufferViews[{}]", view.index()),
                format!(
                    "byteOffset {} + byteLength {} is beyond buffers[{}] ({} bytes)",
                    view.offset(),
                    view.length(),
                    view.buffer().index(),
                    len
                ),
            ));
        }
        if let Some(stride) = view.stride()
            && !(4..=252).contains(&stride)
        {
            return Err(GltfError::invalid(
                file,
                format!("bufferViews[{}].byteStride", view.index()),
                format!("{stride} is outside 4..=252"),
            ));
        }
    }
    Ok(())
}

pub(crate) fn component_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

/// Checks that `count` elements of `elem` bytes at `offset` with `stride` fit in `len` bytes.
fn fits(count: usize, elem: usize, stride: usize, offset: usize, len: usize) -> bool {
    count
        .checked_sub(1)
        .and_then(|c| c.checked_mul(stride))
        .and_then(|x| x.checked_add(elem))
        .and_then(|x| x.checked_add(offset))
        .is_some_and(|end| end <= len)
}

/// The most elements an accessor without a buffer view may claim.
const MAX_VIEWLESS: usize = 1 << 24;

pub(crate) fn check_accessors<B: AsRef<[u8]>>(
    doc: &::gltf::Document,
    buffers: &[B],
    file: &str,
) -> Result<(), GltfError> {
    for acc in doc.accessors() {
        let at = format!("accessors[{}]", acc.index());
        let err = |m: String| GltfError::invalid(file, &at, m);
        let count = acc.count();
        if count == 0 {
            return Err(err("count is 0 (must be at least 1)".into()));
        }
        let elem = acc.size();
        if acc.view().is_none() && count > MAX_VIEWLESS {
            // An accessor without a buffer view is zeros (plus sparse values): its count is
            // not backed by any bytes, so cap it instead of allocating what a header claims.
            return Err(err(format!(
                "count {count} without a bufferView (all zeros) is beyond kinema's limit of {MAX_VIEWLESS}"
            )));
        }
        if let Some(view) = acc.view() {
            let stride = view.stride().unwrap_or(elem);
            if stride < elem {
                return Err(err(format!(
                    "bufferViews[{}].byteStride {stride} is smaller than the element ({elem} bytes)",
                    view.index()
                )));
            }
            if !fits(count, elem, stride, acc.offset(), view.length()) {
                return Err(err(format!(
                    "count {count} × stride {stride} from byteOffset {} does not fit in bufferViews[{}] ({} bytes)",
                    acc.offset(),
                    view.index(),
                    view.length()
                )));
            }
            if acc.offset() % component_size(acc.data_type()) != 0 {
                return Err(err(format!(
                    "byteOffset {} is not a multiple of the component size",
                    acc.offset()
                )));
            }
        }
        if let Some(sparse) = acc.sparse() {
            let n = sparse.count();
            if n == 0 || n > count {
                return Err(err(format!("sparse.count {n} must be in 1..={count}")));
            }
            let iv = sparse.indices();
            let isize_ = match iv.index_type() {
                ::gltf::accessor::sparse::IndexType::U8 => 1,
                ::gltf::accessor::sparse::IndexType::U16 => 2,
                ::gltf::accessor::sparse::IndexType::U32 => 4,
            };
            let view = iv.view();
            if !fits(n, isize_, isize_, iv.offset(), view.length()) {
                return Err(GltfError::invalid(
                    file,
                    format!("{at}.sparse.indices"),
                    "does not fit in its buffer view",
                ));
            }
            let vv = sparse.values();
            if !fits(n, elem, elem, vv.offset(), vv.view().length()) {
                return Err(GltfError::invalid(
                    file,
                    format!("{at}.sparse.values"),
                    "does not fit in its buffer view",
                ));
            }
            let data = &buffers[view.buffer().index()].as_ref()[view.offset() + iv.offset()..];
            let mut last: Option<u64> = None;
            for k in 0..n {
                let b = &data[k * isize_..(k + 1) * isize_];
                let idx = match isize_ {
                    1 => b[0] as u64,
                    2 => u16::from_le_bytes([b[0], b[1]]) as u64,
                    _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as u64,
                };
                if idx >= count as u64 || last.is_some_and(|l| idx <= l) {
                    return Err(GltfError::invalid(
                        file,
                        format!("{at}.sparse.indices[{k}]"),
                        format!("index {idx} must be below count {count} and above the previous index"),
                    ));
                }
                last = Some(idx);
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_uses_checked_arithmetic() {
        assert!(fits(3, 4, 4, 0, 12));
        assert!(!fits(3, 4, 4, 1, 12));
        assert!(!fits(usize::MAX, 4, 4, 0, 12));
        assert!(!fits(0, 4, 4, 0, 12));
    }
}
