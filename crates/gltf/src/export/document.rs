//! The exported document: gltf-json's typed structs plus one binary buffer, the accessors
//! and views written into it, and the one channel writer every animated property goes
//! through. Serialized as GLB by the `gltf` crate's writer, or as `.gltf` with the buffer
//! embedded or beside it.

use std::borrow::Cow;

use gltf::json::accessor::{ComponentType, GenericComponentType, Type};
use gltf::json::animation::{Interpolation as GjInterpolation, Property as GjProperty};
use gltf::json::buffer::Target;
use gltf::json::validation::{Checked::Valid, USize64};
use gltf::json::{self as gj, Index};

use crate::clip::{Channel, Interpolation, Property};

/// GLB stores lengths in 32 bits: a file beyond this is refused before it is written.
pub const GLB_LIMIT: u64 = u32::MAX as u64;

/// A document being built: the JSON root and the binary chunk.
#[derive(Clone, Debug)]
pub(crate) struct Document {
    pub(crate) root: gj::Root,
    pub(crate) bin: Vec<u8>,
}

impl Document {
    /// An empty document naming `generator`.
    pub(crate) fn new(generator: &str) -> Self {
        let mut root = gj::Root::default();
        root.asset.generator = Some(generator.to_string());
        Document { root, bin: Vec::new() }
    }

    /// A buffer view over bytes appended by `write` (4-byte aligned).
    pub(crate) fn view(
        &mut self,
        target: Option<Target>,
        write: impl FnOnce(&mut Vec<u8>),
    ) -> Index<gj::buffer::View> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        write(&mut self.bin);
        let view = gj::buffer::View {
            buffer: Index::new(0),
            byte_length: USize64::from(self.bin.len() - offset),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: target.map(Valid),
            extensions: None,
            extras: Default::default(),
        };
        self.root.push(view)
    }

    /// A view of raw bytes (an image).
    pub(crate) fn bytes(&mut self, bytes: &[u8]) -> Index<gj::buffer::View> {
        self.view(None, |bin| bin.extend_from_slice(bytes))
    }

    /// An `f32` accessor of `ty` over `data`; with `min_max` its bounds are recorded (required
    /// for POSITION and for animation inputs).
    pub(crate) fn floats(
        &mut self,
        data: &[f32],
        ty: Type,
        target: Option<Target>,
        min_max: bool,
    ) -> Index<gj::Accessor> {
        let width = ty.multiplicity();
        let view = self.view(target, |bin| {
            bin.reserve(4 * data.len());
            for f in data {
                bin.extend_from_slice(&f.to_le_bytes());
            }
        });
        let (min, max) = if min_max {
            let mut lo = vec![f32::INFINITY; width];
            let mut hi = vec![f32::NEG_INFINITY; width];
            for c in data.chunks_exact(width) {
                for j in 0..width {
                    lo[j] = lo[j].min(c[j]);
                    hi[j] = hi[j].max(c[j]);
                }
            }
            (Some(gj::Value::from(lo)), Some(gj::Value::from(hi)))
        } else {
            (None, None)
        };
        self.root.push(accessor(view, ComponentType::F32, data.len() / width, ty, min, max))
    }

    /// A JOINTS_n accessor: four `u16` joint indices a vertex.
    pub(crate) fn joints(&mut self, joints: &[[u16; 4]]) -> Index<gj::Accessor> {
        let view = self.view(Some(Target::ArrayBuffer), |bin| {
            bin.reserve(8 * joints.len());
            for j in joints.iter().flatten() {
                bin.extend_from_slice(&j.to_le_bytes());
            }
        });
        self.root.push(accessor(view, ComponentType::U16, joints.len(), Type::Vec4, None, None))
    }

    /// A triangle index accessor: `u16` when the vertices allow, else `u32`.
    pub(crate) fn indices(&mut self, idx: &[u32], vertex_count: usize) -> Index<gj::Accessor> {
        let small = vertex_count <= u16::MAX as usize;
        let view = self.view(Some(Target::ElementArrayBuffer), |bin| {
            for &i in idx {
                if small {
                    bin.extend_from_slice(&(i as u16).to_le_bytes());
                } else {
                    bin.extend_from_slice(&i.to_le_bytes());
                }
            }
        });
        let ct = if small { ComponentType::U16 } else { ComponentType::U32 };
        self.root.push(accessor(view, ct, idx.len(), Type::Scalar, None, None))
    }

    /// Records the one buffer (its length; no URI: the GLB's own chunk). Called once the
    /// binary data is complete, before [`Self::json`].
    pub(crate) fn seal(&mut self) {
        self.root.buffers = vec![gj::Buffer {
            byte_length: USize64::from(self.bin.len()),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        }];
    }

    /// The JSON text with the buffer given `uri` (none: the GLB's own chunk; the root is
    /// serialized as it is, only a URI costs a copy of it).
    pub(crate) fn json(&self, uri: Option<String>) -> Result<Vec<u8>, String> {
        debug_assert_eq!(self.root.buffers.len(), 1, "the document is sealed");
        match uri {
            None => self.root.to_vec(),
            Some(uri) => {
                let mut root = self.root.clone();
                root.buffers[0].uri = Some(uri);
                root.to_vec()
            }
        }
        .map_err(|e| e.to_string())
    }

    /// Writes the `.glb` file with JSON chunk `json` to `w` with the `gltf` crate's GLB
    /// writer, streaming the binary chunk (no copy of it is made).
    pub(crate) fn write_glb(&self, json: &[u8], w: &mut dyn std::io::Write) -> std::io::Result<()> {
        let size = glb_size(json.len(), self.bin.len());
        if size > GLB_LIMIT {
            return Err(std::io::Error::other(format!("{size} bytes is beyond GLB's 4 GiB limit")));
        }
        let glb = gltf::binary::Glb {
            header: gltf::binary::Header { magic: *b"glTF", version: 2, length: size as u32 },
            json: Cow::Borrowed(json),
            bin: Some(Cow::Borrowed(&self.bin)),
        };
        glb.to_writer(w).map_err(|e| match e {
            gltf::Error::Io(e) => e,
            other => std::io::Error::other(other.to_string()),
        })
    }

    /// The `.glb` file in memory, with JSON chunk `json`.
    pub(crate) fn glb(&self, json: &[u8]) -> std::io::Result<Vec<u8>> {
        let mut out = Vec::with_capacity(self.bin.len() + json.len() + 64);
        self.write_glb(json, &mut out)?;
        Ok(out)
    }
}

/// Bytes of a GLB with a JSON chunk of `json` and a binary chunk of `bin` bytes (headers and
/// padding included).
pub(crate) fn glb_size(json: usize, bin: usize) -> u64 {
    12 + 8 + (json as u64).next_multiple_of(4) + 8 + (bin as u64).next_multiple_of(4)
}

fn accessor(
    view: Index<gj::buffer::View>,
    ct: ComponentType,
    count: usize,
    ty: Type,
    min: Option<gj::Value>,
    max: Option<gj::Value>,
) -> gj::Accessor {
    gj::Accessor {
        buffer_view: Some(view),
        byte_offset: None,
        count: USize64::from(count),
        component_type: Valid(GenericComponentType(ct)),
        extensions: None,
        extras: Default::default(),
        type_: Valid(ty),
        min,
        max,
        name: None,
        normalized: false,
        sparse: None,
    }
}

/// The samplers and channels of one animation being written.
#[derive(Default)]
pub(crate) struct AnimationWriter {
    samplers: Vec<gj::animation::Sampler>,
    channels: Vec<gj::animation::Channel>,
}

impl AnimationWriter {
    /// Writes one channel (input and output accessors, sampler, channel) targeting `node`.
    /// Every target path of glTF has its own arm; the channel was checked when it was built
    /// ([`Channel::new`] refuses what a player could not read).
    pub(crate) fn add(&mut self, doc: &mut Document, node: Index<gj::Node>, channel: &Channel) {
        let (ty, path) = match channel.property() {
            Property::Translation => (Type::Vec3, GjProperty::Translation),
            Property::Rotation => (Type::Vec4, GjProperty::Rotation),
            Property::Scale => (Type::Vec3, GjProperty::Scale),
            Property::Weights => (Type::Scalar, GjProperty::MorphTargetWeights),
        };
        let interpolation = match channel.interpolation() {
            Interpolation::CubicSpline => GjInterpolation::CubicSpline,
            Interpolation::Step => GjInterpolation::Step,
            Interpolation::Linear => GjInterpolation::Linear,
        };
        let input = doc.floats(channel.times(), Type::Scalar, None, true);
        let output = doc.floats(channel.values(), ty, None, false);
        let sampler = Index::push(
            &mut self.samplers,
            gj::animation::Sampler {
                extensions: None,
                extras: Default::default(),
                input,
                interpolation: Valid(interpolation),
                output,
            },
        );
        self.channels.push(gj::animation::Channel {
            sampler,
            target: gj::animation::Target {
                extensions: None,
                extras: Default::default(),
                node,
                path: Valid(path),
            },
            extensions: None,
            extras: Default::default(),
        });
    }

    /// The animation, named `name`, when it has any channel.
    pub(crate) fn finish(self, name: &str) -> Option<gj::Animation> {
        (!self.channels.is_empty()).then(|| gj::Animation {
            extensions: None,
            extras: Default::default(),
            channels: self.channels,
            name: Some(name.to_string()),
            samplers: self.samplers,
        })
    }
}
