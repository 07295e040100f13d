//! Where the tests find three.js: `KINEMA_NODE_MODULES`, else `$TMPDIR/kinema-ci-node/node_modules`
//! (where .ci/run installs it). Shared by the root package's tests and, by path, kinema-gltf's.

use std::path::PathBuf;

/// The `node_modules` folder holding three.js, or `None` (skip) — a failure under `CI=true`.
pub fn node_modules() -> Option<PathBuf> {
    let dir = std::env::var_os("KINEMA_NODE_MODULES").map(PathBuf::from).unwrap_or_else(|| {
        std::env::var_os("TMPDIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| "/tmp".into())
            .join("kinema-ci-node/node_modules")
    });
    let found = dir.join("three/examples/jsm/loaders/GLTFLoader.js").is_file();
    if !found && std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("CI=true but three.js is not installed in {} (.ci/run installs it with npm)", dir.display());
    }
    found.then_some(dir)
}
