//! Objects riding on objects, as a node hierarchy, and the share of the export's tolerance
//! each node of a chain gets.
//!
//! An object others ride on exports a frame node (`NAME frame`: its translation and rotation
//! keys), holding its riders' top nodes and its own node (scale, model); any other object is
//! one node. A player composes a rider's world transform from the keys of every node of its
//! chain, so their errors add: a rider's world position is off by at most
//! `Σ e_t(j) + Σ e_a(j) L_j` over its chain (`e_t`, `e_a` a node's distance and angle
//! errors, `L_j` how far the riders of `j` reach in its frame), its rotation by `Σ e_a(j)`.
//! With `D` the longest chain through a node, each node gets `tol / 2D` of distance and
//! `min(angle / D, tol / 2D L)` of angle, so every world pose stays within the export's
//! tolerances. Objects outside any hierarchy (`D = 1`) keep the whole tolerances.

use gltf::json::{self as gj, Index};
use kinema_anim::Scene;

use super::document::Document;
use super::fit::Targets;

/// Who rides on whom, by object, and each object's top node once written.
pub(super) struct Hierarchy {
    /// Each object's parent object.
    parents: Vec<Option<usize>>,
    /// Whether anything rides on the object.
    pub(super) has_riders: Vec<bool>,
    /// The number of objects in the longest chain through each object.
    chain: Vec<u32>,
    /// How far each object's riders (and theirs) reach from its origin, in its frame.
    reach: Vec<f64>,
    /// The object the camera rides on.
    pub(super) camera_parent: Option<usize>,
    /// The number of nodes in the camera's chain (1 without a parent).
    camera_chain: u32,
    /// Each object's top node, in object order as objects are written.
    pub(super) top: Vec<Index<gj::Node>>,
}

impl Hierarchy {
    pub(super) fn of(scene: &Scene) -> Hierarchy {
        let n = scene.objects.len();
        let anim = &scene.animator;
        let mut object_of_track = vec![usize::MAX; anim.len()];
        for (i, o) in scene.objects.iter().enumerate() {
            object_of_track[o.track.index()] = i;
        }
        let parents: Vec<Option<usize>> =
            scene.objects.iter().map(|o| anim.parent(o.track).map(|t| object_of_track[t.index()])).collect();
        let mut has_riders = vec![false; n];
        for p in parents.iter().flatten() {
            has_riders[*p] = true;
        }
        // Depth from the root (1 for a root), memoized along each chain: O(n).
        let mut up = vec![0u32; n];
        let mut walk = Vec::new();
        for i in 0..n {
            let mut k = Some(i);
            while let Some(j) = k.filter(|&j| up[j] == 0) {
                walk.push(j);
                k = parents[j];
            }
            let mut depth = k.map_or(0, |j| up[j]);
            while let Some(j) = walk.pop() {
                depth += 1;
                up[j] = depth;
            }
        }
        // Deepest first, so riders are done before what they ride on.
        let mut by_depth: Vec<usize> = (0..n).collect();
        by_depth.sort_by_key(|&i| std::cmp::Reverse(up[i]));
        let mut down = vec![1u32; n];
        let mut reach = vec![0.0f64; n];
        for &i in &by_depth {
            let Some(p) = parents[i] else { continue };
            down[p] = down[p].max(down[i] + 1);
            // The curve stays in its control points' hull: their farthest bounds the path.
            let track = &anim.tracks()[scene.objects[i].track.index()];
            let cps = anim.paths()[track.path()].curve().control_points();
            let far = cps.iter().map(|c| (*c + track.offset()).length()).fold(0.0, f64::max);
            reach[p] = reach[p].max(far + reach[i]);
        }
        // The camera rides as a leaf: its parent's chain grows by one.
        let camera_parent = scene.camera_parent().map(|t| object_of_track[t.index()]);
        if let Some(p) = camera_parent {
            has_riders[p] = true;
            reach[p] = reach[p].max(scene.camera_reach());
            // Every object on the camera's chain up from its parent is one longer below.
            let (mut k, mut below) = (Some(p), 2);
            while let Some(j) = k {
                down[j] = down[j].max(below);
                below += 1;
                k = parents[j];
            }
        }
        let chain = (0..n).map(|i| up[i] + down[i] - 1).collect();
        let camera_chain = camera_parent.map_or(1, |p| up[p] + 1);
        Hierarchy {
            parents,
            has_riders,
            chain,
            reach,
            camera_parent,
            camera_chain,
            top: Vec::with_capacity(n),
        }
    }

    /// Object `i`'s share of the export's tolerances.
    pub(super) fn targets(&self, i: usize, all: Targets) -> Targets {
        let d = self.chain[i] as f64;
        if d <= 1.0 {
            return all;
        }
        let tol = all.tol / (2.0 * d);
        let mut angle = all.angle / d;
        if self.reach[i] > 0.0 {
            angle = angle.min(tol / self.reach[i]);
        }
        Targets { tol, angle, ..all }
    }

    /// The camera's share of the export's tolerances (a leaf of its parent's chain).
    pub(super) fn camera_targets(&self, all: Targets) -> Targets {
        let d = self.camera_chain as f64;
        if d <= 1.0 {
            return all;
        }
        Targets { tol: all.tol / (2.0 * d), angle: all.angle / d, ..all }
    }

    /// Puts the camera's node under its parent's frame node (`true`), when it rides.
    pub(super) fn attach_camera(&self, doc: &mut Document, camera: Index<gj::Node>) -> bool {
        let Some(p) = self.camera_parent else { return false };
        let frame = self.top[p].value();
        doc.root.nodes[frame].children.get_or_insert_with(Vec::new).push(camera);
        true
    }

    /// Puts every rider's top node under its parent's frame node; returns the roots.
    pub(super) fn attach(self, doc: &mut Document) -> Vec<Index<gj::Node>> {
        let mut roots = Vec::new();
        for (i, &top) in self.top.iter().enumerate() {
            match self.parents[i] {
                Some(p) => {
                    let frame = self.top[p].value();
                    doc.root.nodes[frame].children.get_or_insert_with(Vec::new).push(top);
                }
                None => roots.push(top),
            }
        }
        roots
    }
}
