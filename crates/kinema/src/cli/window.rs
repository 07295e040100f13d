//! `kinema view` and `kinema render`: the window and headless rendering (feature `viewer`).

use std::path::PathBuf;

use kinema::output;

use crate::Failure;

/// The camera, background and animation flags of `view` and `render`.
#[derive(Clone, Debug, Default, clap::Args)]
pub(crate) struct LookArgs {
    /// Camera position, `X,Y,Z` (+Y up).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    eye: Option<String>,
    /// Point the camera looks at, `X,Y,Z`.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    target: Option<String>,
    /// Vertical field of view, degrees.
    #[arg(long, value_name = "DEG")]
    fov: Option<f32>,
    /// Background colour, linear `R,G,B` in 0..1.
    #[arg(long, value_name = "R,G,B")]
    background: Option<String>,
    /// The glTF animation to play, by name or index (default: all when they drive different
    /// nodes, else the first).
    #[arg(long, value_name = "NAME|INDEX")]
    animation: Option<String>,
    /// Look through the glTF file's own camera, by name or index (perspective or
    /// orthographic; `--eye/--target/--fov` still override it).
    #[arg(long, value_name = "NAME|INDEX")]
    camera: Option<String>,
}

/// `X,Y,Z` as a vector, with the flag named in the error.
fn parse_vec3(flag: &str, text: &str) -> Result<glam::Vec3, Failure> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let values: Option<Vec<f32>> =
        parts.iter().map(|p| p.parse::<f32>().ok().filter(|v| v.is_finite())).collect();
    match values.as_deref() {
        Some(&[x, y, z]) => Ok(glam::Vec3::new(x, y, z)),
        _ => Err(Failure::input(anyhow::anyhow!(
            "--{flag}: expected three finite numbers X,Y,Z, got `{text}`"
        ))),
    }
}

impl LookArgs {
    fn look(&self) -> Result<kinema_viewer::Look, Failure> {
        let eye = self.eye.as_deref().map(|t| parse_vec3("eye", t)).transpose()?;
        let target = self.target.as_deref().map(|t| parse_vec3("target", t)).transpose()?;
        if let (Some(e), Some(t)) = (eye, target)
            && (e - t).length() <= 1e-6 * e.length().max(1.0)
        {
            return Err(Failure::input(anyhow::anyhow!("--eye and --target must differ")));
        }
        if let Some(f) = self.fov
            && !(f > 1.0 && f < 179.0)
        {
            return Err(Failure::input(anyhow::anyhow!("--fov {f}: must be between 1 and 179 degrees")));
        }
        let background = self.background.as_deref().map(|t| parse_vec3("background", t)).transpose()?;
        if let Some(b) = background
            && !(b.min_element() >= 0.0 && b.max_element() <= 1.0)
        {
            return Err(Failure::input(anyhow::anyhow!("--background: each component must be in 0..1")));
        }
        Ok(kinema_viewer::Look {
            eye,
            target,
            fov_deg: self.fov,
            background,
            animation: self.animation.clone(),
            camera: self.camera.clone(),
        })
    }
}

/// What `kinema render` was asked for.
pub(crate) struct RenderJob {
    pub(crate) file: PathBuf,
    pub(crate) output: PathBuf,
    pub(crate) time: f64,
    pub(crate) size: String,
    pub(crate) range: Option<(f64, f64)>,
    pub(crate) fps: f64,
    pub(crate) overlays: String,
    pub(crate) look: LookArgs,
}

/// Parses `WxH`.
fn parse_size(text: &str) -> Result<(u32, u32), Failure> {
    let bad =
        || Failure::input(anyhow::anyhow!("--size: expected WIDTHxHEIGHT such as 1280x720, got `{text}`"));
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?);
    if !(1..=8192).contains(&w) || !(1..=8192).contains(&h) {
        return Err(Failure::input(anyhow::anyhow!("--size {text}: each side must be 1..=8192 pixels")));
    }
    Ok((w, h))
}

/// Input errors (bad files, settings) exit 2; missing GPU or display exit 1.
fn viewer_failure(e: kinema_viewer::ViewerError) -> Failure {
    use kinema_viewer::ViewerError as V;
    // The library names no flags; the command line says which of its flags was wrong.
    match e {
        V::AnimationOfScene => {
            return Failure::input(anyhow::anyhow!("--animation applies to glTF files, not scenes"));
        }
        V::CameraOfScene => {
            return Failure::input(anyhow::anyhow!(
                "--camera applies to glTF files; a scene's camera is in the scene"
            ));
        }
        _ => {}
    }
    let code = match e {
        V::Scene(_) | V::Gltf(_) | V::Settings(_) | V::Image { .. } => 2,
        _ => 1,
    };
    Failure { code, error: e.into() }
}

fn default_scene() -> PathBuf {
    let local = PathBuf::from("assets/scenes/default.ron");
    if local.is_file() {
        return local;
    }
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/default.ron"))
}

pub(crate) fn view(
    file: Option<PathBuf>,
    exit_after_frames: Option<u64>,
    size: &str,
    look: &LookArgs,
) -> Result<(), Failure> {
    let size = parse_size(size)?;
    let look = look.look()?;
    let file = file.unwrap_or_else(default_scene);
    if !file.is_file() {
        return Err(Failure::input(anyhow::anyhow!("{}: no such file", file.display())));
    }
    let report =
        kinema_viewer::run_window(kinema_viewer::ViewOptions { file, exit_after_frames, size, look })
            .map_err(viewer_failure)?;
    if exit_after_frames.is_some() {
        eprintln!(
            "{} frames on {}; first frame after {:.0} ms; mean frame time {:.2} ms (CPU side: animation, upload, egui, encoding, submit)",
            report.frames,
            report.adapter,
            report.time_to_first_frame.as_secs_f64() * 1e3,
            report.mean_cpu_frame.as_secs_f64() * 1e3
        );
    }
    Ok(())
}

fn parse_overlays(text: &str) -> Result<kinema_viewer::Overlays, Failure> {
    let mut o = kinema_viewer::Overlays {
        curve: false,
        keys: false,
        control: false,
        frames: false,
        speed: false,
        grid: false,
    };
    for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        match item {
            "none" => {}
            "curve" => o.curve = true,
            "keys" => o.keys = true,
            "control" => o.control = true,
            "frames" => o.frames = true,
            "speed" => o.speed = true,
            "grid" => o.grid = true,
            other => {
                return Err(Failure::input(anyhow::anyhow!(
                    "--overlays: unknown overlay `{other}` (curve, keys, control, frames, speed, grid, none)"
                )));
            }
        }
    }
    Ok(o)
}

pub(crate) fn render(job: &RenderJob) -> Result<(), Failure> {
    use kinema_viewer::headless::{gif_bytes, png_bytes};
    let RenderJob { file, output, time, size, range, fps, overlays, look } = job;
    let (file, output, time, range, fps) = (file.as_path(), output.as_path(), *time, *range, *fps);
    let (w, h) = parse_size(size)?;
    let overlays = parse_overlays(overlays)?;
    let look = look.look()?;
    if !time.is_finite() {
        return Err(Failure::input(anyhow::anyhow!("--time must be a finite number")));
    }
    let out_text = output.to_string_lossy();
    let is_dir = out_text.ends_with('/') || output.is_dir();
    let ext = output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match (range, ext.as_deref(), is_dir) {
        (None, Some("png"), false) => {}
        (None, _, _) => {
            return Err(Failure::input(anyhow::anyhow!(
                "{}: a single frame is written as .png (use --from/--to for a folder of frames or a .gif)",
                output.display()
            )));
        }
        (Some(_), Some("gif"), false) | (Some(_), _, true) => {}
        (Some(_), _, _) => {
            return Err(Failure::input(anyhow::anyhow!(
                "{}: a sequence goes to a folder (end the path with `/`) or a .gif file",
                output.display()
            )));
        }
    }
    let mut content = kinema_viewer::Content::load(file).map_err(viewer_failure)?;
    if let Some(a) = &look.animation {
        content.set_animation(a).map_err(viewer_failure)?;
    }
    if let Some(c) = &look.camera {
        content.set_camera(c).map_err(viewer_failure)?;
    }
    let mut headless = kinema_viewer::Headless::new(w, h).map_err(viewer_failure)?;
    headless.look = look;
    for w in headless.load(&content) {
        eprintln!("warning: {w}");
    }
    match range {
        None => {
            let img = headless.render(&mut content, time, overlays, None).map_err(viewer_failure)?;
            output::write_atomic(output, &png_bytes(&img).map_err(viewer_failure)?, &[file])?;
            eprintln!("wrote {} ({w}x{h}, t = {time} s, {})", output.display(), headless.ctx.describe());
        }
        Some((a, b)) => {
            if !(a.is_finite() && b.is_finite() && b >= a && fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
                return Err(Failure::input(anyhow::anyhow!(
                    "--from {a} --to {b} --fps {fps}: need finite times with from <= to and 0 < fps <= 1000"
                )));
            }
            let count = ((b - a) * fps + 1e-9).floor() as u64 + 1;
            if count > 100_000 {
                return Err(Failure::input(anyhow::anyhow!("{count} frames requested; at most 100000")));
            }
            let bar = indicatif::ProgressBar::new(count);
            bar.set_style(
                indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} frames {elapsed} (eta {eta})")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            let gif = ext.as_deref() == Some("gif") && !is_dir;
            if !gif {
                std::fs::create_dir_all(output)
                    .map_err(|e| Failure::input(anyhow::anyhow!("{}: {e}", output.display())))?;
            }
            let mut frames = Vec::new();
            for k in 0..count {
                let t = a + k as f64 / fps;
                let img = headless.render(&mut content, t, overlays, None).map_err(viewer_failure)?;
                if gif {
                    frames.push(img);
                } else {
                    let path = output.join(format!("frame_{k:05}.png"));
                    output::write_atomic(&path, &png_bytes(&img).map_err(viewer_failure)?, &[file])?;
                }
                bar.inc(1);
            }
            bar.finish_and_clear();
            if gif {
                output::write_atomic(output, &gif_bytes(&frames, fps).map_err(viewer_failure)?, &[file])?;
            }
            eprintln!("wrote {count} frames to {} ({w}x{h}, {fps} fps)", output.display());
        }
    }
    Ok(())
}
