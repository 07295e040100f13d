//! The cost of a fit in a fresh process, where every page of a new buffer is a page fault
//! (criterion's loop measures memory the allocator hands back instead).
//!
//! `cargo run --release -p kinema-curve --example fresh_fit -- [fit|control] [points]`
//! times one `UniformBSpline::fit` (coefficients stored) or one solve into a fresh vector of
//! control points, of the benchmark's curve (10^6 `DVec3` points unless told). Run it a few
//! times, and with `GLIBC_TUNABLES=glibc.malloc.hugetlb=1` in the environment for glibc's
//! malloc to ask for transparent huge pages (where the kernel's setting is `madvise`).

use std::time::Instant;

use glam::DVec3;
use kinema_curve::{UniformBSpline, solve};

fn main() {
    let mut args = std::env::args().skip(1);
    let what = args.next().unwrap_or_else(|| "fit".into());
    let n: usize = match args.next().map(|a| a.parse()) {
        None => 1_000_000,
        Some(Ok(n)) if n >= 2 => n,
        _ => {
            eprintln!("the number of points must be an integer of at least 2");
            std::process::exit(2);
        }
    };
    let points: Vec<DVec3> = (0..n)
        .map(|i| {
            let x = i as f64;
            DVec3::new((x * 0.1).sin() * 10.0 + x * 0.01, (x * 0.037).cos() * 7.0, (x * 0.013).sin())
        })
        .collect();
    let start = Instant::now();
    let probe = match what.as_str() {
        "fit" => UniformBSpline::fit(&points).map(|c| c.position(0.5 * n as f64).x),
        "control" => {
            let mut control = vec![DVec3::ZERO; solve::open_control_count(n)];
            solve::fit_open_into(&points, &mut control).map(|()| control[n / 2].x)
        }
        other => {
            eprintln!("unknown measurement {other:?}: fit or control");
            std::process::exit(2);
        }
    };
    let elapsed = start.elapsed();
    match probe {
        Ok(x) => println!("{what} of {n} points: {:.2} ms (a value: {x})", elapsed.as_secs_f64() * 1e3),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
