//! A glTF file as viewer content, played with its own animations, framed over its animated
//! bounds.

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};
use kinema_gltf::{AnimationSet, NodePose, Rig, read_gltf};

use super::{LightKind, LineVertex, MAX_LIGHTS, PunctualLight, grid_lines};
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
    /// The file's lights: node and light.
    pub(super) lights: Vec<(usize, LightKind, Vec3, Option<f32>)>,
    /// The file's cameras: name, node and projection.
    pub(super) cameras: Vec<FileCamera>,
    /// The camera looked through (`--camera`), an index into `cameras`.
    pub(super) camera: Option<usize>,
    pub(super) grid: Vec<LineVertex>,
    /// The lowest point of the animated bounds (where the ground lies).
    pub(super) floor: f32,
    pub(super) center: Vec3,
    pub(super) radius: f32,
}

/// A camera of the file, on a node.
#[derive(Clone, Debug)]
pub(super) struct FileCamera {
    pub(super) name: String,
    pub(super) node: usize,
    /// Perspective `yfov` (radians) or orthographic `ymag`.
    pub(super) projection: Projection,
    pub(super) znear: f32,
    pub(super) zfar: Option<f32>,
}

#[derive(Clone, Copy, Debug)]
pub(super) enum Projection {
    Perspective(f32),
    Orthographic(f32),
}

/// Bounds `(min, max)` of what a file draws over its animation: the vertices (at most ~4000
/// a primitive, evenly picked) morphed, skinned or placed by their node at 17 times across
/// the clips played, so the framing follows the motion (a walking character, a twisting
/// column) rather than the bind pose.
pub(super) fn animated_bounds(model: &Model, rig: &Rig, clips: &[usize]) -> (Vec3, Vec3) {
    let (set, skeleton) = (&rig.animations(), &rig.skeleton());
    let end = clips.iter().map(|&c| set.clips[c].end() as f64).fold(0.0, f64::max);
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
                joints.resize(skeleton.skins[s].joints.len(), kinema_gltf::JointMatrix::IDENTITY);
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
    /// Looks through the file's camera `key` (a name or an index among the file's cameras).
    pub fn set_camera(&mut self, key: &str) -> Result<(), ViewerError> {
        let found = self
            .cameras
            .iter()
            .position(|c| c.name == key)
            .or_else(|| key.parse::<usize>().ok().filter(|&i| i < self.cameras.len()));
        match found {
            Some(i) => {
                self.camera = Some(i);
                // Place it before the first frame (for the window's starting orbit).
                self.rig.animations().sample_into(&self.clips, 0.0, &mut self.poses);
                self.rig.skeleton().world_matrices(&self.poses, &mut self.world);
                Ok(())
            }
            None => {
                let names: Vec<&str> = self.cameras.iter().map(|c| c.name.as_str()).collect();
                Err(ViewerError::Settings(format!(
                    "{}: no camera `{key}` (has {}{}{})",
                    self.file.display(),
                    names.len(),
                    if names.is_empty() { "" } else { ": " },
                    names.join(", ")
                )))
            }
        }
    }

    /// The chosen file camera placed by its node's current world matrix (glTF cameras look
    /// along their node's −Z with +Y up).
    pub(super) fn file_camera(&self) -> Option<crate::Camera> {
        let c = &self.cameras[self.camera?];
        let m = self.world[c.node];
        let eye = m.transform_point3(Vec3::ZERO);
        let forward = m.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Z);
        let distance = (self.center - eye).length().max(self.radius);
        let (fov_deg, ortho) = match c.projection {
            Projection::Perspective(yfov) => (yfov.to_degrees(), None),
            Projection::Orthographic(ymag) => (45.0, Some(ymag)),
        };
        Some(crate::Camera {
            eye,
            target: eye + forward * distance,
            up: m.transform_vector3(Vec3::Y).normalize_or(Vec3::Y),
            fov_deg,
            near: c.znear.max(1e-6),
            far: c.zfar.unwrap_or((distance + self.radius) * 4.0).max(c.znear * 2.0),
            ortho,
        })
    }

    /// The file's lights placed by their nodes' current world matrices (lights look along
    /// their node's −Z), at most [`MAX_LIGHTS`].
    pub(super) fn place_lights(&self, out: &mut Vec<PunctualLight>) {
        for &(node, kind, radiance, range) in self.lights.iter().take(MAX_LIGHTS) {
            let m = self.world[node];
            out.push(PunctualLight {
                kind,
                position: m.transform_point3(Vec3::ZERO),
                direction: m.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Z),
                radiance,
                range,
            });
        }
    }

    /// Loads a glTF file with its animations.
    pub fn load(path: &Path) -> Result<GltfContent, ViewerError> {
        GltfContent::from_file(read_gltf(path)?)
    }

    /// The content of a glTF file already read.
    pub fn from_file(g: kinema_gltf::GltfFile) -> Result<GltfContent, ViewerError> {
        let path = PathBuf::from(g.file());
        let model = Model::from_gltf(&g)?;
        let rig = Rig::from_gltf(&g)?;
        let clips = default_clips(rig.animations());
        let poses = rig.animations().rest.clone();
        let morph_offsets = morph_offsets(&[&model]).remove(0);
        let (lo, hi) = animated_bounds(&model, &rig, &clips);
        let center = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        let lights = g
            .document()
            .nodes()
            .filter_map(|node| {
                let light = node.light()?;
                use gltf::khr_lights_punctual::Kind;
                let kind = match light.kind() {
                    Kind::Directional => LightKind::Directional,
                    Kind::Point => LightKind::Point,
                    Kind::Spot { inner_cone_angle, outer_cone_angle } => {
                        LightKind::Spot { inner: inner_cone_angle, outer: outer_cone_angle }
                    }
                };
                let radiance = Vec3::from(light.color()) * light.intensity();
                Some((node.index(), kind, radiance, light.range()))
            })
            .collect();
        let cameras = g
            .document()
            .nodes()
            .filter_map(|node| {
                let cam = node.camera()?;
                let name = cam.name().map_or_else(|| format!("camera{}", cam.index()), str::to_string);
                let (projection, znear, zfar) = match cam.projection() {
                    gltf::camera::Projection::Perspective(p) => {
                        (Projection::Perspective(p.yfov()), p.znear(), p.zfar())
                    }
                    gltf::camera::Projection::Orthographic(o) => {
                        (Projection::Orthographic(o.ymag().abs()), o.znear(), Some(o.zfar()))
                    }
                };
                Some(FileCamera { name, node: node.index(), projection, znear, zfar })
            })
            .collect();
        Ok(GltfContent {
            cameras,
            camera: None,
            file: path,
            world: vec![Mat4::IDENTITY; poses.len()],
            model,
            rig,
            clips,
            poses,
            morph_offsets,
            lights,
            grid: grid_lines(Vec3::new(center.x, lo.y, center.z), radius),
            floor: lo.y,
            center,
            radius,
        })
    }
}
