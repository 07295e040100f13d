//! Exporting a scene's motion as an animated glTF 2.0 file (offline: the runtime never calls
//! this).
//!
//! Every object becomes a node named after it (with its model's meshes), the camera a node
//! with a perspective camera, and one animation holds a channel per animated property. The
//! animated node carries the object's *world* transform over wall time `[0, duration]`, so
//! any glTF player shows what `kinema sample SCENE` prints. The default duration is the
//! scene's whole [`Cycle`](kinema_anim::Cycle), so a player that loops the clip shows the
//! scene as it repeats.
//!
//! **Exact where the format allows.** When `u` is linear in clip time on each key interval
//! (`KeyedLinear`, or `Keyed` with evenly spaced key times) and the clip runs at a constant
//! rate between wraps, the translation on each key interval is the curve's cubic segment
//! reparametrized linearly in time. A cubic is reproduced exactly by cubic Hermite
//! interpolation of its end values and end derivatives, so the translation is written as a
//! `CUBICSPLINE` sampler whose keys are the data points `D_i` and whose tangents are
//! `dS/dt = S'(u) · du/dt` at each end. glTF's Appendix C multiplies tangents by the
//! interval duration `t_d`, so with per-second tangents the formula reproduces the segment;
//! uneven key times give different in- and out-tangents at a key.
//!
//! **Adaptive elsewhere** ([`fit`]'s bisections): constant-speed and eased timing make
//! `S(u(t))` a non-polynomial curve; translations are then cubic Hermite keys with analytic
//! tangents. Rotations are `LINEAR` (slerp) keys, consecutive quaternions in one hemisphere.
//! With [`KeyInterpolation::Linear`] translations are `LINEAR` keys too and rotation keys
//! also satisfy nlerp, for importers that ignore cubic tangents or interpolate quaternion
//! components (Blender).
//!
//! After writing, every channel is sampled with this crate's glTF runtime and compared with
//! the scene at probe times between keys; the report gives key counts and the largest errors
//! measured.

mod camera;
mod clips;
pub(crate) mod document;
pub mod fit;
mod hierarchy;
mod objects;

use glam::{DQuat, DVec3};
use gltf::json::{self as gj, Index};
use kinema_anim::{ModelSource, Scene, Shape};

pub use self::clips::CharacterReport;
use self::document::{AnimationWriter, Document, GLB_LIMIT, glb_size};
pub use self::fit::KeyInterpolation;
use self::fit::Targets;
use self::hierarchy::Hierarchy;
use self::objects::{Fitted, fit_object, load_rigs};
use crate::assets::{Assets, builtin_mesh, copy_model};
use crate::error::GltfError;

/// Export settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExportOptions {
    /// Largest allowed distance between exported and true positions; `None` picks
    /// `1e-4 ×` the diagonal of the scene's key bounding box.
    pub tolerance: Option<f64>,
    /// Largest allowed rotation error, degrees.
    pub angle_deg: f64,
    /// Length of the exported animation in seconds; `None` uses [`Scene::cycle`].
    pub duration: Option<f64>,
    /// How the keys are interpolated (cubic splines, or linear keys for importers that
    /// ignore tangents).
    pub interpolation: KeyInterpolation,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            tolerance: None,
            angle_deg: 0.05,
            duration: None,
            interpolation: KeyInterpolation::Cubic,
        }
    }
}

/// What was written for one animated node.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeReport {
    /// Object name (or `camera`).
    pub name: String,
    /// Translation keys written.
    pub translation_keys: usize,
    /// Whether the translation is exact (cubic segments written as cubic splines).
    pub exact: bool,
    /// Rotation keys written (0 when the rotation is constant).
    pub rotation_keys: usize,
    /// Largest distance between the exported and the scene's position, measured.
    pub max_distance: f64,
    /// Largest angle between the exported and the scene's rotation, degrees, measured.
    pub max_angle_deg: f64,
}

/// What an export wrote and how close it is.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportReport {
    /// Distance tolerance used.
    pub tolerance: f64,
    /// Angular tolerance used, degrees.
    pub angle_deg: f64,
    /// Animation length, seconds.
    pub duration: f64,
    /// Why that length: the scene's [`Cycle`](kinema_anim::Cycle) reason, or "as asked".
    pub duration_reason: String,
    /// One entry per object, then the camera.
    pub nodes: Vec<NodeReport>,
    /// One entry per object that plays a clip of its model.
    pub characters: Vec<CharacterReport>,
}

/// An exported document: glTF JSON plus one binary buffer.
#[derive(Clone, Debug)]
pub struct Exported {
    doc: Document,
    /// The checked JSON chunk of the GLB (serialized once).
    json: Vec<u8>,
    /// Key counts and measured errors.
    pub report: ExportReport,
}

impl Exported {
    /// A binary `.glb` file.
    #[must_use]
    pub fn glb(&self) -> Vec<u8> {
        self.doc.glb(&self.json).expect("checked within GLB's limit when exported")
    }

    /// Writes the `.glb` file to `w`, streaming the binary chunk (no copy of it in memory:
    /// what a large export should use).
    pub fn write_glb(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        self.doc.write_glb(&self.json, w)
    }

    /// A `.gltf` file with the buffer embedded as a base64 data URI.
    #[must_use]
    pub fn gltf_embedded(&self) -> Vec<u8> {
        use base64::Engine as _;
        let b64 = base64::engine::general_purpose::STANDARD.encode(&self.doc.bin);
        self.doc
            .json(Some(format!("data:application/octet-stream;base64,{b64}")))
            .expect("typed JSON serializes")
    }

    /// A `.gltf` file referring to the buffer as the side file `bin_uri`, and that file's
    /// contents.
    #[must_use]
    pub fn gltf_with_bin(&self, bin_uri: &str) -> (Vec<u8>, &[u8]) {
        let uri = percent_encoding::utf8_percent_encode(bin_uri, percent_encoding::NON_ALPHANUMERIC)
            .to_string()
            .replace("%2E", ".")
            .replace("%2D", "-")
            .replace("%5F", "_");
        (self.doc.json(Some(uri)).expect("typed JSON serializes"), &self.doc.bin)
    }
}

/// Runs `f(i)` for `i in 0..n` on all cores, results in order.
fn par_map<T: Send>(n: usize, f: &(dyn Fn(usize) -> T + Sync)) -> Vec<T> {
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get()).min(n.max(1));
    if threads <= 1 || n < 8 {
        return (0..n).map(f).collect();
    }
    let chunk = n.div_ceil(threads);
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|t| s.spawn(move || (t * chunk..((t + 1) * chunk).min(n)).map(f).collect::<Vec<T>>()))
            .collect();
        handles.into_iter().flat_map(|h| h.join().expect("export worker panicked")).collect()
    })
}

/// A node with a name and a rest transform.
fn node(name: &str, translation: DVec3, rotation: DQuat, scale: Option<DVec3>) -> gj::Node {
    gj::Node {
        name: Some(name.to_string()),
        translation: Some(translation.as_vec3().to_array()),
        rotation: Some(gj::scene::UnitQuaternion(rotation.as_quat().normalize().to_array())),
        scale: scale.map(|s| s.as_vec3().to_array()),
        ..Default::default()
    }
}

/// Pushes one scene whose roots are `roots`, as the default scene.
fn finish_scene(doc: &mut Document, name: Option<&str>, roots: Vec<Index<gj::Node>>) {
    let scene = doc.root.push(gj::Scene {
        extensions: None,
        extras: Default::default(),
        name: name.map(str::to_string),
        nodes: roots,
    });
    doc.root.scene = Some(scene);
}

/// A static `.glb` of a built-in shape (one node, one mesh, one material of linear colour
/// `color`): how kinema's own `assets/models` are made.
#[must_use]
pub fn shape_glb(shape: Shape, color: [f32; 3]) -> Vec<u8> {
    let mut doc = Document::new("kinema shape_glb");
    let mesh = builtin_mesh(&mut doc, &mut Assets::default(), shape, color);
    let n = doc.root.push(gj::Node {
        name: Some(shape.name().to_string()),
        mesh: Some(mesh),
        ..Default::default()
    });
    finish_scene(&mut doc, None, vec![n]);
    doc.seal();
    let json = doc.json(None).expect("typed JSON serializes");
    doc.glb(&json).expect("a shape is far below GLB's limit")
}

/// Refuses a document whose GLB would pass the format's 32-bit length (checked before
/// anything is written).
fn check_glb_size(json: usize, bin: usize) -> Result<(), GltfError> {
    let size = glb_size(json, bin);
    if size > GLB_LIMIT {
        return Err(GltfError::invalid(
            "<export>",
            "size",
            format!(
                "the file would be {size} bytes, beyond GLB's 4 GiB limit; export a shorter duration, fewer objects or a larger tolerance"
            ),
        ));
    }
    Ok(())
}

/// The distance tolerance: given, or `1e-4 ×` the diagonal of the scene's key bounds.
fn distance_tolerance(scene: &Scene, given: Option<f64>) -> f64 {
    given.unwrap_or_else(|| {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in scene.animator.paths() {
            for i in 0..p.curve().segment_count() + 1 {
                let x = p.curve().position(i as f64);
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        1e-4 * if lo.is_finite() { (hi - lo).length().max(1e-6) } else { 1.0 }
    })
}

/// Builds the animated glTF document of `scene`.
pub fn export_scene(scene: &Scene, options: &ExportOptions) -> Result<Exported, GltfError> {
    export_scene_with_progress(scene, options, &|_, _| {})
}

/// Objects fitted at a time before their channels are written (bounds the memory of keys
/// not yet in the buffer).
const EXPORT_CHUNK: usize = 4096;

/// [`export_scene`], calling `progress(done, total)` as objects are fitted (from worker
/// threads; for a progress bar on long exports).
pub fn export_scene_with_progress(
    scene: &Scene,
    options: &ExportOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Exported, GltfError> {
    let file = "<export>";
    let (duration, duration_reason) = match options.duration {
        Some(d) => (d, "as asked".to_string()),
        None => {
            let c = scene.cycle();
            (c.duration, c.reason)
        }
    };
    if !(duration.is_finite() && duration > 0.0 && duration <= 1e7) {
        return Err(GltfError::invalid(
            file,
            "duration",
            format!("must be in (0, 1e7] seconds, got {duration}"),
        ));
    }
    let tol = distance_tolerance(scene, options.tolerance);
    if !(tol.is_finite() && tol > 0.0) {
        return Err(GltfError::invalid(file, "tolerance", format!("must be positive, got {tol}")));
    }
    let angle = options.angle_deg.to_radians();
    if !(angle.is_finite() && angle > 0.0) {
        return Err(GltfError::invalid(
            file,
            "angle",
            format!("must be positive, got {}", options.angle_deg),
        ));
    }
    let targets = Targets { duration, tol, angle, interpolation: options.interpolation };
    // Fit, check and measure the objects on all cores, a chunk at a time, and write each
    // chunk's f32 channels into the buffer before fitting the next: memory holds the buffer
    // being written and one chunk, not every object's keys.
    let done = std::sync::atomic::AtomicUsize::new(0);
    let n = scene.objects.len();
    let mut doc = Document::new(concat!("kinema ", env!("CARGO_PKG_VERSION")));
    let mut assets = Assets::default();
    let mut animation = AnimationWriter::default();
    let mut roots = Vec::new();
    // Each object's node, by object index (for the events in the animation's extras).
    let mut object_nodes: Vec<u32> = Vec::with_capacity(scene.objects.len());
    let mut reports = Vec::with_capacity(n + 1);
    let rigs = load_rigs(scene)?;
    let mut characters = Vec::new();
    let object_names: std::collections::HashSet<&str> =
        scene.objects.iter().map(|o| o.name.as_str()).collect();
    let mut hierarchy = Hierarchy::of(scene);
    for chunk in (0..n).step_by(EXPORT_CHUNK) {
        let count = EXPORT_CHUNK.min(n - chunk);
        let fitted = par_map(count, &|k| {
            let out = fit_object(scene, chunk + k, hierarchy.targets(chunk + k, targets), &rigs);
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, n);
            out
        });
        for (k, fitted) in fitted.into_iter().enumerate() {
            let i = chunk + k;
            let info = &scene.objects[i];
            let Fitted { translation, rotation, scale: keyed_scale, fixed, report, played } = fitted?;
            // The object's node and its model.
            let first = translation.value(0);
            let first = DVec3::new(first[0] as f64, first[1] as f64, first[2] as f64);
            let scale = scene.animator.tracks()[info.track.index()].scale();
            let rotation0 = fixed.unwrap_or(DQuat::IDENTITY);
            // An object others ride on moves a frame node (`NAME frame`: translation and
            // rotation), which holds its riders and its own node (scale and model): a frame is
            // a position and a rotation, not a scale. Any other object is one node.
            let frame = hierarchy.has_riders[i]
                .then(|| doc.root.push(node(&format!("{} frame", info.name), first, rotation0, None)));
            let mut object = match frame {
                Some(_) => node(&info.name, DVec3::ZERO, DQuat::IDENTITY, Some(scale)),
                None => node(&info.name, first, rotation0, Some(scale)),
            };
            match &info.model {
                ModelSource::Builtin(shape) => {
                    object.mesh = Some(builtin_mesh(
                        &mut doc,
                        &mut assets,
                        *shape,
                        info.color_or_default(i).to_array(),
                    ));
                }
                ModelSource::File(rel) => {
                    let file = scene.base_dir.join(rel);
                    let read = rigs.get(&file).map(|(g, _)| g);
                    let model = copy_model(&mut doc, &mut assets, &file, read)?;
                    let instance = model.instantiate(&mut doc, &object_names);
                    object.children = (!instance.roots.is_empty()).then(|| instance.roots.clone());
                    roots.extend_from_slice(&instance.scene_roots);
                    if let Some(played) = played {
                        for (node, channel) in &played.channels {
                            if let Some(target) = instance.of_file_node[*node] {
                                animation.add(&mut doc, target, channel);
                            }
                        }
                        characters.push(played.report);
                    }
                }
            }
            let me = doc.root.push(object);
            object_nodes.push(me.value() as u32);
            let moving = frame.unwrap_or(me);
            if let Some(f) = frame {
                doc.root.nodes[f.value()].children = Some(vec![me]);
            }
            hierarchy.top.push(moving);
            animation.add(&mut doc, moving, &translation);
            if let Some(r) = &rotation {
                animation.add(&mut doc, moving, r);
            }
            if let Some(s) = &keyed_scale {
                animation.add(&mut doc, me, s);
            }
            reports.push(report);
        }
    }
    let (cam_node, cam_report) =
        camera::camera(scene, &mut doc, &mut animation, hierarchy.camera_targets(targets))?;
    if !hierarchy.attach_camera(&mut doc, cam_node) {
        roots.push(cam_node);
    }
    roots.extend(hierarchy.attach(&mut doc));
    reports.push(cam_report);
    if let Some(mut a) = animation.finish("kinema") {
        a.extras = events_extras(scene, &object_nodes, duration);
        doc.root.push(a);
    }
    finish_scene(&mut doc, Some("kinema scene"), roots);
    doc.seal();
    let json = doc.json(None).map_err(|e| GltfError::invalid(file, "document", e))?;
    check_glb_size(json.len(), doc.bin.len())?;
    // Check the document as a reader would (gltf-json's validation, every accessor against
    // the buffer) before anyone writes it.
    crate::load::check_written(&json, &doc.bin, file)?;
    Ok(Exported {
        doc,
        json,
        report: ExportReport {
            tolerance: tol,
            angle_deg: options.angle_deg,
            duration,
            duration_reason,
            nodes: reports,
            characters,
        },
    })
}

/// The scene's events over the exported `(0, duration]` as the animation's `extras`:
/// `{"kinema_events": [{"time": 1.5, "node": 3, "object": "car", "event": "lap"}, ...]}` in
/// playback order (what `kinema sample --events` lists for the same span; `finished` when a
/// Once playback ends). glTF has no event type; `extras` is where the specification puts
/// application data, and players that do not know it ignore it. `None` without events.
fn events_extras(scene: &Scene, nodes: &[u32], duration: f64) -> gj::extras::Extras {
    let mut crossed = Vec::new();
    scene.events_between(0.0, duration, &mut crossed);
    if crossed.is_empty() {
        return None;
    }
    let list: Vec<serde_json::Value> = crossed
        .iter()
        .map(|e| {
            serde_json::json!({
                "time": e.crossing.wall,
                "node": nodes[e.object],
                "object": scene.objects[e.object].name,
                "event": scene.event_name(e),
            })
        })
        .collect();
    let text = serde_json::json!({ "kinema_events": list }).to_string();
    serde_json::value::RawValue::from_string(text).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glb_size_limit_is_checked_with_headers_and_padding() {
        // 12-byte header, two 8-byte chunk headers, chunks padded to 4.
        assert_eq!(glb_size(5, 7), 12 + 8 + 8 + 8 + 8);
        let bin = GLB_LIMIT as usize - 35; // 4294967260, a multiple of 4: with a 4-byte JSON chunk 3 bytes to spare
        assert!(check_glb_size(1, bin).is_ok());
        let e = check_glb_size(5, bin).unwrap_err().to_string();
        assert!(e.contains("beyond GLB's 4 GiB limit") && e.contains("4294967296 bytes"), "{e}");
    }
}
