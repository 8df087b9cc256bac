//! Where a configuration came from: the text and name of its file, so that a refusal names the
//! file, the field, its line and the value.
//!
//! Systems check their configuration against a [`Src`]; a configuration built in code has
//! [`Src::unplaced`], and its messages name no line.

use std::path::Path;

use crate::{Error, Result};

/// The line of top-level `key` (a `key = ...` line before any table, or its `[key]` header).
pub(crate) fn locate_key(text: &str, key: &str) -> Option<usize> {
    let mut top = true;
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with('[') {
            let name = l.trim_start_matches('[').trim_end_matches(']').trim();
            if name == key || name.starts_with(&format!("{key}.")) {
                return Some(i + 1);
            }
            top = false;
            continue;
        }
        if top && l.starts_with(key) && l[key.len()..].trim_start().starts_with('=') {
            return Some(i + 1);
        }
    }
    None
}

/// The line of `key` in `table` of a TOML text (1-based), for messages.
fn locate(text: &str, table: &str, key: &str) -> Option<usize> {
    let mut current = String::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with('[') && l.ends_with(']') {
            current = l.trim_matches(|c| c == '[' || c == ']').trim().to_string();
            continue;
        }
        let (parent, leaf) = match key.rsplit_once('.') {
            Some((p, l)) => (Some(p), l),
            None => (None, key),
        };
        let in_table = current == table;
        let direct = l.starts_with(leaf) && l[leaf.len()..].trim_start().starts_with('=');
        if in_table && direct && parent.is_none() {
            return Some(i + 1);
        }
        if let Some(p) = parent
            && in_table
            && l.starts_with(p)
            && l[p.len()..].trim_start().starts_with('=')
            && l.contains(&format!("{leaf} ="))
        {
            return Some(i + 1);
        }
    }
    None
}

/// An experiment file being checked: its text and name, for messages that name the file, the
/// field, its line and the value.
#[derive(Clone, Copy, Debug)]
pub struct Src<'a> {
    /// The file's text (empty when the configuration was not read from a file).
    pub text: &'a str,
    /// The file's name, as messages show it.
    pub file: &'a str,
}

impl<'a> Src<'a> {
    /// The text `text` of the file `file`.
    pub fn new(text: &'a str, file: &'a str) -> Self {
        Self { text, file }
    }

    /// A configuration built in code rather than read from a file: messages name no line.
    pub fn unplaced() -> Src<'static> {
        Src {
            text: "",
            file: "experiment",
        }
    }

    /// A TOML error of this file (toml's message names the line and shows it).
    pub fn toml(&self, e: toml::de::Error) -> Error {
        self.msg(e.to_string().trim_end())
    }

    /// `given`, a path in field `table.key`, made absolute: relative paths are relative to the
    /// folder `base` of the experiment file. A path that does not exist is refused naming the field.
    pub fn resolve(&self, base: &Path, given: &str, table: &str, key: &str) -> Result<String> {
        let p = Path::new(given);
        let full = if p.is_absolute() {
            p.to_path_buf()
        } else {
            base.join(p)
        };
        let full = full
            .canonicalize()
            .map_err(|e| self.field(table, key, format!("\"{given}\""), &e.to_string()))?;
        Ok(full.display().to_string())
    }

    /// ` (line N)` for `key` in `table`, or nothing when it cannot be found.
    pub fn at(&self, table: &str, key: &str) -> String {
        self.line(table, key)
            .map_or(String::new(), |l| format!(" (line {l})"))
    }

    /// The line of `key` in `table`, when it can be found.
    pub fn line(&self, table: &str, key: &str) -> Option<usize> {
        locate(self.text, table, key)
    }

    /// A message about the whole file ([`Error::Config`] without a field).
    pub fn msg(&self, message: impl Into<String>) -> Error {
        Error::Config {
            file: self.file.to_string(),
            field: None,
            line: None,
            value: None,
            message: message.into(),
        }
    }

    /// `field `table.key` (line N) = value: expected`.
    pub fn field(
        &self,
        table: &str,
        key: &str,
        value: impl std::fmt::Display,
        expected: &str,
    ) -> Error {
        let dotted = if table.is_empty() {
            key.to_string()
        } else {
            format!("{table}.{key}")
        };
        let line = self.line(table, key);
        let at = line.map_or(String::new(), |l| format!(" (line {l})"));
        Error::Config {
            file: self.file.to_string(),
            message: format!("field `{dotted}`{at} = {value}: {expected}"),
            field: Some(dotted),
            line,
            value: Some(value.to_string()),
        }
    }

    /// Refuses count field `table.key` = `value` unless it is from `min` to `max` (see
    /// [`limits::count`](crate::limits::count)), naming the file, the field, its line and the value.
    pub fn count(&self, table: &str, key: &str, value: u64, min: u64, max: u64) -> Result<()> {
        crate::limits::count(value, min, max).map_err(|e| self.field(table, key, value, &e))
    }

    /// A parameter error of the table's checker, placed in the file; other errors pass through.
    pub fn param(&self, table: &str, e: Error) -> Error {
        match e {
            Error::Param {
                field,
                value,
                expected,
            } => self.field(table, &field, value, &expected),
            Error::Genome(animat_genomes::GenomeError::OutOfRange {
                name,
                value,
                expected,
            }) => self.field(table, name, value, expected),
            e => e,
        }
    }
}
