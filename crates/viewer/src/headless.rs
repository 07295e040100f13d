//! Headless rendering: the window's renderer drawing into an offscreen texture that is read
//! back as an image, for `kinema render` and the tests.

use crate::camera::Camera;
use crate::content::{Content, FrameData, Overlays};
use crate::error::ViewerError;
use crate::gpu::GpuContext;
use crate::renderer::Renderer;

/// The offscreen target format (what PNGs are written from).
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// An offscreen renderer of a fixed size.
pub struct Headless {
    /// The GPU.
    pub ctx: GpuContext,
    /// The renderer (the same type the window uses).
    pub renderer: Renderer,
    target: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row: u32,
    /// The last frame's CPU data.
    pub frame: FrameData,
    /// Camera, background and animation overrides (the command line's).
    pub look: crate::Look,
}

impl Headless {
    /// A `width × height` offscreen renderer on a new GPU context.
    pub fn new(width: u32, height: u32) -> Result<Headless, ViewerError> {
        if !(1..=8192).contains(&width) || !(1..=8192).contains(&height) {
            return Err(ViewerError::Settings(format!(
                "--size {width}x{height}: each side must be 1..=8192 pixels"
            )));
        }
        let ctx = GpuContext::headless()?;
        let renderer = Renderer::new(&ctx, FORMAT, width, height);
        let target = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = target.create_view(&wgpu::TextureViewDescriptor::default());
        let padded_row =
            (width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: (padded_row * height) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(Headless {
            ctx,
            renderer,
            target,
            view,
            readback,
            padded_row,
            frame: FrameData::default(),
            look: crate::Look::default(),
        })
    }

    /// The offscreen colour target.
    pub fn offscreen_view(&self) -> wgpu::TextureView {
        self.view.clone()
    }

    /// Uploads the content's models. Returns the warnings to show the user: what loading
    /// left out (undecodable images, ...) and what the device could not take.
    pub fn load(&mut self, content: &Content) -> Vec<String> {
        let mut warnings = content.notes();
        warnings.extend(self.renderer.set_models(&self.ctx, &content.models()));
        warnings
    }

    /// The CPU side of one frame, as a window frame does it: animation and instance data
    /// ([`Content::build_frame`]), buffer uploads and the encoded render pass, returned
    /// unsubmitted (what the benchmarks time).
    pub fn encode_frame(&mut self, content: &mut Content, t: f64, overlays: Overlays) -> wgpu::CommandBuffer {
        content.build_frame(t, overlays, &mut self.frame);
        self.look.apply(&mut self.frame);
        let cam = self.frame.camera;
        self.renderer.prepare(&self.ctx, &self.frame, &cam);
        let mut encoder =
            self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        self.renderer.draw(&mut encoder, &self.view, &self.frame);
        encoder.finish()
    }

    /// Renders `content` at time `t` with the scene camera (or `camera`) into an image.
    pub fn render(
        &mut self,
        content: &mut Content,
        t: f64,
        overlays: Overlays,
        camera: Option<Camera>,
    ) -> Result<image::RgbaImage, ViewerError> {
        content.build_frame(t, overlays, &mut self.frame);
        self.look.apply(&mut self.frame);
        let cam = camera.unwrap_or(self.frame.camera);
        let frame = std::mem::take(&mut self.frame);
        let img = self.render_frame(&frame, &cam);
        self.frame = frame;
        img
    }

    /// Renders a frame built by the caller (with the models last uploaded) into an image.
    pub fn render_frame(
        &mut self,
        frame: &FrameData,
        camera: &Camera,
    ) -> Result<image::RgbaImage, ViewerError> {
        self.renderer.prepare(&self.ctx, frame, camera);
        let mut encoder =
            self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("render") });
        self.renderer.draw(&mut encoder, &self.view, frame);
        let (w, h) = self.renderer.size();
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.target,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        );
        self.ctx.queue.submit([encoder.finish()]);
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.ctx
            .device
            .poll(wgpu::PollType::Wait { submission_index: None, timeout: None })
            .map_err(|e| ViewerError::Render(e.to_string()))?;
        rx.recv()
            .map_err(|e| ViewerError::Render(e.to_string()))?
            .map_err(|e| ViewerError::Render(e.to_string()))?;
        let mut pixels = Vec::with_capacity((w * h * 4) as usize);
        {
            let data = slice.get_mapped_range().map_err(|e| ViewerError::Render(e.to_string()))?;
            for row in data.chunks(self.padded_row as usize).take(h as usize) {
                pixels.extend_from_slice(&row[..(w * 4) as usize]);
            }
        }
        self.readback.unmap();
        image::RgbaImage::from_raw(w, h, pixels).ok_or_else(|| ViewerError::Render("readback size".into()))
    }
}

/// Encodes an image as PNG bytes.
pub fn png_bytes(img: &image::RgbaImage) -> Result<Vec<u8>, ViewerError> {
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| ViewerError::Image { file: "<png>".into(), message: e.to_string() })?;
    Ok(out.into_inner())
}

/// Encodes frames as a looping animated GIF at `fps`.
pub fn gif_bytes(frames: &[image::RgbaImage], fps: f64) -> Result<Vec<u8>, ViewerError> {
    use image::codecs::gif::{GifEncoder, Repeat};
    let mut out = Vec::new();
    {
        let mut enc = GifEncoder::new_with_speed(&mut out, 10);
        enc.set_repeat(Repeat::Infinite)
            .map_err(|e| ViewerError::Image { file: "<gif>".into(), message: e.to_string() })?;
        let delay = image::Delay::from_numer_denom_ms((1000.0 / fps).round() as u32, 1);
        for f in frames {
            enc.encode_frame(image::Frame::from_parts(f.clone(), 0, 0, delay))
                .map_err(|e| ViewerError::Image { file: "<gif>".into(), message: e.to_string() })?;
        }
    }
    Ok(out)
}
