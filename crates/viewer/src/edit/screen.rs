//! The screen math of editing: where the camera shows things, and where a drag of the cursor
//! takes a point (in the plane facing the camera, or along an axis).

use glam::{DVec3, Vec3};

use crate::camera::Camera;

/// What the camera shows the edit through: the camera drawn last and the window's size.
#[derive(Clone, Copy, Debug)]
pub struct View {
    /// The camera.
    pub camera: Camera,
    /// Window width, pixels.
    pub width: u32,
    /// Window height, pixels.
    pub height: u32,
}

impl View {
    pub(super) fn project(&self, p: DVec3) -> Option<(f32, f32)> {
        self.camera.project(p.as_vec3(), self.width, self.height)
    }
}

/// The point of the line through `p` along `axis` nearest the ray through pixel `cursor`:
/// where a one-axis drag takes `p` (`None` when the axis points along the view ray).
///
/// With the line `p + a s` and the ray `o + d t`, `w = p - o`, the nearest point has
/// `s = ((a·d)(d·w) - (d·d)(a·w)) / ((a·a)(d·d) - (a·d)²)`.
pub fn axis_point(view: &View, p: Vec3, axis: Vec3, cursor: (f32, f32)) -> Option<Vec3> {
    let (o, d) = view.camera.ray(cursor.0, cursor.1, view.width, view.height);
    let w = p - o;
    let (aa, ad, dd) = (axis.dot(axis), axis.dot(d), d.dot(d));
    let denom = aa * dd - ad * ad;
    if denom <= 1e-6 * aa * dd {
        return None;
    }
    let s = (ad * d.dot(w) - dd * axis.dot(w)) / denom;
    Some(p + axis * s)
}

/// The world point the screen-plane drag of `p` to pixel `cursor` reaches: on the ray
/// through the cursor, in the plane through `p` that faces the camera.
pub fn drag_point(view: &View, p: Vec3, cursor: (f32, f32)) -> Option<Vec3> {
    view.camera.screen_plane_point(p, cursor.0, cursor.1, view.width, view.height)
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// A camera 10 in front of the origin, 800 × 600.
    pub(in crate::edit) fn view() -> View {
        View {
            camera: Camera::look_at(Vec3::new(0.0, 0.0, 10.0), Vec3::ZERO, 45.0, 10.0),
            width: 800,
            height: 600,
        }
    }

    #[test]
    fn a_screen_plane_drag_keeps_depth_and_lands_under_the_cursor() {
        let v = view();
        let p = Vec3::new(1.0, 0.5, -2.0);
        let (x, y) = v.camera.project(p, v.width, v.height).unwrap();
        // Unprojecting where it is gives it back.
        assert!((drag_point(&v, p, (x, y)).unwrap() - p).length() < 1e-4);
        // Dragged 100 px right: it stays in its plane facing the camera (z = -2 here), and
        // appears under the cursor.
        let q = drag_point(&v, p, (x + 100.0, y)).unwrap();
        assert!((q.z - p.z).abs() < 1e-4 && q.x > p.x && (q.y - p.y).abs() < 1e-4, "{q}");
        let (qx, qy) = v.camera.project(q, v.width, v.height).unwrap();
        assert!((qx - x - 100.0).abs() < 0.01 && (qy - y).abs() < 0.01);
        // 100 px at 12 units from the eye with a 45° view 600 px tall is 12 tan(22.5°) / 3.
        let want = 12.0 * (22.5f32).to_radians().tan() / 3.0;
        assert!((q.x - p.x - want).abs() < 1e-3, "{} vs {want}", q.x - p.x);
    }

    #[test]
    fn a_one_axis_drag_follows_the_cursor_along_the_axis_only() {
        let v = view();
        let p = Vec3::new(1.0, 0.5, -2.0);
        let (x, y) = v.camera.project(p, v.width, v.height).unwrap();
        // Along x: the same as the screen-plane drag for a sideways move (x is in the plane).
        let q = axis_point(&v, p, Vec3::X, (x + 100.0, y)).unwrap();
        let r = drag_point(&v, p, (x + 100.0, y)).unwrap();
        assert!((q - r).length() < 1e-3, "{q} vs {r}");
        // Moving the cursor up barely moves a point along x (the nearest point of the axis
        // to a ray that passes above it: a perspective shift under 5% of the screen-plane move).
        let q = axis_point(&v, p, Vec3::X, (x, y - 80.0)).unwrap();
        let plane = drag_point(&v, p, (x, y - 80.0)).unwrap();
        assert!((q - p).length() < 0.05 * (plane - p).length(), "{q}");
        // Along y, a diagonal move changes y only, and upward.
        let q = axis_point(&v, p, Vec3::Y, (x + 30.0, y - 50.0)).unwrap();
        assert!(q.x == p.x && q.z == p.z && q.y > p.y, "{q}");
        // An axis along the view ray through the point has no nearest point to pick.
        let through = (p - v.camera.eye).normalize();
        assert!(axis_point(&v, p, through, (x, y)).is_none());
    }
}
