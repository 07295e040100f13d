//! Writing output files safely: atomically (a temporary file in the same folder, then a
//! rename), never over one of the command's own inputs.

use std::io::Write;
use std::path::Path;

use thiserror::Error;

/// Why an output could not be written.
#[derive(Debug, Error)]
pub enum OutputError {
    /// The output path names one of the inputs.
    #[error("{output}: refusing to overwrite the input file {input}")]
    WouldOverwriteInput {
        /// The output path.
        output: String,
        /// The input it points at.
        input: String,
    },
    /// Creating, writing or renaming failed.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

/// `true` when `a` and `b` name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// Writes `bytes` to `path` atomically: the data goes to a temporary file beside `path`,
/// which is flushed and renamed over `path` only when complete, so a failure leaves either
/// the old file or nothing — never a truncated file. Refuses when `path` is one of
/// `inputs`.
pub fn write_atomic(path: &Path, bytes: &[u8], inputs: &[&Path]) -> Result<(), OutputError> {
    write_atomic_with(path, inputs, &mut |w| w.write_all(bytes))
}

/// [`write_atomic`] for data produced by `write` into a buffered writer (a large file is
/// streamed, never held in memory whole).
pub fn write_atomic_with(
    path: &Path,
    inputs: &[&Path],
    write: &mut dyn FnMut(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    if let Some(input) = inputs.iter().find(|i| same_file(path, i)) {
        return Err(OutputError::WouldOverwriteInput {
            output: path.display().to_string(),
            input: input.display().to_string(),
        });
    }
    kinema_anim::write_atomic_with(path, write)
        .map_err(|source| OutputError::Io { file: path.display().to_string(), source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_refuses_inputs() {
        let dir = std::env::temp_dir().join(format!("kinema-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("a.txt");
        write_atomic(&out, b"hello", &[]).unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"hello");
        let err = write_atomic(&out, b"x", &[out.as_path()]).unwrap_err();
        assert!(matches!(err, OutputError::WouldOverwriteInput { .. }));
        assert_eq!(std::fs::read(&out).unwrap(), b"hello");
        let missing = dir.join("no/such/dir/b.txt");
        assert!(write_atomic(&missing, b"x", &[]).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
