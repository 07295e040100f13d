//! The window and the headless renderer through the command line: `kinema view` under Xvfb
//! and `kinema render` to PNG, a folder of frames and a GIF.
#![cfg(feature = "viewer")]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn ci() -> bool {
    kinema_testkit::ci()
}

fn kinema() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_kinema"));
    let xdg = std::env::temp_dir().join(format!("kinema-xdg-{}", std::process::id()));
    std::fs::create_dir_all(&xdg).unwrap();
    c.env("XDG_RUNTIME_DIR", xdg);
    c
}

fn asset(rel: &str) -> String {
    format!("{}/assets/{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kinema-viewer-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Whether rendering works here; in CI it must.
fn gpu_or_skip(stderr: &str) -> bool {
    if stderr.contains("no graphics adapter") {
        assert!(!ci(), "no adapter in CI: {stderr}");
        eprintln!("skipping: {stderr}");
        return false;
    }
    true
}

struct Xvfb(std::process::Child, String);

impl Drop for Xvfb {
    /// SIGTERM first, so that Xvfb removes its socket and lock; SIGKILL if it lingers.
    fn drop(&mut self) {
        let _ = Command::new("kill").arg(self.0.id().to_string()).status();
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(3) {
            if let Ok(Some(_)) = self.0.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn xvfb() -> Option<Xvfb> {
    // A display number no server holds: a killed Xvfb leaves its socket and lock behind,
    // and connecting to a stale socket fails.
    let taken = |n: u32| {
        Path::new(&format!("/tmp/.X11-unix/X{n}")).exists() || Path::new(&format!("/tmp/.X{n}-lock")).exists()
    };
    // Tests of one process run in parallel: each call its own display, not only each process.
    static CALLS: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let mut n = 100 + (std::process::id() + 37 * call) % 800;
    while taken(n) {
        n = 100 + (n - 99) % 800;
    }
    let display = format!(":{n}");
    let child = match Command::new("Xvfb")
        .args([&display, "-screen", "0", "1024x768x24", "-nolisten", "tcp"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
    {
        Ok(c) => c,
        Err(e) => {
            assert!(!ci(), "Xvfb is needed in CI: {e}");
            eprintln!("skipping: Xvfb not found ({e}); install the xvfb package");
            return None;
        }
    };
    let socket = format!("/tmp/.X11-unix/X{n}");
    let start = Instant::now();
    while !Path::new(&socket).exists() {
        assert!(start.elapsed() < Duration::from_secs(20), "Xvfb did not start");
        std::thread::sleep(Duration::from_millis(50));
    }
    Some(Xvfb(child, display))
}

#[test]
fn view_opens_a_window_and_exits_cleanly() {
    let Some(x) = xvfb() else { return };
    for file in [asset("scenes/default.ron"), asset("scenes/timing.ron")] {
        let out = kinema()
            .args(["view", &file, "--exit-after-frames", "8", "--size", "480x320"])
            .env("DISPLAY", &x.1)
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        if !gpu_or_skip(&err) {
            return;
        }
        assert!(out.status.success(), "{file}: {err}");
        assert!(err.contains("8 frames") && err.contains("first frame after"), "{err}");
    }
    // `kinema` alone opens the default scene.
    let out = kinema()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("DISPLAY", &x.1)
        .env_remove("WAYLAND_DISPLAY")
        .args(["view", "--exit-after-frames", "3"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn view_without_a_display_suggests_render() {
    let out = kinema()
        .args(["view", &asset("scenes/default.ron"), "--exit-after-frames", "1"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.starts_with("error: cannot open a window") && err.contains("kinema render"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn render_writes_png_frames_and_gif() {
    let dir = scratch("render");
    let png = dir.join("one.png");
    let out = kinema()
        .args([
            "render",
            &asset("scenes/seed_open.ron"),
            "-o",
            png.to_str().unwrap(),
            "--time",
            "1",
            "--size",
            "160x90",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    if !gpu_or_skip(&err) {
        return;
    }
    assert!(out.status.success(), "{err}");
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (160, 90));

    let frames = dir.join("frames/");
    let out = kinema()
        .args([
            "render",
            &asset("scenes/seed_open.ron"),
            "-o",
            frames.to_str().unwrap(),
            "--from",
            "0",
            "--to",
            "1",
            "--fps",
            "4",
            "--size",
            "64x48",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut names: Vec<String> = std::fs::read_dir(&frames)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["frame_00000.png", "frame_00001.png", "frame_00002.png", "frame_00003.png", "frame_00004.png"]
    );

    let gif = dir.join("anim.gif");
    let out = kinema()
        .args([
            "render",
            &asset("scenes/seed_open.ron"),
            "-o",
            gif.to_str().unwrap(),
            "--from",
            "0",
            "--to",
            "0.5",
            "--fps",
            "6",
            "--size",
            "64x48",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let bytes = std::fs::read(&gif).unwrap();
    assert_eq!(&bytes[..6], b"GIF89a");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn render_errors_exit_2_without_output() {
    let dir = scratch("render-bad");
    let scene = asset("scenes/default.ron");
    let png = dir.join("x.png");
    let p = png.to_str().unwrap();
    let d = dir.to_str().unwrap();
    for (args, want) in [
        (vec!["render", &scene, "-o", p, "--size", "100"], "--size"),
        (vec!["render", &scene, "-o", p, "--size", "0x10"], "1..=8192"),
        (vec!["render", &scene, "-o", &format!("{d}/x.jpg")], ".png"),
        (vec!["render", &scene, "-o", p, "--from", "0", "--to", "1"], "folder"),
        (vec!["render", &scene, "-o", d, "--from", "2", "--to", "1"], "from <= to"),
        (vec!["render", &scene, "-o", p, "--overlays", "curve,sparkles"], "sparkles"),
        (vec!["render", "/nonexistent.ron", "-o", p], "/nonexistent.ron"),
    ] {
        let out = kinema().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with("error: ") && err.contains(want), "{args:?}: {err}");
        assert!(!png.exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A Khronos sample model under `assets/models/khronos`.
fn sample_model(rel: &str) -> String {
    format!("{}/assets/models/khronos/{rel}", env!("CARGO_MANIFEST_DIR"))
}

/// `kinema render INPUT -o OUT ARGS...`: exit code, stderr, and the image written (if any).
fn render_png(input: &str, out: &Path, args: &[&str]) -> (Option<i32>, String, Option<Vec<u8>>) {
    let o = kinema().args(["render", input, "-o"]).arg(out).args(args).output().unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned(), std::fs::read(out).ok())
}

/// `--eye/--target/--fov/--background/--animation`: a reproducible camera and clip, and
/// located errors for bad values.
#[test]
fn render_takes_a_camera_a_background_and_an_animation() {
    let fox = sample_model("Fox/glTF-Binary/Fox.glb");
    let dir = scratch("look");
    let render = |name: &str, extra: &[&str]| {
        render_png(&fox, &dir.join(name), &[&["--size", "96x72", "--time", "0.3"][..], extra].concat())
    };
    let view = ["--eye", "150,60,150", "--target", "0,30,0", "--fov", "35", "--background", "0.2,0.3,0.4"];
    let (code, err, a) = render("a.png", &[&view[..], &["--animation", "Run"]].concat());
    if !gpu_or_skip(&err) {
        return;
    }
    assert_eq!(code, Some(0), "{err}");
    let (_, _, b) = render("b.png", &[&view[..], &["--animation", "2"]].concat());
    assert_eq!(a, b, "the same camera and clip (by name and by index) give the same image");
    let (_, _, c) = render("c.png", &[&view[..], &["--animation", "Walk"]].concat());
    assert_ne!(a, c, "another clip gives another pose");
    let img = image::load_from_memory(a.as_ref().unwrap()).unwrap().to_rgba8();
    // The corner shows the background: linear 0.2, 0.3, 0.4 encoded as sRGB.
    let p = img.get_pixel(0, 0).0;
    assert!(
        (p[0] as i32 - 124).abs() <= 2 && (p[1] as i32 - 149).abs() <= 2 && (p[2] as i32 - 170).abs() <= 2,
        "{p:?}"
    );
    for (args, want) in [
        (&["--animation", "Swim"][..], "no animation `Swim` (has 3: Survey, Walk, Run)"),
        (&["--eye", "1,2"][..], "--eye: expected three finite numbers"),
        (&["--background", "2,0,0"][..], "--background: each component must be in 0..1"),
        (&["--fov", "180"][..], "--fov 180: must be between 1 and 179"),
        (&["--camera", "0"][..], "no camera `0` (has 0)"),
    ] {
        let (code, err, _) = render("bad.png", args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: `{err}` lacks `{want}`");
    }
}

#[test]
fn render_looks_through_a_files_own_cameras() {
    let cameras = sample_model("Cameras/glTF/Cameras.gltf");
    let dir = scratch("cameras");
    let render = |name: &str, extra: &[&str]| {
        render_png(&cameras, &dir.join(name), &[&["--size", "64x64"][..], extra].concat())
    };
    let (code, err, perspective) = render("p.png", &["--camera", "camera0"]);
    if !gpu_or_skip(&err) {
        return;
    }
    assert_eq!(code, Some(0), "{err}");
    let (code, err, orthographic) = render("o.png", &["--camera", "1"]);
    assert_eq!(code, Some(0), "{err}");
    let (_, _, own) = render("d.png", &[]);
    assert!(perspective.is_some() && perspective != orthographic && perspective != own);
    // A scene has its own camera.
    let scene = format!("{}/assets/scenes/default.ron", env!("CARGO_MANIFEST_DIR"));
    let out = dir.join("s.png");
    let o = kinema().args(["render", &scene, "-o"]).arg(&out).args(["--camera", "0"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--camera applies to glTF files"));
}

/// Runs `xdotool ARGS` on display `display`.
fn xdotool(display: &str, args: &[&str]) -> String {
    let out = Command::new("xdotool").args(args).env("DISPLAY", display).output();
    match out {
        Ok(o) => String::from_utf8_lossy(&o.stdout).trim().to_string(),
        Err(e) => {
            assert!(!ci(), "xdotool is needed in CI: {e}");
            String::new()
        }
    }
}

/// A display for a window test driven by xdotool; `None` (skipped, saying why) without Xvfb
/// or xdotool, which CI must have.
fn window_display() -> Option<Xvfb> {
    let x = xvfb()?;
    let found = Command::new("xdotool").arg("version").output().is_ok();
    if !found {
        assert!(!ci(), "xdotool is needed in CI");
        eprintln!("skipping: xdotool not found");
    }
    found.then_some(x)
}

/// `kinema view FILE --size SIZE` on the display of `x`, and its window (found by the file's
/// name, which the title holds; empty when xdotool finds none).
fn open_window(x: &Xvfb, file: &Path, size: &str) -> (std::process::Child, String) {
    let child = kinema()
        .args(["view", file.to_str().unwrap(), "--size", size])
        .env("DISPLAY", &x.1)
        .env_remove("WAYLAND_DISPLAY")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let name = file.file_name().unwrap().to_string_lossy().into_owned();
    let window = xdotool(&x.1, &["search", "--sync", "--name", &name]);
    (child, window.lines().next().unwrap_or_default().to_string())
}

/// Waits (30 s at most) for the window process to exit, which it must do with success, and
/// returns its stderr; `None` where there is no graphics adapter (skipped).
fn closed_cleanly(mut child: std::process::Child) -> Option<String> {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("the window did not close on Escape");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    if !gpu_or_skip(&err) {
        return None;
    }
    assert!(out.status.success(), "{err}");
    Some(err)
}

/// Edit mode with synthetic input: E, a left drag of a key 60 px up, Ctrl+S, Escape; the
/// saved file has that key moved up in the screen plane, and every other byte as it was.
#[test]
fn view_drags_a_key_with_the_mouse_and_saves_the_file_in_place() {
    let Some(x) = window_display() else { return };
    let dir = scratch("edit");
    let file = dir.join("edit.ron");
    // A fixed camera 10 in front of the keys, looking at the middle one.
    let text = "// Keys to drag.\n(\n    camera: (position: (0, 0, 10), target: Point((0, 0, 0)), fov_deg: 45),\n    objects: [(name: \"a\", model: Builtin(Cube), scale: 0.2, path: (keys: [\n        (time: 0, position: (-3, 0, 0)), // left\n        (time: 2, position: (0, 0, 0)),  // middle\n        (time: 4, position: (3, 0, 0)),  // right\n    ]))],\n)\n";
    std::fs::write(&file, text).unwrap();
    let (w, h) = (480.0f64, 320.0f64);
    let (mut child, window) = open_window(&x, &file, "480x320");
    assert!(!window.is_empty() || !ci(), "no kinema window");
    if window.is_empty() {
        let _ = child.kill();
        let _ = child.wait();
        return;
    }
    // Frames drawn before input (lavapipe is slow); the middle key is the window's centre.
    std::thread::sleep(Duration::from_secs(4));
    let (cx, cy) = (w / 2.0, h / 2.0);
    let at = |px: f64, py: f64| [px.round().to_string(), py.round().to_string()];
    let step = Duration::from_millis(250);
    let [mx, my] = at(cx, cy);
    // Keys go to the focused window as XTEST input (a window ignores sent events).
    xdotool(&x.1, &["windowfocus", &window]);
    xdotool(&x.1, &["mousemove", "--window", &window, &mx, &my]);
    std::thread::sleep(step);
    xdotool(&x.1, &["key", "e"]);
    std::thread::sleep(step);
    xdotool(&x.1, &["mousedown", "1"]);
    for dy in [15.0, 30.0, 45.0, 60.0] {
        std::thread::sleep(step);
        let [px, py] = at(cx, cy - dy);
        xdotool(&x.1, &["mousemove", "--window", &window, &px, &py]);
    }
    std::thread::sleep(step);
    xdotool(&x.1, &["mouseup", "1"]);
    std::thread::sleep(step);
    xdotool(&x.1, &["key", "ctrl+s"]);
    std::thread::sleep(Duration::from_secs(1));
    xdotool(&x.1, &["key", "Escape"]);
    if closed_cleanly(child).is_none() {
        return;
    }
    let saved = std::fs::read_to_string(&file).unwrap();
    let spec = kinema::anim::parse_scene(&saved, "edit.ron").unwrap();
    let p = spec.objects[0].path.keys[1].position;
    // 60 px of a 320 px, 45° view at distance 10: 60 / 160 × 10 tan 22.5° up.
    let want = 60.0 / 160.0 * 10.0 * (22.5f64).to_radians().tan();
    assert!(
        (p.y - want).abs() < 0.05 && p.x.abs() < 0.05 && p.z.abs() < 1e-3,
        "{p} (want y = {want}): {saved}"
    );
    // Only the middle key's line changed; its comment and every other line are as written.
    let changed: Vec<(&str, &str)> = text.lines().zip(saved.lines()).filter(|(a, b)| a != b).collect();
    assert_eq!(changed.len(), 1, "{changed:#?}");
    assert!(changed[0].1.ends_with("),  // middle"), "{}", changed[0].1);
    assert_eq!(saved.lines().count(), text.lines().count());
}

/// Live reload in a real window: a scene saved the way editors save (a temporary file renamed
/// over it) is reloaded, and an invalid save keeps the last good scene with its error shown.
#[test]
fn view_reloads_a_scene_saved_by_renaming_over_it() {
    let Some(x) = window_display() else { return };
    let dir = scratch("reload");
    let file = dir.join("r.ron");
    let scene = |x: f64| {
        format!(
            "(objects: [(name: \"a\", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: ({x}, 0, 0))]))])"
        )
    };
    std::fs::write(&file, scene(1.0)).unwrap();
    let (child, window) = open_window(&x, &file, "320x240");
    std::thread::sleep(Duration::from_secs(3));
    let save = |text: &str| {
        let tmp = dir.join(".r.ron.tmp");
        std::fs::write(&tmp, text).unwrap();
        std::fs::rename(&tmp, &file).unwrap();
        // Long enough for a loaded machine's frame loop to see one save before the next.
        std::thread::sleep(Duration::from_secs(3));
    };
    save(&scene(3.0));
    save("(objects: [(name: \"a\", pathh: ())])");
    if !window.is_empty() {
        xdotool(&x.1, &["windowfocus", &window]);
        xdotool(&x.1, &["key", "Escape"]);
    }
    let Some(err) = closed_cleanly(child) else { return };
    // Two reloads (the good save and the bad one), the bad one reported with its place.
    assert_eq!(err.matches("reloading").count(), 2, "{err}");
    assert!(err.contains("r.ron:1:") && err.contains("pathh"), "{err}");
}
