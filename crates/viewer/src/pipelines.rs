//! The render pipelines and their bind group layouts: meshes (opaque and blended), the
//! shadow pass, the ground and the overlay lines. Group 0 is the globals uniform, 1 a
//! material, 2 the deformation buffers, 3 the lighting textures.

use crate::content::LineVertex;
use crate::instance::InstanceRaw;
use crate::material::{AlphaMode, Material};
use crate::mesh::Vertex;

/// Depth format of the scene pass.
pub const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Depth format and edge of the key light's shadow map.
pub const SHADOW: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Shadow map size, texels.
pub const SHADOW_SIZE: u32 = 1024;

/// Every layout and pipeline the renderer uses.
pub struct Pipelines {
    pub globals: wgpu::BindGroupLayout,
    pub material: wgpu::BindGroupLayout,
    pub deform: wgpu::BindGroupLayout,
    pub lighting: wgpu::BindGroupLayout,
    /// Opaque single-sided materials: back faces culled, no discard (early depth test).
    /// Each mesh pipeline comes twice: `[counter-clockwise, clockwise]` front faces, the second
    /// for mirroring transforms (glTF 2.0 §3.7.4).
    pub opaque_one_sided: [wgpu::RenderPipeline; 2],
    /// Opaque double-sided materials: no culling, no discard.
    pub opaque_two_sided: [wgpu::RenderPipeline; 2],
    /// Masked materials: the alpha test discards.
    pub masked: [wgpu::RenderPipeline; 2],
    /// Blended materials.
    pub blend: [wgpu::RenderPipeline; 2],
    /// Shadows of opaque materials: depth alone, no fragment shader.
    pub shadow_opaque: wgpu::RenderPipeline,
    /// Shadows of masked and blended materials: the alpha test discards.
    pub shadow: wgpu::RenderPipeline,
    pub ground: wgpu::RenderPipeline,
    pub line: wgpu::RenderPipeline,
    pub grid: wgpu::RenderPipeline,
}

fn layout_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::BindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility, ty, count: None }
}

fn texture_entry(binding: u32, dim: wgpu::TextureViewDimension) -> wgpu::BindGroupLayoutEntry {
    layout_entry(
        binding,
        wgpu::ShaderStages::FRAGMENT,
        wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: true },
            view_dimension: dim,
            multisampled: false,
        },
    )
}

fn sampler_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    layout_entry(
        binding,
        wgpu::ShaderStages::FRAGMENT,
        wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
    )
}

fn uniform_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    layout_entry(
        binding,
        visibility,
        wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
    )
}

/// How a primitive's material is drawn: which pipelines ([`Pipelines::mesh`],
/// [`Pipelines::shadow_of`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Surface {
    /// Opaque, single-sided: back faces culled, no discard.
    OneSided,
    /// Opaque, double-sided.
    TwoSided,
    /// Alpha-tested (MASK).
    Masked,
    /// Alpha-blended, drawn after the rest far to near.
    Blend,
}

impl Surface {
    /// The surface of material `m`.
    pub fn of(m: &Material) -> Surface {
        match m.alpha {
            AlphaMode::Blend => Surface::Blend,
            AlphaMode::Mask { .. } => Surface::Masked,
            AlphaMode::Opaque if m.double_sided => Surface::TwoSided,
            AlphaMode::Opaque => Surface::OneSided,
        }
    }
}

impl Pipelines {
    /// The pipeline drawing `surface`, for instances that mirror or not.
    pub fn mesh(&self, surface: Surface, mirrored: bool) -> &wgpu::RenderPipeline {
        let winding = usize::from(mirrored);
        match surface {
            Surface::OneSided => &self.opaque_one_sided[winding],
            Surface::TwoSided => &self.opaque_two_sided[winding],
            Surface::Masked => &self.masked[winding],
            Surface::Blend => &self.blend[winding],
        }
    }

    /// The pipeline casting `surface`'s shadow.
    pub fn shadow_of(&self, surface: Surface) -> &wgpu::RenderPipeline {
        match surface {
            Surface::OneSided | Surface::TwoSided => &self.shadow_opaque,
            Surface::Masked | Surface::Blend => &self.shadow,
        }
    }
}

/// What a pipeline differs in.
#[derive(Clone)]
struct Variant<'a> {
    label: &'a str,
    layout: &'a wgpu::PipelineLayout,
    module: &'a wgpu::ShaderModule,
    entries: (&'a str, Option<&'a str>),
    buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    topology: wgpu::PrimitiveTopology,
    /// Faces culled (`None`: both drawn; single-sided materials then discard back faces).
    cull: Option<wgpu::Face>,
    /// Which winding faces the viewer.
    front_face: wgpu::FrontFace,
    color: Option<wgpu::BlendState>,
    depth: wgpu::DepthStencilState,
    samples: u32,
}

/// The four bind group layouts every pipeline shares a prefix of: globals (group 0), a
/// material (1), the skinning and morph buffers (2), the environment light and shadow map (3).
fn bind_group_layouts(device: &wgpu::Device) -> [wgpu::BindGroupLayout; 4] {
    let globals = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("globals"),
        entries: &[uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT)],
    });
    let mut material_entries = vec![uniform_entry(0, wgpu::ShaderStages::FRAGMENT)];
    for k in 0..5 {
        material_entries.push(texture_entry(1 + 2 * k, wgpu::TextureViewDimension::D2));
        material_entries.push(sampler_entry(2 + 2 * k));
    }
    let material = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("material"),
        entries: &material_entries,
    });
    let storage = |binding| {
        layout_entry(
            binding,
            wgpu::ShaderStages::VERTEX,
            wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
        )
    };
    let deform = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("deform"),
        entries: &[storage(0), storage(1), storage(2)],
    });
    let lighting = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("lighting"),
        entries: &[
            texture_entry(0, wgpu::TextureViewDimension::Cube),
            sampler_entry(1),
            texture_entry(2, wgpu::TextureViewDimension::D2),
            layout_entry(
                3,
                wgpu::ShaderStages::FRAGMENT,
                wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Depth,
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
            ),
            layout_entry(
                4,
                wgpu::ShaderStages::FRAGMENT,
                wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
            ),
        ],
    });
    [globals, material, deform, lighting]
}

/// The mesh, ground and line shader modules, each with the shared WGSL it includes.
fn shader_modules(device: &wgpu::Device) -> [wgpu::ShaderModule; 3] {
    let shader = |label, source: String| {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        })
    };
    let globals_src = include_str!("shaders/globals.wgsl");
    let lighting_src = include_str!("shaders/lighting.wgsl");
    let mesh_shader = shader("mesh", [globals_src, lighting_src, include_str!("shaders/mesh.wgsl")].concat());
    let ground_shader =
        shader("ground", [globals_src, lighting_src, include_str!("shaders/ground.wgsl")].concat());
    let line_shader = shader("line", [globals_src, include_str!("shaders/line.wgsl")].concat());
    [mesh_shader, ground_shader, line_shader]
}

/// One render pipeline of the variant `v` for colour targets of `format`.
fn create_pipeline(device: &wgpu::Device, format: wgpu::TextureFormat, v: &Variant) -> wgpu::RenderPipeline {
    let targets = [v.color.map(|blend| wgpu::ColorTargetState {
        format,
        blend: Some(blend),
        write_mask: wgpu::ColorWrites::ALL,
    })];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(v.label),
        layout: Some(v.layout),
        vertex: wgpu::VertexState {
            module: v.module,
            entry_point: Some(v.entries.0),
            compilation_options: Default::default(),
            buffers: v.buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: v.topology,
            cull_mode: v.cull,
            front_face: v.front_face,
            ..Default::default()
        },
        depth_stencil: Some(v.depth.clone()),
        multisample: wgpu::MultisampleState { count: v.samples, mask: !0, alpha_to_coverage_enabled: false },
        fragment: v.entries.1.map(|entry| wgpu::FragmentState {
            module: v.module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            targets: if v.color.is_some() { &targets } else { &[] },
        }),
        multiview_mask: None,
        cache: None,
    })
}

impl Pipelines {
    /// Builds everything for colour targets of `format` with `samples` MSAA samples.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, samples: u32) -> Pipelines {
        let [globals, material, deform, lighting] = bind_group_layouts(device);
        let [mesh_shader, ground_shader, line_shader] = shader_modules(device);
        let pipeline_layout = |label, groups: &[&wgpu::BindGroupLayout]| {
            let groups: Vec<Option<&wgpu::BindGroupLayout>> = groups.iter().map(|g| Some(*g)).collect();
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &groups,
                immediate_size: 0,
            })
        };
        let mesh_layout = pipeline_layout("mesh", &[&globals, &material, &deform, &lighting]);
        let shadow_layout = pipeline_layout("shadow", &[&globals, &material, &deform]);
        // The ground samples the shadow map (group 3); groups 1 and 2 are unused but
        // declared so that the indices line up.
        let ground_layout = pipeline_layout("ground", &[&globals, &material, &deform, &lighting]);
        let line_layout = pipeline_layout("line", &[&globals]);
        let depth = |write: bool, format, bias| wgpu::DepthStencilState {
            format,
            depth_write_enabled: Some(write),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: wgpu::StencilState::default(),
            bias,
        };
        // Sixteen locations at most: both UV sets share location 2, and the normal matrix is
        // computed in the shader from the model matrix.
        let vertex_attrs = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32x4, 8 => Float32x4,
            3 => Float32x4, 11 => Uint32x4, 12 => Float32x4, 13 => Uint32x4, 14 => Float32x4
        ];
        let attr =
            |location, offset, format| wgpu::VertexAttribute { format, offset, shader_location: location };
        let instance_attrs = [
            attr(4, 0, wgpu::VertexFormat::Float32x4),
            attr(5, 16, wgpu::VertexFormat::Float32x4),
            attr(6, 32, wgpu::VertexFormat::Float32x4),
            attr(7, 48, wgpu::VertexFormat::Float32x4),
            attr(15, std::mem::offset_of!(InstanceRaw, deform) as u64, wgpu::VertexFormat::Uint32x4),
        ];
        let mesh_buffers = [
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
        ];
        let line_attrs =
            wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4, 2 => Float32x3, 3 => Float32x4];
        let line_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: 2 * std::mem::size_of::<LineVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &line_attrs,
        })];
        let grid_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
        let grid_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<LineVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &grid_attrs,
        })];
        let no_bias = wgpu::DepthBiasState::default();
        let make = |v: Variant| create_pipeline(device, format, &v);
        let alpha = wgpu::BlendState::ALPHA_BLENDING;
        let solid = |label, entry, cull| Variant {
            label,
            layout: &mesh_layout,
            module: &mesh_shader,
            entries: ("vs_main", Some(entry)),
            buffers: &mesh_buffers,
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull,
            front_face: wgpu::FrontFace::Ccw,
            color: Some(wgpu::BlendState::REPLACE),
            depth: depth(true, DEPTH, no_bias),
            samples,
        };
        // A mesh pipeline for both windings.
        let both = |v: Variant| {
            let mirrored = Variant { front_face: wgpu::FrontFace::Cw, ..v.clone() };
            [make(v), make(mirrored)]
        };
        let shadow = |label, entries| Variant {
            label,
            layout: &shadow_layout,
            module: &mesh_shader,
            entries,
            buffers: &mesh_buffers,
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull: None,
            front_face: wgpu::FrontFace::Ccw,
            color: None,
            depth: depth(true, SHADOW, wgpu::DepthBiasState { constant: 2, slope_scale: 2.0, clamp: 0.0 }),
            samples: 1,
        };
        Pipelines {
            opaque_one_sided: both(solid("mesh opaque, one-sided", "fs_opaque", Some(wgpu::Face::Back))),
            opaque_two_sided: both(solid("mesh opaque, two-sided", "fs_opaque", None)),
            masked: both(solid("mesh masked", "fs_main", None)),
            blend: both(Variant {
                label: "mesh blend",
                layout: &mesh_layout,
                module: &mesh_shader,
                entries: ("vs_main", Some("fs_main")),
                buffers: &mesh_buffers,
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull: None,
                front_face: wgpu::FrontFace::Ccw,
                color: Some(alpha),
                depth: depth(false, DEPTH, no_bias),
                samples,
            }),
            shadow_opaque: make(shadow("shadow, opaque", ("vs_shadow_depth", None))),
            shadow: make(shadow("shadow, alpha-tested", ("vs_shadow", Some("fs_shadow")))),
            ground: make(Variant {
                label: "ground",
                layout: &ground_layout,
                module: &ground_shader,
                entries: ("vs_ground", Some("fs_ground")),
                buffers: &[],
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull: None,
                front_face: wgpu::FrontFace::Ccw,
                color: Some(alpha),
                depth: depth(false, DEPTH, no_bias),
                samples,
            }),
            line: make(Variant {
                label: "line",
                layout: &line_layout,
                module: &line_shader,
                entries: ("vs_main", Some("fs_main")),
                buffers: &line_buffers,
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull: None,
                front_face: wgpu::FrontFace::Ccw,
                color: Some(alpha),
                depth: depth(false, DEPTH, no_bias),
                samples,
            }),
            grid: make(Variant {
                label: "grid",
                layout: &line_layout,
                module: &line_shader,
                entries: ("vs_grid", Some("fs_grid")),
                buffers: &grid_buffers,
                topology: wgpu::PrimitiveTopology::LineList,
                cull: None,
                front_face: wgpu::FrontFace::Ccw,
                color: Some(alpha),
                depth: depth(false, DEPTH, no_bias),
                samples,
            }),
            globals,
            material,
            deform,
            lighting,
        }
    }
}
