//! Authoring: everything a scene file and an editor need, apart from the runtime (feature
//! `scene`, on by default). The RON scene format and its validation into a runtime
//! [`Animator`](crate::Animator) (`scene`), the undo/redo path editor (`edit`), the RON source
//! patcher that saves edits in place (`source_patch`), atomic file writing (`atomic`) and the
//! built-in meshes (`shape`).
//!
//! The runtime modules of this crate (paths, timing, orientation, playback, the animator)
//! neither read files nor depend on this tree; built with `--no-default-features` the crate
//! has no RON and no serde.

pub(crate) mod atomic;
pub(crate) mod edit;
pub(crate) mod scene;
pub(crate) mod shape;
pub(crate) mod source_patch;
