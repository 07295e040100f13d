//! End-to-end tests of the `kinema` command line: output contract and error handling.

use std::path::PathBuf;
use std::process::{Command, Output};

fn kinema(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_kinema")).args(args).output().expect("run kinema")
}

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("kinema-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn asset(rel: &str) -> String {
    format!("{}/assets/{rel}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn fit_prints_the_design_json() {
    let p = scratch("seed.csv", "x,y,z\n0,0,0\n1,2,0\n3,3,1\n4,0,2\n");
    let out = kinema(&["fit", p.to_str().unwrap(), "--at", "0.5", "--samples", "4"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["closed"], false);
    assert_eq!(v["control_points"].as_array().unwrap().len(), 6);
    let s = v["samples"].as_array().unwrap();
    assert_eq!(s.len(), 5);
    let pos: Vec<f64> = s[0]["position"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    for (a, b) in pos.iter().zip([0.375, 1.0, -0.1]) {
        assert!((a - b).abs() < 1e-12, "{pos:?}");
    }
    assert_eq!(s[4]["u"], 3.0);
    assert_eq!(s[1]["acceleration"].as_array().unwrap().len(), 3);
}

#[test]
fn fit_closed_2d_lists_n_plus_3_control_points() {
    let out = kinema(&["fit", &asset("data/seed_open.csv"), "--closed"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cps = v["control_points"].as_array().unwrap();
    assert_eq!(cps.len(), 9, "6 distinct points: n = 6, n + 3 control points");
    assert_eq!(cps[0], cps[6]);
    assert_eq!(cps[2], cps[8]);
    assert_eq!(cps[0].as_array().unwrap().len(), 2, "2-D input gives 2-D output");
    let json = scratch("loop.json", "[[1,0],[0,1],[-1,0],[0,-1],[1,0]]");
    let out = kinema(&["fit", json.to_str().unwrap(), "--closed", "--at", "0.5"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for x in v["samples"][0]["position"].as_array().unwrap() {
        assert!((x.as_f64().unwrap() - 0.6875).abs() < 1e-14, "{x}");
    }
}

#[test]
fn plot_writes_an_svg() {
    let dir = std::env::temp_dir().join(format!("kinema-cli-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("seed.svg");
    let out = kinema(&["plot", &asset("data/loop.csv"), "--closed", "-o", svg.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    assert_eq!(text.matches("<circle").count(), 8, "the repeated closing point is drawn once");
    assert!(out.stdout.is_empty());
}

#[test]
fn bad_input_exits_2_with_one_located_line() {
    let bad_row = scratch("bad.csv", "0,0\n1,oops\n");
    let one = scratch("one.csv", "1,2\n");
    let mixed = scratch("mixed.json", "[[0,0],\n[1,2,3]]");
    let input = scratch("in.csv", "0,0\n1,1\n");
    // CSV files are streamed a line at a time: errors still name the line and column.
    let latin1 = scratch("latin1.csv", "");
    std::fs::write(&latin1, b"\xef\xbb\xbfx,y\n0,0\n1,1\n2,2 \xe9\n").unwrap();
    let nan = scratch("nan.csv", "0,0\n1,1e308\n2,1e308\n3,-1e308\n");
    let cases: Vec<(Vec<&str>, String)> = vec![
        (
            vec!["fit", latin1.to_str().unwrap()],
            format!("error: {}:4:5: the file is not UTF-8 text", latin1.display()),
        ),
        (
            vec!["fit", nan.to_str().unwrap()],
            format!(
                "error: {}:2:1: point 1 is too large to fit without overflow (largest coordinate magnitude 1e308)",
                nan.display()
            ),
        ),
        (
            vec!["fit", bad_row.to_str().unwrap()],
            format!("error: {}:2:3: expected a number, found `oops`", bad_row.display()),
        ),
        (
            vec!["fit", one.to_str().unwrap()],
            format!("error: {}: open curve: too few points, need at least 2, got 1", one.display()),
        ),
        (
            vec!["fit", mixed.to_str().unwrap()],
            format!("error: {}:2:1: point 1 has 3 coordinates, the points before it have 2", mixed.display()),
        ),
        (
            vec!["fit", "/nonexistent/x.csv"],
            "error: /nonexistent/x.csv: No such file or directory (os error 2)".into(),
        ),
        (
            vec!["fit", input.to_str().unwrap(), "--at", "inf"],
            "error: --at: inf is not a finite parameter".into(),
        ),
        (
            vec!["plot", input.to_str().unwrap(), "-o", input.to_str().unwrap()],
            format!("error: {0}: refusing to overwrite the input file {0}", input.display()),
        ),
        (
            vec!["fit", input.to_str().unwrap(), "--closed"],
            format!("error: {}: closed curve: too few points, need at least 3, got 2", input.display()),
        ),
    ];
    for (args, expected) in cases {
        let out = kinema(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty(), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end(), expected, "{args:?}");
        assert!(!err.contains("panicked") && !err.contains("backtrace"));
    }
    assert_eq!(std::fs::read_to_string(&input).unwrap(), "0,0\n1,1\n", "the input is untouched");
    // Usage errors are clap's, also exit 2.
    assert_eq!(kinema(&["fit"]).status.code(), Some(2));
    assert_eq!(kinema(&["frobnicate"]).status.code(), Some(2));
}

#[test]
fn committed_figures_are_reproducible() {
    // The README's figures are made by `kinema plot`; regenerating them must give the same bytes.
    let dir = std::env::temp_dir().join(format!("kinema-cli-fig-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (data, closed, figure) in [
        ("data/seed_open.csv", false, "figures/seed_open.svg"),
        ("data/loop.csv", true, "figures/loop_closed.svg"),
    ] {
        let out = dir.join("fig.svg");
        let mut args = vec!["plot", &asset(data), "-o", out.to_str().unwrap()]
            .into_iter()
            .map(String::from)
            .collect::<Vec<_>>();
        if closed {
            args.push("--closed".into());
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert!(kinema(&args).status.success());
        assert_eq!(
            std::fs::read(&out).unwrap(),
            std::fs::read(asset(figure)).unwrap(),
            "{figure} is stale: regenerate it"
        );
    }
}

#[test]
fn sample_prints_world_transforms() {
    let out = kinema(&["sample", &asset("scenes/seed_open.ron"), "--times", "0:2:0.5"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cube = v["objects"]["cube"].as_array().unwrap();
    assert_eq!(cube.len(), 5);
    assert_eq!(cube[2]["time"], 1.0);
    assert_eq!(cube[2]["translation"], serde_json::json!([1.0, 2.5, 0.0]));
    assert_eq!(cube[2]["rotation"].as_array().unwrap().len(), 4);
    assert_eq!(cube[2]["scale"], serde_json::json!([0.3, 0.3, 0.3]));
    let out = kinema(&["sample", &asset("scenes/timing.ron"), "--times", "1,-2"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let names: Vec<&String> = v["objects"].as_object().unwrap().keys().collect();
    assert_eq!(
        names,
        ["keyed", "keyed_linear", "constant_speed", "ease_sine", "ease_parabolic"],
        "scene order"
    );
}

#[test]
fn sample_lists_events_in_playback_order() {
    // The coaster's car passes the loop's top (key 7) and turns at the end (key 13) of a
    // ping-pong at constant speed: top, turn, top again on the way back, once each per leg.
    let coaster = asset("scenes/coaster.ron");
    let out = kinema(&["sample", &coaster, "--times", "0:20.8:0.1", "--events"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let events = v["events"].as_array().unwrap();
    let names: Vec<&str> = events.iter().map(|e| e["event"].as_str().unwrap()).collect();
    assert_eq!(names, ["loop_top", "turn", "loop_top"]);
    assert!(events.iter().all(|e| e["object"] == "rmf_car"));
    assert!((events[1]["time"].as_f64().unwrap() - 10.4).abs() < 1e-9, "the turn is at the last key's time");
    // At the reported time the car is at the loop's top key, (1.6, 6.5, 1.4).
    let t = events[0]["time"].as_f64().unwrap();
    let at = kinema(&["sample", &coaster, "--times", &t.to_string()]);
    let v: serde_json::Value = serde_json::from_slice(&at.stdout).unwrap();
    let p = &v["objects"]["rmf_car"][0]["translation"];
    let d =
        [1.6, 6.5, 1.4].iter().enumerate().map(|(k, c)| (p[k].as_f64().unwrap() - c).powi(2)).sum::<f64>();
    assert!(d.sqrt() < 1e-6, "at {t} s the car is at {p}");
    let out = kinema(&["sample", &asset("../tests/common/no.glb"), "--times", "0", "--events"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--events applies to scenes"));
}

#[test]
fn sample_errors_exit_2() {
    let scene = asset("scenes/seed_open.ron");
    for (times, msg) in [
        ("0,x", "error: --times: `x` is not a number"),
        ("0:1", "error: --times: a range is START:END:STEP, got `0:1`"),
        ("1:0:0.1", "error: --times: a range needs STEP > 0 and END >= START, got `1:0:0.1`"),
        (
            "0:1e12:1e-6",
            "error: --times: the range `0:1e12:1e-6` has 1000000000000000001 times; at most 10^7",
        ),
    ] {
        let out = kinema(&["sample", &scene, "--times", times]);
        assert_eq!(out.status.code(), Some(2), "{times}");
        assert_eq!(String::from_utf8_lossy(&out.stderr).trim_end(), msg);
    }
    let bad = scratch("bad.ron", "(objects: [(name: \"a\", path: (keys: [(time: 0, position: (0,0,0))]))])");
    let out = kinema(&["sample", bad.to_str().unwrap(), "--times", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim_end(),
        format!("error: {}: objects[0].path.keys: a path needs at least 2 keys, got 1", bad.display())
    );
}

/// A Khronos sample model under `assets/models/khronos`.
fn samples(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models/khronos").join(rel).display().to_string()
}

#[test]
fn export_then_sample_reproduces_the_scene() {
    let dir = std::env::temp_dir().join(format!("kinema-cli-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = asset("scenes/seed_open.ron");
    for name in ["seed.glb", "seed.gltf"] {
        let out_path = dir.join(name);
        let out = kinema(&["export", &scene, "-o", out_path.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let msg = String::from_utf8_lossy(&out.stderr);
        assert!(msg.contains("translation keys") && msg.contains("measured max error"), "{msg}");
        assert!(out.stdout.is_empty());
        let times = "0:5:0.37";
        let a = kinema(&["sample", &scene, "--times", times]);
        let b = kinema(&["sample", out_path.to_str().unwrap(), "--times", times]);
        assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
        let a: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
        let b: serde_json::Value = serde_json::from_slice(&b.stdout).unwrap();
        let (ta, tb) = (&a["objects"]["cube"], &b["objects"]["cube"]);
        let n = ta.as_array().unwrap().len();
        assert_eq!(n, tb.as_array().unwrap().len());
        for k in 0..n {
            for j in 0..3 {
                let (x, y) =
                    (ta[k]["translation"][j].as_f64().unwrap(), tb[k]["translation"][j].as_f64().unwrap());
                assert!((x - y).abs() < 1e-5 * (1.0 + x.abs()), "{name} sample {k}: {x} vs {y}");
            }
        }
    }
    // A side .bin file.
    let out = kinema(&["export", &scene, "-o", dir.join("side.gltf").to_str().unwrap(), "--separate-bin"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(dir.join("side.bin").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn export_errors_exit_2_and_write_nothing() {
    let dir = std::env::temp_dir().join(format!("kinema-cli-export-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = asset("scenes/default.ron");
    let glb = dir.join("x.glb");
    for (args, want) in [
        (vec!["export", &scene, "-o", dir.join("x.obj").to_str().unwrap()], ".glb or .gltf"),
        (vec!["export", &scene, "-o", glb.to_str().unwrap(), "--duration", "-2"], "duration"),
        (vec!["export", &scene, "-o", glb.to_str().unwrap(), "--tolerance", "0"], "tolerance"),
        (vec!["export", &scene, "-o", glb.to_str().unwrap(), "--separate-bin"], "separate-bin"),
        (vec!["export", "/nonexistent.ron", "-o", glb.to_str().unwrap()], "/nonexistent.ron"),
    ] {
        let out = kinema(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with("error: ") && err.contains(want), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(out.stdout.is_empty());
        assert!(!glb.exists(), "{args:?} left a file");
    }
    // Never overwrites its input.
    let copy = dir.join("scene.ron");
    std::fs::copy(&scene, &copy).unwrap();
    let out = kinema(&["export", copy.to_str().unwrap(), "-o", copy.with_extension("ron").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sample_gltf_prints_node_trs_and_weights() {
    let cube = samples("AnimatedMorphCube/glTF-Binary/AnimatedMorphCube.glb");
    let out = kinema(&["sample", &cube, "--times", "0,1"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (name, track) = v["objects"].as_object().unwrap().iter().next().unwrap();
    assert!(!name.is_empty());
    assert_eq!(track[0]["weights"].as_array().unwrap().len(), 2);
    assert_eq!(track[1]["rotation"].as_array().unwrap().len(), 4);
    let fox = samples("Fox/glTF-Binary/Fox.glb");
    let all = kinema(&["sample", &fox, "--times", "0.5"]);
    let walk = kinema(&["sample", &fox, "--times", "0.5", "--animation", "Walk"]);
    let one = kinema(&["sample", &fox, "--times", "0.5", "--animation", "1"]);
    assert!(walk.status.success());
    assert_eq!(walk.stdout, one.stdout, "animation by name and by index");
    assert_ne!(all.stdout, walk.stdout);
    let bad = kinema(&["sample", &fox, "--times", "0.5", "--animation", "Dance"]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2));
    assert!(err.contains("Dance") && err.contains("Survey, Walk, Run"), "{err}");
}

#[test]
fn fit_takes_keys_from_a_gltf_node() {
    let tri = samples("AnimatedTriangle/glTF/AnimatedTriangle.gltf");
    let box_ = samples("BoxAnimated/glTF-Binary/BoxAnimated.glb");
    // AnimatedTriangle only rotates: a clear error. BoxAnimated's node 2 translates.
    let out = kinema(&["fit", "--gltf", &tri, "--node", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no translation channel"));
    let out = kinema(&["fit", "--gltf", &box_, "--node", "node0", "--samples", "4"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["control_points"].as_array().unwrap().len() >= 4);
    let out = kinema(&["fit", "--gltf", &box_, "--node", "nope"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("no node named `nope`"));
}
