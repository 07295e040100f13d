//! Building an [`Animator`]: paths and tracks are added and validated one by one, references
//! between tracks (a `LookAt` target, a parent) are checked when the animator is built, and
//! the result is immutable.

use super::track::{Kind, NO_PARENT, NO_SCALE_KEYS};
use super::{Animator, PathId, Track, TrackId, TrackSpec, intern};
use crate::error::{AttachError, Problem};
use crate::orientation::{FrameKind, OrientMap};
use crate::path::MotionPath;
use crate::roll_keys::KeyedRoll;
use crate::scale_keys::KeyedScale;

/// Collects paths and tracks, validating each as it is added, and builds the immutable
/// [`Animator`] once every track a `LookAt` targets exists.
///
/// ```
/// use glam::DVec3;
/// use kinema_anim::{Animator, MotionPath, Playhead, Pose, TrackSpec};
///
/// let keys = [(0.0, DVec3::ZERO), (1.0, DVec3::X), (2.0, DVec3::new(2.0, 1.0, 0.0))];
/// let mut builder = Animator::builder();
/// let path = builder.add_path(MotionPath::new(&keys, false, DVec3::Y).unwrap());
/// builder.add_track(path, &TrackSpec::default()).unwrap();
/// let animator = builder.build().unwrap();
/// let mut playhead = Playhead::new(&animator); // one per player; the animator is shared
/// let mut poses = [Pose::default()];
/// animator.poses(&mut playhead, 1.0, &mut poses);
/// assert!((poses[0].translation - DVec3::X).length() < 1e-12);
/// ```
#[derive(Clone, Debug, Default)]
pub struct AnimatorBuilder {
    animator: Animator,
}

impl AnimatorBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a path; returns its handle.
    pub fn add_path(&mut self, path: MotionPath) -> PathId {
        self.animator.paths.push(path);
        PathId(self.animator.paths.len() as u32 - 1)
    }

    /// The paths added.
    pub fn paths(&self) -> &[MotionPath] {
        &self.animator.paths
    }

    /// The handles of the tracks added, in order.
    pub fn track_ids(&self) -> impl ExactSizeIterator<Item = TrackId> + use<> {
        self.animator.track_ids()
    }

    /// Number of tracks added.
    pub fn len(&self) -> usize {
        self.animator.tracks.len()
    }

    /// `true` with no tracks.
    pub fn is_empty(&self) -> bool {
        self.animator.tracks.is_empty()
    }

    /// Adds a track on path `path`. A `LookAt` orientation names the track it looks at as
    /// [`Target::Track`](crate::Target::Track) (the track may be added later:
    /// [`build`](Self::build) checks that it was); names (`Target::Object`) are a scene's, which
    /// resolves them before it adds its tracks. Problems are located relative to the track
    /// (`timing`, `orientation.target`, ...): a caller such as the scene loader prefixes its own
    /// place.
    pub fn add_track(&mut self, path: PathId, spec: &TrackSpec) -> Result<TrackId, Vec<Problem>> {
        let TrackSpec { timing, orientation, playback, scale, offset, scale_keys, roll_keys } = spec;
        let (playback, scale) = (*playback, *scale);
        let mut problems = Vec::new();
        let path = path.index();
        if path >= self.animator.paths.len() {
            problems.push(Problem { at: "path".into(), message: format!("no path {path} in this animator") });
        }
        if !(playback.speed.is_finite() && playback.offset.is_finite()) {
            problems
                .push(Problem { at: "playback".into(), message: "speed and offset must be finite".into() });
        }
        if !offset.is_finite() {
            problems.push(Problem { at: "offset".into(), message: "not finite".into() });
        }
        if !(scale.is_finite() && scale.abs().max_element() <= crate::MAX_COORDINATE) {
            // (Beyond it the `f32` transforms would overflow.)
            problems.push(Problem {
                at: "scale".into(),
                message: format!(
                    "must be finite and at most {:e} in size, got {scale}",
                    crate::MAX_COORDINATE
                ),
            });
        }
        let timing = timing.build("timing").map_err(|p| problems.extend(p)).ok();
        let orientation = orientation.build("orientation").map_err(|p| problems.extend(p)).ok();
        let keyed = if scale_keys.is_empty() {
            None
        } else if self.animator.scales.len() >= NO_SCALE_KEYS as usize {
            problems.push(Problem {
                at: "scale_keys".into(),
                message: format!("an animator holds at most {NO_SCALE_KEYS} different keyed scales"),
            });
            None
        } else {
            KeyedScale::new(scale_keys).map_err(|p| problems.extend(p)).ok()
        };
        let roll = if roll_keys.is_empty() {
            None
        } else {
            KeyedRoll::new(roll_keys, spec.orientation.model_forward()).map_err(|p| problems.extend(p)).ok()
        };
        let (Some(timing), Some(orientation), true) = (timing, orientation, problems.is_empty()) else {
            return Err(problems);
        };
        let scale_keys = keyed.map_or(NO_SCALE_KEYS, |k| intern(&mut self.animator.scales, k) as u16);
        let index = self.animator.tracks.len();
        let kind = match orientation {
            // Rolling tracks take the one-track orientation code, which applies the roll.
            _ if roll.is_some() => Kind::General,
            OrientMap::Follow { frame: FrameKind::RotationMinimizing, bank: None, .. } => Kind::FollowRmf,
            OrientMap::Follow { frame: FrameKind::RotationMinimizing, bank: Some(_), .. } => {
                Kind::FollowRmfBank
            }
            _ => Kind::General,
        };
        let timing = intern(&mut self.animator.timings, timing);
        let orientation = intern(&mut self.animator.orients, (orientation, roll));
        self.animator.tracks.push(Track {
            path: path as u32,
            timing,
            orientation,
            kind,
            playback,
            scale,
            offset: *offset,
            scale_keys,
        });
        Ok(TrackId(index as u32))
    }

    /// Attaches tracks to tracks: `parents[i]` is the track in whose moving frame track `i`'s
    /// path lies (`None`: the world). Replaces any earlier hierarchy; tracks added after it
    /// have no parent.
    ///
    /// # Errors
    /// Not one entry per track; a parent that is not a track; a cycle (a track its own
    /// parent or ancestor, or looking at a track that moves in its own frame). The builder is
    /// unchanged then.
    pub fn set_parents(&mut self, parents: &[Option<TrackId>]) -> Result<(), AttachError> {
        let n = self.animator.tracks.len();
        if parents.len() != n {
            return Err(AttachError::Count { given: parents.len(), tracks: n });
        }
        let mut table = Vec::with_capacity(n);
        for (track, p) in parents.iter().enumerate() {
            table.push(match p {
                Some(p) if p.index() >= n => {
                    return Err(AttachError::NoTrack { track, parent: p.index(), tracks: n });
                }
                Some(p) => p.0,
                None => NO_PARENT,
            });
        }
        self.animator.order_of(&table).map_err(|tracks| AttachError::Cycle { tracks })?;
        self.animator.parents = table;
        Ok(())
    }

    /// The track whose position track `i`'s rotation looks at (see
    /// [`Animator::look_at_track`]).
    #[must_use]
    pub fn look_at_track(&self, track: TrackId) -> Option<TrackId> {
        self.animator.look_at_track(track)
    }

    /// The first clip time at which track `track` reaches key `k` of its path (see
    /// [`Animator::clip_time_at_key`]): what a scene needs of a track while it is built.
    #[must_use]
    pub fn clip_time_at_key(&self, track: TrackId, k: usize) -> f64 {
        self.animator.clip_time_at_key(track, k)
    }

    /// The animator: every track a `LookAt` orientation targets must have been added.
    ///
    /// # Errors
    /// A problem at `tracks[i].orientation.target` for each track that looks at a track
    /// never added.
    pub fn build(self) -> Result<Animator, Vec<Problem>> {
        let mut animator = self.animator;
        let n = animator.tracks.len();
        let problems: Vec<Problem> = (0..n)
            .filter_map(|i| match animator.look_at_index(i) {
                Some(t) if t >= n => Some(Problem {
                    at: format!("tracks[{i}].orientation.target"),
                    message: format!("looks at track {t}, but the animator has {n} tracks"),
                }),
                _ => None,
            })
            .collect();
        if !problems.is_empty() {
            return Err(problems);
        }
        animator.parents.resize(n, NO_PARENT);
        // The hierarchy was checked by `set_parents`; tracks added after it have no parent,
        // so nothing depends on their frames and they close no cycle.
        animator.order = animator.order_of(&animator.parents).map_err(|tracks| {
            vec![Problem { at: "tracks".into(), message: format!("a cycle through tracks {tracks:?}") }]
        })?;
        Ok(animator)
    }
}
