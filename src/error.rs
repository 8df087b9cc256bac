//! The error type of the `animat` crate.

use std::path::PathBuf;

use crate::checkpoint::CheckpointError;
use crate::fuzzy::FuzzyError;

/// Everything that can go wrong in animat, with enough context to act on it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A checkpoint was refused.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// An experiment file is invalid.
    #[error("{file}: {message}")]
    Experiment {
        /// The experiment file.
        file: String,
        /// What is wrong, naming the field and the value.
        message: String,
    },
    /// A parameter is out of range.
    #[error("parameter `{field}` = {value}: {expected}")]
    Param {
        /// The parameter, as a dotted path.
        field: String,
        /// The offending value.
        value: String,
        /// What would have been accepted.
        expected: String,
    },
    /// An arena failed.
    #[error("arena: {0}")]
    Arena(#[from] animat_arenas::ArenaError),
    /// A genome operator was built with bad parameters.
    #[error(transparent)]
    Genome(#[from] animat_genomes::GenomeError),
    /// The fuzzy engine or one of its file formats refused its input.
    #[error(transparent)]
    Fuzzy(#[from] FuzzyError),
    /// An evaluation produced NaN or infinity.
    #[error(
        "generation {generation}: individual {index} scored {value}, which is not a finite number"
    )]
    NonFinite {
        /// The generation being evaluated.
        generation: u64,
        /// The individual's index.
        index: usize,
        /// The score.
        value: f64,
    },
    /// Anything else, described.
    #[error("{0}")]
    Other(String),
}

impl Error {
    /// An [`Error::Param`]: `field` = `value` is not `expected`.
    pub fn param(field: &str, value: impl std::fmt::Display, expected: &str) -> Self {
        Error::Param {
            field: field.into(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }

    /// An [`Error::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// `Result` with animat's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
