//! Where a configuration came from: the text and name of its file, so that a refusal names the
//! file, the field, its line and the value.
//!
//! Systems check their configuration against a [`Src`]; a configuration built in code has
//! [`Src::unplaced`], and its messages name no line.

use std::path::Path;

use crate::{Error, Result};

/// The text of a file a user names (an experiment, a controller, a data set), read only if it is
/// a regular file of at most [`FILE_BYTES`](crate::limits::FILE_BYTES) bytes of UTF-8; the error
/// names the file.
pub fn read(path: &Path) -> Result<String> {
    animat_arenas::files::read_text(path).map_err(|e| Error::io(path, e))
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
        animat_arenas::files::line_of(self.text, table, key)
    }

    /// An arena's refusal of a field of this file, placed on its line: the arena names its
    /// fields from its own tables (`gait.sample`, `rects[0]`, `robot.noise/bias/steps`); a field
    /// whose first part is not one of `tables` lies in `tables[0]` (`task.gait.sample`). Refusals
    /// of other files (a robot file, say) pass through unchanged.
    pub fn arena(&self, e: animat_arenas::ArenaError, tables: &[&str]) -> Error {
        match e {
            animat_arenas::ArenaError::Layout {
                file,
                field,
                value,
                reason,
                ..
            } if file == self.file => {
                let first = field.split(['.', '[']).next().unwrap_or(&field);
                let dotted = match tables.first() {
                    Some(t) if !tables.contains(&first) => format!("{t}.{field}"),
                    _ => field,
                };
                self.dotted(&dotted, value, &reason)
            }
            e => e.into(),
        }
    }

    /// `field `dotted` (line N) = value: expected` for a dotted field (`task.gait.sample`,
    /// `reward.p[2]`, `robot.noise/bias/steps`: its line is the array's or the first key's).
    pub fn dotted(&self, dotted: &str, value: impl std::fmt::Display, expected: &str) -> Error {
        let clean = dotted.split(['/']).next().unwrap_or(dotted);
        let line = animat_arenas::files::line_of_field(self.text, clean);
        self.placed(dotted.to_string(), line, value, expected)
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
        self.placed(dotted, self.line(table, key), value, expected)
    }

    fn placed(
        &self,
        dotted: String,
        line: Option<usize>,
        value: impl std::fmt::Display,
        expected: &str,
    ) -> Error {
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
