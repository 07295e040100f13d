//! The scene's camera in the export: a node with a perspective camera looking down its -Z
//! at the target, keyed adaptively (linear positions, slerp rotations); in its parent's
//! frame when it rides on an object.

use glam::{DMat3, DQuat, DVec3};
use gltf::json::{self as gj, Index};
use kinema_anim::Scene;
use kinema_curve::rotation::angle_between;

use super::document::{AnimationWriter, Document};
use super::fit::{
    Key, KeyInterpolation, MARGIN, Targets, append, breakpoints, linear_keys, one_hemisphere, rotation_keys,
    times_f32,
};
use super::objects::{measure, rotation_values, translation_values};
use super::{NodeReport, node};
use crate::clip::{Channel, Interpolation, Property};
use crate::error::GltfError;

/// The camera: a node looking down its -Z at the target, keyed adaptively (linear
/// positions, slerp rotations), and its report.
pub(super) fn camera(
    scene: &Scene,
    doc: &mut Document,
    animation: &mut AnimationWriter,
    targets: Targets,
) -> Result<(Index<gj::Node>, NodeReport), GltfError> {
    let Targets { duration, tol, angle, interpolation } = targets;
    let world = |w: f64| {
        let c = scene.camera(w);
        let fwd = (c.target - c.eye).normalize_or(DVec3::NEG_Z);
        let up = if fwd.cross(DVec3::Y).length_squared() < 1e-12 { DVec3::Z } else { DVec3::Y };
        let right = fwd.cross(up).normalize();
        let up = right.cross(fwd);
        (c.eye, DQuat::from_mat3(&DMat3::from_cols(right, up, -fwd)).normalize())
    };
    // A camera riding on an object is keyed in its frame (the node sits under the object's
    // frame node): `R_p⁻¹ (eye - t_p)`, `R_p⁻¹ R`.
    let parent = scene.camera_parent();
    let cam = |w: f64| {
        let (eye, rot) = world(w);
        match parent {
            Some(p) => {
                let f = scene.animator.pose_at(p, w);
                let back = f.rotation.inverse();
                (back * (eye - f.translation), (back * rot).normalize())
            }
            None => (eye, rot),
        }
    };
    let breaks = breakpoints(scene.camera_breaks(duration), duration);
    let mut ckeys: Vec<Key<3>> = Vec::new();
    let mut crkeys: Vec<Key<4>> = Vec::new();
    let nlerp_too = interpolation == KeyInterpolation::Linear;
    for piece in breaks.windows(2) {
        let (a, b) = (piece[0], piece[1]);
        append(&mut ckeys, &linear_keys(&|w| cam(w).0, a, b, MARGIN * tol));
        append(&mut crkeys, &rotation_keys(&|w| cam(w).1, a, b, MARGIN * angle, nlerp_too));
    }
    one_hemisphere(&mut crkeys);
    let fov = scene.camera(0.0).fov_deg;
    let camera = doc.root.push(gj::Camera {
        name: None,
        orthographic: None,
        perspective: Some(gj::camera::Perspective {
            aspect_ratio: Some(16.0 / 9.0),
            yfov: fov.to_radians() as f32,
            zfar: None,
            znear: 0.05,
            extensions: None,
            extras: Default::default(),
        }),
        type_: gltf::json::validation::Checked::Valid(gj::camera::Type::Perspective),
        extensions: None,
        extras: Default::default(),
    });
    let (eye0, rot0) = cam(0.0);
    let mut n = node("camera", eye0, rot0, None);
    n.camera = Some(camera);
    let me = doc.root.push(n);
    let animated = ckeys.len() > 2 || crkeys.len() > 2 || {
        let (e1, r1) = cam(duration);
        (e1 - eye0).length() > 1e-12 || angle_between(r1, rot0) > 1e-12
    };
    let (mut max_d, mut max_a) = (0.0f64, 0.0f64);
    if animated {
        let err = |e| GltfError::invalid("<export>", "camera", e);
        let tc = Channel::new(
            me.value(),
            Property::Translation,
            Interpolation::Linear,
            times_f32(&ckeys),
            translation_values(&ckeys, false),
            3,
        )
        .map_err(err)?;
        let rc = Channel::new(
            me.value(),
            Property::Rotation,
            Interpolation::Linear,
            times_f32(&crkeys),
            rotation_values(&crkeys),
            4,
        )
        .map_err(err)?;
        animation.add(doc, me, &tc);
        animation.add(doc, me, &rc);
        (max_d, max_a) = measure(&cam, &tc, Some(&rc));
    }
    let report = NodeReport {
        name: "camera".into(),
        translation_keys: if animated { ckeys.len() } else { 0 },
        exact: false,
        rotation_keys: if animated { crkeys.len() } else { 0 },
        max_distance: max_d,
        max_angle_deg: max_a.to_degrees(),
    };
    Ok((me, report))
}
