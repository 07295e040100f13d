//! The renderer: pipelines, GPU meshes, instance and line buffers, and one render pass that
//! draws a [`FrameData`] into any colour target — a window's surface texture or an offscreen
//! texture — with the same code.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use wgpu::util::DeviceExt;

use crate::camera::Camera;
use crate::content::{FrameData, LineVertex};
use crate::gpu::GpuContext;
use crate::instance::InstanceRaw;
use crate::mesh::{Model, Vertex};

/// The deformation buffers the vertex shader reads: joint matrices and morph weights (per
/// frame) and morph deltas (per model set).
struct Deform {
    layout: wgpu::BindGroupLayout,
    group: wgpu::BindGroup,
    joints: wgpu::Buffer,
    weights: wgpu::Buffer,
    deltas: wgpu::Buffer,
}

impl Deform {
    fn storage(device: &wgpu::Device, label: &str, bytes: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.max(64).next_multiple_of(16),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    fn new(device: &wgpu::Device) -> Deform {
        let entry = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("deform"),
            entries: &[entry(0), entry(1), entry(2)],
        });
        let joints = Self::storage(device, "joints", 64);
        let weights = Self::storage(device, "morph weights", 64);
        let deltas = Self::storage(device, "morph deltas", 64);
        let group = Self::bind(device, &layout, [&joints, &weights, &deltas]);
        Deform { layout, group, joints, weights, deltas }
    }

    fn bind(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        buffers: [&wgpu::Buffer; 3],
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("deform"),
            layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: buffers[0].as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: buffers[1].as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: buffers[2].as_entire_binding() },
            ],
        })
    }

    fn rebind(&mut self, device: &wgpu::Device) {
        self.group = Self::bind(device, &self.layout, [&self.joints, &self.weights, &self.deltas]);
    }

    /// Writes `bytes` into `which` (0 joints, 1 weights, 2 deltas), growing it as needed.
    fn write(&mut self, ctx: &GpuContext, which: usize, bytes: &[u8]) {
        if bytes.is_empty() {
            return;
        }
        let buffer = match which {
            0 => &mut self.joints,
            1 => &mut self.weights,
            _ => &mut self.deltas,
        };
        if buffer.size() < bytes.len() as u64 {
            let label = ["joints", "morph weights", "morph deltas"][which];
            *buffer = Self::storage(&ctx.device, label, (bytes.len() as u64).next_power_of_two());
            self.rebind(&ctx.device);
        }
        let buffer = [&self.joints, &self.weights, &self.deltas][which];
        ctx.queue.write_buffer(buffer, 0, bytes);
    }
}

const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light_dir: [f32; 4],
    light_color: [f32; 4],
}

struct GpuPrimitive {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
    material: wgpu::BindGroup,
}

/// Renders frames into colour targets of one format and size.
pub struct Renderer {
    format: wgpu::TextureFormat,
    samples: u32,
    size: (u32, u32),
    mesh_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    globals_group: wgpu::BindGroup,
    material_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    white: wgpu::TextureView,
    depth: wgpu::TextureView,
    msaa: Option<wgpu::TextureView>,
    models: Vec<Vec<GpuPrimitive>>,
    deform: Deform,
    instances: wgpu::Buffer,
    instance_capacity: usize,
    lines: wgpu::Buffer,
    line_capacity: usize,
    line_count: u32,
    background: wgpu::Color,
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

impl Renderer {
    /// A renderer drawing into `format` targets of `width × height` pixels.
    pub fn new(ctx: &GpuContext, format: wgpu::TextureFormat, width: u32, height: u32) -> Renderer {
        let device = &ctx.device;
        let samples = ctx.sample_count(format);
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let globals_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &globals_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() }],
        });
        let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("material"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let shader = |label, source: &'static str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
        };
        let mesh_shader =
            shader("mesh", concat!(include_str!("shaders/globals.wgsl"), include_str!("shaders/mesh.wgsl")));
        let line_shader =
            shader("line", concat!(include_str!("shaders/globals.wgsl"), include_str!("shaders/line.wgsl")));
        let deform = Deform::new(device);
        let mesh_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mesh"),
            bind_group_layouts: &[Some(&globals_layout), Some(&material_layout), Some(&deform.layout)],
            immediate_size: 0,
        });
        let line_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("line"),
            bind_group_layouts: &[Some(&globals_layout)],
            immediate_size: 0,
        });
        let depth_state = |write: bool| wgpu::DepthStencilState {
            format: DEPTH,
            depth_write_enabled: Some(write),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        };
        let multisample =
            wgpu::MultisampleState { count: samples, mask: !0, alpha_to_coverage_enabled: false };
        let vertex_attrs = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x4,
            11 => Uint32x4, 12 => Float32x4, 13 => Uint32x4, 14 => Float32x4
        ];
        let instance_attrs = wgpu::vertex_attr_array![
            4 => Float32x4, 5 => Float32x4, 6 => Float32x4, 7 => Float32x4,
            8 => Float32x4, 9 => Float32x4, 10 => Float32x4, 15 => Uint32x4
        ];
        let target = [Some(wgpu::ColorTargetState {
            format,
            blend: Some(wgpu::BlendState::REPLACE),
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let mesh_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("mesh"),
            layout: Some(&mesh_layout),
            vertex: wgpu::VertexState {
                module: &mesh_shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[
                    Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &vertex_attrs,
                    }),
                    Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<InstanceRaw>() as u64,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes: &instance_attrs,
                    }),
                ],
            },
            primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
            depth_stencil: Some(depth_state(true)),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &mesh_shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &target,
            }),
            multiview_mask: None,
            cache: None,
        });
        let line_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
        let line_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("line"),
            layout: Some(&line_layout),
            vertex: wgpu::VertexState {
                module: &line_shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<LineVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &line_attrs,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::LineList,
                ..Default::default()
            },
            depth_stencil: Some(depth_state(false)),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &line_shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &target,
            }),
            multiview_mask: None,
            cache: None,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("base colour"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let white = texture(ctx, &image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4])), "white");
        let (depth, msaa) = attachments(device, format, samples, (width, height));
        let empty = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 256,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        Renderer {
            format,
            samples,
            size: (width, height),
            mesh_pipeline,
            line_pipeline,
            globals,
            globals_group,
            material_layout,
            sampler,
            white,
            depth,
            msaa,
            models: Vec::new(),
            deform,
            instances: empty("instances"),
            instance_capacity: 256 / std::mem::size_of::<InstanceRaw>(),
            lines: empty("lines"),
            line_capacity: 256 / std::mem::size_of::<LineVertex>(),
            line_count: 0,
            background: wgpu::Color::BLACK,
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
    pub fn set_models(&mut self, ctx: &GpuContext, models: &[&Model]) {
        // Every primitive's morph deltas in one buffer, laid out as `mesh::morph_offsets` says.
        let deltas: Vec<[f32; 4]> = models
            .iter()
            .flat_map(|m| {
                m.primitives.iter().filter_map(|p| p.morphs.as_ref()).flat_map(|d| d.deltas.iter().copied())
            })
            .collect();
        self.deform.write(ctx, 2, bytemuck::cast_slice(&deltas));
        let device = &ctx.device;
        let one_vertex = [Vertex::default()];
        self.models = models
            .iter()
            .map(|m| {
                let textures: Vec<wgpu::TextureView> =
                    m.images.iter().map(|img| texture(ctx, img, &m.name)).collect();
                m.primitives
                    .iter()
                    .map(|p| {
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
                        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some("material"),
                            contents: bytemuck::cast_slice(&p.base_color),
                            usage: wgpu::BufferUsages::UNIFORM,
                        });
                        let view = p.texture.and_then(|t| textures.get(t)).unwrap_or(&self.white);
                        let material = device.create_bind_group(&wgpu::BindGroupDescriptor {
                            label: Some("material"),
                            layout: &self.material_layout,
                            entries: &[
                                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                                wgpu::BindGroupEntry {
                                    binding: 1,
                                    resource: wgpu::BindingResource::TextureView(view),
                                },
                                wgpu::BindGroupEntry {
                                    binding: 2,
                                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                                },
                            ],
                        });
                        GpuPrimitive { vertices, indices, count: p.indices.len() as u32, material }
                    })
                    .collect()
            })
            .collect();
    }

    /// Writes the frame's camera, light, instances and lines to the GPU. `camera` overrides
    /// the frame's own (for an orbiting view).
    pub fn prepare(&mut self, ctx: &GpuContext, frame: &FrameData, camera: &Camera) {
        let aspect = self.size.0 as f32 / self.size.1.max(1) as f32;
        let l = &frame.light;
        let g = Globals {
            view_proj: camera.view_proj(aspect).to_cols_array_2d(),
            eye: camera.eye.extend(1.0).to_array(),
            light_dir: l.direction.extend(0.0).to_array(),
            light_color: l.color.extend(l.ambient).to_array(),
        };
        ctx.queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&g));
        let grow = |cap: usize, need: usize| if need > cap { need.next_power_of_two() } else { cap };
        if frame.instances.len() > self.instance_capacity {
            self.instance_capacity = grow(self.instance_capacity, frame.instances.len());
            self.instances = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("instances"),
                size: (self.instance_capacity * std::mem::size_of::<InstanceRaw>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
        }
        if !frame.instances.is_empty() {
            ctx.queue.write_buffer(&self.instances, 0, bytemuck::cast_slice(&frame.instances));
        }
        if frame.lines.len() > self.line_capacity {
            self.line_capacity = grow(self.line_capacity, frame.lines.len());
            self.lines = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("lines"),
                size: (self.line_capacity * std::mem::size_of::<LineVertex>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
        }
        if !frame.lines.is_empty() {
            ctx.queue.write_buffer(&self.lines, 0, bytemuck::cast_slice(&frame.lines));
        }
        self.line_count = frame.lines.len() as u32;
        self.deform.write(ctx, 0, bytemuck::cast_slice(&frame.joints));
        self.deform.write(ctx, 1, bytemuck::cast_slice(&frame.morph_weights));
        let b: Vec3 = frame.background;
        // Linear components: the sRGB target encodes them.
        self.background = wgpu::Color { r: b.x as f64, g: b.y as f64, b: b.z as f64, a: 1.0 };
    }

    /// Records the pass that draws the prepared frame into `target` (a view of a texture of
    /// the renderer's format and size).
    pub fn draw(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView, frame: &FrameData) {
        let (view, resolve) = match &self.msaa {
            Some(m) => (m, Some(target)),
            None => (target, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(self.background),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.globals_group, &[]);
        pass.set_pipeline(&self.mesh_pipeline);
        pass.set_bind_group(2, &self.deform.group, &[]);
        pass.set_vertex_buffer(1, self.instances.slice(..));
        for b in &frame.batches {
            let Some(p) = self.models.get(b.model).and_then(|m| m.get(b.primitive)) else { continue };
            if p.count == 0 || b.count == 0 {
                continue;
            }
            pass.set_bind_group(1, &p.material, &[]);
            pass.set_vertex_buffer(0, p.vertices.slice(..));
            pass.set_index_buffer(p.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..p.count, 0, b.start..b.start + b.count);
        }
        if self.line_count > 0 {
            pass.set_pipeline(&self.line_pipeline);
            pass.set_vertex_buffer(0, self.lines.slice(..));
            pass.draw(0..self.line_count, 0..1);
        }
    }
}

/// Uploads an sRGB RGBA8 image as a sampled texture.
fn texture(ctx: &GpuContext, img: &image::RgbaImage, label: &str) -> wgpu::TextureView {
    let size =
        wgpu::Extent3d { width: img.width().max(1), height: img.height().max(1), depth_or_array_layers: 1 };
    let tex = ctx.device.create_texture_with_data(
        &ctx.queue,
        &wgpu::TextureDescriptor {
            label: Some(label),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        img.as_raw(),
    );
    tex.create_view(&wgpu::TextureViewDescriptor::default())
}
