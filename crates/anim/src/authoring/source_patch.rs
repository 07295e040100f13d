//! Saving an edited scene by patching its RON text in place: comments, layout and every value
//! not edited stay byte for byte.
//!
//! The text is read into a tree of spans (structs, tuples, lists and atoms, with the byte
//! range each covers; comments and whitespace are skipped, never kept in the tree). An edit of
//! an object's path replaces only the spans of what changed: a key's `time` atom, its
//! `position` tuple, the `closed` atom (inserted when absent); a key count that changed
//! rewrites that path's `keys` list. The result is parsed again and must equal the edited
//! scene, so a patch never writes a file that reads back differently.

use std::ops::Range;
use std::path::Path;

use glam::DVec3;

use crate::authoring::scene::{KeySpec, PathSpec, SceneSpec, parse_scene};
use crate::error::EditError;

/// A RON value's place in the text.
#[derive(Debug)]
enum Node {
    /// `( ... )` with named fields (`Name(a: 1)` included).
    Struct { span: Range<usize>, open: usize, fields: Vec<(String, Node)> },
    /// `( ... )` or `[ ... ]` or `{ ... }` with unnamed items.
    Seq { span: Range<usize>, items: Vec<Node> },
    /// Anything else: a number, a string, an identifier.
    Atom { span: Range<usize> },
}

impl Node {
    fn span(&self) -> Range<usize> {
        match self {
            Node::Struct { span, .. } | Node::Seq { span, .. } | Node::Atom { span } => span.clone(),
        }
    }
    fn field(&self, name: &str) -> Option<&Node> {
        match self {
            Node::Struct { fields, .. } => fields.iter().find(|(n, _)| n == name).map(|(_, v)| v),
            _ => None,
        }
    }
    fn items(&self) -> &[Node] {
        match self {
            Node::Seq { items, .. } => items,
            _ => &[],
        }
    }
}

struct Reader<'a> {
    s: &'a [u8],
    i: usize,
}

impl Reader<'_> {
    fn err(&self, message: &str) -> EditError {
        EditError::Source { offset: self.i, message: message.to_string() }
    }

    /// Skips whitespace, `//` and (nested) `/* */` comments and `#![...]` attributes.
    fn skip(&mut self) {
        loop {
            while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
                self.i += 1;
            }
            let rest = &self.s[self.i..];
            if rest.starts_with(b"//") {
                while self.i < self.s.len() && self.s[self.i] != b'\n' {
                    self.i += 1;
                }
            } else if rest.starts_with(b"/*") {
                let mut depth = 0;
                while self.i < self.s.len() {
                    if self.s[self.i..].starts_with(b"/*") {
                        depth += 1;
                        self.i += 2;
                    } else if self.s[self.i..].starts_with(b"*/") {
                        depth -= 1;
                        self.i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        self.i += 1;
                    }
                }
            } else if rest.starts_with(b"#![") {
                while self.i < self.s.len() && self.s[self.i] != b']' {
                    self.i += 1;
                }
                self.i += 1;
            } else {
                return;
            }
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip();
        self.s.get(self.i).copied()
    }

    fn word(&mut self) -> Range<usize> {
        let start = self.i;
        while self.i < self.s.len()
            && (self.s[self.i].is_ascii_alphanumeric() || b"_.+-".contains(&self.s[self.i]))
        {
            self.i += 1;
        }
        start..self.i
    }

    /// A string from its opening quote (`raw`: after an `r`, with its `#`s still to read).
    fn string(&mut self, raw: bool) -> Result<(), EditError> {
        let mut hashes = 0;
        while raw && self.s.get(self.i) == Some(&b'#') {
            hashes += 1;
            self.i += 1;
        }
        self.i += 1; // opening quote
        while self.i < self.s.len() {
            match self.s[self.i] {
                b'\\' if !raw => self.i += 2,
                b'"' => {
                    let end = self.i + 1 + hashes;
                    if self.s.get(self.i + 1..end).is_some_and(|h| h.iter().all(|&c| c == b'#')) {
                        self.i = end;
                        return Ok(());
                    }
                    self.i += 1;
                }
                _ => self.i += 1,
            }
        }
        Err(self.err("unterminated string"))
    }

    fn value(&mut self, depth: u32) -> Result<Node, EditError> {
        if depth > 256 {
            return Err(self.err("nested too deeply"));
        }
        let start = match self.peek() {
            Some(_) => self.i,
            None => return Err(self.err("unexpected end")),
        };
        match self.s[self.i] {
            b'"' => {
                self.string(false)?;
                Ok(Node::Atom { span: start..self.i })
            }
            b'\'' => {
                self.i += 1;
                while self.i < self.s.len() && self.s[self.i] != b'\'' {
                    self.i += if self.s[self.i] == b'\\' { 2 } else { 1 };
                }
                self.i += 1;
                Ok(Node::Atom { span: start..self.i })
            }
            b'(' | b'[' | b'{' => self.group(start, depth),
            _ => {
                let w = self.word();
                if w.is_empty() {
                    return Err(self.err("unexpected character"));
                }
                if &self.s[w.clone()] == b"r" && matches!(self.s.get(self.i), Some(b'"' | b'#')) {
                    self.string(true)?;
                    return Ok(Node::Atom { span: start..self.i });
                }
                // `Name(...)`: a named struct, tuple or enum variant.
                if self.peek() == Some(b'(') {
                    return self.group(start, depth);
                }
                Ok(Node::Atom { span: w })
            }
        }
    }

    fn group(&mut self, start: usize, depth: u32) -> Result<Node, EditError> {
        let open = self.i;
        let close = match self.s[open] {
            b'(' => b')',
            b'[' => b']',
            _ => b'}',
        };
        self.i += 1;
        let (mut fields, mut items) = (Vec::new(), Vec::new());
        loop {
            match self.peek() {
                Some(c) if c == close => {
                    self.i += 1;
                    break;
                }
                None => return Err(self.err("unclosed bracket")),
                _ => {}
            }
            // `name: value` in a struct; `key: value` in a map keeps the value.
            let mark = self.i;
            let w = self.word();
            let named = !w.is_empty() && close == b')' && {
                self.peek() == Some(b':') && !self.s[self.i..].starts_with(b"::")
            };
            if named {
                self.i += 1;
                let v = self.value(depth + 1)?;
                fields.push((String::from_utf8_lossy(&self.s[w]).into_owned(), v));
            } else {
                self.i = mark;
                let v = self.value(depth + 1)?;
                if self.peek() == Some(b':') {
                    self.i += 1;
                    items.push(self.value(depth + 1)?);
                } else {
                    items.push(v);
                }
            }
            if self.peek() == Some(b',') {
                self.i += 1;
            }
        }
        let span = start..self.i;
        Ok(if fields.is_empty() { Node::Seq { span, items } } else { Node::Struct { span, open, fields } })
    }
}

/// A number as RON writes it back: the shortest text that reads as the same `f64`.
fn number(x: f64) -> String {
    format!("{x}")
}

fn vector(p: DVec3) -> String {
    format!("({}, {}, {})", number(p.x), number(p.y), number(p.z))
}

fn key(k: &KeySpec) -> String {
    format!("(time: {}, position: {})", number(k.time), vector(k.position))
}

/// The replacements that turn path `old` (at `node` in the text) into `new`.
fn path_edits(
    node: &Node,
    old: &PathSpec,
    new: &PathSpec,
    at: &str,
    out: &mut Vec<(Range<usize>, String)>,
) -> Result<(), EditError> {
    let missing = |what: &str| EditError::Structure {
        at: format!("{at}.{what}"),
        message: "not found in the text".into(),
    };
    let keys = node.field("keys").ok_or_else(|| missing("keys"))?;
    if old.keys.len() == new.keys.len() && keys.items().len() == old.keys.len() {
        for (k, ((a, b), n)) in old.keys.iter().zip(&new.keys).zip(keys.items()).enumerate() {
            if a.time != b.time {
                let t = n.field("time").ok_or_else(|| missing(&format!("keys[{k}].time")))?;
                out.push((t.span(), number(b.time)));
            }
            if a.position != b.position {
                let p = n.field("position").ok_or_else(|| missing(&format!("keys[{k}].position")))?;
                out.push((p.span(), vector(b.position)));
            }
        }
    } else {
        let list: Vec<String> = new.keys.iter().map(key).collect();
        out.push((keys.span(), format!("[{}]", list.join(", "))));
    }
    if old.closed != new.closed {
        match (node.field("closed"), node) {
            (Some(c), _) => out.push((c.span(), new.closed.to_string())),
            (None, Node::Struct { open, .. }) => {
                out.push((open + 1..open + 1, format!("closed: {}, ", new.closed)))
            }
            _ => return Err(missing("closed")),
        }
    }
    Ok(())
}

/// Rewrites scene text `text` (which reads as `before`; `file` names it in errors) so it reads
/// as `after`, where `after` differs from `before` only in paths (objects' and the camera's
/// keys and `closed`). Every byte outside the edited values is kept.
///
/// # Errors
/// The text does not read as `before`; `after` changes something besides paths, or adds or
/// removes objects; the text's structure is not the one the scene's fields imply; the patched
/// text does not read back as `after` (never returned as a result).
pub fn patch_paths(
    text: &str,
    file: &str,
    before: &SceneSpec,
    after: &SceneSpec,
) -> Result<String, EditError> {
    if parse_scene(text, file).map_err(|e| EditError::Parse(e.to_string()))? != *before {
        return Err(EditError::Stale { file: file.to_string() });
    }
    let strip = |s: &SceneSpec| {
        let mut s = s.clone();
        s.camera.path = s.camera.path.map(|_| PathSpec { keys: Vec::new(), closed: false });
        for o in &mut s.objects {
            o.path = PathSpec { keys: Vec::new(), closed: false };
        }
        s
    };
    if before.objects.len() != after.objects.len() || strip(before) != strip(after) {
        return Err(EditError::Unsupported {
            what: "only paths (keys, closed) can be patched into the text; other changes need a rewrite"
                .into(),
        });
    }
    let mut reader = Reader { s: text.as_bytes(), i: 0 };
    let root = reader.value(0)?;
    let mut edits = Vec::new();
    let objects = root.field("objects").map(Node::items).unwrap_or(&[]);
    for (i, (a, b)) in before.objects.iter().zip(&after.objects).enumerate() {
        if a.path == b.path {
            continue;
        }
        let at = format!("objects[{i}].path");
        let node = objects.get(i).and_then(|o| o.field("path")).ok_or_else(|| EditError::Structure {
            at: at.clone(),
            message: "not found in the text".into(),
        })?;
        path_edits(node, &a.path, &b.path, &at, &mut edits)?;
    }
    if let (Some(a), Some(b)) = (&before.camera.path, &after.camera.path)
        && a != b
    {
        let node = root.field("camera").and_then(|c| c.field("path")).ok_or_else(|| {
            EditError::Structure { at: "camera.path".into(), message: "not found in the text".into() }
        })?;
        path_edits(node, a, b, "camera.path", &mut edits)?;
    }
    edits.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
    let mut out = text.to_string();
    for (range, with) in edits {
        out.replace_range(range, &with);
    }
    match parse_scene(&out, file) {
        Ok(spec) if spec == *after => Ok(out),
        _ => Err(EditError::Verify { file: file.to_string() }),
    }
}

/// Saves an edit of the scene file `path`: patches `after` into the text as it was loaded
/// (`loaded`, which read as `before`) and writes it atomically. Returns the text written.
///
/// # Errors
/// The file changed on disk since it was loaded ([`EditError::Stale`]: it is not
/// overwritten), it is read-only or cannot be written ([`EditError::Write`]), or the patch
/// fails (see [`patch_paths`]). The file is unchanged then, and the caller keeps its edits.
pub fn save_patched(
    path: &Path,
    loaded: &str,
    before: &SceneSpec,
    after: &SceneSpec,
) -> Result<String, EditError> {
    let file = path.display().to_string();
    let write_error = |e: std::io::Error| EditError::Write { file: file.clone(), message: e.to_string() };
    let now = std::fs::read_to_string(path).map_err(write_error)?;
    if now != loaded {
        return Err(EditError::Stale { file });
    }
    let text = patch_paths(loaded, &file, before, after)?;
    if std::fs::metadata(path).map_err(write_error)?.permissions().readonly() {
        return Err(EditError::Write { file, message: "the file is read-only".into() });
    }
    crate::authoring::atomic::write_atomic_with(path, &mut |w| w.write_all(text.as_bytes()))
        .map_err(write_error)?;
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenes() -> Vec<std::path::PathBuf> {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes");
        let mut v: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
        v.retain(|p| p.extension().is_some_and(|e| e == "ron"));
        v.sort();
        assert!(v.len() >= 5);
        v
    }

    /// The lines of `a` and `b` that differ.
    fn changed_lines(a: &str, b: &str) -> Vec<(String, String)> {
        a.lines()
            .zip(b.lines())
            .filter(|(x, y)| x != y)
            .map(|(x, y)| (x.to_string(), y.to_string()))
            .collect()
    }

    #[test]
    fn editing_one_key_of_every_scene_changes_only_that_key() {
        for file in scenes() {
            let text = std::fs::read_to_string(&file).unwrap();
            let name = file.display().to_string();
            let before = parse_scene(&text, &name).unwrap();
            // The middle key of the last object moves and is retimed within its neighbours.
            let mut after = before.clone();
            let o = after.objects.len() - 1;
            let keys = &mut after.objects[o].path.keys;
            let k = keys.len() / 2;
            keys[k].position += DVec3::new(0.25, -0.5, 0.125);
            if k > 0 && k + 1 < keys.len() {
                keys[k].time = 0.5 * (keys[k].time + 0.5 * (keys[k - 1].time + keys[k + 1].time));
            }
            let patched =
                patch_paths(&text, &name, &before, &after).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(parse_scene(&patched, &name).unwrap(), after, "{name}");
            assert_eq!(patched.lines().count(), text.lines().count(), "{name}");
            let diff = changed_lines(&text, &patched);
            assert_eq!(diff.len(), 1, "{name}: {diff:#?}");
            // On that line only the key's own text changed: what precedes and follows it is
            // byte for byte the original.
            let (old, new) = &diff[0];
            let prefix = old.bytes().zip(new.bytes()).take_while(|(a, b)| a == b).count();
            let suffix = old.bytes().rev().zip(new.bytes().rev()).take_while(|(a, b)| a == b).count();
            let changed = &new[prefix..new.len() - suffix.min(new.len() - prefix)];
            assert!(changed.len() < 60, "{name}: {changed}");
            // Unchanged scene: unchanged text.
            assert_eq!(patch_paths(&text, &name, &before, &before).unwrap(), text);
        }
    }

    #[test]
    fn inserting_deleting_and_closing_rewrite_only_that_path() {
        let text = "// keep me\n(objects: [\n  (name: \"a\", /* and me */ path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))])),\n  (name: \"b\", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 2, position: (0, 1, 0)), (time: 3, position: (0, 0, 0))])),\n])\n";
        let before = parse_scene(text, "t.ron").unwrap();
        let mut after = before.clone();
        after.objects[0].path.keys.insert(1, KeySpec { time: 0.5, position: DVec3::new(0.5, 0.25, 0.0) });
        after.objects[1].path.closed = true;
        let patched = patch_paths(text, "t.ron", &before, &after).unwrap();
        assert!(patched.starts_with("// keep me\n") && patched.contains("/* and me */"), "{patched}");
        assert!(patched.contains("(time: 0.5, position: (0.5, 0.25, 0))"), "{patched}");
        assert!(patched.contains("path: (closed: true, keys:"), "{patched}");
        assert_eq!(parse_scene(&patched, "t.ron").unwrap(), after);
        // Raw strings (with quotes and hashes inside) are followed as strings.
        let raw = "(objects: [(name: r#\"a\"b\"#, path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))]))])";
        let b = parse_scene(raw, "r.ron").unwrap();
        let mut a = b.clone();
        a.objects[0].path.keys[1].position.z = 2.0;
        assert!(patch_paths(raw, "r.ron", &b, &a).unwrap().contains("(time: 1, position: (1, 0, 2))"));
        // Other changes are refused, and so is a text that no longer reads as `before`.
        let mut renamed = before.clone();
        renamed.objects[0].name = "z".into();
        assert!(matches!(patch_paths(text, "t.ron", &before, &renamed), Err(EditError::Unsupported { .. })));
        assert!(matches!(patch_paths(&patched, "t.ron", &before, &after), Err(EditError::Stale { .. })));
    }

    #[test]
    fn saving_is_atomic_and_refuses_changed_and_read_only_files() {
        let dir = std::env::temp_dir().join(format!("kinema-save-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("s.ron");
        let text = "(objects: [(name: \"a\", path: (keys: [(time: 0, position: (0, 0, 0)), (time: 1, position: (1, 0, 0))]))])";
        std::fs::write(&path, text).unwrap();
        let before = parse_scene(text, "s.ron").unwrap();
        let mut after = before.clone();
        after.objects[0].path.keys[1].position.y = 2.0;
        // Changed on disk since loading: not overwritten.
        std::fs::write(&path, format!("{text}\n")).unwrap();
        let e = save_patched(&path, text, &before, &after).unwrap_err();
        assert!(e.to_string().contains("changed since it was loaded"), "{e}");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), format!("{text}\n"));
        std::fs::write(&path, text).unwrap();
        // Read-only: refused, the file as it was.
        let mut perms = std::fs::metadata(&path).unwrap().permissions();
        perms.set_readonly(true);
        std::fs::set_permissions(&path, perms.clone()).unwrap();
        let e = save_patched(&path, text, &before, &after).unwrap_err();
        assert!(e.to_string().contains("s.ron: the file is read-only"), "{e}");
        #[allow(clippy::permissions_set_readonly_false)]
        perms.set_readonly(false);
        std::fs::set_permissions(&path, perms).unwrap();
        save_patched(&path, text, &before, &after).unwrap();
        let saved = std::fs::read_to_string(&path).unwrap();
        assert_eq!(parse_scene(&saved, "s.ron").unwrap(), after);
        assert!(saved.contains("(time: 1, position: (1, 2, 0))"), "{saved}");
        let leftovers = std::fs::read_dir(&dir).unwrap().count();
        assert_eq!(leftovers, 1, "no temporary file left");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
