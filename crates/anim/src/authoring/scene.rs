//! Scenes: a camera, a light and animated objects, written in RON.
//!
//! See the README's "Scene format" for an annotated example. Loading reports RON syntax
//! and type errors with `file:line:col`; validation then collects *every* problem with its
//! path in the scene (`objects[2].path.keys[3].time: times must increase ...`).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::{DVec3, Vec3};

use crate::animator::{Animator, PathId, Playhead, Pose, TrackId, TrackSpec};
use crate::clip_rate::ClipSpec;
use crate::cycle::{Cycle, cycle_of};
use crate::error::{AnimError, Problem};
use crate::events::{Crossing, EventKind, EventTrack};
use crate::orientation::{Orientation, Target};
use crate::path::MotionPath;
use crate::playback::Playback;
use crate::timing::{TimeCursor, TimeMap};

mod attach;
mod spec;
pub use spec::{
    CameraSpec, Copies, KeySpec, LightSpec, ModelSource, ObjectSpec, PathSpec, SceneSpec, Shape, parse_scene,
};
use spec::{Expanded, expand};

/// Per-object data besides its motion.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectInfo {
    /// Name.
    pub name: String,
    /// Model; a file path is resolved against the scene's folder.
    pub model: ModelSource,
    /// Colour.
    pub color: Option<Vec3>,
    /// Its track in the scene's [`Animator`]: the scene, not an index convention, says which
    /// motion is whose.
    pub track: TrackId,
    /// The model's clip it plays while it moves, if any.
    pub clip: Option<ClipSpec>,
    /// Its events, validated against its path's key times.
    pub events: EventTrack,
}

/// An event crossed by one object in a step of wall time (see [`Scene::events_between`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneEvent {
    /// The object, an index into [`Scene::objects`].
    pub object: usize,
    /// What was crossed and when.
    pub crossing: Crossing,
}

impl ObjectInfo {
    /// The object's colour: its own, or a hue picked from its index (golden-ratio steps
    /// around the colour wheel, so neighbours differ).
    pub fn color_or_default(&self, index: usize) -> Vec3 {
        self.color.unwrap_or_else(|| default_color(index))
    }
}

/// The default colour of object `index`: a saturated hue, in linear RGB.
pub fn default_color(index: usize) -> Vec3 {
    let h = (index as f32 * 0.618_034 + 0.08).fract() * 6.0;
    let x = 1.0 - (h % 2.0 - 1.0).abs();
    let (r, g, b) = match h as u32 {
        0 => (1.0, x, 0.0),
        1 => (x, 1.0, 0.0),
        2 => (0.0, 1.0, x),
        3 => (0.0, x, 1.0),
        4 => (x, 0.0, 1.0),
        _ => (1.0, 0.0, x),
    };
    // Soften towards white a little, then to linear light.
    Vec3::new(r, g, b).map(|c| (0.15 + 0.85 * c).powf(2.2))
}

/// The camera at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraPose {
    /// Eye.
    pub eye: DVec3,
    /// Point looked at.
    pub target: DVec3,
    /// Vertical field of view, degrees.
    pub fov_deg: f64,
}

#[derive(Clone, Debug)]
struct CameraRig {
    position: DVec3,
    path: Option<(MotionPath, TimeMap, Playback)>,
    target: CameraTarget,
    fov_deg: f64,
    /// The object the eye rides on.
    parent: Option<TrackId>,
}

#[derive(Clone, Debug)]
enum CameraTarget {
    Point(DVec3),
    Object(TrackId),
}

/// A validated scene, ready to evaluate.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Objects, in scene order, each with its track.
    pub objects: Vec<ObjectInfo>,
    /// The light.
    pub light: LightSpec,
    /// The motion of every object.
    pub animator: Animator,
    /// The scene's own playhead, for [`Scene::poses`] and [`Scene::evaluate`] (a player
    /// with playheads of its own evaluates [`Scene::animator`] with them).
    playhead: Playhead,
    camera: CameraRig,
    /// The folder model paths are relative to.
    pub base_dir: PathBuf,
}

/// The scene camera, its parent and target resolved by name (`objects` objects in the scene),
/// its path fitted: the camera stage of [`Scene::build`].
fn camera_rig(
    cam: &CameraSpec,
    resolve: &dyn Fn(&str) -> Option<TrackId>,
    objects: usize,
    problems: &mut Vec<Problem>,
) -> CameraRig {
    let parent = cam.parent.as_deref().and_then(|n| {
        let t = resolve(n);
        if t.is_none() {
            problems.push(Problem { at: "camera.parent".into(), message: format!("no object named `{n}`") });
        }
        t
    });
    let target = match &cam.target {
        Target::Point(p) => CameraTarget::Point(*p),
        Target::Track(t) if t.index() < objects => CameraTarget::Object(*t),
        Target::Track(t) => {
            problems.push(Problem {
                at: "camera.target".into(),
                message: format!("no track {} (the scene has {} objects)", t.index(), objects),
            });
            CameraTarget::Point(DVec3::ZERO)
        }
        Target::Object(n) => match resolve(n) {
            Some(t) => CameraTarget::Object(t),
            None => {
                problems
                    .push(Problem { at: "camera.target".into(), message: format!("no object named `{n}`") });
                CameraTarget::Point(DVec3::ZERO)
            }
        },
    };
    if !(cam.fov_deg > 1.0 && cam.fov_deg < 179.0) {
        problems.push(Problem {
            at: "camera.fov_deg".into(),
            message: format!("must be between 1 and 179, got {}", cam.fov_deg),
        });
    }
    let path = cam.path.as_ref().and_then(|ps| {
        let path = MotionPath::new(&keys_of(ps), ps.closed, DVec3::Y)
            .map_err(|e| problems.extend(prefix("camera.path", e)))
            .ok()?;
        let timing = cam.timing.build("camera.timing").map_err(|e| problems.extend(e)).ok()?;
        Some((path, timing, cam.playback))
    });
    CameraRig { position: cam.position, path, target, fov_deg: cam.fov_deg, parent }
}

/// The light's problems: the light stage of [`Scene::build`].
fn light_problems(l: &LightSpec, problems: &mut Vec<Problem>) {
    for (name, value, positive) in [
        ("intensity", l.intensity, false),
        ("environment", l.environment, false),
        ("exposure", l.exposure, true),
    ] {
        if !value.is_finite() || value < 0.0 || (positive && value == 0.0) {
            let want = if positive { "a positive number" } else { "a number >= 0" };
            problems.push(Problem {
                at: format!("light.{name}"),
                message: format!("must be {want}, got {value}"),
            });
        }
    }
    if !l.direction.is_finite() || l.direction.length_squared() == 0.0 || !l.color.is_finite() {
        problems.push(Problem {
            at: "light".into(),
            message: "direction must be a non-zero vector and colour finite".into(),
        });
    }
}

fn prefix(at: &str, problems: Vec<Problem>) -> impl Iterator<Item = Problem> + '_ {
    problems.into_iter().map(move |p| Problem { at: format!("{at}.{}", p.at), message: p.message })
}

fn keys_of(spec: &PathSpec) -> Vec<(f64, DVec3)> {
    spec.keys.iter().map(|k| (k.time, k.position)).collect()
}

impl Scene {
    /// Loads and validates a scene file.
    pub fn load(path: &Path) -> Result<Scene, AnimError> {
        Scene::load_with_spec(path).map(|(scene, _)| scene)
    }

    /// Loads and validates a scene file, returning the parsed spec as well (for tools that
    /// show the scene as written).
    pub fn load_with_spec(path: &Path) -> Result<(Scene, SceneSpec), AnimError> {
        let file = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|source| AnimError::Io { file: file.clone(), source })?;
        let spec = parse_scene(&text, &file)?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok((Scene::build(&spec, &file, &base)?, spec))
    }

    /// Validates and builds a scene. `file` names it in errors; `base_dir` resolves model
    /// files (which must exist).
    pub fn build(spec: &SceneSpec, file: &str, base_dir: &Path) -> Result<Scene, AnimError> {
        let mut problems = Vec::new();
        let expanded = expand(spec, &mut problems);
        let mut names: HashMap<&str, usize> = HashMap::new();
        for (i, Expanded { at, object: o, .. }) in expanded.iter().enumerate() {
            if o.name.trim().is_empty() {
                problems.push(Problem { at: format!("{at}.name"), message: "must not be empty".into() });
            } else if let Some(first) = names.insert(&o.name, i) {
                problems.push(Problem {
                    at: format!("{at}.name"),
                    message: format!("`{}` is already the name of {}", o.name, expanded[first].at),
                });
                names.insert(&o.name, first);
            }
        }
        // Object k's track is the k-th added (any object that fails fails the scene), so a
        // name further down the scene resolves before its track exists.
        let resolve = |n: &str| names.get(n).map(|&k| TrackId::new(k));
        let parents = attach::parents_of(&expanded, &names, &mut problems);
        let mut builder = Animator::builder();
        let mut objects = Vec::with_capacity(expanded.len());
        // Copies of one scene object share its path (built once).
        let mut built: HashMap<usize, Option<PathId>> = HashMap::new();
        for Expanded { at, source, object: o, offset } in &expanded {
            let at = at.as_str();
            if problems.len() > 1000 {
                break; // enough to act on; a swarm of broken copies would repeat itself
            }
            if let ModelSource::File(rel) = &o.model {
                let full = base_dir.join(rel);
                if !full.is_file() {
                    problems.push(Problem {
                        at: format!("{at}.model"),
                        message: format!("model file not found: {}", full.display()),
                    });
                }
            }
            if !(o.scale.is_finite() && o.scale > 0.0) {
                problems.push(Problem {
                    at: format!("{at}.scale"),
                    message: format!("must be positive, got {}", o.scale),
                });
            }
            let up = match &o.orientation {
                Orientation::Follow { up, .. } => *up,
                _ => DVec3::Y,
            };
            let path = *built.entry(*source).or_insert_with(|| {
                match MotionPath::new(&keys_of(&o.path), o.path.closed, up) {
                    Ok(path) => Some(builder.add_path(path)),
                    Err(e) => {
                        problems.extend(prefix(&format!("{at}.path"), e));
                        None
                    }
                }
            });
            // The track added for this object, when its path and track are valid.
            let mut added = None;
            if let Some(p) = path {
                // A look-at target named in the scene becomes its object's track.
                let mut orientation = o.orientation.clone();
                if let Orientation::LookAt { target, .. } = &mut orientation
                    && let Target::Object(name) = target
                    && let Some(t) = resolve(name)
                {
                    *target = Target::Track(t);
                }
                let spec = TrackSpec {
                    timing: o.timing.clone(),
                    orientation,
                    playback: o.playback,
                    scale: DVec3::splat(o.scale),
                    offset: *offset,
                    scale_keys: o.scale_keys.clone(),
                    roll_keys: o.roll_keys.clone(),
                };
                match builder.add_track(p, &spec) {
                    Ok(t) => added = Some(t),
                    Err(e) => problems.extend(prefix(at, e)),
                }
            }
            if let Some(c) = &o.clip {
                problems.extend(c.problems(&format!("{at}.clip")));
                if let ModelSource::Builtin(_) = o.model {
                    problems.push(Problem {
                        at: format!("{at}.clip"),
                        message: "a built-in shape has no clips; use a glTF model (model: File(...))".into(),
                    });
                }
            }
            let keys = &o.path.keys;
            let clip = [keys.first().map_or(0.0, |k| k.time), keys.last().map_or(0.0, |k| k.time)];
            // Where the object passes a key (its time under keyed timing); the key's written
            // time when the track could not be built (its problems are reported already).
            let key_time = |k: usize| match added {
                Some(t) => builder.clip_time_at_key(t, k),
                None => keys[k].time,
            };
            let events = EventTrack::new(&o.events, clip, keys.len(), &key_time).unwrap_or_else(|e| {
                problems.extend(prefix(at, e));
                EventTrack::default()
            });
            objects.push(ObjectInfo {
                name: o.name.clone(),
                model: o.model.clone(),
                color: o.color,
                // (A failed track fails the scene; the index only keeps the record whole.)
                track: added.unwrap_or(TrackId::new(objects.len())),
                clip: o.clip.clone(),
                events,
            });
        }
        if problems.is_empty() {
            attach::attach(&mut builder, &expanded, &parents, &mut problems);
        }
        let camera = camera_rig(&spec.camera, &resolve, objects.len(), &mut problems);
        light_problems(&spec.light, &mut problems);
        let animator = if problems.is_empty() {
            builder.build().map_err(|e| problems.extend(prefix("objects", e))).ok()
        } else {
            None
        };
        let Some(animator) = animator.filter(|_| problems.is_empty()) else {
            return Err(AnimError::Invalid { file: file.to_string(), problems });
        };
        let playhead = Playhead::new(&animator);
        Ok(Scene {
            objects,
            light: spec.light.clone(),
            animator,
            playhead,
            camera,
            base_dir: base_dir.to_path_buf(),
        })
    }

    /// Every object's pose at wall time `wall` into `out` (one per object).
    pub fn poses(&mut self, wall: f64, out: &mut [Pose]) {
        self.animator.poses(&mut self.playhead, wall, out);
    }

    /// Every object's transform at wall time `wall` into `out` (one per object), as `f32`
    /// affine matrices ([`Animator::evaluate`] with the scene's playhead). No allocation.
    pub fn evaluate(&mut self, wall: f64, out: &mut [glam::Affine3A]) {
        self.animator.evaluate(&mut self.playhead, wall, out);
    }

    /// [`Scene::evaluate`] on rayon's thread pool.
    #[cfg(feature = "rayon")]
    pub fn evaluate_par(&mut self, wall: f64, out: &mut [glam::Affine3A]) {
        self.animator.evaluate_par(&mut self.playhead, wall, out);
    }

    /// Appends to `out` every event the objects cross in the step of wall time from `t0` to
    /// `t1` (their own markers, and `Finished` for a playback that stops), in playback order
    /// across the scene: by wall time (backwards for a step back), objects in scene order at
    /// equal times. Consecutive steps report each crossing once (see
    /// [`EventTrack::crossings`]); `out` is cleared first and reused, so a player's per-frame
    /// call does not allocate once it has grown.
    pub fn events_between(&self, t0: f64, t1: f64, out: &mut Vec<SceneEvent>) {
        out.clear();
        for (i, info) in self.objects.iter().enumerate() {
            let t = &self.animator.tracks()[info.track.index()];
            if info.events.is_empty() && t.playback().is_periodic() {
                continue;
            }
            let p = &self.animator.paths()[t.path()];
            info.events.crossings_with(t.playback(), [p.start(), p.end()], [t0, t1], out, |crossing| {
                SceneEvent { object: i, crossing }
            });
        }
        let backward = t1 < t0;
        // Stable: ties keep scene order, and each object's crossings are already in order.
        out.sort_by(|a, b| {
            let o = a.crossing.wall.total_cmp(&b.crossing.wall);
            if backward { o.reverse() } else { o }
        });
    }

    /// The name of an event as the scene writes it (`"finished"` for [`EventKind::Finished`]).
    pub fn event_name(&self, e: &SceneEvent) -> &str {
        match e.crossing.kind {
            EventKind::Marker(k) => self.objects[e.object].events.name(k),
            EventKind::Finished => "finished",
        }
    }

    /// The camera at wall time `wall`.
    pub fn camera(&self, wall: f64) -> CameraPose {
        let eye = match &self.camera.path {
            Some((path, timing, playback)) => {
                let clip = playback.clip_time(wall, path.start(), path.end());
                let (u, _) = timing.eval(path, clip, &mut TimeCursor::default());
                path.curve().position(u)
            }
            None => self.camera.position,
        };
        let eye = match self.camera.parent {
            Some(p) => self.animator.pose_at(p, wall).frame_point(eye),
            None => eye,
        };
        let target = match self.camera.target {
            CameraTarget::Point(p) => p,
            CameraTarget::Object(t) => self.animator.position(t, wall),
        };
        CameraPose { eye, target, fov_deg: self.camera.fov_deg }
    }

    /// The track the camera rides on (`camera.parent`), if any.
    #[must_use]
    pub fn camera_parent(&self) -> Option<TrackId> {
        self.camera.parent
    }

    /// The farthest the eye gets from its parent's origin, in the parent's frame: a bound
    /// from its path's control points (the curve stays in their hull) or its fixed position.
    #[must_use]
    pub fn camera_reach(&self) -> f64 {
        match &self.camera.path {
            Some((path, _, _)) => {
                path.curve().control_points().iter().map(|c| c.length()).fold(0.0, f64::max)
            }
            None => self.camera.position.length(),
        }
    }

    /// Every wall time at which some object's or the camera's clip wraps, turns or stops
    /// within `[0, until]` (what an export must put a key at).
    #[must_use]
    pub fn camera_breaks(&self, until: f64) -> Vec<f64> {
        let mut out = Vec::new();
        if let Some((path, _, playback)) = &self.camera.path {
            out.extend(playback.breaks(path.start(), path.end(), until));
        }
        if let CameraTarget::Object(i) = self.camera.target {
            self.track_breaks(i, until, &mut out);
        }
        if let Some(p) = self.camera.parent {
            self.track_breaks(p, until, &mut out);
        }
        out
    }

    /// Appends the wraps, turns and stops within `[0, until]` of track `i` and of every track
    /// it rides on (each a kink of its world motion).
    pub fn track_breaks(&self, track: TrackId, until: f64, out: &mut Vec<f64>) {
        let a = &self.animator;
        let mut next = Some(track);
        while let Some(k) = next {
            let t = &a.tracks()[k.index()];
            let p = &a.paths()[t.path()];
            out.extend(t.playback().breaks(p.start(), p.end(), until));
            next = a.parent(k);
        }
    }

    /// The length of the scene's whole motion before it repeats, and why (see [`Cycle`]):
    /// two laps for a ping-pong, the least common multiple of mixed periods, stretched over
    /// tracks that stop. What the export writes and the window's timeline loops over.
    #[must_use]
    pub fn cycle(&self) -> Cycle {
        let camera = self.camera.path.as_ref().map(|(p, _, pb)| (*pb, p.end() - p.start()));
        cycle_of(self.animator.cycle_inputs().chain(camera))
    }

    /// [`Self::cycle`]'s duration, seconds.
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.cycle().duration
    }
}

#[cfg(test)]
mod tests;
