//! Editing a scene's paths in the window: picking keys on screen, dragging them in the screen
//! plane or along an axis (the math in `screen`), inserting keys on the curve under the
//! cursor, and saving the edit back into the file (the model and its checks are
//! `kinema_anim`'s [`SceneEditor`]; the file is patched in place by [`save_patched`]).
//!
//! A rider's keys show and drag where its parent has carried them ([`Editing::follow`]); the
//! keys of an object with copies are the shared path's.

use std::path::{Path, PathBuf};

use glam::{DVec3, Vec3};
use kinema_anim::{
    EditError, KeySpec, PathRef, Pose, Problem, Scene, SceneEditor, SceneSpec, TrackId, parse_scene,
    save_patched,
};

mod screen;

pub use screen::{View, axis_point, drag_point};

/// How close (pixels) the cursor must be to a key to pick it, or to the curve to insert.
pub const PICK_RADIUS: f32 = 12.0;

/// Length (pixels) of the translate gizmo's axis handles at the picked key.
pub const GIZMO_PIXELS: f32 = 70.0;

/// The handle colours: x red, y green, z blue (as every 3D tool draws them).
const AXIS_COLORS: [[f32; 4]; 3] = [[1.0, 0.25, 0.2, 1.0], [0.3, 1.0, 0.3, 1.0], [0.3, 0.5, 1.0, 1.0]];

/// A key of the scene file: `objects[object].path.keys[key]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Selection {
    /// The scene file's object.
    pub object: usize,
    /// The key.
    pub key: usize,
}

/// A scene file being edited.
pub struct Editing {
    /// The edit and its undo history.
    pub editor: SceneEditor,
    file: PathBuf,
    /// The file's text as loaded (or last saved), and the scene it reads as.
    loaded_text: String,
    loaded: SceneSpec,
    /// The key picked last.
    pub selected: Option<Selection>,
    /// A drag of the selected key is under way.
    pub dragging: bool,
    /// The button that picked the selected key is still down.
    held: bool,
    /// A drag along one world axis (0 x, 1 y, 2 z) instead of the screen plane.
    pub axis: Option<usize>,
    /// The axis of the gizmo handle this drag grabbed (overrides `axis` until it ends).
    handle: Option<usize>,
    /// Each file object's moving frame now (the world pose of what it rides on; `None` for
    /// the world, or a parent not in the scene), set by [`Self::follow`].
    frames: Vec<Option<Pose>>,
    /// The track each file object rides on, found by [`Self::follow`] once.
    parent_tracks: Vec<Option<TrackId>>,
}

impl Editing {
    /// Starts editing the scene file `file`.
    ///
    /// # Errors
    /// The file cannot be read or does not parse.
    pub fn start(file: &Path) -> Result<Editing, String> {
        let name = file.display().to_string();
        let text = std::fs::read_to_string(file).map_err(|e| format!("{name}: {e}"))?;
        let spec = parse_scene(&text, &name).map_err(|e| e.to_string())?;
        Ok(Editing {
            editor: SceneEditor::new(spec.clone()),
            file: file.to_path_buf(),
            loaded_text: text,
            loaded: spec,
            selected: None,
            dragging: false,
            held: false,
            axis: None,
            handle: None,
            frames: Vec::new(),
            parent_tracks: Vec::new(),
        })
    }

    /// Whether there are edits not yet saved.
    pub fn unsaved(&self) -> bool {
        *self.editor.spec() != self.loaded
    }

    /// Follows the riders' frames to wall time `wall` (each frame, before picking or drawing),
    /// so a rider's keys show and drag where its parent has carried them.
    pub fn follow(&mut self, scene: &Scene, wall: f64) {
        let objects = &self.editor.spec().objects;
        // Edits change paths only: which track each rider rides on is found once.
        if self.parent_tracks.len() != objects.len() {
            self.parent_tracks = objects
                .iter()
                .map(|o| o.parent.as_deref().and_then(|name| scene_track(scene, name)))
                .collect();
        }
        self.frames.resize(objects.len(), None);
        for (frame, parent) in self.frames.iter_mut().zip(&self.parent_tracks) {
            *frame = parent.map(|t| scene.animator.pose_at(t, wall));
        }
    }

    /// Object `i`'s moving frame now (`None`: the world).
    fn frame(&self, i: usize) -> Option<&Pose> {
        self.frames.get(i).and_then(Option::as_ref)
    }

    /// A point of object `i`'s path in the world.
    fn to_world(&self, i: usize, p: DVec3) -> DVec3 {
        self.frame(i).map_or(p, |f| f.frame_point(p))
    }

    /// The pickable keys in world coordinates: every object's, a rider's where its parent
    /// has carried it (one whose parent is not followed yet is left out).
    fn keys(&self) -> impl Iterator<Item = (Selection, DVec3)> + '_ {
        let spec = self.editor.spec();
        spec.objects
            .iter()
            .enumerate()
            .filter(|(i, o)| o.parent.is_none() || self.frame(*i).is_some())
            .flat_map(move |(i, o)| {
                o.path
                    .keys
                    .iter()
                    .enumerate()
                    .map(move |(k, key)| (Selection { object: i, key: k }, self.to_world(i, key.position)))
            })
    }

    /// The picked key's world position and its gizmo handles' ends.
    fn gizmo(&self, view: &View) -> Option<(Vec3, [Vec3; 3])> {
        let s = self.selected?;
        let local = self.editor.path(PathRef::Object(s.object))?.keys.get(s.key)?.position;
        let p = self.to_world(s.object, local).as_vec3();
        let (x, y) = view.project(p.as_dvec3())?;
        let len = (drag_point(view, p, (x + GIZMO_PIXELS, y))? - p).length();
        Some((p, Vec3::AXES.map(|a| p + a * len)))
    }

    /// Appends the translate gizmo at the picked key (three axis handles) to `lines`.
    pub fn gizmo_lines(&self, view: &View, lines: &mut Vec<crate::content::LineVertex>) {
        let Some((p, ends)) = self.gizmo(view) else { return };
        for (a, end) in ends.iter().enumerate() {
            let color =
                if self.handle.or(self.axis) == Some(a) { [1.0, 0.85, 0.1, 1.0] } else { AXIS_COLORS[a] };
            lines.push(crate::content::LineVertex { position: p.to_array(), color });
            lines.push(crate::content::LineVertex { position: end.to_array(), color });
        }
    }

    /// The gizmo handle under the cursor (within 6 px of its outer 80%), if any.
    fn handle_at(&self, view: &View, cursor: (f32, f32)) -> Option<usize> {
        let (p, ends) = self.gizmo(view)?;
        let (px, py) = view.project(p.as_dvec3())?;
        let mut best = None;
        for (a, end) in ends.iter().enumerate() {
            let Some((ex, ey)) = view.project(end.as_dvec3()) else { continue };
            let (dx, dy) = (ex - px, ey - py);
            let l2 = dx * dx + dy * dy;
            if l2 < 25.0 {
                continue; // seen end-on: no handle to grab
            }
            let f = ((cursor.0 - px) * dx + (cursor.1 - py) * dy) / l2;
            let (qx, qy) = (px + f * dx, py + f * dy);
            let d = ((cursor.0 - qx).powi(2) + (cursor.1 - qy).powi(2)).sqrt();
            if (0.2..=1.05).contains(&f) && d <= 6.0 && best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, a));
            }
        }
        best.map(|(_, a)| a)
    }

    /// Picks for a drag: a handle of the picked key's gizmo (a drag along its axis), else
    /// the key nearest the cursor within [`PICK_RADIUS`] (a drag in the screen plane, or along
    /// the axis X/Y/Z chose).
    pub fn pick(&mut self, view: &View, cursor: (f32, f32)) -> Option<Selection> {
        if let Some(a) = self.handle_at(view, cursor) {
            self.handle = Some(a);
            self.held = true;
            return self.selected;
        }
        self.handle = None;
        let mut best: Option<(f32, Selection)> = None;
        for (sel, p) in self.keys() {
            let Some((x, y)) = view.project(p) else { continue };
            let d = ((x - cursor.0).powi(2) + (y - cursor.1).powi(2)).sqrt();
            if d <= PICK_RADIUS && best.is_none_or(|(b, _)| d < b) {
                best = Some((d, sel));
            }
        }
        let picked = best.map(|(_, s)| s);
        if picked.is_some() {
            self.selected = picked;
            self.held = true;
        }
        picked
    }

    /// Moves the selected key under the cursor, at the depth it had (a drag in the screen
    /// plane); one undo step per drag.
    ///
    /// # Errors
    /// The key is behind the camera, or the editor refuses the move.
    pub fn drag_to(&mut self, view: &View, cursor: (f32, f32)) -> Result<(), Problem> {
        let Some(sel) = self.selected else { return Ok(()) };
        let which = PathRef::Object(sel.object);
        let at = || format!("objects[{}].path.keys[{}]", sel.object, sel.key);
        let p = self
            .editor
            .path(which)
            .and_then(|p| p.keys.get(sel.key))
            .ok_or_else(|| Problem { at: at(), message: "no such key".into() })?;
        let world = self.to_world(sel.object, p.position).as_vec3();
        let target = match self.handle.or(self.axis) {
            Some(a) => axis_point(view, world, Vec3::AXES[a], cursor),
            None => drag_point(view, world, cursor),
        }
        .ok_or_else(|| Problem { at: at(), message: "behind the camera or along the view".into() })?;
        // Back into the path's frame for a rider.
        let target = match self.frame(sel.object) {
            Some(f) => (f.rotation.inverse() * (target.as_dvec3() - f.translation)).as_vec3(),
            None => target,
        };
        self.dragging = true;
        // The screen math is f32: keep the digits it has (1.5533009, not 1.5533008575439453).
        let shortest = |c: f32| c.to_string().parse::<f64>().unwrap_or(c as f64);
        let target = DVec3::new(shortest(target.x), shortest(target.y), shortest(target.z));
        self.editor.drag_key(which, sel.key, target)
    }

    /// Ends a drag.
    pub fn end_drag(&mut self) {
        self.dragging = false;
        self.held = false;
        self.handle = None;
        self.editor.end_drag();
    }

    /// Whether a picked key follows the cursor (its button still down).
    pub fn dragging_key(&self) -> bool {
        self.held && self.selected.is_some()
    }

    /// Inserts a key on the selected object's curve at the point nearest the cursor (within
    /// [`PICK_RADIUS`]), at the time the object passes that point, so the motion around it
    /// keeps its timing. Returns the new key.
    ///
    /// # Errors
    /// Nothing selected, the cursor not near the curve, or the editor refuses the key.
    pub fn insert_at(
        &mut self,
        scene: &Scene,
        view: &View,
        cursor: (f32, f32),
    ) -> Result<Selection, Problem> {
        let none = |m: &str| Problem { at: "edit".into(), message: m.into() };
        let sel = self.selected.ok_or_else(|| none("select a key of the path first"))?;
        let track = scene_track(scene, &self.editor.spec().objects[sel.object].name)
            .ok_or_else(|| none("the object is not in the scene"))?;
        let anim = &scene.animator;
        let t = &anim.tracks()[track.index()];
        let curve = anim.paths()[t.path()].curve();
        let n = curve.segment_count();
        let samples = (n * 32).clamp(2, 40_000);
        let mut best: Option<(f32, f64)> = None;
        for s in 0..=samples {
            let u = n as f64 * s as f64 / samples as f64;
            let Some((x, y)) = view.project(self.to_world(sel.object, curve.position(u))) else { continue };
            let d = ((x - cursor.0).powi(2) + (y - cursor.1).powi(2)).sqrt();
            if d <= PICK_RADIUS && best.is_none_or(|(b, _)| d < b) {
                best = Some((d, u));
            }
        }
        let (_, u) = best.ok_or_else(|| none("click nearer the curve to insert a key"))?;
        let time = anim.clip_time_at_u(track, u);
        let key = self.editor.insert_key(PathRef::Object(sel.object), time, curve.position(u))?;
        let sel = Selection { object: sel.object, key };
        self.selected = Some(sel);
        Ok(sel)
    }

    /// The scene as edited, built (with `scene`'s folder for its models).
    ///
    /// # Errors
    /// The edited scene does not validate (its problems, located).
    pub fn build(&self, base_dir: &Path) -> Result<Scene, String> {
        Scene::build(self.editor.spec(), &self.file.display().to_string(), base_dir)
            .map_err(|e| e.to_string())
    }

    /// Saves the edit into the file, patched in place (see [`save_patched`]).
    ///
    /// # Errors
    /// The file changed on disk since it was loaded, is read-only, or the patch fails; the
    /// edit stays in memory.
    pub fn save(&mut self) -> Result<(), EditError> {
        self.loaded_text = save_patched(&self.file, &self.loaded_text, &self.loaded, self.editor.spec())?;
        self.loaded = self.editor.spec().clone();
        Ok(())
    }

    /// Whether `text` is what this edit last loaded or saved (a reload of the same text is
    /// not a change on disk).
    pub fn is_loaded_text(&self, text: &str) -> bool {
        self.loaded_text == text
    }
}

/// The track of the scene object a file object named `name` became (its first copy, `NAME.0`,
/// when it has copies).
fn scene_track(scene: &Scene, name: &str) -> Option<TrackId> {
    let copy0 = format!("{name}.0");
    scene.objects.iter().find(|o| o.name == name || o.name == copy0).map(|o| o.track)
}

/// What a key press in edit mode did.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// The paths changed: rebuild the scene from [`SceneEditor::spec`].
    Edited,
    /// A message for the status line (a refused edit, a save).
    Message(String),
    /// Not an editing key.
    Ignored,
}

/// The keys of edit mode, as the panel lists them.
pub const HELP: &str = "edit: drag keys (X/Y/Z: along an axis) · I insert at cursor · Del delete · O open/close · Ctrl+Z/Ctrl+Y undo/redo · Ctrl+S save · E done";

impl Editing {
    /// Handles a key press in edit mode (`key` as typed, or `"Delete"`/`"Backspace"`).
    pub fn key(
        &mut self,
        key: &str,
        ctrl: bool,
        shift: bool,
        scene: &Scene,
        view: Option<&View>,
        cursor: Option<(f32, f32)>,
    ) -> Outcome {
        let edited = |r: Result<(), Problem>| match r {
            Ok(()) => Outcome::Edited,
            Err(p) => Outcome::Message(p.to_string()),
        };
        let selected = self.selected;
        match (key.to_ascii_lowercase().as_str(), ctrl) {
            ("z", true) if shift => self.redo_outcome(),
            ("z", true) => match self.editor.undo() {
                Some(_) => Outcome::Edited,
                None => Outcome::Message("nothing to undo".into()),
            },
            ("y", true) => self.redo_outcome(),
            ("s", true) => match self.save() {
                Ok(()) => Outcome::Message(format!("saved {}", self.file.display())),
                Err(e) => Outcome::Message(format!("not saved: {e}")),
            },
            ("delete" | "backspace", false) => match selected {
                Some(s) => {
                    let r = self.editor.delete_key(PathRef::Object(s.object), s.key);
                    if r.is_ok() {
                        self.selected = None;
                    }
                    edited(r)
                }
                None => Outcome::Message("pick a key to delete".into()),
            },
            ("o", false) => match selected {
                Some(s) => edited(self.editor.toggle_closed(PathRef::Object(s.object))),
                None => Outcome::Message("pick a key of the path to open or close".into()),
            },
            ("," | "<" | "." | ">", false) => match selected {
                // Retime the picked key by a frame (Shift: a quarter second), kept strictly
                // between its neighbours.
                Some(s) => {
                    let sign = if matches!(key, "," | "<") { -1.0 } else { 1.0 };
                    let step = if shift { 0.25 } else { 1.0 / 30.0 };
                    let which = PathRef::Object(s.object);
                    match self.editor.path(which).and_then(|p| p.keys.get(s.key)) {
                        Some(k) => {
                            let t = ((k.time + sign * step) * 1e6).round() / 1e6;
                            edited(self.editor.retime_key(which, s.key, t))
                        }
                        None => Outcome::Message("pick a key to retime".into()),
                    }
                }
                None => Outcome::Message("pick a key to retime".into()),
            },
            (a @ ("x" | "y" | "z"), false) => {
                let a = usize::from(a == "y") + 2 * usize::from(a == "z");
                self.axis = if self.axis == Some(a) { None } else { Some(a) };
                Outcome::Message(match self.axis {
                    Some(a) => format!("dragging along {}", ["x", "y", "z"][a]),
                    None => "dragging in the screen plane".into(),
                })
            }
            ("i", false) => match (view, cursor) {
                (Some(v), Some(c)) => edited(self.insert_at(scene, v, c).map(|_| ())),
                _ => Outcome::Message("move the cursor over the curve to insert a key".into()),
            },
            _ => Outcome::Ignored,
        }
    }

    fn redo_outcome(&mut self) -> Outcome {
        match self.editor.redo() {
            Some(_) => Outcome::Edited,
            None => Outcome::Message("nothing to redo".into()),
        }
    }

    /// The picked object's keys and the picked key, for the timeline's key markers.
    pub fn picked_keys(&self) -> Option<(&[KeySpec], usize)> {
        let s = self.selected?;
        Some((&self.editor.path(PathRef::Object(s.object))?.keys, s.key))
    }

    /// Drags key `k`'s time on the timeline to `time`, kept a millisecond inside its
    /// neighbours (so times stay strictly increasing); one undo step per drag.
    ///
    /// # Errors
    /// Nothing picked, or the editor refuses the time.
    pub fn drag_time(&mut self, k: usize, time: f64) -> Result<(), Problem> {
        let none = || Problem { at: "edit".into(), message: "pick a key first".into() };
        let s = self.selected.ok_or_else(none)?;
        let which = PathRef::Object(s.object);
        let keys = &self.editor.path(which).ok_or_else(none)?.keys;
        let lo = if k > 0 { keys[k - 1].time + 1e-3 } else { f64::NEG_INFINITY };
        let hi = keys.get(k + 1).map_or(f64::INFINITY, |k| k.time - 1e-3);
        let t = (time.clamp(lo, hi) * 1e3).round() / 1e3;
        self.selected = Some(Selection { object: s.object, key: k });
        self.editor.drag_time(which, k, t)
    }

    /// A line for the panel: the selection and whether the edit is saved.
    pub fn status(&self) -> String {
        let sel = match self.selected {
            Some(s) => {
                let o = &self.editor.spec().objects[s.object];
                match o.path.keys.get(s.key) {
                    Some(k) => format!(
                        "{} key {} at t = {} ({:.3}, {:.3}, {:.3})",
                        o.name, s.key, k.time, k.position.x, k.position.y, k.position.z
                    ),
                    None => o.name.clone(),
                }
            }
            None => "no key picked".into(),
        };
        format!("{sel}{}", if self.unsaved() { " · unsaved" } else { "" })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use screen::tests::view;

    /// `text` written to `NAME` in a fresh scratch folder `kinema-TAG-PID`, and its editing.
    fn edit_file(tag: &str, name: &str, text: &str) -> (PathBuf, PathBuf, Editing) {
        let dir = std::env::temp_dir().join(format!("kinema-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        let e = Editing::start(&file).unwrap();
        (dir, file, e)
    }

    #[test]
    fn a_riders_keys_show_and_drag_in_its_parents_moving_frame() {
        // The base turns a quarter about y (Fixed) and sits at (1, 0, 0); the rider's key 0 at
        // (0, 0, 1) of its frame is at (2, 0, 0) in the world.
        let text = "(objects: [
            (name: \"base\", orientation: Fixed((0, 0.70710678, 0, 0.70710678)), path: (keys: [(time: 0, position: (1, 0, 0)), (time: 1, position: (1, 0, 0.000001))])),
            (name: \"rider\", parent: \"base\", path: (keys: [(time: 0, position: (0, 0, 1)), (time: 1, position: (0, 1, 1))])),
        ])";
        let (dir, _, mut e) = edit_file("rider", "r.ron", text);
        let scene = e.build(&dir).unwrap();
        let v = view();
        e.follow(&scene, 0.0);
        let (x, y) = v.camera.project(Vec3::new(2.0, 0.0, 0.0), v.width, v.height).unwrap();
        assert_eq!(e.pick(&v, (x, y)), Some(Selection { object: 1, key: 0 }));
        // Dragged up 40 px in the screen plane: world +y, which is the frame's +y too.
        e.drag_to(&v, (x, y - 40.0)).unwrap();
        e.end_drag();
        let k = e.editor.spec().objects[1].path.keys[0].position;
        assert!(k.x.abs() < 1e-4 && (k.z - 1.0).abs() < 1e-4 && k.y > 0.1, "{k}");
        // Along the world x handle: the frame's -z (a quarter turn about y takes -z to +x... so
        // world +x is local +z).
        e.axis = Some(0);
        let (x, y) = v.camera.project(Vec3::new(2.0, k.y as f32, 0.0), v.width, v.height).unwrap();
        assert!(e.pick(&v, (x, y)).is_some());
        e.drag_to(&v, (x + 30.0, y)).unwrap();
        let m = e.editor.spec().objects[1].path.keys[0].position;
        assert!(m.z > k.z + 0.1 && (m.x - k.x).abs() < 1e-4 && (m.y - k.y).abs() < 1e-4, "{m} from {k}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_gizmos_handles_drag_along_their_axes() {
        let text = "(objects: [(name: \"a\", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (2, 0, 0))]))])";
        let (dir, _, mut e) = edit_file("gizmo", "g.ron", text);
        let v = view();
        let (x, y) = v.camera.project(Vec3::ZERO, v.width, v.height).unwrap();
        assert!(e.pick(&v, (x, y)).is_some());
        e.end_drag();
        let mut lines = Vec::new();
        e.gizmo_lines(&v, &mut lines);
        assert_eq!(lines.len(), 6);
        // The x handle ends 70 px right of the key; y 70 px up; z points at the camera (no
        // handle to grab end-on).
        let end = |k: usize| v.camera.project(Vec3::from(lines[k].position), v.width, v.height).unwrap();
        let (ex, ey) = end(1);
        assert!((ex - x - GIZMO_PIXELS).abs() < 0.5 && (ey - y).abs() < 0.5, "{ex} {ey}");
        assert!((end(3).1 - (y - GIZMO_PIXELS)).abs() < 0.5);
        // Grabbing the y handle halfway and dragging diagonally moves the key along y only.
        assert!(e.pick(&v, (x + 2.0, y - 35.0)).is_some());
        e.drag_to(&v, (x + 40.0, y - 80.0)).unwrap();
        e.end_drag();
        let p = e.editor.spec().objects[0].path.keys[0].position;
        assert!(p.x == 0.0 && p.z == 0.0 && p.y > 0.3, "{p}");
        // Off the handles, the press picks the key itself: a screen-plane drag.
        let (x, y) = v.camera.project(p.as_vec3(), v.width, v.height).unwrap();
        assert!(e.pick(&v, (x - 3.0, y + 3.0)).is_some());
        e.drag_to(&v, (x + 20.0, y + 20.0)).unwrap();
        let q = e.editor.spec().objects[0].path.keys[0].position;
        assert!(q.x > 0.0 && q.y < p.y, "{q}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn picking_dragging_inserting_and_saving_a_scene_file() {
        let text = "// a comment that stays\n(objects: [(name: \"a\", path: (keys: [\n    (time: 0, position: (-2, 0, 0)),\n    (time: 1, position: (0, 1, 0)),\n    (time: 2, position: (2, 0, 0)),\n]))])\n";
        let (dir, file, mut e) = edit_file("edit", "e.ron", text);
        let v = view();
        // Picks key 1 a few pixels off, nothing far away.
        let (x, y) = v.camera.project(Vec3::new(0.0, 1.0, 0.0), v.width, v.height).unwrap();
        assert_eq!(e.pick(&v, (x + 5.0, y - 3.0)), Some(Selection { object: 0, key: 1 }));
        let mut far = Editing::start(&file).unwrap();
        assert_eq!(far.pick(&v, (5.0, 5.0)), None);
        // Drags it up 50 px in three moves: one undo step.
        for dy in [10.0, 30.0, 50.0] {
            e.drag_to(&v, (x, y - dy)).unwrap();
        }
        e.end_drag();
        // The timeline's markers: key 1's time dragged past key 2 stays a millisecond short.
        let (keys, picked) = e.picked_keys().unwrap();
        assert_eq!((keys.iter().map(|k| k.time).collect::<Vec<_>>(), picked), (vec![0.0, 1.0, 2.0], 1));
        e.drag_time(1, 5.0).unwrap();
        e.drag_time(1, 1.25).unwrap();
        e.end_drag();
        assert_eq!(e.editor.spec().objects[0].path.keys[1].time, 1.25);
        e.drag_time(1, 5.0).unwrap();
        e.end_drag();
        assert_eq!(e.editor.spec().objects[0].path.keys[1].time, 1.999);
        e.editor.undo();
        e.editor.undo();
        assert_eq!(e.editor.spec().objects[0].path.keys[1].time, 1.0);
        let moved = e.editor.spec().objects[0].path.keys[1].position;
        assert!(moved.y > 1.5 && moved.x.abs() < 1e-4 && moved.z.abs() < 1e-4, "{moved}");
        assert!(e.unsaved());
        let scene = e.build(&dir).unwrap();
        // Inserts on the curve between keys 1 and 2, at the time the object passes there.
        let mid = scene.animator.paths()[0].curve().position(1.5);
        let (mx, my) = v.camera.project(mid.as_vec3(), v.width, v.height).unwrap();
        let new = e.insert_at(&scene, &v, (mx, my)).unwrap();
        assert_eq!(new.key, 2);
        let k = e.editor.spec().objects[0].path.keys[2];
        assert!((k.time - 1.5).abs() < 0.02 && (k.position - mid).length() < 0.05, "{k:?}");
        e.build(&dir).unwrap();
        // Saved in place: the comment stays, the file reads as the edit.
        e.save().unwrap();
        let saved = std::fs::read_to_string(&file).unwrap();
        assert!(saved.starts_with("// a comment that stays\n"), "{saved}");
        assert_eq!(parse_scene(&saved, "e.ron").unwrap(), *e.editor.spec());
        assert!(!e.unsaved());
        // Changed on disk behind the editor's back: the next save refuses.
        e.editor.undo();
        std::fs::write(&file, format!("{saved}// someone else\n")).unwrap();
        let err = e.save().unwrap_err().to_string();
        assert!(err.contains("changed since it was loaded"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
