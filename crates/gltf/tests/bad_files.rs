//! The loader against bad files: each problem is a located error naming the file and the
//! place (`accessors[1].sparse.indices[1]`, ...), never a panic; truncated files fail cleanly.

use std::path::Path;

use base64::Engine as _;
use kinema_gltf::{AnimationSet, NodePose, parse_gltf};

fn data_uri(bytes: &[u8]) -> String {
    format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

fn floats(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|f| f.to_le_bytes()).collect()
}

/// A one-node, one-channel animation; `patch` edits the JSON before it is parsed.
fn animated(times: &[f32], values: &[f32], patch: impl FnOnce(&mut serde_json::Value)) -> Vec<u8> {
    let mut bytes = floats(times);
    bytes.extend(floats(values));
    let mut doc = serde_json::json!({
        "asset": { "version": "2.0" },
        "nodes": [{ "name": "n" }],
        "buffers": [{ "byteLength": bytes.len(), "uri": data_uri(&bytes) }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": times.len() * 4 },
            { "buffer": 0, "byteOffset": times.len() * 4, "byteLength": values.len() * 4 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": times.len(), "type": "SCALAR",
              "min": [times[0]], "max": [times[times.len() - 1]] },
            { "bufferView": 1, "componentType": 5126, "count": values.len() / 3, "type": "VEC3" }
        ],
        "animations": [{
            "channels": [{ "sampler": 0, "target": { "node": 0, "path": "translation" } }],
            "samplers": [{ "input": 0, "output": 1, "interpolation": "LINEAR" }]
        }]
    });
    patch(&mut doc);
    serde_json::to_vec(&doc).unwrap()
}

fn load_err(bytes: &[u8]) -> String {
    match parse_gltf(bytes, "bad.gltf", Path::new("/nonexistent-dir")) {
        Ok(g) => match AnimationSet::from_gltf(&g) {
            Ok(_) => panic!("loaded"),
            Err(e) => e.to_string(),
        },
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_good_small_file_loads() {
    let bytes = animated(&[0.0, 1.0], &[0.0, 0.0, 0.0, 1.0, 2.0, 3.0], |_| {});
    let g = parse_gltf(&bytes, "ok.gltf", Path::new("")).unwrap();
    let set = AnimationSet::from_gltf(&g).unwrap();
    let mut p = vec![NodePose::default()];
    set.sample_into(&[0], 0.5, &mut p);
    assert_eq!(p[0].translation, glam::Vec3::new(0.5, 1.0, 1.5));
}

#[test]
fn bad_files_name_the_place() {
    let two = [0.0f32, 1.0];
    let six = [0.0f32; 6];
    let cases: Vec<(&str, Vec<u8>, &[&str])> = vec![
        ("not json", b"{ not json".to_vec(), &["bad.gltf: line 1"]),
        ("bad magic", b"glTX\x02\x00\x00\x00\x0c\x00\x00\x00".to_vec(), &["bad.gltf: ", "line"]),
        ("glb version", b"glTF\x01\x00\x00\x00\x0c\x00\x00\x00".to_vec(), &["GLB container", "ersion"]),
        (
            "truncated glb",
            b"glTF\x02\x00\x00\x00\xff\x00\x00\x00\x10\x00\x00\x00JSON{}".to_vec(),
            &["GLB container"],
        ),
        ("equal times", animated(&[0.0, 0.0], &six, |_| {}), &["animations[0].channels[0]", "must increase"]),
        (
            "nan time",
            animated(&[0.0, f32::NAN], &six, |d| d["accessors"][0]["max"] = serde_json::json!([1.0])),
            &["not finite"],
        ),
        (
            "huge count",
            animated(&two, &six, |d| d["accessors"][1]["count"] = serde_json::json!(4_000_000_000u64)),
            &["accessors[1]", "does not fit"],
        ),
        (
            "offset beyond view",
            animated(&two, &six, |d| d["accessors"][1]["byteOffset"] = serde_json::json!(4)),
            &["accessors[1]", "does not fit"],
        ),
        (
            "view beyond buffer",
            animated(&two, &six, |d| d["bufferViews"][1]["byteLength"] = serde_json::json!(400)),
            &["bufferViews[1]", "beyond"],
        ),
        (
            "byteLength lies",
            animated(&two, &six, |d| d["buffers"][0]["byteLength"] = serde_json::json!(4000)),
            &["buffers[0].byteLength", "4000"],
        ),
        (
            "missing node",
            animated(&two, &six, |d| {
                d["animations"][0]["channels"][0]["target"]["node"] = serde_json::json!(7)
            }),
            &["animations[0].channels[0].target.node"],
        ),
        (
            "output count",
            animated(&two, &six, |d| {
                d["animations"][0]["samplers"][0]["interpolation"] = serde_json::json!("CUBICSPLINE")
            }),
            &["animations[0].channels[0]", "expected 18"],
        ),
        (
            "wrong output type",
            animated(&two, &six, |d| {
                d["animations"][0]["channels"][0]["target"]["path"] = serde_json::json!("rotation")
            }),
            &["animations[0].channels[0]", "does not fit"],
        ),
        (
            "uri leaves folder",
            animated(&two, &six, |d| d["buffers"][0]["uri"] = serde_json::json!("../secret.bin")),
            &["buffers[0].uri", "leaves the model's folder"],
        ),
        (
            "absolute uri",
            animated(&two, &six, |d| d["buffers"][0]["uri"] = serde_json::json!("/etc/passwd")),
            &["buffers[0].uri", "refused"],
        ),
        (
            "missing file",
            animated(&two, &six, |d| d["buffers"][0]["uri"] = serde_json::json!("nothere.bin")),
            &["buffers[0].uri", "cannot read"],
        ),
        (
            "draco",
            animated(&two, &six, |d| {
                d["extensionsUsed"] = serde_json::json!(["KHR_draco_mesh_compression"]);
                d["extensionsRequired"] = serde_json::json!(["KHR_draco_mesh_compression"]);
            }),
            &["extensionsRequired[0]", "KHR_draco_mesh_compression", "Draco"],
        ),
        (
            // Found by fuzzing: gltf-json's validation used to index this accessor and panic.
            "position accessor out of range",
            animated(&two, &six, |d| {
                d["meshes"] = serde_json::json!([{ "primitives": [{ "attributes": { "POSITION": 9 } }] }])
            }),
            &["meshes[0].primitives[0].attributes.POSITION", "accessor 9 does not exist"],
        ),
        (
            // Found by fuzzing: the gltf crate unwrapped an unknown target path.
            "unknown target path",
            animated(&two, &six, |d| {
                d["animations"][0]["channels"][0]["target"]["path"] = serde_json::json!("colour")
            }),
            &["animations[0].channels[0].target.path", "not one of"],
        ),
        (
            "huge view-less sparse accessor",
            animated(&two, &six, |d| {
                d["accessors"][1] = serde_json::json!({
                    "componentType": 5126, "count": 4_000_000_000u64, "type": "VEC3",
                    "sparse": { "count": 1, "indices": { "bufferView": 0, "componentType": 5125 }, "values": { "bufferView": 1 } }
                });
            }),
            &["accessors[1]", "without a bufferView"],
        ),
        (
            "zero count",
            animated(&two, &six, |d| d["accessors"][1]["count"] = serde_json::json!(0)),
            &["accessors[1]"],
        ),
    ];
    for (name, bytes, want) in cases {
        let result = std::panic::catch_unwind(|| load_err(&bytes));
        let Ok(e) = result else { panic!("{name}: panicked") };
        for w in want {
            assert!(e.contains(w), "{name}: `{e}` lacks `{w}`");
        }
    }
}

#[test]
fn sparse_indices_are_checked() {
    let e = load_err(&animated(&[0.0, 1.0], &[0.0; 6], |d| {
        // The index view holds the f32 bits of 0.0 and 1.0: as u32, 0 and 1065353216.
        d["accessors"][1]["sparse"] = serde_json::json!({
            "count": 2,
            "indices": { "bufferView": 0, "componentType": 5125 },
            "values": { "bufferView": 1 }
        });
    }));
    assert!(e.contains("accessors[1].sparse.indices[1]") && e.contains("1065353216"), "{e}");
}

#[test]
#[cfg(feature = "export")]
fn truncated_exports_fail_cleanly() {
    use kinema_anim::Scene;
    use kinema_gltf::{ExportOptions, export_scene};
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/default.ron");
    let glb = export_scene(&Scene::load(&path).unwrap(), &ExportOptions::default()).unwrap().glb();
    for cut in [0, 4, 11, 12, 19, 20, 100, glb.len() / 2, glb.len() - 1] {
        let r = std::panic::catch_unwind(|| parse_gltf(&glb[..cut], "cut.glb", Path::new("")).map(|_| ()));
        match r {
            Ok(Err(e)) => assert!(e.to_string().starts_with("cut.glb: "), "{e}"),
            Ok(Ok(())) => panic!("cut at {cut} loaded"),
            Err(_) => panic!("cut at {cut} panicked"),
        }
    }
}

#[test]
fn data_uris_are_decoded_or_refused_by_place() {
    use kinema_gltf::load::decode_data_uri;
    assert_eq!(
        decode_data_uri("data:application/octet-stream;base64,AAEC", "f.gltf", "x").unwrap(),
        [0, 1, 2]
    );
    assert_eq!(decode_data_uri("data:,a%20b", "f.gltf", "x").unwrap(), b"a b");
    for (uri, why) in
        [("hello", "does not start with `data:`"), ("", "does not start"), ("data:abc", "without a `,`")]
    {
        let e = decode_data_uri(uri, "f.gltf", "buffers[0].uri").unwrap_err().to_string();
        assert!(e.contains("f.gltf") && e.contains("buffers[0].uri") && e.contains(why), "{uri:?}: {e}");
    }
    // No string panics: every prefix of a valid URI, and strings cut inside a character.
    let uri = "data:application/octet-stream;base64,AAECAwQ=é";
    for cut in (0..=uri.len()).filter(|&c| uri.is_char_boundary(c)) {
        let _ = decode_data_uri(&uri[..cut], "f.gltf", "x");
    }
}
