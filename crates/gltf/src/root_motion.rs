//! A clip's root motion: how far its top-most translated node moves horizontally over one
//! cycle — the stride a character's path speed is matched to, and what playing in place
//! takes out ([`CharacterState::in_place`](crate::CharacterState::in_place)).

use glam::{Mat4, Vec3};

use crate::clip::AnimationSet;
use crate::skin::Skeleton;

/// A clip's root motion: its top-most translated node and that node's horizontal
/// displacement over one cycle, in the node's parent space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootMotion {
    /// The node.
    pub node: usize,
    /// Displacement per cycle (parent space; its model-space vertical part is zero).
    pub per_cycle: Vec3,
    /// Its length in model space: the clip's stride.
    pub stride: f32,
}

impl RootMotion {
    /// The root motion of clip `clip`: its top-most translated node's horizontal
    /// displacement between the clip's first and last time (`world`: the nodes' rest world
    /// matrices), when it is not negligible.
    pub(crate) fn measure(
        skeleton: &Skeleton,
        animations: &AnimationSet,
        world: &[Mat4],
        clip: usize,
    ) -> Option<RootMotion> {
        let c = &animations.clips[clip];
        let parents = &skeleton.parents;
        // The hierarchy is validated acyclic: the walk to the root ends.
        let depth = |mut n: usize| {
            let mut d = 0;
            while let Some(p) = parents[n] {
                (n, d) = (p as usize, d + 1);
            }
            d
        };
        let ch = c
            .channels()
            .iter()
            .filter(|ch| ch.property() == crate::Property::Translation)
            .min_by_key(|ch| depth(ch.node()))?;
        let (mut a, mut b) = ([0.0f32; 3], [0.0f32; 3]);
        ch.sample(c.start() as f64, &mut a);
        ch.sample(c.end() as f64, &mut b);
        let parent = parents[ch.node()].map_or(Mat4::IDENTITY, |p| world[p as usize]);
        let d = parent.transform_vector3(Vec3::from(b) - Vec3::from(a));
        let horizontal = Vec3::new(d.x, 0.0, d.z);
        let stride = horizontal.length();
        // Negligible next to the node's own offset: an in-place clip's drift.
        let size = Vec3::from(a).length().max(parent.transform_vector3(Vec3::from(a)).length()).max(1e-6);
        if !(stride.is_finite() && stride > 1e-4 * size) {
            return None;
        }
        let per_cycle = parent.inverse().transform_vector3(horizontal);
        per_cycle.is_finite().then_some(RootMotion { node: ch.node(), per_cycle, stride })
    }
}
