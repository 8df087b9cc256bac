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
    /// A configuration (an experiment file, or one built in code) is invalid.
    #[error("{file}: {message}")]
    Config {
        /// The file, as messages show it (`experiment` for a configuration built in code).
        file: String,
        /// The field, as a dotted path (`ga.crossover_rate`), when one field is at fault.
        field: Option<String>,
        /// The field's line in the file, when it could be found.
        line: Option<usize>,
        /// The offending value, as written.
        value: Option<String>,
        /// What is wrong, in full: names the field, its line and the value.
        message: String,
    },
    /// A new run was asked for in a folder that already holds one.
    #[error(
        "{} already holds a run; continue it with `animat resume {}` or choose another --out",
        dir.display(),
        dir.display()
    )]
    RunFolderOccupied {
        /// The run folder.
        dir: PathBuf,
    },
    /// A resume found a checkpoint made with another experiment (or an edited file).
    #[error(
        "{}: cannot resume from {}: {why}; a run resumes only with its own experiment and files",
        experiment.display(),
        checkpoint.display()
    )]
    ModelDiffers {
        /// The run folder's experiment file.
        experiment: PathBuf,
        /// The checkpoint it was compared with.
        checkpoint: PathBuf,
        /// What differs (an edited file, named, or the experiment itself).
        why: String,
    },
    /// An island run was started or resumed with another number of islands than it has.
    #[error(
        "{}: [islands] count = {expected}, but {found}; run it with as many islands as the run has",
        experiment.display()
    )]
    IslandCount {
        /// The run folder's experiment file.
        experiment: PathBuf,
        /// The islands of the experiment.
        expected: usize,
        /// What the process was started with (the threads transport's count, or MPI's ranks).
        found: String,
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
    /// A generation's scores (of any evolver: a GA's population, a learner's trial, an
    /// identification's epoch) include one that is not a finite number; nothing of it is logged.
    #[error(
        "{kind}: generation {generation}: the {what} score is {value}, not a finite number (the \
         arena's score overflowed or is undefined there); the run stops before logging it"
    )]
    NonFiniteScore {
        /// The generation.
        generation: u64,
        /// The run's kind (its system, which names the arena).
        kind: String,
        /// Which statistic (`best`, `mean`, `worst`, `std`, `champion`).
        what: String,
        /// The value.
        value: f64,
    },
    /// Anything else, described. (A run folder without a usable checkpoint is
    /// [`Error::Checkpoint`] with [`CheckpointError::NoneUsable`].)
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
