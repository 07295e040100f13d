//! Per-frame costs of the viewer: the CPU work for 10^4 animated instances (animation,
//! instance data, upload, encoding), and a whole headless frame at 1280x720 of the default
//! scene on whatever adapter is present (lavapipe here).
//!
//! `cargo bench -p kinema-viewer`

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use kinema_anim::{Scene, parse_scene};
use kinema_viewer::content::SceneContent;
use kinema_viewer::{Content, FrameData, Headless, Overlays};

#[path = "../tests/common/crowds.rs"]
mod crowds;

const NONE: Overlays =
    Overlays { curve: false, keys: false, control: false, frames: false, speed: false, grid: true };

/// `count` banking paper planes around a loop, 1.2 ms apart.
fn swarm(count: u32) -> Content {
    crowds::content(&crowds::planes(count, 0.0012))
}

/// `count` Foxes walking and running along fox.ron's path (Walk and Run cross-faded by path
/// speed, stride-matched), each copy a little behind the one before.
fn foxes(count: u32) -> Content {
    let fox = kinema_testkit::khronos("Fox/glTF-Binary/Fox.glb");
    crowds::content(&crowds::foxes(&fox, count))
}

/// Times `work` `iters` times; after each, submits what it encoded (or the pending uploads)
/// and waits for lavapipe to finish, outside the timed part (it shares the two cores).
fn timed_then_drawn(
    h: &mut Headless,
    iters: u64,
    mut work: impl FnMut(&mut Headless) -> Option<wgpu::CommandBuffer>,
) -> Duration {
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        let start = std::time::Instant::now();
        let commands = work(h);
        total += start.elapsed();
        h.ctx.queue.submit(commands);
        let _ = h.ctx.device.poll(wgpu::PollType::Wait { submission_index: None, timeout: None });
    }
    total
}

/// Encodes the already prepared frame's pass.
fn encode_prepared(h: &mut Headless) -> Option<wgpu::CommandBuffer> {
    let mut enc = h.ctx.device.create_command_encoder(&Default::default());
    h.renderer.draw(&mut enc, &h.offscreen_view(), &h.frame);
    Some(enc.finish())
}

fn frames(c: &mut Criterion) {
    let mut g = c.benchmark_group("viewer");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    let mut content = swarm(10_000);
    let mut frame = FrameData::default();
    let mut t = 0.0;
    g.bench_function("build_frame 10^4 instances (animation + instance data)", |b| {
        b.iter(|| {
            t += 1.0 / 60.0;
            content.build_frame(t, NONE, &mut frame);
            black_box(frame.instances.len())
        })
    });
    let mut crowd = foxes(1000);
    {
        let foxes = &mut crowd;
        let mut frame = FrameData::default();
        let mut t = 0.0;
        g.bench_function("build_frame 10^3 Foxes (blend + stride matching, joints, instances)", |b| {
            b.iter(|| {
                t += 1.0 / 60.0;
                foxes.build_frame(t, NONE, &mut frame);
                black_box(frame.joints.len())
            })
        });
    }
    match Headless::new(1280, 720) {
        Ok(mut h) => {
            h.load(&content);
            // Timed: animation, instance data, uploads and encoding. Not timed: submitting and
            // waiting for lavapipe to draw (it runs on the same two cores).
            g.bench_function("CPU frame 10^4 instances (animation, upload, encoding)", |b| {
                b.iter_custom(|iters| {
                    timed_then_drawn(&mut h, iters, |h| {
                        t += 1.0 / 60.0;
                        Some(h.encode_frame(&mut content, t, NONE))
                    })
                })
            });
            {
                let foxes = &mut crowd;
                // Timed: the Foxes' frame and its upload (joints, instances, morph weights);
                // not timed: the submission of the writes (nothing is drawn: lavapipe takes
                // seconds over a thousand skinned Foxes).
                h.load(foxes);
                g.bench_function("CPU frame 10^3 Foxes (blend + stride matching, joints, upload)", |b| {
                    b.iter_custom(|iters| {
                        timed_then_drawn(&mut h, iters, |h| {
                            t += 1.0 / 60.0;
                            foxes.build_frame(t, NONE, &mut h.frame);
                            let cam = h.frame.camera;
                            h.renderer.prepare(&h.ctx, &h.frame, &cam);
                            None
                        })
                    })
                });
                h.load(&content);
            }
            // The parts: upload alone and encoding alone, on a frame already built.
            h.encode_frame(&mut content, t, NONE);
            g.bench_function("upload 10^4 instances (prepare)", |b| {
                b.iter_custom(|iters| {
                    timed_then_drawn(&mut h, iters, |h| {
                        let cam = h.frame.camera;
                        h.renderer.prepare(&h.ctx, &h.frame, &cam);
                        None
                    })
                })
            });
            g.bench_function("encode 10^4 instances (one pass)", |b| {
                b.iter_custom(|iters| timed_then_drawn(&mut h, iters, encode_prepared))
            });
            let mut default =
                Content::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/default.ron"))
                    .unwrap();
            h.load(&default);
            default.build_frame(1.0, Overlays::default(), &mut h.frame);
            let cam = h.frame.camera;
            h.renderer.prepare(&h.ctx, &h.frame, &cam);
            g.bench_function("encode default scene (one pass)", |b| {
                b.iter_custom(|iters| timed_then_drawn(&mut h, iters, encode_prepared))
            });
            g.bench_function("headless 1280x720 default scene (render + readback)", |b| {
                b.iter(|| {
                    t += 1.0 / 60.0;
                    black_box(h.render(&mut default, t, Overlays::default(), None).unwrap().len())
                })
            });
            // The same frame without the shadow pass and the environment light: what the new
            // lighting costs over plain PBR shading with one light.
            if let Content::Scene(s) = &mut default {
                (s.scene.light.shadows, s.scene.light.environment) = (false, 0.0);
            }
            g.bench_function("headless 1280x720 default scene, no shadows or environment", |b| {
                b.iter(|| {
                    t += 1.0 / 60.0;
                    black_box(h.render(&mut default, t, Overlays::default(), None).unwrap().len())
                })
            });
            h.load(&content);
            g.bench_function("headless 1280x720 10^4 instances (render + readback)", |b| {
                b.iter(|| {
                    t += 1.0 / 60.0;
                    black_box(h.render(&mut content, t, NONE, None).unwrap().len())
                })
            });
        }
        Err(e) => eprintln!("skipping GPU benchmarks: {e}"),
    }
    g.finish();
}

/// The start-up cost of the environment light: prefiltering the sky into the renderer's
/// specular cube (64² faces, 5 levels, 256 samples a texel) and BRDF table (32²), beside
/// the SH9 irradiance alone.
fn environment(c: &mut Criterion) {
    use kinema_viewer::environment::{Ibl, Sky};
    let mut g = c.benchmark_group("environment");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("prefilter sky (cube 64, BRDF 32)", |b| {
        b.iter(|| black_box(Ibl::new(&Sky::default(), 64, 32)))
    });
    g.bench_function("irradiance only (cube 4, BRDF 1)", |b| {
        b.iter(|| black_box(Ibl::new(&Sky::default(), 4, 1)))
    });
    g.finish();
}

/// One drag step of edit mode on a 1000-key path: the key moved, the scene rebuilt from the
/// edited spec and handed to the content (overlays and bindings rebuilt, models kept), beside
/// the scene rebuild alone.
fn edit(c: &mut Criterion) {
    use glam::DVec3;
    use kinema_anim::{PathRef, SceneEditor};
    let keys: Vec<String> = (0..1000)
        .map(|i| {
            let x = i as f64;
            format!(
                "(time: {}, position: ({}, {}, {}))",
                x * 0.1,
                (x * 0.1).sin() * 10.0,
                (x * 0.037).cos() * 3.0,
                x * 0.05
            )
        })
        .collect();
    let text =
        format!("(objects: [(name: \"long\", timing: ConstantSpeed, path: (keys: [{}]))])", keys.join(", "));
    let spec = parse_scene(&text, "long").unwrap();
    let scene = Scene::build(&spec, "long", Path::new(".")).unwrap();
    let mut content = SceneContent::new(scene, Path::new("long")).unwrap();
    let mut editor = SceneEditor::new(spec);
    let mut g = c.benchmark_group("edit");
    g.sample_size(20).measurement_time(Duration::from_secs(4)).warm_up_time(Duration::from_millis(500));
    let mut step = 0.0;
    g.bench_function("drag_rebuild_and_set_scene_1000_keys", |b| {
        b.iter(|| {
            step += 1e-3;
            editor.drag_key(PathRef::Object(0), 500, DVec3::new(step, 1.0, 25.0)).unwrap();
            let scene = Scene::build(editor.spec(), "long", Path::new(".")).unwrap();
            content.set_scene(black_box(scene)).unwrap();
        })
    });
    g.bench_function("scene_rebuild_only_1000_keys", |b| {
        b.iter(|| black_box(Scene::build(editor.spec(), "long", Path::new(".")).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, frames, environment, edit);
criterion_main!(benches);
