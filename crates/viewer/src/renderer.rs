//! The renderer: GPU meshes and materials, instance and line buffers, the environment's
//! lighting, and the passes that draw a [`FrameData`] into any colour target — a window's
//! surface texture or an offscreen texture — with the same code: the key light's shadow map,
//! then the scene (opaque and masked meshes, the ground's shadow, the grid, blended meshes back
//! to front, the overlay lines).

use std::collections::HashMap;
use std::time::{Duration, Instant};

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};
use wgpu::util::DeviceExt;

use crate::camera::Camera;
use crate::content::{FrameData, LightKind, MAX_LIGHTS};
use crate::deform::{Deform, GrowingBuffer};
use crate::environment::{Ibl, Sky};
use crate::gpu::GpuContext;
use crate::gpu_material::MaterialBinder;
use crate::material::Material;
use crate::mesh::{Model, Vertex};
use crate::pipelines::Surface;
use crate::pipelines::{DEPTH, Pipelines, SHADOW, SHADOW_SIZE};
use crate::textures::{SamplerCache, fit_to_limit, solid, upload_ibl};

mod passes;

/// The globals uniform (globals.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    shadow_view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light_dir: [f32; 4],
    light_color: [f32; 4],
    viewport: [f32; 4],
    ground: [f32; 4],
    /// The ground rectangle drawn: where shadows can fall (x0, z0, x1, z1).
    ground_rect: [f32; 4],
    shadow: [f32; 4],
    sh: [[f32; 4]; 9],
    lights: [LightRaw; MAX_LIGHTS],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
struct LightRaw {
    position: [f32; 4],
    direction: [f32; 4],
    color: [f32; 4],
    cone: [f32; 4],
}

struct GpuPrimitive {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
    material: wgpu::BindGroup,
    surface: Surface,
    /// Centre of the primitive's bounds (model space), for sorting blended draws.
    center: Vec3,
    /// Radius of its bounds around `center`.
    radius: f32,
}

/// Edge of the environment's specular cube, texels (levels down to 4×4: 5 roughnesses).
const ENV_FACE: u32 = 64;
/// Edge of the BRDF table.
const BRDF_SIZE: u32 = 32;
/// Width of the overlay lines, pixels.
pub const LINE_WIDTH: f32 = 2.0;

/// Renders frames into colour targets of one format and size.
pub struct Renderer {
    format: wgpu::TextureFormat,
    samples: u32,
    size: (u32, u32),
    pipelines: Pipelines,
    globals: wgpu::Buffer,
    globals_group: wgpu::BindGroup,
    lighting_group: wgpu::BindGroup,
    default_material: wgpu::BindGroup,
    samplers: SamplerCache,
    /// White sRGB, white linear, flat normal.
    neutral: [wgpu::TextureView; 3],
    ibl: Ibl,
    depth: wgpu::TextureView,
    msaa: Option<wgpu::TextureView>,
    shadow_map: wgpu::TextureView,
    models: Vec<Vec<GpuPrimitive>>,
    deform: Deform,
    instances: GrowingBuffer,
    lines: GrowingBuffer,
    line_count: u32,
    grid: GrowingBuffer,
    grid_count: u32,
    background: wgpu::Color,
    shadows: bool,
    /// The ground rectangle drawn this frame (see `Renderer::shadow_footprint`).
    ground_rect: [f32; 4],
    /// Blended batches (indices into the frame's batches), far to near.
    blend_order: Vec<(f32, usize)>,
    /// How long the environment's prefiltering took at start-up.
    pub environment_time: Duration,
}

fn attachments(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    samples: u32,
    (w, h): (u32, u32),
) -> (wgpu::TextureView, Option<wgpu::TextureView>) {
    let size = wgpu::Extent3d { width: w.max(1), height: h.max(1), depth_or_array_layers: 1 };
    let make = |format, label| {
        device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&wgpu::TextureViewDescriptor::default())
    };
    let depth = make(DEPTH, "depth");
    let msaa = (samples > 1).then(|| make(format, "msaa colour"));
    (depth, msaa)
}

/// The key light's view and projection: an orthographic box around the sphere
/// `(center, radius)`, looking along `dir`.
fn shadow_matrix(dir: Vec3, center: Vec3, radius: f32) -> Mat4 {
    let r = radius.max(1e-4) * 1.05;
    let up = if dir.cross(Vec3::Y).length_squared() < 1e-6 { Vec3::Z } else { Vec3::Y };
    let view = glam::camera::rh::view::look_at_mat4(center - dir * r * 2.0, center, up);
    glam::camera::rh::proj::directx::orthographic(-r, r, -r, r, r * 0.5, r * 3.5) * view
}

impl Renderer {
    /// A renderer drawing into `format` targets of `width × height` pixels. Prefilters the
    /// environment (see [`Renderer::environment_time`]).
    pub fn new(ctx: &GpuContext, format: wgpu::TextureFormat, width: u32, height: u32) -> Renderer {
        let device = &ctx.device;
        let samples = ctx.sample_count(format);
        let pipelines = Pipelines::new(device, format, samples);
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &pipelines.globals,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() }],
        });
        let started = Instant::now();
        let ibl = Ibl::new(&Sky::default(), ENV_FACE, BRDF_SIZE);
        let (env_cube, brdf) = upload_ibl(ctx, &ibl);
        let environment_time = started.elapsed();
        let env_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("environment"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let shadow_map = device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("shadow map"),
                size: wgpu::Extent3d { width: SHADOW_SIZE, height: SHADOW_SIZE, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: SHADOW,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            })
            .create_view(&wgpu::TextureViewDescriptor::default());
        let shadow_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let lighting_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lighting"),
            layout: &pipelines.lighting,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&env_cube) },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&env_sampler) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&brdf) },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&shadow_map),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Sampler(&shadow_sampler),
                },
            ],
        });
        let neutral = [
            solid(ctx, [255; 4], true, "white"),
            solid(ctx, [255; 4], false, "white (linear)"),
            solid(ctx, [128, 128, 255, 255], false, "flat normal"),
        ];
        let deform = Deform::new(device, &pipelines.deform);
        let (depth, msaa) = attachments(device, format, samples, (width, height));
        let mut samplers = SamplerCache::default();
        let default_material =
            MaterialBinder { layout: &pipelines.material, samplers: &mut samplers, neutral: &neutral }.bind(
                ctx,
                &Material::default(),
                &[],
                &mut HashMap::new(),
                0,
            );
        Renderer {
            format,
            samples,
            size: (width, height),
            globals,
            globals_group,
            lighting_group,
            default_material,
            samplers,
            neutral,
            ibl,
            depth,
            msaa,
            shadow_map,
            models: Vec::new(),
            deform,
            instances: GrowingBuffer::new(device, "instances", wgpu::BufferUsages::VERTEX),
            lines: GrowingBuffer::new(device, "lines", wgpu::BufferUsages::VERTEX),
            line_count: 0,
            grid: GrowingBuffer::new(device, "grid", wgpu::BufferUsages::VERTEX),
            grid_count: 0,
            background: wgpu::Color::BLACK,
            shadows: false,
            ground_rect: [0.0; 4],
            blend_order: Vec::new(),
            environment_time,
            pipelines,
        }
    }

    /// The colour target format.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// MSAA samples used.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// The target size.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Resizes the depth and MSAA attachments.
    pub fn resize(&mut self, ctx: &GpuContext, width: u32, height: u32) {
        if (width, height) != self.size && width > 0 && height > 0 {
            self.size = (width, height);
            (self.depth, self.msaa) = attachments(&ctx.device, self.format, self.samples, self.size);
        }
    }

    /// Uploads the models (replacing any before), indexed as [`crate::instance::Batch::model`].
    /// Returns a warning for each image larger than the device allows (drawn downscaled).
    pub fn set_models(&mut self, ctx: &GpuContext, models: &[&Model]) -> Vec<String> {
        // Every primitive's morph deltas in one buffer, laid out as `mesh::morph_offsets` says.
        let deltas: Vec<[f32; 4]> = models
            .iter()
            .flat_map(|m| {
                m.primitives.iter().filter_map(|p| p.morphs.as_ref()).flat_map(|d| d.deltas.iter().copied())
            })
            .collect();
        self.deform.write(ctx, 2, bytemuck::cast_slice(&deltas));
        let mut warnings = Vec::new();
        let limit = ctx.device.limits().max_texture_dimension_2d;
        let one_vertex = [Vertex::default()];
        let mut uploaded = Vec::new();
        for (mi, m) in models.iter().enumerate() {
            // Borrowed unless over the device's limit: no copy of every texture.
            let images: Vec<std::borrow::Cow<'_, image::RgbaImage>> = m
                .images
                .iter()
                .enumerate()
                .map(|(k, img)| {
                    let (fitted, warning) = fit_to_limit(img, limit);
                    warnings.extend(warning.map(|w| format!("{}: image {k} {w}", m.name)));
                    fitted
                })
                .collect();
            let mut cache = HashMap::new();
            let mut prims = Vec::new();
            for p in &m.primitives {
                let device = &ctx.device;
                let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("vertices"),
                    contents: bytemuck::cast_slice(if p.vertices.is_empty() {
                        &one_vertex[..]
                    } else {
                        &p.vertices
                    }),
                    usage: wgpu::BufferUsages::VERTEX,
                });
                let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("indices"),
                    contents: bytemuck::cast_slice(if p.indices.is_empty() {
                        &[0u32; 3][..]
                    } else {
                        &p.indices
                    }),
                    usage: wgpu::BufferUsages::INDEX,
                });
                let (lo, hi) = p
                    .vertices
                    .iter()
                    .fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), v| {
                        (lo.min(v.position.into()), hi.max(v.position.into()))
                    });
                let center = if lo.is_finite() { (lo + hi) * 0.5 } else { Vec3::ZERO };
                let radius = if lo.is_finite() { (hi - lo).length() * 0.5 } else { 0.0 };
                let material = MaterialBinder {
                    layout: &self.pipelines.material,
                    samplers: &mut self.samplers,
                    neutral: &self.neutral,
                }
                .bind(ctx, &p.material, &images, &mut cache, mi);
                prims.push(GpuPrimitive {
                    vertices,
                    indices,
                    count: p.indices.len() as u32,
                    material,
                    surface: Surface::of(&p.material),
                    center,
                    radius,
                });
            }
            uploaded.push(prims);
        }
        self.models = uploaded;
        warnings
    }

    /// Writes the frame's camera, lights, instances and lines to the GPU. `camera` overrides
    /// the frame's own (for an orbiting view).
    pub fn prepare(&mut self, ctx: &GpuContext, frame: &FrameData, camera: &Camera) {
        let aspect = self.size.0 as f32 / self.size.1.max(1) as f32;
        let l = &frame.light;
        let view_proj = camera.view_proj(aspect);
        let (center, radius) = frame.bounds;
        let mut lights = [LightRaw::default(); MAX_LIGHTS];
        for (raw, p) in lights.iter_mut().zip(&frame.lights) {
            let (kind, cone) = match p.kind {
                LightKind::Directional => (0.0, [0.0; 4]),
                LightKind::Point => (1.0, [0.0; 4]),
                LightKind::Spot { inner, outer } => {
                    // KHR_lights_punctual's smooth cone: scale and offset of cos(angle).
                    let scale = 1.0 / (inner.cos() - outer.cos()).max(1e-4);
                    (2.0, [scale, -outer.cos() * scale, 0.0, 0.0])
                }
            };
            *raw = LightRaw {
                position: p.position.extend(p.range.unwrap_or(0.0)).to_array(),
                direction: p.direction.extend(kind).to_array(),
                color: p.radiance.extend(0.0).to_array(),
                cone,
            };
        }
        self.shadows = l.shadows;
        let g = &frame.ground;
        let g = Globals {
            view_proj: view_proj.to_cols_array_2d(),
            shadow_view_proj: shadow_matrix(l.direction, center, radius).to_cols_array_2d(),
            eye: camera.eye.extend(l.exposure).to_array(),
            light_dir: l.direction.extend(f32::from(u8::from(l.shadows))).to_array(),
            light_color: l.radiance.extend(l.environment).to_array(),
            viewport: [self.size.0 as f32, self.size.1 as f32, LINE_WIDTH, self.ibl.specular.len() as f32],
            ground: g.center.extend(g.radius).to_array(),
            ground_rect: self.shadow_footprint(frame),
            shadow: [0.0, 0.0, 2.0 * radius / SHADOW_SIZE as f32, frame.lights.len().min(MAX_LIGHTS) as f32],
            sh: self.ibl.sh.map(|c| c.extend(0.0).to_array()),
            lights,
        };
        self.ground_rect = g.ground_rect;
        ctx.queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&g));
        self.instances.write(ctx, bytemuck::cast_slice(&frame.instances));
        let segments = frame.lines.len() / 2;
        self.lines.write(ctx, bytemuck::cast_slice(&frame.lines[..2 * segments]));
        self.line_count = segments as u32;
        self.grid.write(ctx, bytemuck::cast_slice(&frame.grid));
        self.grid_count = frame.grid.len() as u32 / 2 * 2;
        self.deform.write(ctx, 0, bytemuck::cast_slice(&frame.joints));
        self.deform.write(ctx, 1, bytemuck::cast_slice(&frame.morph_weights));
        // Blended draws far to near, by the view depth of each batch's first instance.
        self.blend_order.clear();
        for (i, b) in frame.batches.iter().enumerate() {
            let Some(p) = self.primitive(b) else { continue };
            if p.surface == Surface::Blend && b.count > 0 {
                let model = Mat4::from_cols_array_2d(&frame.instances[b.start as usize].model);
                let clip = view_proj * model.transform_point3(p.center).extend(1.0);
                self.blend_order.push((clip.w, i));
            }
        }
        self.blend_order.sort_by(|a, b| b.0.total_cmp(&a.0));
        let b: Vec3 = frame.background;
        // Linear components: the sRGB target encodes them.
        self.background = wgpu::Color { r: b.x as f64, g: b.y as f64, b: b.z as f64, a: 1.0 };
    }

    /// The rectangle of the ground (world x0, z0, x1, z1) where the instances' shadows can
    /// fall: each primitive's bounding sphere projected along the key light onto the ground,
    /// clipped to the ground disc. Drawing only there keeps the shadow catcher's cost (a
    /// shadow-map lookup per pixel, dear on lavapipe) to the area that needs it.
    fn shadow_footprint(&self, frame: &FrameData) -> [f32; 4] {
        let g = &frame.ground;
        let dir = frame.light.direction;
        let disc =
            [g.center.x - g.radius, g.center.z - g.radius, g.center.x + g.radius, g.center.z + g.radius];
        if !self.shadows || dir.y > -1e-3 {
            return [0.0; 4];
        }
        let (mut lo, mut hi) = (glam::Vec2::splat(f32::INFINITY), glam::Vec2::splat(f32::NEG_INFINITY));
        for b in &frame.batches {
            let Some(p) = self.models.get(b.model).and_then(|m| m.get(b.primitive)) else { continue };
            for raw in &frame.instances[b.start as usize..(b.start + b.count) as usize] {
                let m = Mat4::from_cols_array_2d(&raw.model);
                let scale = m
                    .x_axis
                    .truncate()
                    .length()
                    .max(m.y_axis.truncate().length())
                    .max(m.z_axis.truncate().length());
                let c = m.transform_point3(p.center);
                let r = p.radius * scale;
                // The sphere's shadow: its centre carried down the light to the ground, widened
                // by the radius over the light's elevation.
                let t = (c.y - g.center.y) / -dir.y;
                let at = c + dir * t.max(0.0);
                let reach = r / (-dir.y) + r;
                lo = lo.min(glam::Vec2::new(at.x, at.z) - reach);
                hi = hi.max(glam::Vec2::new(at.x, at.z) + reach);
            }
        }
        if !lo.is_finite() {
            return [0.0; 4];
        }
        [lo.x.max(disc[0]), lo.y.max(disc[1]), hi.x.min(disc[2]), hi.y.min(disc[3])]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shadow_box_holds_the_bounds() {
        let (dir, center, r) = (Vec3::new(-0.4, -1.0, -0.3).normalize(), Vec3::new(3.0, 1.0, -2.0), 5.0);
        let m = shadow_matrix(dir, center, r);
        for p in [
            center,
            center + Vec3::X * r,
            center - Vec3::Y * r,
            center + Vec3::new(1.0, 1.0, 1.0).normalize() * r,
        ] {
            let c = m * p.extend(1.0);
            assert!(c.x.abs() <= 1.0 && c.y.abs() <= 1.0 && (0.0..=1.0).contains(&c.z), "{p}: {c}");
        }
        // Nearer the light is smaller depth.
        let (a, b) = (m * (center - dir).extend(1.0), m * (center + dir).extend(1.0));
        assert!(a.z < b.z);
    }
}
