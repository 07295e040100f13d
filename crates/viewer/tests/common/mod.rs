//! Helpers the viewer's test files share: a headless renderer (skipped without an adapter,
//! an error in CI) and the test models in the repository.

use kinema_viewer::{Headless, ViewerError};

/// A `w × h` headless renderer, or `None` (with a message) when no adapter is found outside CI.
pub fn headless(w: u32, h: u32) -> Option<Headless> {
    match Headless::new(w, h) {
        Ok(h) => Some(h),
        Err(e @ (ViewerError::NoAdapter { .. } | ViewerError::Device(_))) => {
            assert!(!kinema_testkit::ci(), "no GPU adapter in CI: {e}");
            eprintln!("skipping: {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}

pub use kinema_testkit::khronos;
