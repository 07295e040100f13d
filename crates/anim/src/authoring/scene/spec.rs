//! The scene format as written in RON: every type a scene file can hold, with the defaults a
//! missing field takes, and the expansion of copies (swarms) into objects.

use std::path::PathBuf;

use glam::{DVec3, Vec3};
use serde::{Deserialize, Serialize};

use super::default_color;
use crate::clip_rate::ClipSpec;
use crate::error::{AnimError, Problem};
use crate::events::EventSpec;
use crate::orientation::{Orientation, Target};
use crate::playback::Playback;
use crate::roll_keys::RollKey;
use crate::scale_keys::ScaleKey;
use crate::timing::Timing;

/// A built-in model shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Shape {
    /// An arrow pointing along +Z.
    Arrow,
    /// A unit cube.
    Cube,
    /// A unit sphere.
    Sphere,
    /// A paper plane, nose along +Z.
    PaperPlane,
    /// A small car, front along +Z.
    Car,
}

/// What an object looks like.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ModelSource {
    /// A built-in shape.
    Builtin(Shape),
    /// A glTF file (`.glb`/`.gltf`), relative to the scene file.
    File(PathBuf),
}

impl Default for ModelSource {
    fn default() -> Self {
        ModelSource::Builtin(Shape::Arrow)
    }
}

/// One keyframe: a time in seconds and a position.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeySpec {
    /// Seconds.
    pub time: f64,
    /// Position.
    pub position: DVec3,
}

/// A path: keys with increasing times, open or closed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// The keys.
    pub keys: Vec<KeySpec>,
    /// A closed loop: the last key returns to the first position at the loop period.
    #[serde(default)]
    pub closed: bool,
}

/// An animated object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Unique name (used by `LookAt`, `kinema sample` and the glTF export).
    pub name: String,
    /// Model; default the built-in arrow.
    #[serde(default)]
    pub model: ModelSource,
    /// Uniform scale; default 1.
    #[serde(default = "crate::serde_defaults::one")]
    pub scale: f64,
    /// Base colour (linear RGB) for built-in shapes; default a per-object hue.
    #[serde(default)]
    pub color: Option<Vec3>,
    /// The path.
    pub path: PathSpec,
    /// Time → u; default `Keyed`.
    #[serde(default)]
    pub timing: Timing,
    /// Rotation; default `Follow` with rotation-minimizing frames.
    #[serde(default)]
    pub orientation: Orientation,
    /// Playback; default speed 1, loop forever.
    #[serde(default)]
    pub playback: Playback,
    /// Many copies of this object (a swarm); default one.
    #[serde(default)]
    pub copies: Option<Copies>,
    /// One of the model's own animations to play while the object moves (a walk cycle).
    #[serde(default)]
    pub clip: Option<ClipSpec>,
    /// Keyed scale over the clip, multiplying `scale`: `[(time: 0, scale: 1.0),
    /// (time: 2, scale: (1, 2, 1))]`, uniform or per axis, time exact and smooth (see
    /// [`KeyedScale`](crate::KeyedScale)).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub scale_keys: Vec<ScaleKey>,
    /// Keyed roll about the model's forward axis, on top of the orientation:
    /// `[(time: 0, deg: 0), (time: 2, deg: 360)]` (a barrel roll along a `Follow` path),
    /// time exact and smooth (see [`KeyedRoll`](crate::KeyedRoll)).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub roll_keys: Vec<RollKey>,
    /// Named marks on the object's clip, reported as playback crosses them (see
    /// [`EventTrack`](crate::EventTrack)).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub events: Vec<EventSpec>,
    /// The object it rides on: its path (and `Follow` frame) is then in that object's moving
    /// frame, its position and rotation (not its scale), to any depth (see
    /// [`AnimatorBuilder::set_parents`](crate::AnimatorBuilder::set_parents)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<String>,
}

/// Many copies of one object: copy `k` (named `NAME.k`) moves along the object's path shifted
/// by `spread × r_k`, its playback offset `k × time_step` seconds later (on an endless loop
/// a phase: the copies start spread along the path; see [`Playback`]). `r_k` is the `k`-th point of
/// the R3 low-discrepancy sequence mapped to `[-1, 1]³` (`r_k = 2 frac(1/2 + k α) - 1` with
/// `α = (1/φ₃, 1/φ₃², 1/φ₃³)`, `φ₃ ≈ 1.22074`), so copies fill the box evenly and the same
/// scene always gives the same swarm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Copies {
    /// How many objects, 1..=100000.
    pub count: u32,
    /// Seconds of playback offset between consecutive copies.
    #[serde(default)]
    pub time_step: f64,
    /// Half-size of the box the path offsets fill.
    #[serde(default)]
    pub spread: DVec3,
}

impl Copies {
    /// The path offset of copy `k`.
    pub fn offset(&self, k: u32) -> DVec3 {
        const PHI3: f64 = 1.220_744_084_605_759_5;
        let a = DVec3::new(1.0 / PHI3, 1.0 / (PHI3 * PHI3), 1.0 / (PHI3 * PHI3 * PHI3));
        let r = (DVec3::splat(0.5) + a * k as f64).fract() * 2.0 - DVec3::ONE;
        self.spread * r
    }
}

/// One object of a scene after copies are expanded.
pub(super) struct Expanded {
    /// Its place in the scene file (`objects[2]`).
    pub(super) at: String,
    /// The index of the scene object it comes from (copies share its path).
    pub(super) source: usize,
    pub(super) object: ObjectSpec,
    /// The copy's shift of the shared path.
    pub(super) offset: DVec3,
}

/// The objects of a scene with copies expanded.
pub(super) fn expand(spec: &SceneSpec, problems: &mut Vec<Problem>) -> Vec<Expanded> {
    let mut out = Vec::with_capacity(spec.objects.len());
    for (i, o) in spec.objects.iter().enumerate() {
        let at = format!("objects[{i}]");
        let Some(c) = &o.copies else {
            out.push(Expanded { at, source: i, object: o.clone(), offset: DVec3::ZERO });
            continue;
        };
        if !(1..=100_000).contains(&c.count) || !c.time_step.is_finite() || !c.spread.is_finite() {
            problems.push(Problem {
                at: format!("{at}.copies"),
                message: format!(
                    "count must be 1..=100000 and time_step, spread finite (got count {}, time_step {}, spread {:?})",
                    c.count, c.time_step, c.spread
                ),
            });
            continue;
        }
        for k in 0..c.count {
            let mut copy = o.clone();
            copy.copies = None;
            // Copies share one colour (the original's default hue), so they share a model and
            // draw as one instanced batch.
            copy.color = Some(o.color.unwrap_or_else(|| default_color(i)));
            copy.name = format!("{}.{k}", o.name);
            copy.playback.offset += c.time_step * k as f64;
            out.push(Expanded { at: at.clone(), source: i, object: copy, offset: c.offset(k) });
        }
    }
    out
}

fn camera_position() -> DVec3 {
    DVec3::new(0.0, 6.0, 14.0)
}
fn fov() -> f64 {
    45.0
}
fn origin() -> Target {
    Target::Point(DVec3::ZERO)
}

/// The camera: fixed or moving along a path, always looking at a target.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Eye position when there is no path.
    #[serde(default = "camera_position")]
    pub position: DVec3,
    /// The centre of interest: a point or an object.
    #[serde(default = "origin")]
    pub target: Target,
    /// Vertical field of view, degrees.
    #[serde(default = "fov")]
    pub fov_deg: f64,
    /// An optional path for the eye.
    #[serde(default)]
    pub path: Option<PathSpec>,
    /// Timing along the path.
    #[serde(default)]
    pub timing: Timing,
    /// Playback of the path.
    #[serde(default)]
    pub playback: Playback,
    /// An object the eye rides on: `position` or the path is then in that object's moving
    /// frame (a camera rig on a car). The target stays a point of the world or an object.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<String>,
}

impl Default for CameraSpec {
    fn default() -> Self {
        CameraSpec {
            position: camera_position(),
            target: origin(),
            fov_deg: fov(),
            path: None,
            timing: Timing::default(),
            playback: Playback::default(),
            parent: None,
        }
    }
}

fn light_dir() -> Vec3 {
    Vec3::new(-0.4, -1.0, -0.3)
}
fn white() -> Vec3 {
    Vec3::ONE
}
fn key_intensity() -> f32 {
    3.0
}

/// The light: a directional key light (with a shadow), the environment's image-based light,
/// and the exposure before tone mapping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightSpec {
    /// Direction the key light travels.
    #[serde(default = "light_dir")]
    pub direction: Vec3,
    /// Its linear RGB colour.
    #[serde(default = "white")]
    pub color: Vec3,
    /// Its illuminance (lux, as `KHR_lights_punctual` directional lights).
    #[serde(default = "key_intensity")]
    pub intensity: f32,
    /// Scale of the environment light (kinema's procedural studio sky); 0 turns it off.
    #[serde(default = "crate::serde_defaults::one_f32")]
    pub environment: f32,
    /// Whether the key light casts shadows (on the objects and the ground).
    #[serde(default = "crate::serde_defaults::yes")]
    pub shadows: bool,
    /// Exposure multiplier before tone mapping.
    #[serde(default = "crate::serde_defaults::one_f32")]
    pub exposure: f32,
}

impl Default for LightSpec {
    fn default() -> Self {
        LightSpec {
            direction: light_dir(),
            color: white(),
            intensity: key_intensity(),
            environment: 1.0,
            shadows: true,
            exposure: 1.0,
        }
    }
}

/// A scene as written in RON.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// The camera.
    #[serde(default)]
    pub camera: CameraSpec,
    /// The light.
    #[serde(default)]
    pub light: LightSpec,
    /// The animated objects.
    pub objects: Vec<ObjectSpec>,
}

/// Reads RON text into a [`SceneSpec`], with `file:line:col` on errors.
pub fn parse_scene(text: &str, file: &str) -> Result<SceneSpec, AnimError> {
    let options = ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    options.from_str(text).map_err(|e| AnimError::Syntax {
        file: file.to_string(),
        line: e.span.start.line,
        col: e.span.start.col,
        message: e.code.to_string(),
    })
}
