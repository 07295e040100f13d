//! Tracks attached to tracks: a track's path in another track's moving frame.
//!
//! A track with a parent moves in the parent's *frame*, its position and rotation (not its
//! scale: see [`Pose::attached_to`]), to any depth. Its world pose is
//! `t = t_p + R_p t_l`, `R = R_p R_l`, `s = s_l`, with `(t_l, R_l, s_l)` what the track
//! alone evaluates to (its path, timing, `Follow` frame and keyed scale, all in the parent's
//! frame). A `LookAt` track turns, from its world position, toward its target's world
//! position (a point target is a point of the world); its local rotation is `R_p⁻¹ R`.
//!
//! Evaluation first computes every track as if it had no parent (the staged batch), then the
//! tracks whose pose depends on another's, in [`Animator::order`]: a track comes after its
//! parent, and after the parent of the track it looks at (whose world position it needs).
//! Those two kinds of edge must not close a ring; [`AnimatorBuilder::set_parents`] checks.

use glam::{Affine3A, DVec3};

use super::{Animator, NO_PARENT, Pose, TrackId};
use crate::orientation::{OrientMap, PathPoint, TargetRef};
use crate::timing::TimeCursor;

impl Animator {
    /// The track whose frame `track` moves in, if any.
    #[inline]
    #[must_use]
    pub fn parent(&self, track: TrackId) -> Option<TrackId> {
        self.parent_of(track.index()).map(|p| TrackId(p as u32))
    }

    /// `track`'s pose in its parent's frame at wall time `wall` (the world's, without a
    /// parent): what a node hierarchy keys. No cursor state is changed.
    #[must_use]
    pub fn local_pose_at(&self, track: TrackId, wall: f64) -> Pose {
        self.local_pose(track.index(), wall)
    }

    /// `track`'s world pose at wall time `wall`, evaluated alone (its ancestors and look-at
    /// targets as needed); no cursor state is changed.
    #[must_use]
    pub fn pose_at(&self, track: TrackId, wall: f64) -> Pose {
        self.world_pose(track.index(), wall)
    }

    /// The world position of `track` at wall time `wall` (no cursor state is changed).
    #[must_use]
    pub fn position(&self, track: TrackId, wall: f64) -> DVec3 {
        self.world_position(track.index(), wall)
    }

    /// The track whose frame track `i` moves in, if any.
    #[inline]
    #[must_use]
    pub(crate) fn parent_of(&self, i: usize) -> Option<usize> {
        match self.parents.get(i) {
            Some(&p) if p != NO_PARENT => Some(p as usize),
            _ => None,
        }
    }

    /// Whether `track` looks at a target (`LookAt`: its rotation needs its world position).
    #[must_use]
    pub fn looks_at_target(&self, track: TrackId) -> bool {
        self.looks_at_index(track.index())
    }

    /// [`Animator::looks_at_target`] by index.
    pub(crate) fn looks_at_index(&self, i: usize) -> bool {
        matches!(self.orient_of(&self.tracks[i]), OrientMap::LookAt { .. })
    }

    /// The tracks whose poses must be final before track `i`'s: its parent, and the parent
    /// of the track it looks at.
    fn dependencies(&self, i: usize, parents: &[u32]) -> [Option<usize>; 2] {
        let parent = |k: usize| parents.get(k).filter(|&&p| p != NO_PARENT).map(|&p| p as usize);
        let target = match *self.orient_of(&self.tracks[i]) {
            OrientMap::LookAt { target: TargetRef::Object(j), .. } => parent(j),
            _ => None,
        };
        [parent(i), target]
    }

    /// The tracks evaluation finishes after the staged batch, each after its dependencies: the
    /// tracks with a parent or a look-at rotation, and everything they depend on. `Err`: a
    /// cycle, each track depending on the next.
    pub(super) fn order_of(&self, parents: &[u32]) -> Result<Vec<u32>, Vec<usize>> {
        let n = self.tracks.len();
        // 0: not seen, 1: on the stack, 2: placed.
        let mut state = vec![0u8; n];
        let mut order = Vec::new();
        let mut stack: Vec<(usize, usize)> = Vec::new();
        for seed in 0..n {
            let needed = parents.get(seed).is_some_and(|&p| p != NO_PARENT) || self.looks_at_index(seed);
            if !needed || state[seed] != 0 {
                continue;
            }
            state[seed] = 1;
            stack.push((seed, 0));
            while let Some(top) = stack.last_mut() {
                let (k, next) = *top;
                if next == 2 {
                    state[k] = 2;
                    order.push(k as u32);
                    stack.pop();
                    continue;
                }
                top.1 += 1;
                let Some(j) = self.dependencies(k, parents)[next] else { continue };
                match state[j] {
                    0 => {
                        state[j] = 1;
                        stack.push((j, 0));
                    }
                    1 => {
                        let from = stack.iter().position(|&(s, _)| s == j).unwrap_or(0);
                        return Err(stack[from..].iter().map(|&(s, _)| s).collect());
                    }
                    _ => {}
                }
            }
        }
        Ok(order)
    }

    /// Track `i`'s pose in the frame `frame` of its parent (`None`: the world), searching
    /// from `cursor`; `positions` gives other tracks' world positions (a `LookAt` target).
    #[inline]
    pub(super) fn local_in(
        &self,
        i: usize,
        wall: f64,
        cursor: &mut TimeCursor,
        frame: Option<&Pose>,
        positions: &dyn Fn(usize) -> DVec3,
    ) -> Pose {
        let placed = self.place(i, wall, cursor);
        let (track, orient) = (placed.track, self.orient_of(placed.track));
        let at = PathPoint {
            t: placed.clip,
            u: placed.u,
            du_dt: placed.du,
            pos: placed.pos,
            tangent_hint: placed.vel,
        };
        let rotation = match (orient, frame) {
            (OrientMap::LookAt { .. }, Some(f)) => {
                let world =
                    orient.eval(placed.path, PathPoint { pos: f.frame_point(placed.pos), ..at }, positions);
                f.rotation.inverse() * world
            }
            _ => orient.eval(placed.path, at, positions),
        };
        let rotation = self.rolled(track, placed.clip, rotation);
        Pose { translation: placed.pos, rotation, scale: self.scale_of(track, placed.clip) }
    }

    /// Track `i`'s pose in its parent's frame at wall time `wall` (the world's, without a
    /// parent): what a node hierarchy keys. No cursor state is changed.
    #[must_use]
    pub(crate) fn local_pose(&self, i: usize, wall: f64) -> Pose {
        let frame = self.parent_of(i).map(|p| self.world_pose(p, wall));
        self.local_in(i, wall, &mut TimeCursor::default(), frame.as_ref(), &|j| self.world_position(j, wall))
    }

    /// Track `i`'s world pose at wall time `wall`, evaluated alone (its ancestors and look-at
    /// targets as needed); no cursor state is changed.
    #[must_use]
    pub(crate) fn world_pose(&self, i: usize, wall: f64) -> Pose {
        // The chain from `i` up to its root, on the stack for the usual shallow hierarchies
        // (a per-frame query, for a riding camera), on the heap past 16 deep.
        const SHALLOW: usize = 16;
        let (mut shallow, mut deep, mut n) = ([0usize; SHALLOW], Vec::new(), 0);
        let mut next = Some(i);
        while let Some(k) = next {
            if n < SHALLOW {
                shallow[n] = k;
            } else {
                if deep.is_empty() {
                    deep.extend_from_slice(&shallow);
                }
                deep.push(k);
            }
            n += 1;
            next = self.parent_of(k);
        }
        let chain = if n <= SHALLOW { &shallow[..n] } else { &deep[..] };
        let mut world: Option<Pose> = None;
        for &k in chain.iter().rev() {
            let mut cursor = TimeCursor::default();
            let local =
                self.local_in(k, wall, &mut cursor, world.as_ref(), &|j| self.world_position(j, wall));
            world = Some(match &world {
                Some(p) => local.attached_to(p),
                None => local,
            });
        }
        world.unwrap_or_default()
    }

    /// The world position of track `i` at wall time `wall` (no cursor state is changed).
    #[must_use]
    pub(crate) fn world_position(&self, i: usize, wall: f64) -> DVec3 {
        let local = self.position_from(i, wall, TimeCursor::default());
        match self.parent_of(i) {
            Some(p) => self.world_pose(p, wall).frame_point(local),
            None => local,
        }
    }

    /// Track `k`'s world pose, with `world` holding the final world poses of what it depends
    /// on (its parent, its look-at target's parent: earlier in [`Self::order`]).
    fn world_in(&self, k: usize, wall: f64, cursors: &[TimeCursor], world: &[Pose]) -> Pose {
        let frame = self.parent_of(k).map(|p| world[p]);
        let at = |j: usize| {
            let local = self.position_from(j, wall, cursors[j]);
            self.parent_of(j).map_or(local, |p| world[p].frame_point(local))
        };
        let local = self.local_in(k, wall, &mut cursors[k].clone(), frame.as_ref(), &at);
        frame.map_or(local, |f| local.attached_to(&f))
    }

    /// Finishes [`Self::poses`]: the tracks of [`Self::order`], in `out` (which holds every
    /// track as if it had no parent).
    pub(super) fn finish_poses(&self, wall: f64, out: &mut [Pose], cursors: &[TimeCursor]) {
        for &k in &self.order {
            let k = k as usize;
            out[k] = self.world_in(k, wall, cursors, out);
        }
    }

    /// Finishes [`Self::evaluate`]: the tracks of [`Self::order`] in `f64` (their world poses
    /// in `world`, by track), written to `out` as affine transforms.
    pub(super) fn finish_affines(
        &self,
        wall: f64,
        out: &mut [Affine3A],
        cursors: &[TimeCursor],
        world: &mut [Pose],
    ) {
        for &k in &self.order {
            let k = k as usize;
            world[k] = self.world_in(k, wall, cursors, world);
            out[k] = world[k].to_affine();
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::{Affine3A, DQuat, DVec3};

    use super::*;
    use crate::animator::{AnimatorBuilder, Playhead, TrackId, TrackSpec};
    use crate::error::AttachError;
    use crate::orientation::{Orientation, Target};
    use crate::path::MotionPath;
    use crate::playback::{LoopMode, Playback};
    use crate::timing::Timing;

    fn path(a: &mut AnimatorBuilder, keys: &[(f64, DVec3)], closed: bool) -> crate::PathId {
        a.add_path(MotionPath::new(keys, closed, DVec3::Y).unwrap())
    }

    /// Equal rotations to 1e-9 (as quaternions, either sign; `angle_between` is `acos` of a
    /// dot product, which loses half the digits near 1).
    fn same_rotation(a: DQuat, b: DQuat) -> bool {
        (a - b).length().min((a + b).length()) < 1e-9
    }

    fn look_at(track: usize) -> Orientation {
        Orientation::LookAt {
            target: Target::Track(TrackId::new(track)),
            up: DVec3::Y,
            forward: DVec3::Z,
            model_up: DVec3::Y,
        }
    }

    #[test]
    fn a_child_rides_in_its_parents_position_and_rotation_not_its_scale() {
        // The parent moves along x at 1 unit/s, turned a quarter turn about y, scaled 3; the
        // child sits at (1, 0, 0) of the parent's frame (a two-key path that does not move).
        let mut a = Animator::builder();
        let line = path(&mut a, &[(0.0, DVec3::ZERO), (4.0, DVec3::new(4.0, 0.0, 0.0))], false);
        let still = path(&mut a, &[(0.0, DVec3::X), (4.0, DVec3::X + DVec3::splat(1e-9))], false);
        let quarter = DQuat::from_rotation_y(std::f64::consts::FRAC_PI_2);
        let parent = TrackSpec {
            timing: Timing::KeyedLinear,
            orientation: Orientation::Fixed(quarter),
            playback: Playback { mode: LoopMode::Once, ..Playback::default() },
            scale: DVec3::splat(3.0),
            ..TrackSpec::default()
        };
        let child = TrackSpec {
            timing: Timing::KeyedLinear,
            orientation: Orientation::Fixed(DQuat::IDENTITY),
            scale: DVec3::splat(0.5),
            ..TrackSpec::default()
        };
        let p = a.add_track(line, &parent).unwrap();
        let c = a.add_track(still, &child).unwrap();
        a.set_parents(&[None, Some(p)]).unwrap();
        let a = a.build().unwrap();
        let mut playhead = Playhead::new(&a);
        assert_eq!((a.parent(c), a.parent(p)), (Some(p), None));
        let mut poses = [Pose::default(); 2];
        let mut affines = [Affine3A::IDENTITY; 2];
        for t in [0.0, 1.0, 2.5, 4.0] {
            a.poses(&mut playhead, t, &mut poses);
            a.evaluate(&mut playhead, t, &mut affines);
            // R_y(90°) takes +x to -z: the child is at (t, 0, -1), turned like the parent.
            let want = DVec3::new(t, 0.0, -1.0);
            assert!((poses[1].translation - want).length() < 1e-8, "t = {t}: {}", poses[1].translation);
            assert!(same_rotation(poses[1].rotation, quarter));
            assert_eq!(poses[1].scale, DVec3::splat(0.5));
            let m = affines[1];
            assert!((m.translation.as_dvec3() - want).length() < 1e-5);
            assert!((m.matrix3.x_axis.as_dvec3() - DVec3::new(0.0, 0.0, -0.5)).length() < 1e-6);
            let alone = a.pose_at(c, t);
            assert!((alone.translation - want).length() < 1e-8 && (a.position(c, t) - want).length() < 1e-8);
            let local = a.local_pose_at(c, t);
            assert!((local.translation - DVec3::X).length() < 1e-8);
            assert!(same_rotation(local.rotation, DQuat::IDENTITY));
        }
    }

    /// A chain three deep, a `Follow` grandchild, and a world object looking at it: every
    /// evaluation (`poses`, `evaluate`, `evaluate_par`, `pose_at`) gives the pose composed
    /// by hand from each track's own local pose.
    #[test]
    fn every_evaluation_composes_the_chain() {
        let mut a = Animator::builder();
        let circle: Vec<(f64, DVec3)> = (0..=4)
            .map(|k| {
                let th = k as f64 * std::f64::consts::FRAC_PI_2;
                (k as f64, DVec3::new(3.0 * th.cos(), 0.5 * k as f64 % 2.0, 3.0 * th.sin()))
            })
            .collect();
        let mut circle = circle;
        circle[4].1 = circle[0].1;
        let loop_ = path(&mut a, &circle, true);
        let wiggle = path(
            &mut a,
            &[(0.0, DVec3::ZERO), (0.5, DVec3::new(0.5, 1.0, 0.0)), (1.5, DVec3::new(1.0, 0.0, 1.0))],
            false,
        );
        let turn = Orientation::Keyed {
            keys: vec![
                (0.0, DQuat::IDENTITY),
                (2.0, DQuat::from_rotation_z(1.0)),
                (4.0, DQuat::from_rotation_x(0.5)),
            ],
            smooth: true,
        };
        let root = TrackSpec { timing: Timing::ConstantSpeed, ..TrackSpec::default() };
        let mid = TrackSpec {
            orientation: turn,
            playback: Playback { mode: LoopMode::PingPong, ..Playback::default() },
            ..TrackSpec::default()
        };
        let leaf =
            TrackSpec { playback: Playback { speed: 1.3, ..Playback::default() }, ..TrackSpec::default() };
        // The leaf is the third track added.
        let watcher = TrackSpec { orientation: look_at(2), ..TrackSpec::default() };
        // Added out of order: the look-at first, the root last.
        let w = a.add_track(wiggle, &watcher).unwrap();
        let m = a.add_track(wiggle, &mid).unwrap();
        let l = a.add_track(wiggle, &leaf).unwrap();
        let r = a.add_track(loop_, &root).unwrap();
        a.set_parents(&[None, Some(r), Some(m), None]).unwrap();
        let a = a.build().unwrap();
        let mut playhead = Playhead::new(&a);
        let n = a.len();
        let (mut poses, mut affines, mut par) =
            (vec![Pose::default(); n], vec![Affine3A::IDENTITY; n], vec![Affine3A::IDENTITY; n]);
        for step in 0..40 {
            let t = step as f64 * 0.173;
            a.poses(&mut playhead, t, &mut poses);
            a.evaluate(&mut playhead, t, &mut affines);
            #[cfg(feature = "rayon")]
            a.evaluate_par(&mut playhead, t, &mut par);
            #[cfg(not(feature = "rayon"))]
            par.copy_from_slice(&affines);
            let local = |k: TrackId| a.local_pose_at(k, t);
            let world_r = local(r);
            let world_m = local(m).attached_to(&world_r);
            let world_l = local(l).attached_to(&world_m);
            let world_w = local(w);
            // The watcher's forward (+z) points at the leaf's world position.
            let fwd = world_w.rotation * DVec3::Z;
            let to = (world_l.translation - world_w.translation).normalize();
            assert!((fwd - to).length() < 1e-9, "t = {t}");
            for (k, want) in [(r, world_r), (m, world_m), (l, world_l), (w, world_w)] {
                let k = k.index();
                let got = poses[k];
                assert!((got.translation - want.translation).length() < 1e-9, "t = {t}, track {k}");
                assert!(
                    same_rotation(got.rotation, want.rotation),
                    "t = {t}, track {k}: {got:?} vs {want:?}"
                );
                let alone = a.pose_at(TrackId::new(k), t);
                assert!((alone.translation - want.translation).length() < 1e-9);
                let m = want.to_affine();
                for out in [&affines, &par] {
                    assert!(out[k].abs_diff_eq(m, 2e-5), "t = {t}, track {k}: {:?} vs {m:?}", out[k]);
                }
            }
        }
    }

    #[test]
    fn cycles_and_bad_parents_are_refused() {
        let mut a = Animator::builder();
        let p = path(&mut a, &[(0.0, DVec3::ZERO), (1.0, DVec3::X)], false);
        for spec in [
            TrackSpec::default(),
            TrackSpec { orientation: look_at(2), ..TrackSpec::default() },
            TrackSpec::default(),
        ] {
            a.add_track(p, &spec).unwrap();
        }
        let id = |k| Some(TrackId::new(k));
        assert_eq!(a.set_parents(&[None]), Err(AttachError::Count { given: 1, tracks: 3 }));
        assert_eq!(
            a.set_parents(&[None, id(7), None]),
            Err(AttachError::NoTrack { track: 1, parent: 7, tracks: 3 })
        );
        assert_eq!(a.set_parents(&[id(0), None, None]), Err(AttachError::Cycle { tracks: vec![0] }));
        assert_eq!(a.set_parents(&[id(2), None, id(0)]), Err(AttachError::Cycle { tracks: vec![0, 2] }));
        // Track 1 looks at c (2), which rides on 1: its rotation needs its own pose first.
        assert_eq!(a.set_parents(&[None, None, id(1)]), Err(AttachError::Cycle { tracks: vec![1] }));
        // Refused hierarchies leave the builder as it was; a good one is taken.
        assert_eq!(a.clone().build().unwrap().parent(TrackId::new(2)), None);
        a.set_parents(&[None, id(0), id(0)]).unwrap();
        let a = a.build().unwrap();
        assert_eq!((a.parent(TrackId::new(1)), a.parent(TrackId::new(2))), (id(0), id(0)));
        // Looking at each other is fine (positions do not depend on rotations).
        let mut b = Animator::builder();
        let p = path(&mut b, &[(0.0, DVec3::ZERO), (1.0, DVec3::X)], false);
        b.add_track(p, &TrackSpec { orientation: look_at(1), ..TrackSpec::default() }).unwrap();
        b.add_track(p, &TrackSpec { orientation: look_at(0), ..TrackSpec::default() }).unwrap();
        b.set_parents(&[None, None]).unwrap();
        b.build().unwrap();
    }

    #[test]
    fn deep_chains_do_not_recurse() {
        // 20 000 tracks, each riding on the previous: evaluation is a walk, not a recursion.
        let mut a = Animator::builder();
        let p = path(&mut a, &[(0.0, DVec3::ZERO), (1.0, DVec3::new(1e-3, 0.0, 0.0))], false);
        let spec = TrackSpec { orientation: Orientation::Fixed(DQuat::IDENTITY), ..TrackSpec::default() };
        let n = 20_000;
        let parents: Vec<Option<TrackId>> = (0..n).map(|k| (k > 0).then(|| TrackId::new(k - 1))).collect();
        for _ in 0..n {
            a.add_track(p, &spec).unwrap();
        }
        a.set_parents(&parents).unwrap();
        let a = a.build().unwrap();
        let mut out = vec![Pose::default(); n];
        a.poses(&mut Playhead::new(&a), 0.5, &mut out);
        let want = 0.5e-3 * n as f64;
        assert!((out[n - 1].translation.x - want).abs() < 1e-9, "{}", out[n - 1].translation);
        assert!((a.pose_at(TrackId::new(n - 1), 0.5).translation.x - want).abs() < 1e-9);
    }
}
