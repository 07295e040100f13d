//! The `kinema` command line. See the README or `kinema --help`.
//!
//! Exit codes: 0 success, 2 bad input or usage, 1 any other failure. JSON goes to stdout,
//! messages to stderr as one `error: ...` line.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
#[cfg(not(feature = "viewer"))]
use clap::CommandFactory;
use clap::{Parser, Subcommand};
use glam::DVec3;
use kinema::curve::{CurveError, UniformBSpline};
use kinema::gltf::{
    AnimationSet, ExportOptions, KeyInterpolation, NodePose, Property, export_scene, read_gltf,
};
use kinema::output::{self, OutputError};
use kinema::plot::{PlotInput, plot_svg};
use kinema::points::{PointSet, read_points};
use serde::Serialize;

#[derive(Parser)]
#[command(name = "kinema", version, about = "Keyframe animation along uniform cubic B-spline paths")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Fit a curve through points and print its control points and samples as JSON.
    Fit {
        /// Points: CSV (x,y[,z] per row, optional header), a JSON array of arrays, or RON.
        #[arg(required_unless_present = "gltf")]
        points: Option<PathBuf>,
        /// Take the points from a glTF file's animation: the translation keys of `--node`.
        #[arg(long, conflicts_with = "points", requires = "node", value_name = "MODEL")]
        gltf: Option<PathBuf>,
        /// The node (name or index) whose translation keys are the points.
        #[arg(long, requires = "gltf", value_name = "NAME|INDEX")]
        node: Option<String>,
        /// The animation (name or index) to take the keys from; default the first that moves
        /// the node.
        #[arg(long, requires = "gltf", value_name = "NAME|INDEX")]
        animation: Option<String>,
        /// Fit a closed loop (C2 at the seam) instead of an open curve with natural ends.
        #[arg(long)]
        closed: bool,
        /// Curve parameters u to sample, comma-separated (domain [0, n]).
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_name = "U1,U2,...")]
        at: Vec<f64>,
        /// Also sample N evenly spaced parameters from 0 to n inclusive.
        #[arg(long, value_name = "N")]
        samples: Option<usize>,
    },
    /// Print transforms at the given times as JSON: each object's world transform for a scene
    /// (.ron), each animated node's local TRS (and weights) for a glTF file (.glb/.gltf).
    Sample {
        /// A scene (.ron) or a glTF file (.glb/.gltf).
        file: PathBuf,
        /// Times in seconds: a comma-separated list (`0,0.5,2`) or a range `START:END:STEP`.
        #[arg(long, allow_negative_numbers = true, value_name = "T1,T2,...|A:B:STEP")]
        times: String,
        /// For glTF: only this animation (name or index); default all, applied in order.
        #[arg(long, value_name = "NAME|INDEX")]
        animation: Option<String>,
    },
    /// Export a scene's motion as an animated glTF file (.glb, or .gltf with the buffer
    /// embedded or, with --separate-bin, in a side .bin file).
    Export {
        /// The scene (.ron).
        scene: PathBuf,
        /// Output file (.glb or .gltf).
        #[arg(short, long)]
        output: PathBuf,
        /// Largest position error between keys (scene units); default 1e-4 × the scene size.
        #[arg(long, allow_negative_numbers = true, value_name = "DISTANCE")]
        tolerance: Option<f64>,
        /// Largest rotation error between keys, degrees.
        #[arg(long, default_value_t = 0.05, allow_negative_numbers = true, value_name = "DEGREES")]
        angle: f64,
        /// Length of the animation, seconds; default the scene's whole cycle (two laps of a
        /// ping-pong, the least common multiple of mixed periods).
        #[arg(long, allow_negative_numbers = true, value_name = "SECONDS")]
        duration: Option<f64>,
        /// Key interpolation: `cubic` (CUBICSPLINE translations, exact where the motion is
        /// cubic) or `linear` (LINEAR keys valid under slerp and nlerp, for importers such as
        /// Blender that ignore tangents and interpolate quaternion components).
        #[arg(long, value_enum, default_value_t = InterpolationArg::Cubic)]
        interpolation: InterpolationArg,
        /// With a .gltf output, write the buffer to OUT.bin instead of embedding it.
        #[arg(long)]
        separate_bin: bool,
    },
    /// Open a window playing a scene (.ron) or a glTF file's animations (.glb/.gltf).
    #[cfg(feature = "viewer")]
    View {
        /// The scene or model; default assets/scenes/default.ron.
        file: Option<PathBuf>,
        /// Quit after this many frames (prints timing to stderr).
        #[arg(long, value_name = "N")]
        exit_after_frames: Option<u64>,
        /// Window size in logical pixels.
        #[arg(long, default_value = "1280x720", value_name = "WxH")]
        size: String,
    },
    /// Render a scene or glTF file headless to PNG: one frame, numbered PNGs in a folder, or
    /// an animated GIF.
    #[cfg(feature = "viewer")]
    Render {
        /// The scene (.ron) or model (.glb/.gltf).
        file: PathBuf,
        /// Output: OUT.png for one frame; a folder (ending in `/`) or OUT.gif with --from/--to.
        #[arg(short, long)]
        output: PathBuf,
        /// Time of a single frame, seconds.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        time: f64,
        /// Image size.
        #[arg(long, default_value = "1280x720", value_name = "WxH")]
        size: String,
        /// First time of a sequence.
        #[arg(long, requires = "to", allow_negative_numbers = true)]
        from: Option<f64>,
        /// Last time of a sequence.
        #[arg(long, requires = "from", allow_negative_numbers = true)]
        to: Option<f64>,
        /// Frames per second of a sequence.
        #[arg(long, default_value_t = 30.0)]
        fps: f64,
        /// Overlays to draw: comma-separated from curve, keys, control, frames, speed, grid, or `none`.
        #[arg(long, default_value = "curve,keys,grid", value_name = "LIST")]
        overlays: String,
    },
    /// Draw the data points, control polygon and fitted curve as SVG.
    Plot {
        /// Points file (as for `fit`).
        points: PathBuf,
        /// Fit a closed loop.
        #[arg(long)]
        closed: bool,
        /// Output SVG file.
        #[arg(short, long)]
        output: PathBuf,
        /// Number of curve samples (default 48 per segment).
        #[arg(long, value_name = "N")]
        samples: Option<usize>,
    },
}

/// A failure with its exit code.
struct Failure {
    code: u8,
    error: anyhow::Error,
}

impl Failure {
    fn input(error: impl Into<anyhow::Error>) -> Self {
        Failure { code: 2, error: error.into() }
    }
}

impl From<OutputError> for Failure {
    fn from(e: OutputError) -> Self {
        let code = if matches!(e, OutputError::WouldOverwriteInput { .. }) { 2 } else { 1 };
        Failure { code, error: e.into() }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        #[cfg(feature = "viewer")]
        None => view(None, None, "1280x720"),
        #[cfg(not(feature = "viewer"))]
        None => {
            let _ = Cli::command().print_help();
            Ok(())
        }
        #[cfg(feature = "viewer")]
        Some(Command::View { file, exit_after_frames, size }) => view(file, exit_after_frames, &size),
        #[cfg(feature = "viewer")]
        Some(Command::Render { file, output, time, size, from, to, fps, overlays }) => {
            render(&file, &output, time, &size, from.zip(to), fps, &overlays)
        }
        Some(Command::Fit { points, gltf, node, animation, closed, at, samples }) => {
            let source = match (&points, &gltf) {
                (Some(p), _) => Source::Points(p),
                (None, Some(g)) => Source::Gltf {
                    file: g,
                    node: node.as_deref().unwrap_or(""),
                    animation: animation.as_deref(),
                },
                (None, None) => unreachable!("clap requires one"),
            };
            fit(source, closed, &at, samples)
        }
        Some(Command::Sample { file, times, animation }) => {
            if is_gltf(&file) {
                sample_gltf(&file, &times, animation.as_deref())
            } else if animation.is_some() {
                Err(Failure::input(anyhow::anyhow!("--animation applies to glTF files, not scenes")))
            } else {
                sample(&file, &times)
            }
        }
        Some(Command::Export { scene, output, tolerance, angle, duration, interpolation, separate_bin }) => {
            let interpolation = match interpolation {
                InterpolationArg::Cubic => KeyInterpolation::Cubic,
                InterpolationArg::Linear => KeyInterpolation::Linear,
            };
            export(
                &scene,
                &output,
                ExportOptions { tolerance, angle_deg: angle, duration, interpolation },
                separate_bin,
            )
        }
        Some(Command::Plot { points, closed, output, samples }) => plot(&points, closed, &output, samples),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.error);
            ExitCode::from(f.code)
        }
    }
}

fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("glb") || e.eq_ignore_ascii_case("gltf"))
}

/// Where `fit` takes its points from.
enum Source<'a> {
    Points(&'a Path),
    Gltf { file: &'a Path, node: &'a str, animation: Option<&'a str> },
}

/// A node's translation keys from a glTF animation, as a point set.
fn gltf_points(file: &Path, node: &str, animation: Option<&str>) -> Result<PointSet, Failure> {
    let g = read_gltf(file).map_err(Failure::input)?;
    let set = AnimationSet::from_gltf(&g).map_err(Failure::input)?;
    let name = file.display();
    let n = set
        .node_names
        .iter()
        .position(|x| x == node)
        .or_else(|| node.parse().ok().filter(|&i| i < set.node_names.len()))
        .ok_or_else(|| Failure::input(anyhow::anyhow!("{name}: no node named `{node}`")))?;
    let clips: Vec<usize> = match animation {
        Some(a) => {
            vec![set.find(a).ok_or_else(|| Failure::input(anyhow::anyhow!("{name}: no animation `{a}`")))?]
        }
        None => (0..set.clips.len()).collect(),
    };
    let channel = clips
        .iter()
        .flat_map(|&c| &set.clips[c].channels)
        .find(|ch| ch.node == n && ch.property == Property::Translation)
        .ok_or_else(|| {
            Failure::input(anyhow::anyhow!(
                "{name}: no animation moves node `{}` (no translation channel)",
                set.node_names[n]
            ))
        })?;
    let points: Vec<[f64; 3]> = (0..channel.times().len())
        .map(|k| {
            let v = channel.value(k);
            [v[0] as f64, v[1] as f64, v[2] as f64]
        })
        .collect();
    let locations = (0..points.len()).map(|k| kinema::points::Location { line: k + 1, col: 1 }).collect();
    Ok(PointSet { dim: 3, points, locations })
}

/// Reads points and fits the curve, turning every problem into a located input error.
fn load_and_fit(
    source: Source,
    closed: bool,
) -> Result<(PointSet, Vec<DVec3>, UniformBSpline<DVec3>), Failure> {
    let (set, path) = match source {
        Source::Points(path) => (read_points(path).map_err(Failure::input)?, path),
        Source::Gltf { file, node, animation } => (gltf_points(file, node, animation)?, file),
    };
    let data: Vec<DVec3> = set.points.iter().map(|p| DVec3::from_array(*p)).collect();
    let fitted = if closed { UniformBSpline::fit_closed(&data) } else { UniformBSpline::fit(&data) };
    let curve = fitted.map_err(|e| {
        let file = path.display();
        let msg = match &e {
            CurveError::NonFinite { index } | CurveError::Overflow { index, .. } => {
                format!("{file}:{}: {e}", set.locations[*index])
            }
            _ => format!("{file}: {e}"),
        };
        Failure::input(anyhow::anyhow!(msg))
    })?;
    Ok((set, data, curve))
}

#[derive(Serialize)]
struct FitSample {
    u: f64,
    position: Vec<f64>,
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
}

#[derive(Serialize)]
struct FitOutput {
    closed: bool,
    control_points: Vec<Vec<f64>>,
    samples: Vec<FitSample>,
}

fn fit(path: Source, closed: bool, at: &[f64], samples: Option<usize>) -> Result<(), Failure> {
    if let Some(bad) = at.iter().find(|u| !u.is_finite()) {
        return Err(Failure::input(anyhow::anyhow!("--at: {bad} is not a finite parameter")));
    }
    let (set, _, curve) = load_and_fit(path, closed)?;
    let dim = set.dim;
    let cut = |v: DVec3| v.to_array()[..dim].to_vec();
    let mut us: Vec<f64> = at.to_vec();
    if let Some(count) = samples {
        us.extend(curve.samples(count).map(|(u, _)| u));
    }
    let out = FitOutput {
        closed,
        control_points: curve.control_points().iter().map(|p| cut(*p)).collect(),
        samples: us
            .iter()
            .map(|&u| {
                let [p, v, a] = curve.derivatives(u);
                FitSample { u, position: cut(p), velocity: cut(v), acceleration: cut(a) }
            })
            .collect(),
    };
    let json = serde_json::to_string(&out)
        .context("serialising the fit")
        .map_err(|e| Failure { code: 1, error: e })?;
    println!("{json}");
    Ok(())
}

fn plot(path: &Path, closed: bool, output: &Path, samples: Option<usize>) -> Result<(), Failure> {
    let (set, data, curve) = load_and_fit(Source::Points(path), closed)?;
    let data = if closed { kinema::curve::solve::closed_points(&data) } else { &data[..] };
    let samples = samples.unwrap_or(48 * curve.segment_count() + 1);
    let kind = if closed { "closed" } else { "open" };
    let title = format!(
        "{kind} uniform cubic B-spline through {} points ({}-D): data D_i, control polygon P_i, curve",
        data.len(),
        set.dim
    );
    let svg = plot_svg(&PlotInput { data, curve: &curve, samples, title });
    output::write_atomic(output, svg.as_bytes(), &[path])?;
    eprintln!("wrote {}", output.display());
    Ok(())
}

/// Parses `--times`: `T1,T2,...` or `START:END:STEP` (inclusive of END within rounding).
fn parse_times(text: &str) -> Result<Vec<f64>, Failure> {
    let bad = |m: String| Failure::input(anyhow::anyhow!("--times: {m}"));
    let num = |s: &str| -> Result<f64, Failure> {
        let v: f64 = s.trim().parse().map_err(|_| bad(format!("`{}` is not a number", s.trim())))?;
        if v.is_finite() { Ok(v) } else { Err(bad(format!("`{}` is not a finite number", s.trim()))) }
    };
    if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        let [a, b, step] = parts[..] else {
            return Err(bad(format!("a range is START:END:STEP, got `{text}`")));
        };
        let (a, b, step) = (num(a)?, num(b)?, num(step)?);
        if step <= 0.0 || b < a {
            return Err(bad(format!("a range needs STEP > 0 and END >= START, got `{text}`")));
        }
        let count = ((b - a) / step + 1e-9).floor() as u64 + 1;
        if count > 10_000_000 {
            return Err(bad(format!("the range `{text}` has {count} times; at most 10^7")));
        }
        return Ok((0..count).map(|k| a + k as f64 * step).collect());
    }
    text.split(',').map(num).collect()
}

#[derive(Serialize)]
struct SampledPose {
    time: f64,
    translation: [f64; 3],
    rotation: [f64; 4],
    scale: [f64; 3],
}

fn sample(file: &Path, times: &str) -> Result<(), Failure> {
    let times = parse_times(times)?;
    let mut scene = kinema::anim::Scene::load(file).map_err(Failure::input)?;
    let mut poses = vec![kinema::anim::Pose::default(); scene.objects.len()];
    let mut tracks: Vec<Vec<SampledPose>> =
        (0..poses.len()).map(|_| Vec::with_capacity(times.len())).collect();
    for &t in &times {
        scene.poses(t, &mut poses);
        for (track, p) in tracks.iter_mut().zip(&poses) {
            track.push(SampledPose {
                time: t,
                translation: p.translation.to_array(),
                rotation: p.rotation.to_array(),
                scale: p.scale.to_array(),
            });
        }
    }
    let mut objects = serde_json::Map::new();
    for (info, track) in scene.objects.iter().zip(tracks) {
        objects.insert(
            info.name.clone(),
            serde_json::to_value(track).map_err(|e| Failure { code: 1, error: e.into() })?,
        );
    }
    println!("{}", serde_json::json!({ "objects": objects }));
    Ok(())
}

#[derive(Serialize)]
struct NodeSample {
    time: f64,
    translation: [f32; 3],
    rotation: [f32; 4],
    scale: [f32; 3],
    #[serde(skip_serializing_if = "Vec::is_empty")]
    weights: Vec<f32>,
}

fn sample_gltf(file: &Path, times: &str, animation: Option<&str>) -> Result<(), Failure> {
    let times = parse_times(times)?;
    let g = read_gltf(file).map_err(Failure::input)?;
    let set = AnimationSet::from_gltf(&g).map_err(Failure::input)?;
    let clips: Vec<usize> = match animation {
        Some(a) => vec![set.find(a).ok_or_else(|| {
            let names: Vec<&str> = set.clips.iter().map(|c| c.name.as_str()).collect();
            Failure::input(anyhow::anyhow!(
                "{}: no animation named or numbered `{a}` (it has {}: {})",
                file.display(),
                names.len(),
                names.join(", ")
            ))
        })?],
        None => (0..set.clips.len()).collect(),
    };
    let nodes = set.animated_nodes(&clips);
    let mut poses = vec![NodePose::default(); set.rest.len()];
    let mut tracks: Vec<Vec<NodeSample>> = nodes.iter().map(|_| Vec::with_capacity(times.len())).collect();
    for &t in &times {
        set.sample_into(&clips, t, &mut poses);
        for (track, &n) in tracks.iter_mut().zip(&nodes) {
            let p = &poses[n];
            track.push(NodeSample {
                time: t,
                translation: p.translation.to_array(),
                rotation: p.rotation.to_array(),
                scale: p.scale.to_array(),
                weights: p.weights.clone(),
            });
        }
    }
    let mut objects = serde_json::Map::new();
    let mut seen = std::collections::HashSet::new();
    for (&n, track) in nodes.iter().zip(tracks) {
        let mut name = set.node_names[n].clone();
        if !seen.insert(name.clone()) {
            name = format!("{name} (node{n})");
        }
        objects.insert(name, serde_json::to_value(track).map_err(|e| Failure { code: 1, error: e.into() })?);
    }
    println!("{}", serde_json::json!({ "objects": objects }));
    Ok(())
}

/// `--interpolation` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum InterpolationArg {
    /// CUBICSPLINE translations, slerp rotations.
    Cubic,
    /// LINEAR translations; rotations valid under slerp and nlerp.
    Linear,
}

fn export(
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
    let exported = export_scene(&scene, &options)
        .map_err(|e| Failure::input(anyhow::anyhow!("{}: {e}", scene_file.display())))?;
    if binary {
        output::write_atomic(output, &exported.glb(), &[scene_file])?;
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

/// Parses `WxH`.
#[cfg(feature = "viewer")]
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
#[cfg(feature = "viewer")]
fn viewer_failure(e: kinema_viewer::ViewerError) -> Failure {
    use kinema_viewer::ViewerError as V;
    let code = match e {
        V::Scene(_) | V::Gltf(_) | V::Settings(_) | V::Image { .. } => 2,
        _ => 1,
    };
    Failure { code, error: e.into() }
}

#[cfg(feature = "viewer")]
fn default_scene() -> PathBuf {
    let local = PathBuf::from("assets/scenes/default.ron");
    if local.is_file() {
        return local;
    }
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/default.ron"))
}

#[cfg(feature = "viewer")]
fn view(file: Option<PathBuf>, exit_after_frames: Option<u64>, size: &str) -> Result<(), Failure> {
    let size = parse_size(size)?;
    let file = file.unwrap_or_else(default_scene);
    if !file.is_file() {
        return Err(Failure::input(anyhow::anyhow!("{}: no such file", file.display())));
    }
    let report = kinema_viewer::run_window(kinema_viewer::ViewOptions { file, exit_after_frames, size })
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

#[cfg(feature = "viewer")]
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

#[cfg(feature = "viewer")]
fn render(
    file: &Path,
    output: &Path,
    time: f64,
    size: &str,
    range: Option<(f64, f64)>,
    fps: f64,
    overlays: &str,
) -> Result<(), Failure> {
    use kinema_viewer::headless::{gif_bytes, png_bytes};
    let (w, h) = parse_size(size)?;
    let overlays = parse_overlays(overlays)?;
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
    let mut headless = kinema_viewer::Headless::new(w, h).map_err(viewer_failure)?;
    headless.load(&content);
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
