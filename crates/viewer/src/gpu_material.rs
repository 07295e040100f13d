//! Materials on the GPU: the uniform mesh.wgsl reads (`MaterialRaw`) and the bind group of a
//! material's uniform, textures (or the neutral stand-ins) and samplers (bind group 1).

use std::borrow::Cow;
use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::gpu::GpuContext;
use crate::material::{AlphaMode, Material};
use crate::textures::{SamplerCache, upload};

/// A material as mesh.wgsl reads it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct MaterialRaw {
    base_color: [f32; 4],
    emissive: [f32; 4],
    params: [f32; 4],
    alpha: [f32; 4],
    sets: [u32; 4],
    sets2: [u32; 4],
    uv: [[f32; 4]; 10],
}

impl MaterialRaw {
    fn new(m: &Material) -> MaterialRaw {
        let slots = m.slots();
        let mut uv = [[0.0; 4]; 10];
        for (k, slot) in slots.iter().enumerate() {
            let rows = slot.map_or([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], |t| t.transform.rows());
            uv[2 * k] = [rows[0][0], rows[0][1], rows[0][2], 0.0];
            uv[2 * k + 1] = [rows[1][0], rows[1][1], rows[1][2], 0.0];
        }
        let set = |k: usize| slots[k].map_or(0, |t| t.texcoord);
        let (mode, cutoff) = match m.alpha {
            AlphaMode::Opaque => (0.0, 0.0),
            AlphaMode::Mask { cutoff } => (1.0, cutoff),
            AlphaMode::Blend => (2.0, 0.0),
        };
        MaterialRaw {
            base_color: m.base_color,
            emissive: [m.emissive[0], m.emissive[1], m.emissive[2], 0.0],
            params: [m.metallic, m.roughness, m.normal_scale, m.occlusion_strength],
            alpha: [mode, cutoff, f32::from(u8::from(m.double_sided)), f32::from(u8::from(m.unlit))],
            sets: [set(0), set(1), set(2), set(3)],
            sets2: [
                set(4),
                u32::from(m.normal_texture.is_some()),
                slots.iter().enumerate().map(|(k, t)| u32::from(t.is_some()) << k).sum(),
                0,
            ],
            uv,
        }
    }
}

/// What binding a material needs: the layout, the sampler cache and the neutral textures
/// (white sRGB, white linear, flat normal) that stand in for absent ones.
pub(crate) struct MaterialBinder<'a> {
    pub(crate) layout: &'a wgpu::BindGroupLayout,
    pub(crate) samplers: &'a mut SamplerCache,
    pub(crate) neutral: &'a [wgpu::TextureView; 3],
}

impl MaterialBinder<'_> {
    /// The bind group of material `m` of a model with decoded `images`; textures are
    /// uploaded once per (model, image, colour space) through `cache`.
    pub(crate) fn bind(
        &mut self,
        ctx: &GpuContext,
        m: &Material,
        images: &[Cow<'_, image::RgbaImage>],
        cache: &mut HashMap<(usize, bool), wgpu::TextureView>,
        model: usize,
    ) -> wgpu::BindGroup {
        let uniform = ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("material"),
            contents: bytemuck::bytes_of(&MaterialRaw::new(m)),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let slots = m.slots();
        let mut views = Vec::new();
        let mut samplers = Vec::new();
        for (k, slot) in slots.iter().enumerate() {
            let neutral = match k {
                0 | 4 => 0,
                2 => 2,
                _ => 1,
            };
            let view = slot.and_then(|t| {
                let img = images.get(t.image)?;
                Some(
                    cache
                        .entry((t.image, t.srgb))
                        .or_insert_with(|| {
                            upload(ctx, img, t.srgb, &format!("model {model} image {}", t.image))
                        })
                        .clone(),
                )
            });
            views.push(view.unwrap_or_else(|| self.neutral[neutral].clone()));
            samplers
                .push(self.samplers.get(&ctx.device, slot.map(|t| t.sampler).unwrap_or_default()).clone());
        }
        let mut entries = vec![wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() }];
        for k in 0..5 {
            entries.push(wgpu::BindGroupEntry {
                binding: 1 + 2 * k as u32,
                resource: wgpu::BindingResource::TextureView(&views[k]),
            });
            entries.push(wgpu::BindGroupEntry {
                binding: 2 + 2 * k as u32,
                resource: wgpu::BindingResource::Sampler(&samplers[k]),
            });
        }
        ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("material"),
            layout: self.layout,
            entries: &entries,
        })
    }
}
