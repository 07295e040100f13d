//! Built-in model shapes as triangle meshes.
//!
//! Each [`Shape`] is built from primitives (boxes, cones, cylinders, spheres) with flat
//! normals for the faceted shapes and smooth normals for the sphere. Every shape faces `+Z`
//! (nose or front) with `+Y` up and fits in about a unit box around the origin, so a scene's
//! `scale` reads as a size in scene units. The glTF export writes these meshes and the viewer
//! draws them, so both show the same geometry.

use std::f32::consts::TAU;

use glam::Vec3;

use crate::authoring::scene::Shape;

/// An indexed triangle mesh: counter-clockwise front faces, unit normals.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<[f32; 3]>,
    /// Triangle list, three indices per triangle.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Axis-aligned bounds `(min, max)` of the positions (zero for an empty mesh).
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        if self.positions.is_empty() {
            return ([0.0; 3], [0.0; 3]);
        }
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for p in &self.positions {
            lo = lo.min(Vec3::from(*p));
            hi = hi.max(Vec3::from(*p));
        }
        (lo.into(), hi.into())
    }

    /// A flat-shaded triangle (own vertices, face normal).
    fn triangle(&mut self, a: Vec3, b: Vec3, c: Vec3) {
        let n = (b - a).cross(c - a).normalize_or_zero();
        let base = self.positions.len() as u32;
        for p in [a, b, c] {
            self.positions.push(p.into());
            self.normals.push(n.into());
        }
        self.indices.extend([base, base + 1, base + 2]);
    }

    /// A flat quad `a b c d` (counter-clockwise).
    fn quad(&mut self, a: Vec3, b: Vec3, c: Vec3, d: Vec3) {
        let n = (b - a).cross(c - a).normalize_or_zero();
        let base = self.positions.len() as u32;
        for p in [a, b, c, d] {
            self.positions.push(p.into());
            self.normals.push(n.into());
        }
        self.indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }

    /// An axis-aligned box.
    fn cuboid(&mut self, lo: Vec3, hi: Vec3) {
        let p = |x: bool, y: bool, z: bool| {
            Vec3::new(if x { hi.x } else { lo.x }, if y { hi.y } else { lo.y }, if z { hi.z } else { lo.z })
        };
        let (f, t) = (false, true);
        self.quad(p(t, f, f), p(t, t, f), p(t, t, t), p(t, f, t)); // +X
        self.quad(p(f, f, t), p(f, t, t), p(f, t, f), p(f, f, f)); // -X
        self.quad(p(f, t, f), p(f, t, t), p(t, t, t), p(t, t, f)); // +Y
        self.quad(p(f, f, t), p(f, f, f), p(t, f, f), p(t, f, t)); // -Y
        self.quad(p(f, f, t), p(t, f, t), p(t, t, t), p(f, t, t)); // +Z
        self.quad(p(t, f, f), p(f, f, f), p(f, t, f), p(t, t, f)); // -Z
    }

    /// A cylinder along `axis` (unit X, Y or Z) from `a` to `b` with radius `r`, faceted.
    fn cylinder(&mut self, a: Vec3, b: Vec3, r: f32, sides: u32) {
        let axis = (b - a).normalize();
        let (u, v) = axis.any_orthonormal_pair();
        let ring = |k: u32| {
            let phi = TAU * k as f32 / sides as f32;
            (u * phi.cos() + v * phi.sin()) * r
        };
        for k in 0..sides {
            let (p, q) = (ring(k), ring(k + 1));
            self.quad(a + p, a + q, b + q, b + p);
            self.triangle(b, b + p, b + q);
            self.triangle(a, a + q, a + p);
        }
    }

    /// A cone with its base circle at `base` and its apex at `apex`.
    fn cone(&mut self, base: Vec3, apex: Vec3, r: f32, sides: u32) {
        let axis = (apex - base).normalize();
        let (u, v) = axis.any_orthonormal_pair();
        let ring = |k: u32| {
            let phi = TAU * k as f32 / sides as f32;
            base + (u * phi.cos() + v * phi.sin()) * r
        };
        for k in 0..sides {
            let (p, q) = (ring(k), ring(k + 1));
            self.triangle(p, q, apex);
            self.triangle(base, q, p);
        }
    }

    /// A UV sphere with smooth normals.
    fn sphere(&mut self, center: Vec3, r: f32, rings: u32, segments: u32) {
        let base = self.positions.len() as u32;
        for i in 0..=rings {
            let theta = std::f32::consts::PI * i as f32 / rings as f32;
            for j in 0..=segments {
                let phi = TAU * j as f32 / segments as f32;
                let n = Vec3::new(theta.sin() * phi.sin(), theta.cos(), theta.sin() * phi.cos());
                self.positions.push((center + n * r).into());
                self.normals.push(n.into());
            }
        }
        let row = segments + 1;
        for i in 0..rings {
            for j in 0..segments {
                let (a, b) = (base + i * row + j, base + (i + 1) * row + j);
                if i > 0 {
                    self.indices.extend([a, b, a + 1]);
                }
                if i + 1 < rings {
                    self.indices.extend([a + 1, b, b + 1]);
                }
            }
        }
    }
}

impl Shape {
    /// Every built-in shape, in declaration order.
    pub const ALL: [Shape; 5] = [Shape::Arrow, Shape::Cube, Shape::Sphere, Shape::PaperPlane, Shape::Car];

    /// The shape's name as written in scenes (`Arrow`, `Cube`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Shape::Arrow => "Arrow",
            Shape::Cube => "Cube",
            Shape::Sphere => "Sphere",
            Shape::PaperPlane => "PaperPlane",
            Shape::Car => "Car",
        }
    }

    /// The shape's triangle mesh (nose along `+Z`, up `+Y`, about one unit across).
    pub fn mesh(self) -> Mesh {
        let mut m = Mesh::default();
        match self {
            Shape::Arrow => {
                m.cylinder(Vec3::new(0.0, 0.0, -0.5), Vec3::new(0.0, 0.0, 0.1), 0.08, 12);
                m.cone(Vec3::new(0.0, 0.0, 0.1), Vec3::new(0.0, 0.0, 0.5), 0.2, 16);
                // A fin on top shows the arrow's up direction (and so its roll).
                m.triangle(
                    Vec3::new(0.0, 0.08, -0.45),
                    Vec3::new(0.0, 0.08, -0.1),
                    Vec3::new(0.0, 0.3, -0.45),
                );
                m.triangle(
                    Vec3::new(0.0, 0.08, -0.45),
                    Vec3::new(0.0, 0.3, -0.45),
                    Vec3::new(0.0, 0.08, -0.1),
                );
            }
            Shape::Cube => m.cuboid(Vec3::splat(-0.5), Vec3::splat(0.5)),
            Shape::Sphere => m.sphere(Vec3::ZERO, 0.5, 16, 32),
            Shape::PaperPlane => {
                let nose = Vec3::new(0.0, 0.0, 0.5);
                let keel = Vec3::new(0.0, -0.12, -0.5);
                let tail = Vec3::new(0.0, 0.0, -0.5);
                let (left, right) = (Vec3::new(0.45, 0.04, -0.5), Vec3::new(-0.45, 0.04, -0.5));
                // Wings, both sides of each so the plane is visible from below.
                m.triangle(nose, left, tail);
                m.triangle(nose, tail, left);
                m.triangle(nose, tail, right);
                m.triangle(nose, right, tail);
                // The folded keel.
                m.triangle(nose, keel, tail);
                m.triangle(nose, tail, keel);
            }
            Shape::Car => {
                m.cuboid(Vec3::new(-0.3, -0.05, -0.5), Vec3::new(0.3, 0.15, 0.5));
                m.cuboid(Vec3::new(-0.25, 0.15, -0.3), Vec3::new(0.25, 0.35, 0.15));
                for (x, z) in [(0.3, 0.3), (-0.3, 0.3), (0.3, -0.3), (-0.3, -0.3)] {
                    let (a, b) = (
                        Vec3::new(x - 0.06_f32.copysign(x), -0.05, z),
                        Vec3::new(x + 0.04_f32.copysign(x), -0.05, z),
                    );
                    m.cylinder(a, b, 0.12, 12);
                }
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meshes_are_well_formed() {
        for s in Shape::ALL {
            let m = s.mesh();
            assert!(m.triangle_count() > 0, "{s:?}");
            assert_eq!(m.positions.len(), m.normals.len());
            assert_eq!(m.indices.len() % 3, 0);
            assert!(m.indices.iter().all(|&i| (i as usize) < m.positions.len()), "{s:?}");
            for n in &m.normals {
                assert!((Vec3::from(*n).length() - 1.0).abs() < 1e-5, "{s:?} normal {n:?}");
            }
            let (lo, hi) = m.bounds();
            for k in 0..3 {
                assert!(lo[k] >= -0.61 && hi[k] <= 0.61, "{s:?} bounds {lo:?} {hi:?}");
            }
        }
    }

    #[test]
    fn flat_faces_point_outwards() {
        // For the convex cube, every face normal points away from the centre.
        let m = Shape::Cube.mesh();
        for t in m.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(m.positions[t[k] as usize]));
            let n = (b - a).cross(c - a);
            assert!(n.dot((a + b + c) / 3.0) > 0.0);
        }
        // Sphere: normals equal the normalized position.
        let s = Shape::Sphere.mesh();
        for (p, n) in s.positions.iter().zip(&s.normals) {
            assert!((Vec3::from(*p) * 2.0 - Vec3::from(*n)).length() < 1e-5);
        }
    }

    fn signed_volume(m: &Mesh) -> f32 {
        m.indices
            .chunks(3)
            .map(|t| {
                let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(m.positions[t[k] as usize]));
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    #[test]
    fn closed_shapes_wind_outwards() {
        // Divergence theorem: counter-clockwise outward faces give the positive volume.
        assert!((signed_volume(&Shape::Cube.mesh()) - 1.0).abs() < 1e-5);
        let sphere = signed_volume(&Shape::Sphere.mesh());
        let exact = 4.0 / 3.0 * std::f32::consts::PI * 0.125;
        assert!(sphere > 0.95 * exact && sphere < exact, "{sphere} vs {exact}");
        for s in [Shape::Arrow, Shape::Car] {
            assert!(signed_volume(&s.mesh()) > 0.0, "{s:?}");
        }
        // The paper plane is two-sided: every face has its reverse.
        assert!(signed_volume(&Shape::PaperPlane.mesh()).abs() < 1e-6);
    }

    #[test]
    fn front_is_plus_z() {
        for s in [Shape::Arrow, Shape::PaperPlane] {
            let (lo, hi) = s.mesh().bounds();
            assert!(hi[2] >= 0.49 && lo[2] <= -0.49, "{s:?}");
        }
    }
}
