//! Exporting a scene's motion as an animated glTF 2.0 file.
//!
//! Every object becomes a node named after it (with its model's meshes), the camera a node
//! with a perspective camera, and one animation holds a channel per animated property. The
//! animated node carries the object's *world* transform over wall time `[0, duration]`, so
//! any glTF player shows what `kinema sample SCENE` prints.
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
//! **Adaptive elsewhere.** Constant-speed and eased timing make `S(u(t))` a non-polynomial
//! curve; translations are then cubic Hermite keys with analytic tangents, bisected until
//! the curve between keys is within the distance tolerance at probe points. Rotations
//! (follow, banking, look-at) are `LINEAR` (slerp) keys bisected to the angular tolerance,
//! with consecutive quaternions in one hemisphere. Wraps of a loop, ping-pong turns and
//! stops are key times of every channel; a position jump (an open path restarting) is two
//! keys one `f32` step apart.
//!
//! After writing, every channel is sampled with the glTF runtime of this crate and compared
//! with the scene at probe times between keys; the report gives key counts and the largest
//! errors measured.

use glam::{DQuat, DVec3};
use kinema_curve::hermite::hermite;
use kinema_curve::rotation::{angle_between as angle, slerp};
use serde_json::{Value, json};

use crate::assets::{Assets, Bin, builtin_mesh, copy_model, pad4};
use crate::clip::{Channel, Interpolation, Property};
use crate::error::GltfError;
use kinema_anim::{LoopMode, MAX_LAPS};
use kinema_anim::{ModelSource, Scene, Shape};

/// Export settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExportOptions {
    /// Largest allowed distance between exported and true positions; `None` picks
    /// `1e-4 ×` the diagonal of the scene's key bounding box.
    pub tolerance: Option<f64>,
    /// Largest allowed rotation error, degrees.
    pub angle_deg: f64,
    /// Length of the exported animation in seconds; `None` uses [`Scene::duration`].
    pub duration: Option<f64>,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions { tolerance: None, angle_deg: 0.05, duration: None }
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
}

/// An exported document: glTF JSON plus one binary buffer.
#[derive(Clone, Debug)]
pub struct Exported {
    root: Value,
    bin: Vec<u8>,
    /// Key counts and measured errors.
    pub report: ExportReport,
}

impl Exported {
    fn json_with_buffer_uri(&self, uri: Option<String>) -> Vec<u8> {
        let mut root = self.root.clone();
        let mut buffer = json!({ "byteLength": self.bin.len() });
        if let Some(uri) = uri {
            buffer["uri"] = Value::String(uri);
        }
        root["buffers"] = json!([buffer]);
        serde_json::to_vec(&root).expect("JSON values serialize")
    }

    /// A binary `.glb` file.
    pub fn glb(&self) -> Vec<u8> {
        let mut json = self.json_with_buffer_uri(None);
        pad4(&mut json, b' ');
        let mut bin = self.bin.clone();
        pad4(&mut bin, 0);
        let total = 12 + 8 + json.len() + 8 + bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        out
    }

    /// A `.gltf` file with the buffer embedded as a base64 data URI.
    pub fn gltf_embedded(&self) -> Vec<u8> {
        use base64::Engine as _;
        let b64 = base64::engine::general_purpose::STANDARD.encode(&self.bin);
        self.json_with_buffer_uri(Some(format!("data:application/octet-stream;base64,{b64}")))
    }

    /// A `.gltf` file referring to the buffer as the side file `bin_uri`, and that file's
    /// contents.
    pub fn gltf_with_bin(&self, bin_uri: &str) -> (Vec<u8>, &[u8]) {
        let uri = percent_encoding::utf8_percent_encode(bin_uri, percent_encoding::NON_ALPHANUMERIC)
            .to_string()
            .replace("%2E", ".")
            .replace("%2D", "-")
            .replace("%5F", "_");
        (self.json_with_buffer_uri(Some(uri)), &self.bin)
    }
}

/// One key of a channel being built: time, value, in- and out-tangent (per second).
#[derive(Clone, Copy, Debug)]
struct Key<const N: usize> {
    time: f64,
    value: [f64; N],
    tan_in: [f64; N],
    tan_out: [f64; N],
}

/// Appends the keys of one smooth interval; merges with the previous key when the value is
/// continuous there, or keeps both (a jump) when it is not.
fn append<const N: usize>(keys: &mut Vec<Key<N>>, new: &[Key<N>]) {
    let mut new = new;
    if let (Some(last), Some(first)) = (keys.last_mut(), new.first())
        && last.time == first.time
    {
        let scale = last.value.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let same = last.value.iter().zip(&first.value).all(|(a, b)| (a - b).abs() <= 1e-9 * scale);
        if same {
            last.tan_out = first.tan_out;
            new = &new[1..];
        }
    }
    keys.extend_from_slice(new);
}

const PROBES: [f64; 5] = [0.125, 0.3125, 0.5, 0.6875, 0.875];
/// The bisection aims below the tolerance, since the error between probes can exceed the
/// error at them; the measured maximum is reported.
const MARGIN: f64 = 0.6;
const MAX_DEPTH: u32 = 24;

fn k3(t: f64, p: DVec3, vin: DVec3, vout: DVec3) -> Key<3> {
    Key { time: t, value: p.to_array(), tan_in: vin.to_array(), tan_out: vout.to_array() }
}

/// Adaptive cubic Hermite keys for `f(t) = (position, velocity)` on `[a, b]`: pushes the
/// keys after `a`, ending with `b`.
#[allow(clippy::too_many_arguments)]
fn bisect_hermite(
    f: &dyn Fn(f64) -> (DVec3, DVec3),
    a: f64,
    fa: (DVec3, DVec3),
    b: f64,
    fb: (DVec3, DVec3),
    tol: f64,
    depth: u32,
    out: &mut Vec<Key<3>>,
) {
    let h = b - a;
    let err = PROBES
        .iter()
        .map(|&s| (hermite(fa.0, fa.1, fb.0, fb.1, h, s) - f(a + s * h).0).length())
        .fold(0.0, f64::max);
    if err <= tol || depth >= MAX_DEPTH || h < 1e-6 {
        out.push(k3(b, fb.0, fb.1, fb.1));
        return;
    }
    let m = a + 0.5 * h;
    let fm = f(m);
    bisect_hermite(f, a, fa, m, fm, tol, depth + 1, out);
    bisect_hermite(f, m, fm, b, fb, tol, depth + 1, out);
}

fn k4(t: f64, q: DQuat) -> Key<4> {
    Key { time: t, value: q.to_array(), tan_in: [0.0; 4], tan_out: [0.0; 4] }
}

/// Adaptive slerp keys for the rotation `f` on `[a, b]`.
#[allow(clippy::too_many_arguments)]
fn bisect_slerp(
    f: &dyn Fn(f64) -> DQuat,
    a: f64,
    qa: DQuat,
    b: f64,
    qb: DQuat,
    tol: f64,
    depth: u32,
    out: &mut Vec<Key<4>>,
) {
    let h = b - a;
    // angle ≤ tol  ⇔  |q · p| ≥ cos(tol / 2): no acos per probe.
    let min_dot = PROBES.iter().map(|&s| slerp(qa, qb, s).dot(f(a + s * h)).abs()).fold(1.0, f64::min);
    if min_dot >= (0.5 * tol).cos() || depth >= MAX_DEPTH || h < 1e-6 {
        out.push(k4(b, qb));
        return;
    }
    let m = a + 0.5 * h;
    let qm = f(m);
    bisect_slerp(f, a, qa, m, qm, tol, depth + 1, out);
    bisect_slerp(f, m, qm, b, qb, tol, depth + 1, out);
}

/// The samplers and channels of the exported animation.
#[derive(Default)]
struct AnimationJson {
    samplers: Vec<Value>,
    channels: Vec<Value>,
}

impl AnimationJson {
    /// Writes one channel (input and output accessors, sampler, channel) and returns it in
    /// runtime form, for measuring.
    #[allow(clippy::too_many_arguments)]
    fn add(
        &mut self,
        bin: &mut Bin,
        node: usize,
        property: Property,
        interpolation: Interpolation,
        times: Vec<f32>,
        values: Vec<f32>,
        width: usize,
    ) -> Result<Channel, String> {
        let (ty, path) = match property {
            Property::Rotation => ("VEC4", "rotation"),
            _ => ("VEC3", "translation"),
        };
        let name = match interpolation {
            Interpolation::CubicSpline => "CUBICSPLINE",
            Interpolation::Step => "STEP",
            Interpolation::Linear => "LINEAR",
        };
        let input = bin.floats(&times, "SCALAR", 1, None, true);
        let output = bin.floats(&values, ty, width, None, false);
        self.samplers.push(json!({ "input": input, "output": output, "interpolation": name }));
        self.channels
            .push(json!({ "sampler": self.samplers.len() - 1, "target": { "node": node, "path": path } }));
        Channel::new(node, property, interpolation, times, values, width)
    }
}

/// Unit `f32` quaternions of rotation keys.
fn rotation_values(keys: &[Key<4>]) -> Vec<f32> {
    keys.iter().flat_map(|k| DQuat::from_array(k.value).as_quat().normalize().to_array()).collect()
}

/// Flips quaternion keys so consecutive ones are in one hemisphere (no `q, -q` neighbours).
fn one_hemisphere(keys: &mut [Key<4>]) {
    for k in 1..keys.len() {
        let prev = DQuat::from_array(keys[k - 1].value);
        let q = DQuat::from_array(keys[k].value);
        if prev.dot(q) < 0.0 {
            keys[k].value = (-q).to_array();
        }
    }
}

/// Sorted, deduplicated breakpoints in `[0, until]` including both ends.
fn breakpoints(mut b: Vec<f64>, until: f64) -> Vec<f64> {
    b.push(0.0);
    b.push(until);
    b.retain(|t| (0.0..=until).contains(t));
    b.sort_by(f64::total_cmp);
    b.dedup_by(|x, y| (*x - *y).abs() <= 1e-9 * until.max(1.0));
    b
}

/// Key times in `f32`, strictly increasing (a jump's second key is the next `f32`).
fn times_f32<const N: usize>(keys: &[Key<N>]) -> Vec<f32> {
    let mut out: Vec<f32> = Vec::with_capacity(keys.len());
    for k in keys {
        let mut t = k.time as f32;
        if let Some(&p) = out.last()
            && t <= p
        {
            t = p.next_up();
        }
        out.push(t);
    }
    out
}

/// The keys of object `i`: translation (exact or adaptive) and rotation (adaptive; none
/// when fixed).
struct ObjectKeys {
    tkeys: Vec<Key<3>>,
    rkeys: Vec<Key<4>>,
    exact: bool,
    fixed: Option<DQuat>,
}

fn object_keys(
    scene: &Scene,
    i: usize,
    duration: f64,
    tol: f64,
    angle_tol: f64,
) -> Result<ObjectKeys, GltfError> {
    let file = "<export>";
    let anim = &scene.animator;
    let info = &scene.objects[i];
    let track = &anim.tracks()[i];
    let path = &anim.paths()[track.path()];
    let pb = *track.playback();
    let (start, end) = (path.start(), path.end());
    let laps = (duration - pb.offset.max(0.0)) * pb.speed.abs() / (end - start);
    if laps > MAX_LAPS as f64
        && !matches!(pb.mode, LoopMode::Once)
        && pb.repeat.is_none_or(|r| r as usize > MAX_LAPS)
    {
        return Err(GltfError::invalid(
            file,
            format!("objects[{i}]"),
            format!("`{}` plays {laps:.0} laps in {duration} s; export a shorter duration", info.name),
        ));
    }
    let mut breaks = pb.breaks(start, end, duration);
    // A look-at target's own wraps are kinks of this object's rotation.
    if let Some(j) = anim.look_at_track(i).filter(|&j| j != i) {
        let t = &anim.tracks()[j];
        let p = &anim.paths()[t.path()];
        breaks.extend(t.playback().breaks(p.start(), p.end(), duration));
    }
    let breaks = breakpoints(breaks, duration);
    let exact = anim.piecewise_linear_u(i);
    let fixed = anim.fixed_rotation(i);
    let others = |w: f64| move |j: usize| anim.position(j, w);
    let mut tkeys: Vec<Key<3>> = Vec::new();
    let mut rkeys: Vec<Key<4>> = Vec::new();
    let times = path.times();
    for piece in breaks.windows(2) {
        let (wa, wb) = (piece[0], piece[1]);
        let wm = 0.5 * (wa + wb);
        let cm = pb.clip_time(wm, start, end);
        let q = 0.25 * (wb - wa);
        let raw = (pb.clip_time(wm + q, start, end) - pb.clip_time(wm - q, start, end)) / (2.0 * q);
        let v = pb.speed.abs();
        let slope = if raw.abs() < 0.5 * v { 0.0 } else { raw.signum() * v };
        let clip = |w: f64| (cm + slope * (w - wm)).clamp(start, end);
        // Sub-intervals split at key times.
        let mut cuts = vec![wa];
        if slope != 0.0 {
            let mut inner: Vec<f64> = times
                .iter()
                .map(|&t| wm + (t - cm) / slope)
                .filter(|&w| w > wa + 1e-9 * duration && w < wb - 1e-9 * duration)
                .collect();
            inner.sort_by(f64::total_cmp);
            cuts.extend(inner);
        }
        cuts.push(wb);
        for sub in cuts.windows(2) {
            let (a, b) = (sub[0], sub[1]);
            let truth = |w: f64| anim.at_clip(i, clip(w), slope, &others(w));
            // Translation.
            let mut seg: Vec<Key<3>> = Vec::new();
            if slope == 0.0 {
                let (p, _, _) = truth(a);
                seg.push(k3(a, p, DVec3::ZERO, DVec3::ZERO));
                seg.push(k3(b, p, DVec3::ZERO, DVec3::ZERO));
            } else if exact {
                // u linear on this key interval: evaluate the segment with its own du/dt
                // at both ends (one-sided at the key).
                let cmid = clip(0.5 * (a + b));
                let k = times.partition_point(|&t| t <= cmid).saturating_sub(1).min(times.len() - 2);
                let h = times[k + 1] - times[k];
                let curve = path.curve();
                let at = |w: f64| {
                    let u = k as f64 + (clip(w) - times[k]) / h;
                    (curve.position(u) + track.offset(), curve.velocity(u) * (slope / h))
                };
                let (pa, va) = at(a);
                let (pb_, vb) = at(b);
                seg.push(k3(a, pa, va, va));
                seg.push(k3(b, pb_, vb, vb));
            } else {
                let f = |w: f64| {
                    let (p, v, _) = truth(w);
                    (p, v)
                };
                let fa = f(a);
                seg.push(k3(a, fa.0, fa.1, fa.1));
                bisect_hermite(&f, a, fa, b, f(b), MARGIN * tol, 0, &mut seg);
            }
            append(&mut tkeys, &seg);
            // Rotation.
            if fixed.is_none() {
                let f = |w: f64| truth(w).2;
                let qa = f(a);
                let mut seg = vec![k4(a, qa)];
                bisect_slerp(&f, a, qa, b, f(b), MARGIN * angle_tol, 0, &mut seg);
                append(&mut rkeys, &seg);
            }
        }
    }
    one_hemisphere(&mut rkeys);

    Ok(ObjectKeys { tkeys, rkeys, exact, fixed })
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

/// The largest distance and angle (radians) between exported channels and `truth` (position
/// and rotation at a time), at probe times between keys.
fn measure(
    truth: &dyn Fn(f64) -> (DVec3, DQuat),
    tchannel: &Channel,
    rchannel: Option<&Channel>,
) -> (f64, f64) {
    let (mut max_d, mut max_a) = (0.0f64, 0.0f64);
    let mut probe = |w: f64| {
        let (pos, rot) = truth(w);
        let mut v = [0.0f32; 4];
        tchannel.sample(w, &mut v[..3]);
        max_d = max_d.max((DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64) - pos).length());
        if let Some(rc) = rchannel {
            rc.sample(w, &mut v);
            let q = DQuat::from_xyzw(v[0] as f64, v[1] as f64, v[2] as f64, v[3] as f64);
            max_a = max_a.max(angle(q, rot));
        }
    };
    for chan in std::iter::once(tchannel).chain(rchannel) {
        for w in chan.times().windows(2) {
            let (a, b) = (w[0] as f64, w[1] as f64);
            if b - a < 1e-5 {
                continue; // a jump
            }
            for s in [0.21, 0.5, 0.79] {
                probe(a + s * (b - a));
            }
        }
    }
    (max_d, max_a)
}

/// A static `.glb` of a built-in shape (one node, one mesh, one material of linear colour
/// `color`): how kinema's own `assets/models` are made.
pub fn shape_glb(shape: Shape, color: [f32; 3]) -> Vec<u8> {
    let mut bin = Bin::default();
    let mut assets = Assets::default();
    let mesh = builtin_mesh(&mut bin, &mut assets, shape, color);
    let root = json!({
        "asset": { "version": "2.0", "generator": "kinema shape_glb" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "name": shape.name(), "mesh": mesh }],
        "meshes": assets.meshes,
        "materials": assets.materials,
        "accessors": bin.accessors,
        "bufferViews": bin.views,
    });
    let report = ExportReport {
        tolerance: 0.0,
        angle_deg: 0.0,
        duration: 0.0,
        duration_reason: String::new(),
        nodes: Vec::new(),
    };
    Exported { root, bin: bin.data, report }.glb()
}

/// Builds the animated glTF document of `scene`.
pub fn export_scene(scene: &Scene, options: &ExportOptions) -> Result<Exported, GltfError> {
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
    let anim = &scene.animator;
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in anim.paths() {
        for i in 0..p.curve().segment_count() + 1 {
            let x = p.curve().position(i as f64);
            lo = lo.min(x);
            hi = hi.max(x);
        }
    }
    let extent = if lo.is_finite() { (hi - lo).length().max(1e-6) } else { 1.0 };
    let tol = options.tolerance.unwrap_or(1e-4 * extent);
    if !(tol.is_finite() && tol > 0.0) {
        return Err(GltfError::invalid(file, "tolerance", format!("must be positive, got {tol}")));
    }
    let angle_tol = options.angle_deg.to_radians();
    if !(angle_tol.is_finite() && angle_tol > 0.0) {
        return Err(GltfError::invalid(
            file,
            "angle",
            format!("must be positive, got {}", options.angle_deg),
        ));
    }

    let mut bin = Bin::default();
    let mut assets = Assets::default();
    let mut nodes: Vec<Value> = Vec::new();
    let mut scene_roots = Vec::new();
    let mut animation = AnimationJson::default();
    let mut reports = Vec::new();

    let all_keys = par_map(scene.objects.len(), &|i| object_keys(scene, i, duration, tol, angle_tol));
    let mut built = Vec::with_capacity(all_keys.len());
    for (i, (info, keys)) in scene.objects.iter().zip(all_keys).enumerate() {
        let ObjectKeys { tkeys, rkeys, exact, fixed } = keys?;
        // The object's node and its model.
        let scale = anim.tracks()[i].scale();
        let rest = fixed.unwrap_or(DQuat::IDENTITY);
        let me = nodes.len();
        nodes.push(json!({
            "name": info.name,
            "translation": DVec3::from_array(tkeys[0].value).as_vec3().to_array(),
            "rotation": rest.as_quat().normalize().to_array(),
            "scale": scale.as_vec3().to_array(),
        }));
        scene_roots.push(me);
        match &info.model {
            ModelSource::Builtin(shape) => {
                let m = builtin_mesh(&mut bin, &mut assets, *shape, info.color_or_default(i).to_array());
                nodes[me]["mesh"] = json!(m);
            }
            ModelSource::File(rel) => {
                let model = copy_model(&mut bin, &mut assets, &scene.base_dir.join(rel))?;
                let base = nodes.len();
                for (v, _) in &model.nodes {
                    nodes.push(v.clone());
                }
                for (k, (_, kids)) in model.nodes.iter().enumerate() {
                    if !kids.is_empty() {
                        nodes[base + k]["children"] =
                            json!(kids.iter().map(|c| base + c).collect::<Vec<_>>());
                    }
                }
                nodes[me]["children"] = json!(model.roots.iter().map(|r| base + r).collect::<Vec<_>>());
            }
        }

        // Samplers.
        let mut tvals = Vec::with_capacity(tkeys.len() * 9);
        for k in &tkeys {
            for part in [k.tan_in, k.value, k.tan_out] {
                tvals.extend(part.iter().map(|&x| x as f32));
            }
        }
        let at = format!("objects[{i}]");
        let tchannel = animation
            .add(&mut bin, me, Property::Translation, Interpolation::CubicSpline, times_f32(&tkeys), tvals, 3)
            .map_err(|e| GltfError::invalid(file, &at, format!("translation keys: {e}")))?;
        let rchannel = match fixed {
            Some(_) => None,
            None => Some(
                animation
                    .add(
                        &mut bin,
                        me,
                        Property::Rotation,
                        Interpolation::Linear,
                        times_f32(&rkeys),
                        rotation_values(&rkeys),
                        4,
                    )
                    .map_err(|e| GltfError::invalid(file, &at, format!("rotation keys: {e}")))?,
            ),
        };
        built.push((tchannel, rchannel, tkeys.len(), rkeys.len(), exact));
    }
    let errors = par_map(built.len(), &|i| {
        let truth = |w: f64| {
            let p = scene.animator.pose_at(i, w);
            (p.translation, p.rotation)
        };
        measure(&truth, &built[i].0, built[i].1.as_ref())
    });
    for (i, ((_, _, tk, rk, exact), (max_d, max_a))) in built.iter().zip(errors).enumerate() {
        reports.push(NodeReport {
            name: scene.objects[i].name.clone(),
            translation_keys: *tk,
            exact: *exact,
            rotation_keys: *rk,
            max_distance: max_d,
            max_angle_deg: max_a.to_degrees(),
        });
    }

    // The camera: a node looking down its -Z at the target, sampled adaptively.
    let cam = |w: f64| {
        let c = scene.camera(w);
        let fwd = (c.target - c.eye).normalize_or(DVec3::NEG_Z);
        let up = if fwd.cross(DVec3::Y).length_squared() < 1e-12 { DVec3::Z } else { DVec3::Y };
        let right = fwd.cross(up).normalize();
        let up = right.cross(fwd);
        (c.eye, DQuat::from_mat3(&glam::DMat3::from_cols(right, up, -fwd)).normalize())
    };
    let fov = scene.camera(0.0).fov_deg;
    let breaks = breakpoints(scene.camera_breaks(duration), duration);
    let mut ckeys: Vec<Key<3>> = Vec::new();
    let mut crkeys: Vec<Key<4>> = Vec::new();
    let ctol = tol;
    for piece in breaks.windows(2) {
        let (a, b) = (piece[0], piece[1]);
        // Positions as LINEAR keys: Hermite with zero-length tangents is not linear, so use
        // the slerp bisection's structure on positions via a straight-line check.
        let f = |w: f64| cam(w).0;
        let mut seg = vec![k3(a, f(a), DVec3::ZERO, DVec3::ZERO)];
        bisect_linear(&f, a, f(a), b, f(b), MARGIN * ctol, 0, &mut seg);
        append(&mut ckeys, &seg);
        let g = |w: f64| cam(w).1;
        let mut rseg = vec![k4(a, g(a))];
        bisect_slerp(&g, a, g(a), b, g(b), MARGIN * angle_tol, 0, &mut rseg);
        append(&mut crkeys, &rseg);
    }
    one_hemisphere(&mut crkeys);
    let cam_node = nodes.len();
    let (eye0, rot0) = cam(0.0);
    nodes.push(json!({
        "name": "camera", "camera": 0,
        "translation": eye0.as_vec3().to_array(), "rotation": rot0.as_quat().normalize().to_array(),
    }));
    scene_roots.push(cam_node);
    let camera_animated = ckeys.len() > 2 || crkeys.len() > 2 || {
        let (e1, r1) = cam(duration);
        (e1 - eye0).length() > 1e-12 || angle(r1, rot0) > 1e-12
    };
    let (mut cmax_d, mut cmax_a) = (0.0f64, 0.0f64);
    if camera_animated {
        let vals: Vec<f32> = ckeys.iter().flat_map(|k| k.value.map(|x| x as f32)).collect();
        let tc = animation
            .add(&mut bin, cam_node, Property::Translation, Interpolation::Linear, times_f32(&ckeys), vals, 3)
            .map_err(|e| GltfError::invalid(file, "camera", e))?;
        let rc = animation
            .add(
                &mut bin,
                cam_node,
                Property::Rotation,
                Interpolation::Linear,
                times_f32(&crkeys),
                rotation_values(&crkeys),
                4,
            )
            .map_err(|e| GltfError::invalid(file, "camera", e))?;
        (cmax_d, cmax_a) = measure(&cam, &tc, Some(&rc));
    }
    reports.push(NodeReport {
        name: "camera".into(),
        translation_keys: if camera_animated { ckeys.len() } else { 0 },
        exact: false,
        rotation_keys: if camera_animated { crkeys.len() } else { 0 },
        max_distance: cmax_d,
        max_angle_deg: cmax_a.to_degrees(),
    });

    let mut root = json!({
        "asset": { "version": "2.0", "generator": concat!("kinema ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "name": "kinema scene", "nodes": scene_roots }],
        "nodes": nodes,
        "cameras": [{
            "type": "perspective",
            "perspective": { "yfov": fov.to_radians(), "znear": 0.05, "aspectRatio": 16.0 / 9.0 }
        }],
        "animations": [{ "name": "kinema", "channels": animation.channels, "samplers": animation.samplers }],
        "accessors": bin.accessors,
        "bufferViews": bin.views,
    });
    for (key, list) in [
        ("meshes", assets.meshes),
        ("materials", assets.materials),
        ("textures", assets.textures),
        ("images", assets.images),
        ("samplers", assets.samplers),
    ] {
        if !list.is_empty() {
            root[key] = Value::Array(list);
        }
    }
    let exported = Exported {
        root,
        bin: bin.data,
        report: ExportReport {
            tolerance: tol,
            angle_deg: options.angle_deg,
            duration,
            duration_reason,
            nodes: reports,
        },
    };
    // Check the document with gltf-json's own types and validation before anyone writes it.
    let glb = exported.glb();
    crate::load::parse_gltf(&glb, file, std::path::Path::new(""))?;
    Ok(exported)
}

/// Adaptive linear keys for positions `f` on `[a, b]`.
#[allow(clippy::too_many_arguments)]
fn bisect_linear(
    f: &dyn Fn(f64) -> DVec3,
    a: f64,
    pa: DVec3,
    b: f64,
    pb: DVec3,
    tol: f64,
    depth: u32,
    out: &mut Vec<Key<3>>,
) {
    let h = b - a;
    let err = PROBES.iter().map(|&s| (pa.lerp(pb, s) - f(a + s * h)).length()).fold(0.0, f64::max);
    if err <= tol || depth >= MAX_DEPTH || h < 1e-6 {
        out.push(k3(b, pb, DVec3::ZERO, DVec3::ZERO));
        return;
    }
    let m = a + 0.5 * h;
    let pm = f(m);
    bisect_linear(f, a, pa, m, pm, tol, depth + 1, out);
    bisect_linear(f, m, pm, b, pb, tol, depth + 1, out);
}
