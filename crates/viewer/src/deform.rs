//! The deformation buffers the vertex shader reads (bind group 2): joint matrices and morph
//! weights, written per frame, and morph deltas, written per model set; each grows as needed.

use crate::gpu::GpuContext;

/// The deformation buffers the vertex shader reads: joint matrices and morph weights (per
/// frame) and morph deltas (per model set).
pub(crate) struct Deform {
    layout: wgpu::BindGroupLayout,
    pub(crate) group: wgpu::BindGroup,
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

    pub(crate) fn new(device: &wgpu::Device, layout: &wgpu::BindGroupLayout) -> Deform {
        let layout = layout.clone();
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
    pub(crate) fn write(&mut self, ctx: &GpuContext, which: usize, bytes: &[u8]) {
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
