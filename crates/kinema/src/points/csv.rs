//! The CSV reader: `x,y[,z]` rows (comma-, whitespace- or semicolon-separated, optional header,
//! comments), a line at a time with no allocation per row, from text in memory or streamed
//! from a file. Plain rows take a fast path straight from their bytes; every other row goes
//! through the full reader, whose errors name the line and column.

use std::path::Path;

use super::{Location, PointSet, PointsError, syntax};

fn col_of(line: &str, byte: usize) -> usize {
    line[..byte].chars().count() + 1
}

fn parse_number(s: &str) -> Option<f64> {
    // Rust's parser also takes "inf", "NaN" and "infinity": those are not coordinates.
    let ok = !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit() || b"+-.eE".contains(&b));
    ok.then(|| s.parse::<f64>().ok()).flatten()
}

pub(super) fn parse_csv(text: &str, file: &str) -> Result<PointSet, PointsError> {
    let mut csv = CsvRows::new(file);
    for (index, raw) in text.split('\n').enumerate() {
        if !csv.fast_row(index + 1, raw.as_bytes()) {
            csv.row(index + 1, raw)?;
        }
    }
    Ok(csv.set)
}

/// The CSV reader, a line at a time (no allocation per row): what both the in-memory parse and
/// the streaming file reader feed.
struct CsvRows<'a> {
    file: &'a str,
    set: PointSet,
    seen_row: bool,
    /// The line of the first point (named when a later row has another dimension).
    first_line: usize,
}

/// At most this many fields are kept of a row (more is an error that only needs the count).
const MAX_FIELDS: usize = 4;

impl<'a> CsvRows<'a> {
    fn new(file: &'a str) -> Self {
        CsvRows {
            file,
            set: PointSet { dim: 0, points: Vec::new(), locations: Vec::new() },
            seen_row: false,
            first_line: 0,
        }
    }

    /// A reader for the rows after those `self` has read (same file, dimension and header
    /// state), collecting its own points.
    fn continuing(&self) -> Self {
        CsvRows {
            file: self.file,
            set: PointSet { dim: self.set.dim, points: Vec::new(), locations: Vec::new() },
            seen_row: self.seen_row,
            first_line: self.first_line,
        }
    }

    /// Reads the lines of `bytes` (whole lines; the last may lack its line break), the first
    /// being line `after + 1`. Returns the number of the last line read.
    fn block(&mut self, after: usize, bytes: &[u8]) -> Result<usize, PointsError> {
        let mut line_no = after;
        let mut start = 0;
        for end in memchr::memchr_iter(b'\n', bytes) {
            line_no += 1;
            self.any_row(line_no, &bytes[start..=end])?;
            start = end + 1;
        }
        if start < bytes.len() {
            line_no += 1;
            self.any_row(line_no, &bytes[start..])?;
        }
        Ok(line_no)
    }

    /// The common row, `x,y` or `x,y,z` with plain numbers and nothing else, read straight
    /// from its bytes once the first point has fixed the dimension. Returns `false` (having
    /// changed nothing) for any other row, which [`row`](Self::row) then reads with its full
    /// rules and messages: every row this accepts, `row` accepts with the same values
    /// (`fast_float2` rounds correctly, as `str::parse` does; a field must be consumed whole,
    /// start like a number and give a finite value, so `inf`, `NaN` and overflow go the slow
    /// way to their errors).
    fn fast_row(&mut self, line_no: usize, raw: &[u8]) -> bool {
        let set = &mut self.set;
        if set.dim == 0 {
            return false;
        }
        let line = raw.strip_suffix(b"\n").unwrap_or(raw);
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        let mut p = [0.0; 3];
        let mut rest = line;
        for (k, slot) in p.iter_mut().enumerate().take(set.dim) {
            if !rest.first().is_some_and(|b| b.is_ascii_digit() || matches!(b, b'-' | b'+' | b'.')) {
                return false;
            }
            let Ok((v, used)) = fast_float2::parse_partial::<f64, _>(rest) else { return false };
            if !v.is_finite() {
                return false;
            }
            *slot = v;
            rest = &rest[used..];
            let last = k + 1 == set.dim;
            match rest.split_first() {
                None if last => {}
                Some((b',', tail)) if !last => rest = tail,
                _ => return false,
            }
        }
        set.points.push(p);
        set.locations.push(Location { line: line_no, col: 1 });
        true
    }

    /// Reads line `line_no` (its text, with or without the line break).
    fn row(&mut self, line_no: usize, raw: &str) -> Result<(), PointsError> {
        let file = self.file;
        let line = raw.strip_suffix('\n').unwrap_or(raw);
        let line = line.strip_suffix('\r').unwrap_or(line);
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            return Ok(());
        }
        // Fields with their byte offsets; comma-separated if there is a comma, else
        // separated by whitespace or semicolons.
        let mut fields: [(usize, &str); MAX_FIELDS] = [(0, ""); MAX_FIELDS];
        let mut count = 0;
        let comma = line.as_bytes().contains(&b',');
        let mut start = 0;
        let mut trailing_empty = false;
        let mut take = |piece: &'_ str| {
            // A piece of only whitespace (a `\r` before a `;`, found by the fast-path property
            // test) is an empty field at its start.
            let value = piece.trim();
            let lead = if value.is_empty() { 0 } else { piece.len() - piece.trim_start().len() };
            let field = (start + lead, &line[start + lead..start + lead + value.len()]);
            start += piece.len() + 1;
            if !comma && field.1.is_empty() {
                return;
            }
            trailing_empty = field.1.is_empty();
            if count < MAX_FIELDS {
                fields[count] = field;
            }
            count += 1;
        };
        // A single-byte separator splits by `memchr`.
        if comma {
            line.split(',').for_each(&mut take);
        } else {
            line.split([' ', '\t', ';']).for_each(&mut take);
        }
        if comma && count > 1 && trailing_empty {
            count -= 1; // a trailing comma
        }
        let at = |byte: usize| Location { line: line_no, col: col_of(line, byte) };
        if count == 0 {
            // Only separators (`;`, tabs): not a header, not a point.
            return Err(syntax(file, at(0), "a row of separators with no values"));
        }
        let kept = &fields[..count.min(MAX_FIELDS)];
        let mut numbers = [None; MAX_FIELDS];
        for (n, (_, f)) in numbers.iter_mut().zip(kept) {
            *n = parse_number(f);
        }
        let numbers = &numbers[..kept.len()];
        if !self.seen_row && numbers.iter().all(Option::is_none) {
            self.seen_row = true; // a header row
            return Ok(());
        }
        self.seen_row = true;
        let mut p = [0.0; 3];
        for (k, ((byte, field), value)) in kept.iter().zip(numbers).enumerate() {
            match value {
                Some(v) if v.is_finite() => {
                    if k < 3 {
                        p[k] = *v;
                    }
                }
                Some(_) => {
                    return Err(syntax(
                        file,
                        at(*byte),
                        format!("`{field}` is too large for a 64-bit float"),
                    ));
                }
                None if field.is_empty() => {
                    return Err(syntax(file, at(*byte), "empty field, expected a number"));
                }
                None => return Err(syntax(file, at(*byte), format!("expected a number, found `{field}`"))),
            }
        }
        let dim = count;
        if !(2..=3).contains(&dim) {
            return Err(syntax(
                file,
                at(fields[0].0),
                format!("a point has 2 or 3 coordinates, this row has {dim}"),
            ));
        }
        let set = &mut self.set;
        if set.dim == 0 {
            set.dim = dim;
            self.first_line = line_no;
        } else if dim != set.dim {
            let first = self.first_line;
            return Err(syntax(
                file,
                at(fields[0].0),
                format!(
                    "this row has {dim} coordinates, the rows before it (from line {first}) have {}",
                    set.dim
                ),
            ));
        }
        set.points.push(p);
        set.locations.push(at(fields[0].0));
        Ok(())
    }
}

/// Streams a CSV file in blocks of whole lines ([`read_csv_stream`], 8 MiB blocks): a file of
/// millions of rows is never held in memory as text.
pub(super) fn read_csv_file(path: &Path, file: &str) -> Result<PointSet, PointsError> {
    let io = |source| PointsError::Io { file: file.to_string(), source };
    read_csv_stream(std::fs::File::open(path).map_err(io)?, file, 8 << 20)
}

/// Reads CSV text from `source` in blocks of whole lines of about `block` bytes. Until the
/// first point has fixed the dimension the blocks are read one after the other; then two at
/// a time, on two threads (`rayon::join`), each into its own points, appended in file order. Rows of plain
/// numbers take [`CsvRows::fast_row`], the rest [`CsvRows::row`]; an error is the first in
/// file order, as a reader going line by line finds it.
fn read_csv_stream(
    mut source: impl std::io::Read,
    file: &str,
    block: usize,
) -> Result<PointSet, PointsError> {
    let io = |source| PointsError::Io { file: file.to_string(), source };
    let mut csv = CsvRows::new(file);
    let (mut rest, mut blocks) = (Vec::new(), [Vec::new(), Vec::new()]);
    let (mut line_no, mut eof) = (0, false);
    let mut more: Option<CsvRows<'_>> = None;
    while !eof {
        for b in &mut blocks {
            b.clear();
            if !eof {
                eof = next_block(&mut source, &mut rest, b, block).map_err(io)?;
            }
        }
        if csv.set.dim == 0 || blocks[1].is_empty() {
            for b in &blocks {
                line_no = csv.block(line_no, b)?;
            }
            continue;
        }
        let [first, second] = &blocks;
        let second_after = line_no + memchr::memchr_iter(b'\n', first).count();
        // The second block's reader keeps its buffers from pair to pair (no fresh pages).
        let more = more.get_or_insert_with(|| csv.continuing());
        more.set.points.clear();
        more.set.locations.clear();
        let (a, b) = rayon::join(|| csv.block(line_no, first), || more.block(second_after, second));
        a?;
        line_no = b?;
        csv.set.points.extend_from_slice(&more.set.points);
        csv.set.locations.extend_from_slice(&more.set.locations);
    }
    if csv.set.points.is_empty() {
        return Err(PointsError::Empty { file: file.to_string() });
    }
    Ok(csv.set)
}

/// Fills `out` with the next whole lines of `source` (what `rest` carried over first), about
/// `block` bytes or up to the end of a longer line; the bytes after the last line break go
/// back to `rest`. Returns whether the source has ended (`out` then holds all that was left).
fn next_block(
    source: &mut impl std::io::Read,
    rest: &mut Vec<u8>,
    out: &mut Vec<u8>,
    block: usize,
) -> std::io::Result<bool> {
    use std::io::Read;
    out.append(rest);
    loop {
        let want = block.saturating_sub(out.len()).max(1);
        let read = source.by_ref().take(want as u64).read_to_end(out)?;
        if read < want {
            return Ok(true);
        }
        if out.len() >= block
            && let Some(end) = memchr::memrchr(b'\n', out)
        {
            rest.extend_from_slice(&out[end + 1..]);
            out.truncate(end + 1);
            return Ok(false);
        }
    }
}

impl CsvRows<'_> {
    /// One line of a file as bytes: the fast path, else UTF-8 checked (a byte-order mark
    /// stripped from line 1) and read by [`row`](Self::row).
    fn any_row(&mut self, line_no: usize, bytes: &[u8]) -> Result<(), PointsError> {
        if self.fast_row(line_no, bytes) {
            return Ok(());
        }
        let mut line = bytes;
        if line_no == 1 {
            line = line.strip_prefix("\u{feff}".as_bytes()).unwrap_or(line);
        }
        let text = std::str::from_utf8(line).map_err(|e| {
            let before = String::from_utf8_lossy(&line[..e.valid_up_to()]);
            let at = Location { line: line_no, col: before.chars().count() + 1 };
            syntax(self.file, at, "the file is not UTF-8 text")
        })?;
        self.row(line_no, text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::{Format, parse_points, read_points};

    fn csv(t: &str) -> Result<PointSet, PointsError> {
        parse_points(t, Format::Csv, "p.csv")
    }

    #[test]
    fn csv_variants() {
        let s = csv("\u{feff}x, y, z\r\n0,0,0\r\n\r\n# comment\r\n1, 2.5 ,-3e1,\r\n").unwrap();
        assert_eq!(s.dim, 3);
        assert_eq!(s.points, vec![[0.0, 0.0, 0.0], [1.0, 2.5, -30.0]]);
        assert_eq!(s.locations[1], Location { line: 5, col: 1 });
        let s = csv("1 2\n3\t4\n5;6\n").unwrap();
        assert_eq!(s.points.len(), 3);
        assert_eq!(s.dim, 2);
    }

    proptest::proptest! {
        /// Every row the fast path takes, the full reader takes with the same point and
        /// location; every other row is left to the full reader (so errors are its errors).
        #[test]
        fn fast_rows_read_as_the_full_reader_does(
            first in proptest::sample::select(vec!["1,2", "1,2,3"]),
            row in "[0-9+\\-.eE,xin \t;\r]{0,14}",
        ) {
            let mut fast = CsvRows::new("p.csv");
            let mut slow = CsvRows::new("p.csv");
            for c in [&mut fast, &mut slow] {
                c.row(1, first).unwrap();
            }
            let took = fast.fast_row(2, row.as_bytes());
            let full = slow.row(2, &row);
            if took {
                proptest::prop_assert!(full.is_ok(), "fast path took {:?}, the full reader says {:?}", row, full);
                proptest::prop_assert_eq!(&fast.set, &slow.set);
            } else {
                proptest::prop_assert_eq!(fast.set.points.len(), 1);
            }
        }
    }

    #[test]
    fn files_read_through_the_buffer_as_text_does() {
        // Rows cut by the 1 MiB buffer's end, CRLF, no final newline: the streamed file reads
        // as the same text parsed in memory, and an error names the same line.
        let mut text = String::from("\u{feff}x,y,z\r\n");
        for i in 0..120_000 {
            text.push_str(&format!("{i},{}.25,-{}e-3\r\n", i * 2, i * 3));
        }
        text.push_str("1, 2 ,3\n7,8,9");
        let dir = std::env::temp_dir().join(format!("kinema-points-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("big.csv");
        std::fs::write(&path, &text).unwrap();
        let streamed = read_points(&path).unwrap();
        let parsed = parse_points(&text, Format::Csv, "big.csv").unwrap();
        assert_eq!(streamed, parsed);
        assert_eq!(streamed.points.len(), 120_002);
        assert_eq!(streamed.points[77_777], [77_777.0, 155_554.25, -233.331]);
        text.push_str("\n1,zwei,3\n");
        std::fs::write(&path, &text).unwrap();
        let e = read_points(&path).unwrap_err().to_string();
        assert!(e.ends_with("big.csv:120004:3: expected a number, found `zwei`"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn blocks_read_on_two_threads_read_as_text_does() {
        // Blocks far smaller than the rows' text: every pair is read on two threads, rows are
        // cut at every place, and the first error in file order is reported.
        let mut text = String::from("\u{feff}x,y,z\r\n# a comment\n");
        for i in 0..3_000 {
            text.push_str(&format!("{i},{}.25,-{}e-3\r\n", i * 2, i * 3));
            if i % 700 == 0 {
                text.push_str("  \n1; 2; 3\n");
            }
        }
        text.push_str("7,8,9");
        let parsed = parse_points(&text, Format::Csv, "t.csv").unwrap();
        for block in [1, 7, 64, 1000, 1 << 20] {
            let streamed = read_csv_stream(std::io::Cursor::new(&text), "t.csv", block).unwrap();
            assert_eq!(streamed, parsed, "block {block}");
        }
        // Errors in both blocks of a pair, or only in the second: the earlier line is named.
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        lines[2000] = "1,zwei,3".into();
        let late = lines.join("\n");
        lines[1500] = "1,2".into();
        let early = lines.join("\n");
        for block in [64, 1000, 10_000, 16_000, 30_000] {
            let e =
                |t: &str| read_csv_stream(std::io::Cursor::new(t), "t.csv", block).unwrap_err().to_string();
            assert_eq!(e(&late), "t.csv:2001:3: expected a number, found `zwei`", "block {block}");
            assert_eq!(
                e(&early),
                "t.csv:1501:1: this row has 2 coordinates, the rows before it (from line 3) have 3",
                "block {block}"
            );
        }
    }

    #[test]
    fn fast_rows_take_the_common_forms() {
        let mut c = CsvRows::new("p.csv");
        c.row(1, "0,0,0").unwrap();
        for (row, want) in [("1,2.5,-3e1\n", [1.0, 2.5, -30.0]), ("+.5,-0,7.\r\n", [0.5, -0.0, 7.0])] {
            assert!(c.fast_row(2, row.as_bytes()), "{row:?}");
            assert_eq!(*c.set.points.last().unwrap(), want);
        }
        for row in ["1,2", "1, 2,3", "1,2,3,", "inf,1,2", "1e999,1,2", "1,2,3 ", "١,2,3"] {
            assert!(!c.fast_row(3, row.as_bytes()), "{row:?}");
        }
    }

    #[test]
    fn csv_errors_are_located() {
        let e = |t: &str| csv(t).unwrap_err().to_string();
        assert_eq!(e("0,0\n1,x\n"), "p.csv:2:3: expected a number, found `x`");
        assert_eq!(e("0,0\n1,,2\n"), "p.csv:2:3: empty field, expected a number");
        assert_eq!(
            e("0,0\n1,2,3\n"),
            "p.csv:2:1: this row has 3 coordinates, the rows before it (from line 1) have 2"
        );
        assert_eq!(e("0,0,0,0\n"), "p.csv:1:1: a point has 2 or 3 coordinates, this row has 4");
        assert_eq!(e("0,nan\n"), "p.csv:1:3: expected a number, found `nan`");
        assert_eq!(e("0,1e999\n"), "p.csv:1:3: `1e999` is too large for a 64-bit float");
        assert_eq!(e("x,y\n"), "p.csv: no points found");
        // Found by the fuzzer (a row of only separators used to index an empty row).
        assert_eq!(e("0 0\n;\n"), "p.csv:2:1: a row of separators with no values");
        assert_eq!(e("0 0\n\t; \n"), "p.csv:2:1: a row of separators with no values");
        assert_eq!(e("0 0\n\r;\n"), "p.csv:2:1: a row of separators with no values");
        assert_eq!(e(""), "p.csv: no points found");
        assert_eq!(e("hé,ü\n0,ü\n"), "p.csv:2:3: expected a number, found `ü`");
        assert_eq!(
            e("hé,1\n"),
            "p.csv:1:1: expected a number, found `hé`",
            "a half-numeric first row is data"
        );
    }
}
