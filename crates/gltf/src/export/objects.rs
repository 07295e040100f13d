//! One object at a time: its keys fitted, turned into `f32` channels (checked as a reader
//! checks them) and measured against the scene at probe times between keys.

use glam::{DQuat, DVec3};
use kinema_anim::{ModelSource, Scene};
use kinema_curve::rotation::angle_between;

use super::fit::{self, Key, KeyInterpolation, ObjectKeys, Targets, times_f32};
use super::{NodeReport, clips};
use crate::clip::{Channel, Interpolation, Property};
use crate::error::GltfError;

/// One object's exported channels, checked and measured.
pub(super) struct Fitted {
    pub(super) translation: Channel,
    pub(super) rotation: Option<Channel>,
    /// Keyed scale as linear keys (within [`fit::SCALE_TOLERANCE`]), when it has any.
    pub(super) scale: Option<Channel>,
    pub(super) fixed: Option<DQuat>,
    pub(super) report: NodeReport,
    /// A character's clip as played, when it has one.
    pub(super) played: Option<clips::Played>,
}

/// Fits object `i`'s keys, turns them into `f32` channels (checked as a reader checks them)
/// and measures them against the scene.
pub(super) fn fit_object(
    scene: &Scene,
    i: usize,
    targets: Targets,
    rigs: &Rigs,
) -> Result<Fitted, GltfError> {
    let ObjectKeys { tkeys, rkeys, exact, fixed, skeys } = fit::object_keys(scene, i, targets)?;
    let cubic = targets.interpolation == KeyInterpolation::Cubic;
    let at = format!("objects[{i}]");
    let invalid = |what: &str, e: String| GltfError::invalid("<export>", &at, format!("{what} keys: {e}"));
    let interpolation = if cubic { Interpolation::CubicSpline } else { Interpolation::Linear };
    let translation = Channel::new(
        i,
        Property::Translation,
        interpolation,
        times_f32(&tkeys),
        translation_values(&tkeys, cubic),
        3,
    )
    .map_err(|e| invalid("translation", e))?;
    let rotation = match fixed {
        Some(_) => None,
        None => Some(
            Channel::new(
                i,
                Property::Rotation,
                Interpolation::Linear,
                times_f32(&rkeys),
                rotation_values(&rkeys),
                4,
            )
            .map_err(|e| invalid("rotation", e))?,
        ),
    };
    let scale = if skeys.is_empty() {
        None
    } else {
        let channel = Channel::new(
            i,
            Property::Scale,
            Interpolation::Linear,
            times_f32(&skeys),
            translation_values(&skeys, false),
            3,
        )
        .map_err(|e| invalid("scale", e))?;
        Some(channel)
    };
    // The keys are in the parent's frame (the node hierarchy composes them).
    let truth = |w: f64| {
        let p = scene.animator.local_pose_at(scene.objects[i].track, w);
        (p.translation, p.rotation)
    };
    let (max_d, max_a) = measure(&truth, &translation, rotation.as_ref());
    let report = NodeReport {
        name: scene.objects[i].name.clone(),
        translation_keys: tkeys.len(),
        exact,
        rotation_keys: rkeys.len(),
        max_distance: max_d,
        max_angle_deg: max_a.to_degrees(),
    };
    let played = match (&scene.objects[i].clip, &scene.objects[i].model) {
        (Some(_), ModelSource::File(rel)) => {
            let (_, rig) = &rigs[&scene.base_dir.join(rel)];
            Some(
                clips::played_channels(scene, i, rig, targets)
                    .map_err(|e| GltfError::invalid("<export>", format!("objects[{i}].clip"), e))?,
            )
        }
        _ => None,
    };
    Ok(Fitted { translation, rotation, scale, fixed, report, played })
}

/// The rigs of the models whose objects play clips, by file.
/// With each, the file as read: the export copies the model from it instead of reading the
/// file a second time.
pub(super) type Rigs =
    std::collections::HashMap<std::path::PathBuf, (crate::load::GltfFile, crate::character::Rig)>;

/// Loads the rig of every model a character of `scene` uses, once each.
pub(super) fn load_rigs(scene: &Scene) -> Result<Rigs, GltfError> {
    let mut rigs = Rigs::new();
    for o in &scene.objects {
        if let (Some(_), ModelSource::File(rel)) = (&o.clip, &o.model) {
            let file = scene.base_dir.join(rel);
            if let std::collections::hash_map::Entry::Vacant(slot) = rigs.entry(file) {
                let g = crate::load::read_gltf(slot.key())?;
                let rig = crate::character::Rig::from_gltf(&g)?;
                slot.insert((g, rig));
            }
        }
    }
    Ok(rigs)
}

/// The largest distance and angle (radians) between exported channels and `truth` (position
/// and rotation at a time), at probe times between keys.
pub(super) fn measure(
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
            max_a = max_a.max(angle_between(q, rot));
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

/// Flat `f32` values of translation keys: `[in, value, out]` per key for cubic splines,
/// the value alone for linear keys.
pub(super) fn translation_values(keys: &[Key<3>], cubic: bool) -> Vec<f32> {
    let mut out = Vec::with_capacity(keys.len() * if cubic { 9 } else { 3 });
    for k in keys {
        if cubic {
            for part in [k.tan_in, k.value, k.tan_out] {
                out.extend(part.iter().map(|&x| x as f32));
            }
        } else {
            out.extend(k.value.iter().map(|&x| x as f32));
        }
    }
    out
}

/// Unit `f32` quaternions of rotation keys.
pub(super) fn rotation_values(keys: &[Key<4>]) -> Vec<f32> {
    keys.iter().flat_map(|k| DQuat::from_array(k.value).as_quat().normalize().to_array()).collect()
}
