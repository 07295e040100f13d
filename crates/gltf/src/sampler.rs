//! The runtime form of a clip for sampling many characters: its `LINEAR` translation,
//! rotation and scale channels as flat `f32` tracks of typed keys (ozz-animation keeps
//! compiled tracks apart from the offline data the same way), sampled in single precision.
//! Rotation tracks sharing key times are stored four to a group, key by key in SIMD lanes,
//! each key interval's slerp arc prepared ([`SlerpArc`]): sampling four rotations is one fixed
//! polynomial per lane ([`slerp_arcs_f32x4`], within 5e-7 rad of the specification's slerp),
//! with no search, square root or branch per track.
//! Every other channel (`STEP`, `CUBICSPLINE`, morph weights) keeps the general sampler.
//!
//! The interpolation parameter `s = (t - t_k) / (t_{k+1} - t_k)` is computed in `f64` from
//! the clip time, so long clips lose nothing to `f32` time; only the blend is `f32`.
//!
//! Tracks with the same key times (a baked clip's channels usually share one input accessor)
//! share one key cursor: the key interval is found once per timeline, not once per channel,
//! and a character keeps one cursor per timeline ([`ClipSampler::cursor_count`]; the Fox's
//! clips need one each).
//!
//! Values too small to matter — components under 1e-12 of a unit quaternion (or of an arc's
//! orthogonal direction), or of the largest value of a translation or scale track — are
//! stored as zero, so no product of two of them is a denormal (Fox's Run holds 100 components
//! near 1e-20; denormal arithmetic is many times slower on x86).

use glam::{DQuat, Mat4, Vec3, Vec4};
use kinema_curve::rotation::{SlerpArc, slerp_arcs_f32x4};

use crate::clip::{Clip, Interpolation, NodePose, Property};

/// One `LINEAR` channel's keys, typed.
#[derive(Clone, Debug, PartialEq)]
struct Track<T> {
    /// Its key times: the index of the clip's timeline ([`ClipSampler::timelines`]), which
    /// is also the character's cursor for them.
    slot: u32,
    /// The node it animates.
    node: u32,
    values: Box<[T]>,
}

/// A clip compiled for sampling: typed `LINEAR` tracks, and the channels the general sampler
/// handles.
#[derive(Clone, Debug, PartialEq)]
pub struct ClipSampler {
    translations: Vec<Track<Vec3>>,
    scales: Vec<Track<Vec3>>,
    rotations: Vec<RotationLanes>,
    /// The distinct key times of the typed tracks, indexed by their slot.
    timelines: Vec<Box<[f32]>>,
    /// General channels: (channel index in the clip, cursor slot).
    general: Vec<(u32, u32)>,
    /// Cursor slots in all.
    cursors: usize,
}

/// Up to four `LINEAR` rotation tracks with the same key times, key by key in lanes (a lane
/// past the last track repeats it).
#[derive(Clone, Debug, PartialEq)]
struct RotationLanes {
    /// The key times (as [`Track::slot`]).
    slot: u32,
    /// The nodes of the lanes in use (one to four).
    nodes: Box<[u32]>,
    /// Per key `k`, the arc from key `k` to key `k + 1` (the last key's stays there).
    arcs: Box<[ArcLanes]>,
}

/// Four slerp arcs ([`SlerpArc`]), components in lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ArcLanes {
    from: [Vec4; 4],
    toward: [Vec4; 4],
    angle: Vec4,
}

impl RotationLanes {
    /// The lanes of `tracks` (one to four, sharing key times): each key normalized in `f64`
    /// and every interval's arc prepared.
    fn new(tracks: &[Track<DQuat>]) -> RotationLanes {
        let first = &tracks[0];
        let n = first.values.len();
        let arcs = (0..n)
            .map(|k| {
                let arc = |l: usize| {
                    let v = &tracks[l.min(tracks.len() - 1)].values;
                    SlerpArc::new(v[k], v[(k + 1).min(n - 1)])
                };
                let arcs: [SlerpArc; 4] = std::array::from_fn(arc);
                let lanes = |f: &dyn Fn(&SlerpArc) -> DQuat| -> [Vec4; 4] {
                    let q = arcs.map(|a| Vec4::from(flush(f(&a).as_quat().to_array(), 1.0)));
                    let m = Mat4::from_cols(q[0], q[1], q[2], q[3]).transpose();
                    [m.x_axis, m.y_axis, m.z_axis, m.w_axis]
                };
                ArcLanes {
                    from: lanes(&|a| a.from),
                    toward: lanes(&|a| a.toward),
                    angle: Vec4::from(arcs.map(|a| a.angle as f32)),
                }
            })
            .collect();
        RotationLanes { slot: first.slot, nodes: tracks.iter().map(|t| t.node).collect(), arcs }
    }
}

impl ClipSampler {
    /// Compiles `clip`.
    #[must_use]
    pub fn new(clip: &Clip) -> ClipSampler {
        let mut out = ClipSampler {
            translations: Vec::new(),
            scales: Vec::new(),
            rotations: Vec::new(),
            timelines: Vec::new(),
            general: Vec::new(),
            cursors: 0,
        };
        let mut rotations = Vec::new();
        // One cursor per distinct timeline of the typed tracks, then one per general channel.
        let mut timelines: Vec<&[f32]> = Vec::new();
        let mut general = Vec::new();
        for (i, ch) in clip.channels.iter().enumerate() {
            let linear = ch.interpolation == Interpolation::Linear;
            if !linear || ch.property == Property::Weights {
                general.push(i as u32);
                continue;
            }
            let slot = timelines.iter().position(|&t| t == ch.times()).unwrap_or_else(|| {
                timelines.push(ch.times());
                timelines.len() - 1
            });
            let (slot, node) = (slot as u32, ch.node as u32);
            if ch.property == Property::Rotation {
                let unit = |q: &[f32]| {
                    let q = DQuat::from_xyzw(q[0] as f64, q[1] as f64, q[2] as f64, q[3] as f64);
                    let len = q.length();
                    if len > 0.0 { q / len } else { DQuat::IDENTITY }
                };
                let values = ch.values().chunks_exact(4).map(unit).collect();
                rotations.push(Track { slot, node, values });
                continue;
            }
            let big = ch.values().iter().fold(0.0f32, |m, v| m.max(v.abs()));
            let values =
                ch.values().chunks_exact(3).map(|v| flush(Vec3::from_slice(v).into(), big).into()).collect();
            let track = Track { slot, node, values };
            match ch.property {
                Property::Translation => out.translations.push(track),
                _ => out.scales.push(track),
            }
        }
        // Tracks sharing a cursor next to each other: each timeline is searched once a sample.
        for v in [&mut out.translations, &mut out.scales] {
            v.sort_by_key(|t| t.slot);
        }
        let first = timelines.len() as u32;
        out.timelines = timelines.into_iter().map(Into::into).collect();
        out.general = general.into_iter().zip(first..).collect();
        out.cursors = first as usize + out.general.len();
        // Rotations with the same key times four to a group.
        rotations.sort_by_key(|t| t.slot);
        for same in rotations.chunk_by(|a, b| a.slot == b.slot) {
            for group in same.chunks(4) {
                out.rotations.push(RotationLanes::new(group));
            }
        }
        out
    }

    /// How many key cursors a character playing the clip keeps: one per distinct timeline of
    /// its `LINEAR` tracks, one per other channel.
    #[must_use]
    pub fn cursor_count(&self) -> usize {
        self.cursors
    }

    /// Samples every channel of `clip` (the clip this sampler was compiled from) at clip time
    /// `t` into `local`, searching keys from `cursors` ([`Self::cursor_count`] of them).
    pub fn sample(&self, clip: &Clip, t: f64, cursors: &mut [u32], local: &mut [NodePose]) {
        let mut keys = Timeline { cursor: u32::MAX, key: Key::At(0) };
        for tr in &self.translations {
            local[tr.node as usize].translation = lerp_track(tr, keys.locate(self, tr.slot, t, cursors));
        }
        for tr in &self.scales {
            local[tr.node as usize].scale = lerp_track(tr, keys.locate(self, tr.slot, t, cursors));
        }
        // Four rotations a group; a clamped key is its arc at 0.
        for g in &self.rotations {
            let (k, s) = match keys.locate(self, g.slot, t, cursors) {
                Key::At(k) => (k, 0.0),
                Key::Between(k, s) => (k, s),
            };
            let arc = &g.arcs[k];
            let q = slerp_arcs_f32x4(&arc.from, &arc.toward, arc.angle, Vec4::splat(s));
            let q = Mat4::from_cols(q[0], q[1], q[2], q[3]).transpose();
            for (l, &node) in g.nodes.iter().enumerate() {
                local[node as usize].rotation = glam::Quat::from_vec4(q.col(l));
            }
        }
        for &(c, slot) in &self.general {
            let ch = &clip.channels[c as usize];
            local[ch.node].apply_from(ch, t, &mut cursors[slot as usize]);
        }
    }
}

/// `v` with the components under `1e-12 · scale` set to zero (they only make denormals).
fn flush<const N: usize>(mut v: [f32; N], scale: f32) -> [f32; N] {
    for x in &mut v {
        if x.abs() < 1e-12 * scale {
            *x = 0.0;
        }
    }
    v
}

/// The key interval found last, for the tracks that share its cursor.
struct Timeline {
    cursor: u32,
    key: Key,
}

impl Timeline {
    /// Where `t` falls among timeline `slot`'s keys: the last answer when the previous track
    /// had the same timeline, else searched from its cursor `cursors[slot]`.
    #[inline]
    fn locate(&mut self, sampler: &ClipSampler, slot: u32, t: f64, cursors: &mut [u32]) -> Key {
        if slot != self.cursor {
            self.cursor = slot;
            self.key = locate(&sampler.timelines[slot as usize], t, &mut cursors[slot as usize]);
        }
        self.key
    }
}

/// Where a time falls among a track's keys.
#[derive(Clone, Copy)]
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
fn lerp_track(tr: &Track<Vec3>, key: Key) -> Vec3 {
    match key {
        Key::At(k) => tr.values[k],
        Key::Between(k, s) => tr.values[k].lerp(tr.values[k + 1], s),
    }
}
