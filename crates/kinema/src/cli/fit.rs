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
        .flat_map(|&c| set.clips[c].channels())
        .find(|ch| ch.node() == n && ch.property() == Property::Translation)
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

/// Reads the points of `source`, with the file to name in errors.
fn load(source: Source<'_>) -> Result<(PointSet, &Path), Failure> {
    Ok(match source {
        Source::Points(path) => (read_points(path).map_err(Failure::input)?, path),
        Source::Gltf { file, node, animation } => (gltf_points(file, node, animation)?, file),
    })
}

/// A fit error as a located input error (the point's line and column for a bad point).
fn fit_failure(e: &CurveError, path: &Path, locations: &[kinema::points::Location]) -> Failure {
    let file = path.display();
    let msg = match e {
        CurveError::NonFinite { index } | CurveError::Overflow { index, .. } => {
            format!("{file}:{}: {e}", locations[*index])
        }
        _ => format!("{file}: {e}"),
    };
    Failure::input(anyhow::anyhow!(msg))
}

/// Reads points and fits the curve, turning every problem into a located input error.
pub(crate) fn load_and_fit(
    source: Source,
    closed: bool,
) -> Result<(PointSet, Vec<DVec3>, UniformBSpline<DVec3>), Failure> {
    let (set, path) = load(source)?;
    let data: Vec<DVec3> = set.points.iter().map(|p| DVec3::from_array(*p)).collect();
    let fitted = if closed { UniformBSpline::fit_closed(&data) } else { UniformBSpline::fit(&data) };
    let curve = fitted.map_err(|e| fit_failure(&e, path, &set.locations))?;
    Ok((set, data, curve))
}

#[derive(Serialize)]
struct FitSample {
    u: f64,
    position: Coords,
    velocity: Coords,
    acceleration: Coords,
}

/// A point's first `dim` coordinates, serialized as a JSON array.
struct Coords(DVec3, usize);

impl Serialize for Coords {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = s.serialize_seq(Some(self.1))?;
        for x in &self.0.to_array()[..self.1] {
            seq.serialize_element(x)?;
        }
        seq.end()
    }
}

/// Writes the JSON of `points` (each an array of its first `dim` coordinates),
/// comma-separated, as `serde_json` writes them inside an array. Millions of points are
/// formatted on two threads (`rayon::join`), a block of 2^16 points each at a time (the output is the same
/// bytes as one serializer's; the buffers hold two blocks, not the whole text).
fn write_control_points(w: &mut impl std::io::Write, points: &[DVec3], dim: usize) -> std::io::Result<()> {
    const BLOCK: usize = 1 << 16;
    let format = |out: &mut Vec<u8>, points: &[DVec3]| {
        out.clear();
        for &p in points {
            out.push(b',');
            serde_json::to_writer(&mut *out, &Coords(p, dim)).expect("numbers always serialize");
        }
    };
    let (mut a, mut b) = (Vec::with_capacity(BLOCK * 24 * dim), Vec::with_capacity(BLOCK * 24 * dim));
    for (k, pair) in points.chunks(2 * BLOCK).enumerate() {
        let (first, second) = pair.split_at(pair.len().min(BLOCK));
        rayon::join(|| format(&mut a, first), || format(&mut b, second));
        // Every point was written with a comma before it: the very first one drops it.
        w.write_all(&a[usize::from(k == 0)..])?;
        w.write_all(&b)?;
    }
    Ok(())
}

#[derive(Serialize)]
struct FitTail<'a> {
    samples: &'a [FitSample],
}

/// `kinema fit`: solves for the control points only (the curve's per-segment coefficients are
/// never built: a fit of 10^7 points keeps 240 MB of control points, not 1.2 GB of curve),
/// evaluates the asked samples from them, and streams the JSON to stdout.
pub(crate) fn fit(path: Source, closed: bool, at: &[f64], samples: Option<usize>) -> Result<(), Failure> {
    use kinema::curve::{derivatives_from_control_points, sample_param, solve};
    if let Some(bad) = at.iter().find(|u| !u.is_finite()) {
        return Err(Failure::input(anyhow::anyhow!("--at: {bad} is not a finite parameter")));
    }
    let (set, file) = load(path)?;
    let PointSet { dim, points, locations } = set;
    // The same memory, reinterpreted point by point ([f64; 3] and DVec3 have one layout).
    let data: Vec<DVec3> = points.into_iter().map(DVec3::from_array).collect();
    let fitted = if closed {
        let d = solve::closed_points(&data);
        let mut cps = vec![DVec3::ZERO; d.len() + 3];
        solve::fit_closed_into(d, &mut cps).map(|()| cps)
    } else {
        let mut cps = vec![DVec3::ZERO; solve::open_control_count(data.len()).max(3)];
        solve::fit_open_into(&data, &mut cps).map(|()| cps)
    };
    let cps = fitted.map_err(|e| fit_failure(&e, file, &locations))?;
    drop((data, locations));
    let segments = cps.len() - 3;
    let mut us: Vec<f64> = at.to_vec();
    if let Some(count) = samples {
        us.extend((0..count).map(|k| sample_param(segments, k, count)));
    }
    let samples: Vec<FitSample> = us
        .iter()
        .map(|&u| {
            let [p, v, a] = derivatives_from_control_points(&cps, closed, u);
            FitSample { u, position: Coords(p, dim), velocity: Coords(v, dim), acceleration: Coords(a, dim) }
        })
        .collect();
    // `{"closed":…,"control_points":[…],"samples":[…]}`: the control points formatted in
    // parallel, the samples' JSON (`{"samples":[…]}`) supplying the end.
    let tail = serde_json::to_vec(&FitTail { samples: &samples })
        .context("formatting the samples")
        .map_err(|e| Failure { code: 1, error: e })?;
    let stdout = std::io::stdout();
    let mut w = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
    let mut write = || -> std::io::Result<()> {
        use std::io::Write;
        write!(w, "{{\"closed\":{closed},\"control_points\":[")?;
        write_control_points(&mut w, &cps, dim)?;
        w.write_all(b"],")?;
        w.write_all(&tail[1..])?;
        w.write_all(b"\n")?;
        w.flush()
    };
    write().context("writing the fit").map_err(|e| Failure { code: 1, error: e })?;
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
