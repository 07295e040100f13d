//! Errors of reading, sampling and writing glTF files.

use thiserror::Error;

/// Why a glTF file could not be read, sampled or written.
#[derive(Debug, Error)]
pub enum GltfError {
    /// A file could not be read or written.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid glTF: bad JSON, bad GLB framing, out-of-range data.
    /// `at` is a JSON path (`accessors[3].count`) or a place in the GLB container.
    #[error("{file}: {at}: {message}")]
    Invalid {
        /// The file.
        file: String,
        /// Where in the file.
        at: String,
        /// What is wrong.
        message: String,
    },
}

impl GltfError {
    pub(crate) fn invalid(file: &str, at: impl Into<String>, message: impl Into<String>) -> Self {
        GltfError::Invalid { file: file.to_string(), at: at.into(), message: message.into() }
    }
}
