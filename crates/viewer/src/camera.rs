//! Cameras: a perspective (or orthographic) view, and an orbit controller for the mouse.
//!
//! Right-handed, `+Y` up, wgpu clip space (depth `0..1`). [`Camera::project`] maps a world
//! point to pixel coordinates with the same matrices the shaders use, which the render
//! tests use to find objects in pictures.

use glam::{Mat4, Vec3, Vec4Swizzles};

/// A perspective camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Up direction (need not be exactly perpendicular to the view).
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub fov_deg: f32,
    /// Near plane distance.
    pub near: f32,
    /// Far plane distance.
    pub far: f32,
    /// Orthographic half-height (glTF's `ymag`) instead of the perspective `fov_deg`.
    pub ortho: Option<f32>,
}

impl Camera {
    /// A camera at `eye` looking at `target`, with near/far planes fitted to `scene_radius`
    /// at any scale: the far plane beyond everything within `scene_radius` of the target, the
    /// near plane a thousandth of that (a 32-bit float depth buffer keeps the precision).
    pub fn look_at(eye: Vec3, target: Vec3, fov_deg: f32, scene_radius: f32) -> Camera {
        let d = ((eye - target).length() + scene_radius.abs()).max(1e-6);
        let up = if (target - eye).normalize_or_zero().cross(Vec3::Y).length_squared() < 1e-8 {
            Vec3::Z
        } else {
            Vec3::Y
        };
        Camera { eye, target, up, fov_deg, near: d * 1e-3, far: d * 4.0, ortho: None }
    }

    /// The view matrix (world to eye).
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }

    /// The projection for a viewport of aspect ratio `aspect` (width / height).
    pub fn projection(&self, aspect: f32) -> Mat4 {
        // wgpu's clip space: depth 0..1, y up (the D3D convention).
        if let Some(h) = self.ortho {
            let w = h * aspect.max(1e-6);
            return glam::camera::rh::proj::directx::orthographic(-w, w, -h, h, self.near, self.far);
        }
        glam::camera::rh::proj::directx::perspective(
            self.fov_deg.to_radians(),
            aspect.max(1e-6),
            self.near,
            self.far,
        )
    }

    /// Projection times view.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    /// The pixel `(x, y)` (origin top left) where world point `p` appears in a
    /// `width × height` image, or `None` behind the camera or outside the view.
    pub fn project(&self, p: Vec3, width: u32, height: u32) -> Option<(f32, f32)> {
        let clip = self.view_proj(width as f32 / height as f32) * p.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.xyz() / clip.w;
        if ndc.x.abs() > 1.0 || ndc.y.abs() > 1.0 || !(0.0..=1.0).contains(&ndc.z) {
            return None;
        }
        Some(((ndc.x + 1.0) * 0.5 * width as f32, (1.0 - ndc.y) * 0.5 * height as f32))
    }

    /// The ray through pixel `(x, y)` of a `width × height` image: its origin and its
    /// direction (not unit), in world space, as [`Self::view_proj`] sees it.
    pub fn ray(&self, x: f32, y: f32, width: u32, height: u32) -> (Vec3, Vec3) {
        let aspect = width as f32 / height as f32;
        let (nx, ny) = (2.0 * x / width as f32 - 1.0, 1.0 - 2.0 * y / height as f32);
        let f = (self.target - self.eye).normalize();
        let r = f.cross(self.up).normalize();
        let u = r.cross(f);
        match self.ortho {
            Some(h) => (self.eye + r * (nx * h * aspect) + u * (ny * h), f),
            None => {
                let t = (0.5 * self.fov_deg.to_radians()).tan();
                (self.eye, f + r * (nx * t * aspect) + u * (ny * t))
            }
        }
    }

    /// The point seen at pixel `(x, y)` in the plane that faces the camera through `p`: where
    /// a drag in the screen plane takes `p` (`None` when that plane is behind the camera).
    pub fn screen_plane_point(&self, p: Vec3, x: f32, y: f32, width: u32, height: u32) -> Option<Vec3> {
        let (o, d) = self.ray(x, y, width, height);
        let f = (self.target - self.eye).normalize();
        let s = (p - o).dot(f) / d.dot(f);
        (s > 0.0).then(|| o + d * s)
    }
}

/// Orbit/pan/zoom around a target point, driven by mouse deltas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// The point orbited.
    pub target: Vec3,
    /// Distance from the target.
    pub distance: f32,
    /// Angle around `+Y`, radians.
    pub yaw: f32,
    /// Elevation, radians, kept inside `(-π/2, π/2)`.
    pub pitch: f32,
}

impl Orbit {
    /// An orbit that frames a sphere of `radius` around `center`, whatever its size (a
    /// 0.7 mm sphere and a 1 km terrain fill the view alike).
    pub fn framing(center: Vec3, radius: f32) -> Orbit {
        Orbit { target: center, distance: radius.max(1e-6) * 2.6, yaw: 0.6, pitch: 0.45 }
    }

    /// An orbit looking from `eye` at `target`.
    pub fn from_eye(eye: Vec3, target: Vec3) -> Orbit {
        let d = eye - target;
        let distance = d.length().max(1e-3);
        Orbit { target, distance, yaw: d.x.atan2(d.z), pitch: (d.y / distance).clamp(-1.0, 1.0).asin() }
    }

    /// The eye position.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + Vec3::new(sy * cp, sp, cy * cp) * self.distance
    }

    /// Rotates by a mouse drag of `(dx, dy)` pixels.
    pub fn rotate(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-1.55, 1.55);
    }

    /// Pans by a drag of `(dx, dy)` pixels in a viewport `height` pixels tall.
    pub fn pan(&mut self, dx: f32, dy: f32, height: f32, fov_deg: f32) {
        let eye = self.eye();
        let fwd = (self.target - eye).normalize();
        let right = fwd.cross(Vec3::Y).normalize_or_zero();
        let up = right.cross(fwd);
        let per_pixel = 2.0 * self.distance * (fov_deg.to_radians() * 0.5).tan() / height.max(1.0);
        self.target += (-right * dx + up * dy) * per_pixel;
    }

    /// Zooms by `steps` wheel notches (positive: closer).
    pub fn zoom(&mut self, steps: f32) {
        self.distance = (self.distance * 0.88f32.powf(steps)).clamp(1e-6, 1e9);
    }

    /// The camera for this orbit.
    pub fn camera(&self, fov_deg: f32, scene_radius: f32) -> Camera {
        Camera::look_at(self.eye(), self.target, fov_deg, scene_radius)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_target_projects_to_the_centre() {
        let c = Camera::look_at(Vec3::new(3.0, 4.0, 10.0), Vec3::new(1.0, 0.0, 0.0), 45.0, 5.0);
        let (x, y) = c.project(Vec3::new(1.0, 0.0, 0.0), 320, 240).unwrap();
        assert!((x - 160.0).abs() < 1e-3 && (y - 120.0).abs() < 1e-3, "{x} {y}");
        assert!(c.project(Vec3::new(3.0, 4.0, 20.0), 320, 240).is_none(), "behind the eye");
        // Up in the world is up in the picture (smaller y).
        let (_, y_up) = c.project(Vec3::new(1.0, 0.5, 0.0), 320, 240).unwrap();
        assert!(y_up < y);
        // Right is right.
        let (x_r, _) = c.project(Vec3::new(1.5, 0.0, 0.0), 320, 240).unwrap();
        assert!(x_r > x);
    }

    #[test]
    fn framing_works_at_any_scale() {
        for radius in [3.5e-4f32, 1.0, 500.0] {
            let center = Vec3::new(1.0, 2.0, 3.0) * radius;
            let c = Orbit::framing(center, radius).camera(45.0, radius);
            // The sphere fills a good part of the view: its edge projects well off-centre
            // but inside the frame, and nothing of it is clipped by the near or far plane.
            let right = (c.target - c.eye).cross(c.up).normalize();
            let (x, _) = c.project(center + right * radius, 400, 400).unwrap();
            assert!(x > 260.0 && x < 400.0, "radius {radius}: edge at {x}");
            let dist = (c.eye - center).length();
            assert!(c.near < dist - radius && c.far > dist + radius, "{c:?}");
        }
    }

    #[test]
    fn orbit_round_trips_and_stays_upright() {
        let o = Orbit::from_eye(Vec3::new(2.0, 3.0, 5.0), Vec3::new(0.0, 1.0, 0.0));
        assert!(o.eye().abs_diff_eq(Vec3::new(2.0, 3.0, 5.0), 1e-5), "{}", o.eye());
        let mut o2 = o;
        o2.rotate(0.0, 1e6);
        assert!(o2.pitch < std::f32::consts::FRAC_PI_2);
        let d = o.distance;
        o2.zoom(1.0);
        assert!(o2.distance < d);
        let mut o3 = o;
        o3.pan(10.0, 0.0, 240.0, 45.0);
        assert!((o3.target - o.target).length() > 0.0);
        assert!((o3.distance - o.distance).abs() < 1e-6);
    }
}
