//! # kinema-gltf
//!
//! glTF 2.0 for kinema: reading any glTF file, sampling its animations, and exporting a
//! scene's motion as an animated glTF file. The runtime (`kinema-anim`) knows nothing of
//! files in this format; this crate is where they are read and written.
//!
//! - [`read_gltf`] loads a `.gltf`/`.glb` with its buffers and checks every accessor
//!   against its buffer before anything is read ([`load`]);
//! - [`AnimationSet`] holds every animation in a compact runtime form and samples it
//!   exactly as the specification's Appendix C defines ([`clip`]);
//! - [`Skeleton`] holds a file's node hierarchy and skins: world and skinning matrices from
//!   node-local poses ([`skin`]), skinning matrices as [`JointMatrix`] (the affine 3×4
//!   the GPU reads, [`joint_matrix`]);
//! - [`Rig`] and [`CharacterState`] evaluate many characters, each at its own time, without
//!   allocating ([`character`]);
//! - [`read_primitive`] reads a mesh primitive's vertex data, for the viewer and the export
//!   alike ([`mesh`]);
//! - `export` (feature `export`, on by default) writes a scene's motion: exact cubic splines
//!   where the format can hold the fitted motion, adaptive keys to a tolerance elsewhere;
//! - `binding` (feature `scene`, which `export` includes) plays a scene object's clip on a
//!   character, rate-matched to its path.
//!
//! Built with `default-features = false` the crate is the runtime alone: reading, sampling,
//! skeletons and characters, over `kinema-anim`'s runtime (no RON scenes, no export).

#[cfg(feature = "export")]
mod assets;
#[cfg(target_arch = "x86_64")]
mod avx;
#[cfg(feature = "scene")]
pub mod binding;
pub mod character;
mod check;
pub mod clip;
mod error;
#[cfg(feature = "export")]
pub mod export;
pub mod joint_matrix;
mod lanes;
pub mod load;
pub mod mesh;
pub mod root_motion;
pub mod sampler;
pub mod skin;

#[cfg(feature = "scene")]
pub use binding::{BoundClip, ClipBinding};
pub use character::{BlendLayer, CharacterState, Outputs, Rig};
pub use clip::{AnimationSet, Channel, Clip, Interpolation, NodePose, Property};
pub use error::GltfError;
#[cfg(feature = "export")]
pub use export::{
    ExportOptions, ExportReport, Exported, KeyInterpolation, NodeReport, export_scene,
    export_scene_with_progress, shape_glb,
};
pub use joint_matrix::JointMatrix;
pub use load::{GltfFile, external_files, parse_gltf, read_gltf};
pub use mesh::{MorphTarget, PrimitiveData, read_primitive};
pub use root_motion::RootMotion;
pub use skin::{MAX_JOINTS, Skeleton, Skin, VertexInfluences, read_influences, skin_point};

// The crate README's example, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(all(doctest, feature = "export"))]
pub struct ReadmeDoctests;
