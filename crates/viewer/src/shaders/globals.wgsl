// Shared by every pipeline (prepended to each shader by renderer.rs): camera, lights, the
// environment's irradiance and the ground, bind group 0. Layout: `renderer::Globals`.

struct PunctualLight {
    // xyz: position (point, spot), w: range (0: infinite)
    position: vec4<f32>,
    // xyz: direction the light travels (directional, spot), w: 0 directional, 1 point, 2 spot
    direction: vec4<f32>,
    // rgb: colour × intensity
    color: vec4<f32>,
    // x: spot angle scale, y: spot angle offset (KHR_lights_punctual's smooth cone)
    cone: vec4<f32>,
};

struct Globals {
    view_proj: mat4x4<f32>,
    shadow_view_proj: mat4x4<f32>,
    // xyz: eye, w: exposure
    eye: vec4<f32>,
    // xyz: direction the key light travels, w: 1 when it casts shadows
    light_dir: vec4<f32>,
    // rgb: key light colour × intensity, a: environment intensity
    light_color: vec4<f32>,
    // width, height (pixels), line width (pixels), specular mip levels
    viewport: vec4<f32>,
    // xyz: ground centre (y: its height), w: its radius
    ground: vec4<f32>,
    // The part of the ground drawn (where shadows fall): x0, z0, x1, z1
    ground_rect: vec4<f32>,
    // z: shadow map texel size (world units), w: punctual light count
    shadow: vec4<f32>,
    // Irradiance SH9 (environment.rs), rgb
    sh: array<vec4<f32>, 9>,
    lights: array<PunctualLight, 8>,
};
@group(0) @binding(0) var<uniform> globals: Globals;
