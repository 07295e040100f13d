//! A character's clip as played, exported as keys on its copied nodes.
//!
//! The object's node carries the path motion; the model's nodes under it carry the clip as
//! [`ClipBinding`] plays it at each wall time (time-warped by rate matching, cross-faded by a
//! speed blend, in place). Two ways to write it:
//!
//! - **copied exactly** when one clip plays at a constant rate `r > 0` with no root motion to
//!   remove: each channel's keys are repeated once per cycle, key times mapped `w = k P +
//!   (t - start) / r` (`P = d / r`), cubic tangents scaled by `r`, held values before a
//!   channel's first key and after its last made explicit, and the last cycle cut at the
//!   export's end (a cubic segment cut keeps its derivative there, so the cut is exact too);
//! - **adaptive** elsewhere: `LINEAR` keys bisected until the interpolation is within the
//!   tolerance of the played pose (translations within the distance tolerance once scaled to
//!   scene units, rotations within the angle, morph weights within [`WEIGHT_TOLERANCE`]),
//!   with keys on both sides of every wrap of the cycle.

use std::cell::RefCell;
use std::collections::HashMap;

use glam::{DQuat, DVec3};
use kinema_anim::{ClipRate, Scene};
use kinema_curve::hermite::hermite_power;
use kinema_curve::rotation::angle_between;

use super::fit::{self, KeyInterpolation, Targets};
use crate::binding::ClipBinding;
use crate::character::{CharacterState, Rig};
use crate::clip::{Channel, Interpolation, Property};

/// Largest error of an exported morph weight.
pub const WEIGHT_TOLERANCE: f64 = 1e-3;

/// What was written for one character's clip.
#[derive(Clone, Debug, PartialEq)]
pub struct CharacterReport {
    /// The object's name.
    pub name: String,
    /// Channels written on the model's nodes.
    pub channels: usize,
    /// Keys over all of them.
    pub keys: usize,
    /// Whether the clip's keys were copied exactly (one clip at a constant rate).
    pub exact: bool,
    /// Largest translation error measured, scene units.
    pub max_distance: f64,
    /// Largest rotation error measured, degrees.
    pub max_angle_deg: f64,
}

/// The channels of a character's clip, by the file node they animate.
pub(crate) struct Played {
    pub(crate) channels: Vec<(usize, Channel)>,
    pub(crate) report: CharacterReport,
}

/// One animated property of the played clips.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Target {
    node: usize,
    property: Property,
    width: usize,
}

/// Fits the channels of object `object`'s clip over the export.
pub(crate) fn played_channels(
    scene: &Scene,
    object: usize,
    rig: &Rig,
    targets: Targets,
) -> Result<Played, String> {
    let info = &scene.objects[object];
    let spec = info.clip.as_ref().ok_or("the object plays no clip")?;
    let binding = ClipBinding::bind(rig, spec, scene, object)?;
    let scale = scene.animator.tracks()[info.track.index()].scale().abs().max_element().max(1e-12);
    let first = binding.clips[0];
    let exact_rate = match spec.rate {
        ClipRate::Fixed(r)
            if binding.clips.len() == 1 && r > 0.0 && rig.root_motion(first.clip).is_none() =>
        {
            Some(r)
        }
        _ => None,
    };
    let channels = match exact_rate {
        Some(r) => copy_exactly(rig, first.clip, r, targets.duration)?,
        None => adaptive(scene, rig, &binding, targets, scale)?,
    };
    let report = measure(scene, rig, &binding, &channels, scale, info.name.clone(), exact_rate.is_some());
    Ok(Played { channels, report })
}

/// A key being copied: time, value, in- and out-tangent (tangents per wall second).
type CopiedKey = (f64, Vec<f64>, Vec<f64>, Vec<f64>);

/// Flattened property values at one time, shared by the bisections that probe it.
type Cached = std::rc::Rc<Vec<f64>>;

/// Every clip's channels repeated at rate `r` over `[0, duration]`.
fn copy_exactly(rig: &Rig, clip: usize, r: f64, duration: f64) -> Result<Vec<(usize, Channel)>, String> {
    let c = &rig.animations().clips[clip];
    let (start, end) = (c.start() as f64, c.end() as f64);
    let period = (end - start) / r;
    if !(period.is_finite() && period > 0.0) {
        return Err(format!("clip `{}` has no duration to repeat", c.name));
    }
    let cycles = (duration / period).ceil() as usize;
    if cycles > kinema_anim::MAX_LAPS {
        return Err(format!("{cycles} cycles of `{}` in {duration} s: export a shorter duration", c.name));
    }
    let mut out = Vec::with_capacity(c.channels().len());
    for ch in c.channels() {
        let w = ch.width();
        let cubic = ch.interpolation() == Interpolation::CubicSpline;
        let mut keys: Vec<CopiedKey> = Vec::new();
        let value = |k: usize| -> Vec<f64> { ch.value(k).iter().map(|&x| x as f64).collect() };
        let tangent = |k: usize, slot: usize| -> Vec<f64> {
            if cubic {
                ch.values()[(3 * k + slot) * w..(3 * k + slot + 1) * w]
                    .iter()
                    .map(|&x| x as f64 * r)
                    .collect()
            } else {
                vec![0.0; w]
            }
        };
        let times = ch.times();
        let n = times.len();
        let mut push = |key: CopiedKey| {
            if let Some(last) = keys.last_mut()
                && (key.0 - last.0).abs() <= 1e-9 * period.max(1.0)
                && last.1 == key.1
            {
                last.3 = key.3; // the same value at a cycle's seam: one key
                return;
            }
            keys.push(key);
        };
        for k in 0..cycles {
            let base = k as f64 * period;
            let zero = vec![0.0; w];
            if (times[0] as f64) > start {
                push((base, value(0), zero.clone(), zero.clone()));
            }
            for (j, &t) in times.iter().enumerate() {
                let t_in = if j == 0 { zero.clone() } else { tangent(j, 0) };
                let t_out = if j + 1 == n { zero.clone() } else { tangent(j, 2) };
                push((base + (t as f64 - start) / r, value(j), t_in, t_out));
            }
            if (times[n - 1] as f64) < end {
                push((base + period, value(n - 1), zero.clone(), zero));
            }
        }
        // Cut at the export's end: the value there and, for a cubic, its derivative.
        let keep = keys.partition_point(|k| k.0 < duration - 1e-9 * duration.max(1.0));
        if keep < keys.len() {
            let clip_t = start + (duration - (cycles - 1) as f64 * period) * r;
            let (v, d) = value_and_rate(ch, clip_t.min(end));
            keys.truncate(keep);
            keys.push((duration, v, d.iter().map(|x| x * r).collect(), vec![0.0; w]));
        }
        let times: Vec<f64> = keys.iter().map(|k| k.0).collect();
        let values: Vec<f32> = keys
            .iter()
            .flat_map(|k| if cubic { [k.2.clone(), k.1.clone(), k.3.clone()].concat() } else { k.1.clone() })
            .map(|x| x as f32)
            .collect();
        let channel = Channel::new(
            ch.node(),
            ch.property(),
            ch.interpolation(),
            fit::increasing_f32(times.iter().copied()),
            values,
            w,
        )
        .map_err(|e| format!("copying clip `{}`: {e}", c.name))?;
        out.push((ch.node(), channel));
    }
    Ok(out)
}

/// A channel's value at clip time `t` and its rate of change per clip second (0 for linear
/// and step keys, where a cut needs none; exact for cubic splines).
fn value_and_rate(ch: &Channel, t: f64) -> (Vec<f64>, Vec<f64>) {
    let w = ch.width();
    let mut v = vec![0.0f32; w];
    ch.sample(t, &mut v);
    let mut d = vec![0.0; w];
    let times = ch.times();
    let inside = times.len() > 1 && t > times[0] as f64 && t < times[times.len() - 1] as f64;
    if ch.interpolation() == Interpolation::CubicSpline && inside {
        let k = (times.partition_point(|&x| (x as f64) <= t) - 1).min(times.len() - 2);
        let h = (times[k + 1] - times[k]) as f64;
        let s = (t - times[k] as f64) / h;
        let at = |key: usize, slot: usize, c: usize| ch.values()[(3 * key + slot) * w + c] as f64;
        // The raw cubic (a rotation's is normalized only when sampled: the cut key must hold
        // the unnormalized value for the segment before it to stay the same cubic).
        let mut raw = vec![0.0; w];
        for c in 0..w {
            let [c0, c1, c2, c3] =
                hermite_power(at(k, 1, c), at(k, 2, c), at(k + 1, 1, c), at(k + 1, 0, c), h);
            raw[c] = c0 + s * (c1 + s * (c2 + s * c3));
            d[c] = (c1 + 2.0 * c2 * s + 3.0 * c3 * s * s) / h;
        }
        return (raw, d);
    }
    (v.iter().map(|&x| x as f64).collect(), d)
}

/// The wall times in `(0, duration)` where the binding's phase crosses an integer (every
/// clip wraps there).
fn wraps(binding: &ClipBinding, scene: &Scene, duration: f64) -> Vec<f64> {
    let steps = ((duration * 240.0).ceil() as usize).clamp(1, 1 << 20);
    let h = duration / steps as f64;
    let phase = |w: f64| binding.phase(scene, w);
    let mut out = Vec::new();
    let (mut a, mut pa) = (0.0, phase(0.0));
    for k in 1..=steps {
        let b = k as f64 * h;
        let pb = phase(b);
        let (lo, hi) = (pa.min(pb), pa.max(pb));
        // Every integer in (lo, hi]: one bisection each.
        let mut m = lo.floor() + 1.0;
        while m <= hi && out.len() < kinema_anim::MAX_LAPS {
            let (mut x, mut y) = (a, b);
            for _ in 0..60 {
                let mid = 0.5 * (x + y);
                if (phase(mid) >= m) == (pb >= pa) { y = mid } else { x = mid }
            }
            out.push(y);
            m += 1.0;
        }
        (a, pa) = (b, pb);
    }
    out
}

/// The played pose's animated properties at wall time `w` with the cycle's fraction `frac`,
/// flattened (`f64`), through a cache (every property's bisection probes the same times).
struct Truth<'a> {
    rig: &'a Rig,
    binding: &'a ClipBinding,
    targets: &'a [Target],
    state: RefCell<CharacterState>,
    cache: RefCell<HashMap<(u64, u64), Cached>>,
}

impl Truth<'_> {
    fn at(&self, w: f64, frac: f64) -> Cached {
        let key = (w.to_bits(), frac.to_bits());
        if let Some(v) = self.cache.borrow().get(&key) {
            return v.clone();
        }
        let mut c = self.state.borrow_mut();
        self.binding.set_in_cycle(w, frac, &mut c);
        self.rig.evaluate(&mut c);
        let mut v = Vec::new();
        for t in self.targets {
            let p = &c.local().expect("made with every output")[t.node];
            match t.property {
                Property::Translation => v.extend(p.translation.to_array().map(f64::from)),
                Property::Scale => v.extend(p.scale.to_array().map(f64::from)),
                Property::Rotation => v.extend(p.rotation.to_array().map(f64::from)),
                Property::Weights => {
                    v.extend((0..t.width).map(|k| p.weights.get(k).copied().unwrap_or(0.0) as f64))
                }
            }
        }
        let v = std::rc::Rc::new(v);
        self.cache.borrow_mut().insert(key, v.clone());
        v
    }
}

/// Every property the binding's clips animate, in node order.
fn animated(rig: &Rig, binding: &ClipBinding) -> Vec<Target> {
    let mut out: Vec<Target> = Vec::new();
    for b in &binding.clips {
        for ch in rig.animations().clips[b.clip].channels() {
            let t = Target { node: ch.node(), property: ch.property(), width: ch.width() };
            if !out.contains(&t) {
                out.push(t);
            }
        }
    }
    out.sort_by_key(|t| (t.node, t.property as u8));
    out
}

/// The world scale of each node's parent at rest (how far a local unit reaches in model space).
fn parent_scales(rig: &Rig) -> Vec<f64> {
    let world = rig.rest_world();
    rig.skeleton()
        .parents
        .iter()
        .map(|p| {
            p.map_or(1.0, |p| world[p as usize].to_scale_rotation_translation().0.abs().max_element() as f64)
        })
        .collect()
}

/// Adaptive `LINEAR` keys for every animated property over `[0, duration]`.
fn adaptive(
    scene: &Scene,
    rig: &Rig,
    binding: &ClipBinding,
    targets: Targets,
    scale: f64,
) -> Result<Vec<(usize, Channel)>, String> {
    let animated = animated(rig, binding);
    let truth = Truth {
        rig,
        binding,
        targets: &animated,
        state: RefCell::new(binding.character(rig)),
        cache: RefCell::new(HashMap::new()),
    };
    let duration = targets.duration;
    let breaks = fit::breakpoints(wraps(binding, scene, duration), duration);
    let parent_scale = parent_scales(rig);
    let nlerp_too = targets.interpolation == KeyInterpolation::Linear;
    let mut keys: Vec<Vec<(f64, Vec<f64>)>> = vec![Vec::new(); animated.len()];
    for w in breaks.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        let cycle = binding.phase(scene, 0.5 * (a + b)).floor();
        let frac = |t: f64| binding.phase(scene, t) - cycle;
        let mut offset = 0;
        for (k, target) in animated.iter().enumerate() {
            let width = if target.property == Property::Rotation { 4 } else { target.width };
            let o = offset;
            offset += width;
            let slice = |t: f64| truth.at(t, frac(t))[o..o + width].to_vec();
            let new: Vec<(f64, Vec<f64>)> = match target.property {
                Property::Rotation => {
                    let f = |t: f64| DQuat::from_slice(&slice(t)).normalize();
                    let mut ks = fit::rotation_keys(&f, a, b, targets.angle * fit::MARGIN, nlerp_too);
                    if let Some((_, last)) = keys[k].last() {
                        // One hemisphere across the wrap too.
                        if DQuat::from_slice(last).dot(DQuat::from_array(ks[0].value)) < 0.0 {
                            ks[0].value = (-DQuat::from_array(ks[0].value)).to_array();
                        }
                    }
                    fit::one_hemisphere(&mut ks);
                    ks.into_iter().map(|k| (k.time, k.value.to_vec())).collect()
                }
                Property::Translation | Property::Scale => {
                    let tol = match target.property {
                        Property::Translation => targets.tol / (scale * parent_scale[target.node].max(1e-12)),
                        _ => 1e-4,
                    };
                    let f = |t: f64| DVec3::from_slice(&slice(t));
                    fit::linear_keys(&f, a, b, tol * fit::MARGIN)
                        .into_iter()
                        .map(|k| (k.time, k.value.to_vec()))
                        .collect()
                }
                Property::Weights => fit::vector_keys(&slice, a, b, WEIGHT_TOLERANCE * fit::MARGIN),
            };
            keys[k].extend(new);
        }
        truth.cache.borrow_mut().clear();
    }
    animated
        .iter()
        .zip(keys)
        .map(|(t, ks)| {
            let times: Vec<f64> = ks.iter().map(|k| k.0).collect();
            let values: Vec<f32> = ks.iter().flat_map(|k| k.1.iter().map(|&x| x as f32)).collect();
            let width = if t.property == Property::Rotation { 4 } else { t.width };
            Channel::new(
                t.node,
                t.property,
                Interpolation::Linear,
                fit::increasing_f32(times.iter().copied()),
                values,
                width,
            )
            .map(|c| (t.node, c))
            .map_err(|e| format!("node {}: {e}", t.node))
        })
        .collect()
}

/// Measures the written channels against the played pose between their keys.
fn measure(
    scene: &Scene,
    rig: &Rig,
    binding: &ClipBinding,
    channels: &[(usize, Channel)],
    scale: f64,
    name: String,
    exact: bool,
) -> CharacterReport {
    let mut c = binding.character(rig);
    let parent_scale = parent_scales(rig);
    let (mut max_d, mut max_a) = (0.0f64, 0.0f64);
    let mut v = vec![0.0f32; 4];
    for (node, ch) in channels {
        let times = ch.times();
        for w in times.windows(2).step_by((times.len() / 200).max(1)) {
            let (a, b) = (w[0] as f64, w[1] as f64);
            if b - a < 1e-5 {
                continue;
            }
            let t = a + 0.5 * (b - a);
            binding.set(scene, t, &mut c);
            rig.evaluate(&mut c);
            let p = &c.local().expect("made with every output")[*node];
            v.resize(ch.width(), 0.0);
            ch.sample(t, &mut v);
            match ch.property() {
                Property::Translation => {
                    let d = (glam::Vec3::from_slice(&v) - p.translation).length() as f64;
                    max_d = max_d.max(d * scale * parent_scale[*node]);
                }
                Property::Rotation => {
                    let q = DQuat::from_slice(&v.iter().map(|&x| x as f64).collect::<Vec<_>>()).normalize();
                    // Unit length both (a file's keys may be slightly off it, and are copied as
                    // they are: players read the same values).
                    max_a = max_a.max(angle_between(q, p.rotation.as_dquat().normalize()));
                }
                _ => {}
            }
        }
    }
    CharacterReport {
        name,
        channels: channels.len(),
        keys: channels.iter().map(|(_, c)| c.times().len()).sum(),
        exact,
        max_distance: max_d,
        max_angle_deg: max_a.to_degrees(),
    }
}
