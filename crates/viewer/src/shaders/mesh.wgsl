// Lit meshes: a key light (Lambert + Blinn-Phong highlight) plus ambient, base colour
// factor × base colour texture × vertex colour. Two-sided: back faces use the flipped normal.
// Output is linear; the sRGB render target encodes it.

// (Globals: see globals.wgsl.)

struct Material {
    base_color: vec4<f32>,
};
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var base_tex: texture_2d<f32>;
@group(1) @binding(2) var base_sampler: sampler;

struct VertexIn {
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
    let world = model * vec4<f32>(v.position, 1.0);
    var out: VertexOut;
    out.clip = globals.view_proj * world;
    out.world = world.xyz;
    out.normal = normal_m * v.normal;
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
