//! The runtime form of a clip for sampling many characters: its `LINEAR` translation,
//! rotation and scale channels as flat `f32` tracks of typed keys (ozz-animation keeps
//! compiled tracks apart from the offline data the same way), sampled in single precision with
//! the polynomial slerp ([`slerp_poly_f32`], within 2e-6 rad of the specification's slerp).
//! Every other channel (`STEP`, `CUBICSPLINE`, morph weights) keeps the general sampler.
//!
//! The interpolation parameter `s = (t - t_k) / (t_{k+1} - t_k)` is computed in `f64` from
//! the clip time, so long clips lose nothing to `f32` time; only the blend is `f32`.

use glam::{Quat, Vec3};
use kinema_curve::rotation::{slerp_poly_f32, slerp_poly_f32x4};

use crate::clip::{Channel, Clip, Interpolation, NodePose, Property};

/// One `LINEAR` channel's keys, typed.
#[derive(Clone, Debug, PartialEq)]
struct Track<T> {
    /// The channel's index in its clip (the character's cursor for it).
    channel: u32,
    /// The node it animates.
    node: u32,
    times: Box<[f32]>,
    values: Box<[T]>,
}

/// A clip compiled for sampling: typed `LINEAR` tracks, and the indices of the channels the
/// general sampler handles.
#[derive(Clone, Debug, PartialEq)]
pub struct ClipSampler {
    translations: Vec<Track<Vec3>>,
    scales: Vec<Track<Vec3>>,
    rotations: Vec<Track<Quat>>,
    general: Vec<u32>,
}

impl ClipSampler {
    /// Compiles `clip`.
    #[must_use]
    pub fn new(clip: &Clip) -> ClipSampler {
        let mut out = ClipSampler {
            translations: Vec::new(),
            scales: Vec::new(),
            rotations: Vec::new(),
            general: Vec::new(),
        };
        for (i, ch) in clip.channels.iter().enumerate() {
            let (channel, node) = (i as u32, ch.node as u32);
            let times: Box<[f32]> = ch.times().into();
            let vec3s =
                |c: &Channel| -> Box<[Vec3]> { c.values().chunks_exact(3).map(Vec3::from_slice).collect() };
            match (ch.interpolation, ch.property) {
                (Interpolation::Linear, Property::Translation) => {
                    out.translations.push(Track { channel, node, times, values: vec3s(ch) });
                }
                (Interpolation::Linear, Property::Scale) => {
                    out.scales.push(Track { channel, node, times, values: vec3s(ch) });
                }
                (Interpolation::Linear, Property::Rotation) => {
                    let values = ch.values().chunks_exact(4).map(Quat::from_slice).collect();
                    out.rotations.push(Track { channel, node, times, values });
                }
                _ => out.general.push(channel),
            }
        }
        out
    }

    /// Samples every channel of `clip` (the clip this sampler was compiled from) at clip time
    /// `t` into `local`, each from its cursor in `cursors` (one per channel).
    pub fn sample(&self, clip: &Clip, t: f64, cursors: &mut [u32], local: &mut [NodePose]) {
        for tr in &self.translations {
            local[tr.node as usize].translation = lerp_track(tr, t, &mut cursors[tr.channel as usize]);
        }
        for tr in &self.scales {
            local[tr.node as usize].scale = lerp_track(tr, t, &mut cursors[tr.channel as usize]);
        }
        // Rotations four at a time (one slerp per lane); a clamped key is a slerp from the
        // key to itself.
        let mut groups = self.rotations.chunks_exact(4);
        for group in &mut groups {
            let (mut a, mut b, mut s) = ([Quat::IDENTITY; 4], [Quat::IDENTITY; 4], [0.0f32; 4]);
            for (l, tr) in group.iter().enumerate() {
                (a[l], b[l], s[l]) = match locate(&tr.times, t, &mut cursors[tr.channel as usize]) {
                    Key::At(k) => (tr.values[k], tr.values[k], 0.0),
                    Key::Between(k, f) => (tr.values[k], tr.values[k + 1], f),
                };
            }
            let q = slerp_poly_f32x4(a, b, s);
            for (tr, q) in group.iter().zip(q) {
                local[tr.node as usize].rotation = q;
            }
        }
        for tr in groups.remainder() {
            let cursor = &mut cursors[tr.channel as usize];
            local[tr.node as usize].rotation = match locate(&tr.times, t, cursor) {
                Key::At(k) => tr.values[k],
                Key::Between(k, s) => slerp_poly_f32(tr.values[k], tr.values[k + 1], s),
            };
        }
        for &c in &self.general {
            let ch = &clip.channels[c as usize];
            local[ch.node].apply_from(ch, t, &mut cursors[c as usize]);
        }
    }
}

/// Where a time falls among a track's keys.
enum Key {
    /// On (or clamped to) key `k`.
    At(usize),
    /// Between keys `k` and `k + 1`, at fraction `s`.
    Between(usize, f32),
}

/// The key interval of `t`, checked first at `cursor` and the next interval (forward
/// playback), else found by binary search; `cursor` is updated.
#[inline]
fn locate(times: &[f32], t: f64, cursor: &mut u32) -> Key {
    let last = times.len() - 1;
    if last == 0 || t.is_nan() || t <= times[0] as f64 {
        *cursor = 0;
        return Key::At(0);
    }
    if t >= times[last] as f64 {
        *cursor = last as u32;
        return Key::At(last);
    }
    let inside = |k: usize| k < last && times[k] as f64 <= t && t < times[k + 1] as f64;
    let mut k = (*cursor as usize).min(last - 1);
    if !inside(k) {
        k += 1;
        if !inside(k) {
            k = times.partition_point(|&x| x as f64 <= t) - 1;
        }
    }
    *cursor = k as u32;
    let (t0, t1) = (times[k] as f64, times[k + 1] as f64);
    Key::Between(k, ((t - t0) / (t1 - t0)) as f32)
}

#[inline]
fn lerp_track(tr: &Track<Vec3>, t: f64, cursor: &mut u32) -> Vec3 {
    match locate(&tr.times, t, cursor) {
        Key::At(k) => tr.values[k],
        Key::Between(k, s) => tr.values[k].lerp(tr.values[k + 1], s),
    }
}
