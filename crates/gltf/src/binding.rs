//! A scene object's clip (or speed blend) bound to its model's rig: which clips, at what
//! strides, at which phase at a wall time ([`kinema_anim::speed_blend`] for blends), and the
//! [`CharacterState`] that plays them.

use kinema_anim::{ClipRate, ClipSpec, LoopMode, PhaseTable, Playback, Scene, TrackId, blend_weights};

use crate::character::{CharacterState, Rig};

/// One clip of a scene object's binding and what rate matching needs of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundClip {
    /// The clip, an index into the rig's clips.
    pub clip: usize,
    /// Scene units per cycle for `MatchSpeed` (given, measured from root motion, or a blend
    /// entry's speed times the clip's duration), before the binding's loop scale.
    pub stride: f64,
    /// The clip's duration, seconds.
    pub duration: f64,
    /// The blend entry's speed (0 for a single clip).
    pub speed: f64,
}

/// A scene object's clip (or speed blend) bound to its model's rig. One home for what a
/// character on a path plays at a wall time: the viewer, `kinema sample` and the export all
/// pose characters through [`Self::set`] and [`Rig::evaluate`].
#[derive(Clone, Debug, PartialEq)]
pub struct ClipBinding {
    /// The clips: one, or a blend's in order of speed.
    pub clips: Vec<BoundClip>,
    speeds: Vec<f64>,
    rate: ClipRate,
    track: TrackId,
    /// A blend's tabulated phase.
    phase: Option<PhaseTable>,
    /// The factor making a periodic path's period hold a whole number of cycles (strides are
    /// divided by it).
    phase_scale: f64,
}

impl ClipBinding {
    /// Binds object `object`'s clip specification `spec` to `rig`. Errors (plain text, for
    /// the caller to locate): a clip the rig does not have, an in-place clip asked to
    /// measure its stride.
    pub fn bind(rig: &Rig, spec: &ClipSpec, scene: &Scene, object: usize) -> Result<ClipBinding, String> {
        let track = scene.objects[object].track;
        let scale = scene.animator.tracks()[track.index()].scale().x;
        let find = |name: &str| {
            rig.animations().find(name).ok_or_else(|| {
                let names: Vec<&str> = rig.animations().clips.iter().map(|c| c.name.as_str()).collect();
                format!(
                    "no animation `{name}` (has {})",
                    if names.is_empty() { "none".to_string() } else { names.join(", ") }
                )
            })
        };
        let duration = |clip: usize| {
            let c = &rig.animations().clips[clip];
            (c.end() - c.start()) as f64
        };
        let mut clips = Vec::new();
        if spec.blend.is_empty() {
            let clip = find(&spec.name)?;
            let stride = match spec.rate {
                ClipRate::MatchSpeed { stride: Some(s) } => s,
                ClipRate::MatchSpeed { stride: None } => {
                    let s = rig.root_stride(clip) * scale;
                    if s.is_nan() || s <= 1e-9 {
                        return Err(format!(
                            "`{}` is an in-place clip (no root motion to measure): give MatchSpeed(stride: ...)",
                            spec.name
                        ));
                    }
                    s
                }
                ClipRate::Fixed(_) => 1.0,
            };
            clips.push(BoundClip { clip, stride, duration: duration(clip), speed: 0.0 });
        } else {
            for kinema_anim::BlendClip(name, speed) in &spec.blend {
                let clip = find(name)?;
                let d = duration(clip);
                clips.push(BoundClip { clip, stride: speed * d, duration: d, speed: *speed });
            }
        }
        let speeds = clips.iter().map(|c| c.speed).collect();
        let mut binding =
            ClipBinding { clips, speeds, rate: spec.rate, track, phase: None, phase_scale: 1.0 };
        if binding.clips.len() > 1 {
            let rate = |vbar: f64, v: f64| binding.phase_rate(vbar, v);
            binding.phase = Some(PhaseTable::build(&scene.animator, track, &rate));
        }
        // Seamless loops: on a periodic path a speed-matched clip plays a whole number of
        // cycles per period (its strides scaled by at most half a cycle's worth per period),
        // so the clip is where it started when the motion repeats.
        let tr = &scene.animator.tracks()[track.index()];
        let path = &scene.animator.paths()[tr.path()];
        if let (ClipRate::MatchSpeed { .. }, Some(period)) =
            (spec.rate, tr.playback().period(path.start(), path.end()))
        {
            let gain = binding.phase(scene, period) - binding.phase(scene, 0.0);
            if gain.is_finite() && gain >= 0.5 {
                binding.phase_scale = gain.round() / gain;
            }
        }
        Ok(binding)
    }

    /// Cycles per wall second of a blend at averaged speed `vbar` and speed `v`.
    fn phase_rate(&self, vbar: f64, v: f64) -> f64 {
        let (i, j, w) = self.weights(vbar);
        let (a, b) = (&self.clips[i], &self.clips[j]);
        match self.rate {
            ClipRate::MatchSpeed { .. } => v / ((1.0 - w) * a.stride + w * b.stride),
            ClipRate::Fixed(r) => r / ((1.0 - w) * a.duration + w * b.duration),
        }
    }

    /// The two clips (indices into [`Self::clips`]) playing at averaged speed `vbar` and the
    /// second's weight.
    #[must_use]
    pub fn weights(&self, vbar: f64) -> (usize, usize, f64) {
        blend_weights(&self.speeds, vbar)
    }

    /// Cycles played by wall time `wall` (continuous; every clip wraps where it crosses an
    /// integer).
    #[must_use]
    pub fn phase(&self, scene: &Scene, wall: f64) -> f64 {
        self.phase_and_speed(scene, wall).0
    }

    /// [`Self::phase`], and the averaged path speed for a blend (which has a phase table).
    fn phase_and_speed(&self, scene: &Scene, wall: f64) -> (f64, Option<f64>) {
        let (raw, speed) = match &self.phase {
            Some(table) => {
                let (phase, speed) = table.phase_and_speed(wall);
                (phase, Some(speed))
            }
            None => {
                let c = &self.clips[0];
                let travelled = match self.rate {
                    ClipRate::MatchSpeed { .. } => scene.animator.distance_travelled(self.track, wall),
                    ClipRate::Fixed(_) => 0.0,
                };
                (ClipSpec::cycles(self.rate, wall, travelled, c.stride, c.duration), None)
            }
        };
        (raw * self.phase_scale, speed)
    }

    /// A character for this binding (in place; with a blend layer for a blend).
    #[must_use]
    pub fn character(&self, rig: &Rig) -> CharacterState {
        let mut c = rig.character(self.clips[0].clip, 0.0);
        c.in_place = true;
        if self.clips.len() > 1 {
            c.blend = Some(rig.blend_layer(self.clips[1].clip, 0.0));
        }
        c
    }

    /// Sets `c`'s clips, times and blend weight for wall time `wall` (then
    /// [`Rig::evaluate`] poses it).
    pub fn set(&self, scene: &Scene, wall: f64, c: &mut CharacterState) {
        let (phase, speed) = self.phase_and_speed(scene, wall);
        let frac = if phase.is_finite() { phase - phase.floor() } else { 0.0 };
        self.set_with_speed(speed, frac, c);
    }

    /// [`Self::set`] with the fraction of the cycle given, in `[0, 1]`: 1 is the end of a
    /// cycle, where [`Self::set`] would start the next (an export's left limit at a wrap).
    pub fn set_in_cycle(&self, wall: f64, frac: f64, c: &mut CharacterState) {
        // A blend (and only a blend) has a phase table, which holds the averaged speed too.
        self.set_with_speed(self.phase.as_ref().map(|t| t.averaged_speed(wall)), frac, c);
    }

    /// [`Self::set_in_cycle`] with the blend's averaged path speed given (`None` without a
    /// blend).
    fn set_with_speed(&self, averaged_speed: Option<f64>, frac: f64, c: &mut CharacterState) {
        let frac = if frac.is_nan() { 0.0 } else { frac.clamp(0.0, 1.0) };
        // Played once from the clip's start: the character's time is the time into the clip.
        let time_in = |b: &BoundClip| frac * b.duration;
        c.playback = Playback { mode: LoopMode::Once, ..Playback::default() };
        let (i, j, w) = averaged_speed.map_or((0, 0, 0.0), |v| self.weights(v));
        let (a, b) = (&self.clips[i], &self.clips[j]);
        c.clip = a.clip;
        c.time = time_in(a);
        if let Some(layer) = &mut c.blend {
            layer.clip = b.clip;
            layer.time = time_in(b);
            layer.weight = if i == j { 0.0 } else { w as f32 };
        }
    }
}
