//! glTF: exporting a scene of 1000 objects with 100 keys each, and sampling a glTF animation
//! of 1000 channels at 10^4 times.
//!
//! `cargo bench -p kinema-gltf --bench gltf`

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::DVec3;
use kinema_anim::{
    CameraSpec, KeySpec, LightSpec, LoopMode, ModelSource, ObjectSpec, Orientation, PathSpec, Playback,
    Scene, SceneSpec, Shape, Timing,
};
use kinema_gltf::{
    AnimationSet, Channel, Clip, ExportOptions, Interpolation, NodePose, Property, export_scene,
};

/// 1000 objects, 100 keys each, on offset helices; half keyed (exact), half constant speed.
fn scene(timing_mix: bool) -> Scene {
    let objects = (0..1000)
        .map(|k| {
            let phase = k as f64 * 0.37;
            let keys = (0..100)
                .map(|i| {
                    let t = i as f64 * 0.1;
                    KeySpec {
                        time: t,
                        position: DVec3::new((t + phase).cos() * 5.0, t * 0.2, (t + phase).sin() * 5.0),
                    }
                })
                .collect();
            ObjectSpec {
                name: format!("o{k}"),
                model: ModelSource::Builtin(Shape::Arrow),
                scale: 1.0,
                color: None,
                path: PathSpec { keys, closed: false },
                timing: if timing_mix && k % 2 == 1 { Timing::ConstantSpeed } else { Timing::Keyed },
                orientation: Orientation::default(),
                playback: Playback { mode: LoopMode::Once, ..Playback::default() },
                copies: None,
                clip: None,
                events: Vec::new(),
                parent: None,
                scale_keys: Vec::new(),
                roll_keys: Vec::new(),
            }
        })
        .collect();
    let spec = SceneSpec { camera: CameraSpec::default(), light: LightSpec::default(), objects };
    Scene::build(&spec, "bench", Path::new(".")).unwrap()
}

fn export(c: &mut Criterion) {
    let mut g = c.benchmark_group("export");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    let keyed = scene(false);
    g.throughput(Throughput::Elements(1000));
    g.bench_function("1000 objects x 100 keys, keyed + follow", |b| {
        b.iter(|| black_box(export_scene(&keyed, &ExportOptions::default()).unwrap().glb().len()))
    });
    let mixed = scene(true);
    g.bench_function("1000 objects x 100 keys, half constant speed + follow", |b| {
        b.iter(|| black_box(export_scene(&mixed, &ExportOptions::default()).unwrap().glb().len()))
    });
    g.finish();
}

fn sample(c: &mut Criterion) {
    // 1000 channels on 334 nodes (translation, rotation, scale), 100 keys each, mixed modes.
    let mut channels = Vec::new();
    for k in 0..1000 {
        let times: Vec<f32> = (0..100).map(|i| i as f32 * 0.1).collect();
        let (property, width) =
            [(Property::Translation, 3), (Property::Rotation, 4), (Property::Scale, 3)][k % 3];
        let interpolation =
            [Interpolation::Linear, Interpolation::CubicSpline, Interpolation::Step][(k / 3) % 3];
        let per = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
        let mut values = Vec::new();
        for i in 0..100 * per {
            let a = i as f32 * 0.05 + k as f32;
            if width == 4 {
                let q = glam::Quat::from_rotation_y(a);
                values.extend(q.to_array());
            } else {
                values.extend([a.sin(), a.cos(), a * 0.01]);
            }
        }
        channels.push(Channel::new(k / 3, property, interpolation, times, values, width).unwrap());
    }
    let set = AnimationSet {
        node_names: (0..334).map(|i| format!("n{i}")).collect(),
        rest: vec![NodePose::default(); 334],
        clips: vec![Clip::new("bench".into(), channels)],
    };
    let mut poses = vec![NodePose::default(); 334];
    let mut g = c.benchmark_group("sample");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    g.throughput(Throughput::Elements(1000 * 10_000));
    g.bench_function("1000 channels x 10^4 times", |b| {
        b.iter(|| {
            for i in 0..10_000 {
                set.sample_into(&[0], i as f64 * 0.00099, &mut poses);
            }
            black_box(&poses);
        })
    });
    g.finish();
}

criterion_group!(benches, export, sample);
criterion_main!(benches);
