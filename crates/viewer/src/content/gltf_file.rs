//! A glTF file as viewer content, played with its own animations, framed over its animated
//! bounds.

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};
use kinema_gltf::{AnimationSet, NodePose, Rig, read_gltf};

use super::{LineVertex, grid_lines};
use crate::error::ViewerError;
use crate::mesh::{Model, morph_offsets};

/// A glTF file played with its own animations.
pub struct GltfContent {
    /// The file.
    pub file: PathBuf,
    pub(super) model: Model,
    /// Its skeleton and animations.
    pub rig: Rig,
    /// The animations played (all, in order).
    pub clips: Vec<usize>,
    pub(super) poses: Vec<NodePose>,
    pub(super) world: Vec<Mat4>,
    /// Where each primitive's morph deltas start in the renderer's delta buffer.
    pub(super) morph_offsets: Vec<u32>,
    pub(super) grid: Vec<LineVertex>,
    pub(super) center: Vec3,
    pub(super) radius: f32,
}

/// Bounds `(min, max)` of what a file draws over its animation: the vertices (at most ~4000
/// a primitive, evenly picked) morphed, skinned or placed by their node at 17 times across
/// the clips played, so the framing follows the motion (a walking character, a twisting
/// column) rather than the bind pose.
pub(super) fn animated_bounds(model: &Model, rig: &Rig, clips: &[usize]) -> (Vec3, Vec3) {
    let (set, skeleton) = (&rig.animations, &rig.skeleton);
    let end = clips.iter().map(|&c| set.clips[c].end as f64).fold(0.0, f64::max);
    let mut poses = set.rest.clone();
    let mut world = vec![Mat4::IDENTITY; poses.len()];
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    let mut joints = Vec::new();
    for k in 0..=16 {
        set.sample_into(clips, end * k as f64 / 16.0, &mut poses);
        skeleton.world_matrices(&poses, &mut world);
        for &node in &model.order {
            let n = &model.nodes[node];
            if let Some(s) = n.skin {
                joints.resize(skeleton.skins[s].joints.len(), Mat4::IDENTITY);
                skeleton.skinning_matrices(s, &world, &mut joints);
            }
            for &p in &n.primitives {
                let prim = &model.primitives[p];
                let step = (prim.vertices.len() / 4000).max(1);
                for (i, v) in prim.vertices.iter().enumerate().step_by(step) {
                    let pos = prim.morphed_position(i, &poses[node].weights);
                    let q = if n.skin.is_some() {
                        kinema_gltf::skin_point(pos, &v.influences(), &joints)
                    } else {
                        world[node].transform_point3(pos)
                    };
                    lo = lo.min(q);
                    hi = hi.max(q);
                }
            }
        }
    }
    if lo.is_finite() { (lo, hi) } else { (Vec3::ZERO, Vec3::ZERO) }
}

/// The clips a file plays by default: all of them when they animate different nodes (each
/// part of the scene its own clip), else the first (the Fox's Survey, Walk and Run drive
/// the same joints and are alternatives).
pub fn default_clips(set: &AnimationSet) -> Vec<usize> {
    let mut seen = vec![false; set.rest.len()];
    for clip in 0..set.clips.len() {
        let nodes = set.animated_nodes(&[clip]);
        if nodes.iter().any(|&n| seen[n]) {
            return vec![0];
        }
        nodes.iter().for_each(|&n| seen[n] = true);
    }
    (0..set.clips.len()).collect()
}

impl GltfContent {
    /// Loads a glTF file with its animations.
    pub fn load(path: &Path) -> Result<GltfContent, ViewerError> {
        let g = read_gltf(path)?;
        let model = Model::from_gltf(&g)?;
        let rig = Rig::from_gltf(&g)?;
        let clips = default_clips(&rig.animations);
        let poses = rig.animations.rest.clone();
        let morph_offsets = morph_offsets(&[&model]).remove(0);
        let (lo, hi) = animated_bounds(&model, &rig, &clips);
        let center = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        let grid = grid_lines(Vec3::new(center.x, lo.y, center.z), radius);
        Ok(GltfContent {
            file: path.to_path_buf(),
            world: vec![Mat4::IDENTITY; poses.len()],
            model,
            rig,
            clips,
            poses,
            morph_offsets,
            grid,
            center,
            radius,
        })
    }
}
