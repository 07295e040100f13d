//! A posed model drawn as instances: the one path scene characters and glTF files share.

use glam::Mat4;
use kinema_gltf::{NodePose, Rig};

use super::FrameData;
use crate::instance::{Batch, InstanceRaw, Morph};
use crate::material::AlphaMode;
use crate::mesh::Model;

/// A posed model to draw: one instance per node and primitive (a primitive drawn right after
/// the same one of another character joins its batch), skinned primitives placed by
/// their joints (from `joint_base` in the frame's joint buffer, skin by skin as the rig lays
/// them out) and the object's transform, the others by their node's world matrix too.
pub(super) struct Posed<'a> {
    pub(super) model_index: usize,
    pub(super) model: &'a Model,
    pub(super) morph_offsets: &'a [u32],
    pub(super) rig: &'a Rig,
    pub(super) local: &'a [NodePose],
    pub(super) world: &'a [Mat4],
    pub(super) joint_base: u32,
    pub(super) object: Mat4,
}

impl Posed<'_> {
    /// Appends the instances, batches and morph weights to `frame`.
    pub(super) fn push(&self, frame: &mut FrameData) {
        for &node in &self.model.order {
            let n = &self.model.nodes[node];
            if n.primitives.is_empty() {
                continue;
            }
            let weights = frame.morph_weights.len() as u32;
            // A character that stores no local poses has no morph targets to weigh.
            let node_weights = self.local.get(node).map_or(&[][..], |p| &p.weights);
            frame.morph_weights.extend_from_slice(node_weights);
            for &prim in &n.primitives {
                let morph = self.model.primitives[prim].morphs.as_ref().map(|m| Morph {
                    deltas: self.morph_offsets[prim],
                    weights,
                    targets: m.targets.min(node_weights.len() as u32),
                });
                let skin = n.skin.map(|k| self.joint_base + self.rig.skin_range(k).start as u32);
                // A skinned mesh is placed by its joints alone (its node's transform is ignored).
                let placed = if skin.is_some() { self.object } else { self.object * self.world[node] };
                let start = frame.instances.len() as u32;
                let mirrored = crate::instance::mirrors(&placed);
                frame.instances.push(InstanceRaw::deformed(placed, skin, morph));
                // The same primitive of the model posed just before (the next character of a
                // crowd): one instanced draw. Blended primitives stay apart, sorted by depth.
                let blended = matches!(self.model.primitives[prim].material.alpha, AlphaMode::Blend);
                match frame.batches.last_mut() {
                    Some(b)
                        if !blended
                            && (b.model, b.primitive, b.mirrored) == (self.model_index, prim, mirrored)
                            && b.start + b.count == start =>
                    {
                        b.count += 1;
                    }
                    _ => frame.batches.push(Batch {
                        model: self.model_index,
                        primitive: prim,
                        start,
                        count: 1,
                        mirrored,
                    }),
                }
            }
        }
    }
}
