//! Batch evaluation: many objects on shared paths, one pose each per frame.
//!
//! Layout in the spirit of ozz-animation's animation and sampling context: an
//! [`AnimatorBuilder`] validates paths and tracks into an immutable [`Animator`] (paths;
//! compact 96-byte tracks pointing into shared tables of time maps and orientations), and the
//! small mutable per-track cache lives apart, in a [`Playhead`] the caller owns (a
//! [`TimeCursor`] per track and the hierarchy's scratch). Evaluation takes `&self` and a
//! playhead, so one animator serves any number of playheads and threads; it is a linear walk
//! over tracks that writes into the caller's slice and never allocates. Steady
//! forward playback finds each track's interval from its cursor in O(1). The walk goes by
//! blocks of tracks through short stages (`batch`), so many tracks' dependency chains and
//! cache misses overlap.

use glam::{Affine3A, DMat3, DQuat, DVec3, Vec3A};

mod batch;
mod builder;
mod hierarchy;
mod playhead;
mod track;

pub use builder::AnimatorBuilder;
pub use playhead::Playhead;
use track::{Kind, NO_PARENT};
pub use track::{Motion, PathId, Pose, Track, TrackId, TrackSpec};

use crate::orientation::{OrientMap, PathPoint, TargetRef};
use crate::path::MotionPath;
use crate::playback::{LoopMode, Playback};
use crate::roll_keys::KeyedRoll;
use crate::scale_keys::KeyedScale;
use crate::timing::{TimeCursor, TimeMap};

/// The part of a pose every output form shares.
struct Placed<'a> {
    track: &'a Track,
    path: &'a MotionPath,
    clip: f64,
    u: f64,
    du: f64,
    vel: Option<DVec3>,
    pos: DVec3,
}

/// Paths and the tracks that move along them: validated, immutable runtime data, built by an
/// [`AnimatorBuilder`]. Evaluation state lives in a [`Playhead`].
#[derive(Clone, Debug, Default)]
pub struct Animator {
    paths: Vec<MotionPath>,
    tracks: Vec<Track>,
    /// Validated timings, shared by consecutive tracks with equal ones.
    timings: Vec<TimeMap>,
    /// Validated orientations, each with its keyed roll (if any), shared likewise.
    orients: Vec<(OrientMap, Option<KeyedRoll>)>,
    /// Validated keyed scales, shared likewise.
    scales: Vec<KeyedScale>,
    /// Each track's parent ([`NO_PARENT`] for none; see [`AnimatorBuilder::set_parents`]).
    parents: Vec<u32>,
    /// The tracks whose pose depends on another's (a parent, a look-at target) and what they
    /// depend on, each after its dependencies: evaluated after the others.
    order: Vec<u32>,
}

impl Animator {
    /// A builder: add paths and tracks, then [`build`](AnimatorBuilder::build).
    pub fn builder() -> AnimatorBuilder {
        AnimatorBuilder::new()
    }

    /// The paths.
    pub fn paths(&self) -> &[MotionPath] {
        &self.paths
    }

    /// The tracks.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// How long the animator's motion is before it repeats: the least common multiple of the
    /// tracks' periods, two laps of a ping-pong, stretched over tracks that stop (see
    /// [`Cycle`](crate::Cycle)). What a player loops over.
    #[must_use]
    pub fn cycle(&self) -> crate::Cycle {
        crate::cycle::cycle_of(self.cycle_inputs())
    }

    /// Each track's playback and clip length, the inputs of [`Animator::cycle`].
    pub(crate) fn cycle_inputs(&self) -> impl Iterator<Item = (Playback, f64)> + '_ {
        self.tracks.iter().map(|t| {
            let p = &self.paths[t.path as usize];
            (t.playback, p.end() - p.start())
        })
    }

    /// The tracks' handles, in order (the `k`-th is the `k`-th track added).
    pub fn track_ids(&self) -> impl ExactSizeIterator<Item = TrackId> + use<> {
        (0..self.tracks.len() as u32).map(TrackId)
    }

    /// Number of tracks.
    pub fn len(&self) -> usize {
        self.tracks.len()
    }

    /// `true` with no tracks.
    pub fn is_empty(&self) -> bool {
        self.tracks.is_empty()
    }

    /// Clip time, `u`, `du/dt` and (where the timing has it) the unit tangent of track `i` at wall
    /// time `wall`.
    #[inline]
    fn param(&self, track: &Track, wall: f64, cursor: &mut TimeCursor) -> (f64, f64, f64, Option<DVec3>) {
        let path = self.path_of(track);
        let clip = track.playback.clip_time(wall, path.start(), path.end());
        let (u, du, vel) = self.timing_of(track).eval_with_velocity(path, clip, cursor);
        // Playing backwards reverses the velocity, which matters for banking only by sign².
        (clip, u, du * track.playback.speed.abs(), vel)
    }

    /// Track `i`'s track, path, clip time, `u`, `du/dt` and position at wall time `wall`:
    /// the part of a pose every output form shares.
    #[inline]
    fn place(&self, i: usize, wall: f64, cursor: &mut TimeCursor) -> Placed<'_> {
        let track = &self.tracks[i];
        let path = self.path_of(track);
        let (clip, u, du, vel) = self.param(track, wall, cursor);
        Placed { track, path, clip, u, du, vel, pos: path.curve().position(u) + track.offset }
    }

    /// A track's scale at clip time `clip`: its constant scale times its keyed scale.
    #[inline]
    pub(crate) fn scale_of(&self, track: &Track, clip: f64) -> DVec3 {
        match self.scales.get(track.scale_keys as usize) {
            Some(keyed) => track.scale * keyed.eval(clip),
            None => track.scale,
        }
    }

    /// A track's keyed roll at clip time `clip`, if it rolls.
    #[inline]
    pub(crate) fn roll_at(&self, track: &Track, clip: f64) -> Option<DQuat> {
        self.orients[track.orientation as usize].1.as_ref().map(|roll| roll.rotation(clip))
    }

    /// A track's orientation `rotation` with its keyed roll at clip time `clip` applied.
    #[inline]
    pub(crate) fn rolled(&self, track: &Track, clip: f64, rotation: DQuat) -> DQuat {
        self.roll_at(track, clip).map_or(rotation, |roll| rotation * roll)
    }

    /// `track`'s scale at clip time `clip` (constant and keyed; see [`Track::scale`]).
    #[must_use]
    pub fn scale_at_clip(&self, track: TrackId, clip: f64) -> DVec3 {
        let i = track.index();
        self.scale_of(&self.tracks[i], clip)
    }

    #[inline]
    fn path_of(&self, track: &Track) -> &MotionPath {
        &self.paths[track.path as usize]
    }

    #[inline]
    fn timing_of(&self, track: &Track) -> &TimeMap {
        &self.timings[track.timing as usize]
    }

    #[inline]
    fn orient_of(&self, track: &Track) -> &OrientMap {
        &self.orients[track.orientation as usize].0
    }

    /// Whether `track` rolls by keys on top of its orientation.
    #[must_use]
    pub fn rolls(&self, track: TrackId) -> bool {
        let i = track.index();
        self.orients[self.tracks[i].orientation as usize].1.is_some()
    }

    /// Track `i`'s position in its parent's frame, searching from `cursor`.
    fn position_from(&self, i: usize, wall: f64, mut cursor: TimeCursor) -> DVec3 {
        let track = &self.tracks[i];
        let (_, u, _, _) = self.param(track, wall, &mut cursor);
        self.path_of(track).curve().position(u) + track.offset
    }

    /// `track` at clip time `clip` with the clip advancing `slope` clip seconds per wall
    /// second: position, velocity per wall second and rotation. `positions` gives the other
    /// tracks' positions (for `LookAt` an object). What an exporter samples between the
    /// [`Playback::breaks`](crate::Playback::breaks) of the track.
    #[must_use]
    pub fn at_clip(
        &self,
        track: TrackId,
        clip: f64,
        slope: f64,
        positions: &dyn Fn(TrackId) -> DVec3,
    ) -> Motion {
        let i = track.index();
        let track = &self.tracks[i];
        let path = self.path_of(track);
        let (u, du) = self.timing_of(track).eval(path, clip, &mut TimeCursor::default());
        let pos = path.curve().position(u) + track.offset;
        let vel = path.curve().velocity(u) * (du * slope);
        let at = PathPoint { t: clip, u, du_dt: du * track.playback.speed.abs(), pos, tangent_hint: None };
        let rot =
            self.rolled(track, clip, self.orient_of(track).eval(path, at, &|j| positions(TrackId(j as u32))));
        Motion { position: pos, velocity: vel, rotation: rot }
    }

    /// How far `track` has moved along its path by wall time `wall`: the path length
    /// covered, counting every lap and both legs of a ping-pong (it only grows while the
    /// track moves, whichever way). Before an endless loop's offset it is negative (the
    /// motion is periodic); a held track has covered what it played. What a walk cycle's
    /// phase follows ([`ClipRate::MatchSpeed`](crate::ClipRate::MatchSpeed)).
    #[must_use]
    pub fn distance_travelled(&self, track: TrackId, wall: f64) -> f64 {
        let i = track.index();
        let track = &self.tracks[i];
        let path = self.path_of(track);
        let pb = &track.playback;
        let (start, end) = (path.start(), path.end());
        let d = end - start;
        let table = path.arc_length();
        let total = table.length();
        if !(d > 0.0 && pb.speed != 0.0 && wall.is_finite()) {
            return 0.0;
        }
        let c = pb.clip_time(wall, start, end);
        let (u, _) = self.timing_of(track).eval(path, c, &mut TimeCursor::default());
        let s = table.length_at(u);
        let x = (wall - pb.offset) * pb.speed.abs();
        let x = if pb.is_periodic() { x } else { x.max(0.0) };
        let legs = (x / d).floor();
        // A held track: every leg played in full.
        let played = match (pb.mode, pb.repeat) {
            (LoopMode::Once, _) if x >= d => Some(1.0),
            (_, Some(r)) if legs >= r as f64 => Some(r as f64),
            _ => None,
        };
        if let Some(n) = played {
            return n * total;
        }
        let legs = if matches!(pb.mode, LoopMode::Once) { 0.0 } else { legs };
        // Within the leg: forward legs run s from 0, backward ones from the end.
        let backward = (pb.speed < 0.0) != (pb.mode == LoopMode::PingPong && legs.rem_euclid(2.0) == 1.0);
        legs * total + if backward { total - s } else { s }
    }

    /// The first clip time at which `track` reaches key `k` of its path (`u = k`): the
    /// key's own time under the keyed timings; under the arc-length timings, where the object
    /// passes the key at another time, found by a scan of 256 steps and bisection to
    /// `1e-12` of the clip. `k` past the last key answers the clip's end.
    #[must_use]
    pub fn clip_time_at_key(&self, track: TrackId, k: usize) -> f64 {
        let i = track.index();
        let track = &self.tracks[i];
        let path = self.path_of(track);
        let times = path.times();
        let Some(&keyed) = times.get(k) else { return path.end() };
        let timing = self.timing_of(track);
        if matches!(timing, TimeMap::Keyed | TimeMap::KeyedLinear) || k == 0 {
            return keyed;
        }
        self.clip_time_at_u(TrackId(i as u32), k as f64)
    }

    /// The first clip time at which `track` reaches curve parameter `u` (where a viewer's
    /// click on the curve puts a new key, so the motion around it keeps its timing): a scan of
    /// 256 steps and bisection to `1e-12` of the clip. `u` past the curve's end answers the
    /// clip's end.
    #[must_use]
    pub fn clip_time_at_u(&self, track: TrackId, target: f64) -> f64 {
        let i = track.index();
        let track = &self.tracks[i];
        let path = self.path_of(track);
        let timing = self.timing_of(track);
        let u = |t: f64| timing.eval(path, t, &mut TimeCursor::default()).0;
        let (start, end) = (path.start(), path.end());
        let steps = 256;
        let at = |j: usize| start + (end - start) * j as f64 / steps as f64;
        let Some(j) = (1..=steps).find(|&j| u(at(j)) >= target) else { return end };
        let (mut lo, mut hi) = (at(j - 1), at(j));
        while hi - lo > 1e-12 * (end - start) {
            let mid = 0.5 * (lo + hi);
            if u(mid) >= target { hi = mid } else { lo = mid }
        }
        hi
    }

    /// `track`'s motion at clip time `clip` in `[path.start(), path.end()]`, ignoring
    /// playback (velocity per clip second): what a speed overlay plots.
    pub fn motion_at_clip(&self, track: TrackId, clip: f64) -> Motion {
        self.at_clip(track, clip, 1.0, &|j| self.position(j, clip))
    }

    /// Whether `track`'s `u` is linear in clip time on each key interval (`KeyedLinear`, or
    /// `Keyed` with evenly spaced key times), so its translation is a cubic in time there.
    #[must_use]
    pub fn piecewise_linear_u(&self, track: TrackId) -> bool {
        let i = track.index();
        let track = &self.tracks[i];
        let times = self.path_of(track).times();
        match self.timing_of(track) {
            TimeMap::KeyedLinear => true,
            TimeMap::Keyed => {
                let h = (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64;
                times.windows(2).all(|w| ((w[1] - w[0]) - h).abs() <= 1e-12 * h.abs().max(1.0))
            }
            _ => false,
        }
    }

    /// `track`'s constant rotation, if its orientation is `Fixed` (and it does not roll).
    #[must_use]
    pub fn fixed_rotation(&self, track: TrackId) -> Option<DQuat> {
        let i = track.index();
        match *self.orient_of(&self.tracks[i]) {
            OrientMap::Fixed(q) if !self.rolls(track) => Some(q),
            _ => None,
        }
    }

    /// The track whose position `track`'s rotation looks at (`LookAt` an object), if any:
    /// that track's wraps and turns are kinks of `track`'s rotation.
    #[must_use]
    pub fn look_at_track(&self, track: TrackId) -> Option<TrackId> {
        self.look_at_index(track.index()).map(|t| TrackId(t as u32))
    }

    /// [`Animator::look_at_track`] by index.
    pub(crate) fn look_at_index(&self, i: usize) -> Option<usize> {
        match *self.orient_of(&self.tracks[i]) {
            OrientMap::LookAt { target: TargetRef::Object(t), .. } => Some(t),
            _ => None,
        }
    }

    /// Every track's pose at wall time `wall`, into `out` (one per track), advancing
    /// `playhead`'s cursors. No allocation once the playhead fits this animator.
    ///
    /// # Panics
    /// If `out.len() != self.len()`.
    pub fn poses(&self, playhead: &mut Playhead, wall: f64, out: &mut [Pose]) {
        assert_eq!(out.len(), self.tracks.len(), "poses: one output per track");
        let (cursors, _) = playhead.fit(self.tracks.len());
        for (i, (o, c)) in out.iter_mut().zip(cursors.iter_mut()).enumerate() {
            *o = self.local_in(i, wall, c, None, &|_| DVec3::ZERO);
        }
        self.finish_poses(wall, out, cursors);
    }

    /// Every track's transform at wall time `wall`, as `f32` affine matrices. No allocation.
    ///
    /// Tracks are evaluated in blocks of 64 by stages (time → `u`; position,
    /// velocity and frame samples; tangents and normals; matrices), each a short loop over
    /// the block, so the out-of-order core overlaps many tracks' dependency chains instead of
    /// waiting on one track's square roots and divisions at a time. Time → `u` and the
    /// positions are `f64`; the tangent and normal of rotation-minimizing `Follow` tracks
    /// are computed in `f32` (the precision of the output) and agree with
    /// [`poses`](Self::poses) to about 1e-6.
    ///
    /// # Panics
    /// If `out.len() != self.len()`.
    pub fn evaluate(&self, playhead: &mut Playhead, wall: f64, out: &mut [Affine3A]) {
        assert_eq!(out.len(), self.tracks.len(), "evaluate: one output per track");
        let (cursors, world) = playhead.fit(self.tracks.len());
        self.evaluate_blocks(0, wall, out, cursors);
        self.finish_affines(wall, out, cursors, world);
    }

    /// [`evaluate`](Self::evaluate) split over rayon's thread pool.
    #[cfg(feature = "rayon")]
    pub fn evaluate_par(&self, playhead: &mut Playhead, wall: f64, out: &mut [Affine3A]) {
        use rayon::prelude::*;
        // Small enough chunks to balance two cores on 10^4 objects, large enough to amortize
        // the scheduling; a whole number of blocks.
        const CHUNK: usize = 16 * batch::BLOCK;
        assert_eq!(out.len(), self.tracks.len(), "evaluate_par: one output per track");
        let (cursors, world) = playhead.fit(self.tracks.len());
        out.par_chunks_mut(CHUNK)
            .zip(cursors.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(chunk, (o, c))| self.evaluate_blocks(chunk * CHUNK, wall, o, c));
        self.finish_affines(wall, out, cursors, world);
    }
}

/// Rotation `m` with per-axis scale `s` and translation `t` as an `f32` affine transform.
#[inline]
fn affine(m: &DMat3, s: DVec3, t: DVec3) -> Affine3A {
    // Straight into the 16-byte-aligned columns: going through `Vec3`/`Mat3` packs 12-byte
    // values on the stack and reads them back as 16, which defeats store forwarding.
    let col = |v: DVec3| Vec3A::new(v.x as f32, v.y as f32, v.z as f32);
    Affine3A {
        matrix3: glam::Mat3A::from_cols(col(m.x_axis * s.x), col(m.y_axis * s.y), col(m.z_axis * s.z)),
        translation: col(t),
    }
}

/// The index of `item` in `table`, appending it unless it equals the last entry (tracks
/// added one after another with one spec share one entry; no search).
fn intern<T: PartialEq>(table: &mut Vec<T>, item: T) -> u32 {
    if table.last() != Some(&item) {
        table.push(item);
    }
    (table.len() - 1) as u32
}

#[cfg(test)]
mod tests;
