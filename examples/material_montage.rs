//! Renders the Khronos material test models with kinema's renderer and tiles them into one
//! picture (the README's montage):
//!
//! `cargo run --example material_montage -- assets/figures/materials.png`
//!
//! The models are read from `assets/models/khronos`
//! (not shipped with it; their licences are listed there). Each is framed by the viewer's
//! default orbit over its animated bounds, whatever its scale.

use std::path::{Path, PathBuf};

use kinema::viewer::{Content, Headless, Overlays};

const MODELS: [&str; 9] = [
    "DamagedHelmet",
    "MetalRoughSpheresNoTextures",
    "NormalTangentMirrorTest",
    "AlphaBlendModeTest",
    "TextureTransformMultiTest",
    "EmissiveStrengthTest",
    "UnlitTest",
    "TextureSettingsTest",
    "VertexColorTest",
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).map_or_else(|| PathBuf::from("materials.png"), PathBuf::from);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/khronos");
    let (w, h, cols) = (320u32, 240u32, 3u32);
    let mut headless = Headless::new(w, h)?;
    let rows = (MODELS.len() as u32).div_ceil(cols);
    let mut montage = image::RgbaImage::new(w * cols, h * rows);
    for (i, name) in MODELS.iter().enumerate() {
        let file = root.join(name).join("glTF-Binary").join(format!("{name}.glb"));
        let mut content = Content::load(&file)?;
        for warning in headless.load(&content) {
            eprintln!("warning: {warning}");
        }
        let overlays =
            Overlays { curve: false, keys: false, control: false, frames: false, speed: false, grid: true };
        let img = headless.render(&mut content, 0.0, overlays, None)?;
        let (x, y) = (i as u32 % cols * w, i as u32 / cols * h);
        image::imageops::replace(&mut montage, &img, i64::from(x), i64::from(y));
        eprintln!("{name}: done");
    }
    montage.save(&out)?;
    eprintln!("wrote {}", out.display());
    Ok(())
}
