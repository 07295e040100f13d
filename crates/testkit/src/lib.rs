//! What kinema's tests share, in one place: where the repository's test models are, and the one
//! rule for tools a test needs (three.js, Blender, a GPU adapter, Xvfb): outside CI a missing
//! tool skips the test with a message; in CI (`CI=true`) it fails it.
//!
//! Test data is never optional: the models are committed under `assets/models/khronos`, and a
//! missing file fails the test that reads it.

use std::path::{Path, PathBuf};

/// The repository's root folder (resolved once).
pub fn repo() -> PathBuf {
    static ROOT: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    ROOT.get_or_init(|| {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("the repository root")
    })
    .clone()
}

/// A committed Khronos sample model, `REL` under `assets/models/khronos` (`""` for the folder).
pub fn khronos(rel: &str) -> PathBuf {
    repo().join("assets/models/khronos").join(rel)
}

/// True when the tests run in CI (`CI=true`), where every tool a test needs is installed.
pub fn ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

/// Whether a test may go on without `what`: `true` when it was found; `false` (skip, with a
/// message) when it is missing outside CI. In CI a missing tool panics with `hint`.
pub fn tool(found: bool, what: &str, hint: &str) -> bool {
    if !found {
        assert!(!ci(), "CI=true but {what} is missing: {hint}");
        eprintln!("skipping: {what} not found ({hint})");
    }
    found
}

/// The `node_modules` folder holding three.js: `KINEMA_NODE_MODULES`, else
/// `$TMPDIR/kinema-ci-node/node_modules` (where `.ci/run` installs it). `None` skips the test
/// outside CI.
pub fn node_modules() -> Option<PathBuf> {
    let dir = std::env::var_os("KINEMA_NODE_MODULES").map(PathBuf::from).unwrap_or_else(|| {
        std::env::var_os("TMPDIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| "/tmp".into())
            .join("kinema-ci-node/node_modules")
    });
    let found = dir.join("three/examples/jsm/loaders/GLTFLoader.js").is_file();
    let hint = format!(".ci/run installs three.js with npm into {}", dir.display());
    tool(found, "three.js", &hint).then_some(dir)
}
