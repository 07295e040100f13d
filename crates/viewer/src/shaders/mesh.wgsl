// Lit meshes: a key light (Lambert + Blinn-Phong highlight) plus ambient, base colour
// factor × base colour texture × vertex colour. Two-sided: back faces use the flipped normal.
// Output is linear; the sRGB render target encodes it.
//
// Deformation, per instance (`deform`): morph targets first (the weighted POSITION and NORMAL
// deltas added), then skinning (Σ w_i J_i over JOINTS_0/1, WEIGHTS_0/1, the weights already
// normalized), then the instance's model matrix — identity for a skinned glTF mesh, whose
// node transform the specification says to ignore.

// (Globals: see globals.wgsl.)

struct Material {
    base_color: vec4<f32>,
};
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var base_tex: texture_2d<f32>;
@group(1) @binding(2) var base_sampler: sampler;

@group(2) @binding(0) var<storage, read> joints: array<mat4x4<f32>>;
@group(2) @binding(1) var<storage, read> morph_weights: array<f32>;
@group(2) @binding(2) var<storage, read> morph_deltas: array<vec4<f32>>;

struct VertexIn {
    @builtin(vertex_index) index: u32,
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) m0: vec4<f32>,
    @location(5) m1: vec4<f32>,
    @location(6) m2: vec4<f32>,
    @location(7) m3: vec4<f32>,
    @location(8) n0: vec4<f32>,
    @location(9) n1: vec4<f32>,
    @location(10) n2: vec4<f32>,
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
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    let model = mat4x4<f32>(v.m0, v.m1, v.m2, v.m3);
    let normal_m = mat3x3<f32>(v.n0.xyz, v.n1.xyz, v.n2.xyz);
    var position = v.position;
    var normal = v.normal;
    let targets = v.deform.w;
    for (var t = 0u; t < targets; t = t + 1u) {
        let w = morph_weights[v.deform.z + t];
        let d = v.deform.y + 2u * (v.index * targets + t);
        position = position + w * morph_deltas[d].xyz;
        normal = normal + w * morph_deltas[d + 1u].xyz;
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
        local = skin * local;
        normal = (skin * vec4<f32>(normal, 0.0)).xyz;
    }
    let world = model * local;
    var out: VertexOut;
    out.clip = globals.view_proj * world;
    out.world = world.xyz;
    out.normal = normal_m * normal;
    out.uv = v.uv;
    out.color = v.color;
    return out;
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let base = material.base_color * textureSample(base_tex, base_sampler, in.uv) * in.color;
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    let l = -normalize(globals.light_dir.xyz);
    let ambient = globals.light_color.a;
    let diffuse = max(dot(n, l), 0.0);
    let view = normalize(globals.eye.xyz - in.world);
    let h = normalize(l + view);
    let spec = pow(max(dot(n, h), 0.0), 48.0) * 0.25 * step(0.0, diffuse);
    let lit = base.rgb * (ambient + diffuse * (1.0 - ambient)) * globals.light_color.rgb
        + spec * globals.light_color.rgb;
    return vec4<f32>(lit, 1.0);
}
