//! The window: winit event loop, wgpu surface, egui timeline and playback controls.
//!
//! Keys: `Space` play/pause, `←`/`→` step 1/30 s (`Shift`: 1 s), `[`/`]` half/double speed,
//! `R` restart, `L` loop mode (loop / once / ping-pong), `1`–`5` overlays (curve, keys, control
//! polygon, frames, speed), `G` grid, `C` scene camera / orbit, `H` panel, `Esc` quit. Mouse:
//! left drag orbits, right or middle drag pans, the wheel zooms (switching to the orbit
//! camera). Dropping a `.ron` or `.glb`/`.gltf` file opens it; the open file and every model
//! file a scene references are watched (`notify`, in the `watch` module) and reloaded when one
//! changes, keeping the last good content and showing the error.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use kinema_anim::{LoopMode, Player};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, KeyEvent, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use crate::camera::Orbit;
use crate::content::{Content, FrameData, Overlays};
use crate::edit::{Editing, View};

mod editing;
mod frame;
use crate::error::ViewerError;
use crate::gpu::{self, GpuContext};
use crate::renderer::Renderer;
use crate::timeline::next_mode;
use crate::watch::Reload;

/// Settings of `kinema view`.
#[derive(Clone, Debug)]
pub struct ViewOptions {
    /// The scene or glTF file.
    pub file: PathBuf,
    /// Quit after presenting this many frames (for tests and timing).
    pub exit_after_frames: Option<u64>,
    /// Initial window size in logical pixels.
    pub size: (u32, u32),
    /// Camera, background and animation overrides.
    pub look: crate::Look,
}

/// What a window session measured.
#[derive(Clone, Debug, Default)]
pub struct ViewReport {
    /// Frames presented.
    pub frames: u64,
    /// From `run_window` to the first presented frame.
    pub time_to_first_frame: Duration,
    /// Mean CPU time per frame (animation, upload, encoding, egui), excluding the wait for
    /// the next surface texture.
    pub mean_cpu_frame: Duration,
    /// The adapter used.
    pub adapter: String,
}

struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    ctx: GpuContext,
    renderer: Renderer,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
}

struct App {
    opts: ViewOptions,
    started: Instant,
    content: Content,
    frame: FrameData,
    gfx: Option<Gfx>,
    error: Option<ViewerError>,
    player: Player,
    loop_mode: LoopMode,
    overlays: Overlays,
    orbit: Orbit,
    follow_scene_camera: bool,
    show_panel: bool,
    drag: Option<MouseButton>,
    cursor: Option<(f64, f64)>,
    shift: bool,
    last_instant: Option<Instant>,
    /// Live reload: a `notify` watcher on the file and its models, or (when one cannot
    /// start) a poll of the file's modification time.
    watcher: Reload,
    status: String,
    /// The panel's file line and object/animation lines, made when a file is opened.
    file_label: String,
    labels: Vec<String>,
    report: ViewReport,
    cpu_total: Duration,
    /// Events crossed recently, with when, lit on the panel for [`crate::timeline::EVENT_FLASH`].
    flashes: Vec<(String, Instant)>,
    /// Scratch for the events of one frame.
    steps: Vec<(f64, f64)>,
    crossed: Vec<kinema_anim::SceneEvent>,
    labels_now: Vec<String>,
    /// Path editing (E): the edit of the scene file, while the mode is on.
    editing: Option<Editing>,
    /// The camera drawn last and the window size (what picking projects with).
    view: Option<View>,
    ctrl: bool,
}

fn fonts() -> egui::FontDefinitions {
    let mut f = egui::FontDefinitions::empty();
    for (name, bytes) in [
        ("Ubuntu-Light", epaint_default_fonts::UBUNTU_LIGHT),
        ("Hack", epaint_default_fonts::HACK_REGULAR),
        ("NotoEmoji", epaint_default_fonts::NOTO_EMOJI_REGULAR),
        ("emoji-icon", epaint_default_fonts::EMOJI_ICON),
    ] {
        f.font_data.insert(name.to_string(), Arc::new(egui::FontData::from_static(bytes)));
    }
    f.families.insert(
        egui::FontFamily::Proportional,
        vec!["Ubuntu-Light".into(), "NotoEmoji".into(), "emoji-icon".into()],
    );
    f.families
        .insert(egui::FontFamily::Monospace, vec!["Hack".into(), "Ubuntu-Light".into(), "NotoEmoji".into()]);
    f
}

/// The orbit the window starts with: around the eye and target given, else the content's.
fn look_orbit(look: &crate::Look, content: &Content) -> Orbit {
    let own = content.default_orbit();
    match (look.eye, look.target) {
        (None, None) => own,
        (eye, target) => {
            let target = target.unwrap_or(own.target);
            Orbit::from_eye(eye.unwrap_or_else(|| own.eye()), target)
        }
    }
}

/// Opens the window and runs until it is closed (or `exit_after_frames` frames).
pub fn run_window(opts: ViewOptions) -> Result<ViewReport, ViewerError> {
    let started = Instant::now();
    let event_loop = EventLoop::new().map_err(|e| ViewerError::NoDisplay(e.to_string()))?;
    let mut content = Content::load(&opts.file)?;
    if let Some(a) = &opts.look.animation {
        content.set_animation(a)?;
    }
    if let Some(c) = &opts.look.camera {
        content.set_camera(c)?;
    }
    let orbit = look_orbit(&opts.look, &content);
    let watcher = Reload::start(&opts.file, &content);
    let mut app = App {
        opts,
        started,
        content,
        frame: FrameData::default(),
        gfx: None,
        error: None,
        player: Player::default(),
        loop_mode: LoopMode::Loop,
        overlays: Overlays::default(),
        orbit,
        follow_scene_camera: true,
        show_panel: true,
        drag: None,
        cursor: None,
        shift: false,
        last_instant: None,
        watcher,
        status: String::new(),
        file_label: String::new(),
        labels: Vec::new(),
        report: ViewReport::default(),
        cpu_total: Duration::ZERO,
        flashes: Vec::new(),
        steps: Vec::new(),
        crossed: Vec::new(),
        labels_now: Vec::new(),
        editing: None,
        view: None,
        ctrl: false,
    };
    app.refresh_labels();
    event_loop.set_control_flow(ControlFlow::Poll);
    event_loop.run_app(&mut app).map_err(|e| ViewerError::NoDisplay(e.to_string()))?;
    if let Some(e) = app.error {
        return Err(e);
    }
    let mut r = app.report;
    if r.frames > 0 {
        r.mean_cpu_frame = app.cpu_total / r.frames as u32;
    }
    Ok(r)
}

impl App {
    /// Rebuilds the panel's texts for the open content.
    fn refresh_labels(&mut self) {
        self.file_label = self.opts.file.display().to_string();
        self.labels = match &self.content {
            Content::Scene(s) => s.descriptions().to_vec(),
            Content::Gltf(gc) => gc
                .rig
                .animations()
                .clips
                .iter()
                .map(|c| format!("animation `{}`: {:.2} s", c.name, c.end()))
                .collect(),
        };
    }

    fn init(&mut self, el: &ActiveEventLoop) -> Result<(), ViewerError> {
        let title = format!("kinema — {}", self.opts.file.display());
        let attrs = Window::default_attributes()
            .with_title(title)
            .with_inner_size(winit::dpi::LogicalSize::new(self.opts.size.0, self.opts.size.1));
        let window = Arc::new(el.create_window(attrs).map_err(|e| ViewerError::NoDisplay(e.to_string()))?);
        let instance = gpu::instance(Some(Box::new(el.owned_display_handle())));
        let surface =
            instance.create_surface(window.clone()).map_err(|e| ViewerError::Surface(e.to_string()))?;
        let ctx = GpuContext::with_instance(instance, Some(&surface))?;
        let size = window.inner_size();
        let caps = surface.get_capabilities(&ctx.adapter);
        let format = caps.formats.iter().copied().find(|f| f.is_srgb()).unwrap_or(caps.formats[0]);
        let present_mode = [wgpu::PresentMode::AutoVsync, wgpu::PresentMode::Fifo]
            .into_iter()
            .find(|m| caps.present_modes.contains(m) || *m == wgpu::PresentMode::AutoVsync)
            .unwrap_or(wgpu::PresentMode::Fifo);
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes[0],
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::default(),
        };
        surface.configure(&ctx.device, &config);
        let mut renderer = Renderer::new(&ctx, format, config.width, config.height);
        for w in self.content.notes().into_iter().chain(renderer.set_models(&ctx, &self.content.models())) {
            log::warn!("{w}");
        }
        let egui_ctx = egui::Context::default();
        egui_ctx.set_fonts(fonts());
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(ctx.device.limits().max_texture_dimension_2d as usize),
        );
        let egui_renderer =
            egui_wgpu::Renderer::new(&ctx.device, format, egui_wgpu::RendererOptions::default());
        self.report.adapter = ctx.describe();
        self.gfx = Some(Gfx { window, surface, config, ctx, renderer, egui_ctx, egui_state, egui_renderer });
        Ok(())
    }

    fn open(&mut self, path: &Path) {
        match Content::load(path) {
            Ok(mut c) => {
                if let Some(a) = &self.opts.look.animation
                    && let Err(e) = c.set_animation(a)
                {
                    self.status = e.to_string();
                }
                self.content = c;
                self.opts.file = path.to_path_buf();
                // The new content's files (a scene may now reference other models).
                self.watcher = Reload::start(path, &self.content);
                self.orbit = look_orbit(&self.opts.look, &self.content);
                self.player.seek(0.0);
                self.status.clear();
                self.refresh_labels();
                if let Some(g) = &mut self.gfx {
                    for w in self
                        .content
                        .notes()
                        .into_iter()
                        .chain(g.renderer.set_models(&g.ctx, &self.content.models()))
                    {
                        log::warn!("{w}");
                    }
                    g.window.set_title(&format!("kinema — {}", path.display()));
                }
            }
            Err(e) => {
                log::error!("{e}");
                self.status = format!("{e} (showing the last good version)");
            }
        }
    }

    fn watch(&mut self) {
        if self.watcher.changed(&self.opts.file) {
            // Our own save, or a change under unsaved edits (kept; saving will refuse).
            if let Some(e) = &self.editing {
                let disk = std::fs::read_to_string(&self.opts.file).unwrap_or_default();
                if e.is_loaded_text(&disk) {
                    return;
                }
                if e.unsaved() {
                    self.status =
                        "the file changed on disk; your unsaved edits are kept (saving will refuse)".into();
                    return;
                }
                self.editing = None;
            }
            let t = self.player.time();
            let file = self.opts.file.clone();
            log::info!("reloading {} (it or a model it uses changed)", file.display());
            self.open(&file);
            self.player.seek(t);
        }
    }

    fn key(&mut self, event: &KeyEvent, el: &ActiveEventLoop) {
        if event.state != ElementState::Pressed {
            return;
        }
        if self.edit_key(&event.logical_key) {
            return;
        }
        let step = if self.shift { 1.0 } else { 1.0 / 30.0 };
        match &event.logical_key {
            Key::Named(NamedKey::Escape) => el.exit(),
            Key::Named(NamedKey::Space) => self.player.playing = !self.player.playing,
            Key::Named(NamedKey::ArrowRight) => self.player.seek(self.player.time() + step),
            Key::Named(NamedKey::ArrowLeft) => self.player.seek((self.player.time() - step).max(0.0)),
            Key::Character(c) => match c.as_str() {
                "[" => self.player.rate = (self.player.rate * 0.5).max(1.0 / 64.0),
                "]" => self.player.rate = (self.player.rate * 2.0).min(64.0),
                "r" | "R" => self.player.seek(0.0),
                "l" | "L" => self.loop_mode = next_mode(self.loop_mode),
                "1" => self.overlays.curve = !self.overlays.curve,
                "2" => self.overlays.keys = !self.overlays.keys,
                "3" => self.overlays.control = !self.overlays.control,
                "4" => self.overlays.frames = !self.overlays.frames,
                "5" => self.overlays.speed = !self.overlays.speed,
                "g" | "G" => self.overlays.grid = !self.overlays.grid,
                "c" | "C" => self.follow_scene_camera = !self.follow_scene_camera,
                "h" | "H" => self.show_panel = !self.show_panel,
                _ => {}
            },
            _ => {}
        }
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.gfx.is_none()
            && let Err(e) = self.init(el)
        {
            self.error = Some(e);
            el.exit();
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let consumed = match &mut self.gfx {
            Some(g) => g.egui_state.on_window_event(&g.window, &event).consumed,
            None => false,
        };
        match event {
            WindowEvent::CloseRequested => el.exit(),
            WindowEvent::Resized(size) => {
                if let Some(g) = &mut self.gfx
                    && size.width > 0
                    && size.height > 0
                {
                    g.config.width = size.width;
                    g.config.height = size.height;
                    g.surface.configure(&g.ctx.device, &g.config);
                    g.renderer.resize(&g.ctx, size.width, size.height);
                }
            }
            WindowEvent::RedrawRequested => {
                let minimized = self.gfx.as_ref().is_some_and(|g| {
                    let s = g.window.inner_size();
                    s.width == 0 || s.height == 0
                });
                if !minimized {
                    self.redraw(el);
                }
            }
            WindowEvent::DroppedFile(path) => self.open(&path),
            WindowEvent::ModifiersChanged(m) => {
                self.shift = m.state().shift_key();
                self.ctrl = m.state().control_key() || m.state().super_key();
            }
            WindowEvent::KeyboardInput { event, .. } if !consumed => self.key(&event, el),
            WindowEvent::MouseInput { state, button, .. } if !consumed => {
                let picked = self.edit_press(button, state);
                self.drag = (state == ElementState::Pressed && !picked).then_some(button);
            }
            WindowEvent::MouseInput { state: ElementState::Released, .. } => {
                self.drag = None;
                self.edit_release();
            }
            WindowEvent::CursorMoved { position, .. } => {
                let (x, y) = (position.x, position.y);
                self.edit_move(x, y);
                if let (Some(button), Some((px, py))) = (self.drag, self.cursor) {
                    let (dx, dy) = ((x - px) as f32, (y - py) as f32);
                    if self.follow_scene_camera {
                        self.orbit = Orbit::from_eye(self.frame.camera.eye, self.frame.camera.target);
                        self.follow_scene_camera = false;
                    }
                    let h = self.gfx.as_ref().map_or(720.0, |g| g.config.height as f32);
                    match button {
                        MouseButton::Left => self.orbit.rotate(dx, dy),
                        _ => self.orbit.pan(dx, dy, h, self.frame.camera.fov_deg),
                    }
                }
                self.cursor = Some((x, y));
            }
            WindowEvent::MouseWheel { delta, .. } if !consumed => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => (p.y / 40.0) as f32,
                };
                if self.follow_scene_camera {
                    self.orbit = Orbit::from_eye(self.frame.camera.eye, self.frame.camera.target);
                    self.follow_scene_camera = false;
                }
                self.orbit.zoom(steps);
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _el: &ActiveEventLoop) {
        self.watch();
        if let Some(g) = &self.gfx {
            g.window.request_redraw();
        }
    }
}
