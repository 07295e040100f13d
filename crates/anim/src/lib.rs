//! # kinema-anim
//!
//! Keyframes to motion. A [`MotionPath`] is built once from keys `(time, position)`: the uniform
//! cubic B-spline through the positions (from `kinema-curve`), its arc-length table and
//! rotation-minimizing frames. Per object, a [`Timing`] maps clip time to the curve parameter
//! `u`, an [`Orientation`] gives the rotation, and a [`Playback`] maps wall time to clip time.
//! An [`Animator`], built once by an [`AnimatorBuilder`], evaluates many objects per frame
//! into a caller's slice without allocating, each player keeping its own [`Playhead`]; a
//! [`Scene`] is the same loaded from RON with a camera and a light.
//!
//! The crate is two module trees. The runtime (paths, timing, orientation, playback, the
//! animator, events) reads no files and needs neither RON nor serde: build it with
//! `default-features = false` (feature `serde` adds serde derives to its spec types).
//! Authoring, behind the default feature `scene`, holds the RON scene format and its
//! validation, the path editor, the RON source patcher, atomic file writes and the built-in
//! meshes. File formats for models and exports (glTF, JSON, base64 URIs) live in
//! `kinema-gltf`, which builds on the public query API here ([`Animator::at_clip`], [`Playback::breaks`], [`Scene::cycle`], ...).
//!
//! ```
//! use glam::DVec3;
//! use kinema_anim::{Animator, MotionPath, Playhead, Pose, Timing, TrackSpec};
//!
//! let keys = [(0.0, DVec3::ZERO), (1.0, DVec3::new(2.0, 0.0, 1.0)), (3.0, DVec3::new(4.0, 1.0, 0.0))];
//! let mut builder = Animator::builder();
//! let path = builder.add_path(MotionPath::new(&keys, false, DVec3::Y).unwrap());
//! let spec = TrackSpec { timing: Timing::Keyed, ..TrackSpec::default() };
//! builder.add_track(path, &spec).unwrap();
//! let animator = builder.build().unwrap(); // immutable: share it across players and threads
//! let mut playhead = Playhead::new(&animator); // each player's own evaluation state
//! let mut poses = [Pose::default()];
//! animator.poses(&mut playhead, 1.0, &mut poses);
//! assert!((poses[0].translation - keys[1].1).length() < 1e-12); // keyed: at D_1 at t_1
//! ```

mod animator;
#[cfg(feature = "scene")]
mod authoring;
mod clip_rate;
mod cycle;
mod error;
mod events;
mod monotone;
mod orientation;
mod path;
mod playback;
mod roll_keys;
mod scale_keys;
#[cfg(feature = "serde")]
mod serde_defaults;
pub mod speed_blend;
mod timing;

pub use animator::{Animator, AnimatorBuilder, Motion, PathId, Playhead, Pose, Track, TrackId, TrackSpec};
#[cfg(feature = "scene")]
pub use authoring::atomic::write_atomic_with;
#[cfg(feature = "scene")]
pub use authoring::edit::{PathRef, SceneEditor};
#[cfg(feature = "scene")]
pub use authoring::scene::{
    CameraPose, CameraSpec, Copies, KeySpec, LightSpec, ModelSource, ObjectInfo, ObjectSpec, PathSpec, Scene,
    SceneEvent, SceneSpec, Shape, parse_scene,
};
#[cfg(feature = "scene")]
pub use authoring::shape::Mesh;
#[cfg(feature = "scene")]
pub use authoring::source_patch::{patch_paths, save_patched};
pub use clip_rate::{ClipRate, ClipSpec};
pub use cycle::{Cycle, MAX_CYCLE};
pub use error::{AnimError, AttachError, EditError, Problem};
pub use events::{Crossing, EventKind, EventSpec, EventTrack, MAX_EVENT_LEGS};
pub use monotone::MonotoneCubic;
pub use orientation::{BANK_WINDOW, Bank, FrameKind, GRAVITY, Orientation, Target};
pub use path::{MAX_COORDINATE, MotionPath};
pub use playback::{LoopMode, MAX_LAPS, Playback, Player};
pub use roll_keys::{KeyedRoll, RollKey};
pub use scale_keys::{KeyedScale, ScaleKey, ScaleValue};
pub use speed_blend::{BlendClip, PhaseTable, SPEED_WINDOW, blend_weights};
pub use timing::{TimeCursor, Timing};

// The crate README's example, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
