//! Writing a file atomically: the one home of the temporary-file-and-rename that every writer
//! of kinema (exports, renders, fitted scenes, saved edits) uses.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes what `write` produces to `path` atomically: the data goes to a temporary file
/// beside `path` (buffered, 1 MiB), which is flushed, synced and renamed over `path` only when
/// complete, so a failure leaves either the old file or nothing — never a truncated file.
///
/// # Errors
/// Creating, writing, syncing or renaming failed (the temporary file is removed).
pub fn write_atomic_with(
    path: &Path,
    write: &mut dyn FnMut(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(&tmp)?);
        write(&mut f)?;
        let f = f.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
