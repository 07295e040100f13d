//! glTF 2.0 animation: reading and sampling the animations of any glTF file, and exporting a
//! scene's motion as an animated glTF file.
//!
//! - [`read_gltf`] loads a `.gltf`/`.glb` with its buffers and checks every accessor
//!   against its buffer before anything is read;
//! - [`AnimationSet`] holds every animation in a compact runtime form and samples it
//!   exactly as the specification's Appendix C defines ([`clip`]);
//! - [`export`] writes a [`Scene`](crate::Scene)'s motion: exact cubic splines where the
//!   format can hold the fitted motion, adaptive keys to a tolerance elsewhere.

mod assets;
pub mod clip;
pub mod export;
pub mod load;

pub use clip::{AnimationSet, Channel, Clip, Interpolation, NodePose, Property};
pub use export::{ExportOptions, ExportReport, Exported, export_scene, shape_glb};
pub use load::{GltfFile, parse_gltf, read_gltf};
