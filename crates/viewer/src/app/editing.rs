//! The window's edit mode: its keys and mouse, on top of [`crate::edit::Editing`].

use winit::event::{ElementState, MouseButton};
use winit::keyboard::{Key, NamedKey};

use super::App;
use crate::edit::{Editing, Outcome};

impl App {
    /// Edit mode's keys (E toggles it); `true` when the key was the editor's.
    pub(super) fn edit_key(&mut self, key: &Key) -> bool {
        let name = match key {
            Key::Named(NamedKey::Delete) => "delete",
            Key::Named(NamedKey::Backspace) => "backspace",
            Key::Character(c) => c.as_str(),
            _ => return false,
        };
        if name.eq_ignore_ascii_case("e") && !self.ctrl {
            self.editing = match self.editing.take() {
                Some(_) => None,
                None if self.content.scene_mut().is_none() => {
                    self.status = "only scenes (.ron) can be edited".into();
                    None
                }
                None => Editing::start(&self.opts.file).map_err(|e| self.status = e).ok(),
            };
            if self.editing.is_some() {
                self.status = crate::edit::HELP.into();
                self.overlays.keys = true;
                self.overlays.curve = true;
            }
            return true;
        }
        let Some(editing) = &mut self.editing else { return false };
        let Some(content) = self.content.scene_mut() else { return false };
        let cursor = self.cursor.map(|(x, y)| (x as f32, y as f32));
        match editing.key(name, self.ctrl, self.shift, &content.scene, self.view.as_ref(), cursor) {
            Outcome::Ignored => false,
            Outcome::Message(m) => {
                self.status = m;
                true
            }
            Outcome::Edited => {
                self.apply_edit();
                true
            }
        }
    }

    /// Rebuilds the scene from the edit; a scene that does not validate undoes the edit.
    pub(super) fn apply_edit(&mut self) {
        let (Some(editing), Some(content)) = (&mut self.editing, self.content.scene_mut()) else { return };
        let base = content.scene.base_dir.clone();
        match editing.build(&base).map(|scene| content.set_scene(scene)) {
            Ok(Ok(())) => self.status = editing.status(),
            Ok(Err(e)) => self.status = e.to_string(),
            Err(e) => {
                editing.editor.undo();
                editing.end_drag();
                self.status = format!("edit undone: {e}");
            }
        }
    }

    /// A mouse button in edit mode: a left press on a key picks it for a drag instead of
    /// orbiting (`true` then).
    pub(super) fn edit_press(&mut self, button: MouseButton, state: ElementState) -> bool {
        let picked = match (&mut self.editing, &self.view, self.cursor) {
            (Some(e), Some(v), Some((x, y))) if button == MouseButton::Left => {
                if state == ElementState::Pressed {
                    e.pick(v, (x as f32, y as f32)).is_some()
                } else {
                    e.end_drag();
                    false
                }
            }
            _ => false,
        };
        if let Some(e) = self.editing.as_ref().filter(|_| picked) {
            self.status = e.status();
        }
        picked
    }

    /// A button released anywhere: a drag ends.
    pub(super) fn edit_release(&mut self) {
        if let Some(e) = &mut self.editing {
            e.end_drag();
        }
    }

    /// The cursor moved to `(x, y)`: a picked key follows it.
    pub(super) fn edit_move(&mut self, x: f64, y: f64) {
        if let (Some(e), Some(v)) = (&mut self.editing, &self.view)
            && e.dragging_key()
        {
            match e.drag_to(v, (x as f32, y as f32)) {
                Ok(()) => self.apply_edit(),
                Err(p) => self.status = p.to_string(),
            }
        }
    }
}
