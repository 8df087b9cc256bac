//! Which Python exception an [`animat::Error`] raises, with what text and attributes.
//!
//! The text is the command line's (`error: ` left off): the message, then one
//! `  caused by: ...` line per underlying error. The classes are those of the Python package:
//! `ConfigError` (an invalid experiment, setting or parameter), `CheckpointError` (a checkpoint
//! refused, or a resume from another run's), `RunFolderError` (a run folder that cannot be
//! used), and `AnimatError`, their base, for the rest.

use animat::Error;

/// The Python exception class of an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    /// `animat.AnimatError`.
    Animat,
    /// `animat.ConfigError`.
    Config,
    /// `animat.CheckpointError`.
    Checkpoint,
    /// `animat.RunFolderError`.
    RunFolder,
}

impl Class {
    /// The class's name in the Python package.
    pub fn name(self) -> &'static str {
        match self {
            Class::Animat => "AnimatError",
            Class::Config => "ConfigError",
            Class::Checkpoint => "CheckpointError",
            Class::RunFolder => "RunFolderError",
        }
    }
}

/// An error as the Python exception it raises.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Raised {
    /// The class.
    pub class: Class,
    /// The text, as the command line prints it after `error: `.
    pub message: String,
    /// A configuration error's file (as messages name it).
    pub file: Option<String>,
    /// Its field, as a dotted path.
    pub field: Option<String>,
    /// Its line in the file.
    pub line: Option<usize>,
    /// Its offending value, as written.
    pub value: Option<String>,
}

/// The text of `e` as the command line prints it, without `error: `.
pub fn message(e: &Error) -> String {
    let mut text = e.to_string();
    let mut src = std::error::Error::source(e);
    while let Some(s) = src {
        text.push_str(&format!("\n  caused by: {s}"));
        src = s.source();
    }
    text
}

/// The exception `e` raises; `folder` is the run folder the call was given, if any (an error
/// reading or writing inside it is a [`Class::RunFolder`]).
pub fn raised(e: &Error, folder: Option<&std::path::Path>) -> Raised {
    let mut r = Raised {
        class: Class::Animat,
        message: message(e),
        file: None,
        field: None,
        line: None,
        value: None,
    };
    match e {
        Error::Config {
            file,
            field,
            line,
            value,
            ..
        } => {
            r.class = Class::Config;
            r.file = Some(file.clone());
            r.field = field.clone();
            r.line = *line;
            r.value = value.clone();
        }
        Error::Param { field, value, .. } => {
            r.class = Class::Config;
            r.field = Some(field.clone());
            r.value = Some(value.clone());
        }
        Error::Checkpoint(_) | Error::ModelDiffers { .. } | Error::IslandCount { .. } => {
            r.class = Class::Checkpoint;
        }
        Error::RunFolderOccupied { .. } => r.class = Class::RunFolder,
        Error::Io { path, .. } if folder.is_some_and(|f| path.starts_with(f)) => {
            r.class = Class::RunFolder;
        }
        _ => {}
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn configuration_errors_carry_their_place() {
        let e = Error::Config {
            file: "x.toml".into(),
            field: Some("ga.population".into()),
            line: Some(4),
            value: Some("0".into()),
            message: "field `ga.population` (line 4) = 0: at least 2".into(),
        };
        let r = raised(&e, None);
        assert_eq!(r.class, Class::Config);
        assert_eq!(
            r.message,
            "x.toml: field `ga.population` (line 4) = 0: at least 2"
        );
        assert_eq!(
            (
                r.file.as_deref(),
                r.field.as_deref(),
                r.line,
                r.value.as_deref()
            ),
            (Some("x.toml"), Some("ga.population"), Some(4), Some("0"))
        );
        let p = raised(&Error::param("threads", 5000, "at most 1024"), None);
        assert_eq!(
            (p.class, p.field.as_deref()),
            (Class::Config, Some("threads"))
        );
    }

    #[test]
    fn folders_and_checkpoints_have_their_classes_and_causes_their_lines() {
        let occupied = Error::RunFolderOccupied {
            dir: "runs/a".into(),
        };
        assert_eq!(raised(&occupied, None).class, Class::RunFolder);
        let missing = Error::io(
            "runs/a/experiment.toml",
            std::io::Error::new(std::io::ErrorKind::NotFound, "gone"),
        );
        let r = raised(&missing, Some(Path::new("runs/a")));
        assert_eq!(r.class, Class::RunFolder);
        assert_eq!(r.message, "runs/a/experiment.toml: gone\n  caused by: gone");
        assert_eq!(raised(&missing, None).class, Class::Animat);
        assert_eq!(Class::Checkpoint.name(), "CheckpointError");
    }
}
