//! `kinema fit` on a generated point file, end to end: the binary reads the CSV, solves and
//! writes the control points' JSON to a file. The plain reference does the same work in the
//! simplest way, in the same run: the whole file read into a string, each row split at commas
//! and parsed with `str::parse`, one solve, and the JSON written by one `serde_json`
//! serializer.
//!
//! `cargo bench --bench fit_file` fits 10^6 rows (about 29 MB); set `KINEMA_FIT_ROWS=10000000`
//! for the 10^7 rows (290 MB) of the performance table (about a minute: each run takes seconds). The
//! files are made in the system's temporary directory and removed after.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use kinema::curve::solve;

/// A smooth 3-D path sampled at `rows` points, six decimals per coordinate.
fn generate(path: &Path, rows: usize) {
    let mut w = BufWriter::new(File::create(path).expect("a temporary file"));
    for i in 0..rows {
        let x = i as f64 * 0.001;
        let p = DVec3::new(x.sin() * 10.0 + x * 0.01, (x * 0.37).cos() * 7.0, (x * 0.13).sin());
        writeln!(w, "{:.6},{:.6},{:.6}", p.x, p.y, p.z).expect("writing the points");
    }
    w.flush().expect("writing the points");
}

/// The plain reference: read, split, parse, solve, serialize.
fn plain(csv: &Path, out: &Path) {
    let text = std::fs::read_to_string(csv).expect("the points");
    let points: Vec<DVec3> = text
        .lines()
        .map(|line| {
            let mut c = line.split(',').map(|s| s.trim().parse::<f64>().expect("a number"));
            DVec3::new(c.next().unwrap(), c.next().unwrap(), c.next().unwrap())
        })
        .collect();
    let mut cps = vec![DVec3::ZERO; solve::open_control_count(points.len())];
    solve::fit_open_into(&points, &mut cps).expect("a fit");
    let arrays: Vec<[f64; 3]> = cps.iter().map(|p| p.to_array()).collect();
    let json = serde_json::json!({ "closed": false, "control_points": arrays, "samples": [] });
    let mut w = BufWriter::new(File::create(out).expect("the output"));
    serde_json::to_writer(&mut w, &json).expect("writing the fit");
    w.flush().expect("writing the fit");
}

fn bench(c: &mut Criterion) {
    let rows: usize = std::env::var("KINEMA_FIT_ROWS").ok().and_then(|r| r.parse().ok()).unwrap_or(1_000_000);
    let dir = std::env::temp_dir().join(format!("kinema-fit-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    let (csv, out): (PathBuf, PathBuf) = (dir.join("points.csv"), dir.join("fit.json"));
    generate(&csv, rows);
    let mut g = c.benchmark_group("fit_file");
    g.sample_size(10).measurement_time(Duration::from_secs(if rows > 2_000_000 { 30 } else { 5 }));
    g.bench_function(format!("kinema fit, {rows} rows"), |b| {
        b.iter(|| {
            let status = Command::new(env!("CARGO_BIN_EXE_kinema"))
                .arg("fit")
                .arg(&csv)
                .stdout(Stdio::from(File::create(&out).expect("the output")))
                .status()
                .expect("kinema runs");
            assert!(status.success(), "kinema fit failed");
        })
    });
    g.bench_function(format!("plain read, parse, solve, serialize, {rows} rows"), |b| {
        b.iter(|| plain(&csv, &out))
    });
    g.finish();
    std::fs::remove_dir_all(&dir).ok();
}

criterion_group!(benches, bench);
criterion_main!(benches);
