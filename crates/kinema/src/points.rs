//! Point lists from files: CSV (`x,y[,z]` a row, optional header; the reader is in
//! `points/csv.rs`), a JSON array of arrays, or RON (a list of tuples or lists). Every error
//! names the file, line and column.
//!
//! ```
//! use kinema::points::{Format, parse_points};
//!
//! let set = parse_points("x,y\n0,0\n1,2\n3,3\n", Format::Csv, "keys.csv")?;
//! assert_eq!(set.dim, 2);
//! assert_eq!(set.points[2], [3.0, 3.0, 0.0]);
//! let err = parse_points("0,0\n1,zwei\n", Format::Csv, "keys.csv").unwrap_err();
//! assert_eq!(err.to_string(), "keys.csv:2:3: expected a number, found `zwei`");
//! # Ok::<(), kinema::points::PointsError>(())
//! ```

use std::fmt;
use std::path::Path;

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use thiserror::Error;

mod csv;
use csv::{parse_csv, read_csv_file};

/// A line and column in a text file, both 1-based (columns count characters).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub col: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.col)
    }
}

/// Points read from a file: `dim` (2 or 3) coordinates each, stored padded to 3 with zeros,
/// with the place each point starts in the file.
#[derive(Clone, Debug, PartialEq)]
pub struct PointSet {
    /// 2 or 3.
    pub dim: usize,
    /// The points; a 2-D point has `z = 0`.
    pub points: Vec<[f64; 3]>,
    /// Where each point starts in the text.
    pub locations: Vec<Location>,
}

/// A point file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Comma-separated (or whitespace-separated) rows.
    Csv,
    /// A JSON array of arrays of numbers.
    Json,
    /// A RON list of tuples or lists of numbers.
    Ron,
}

impl Format {
    /// From the file extension (`csv`/`txt`/`tsv`, `json`, `ron`), else by the first
    /// non-blank character (`[` JSON, `(` RON, anything else CSV).
    pub fn detect(path: &Path, text: &str) -> Format {
        Format::from_extension(path).unwrap_or_else(|| {
            match text.trim_start_matches('\u{feff}').trim_start().chars().next() {
                Some('[') => Format::Json,
                Some('(') => Format::Ron,
                _ => Format::Csv,
            }
        })
    }

    /// The format a file's extension names, if it names one.
    pub fn from_extension(path: &Path) -> Option<Format> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("csv" | "txt" | "tsv") => Some(Format::Csv),
            Some("json") => Some(Format::Json),
            Some("ron") => Some(Format::Ron),
            _ => None,
        }
    }
}

/// Why a point file could not be read.
#[derive(Debug, Error)]
pub enum PointsError {
    /// The file could not be read.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The text is malformed at a place.
    #[error("{file}:{at}: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// Where.
        at: Location,
        /// What is wrong.
        message: String,
    },
    /// The file holds no points at all.
    #[error("{file}: no points found")]
    Empty {
        /// The file.
        file: String,
    },
}

fn syntax(file: &str, at: Location, message: impl Into<String>) -> PointsError {
    PointsError::Syntax { file: file.to_string(), at, message: message.into() }
}

/// Reads and parses a point file, choosing the format by [`Format::detect`].
pub fn read_points(path: &Path) -> Result<PointSet, PointsError> {
    let file = path.display().to_string();
    if Format::from_extension(path) == Some(Format::Csv) {
        return read_csv_file(path, &file);
    }
    let bytes = std::fs::read(path).map_err(|source| PointsError::Io { file: file.clone(), source })?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let at = location_of(&String::from_utf8_lossy(e.as_bytes()), e.utf8_error().valid_up_to());
        syntax(&file, at, "the file is not UTF-8 text")
    })?;
    parse_points(&text, Format::detect(path, &text), &file)
}

/// Parses point text in `format`; `file` names the source in errors.
pub fn parse_points(text: &str, format: Format, file: &str) -> Result<PointSet, PointsError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let set = match format {
        Format::Csv => parse_csv(text, file)?,
        Format::Json | Format::Ron => parse_list(text, format, file)?,
    };
    if set.points.is_empty() {
        return Err(PointsError::Empty { file: file.to_string() });
    }
    Ok(set)
}

fn location_of(text: &str, byte: usize) -> Location {
    let before = &text[..byte.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    Location { line, col: before[start..].chars().count() + 1 }
}

/// Coordinates as a list or a tuple (RON) of numbers.
struct Coords(Vec<f64>);

impl<'de> serde::Deserialize<'de> for Coords {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Coords;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a point: a list of 2 or 3 numbers")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Coords, A::Error> {
                let mut v = Vec::with_capacity(3);
                while let Some(x) = seq.next_element::<f64>()? {
                    if v.len() >= 16 {
                        return Err(de::Error::custom("a point has 2 or 3 coordinates"));
                    }
                    v.push(x);
                }
                Ok(Coords(v))
            }
        }
        d.deserialize_any(V)
    }
}

/// Byte offsets where the elements of the outermost list start (skipping strings and
/// comments), used to give each point a location.
fn element_starts(text: &str) -> Vec<usize> {
    let b = text.as_bytes();
    let mut starts = Vec::new();
    let (mut depth, mut i, mut expect) = (0usize, 0usize, false);
    while i < b.len() {
        let c = b[i];
        match c {
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
            }
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                    i += 1;
                }
                i += 1;
            }
            b'[' | b'(' | b'{' => {
                if depth == 1 && expect {
                    starts.push(i);
                    expect = false;
                }
                depth += 1;
                if depth == 1 {
                    expect = true;
                }
            }
            b']' | b')' | b'}' => depth = depth.saturating_sub(1),
            b',' if depth == 1 => expect = true,
            c if depth == 1 && expect && !c.is_ascii_whitespace() => {
                starts.push(i);
                expect = false;
            }
            _ => {}
        }
        i += 1;
    }
    starts
}

fn parse_list(text: &str, format: Format, file: &str) -> Result<PointSet, PointsError> {
    let lists: Vec<Coords> = match format {
        Format::Json => serde_json::from_str(text).map_err(|e| {
            let at = Location { line: e.line(), col: e.column().max(1) };
            let msg = e.to_string();
            let msg = msg.split(" at line ").next().unwrap_or(&msg).to_string();
            syntax(file, at, msg)
        })?,
        _ => ron::from_str(text).map_err(|e| {
            let at = Location { line: e.span.start.line, col: e.span.start.col };
            syntax(file, at, e.code.to_string())
        })?,
    };
    let starts = element_starts(text);
    let mut set = PointSet { dim: 0, points: Vec::with_capacity(lists.len()), locations: Vec::new() };
    for (i, Coords(c)) in lists.into_iter().enumerate() {
        let at = starts.get(i).map_or(Location { line: 1, col: 1 }, |&b| location_of(text, b));
        if !(2..=3).contains(&c.len()) {
            return Err(syntax(file, at, format!("point {i} has {} coordinates, expected 2 or 3", c.len())));
        }
        if let Some(k) = c.iter().position(|x| !x.is_finite()) {
            return Err(syntax(file, at, format!("point {i} coordinate {k} is not a finite number")));
        }
        if set.dim == 0 {
            set.dim = c.len();
        } else if c.len() != set.dim {
            return Err(syntax(
                file,
                at,
                format!("point {i} has {} coordinates, the points before it have {}", c.len(), set.dim),
            ));
        }
        set.points.push([c[0], c[1], c.get(2).copied().unwrap_or(0.0)]);
        set.locations.push(at);
    }
    Ok(set)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_and_ron() {
        let s = parse_points("[[0, 0], [1.5, 2]]", Format::Json, "p.json").unwrap();
        assert_eq!(s.points[1], [1.5, 2.0, 0.0]);
        let s = parse_points("// keys\n[\n  (0, 0, 1),\n  (1.5, 2, 3),\n]", Format::Ron, "p.ron").unwrap();
        assert_eq!(s.dim, 3);
        assert_eq!(s.points[1], [1.5, 2.0, 3.0]);
        assert_eq!(s.locations[1], Location { line: 4, col: 3 });
        let e = parse_points("[[0, 0],\n [1, 2, 3]]", Format::Json, "p.json").unwrap_err();
        assert_eq!(e.to_string(), "p.json:2:2: point 1 has 3 coordinates, the points before it have 2");
        let e = parse_points("[[0, 0],\n [1, \"a\"]]", Format::Json, "p.json").unwrap_err();
        assert!(e.to_string().starts_with("p.json:2:"), "{e}");
        let e = parse_points("[(0, 0),\n (1 2)]", Format::Ron, "p.ron").unwrap_err();
        assert!(e.to_string().starts_with("p.ron:2:"), "{e}");
        assert_eq!(
            parse_points("[]", Format::Json, "p.json").unwrap_err().to_string(),
            "p.json: no points found"
        );
    }

    #[test]
    fn detection() {
        assert_eq!(Format::detect(Path::new("a.CSV"), "["), Format::Csv);
        assert_eq!(Format::detect(Path::new("a"), " [[1,2]]"), Format::Json);
        assert_eq!(Format::detect(Path::new("a.dat"), "(1,2)"), Format::Ron);
        assert_eq!(Format::detect(Path::new("a"), "1,2"), Format::Csv);
    }
}
