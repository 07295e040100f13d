// The ground: a disc at the ground height that catches the key light's shadow, darkening
// what is behind it (drawn only with shadows on, and only over the rectangle where shadows can
// fall: `ground_rect`, from the casters' bounds). It writes no depth, so the grid and the
// overlay lines on it never z-fight.

// (Globals: see globals.wgsl; lighting: lighting.wgsl.)

struct GroundOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_ground(@builtin(vertex_index) i: u32) -> GroundOut {
    let corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 0.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0));
    let g = globals.ground;
    let rect = globals.ground_rect;
    let xz = mix(rect.xy, rect.zw, corners[i]);
    let p = vec3<f32>(xz.x, g.y, xz.y);
    var out: GroundOut;
    out.clip = globals.view_proj * vec4<f32>(p, 1.0);
    out.world = p;
    return out;
}

@fragment
fn fs_ground(in: GroundOut) -> @location(0) vec4<f32> {
    let g = globals.ground;
    let r = length(in.world.xz - g.xz) / g.w;
    if (r >= 1.0) {
        discard;
    }
    let shade = (1.0 - shadow_visibility_fast(in.world, vec3<f32>(0.0, 1.0, 0.0))) * 0.55 * (1.0 - smoothstep(0.6, 1.0, r));
    if (shade <= 0.002) {
        discard;
    }
    return vec4<f32>(0.0, 0.0, 0.0, shade);
}
