//! `kinema export`: a scene's motion as an animated glTF file.

use std::path::Path;

use kinema::gltf::{ExportOptions, export_scene_with_progress};
use kinema::output;

use crate::Failure;

/// `--interpolation` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum InterpolationArg {
    /// CUBICSPLINE translations, slerp rotations.
    Cubic,
    /// LINEAR translations; rotations valid under slerp and nlerp.
    Linear,
}

pub(crate) fn export(
    scene_file: &Path,
    output: &Path,
    options: ExportOptions,
    separate_bin: bool,
) -> Result<(), Failure> {
    let ext = output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let binary = match ext.as_deref() {
        Some("glb") => true,
        Some("gltf") => false,
        _ => {
            return Err(Failure::input(anyhow::anyhow!(
                "{}: the output must end in .glb or .gltf",
                output.display()
            )));
        }
    };
    if separate_bin && binary {
        return Err(Failure::input(anyhow::anyhow!("--separate-bin applies to .gltf output, not .glb")));
    }
    let scene = kinema::anim::Scene::load(scene_file).map_err(Failure::input)?;
    // A progress bar for exports long enough to wait for.
    let bar = indicatif::ProgressBar::new(scene.objects.len() as u64);
    if scene.objects.len() >= 1000 {
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} objects fitted {elapsed} (eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
    } else {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let exported = export_scene_with_progress(&scene, &options, &|done, _| bar.set_position(done as u64))
        .map_err(|e| Failure::input(anyhow::anyhow!("{}: {e}", scene_file.display())))?;
    bar.finish_and_clear();
    if binary {
        output::write_atomic_with(output, &[scene_file], &mut |w| exported.write_glb(w))?;
    } else if separate_bin {
        let bin_path = output.with_extension("bin");
        let bin_name = bin_path.file_name().and_then(|n| n.to_str()).unwrap_or("buffer.bin").to_string();
        let (json, bin) = exported.gltf_with_bin(&bin_name);
        output::write_atomic(&bin_path, bin, &[scene_file])?;
        output::write_atomic(output, &json, &[scene_file])?;
    } else {
        output::write_atomic(output, &exported.gltf_embedded(), &[scene_file])?;
    }
    let r = &exported.report;
    let (tk, rk): (usize, usize) =
        r.nodes.iter().fold((0, 0), |(a, b), n| (a + n.translation_keys, b + n.rotation_keys));
    let worst_d = r.nodes.iter().map(|n| n.max_distance).fold(0.0, f64::max);
    let worst_a = r.nodes.iter().map(|n| n.max_angle_deg).fold(0.0, f64::max);
    eprintln!(
        "wrote {}: {} nodes animated over {:.3} s ({}); {tk} translation keys, {rk} rotation keys; \
         measured max error {worst_d:.3e} (tolerance {:.3e}), {worst_a:.4}° (tolerance {}°)",
        output.display(),
        r.nodes.len(),
        r.duration,
        r.duration_reason,
        r.tolerance,
        r.angle_deg
    );
    for c in &r.characters {
        eprintln!(
            "  {:<16} clip: {} channels, {} keys{} (measured max {:.2e}, {:.4}°)",
            c.name,
            c.channels,
            c.keys,
            if c.exact { " copied exactly" } else { "" },
            c.max_distance,
            c.max_angle_deg
        );
    }
    if r.nodes.len() <= 20 {
        for n in &r.nodes {
            eprintln!(
                "  {:<16} translation {:>5} keys{} (max {:.2e}), rotation {:>5} keys (max {:.4}°)",
                n.name,
                n.translation_keys,
                if n.exact { " exact" } else { "" },
                n.max_distance,
                n.rotation_keys,
                n.max_angle_deg
            );
        }
    }
    Ok(())
}
