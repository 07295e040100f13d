//! Many characters at once: one [`Rig`] (a file's skeleton and clips, shared) and a
//! [`CharacterState`] per character (its clip, its time, a key cursor per channel, its pose
//! buffers), evaluated without allocation — the shape of ozz-animation's sampling job with
//! its per-instance cache, then its local-to-model job.
//!
//! Characters are evaluated in groups, one a SIMD lane, structure of arrays from the keys to
//! the skinning matrices: eight to a group in AVX registers where the processor has AVX
//! (chosen at run time, with the same bits as four), else four in SSE registers. Each of a
//! group finds its key interval on each timeline (from the key found last time: forward
//! playback touches the next key at most); then every node's poses are sampled straight into
//! lanes with the clip's compiled `f32` form ([`ClipSampler`]: rotations within 4e-7 rad of
//! the specification's slerp); then, parents first, the poses become matrices composed with
//! the parent's (3×4 affine products entry by entry, without shuffles); then the skinning
//! products with the inverse bind matrices. Three passes rather than one loop over the nodes:
//! each is a long run of independent work, where a single loop would tie the sampling to the
//! chain of products through the hierarchy (it measured 20–25% slower). Characters playing the same clips share a group; the caller's
//! order does not matter (each character's results are the same bits whichever group it lands
//! in, and whichever width runs).
//!
//! [`AnimationSet::sample_into`], [`Skeleton::world_matrices`] and
//! [`Skeleton::skinning_matrices`] are the plain reference it is tested against (`f64`
//! interpolation, one node at a time).
//!
//! A character may mix a second clip in ([`BlendLayer`]: translations and scales lerped,
//! rotations nlerped on the shorter arc, morph weights lerped), and may play its clips in
//! place ([`CharacterState::in_place`]: the root's horizontal progression over a cycle is
//! taken out, for a character whose path supplies the motion).
//! [`ClipBinding`](crate::binding::ClipBinding) sets both from a scene object's clip
//! specification at a wall time.

mod quad;

use glam::{Mat4, Vec3};
use kinema_anim::{LoopMode, Playback};
use smallvec::SmallVec;

use crate::clip::{AnimationSet, NodePose};
use crate::error::GltfError;
use crate::joint_matrix::JointMatrix;
use crate::lanes::{LaneBind, TrsLanes};
use crate::load::GltfFile;
use crate::root_motion::RootMotion;
use crate::sampler::{ClipSampler, Source};
use crate::skin::Skeleton;

/// A file's skeleton and clips, shared by every character made from it.
#[derive(Clone, Debug)]
pub struct Rig {
    /// The hierarchy and skins.
    skeleton: Skeleton,
    /// The clips and rest poses (the samplers and binds below are compiled from them).
    animations: AnimationSet,
    /// Where each skin's matrices start in [`CharacterState::skinning`] (and the total last).
    skin_offsets: Vec<usize>,
    /// Each clip's root motion, if it has any.
    root_motion: Vec<Option<RootMotion>>,
    /// Each clip compiled for sampling.
    samplers: Vec<ClipSampler>,
    /// World matrices of every node at rest.
    rest_world: Vec<Mat4>,
    /// Every skin's inverse bind matrices, skin after skin, prepared for the lanes.
    binds: Vec<LaneBind>,
    /// Every node's rest pose in four lanes (widened to eight where eight run).
    rest_lanes: Vec<TrsLanes>,
    /// No node is ever scaled: every rest scale is exactly 1 and no clip animates a scale, so
    /// the groups skip the scale (its copies and the nine products of each local matrix).
    unit_scale: bool,
}

/// A character's key cursors, one per timeline of its clip: inline for up to four (no
/// pointer to chase per character), on the heap beyond.
type Cursors = SmallVec<[u32; 4]>;

/// A second clip mixed into a character's pose.
#[derive(Clone, Debug)]
pub struct BlendLayer {
    /// The clip (index into the rig's clips).
    pub clip: usize,
    /// Its time, seconds, mapped to clip time by the character's playback as
    /// [`CharacterState::time`] is.
    pub time: f64,
    /// Its weight in `[0, 1]`; 0 leaves the character's own clip alone.
    pub weight: f32,
    cursors: Cursors,
    posed_clip: Option<usize>,
    local: Vec<NodePose>,
}

/// One character: what it plays, when, and its pose buffers.
#[derive(Clone, Debug)]
pub struct CharacterState {
    /// The clip played (index into the rig's clips).
    pub clip: usize,
    /// How the clip plays (looping by default), from [`Self::time`].
    pub playback: Playback,
    /// The character's own time, seconds.
    pub time: f64,
    /// A second clip mixed in, if any.
    pub blend: Option<BlendLayer>,
    /// Whether clips play in place: the horizontal progression of a clip's root motion is
    /// removed (its sway and bob stay).
    pub in_place: bool,
    cursors: Cursors,
    /// The clip `local`'s morph weights were last sampled from: weights that clip does not
    /// animate hold the rest weights and need no reset while it plays.
    posed_clip: Option<usize>,
    /// Node-local poses (and morph weights), one per node, or empty when
    /// [`Outputs::local`] is off.
    local: Vec<NodePose>,
    /// World matrices, one per node, or empty when [`Outputs::world`] is off.
    world: Vec<Mat4>,
    /// Every skin's skinning matrices, skin after skin ([`Rig::skin_range`]).
    skinning: Vec<JointMatrix>,
}

/// Which of a character's buffers an evaluation stores.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// Node-local poses and morph weights. Off, morph weights are not sampled: for a consumer
    /// that reads the matrices alone, a third less to write per character and frame.
    pub local: bool,
    /// World matrices of every node. Off, only the skinning matrices made from them are
    /// stored: for a consumer that draws skinned meshes alone, a sixth less to write.
    pub world: bool,
    /// Every skin's skinning matrices. Off, a renderer that writes them straight into its
    /// joint buffer ([`Rig::evaluate_each_into`]) keeps no copy.
    pub skinning: bool,
}

impl Outputs {
    /// Every buffer.
    pub const ALL: Outputs = Outputs { local: true, world: true, skinning: true };
    /// The skinning matrices alone.
    pub const SKINNING: Outputs = Outputs { local: false, world: false, skinning: true };
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs::ALL
    }
}

impl CharacterState {
    /// Node-local poses (and morph weights) after the last evaluation, one per node, when
    /// stored ([`Outputs::local`]).
    pub fn local(&self) -> Option<&[NodePose]> {
        self.outputs().local.then_some(&self.local[..])
    }

    /// World matrices of every node after the last evaluation, when stored
    /// ([`Outputs::world`]).
    pub fn world(&self) -> Option<&[Mat4]> {
        self.outputs().world.then_some(&self.world[..])
    }

    /// Every skin's skinning matrices after the last evaluation, skin after skin
    /// ([`Rig::skin_range`]): `W(joint) · inverse bind` as 3×4 rows, for the GPU. Empty
    /// when [`Outputs::skinning`] is off.
    pub fn skinning(&self) -> &[JointMatrix] {
        &self.skinning
    }

    /// Which buffers the character stores.
    pub fn outputs(&self) -> Outputs {
        Outputs {
            local: !self.local.is_empty(),
            world: !self.world.is_empty(),
            skinning: !self.skinning.is_empty(),
        }
    }

    /// Stores the buffers `outputs` names from the next evaluation on (sized for `rig`'s
    /// nodes; allocates only when one is turned on).
    pub fn set_outputs(&mut self, rig: &Rig, outputs: Outputs) {
        let n = rig.animations.rest.len();
        self.local = if outputs.local { rig.animations.rest.clone() } else { Vec::new() };
        self.world = if outputs.world { vec![Mat4::IDENTITY; n] } else { Vec::new() };
        self.skinning =
            if outputs.skinning { vec![JointMatrix::IDENTITY; rig.joint_count()] } else { Vec::new() };
    }
}

impl CharacterState {
    /// The blend layer and its weight (at most 1), when one is mixed in: a weight of 0 or
    /// less (or NaN) leaves the character's own clip alone.
    fn weighing_blend(&self) -> Option<(&BlendLayer, f32)> {
        self.blend.as_ref().filter(|b| b.weight > 0.0).map(|b| (b, b.weight.min(1.0)))
    }
}

impl Rig {
    /// The hierarchy and skins.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// The clips and rest poses.
    pub fn animations(&self) -> &AnimationSet {
        &self.animations
    }

    /// The rig of a loaded file.
    pub fn from_gltf(g: &GltfFile) -> Result<Rig, GltfError> {
        let skeleton = Skeleton::from_gltf(g)?;
        let animations = AnimationSet::from_gltf(g)?;
        let mut skin_offsets = vec![0];
        for s in &skeleton.skins {
            skin_offsets.push(skin_offsets.last().copied().unwrap_or(0) + s.joints.len());
        }
        let mut rest_world = vec![Mat4::IDENTITY; animations.rest.len()];
        skeleton.world_matrices(&animations.rest, &mut rest_world);
        let root_motion = (0..animations.clips.len())
            .map(|c| RootMotion::measure(&skeleton, &animations, &rest_world, c))
            .collect();
        let nodes = animations.rest.len();
        let samplers: Vec<ClipSampler> =
            animations.clips.iter().map(|c| ClipSampler::new(c, nodes)).collect();
        let binds = skeleton.skins.iter().flat_map(|s| &s.inverse_bind).map(LaneBind::new).collect();
        let rest_lanes = animations.rest.iter().map(TrsLanes::splat).collect();
        let unit_scale = animations.rest.iter().all(|p| p.scale == Vec3::ONE)
            && samplers.iter().all(|s| (0..nodes).all(|n| s.sources(n)[2] == Source::Rest));
        Ok(Rig {
            skeleton,
            animations,
            skin_offsets,
            root_motion,
            samplers,
            rest_world,
            binds,
            rest_lanes,
            unit_scale,
        })
    }

    /// World matrices of every node in the rest pose.
    #[must_use]
    pub fn rest_world(&self) -> &[Mat4] {
        &self.rest_world
    }

    /// Clip `clip`'s root motion, if its top-most translated node moves horizontally.
    #[must_use]
    pub fn root_motion(&self, clip: usize) -> Option<RootMotion> {
        self.root_motion[clip]
    }

    /// The horizontal displacement over one cycle of clip `clip`'s top-most translated node,
    /// in model space: the stride of a clip with root motion (0 for an in-place clip).
    #[must_use]
    pub fn root_stride(&self, clip: usize) -> f64 {
        self.root_motion[clip].map_or(0.0, |r| r.stride as f64)
    }

    /// A blend layer for `clip` at `time`, weight 0, with its buffers allocated.
    #[must_use]
    pub fn blend_layer(&self, clip: usize, time: f64) -> BlendLayer {
        BlendLayer {
            clip,
            time,
            weight: 0.0,
            cursors: Cursors::from_elem(0, self.samplers[clip].cursor_count()),
            posed_clip: None,
            local: self.animations.rest.clone(),
        }
    }

    /// Where skin `skin`'s matrices lie in [`CharacterState::skinning`].
    #[must_use]
    pub fn skin_range(&self, skin: usize) -> std::ops::Range<usize> {
        self.skin_offsets[skin]..self.skin_offsets[skin + 1]
    }

    /// Joints over all skins: the length of [`CharacterState::skinning`].
    #[must_use]
    pub fn joint_count(&self) -> usize {
        self.skin_offsets.last().copied().unwrap_or(0)
    }

    /// A character playing `clip` (looping) from time `time`, with its buffers allocated.
    ///
    /// # Panics
    /// If `clip` is not a clip of the rig.
    #[must_use]
    pub fn character(&self, clip: usize, time: f64) -> CharacterState {
        let n = self.animations.rest.len();
        CharacterState {
            clip,
            playback: Playback { mode: LoopMode::Loop, ..Playback::default() },
            time,
            blend: None,
            in_place: false,
            cursors: Cursors::from_elem(0, self.samplers[clip].cursor_count()),
            posed_clip: None,
            local: self.animations.rest.clone(),
            world: vec![Mat4::IDENTITY; n],
            skinning: vec![JointMatrix::IDENTITY; self.joint_count()],
        }
    }

    /// Evaluates one character at its time. No allocation once its buffers are sized.
    pub fn evaluate(&self, c: &mut CharacterState) {
        self.evaluate_all(std::slice::from_mut(c));
    }

    /// Evaluates every character (each at its own time, with its own clip), the characters
    /// playing the same clips a group at a time (eight where the processor has AVX, else
    /// four), one a SIMD lane: their poses sampled into lanes, then their world and skinning
    /// matrices entry by entry (as ozz-animation's SoA sampling and local-to-model jobs). Each
    /// character gets the same bits whichever characters share its group and whichever width
    /// runs. No allocation once the buffers are sized (the lanes' scratch, at most 704 bytes a
    /// node and 64 a timeline, is kept per thread).
    ///
    /// # Panics
    /// If a character's buffers were not made by this rig ([`Self::character`]).
    pub fn evaluate_all(&self, characters: &mut [CharacterState]) {
        self.evaluate_each(characters.iter_mut());
    }

    /// [`Self::evaluate_all`] for characters that are not side by side (each inside a bigger
    /// per-object record, say).
    ///
    /// # Panics
    /// If a character's buffers were not made by this rig ([`Self::character`]).
    pub fn evaluate_each<'a>(&self, characters: impl IntoIterator<Item = &'a mut CharacterState>) {
        self.evaluate_with(characters, None);
    }

    /// [`Self::evaluate_each`] with the skinning matrices written into `skinning` instead of
    /// each character's own buffer (left as it is; it may be empty): the `k`-th character's
    /// [`Self::joint_count`] matrices from `skinning[k · joint_count]` — straight into a
    /// renderer's joint buffer, with no copy.
    ///
    /// # Panics
    /// If `skinning` holds fewer than [`Self::joint_count`] matrices per character, or a
    /// character's buffers were not made by this rig.
    pub fn evaluate_each_into<'a>(
        &self,
        characters: impl IntoIterator<Item = &'a mut CharacterState>,
        skinning: &mut [JointMatrix],
    ) {
        self.evaluate_with(characters, Some(skinning));
    }

    /// [`Self::evaluate_all`] on all cores.
    #[cfg(feature = "rayon")]
    pub fn evaluate_all_par(&self, characters: &mut [CharacterState]) {
        use rayon::prelude::*;
        characters.par_chunks_mut(256).for_each(|chunk| self.evaluate_all(chunk));
    }
}

#[cfg(test)]
mod tests;
