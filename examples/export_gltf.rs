//! Build a scene in code and export it as an animated glTF binary.
//!
//! `cargo run --example export_gltf [OUT.glb]` (default: a file in the temp folder)

use std::path::Path;

use glam::DVec3;
use kinema::anim::{
    CameraSpec, KeySpec, LightSpec, ModelSource, ObjectSpec, Orientation, PathSpec, Playback, Scene,
    SceneSpec, Shape, Timing,
};
use kinema::gltf::{ExportOptions, export_scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let keys = |dx: f64| {
        (0..6)
            .map(|i| KeySpec { time: i as f64, position: DVec3::new(i as f64 * 2.0, (i as f64).sin(), dx) })
            .collect::<Vec<_>>()
    };
    let object = |name: &str, dx: f64, timing: Timing| ObjectSpec {
        name: name.into(),
        model: ModelSource::Builtin(Shape::Arrow),
        scale: 1.0,
        color: None,
        path: PathSpec { keys: keys(dx), closed: false },
        timing,
        orientation: Orientation::default(),
        playback: Playback::default(),
        copies: None,
        clip: None,
        events: Vec::new(),
        parent: None,
        scale_keys: Vec::new(),
        roll_keys: Vec::new(),
    };
    let spec = SceneSpec {
        camera: CameraSpec::default(),
        light: LightSpec::default(),
        // Evenly spaced keys: the keyed translation is exported exactly as cubic splines;
        // constant speed is sampled adaptively to the tolerance.
        objects: vec![object("exact", 0.0, Timing::Keyed), object("constant", 2.0, Timing::ConstantSpeed)],
    };
    let scene = Scene::build(&spec, "<code>", Path::new("."))?;
    let exported =
        export_scene(&scene, &ExportOptions { tolerance: Some(1e-4), ..ExportOptions::default() })?;
    for n in &exported.report.nodes {
        println!(
            "{:>8}: {} translation keys{}, {} rotation keys, max error {:.2e} / {:.4}°",
            n.name,
            n.translation_keys,
            if n.exact { " (exact)" } else { "" },
            n.rotation_keys,
            n.max_distance,
            n.max_angle_deg
        );
    }
    let out = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("kinema-example.glb"));
    std::fs::write(&out, exported.glb())?;
    println!("wrote {}", out.display());
    Ok(())
}
