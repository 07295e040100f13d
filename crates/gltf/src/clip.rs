//! glTF animations in a compact runtime form, sampled exactly as the glTF 2.0 specification
//! (§3.11 and Appendix C) defines.
//!
//! With keys `t_0 < … < t_{n-1}`, `k` the key with `t_k ≤ t < t_{k+1}`, `t_d = t_{k+1} - t_k`
//! and `s = (t - t_k) / t_d`:
//!
//! - `STEP`: `v_k`;
//! - `LINEAR`: `(1 - s) v_k + s v_{k+1}`; for rotations the spherical linear interpolation on
//!   the shortest arc: with `d = q_k · q_{k+1}`, `a = acos |d|`,
//!   `q = sin(a(1-s))/sin(a) q_k + sign(d) sin(a s)/sin(a) q_{k+1}`;
//! - `CUBICSPLINE`: each key stores in-tangent `a_k`, value `v_k`, out-tangent `b_k`, and
//!   `p(s) = (2s³-3s²+1) v_k + t_d (s³-2s²+s) b_k + (-2s³+3s²) v_{k+1} + t_d (s³-s²) a_{k+1}`;
//!   rotations are normalized afterwards.
//!
//! Times before the first key give the first value, after the last key the last value. The
//! interpolation runs in `f64` on the file's `f32` data; the rotation slerp is evaluated by
//! Eberly's polynomial form, within 1e-6 rad of the formula above.

use glam::{DQuat, Quat, Vec3};
use kinema_curve::hermite::hermite_basis;
use kinema_curve::rotation;

use crate::error::GltfError;
use crate::load::GltfFile;

/// What a channel animates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Property {
    /// Node translation (3 values a key).
    Translation,
    /// Node rotation, a unit quaternion `x, y, z, w` (4 values a key).
    Rotation,
    /// Node scale (3 values a key).
    Scale,
    /// Morph target weights (one value per target a key).
    Weights,
}

/// How a sampler interpolates between keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Interpolation {
    /// Hold each key's value until the next key.
    Step,
    /// Linear (spherical linear for rotations).
    Linear,
    /// Cubic Hermite with stored tangents.
    CubicSpline,
}

/// One animated property of one node: key times and values.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    node: usize,
    property: Property,
    /// How `values` are laid out depends on it (three values a key for cubic splines).
    interpolation: Interpolation,
    times: Vec<f32>,
    /// Flat values: `width` floats a key, or `3 · width` (in-tangent, value, out-tangent)
    /// for cubic splines.
    values: Vec<f32>,
    width: usize,
}

impl Channel {
    /// A channel from key times and flat values. Fails (with a message) unless the times are
    /// finite and strictly increasing and the values are finite and of the right count.
    pub fn new(
        node: usize,
        property: Property,
        interpolation: Interpolation,
        times: Vec<f32>,
        values: Vec<f32>,
        width: usize,
    ) -> Result<Self, String> {
        if times.is_empty() {
            return Err("sampler has no keys".into());
        }
        if let Some(i) = times.iter().position(|t| !t.is_finite()) {
            return Err(format!("key time {i} is not finite"));
        }
        if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
            return Err(format!(
                "key times must increase: time {} is {} after {}",
                i + 1,
                times[i + 1],
                times[i]
            ));
        }
        let per_key = if interpolation == Interpolation::CubicSpline { 3 * width } else { width };
        if width == 0 || values.len() != times.len() * per_key {
            return Err(format!(
                "sampler output has {} values for {} keys; expected {} ({} per key)",
                values.len(),
                times.len(),
                times.len() * per_key,
                per_key
            ));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(format!("output value {i} is not finite"));
        }
        Ok(Channel { node, property, interpolation, times, values, width })
    }

    /// The target node's index.
    pub fn node(&self) -> usize {
        self.node
    }

    /// The animated property.
    pub fn property(&self) -> Property {
        self.property
    }

    /// The interpolation (which fixes the layout of [`Channel::values`]).
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// Key times.
    pub fn times(&self) -> &[f32] {
        &self.times
    }

    /// The flat output values: `width` a key, three times that (in-tangent, value,
    /// out-tangent) for `CUBICSPLINE`.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// Floats per value (3 for translation/scale, 4 for rotation, targets for weights).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Key `k`'s value (the middle element of a cubic-spline key).
    pub fn value(&self, k: usize) -> &[f32] {
        let w = self.width;
        match self.interpolation {
            Interpolation::CubicSpline => &self.values[(3 * k + 1) * w..(3 * k + 2) * w],
            _ => &self.values[k * w..(k + 1) * w],
        }
    }

    fn tangent_in(&self, k: usize) -> &[f32] {
        let w = self.width;
        &self.values[3 * k * w..(3 * k + 1) * w]
    }

    fn tangent_out(&self, k: usize) -> &[f32] {
        let w = self.width;
        &self.values[(3 * k + 2) * w..(3 * k + 3) * w]
    }

    /// The channel's value at time `t` into `out` (`out.len() == width`).
    pub fn sample(&self, t: f64, out: &mut [f32]) {
        self.sample_from(t, &mut 0, out);
    }

    /// [`Self::sample`] with a key cursor for playback that moves forward a little each call
    /// (the key interval of the previous call is checked first, then the next one; anything
    /// else is a binary search). `cursor` is the key index found, kept by the caller per
    /// channel; the value is the same as `sample`'s.
    #[inline]
    pub fn sample_from(&self, t: f64, cursor: &mut u32, out: &mut [f32]) {
        let n = self.times.len();
        let last = n - 1;
        if n == 1 || t.is_nan() || t <= self.times[0] as f64 {
            *cursor = 0;
            out.copy_from_slice(self.value(0));
            return;
        }
        if t >= self.times[last] as f64 {
            *cursor = last as u32;
            out.copy_from_slice(self.value(last));
            return;
        }
        let times = &self.times;
        let mut k = (*cursor as usize).min(last - 1);
        if !(times[k] as f64 <= t && t < times[k + 1] as f64) {
            k += 1;
            if !(k < last && times[k] as f64 <= t && t < times[k + 1] as f64) {
                k = times.partition_point(|&x| x as f64 <= t) - 1;
            }
        }
        *cursor = k as u32;
        self.interpolate(k, t, out);
    }

    /// Interpolates between keys `k` and `k + 1` (`t_k <= t < t_{k+1}`).
    #[inline]
    fn interpolate(&self, k: usize, t: f64, out: &mut [f32]) {
        let (t0, t1) = (self.times[k] as f64, self.times[k + 1] as f64);
        let td = t1 - t0;
        let s = (t - t0) / td;
        match self.interpolation {
            Interpolation::Step => out.copy_from_slice(self.value(k)),
            Interpolation::Linear if self.property == Property::Rotation => {
                let q = slerp(self.value(k), self.value(k + 1), s);
                for (o, q) in out.iter_mut().zip(q) {
                    *o = q as f32;
                }
            }
            Interpolation::Linear => {
                for ((o, a), b) in out.iter_mut().zip(self.value(k)).zip(self.value(k + 1)) {
                    *o = ((1.0 - s) * *a as f64 + s * *b as f64) as f32;
                }
            }
            Interpolation::CubicSpline => {
                let [h00, h10, h01, h11] = hermite_basis(s);
                let (h10, h11) = (h10 * td, h11 * td);
                let (v0, b0, v1, a1) =
                    (self.value(k), self.tangent_out(k), self.value(k + 1), self.tangent_in(k + 1));
                let mut acc = [0.0f64; 4];
                let mut norm = 0.0;
                for j in 0..self.width {
                    let p = h00 * v0[j] as f64 + h10 * b0[j] as f64 + h01 * v1[j] as f64 + h11 * a1[j] as f64;
                    if self.property == Property::Rotation {
                        acc[j] = p;
                        norm += p * p;
                    } else {
                        out[j] = p as f32;
                    }
                }
                if self.property == Property::Rotation {
                    let inv = if norm > 0.0 { norm.sqrt().recip() } else { 0.0 };
                    for j in 0..4 {
                        out[j] = (acc[j] * inv) as f32;
                    }
                    if norm == 0.0 {
                        out.copy_from_slice(v0);
                    }
                }
            }
        }
    }
}

/// Appendix C's slerp of two `f32` keys, in `f64`, by the polynomial form (within 1e-6 rad of
/// the trigonometric one, without its acos and sines: the hot path of character sampling).
#[inline]
fn slerp(a: &[f32], b: &[f32], s: f64) -> [f64; 4] {
    let q = |v: &[f32]| DQuat::from_xyzw(v[0] as f64, v[1] as f64, v[2] as f64, v[3] as f64);
    rotation::slerp_poly(q(a), q(b), s).to_array()
}

/// A node's local transform and morph weights.
#[derive(Clone, Debug, PartialEq)]
pub struct NodePose {
    /// Translation.
    pub translation: Vec3,
    /// Rotation (unit quaternion).
    pub rotation: Quat,
    /// Scale.
    pub scale: Vec3,
    /// Morph target weights (empty when the node has no morph targets).
    pub weights: Vec<f32>,
}

impl Default for NodePose {
    fn default() -> Self {
        NodePose { translation: Vec3::ZERO, rotation: Quat::IDENTITY, scale: Vec3::ONE, weights: Vec::new() }
    }
}

impl NodePose {
    fn apply(&mut self, channel: &Channel, t: f64) {
        self.apply_from(channel, t, &mut 0);
    }

    /// Sets the property `channel` animates to its value at `t`, searching from `cursor`.
    #[inline]
    pub(crate) fn apply_from(&mut self, channel: &Channel, t: f64, cursor: &mut u32) {
        let mut v = [0.0f32; 4];
        match channel.property {
            Property::Translation => {
                channel.sample_from(t, cursor, &mut v[..3]);
                self.translation = Vec3::new(v[0], v[1], v[2]);
            }
            Property::Scale => {
                channel.sample_from(t, cursor, &mut v[..3]);
                self.scale = Vec3::new(v[0], v[1], v[2]);
            }
            Property::Rotation => {
                channel.sample_from(t, cursor, &mut v);
                self.rotation = Quat::from_array(v);
            }
            Property::Weights => {
                self.weights.resize(channel.width, 0.0);
                channel.sample_from(t, cursor, &mut self.weights);
            }
        }
    }
}

/// One glTF animation: channels sharing a timeline.
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    /// The animation's name (`animation<INDEX>` when it has none).
    pub name: String,
    channels: Vec<Channel>,
    start: f32,
    end: f32,
}

impl Clip {
    /// The channels.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// First key time over all channels.
    pub fn start(&self) -> f32 {
        self.start
    }

    /// Last key time over all channels.
    pub fn end(&self) -> f32 {
        self.end
    }

    /// A clip from channels (at least one).
    pub fn new(name: String, channels: Vec<Channel>) -> Self {
        let start = channels.iter().map(|c| c.times[0]).fold(f32::INFINITY, f32::min);
        let end = channels.iter().map(|c| *c.times.last().unwrap()).fold(f32::NEG_INFINITY, f32::max);
        let (start, end) = if channels.is_empty() { (0.0, 0.0) } else { (start, end) };
        Clip { name, channels, start, end }
    }

    /// Writes every channel's value at time `t` into `poses` (indexed by node). Nodes the
    /// clip does not animate keep their pose.
    pub fn sample_into(&self, t: f64, poses: &mut [NodePose]) {
        for c in &self.channels {
            poses[c.node].apply(c, t);
        }
    }
}

/// Every animation of a glTF file plus the nodes' rest poses.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimationSet {
    /// Node names (`node<INDEX>` when unnamed), indexed like the file's nodes.
    pub node_names: Vec<String>,
    /// Rest poses (the node's TRS and default weights), indexed like the file's nodes.
    pub rest: Vec<NodePose>,
    /// The animations, in file order.
    pub clips: Vec<Clip>,
}

impl AnimationSet {
    /// Reads every animation of a loaded file, checking sampler data types and lengths.
    pub fn from_gltf(g: &GltfFile) -> Result<Self, GltfError> {
        use ::gltf::accessor::{DataType, Dimensions};
        let file = g.file();
        let mut node_names = Vec::new();
        let mut rest = Vec::new();
        for node in g.document().nodes() {
            node_names.push(node.name().map_or_else(|| format!("node{}", node.index()), str::to_string));
            let (t, r, s) = node.transform().decomposed();
            let weights = node
                .weights()
                .or_else(|| node.mesh().and_then(|m| m.weights()))
                .map(<[f32]>::to_vec)
                .or_else(|| {
                    let m = node.mesh()?;
                    let targets = m.primitives().map(|p| p.morph_targets().len()).max().unwrap_or(0);
                    (targets > 0).then(|| vec![0.0; targets])
                })
                .unwrap_or_default();
            rest.push(NodePose {
                translation: Vec3::from(t),
                rotation: Quat::from_array(r).normalize(),
                scale: Vec3::from(s),
                weights,
            });
        }
        let mut clips = Vec::new();
        for anim in g.document().animations() {
            let mut channels = Vec::new();
            for ch in anim.channels() {
                let at = format!("animations[{}].channels[{}]", anim.index(), ch.index());
                let sampler = ch.sampler();
                let err = |m: String| GltfError::invalid(file, &at, m);
                let input = sampler.input();
                if input.data_type() != DataType::F32 || input.dimensions() != Dimensions::Scalar {
                    return Err(err(format!(
                        "sampler input accessors[{}] must be float scalars, is {:?} {:?}",
                        input.index(),
                        input.data_type(),
                        input.dimensions()
                    )));
                }
                let output = sampler.output();
                let target = ch.target();
                let property = match target.property() {
                    ::gltf::animation::Property::Translation => Property::Translation,
                    ::gltf::animation::Property::Rotation => Property::Rotation,
                    ::gltf::animation::Property::Scale => Property::Scale,
                    ::gltf::animation::Property::MorphTargetWeights => Property::Weights,
                };
                let float_ok =
                    |dims: Dimensions| output.dimensions() == dims && output.data_type() == DataType::F32;
                let norm_ok = |dims: Dimensions| {
                    output.dimensions() == dims
                        && (output.data_type() == DataType::F32
                            || (output.normalized() && output.data_type() != DataType::U32))
                };
                let type_ok = match property {
                    Property::Translation | Property::Scale => float_ok(Dimensions::Vec3),
                    Property::Rotation => norm_ok(Dimensions::Vec4),
                    Property::Weights => norm_ok(Dimensions::Scalar),
                };
                if !type_ok {
                    return Err(err(format!(
                        "sampler output accessors[{}] has type {:?} {:?}{}, which does not fit the `{:?}` target",
                        output.index(),
                        output.data_type(),
                        output.dimensions(),
                        if output.normalized() { " (normalized)" } else { "" },
                        property
                    )));
                }
                let times = g.read_floats(&input);
                let values = g.read_floats(&output);
                let interpolation = match sampler.interpolation() {
                    ::gltf::animation::Interpolation::Step => Interpolation::Step,
                    ::gltf::animation::Interpolation::Linear => Interpolation::Linear,
                    ::gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
                };
                let node = target.node().index();
                let width = match property {
                    Property::Translation | Property::Scale => 3,
                    Property::Rotation => 4,
                    Property::Weights => {
                        let per = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
                        let w = values.len() / (times.len() * per).max(1);
                        let want = rest[node].weights.len();
                        if want > 0 && w != want {
                            return Err(err(format!(
                                "weights output has {w} values a key but nodes[{node}] has {want} morph targets"
                            )));
                        }
                        w
                    }
                };
                let channel =
                    Channel::new(node, property, interpolation, times, values, width).map_err(err)?;
                channels.push(channel);
            }
            let name = anim.name().map_or_else(|| format!("animation{}", anim.index()), str::to_string);
            clips.push(Clip::new(name, channels));
        }
        Ok(AnimationSet { node_names, rest, clips })
    }

    /// The clip named `key`, or with index `key`.
    pub fn find(&self, key: &str) -> Option<usize> {
        self.clips
            .iter()
            .position(|c| c.name == key)
            .or_else(|| key.parse().ok().filter(|&i| i < self.clips.len()))
    }

    /// Nodes animated by any of `clips`, in node order.
    pub fn animated_nodes(&self, clips: &[usize]) -> Vec<usize> {
        let mut used = vec![false; self.rest.len()];
        for &c in clips {
            for ch in &self.clips[c].channels {
                used[ch.node] = true;
            }
        }
        (0..used.len()).filter(|&i| used[i]).collect()
    }

    /// Node-local poses at time `t` with `clips` applied in order (a later clip overrides an
    /// earlier one on the same target), into `poses` (one per node; reset to rest first).
    pub fn sample_into(&self, clips: &[usize], t: f64, poses: &mut [NodePose]) {
        for (p, r) in poses.iter_mut().zip(&self.rest) {
            p.clone_from(r);
        }
        for &c in clips {
            self.clips[c].sample_into(t, poses);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ch(interp: Interpolation, prop: Property, times: &[f32], values: &[f32], width: usize) -> Channel {
        Channel::new(0, prop, interp, times.to_vec(), values.to_vec(), width).unwrap()
    }

    #[test]
    fn step_linear_and_clamping() {
        let c =
            ch(Interpolation::Linear, Property::Translation, &[1.0, 3.0], &[0.0, 0.0, 0.0, 2.0, 4.0, 6.0], 3);
        let mut o = [0.0; 3];
        c.sample(2.0, &mut o);
        assert_eq!(o, [1.0, 2.0, 3.0]);
        c.sample(-5.0, &mut o);
        assert_eq!(o, [0.0; 3]);
        c.sample(9.0, &mut o);
        assert_eq!(o, [2.0, 4.0, 6.0]);
        let s =
            ch(Interpolation::Step, Property::Translation, &[1.0, 3.0], &[0.0, 0.0, 0.0, 2.0, 4.0, 6.0], 3);
        s.sample(2.999, &mut o);
        assert_eq!(o, [0.0; 3]);
        s.sample(3.0, &mut o);
        assert_eq!(o, [2.0, 4.0, 6.0]);
    }

    #[test]
    fn slerp_takes_the_shortest_arc() {
        // q and a rotation of 90° about Z written with a negative w: the short way is 90°.
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let c = ch(
            Interpolation::Linear,
            Property::Rotation,
            &[0.0, 1.0],
            &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -h, -h],
            4,
        );
        let mut o = [0.0; 4];
        c.sample(0.5, &mut o);
        let q = Quat::from_array(o);
        let want = Quat::from_rotation_z(std::f32::consts::FRAC_PI_4);
        assert!(q.dot(want).abs() > 1.0 - 1e-6, "{q:?}");
    }

    #[test]
    fn cubic_spline_follows_appendix_c() {
        // One component: v0 = 1, b0 = 2, v1 = 3, a1 = -1 over t in [2, 4] (t_d = 2).
        let c = ch(
            Interpolation::CubicSpline,
            Property::Weights,
            &[2.0, 4.0],
            &[9.0, 1.0, 2.0, -1.0, 3.0, 9.0],
            1,
        );
        for s in [0.0, 0.25, 0.5, 0.9, 1.0] {
            let t = 2.0 + 2.0 * s;
            let want = (2.0 * s * s * s - 3.0 * s * s + 1.0) * 1.0
                + 2.0 * (s * s * s - 2.0 * s * s + s) * 2.0
                + (-2.0 * s * s * s + 3.0 * s * s) * 3.0
                - 2.0 * (s * s * s - s * s);
            let mut o = [0.0];
            c.sample(t, &mut o);
            assert!((o[0] as f64 - want).abs() < 1e-6, "s = {s}: {} vs {want}", o[0]);
        }
    }

    #[test]
    fn bad_channels_are_refused() {
        let e = Channel::new(0, Property::Scale, Interpolation::Linear, vec![0.0, 0.0], vec![0.0; 6], 3);
        assert!(e.unwrap_err().contains("increase"));
        let e = Channel::new(0, Property::Scale, Interpolation::CubicSpline, vec![0.0, 1.0], vec![0.0; 6], 3);
        assert!(e.unwrap_err().contains("expected 18"));
        let e = Channel::new(0, Property::Scale, Interpolation::Linear, vec![0.0, f32::NAN], vec![0.0; 6], 3);
        assert!(e.unwrap_err().contains("not finite"));
    }
}
