//! Live reload: the open file and every model file it references, watched with `notify`.
//!
//! Each file is watched through its folder, not by itself: an editor that saves by writing a
//! temporary file and renaming it over the original replaces the file (a new inode), which a
//! watch on the old file would never report, while the folder sees the rename. Events are
//! filtered to the watched names and debounced: [`FileWatcher::changed`] answers `true` once
//! a burst of events (a save is often several: truncate, write, rename, attribute change) has
//! been quiet for a moment.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant, SystemTime};

use notify::{RecommendedWatcher, RecursiveMode, Watcher};

use crate::content::Content;
use crate::error::ViewerError;

/// How long a burst of file events must be quiet before a reload.
pub const DEBOUNCE: Duration = Duration::from_millis(150);

/// Watches a set of files (see the module docs).
pub struct FileWatcher {
    _watcher: RecommendedWatcher,
    events: Receiver<PathBuf>,
    files: HashSet<PathBuf>,
    last_event: Option<Instant>,
}

/// A file's folder, made absolute and canonical when it exists (so event paths, which name
/// the watched folder, compare equal), joined with its name.
fn absolute(file: &Path) -> PathBuf {
    let name = file.file_name().map(PathBuf::from).unwrap_or_default();
    let dir = file.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let dir = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
    dir.join(name)
}

impl FileWatcher {
    /// Watches `files` (their folders, non-recursively).
    pub fn new(files: &[PathBuf]) -> Result<Self, ViewerError> {
        let (tx, events) = channel();
        let mut watcher = notify::recommended_watcher(move |res: notify::Result<notify::Event>| {
            if let Ok(event) = res
                && !event.kind.is_access()
            {
                for p in event.paths {
                    let _ = tx.send(p);
                }
            }
        })
        .map_err(|e| ViewerError::Watch(e.to_string()))?;
        let files: HashSet<PathBuf> = files.iter().map(|f| absolute(f)).collect();
        let dirs: HashSet<PathBuf> = files.iter().filter_map(|f| f.parent().map(Path::to_path_buf)).collect();
        for d in &dirs {
            watcher
                .watch(d, RecursiveMode::NonRecursive)
                .map_err(|e| ViewerError::Watch(format!("{}: {e}", d.display())))?;
        }
        Ok(Self { _watcher: watcher, events, files, last_event: None })
    }

    /// `true` once after one of the files changed (written, created, renamed over, removed)
    /// and no further event has come for `quiet`. Never blocks.
    pub fn changed(&mut self, quiet: Duration) -> bool {
        while let Ok(p) = self.events.try_recv() {
            if self.files.contains(&p) || self.files.contains(&absolute(&p)) {
                self.last_event = Some(Instant::now());
            }
        }
        match self.last_event {
            Some(at) if at.elapsed() >= quiet => {
                self.last_event = None;
                true
            }
            _ => false,
        }
    }
}

/// Loads the file's text modification time (for the polling fallback).
fn mtime(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

/// How the open files are watched for live reload.
pub(crate) enum Reload {
    /// `notify` events on the file and every model it references.
    Notify(FileWatcher),
    /// The file's modification time, checked every 400 ms (when `notify` cannot start).
    Poll { mtime: Option<SystemTime>, last_check: Instant },
}

impl Reload {
    /// Watches what `content` (opened from `file`) was read from.
    pub(crate) fn start(file: &Path, content: &Content) -> Reload {
        match FileWatcher::new(&content.source_files()) {
            Ok(w) => Reload::Notify(w),
            Err(e) => {
                log::warn!("{e}; checking {} every 400 ms instead", file.display());
                Reload::Poll { mtime: mtime(file), last_check: Instant::now() }
            }
        }
    }

    /// `true` once after a change.
    pub(crate) fn changed(&mut self, file: &Path) -> bool {
        match self {
            Reload::Notify(w) => w.changed(DEBOUNCE),
            Reload::Poll { mtime: seen, last_check } => {
                if last_check.elapsed() < Duration::from_millis(400) {
                    return false;
                }
                *last_check = Instant::now();
                let now = mtime(file);
                let changed = now.is_some() && now != *seen;
                if changed {
                    *seen = now;
                }
                changed
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Polls `w.changed` for up to 5 s (file events arrive on another thread).
    fn wait_changed(w: &mut FileWatcher) -> bool {
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(5) {
            if w.changed(Duration::from_millis(50)) {
                return true;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        false
    }

    #[test]
    fn writes_and_rename_saves_are_seen_and_other_files_are_not() {
        let dir = std::env::temp_dir().join(format!("kinema-watch-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let scene = dir.join("scene.ron");
        let model = dir.join("model.gltf");
        std::fs::write(&scene, "a").unwrap();
        std::fs::write(&model, "b").unwrap();
        let mut w = FileWatcher::new(&[scene.clone(), model.clone()]).unwrap();
        assert!(!w.changed(Duration::ZERO), "nothing changed yet");
        // A plain write of the scene.
        std::fs::write(&scene, "a2").unwrap();
        assert!(wait_changed(&mut w), "a write is seen");
        assert!(!w.changed(Duration::ZERO), "once per burst");
        // A save by rename, as many editors do, of the model.
        let tmp = dir.join(".model.gltf.swp");
        std::fs::write(&tmp, "b2").unwrap();
        std::fs::rename(&tmp, &model).unwrap();
        assert!(wait_changed(&mut w), "a rename over the file is seen");
        // An unrelated file in the same folder is not a change.
        std::fs::write(dir.join("other.txt"), "c").unwrap();
        std::thread::sleep(Duration::from_millis(300));
        assert!(!w.changed(Duration::from_millis(50)), "other files are ignored");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
