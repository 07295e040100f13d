//! # kinema-viewer
//!
//! Plays kinema scenes (objects moving along fitted B-spline paths) and glTF files (their own
//! animations) with wgpu: in a winit window with an egui timeline, or headless into PNG
//! images. One [`Renderer`] draws a [`FrameData`] into either target, so every picture the
//! window shows can be rendered without a display.
//!
//! Layout, by job: [`gpu`] (device), [`mesh`] (models on the CPU), [`material`] (glTF
//! metallic-roughness materials), [`instance`] (per-copy data), [`camera`], [`content`] (what
//! is played and the per-frame CPU work), [`environment`] (the image-based light, prefiltered
//! at start-up), [`renderer`] (GPU resources and the passes; pipelines in `pipelines.rs`,
//! textures in `textures.rs`, shaders in `src/shaders/*.wgsl`), [`headless`] and [`app`] (the
//! window).
//!
//! ```no_run
//! use kinema_viewer::{Content, Headless, Overlays};
//!
//! let mut content = Content::load("assets/scenes/default.ron".as_ref())?;
//! let mut headless = Headless::new(640, 360)?;
//! for warning in headless.load(&content) {
//!     eprintln!("warning: {warning}");
//! }
//! let image = headless.render(&mut content, 1.5, Overlays::default(), None)?;
//! image.save("frame.png").unwrap();
//! # Ok::<(), kinema_viewer::ViewerError>(())
//! ```

pub mod app;
pub mod camera;
pub mod content;
mod deform;
mod edit;
pub mod environment;
mod error;
pub mod gpu;
mod gpu_material;
pub mod headless;
pub mod instance;
pub mod look;
pub mod material;
pub mod mesh;
mod pipelines;
pub mod renderer;
mod textures;
mod timeline;
mod watch;

pub use app::{ViewOptions, run_window};
pub use camera::{Camera, Orbit};
pub use content::{Content, FrameData, Ground, Light, LightKind, Overlays, PunctualLight};
pub use error::ViewerError;
pub use gpu::GpuContext;
pub use headless::Headless;
pub use instance::{Batch, InstanceRaw, Morph};
pub use look::Look;
pub use material::{AlphaMode, Material};
pub use mesh::{Model, Morphs, Vertex, morph_offsets};
pub use renderer::Renderer;

// The crate README's example, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
