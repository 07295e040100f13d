//! How a frame is looked at when the command line says so: a camera given by eye, target and
//! vertical field of view (+Y up, as glTF and three.js use), a background colour, and which
//! of a glTF file's animations plays — so a frame can be matched in another viewer.

use glam::Vec3;

use crate::content::FrameData;

/// Overrides of the content's own view. `None` fields keep what the content chooses.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Look {
    /// Camera position.
    pub eye: Option<Vec3>,
    /// Point looked at.
    pub target: Option<Vec3>,
    /// Vertical field of view, degrees.
    pub fov_deg: Option<f32>,
    /// Background, linear RGB in 0..1.
    pub background: Option<Vec3>,
    /// The glTF animation to play (name or index); `None` plays the file's default.
    pub animation: Option<String>,
    /// The glTF file's own camera to look through (name or index).
    pub camera: Option<String>,
}

impl Look {
    /// Whether the camera is overridden.
    #[must_use]
    pub fn sets_camera(&self) -> bool {
        self.eye.is_some() || self.target.is_some() || self.fov_deg.is_some()
    }

    /// Applies the overrides to a built frame: its camera (fields not given keep the frame's,
    /// near and far planes refitted) and background.
    pub fn apply(&self, frame: &mut FrameData) {
        if self.sets_camera() {
            let c = frame.camera;
            let eye = self.eye.unwrap_or(c.eye);
            let target = self.target.unwrap_or(c.target);
            let radius = (c.far / 4.0 - (c.eye - c.target).length()).max(1e-6);
            frame.camera = crate::Camera {
                ortho: c.ortho.filter(|_| self.fov_deg.is_none()),
                ..crate::Camera::look_at(eye, target, self.fov_deg.unwrap_or(c.fov_deg), radius)
            };
        }
        if let Some(b) = self.background {
            frame.background = b;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_only_what_is_given() {
        let mut f = FrameData::default();
        let before = f.camera;
        Look::default().apply(&mut f);
        assert_eq!(f.camera, before);
        let look = Look {
            eye: Some(Vec3::new(0.0, 1.0, 3.0)),
            fov_deg: Some(30.0),
            background: Some(Vec3::ONE),
            ..Look::default()
        };
        look.apply(&mut f);
        assert_eq!(
            (f.camera.eye, f.camera.target, f.camera.fov_deg),
            (Vec3::new(0.0, 1.0, 3.0), before.target, 30.0)
        );
        assert_eq!(f.background, Vec3::ONE);
    }
}
