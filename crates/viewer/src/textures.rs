//! Textures on the GPU: images uploaded with a full mip chain (box-filtered on the CPU, in
//! linear light for sRGB images), samplers made from glTF sampler settings, and the 1×1
//! neutral textures that stand in for absent or undecodable ones.

use std::borrow::Cow;
use std::collections::HashMap;

use wgpu::util::DeviceExt;

use crate::gpu::GpuContext;
use crate::material::{SamplerSpec, Wrap};

/// sRGB-encoded byte to linear light.
fn srgb_to_linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.040_45 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// Linear light to an sRGB-encoded byte.
fn linear_to_srgb(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0 + 0.5) as u8
}

/// The mip levels below `level0` (`w × h` RGBA8), each half the one before (odd edges
/// rounded down, at least 1), every texel the mean of the 2×2 (or 1×2) texels above it.
/// sRGB colour channels are averaged in linear light; alpha and linear data as stored.
#[must_use]
pub fn mip_chain(level0: &[u8], (w, h): (u32, u32), srgb: bool) -> Vec<(Vec<u8>, (u32, u32))> {
    let lut: Vec<f32> = (0..=255u8).map(srgb_to_linear).collect();
    let mut levels = Vec::new();
    let (mut src, mut size) = (level0.to_vec(), (w, h));
    while size.0 > 1 || size.1 > 1 {
        let next = ((size.0 / 2).max(1), (size.1 / 2).max(1));
        let mut out = vec![0u8; (next.0 * next.1 * 4) as usize];
        for y in 0..next.1 {
            for x in 0..next.0 {
                let xs = [(2 * x).min(size.0 - 1), (2 * x + 1).min(size.0 - 1)];
                let ys = [(2 * y).min(size.1 - 1), (2 * y + 1).min(size.1 - 1)];
                for ch in 0..4 {
                    let mut sum = 0.0;
                    for &sy in &ys {
                        for &sx in &xs {
                            let v = src[((sy * size.0 + sx) * 4 + ch) as usize];
                            sum += if srgb && ch < 3 { lut[v as usize] } else { f32::from(v) };
                        }
                    }
                    let mean = sum / 4.0;
                    out[((y * next.0 + x) * 4 + ch) as usize] =
                        if srgb && ch < 3 { linear_to_srgb(mean) } else { (mean + 0.5) as u8 };
                }
            }
        }
        levels.push((out.clone(), next));
        (src, size) = (out, next);
    }
    levels
}

/// Uploads an RGBA8 image (sRGB or linear) with its mip chain.
pub fn upload(ctx: &GpuContext, img: &image::RgbaImage, srgb: bool, label: &str) -> wgpu::TextureView {
    let (w, h) = (img.width().max(1), img.height().max(1));
    let chain = mip_chain(img.as_raw(), (w, h), srgb);
    let mut data = img.as_raw().clone();
    for (level, _) in &chain {
        data.extend_from_slice(level);
    }
    let format = if srgb { wgpu::TextureFormat::Rgba8UnormSrgb } else { wgpu::TextureFormat::Rgba8Unorm };
    let tex = ctx.device.create_texture_with_data(
        &ctx.queue,
        &wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
            mip_level_count: chain.len() as u32 + 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &data,
    );
    tex.create_view(&wgpu::TextureViewDescriptor::default())
}

/// `img` as the device can hold it: itself (borrowed, not copied) when both sides are within
/// `limit` texels, else downscaled (aspect kept) to fit, with the warning to show.
pub fn fit_to_limit(img: &image::RgbaImage, limit: u32) -> (Cow<'_, image::RgbaImage>, Option<String>) {
    if img.width() <= limit && img.height() <= limit {
        return (Cow::Borrowed(img), None);
    }
    let s = limit as f32 / img.width().max(img.height()) as f32;
    let (w, h) = (
        ((img.width() as f32 * s) as u32).clamp(1, limit),
        ((img.height() as f32 * s) as u32).clamp(1, limit),
    );
    let warning = format!(
        "is {}×{}, over this device's {limit}-texel limit; drawn at {w}×{h}",
        img.width(),
        img.height()
    );
    (Cow::Owned(image::imageops::resize(img, w, h, image::imageops::FilterType::Triangle)), Some(warning))
}

/// A 1×1 texture of one RGBA8 value.
pub fn solid(ctx: &GpuContext, rgba: [u8; 4], srgb: bool, label: &str) -> wgpu::TextureView {
    upload(ctx, &image::RgbaImage::from_pixel(1, 1, image::Rgba(rgba)), srgb, label)
}

/// Samplers by their glTF settings, made once each.
#[derive(Default)]
pub struct SamplerCache {
    made: HashMap<SamplerSpec, wgpu::Sampler>,
}

impl SamplerCache {
    /// The sampler for `spec`.
    pub fn get(&mut self, device: &wgpu::Device, spec: SamplerSpec) -> &wgpu::Sampler {
        self.made.entry(spec).or_insert_with(|| {
            let wrap = |w| match w {
                Wrap::Repeat => wgpu::AddressMode::Repeat,
                Wrap::Mirror => wgpu::AddressMode::MirrorRepeat,
                Wrap::Clamp => wgpu::AddressMode::ClampToEdge,
            };
            let filter = |linear| if linear { wgpu::FilterMode::Linear } else { wgpu::FilterMode::Nearest };
            let mip = if spec.mipmaps == Some(true) {
                wgpu::MipmapFilterMode::Linear
            } else {
                wgpu::MipmapFilterMode::Nearest
            };
            device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("material"),
                address_mode_u: wrap(spec.wrap_u),
                address_mode_v: wrap(spec.wrap_v),
                mag_filter: filter(spec.mag_linear),
                min_filter: filter(spec.min_linear),
                mipmap_filter: mip,
                lod_max_clamp: if spec.mipmaps.is_some() { 32.0 } else { 0.0 },
                ..Default::default()
            })
        })
    }
}

/// The environment's textures (environment.rs): the prefiltered specular cube (RGBA16F)
/// and the BRDF table (RGBA8, A and B in R and G).
pub fn upload_ibl(ctx: &GpuContext, ibl: &crate::environment::Ibl) -> (wgpu::TextureView, wgpu::TextureView) {
    let mut data: Vec<half::f16> = Vec::new();
    // Layer-major: every level of face 0, then face 1, ...
    for face in 0..6 {
        for level in &ibl.specular {
            for t in &level[face] {
                data.extend([t.x, t.y, t.z, 1.0].map(half::f16::from_f32));
            }
        }
    }
    let cube = ctx.device.create_texture_with_data(
        &ctx.queue,
        &wgpu::TextureDescriptor {
            label: Some("environment specular"),
            size: wgpu::Extent3d { width: ibl.face_size, height: ibl.face_size, depth_or_array_layers: 6 },
            mip_level_count: ibl.specular.len() as u32,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba16Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        bytemuck::cast_slice(&data),
    );
    let cube_view = cube.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::Cube),
        ..Default::default()
    });
    let lut: Vec<u8> = ibl
        .brdf
        .iter()
        .flat_map(|[a, b]| {
            [(a.clamp(0.0, 1.0) * 255.0 + 0.5) as u8, (b.clamp(0.0, 1.0) * 255.0 + 0.5) as u8, 0, 255]
        })
        .collect();
    let lut_tex = ctx.device.create_texture_with_data(
        &ctx.queue,
        &wgpu::TextureDescriptor {
            label: Some("brdf table"),
            size: wgpu::Extent3d { width: ibl.brdf_size, height: ibl.brdf_size, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &lut,
    );
    (cube_view, lut_tex.create_view(&wgpu::TextureViewDescriptor::default()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_over_the_device_limit_are_downscaled_with_a_warning() {
        let img = image::RgbaImage::from_pixel(300, 120, image::Rgba([10, 20, 30, 255]));
        let (same, none) = fit_to_limit(&img, 300);
        assert_eq!((same.dimensions(), none), ((300, 120), None));
        let (small, warning) = fit_to_limit(&img, 100);
        assert_eq!(small.dimensions(), (100, 40));
        assert_eq!(small.get_pixel(50, 20).0, [10, 20, 30, 255]);
        let w = warning.unwrap();
        assert!(w.contains("300×120") && w.contains("100-texel") && w.contains("100×40"), "{w}");
    }

    #[test]
    fn mips_average_in_linear_light() {
        // Black and white texels average to linear 0.5, which sRGB encodes as 188, not 128.
        let img = [0, 0, 0, 255, 255, 255, 255, 255];
        let chain = mip_chain(&img, (2, 1), true);
        assert_eq!(chain.len(), 1);
        assert_eq!(chain[0].1, (1, 1));
        assert_eq!(&chain[0].0[..], &[188, 188, 188, 255]);
        let linear = mip_chain(&img, (2, 1), false);
        assert_eq!(&linear[0].0[..], &[128, 128, 128, 255]);
        // A 5×3 image has levels 2×1 and 1×1.
        let sizes: Vec<_> = mip_chain(&[9; 5 * 3 * 4], (5, 3), false).into_iter().map(|l| l.1).collect();
        assert_eq!(sizes, vec![(2, 1), (1, 1)]);
    }
}
