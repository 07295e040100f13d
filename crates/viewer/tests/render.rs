//! Headless renders checked by their pixels, on whatever adapter wgpu finds (lavapipe in CI).
//!
//! With `CI=true` a missing adapter fails these tests; elsewhere they are skipped with a
//! message naming the package to install.

use std::path::{Path, PathBuf};

use glam::Vec3;
use kinema_viewer::{Camera, Content, Overlays};

mod common;
use common::headless;

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")
}

use common::khronos as samples;

const NONE: Overlays =
    Overlays { curve: false, keys: false, control: false, frames: false, speed: false, grid: false };

fn pixel(img: &image::RgbaImage, x: f32, y: f32) -> [u8; 4] {
    img.get_pixel((x as u32).min(img.width() - 1), (y as u32).min(img.height() - 1)).0
}

/// The largest colour difference from `bg` within `r` pixels of `(x, y)`.
fn near_differs(img: &image::RgbaImage, x: f32, y: f32, r: i32, bg: [u8; 4]) -> u32 {
    let mut best = 0;
    for dy in -r..=r {
        for dx in -r..=r {
            let (px, py) = (x as i32 + dx, y as i32 + dy);
            if px < 0 || py < 0 || px >= img.width() as i32 || py >= img.height() as i32 {
                continue;
            }
            let p = img.get_pixel(px as u32, py as u32).0;
            let d = (0..3).map(|k| (p[k] as i32 - bg[k] as i32).unsigned_abs()).sum();
            best = best.max(d);
        }
    }
    best
}

#[test]
fn objects_appear_where_the_animation_puts_them() {
    let Some(mut h) = headless(320, 240) else { return };
    let mut content = Content::load(&assets().join("scenes/seed_open.ron")).unwrap();
    h.load(&content);
    let bg = {
        let img = h.render(&mut content, 0.0, NONE, None).unwrap();
        pixel(&img, 2.0, 2.0)
    };
    // The background is the documented colour, sRGB-encoded: linear 0.012 → 28.
    assert!((bg[0] as i32 - 28).abs() <= 2 && bg[3] == 255, "background {bg:?}");
    let mut places = Vec::new();
    for t in [0.5, 3.5] {
        let img = h.render(&mut content, t, NONE, None).unwrap();
        let Content::Scene(s) = &content else { panic!() };
        let p = s.position(0, t);
        let (x, y) = h.frame.camera.project(p, 320, 240).expect("object in view");
        assert!(near_differs(&img, x, y, 2, bg) > 60, "t = {t}: nothing drawn at ({x}, {y})");
        places.push((x, y, img));
    }
    // Two times: two different pictures, each object where its own time puts it.
    let (a, b) = (&places[0], &places[1]);
    assert!(((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt() > 20.0);
    assert_ne!(a.2.as_raw(), b.2.as_raw());
    assert!(near_differs(&a.2, b.0, b.1, 1, bg) < 30, "at t = 0.5 the place of t = 3.5 is empty");
}

#[test]
fn renders_are_deterministic() {
    let Some(mut h) = headless(160, 120) else { return };
    let mut content = Content::load(&assets().join("scenes/default.ron")).unwrap();
    h.load(&content);
    let a = h.render(&mut content, 2.0, Overlays::default(), None).unwrap();
    let b = h.render(&mut content, 2.0, Overlays::default(), None).unwrap();
    assert_eq!(a.as_raw(), b.as_raw());
}

#[test]
fn overlays_draw_lines() {
    let Some(mut h) = headless(200, 150) else { return };
    let mut content = Content::load(&assets().join("scenes/seed_open.ron")).unwrap();
    h.load(&content);
    let plain = h.render(&mut content, 0.0, NONE, None).unwrap();
    let curve = h.render(&mut content, 0.0, Overlays { curve: true, ..NONE }, None).unwrap();
    let changed = plain.as_raw().chunks(4).zip(curve.as_raw().chunks(4)).filter(|(a, b)| a != b).count();
    assert!(changed > 100, "{changed} pixels changed by the curve overlay");
    // A key point D_1 lies on the curve: the curve overlay covers its pixel.
    let Content::Scene(s) = &content else { panic!() };
    let d1 = s.scene.animator.paths()[0].curve().position(1.0).as_vec3();
    let (x, y) = h.frame.camera.project(d1, 200, 150).unwrap();
    assert!(near_differs(&curve, x, y, 1, pixel(&plain, x, y)) > 40);
}

#[test]
fn textured_and_vertex_coloured_models_look_right() {
    let Some(mut h) = headless(256, 256) else { return };
    let look = Camera::look_at(Vec3::new(1.2, 1.0, 1.6), Vec3::ZERO, 40.0, 1.0);
    {
        let path = samples("BoxTextured/glTF-Binary/BoxTextured.glb");
        let mut c = Content::load(&path).unwrap();
        h.load(&c);
        let img = h.render(&mut c, 0.0, NONE, Some(look)).unwrap();
        let (x, y) = look.project(Vec3::ZERO, 256, 256).unwrap();
        // The Cesium logo texture: the box face around the centre has several distinct colours.
        let mut colours = std::collections::HashSet::new();
        for dy in -40..40 {
            for dx in -40..40 {
                let p = pixel(&img, x + dx as f32, y + dy as f32);
                colours.insert([p[0] / 32, p[1] / 32, p[2] / 32]);
            }
        }
        assert!(colours.len() >= 6, "only {} colours: texture missing?", colours.len());
    }
    {
        let path = samples("BoxVertexColors/glTF-Binary/BoxVertexColors.glb");
        let mut c = Content::load(&path).unwrap();
        h.load(&c);
        let img = h.render(&mut c, 0.0, NONE, Some(look)).unwrap();
        let (x, y) = look.project(Vec3::ZERO, 256, 256).unwrap();
        let p = pixel(&img, x, y);
        let spread = p[..3].iter().max().unwrap() - p[..3].iter().min().unwrap();
        assert!(spread > 20, "vertex colours should tint the box: {p:?}");
    }
}

#[test]
fn a_glb_plays_its_own_animation() {
    let path = samples("BoxAnimated/glTF-Binary/BoxAnimated.glb");
    let Some(mut h) = headless(160, 120) else { return };
    let mut c = Content::load(&path).unwrap();
    h.load(&c);
    let a = h.render(&mut c, 0.0, NONE, None).unwrap();
    let b = h.render(&mut c, 1.5, NONE, None).unwrap();
    assert_ne!(a.as_raw(), b.as_raw(), "the animation moves the box");
}

#[test]
fn every_mesh_sample_loads_or_fails_clearly() {
    let dir = samples("");
    let mut loaded = 0;
    let mut refused = Vec::new();
    let mut files: Vec<PathBuf> = Vec::new();
    for model in std::fs::read_dir(&dir).unwrap() {
        let model = model.unwrap().path();
        if !model.is_dir() {
            continue;
        }
        for variant in std::fs::read_dir(&model).unwrap() {
            let v = variant.unwrap().path();
            if v.is_dir() {
                for f in std::fs::read_dir(&v).unwrap() {
                    let f = f.unwrap().path();
                    if f.extension().is_some_and(|e| e == "gltf" || e == "glb") {
                        files.push(f);
                    }
                }
            } else if v.extension().is_some_and(|e| e == "gltf" || e == "glb") {
                files.push(v);
            }
        }
    }
    files.sort();
    assert!(files.len() > 40, "{} files", files.len());
    for f in &files {
        match std::panic::catch_unwind(|| Content::load(f)) {
            Ok(Ok(c)) => {
                assert!(!c.models().is_empty());
                loaded += 1;
            }
            Ok(Err(e)) => {
                let msg = e.to_string();
                assert!(msg.contains(&*f.display().to_string()), "{msg}");
                assert!(msg.contains("extension"), "{}: unexpected failure: {msg}", f.display());
                refused.push(msg);
            }
            Err(_) => panic!("{} panicked", f.display()),
        }
    }
    assert!(loaded >= 40, "{loaded} loaded");
    // Draco and meshopt files are the ones refused, by name.
    assert!(refused.iter().all(|m| m.contains("Draco") || m.contains("meshopt")), "{refused:?}");
    assert!(!refused.is_empty());
}

/// A CPU-deformed copy of the content's model at time `t` (morph deltas added, vertices
/// skinned with `kinema_gltf::skin_point`, node transforms applied), drawn with identity
/// instances: the reference the GPU's morphing and skinning must reproduce.
fn cpu_reference(
    path: &Path,
    model: &kinema_viewer::Model,
    t: f64,
) -> (kinema_viewer::Model, kinema_viewer::FrameData) {
    use glam::Mat4;
    use kinema_gltf::{AnimationSet, NodePose, Skeleton, read_gltf, skin_point};
    use kinema_viewer::{Batch, InstanceRaw};
    let g = read_gltf(path).unwrap();
    let set = AnimationSet::from_gltf(&g).unwrap();
    let skeleton = Skeleton::from_gltf(&g).unwrap();
    let clips = kinema_viewer::content::default_clips(&set);
    let mut poses = vec![NodePose::default(); set.rest.len()];
    set.sample_into(&clips, t, &mut poses);
    let mut world = vec![Mat4::IDENTITY; poses.len()];
    skeleton.world_matrices(&poses, &mut world);
    let mut out = model.clone();
    out.primitives.clear();
    let mut frame = kinema_viewer::FrameData::default();
    for &node in &model.order {
        let n = &model.nodes[node];
        let matrices: Option<Vec<kinema_gltf::JointMatrix>> = n.skin.map(|s| {
            let mut m = vec![kinema_gltf::JointMatrix::IDENTITY; skeleton.skins[s].joints.len()];
            skeleton.skinning_matrices(s, &world, &mut m);
            m
        });
        for &p in &n.primitives {
            let source = &model.primitives[p];
            let mut prim = source.clone();
            for (i, v) in prim.vertices.iter_mut().enumerate() {
                let pos = source.morphed_position(i, &poses[node].weights);
                let placed = match &matrices {
                    Some(m) => skin_point(pos, &v.influences(), m),
                    None => world[node].transform_point3(pos),
                };
                v.position = placed.to_array();
                (v.weights0, v.weights1) = ([0.0; 4], [0.0; 4]);
            }
            prim.morphs = None;
            let start = frame.instances.len() as u32;
            frame.instances.push(InstanceRaw::new(Mat4::IDENTITY));
            frame.batches.push(Batch {
                model: 0,
                primitive: out.primitives.len(),
                start,
                count: 1,
                mirrored: false,
            });
            out.primitives.push(prim);
        }
    }
    (out, frame)
}

/// Pixels that differ from the background, as a mask.
fn silhouette(img: &image::RgbaImage) -> Vec<bool> {
    let bg = *img.get_pixel(0, 0);
    img.pixels().map(|p| p.0.iter().zip(bg.0).any(|(a, b)| a.abs_diff(b) > 6)).collect()
}

fn iou(a: &[bool], b: &[bool]) -> f64 {
    let inter = a.iter().zip(b).filter(|(x, y)| **x && **y).count();
    let union = a.iter().zip(b).filter(|(x, y)| **x || **y).count();
    inter as f64 / union.max(1) as f64
}

#[test]
fn skinned_and_morphed_models_match_the_cpu_reference() {
    let Some(mut h) = headless(160, 120) else { return };
    let models = [
        ("CesiumMan/glTF-Binary/CesiumMan.glb", [0.4, 1.3]),
        ("Fox/glTF-Binary/Fox.glb", [0.9, 2.6]),
        ("RiggedSimple/glTF-Binary/RiggedSimple.glb", [0.6, 1.9]),
        ("AnimatedMorphCube/glTF-Binary/AnimatedMorphCube.glb", [0.5, 1.5]),
    ];
    for (rel, times) in models {
        let path = samples(rel);
        let mut content = Content::load(&path).unwrap();
        h.load(&content);
        let rest = silhouette(&h.render(&mut content, 0.0, NO_OVERLAYS, None).unwrap());
        let model = content.models()[0].clone();
        for t in times {
            let gpu_img = h.render(&mut content, t, NO_OVERLAYS, None).unwrap();
            let camera = h.frame.camera;
            let gpu = silhouette(&gpu_img);
            let (cpu_model, mut frame) = cpu_reference(&path, &model, t);
            frame.camera = camera;
            frame.light = h.frame.light;
            frame.background = h.frame.background;
            // The same ground and shadow-map extent, so the shadows match too.
            frame.ground = h.frame.ground;
            frame.bounds = h.frame.bounds;
            h.renderer.set_models(&h.ctx, &[&cpu_model]);
            let cpu = silhouette(&h.render_frame(&frame, &camera).unwrap());
            h.load(&content);
            let (same, moved) = (iou(&gpu, &cpu), iou(&gpu, &rest));
            eprintln!(
                "{rel} t = {t}: silhouette IoU with the CPU reference {same:.4}, with t = 0 {moved:.4}"
            );
            assert!(same > 0.98, "{rel} at {t}: GPU and CPU silhouettes differ (IoU {same})");
            assert!(moved < 0.97, "{rel} at {t}: the model did not move (IoU with t = 0: {moved})");
        }
    }
}

const NO_OVERLAYS: Overlays =
    Overlays { curve: false, keys: false, control: false, frames: false, speed: false, grid: false };
