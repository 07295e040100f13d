//! The lane evaluation behind [`Rig::evaluate_all`]: characters gathered into groups of four
//! or eight (a "quad" below, whatever its width) by the clips they play, each group's keys
//! located lane by lane, then three passes over its nodes (poses, world matrices parents
//! first, skinning matrices), with a per-thread scratch.

use std::cell::Cell;

use glam::{Vec3, Vec4};
use kinema_anim::Playback;
use kinema_curve::f32_lanes::F32Lanes;
use smallvec::SmallVec;

use super::{CharacterState, Cursors, Rig};
#[cfg(target_arch = "x86_64")]
use crate::avx::{F32x8, dispatch};
use crate::clip::{Clip, NodePose, Property};
use crate::joint_matrix::JointMatrix;
use crate::lanes::{AffineLanes, TrsLanes};
use crate::sampler::{ClipSampler, LaneKeys, Source, sample_general};

impl Rig {
    /// Evaluates `characters` a group to the lanes (eight where the processor has AVX, else
    /// four), the skinning matrices into `out` (the `k`-th character's from
    /// `out[k · joint_count]`) or each character's own buffer.
    pub(super) fn evaluate_with<'a>(
        &self,
        characters: impl IntoIterator<Item = &'a mut CharacterState>,
        out: Option<&mut [JointMatrix]>,
    ) {
        thread_local! {
            static SCRATCH: Cell<Scratches> = const { Cell::new(Scratches::EMPTY) };
        }
        // Taken out while in use (an evaluation started from inside `characters` gets a
        // scratch of its own), put back after.
        let mut scratch = SCRATCH.take();
        #[cfg(target_arch = "x86_64")]
        dispatch(
            (characters, out, &mut scratch),
            #[inline(always)]
            |(c, o, s)| self.evaluate_lanes::<F32x8>(c, o, &mut s.eight),
            |(c, o, s)| self.evaluate_lanes::<Vec4>(c, o, &mut s.four),
        );
        #[cfg(not(target_arch = "x86_64"))]
        self.evaluate_lanes::<Vec4>(characters, out, &mut scratch.four);
        SCRATCH.set(scratch);
    }

    /// [`Self::evaluate_with`] on `L`'s lanes, with a scratch of its own (eight lanes only
    /// inside [`dispatch`]'s AVX pass).
    #[cfg(test)]
    pub(super) fn evaluate_as<'a, L: F32Lanes>(
        &self,
        characters: impl IntoIterator<Item = &'a mut CharacterState>,
        out: Option<&mut [JointMatrix]>,
    ) {
        let mut scratch = Scratch::EMPTY;
        self.evaluate_lanes::<L>(characters, out, &mut scratch);
    }

    /// Groups `characters` by the clips they play, `L::LANES` to a group, and evaluates each
    /// group when full (the rest at the end).
    #[inline(always)]
    fn evaluate_lanes<'a, L: F32Lanes>(
        &self,
        characters: impl IntoIterator<Item = &'a mut CharacterState>,
        mut out: Option<&mut [JointMatrix]>,
        scratch: &mut Scratch<L>,
    ) {
        scratch.lanes.resize(self.skeleton.parents.len(), AffineLanes::identity());
        // Room for any clip in either layer: a blend starting later allocates nothing.
        let timelines = self.samplers.iter().map(ClipSampler::timeline_count).max().unwrap_or(0);
        let general = self.samplers.iter().map(|s| s.general().len()).max().unwrap_or(0);
        for (keys, values) in scratch.keys.iter_mut().zip(&mut scratch.general) {
            keys.clear();
            keys.reserve(timelines);
            values.clear();
            values.reserve(general);
        }
        // Up to four groups filling at once in fixed slots, one per pair of clips played: a
        // group is evaluated in place when full, the oldest when a fifth pair comes (the
        // character that came waits for the next turn), the rest at the end (one call site:
        // the passes are inlined once per width).
        let mut slots: [Slot<'a>; 4] = Default::default();
        let mut characters = characters.into_iter().enumerate();
        let mut waiting = None;
        loop {
            let ready = match waiting.take().or_else(|| characters.next()) {
                Some((index, c)) => {
                    let key = (c.clip, c.weighing_blend().map(|(b, _)| b.clip));
                    let open = slots.iter().position(|s| !s.quad.is_empty() && s.key == key);
                    match open.or_else(|| slots.iter().position(|s| s.quad.is_empty())) {
                        Some(i) => {
                            let slot = &mut slots[i];
                            if slot.quad.is_empty() {
                                (slot.key, slot.since) = (key, index);
                            }
                            slot.quad.push((index, c));
                            (slot.quad.len() == L::LANES).then_some(i)
                        }
                        None => {
                            waiting = Some((index, c));
                            slots.iter().enumerate().min_by_key(|(_, s)| s.since).map(|(i, _)| i)
                        }
                    }
                }
                None => match slots.iter().position(|s| !s.quad.is_empty()) {
                    Some(i) => Some(i),
                    None => break,
                },
            };
            if let Some(i) = ready {
                let quad = &mut slots[i].quad;
                self.evaluate_quad(quad, scratch, out.as_deref_mut());
                quad.clear();
            }
        }
    }

    /// Up to `L::LANES` characters playing the same clips (a missing lane repeats the last
    /// character): their keys located; every node's poses sampled into lanes (and blended);
    /// then, parents first, the world matrices composed; then the skinning matrices written.
    #[inline(always)]
    fn evaluate_quad<L: F32Lanes>(
        &self,
        quad: &mut [Member<'_>],
        scratch: &mut Scratch<L>,
        out: Option<&mut [JointMatrix]>,
    ) {
        // A rig that never scales runs a copy of the passes without the scale.
        if self.unit_scale {
            self.evaluate_quad_as::<L, true>(quad, scratch, out);
        } else {
            self.evaluate_quad_as::<L, false>(quad, scratch, out);
        }
    }

    /// [`Self::evaluate_quad`], with `UNIT_SCALE` when the rig never scales (the poses' scale
    /// is then neither written nor read).
    #[inline(always)]
    fn evaluate_quad_as<L: F32Lanes, const UNIT_SCALE: bool>(
        &self,
        quad: &mut [Member<'_>],
        scratch: &mut Scratch<L>,
        out: Option<&mut [JointMatrix]>,
    ) {
        let nodes = self.skeleton.parents.len();
        for (_, c) in quad.iter() {
            assert!(
                (c.world.is_empty() || c.world.len() == nodes)
                    && (c.local.is_empty() || c.local.len() == nodes),
                "a character's world and local buffers are empty or one entry per node"
            );
        }
        let Scratch { lanes, keys, general, node_poses } = scratch;
        let [own_keys, blend_keys] = keys;
        let [own_general, blend_general] = general;
        let own = self.locate_layer(quad, false, own_keys, own_general);
        let blend = quad[0].1.weighing_blend().is_some().then(|| {
            let layer = self.locate_layer(quad, true, blend_keys, blend_general);
            let w = lanes_of(quad, |c| c.weighing_blend().map_or(0.0, |(_, w)| w));
            (layer, w)
        });
        let keep_world = quad.iter().any(|(_, c)| !c.world.is_empty());
        let keep_local = quad.iter().any(|(_, c)| !c.local.is_empty());
        let skeleton = &self.skeleton;
        // Every node's poses first (independent of one another), then the matrices parents
        // first: two long streams of work rather than one chain through the hierarchy.
        node_poses.resize(skeleton.parents.len(), TrsLanes::zero());
        for (i, pose) in node_poses.iter_mut().enumerate() {
            self.layer_pose::<L, UNIT_SCALE>(&own, i, pose);
            if let Some((layer, w)) = &blend {
                let mut other = TrsLanes::zero();
                self.layer_pose::<L, UNIT_SCALE>(layer, i, &mut other);
                pose.mix(&other, *w);
            }
            if keep_local {
                for ((_, c), (t, r, s)) in quad.iter_mut().zip(pose.lanes()) {
                    if let Some(p) = c.local.get_mut(i) {
                        (p.translation, p.rotation, p.scale) = (t, r, if UNIT_SCALE { Vec3::ONE } else { s });
                    }
                }
            }
        }
        // Two copies of the loop: the stores' branch inside it made the matrices spill.
        if keep_world {
            self.world_pass::<L, UNIT_SCALE, true>(node_poses, lanes, quad);
        } else {
            self.world_pass::<L, UNIT_SCALE, false>(node_poses, lanes, quad);
        }
        if let Some((_, w)) = &blend {
            let w = w.to_array8();
            for (l, (_, c)) in quad.iter_mut().enumerate() {
                let CharacterState { local, blend, .. } = &mut **c;
                let Some(b) = blend.as_ref() else { continue };
                mix_weights(local, &b.local, w[l]);
                // `local`'s weights now hold a mix: the next evaluation starts again from rest.
                c.posed_clip = None;
            }
        }
        // Each character's skinning matrices: its own buffer, or its place in `out`.
        let joints = self.joint_count();
        let mut dests: SmallVec<[&mut [JointMatrix]; 8]> = SmallVec::new();
        match out {
            Some(o) => {
                // The quad's places increase (characters join quads in the caller's order).
                let (mut rest, mut offset) = (o, 0);
                for &(k, _) in quad.iter() {
                    let len = rest.len();
                    let start = k * joints - offset;
                    assert!(
                        start + joints <= len,
                        "{} joint matrices for {} characters",
                        offset + len,
                        k + 1
                    );
                    let (mine, tail) = std::mem::take(&mut rest)[start..].split_at_mut(joints);
                    dests.push(mine);
                    (rest, offset) = (tail, (k + 1) * joints);
                }
            }
            None => {
                for (_, c) in quad.iter_mut() {
                    assert_eq!(
                        c.skinning.len(),
                        joints,
                        "a character's skinning buffer holds Rig::joint_count matrices"
                    );
                    dests.push(&mut c.skinning);
                }
            }
        }
        // A full group's runs of matrices written side by side with no index checks.
        match &mut dests[..] {
            d if d.len() == 8 && L::LANES == 8 => self.write_skins::<L, 8>(lanes, d),
            d if d.len() == 4 && L::LANES >= 4 => self.write_skins::<L, 4>(lanes, d),
            d => {
                for (s, skin) in skeleton.skins.iter().enumerate() {
                    let range = self.skin_range(s);
                    let binds = &self.binds[range.clone()];
                    for (k, (&j, bind)) in skin.joints.iter().zip(binds).enumerate() {
                        let [r0, r1, r2] = lanes[j as usize].mul_bind(bind);
                        let (r0, r1, r2) = (r0.as_ref(), r1.as_ref(), r2.as_ref());
                        for (l, d) in d.iter_mut().enumerate() {
                            d[range.start + k] = JointMatrix { rows: [r0[l], r1[l], r2[l]] };
                        }
                    }
                }
            }
        }
    }

    /// The world matrices of a group, parents first, from its node poses into `lanes` (and
    /// with `KEEP_WORLD` into its characters' `world` buffers).
    #[inline(always)]
    fn world_pass<L: F32Lanes, const UNIT_SCALE: bool, const KEEP_WORLD: bool>(
        &self,
        node_poses: &[TrsLanes<L>],
        lanes: &mut [AffineLanes<L>],
        quad: &mut [Member<'_>],
    ) {
        let skeleton = &self.skeleton;
        for &i in &skeleton.order {
            let i = i as usize;
            let local = AffineLanes::<L>::from_trs::<UNIT_SCALE>(&node_poses[i]);
            let world = match skeleton.parents[i] {
                Some(p) => lanes[p as usize].mul(&local),
                None => local,
            };
            if KEEP_WORLD {
                world.store(quad.len(), |l, m| {
                    if let Some(w) = quad[l].1.world.get_mut(i) {
                        *w = m;
                    }
                });
            }
            lanes[i] = world;
        }
    }

    /// The skinning matrices of the first `N` lanes of a group (`N ≤ L::LANES`) into
    /// `dests`, one buffer of [`Self::joint_count`] matrices a lane.
    #[inline(always)]
    fn write_skins<L: F32Lanes, const N: usize>(
        &self,
        lanes: &[AffineLanes<L>],
        dests: &mut [&mut [JointMatrix]],
    ) {
        let dests: &mut [&mut [JointMatrix]; N] = dests.try_into().expect("one buffer a lane");
        for (s, skin) in self.skeleton.skins.iter().enumerate() {
            let range = self.skin_range(s);
            let binds = &self.binds[range.clone()];
            let n = binds.len().min(skin.joints.len());
            let mut outs: [&mut [JointMatrix]; N] =
                dests.each_mut().map(|d| &mut d[range.start..range.start + n]);
            for (k, (&j, bind)) in skin.joints.iter().zip(binds).enumerate() {
                let world = &lanes[j as usize];
                for r in 0..3 {
                    let row = world.bind_row(bind, r);
                    let row = row.as_ref();
                    // Unrolled over the lanes: each run is `n` long and `k < n`.
                    for (l, o) in outs.iter_mut().enumerate() {
                        o[k].rows[r] = row[l];
                    }
                }
            }
        }
    }

    /// Locates the keys of one layer of a quad (the characters' own clip, or with `blend` their
    /// blend layers'): each timeline's key and fraction per lane, each general channel's value
    /// per lane (morph weights straight into the layer's `local`), and the lanes' phases for
    /// taking root motion out. Inlined, with [`Self::locate_lane`], into the passes (2% fewer
    /// instructions in a frame of Foxes).
    #[inline(always)]
    fn locate_layer<'s, L: F32Lanes>(
        &'s self,
        quad: &mut [Member<'_>],
        blend: bool,
        keys: &'s mut Vec<LaneKeys>,
        general: &'s mut Vec<[Vec4; 8]>,
    ) -> LayerLanes<'s, L> {
        let first = &quad[0].1;
        let index = if blend { first.blend.as_ref().map_or(first.clip, |b| b.clip) } else { first.clip };
        let clip = &self.animations.clips[index];
        let sampler = &self.samplers[index];
        keys.clear();
        keys.resize(sampler.timeline_count(), LaneKeys::default());
        general.clear();
        general.resize(sampler.general().len(), [Vec4::ZERO; 8]);
        let root = self.root_motion[index].filter(|_| clip.end() > clip.start());
        let mut phase = [0.0; 8];
        let n = quad.len();
        for l in 0..L::LANES {
            if l >= n {
                // A missing lane repeats the last character (whose cursors are not moved again).
                for k in keys.iter_mut() {
                    k.repeat(l, n - 1);
                }
                for g in general.iter_mut() {
                    g[l] = g[n - 1];
                }
                phase[l] = phase[n - 1];
                continue;
            }
            let c = &mut *quad[l].1;
            let (playback, in_place) = (c.playback, c.in_place);
            let layer = if blend {
                let b = c.blend.as_mut().expect("a quad's lanes play the same clips");
                LayerState {
                    time: b.time,
                    cursors: &mut b.cursors,
                    posed_clip: &mut b.posed_clip,
                    local: &mut b.local,
                }
            } else {
                LayerState {
                    time: c.time,
                    cursors: &mut c.cursors,
                    posed_clip: &mut c.posed_clip,
                    local: &mut c.local,
                }
            };
            let t = self.locate_lane(index, clip, layer, &playback, KeyLane { keys, general, lane: l });
            if in_place && root.is_some() {
                let (start, end) = (clip.start() as f64, clip.end() as f64);
                phase[l] = ((t - start) / (end - start)) as f32;
            }
        }
        let root = root.map(|r| (r.node, r.per_cycle));
        LayerLanes { sampler, keys, general, root, phase: L::load(&phase) }
    }

    /// One lane of [`Self::locate_layer`]: the clip time of the layer's character, its keys and
    /// general channels at that time. Returns the clip time.
    #[inline(always)]
    fn locate_lane(
        &self,
        index: usize,
        clip: &Clip,
        layer: LayerState<'_>,
        playback: &Playback,
        out: KeyLane<'_>,
    ) -> f64 {
        let LayerState { time, cursors, posed_clip, local } = layer;
        let KeyLane { keys, general, lane } = out;
        let sampler = &self.samplers[index];
        if cursors.len() != sampler.cursor_count() {
            cursors.clear();
            cursors.resize(sampler.cursor_count(), 0);
        }
        let t = playback.clip_time(time, clip.start() as f64, clip.end() as f64);
        for (slot, k) in keys.iter_mut().enumerate() {
            k.set(lane, sampler.locate(slot, t, &mut cursors[slot]));
        }
        if !local.is_empty() && *posed_clip != Some(index) {
            // Another clip (or the first evaluation): morph weights back to rest.
            for (p, r) in local.iter_mut().zip(&self.animations.rest) {
                p.weights.clone_from(&r.weights);
            }
            *posed_clip = Some(index);
        }
        for (g, &(ch, slot)) in sampler.general().iter().enumerate() {
            let ch = &clip.channels()[ch as usize];
            let cursor = &mut cursors[slot as usize];
            if ch.property() == Property::Weights {
                if let Some(p) = local.get_mut(ch.node()) {
                    p.apply_from(ch, t, cursor);
                }
            } else {
                general[g][lane] = sample_general(ch, t, cursor);
            }
        }
        t
    }

    /// Node `node`'s pose in one layer of a quad, in lanes, into `pose` (each property
    /// written once, where it lies: no copies of the lanes on the way; with `UNIT_SCALE` the
    /// scale is not written).
    #[inline(always)]
    fn layer_pose<L: F32Lanes, const UNIT_SCALE: bool>(
        &self,
        layer: &LayerLanes<'_, L>,
        node: usize,
        pose: &mut TrsLanes<L>,
    ) {
        let rest = &self.rest_lanes[node];
        let [t, r, s] = layer.sampler.sources(node);
        let general = |g: u32| L::gather4(|l| layer.general[g as usize][l]);
        match t {
            Source::Rest => pose.translation = widen(&rest.translation),
            Source::Track(k) => layer.sampler.translation(k, layer.keys, &mut pose.translation),
            Source::General(g) => pose.translation.copy_from_slice(&general(g)[..3]),
        }
        match r {
            Source::Rest => pose.rotation = widen(&rest.rotation),
            Source::Track(k) => layer.sampler.rotation(k, layer.keys, &mut pose.rotation),
            Source::General(g) => pose.rotation = general(g),
        }
        match s {
            Source::Rest if UNIT_SCALE => {}
            Source::Rest => pose.scale = widen(&rest.scale),
            Source::Track(k) => layer.sampler.scale(k, layer.keys, &mut pose.scale),
            Source::General(g) => pose.scale.copy_from_slice(&general(g)[..3]),
        }
        if let Some((root, per_cycle)) = layer.root
            && root == node
        {
            for (t, d) in pose.translation.iter_mut().zip(per_cycle.to_array()) {
                *t -= L::splat(d) * layer.phase;
            }
        }
    }
}

/// A character of a group, with its place in the caller's order.
type Member<'a> = (usize, &'a mut CharacterState);

/// The characters of one group (up to eight), in the caller's order.
type Quad<'a> = SmallVec<[Member<'a>; 8]>;

/// What a quad's characters share: their clip, and their blend layer's clip when it weighs.
type QuadKey = (usize, Option<usize>);

/// A group filling up: the clips its characters share, and the place of its first character.
#[derive(Default)]
struct Slot<'a> {
    key: QuadKey,
    quad: Quad<'a>,
    since: usize,
}

/// Per-thread scratch of an evaluation, for either width.
struct Scratches {
    four: Scratch<Vec4>,
    #[cfg(target_arch = "x86_64")]
    eight: Scratch<F32x8>,
}

impl Scratches {
    const EMPTY: Scratches = Scratches {
        four: Scratch::EMPTY,
        #[cfg(target_arch = "x86_64")]
        eight: Scratch::EMPTY,
    };
}

impl Default for Scratches {
    fn default() -> Self {
        Scratches::EMPTY
    }
}

/// The scratch of an evaluation on `L`'s lanes.
struct Scratch<L> {
    /// One [`AffineLanes`] a node: the world matrices of the group.
    lanes: Vec<AffineLanes<L>>,
    /// Per layer (own clip, blend): each timeline's keys.
    keys: [Vec<LaneKeys>; 2],
    /// Per layer: each general channel's value in each lane.
    general: [Vec<[Vec4; 8]>; 2],
    /// Every node's pose in the group's lanes.
    node_poses: Vec<TrsLanes<L>>,
}

impl<L> Scratch<L> {
    const EMPTY: Scratch<L> = Scratch {
        lanes: Vec::new(),
        keys: [Vec::new(), Vec::new()],
        general: [Vec::new(), Vec::new()],
        node_poses: Vec::new(),
    };
}

/// One layer of a quad, located: what [`Rig::layer_pose`] samples from.
struct LayerLanes<'s, L> {
    sampler: &'s ClipSampler,
    keys: &'s [LaneKeys],
    general: &'s [[Vec4; 8]],
    /// The node whose progression is taken out and its displacement per cycle.
    root: Option<(usize, Vec3)>,
    /// Each lane's phase in the cycle (0 for a lane not in place).
    phase: L,
}

/// One character's sampling state for one layer (its own clip or its blend layer).
struct LayerState<'a> {
    time: f64,
    cursors: &'a mut Cursors,
    posed_clip: &'a mut Option<usize>,
    local: &'a mut [NodePose],
}

/// Where one lane's keys and general values go.
struct KeyLane<'a> {
    keys: &'a mut [LaneKeys],
    general: &'a mut [[Vec4; 8]],
    lane: usize,
}

/// Values splatted across four lanes across all of `L`'s ([`F32Lanes::widen`]).
#[inline(always)]
fn widen<L: F32Lanes, const N: usize>(v: &[Vec4; N]) -> [L; N] {
    let mut out = [L::splat(0.0); N];
    for (o, v) in out.iter_mut().zip(v) {
        *o = L::widen(*v);
    }
    out
}

/// `f` of each character of a group, in lanes (a missing lane repeats the last).
#[inline(always)]
fn lanes_of<L: F32Lanes>(quad: &[Member<'_>], f: impl Fn(&CharacterState) -> f32) -> L {
    let n = quad.len();
    L::from_fn(|l| f(quad[l.min(n - 1)].1))
}

/// `a ← mix(a, b, w)` of the morph weights.
fn mix_weights(a: &mut [NodePose], b: &[NodePose], w: f32) {
    for (p, q) in a.iter_mut().zip(b) {
        for (x, y) in p.weights.iter_mut().zip(&q.weights) {
            *x += (y - *x) * w;
        }
    }
}
