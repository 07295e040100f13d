//! GPU buffers that grow with what is written to them (instances, lines, joints, ...), and
//! the deformation buffers the vertex shader reads (bind group 2): joint matrices and morph
//! weights, written per frame, and morph deltas, written per model set.

use crate::gpu::GpuContext;

/// A buffer rewritten from the start each time, reallocated (to the next power of two) only
/// when what is written outgrows it: after the first frames, writing allocates nothing.
pub(crate) struct GrowingBuffer {
    pub(crate) buffer: wgpu::Buffer,
    label: &'static str,
    usage: wgpu::BufferUsages,
}

impl GrowingBuffer {
    pub(crate) fn new(
        device: &wgpu::Device,
        label: &'static str,
        usage: wgpu::BufferUsages,
    ) -> GrowingBuffer {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        GrowingBuffer { buffer: Self::make(device, label, usage, 256), label, usage }
    }

    fn make(device: &wgpu::Device, label: &str, usage: wgpu::BufferUsages, bytes: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.max(64).next_multiple_of(16),
            usage,
            mapped_at_creation: false,
        })
    }

    /// Writes `bytes` at the start (nothing when empty); returns whether the buffer was
    /// reallocated (bind groups holding it must be made again).
    pub(crate) fn write(&mut self, ctx: &GpuContext, bytes: &[u8]) -> bool {
        if bytes.is_empty() {
            return false;
        }
        let grown = self.buffer.size() < bytes.len() as u64;
        if grown {
            self.buffer =
                Self::make(&ctx.device, self.label, self.usage, (bytes.len() as u64).next_power_of_two());
        }
        ctx.queue.write_buffer(&self.buffer, 0, bytes);
        grown
    }
}

/// The deformation buffers: joints (0), morph weights (1), morph deltas (2), and their bind
/// group.
pub(crate) struct Deform {
    layout: wgpu::BindGroupLayout,
    pub(crate) group: wgpu::BindGroup,
    buffers: [GrowingBuffer; 3],
}

impl Deform {
    pub(crate) fn new(device: &wgpu::Device, layout: &wgpu::BindGroupLayout) -> Deform {
        let storage = |label| GrowingBuffer::new(device, label, wgpu::BufferUsages::STORAGE);
        let buffers = [storage("joints"), storage("morph weights"), storage("morph deltas")];
        let group = Self::bind(device, layout, &buffers);
        Deform { layout: layout.clone(), group, buffers }
    }

    fn bind(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        buffers: &[GrowingBuffer; 3],
    ) -> wgpu::BindGroup {
        let entry = |binding: u32| wgpu::BindGroupEntry {
            binding,
            resource: buffers[binding as usize].buffer.as_entire_binding(),
        };
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("deform"),
            layout,
            entries: &[entry(0), entry(1), entry(2)],
        })
    }

    /// Writes `bytes` into `which` (0 joints, 1 weights, 2 deltas), growing it as needed.
    pub(crate) fn write(&mut self, ctx: &GpuContext, which: usize, bytes: &[u8]) {
        if self.buffers[which].write(ctx, bytes) {
            self.group = Self::bind(&ctx.device, &self.layout, &self.buffers);
        }
    }
}
