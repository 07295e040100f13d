//! The PBR renderer checked by properties a broken one would fail, on lavapipe in CI: each
//! test draws a small synthetic model (or a Khronos test model) twice, changing one input,
//! and checks the pixels move the way the glTF material model says. Plus golden images of a
//! few scenes (made by kinema, `KINEMA_BLESS=1` rewrites them), compared with a tolerance.

use std::path::Path;

use glam::{Mat4, Vec2, Vec3};
use kinema_anim::Shape;
use kinema_viewer::material::{TextureRef, UvTransform};
use kinema_viewer::mesh::{ModelNode, Primitive};
use kinema_viewer::{
    AlphaMode, Batch, Camera, Content, FrameData, Headless, InstanceRaw, Light, Material, Model, Overlays,
    Vertex,
};

const SIZE: u32 = 96;

mod common;
use common::khronos;

fn headless() -> Option<Headless> {
    common::headless(SIZE, SIZE)
}

/// A 2×2 quad in the XY plane facing +Z, UVs (0,0) top left to (1,1), tangent +X.
fn quad(material: Material, z: f32) -> Primitive {
    let corners =
        [(-1.0, 1.0, 0.0, 0.0), (1.0, 1.0, 1.0, 0.0), (1.0, -1.0, 1.0, 1.0), (-1.0, -1.0, 0.0, 1.0)];
    let vertices = corners
        .iter()
        .map(|&(x, y, u, v)| Vertex {
            position: [x, y, z],
            normal: [0.0, 0.0, 1.0],
            uv: [u, v],
            uv1: [u, v],
            tangent: [1.0, 0.0, 0.0, 1.0],
            color: [1.0; 4],
            ..Vertex::default()
        })
        .collect();
    Primitive { vertices, indices: vec![0, 3, 2, 0, 2, 1], material, morphs: None }
}

/// A model of `prims` (one node each) with `images`.
fn model(prims: Vec<Primitive>, images: Vec<image::RgbaImage>) -> Model {
    let n = prims.len();
    let mut m = Model::from_shape(Shape::Cube, Vec3::ONE);
    m.primitives = prims;
    m.nodes = (0..n)
        .map(|i| ModelNode {
            name: format!("n{i}"),
            parent: None,
            rest: Default::default(),
            primitives: vec![i],
            skin: None,
        })
        .collect();
    m.order = (0..n).collect();
    m.images = images;
    m
}

fn tex(image: usize, srgb: bool) -> TextureRef {
    TextureRef { image, srgb, texcoord: 0, sampler: Default::default(), transform: UvTransform::default() }
}

/// The light of these tests: a key light from the front (`from`: where it comes from),
/// no environment unless asked, no shadows.
fn light(from: Vec3, intensity: f32, environment: f32) -> Light {
    Light {
        direction: -from.normalize(),
        radiance: Vec3::splat(intensity),
        environment,
        shadows: false,
        exposure: 1.0,
    }
}

/// Draws `m` (every primitive once, at the identity) seen from +Z.
fn draw(h: &mut Headless, m: &Model, light: Light) -> image::RgbaImage {
    draw_placed(h, m, light, Mat4::IDENTITY)
}

/// [`draw`] with every primitive placed by `placed`.
fn draw_placed(h: &mut Headless, m: &Model, light: Light, placed: Mat4) -> image::RgbaImage {
    h.renderer.set_models(&h.ctx, &[m]);
    let mut f = FrameData::default();
    for p in 0..m.primitives.len() {
        f.instances.push(InstanceRaw::new(placed));
        f.batches.push(Batch {
            model: 0,
            primitive: p,
            start: p as u32,
            count: 1,
            mirrored: kinema_viewer::instance::mirrors(&placed),
        });
    }
    f.light = light;
    f.background = Vec3::new(0.0, 0.0, 0.2);
    let cam = Camera::look_at(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 45.0, 2.0);
    h.render_frame(&f, &cam).unwrap()
}

fn at(img: &image::RgbaImage, u: f32, v: f32) -> [u8; 4] {
    img.get_pixel((u * (SIZE - 1) as f32) as u32, (v * (SIZE - 1) as f32) as u32).0
}

fn luma(p: [u8; 4]) -> i32 {
    i32::from(p[0]) + i32::from(p[1]) + i32::from(p[2])
}

#[test]
fn a_normal_map_changes_the_shading_of_a_flat_quad() {
    let Some(mut h) = headless() else { return };
    // A normal map tilted towards +X (tangent space (0.6, 0, 0.8)).
    let tilted = image::RgbaImage::from_pixel(4, 4, image::Rgba([204, 128, 230, 255]));
    let flat = image::RgbaImage::from_pixel(4, 4, image::Rgba([128, 128, 255, 255]));
    let mat = |img| Material {
        metallic: 0.0,
        roughness: 0.9,
        normal_texture: Some(tex(img, false)),
        ..Material::plastic(Vec3::splat(0.5))
    };
    let m = model(vec![quad(mat(0), 0.0)], vec![tilted]);
    let f = model(vec![quad(mat(0), 0.0)], vec![flat]);
    let from_right = light(Vec3::new(1.0, 0.0, 0.6), 3.0, 0.0);
    let from_left = light(Vec3::new(-1.0, 0.0, 0.6), 3.0, 0.0);
    let (tr, tl) =
        (luma(at(&draw(&mut h, &m, from_right), 0.5, 0.5)), luma(at(&draw(&mut h, &m, from_left), 0.5, 0.5)));
    let (fr, fl) =
        (luma(at(&draw(&mut h, &f, from_right), 0.5, 0.5)), luma(at(&draw(&mut h, &f, from_left), 0.5, 0.5)));
    // The flat map is symmetric; the tilted one faces the light on the right.
    assert!((fr - fl).abs() <= 3, "flat: {fr} vs {fl}");
    assert!(tr > fr + 30 && tl + 30 < fl, "tilted {tr}/{tl} vs flat {fr}/{fl}");
}

#[test]
fn emissive_strength_raises_the_emissive_pixels() {
    let Some(mut h) = headless() else { return };
    let mat = |s: f32| Material { emissive: [0.2 * s, 0.05 * s, 0.0], ..Material::plastic(Vec3::ZERO) };
    let dark = light(Vec3::Z, 0.0, 0.0);
    let one = at(&draw(&mut h, &model(vec![quad(mat(1.0), 0.0)], vec![]), dark), 0.5, 0.5);
    let four = at(&draw(&mut h, &model(vec![quad(mat(4.0), 0.0)], vec![]), dark), 0.5, 0.5);
    assert!(four[0] > one[0] + 40 && four[1] > one[1], "{one:?} -> {four:?}");
    // The Khronos test model: KHR_materials_emissive_strength is read into the factor.
    {
        let p = khronos("EmissiveStrengthTest/glTF-Binary/EmissiveStrengthTest.glb");
        let m = Model::load(&p).unwrap();
        let top = m
            .primitives
            .iter()
            .map(|p| p.material.emissive.iter().copied().fold(0.0, f32::max))
            .fold(0.0, f32::max);
        assert!(top > 1.5, "the strongest emissive factor is {top}");
    }
}

#[test]
fn blend_shows_the_background_and_mask_cuts_at_the_cutoff() {
    let Some(mut h) = headless() else { return };
    let green = Material { emissive: [0.0, 0.6, 0.0], ..Material::plastic(Vec3::ZERO) };
    let red = Material {
        base_color: [0.0, 0.0, 0.0, 0.5],
        emissive: [0.6, 0.0, 0.0],
        alpha: AlphaMode::Blend,
        ..Material::plastic(Vec3::ZERO)
    };
    let dark = light(Vec3::Z, 0.0, 0.0);
    // The blended quad in front, listed first: sorting must still draw it last.
    let p = at(
        &draw(&mut h, &model(vec![quad(red.clone(), 0.5), quad(green.clone(), 0.0)], vec![]), dark),
        0.5,
        0.5,
    );
    assert!(p[0] > 60 && p[1] > 60, "red over green at alpha 0.5: {p:?}");
    let opaque_red = Material { alpha: AlphaMode::Opaque, ..red };
    let p = at(&draw(&mut h, &model(vec![quad(opaque_red, 0.5), quad(green, 0.0)], vec![]), dark), 0.5, 0.5);
    assert!(p[1] < 10, "opaque hides: {p:?}");
    // MASK: alpha ramps 0 → 1 left to right; the cutoff 0.5 keeps the right half.
    let ramp = image::RgbaImage::from_fn(64, 1, |x, _| image::Rgba([255, 255, 255, (x * 4 + 2) as u8]));
    let masked = Material {
        base_color_texture: Some(tex(0, true)),
        alpha: AlphaMode::Mask { cutoff: 0.5 },
        ..Material::plastic(Vec3::ONE)
    };
    let img = draw(&mut h, &model(vec![quad(masked, 0.0)], vec![ramp]), light(Vec3::Z, 3.0, 0.0));
    let bg = at(&img, 0.02, 0.02);
    // The quad spans the middle of the view; sample a row through it.
    let (left, right) = (at(&img, 0.4, 0.5), at(&img, 0.6, 0.5));
    assert_eq!(left, bg, "alpha under the cutoff is discarded");
    assert!(luma(right) > luma(bg) + 100, "alpha over the cutoff is opaque: {right:?}");
}

#[test]
fn single_sided_materials_hide_their_back_faces_in_every_alpha_mode() {
    let Some(mut h) = headless() else { return };
    // Opaque single-sided materials are culled by the pipeline, the others discard back
    // faces in the shader: the same result either way.
    let dark = light(Vec3::Z, 0.0, 0.0);
    let turned = Mat4::from_rotation_y(std::f32::consts::PI);
    for alpha in [AlphaMode::Opaque, AlphaMode::Mask { cutoff: 0.5 }, AlphaMode::Blend] {
        for double_sided in [false, true] {
            let mat =
                Material { emissive: [0.0, 0.8, 0.0], alpha, double_sided, ..Material::plastic(Vec3::ZERO) };
            let m = model(vec![quad(mat, 0.0)], vec![]);
            let front = at(&draw(&mut h, &m, dark), 0.5, 0.5);
            let back = at(&draw_placed(&mut h, &m, dark, turned), 0.5, 0.5);
            assert!(front[1] > 100, "{alpha:?}, double-sided {double_sided}: front {front:?}");
            if double_sided {
                assert!(back[1] > 100, "{alpha:?}: a double-sided back face is drawn: {back:?}");
            } else {
                assert!(back[1] < 10, "{alpha:?}: a single-sided back face is not: {back:?}");
            }
        }
    }
}

#[test]
fn mirrored_nodes_show_their_front_faces() {
    // Khronos NegativeScaleTest: a board of single-sided quads whose faces show a green check
    // when the winding is right and a red cross when it is not, for nodes scaled by 1 and -1
    // (glTF 2.0 §3.7.4: a negative determinant makes the front faces clockwise).
    let p = khronos("NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb");
    let Some(mut h) = common::headless(480, 270) else { return };
    let mut c = Content::load(&p).unwrap();
    h.load(&c);
    let img = h.render(&mut c, 0.0, Overlays::default(), None).unwrap();
    let count = |f: fn(i32, i32, i32) -> bool| {
        img.pixels().filter(|p| f(i32::from(p[0]), i32::from(p[1]), i32::from(p[2]))).count()
    };
    let red = count(|r, g, b| r > g + 60 && r > b + 60);
    let green = count(|r, g, b| g > r + 60 && g > b + 60);
    assert!(red == 0 && green > 200, "{red} red (cross) and {green} green (check) pixels");
}

#[test]
fn unlit_ignores_the_lights() {
    let Some(mut h) = headless() else { return };
    let mat = Material { unlit: true, ..Material::plastic(Vec3::new(0.2, 0.4, 0.1)) };
    let m = model(vec![quad(mat.clone(), 0.0)], vec![]);
    let a = at(&draw(&mut h, &m, light(Vec3::Z, 0.0, 0.0)), 0.5, 0.5);
    let b = at(&draw(&mut h, &m, light(Vec3::new(1.0, 1.0, 1.0), 10.0, 1.0)), 0.5, 0.5);
    assert_eq!(a, b);
    let lit = Material { unlit: false, ..mat };
    let c = at(
        &draw(&mut h, &model(vec![quad(lit, 0.0)], vec![]), light(Vec3::new(1.0, 1.0, 1.0), 10.0, 1.0)),
        0.5,
        0.5,
    );
    assert_ne!(a, c, "the same material lit does change");
}

#[test]
fn a_texture_transform_moves_the_texture() {
    let Some(mut h) = headless() else { return };
    // Left half black, right half white.
    let halves =
        image::RgbaImage::from_fn(64, 64, |x, _| image::Rgba(if x < 32 { [0, 0, 0, 255] } else { [255; 4] }));
    let mat = |offset: f32| Material {
        base_color_texture: Some(TextureRef {
            transform: UvTransform { offset: Vec2::new(offset, 0.0), ..UvTransform::default() },
            sampler: kinema_viewer::material::SamplerSpec {
                wrap_u: kinema_viewer::material::Wrap::Clamp,
                ..Default::default()
            },
            ..tex(0, true)
        }),
        unlit: true,
        ..Material::plastic(Vec3::ONE)
    };
    let plain =
        draw(&mut h, &model(vec![quad(mat(0.0), 0.0)], vec![halves.clone()]), light(Vec3::Z, 1.0, 0.0));
    let moved = draw(&mut h, &model(vec![quad(mat(0.45), 0.0)], vec![halves]), light(Vec3::Z, 1.0, 0.0));
    // The quad's point at u = 0.2 (x = −0.6) reads u' = u + 0.45 = 0.65: white, not black.
    let cam = Camera::look_at(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 45.0, 2.0);
    let x = cam.project(Vec3::new(-0.6, 0.0, 0.0), SIZE, SIZE).unwrap().0 / (SIZE - 1) as f32;
    assert!(luma(at(&plain, x, 0.5)) < 60, "{:?}", at(&plain, x, 0.5));
    assert!(luma(at(&moved, x, 0.5)) > 600, "{:?}", at(&moved, x, 0.5));
}

/// Pixels of a sphere brighter than `threshold` (sum of RGB), and the brightest.
fn highlight(img: &image::RgbaImage, threshold: i32) -> (usize, i32) {
    let lumas: Vec<i32> = img.pixels().map(|p| luma(p.0)).collect();
    (lumas.iter().filter(|&&l| l > threshold).count(), lumas.iter().copied().max().unwrap_or(0))
}

#[test]
fn smoother_metal_spheres_have_smaller_brighter_highlights() {
    let Some(mut h) = headless() else { return };
    let sphere = |roughness| {
        let mut m = Model::from_shape(Shape::Sphere, Vec3::splat(0.9));
        m.primitives[0].material = Material { metallic: 1.0, roughness, ..m.primitives[0].material.clone() };
        m
    };
    let key = light(Vec3::new(0.5, 0.7, 1.0), 3.0, 0.0);
    let rough = highlight(&draw(&mut h, &sphere(0.7), key), 450);
    let smooth = highlight(&draw(&mut h, &sphere(0.25), key), 450);
    assert!(smooth.1 > rough.1, "peak: smooth {smooth:?} vs rough {rough:?}");
    let (rough_a, smooth_a) = (
        highlight(&draw(&mut h, &sphere(0.7), key), smooth.1 * 3 / 4),
        highlight(&draw(&mut h, &sphere(0.25), key), smooth.1 * 3 / 4),
    );
    assert!(smooth_a.0 > 0 && smooth_a.0 < rough_a.0.max(1) * 4, "areas {smooth_a:?} {rough_a:?}");
}

#[test]
fn a_shadow_darkens_the_ground_under_an_object() {
    let Some(mut h) = headless() else { return };
    let text = r#"(
        camera: (position: (0, 6, 6), target: Point((0, 0, 0)), fov_deg: 45),
        light: (direction: (0, -1, 0)),
        objects: [(name: "c", model: Builtin(Cube), scale: 1.0,
            path: (keys: [(time: 0, position: (0, 1.5, 0)), (time: 1, position: (0, 1.5, 0.001))]))],
    )"#;
    let spec = kinema_anim::parse_scene(text, "shadow").unwrap();
    let scene = kinema_anim::Scene::build(&spec, "shadow", Path::new(".")).unwrap();
    let mut content =
        Content::Scene(Box::new(kinema_viewer::content::SceneContent::new(scene, Path::new("s")).unwrap()));
    h.load(&content);
    let overlays =
        Overlays { curve: false, keys: false, control: false, frames: false, speed: false, grid: false };
    let on = h.render(&mut content, 0.0, overlays, None).unwrap();
    let Content::Scene(s) = &mut content else { panic!() };
    s.scene.light.shadows = false;
    let off = h.render(&mut content, 0.0, overlays, None).unwrap();
    // The ground point under the cube (the camera sees it past the cube's front face).
    let cam = h.frame.camera;
    let (x, y) = cam.project(Vec3::new(0.0, 0.0, 0.3), SIZE, SIZE).unwrap();
    let (a, b) = (luma(on.get_pixel(x as u32, y as u32).0), luma(off.get_pixel(x as u32, y as u32).0));
    assert!(a + 8 < b, "shadowed {a} vs unshadowed {b}");
    // Far from the cube the ground is the same.
    let (x, y) = cam.project(Vec3::new(2.5, 0.0, 0.0), SIZE, SIZE).unwrap();
    assert_eq!(on.get_pixel(x as u32, y as u32), off.get_pixel(x as u32, y as u32));
}

/// Compares `img` with the committed golden image `name` (or writes it with
/// `KINEMA_BLESS=1`): mean channel difference under 2 levels and 99% of pixels within 24.
fn golden(name: &str, img: &image::RgbaImage) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(format!("{name}.png"));
    if std::env::var("KINEMA_BLESS").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        img.save(&path).unwrap();
        return;
    }
    let want = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (KINEMA_BLESS=1 writes it)", path.display()))
        .to_rgba8();
    assert_eq!(want.dimensions(), img.dimensions(), "{name}");
    let diffs: Vec<u32> = img
        .pixels()
        .zip(want.pixels())
        .map(|(a, b)| (0..3).map(|k| (i32::from(a.0[k]) - i32::from(b.0[k])).unsigned_abs()).max().unwrap())
        .collect();
    let mean = diffs.iter().map(|&d| f64::from(d)).sum::<f64>() / diffs.len() as f64;
    let over = diffs.iter().filter(|&&d| d > 24).count();
    assert!(
        mean < 2.0 && over * 100 <= diffs.len(),
        "{name}: mean difference {mean:.2}, {over} pixels over 24"
    );
}

#[test]
fn golden_images_of_scenes_and_material_models() {
    let Some(mut h) = headless() else { return };
    let mut h2 = Headless::new(160, 90).unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/default.ron");
    let mut c = Content::load(&scene).unwrap();
    h2.load(&c);
    golden("default_scene", &h2.render(&mut c, 1.5, Overlays::default(), None).unwrap());
    for name in ["DamagedHelmet", "MetalRoughSpheresNoTextures", "AlphaBlendModeTest"] {
        let p = khronos(&format!("{name}/glTF-Binary/{name}.glb"));
        let mut c = Content::load(&p).unwrap();
        h.load(&c);
        golden(name, &h.render(&mut c, 0.0, Overlays::default(), None).unwrap());
    }
}

/// A one-triangle glTF whose four textures use the images `uris` (data or file URIs).
fn file_with_images(uris: &[String]) -> String {
    let floats: [f32; 15] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
    let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
    let b64 = |b: &[u8]| {
        use base64::Engine as _;
        base64::engine::general_purpose::STANDARD.encode(b)
    };
    let images: Vec<String> = uris.iter().map(|u| format!(r#"{{"uri": "{u}"}}"#)).collect();
    let textures: Vec<String> = (0..uris.len()).map(|i| format!(r#"{{"source": {i}}}"#)).collect();
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}}, "material": 0}}]}}],
        "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}, "metallicRoughnessTexture": {{"index": 1}}}},
            "normalTexture": {{"index": 2}}, "emissiveTexture": {{"index": 3}}}}],
        "textures": [{}], "images": [{}],
        "buffers": [{{"byteLength": 60, "uri": "data:application/octet-stream;base64,{}"}}],
        "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": 24}}],
        "accessors": [
            {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}},
            {{"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}}]}}"#,
        textures.join(","),
        images.join(","),
        b64(&bytes)
    )
}

#[test]
fn bad_textures_warn_once_each_and_fall_back_to_neutral() {
    let uris = [
        // A PNG signature followed by garbage.
        "data:image/png;base64,iVBORw0KGgoAAAAAAAAA".to_string(),
        // A WebP (RIFF....WEBPVP8 ) header.
        "data:image/webp;base64,UklGRiQAAABXRUJQVlA4IA==".to_string(),
        // A KTX2 identifier.
        "data:image/ktx2;base64,q0tUWCAyMLsNChoK".to_string(),
        "missing.png".to_string(),
    ];
    let text = file_with_images(&uris);
    let dir = std::env::temp_dir();
    let g = kinema_gltf::parse_gltf(text.as_bytes(), "bad.gltf", &dir).unwrap();
    let m = Model::from_gltf(&g).unwrap();
    assert_eq!(m.notes.len(), 4, "{:#?}", m.notes);
    for (i, what) in ["decode", "WebP", "KTX2", "missing.png"].iter().enumerate() {
        let note = &m.notes[i];
        assert!(note.contains(&format!("images[{i}]")) && note.contains(what), "{note}");
    }
    let mat = &m.primitives[0].material;
    assert!(mat.slots().iter().all(Option::is_none), "every slot falls back: {mat:?}");
    // The warnings name the file, and the model still draws.
    let c = Content::Gltf(Box::new(kinema_viewer::content::GltfContent::from_file(g).unwrap()));
    let notes = c.notes();
    assert!(notes.iter().all(|n| n.starts_with("bad.gltf: images[")), "{notes:?}");
    let Some(mut h) = headless() else { return };
    let mut c = c;
    assert_eq!(h.load(&c).len(), 4);
    let img = h.render(&mut c, 0.0, Overlays::default(), None).unwrap();
    assert!(img.pixels().any(|p| luma(p.0) > 300), "the triangle is drawn (white base colour)");
}

#[test]
fn a_files_own_cameras_can_be_chosen() {
    let p = khronos("Cameras/glTF/Cameras.gltf");
    let mut c = Content::load(&p).unwrap();
    let e = c.set_camera("7").unwrap_err().to_string();
    assert!(e.contains("no camera `7`") && e.contains("has 2: camera0, camera1"), "{e}");
    let Some(mut h) = headless() else { return };
    h.load(&c);
    let mut pictures = Vec::new();
    for (key, ortho) in [("0", None), ("camera1", Some(1.0))] {
        c.set_camera(key).unwrap();
        let img = h.render(&mut c, 0.0, Overlays::default(), None).unwrap();
        let cam = h.frame.camera;
        // The cameras' node is at (0.5, 0.5, 3), looking along −Z.
        assert!(cam.eye.abs_diff_eq(Vec3::new(0.5, 0.5, 3.0), 1e-5), "{cam:?}");
        assert!((cam.target - cam.eye).normalize().abs_diff_eq(Vec3::NEG_Z, 1e-5));
        assert_eq!(cam.ortho, ortho);
        if ortho.is_none() {
            assert!((cam.fov_deg - 0.7f32.to_degrees()).abs() < 1e-4);
        }
        pictures.push(img);
    }
    assert_ne!(pictures[0], pictures[1], "perspective and orthographic views differ");
}

#[test]
fn punctual_lights_light_what_they_reach() {
    use kinema_viewer::{LightKind, PunctualLight};
    let Some(mut h) = headless() else { return };
    let m =
        model(vec![quad(Material { roughness: 0.9, ..Material::plastic(Vec3::splat(0.8)) }, 0.0)], vec![]);
    let dark = light(Vec3::Z, 0.0, 0.0);
    let render = |h: &mut Headless, lights: Vec<PunctualLight>| {
        h.renderer.set_models(&h.ctx, &[&m]);
        let mut f = FrameData::default();
        f.instances.push(InstanceRaw::new(Mat4::IDENTITY));
        f.batches.push(Batch { model: 0, primitive: 0, start: 0, count: 1, mirrored: false });
        f.light = dark;
        f.lights = lights;
        let cam = Camera::look_at(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 45.0, 2.0);
        h.render_frame(&f, &cam).unwrap()
    };
    let point = PunctualLight {
        kind: LightKind::Point,
        position: Vec3::new(0.7, 0.0, 0.4),
        direction: Vec3::NEG_Z,
        radiance: Vec3::splat(2.0),
        range: None,
    };
    let img = render(&mut h, vec![point]);
    let (near, far) = (luma(at(&img, 0.75, 0.5)), luma(at(&img, 0.25, 0.5)));
    assert!(near > far + 60, "a point light is brighter near it (inverse square): {near} vs {far}");
    // Its range cuts it off.
    let ranged = render(&mut h, vec![PunctualLight { range: Some(0.3), ..point }]);
    assert!(luma(at(&ranged, 0.25, 0.5)) < far && luma(at(&ranged, 0.25, 0.5)) <= 3);
    // A spot light aimed at the left half lights it, and not the right half outside its cone.
    let spot = PunctualLight {
        kind: LightKind::Spot { inner: 0.15, outer: 0.25 },
        position: Vec3::new(-0.5, 0.0, 2.0),
        direction: Vec3::NEG_Z,
        radiance: Vec3::splat(20.0),
        range: None,
    };
    let img = render(&mut h, vec![spot]);
    let (inside, outside) = (luma(at(&img, 0.3, 0.5)), luma(at(&img, 0.75, 0.5)));
    assert!(inside > 100 && outside <= 3, "spot: inside {inside}, outside {outside}");
    // A directional light from the front lights everything evenly.
    let sun = PunctualLight { kind: LightKind::Directional, radiance: Vec3::splat(2.0), ..spot };
    let img = render(&mut h, vec![sun]);
    assert!((luma(at(&img, 0.3, 0.5)) - luma(at(&img, 0.7, 0.5))).abs() <= 3);
    assert!(luma(at(&img, 0.5, 0.5)) > 100);
}
