// The ground: a disc at the ground height that receives the key light's shadow (darkening
// what is behind it) and carries an anti-aliased grid that fades with distance. It writes
// no depth, so the overlay lines on it never z-fight.

// (Globals: see globals.wgsl; lighting: lighting.wgsl.)

struct GroundOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_ground(@builtin(vertex_index) i: u32) -> GroundOut {
    let corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0));
    let g = globals.ground;
    let p = vec3<f32>(g.x + corners[i].x * g.w, g.y, g.z + corners[i].y * g.w);
    var out: GroundOut;
    out.clip = globals.view_proj * vec4<f32>(p, 1.0);
    out.world = p;
    return out;
}

// Coverage of grid lines `step` apart, about one pixel wide, at planar coordinates `p`;
// lines closer than a few pixels fade out instead of aliasing into moiré.
fn grid_coverage(p: vec2<f32>, step: f32) -> f32 {
    let c = p / step;
    let w = fwidth(c);
    let d = abs(fract(c - 0.5) - 0.5) / max(w, vec2<f32>(1e-6));
    let dense = 1.0 - smoothstep(0.15, 0.4, max(w.x, w.y));
    return (1.0 - min(min(d.x, d.y), 1.0)) * dense;
}

@fragment
fn fs_ground(in: GroundOut) -> @location(0) vec4<f32> {
    let g = globals.ground;
    let r = length(in.world.xz - g.xz) / g.w;
    let fade = 1.0 - smoothstep(0.15, 0.6, r);
    let shade = (1.0 - shadow_visibility(in.world, vec3<f32>(0.0, 1.0, 0.0))) * 0.55 * (1.0 - smoothstep(0.5, 1.0, r));
    var grid = 0.0;
    var rgb = vec3<f32>(0.0);
    if (globals.grid.y > 0.5) {
        let step = globals.grid.x;
        let minor = grid_coverage(in.world.xz, step) * 0.22;
        let major = grid_coverage(in.world.xz, step * 10.0) * 0.45;
        let axis_x = 1.0 - min(abs(in.world.z) / max(fwidth(in.world.z), 1e-6), 1.0);
        let axis_z = 1.0 - min(abs(in.world.x) / max(fwidth(in.world.x), 1e-6), 1.0);
        let axis = max(axis_x, axis_z) * 0.6;
        grid = max(max(minor, major), axis) * fade;
        rgb = vec3<f32>(0.33, 0.35, 0.42);
    }
    let a = 1.0 - (1.0 - shade) * (1.0 - grid);
    if (a <= 0.001) {
        discard;
    }
    return vec4<f32>(rgb * grid / a, a);
}
