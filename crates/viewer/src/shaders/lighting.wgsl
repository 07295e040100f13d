// Lighting inputs (bind group 3) and the functions every lit surface uses: the shadow map
// lookup (3×3 PCF), the environment (split-sum IBL), the GGX BRDF of glTF's
// metallic-roughness model (specification, Appendix B), and the tone mapper (Khronos PBR
// Neutral).

@group(3) @binding(0) var env_specular: texture_cube<f32>;
@group(3) @binding(1) var env_sampler: sampler;
@group(3) @binding(2) var brdf_lut: texture_2d<f32>;
@group(3) @binding(3) var shadow_map: texture_depth_2d;
@group(3) @binding(4) var shadow_sampler: sampler_comparison;

const PI: f32 = 3.14159265;

// Where world point `p` (geometric normal `n`, offset along it by a texel against acne) lies
// in the shadow map: uv and depth; x < 0 outside the map (or with shadows off).
fn shadow_coords(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    if (globals.light_dir.w < 0.5) {
        return vec3<f32>(-1.0);
    }
    let c = globals.shadow_view_proj * vec4<f32>(p + n * globals.shadow.z * 1.5, 1.0);
    let ndc = c.xyz / c.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if (any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || ndc.z > 1.0) {
        return vec3<f32>(-1.0);
    }
    return vec3<f32>(uv, ndc.z - 0.001);
}

// One bilinear comparison tap (2×2 PCF): the ground's cheap lookup.
fn shadow_visibility_fast(p: vec3<f32>, n: vec3<f32>) -> f32 {
    let s = shadow_coords(p, n);
    if (s.x < 0.0) {
        return 1.0;
    }
    return textureSampleCompareLevel(shadow_map, shadow_sampler, s.xy, s.z);
}

// 1 lit, 0 in shadow, for world point `p` with geometric normal `n`; 1 outside the map. Four bilinear comparison taps half a texel
// apart: a smooth 3×3-texel PCF footprint at a third of nine taps' cost (lavapipe).
fn shadow_visibility(p: vec3<f32>, n: vec3<f32>) -> f32 {
    let s = shadow_coords(p, n);
    if (s.x < 0.0) {
        return 1.0;
    }
    let h = 0.5 / f32(textureDimensions(shadow_map).x);
    let lit = textureSampleCompareLevel(shadow_map, shadow_sampler, s.xy + vec2<f32>(-h, -h), s.z)
        + textureSampleCompareLevel(shadow_map, shadow_sampler, s.xy + vec2<f32>(h, -h), s.z)
        + textureSampleCompareLevel(shadow_map, shadow_sampler, s.xy + vec2<f32>(-h, h), s.z)
        + textureSampleCompareLevel(shadow_map, shadow_sampler, s.xy + vec2<f32>(h, h), s.z);
    return lit * 0.25;
}

// Diffuse radiance for unit albedo at normal n, from the SH9 coefficients.
fn irradiance(n: vec3<f32>) -> vec3<f32> {
    let s = globals.sh;
    return max(vec3<f32>(0.0),
        s[0].rgb * 0.282095
        + s[1].rgb * 0.488603 * n.y + s[2].rgb * 0.488603 * n.z + s[3].rgb * 0.488603 * n.x
        + s[4].rgb * 1.092548 * n.x * n.y + s[5].rgb * 1.092548 * n.y * n.z
        + s[6].rgb * 0.315392 * (3.0 * n.z * n.z - 1.0)
        + s[7].rgb * 1.092548 * n.x * n.z + s[8].rgb * 0.546274 * (n.x * n.x - n.y * n.y));
}

struct Surface {
    albedo: vec3<f32>,
    f0: vec3<f32>,
    roughness: f32,
    occlusion: f32,
    n: vec3<f32>,
    v: vec3<f32>,
};

// GGX normal distribution × height-correlated Smith visibility × Schlick Fresnel, with
// Lambert diffuse, for one light of radiance `radiance` arriving along -l.
fn brdf_light(s: Surface, l: vec3<f32>, radiance: vec3<f32>) -> vec3<f32> {
    let n_dot_l = dot(s.n, l);
    if (n_dot_l <= 0.0) {
        return vec3<f32>(0.0);
    }
    let h = normalize(l + s.v);
    let n_dot_v = max(dot(s.n, s.v), 1e-4);
    let n_dot_h = max(dot(s.n, h), 0.0);
    let v_dot_h = max(dot(s.v, h), 0.0);
    let a = max(s.roughness * s.roughness, 1e-3);
    let a2 = a * a;
    let dd = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    let d = a2 / (PI * dd * dd);
    let gv = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
    let gl = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
    let vis = 0.5 / max(gv + gl, 1e-6);
    let f = s.f0 + (vec3<f32>(1.0) - s.f0) * pow(1.0 - v_dot_h, 5.0);
    let diffuse = (vec3<f32>(1.0) - f) * s.albedo / PI;
    return (diffuse + f * d * vis) * radiance * n_dot_l;
}

// The environment's diffuse and specular light (split sum), scaled by its intensity.
fn brdf_environment(s: Surface) -> vec3<f32> {
    let n_dot_v = clamp(dot(s.n, s.v), 1e-4, 1.0);
    let r = reflect(-s.v, s.n);
    let lod = s.roughness * (globals.viewport.w - 1.0);
    let prefiltered = textureSampleLevel(env_specular, env_sampler, r, lod).rgb;
    let ab = textureSampleLevel(brdf_lut, env_sampler, vec2<f32>(n_dot_v, s.roughness), 0.0).rg;
    let specular = prefiltered * (s.f0 * ab.x + ab.y);
    let diffuse = irradiance(s.n) * s.albedo;
    return (diffuse + specular) * s.occlusion * globals.light_color.a;
}

// KHR_lights_punctual: the radiance arriving from light i at p, and its direction (towards
// the light) in `l_out`.
fn punctual(i: u32, p: vec3<f32>, l_out: ptr<function, vec3<f32>>) -> vec3<f32> {
    let light = globals.lights[i];
    let kind = light.direction.w;
    if (kind < 0.5) {
        *l_out = -normalize(light.direction.xyz);
        return light.color.rgb;
    }
    let to_light = light.position.xyz - p;
    let d2 = max(dot(to_light, to_light), 1e-8);
    let l = to_light * inverseSqrt(d2);
    *l_out = l;
    var att = 1.0 / d2;
    let range = light.position.w;
    if (range > 0.0) {
        let q = sqrt(d2) / range;
        att = att * clamp(1.0 - q * q * q * q, 0.0, 1.0);
    }
    if (kind > 1.5) {
        let cd = dot(normalize(light.direction.xyz), -l);
        let t = clamp(cd * light.cone.x + light.cone.y, 0.0, 1.0);
        att = att * t * t;
    }
    return light.color.rgb * att;
}

// Khronos PBR Neutral tone mapping (https://github.com/KhronosGroup/ToneMapping), after the
// exposure.
fn tone_map(c_in: vec3<f32>) -> vec3<f32> {
    let c = c_in * globals.eye.w;
    let start = 0.76;
    let desaturation = 0.15;
    let x = min(c.r, min(c.g, c.b));
    let offset = select(0.04, x - 6.25 * x * x, x < 0.08);
    var color = c - offset;
    let peak = max(color.r, max(color.g, color.b));
    if (peak < start) {
        return color;
    }
    let d = 1.0 - start;
    let new_peak = 1.0 - d * d / (peak + d - start);
    color = color * (new_peak / peak);
    let g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return mix(color, vec3<f32>(new_peak), g);
}
