//! A kinema scene as viewer content: its objects' models grouped into instanced draws, the
//! characters that play their models' clips, and the static overlay lines.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};
use kinema_anim::{ModelSource, Scene};
use kinema_gltf::{CharacterState, ClipBinding, JointMatrix, Outputs, Rig, read_gltf};

use super::posed::Posed;
use super::{FrameData, LineVertex, MAX_OVERLAY_PATHS, grid_lines, ramp, seg};
use crate::error::ViewerError;
use crate::mesh::{Model, morph_offsets};

/// A scene: its objects' models, grouped so that each model is one instanced draw.
pub struct SceneContent {
    /// The scene file.
    pub file: PathBuf,
    /// The validated scene.
    pub scene: Scene,
    pub(super) models: Vec<Model>,
    /// Rest world matrices of each model's nodes.
    pub(super) rest_world: Vec<Vec<Mat4>>,
    /// The tracks (animator outputs) of the objects drawn with each model.
    pub(super) groups: Vec<Vec<usize>>,
    /// Static overlay lines: curve, keys, control polygon, frames, speed.
    pub(super) overlay: PathOverlays,
    /// The ground grid.
    pub(super) grid: Vec<LineVertex>,
    /// Centre of the paths' bounds.
    pub(super) center: Vec3,
    /// Radius of the paths' bounds (at least 1).
    pub(super) radius: f32,
    /// Radius around `center` that holds the paths and the largest model on them.
    pub(super) reach: f32,
    pub(super) descriptions: Vec<String>,
    /// Objects playing one of their model's clips, drawn one by one with their own joints.
    pub(super) characters: Vec<Character>,
    /// The rig of each model that a character uses.
    pub(super) rigs: Vec<Option<Rig>>,
    /// Where the characters' joint matrices lie in the frame's buffer.
    pub(super) joints: JointLayout,
    /// Where each model's primitives' morph deltas start in the renderer's delta buffer.
    pub(super) morph_offsets: Vec<Vec<u32>>,
}

/// An object playing its model's clip while it moves.
pub(super) struct Character {
    pub(super) object: usize,
    pub(super) model: usize,
    pub(super) binding: ClipBinding,
    pub(super) state: CharacterState,
    /// Its first joint matrix in the frame's joint buffer ([`JointLayout`]).
    pub(super) joint_base: u32,
}

/// Where the characters' joint matrices lie in the frame's joint buffer: each model's
/// characters side by side, in character order, models one after another. Fixed with the
/// characters, so a frame only sizes the buffer.
pub(super) struct JointLayout {
    /// Where each model's characters' matrices start.
    pub(super) first: Vec<usize>,
    /// Matrices in all.
    pub(super) total: usize,
}

impl JointLayout {
    /// The layout of `characters` with `rigs`, setting each character's `joint_base`.
    fn new(characters: &mut [Character], rigs: &[Option<Rig>]) -> JointLayout {
        let mut first = vec![0; rigs.len()];
        let mut total = 0;
        for (m, rig) in rigs.iter().enumerate() {
            first[m] = total;
            let joints = rig.as_ref().map_or(0, Rig::joint_count);
            for ch in characters.iter_mut().filter(|c| c.model == m) {
                ch.joint_base = total as u32;
                total += joints;
            }
        }
        JointLayout { first, total }
    }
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
        let mut model_of = Vec::new();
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
            model_of.push(m);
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
            let mut state = binding.character(rig);
            state.set_outputs(
                rig,
                Outputs {
                    // Only skinned meshes, placed by their joints: no world matrix is read.
                    world: !models[m].nodes.iter().all(|n| n.primitives.is_empty() || n.skin.is_some()),
                    // No morph targets: no local pose (the weights' home) is read either.
                    local: !models[m].primitives.iter().all(|p| p.morphs.is_none()),
                    // The joint matrices go straight into each frame's buffer.
                    skinning: false,
                },
            );
            characters.push(Character { object: i, model: m, binding, state, joint_base: 0 });
        }
        let rest_world = models
            .iter()
            .map(|m| {
                let mut w = Vec::new();
                m.world_matrices(&m.rest_poses(), &mut w);
                w
            })
            .collect();
        let (overlay, lo, hi) = path_overlays(&scene);
        let (center, radius) = if lo.is_finite() {
            ((lo + hi) * 0.5, ((hi - lo).length() * 0.5).max(1.0))
        } else {
            (Vec3::ZERO, 5.0)
        };
        // The largest model (scaled as its objects are) may reach out from the paths.
        let model_reach = scene
            .objects
            .iter()
            .zip(&model_of)
            .map(|(o, &m)| {
                let (lo, hi) = models[m].bounds();
                let scale = scene.animator.pose_at(o.track, 0.0).scale.max_element() as f32;
                (lo.abs().max(hi.abs())).length() * scale
            })
            .fold(0.0f32, f32::max);
        let reach = radius + model_reach;
        let grid = grid_lines(Vec3::new(center.x, 0.0, center.z), radius);
        let descriptions = scene.objects.iter().map(|o| o.name.clone()).collect();
        let offsets = morph_offsets(&models.iter().collect::<Vec<_>>());
        Ok(SceneContent {
            file: file.to_path_buf(),
            scene,
            models,
            rest_world,
            groups,
            overlay,
            grid,
            center,
            radius,
            reach,
            descriptions,
            morph_offsets: offsets,
            joints: JointLayout::new(&mut characters, &rigs),
            characters,
            rigs,
        })
    }

    /// Poses and draws the characters at wall time `t` (after the animator has filled the
    /// frame's object transforms): each clip at the time its rate gives (for `MatchSpeed`, the
    /// distance travelled over the stride), its joints appended to the frame's joint buffer,
    /// one instance per node and primitive.
    pub(super) fn draw_characters(&mut self, t: f64, frame: &mut FrameData) {
        frame.morph_weights.clear();
        for ch in &mut self.characters {
            ch.binding.set(&self.scene, t, &mut ch.state);
        }
        // Each model's characters together, eight (AVX) or four at a time in SIMD lanes, their
        // joint matrices written straight into the frame's buffer (every matrix of the layout
        // is written: what the buffer held before is never read).
        frame.joints.resize(self.joints.total, JointMatrix::IDENTITY);
        for (m, rig) in self.rigs.iter().enumerate() {
            if let Some(rig) = rig {
                let states = self.characters.iter_mut().filter(|c| c.model == m).map(|c| &mut c.state);
                rig.evaluate_each_into(states, &mut frame.joints[self.joints.first[m]..]);
            }
        }
        for ch in &self.characters {
            let Some(rig) = &self.rigs[ch.model] else { continue };
            let track = self.scene.objects[ch.object].track.index();
            Posed {
                model_index: ch.model,
                model: &self.models[ch.model],
                morph_offsets: &self.morph_offsets[ch.model],
                rig,
                local: ch.state.local().unwrap_or(&[]),
                world: ch.state.world().unwrap_or(&[]),
                joint_base: ch.joint_base,
                object: Mat4::from(frame.affines[track]),
            }
            .push(frame);
        }
    }

    /// Replaces the scene by `scene`, built from the same file with edited paths (same
    /// objects, models and clips): its overlays and characters' bindings follow it, the
    /// models and the framing stay.
    ///
    /// # Errors
    /// A character's clip no longer binds to the scene.
    pub fn set_scene(&mut self, scene: Scene) -> Result<(), ViewerError> {
        for ch in &mut self.characters {
            let Some(rig) = &self.rigs[ch.model] else { continue };
            let spec = scene.objects[ch.object].clip.as_ref().expect("characters have clips");
            ch.binding = ClipBinding::bind(rig, spec, &scene, ch.object)
                .map_err(|e| ViewerError::Settings(format!("objects[{}].clip: {e}", ch.object)))?;
        }
        self.overlay = path_overlays(&scene).0;
        self.scene = scene;
        Ok(())
    }

    /// World position of object `i` at time `t`.
    pub fn position(&self, i: usize, t: f64) -> Vec3 {
        self.scene.animator.position(self.scene.objects[i].track, t).as_vec3()
    }
}

/// The static overlay lines of a scene's paths, one set per overlay the viewer can turn on.
#[derive(Clone, Debug, Default)]
pub(crate) struct PathOverlays {
    /// The curves (white).
    pub(crate) curve: Vec<LineVertex>,
    /// A cross at each key (yellow).
    pub(crate) keys: Vec<LineVertex>,
    /// The control polygons (orange).
    pub(crate) control: Vec<LineVertex>,
    /// Frames along the curves: tangent, normal, binormal.
    pub(crate) frames: Vec<LineVertex>,
    /// The curves coloured by speed.
    pub(crate) speed: Vec<LineVertex>,
}

impl PathOverlays {
    /// Appends the lines the overlay switches `on` turn on (the plain curve gives way to the
    /// speed-coloured one).
    pub(crate) fn append(&self, on: &super::Overlays, out: &mut Vec<LineVertex>) {
        for (show, lines) in [
            (on.curve && !on.speed, &self.curve),
            (on.keys, &self.keys),
            (on.control, &self.control),
            (on.frames, &self.frames),
            (on.speed, &self.speed),
        ] {
            if show {
                out.extend_from_slice(lines);
            }
        }
    }
}

/// The static overlay lines of a scene's paths and the bounds of its curves.
fn path_overlays(scene: &Scene) -> (PathOverlays, Vec3, Vec3) {
    let anim = &scene.animator;
    let mut overlay = PathOverlays::default();
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for (i, (id, track)) in anim.track_ids().zip(anim.tracks()).enumerate() {
        if i >= MAX_OVERLAY_PATHS {
            break;
        }
        // A rider's path moves with what it rides on: a fixed overlay would misplace it.
        if anim.parent(id).is_some() {
            continue;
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
            seg(&mut overlay.curve, w[0], w[1], [0.85, 0.85, 0.9, 1.0]);
            lo = lo.min(w[0]);
            hi = hi.max(w[0]);
        }
        let size = ((hi - lo).length() * 0.01).max(0.02);
        for k in 0..=n {
            let d = curve.position(k as f64).as_vec3() + shift;
            for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
                seg(&mut overlay.keys, d - axis * size, d + axis * size, [1.0, 0.85, 0.1, 1.0]);
            }
        }
        let cps = curve.control_points();
        for w in cps.windows(2) {
            seg(&mut overlay.control, w[0].as_vec3() + shift, w[1].as_vec3() + shift, [0.9, 0.45, 0.15, 1.0]);
        }
        let frames = path.frames();
        let count = (n * 4).clamp(4, 4000);
        for k in 0..=count {
            let u = n as f64 * k as f64 / count as f64;
            let f = frames.frame(curve, u);
            let p = curve.position(u).as_vec3() + shift;
            let l = size * 4.0;
            seg(&mut overlay.frames, p, p + f.tangent.as_vec3() * l, [0.2, 0.4, 1.0, 1.0]);
            seg(&mut overlay.frames, p, p + f.normal.as_vec3() * l, [0.2, 1.0, 0.3, 1.0]);
            seg(&mut overlay.frames, p, p + f.binormal.as_vec3() * l, [1.0, 0.25, 0.25, 1.0]);
        }
        // Speed along the path under this object's timing.
        let (t0, t1) = (path.start(), path.end());
        let m = samples.min(4000);
        let speeds: Vec<(Vec3, f32)> = (0..=m)
            .map(|k| {
                let motion = anim.motion_at_clip(id, t0 + (t1 - t0) * k as f64 / m as f64);
                let (p, v) = (motion.position, motion.velocity);
                (p.as_vec3(), v.length() as f32)
            })
            .collect();
        let top = speeds.iter().map(|s| s.1).fold(1e-9f32, f32::max);
        for w in speeds.windows(2) {
            let c = ramp(w[0].1 / top);
            seg(&mut overlay.speed, w[0].0, w[1].0, c);
        }
    }
    (overlay, lo, hi)
}
