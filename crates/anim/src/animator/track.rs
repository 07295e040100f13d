//! What a track is: its spec as given, its compact runtime record, the handles of paths and
//! tracks, and the pose it evaluates to.

use glam::{Affine3A, DQuat, DVec3, Quat};

#[cfg(doc)]
use super::Animator;
use crate::orientation::Orientation;
use crate::playback::Playback;
use crate::roll_keys::RollKey;
use crate::scale_keys::ScaleKey;
use crate::timing::Timing;

/// A transform: translation, rotation, scale (applied scale, then rotation, then
/// translation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// World position.
    pub translation: DVec3,
    /// Unit quaternion.
    pub rotation: DQuat,
    /// Per-axis scale.
    pub scale: DVec3,
}

impl Default for Pose {
    fn default() -> Self {
        Pose { translation: DVec3::ZERO, rotation: DQuat::IDENTITY, scale: DVec3::ONE }
    }
}

impl Pose {
    /// Point `p` of this pose's moving frame in the frame's surroundings: `t + R p` (the
    /// pose's scale is not applied; see [`Self::attached_to`]).
    #[inline]
    #[must_use]
    pub fn frame_point(&self, p: DVec3) -> DVec3 {
        self.translation + self.rotation * p
    }

    /// This pose, given in the moving frame of `parent`, in `parent`'s surroundings: the
    /// translation `t_p + R_p t`, the rotation `R_p R`, the scale unchanged. A frame is a
    /// parent's position and rotation, not its scale: a model's scale sizes the model and
    /// does not stretch what rides on it (so the result is always a pose, never sheared).
    #[inline]
    #[must_use]
    pub fn attached_to(&self, parent: &Pose) -> Pose {
        Pose {
            translation: parent.frame_point(self.translation),
            rotation: parent.rotation * self.rotation,
            scale: self.scale,
        }
    }

    /// As an `f32` affine transform.
    #[inline]
    pub fn to_affine(&self) -> Affine3A {
        Affine3A::from_scale_rotation_translation(
            self.scale.as_vec3(),
            Quat::from_xyzw(
                self.rotation.x as f32,
                self.rotation.y as f32,
                self.rotation.z as f32,
                self.rotation.w as f32,
            ),
            self.translation.as_vec3(),
        )
    }
}

/// Where a track is at a clip time, how fast it moves and how it is turned: what
/// [`Animator::at_clip`] samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Position in the parent's frame (the world's without a parent).
    pub position: DVec3,
    /// Velocity per wall second (per clip second from [`Animator::motion_at_clip`]).
    pub velocity: DVec3,
    /// Rotation, the keyed roll applied.
    pub rotation: DQuat,
}

/// What to add as a track: timing, orientation, playback and scale. The default is keyed
/// timing, `Follow` with rotation-minimizing frames, looping playback and unit scale.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackSpec {
    /// Time → u.
    pub timing: Timing,
    /// Rotation.
    pub orientation: Orientation,
    /// Wall time → clip time.
    pub playback: Playback,
    /// Per-axis scale.
    pub scale: DVec3,
    /// A constant added to the path's positions: many tracks can share one path shape at
    /// different places (scene copies) without a path each.
    pub offset: DVec3,
    /// Keyed scale over clip time, multiplying `scale` (none: constant).
    pub scale_keys: Vec<ScaleKey>,
    /// Keyed roll about the model's forward axis over clip time, on top of the orientation
    /// (none: no roll).
    pub roll_keys: Vec<RollKey>,
}

impl Default for TrackSpec {
    fn default() -> Self {
        TrackSpec {
            timing: Timing::default(),
            orientation: Orientation::default(),
            playback: Playback::default(),
            scale: DVec3::ONE,
            offset: DVec3::ZERO,
            scale_keys: Vec::new(),
            roll_keys: Vec::new(),
        }
    }
}

/// One animated object: which path, how time maps to it, how it turns, how it plays.
///
/// Compact (96 bytes): the timing and orientation live in the animator's tables, shared by
/// consecutive tracks with equal ones (scene copies, swarms), so a frame streams through
/// small records and a few hot table entries.
#[derive(Clone, Debug)]
pub struct Track {
    pub(super) path: u32,
    pub(super) timing: u32,
    pub(super) orientation: u32,
    /// What the staged batch evaluation can do for this track without the general code.
    pub(super) kind: Kind,
    pub(super) playback: Playback,
    pub(super) scale: DVec3,
    pub(super) offset: DVec3,
    /// Index of its keyed scale in the animator's table, [`NO_SCALE_KEYS`] for none (16
    /// bits keep the record at 96 bytes).
    pub(super) scale_keys: u16,
}

/// [`Track::scale_keys`] of a track without keyed scale; also the number of different keyed
/// scales an animator can hold.
pub(super) const NO_SCALE_KEYS: u16 = u16::MAX;

/// An entry of the animator's parent table for a track without a parent.
pub(super) const NO_PARENT: u32 = u32::MAX;

/// A track's class for the staged batch evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    /// Rotation-minimizing `Follow` without banking: the frame comes from the batch stages.
    FollowRmf,
    /// The same with banking: the roll comes from the batch stages too.
    FollowRmfBank,
    /// Anything else: the rotation comes from [`OrientMap::matrix`].
    General,
}

impl Track {
    /// The index of the track's path.
    pub fn path(&self) -> usize {
        self.path as usize
    }
    /// Its playback settings.
    pub fn playback(&self) -> &Playback {
        &self.playback
    }
    /// The constant added to its path's positions.
    pub fn offset(&self) -> DVec3 {
        self.offset
    }
    /// Its constant per-axis scale (keyed scale, if any, multiplies it:
    /// [`Animator::scale_at_clip`](crate::Animator::scale_at_clip)).
    pub fn scale(&self) -> DVec3 {
        self.scale
    }
    /// Whether its scale is keyed over time.
    pub fn has_scale_keys(&self) -> bool {
        self.scale_keys != NO_SCALE_KEYS
    }
}

/// A path of an [`Animator`] (what [`AnimatorBuilder::add_path`](super::AnimatorBuilder::add_path) returns).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PathId(pub(super) u32);

impl PathId {
    /// The path's position in [`Animator::paths`].
    #[must_use]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A track of an [`Animator`] (what [`AnimatorBuilder::add_track`](super::AnimatorBuilder::add_track)
/// returns). Tracks are numbered in the order they are added; only the builder hands out
/// handles, so a handle names a track of the animator it came from (or, for a scene, one
/// the scene adds further down).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TrackId(pub(super) u32);

impl TrackId {
    /// The handle of the `index`-th track added (a scene's forward reference).
    #[must_use]
    #[cfg(any(feature = "scene", test))]
    pub(crate) fn new(index: usize) -> TrackId {
        TrackId(index as u32)
    }

    /// The track's position in [`Animator::tracks`] (and in the outputs of
    /// [`Animator::poses`] and [`Animator::evaluate`]).
    #[must_use]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}
