//! Many characters at once: one [`Rig`] (a file's skeleton and clips, shared) and a
//! [`CharacterState`] per character (its clip, its time, a key cursor per channel, its pose
//! buffers), evaluated without allocation — the shape of ozz-animation's sampling job with
//! its per-instance cache, then its local-to-model job.
//!
//! Evaluating a character samples its clip into node-local poses (each channel from the key
//! found last time: forward playback touches the next key at most), composes world matrices
//! parents first, and writes every skin's skinning matrices into one flat buffer. The values
//! are those of [`AnimationSet::sample_into`], [`Skeleton::world_matrices`] and
//! [`Skeleton::skinning_matrices`] exactly; only the key search differs.

use glam::{Mat4, Vec3};
use kinema_anim::{ClipRate, ClipSpec, LoopMode, Playback, Scene};

use crate::clip::{AnimationSet, NodePose};
use crate::error::GltfError;
use crate::load::GltfFile;
use crate::skin::Skeleton;

/// A file's skeleton and clips, shared by every character made from it.
#[derive(Clone, Debug)]
pub struct Rig {
    /// The hierarchy and skins.
    pub skeleton: Skeleton,
    /// The clips and rest poses.
    pub animations: AnimationSet,
    /// Where each skin's matrices start in [`CharacterState::skinning`] (and the total last).
    skin_offsets: Vec<usize>,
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
    cursors: Vec<u32>,
    /// The clip `local` was last posed with: properties that clip does not animate hold the
    /// rest pose and need no reset while it plays.
    posed_clip: Option<usize>,
    /// Node-local poses after the last evaluation.
    pub local: Vec<NodePose>,
    /// World matrices of every node after the last evaluation.
    pub world: Vec<Mat4>,
    /// Every skin's skinning matrices, skin after skin ([`Rig::skin_range`]).
    pub skinning: Vec<Mat4>,
}

impl Rig {
    /// The rig of a loaded file.
    pub fn from_gltf(g: &GltfFile) -> Result<Rig, GltfError> {
        let skeleton = Skeleton::from_gltf(g)?;
        let animations = AnimationSet::from_gltf(g)?;
        let mut skin_offsets = vec![0];
        for s in &skeleton.skins {
            skin_offsets.push(skin_offsets.last().copied().unwrap_or(0) + s.joints.len());
        }
        Ok(Rig { skeleton, animations, skin_offsets })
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
            cursors: vec![0; self.animations.clips[clip].channels.len()],
            posed_clip: None,
            local: self.animations.rest.clone(),
            world: vec![Mat4::IDENTITY; n],
            skinning: vec![Mat4::IDENTITY; self.joint_count()],
        }
    }

    /// Evaluates one character at its time. No allocation once its buffers are sized.
    pub fn evaluate(&self, c: &mut CharacterState) {
        let clip = &self.animations.clips[c.clip];
        if c.cursors.len() != clip.channels.len() {
            c.cursors.resize(clip.channels.len(), 0);
        }
        let t = c.playback.clip_time(c.time, clip.start as f64, clip.end as f64);
        if c.posed_clip != Some(c.clip) {
            // Another clip (or the first evaluation): back to rest, then this clip's channels.
            for (p, r) in c.local.iter_mut().zip(&self.animations.rest) {
                p.translation = r.translation;
                p.rotation = r.rotation;
                p.scale = r.scale;
                p.weights.clone_from(&r.weights);
            }
            c.posed_clip = Some(c.clip);
        }
        for (ch, cursor) in clip.channels.iter().zip(&mut c.cursors) {
            c.local[ch.node].apply_from(ch, t, cursor);
        }
        self.skeleton.world_matrices(&c.local, &mut c.world);
        for s in 0..self.skeleton.skins.len() {
            let r = self.skin_range(s);
            self.skeleton.skinning_matrices(s, &c.world, &mut c.skinning[r]);
        }
    }

    /// Evaluates every character (each at its own time, with its own clip).
    pub fn evaluate_all(&self, characters: &mut [CharacterState]) {
        for c in characters {
            self.evaluate(c);
        }
    }

    /// [`Self::evaluate_all`] on all cores.
    #[cfg(feature = "rayon")]
    pub fn evaluate_all_par(&self, characters: &mut [CharacterState]) {
        use rayon::prelude::*;
        characters.par_chunks_mut(64).for_each(|chunk| self.evaluate_all(chunk));
    }
}

/// A scene object's clip bound to its model's rig: which clip, and the stride it is matched
/// with. One home for the clip time of a character on a path (the viewer and `kinema sample`
/// both use it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipBinding {
    /// The clip, an index into the rig's clips.
    pub clip: usize,
    /// Scene units per cycle for `MatchSpeed` (given, or measured from root motion).
    pub stride: f64,
}

impl ClipBinding {
    /// Binds `spec` to `rig` for an object drawn at uniform `scale`. Errors (plain text, for
    /// the caller to locate): a clip the rig does not have, an in-place clip asked to measure
    /// its stride.
    pub fn bind(rig: &Rig, spec: &ClipSpec, scale: f64) -> Result<ClipBinding, String> {
        let Some(clip) = rig.animations.find(&spec.name) else {
            let names: Vec<&str> = rig.animations.clips.iter().map(|c| c.name.as_str()).collect();
            return Err(format!(
                "no animation `{}` (has {})",
                spec.name,
                if names.is_empty() { "none".to_string() } else { names.join(", ") }
            ));
        };
        let stride = match spec.rate {
            ClipRate::MatchSpeed { stride: Some(s) } => s,
            ClipRate::MatchSpeed { stride: None } => {
                let s = rig.root_stride(clip) * scale;
                if s.is_nan() || s <= 1e-9 {
                    return Err(format!(
                        "`{}` is an in-place clip (no root motion to measure): give MatchSpeed(stride: ...)",
                        spec.name
                    ));
                }
                s
            }
            ClipRate::Fixed(_) => 1.0,
        };
        Ok(ClipBinding { clip, stride })
    }

    /// The clip time of object `object` of `scene` at wall time `wall`.
    #[must_use]
    pub fn clip_time(&self, rig: &Rig, spec: &ClipSpec, scene: &Scene, object: usize, wall: f64) -> f64 {
        let clip = &rig.animations.clips[self.clip];
        let travelled = match spec.rate {
            ClipRate::MatchSpeed { .. } => {
                scene.animator.distance_travelled(scene.objects[object].track.index(), wall)
            }
            ClipRate::Fixed(_) => 0.0,
        };
        spec.clip_time(wall, travelled, self.stride, clip.start as f64, clip.end as f64)
    }
}

impl Rig {
    /// The horizontal displacement over one cycle of clip `clip`'s top-most translated node,
    /// in model space: the stride of a clip with root motion (0 for an in-place clip).
    #[must_use]
    pub fn root_stride(&self, clip: usize) -> f64 {
        let c = &self.animations.clips[clip];
        let parents = &self.skeleton.parents;
        let depth = |mut n: usize| {
            let mut d = 0;
            while let Some(p) = parents[n] {
                (n, d) = (p as usize, d + 1);
            }
            d
        };
        let Some(ch) = c
            .channels
            .iter()
            .filter(|ch| ch.property == crate::Property::Translation)
            .min_by_key(|ch| depth(ch.node))
        else {
            return 0.0;
        };
        let (mut a, mut b) = ([0.0f32; 3], [0.0f32; 3]);
        ch.sample(c.start as f64, &mut a);
        ch.sample(c.end as f64, &mut b);
        let mut world = vec![Mat4::IDENTITY; parents.len()];
        self.skeleton.world_matrices(&self.animations.rest, &mut world);
        let parent = parents[ch.node].map_or(Mat4::IDENTITY, |p| world[p as usize]);
        let d = parent.transform_vector3(Vec3::from(b) - Vec3::from(a));
        Vec3::new(d.x, 0.0, d.z).length() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn cursor_evaluation_equals_the_plain_sampler() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../../shared/testdata/gltf-samples/Fox/glTF-Binary/Fox.glb");
        if !path.is_file() {
            assert!(std::env::var("CI").is_err(), "test data missing under CI: {}", path.display());
            return;
        }
        let g = crate::read_gltf(&path).unwrap();
        let rig = Rig::from_gltf(&g).unwrap();
        // One character switching clips: nothing of the previous clip may stay in its pose.
        let mut c = rig.character(0, 0.0);
        for clip in 0..rig.animations.clips.len() {
            c.clip = clip;
            let mut poses = rig.animations.rest.clone();
            let mut world = vec![Mat4::IDENTITY; poses.len()];
            let mut skin = vec![Mat4::IDENTITY; rig.skeleton.skins[0].joints.len()];
            // Forward by 1/60 s, a jump back, and forward again through the loop's wrap.
            let steps = (0..200)
                .map(|k| k as f64 / 60.0)
                .chain([0.5, 0.1])
                .chain((0..50).map(|k| 7.0 + k as f64 * 0.05));
            for t in steps {
                c.time = t;
                rig.evaluate(&mut c);
                let clip_t = c.playback.clip_time(
                    t,
                    rig.animations.clips[clip].start as f64,
                    rig.animations.clips[clip].end as f64,
                );
                rig.animations.sample_into(&[clip], clip_t, &mut poses);
                rig.skeleton.world_matrices(&poses, &mut world);
                rig.skeleton.skinning_matrices(0, &world, &mut skin);
                assert_eq!(c.local, poses, "clip {clip} at {t}");
                assert_eq!(&c.skinning[rig.skin_range(0)], &skin[..]);
            }
        }
    }
}
