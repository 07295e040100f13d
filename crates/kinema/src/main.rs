//! The `kinema` command line. See the README or `kinema --help`.
//!
//! Exit codes: 0 success, 2 bad input or usage, 1 any other failure. JSON goes to stdout,
//! messages to stderr as one `error: ...` line.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{CommandFactory, Parser, Subcommand};
use glam::DVec3;
use kinema::curve::{CurveError, UniformBSpline};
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
        points: PathBuf,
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
    /// Print each object's world transform at the given times as JSON.
    Sample {
        /// A scene (.ron).
        file: PathBuf,
        /// Times in seconds: a comma-separated list (`0,0.5,2`) or a range `START:END:STEP`.
        #[arg(long, allow_negative_numbers = true, value_name = "T1,T2,...|A:B:STEP")]
        times: String,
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
        None => {
            // The viewer does not exist yet; until then `kinema` alone prints help.
            let _ = Cli::command().print_help();
            Ok(())
        }
        Some(Command::Fit { points, closed, at, samples }) => fit(&points, closed, &at, samples),
        Some(Command::Sample { file, times }) => sample(&file, &times),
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

/// Reads points and fits the curve, turning every problem into a located input error.
fn load_and_fit(path: &Path, closed: bool) -> Result<(PointSet, Vec<DVec3>, UniformBSpline<DVec3>), Failure> {
    let set = read_points(path).map_err(Failure::input)?;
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

fn fit(path: &Path, closed: bool, at: &[f64], samples: Option<usize>) -> Result<(), Failure> {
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
    let (set, data, curve) = load_and_fit(path, closed)?;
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
