//! Helpers the viewer's test files share: a headless renderer (skipped without an adapter,
//! an error in CI) and the shared test data beside the repository (an error in CI when it is
//! missing).

use std::path::{Path, PathBuf};

use kinema_viewer::{Headless, ViewerError};

/// True when the tests run in CI (`CI=true`).
fn ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

/// A `w × h` headless renderer, or `None` (with a message) when no adapter is found outside CI.
pub fn headless(w: u32, h: u32) -> Option<Headless> {
    match Headless::new(w, h) {
        Ok(h) => Some(h),
        Err(e @ (ViewerError::NoAdapter { .. } | ViewerError::Device(_))) => {
            assert!(!ci(), "no GPU adapter in CI: {e}");
            eprintln!("skipping: {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}

/// `../shared/testdata/REL` beside the repository, or `None` when it is missing outside CI.
pub fn testdata(rel: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata").join(rel);
    if p.exists() {
        return Some(p);
    }
    assert!(!ci(), "test data missing at {} (CI=true)", p.display());
    None
}
