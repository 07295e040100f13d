//! The `kinema` command line. See the README or `kinema --help`.
//!
//! Exit codes: 0 success, 2 bad input or usage, 1 any other failure. JSON goes to stdout,
//! messages to stderr as one `error: ...` line.

mod cli;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[cfg(not(feature = "viewer"))]
use clap::CommandFactory;
use clap::{Parser, Subcommand};
use kinema::gltf::{ExportOptions, KeyInterpolation};
use kinema::output::OutputError;

use cli::export::{InterpolationArg, export};
use cli::fit::{Source, fit, plot};
use cli::sample::{sample, sample_gltf};
#[cfg(feature = "viewer")]
use cli::window::{render, view};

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
        /// For scenes: also the joints' local transforms of every object that plays a clip of
        /// its model (`"joints": {OBJECT: {JOINT: [...]}}`).
        #[arg(long)]
        joints: bool,
        /// For scenes: also the events the objects cross while playback steps from each listed
        /// time to the next (`"events": [{"time", "object", "event"}, ...]`, in playback order;
        /// `finished` when a Once playback ends).
        #[arg(long)]
        events: bool,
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
        #[command(flatten)]
        look: cli::window::LookArgs,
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
        #[command(flatten)]
        look: cli::window::LookArgs,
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
pub(crate) struct Failure {
    code: u8,
    error: anyhow::Error,
}

impl Failure {
    pub(crate) fn input(error: impl Into<anyhow::Error>) -> Self {
        Failure { code: 2, error: error.into() }
    }
}

impl From<OutputError> for Failure {
    fn from(e: OutputError) -> Self {
        let code = if matches!(e, OutputError::WouldOverwriteInput { .. }) { 2 } else { 1 };
        Failure { code, error: e.into() }
    }
}

/// The viewer library's messages (warnings, reloads) on stderr, worded as the command line's
/// own; other crates' logs (wgpu's) are left out.
struct StderrLog;

impl log::Log for StderrLog {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() <= log::Level::Info && m.target().starts_with("kinema")
    }

    fn log(&self, r: &log::Record) {
        if self.enabled(r.metadata()) {
            match r.level() {
                log::Level::Error => eprintln!("error: {}", r.args()),
                log::Level::Warn => eprintln!("warning: {}", r.args()),
                _ => eprintln!("{}", r.args()),
            }
        }
    }

    fn flush(&self) {}
}

static LOGGER: StderrLog = StderrLog;

fn main() -> ExitCode {
    if log::set_logger(&LOGGER).is_ok() {
        log::set_max_level(log::LevelFilter::Info);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        #[cfg(feature = "viewer")]
        None => view(None, None, "1280x720", &cli::window::LookArgs::default()),
        #[cfg(not(feature = "viewer"))]
        None => {
            let _ = Cli::command().print_help();
            Ok(())
        }
        #[cfg(feature = "viewer")]
        Some(Command::View { file, exit_after_frames, size, look }) => {
            view(file, exit_after_frames, &size, &look)
        }
        #[cfg(feature = "viewer")]
        Some(Command::Render { file, output, time, size, from, to, fps, overlays, look }) => {
            render(&cli::window::RenderJob {
                file,
                output,
                time,
                size,
                range: from.zip(to),
                fps,
                overlays,
                look,
            })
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
        Some(Command::Sample { file, times, animation, joints, events }) => {
            if is_gltf(&file) && (joints || events) {
                let flag = if joints { "--joints" } else { "--events" };
                Err(Failure::input(anyhow::anyhow!(
                    "{flag} applies to scenes; a glTF file's sample lists every animated node"
                )))
            } else if is_gltf(&file) {
                sample_gltf(&file, &times, animation.as_deref())
            } else if animation.is_some() {
                Err(Failure::input(anyhow::anyhow!("--animation applies to glTF files, not scenes")))
            } else {
                sample(&file, &times, joints, events)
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

pub(crate) fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("glb") || e.eq_ignore_ascii_case("gltf"))
}
