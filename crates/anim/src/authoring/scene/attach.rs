//! `parent: "name"`: objects (and the camera) riding on objects, resolved and checked with
//! their place in the scene.

use std::collections::HashMap;

use super::spec::Expanded;
use crate::animator::{AnimatorBuilder, TrackId};
use crate::error::{AttachError, Problem};

/// Object `i`'s parent, by index into `expanded`: `None` without one or when its name is
/// unknown or its own (each a problem at `objects[i].parent`).
pub(super) fn parents_of(
    expanded: &[Expanded],
    names: &HashMap<&str, usize>,
    problems: &mut Vec<Problem>,
) -> Vec<Option<usize>> {
    expanded
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let name = e.object.parent.as_deref()?;
            let at = format!("{}.parent", e.at);
            match names.get(name) {
                Some(&p) if p == i => {
                    problems.push(Problem { at, message: format!("`{name}` cannot ride on itself") });
                    None
                }
                Some(&p) => Some(p),
                None => {
                    problems.push(Problem { at, message: format!("no object named `{name}`") });
                    None
                }
            }
        })
        .collect()
}

/// Gives the animator the hierarchy (object `k`'s track is the `k`-th); a cycle is a problem
/// at the first object of the ring, which it spells out.
pub(super) fn attach(
    animator: &mut AnimatorBuilder,
    expanded: &[Expanded],
    parents: &[Option<usize>],
    problems: &mut Vec<Problem>,
) {
    if parents.iter().all(Option::is_none) {
        return;
    }
    let ids: Vec<Option<TrackId>> = parents.iter().map(|p| p.map(TrackId::new)).collect();
    let Err(e) = animator.set_parents(&ids) else { return };
    let AttachError::Cycle { tracks } = &e else {
        problems.push(Problem { at: "objects".into(), message: e.to_string() });
        return;
    };
    let name = |k: usize| format!("`{}`", expanded[k].object.name);
    let steps: Vec<String> = tracks
        .iter()
        .zip(tracks.iter().cycle().skip(1))
        .map(|(&a, &b)| {
            if parents[a] == Some(b) {
                format!("{} rides on {}", name(a), name(b))
            } else {
                let target =
                    animator.look_at_track(TrackId::new(a)).map_or_else(String::new, |t| name(t.index()));
                format!("{} looks at {target}, which rides on {}", name(a), name(b))
            }
        })
        .collect();
    let first = tracks[0];
    let at = if parents[first].is_some() { ".parent" } else { ".orientation.target" };
    problems.push(Problem {
        at: format!("{}{at}", expanded[first].at),
        message: format!("a cycle: {}", steps.join(", ")),
    });
}
