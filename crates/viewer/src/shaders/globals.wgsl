// Shared by every pipeline (prepended to each shader by renderer.rs): the camera and the
// light, bind group 0.

struct Globals {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    light_dir: vec4<f32>,
    // rgb: light colour, a: ambient fraction
    light_color: vec4<f32>,
};
@group(0) @binding(0) var<uniform> globals: Globals;
