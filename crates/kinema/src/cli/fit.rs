//! `kinema fit` and `kinema plot`: point files (or a glTF node's track) to a fitted curve.

use std::path::Path;

use anyhow::Context;
use glam::DVec3;
use kinema::curve::{CurveError, UniformBSpline};
use kinema::gltf::{AnimationSet, Property, read_gltf};
use kinema::output;
use kinema::plot::{PlotInput, plot_svg};
use kinema::points::{PointSet, read_points};
use serde::Serialize;

use crate::Failure;

/// Where `fit` takes its points from.
pub(crate) enum Source<'a> {
    Points(&'a Path),
    Gltf { file: &'a Path, node: &'a str, animation: Option<&'a str> },
}

/// A node's translation keys from a glTF animation, as a point set.
pub(crate) fn gltf_points(file: &Path, node: &str, animation: Option<&str>) -> Result<PointSet, Failure> {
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
pub(crate) fn load_and_fit(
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

pub(crate) fn fit(path: Source, closed: bool, at: &[f64], samples: Option<usize>) -> Result<(), Failure> {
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

pub(crate) fn plot(path: &Path, closed: bool, output: &Path, samples: Option<usize>) -> Result<(), Failure> {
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
