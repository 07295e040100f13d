//! glTF files (JSON or GLB): the checks of `fuzz/checks/gltf.rs` (load, sample, skeletons,
//! characters). Must never panic or allocate far beyond the input's size; sampled values must
//! be finite.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks/gltf.rs"]
mod checks;

fuzz_target!(|data: &[u8]| checks::check(data));
