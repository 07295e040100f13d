//! What the viewer plays — a kinema scene or a glTF file's own animations — and the CPU
//! side of a frame: instance data, batches, camera and overlay lines.
//!
//! [`Content::build_frame`] is the per-frame CPU work. It reuses the [`FrameData`]'s buffers, so
//! after the first frame it does not allocate.

mod gltf_file;
mod posed;
mod scene;

pub use gltf_file::{GltfContent, default_clips};
use posed::Posed;
pub use scene::SceneContent;

use std::path::Path;

use bytemuck::{Pod, Zeroable};
use glam::{Affine3A, Mat4, Vec3};
use kinema_anim::LightSpec;
use kinema_gltf::JointMatrix;

use crate::camera::{Camera, Orbit};
use crate::error::ViewerError;
use crate::instance::{Batch, InstanceRaw};
use crate::mesh::Model;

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

/// The scene's light, as the renderer uses it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Direction the key light travels (unit).
    pub direction: Vec3,
    /// Key light colour times its intensity (linear RGB).
    pub radiance: Vec3,
    /// Scale of the environment's image-based light.
    pub environment: f32,
    /// Whether the key light casts shadows.
    pub shadows: bool,
    /// Exposure before tone mapping.
    pub exposure: f32,
}

impl From<&LightSpec> for Light {
    fn from(l: &LightSpec) -> Light {
        Light {
            direction: l.direction.normalize_or(Vec3::NEG_Y),
            radiance: l.color * l.intensity,
            environment: l.environment,
            shadows: l.shadows,
            exposure: l.exposure,
        }
    }
}

/// The kind of a `KHR_lights_punctual` light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Parallel light along the node's −Z.
    Directional,
    /// Light from the node's origin in every direction.
    Point,
    /// A cone along the node's −Z with the smooth falloff between the two angles (radians).
    Spot {
        /// Full intensity inside this angle.
        inner: f32,
        /// None outside this angle.
        outer: f32,
    },
}

/// A light from a glTF file (`KHR_lights_punctual`), placed in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PunctualLight {
    /// Kind.
    pub kind: LightKind,
    /// World position.
    pub position: Vec3,
    /// Direction the light travels (unit).
    pub direction: Vec3,
    /// Colour times intensity (candela for point and spot lights, lux for directional).
    pub radiance: Vec3,
    /// Range beyond which the light is zero (`None`: infinite).
    pub range: Option<f32>,
}

/// The ground: a disc that catches the key light's shadow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    /// Centre (its `y` is the ground height).
    pub center: Vec3,
    /// Radius of the disc.
    pub radius: f32,
}

impl Ground {
    /// The ground under content of centre `center` and radius `radius`, at height `y`.
    #[must_use]
    pub fn under(center: Vec3, radius: f32, y: f32) -> Ground {
        Ground { center: Vec3::new(center.x, y, center.z), radius: radius * 1.25 }
    }
}

/// The ground grid around `center` (on its height) for content of radius `radius`: lines a
/// power of ten apart (every tenth and the axes brighter), fading out with the distance from
/// the centre (each line cut into pieces so the fade follows it).
///
/// (Drawn as one-pixel lines rather than the overlays' anti-aliased quads: on lavapipe long
/// thin quads across the view cost tens of milliseconds a frame.)
pub fn grid_lines(center: Vec3, radius: f32) -> Vec<LineVertex> {
    let step = 10f32.powf((radius / 5.0).max(1e-6).log10().round());
    let n = 20i32;
    let (cx, cz) = ((center.x / step).round() * step, (center.z / step).round() * step);
    let extent = n as f32 * step;
    let pieces = 2 * n;
    let mut v = Vec::new();
    for i in -n..=n {
        let index = i + (cx / step).round() as i32;
        let (base, strength) = if index == 0 {
            ([0.32, 0.34, 0.42], 0.9)
        } else if index % 10 == 0 {
            ([0.26, 0.28, 0.34], 0.7)
        } else {
            ([0.2, 0.21, 0.26], 0.45)
        };
        let o = i as f32 * step;
        let fade = |x: f32, z: f32| {
            let r = ((x - cx).powi(2) + (z - cz).powi(2)).sqrt() / extent;
            let f = ((r - 0.35) / 0.65).clamp(0.0, 1.0);
            [base[0], base[1], base[2], strength * (1.0 - f * f * (3.0 - 2.0 * f))]
        };
        for k in 0..pieces {
            let (a, b) = (
                -extent + 2.0 * extent * k as f32 / pieces as f32,
                -extent + 2.0 * extent * (k + 1) as f32 / pieces as f32,
            );
            for (p, q) in [((cx + o, cz + a), (cx + o, cz + b)), ((cx + a, cz + o), (cx + b, cz + o))] {
                let (ca, cb) = (fade(p.0, p.1), fade(q.0, q.1));
                if ca[3] <= 0.0 && cb[3] <= 0.0 {
                    continue;
                }
                v.push(LineVertex { position: [p.0, center.y, p.1], color: ca });
                v.push(LineVertex { position: [q.0, center.y, q.1], color: cb });
            }
        }
    }
    v
}

/// One frame's CPU data.
#[derive(Clone, Debug)]
pub struct FrameData {
    /// Instances, grouped by batch.
    pub instances: Vec<InstanceRaw>,
    /// Draws: one per `(model, primitive)` with its instance range.
    pub batches: Vec<Batch>,
    /// Overlay lines (line list), drawn as anti-aliased lines [`crate::renderer::LINE_WIDTH`]
    /// pixels wide.
    pub lines: Vec<LineVertex>,
    /// The ground grid (line list), drawn as one-pixel lines under the overlays.
    pub grid: Vec<LineVertex>,
    /// The file's own lights (`KHR_lights_punctual`), at most [`MAX_LIGHTS`] drawn.
    pub lights: Vec<PunctualLight>,
    /// Centre and radius of what is drawn (what the key light's shadow map covers).
    pub bounds: (Vec3, f32),
    /// The ground.
    pub ground: Ground,
    /// The scene's camera at this time.
    pub camera: Camera,
    /// The light.
    pub light: Light,
    /// Background colour (linear RGB).
    pub background: Vec3,
    /// Joint (skinning) matrices that instances index (`InstanceRaw::deform`).
    pub joints: Vec<JointMatrix>,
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
            grid: Vec::new(),
            lights: Vec::new(),
            bounds: (Vec3::ZERO, 10.0),
            ground: Ground::under(Vec3::ZERO, 10.0, 0.0),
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

/// The most punctual lights a frame draws.
pub const MAX_LIGHTS: usize = 8;

/// What the viewer shows.
pub enum Content {
    /// A kinema scene (`.ron`).
    Scene(Box<SceneContent>),
    /// A glTF file (`.glb`/`.gltf`).
    Gltf(Box<GltfContent>),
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

impl Content {
    /// Loads a scene (`.ron`) or a glTF file (`.glb`/`.gltf`) by extension.
    pub fn load(path: &Path) -> Result<Content, ViewerError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("glb" | "gltf") => Ok(Content::Gltf(Box::new(GltfContent::load(path)?))),
            _ => Ok(Content::Scene(Box::new(SceneContent::load(path)?))),
        }
    }

    /// The scene, when the content is one (what the path editor edits).
    pub fn scene_mut(&mut self) -> Option<&mut SceneContent> {
        match self {
            Content::Scene(s) => Some(s),
            Content::Gltf(_) => None,
        }
    }

    /// Plays only the glTF animation `key` (a name or an index). A scene has no animations
    /// of its own: an error, as for a key the file does not have.
    pub fn set_animation(&mut self, key: &str) -> Result<(), ViewerError> {
        match self {
            Content::Scene(_) => Err(ViewerError::AnimationOfScene),
            Content::Gltf(g) => {
                let Some(i) = g.rig.animations().find(key) else {
                    let names: Vec<&str> = g.rig.animations().clips.iter().map(|c| c.name.as_str()).collect();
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

    /// Looks through the glTF file's own camera `key` (a name or an index). A scene has
    /// its own camera: an error, as for a key the file does not have.
    pub fn set_camera(&mut self, key: &str) -> Result<(), ViewerError> {
        match self {
            Content::Scene(_) => Err(ViewerError::CameraOfScene),
            Content::Gltf(g) => g.set_camera(key),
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

    /// What loading the models left out, one line each, naming the model.
    pub fn notes(&self) -> Vec<String> {
        self.models().iter().flat_map(|m| m.notes.iter().map(move |n| format!("{}: {n}", m.name))).collect()
    }

    /// A sensible playback length in seconds.
    pub fn duration(&self) -> f64 {
        match self {
            Content::Scene(s) => s.scene.duration().max(1e-3),
            Content::Gltf(g) => {
                g.rig.animations().clips.iter().map(|c| c.end() as f64).fold(0.0, f64::max).max(1e-3)
            }
        }
    }

    /// The files this content was read from, for live reload: the opened file, for a scene
    /// every model file it references, and the external buffers and images of each glTF file.
    pub fn source_files(&self) -> Vec<std::path::PathBuf> {
        let mut models = Vec::new();
        let mut files = match self {
            Content::Scene(s) => {
                for info in &s.scene.objects {
                    if let kinema_anim::ModelSource::File(rel) = &info.model {
                        let full = s.scene.base_dir.join(rel);
                        if !models.contains(&full) {
                            models.push(full);
                        }
                    }
                }
                vec![s.file.clone()]
            }
            Content::Gltf(g) => {
                models.push(g.file.clone());
                Vec::new()
            }
        };
        for m in models {
            let external = kinema_gltf::external_files(&m);
            files.push(m);
            for e in external {
                if !files.contains(&e) {
                    files.push(e);
                }
            }
        }
        files
    }

    /// The events the scene's objects cross in the step of wall time `t0 → t1`, as labels
    /// `OBJECT: EVENT`, into `out` (cleared first); `crossed` is reused scratch. A glTF file's
    /// animations have no events.
    pub fn events_between(
        &self,
        t0: f64,
        t1: f64,
        crossed: &mut Vec<kinema_anim::SceneEvent>,
        out: &mut Vec<String>,
    ) {
        out.clear();
        if let Content::Scene(s) = self {
            s.scene.events_between(t0, t1, crossed);
            out.extend(
                crossed
                    .iter()
                    .map(|e| format!("{}: {}", s.scene.objects[e.object].name, s.scene.event_name(e))),
            );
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
            Content::Gltf(g) => match g.file_camera() {
                Some(c) => Orbit::from_eye(c.eye, c.target),
                None => Orbit::framing(g.center, g.radius),
            },
        }
    }

    /// Fills `frame` for time `t` (seconds): animation, instances, batches, scene camera,
    /// light and the enabled overlays. Reuses the frame's buffers.
    pub fn build_frame(&mut self, t: f64, overlays: Overlays, frame: &mut FrameData) {
        frame.instances.clear();
        frame.batches.clear();
        frame.lines.clear();
        frame.grid.clear();
        frame.lights.clear();
        match self {
            Content::Scene(s) => {
                let n = s.scene.animator.len();
                frame.affines.resize(n, Affine3A::IDENTITY);
                // Large scenes animate on all cores (rayon); small ones are cheaper on one.
                if n >= 4096 {
                    s.scene.evaluate_par(t, &mut frame.affines);
                } else {
                    s.scene.evaluate(t, &mut frame.affines);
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
                            // Objects scale by positive factors: the node's rest transform alone
                            // decides whether the group mirrors.
                            frame.batches.push(Batch {
                                model: m,
                                primitive: prim,
                                start,
                                count: group.len() as u32,
                                mirrored: crate::instance::mirrors(&local),
                            });
                        }
                    }
                }
                s.draw_characters(t, frame);
                let c = s.scene.camera(t);
                frame.camera =
                    Camera::look_at(c.eye.as_vec3(), c.target.as_vec3(), c.fov_deg as f32, s.radius);
                frame.light = Light::from(&s.scene.light);
                frame.bounds = (s.center, s.reach);
                frame.ground = Ground::under(s.center, s.reach, 0.0);
                if overlays.grid {
                    frame.grid.extend_from_slice(&s.grid);
                }
                s.overlay.append(&overlays, &mut frame.lines);
            }
            Content::Gltf(g) => {
                g.rig.animations().sample_into(&g.clips, t, &mut g.poses);
                g.rig.skeleton().world_matrices(&g.poses, &mut g.world);
                // Every skin's joint matrices, laid out as the rig's skin ranges.
                frame.joints.clear();
                frame.morph_weights.clear();
                frame.joints.resize(g.rig.joint_count(), JointMatrix::IDENTITY);
                for s in 0..g.rig.skeleton().skins.len() {
                    g.rig.skeleton().skinning_matrices(s, &g.world, &mut frame.joints[g.rig.skin_range(s)]);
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
                frame.camera = g.file_camera().unwrap_or_else(|| o.camera(45.0, g.radius));
                frame.light = Light::from(&LightSpec::default());
                frame.bounds = (g.center, g.radius);
                frame.ground = Ground::under(g.center, g.radius, g.floor);
                g.place_lights(&mut frame.lights);
                if overlays.grid {
                    frame.grid.extend_from_slice(&g.grid);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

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
    fn live_reload_watches_a_gltfs_external_buffers_and_images() {
        let dir = kinema_testkit::khronos("BoxTextured/glTF");
        let file = dir.join("BoxTextured.gltf");
        let c = Content::load(&file).unwrap();
        let files = c.source_files();
        assert_eq!(files, [file.clone(), dir.join("BoxTextured0.bin"), dir.join("CesiumLogoFlat.png")]);
    }

    #[test]
    fn ramp_runs_blue_to_red() {
        assert_eq!(ramp(0.0), [0.0, 0.0, 1.0, 1.0]);
        assert_eq!(ramp(1.0), [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(ramp(0.5), [0.0, 1.0, 0.0, 1.0]);
    }
}
