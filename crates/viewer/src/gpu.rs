//! The GPU context: instance, adapter, device and queue.

use crate::error::ViewerError;

/// A wgpu device and what it came from.
pub struct GpuContext {
    /// The instance (needed to create window surfaces).
    pub instance: wgpu::Instance,
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

/// The backends to try: `WGPU_BACKEND` if set, else Vulkan/Metal/DX12 and GL.
fn backends() -> wgpu::Backends {
    wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY | wgpu::Backends::GL)
}

/// A new instance (with the display handle the window will use, if any).
pub fn instance(display: Option<Box<dyn wgpu::wgt::WgpuHasDisplayHandle>>) -> wgpu::Instance {
    let desc = match display {
        Some(d) => wgpu::InstanceDescriptor::new_with_display_handle(d),
        None => wgpu::InstanceDescriptor::new_without_display_handle(),
    };
    wgpu::Instance::new(wgpu::InstanceDescriptor { backends: backends(), ..desc })
}

impl GpuContext {
    /// A context for offscreen rendering.
    pub fn headless() -> Result<GpuContext, ViewerError> {
        GpuContext::with_instance(instance(None), None)
    }

    /// A context on `instance` whose adapter can present to `surface` (if given).
    pub fn with_instance(
        instance: wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<GpuContext, ViewerError> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: surface,
            apply_limit_buckets: false,
        }))
        .map_err(|e| ViewerError::NoAdapter { detail: e.to_string() })?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("kinema"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| ViewerError::Device(e.to_string()))?;
        Ok(GpuContext { instance, adapter, device, queue })
    }

    /// The adapter's name and backend, for messages.
    pub fn describe(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?})", info.name, info.backend)
    }

    /// The largest MSAA sample count up to 4 that `format` supports here.
    pub fn sample_count(&self, format: wgpu::TextureFormat) -> u32 {
        let flags = self.adapter.get_texture_format_features(format).flags;
        [4, 2].into_iter().find(|&n| flags.sample_count_supported(n)).unwrap_or(1)
    }
}
