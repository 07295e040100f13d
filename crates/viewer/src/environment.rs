//! Image-based lighting from an environment kinema makes itself: a procedural studio sky,
//! prefiltered on the CPU at start-up into the three inputs of the split-sum approximation
//! (Karis, "Real Shading in Unreal Engine 4", 2013).
//!
//! - **Irradiance** as nine spherical-harmonic coefficients (Ramamoorthi & Hanrahan, "An
//!   Efficient Representation for Irradiance Environment Maps", 2001):
//!   `L_lm = ∫ L(ω) Y_lm(ω) dω` by quadrature, convolved with the clamped cosine
//!   (`Â₀ = π, Â₁ = 2π/3, Â₂ = π/4`) and divided by π, so the shader's diffuse radiance is
//!   `albedo · Σ c_lm Y_lm(n)`.
//! - **Prefiltered specular** radiance in a cube map whose mip level `k` holds roughness
//!   `k / (levels − 1)`: `Σ L(l) (n·l) / Σ (n·l)` over GGX-distributed half vectors with
//!   `n = v = r` (Hammersley points).
//! - **The BRDF table** `(A, B)` over `(n·v, roughness)` such that the specular reflectance
//!   is `F₀ A + B`: `A = ∫ (1 − Fc) G_vis`, `B = ∫ Fc G_vis` with `Fc = (1 − v·h)⁵` and
//!   `G_vis = G (v·h) / ((n·h)(n·v))`, Smith–Schlick `G` with `k = α / 2`, `α = roughness²`.
//!
//! The sky is sampled analytically, never from a texture, so no level aliases another.

use glam::Vec3;
use rayon::prelude::*;

/// A procedural sky: a vertical gradient from the ground through the horizon to the zenith,
/// plus a soft sun glow. Linear RGB radiance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    /// Radiance straight up.
    pub zenith: Vec3,
    /// Radiance at the horizon.
    pub horizon: Vec3,
    /// Radiance straight down.
    pub ground: Vec3,
    /// Direction towards the sun (unit).
    pub sun: Vec3,
    /// Peak radiance of the sun's glow (a `cos⁶⁴` lobe, about 12° wide).
    pub sun_color: Vec3,
}

impl Default for Sky {
    /// A neutral studio sky: bright above, grey at the horizon, dark below.
    fn default() -> Self {
        Sky {
            zenith: Vec3::new(0.55, 0.62, 0.75),
            horizon: Vec3::new(0.5, 0.5, 0.5),
            ground: Vec3::new(0.09, 0.085, 0.08),
            sun: Vec3::new(0.4, 1.0, 0.3).normalize(),
            sun_color: Vec3::new(6.0, 5.7, 5.2),
        }
    }
}

impl Sky {
    /// Radiance arriving from direction `d` (unit).
    #[must_use]
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        let y = d.y.clamp(-1.0, 1.0);
        let base = if y >= 0.0 {
            self.horizon.lerp(self.zenith, y.sqrt())
        } else {
            self.horizon.lerp(self.ground, (-y).powf(0.4))
        };
        base + self.sun_color * d.dot(self.sun).max(0.0).powi(64)
    }
}

/// The real spherical harmonics of bands 0–2 at unit direction `d` (the order the shader
/// uses: `Y00, Y1-1, Y10, Y11, Y2-2, Y2-1, Y20, Y21, Y22`).
#[must_use]
pub fn sh9_basis(d: Vec3) -> [f32; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        0.282_095,
        0.488_603 * y,
        0.488_603 * z,
        0.488_603 * x,
        1.092_548 * x * y,
        1.092_548 * y * z,
        0.315_392 * (3.0 * z * z - 1.0),
        1.092_548 * x * z,
        0.546_274 * (x * x - y * y),
    ]
}

/// The cube map face directions, in wgpu's layer order `+X, −X, +Y, −Y, +Z, −Z`, of the
/// texel at `(s, t)` in `[−1, 1]` (s right, t down on the face).
#[must_use]
pub fn cube_direction(face: usize, s: f32, t: f32) -> Vec3 {
    let d = match face {
        0 => Vec3::new(1.0, -t, -s),
        1 => Vec3::new(-1.0, -t, s),
        2 => Vec3::new(s, 1.0, t),
        3 => Vec3::new(s, -1.0, -t),
        4 => Vec3::new(s, -t, 1.0),
        _ => Vec3::new(-s, -t, -1.0),
    };
    d.normalize()
}

/// The `i`-th of `n` Hammersley points in the unit square.
fn hammersley(i: u32, n: u32) -> (f32, f32) {
    (i as f32 / n as f32, i.reverse_bits() as f32 * 2.328_306_4e-10)
}

/// A GGX-distributed half vector around `n` for roughness `α = roughness²`.
fn ggx_half(xi: (f32, f32), n: Vec3, alpha: f32) -> Vec3 {
    let phi = std::f32::consts::TAU * xi.0;
    let cos_theta = ((1.0 - xi.1) / (1.0 + (alpha * alpha - 1.0) * xi.1)).max(0.0).sqrt();
    let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    let h = Vec3::new(phi.cos() * sin_theta, phi.sin() * sin_theta, cos_theta);
    let up = if n.z.abs() < 0.999 { Vec3::Z } else { Vec3::X };
    let tx = up.cross(n).normalize();
    let ty = n.cross(tx);
    (tx * h.x + ty * h.y + n * h.z).normalize()
}

/// The environment's lighting inputs, ready to upload.
#[derive(Clone, Debug)]
pub struct Ibl {
    /// Irradiance coefficients (see the module docs), RGB per basis function.
    pub sh: [Vec3; 9],
    /// Edge of the specular cube's level 0, texels.
    pub face_size: u32,
    /// Specular mip levels: `specular[level][face]` is that face's texels, row-major,
    /// linear RGB radiance.
    pub specular: Vec<[Vec<Vec3>; 6]>,
    /// Edge of the BRDF table.
    pub brdf_size: u32,
    /// The BRDF table, row `j` roughness `(j + ½) / size`, column `i` `n·v = (i + ½) / size`:
    /// `(A, B)`.
    pub brdf: Vec<[f32; 2]>,
}

/// Samples per texel of the specular prefilter and per entry of the BRDF table.
pub const IBL_SAMPLES: u32 = 256;

impl Ibl {
    /// Prefilters `sky` into a cube of `face_size` texels (halving per level down to 4) and
    /// a BRDF table of `brdf_size²` entries.
    #[must_use]
    pub fn new(sky: &Sky, face_size: u32, brdf_size: u32) -> Ibl {
        let levels = (face_size.max(4) / 4).ilog2() + 1;
        let specular = (0..levels)
            .map(|level| {
                let size = (face_size >> level).max(1);
                let roughness = level as f32 / (levels - 1).max(1) as f32;
                let faces: Vec<Vec<Vec3>> = (0..6)
                    .into_par_iter()
                    .map(|face| {
                        (0..size * size)
                            .map(|k| {
                                let s = ((k % size) as f32 + 0.5) / size as f32 * 2.0 - 1.0;
                                let t = ((k / size) as f32 + 0.5) / size as f32 * 2.0 - 1.0;
                                prefiltered(sky, cube_direction(face, s, t), roughness)
                            })
                            .collect()
                    })
                    .collect();
                let mut it = faces.into_iter();
                std::array::from_fn(|_| it.next().expect("six faces"))
            })
            .collect();
        let brdf = (0..brdf_size * brdf_size)
            .into_par_iter()
            .map(|k| {
                let n_dot_v = ((k % brdf_size) as f32 + 0.5) / brdf_size as f32;
                let roughness = ((k / brdf_size) as f32 + 0.5) / brdf_size as f32;
                brdf_integral(n_dot_v, roughness)
            })
            .collect();
        Ibl { sh: irradiance_sh(sky), face_size, specular, brdf_size, brdf }
    }

    /// Diffuse radiance for unit albedo at normal `n` (what the shader computes).
    #[must_use]
    pub fn irradiance(&self, n: Vec3) -> Vec3 {
        sh9_basis(n).iter().zip(&self.sh).map(|(y, c)| *c * *y).sum()
    }
}

/// `Σ L(l)(n·l) / Σ (n·l)` over GGX half vectors around `n = v` for `roughness`.
fn prefiltered(sky: &Sky, n: Vec3, roughness: f32) -> Vec3 {
    if roughness <= 0.0 {
        return sky.radiance(n);
    }
    let alpha = roughness * roughness;
    let (mut sum, mut weight) = (Vec3::ZERO, 0.0);
    for i in 0..IBL_SAMPLES {
        let h = ggx_half(hammersley(i, IBL_SAMPLES), n, alpha);
        let l = 2.0 * n.dot(h) * h - n;
        let n_dot_l = n.dot(l);
        if n_dot_l > 0.0 {
            sum += sky.radiance(l) * n_dot_l;
            weight += n_dot_l;
        }
    }
    if weight > 0.0 { sum / weight } else { sky.radiance(n) }
}

/// The split-sum BRDF terms `(A, B)` at `n·v` and `roughness` (module docs).
#[must_use]
pub fn brdf_integral(n_dot_v: f32, roughness: f32) -> [f32; 2] {
    let v = Vec3::new((1.0 - n_dot_v * n_dot_v).max(0.0).sqrt(), 0.0, n_dot_v);
    let alpha = roughness * roughness;
    let k = alpha / 2.0;
    let g1 = |x: f32| x / (x * (1.0 - k) + k);
    let (mut a, mut b) = (0.0, 0.0);
    for i in 0..IBL_SAMPLES {
        let h = ggx_half(hammersley(i, IBL_SAMPLES), Vec3::Z, alpha);
        let l = 2.0 * v.dot(h) * h - v;
        let (n_dot_l, n_dot_h, v_dot_h) = (l.z.max(0.0), h.z.max(0.0), v.dot(h).max(0.0));
        if n_dot_l > 0.0 {
            let g_vis = g1(n_dot_v) * g1(n_dot_l) * v_dot_h / (n_dot_h * n_dot_v).max(1e-6);
            let fc = (1.0 - v_dot_h).powi(5);
            a += (1.0 - fc) * g_vis;
            b += fc * g_vis;
        }
    }
    [a / IBL_SAMPLES as f32, b / IBL_SAMPLES as f32]
}

/// The sky's irradiance as SH9 coefficients (module docs), by midpoint quadrature on a
/// 128 × 256 latitude–longitude grid.
fn irradiance_sh(sky: &Sky) -> [Vec3; 9] {
    let (rows, cols) = (128u32, 256u32);
    let mut l = [Vec3::ZERO; 9];
    let (d_theta, d_phi) = (std::f32::consts::PI / rows as f32, std::f32::consts::TAU / cols as f32);
    for r in 0..rows {
        let theta = (r as f32 + 0.5) * d_theta;
        let (st, ct) = theta.sin_cos();
        for c in 0..cols {
            let phi = (c as f32 + 0.5) * d_phi;
            let d = Vec3::new(st * phi.cos(), ct, st * phi.sin());
            let radiance = sky.radiance(d) * (st * d_theta * d_phi);
            for (acc, y) in l.iter_mut().zip(sh9_basis(d)) {
                *acc += radiance * y;
            }
        }
    }
    let band = [1.0, 2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 0.25, 0.25, 0.25, 0.25, 0.25];
    std::array::from_fn(|i| l[i] * band[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `(1/π) ∫ L(l) max(n·l, 0) dl` by brute force (the irradiance divided by π).
    fn cosine_integral(sky: &Sky, n: Vec3) -> Vec3 {
        let (rows, cols) = (256u32, 512u32);
        let mut sum = Vec3::ZERO;
        let (dt, dp) = (std::f32::consts::PI / rows as f32, std::f32::consts::TAU / cols as f32);
        for r in 0..rows {
            let theta = (r as f32 + 0.5) * dt;
            for c in 0..cols {
                let phi = (c as f32 + 0.5) * dp;
                let d = Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
                sum += sky.radiance(d) * n.dot(d).max(0.0) * theta.sin() * dt * dp;
            }
        }
        sum / std::f32::consts::PI
    }

    #[test]
    fn a_uniform_sky_gives_its_radiance_back() {
        let c = Vec3::new(0.3, 0.5, 0.7);
        let sky = Sky { zenith: c, horizon: c, ground: c, sun_color: Vec3::ZERO, ..Sky::default() };
        let ibl = Ibl::new(&sky, 8, 8);
        for n in [Vec3::Y, Vec3::NEG_Y, Vec3::new(1.0, 1.0, 0.0).normalize()] {
            assert!(ibl.irradiance(n).abs_diff_eq(c, 2e-3), "{n}: {}", ibl.irradiance(n));
        }
        for level in &ibl.specular {
            for face in level {
                assert!(face.iter().all(|t| t.abs_diff_eq(c, 1e-4)));
            }
        }
    }

    #[test]
    fn sh_irradiance_matches_the_cosine_integral() {
        let sky = Sky::default();
        let ibl = Ibl::new(&sky, 8, 8);
        let top = cosine_integral(&sky, Vec3::Y).max_element();
        for n in [Vec3::Y, Vec3::NEG_Y, Vec3::X, Vec3::new(0.3, 0.8, -0.5).normalize(), sky.sun] {
            let (sh, brute) = (ibl.irradiance(n), cosine_integral(&sky, n));
            // Nine coefficients hold irradiance to a few per cent of its range (R&H 2001).
            assert!((sh - brute).abs().max_element() < 0.06 * top, "{n}: {sh} vs {brute}");
        }
    }

    #[test]
    fn cube_faces_cover_their_axes() {
        let axes = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];
        for (f, axis) in axes.iter().enumerate() {
            assert!(cube_direction(f, 0.0, 0.0).abs_diff_eq(*axis, 1e-6));
        }
        // wgpu/Vulkan's face selection: on +Z, s runs along +x and t along −y.
        assert!(cube_direction(4, 1.0, 0.0).x > 0.0 && cube_direction(4, 0.0, 1.0).y < 0.0);
    }

    /// `(A, B)` by brute-force quadrature over the light hemisphere (no importance sampling):
    /// `∫ (1 − Fc, Fc) · D G / (4 (n·v)) dl`, the same microfacet BRDF with `F₀ = 1`.
    fn brdf_quadrature(n_dot_v: f32, roughness: f32) -> [f32; 2] {
        let v = Vec3::new((1.0 - n_dot_v * n_dot_v).sqrt(), 0.0, n_dot_v);
        let alpha = roughness * roughness;
        let (a2, k) = (alpha * alpha, alpha / 2.0);
        let g1 = |x: f32| x / (x * (1.0 - k) + k);
        let (rows, cols) = (600u32, 600u32);
        let (dt, dp) = (std::f32::consts::FRAC_PI_2 / rows as f32, std::f32::consts::TAU / cols as f32);
        let (mut a, mut b) = (0.0f64, 0.0f64);
        for r in 0..rows {
            let theta = (r as f32 + 0.5) * dt;
            for c in 0..cols {
                let phi = (c as f32 + 0.5) * dp;
                let l = Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
                let h = (l + v).normalize();
                let d = a2 / (std::f32::consts::PI * (h.z * h.z * (a2 - 1.0) + 1.0).powi(2));
                let f = d * g1(n_dot_v) * g1(l.z) / (4.0 * n_dot_v) * theta.sin() * dt * dp;
                let fc = (1.0 - v.dot(h).max(0.0)).powi(5);
                a += f64::from(f * (1.0 - fc));
                b += f64::from(f * fc);
            }
        }
        [a as f32, b as f32]
    }

    #[test]
    fn brdf_table_matches_quadrature_and_the_smooth_limit() {
        for &(nv, r) in &[(0.5f32, 0.5f32), (0.9, 0.9), (1.0, 0.3), (0.3, 1.0), (0.2, 0.6)] {
            let [a, b] = brdf_integral(nv, r);
            let [qa, qb] = brdf_quadrature(nv, r);
            assert!(a >= 0.0 && b >= 0.0 && a + b <= 1.0 + 1e-3, "{nv} {r}: {a} {b}");
            assert!(
                (a - qa).abs() < 0.03 && (b - qb).abs() < 0.02,
                "{nv} {r}: ({a}, {b}) vs quadrature ({qa}, {qb})"
            );
        }
        // A mirror reflects everything: A + B = 1.
        let [a, b] = brdf_integral(0.8, 0.02);
        assert!((a + b - 1.0).abs() < 0.02, "{a} {b}");
    }

    #[test]
    fn rougher_levels_blur_the_sun() {
        let sky = Sky::default();
        let ibl = Ibl::new(&sky, 32, 8);
        let peak =
            |level: &[Vec<Vec3>; 6]| level.iter().flatten().map(|t| t.max_element()).fold(0.0f32, f32::max);
        let peaks: Vec<f32> = ibl.specular.iter().map(peak).collect();
        assert_eq!(peaks.len(), 4);
        assert!(peaks.windows(2).all(|w| w[1] < w[0]), "{peaks:?}");
    }
}
