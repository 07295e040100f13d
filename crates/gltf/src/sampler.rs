//! The runtime form of a clip for sampling many characters: its `LINEAR` translation,
//! rotation and scale channels as flat `f32` tracks of typed keys (ozz-animation keeps
//! compiled tracks apart from the offline data the same way), sampled in single precision
//! several characters at a time (four, or eight with AVX), one a SIMD lane.
//!
//! Each key holds what its interval needs, side by side: a translation or scale key its value
//! and the next one (32 bytes), a rotation key its interval's slerp arc ([`SlerpArc`]: its
//! start and its direction scaled by its angle, 32 bytes). Four characters at their own key
//! intervals are four loads and one transpose into lanes (eight: two); their rotations are
//! then one fixed polynomial per lane ([`slerp_arcs_lanes`], within 5e-7 rad of the
//! specification's slerp), with no search, square root or branch per track.
//! Every other channel (`STEP`, `CUBICSPLINE`, morph weights) keeps the general sampler, one
//! character at a time.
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

use glam::{DQuat, Vec3, Vec4};
use kinema_curve::f32_lanes::F32Lanes;
use kinema_curve::rotation::{SlerpArc, slerp_arcs_lanes};

use crate::clip::{Channel, Clip, Interpolation, Property};

/// Where a node's translation, rotation or scale comes from while a clip plays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Source {
    /// Not animated: the rest pose.
    Rest,
    /// A typed `LINEAR` track (index into the sampler's tracks of that property).
    Track(u32),
    /// A general channel (index into [`ClipSampler::general`]), sampled per character.
    General(u32),
}

/// One `LINEAR` channel's keys, typed.
#[derive(Clone, Debug, PartialEq)]
struct Track<K> {
    /// Its key times: the index of the clip's timeline ([`ClipSampler::timelines`]), which
    /// is also the character's cursor for them.
    slot: u32,
    keys: Box<[K]>,
}

/// A translation or scale key: its value and the next key's (the last key's twice), `w` 0.
type PairKey = [Vec4; 2];

/// A rotation key: the slerp arc from it to the next key (the last key's stays there).
#[derive(Clone, Copy, Debug, PartialEq)]
struct ArcKey {
    from: Vec4,
    scaled: Vec4,
}

/// A clip compiled for sampling: typed `LINEAR` tracks, the channels the general sampler
/// handles, and where each node's properties come from.
#[derive(Clone, Debug, PartialEq)]
pub struct ClipSampler {
    translations: Vec<Track<PairKey>>,
    rotations: Vec<Track<ArcKey>>,
    scales: Vec<Track<PairKey>>,
    /// Per node: the sources of its translation, rotation and scale.
    sources: Vec<[Source; 3]>,
    /// The distinct key times of the typed tracks, indexed by their slot.
    timelines: Vec<Box<[f32]>>,
    /// General channels: (channel index in the clip, cursor slot).
    general: Vec<(u32, u32)>,
    /// Cursor slots in all.
    cursors: usize,
}

/// Where a group of characters (up to eight) are on one timeline: each one's key and fraction
/// `s` (0 on a clamped key).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct LaneKeys {
    keys: [u32; 8],
    s: [f32; 8],
}

impl ClipSampler {
    /// Compiles `clip` for a file of `nodes` nodes.
    #[must_use]
    pub fn new(clip: &Clip, nodes: usize) -> ClipSampler {
        let mut out = ClipSampler {
            translations: Vec::new(),
            rotations: Vec::new(),
            scales: Vec::new(),
            sources: vec![[Source::Rest; 3]; nodes],
            timelines: Vec::new(),
            general: Vec::new(),
            cursors: 0,
        };
        // One cursor per distinct timeline of the typed tracks, then one per general channel.
        let mut timelines: Vec<&[f32]> = Vec::new();
        let mut general = Vec::new();
        // The last channel of a node's property wins, as in the plain sampler.
        for (i, ch) in clip.channels().iter().enumerate() {
            let prop = match ch.property() {
                Property::Translation => 0,
                Property::Rotation => 1,
                Property::Scale => 2,
                Property::Weights => {
                    general.push(i as u32);
                    continue;
                }
            };
            let source = &mut out.sources[ch.node()][prop];
            if ch.interpolation() != Interpolation::Linear {
                *source = Source::General(general.len() as u32);
                general.push(i as u32);
                continue;
            }
            let slot = timelines.iter().position(|&t| t == ch.times()).unwrap_or_else(|| {
                timelines.push(ch.times());
                timelines.len() - 1
            }) as u32;
            *source = match ch.property() {
                Property::Rotation => {
                    out.rotations.push(Track { slot, keys: arc_keys(ch) });
                    Source::Track(out.rotations.len() as u32 - 1)
                }
                Property::Translation => {
                    out.translations.push(Track { slot, keys: pair_keys(ch) });
                    Source::Track(out.translations.len() as u32 - 1)
                }
                _ => {
                    out.scales.push(Track { slot, keys: pair_keys(ch) });
                    Source::Track(out.scales.len() as u32 - 1)
                }
            };
        }
        let first = timelines.len() as u32;
        out.timelines = timelines.into_iter().map(Into::into).collect();
        out.general = general.into_iter().zip(first..).collect();
        out.cursors = first as usize + out.general.len();
        out
    }

    /// How many key cursors a character playing the clip keeps: one per distinct timeline of
    /// its `LINEAR` tracks, one per other channel.
    #[must_use]
    pub fn cursor_count(&self) -> usize {
        self.cursors
    }

    /// How many timelines the typed tracks have (the first cursors).
    pub(crate) fn timeline_count(&self) -> usize {
        self.timelines.len()
    }

    /// The general channels: (channel index in the clip, cursor slot).
    pub(crate) fn general(&self) -> &[(u32, u32)] {
        &self.general
    }

    /// The sources of node `node`'s translation, rotation and scale.
    #[inline]
    pub(crate) fn sources(&self, node: usize) -> [Source; 3] {
        self.sources[node]
    }

    /// Where clip time `t` falls on timeline `slot`, searched from `cursor`: the key and
    /// fraction.
    #[inline]
    pub(crate) fn locate(&self, slot: usize, t: f64, cursor: &mut u32) -> (u32, f32) {
        match locate(&self.timelines[slot], t, cursor) {
            Key::At(k) => (k as u32, 0.0),
            Key::Between(k, s) => (k as u32, s),
        }
    }

    /// Translation track `track` of a group of characters (one a lane of `L`) at `keys` (its
    /// timeline's), in lanes, into `out`.
    #[inline(always)]
    pub(crate) fn translation<L: F32Lanes>(&self, track: u32, keys: &[LaneKeys], out: &mut [L; 3]) {
        lerp_lanes(&self.translations[track as usize], keys, out);
    }

    /// Scale track `track` of a group of characters, in lanes, into `out`.
    #[inline(always)]
    pub(crate) fn scale<L: F32Lanes>(&self, track: u32, keys: &[LaneKeys], out: &mut [L; 3]) {
        lerp_lanes(&self.scales[track as usize], keys, out);
    }

    /// Rotation track `track` of a group of characters, in lanes, into `out`.
    #[inline(always)]
    pub(crate) fn rotation<L: F32Lanes>(&self, track: u32, keys: &[LaneKeys], out: &mut [L; 4]) {
        let tr = &self.rotations[track as usize];
        let k = &keys[tr.slot as usize];
        let arc = |l: usize| &tr.keys[k.keys[l] as usize];
        let from = L::gather4(|l| arc(l).from);
        let scaled = L::gather4(|l| arc(l).scaled);
        *out = slerp_arcs_lanes(&from, &scaled, L::load(&k.s));
    }
}

impl LaneKeys {
    /// Lane `l` on key `key` at fraction `s`.
    #[inline]
    pub(crate) fn set(&mut self, l: usize, (key, s): (u32, f32)) {
        self.keys[l] = key;
        self.s[l] = s;
    }

    /// Lane `l` as lane `from`.
    #[inline]
    pub(crate) fn repeat(&mut self, l: usize, from: usize) {
        self.keys[l] = self.keys[from];
        self.s[l] = self.s[from];
    }
}

/// A general channel's value at `t` from `cursor`, as four floats (`w` 0 for a translation or
/// scale).
#[inline]
pub(crate) fn sample_general(ch: &Channel, t: f64, cursor: &mut u32) -> Vec4 {
    let mut v = [0.0f32; 4];
    ch.sample_from(t, cursor, &mut v[..ch.width().min(4)]);
    Vec4::from(v)
}

/// A translation or scale track's values at a group of characters' keys, lerped, in lanes.
#[inline(always)]
fn lerp_lanes<L: F32Lanes>(tr: &Track<PairKey>, keys: &[LaneKeys], out: &mut [L; 3]) {
    let k = &keys[tr.slot as usize];
    let pair = |l: usize| &tr.keys[k.keys[l] as usize];
    let a = L::gather4(|l| pair(l)[0]);
    let b = L::gather4(|l| pair(l)[1]);
    let s = L::load(&k.s);
    for (c, o) in out.iter_mut().enumerate() {
        *o = a[c] + (b[c] - a[c]) * s;
    }
}

/// A translation or scale channel's keys, each with the next.
fn pair_keys(ch: &Channel) -> Box<[PairKey]> {
    let big = ch.values().iter().fold(0.0f32, |m, v| m.max(v.abs()));
    let values: Vec<Vec4> = ch
        .values()
        .chunks_exact(3)
        .map(|v| Vec3::from(flush(Vec3::from_slice(v).into(), big)).extend(0.0))
        .collect();
    (0..values.len()).map(|k| [values[k], values[(k + 1).min(values.len() - 1)]]).collect()
}

/// A rotation channel's keys, each normalized in `f64`, with each interval's arc prepared.
fn arc_keys(ch: &Channel) -> Box<[ArcKey]> {
    let unit = |q: &[f32]| {
        let q = DQuat::from_xyzw(q[0] as f64, q[1] as f64, q[2] as f64, q[3] as f64);
        let len = q.length();
        if len > 0.0 { q / len } else { DQuat::IDENTITY }
    };
    let values: Vec<DQuat> = ch.values().chunks_exact(4).map(unit).collect();
    let n = values.len();
    (0..n)
        .map(|k| {
            let arc = SlerpArc::new(values[k], values[(k + 1).min(n - 1)]);
            let lane = |q: DQuat| Vec4::from(flush(q.as_quat().to_array(), 1.0));
            ArcKey { from: lane(arc.from), scaled: lane(arc.scaled_toward()) }
        })
        .collect()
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
