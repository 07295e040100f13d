// Meshes: glTF metallic-roughness PBR (lighting.wgsl), deformed per instance.
//
// Deformation, per instance (`deform`): morph targets first (the weighted POSITION, NORMAL
// and TANGENT deltas added), then skinning (Σ w_i J_i over JOINTS_0/1, WEIGHTS_0/1, the
// weights already normalized), then the instance's model matrix — identity for a skinned
// glTF mesh, whose node transform the specification says to ignore.
//
// Shading: base colour = factor × texture (sRGB) × COLOR_0; MASK discards under the cutoff;
// single-sided materials lose their back faces (culled by the pipeline when opaque, so the
// opaque shader never discards and depth can be tested early; discarded otherwise),
// double-sided ones flip the normal; the normal
// map (tangent space, scaled) perturbs the interpolated normal; metallic (B) and roughness
// (G), occlusion (R) and emissive textures times their factors; every texture through its
// own UV set and KHR_texture_transform. Unlit materials output the base colour. The output
// is tone mapped (PBR Neutral) and the sRGB target encodes it.

// (Globals: see globals.wgsl; lighting: lighting.wgsl.)

struct Material {
    base_color: vec4<f32>,
    emissive: vec4<f32>,
    // metallic, roughness, normal scale, occlusion strength
    params: vec4<f32>,
    // alpha mode (0 opaque, 1 mask, 2 blend), cutoff, double-sided, unlit
    alpha: vec4<f32>,
    // UV set of base colour, metallic-roughness, normal, occlusion
    sets: vec4<u32>,
    // UV set of emissive, has a normal map, which slots have textures (bit k: slot k, in the
    // order base colour, metallic-roughness, normal, occlusion, emissive)
    sets2: vec4<u32>,
    // Two rows of each slot's texture transform
    uv: array<vec4<f32>, 10>,
};
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var base_tex: texture_2d<f32>;
@group(1) @binding(2) var base_smp: sampler;
@group(1) @binding(3) var mr_tex: texture_2d<f32>;
@group(1) @binding(4) var mr_smp: sampler;
@group(1) @binding(5) var normal_tex: texture_2d<f32>;
@group(1) @binding(6) var normal_smp: sampler;
@group(1) @binding(7) var occlusion_tex: texture_2d<f32>;
@group(1) @binding(8) var occlusion_smp: sampler;
@group(1) @binding(9) var emissive_tex: texture_2d<f32>;
@group(1) @binding(10) var emissive_smp: sampler;

// Joint matrices as affine 3×4s: a `mat3x4`'s columns are the matrix's top three rows, so
// `vec4(p, 1.0) * m` is the transformed point.
@group(2) @binding(0) var<storage, read> joints: array<mat3x4<f32>>;
@group(2) @binding(1) var<storage, read> morph_weights: array<f32>;
@group(2) @binding(2) var<storage, read> morph_deltas: array<vec4<f32>>;

struct VertexIn {
    @builtin(vertex_index) index: u32,
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // xy: TEXCOORD_0, zw: TEXCOORD_1
    @location(2) uvs: vec4<f32>,
    @location(3) color: vec4<f32>,
    @location(4) m0: vec4<f32>,
    @location(5) m1: vec4<f32>,
    @location(6) m2: vec4<f32>,
    @location(7) m3: vec4<f32>,
    @location(8) tangent: vec4<f32>,
    @location(11) joints0: vec4<u32>,
    @location(12) weights0: vec4<f32>,
    @location(13) joints1: vec4<u32>,
    @location(14) weights1: vec4<f32>,
    // [first joint + 1 (0: none), first delta, first weight, targets]
    @location(15) deform: vec4<u32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) uv1: vec2<f32>,
    @location(5) tangent: vec4<f32>,
};

struct Deformed {
    world: vec4<f32>,
    normal: vec3<f32>,
    tangent: vec3<f32>,
};

fn deform(v: VertexIn) -> Deformed {
    let model = mat4x4<f32>(v.m0, v.m1, v.m2, v.m3);
    // The normal matrix: the cofactor matrix det · (M⁻¹)ᵀ, sign-corrected (instance::normal_matrix).
    let c0 = v.m0.xyz;
    let c1 = v.m1.xyz;
    let c2 = v.m2.xyz;
    let cof = mat3x3<f32>(cross(c1, c2), cross(c2, c0), cross(c0, c1));
    let normal_m = cof * sign(dot(c0, cross(c1, c2)) + 1e-30);
    var position = v.position;
    var normal = v.normal;
    var tangent = v.tangent.xyz;
    let targets = v.deform.w;
    for (var t = 0u; t < targets; t = t + 1u) {
        let w = morph_weights[v.deform.z + t];
        let d = v.deform.y + 3u * (v.index * targets + t);
        position = position + w * morph_deltas[d].xyz;
        normal = normal + w * morph_deltas[d + 1u].xyz;
        tangent = tangent + w * morph_deltas[d + 2u].xyz;
    }
    var local = vec4<f32>(position, 1.0);
    // Weights summing to zero leave the vertex at its bind position (as the CPU reference).
    let weight_sum = dot(v.weights0, vec4<f32>(1.0)) + dot(v.weights1, vec4<f32>(1.0));
    if (v.deform.x > 0u && weight_sum > 0.0) {
        let b = v.deform.x - 1u;
        let skin = joints[b + v.joints0.x] * v.weights0.x + joints[b + v.joints0.y] * v.weights0.y
            + joints[b + v.joints0.z] * v.weights0.z + joints[b + v.joints0.w] * v.weights0.w
            + joints[b + v.joints1.x] * v.weights1.x + joints[b + v.joints1.y] * v.weights1.y
            + joints[b + v.joints1.z] * v.weights1.z + joints[b + v.joints1.w] * v.weights1.w;
        local = vec4<f32>(local * skin, 1.0);
        normal = vec4<f32>(normal, 0.0) * skin;
        tangent = vec4<f32>(tangent, 0.0) * skin;
    }
    let m3 = mat3x3<f32>(model[0].xyz, model[1].xyz, model[2].xyz);
    return Deformed(model * local, normal_m * normal, m3 * tangent);
}

// The deformed vertex seen through `view_proj` (the camera's, or the key light's).
fn vertex_out(v: VertexIn, view_proj: mat4x4<f32>) -> VertexOut {
    let d = deform(v);
    var out: VertexOut;
    out.clip = view_proj * d.world;
    out.world = d.world.xyz;
    out.normal = d.normal;
    out.uv = v.uvs.xy;
    out.uv1 = v.uvs.zw;
    out.color = v.color;
    // The bitangent sign flips with a mirroring model matrix (the normal matrix's sign
    // correction already keeps the normal outward).
    let m = mat3x3<f32>(v.m0.xyz, v.m1.xyz, v.m2.xyz);
    out.tangent = vec4<f32>(d.tangent, v.tangent.w * sign(determinant(m)));
    return out;
}

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    return vertex_out(v, globals.view_proj);
}

// Texture slot k's coordinates: its UV set through its transform.
fn slot_uv(k: u32, uv_set: u32, in: VertexOut) -> vec2<f32> {
    let uv = select(in.uv, in.uv1, uv_set == 1u);
    let a = material.uv[2u * k];
    let b = material.uv[2u * k + 1u];
    return vec2<f32>(dot(a.xyz, vec3<f32>(uv, 1.0)), dot(b.xyz, vec3<f32>(uv, 1.0)));
}

// Whether slot k has a texture: untextured slots skip the sample (a uniform branch, which
// lavapipe skips whole; textures are the dearest part of its fragment shading).
fn has_texture(k: u32) -> bool {
    return (material.sets2.z & (1u << k)) != 0u;
}

fn base_color(in: VertexOut) -> vec4<f32> {
    var t = vec4<f32>(1.0);
    if (has_texture(0u)) {
        t = textureSample(base_tex, base_smp, slot_uv(0u, material.sets.x, in));
    }
    return material.base_color * t * in.color;
}

// Masked and blended materials (and any single-sided one drawn without culling): the alpha
// test and the back-face test discard.
@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    if (!front && material.alpha.z < 0.5) {
        discard;
    }
    var base = base_color(in);
    let mode = material.alpha.x;
    if (mode > 0.5 && mode < 1.5) {
        if (base.a < material.alpha.y) {
            discard;
        }
        base.a = 1.0;
    } else if (mode < 0.5) {
        base.a = 1.0;
    }
    return shade(in, front, base);
}

// Opaque materials: no discard (their back faces are culled by the pipeline when
// single-sided), so the depth test can run before the shader and skip hidden fragments.
@fragment
fn fs_opaque(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var base = base_color(in);
    base.a = 1.0;
    return shade(in, front, base);
}

// The lit colour of a fragment of base colour `base` (alpha already resolved).
fn shade(in: VertexOut, front: bool, base: vec4<f32>) -> vec4<f32> {
    if (material.alpha.w > 0.5) {
        return vec4<f32>(tone_map(base.rgb), base.a);
    }
    var ng = normalize(in.normal);
    if (!front) {
        ng = -ng;
    }
    var n = ng;
    let t_len = length(in.tangent.xyz);
    if (material.sets2.y == 1u && t_len > 1e-6) {
        var t = in.tangent.xyz / t_len;
        t = normalize(t - ng * dot(ng, t));
        var sgn = in.tangent.w;
        if (!front) {
            sgn = -sgn;
        }
        let b = cross(ng, t) * select(1.0, -1.0, sgn < 0.0);
        let s = material.params.z;
        let tn = textureSample(normal_tex, normal_smp, slot_uv(2u, material.sets.z, in)).xyz * 2.0 - 1.0;
        n = normalize(t * tn.x * s + b * tn.y * s + ng * tn.z);
    }
    var mr = vec4<f32>(1.0);
    if (has_texture(1u)) {
        mr = textureSample(mr_tex, mr_smp, slot_uv(1u, material.sets.y, in));
    }
    let metallic = clamp(material.params.x * mr.b, 0.0, 1.0);
    let roughness = clamp(material.params.y * mr.g, 0.03, 1.0);
    var occlusion = 1.0;
    if (has_texture(3u)) {
        let ao_tex = textureSample(occlusion_tex, occlusion_smp, slot_uv(3u, material.sets.w, in)).r;
        occlusion = 1.0 + material.params.w * (ao_tex - 1.0);
    }
    var emissive = material.emissive.rgb;
    if (has_texture(4u)) {
        emissive = emissive * textureSample(emissive_tex, emissive_smp, slot_uv(4u, material.sets2.x, in)).rgb;
    }
    var s: Surface;
    s.albedo = base.rgb * (1.0 - metallic);
    s.f0 = mix(vec3<f32>(0.04), base.rgb, metallic);
    s.roughness = roughness;
    s.occlusion = occlusion;
    s.n = n;
    s.v = normalize(globals.eye.xyz - in.world);
    let key = -normalize(globals.light_dir.xyz);
    var color = brdf_light(s, key, globals.light_color.rgb) * shadow_visibility(in.world, ng);
    let count = u32(globals.shadow.w);
    for (var i = 0u; i < count; i = i + 1u) {
        var l: vec3<f32>;
        let radiance = punctual(i, in.world, &l);
        color = color + brdf_light(s, l, radiance);
    }
    color = color + brdf_environment(s) + emissive;
    return vec4<f32>(tone_map(color), base.a);
}

// The shadow pass: the same deformation seen from the key light.
@vertex
fn vs_shadow(v: VertexIn) -> VertexOut {
    return vertex_out(v, globals.shadow_view_proj);
}

// The shadow of opaque materials: the deformed position alone (no fragment stage reads
// anything else, and what the position does not need is compiled away).
@vertex
fn vs_shadow_depth(v: VertexIn) -> @builtin(position) vec4<f32> {
    return globals.shadow_view_proj * deform(v).world;
}

// Masked and blended materials cast the shadow of their opaque parts.
@fragment
fn fs_shadow(in: VertexOut) {
    let mode = material.alpha.x;
    if (mode > 0.5) {
        let cutoff = select(0.5, material.alpha.y, mode < 1.5);
        if (base_color(in).a < cutoff) {
            discard;
        }
    }
}
