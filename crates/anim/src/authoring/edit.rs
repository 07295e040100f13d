//! The editing model behind the viewer's path tools: operations on a scene's paths as written
//! (move, insert, delete and retime keys; open or close a path), each checked so the path
//! stays valid, with undo and redo.
//!
//! The document is the [`SceneSpec`] (what is saved back with [`save_patched`]); a caller
//! rebuilds its [`Scene`](crate::Scene) from [`SceneEditor::spec`] after an edit. A drag is
//! one undo step however many moves it makes ([`SceneEditor::drag_key`] until
//! [`SceneEditor::end_drag`]). On a closed path the last key is the seam (the first key's
//! position at the loop period): moving key 0 moves the seam with it, and the seam itself is
//! moved or deleted through key 0.
//!
//! [`save_patched`]: crate::save_patched

use glam::DVec3;

use crate::authoring::scene::{KeySpec, PathSpec, SceneSpec};
use crate::error::Problem;

/// Which path an edit applies to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathRef {
    /// Object `objects[i]` of the scene file.
    Object(usize),
    /// The camera's path.
    Camera,
}

/// One undoable change: the path as it was before.
#[derive(Clone, Debug, PartialEq)]
struct Change {
    path: PathRef,
    before: PathSpec,
}

/// A scene being edited, with its undo and redo stacks.
#[derive(Clone, Debug)]
pub struct SceneEditor {
    spec: SceneSpec,
    undo: Vec<Change>,
    redo: Vec<Change>,
    /// The key being dragged (its first move recorded the undo step).
    dragging: Option<(PathRef, usize)>,
}

fn problem(at: String, message: impl Into<String>) -> Problem {
    Problem { at, message: message.into() }
}

impl SceneEditor {
    /// Starts editing `spec`.
    pub fn new(spec: SceneSpec) -> Self {
        SceneEditor { spec, undo: Vec::new(), redo: Vec::new(), dragging: None }
    }

    /// The scene as edited.
    pub fn spec(&self) -> &SceneSpec {
        &self.spec
    }

    /// Whether there is something to undo (to redo).
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether there is something to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    fn at(which: PathRef) -> String {
        match which {
            PathRef::Object(i) => format!("objects[{i}].path"),
            PathRef::Camera => "camera.path".into(),
        }
    }

    /// The path `which`, if the scene has it.
    pub fn path(&self, which: PathRef) -> Option<&PathSpec> {
        match which {
            PathRef::Object(i) => self.spec.objects.get(i).map(|o| &o.path),
            PathRef::Camera => self.spec.camera.path.as_ref(),
        }
    }

    fn path_mut(&mut self, which: PathRef) -> Option<&mut PathSpec> {
        match which {
            PathRef::Object(i) => self.spec.objects.get_mut(i).map(|o| &mut o.path),
            PathRef::Camera => self.spec.camera.path.as_mut(),
        }
    }

    /// Applies `edit` to a copy of path `which`; keeps it (one undo step, unless `record` is
    /// false) when `edit` succeeds.
    fn apply(
        &mut self,
        which: PathRef,
        record: bool,
        edit: impl FnOnce(&mut PathSpec, &str) -> Result<(), Problem>,
    ) -> Result<(), Problem> {
        let at = Self::at(which);
        let before = self.path(which).ok_or_else(|| problem(at.clone(), "no such path"))?.clone();
        let mut after = before.clone();
        edit(&mut after, &at)?;
        if after == before {
            return Ok(());
        }
        *self.path_mut(which).expect("checked above") = after;
        if record {
            self.undo.push(Change { path: which, before });
            self.redo.clear();
        }
        Ok(())
    }

    /// Moves key `k` of path `which` to `position`.
    ///
    /// # Errors
    /// No such path or key, or a position that is not finite.
    pub fn move_key(&mut self, which: PathRef, k: usize, position: DVec3) -> Result<(), Problem> {
        self.dragging = None;
        self.apply(which, true, |p, at| set_position(p, at, k, position))
    }

    /// Moves key `k` during a drag: the first move of a drag is one undo step, the rest of
    /// the drag joins it, until [`Self::end_drag`] (or another key is dragged).
    ///
    /// # Errors
    /// As [`Self::move_key`].
    pub fn drag_key(&mut self, which: PathRef, k: usize, position: DVec3) -> Result<(), Problem> {
        self.drag(which, k, |p, at| set_position(p, at, k, position))
    }

    /// One step of a drag of key `k`: its first step records the undo step, the rest join it.
    fn drag(
        &mut self,
        which: PathRef,
        k: usize,
        edit: impl FnOnce(&mut PathSpec, &str) -> Result<(), Problem>,
    ) -> Result<(), Problem> {
        let first = self.dragging != Some((which, k));
        self.apply(which, first, edit)?;
        self.dragging = Some((which, k));
        Ok(())
    }

    /// Ends a drag started by [`Self::drag_key`].
    pub fn end_drag(&mut self) {
        self.dragging = None;
    }

    /// Gives key `k` the time `time`, which must stay strictly between its neighbours' (the
    /// first key's time moves the whole clip's start; the seam of a closed path is its period).
    ///
    /// # Errors
    /// No such key, a time that is not finite, or one that would not keep times increasing.
    pub fn retime_key(&mut self, which: PathRef, k: usize, time: f64) -> Result<(), Problem> {
        self.dragging = None;
        self.apply(which, true, |p, at| set_time(p, at, k, time))
    }

    /// Retimes key `k` during a drag on a timeline: one undo step per drag, as
    /// [`Self::drag_key`].
    ///
    /// # Errors
    /// As [`Self::retime_key`].
    pub fn drag_time(&mut self, which: PathRef, k: usize, time: f64) -> Result<(), Problem> {
        self.drag(which, k, |p, at| set_time(p, at, k, time))
    }

    /// Inserts a key at `time` and `position` between the keys around `time` (the viewer
    /// passes the point of the curve where the user clicked and the time the object passes
    /// it, so the rest of the motion keeps its timing). Returns the new key's index.
    ///
    /// # Errors
    /// No such path; a time outside the path's first and last key times or equal to a key's;
    /// values that are not finite.
    pub fn insert_key(&mut self, which: PathRef, time: f64, position: DVec3) -> Result<usize, Problem> {
        self.dragging = None;
        let mut index = 0;
        self.apply(which, true, |p, at| {
            let (first, last) = (p.keys[0].time, p.keys[p.keys.len() - 1].time);
            if !(time.is_finite() && position.is_finite() && time > first && time < last) {
                return Err(problem(
                    format!("{at}.keys"),
                    format!("a new key's time must lie strictly inside ({first}, {last}), got {time}"),
                ));
            }
            index = p.keys.partition_point(|k| k.time < time);
            if p.keys[index].time == time {
                return Err(problem(
                    format!("{at}.keys[{index}].time"),
                    format!("a key is at {time} already"),
                ));
            }
            p.keys.insert(index, KeySpec { time, position });
            Ok(())
        })?;
        Ok(index)
    }

    /// Deletes key `k` (an open path keeps at least 2 keys, a closed one 3 besides its seam;
    /// deleting key 0 of a closed path moves the seam to the new first key).
    ///
    /// # Errors
    /// No such key, too few keys left, or the seam of a closed path.
    pub fn delete_key(&mut self, which: PathRef, k: usize) -> Result<(), Problem> {
        self.dragging = None;
        self.apply(which, true, |p, at| {
            let n = p.keys.len();
            let key = format!("{at}.keys[{k}]");
            let least = if p.closed { 4 } else { 2 };
            if k >= n {
                return Err(problem(key, format!("the path has {n} keys")));
            }
            if p.closed && k == n - 1 {
                return Err(problem(key, "the seam closes the loop; open the path to remove it"));
            }
            if n <= least {
                return Err(problem(key, format!("the path needs at least {least} keys")));
            }
            p.keys.remove(k);
            if p.closed && k == 0 {
                let first = p.keys[0].position;
                p.keys.last_mut().expect("keys remain").position = first;
            }
            Ok(())
        })
    }

    /// Closes an open path (a seam key at the first key's position, one mean key interval after
    /// the last key) or opens a closed one (its seam key removed).
    ///
    /// # Errors
    /// No such path, or too few keys to make a loop (3) or an open path (2).
    pub fn toggle_closed(&mut self, which: PathRef) -> Result<(), Problem> {
        self.dragging = None;
        self.apply(which, true, |p, at| {
            let n = p.keys.len();
            if p.closed {
                if n < 3 {
                    return Err(problem(
                        format!("{at}.closed"),
                        "an open path needs 2 keys besides the seam",
                    ));
                }
                p.keys.pop();
            } else {
                if n < 3 {
                    return Err(problem(format!("{at}.closed"), "a loop needs at least 3 keys"));
                }
                let step = (p.keys[n - 1].time - p.keys[0].time) / (n - 1) as f64;
                let first = p.keys[0].position;
                p.keys.push(KeySpec { time: p.keys[n - 1].time + step, position: first });
            }
            p.closed = !p.closed;
            Ok(())
        })
    }

    /// Undoes the last edit; returns the path it changed.
    pub fn undo(&mut self) -> Option<PathRef> {
        self.dragging = None;
        let change = self.undo.pop()?;
        let now = std::mem::replace(self.path_mut(change.path)?, change.before);
        self.redo.push(Change { path: change.path, before: now });
        Some(change.path)
    }

    /// Redoes the last undone edit; returns the path it changed.
    pub fn redo(&mut self) -> Option<PathRef> {
        self.dragging = None;
        let change = self.redo.pop()?;
        let now = std::mem::replace(self.path_mut(change.path)?, change.before);
        self.undo.push(Change { path: change.path, before: now });
        Some(change.path)
    }
}

fn set_time(p: &mut PathSpec, at: &str, k: usize, time: f64) -> Result<(), Problem> {
    let n = p.keys.len();
    let key = format!("{at}.keys[{k}].time");
    if k >= n {
        return Err(problem(key, format!("the path has {n} keys")));
    }
    let lo = if k > 0 { p.keys[k - 1].time } else { f64::NEG_INFINITY };
    let hi = p.keys.get(k + 1).map_or(f64::INFINITY, |k| k.time);
    if !(time.is_finite() && time > lo && time < hi) {
        return Err(problem(key, format!("{time} must lie strictly between {lo} and {hi}")));
    }
    p.keys[k].time = time;
    Ok(())
}

fn set_position(p: &mut PathSpec, at: &str, k: usize, position: DVec3) -> Result<(), Problem> {
    let n = p.keys.len();
    if k >= n {
        return Err(problem(format!("{at}.keys[{k}]"), format!("the path has {n} keys")));
    }
    if !position.is_finite() {
        return Err(problem(format!("{at}.keys[{k}].position"), "not finite"));
    }
    // On a loop, key 0 and the seam are one point.
    let k = if p.closed && k == n - 1 { 0 } else { k };
    p.keys[k].position = position;
    if p.closed {
        p.keys[n - 1].position = position;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::authoring::scene::{Scene, parse_scene};

    const SCENE: &str = r#"(objects: [
        (name: "a", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0)), (time: 2, position: (2, 1, 0))])),
        (name: "b", path: (closed: true, keys: [(time: 0, position: (1, 0, 0)), (time: 1, position: (0, 0, 1)),
            (time: 2, position: (-1, 0, 0)), (time: 3, position: (1, 0, 0))])),
    ])"#;

    fn editor() -> SceneEditor {
        SceneEditor::new(parse_scene(SCENE, "e.ron").unwrap())
    }

    fn valid(e: &SceneEditor) {
        Scene::build(e.spec(), "e.ron", Path::new(".")).unwrap_or_else(|err| panic!("{err}"));
    }

    #[test]
    fn key_edits_keep_paths_valid_and_undo_redo_restore_them() {
        let mut e = editor();
        let original = e.spec().clone();
        let a = PathRef::Object(0);
        e.move_key(a, 1, DVec3::new(1.0, 2.0, 0.0)).unwrap();
        assert_eq!(e.path(a).unwrap().keys[1].position, DVec3::new(1.0, 2.0, 0.0));
        e.retime_key(a, 1, 1.5).unwrap();
        let k = e.insert_key(a, 0.5, DVec3::new(0.5, 0.5, 0.0)).unwrap();
        assert_eq!(k, 1);
        assert_eq!(e.path(a).unwrap().keys.iter().map(|k| k.time).collect::<Vec<_>>(), [0.0, 0.5, 1.5, 2.0]);
        e.delete_key(a, 2).unwrap();
        valid(&e);
        // Four edits, undone in reverse, then redone.
        let edited = e.spec().clone();
        for _ in 0..4 {
            assert_eq!(e.undo(), Some(a));
        }
        assert_eq!(*e.spec(), original);
        assert_eq!(e.undo(), None);
        for _ in 0..4 {
            e.redo().unwrap();
        }
        assert_eq!(*e.spec(), edited);
        // A timeline drag of a key's time is one undo step.
        for t in [1.6, 1.7, 1.8] {
            e.drag_time(a, 2, t).unwrap();
        }
        e.end_drag();
        assert_eq!(e.path(a).unwrap().keys[2].time, 1.8);
        e.undo();
        assert_eq!(*e.spec(), edited);
        e.redo();
        e.undo();
        // A new edit clears the redo stack.
        e.undo();
        e.move_key(a, 0, DVec3::ONE).unwrap();
        assert!(!e.can_redo());
    }

    #[test]
    fn bad_edits_are_located_and_change_nothing() {
        let mut e = editor();
        let before = e.spec().clone();
        let a = PathRef::Object(0);
        let err = e.retime_key(a, 1, 2.0).unwrap_err().to_string();
        assert_eq!(err, "objects[0].path.keys[1].time: 2 must lie strictly between 0 and 2");
        assert!(
            e.insert_key(a, 3.0, DVec3::ZERO).unwrap_err().to_string().contains("strictly inside (0, 2)")
        );
        assert!(e.insert_key(a, 1.0, DVec3::ZERO).unwrap_err().to_string().contains("a key is at 1 already"));
        e.delete_key(a, 0).unwrap();
        let err = e.delete_key(a, 0).unwrap_err().to_string();
        assert_eq!(err, "objects[0].path.keys[0]: the path needs at least 2 keys");
        e.undo();
        assert!(e.move_key(a, 9, DVec3::ZERO).is_err());
        assert!(e.move_key(a, 0, DVec3::new(f64::NAN, 0.0, 0.0)).is_err());
        assert!(
            e.move_key(PathRef::Camera, 0, DVec3::ZERO)
                .unwrap_err()
                .to_string()
                .contains("camera.path: no such path")
        );
        assert_eq!(*e.spec(), before);
        assert!(!e.can_undo());
    }

    #[test]
    fn loops_keep_their_seam() {
        let mut e = editor();
        let b = PathRef::Object(1);
        // Key 0 and the seam move together, whichever is dragged; a drag is one undo step.
        for x in [2.0, 3.0, 4.0] {
            e.drag_key(b, 3, DVec3::new(x, 0.0, 0.0)).unwrap();
        }
        e.end_drag();
        let keys = &e.path(b).unwrap().keys;
        assert_eq!(
            (keys[0].position, keys[3].position),
            (DVec3::new(4.0, 0.0, 0.0), DVec3::new(4.0, 0.0, 0.0))
        );
        valid(&e);
        e.undo();
        assert_eq!(e.path(b).unwrap().keys[0].position, DVec3::X);
        assert!(!e.can_undo());
        // The seam cannot be deleted; deleting key 0 moves it.
        assert!(e.delete_key(b, 3).unwrap_err().to_string().contains("the seam closes the loop"));
        e.insert_key(b, 2.5, DVec3::new(0.0, 0.0, -1.0)).unwrap();
        e.delete_key(b, 0).unwrap();
        let keys = &e.path(b).unwrap().keys;
        assert_eq!(keys[0].position, keys[keys.len() - 1].position);
        valid(&e);
        // Opening drops the seam; closing adds one a mean interval later.
        e.toggle_closed(b).unwrap();
        assert!(!e.path(b).unwrap().closed);
        valid(&e);
        e.toggle_closed(b).unwrap();
        let p = e.path(b).unwrap();
        assert!(p.closed && p.keys[0].position == p.keys[p.keys.len() - 1].position);
        valid(&e);
        let a = PathRef::Object(0);
        e.toggle_closed(a).unwrap();
        let p = e.path(a).unwrap();
        assert_eq!((p.keys.len(), p.keys[3].time, p.keys[3].position), (4, 3.0, DVec3::ZERO));
        valid(&e);
    }
}
