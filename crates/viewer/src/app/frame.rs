//! One window frame, stage by stage: advance the playhead (lighting the events it crosses),
//! build the frame's content, choose the camera, draw the scene, run and paint the timeline
//! panel, present, and apply what the panel changed.

use std::time::Instant;

use winit::event_loop::ActiveEventLoop;

use kinema_anim::KeySpec;

use super::editing::{self, MarkerDrag};
use super::{App, Gfx};
use crate::camera::Camera;
use crate::content::Overlays;
use crate::edit::{Editing, View};
use crate::timeline::{EVENT_FLASH, timeline_steps, timeline_time};

/// The panel's controls: read from the app before the panel runs, written back after.
struct PanelControls {
    playing: bool,
    rate: f64,
    follow_scene_camera: bool,
    overlays: Overlays,
    /// A time the slider was dragged to.
    scrub: Option<f64>,
    /// A key marker dragged on the key strip.
    marker_drag: Option<MarkerDrag>,
}

/// What the panel shows and does not change.
struct PanelView<'a> {
    show: bool,
    now: Instant,
    time: f64,
    duration: f64,
    loop_name: &'static str,
    file: &'a str,
    status: &'a str,
    objects: &'a [String],
    flashes: &'a [(String, Instant)],
    /// The picked object's keys and the picked key, in edit mode.
    markers: Option<(&'a [KeySpec], usize)>,
}

impl App {
    pub(super) fn redraw(&mut self, el: &ActiveEventLoop) {
        let now = Instant::now();
        let t = self.advance(now);
        let cpu_start = Instant::now();
        self.content.build_frame(t, self.overlays, &mut self.frame);
        self.opts.look.apply(&mut self.frame);
        let camera = self.frame_camera();
        if let (Some(e), Some(c)) = (&mut self.editing, self.content.scene_mut()) {
            e.follow(&c.scene, t);
        }
        let Some(g) = &mut self.gfx else { return };
        let view = View { camera, width: g.config.width, height: g.config.height };
        if let Some(e) = &self.editing {
            e.gizmo_lines(&view, &mut self.frame.lines);
        }
        self.view = Some(view);
        g.renderer.prepare(&g.ctx, &self.frame, &camera);
        let surface_texture = match g.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(s) | wgpu::CurrentSurfaceTexture::Suboptimal(s) => s,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                g.surface.configure(&g.ctx.device, &g.config);
                return;
            }
            _ => return,
        };
        let cpu_before_wait = cpu_start.elapsed();
        let cpu_resume = Instant::now();
        let target = surface_texture.texture.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder =
            g.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        g.renderer.draw(&mut encoder, &target, &self.frame);

        let mut controls = PanelControls {
            playing: self.player.playing,
            rate: self.player.rate,
            follow_scene_camera: self.follow_scene_camera,
            overlays: self.overlays,
            scrub: None,
            marker_drag: None,
        };
        // Borrowed, not rebuilt: the panel's texts change only when a file is opened.
        let panel = PanelView {
            show: self.show_panel,
            now,
            time: t,
            duration: self.content.duration(),
            loop_name: self.loop_mode.name(),
            file: &self.file_label,
            status: &self.status,
            objects: &self.labels,
            flashes: &self.flashes,
            markers: self.editing.as_ref().and_then(Editing::picked_keys),
        };
        let raw = g.egui_state.take_egui_input(&g.window);
        let out = g.egui_ctx.run_ui(raw, |ui| timeline_panel(ui, &panel, &mut controls));
        paint_panel(g, encoder, &target, out);
        g.window.pre_present_notify();
        g.ctx.queue.present(surface_texture);

        if let Some(s) = controls.scrub {
            self.player.seek(s);
        }
        self.player.rate = controls.rate;
        self.player.playing = controls.playing;
        self.follow_scene_camera = controls.follow_scene_camera;
        self.overlays = controls.overlays;
        // (After the frame: the markers' drag edits the scene the frame was built from.)
        self.marker_drag(controls.marker_drag);
        self.cpu_total += cpu_before_wait + cpu_resume.elapsed();
        self.report.frames += 1;
        if self.report.frames == 1 {
            self.report.time_to_first_frame = self.started.elapsed();
        }
        if self.opts.exit_after_frames.is_some_and(|n| self.report.frames >= n) {
            el.exit();
        }
    }

    /// Advances the playhead to `now`, lights the events crossed by playing (not by seeking,
    /// which happens elsewhere), and returns the clip time to show.
    fn advance(&mut self, now: Instant) -> f64 {
        let duration = self.content.duration();
        let before = self.player.time();
        if let Some(last) = self.last_instant {
            self.player.advance((now - last).as_secs_f64());
        }
        self.last_instant = Some(now);
        timeline_steps(self.loop_mode, before, self.player.time(), duration, &mut self.steps);
        for &(a, b) in &self.steps {
            self.content.events_between(a, b, &mut self.crossed, &mut self.labels_now);
            self.flashes.extend(self.labels_now.drain(..).map(|l| (l, now)));
        }
        self.flashes.retain(|(_, at)| now - *at < EVENT_FLASH);
        if self.flashes.len() > 12 {
            self.flashes.drain(..self.flashes.len() - 12);
        }
        timeline_time(self.loop_mode, self.player.time(), duration)
    }

    /// The scene's camera, or the orbit camera around the content.
    fn frame_camera(&self) -> Camera {
        if self.follow_scene_camera {
            return self.frame.camera;
        }
        let (_, r) = self.content.extent();
        let mut camera = self.orbit.camera(self.frame.camera.fov_deg, r);
        // An orthographic file camera (`--camera`) stays orthographic; zooming scales it.
        if let Some(h) = self.frame.camera.ortho {
            let start = self.content.default_orbit().distance.max(1e-9);
            camera.ortho = Some(h * self.orbit.distance / start);
        }
        camera
    }
}

/// The timeline panel at the bottom of the window: play, the time slider, speed, loop mode,
/// the picked object's key strip, the events crossed, the overlays, the file and its status.
fn timeline_panel(ui: &mut egui::Ui, p: &PanelView, c: &mut PanelControls) {
    if !p.show {
        return;
    }
    egui::Panel::bottom("timeline").show(ui, |ui| {
        ui.horizontal(|ui| {
            if ui.button(if c.playing { "⏸ pause" } else { "▶ play" }).clicked() {
                c.playing = !c.playing;
            }
            let mut tt = p.time;
            if ui.add(egui::Slider::new(&mut tt, 0.0..=p.duration).text("s")).changed() {
                c.scrub = Some(tt);
            }
            ui.add(egui::Slider::new(&mut c.rate, 1.0 / 16.0..=16.0).logarithmic(true).text("speed"));
            ui.label(format!("loop: {}", p.loop_name));
            ui.checkbox(&mut c.follow_scene_camera, "scene camera");
        });
        if let Some((keys, picked)) = p.markers {
            c.marker_drag = editing::key_markers(ui, keys, picked);
        }
        if !p.flashes.is_empty() {
            ui.horizontal_wrapped(|ui| {
                for (label, at) in p.flashes.iter().rev() {
                    // Bright when crossed, fading out over the flash.
                    let fade = 1.0 - (p.now - *at).as_secs_f32() / EVENT_FLASH.as_secs_f32();
                    let alpha = (80.0 + 175.0 * fade.clamp(0.0, 1.0)) as u8;
                    let color = egui::Color32::from_rgba_unmultiplied(255, 210, 60, alpha);
                    ui.colored_label(color, format!("◆ {label}"));
                }
            });
        }
        ui.horizontal(|ui| {
            let o = &mut c.overlays;
            ui.checkbox(&mut o.curve, "curve");
            ui.checkbox(&mut o.keys, "keys");
            ui.checkbox(&mut o.control, "control polygon");
            ui.checkbox(&mut o.frames, "frames");
            ui.checkbox(&mut o.speed, "speed");
            ui.checkbox(&mut o.grid, "grid");
        });
        ui.label(p.file);
        if !p.status.is_empty() {
            ui.colored_label(egui::Color32::from_rgb(255, 110, 90), p.status);
        }
        egui::CollapsingHeader::new(format!("{} objects / animations", p.objects.len())).show(ui, |ui| {
            egui::ScrollArea::vertical().max_height(120.0).show(ui, |ui| {
                for o in p.objects.iter().take(500) {
                    ui.label(o);
                }
            });
        });
    });
}

/// Tessellates the panel's output, paints it over the frame in `target` and submits the
/// frame's commands; egui's texture deltas are applied before and freed after, every frame.
fn paint_panel(
    g: &mut Gfx,
    mut encoder: wgpu::CommandEncoder,
    target: &wgpu::TextureView,
    mut out: egui::FullOutput,
) {
    let mut textures = std::mem::take(&mut out.textures_delta);
    g.egui_state.handle_platform_output(&g.window, out.platform_output);
    let jobs = g.egui_ctx.tessellate(out.shapes, out.pixels_per_point);
    let screen = egui_wgpu::ScreenDescriptor {
        size_in_pixels: [g.config.width, g.config.height],
        pixels_per_point: out.pixels_per_point,
    };
    for (id, deltas) in textures.set.drain() {
        for delta in &deltas {
            g.egui_renderer.update_texture(&g.ctx.device, &g.ctx.queue, id, delta);
        }
    }
    let extra = g.egui_renderer.update_buffers(&g.ctx.device, &g.ctx.queue, &mut encoder, &jobs, &screen);
    {
        let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("egui"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        g.egui_renderer.render(&mut pass.forget_lifetime(), &jobs, &screen);
    }
    for id in textures.free.drain() {
        g.egui_renderer.free_texture(&id);
    }
    g.ctx.queue.submit(extra.into_iter().chain([encoder.finish()]));
}
