// Overlay lines (curves, keys, control polygons, frames): each segment one instance, drawn
// as a screen-space quad `viewport.z` pixels wide with an anti-aliased edge, depth-tested
// against the meshes. Segments crossing the near plane are clipped to it first.

// (Globals: see globals.wgsl.)

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
    // Signed distance across the line, pixels.
    @location(1) across: f32,
};

@vertex
fn vs_main(
    @builtin(vertex_index) i: u32,
    @location(0) a: vec3<f32>,
    @location(1) a_color: vec4<f32>,
    @location(2) b: vec3<f32>,
    @location(3) b_color: vec4<f32>,
) -> LineOut {
    var ca = globals.view_proj * vec4<f32>(a, 1.0);
    var cb = globals.view_proj * vec4<f32>(b, 1.0);
    var out: LineOut;
    if (ca.z < 0.0 && cb.z < 0.0) {
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
        return out;
    }
    if (ca.z < 0.0) {
        ca = mix(ca, cb, ca.z / (ca.z - cb.z));
    } else if (cb.z < 0.0) {
        cb = mix(cb, ca, cb.z / (cb.z - ca.z));
    }
    let half_size = globals.viewport.xy * 0.5;
    let sa = ca.xy / ca.w * half_size;
    let sb = cb.xy / cb.w * half_size;
    var dir = sb - sa;
    let len = length(dir);
    dir = select(vec2<f32>(1.0, 0.0), dir / len, len > 1e-5);
    let nrm = vec2<f32>(-dir.y, dir.x);
    // Corners: (end, side) for two triangles.
    let ends = array<f32, 6>(0.0, 0.0, 1.0, 1.0, 0.0, 1.0);
    let sides = array<f32, 6>(-1.0, 1.0, -1.0, -1.0, 1.0, 1.0);
    let end = ends[i];
    let side = sides[i];
    let half_width = globals.viewport.z * 0.5 + 0.5;
    let c = mix(ca, cb, end);
    let s = mix(sa, sb, end) + nrm * side * half_width + dir * (end * 2.0 - 1.0) * half_width * 0.5;
    out.clip = vec4<f32>(s / half_size * c.w, c.z, c.w);
    out.color = mix(a_color, b_color, end);
    out.across = side * half_width;
    return out;
}

@fragment
fn fs_main(in: LineOut) -> @location(0) vec4<f32> {
    let coverage = clamp(globals.viewport.z * 0.5 + 0.5 - abs(in.across), 0.0, 1.0);
    return vec4<f32>(in.color.rgb, in.color.a * coverage);
}

// The ground grid: plain one-pixel lines (a line list), alpha-blended so they fade.
struct GridOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_grid(@location(0) position: vec3<f32>, @location(1) color: vec4<f32>) -> GridOut {
    var out: GridOut;
    out.clip = globals.view_proj * vec4<f32>(position, 1.0);
    out.color = color;
    return out;
}

@fragment
fn fs_grid(in: GridOut) -> @location(0) vec4<f32> {
    return in.color;
}
