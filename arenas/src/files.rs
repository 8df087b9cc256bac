//! Reading the files a user names: only regular files, never more than [`FILE_BYTES`], and TOML
//! refusals placed on their line.
//!
//! Every file animat reads on a user's behalf (experiments, robots, terrains, layouts, rule bases,
//! data) goes through [`read_text`] or [`read_bytes`], so a device (`/dev/zero`), a folder or a
//! file of gigabytes is refused by name before a byte of it is held in memory.

use std::io::{self, Read};
use std::path::Path;

use serde::de::DeserializeOwned;

use crate::ArenaError;

/// Bytes a file read on a user's behalf may have: 256 MiB (the largest shipped file is a few
/// hundred KiB; a data set of millions of rows fits).
pub const FILE_BYTES: u64 = 256 << 20;

/// The bytes of `path`, refused unless it is a regular file of at most [`FILE_BYTES`] bytes. The
/// size is checked before reading, and again while reading (a file that grows is cut off there).
pub fn read_bytes(path: &Path) -> io::Result<Vec<u8>> {
    let refuse = |what: String| io::Error::new(io::ErrorKind::InvalidInput, what);
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        let kind = if meta.is_dir() {
            "a folder"
        } else {
            "a device, pipe or socket"
        };
        return Err(refuse(format!(
            "{kind}, not a regular file (only regular files are read)"
        )));
    }
    let too_big = |n: u64| {
        refuse(format!(
            "{n} bytes or more, over the limit of {FILE_BYTES} bytes for a file animat reads"
        ))
    };
    if meta.len() > FILE_BYTES {
        return Err(too_big(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)?
        .take(FILE_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > FILE_BYTES {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}

/// The text of `path`, as [`read_bytes`] reads it, refused unless it is UTF-8 (the refusal gives
/// the byte offset of the first bad byte).
pub fn read_text(path: &Path) -> io::Result<String> {
    String::from_utf8(read_bytes(path)?).map_err(|e| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (byte {} is not valid UTF-8)",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// The line (1-based) of byte `offset` of `text`.
pub fn line_at(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The line of the top-level `key` of a TOML text (a `key = ...` line before any table, or the
/// header of table `[key]` or `[key.sub]`), for messages.
pub fn line_of_key(text: &str, key: &str) -> Option<usize> {
    let mut top = true;
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with('[') {
            let name = table_name(l);
            if name == key || name.starts_with(&format!("{key}.")) {
                return Some(i + 1);
            }
            top = false;
            continue;
        }
        if top && assigns(l, key) {
            return Some(i + 1);
        }
    }
    None
}

/// The line of `key` in `table` of a TOML text (1-based), for messages. `key` may be dotted
/// (`start.x` in an inline table `start = { x = .. }`); `table` is empty for the top level.
pub fn line_of(text: &str, table: &str, key: &str) -> Option<usize> {
    let mut current = String::new();
    let (parent, leaf) = match key.rsplit_once('.') {
        Some((p, l)) => (Some(p), l),
        None => (None, key),
    };
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with('[') && l.ends_with(']') {
            current = table_name(l).to_string();
            continue;
        }
        if current != table {
            continue;
        }
        match parent {
            None if assigns(l, leaf) => return Some(i + 1),
            Some(p) if assigns(l, p) && l.contains(&format!("{leaf} =")) => return Some(i + 1),
            _ => {}
        }
    }
    None
}

/// The line of a dotted field of a file's TOML text, as the arenas name fields: `thigh.length`
/// (key `length` of table `[thigh]`, or of an inline table `thigh = {..}` at the top), `size`,
/// `heights[3]` (the array's line).
pub fn line_of_field(text: &str, field: &str) -> Option<usize> {
    let field = field.split('[').next().unwrap_or(field);
    // `a.b.c`: key `c` of table `[a.b]`, key `b.c` (an inline table) of `[a]`, or top-level `a.b.c`.
    let splits = field.match_indices('.').map(|(i, _)| i).rev();
    splits
        .map(|i| (&field[..i], &field[i + 1..]))
        .chain(std::iter::once(("", field)))
        .find_map(|(table, key)| line_of(text, table, key))
}

/// The dotted field assigned on line `line` (1-based) of a TOML text and the value written there
/// (`goal`, `[9.0, "one"]`; `thigh.mass`, `-3` under `[thigh]`), when the line assigns one.
fn field_on_line(text: &str, line: usize) -> Option<(String, String)> {
    let mut table = "";
    for (i, l) in text.lines().enumerate() {
        let l = l.trim();
        if i + 1 == line {
            let (key, value) = l.split_once('=')?;
            let key = key.trim().trim_matches('"');
            let value = value.split(" #").next().unwrap_or(value).trim();
            let field = if table.is_empty() {
                key.to_string()
            } else {
                format!("{table}.{key}")
            };
            return Some((field, value.to_string()));
        }
        if l.starts_with('[') {
            table = table_name(l);
        }
    }
    None
}

/// `[name]` or `[[name]]` -> `name`.
fn table_name(header: &str) -> &str {
    header.trim_matches(|c| c == '[' || c == ']').trim()
}

/// Whether the trimmed line `l` is `key = ...`.
fn assigns(l: &str, key: &str) -> bool {
    l.strip_prefix(key)
        .is_some_and(|rest| rest.trim_start().starts_with('='))
}

/// Reads TOML text `text` of file `file` as a `T` and checks it with `check`; every refusal is an
/// [`ArenaError::Layout`] naming the file, the field, its line and the value.
pub fn parse_toml<T: DeserializeOwned>(
    text: &str,
    file: &str,
    check: impl FnOnce(&T) -> Result<(), ArenaError>,
) -> Result<T, ArenaError> {
    let value: T = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| line_at(text, s.start));
        let (field, value) = line
            .and_then(|l| field_on_line(text, l))
            .unwrap_or_else(|| ("-".into(), "-".into()));
        ArenaError::Layout {
            file: file.into(),
            field,
            value,
            reason: e.message().trim_end().to_string(),
            line,
        }
    })?;
    if let Some((field, x)) = toml::from_str::<toml::Table>(text)
        .ok()
        .and_then(|t| non_finite(&t))
    {
        return Err(ArenaError::layout(file, &field, x, "must be a finite number").placed(text));
    }
    check(&value).map_err(|e| e.placed(text))?;
    Ok(value)
}

/// The first number of a TOML table (in its tables, arrays and inline tables) that is not
/// finite (TOML writes `inf`, `-inf` and `nan`), with its dotted field (`reward.p[2]`).
pub fn non_finite(table: &toml::Table) -> Option<(String, f64)> {
    fn walk(v: &toml::Value, at: String) -> Option<(String, f64)> {
        match v {
            toml::Value::Float(x) if !x.is_finite() => Some((at, *x)),
            toml::Value::Array(a) => a
                .iter()
                .enumerate()
                .find_map(|(k, v)| walk(v, format!("{at}[{k}]"))),
            toml::Value::Table(t) => t.iter().find_map(|(k, v)| {
                walk(
                    v,
                    if at.is_empty() {
                        k.clone()
                    } else {
                        format!("{at}.{k}")
                    },
                )
            }),
            _ => None,
        }
    }
    walk(&toml::Value::Table(table.clone()), String::new())
}

/// Reads the TOML file `path` with [`read_text`] and [`parse_toml`].
pub fn load_toml<T: DeserializeOwned>(
    path: &Path,
    check: impl FnOnce(&T, &str) -> Result<(), ArenaError>,
) -> Result<T, ArenaError> {
    let file = path.display().to_string();
    let text = read_text(path).map_err(|e| ArenaError::layout(&file, "-", "-", e.to_string()))?;
    parse_toml(&text, &file, |v| check(v, &file))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_of_bounded_size_are_read() {
        let e = read_bytes(Path::new("/dev/zero")).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
        let e = read_bytes(Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap_err();
        assert!(e.to_string().contains("a folder"), "{e}");
        let dir = std::env::temp_dir().join(format!("animat-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let big = dir.join("big.toml");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(FILE_BYTES + 1).unwrap(); // sparse: no disk used
        let e = read_text(&big).unwrap_err();
        assert!(e.to_string().contains("over the limit"), "{e}");
        let bad = dir.join("bad.toml");
        std::fs::write(&bad, b"a = 1\n\xff\n").unwrap();
        let e = read_text(&bad).unwrap_err();
        assert!(e.to_string().contains("byte 6"), "{e}");
        std::fs::write(&bad, b"a = 1\n").unwrap();
        assert_eq!(read_text(&bad).unwrap(), "a = 1\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn non_finite_numbers_are_found_wherever_they_are() {
        let t: toml::Table =
            toml::from_str("a = 1.0\n[b]\nc = [1.0, 2.0, -inf]\n[d]\ne = { f = nan }\n").unwrap();
        assert_eq!(
            non_finite(&t).map(|(f, x)| (f, x.to_string())),
            Some(("b.c[2]".into(), "-inf".into()))
        );
        let t: toml::Table = toml::from_str("[d]\ne = { f = nan }\n").unwrap();
        assert_eq!(non_finite(&t).unwrap().0, "d.e.f");
        let t: toml::Table = toml::from_str("x = 1e308\n").unwrap();
        assert_eq!(non_finite(&t), None);
    }

    #[test]
    fn fields_are_found_on_their_lines() {
        let text =
            "size = 3\nstart = { x = 1, y = 2 }\n[thigh]\nlength = 0.2\nmass = 1\n[a.b]\nc = 1\n";
        assert_eq!(line_of_field(text, "size"), Some(1));
        assert_eq!(line_of_field(text, "start.y"), Some(2));
        assert_eq!(line_of_field(text, "thigh.mass"), Some(5));
        assert_eq!(line_of_field(text, "a.b.c"), Some(7));
        let ga = "[ga]\npopulation = 3\nselection = { type = \"tournament\", size = 0 }\n";
        assert_eq!(line_of_field(ga, "ga.selection.size"), Some(3));
        assert_eq!(line_of_field(text, "heights[2]"), None);
        assert_eq!(line_of_key(text, "thigh"), Some(3));
        assert_eq!(line_of_key(text, "a"), Some(6));
        assert_eq!(line_at(text, 0), 1);
        assert_eq!(line_at(text, 9), 2);
    }
}
