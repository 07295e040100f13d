//! Writes kinema's own models, `assets/models/*.glb`: the built-in shapes (arrow, paper plane,
//! car, cube, sphere) built from primitives and written as glTF binaries.
//!
//! `cargo run --example make_models` (a test regenerates them and compares the bytes).

use kinema::anim::Shape;
use kinema::gltf::shape_glb;

/// The file name and colour (linear RGB) of each model.
pub const MODELS: [(Shape, &str, [f32; 3]); 5] = [
    (Shape::Arrow, "arrow.glb", [0.9, 0.35, 0.1]),
    (Shape::PaperPlane, "paper_plane.glb", [0.95, 0.95, 0.9]),
    (Shape::Car, "car.glb", [0.8, 0.1, 0.1]),
    (Shape::Cube, "cube.glb", [0.2, 0.5, 0.9]),
    (Shape::Sphere, "sphere.glb", [0.3, 0.8, 0.4]),
];

fn main() -> std::io::Result<()> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models");
    std::fs::create_dir_all(&dir)?;
    for (shape, name, color) in MODELS {
        let bytes = shape_glb(shape, color);
        std::fs::write(dir.join(name), &bytes)?;
        println!("wrote assets/models/{name} ({} bytes)", bytes.len());
    }
    Ok(())
}
