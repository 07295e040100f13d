//! Per-frame batch evaluation: N objects on one shared 1000-segment path, each at its own
//! time (playback offset), constant-speed timing, follow orientation (rotation-minimizing
//! frames), one `Affine3A` written per object.
//!
//! `cargo bench -p kinema-anim --features rayon`

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::{Affine3A, DVec3};
use kinema_anim::{
    Animator, AnimatorBuilder, MotionPath, Orientation, Playback, Playhead, Timing, TrackSpec,
};

fn animator(objects: usize, timing: Timing, orientation: Orientation) -> (Animator, Playhead) {
    let a = tracks(objects, timing, orientation, false).build().unwrap();
    let playhead = Playhead::new(&a);
    (a, playhead)
}

/// `scattered`: track `k` gets the offset of a pseudo-random slot (a fixed permutation), so
/// neighbouring tracks are far apart on the path (no cache locality between them).
fn tracks(objects: usize, timing: Timing, orientation: Orientation, scattered: bool) -> AnimatorBuilder {
    let keys: Vec<(f64, DVec3)> = (0..=1000)
        .map(|i| {
            let x = i as f64;
            (
                x * 0.1,
                DVec3::new(
                    (x * 0.1).sin() * 10.0 + x * 0.05,
                    (x * 0.037).cos() * 3.0,
                    (x * 0.13).cos() * 8.0,
                ),
            )
        })
        .collect();
    let mut a = Animator::builder();
    let p = a.add_path(MotionPath::new(&keys, false, DVec3::Y).unwrap());
    let duration = 100.0;
    for k in 0..objects {
        // 2654435761 is prime and not a factor of the object counts used here, so
        // k -> k * 2654435761 mod objects is a permutation.
        let slot = if scattered { (k as u64 * 2_654_435_761 % objects as u64) as usize } else { k };
        let spec = TrackSpec {
            timing: timing.clone(),
            orientation: orientation.clone(),
            playback: Playback { offset: -(slot as f64) * duration / objects as f64, ..Playback::default() },
            scale: DVec3::ONE,
            offset: DVec3::ZERO,
            scale_keys: Vec::new(),
            roll_keys: Vec::new(),
        };
        a.add_track(p, &spec).unwrap();
    }
    a
}

fn frame(c: &mut Criterion) {
    let mut g = c.benchmark_group("frame");
    g.sample_size(10).measurement_time(Duration::from_secs(4)).warm_up_time(Duration::from_millis(500));
    for n in [10_000, 100_000, 1_000_000] {
        let mut out = vec![Affine3A::IDENTITY; n];
        g.throughput(Throughput::Elements(n as u64));
        let (a, mut ph) = animator(n, Timing::ConstantSpeed, Orientation::default());
        let mut t = 0.0;
        g.bench_with_input(BenchmarkId::new("constant_speed_follow", n), &n, |b, _| {
            b.iter(|| {
                t += 1.0 / 60.0;
                a.evaluate(&mut ph, black_box(t), &mut out)
            })
        });
        let mut t = 0.0;
        g.bench_with_input(BenchmarkId::new("constant_speed_follow_rayon", n), &n, |b, _| {
            b.iter(|| {
                t += 1.0 / 60.0;
                a.evaluate_par(&mut ph, black_box(t), &mut out)
            })
        });
        if n == 100_000 {
            let a = tracks(n, Timing::ConstantSpeed, Orientation::default(), true).build().unwrap();
            let mut ph = Playhead::new(&a);
            let mut t = 0.0;
            g.bench_with_input(BenchmarkId::new("constant_speed_follow_scattered", n), &n, |b, _| {
                b.iter(|| {
                    t += 1.0 / 60.0;
                    a.evaluate(&mut ph, black_box(t), &mut out)
                })
            });
            let (a, mut ph) = animator(n, Timing::KeyedLinear, Orientation::default());
            g.bench_with_input(BenchmarkId::new("keyed_linear_follow", n), &n, |b, _| {
                b.iter(|| a.evaluate(&mut ph, black_box(0.5), &mut out))
            });
            let bank = Orientation::Follow {
                up: DVec3::Y,
                frame: kinema_anim::FrameKind::RotationMinimizing,
                bank: Some(kinema_anim::Bank { max_deg: 45.0, strength: 1.0 }),
                forward: DVec3::Z,
                model_up: DVec3::Y,
            };
            let (a, mut ph) = animator(n, Timing::ConstantSpeed, bank);
            g.bench_with_input(BenchmarkId::new("constant_speed_follow_banked", n), &n, |b, _| {
                b.iter(|| a.evaluate(&mut ph, black_box(0.5), &mut out))
            });
            let (a, mut ph) = animator(n, Timing::ConstantSpeed, Orientation::Fixed(glam::DQuat::IDENTITY));
            g.bench_with_input(BenchmarkId::new("constant_speed_fixed_rotation", n), &n, |b, _| {
                b.iter(|| a.evaluate(&mut ph, black_box(0.5), &mut out))
            });
        }
    }
    g.finish();
}

/// Riders: 10^4 tracks where every second one rides on the one before it (5000 riders in
/// their parents' moving frames, composed in `f64` after the staged batch), beside the same
/// tracks without a hierarchy.
fn riders(c: &mut Criterion) {
    let mut g = c.benchmark_group("riders");
    g.sample_size(10).measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_millis(500));
    let n = 10_000;
    let mut out = vec![Affine3A::IDENTITY; n];
    g.throughput(Throughput::Elements(n as u64));
    let (plain, mut ph) = animator(n, Timing::ConstantSpeed, Orientation::default());
    g.bench_function("no_parents", |b| b.iter(|| plain.evaluate(&mut ph, black_box(0.5), &mut out)));
    let mut riding = tracks(n, Timing::ConstantSpeed, Orientation::default(), false);
    let ids: Vec<_> = riding.track_ids().collect();
    let parents: Vec<_> = ids.iter().enumerate().map(|(k, _)| (k % 2 == 1).then(|| ids[k - 1])).collect();
    riding.set_parents(&parents).unwrap();
    let riding = riding.build().unwrap();
    let mut ph = Playhead::new(&riding);
    g.bench_function("half_riding", |b| b.iter(|| riding.evaluate(&mut ph, black_box(0.5), &mut out)));
    g.finish();
}

/// Editing: one drag step of a key of a 1000-key path and the scene rebuilt from the edited
/// spec (the whole refit: spline, arc-length table, frames, validation), beside fitting the
/// same keys' spline alone.
fn edit(c: &mut Criterion) {
    use kinema_anim::{KeySpec, ObjectSpec, PathRef, PathSpec, Scene, SceneEditor, SceneSpec};
    let mut g = c.benchmark_group("edit");
    g.sample_size(20).measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_millis(500));
    let keys: Vec<KeySpec> = (0..1000)
        .map(|i| {
            let x = i as f64;
            KeySpec {
                time: x * 0.1,
                position: DVec3::new((x * 0.1).sin() * 10.0, (x * 0.037).cos() * 3.0, x * 0.05),
            }
        })
        .collect();
    let object = ObjectSpec {
        name: "long".into(),
        model: kinema_anim::ModelSource::default(),
        scale: 1.0,
        color: None,
        path: PathSpec { keys: keys.clone(), closed: false },
        timing: Timing::ConstantSpeed,
        orientation: Orientation::default(),
        playback: Playback::default(),
        copies: None,
        clip: None,
        scale_keys: Vec::new(),
        roll_keys: Vec::new(),
        events: Vec::new(),
        parent: None,
    };
    let spec = SceneSpec { camera: Default::default(), light: Default::default(), objects: vec![object] };
    let mut editor = SceneEditor::new(spec);
    let mut step = 0.0;
    g.bench_function("drag_and_rebuild_1000_keys", |b| {
        b.iter(|| {
            step += 1e-3;
            editor.drag_key(PathRef::Object(0), 500, DVec3::new(step, 1.0, 25.0)).unwrap();
            black_box(Scene::build(editor.spec(), "bench", std::path::Path::new(".")).unwrap())
        })
    });
    let points: Vec<DVec3> = keys.iter().map(|k| k.position).collect();
    g.bench_function("spline_fit_only_1000_keys", |b| {
        b.iter(|| black_box(kinema_curve::UniformBSpline::fit(black_box(&points)).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, frame, riders, edit);
criterion_main!(benches);
