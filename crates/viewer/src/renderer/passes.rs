//! The passes that draw a prepared frame: the key light's shadow map, then the scene
//! (opaque and masked meshes, the ground's shadow, the grid, blended meshes back to front,
//! the overlay lines).

use super::{GpuPrimitive, Renderer};
use crate::content::FrameData;
use crate::pipelines::Surface;

impl Renderer {
    /// Batch `b`'s primitive (`None` for one not uploaded).
    pub(super) fn primitive(&self, b: &crate::instance::Batch) -> Option<&GpuPrimitive> {
        self.models.get(b.model).and_then(|m| m.get(b.primitive))
    }

    /// How batch `b`'s primitive is drawn (`None` for a primitive not uploaded).
    fn surface(&self, b: &crate::instance::Batch) -> Option<Surface> {
        self.primitive(b).map(|p| p.surface)
    }

    fn draw_batch(&self, pass: &mut wgpu::RenderPass<'_>, frame: &FrameData, i: usize) {
        let b = &frame.batches[i];
        let Some(p) = self.primitive(b) else { return };
        if p.count == 0 || b.count == 0 {
            return;
        }
        pass.set_bind_group(1, &p.material, &[]);
        pass.set_vertex_buffer(0, p.vertices.slice(..));
        pass.set_index_buffer(p.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..p.count, 0, b.start..b.start + b.count);
    }

    /// Records the passes that draw the prepared frame into `target` (a view of a texture
    /// of the renderer's format and size): the shadow map, then the scene.
    pub fn draw(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView, frame: &FrameData) {
        if self.shadows {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.shadow_map,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.globals_group, &[]);
            pass.set_bind_group(2, &self.deform.group, &[]);
            pass.set_vertex_buffer(1, self.instances.buffer.slice(..));
            let mut bound = None;
            for (i, b) in frame.batches.iter().enumerate() {
                let Some(surface) = self.surface(b) else { continue };
                let pipeline = self.pipelines.shadow_of(surface);
                if bound != Some(pipeline) {
                    pass.set_pipeline(pipeline);
                    bound = Some(pipeline);
                }
                self.draw_batch(&mut pass, frame, i);
            }
        }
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
        pass.set_bind_group(1, &self.default_material, &[]);
        pass.set_bind_group(2, &self.deform.group, &[]);
        pass.set_bind_group(3, &self.lighting_group, &[]);
        pass.set_vertex_buffer(1, self.instances.buffer.slice(..));
        let mut bound = None;
        for (i, b) in frame.batches.iter().enumerate() {
            let surface = match self.surface(b) {
                Some(Surface::Blend) | None => continue,
                Some(s) => s,
            };
            let pipeline = self.pipelines.mesh(surface, b.mirrored);
            if bound != Some(pipeline) {
                pass.set_pipeline(pipeline);
                bound = Some(pipeline);
            }
            self.draw_batch(&mut pass, frame, i);
        }
        let rect = self.ground_rect;
        if self.shadows && rect[2] > rect[0] && rect[3] > rect[1] {
            pass.set_pipeline(&self.pipelines.ground);
            pass.draw(0..6, 0..1);
        }
        if self.grid_count > 0 {
            pass.set_pipeline(&self.pipelines.grid);
            pass.set_vertex_buffer(0, self.grid.buffer.slice(..));
            pass.draw(0..self.grid_count, 0..1);
        }
        if !self.blend_order.is_empty() {
            pass.set_vertex_buffer(1, self.instances.buffer.slice(..));
            for &(_, i) in &self.blend_order {
                pass.set_pipeline(self.pipelines.mesh(Surface::Blend, frame.batches[i].mirrored));
                self.draw_batch(&mut pass, frame, i);
            }
        }
        if self.line_count > 0 {
            pass.set_pipeline(&self.pipelines.line);
            pass.set_vertex_buffer(0, self.lines.buffer.slice(..));
            pass.draw(0..6, 0..self.line_count);
        }
    }
}
