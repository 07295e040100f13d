//! Benchmarks of the curve core: fitting, evaluation, arc length.
//!
//! `cargo bench -p kinema-curve` (add `-- fit` etc. to filter).

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::{DVec3, Vec3A};
use kinema_curve::{ArcLengthTable, LengthCursor, UniformBSpline, solve};

#[path = "../tests/common/speed_quartic.rs"]
mod speed_quartic;
use speed_quartic::SpeedQuartic;

fn data(n: usize) -> Vec<DVec3> {
    (0..n)
        .map(|i| {
            let x = i as f64;
            DVec3::new((x * 0.1).sin() * 10.0 + x * 0.01, (x * 0.037).cos() * 7.0, (x * 0.013).sin())
        })
        .collect()
}

/// A cheap deterministic pseudo-random sequence in [0, 1).
fn uniform(n: usize) -> Vec<f64> {
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}

fn fit(c: &mut Criterion) {
    let mut g = c.benchmark_group("fit");
    g.sample_size(20).measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_millis(500));
    for n in [1_000, 100_000, 1_000_000] {
        let d64 = data(n);
        let d32: Vec<Vec3A> = d64.iter().map(|p| p.as_vec3a()).collect();
        let mut out64 = vec![DVec3::ZERO; n + 3];
        let mut out32 = vec![Vec3A::ZERO; n + 3];
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("solve_open_dvec3", n), &n, |b, _| {
            b.iter(|| solve::fit_open_into(black_box(&d64), &mut out64[..n + 2]).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("solve_closed_dvec3", n), &n, |b, _| {
            b.iter(|| solve::fit_closed_into(black_box(&d64), &mut out64).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("solve_open_vec3a", n), &n, |b, _| {
            b.iter(|| solve::fit_open_into(black_box(&d32), &mut out32[..n + 2]).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("solve_closed_vec3a", n), &n, |b, _| {
            b.iter(|| solve::fit_closed_into(black_box(&d32), &mut out32).unwrap())
        });
        // What a caller keeping only the control points pays (`kinema fit` does): a fresh
        // vector and the solve, no per-segment coefficients.
        g.bench_with_input(BenchmarkId::new("control_points_only_open_dvec3", n), &n, |b, _| {
            b.iter(|| {
                let mut cps = vec![DVec3::ZERO; solve::open_control_count(n)];
                solve::fit_open_into(black_box(&d64), &mut cps).unwrap();
                cps
            })
        });
        g.bench_with_input(BenchmarkId::new("curve_open_dvec3", n), &n, |b, _| {
            b.iter(|| UniformBSpline::fit(black_box(&d64)).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("curve_open_vec3a", n), &n, |b, _| {
            b.iter(|| UniformBSpline::fit(black_box(&d32)).unwrap())
        });
        let mut curve64 = UniformBSpline::fit(&d64).unwrap();
        g.bench_with_input(BenchmarkId::new("refit_open_dvec3", n), &n, |b, _| {
            b.iter(|| curve64.refit(black_box(&d64)).unwrap())
        });
        let mut curve32 = UniformBSpline::fit(&d32).unwrap();
        g.bench_with_input(BenchmarkId::new("refit_open_vec3a", n), &n, |b, _| {
            b.iter(|| curve32.refit(black_box(&d32)).unwrap())
        });
    }
    g.finish();
}

fn evaluate(c: &mut Criterion) {
    let mut g = c.benchmark_group("evaluate");
    g.sample_size(10).measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_millis(500));
    let d: Vec<Vec3A> = data(1001).iter().map(|p| p.as_vec3a()).collect();
    let curve = UniformBSpline::fit(&d).unwrap();
    let count = 10_000_000;
    let sorted: Vec<f32> = (0..count).map(|k| (k as f64 * 1000.0 / count as f64) as f32).collect();
    let random: Vec<f32> = uniform(count).iter().map(|x| (x * 1000.0) as f32).collect();
    let mut out = vec![Vec3A::ZERO; count];
    g.throughput(Throughput::Elements(count as u64));
    g.bench_function("positions_sorted_vec3a_1000seg", |b| {
        b.iter(|| curve.positions_into(black_box(&sorted), &mut out))
    });
    g.bench_function("positions_random_vec3a_1000seg", |b| {
        b.iter(|| curve.positions_into(black_box(&random), &mut out))
    });
    // The plain reference: a Horner loop over the same coefficients, the segment clamped.
    let segs = curve.segments();
    let plain = |us: &[f32], out: &mut [Vec3A]| {
        let last = segs.len() - 1;
        for (o, &u) in out.iter_mut().zip(us) {
            let i = (u.max(0.0) as usize).min(last);
            let t = u - i as f32;
            let [a0, a1, a2, a3] = segs[i];
            *o = a0 + (a1 + (a2 + a3 * t) * t) * t;
        }
    };
    g.bench_function("plain_horner_sorted_vec3a_1000seg", |b| b.iter(|| plain(black_box(&sorted), &mut out)));
    g.bench_function("plain_horner_random_vec3a_1000seg", |b| b.iter(|| plain(black_box(&random), &mut out)));
    let d64 = data(1001);
    let curve64 = UniformBSpline::fit(&d64).unwrap();
    let sorted64: Vec<f64> = (0..count).map(|k| k as f64 * 1000.0 / count as f64).collect();
    let mut out64 = vec![DVec3::ZERO; count];
    g.bench_function("positions_sorted_dvec3_1000seg", |b| {
        b.iter(|| curve64.positions_into(black_box(&sorted64), &mut out64))
    });
    let segs64 = curve64.segments();
    g.bench_function("plain_horner_sorted_dvec3_1000seg", |b| {
        b.iter(|| {
            let last = segs64.len() - 1;
            for (o, &u) in out64.iter_mut().zip(black_box(&sorted64)) {
                let i = (u.max(0.0) as usize).min(last);
                let t = u - i as f64;
                let [a0, a1, a2, a3] = segs64[i];
                *o = a0 + (a1 + (a2 + a3 * t) * t) * t;
            }
        })
    });
    g.finish();
}

fn arc_length(c: &mut Criterion) {
    let mut g = c.benchmark_group("arc_length");
    g.sample_size(10).measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_millis(500));
    let big = UniformBSpline::fit(&data(100_001)).unwrap();
    g.throughput(Throughput::Elements(100_000));
    for acc in [1e-3, 1e-6] {
        g.bench_function(format!("table_build_100k_segments_acc{acc:e}"), |b| {
            b.iter(|| ArcLengthTable::new(black_box(&big), acc).unwrap())
        });
    }
    // The plain reference: a cumulative 5-point Gauss–Legendre length per segment (no error
    // control, no inverse), into a fresh vector as the table is.
    const GL5: [(f64, f64); 5] = [
        (0.046_910_077_030_668, 0.118_463_442_528_095),
        (0.230_765_344_947_158, 0.239_314_335_249_683),
        (0.5, 0.284_444_444_444_444),
        (0.769_234_655_052_842, 0.239_314_335_249_683),
        (0.953_089_922_969_332, 0.118_463_442_528_095),
    ];
    g.bench_function("plain_gauss5_cumulative_100k_segments", |b| {
        b.iter(|| {
            let mut s = 0.0;
            let mut out = Vec::with_capacity(big.segment_count() + 1);
            out.push(0.0);
            for seg in black_box(&big).segments() {
                let q = SpeedQuartic::new(seg);
                s += GL5.iter().map(|&(x, w)| w * q.speed(x)).sum::<f64>();
                out.push(s);
            }
            out
        })
    });
    let curve = UniformBSpline::fit(&data(1001)).unwrap();
    let table = ArcLengthTable::new(&curve, 1e-6).unwrap();
    let queries: Vec<f64> = uniform(100_000).iter().map(|x| x * table.length()).collect();
    let mut sorted = queries.clone();
    sorted.sort_by(f64::total_cmp);
    g.throughput(Throughput::Elements(queries.len() as u64));
    g.bench_function("param_at_length_random_1000seg", |b| {
        b.iter(|| queries.iter().map(|&s| table.param_at_length(black_box(s))).sum::<f64>())
    });
    // The plain reference: a binary search over cumulative segment lengths (5-point
    // Gauss–Legendre) and a linear step within the segment (no accuracy guarantee).
    let cumulative: Vec<f64> = std::iter::once(0.0)
        .chain(curve.segments().iter().scan(0.0, |s, seg| {
            let q = SpeedQuartic::new(seg);
            *s += GL5.iter().map(|&(x, w)| w * q.speed(x)).sum::<f64>();
            Some(*s)
        }))
        .collect();
    g.bench_function("plain_binary_search_lerp_1000seg", |b| {
        b.iter(|| {
            queries
                .iter()
                .map(|&s| {
                    let s = black_box(s);
                    let k = cumulative.partition_point(|&c| c <= s).clamp(1, cumulative.len() - 1) - 1;
                    k as f64 + (s - cumulative[k]) / (cumulative[k + 1] - cumulative[k])
                })
                .sum::<f64>()
        })
    });
    g.bench_function("param_at_length_sorted_cursor_1000seg", |b| {
        b.iter(|| {
            let mut cursor = LengthCursor::default();
            sorted.iter().map(|&s| table.param_at_length_cached(black_box(s), &mut cursor)).sum::<f64>()
        })
    });
    g.bench_function("length_at_random_1000seg", |b| {
        b.iter(|| {
            queries.iter().map(|&s| table.length_at(black_box(s / table.length() * 1000.0))).sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(benches, fit, evaluate, arc_length);
criterion_main!(benches);
