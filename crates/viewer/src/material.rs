//! Materials on the CPU: glTF 2.0 metallic-roughness, as the renderer's PBR shader reads them.
//!
//! Every texture of the core specification (base colour, metallic-roughness, normal,
//! occlusion, emissive) with its factor, its UV set (`TEXCOORD_0`/`_1`), its sampler (wrap and
//! filter modes) and its `KHR_texture_transform`; the alpha mode (OPAQUE, MASK with its cutoff,
//! BLEND); `doubleSided`; `KHR_materials_unlit`; `KHR_materials_emissive_strength` (folded into
//! the emissive factor). Base colour and emissive images are sRGB, the others linear: the
//! slot, not the image, decides, so [`TextureRef::srgb`] says how to sample it.

use glam::{Vec2, Vec3};

/// How a material's alpha is used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaMode {
    /// Alpha ignored: fully opaque.
    Opaque,
    /// Fragments with alpha below `cutoff` are discarded, the rest opaque.
    Mask {
        /// The cutoff (glTF default 0.5).
        cutoff: f32,
    },
    /// Blended over what is behind (drawn after the opaque geometry, back to front).
    Blend,
}

/// A sampler's wrap mode along one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wrap {
    /// REPEAT (glTF's default).
    Repeat,
    /// MIRRORED_REPEAT.
    Mirror,
    /// CLAMP_TO_EDGE.
    Clamp,
}

/// A glTF sampler: wrap modes, filters, and whether mipmaps are used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SamplerSpec {
    /// Wrap along u (glTF `wrapS`).
    pub wrap_u: Wrap,
    /// Wrap along v (glTF `wrapT`).
    pub wrap_v: Wrap,
    /// Linear (else nearest) magnification.
    pub mag_linear: bool,
    /// Linear (else nearest) minification within a level.
    pub min_linear: bool,
    /// Mipmaps: `None` samples level 0 only, `Some(linear)` blends levels when `linear`.
    pub mipmaps: Option<bool>,
}

impl Default for SamplerSpec {
    /// What a texture without a sampler gets: repeat, trilinear (the specification leaves
    /// filtering to the implementation; glTF viewers use trilinear).
    fn default() -> Self {
        SamplerSpec {
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
            mag_linear: true,
            min_linear: true,
            mipmaps: Some(true),
        }
    }
}

/// `KHR_texture_transform`: `uv' = T · R · S · (u, v, 1)`, with `T` the offset, `R` the
/// rotation by `rotation` radians (counter-clockwise in UV space, as the extension defines:
/// `[cos sin; −sin cos]`) and `S` the scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    /// Offset.
    pub offset: Vec2,
    /// Rotation, radians.
    pub rotation: f32,
    /// Scale.
    pub scale: Vec2,
}

impl Default for UvTransform {
    fn default() -> Self {
        UvTransform { offset: Vec2::ZERO, rotation: 0.0, scale: Vec2::ONE }
    }
}

impl UvTransform {
    /// The two rows of the 2×3 affine matrix `T · R · S`.
    #[must_use]
    pub fn rows(&self) -> [[f32; 3]; 2] {
        let (s, c) = self.rotation.sin_cos();
        let (sx, sy) = (self.scale.x, self.scale.y);
        [[c * sx, s * sy, self.offset.x], [-s * sx, c * sy, self.offset.y]]
    }

    /// Applies the transform to `uv`.
    #[must_use]
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let [a, b] = self.rows();
        Vec2::new(a[0] * uv.x + a[1] * uv.y + a[2], b[0] * uv.x + b[1] * uv.y + b[2])
    }
}

/// A texture a material samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureRef {
    /// Index into the model's decoded images.
    pub image: usize,
    /// Whether the slot stores sRGB colour (base colour, emissive) rather than linear data.
    pub srgb: bool,
    /// The UV set read (0 or 1; `KHR_texture_transform` may override the info's).
    pub texcoord: u32,
    /// Sampler.
    pub sampler: SamplerSpec,
    /// UV transform.
    pub transform: UvTransform,
}

/// A glTF metallic-roughness material (factors in linear space).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Base colour factor, linear RGBA.
    pub base_color: [f32; 4],
    /// Base colour texture (sRGB).
    pub base_color_texture: Option<TextureRef>,
    /// Metalness factor.
    pub metallic: f32,
    /// Perceptual roughness factor.
    pub roughness: f32,
    /// Metallic (B) and roughness (G) texture.
    pub metallic_roughness_texture: Option<TextureRef>,
    /// Tangent-space normal map.
    pub normal_texture: Option<TextureRef>,
    /// Scale of the normal map's X and Y.
    pub normal_scale: f32,
    /// Ambient occlusion (R).
    pub occlusion_texture: Option<TextureRef>,
    /// How much of the occlusion applies.
    pub occlusion_strength: f32,
    /// Emissive factor times `KHR_materials_emissive_strength`, linear RGB.
    pub emissive: [f32; 3],
    /// Emissive texture (sRGB).
    pub emissive_texture: Option<TextureRef>,
    /// Alpha mode.
    pub alpha: AlphaMode,
    /// Whether back faces are drawn (lit with the flipped normal).
    pub double_sided: bool,
    /// `KHR_materials_unlit`: base colour only, no lighting.
    pub unlit: bool,
}

impl Default for Material {
    /// The glTF default material: white, fully metallic and rough, single-sided.
    fn default() -> Self {
        Material {
            base_color: [1.0; 4],
            base_color_texture: None,
            metallic: 1.0,
            roughness: 1.0,
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            occlusion_texture: None,
            occlusion_strength: 1.0,
            emissive: [0.0; 3],
            emissive_texture: None,
            alpha: AlphaMode::Opaque,
            double_sided: false,
            unlit: false,
        }
    }
}

impl Material {
    /// A dielectric of colour `color` (linear RGB), double-sided: kinema's built-in shapes.
    #[must_use]
    pub fn plastic(color: Vec3) -> Material {
        Material {
            base_color: color.extend(1.0).to_array(),
            metallic: 0.0,
            roughness: 0.45,
            double_sided: true,
            ..Material::default()
        }
    }

    /// The material of glTF material `mat`; `image_of` maps a glTF image index to the model's
    /// decoded image (`None`: not decoded, the slot falls back to its neutral value).
    #[must_use]
    pub fn from_gltf(mat: &gltf::Material, image_of: &[Option<usize>]) -> Material {
        let pbr = mat.pbr_metallic_roughness();
        let info = |i: Option<gltf::texture::Info>, srgb: bool| {
            let i = i?;
            texture_ref(&i.texture(), i.tex_coord(), i.extensions(), srgb, image_of)
        };
        let normal = mat.normal_texture();
        let occlusion = mat.occlusion_texture();
        let strength = mat.emissive_strength().unwrap_or(1.0);
        Material {
            base_color: pbr.base_color_factor(),
            base_color_texture: info(pbr.base_color_texture(), true),
            metallic: pbr.metallic_factor(),
            roughness: pbr.roughness_factor(),
            metallic_roughness_texture: info(pbr.metallic_roughness_texture(), false),
            normal_scale: normal.as_ref().map_or(1.0, gltf::material::NormalTexture::scale),
            normal_texture: normal
                .as_ref()
                .and_then(|n| texture_ref(&n.texture(), n.tex_coord(), n.extensions(), false, image_of)),
            occlusion_strength: occlusion.as_ref().map_or(1.0, gltf::material::OcclusionTexture::strength),
            occlusion_texture: occlusion
                .as_ref()
                .and_then(|o| texture_ref(&o.texture(), o.tex_coord(), o.extensions(), false, image_of)),
            emissive: mat.emissive_factor().map(|c| c * strength),
            emissive_texture: info(mat.emissive_texture(), true),
            alpha: match mat.alpha_mode() {
                gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                gltf::material::AlphaMode::Mask => {
                    AlphaMode::Mask { cutoff: mat.alpha_cutoff().unwrap_or(0.5) }
                }
                gltf::material::AlphaMode::Blend => AlphaMode::Blend,
            },
            double_sided: mat.double_sided(),
            unlit: mat.unlit(),
        }
    }

    /// The textures the material samples, in the shader's slot order (base colour,
    /// metallic-roughness, normal, occlusion, emissive).
    #[must_use]
    pub fn slots(&self) -> [Option<TextureRef>; 5] {
        [
            self.base_color_texture,
            self.metallic_roughness_texture,
            self.normal_texture,
            self.occlusion_texture,
            self.emissive_texture,
        ]
    }
}

/// A texture slot: the image, UV set, sampler and transform (`KHR_texture_transform`, read
/// from the texture info's extensions, which core and normal/occlusion infos share).
fn texture_ref(
    tex: &gltf::Texture,
    tex_coord: u32,
    extensions: Option<&serde_json::Map<String, serde_json::Value>>,
    srgb: bool,
    image_of: &[Option<usize>],
) -> Option<TextureRef> {
    let image = image_of.get(tex.source().index()).copied().flatten()?;
    let mut transform = UvTransform::default();
    let mut texcoord = tex_coord;
    if let Some(t) = extensions.and_then(|e| e.get("KHR_texture_transform")) {
        let pair = |key: &str, default: Vec2| {
            t.get(key)
                .and_then(|v| v.as_array())
                .filter(|a| a.len() == 2)
                .and_then(|a| Some(Vec2::new(a[0].as_f64()? as f32, a[1].as_f64()? as f32)))
                .unwrap_or(default)
        };
        transform = UvTransform {
            offset: pair("offset", Vec2::ZERO),
            rotation: t.get("rotation").and_then(serde_json::Value::as_f64).unwrap_or(0.0) as f32,
            scale: pair("scale", Vec2::ONE),
        };
        if let Some(c) = t.get("texCoord").and_then(serde_json::Value::as_u64) {
            texcoord = c as u32;
        }
    }
    Some(TextureRef {
        image,
        srgb,
        texcoord: texcoord.min(1),
        sampler: sampler_spec(&tex.sampler()),
        transform,
    })
}

fn sampler_spec(s: &gltf::texture::Sampler) -> SamplerSpec {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |w| match w {
        WrappingMode::ClampToEdge => Wrap::Clamp,
        WrappingMode::MirroredRepeat => Wrap::Mirror,
        WrappingMode::Repeat => Wrap::Repeat,
    };
    let (min_linear, mipmaps) = match s.min_filter() {
        None => (true, Some(true)),
        Some(MinFilter::Nearest) => (false, None),
        Some(MinFilter::Linear) => (true, None),
        Some(MinFilter::NearestMipmapNearest) => (false, Some(false)),
        Some(MinFilter::LinearMipmapNearest) => (true, Some(false)),
        Some(MinFilter::NearestMipmapLinear) => (false, Some(true)),
        Some(MinFilter::LinearMipmapLinear) => (true, Some(true)),
    };
    SamplerSpec {
        wrap_u: wrap(s.wrap_s()),
        wrap_v: wrap(s.wrap_t()),
        mag_linear: !matches!(s.mag_filter(), Some(MagFilter::Nearest)),
        min_linear,
        mipmaps,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texture_transform_follows_the_extension() {
        // The extension's own example: offset (0, 1), rotation π/2, scale (0.5, 0.5).
        let t = UvTransform {
            offset: Vec2::new(0.0, 1.0),
            rotation: std::f32::consts::FRAC_PI_2,
            scale: Vec2::splat(0.5),
        };
        // S: (1, 0) -> (0.5, 0); R: -> (0, -0.5); T: -> (0, 0.5).
        assert!(t.apply(Vec2::new(1.0, 0.0)).abs_diff_eq(Vec2::new(0.0, 0.5), 1e-6));
        assert_eq!(UvTransform::default().apply(Vec2::new(0.3, 0.7)), Vec2::new(0.3, 0.7));
    }

    #[test]
    fn defaults_are_the_specifications() {
        let m = Material::default();
        assert_eq!((m.metallic, m.roughness, m.alpha, m.double_sided), (1.0, 1.0, AlphaMode::Opaque, false));
    }
}
