//! The window's edit mode: its keys and mouse, on top of [`crate::edit::Editing`].

use winit::event::{ElementState, MouseButton};
use winit::keyboard::{Key, NamedKey};

use kinema_anim::KeySpec;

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

    /// Applies what the timeline's key markers did.
    pub(super) fn marker_drag(&mut self, drag: Option<MarkerDrag>) {
        let Some(e) = &mut self.editing else { return };
        match drag {
            Some(MarkerDrag::Moved(k, t)) => match e.drag_time(k, t) {
                Ok(()) => self.apply_edit(),
                Err(p) => self.status = p.to_string(),
            },
            Some(MarkerDrag::Done) => e.end_drag(),
            None => {}
        }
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

/// What the timeline's key markers did this frame.
pub(super) enum MarkerDrag {
    /// Key `.0` dragged to time `.1` (clip seconds).
    Moved(usize, f64),
    /// The drag ended.
    Done,
}

/// The picked object's keys as markers on a strip over its clip (`keys`, the picked one
/// `picked` highlighted); a marker dragged sideways retimes its key.
pub(super) fn key_markers(ui: &mut egui::Ui, keys: &[KeySpec], picked: usize) -> Option<MarkerDrag> {
    let (first, last) = (keys.first()?.time, keys.last()?.time);
    // Within the window even when the panel's rows are wider than it.
    let width = ui.available_width().min(ui.clip_rect().right() - ui.cursor().left() - 8.0).max(40.0);
    let (rect, _) = ui.allocate_exact_size(egui::vec2(width, 18.0), egui::Sense::hover());
    // A tenth of the clip of room on either side, so the end keys can move outward too.
    let pad = 0.1 * (last - first).max(1e-6);
    let (t0, t1) = (first - pad, last + pad);
    let x_of = |t: f64| rect.left() + ((t - t0) / (t1 - t0)) as f32 * rect.width();
    let t_of = |x: f32| t0 + ((x - rect.left()) / rect.width().max(1.0)) as f64 * (t1 - t0);
    let painter = ui.painter_at(rect);
    let y = rect.center().y;
    painter.line_segment([egui::pos2(x_of(first), y), egui::pos2(x_of(last), y)], (1.0, egui::Color32::GRAY));
    let mut out = None;
    for (k, t) in keys.iter().map(|key| key.time).enumerate() {
        let r = egui::Rect::from_center_size(egui::pos2(x_of(t), y), egui::vec2(8.0, 14.0));
        let resp = ui.interact(r, ui.scope_id().with(("key marker", k)), egui::Sense::drag());
        let color =
            if k == picked { egui::Color32::from_rgb(255, 210, 60) } else { egui::Color32::LIGHT_GRAY };
        painter.rect_filled(r.shrink(1.0), 2.0, color);
        if resp.dragged()
            && let Some(p) = resp.interact_pointer_pos()
        {
            out = Some(MarkerDrag::Moved(k, t_of(p.x)));
        }
        if resp.drag_stopped() {
            out = Some(MarkerDrag::Done);
        }
        resp.on_hover_text(format!("key {k} at {t} s: drag to retime"));
    }
    out
}
