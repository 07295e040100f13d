//! Errors of scene loading and path building.

use std::fmt;

use thiserror::Error;

/// One problem found while validating a scene, with the path to the offending value
/// (`objects[2].path.keys[3].time`).
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Where, as a path into the scene.
    pub at: String,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.at, self.message)
    }
}

/// Why a scene or a path could not be built.
#[derive(Debug, Error)]
pub enum AnimError {
    /// The scene file could not be read.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// RON syntax or type error at a line and column.
    #[error("{file}:{line}:{col}: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        col: usize,
        /// What is wrong.
        message: String,
    },
    /// The scene parsed but is invalid; every problem is listed.
    #[error("{file}: {}", problems.iter().map(|p| p.to_string()).collect::<Vec<_>>().join("; "))]
    Invalid {
        /// The file (or `<scene>` for scenes built in code).
        file: String,
        /// All problems found.
        problems: Vec<Problem>,
    },
}

/// Why [`AnimatorBuilder::set_parents`](crate::AnimatorBuilder::set_parents) refused a hierarchy.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum AttachError {
    /// Not one entry per track.
    #[error("{given} parents given for {tracks} tracks")]
    Count {
        /// Entries given.
        given: usize,
        /// Tracks in the animator.
        tracks: usize,
    },
    /// A parent that is not a track of the animator.
    #[error("track {track}'s parent {parent} does not exist ({tracks} tracks)")]
    NoTrack {
        /// The attached track.
        track: usize,
        /// The parent asked for.
        parent: usize,
        /// Tracks in the animator.
        tracks: usize,
    },
    /// Tracks whose poses depend on each other in a ring: each moves in the next one's frame,
    /// or looks at a track that moves in the next one's frame, and the last depends on the
    /// first (a track its own parent is a ring of one).
    #[error("tracks {tracks:?} depend on each other in a cycle (parents and look-at targets)")]
    Cycle {
        /// The ring, each depending on the next.
        tracks: Vec<usize>,
    },
}

/// Why an edited scene could not be patched into its text (see
/// [`patch_paths`](crate::patch_paths)).
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum EditError {
    /// The text does not read as a scene.
    #[error("{0}")]
    Parse(String),
    /// The text no longer reads as the scene that was edited (it changed on disk).
    #[error("{file}: the file changed since it was loaded; not overwriting it")]
    Stale {
        /// The file.
        file: String,
    },
    /// The edit changes more than paths.
    #[error("{what}")]
    Unsupported {
        /// What cannot be patched.
        what: String,
    },
    /// The text's RON could not be followed at a byte offset.
    #[error("byte {offset}: {message}")]
    Source {
        /// Byte offset into the text.
        offset: usize,
        /// What is wrong.
        message: String,
    },
    /// A value the scene has was not found where the text should hold it.
    #[error("{at}: {message}")]
    Structure {
        /// Where in the scene.
        at: String,
        /// What is wrong.
        message: String,
    },
    /// The file could not be read back or written (read-only, a missing folder, ...).
    #[error("{file}: {message}")]
    Write {
        /// The file.
        file: String,
        /// What went wrong.
        message: String,
    },
    /// The patched text did not read back as the edited scene (nothing is written).
    #[error("{file}: the patched text does not read back as the edited scene")]
    Verify {
        /// The file.
        file: String,
    },
}
