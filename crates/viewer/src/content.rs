//! What the viewer plays — a kinema scene or a glTF file's own animations — and the CPU
//! side of a frame: instance data, batches, camera and overlay lines.
//!
//! [`Content::build_frame`] is the per-frame CPU work. It reuses the [`FrameData`]'s buffers, so
//! after the first frame it does not allocate.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use bytemuck::{Pod, Zeroable};
use glam::{Affine3A, Mat4, Vec3};
use kinema_anim::{LightSpec, ModelSource, Scene};
use kinema_gltf::{AnimationSet, CharacterState, ClipBinding, NodePose, Rig, read_gltf};

use crate::camera::{Camera, Orbit};
use crate::error::ViewerError;
use crate::instance::{Batch, InstanceRaw, Morph};
use crate::mesh::{Model, morph_offsets};

/// A coloured line vertex (line lists: two per segment).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct LineVertex {
    /// Position.
    pub position: [f32; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// Which overlays are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Overlays {
    /// The fitted curves.
    pub curve: bool,
    /// The keyframe points `D_i`.
    pub keys: bool,
    /// The control polygons `P_i`.
    pub control: bool,
    /// Orientation frames along the paths.
    pub frames: bool,
    /// The curve coloured by speed (blue slow, red fast).
    pub speed: bool,
    /// The ground grid.
    pub grid: bool,
}

impl Default for Overlays {
    fn default() -> Self {
        Overlays { curve: true, keys: true, control: false, frames: false, speed: false, grid: true }
    }
}

/// The light, as the shader reads it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Direction the light travels (unit).
    pub direction: Vec3,
    /// Colour.
    pub color: Vec3,
    /// Ambient fraction.
    pub ambient: f32,
}

impl From<&LightSpec> for Light {
    fn from(l: &LightSpec) -> Light {
        Light { direction: l.direction.normalize_or(Vec3::NEG_Y), color: l.color, ambient: l.ambient }
    }
}

/// One frame's CPU data.
#[derive(Clone, Debug)]
pub struct FrameData {
    /// Instances, grouped by batch.
    pub instances: Vec<InstanceRaw>,
    /// Draws: one per `(model, primitive)` with its instance range.
    pub batches: Vec<Batch>,
    /// Overlay lines (line list).
    pub lines: Vec<LineVertex>,
    /// The scene's camera at this time.
    pub camera: Camera,
    /// The light.
    pub light: Light,
    /// Background colour (linear RGB).
    pub background: Vec3,
    /// Joint (skinning) matrices that instances index (`InstanceRaw::deform`).
    pub joints: Vec<Mat4>,
    /// Morph target weights that instances index.
    pub morph_weights: Vec<f32>,
    affines: Vec<Affine3A>,
}

impl Default for FrameData {
    fn default() -> Self {
        FrameData {
            instances: Vec::new(),
            batches: Vec::new(),
            lines: Vec::new(),
            camera: Camera::look_at(Vec3::new(0.0, 5.0, 10.0), Vec3::ZERO, 45.0, 10.0),
            light: Light::from(&LightSpec::default()),
            background: Vec3::new(0.012, 0.014, 0.02),
            joints: Vec::new(),
            morph_weights: Vec::new(),
            affines: Vec::new(),
        }
    }
}

/// Overlays are drawn for the first this many objects' paths (a swarm's thousand curves
/// would hide the swarm).
pub const MAX_OVERLAY_PATHS: usize = 24;

/// A scene: its objects' models, grouped so that each model is one instanced draw.
pub struct SceneContent {
    /// The scene file.
    pub file: PathBuf,
    /// The validated scene.
    pub scene: Scene,
    models: Vec<Model>,
    /// Rest world matrices of each model's nodes.
    rest_world: Vec<Vec<Mat4>>,
    /// The tracks (animator outputs) of the objects drawn with each model.
    groups: Vec<Vec<usize>>,
    /// Static overlay lines: curve, keys, control polygon, frames, speed, grid.
    overlay: [Vec<LineVertex>; 6],
    radius: f32,
    descriptions: Vec<String>,
    /// Objects playing one of their model's clips, drawn one by one with their own joints.
    characters: Vec<Character>,
    /// The rig of each model that a character uses.
    rigs: Vec<Option<Rig>>,
    /// Where each model's primitives' morph deltas start in the renderer's delta buffer.
    morph_offsets: Vec<Vec<u32>>,
}

/// An object playing its model's clip while it moves.
struct Character {
    object: usize,
    model: usize,
    binding: ClipBinding,
    state: CharacterState,
}

/// A glTF file played with its own animations.
pub struct GltfContent {
    /// The file.
    pub file: PathBuf,
    model: Model,
    /// Its skeleton and animations.
    pub rig: Rig,
    /// The animations played (all, in order).
    pub clips: Vec<usize>,
    poses: Vec<NodePose>,
    world: Vec<Mat4>,
    /// Where each primitive's morph deltas start in the renderer's delta buffer.
    morph_offsets: Vec<u32>,
    grid: Vec<LineVertex>,
    center: Vec3,
    radius: f32,
}

/// A posed model to draw: one instance per node and primitive, skinned primitives placed by
/// their joints (from `joint_base` in the frame's joint buffer, skin by skin as the rig lays
/// them out) and the object's transform, the others by their node's world matrix too.
struct Posed<'a> {
    model_index: usize,
    model: &'a Model,
    morph_offsets: &'a [u32],
    rig: &'a Rig,
    local: &'a [NodePose],
    world: &'a [Mat4],
    joint_base: u32,
    object: Mat4,
}

impl Posed<'_> {
    /// Appends the instances, batches and morph weights to `frame`.
    fn push(&self, frame: &mut FrameData) {
        for &node in &self.model.order {
            let n = &self.model.nodes[node];
            let weights = frame.morph_weights.len() as u32;
            frame.morph_weights.extend_from_slice(&self.local[node].weights);
            for &prim in &n.primitives {
                let morph = self.model.primitives[prim].morphs.as_ref().map(|m| Morph {
                    deltas: self.morph_offsets[prim],
                    weights,
                    targets: m.targets.min(self.local[node].weights.len() as u32),
                });
                let skin = n.skin.map(|k| self.joint_base + self.rig.skin_range(k).start as u32);
                // A skinned mesh is placed by its joints alone (its node's transform is ignored).
                let placed = if skin.is_some() { self.object } else { self.object * self.world[node] };
                let start = frame.instances.len() as u32;
                frame.instances.push(InstanceRaw::deformed(placed, skin, morph));
                frame.batches.push(Batch { model: self.model_index, primitive: prim, start, count: 1 });
            }
        }
    }
}

/// Bounds `(min, max)` of what a file draws over its animation: the vertices (at most ~4000
/// a primitive, evenly picked) morphed, skinned or placed by their node at 17 times across
/// the clips played, so the framing follows the motion (a walking character, a twisting
/// column) rather than the bind pose.
fn animated_bounds(model: &Model, rig: &Rig, clips: &[usize]) -> (Vec3, Vec3) {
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

/// What the viewer shows.
pub enum Content {
    /// A kinema scene (`.ron`).
    Scene(Box<SceneContent>),
    /// A glTF file (`.glb`/`.gltf`).
    Gltf(Box<GltfContent>),
}

fn grid_lines(center: Vec3, radius: f32) -> Vec<LineVertex> {
    let step = 10f32.powf((radius / 5.0).max(1e-3).log10().round());
    let n = 20;
    let (cx, cz) = ((center.x / step).round() * step, (center.z / step).round() * step);
    let mut v = Vec::new();
    for i in -n..=n {
        let c = if i == 0 { [0.16, 0.17, 0.2, 1.0] } else { [0.045, 0.05, 0.06, 1.0] };
        let o = i as f32 * step;
        let e = n as f32 * step;
        v.push(LineVertex { position: [cx + o, 0.0, cz - e], color: c });
        v.push(LineVertex { position: [cx + o, 0.0, cz + e], color: c });
        v.push(LineVertex { position: [cx - e, 0.0, cz + o], color: c });
        v.push(LineVertex { position: [cx + e, 0.0, cz + o], color: c });
    }
    v
}

fn seg(out: &mut Vec<LineVertex>, a: Vec3, b: Vec3, color: [f32; 4]) {
    out.push(LineVertex { position: a.to_array(), color });
    out.push(LineVertex { position: b.to_array(), color });
}

/// Blue → cyan → green → yellow → red for `x` in `[0, 1]`.
pub fn ramp(x: f32) -> [f32; 4] {
    let x = x.clamp(0.0, 1.0) * 4.0;
    let (r, g, b) = match x as u32 {
        0 => (0.0, x, 1.0),
        1 => (0.0, 1.0, 2.0 - x),
        2 => (x - 2.0, 1.0, 0.0),
        _ => (1.0, (4.0 - x).max(0.0), 0.0),
    };
    [r, g, b, 1.0]
}

impl SceneContent {
    /// Loads a scene file and every model it names.
    pub fn load(path: &Path) -> Result<SceneContent, ViewerError> {
        let (scene, spec) = Scene::load_with_spec(path)?;
        let mut content = SceneContent::new(scene, path)?;
        content.descriptions = spec
            .objects
            .iter()
            .map(|o| {
                let copies = o.copies.as_ref().map_or(String::new(), |c| format!(" ×{}", c.count));
                format!("{}{copies}: {:?}, {:?}, {:?}", o.name, o.timing, o.orientation, o.playback.mode)
            })
            .collect();
        Ok(content)
    }

    /// One line per object of the scene file: name, timing, orientation and loop mode.
    pub fn descriptions(&self) -> &[String] {
        &self.descriptions
    }

    /// A scene already built (`file` names it).
    pub fn new(scene: Scene, file: &Path) -> Result<SceneContent, ViewerError> {
        let mut models = Vec::new();
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut character_of: Vec<(usize, usize)> = Vec::new();
        let mut by_key: HashMap<String, usize> = HashMap::new();
        for (i, info) in scene.objects.iter().enumerate() {
            let (key, make): (String, Box<dyn Fn() -> Result<Model, ViewerError>>) = match &info.model {
                ModelSource::Builtin(shape) => {
                    let c = info.color_or_default(i);
                    (
                        format!("{shape:?}{:?}", c.to_array()),
                        Box::new(move || Ok(Model::from_shape(*shape, c))),
                    )
                }
                ModelSource::File(rel) => {
                    let full = scene.base_dir.join(rel);
                    (full.display().to_string(), Box::new(move || Model::load(&full)))
                }
            };
            let m = match by_key.get(&key) {
                Some(&m) => m,
                None => {
                    models.push(make()?);
                    groups.push(Vec::new());
                    by_key.insert(key, models.len() - 1);
                    models.len() - 1
                }
            };
            if info.clip.is_none() {
                groups[m].push(info.track.index());
            } else {
                character_of.push((i, m));
            }
        }
        // Characters: the rig of their model, the clip, the stride.
        let mut rigs: Vec<Option<Rig>> = vec![None; models.len()];
        let mut characters = Vec::new();
        for (i, m) in character_of {
            let info = &scene.objects[i];
            let spec = info.clip.as_ref().expect("characters have clips");
            let at = format!("{}: objects[{i}].clip", file.display());
            let ModelSource::File(rel) = &info.model else {
                return Err(ViewerError::Settings(format!(
                    "{at}: a built-in shape has no clips; use a glTF model"
                )));
            };
            if rigs[m].is_none() {
                let g = read_gltf(&scene.base_dir.join(rel))?;
                rigs[m] = Some(Rig::from_gltf(&g)?);
            }
            let rig = rigs[m].as_ref().expect("just loaded");
            let binding = ClipBinding::bind(rig, spec, &scene, i)
                .map_err(|e| ViewerError::Settings(format!("{at}: {e}")))?;
            let state = binding.character(rig);
            characters.push(Character { object: i, model: m, binding, state });
        }
        let rest_world = models
            .iter()
            .map(|m| {
                let mut w = Vec::new();
                m.world_matrices(&m.rest_poses(), &mut w);
                w
            })
            .collect();
        // Overlays from the paths.
        let anim = &scene.animator;
        let mut overlay: [Vec<LineVertex>; 6] = Default::default();
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for (i, track) in anim.tracks().iter().enumerate() {
            if i >= MAX_OVERLAY_PATHS {
                break;
            }
            let path = &anim.paths()[track.path()];
            let curve = path.curve();
            let shift = track.offset().as_vec3();
            let n = curve.segment_count();
            let samples = (n * 24).clamp(2, 20_000);
            let pts: Vec<Vec3> = (0..=samples)
                .map(|k| curve.position(n as f64 * k as f64 / samples as f64).as_vec3() + shift)
                .collect();
            for w in pts.windows(2) {
                seg(&mut overlay[0], w[0], w[1], [0.85, 0.85, 0.9, 1.0]);
                lo = lo.min(w[0]);
                hi = hi.max(w[0]);
            }
            let size = ((hi - lo).length() * 0.01).max(0.02);
            for k in 0..=n {
                let d = curve.position(k as f64).as_vec3() + shift;
                for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
                    seg(&mut overlay[1], d - axis * size, d + axis * size, [1.0, 0.85, 0.1, 1.0]);
                }
            }
            let cps = curve.control_points();
            for w in cps.windows(2) {
                seg(&mut overlay[2], w[0].as_vec3() + shift, w[1].as_vec3() + shift, [0.9, 0.45, 0.15, 1.0]);
            }
            let frames = path.frames();
            let count = (n * 4).clamp(4, 4000);
            for k in 0..=count {
                let u = n as f64 * k as f64 / count as f64;
                let f = frames.frame(curve, u);
                let p = curve.position(u).as_vec3() + shift;
                let l = size * 4.0;
                seg(&mut overlay[3], p, p + f.tangent.as_vec3() * l, [0.2, 0.4, 1.0, 1.0]);
                seg(&mut overlay[3], p, p + f.normal.as_vec3() * l, [0.2, 1.0, 0.3, 1.0]);
                seg(&mut overlay[3], p, p + f.binormal.as_vec3() * l, [1.0, 0.25, 0.25, 1.0]);
            }
            // Speed along the path under this object's timing.
            let (t0, t1) = (path.start(), path.end());
            let m = samples.min(4000);
            let speeds: Vec<(Vec3, f32)> = (0..=m)
                .map(|k| {
                    let (p, v) = anim.motion_at_clip(i, t0 + (t1 - t0) * k as f64 / m as f64);
                    (p.as_vec3(), v.length() as f32)
                })
                .collect();
            let top = speeds.iter().map(|s| s.1).fold(1e-9f32, f32::max);
            for w in speeds.windows(2) {
                let c = ramp(w[0].1 / top);
                seg(&mut overlay[4], w[0].0, w[1].0, c);
            }
        }
        let (center, radius) = if lo.is_finite() {
            ((lo + hi) * 0.5, ((hi - lo).length() * 0.5).max(1.0))
        } else {
            (Vec3::ZERO, 5.0)
        };
        overlay[5] = grid_lines(Vec3::new(center.x, 0.0, center.z), radius);
        let descriptions = scene.objects.iter().map(|o| o.name.clone()).collect();
        let offsets = morph_offsets(&models.iter().collect::<Vec<_>>());
        Ok(SceneContent {
            file: file.to_path_buf(),
            scene,
            models,
            rest_world,
            groups,
            overlay,
            radius,
            descriptions,
            morph_offsets: offsets,
            characters,
            rigs,
        })
    }

    /// Poses and draws the characters at wall time `t` (after the animator has filled the
    /// frame's object transforms): each clip at the time its rate gives (for `MatchSpeed`, the
    /// distance travelled over the stride), its joints appended to the frame's joint buffer,
    /// one instance per node and primitive.
    fn draw_characters(&mut self, t: f64, frame: &mut FrameData) {
        frame.joints.clear();
        frame.morph_weights.clear();
        for ch in &mut self.characters {
            let Some(rig) = &self.rigs[ch.model] else { continue };
            let track = self.scene.objects[ch.object].track.index();
            ch.binding.set(&self.scene, t, &mut ch.state);
            rig.evaluate(&mut ch.state);
            let joint_base = frame.joints.len() as u32;
            frame.joints.extend_from_slice(&ch.state.skinning);
            Posed {
                model_index: ch.model,
                model: &self.models[ch.model],
                morph_offsets: &self.morph_offsets[ch.model],
                rig,
                local: &ch.state.local,
                world: &ch.state.world,
                joint_base,
                object: Mat4::from(frame.affines[track]),
            }
            .push(frame);
        }
    }

    /// World position of object `i` at time `t`.
    pub fn position(&self, i: usize, t: f64) -> Vec3 {
        self.scene.animator.position(self.scene.objects[i].track.index(), t).as_vec3()
    }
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

impl Content {
    /// Loads a scene (`.ron`) or a glTF file (`.glb`/`.gltf`) by extension.
    pub fn load(path: &Path) -> Result<Content, ViewerError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("glb" | "gltf") => Ok(Content::Gltf(Box::new(GltfContent::load(path)?))),
            _ => Ok(Content::Scene(Box::new(SceneContent::load(path)?))),
        }
    }

    /// Plays only the glTF animation `key` (a name or an index). A scene has no animations
    /// of its own: an error, as for a key the file does not have.
    pub fn set_animation(&mut self, key: &str) -> Result<(), ViewerError> {
        match self {
            Content::Scene(_) => {
                Err(ViewerError::Settings("--animation applies to glTF files, not scenes".into()))
            }
            Content::Gltf(g) => {
                let Some(i) = g.rig.animations.find(key) else {
                    let names: Vec<&str> = g.rig.animations.clips.iter().map(|c| c.name.as_str()).collect();
                    return Err(ViewerError::Settings(format!(
                        "{}: no animation `{key}` (has {}: {})",
                        g.file.display(),
                        names.len(),
                        names.join(", ")
                    )));
                };
                g.clips = vec![i];
                Ok(())
            }
        }
    }

    /// The file shown.
    pub fn file(&self) -> &Path {
        match self {
            Content::Scene(s) => &s.file,
            Content::Gltf(g) => &g.file,
        }
    }

    /// The models to upload, indexed like [`Batch::model`].
    pub fn models(&self) -> Vec<&Model> {
        match self {
            Content::Scene(s) => s.models.iter().collect(),
            Content::Gltf(g) => vec![&g.model],
        }
    }

    /// A sensible playback length in seconds.
    pub fn duration(&self) -> f64 {
        match self {
            Content::Scene(s) => s.scene.duration().max(1e-3),
            Content::Gltf(g) => {
                g.rig.animations.clips.iter().map(|c| c.end as f64).fold(0.0, f64::max).max(1e-3)
            }
        }
    }

    /// Centre and radius of what is shown (for cameras and the grid).
    pub fn extent(&self) -> (Vec3, f32) {
        match self {
            Content::Scene(s) => {
                let c = s.scene.camera(0.0).target.as_vec3();
                (c, s.radius)
            }
            Content::Gltf(g) => (g.center, g.radius),
        }
    }

    /// A mouse-driven orbit that frames the content.
    pub fn default_orbit(&self) -> Orbit {
        match self {
            Content::Scene(s) => {
                let c = s.scene.camera(0.0);
                Orbit::from_eye(c.eye.as_vec3(), c.target.as_vec3())
            }
            Content::Gltf(g) => Orbit::framing(g.center, g.radius),
        }
    }

    /// Fills `frame` for time `t` (seconds): animation, instances, batches, scene camera,
    /// light and the enabled overlays. Reuses the frame's buffers.
    pub fn build_frame(&mut self, t: f64, overlays: Overlays, frame: &mut FrameData) {
        frame.instances.clear();
        frame.batches.clear();
        frame.lines.clear();
        match self {
            Content::Scene(s) => {
                let n = s.scene.animator.len();
                frame.affines.resize(n, Affine3A::IDENTITY);
                // Large scenes animate on all cores (rayon); small ones are cheaper on one.
                if n >= 4096 {
                    s.scene.animator.evaluate_par(t, &mut frame.affines);
                } else {
                    s.scene.animator.evaluate(t, &mut frame.affines);
                }
                for (m, group) in s.groups.iter().enumerate() {
                    let model = &s.models[m];
                    for &node in &model.order {
                        for &prim in &model.nodes[node].primitives {
                            let start = frame.instances.len() as u32;
                            let local = s.rest_world[m][node];
                            let affines = &frame.affines;
                            let make = |o: usize| {
                                let w = Mat4::from(affines[o]);
                                InstanceRaw::new(if local == Mat4::IDENTITY { w } else { w * local })
                            };
                            let begin = frame.instances.len();
                            frame.instances.resize(begin + group.len(), InstanceRaw::default());
                            let slots = &mut frame.instances[begin..];
                            if group.len() >= 4096 {
                                use rayon::prelude::*;
                                slots
                                    .par_iter_mut()
                                    .zip(group.par_iter())
                                    .for_each(|(slot, &o)| *slot = make(o));
                            } else {
                                for (slot, &o) in slots.iter_mut().zip(group) {
                                    *slot = make(o);
                                }
                            }
                            frame.batches.push(Batch {
                                model: m,
                                primitive: prim,
                                start,
                                count: group.len() as u32,
                            });
                        }
                    }
                }
                s.draw_characters(t, frame);
                let c = s.scene.camera(t);
                frame.camera =
                    Camera::look_at(c.eye.as_vec3(), c.target.as_vec3(), c.fov_deg as f32, s.radius);
                frame.light = Light::from(&s.scene.light);
                let flags = [
                    overlays.curve && !overlays.speed,
                    overlays.keys,
                    overlays.control,
                    overlays.frames,
                    overlays.speed,
                    overlays.grid,
                ];
                for (on, lines) in flags.iter().zip(&s.overlay) {
                    if *on {
                        frame.lines.extend_from_slice(lines);
                    }
                }
            }
            Content::Gltf(g) => {
                g.rig.animations.sample_into(&g.clips, t, &mut g.poses);
                g.rig.skeleton.world_matrices(&g.poses, &mut g.world);
                // Every skin's joint matrices, laid out as the rig's skin ranges.
                frame.joints.clear();
                frame.morph_weights.clear();
                frame.joints.resize(g.rig.joint_count(), Mat4::IDENTITY);
                for s in 0..g.rig.skeleton.skins.len() {
                    g.rig.skeleton.skinning_matrices(s, &g.world, &mut frame.joints[g.rig.skin_range(s)]);
                }
                Posed {
                    model_index: 0,
                    model: &g.model,
                    morph_offsets: &g.morph_offsets,
                    rig: &g.rig,
                    local: &g.poses,
                    world: &g.world,
                    joint_base: 0,
                    object: Mat4::IDENTITY,
                }
                .push(frame);
                let o = Orbit::framing(g.center, g.radius);
                frame.camera = o.camera(45.0, g.radius);
                frame.light = Light::from(&LightSpec::default());
                if overlays.grid {
                    frame.lines.extend_from_slice(&g.grid);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assets() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes")
    }

    #[test]
    fn scene_frames_have_one_instance_per_object_and_primitive() {
        let mut c = Content::load(&assets().join("timing.ron")).unwrap();
        let mut f = FrameData::default();
        c.build_frame(1.0, Overlays::default(), &mut f);
        let Content::Scene(s) = &c else { panic!() };
        let objects = s.scene.objects.len();
        let per_object: u32 = f.batches.iter().map(|b| b.count).sum();
        assert_eq!(per_object as usize, f.instances.len());
        assert!(f.instances.len() >= objects);
        assert!(!f.lines.is_empty() && f.lines.len() % 2 == 0);
        // The instance translation is where the animator puts the object.
        let p = s.position(0, 1.0);
        assert!(
            f.instances
                .iter()
                .any(|i| Vec3::new(i.model[3][0], i.model[3][1], i.model[3][2]).distance(p) < 1e-4)
        );
        // No allocation growth on the second frame.
        let caps = (f.instances.capacity(), f.batches.capacity(), f.lines.capacity());
        c.build_frame(2.0, Overlays::default(), &mut f);
        assert_eq!(caps, (f.instances.capacity(), f.batches.capacity(), f.lines.capacity()));
    }

    #[test]
    fn ramp_runs_blue_to_red() {
        assert_eq!(ramp(0.0), [0.0, 0.0, 1.0, 1.0]);
        assert_eq!(ramp(1.0), [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(ramp(0.5), [0.0, 1.0, 0.0, 1.0]);
    }
}
