//! Systems: what an experiment file can run, one module each.
//!
//! A [`System`] is one algorithm in one arena (the GA on OneMax, the Pittsburgh classifier system
//! in the maze, fuzzy Q-learning in the obstacle course, ...). It owns its part of the experiment
//! file (a serde struct, [`System::Config`]), its checks, how it builds its [`Evolver`], the files
//! it reads, its pictures and its bench cases ([`BenchCase`], data the driver times). The
//! experiment file is a common header (name, seed, generations, target, threads,
//! `[checkpoint]`) plus `[problem] type = "<kind>"`, which chooses the system, plus the
//! system's own tables.
//!
//! This layer names no driver type: the driver (`animat::driver`) reads experiment files, keeps
//! the registry of systems and runs them in run folders. A library user's own system is one
//! type that implements [`System`], added to a registry with
//! `animat::driver::Registry::builtin().with::<MySystem>()`; it then gets everything a built-in
//! one gets (run, resume, inspect, plot, seeds, compare, bench).
//!
//! An iterative trainer that is not evolutionary (an epoch of TSK hybrid learning, say) is a
//! system too: its [`Evolver::step`] is one epoch, its state the model's parameters, its report's
//! score the epoch's error (with [`Objective::Minimize`](animat_genomes::Objective::Minimize)); it then gets the log, checkpoints,
//! Ctrl-C, resume and the many-seed command like any evolver.

pub mod benchmarks;
pub mod fis_tune;
pub mod ga;
pub mod hinton_nowlan;
pub mod hip;
pub mod hip_ga;
pub mod maze;
pub mod michigan;
pub mod moo;
pub mod obstacle;
pub mod obstacle_ga;
pub mod pittsburgh;
pub mod real;
pub mod tsk;
pub mod walker;
pub mod walker_ga;

use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::Result;
pub use crate::config::Src;
use crate::evolve::{Evolver, Migration};
use crate::executor::{State, load_state};
pub use crate::limits::Cost;

/// One algorithm in one arena, as an experiment file names it with `[problem] type = KIND`.
pub trait System: Send + Sync + 'static {
    /// The value of `[problem] type` (also the kind written into checkpoint headers).
    const KIND: &'static str;
    /// One line on what it does, for messages that list the systems.
    const ABOUT: &'static str;
    /// The system's tables of the experiment file, `[problem]` included. Its top level lists the
    /// tables (serde's default: unknown top-level keys are refused by the experiment reader, which
    /// knows the common header); every table below should `deny_unknown_fields`. The model that
    /// resume compares is this value serialized, so nothing can be left out of it.
    type Config: Serialize + DeserializeOwned + Clone + fmt::Debug + PartialEq + Send + Sync;
    /// What the executor runs.
    type Evolver: Evolver + Send;

    /// Checks every value of `config`; errors name the file, the field, its line and the value
    /// (see [`Src`]).
    fn check(config: &Self::Config, src: &Src<'_>) -> Result<()>;

    /// Makes the paths in `config` absolute (relative ones are relative to the folder `base` of
    /// the experiment file) and loads what they name enough to refuse a bad file now.
    fn resolve(config: &mut Self::Config, base: &Path, src: &Src<'_>) -> Result<()> {
        let _ = (config, base, src);
        Ok(())
    }

    /// The files the experiment reads (layouts, rule bases, data sets); their contents are hashed
    /// into the model, so a run does not resume after one of them was edited.
    fn files(config: &Self::Config) -> Vec<PathBuf> {
        let _ = config;
        Vec::new()
    }

    /// The work and memory of one generation, estimated from a checked configuration (and the
    /// files it names), with the fields that make them: what the driver compares with the
    /// experiment's `[budget]` before anything runs (see [`Cost`]). A rough estimate serves; it
    /// must grow with every field that makes a generation longer or larger.
    fn cost(config: &Self::Config) -> Result<Cost>;

    /// Builds the evolver from a checked configuration.
    fn evolver(config: &Self::Config) -> Result<Self::Evolver>;

    /// Checks `config` (without a file to place messages in) and builds the evolver: never
    /// panics on a configuration that did not go through [`System::check`].
    fn build(config: &Self::Config) -> Result<Self::Evolver> {
        Self::check(config, &Src::unplaced())?;
        Self::evolver(config)
    }

    /// Draws the system's own pictures of the run folder `run` (the fitness curve is drawn for
    /// every system).
    fn pictures(config: &Self::Config, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>>
    where
        Self: Sized,
    {
        let _ = (config, run);
        Ok(Vec::new())
    }

    /// The system's `animat bench` cases: data the driver times (see [`BenchCase`]).
    fn bench() -> Vec<BenchCase> {
        Vec::new()
    }

    /// How the system's evolver exchanges individuals when the experiment has `[islands]`:
    /// `Some(Migration::of())` for an evolver that implements
    /// [`Migrate`](crate::evolve::Migrate). `None` (the default) refuses `[islands]`.
    fn migration() -> Option<Migration<Self::Evolver>> {
        None
    }

    /// Why `config` cannot run as islands although the system can ([`System::migration`] is
    /// set): an evolver table whose evolver keeps no population, say. `None` (the default):
    /// it can. An experiment with `[islands]` is then refused when it is read, and when it is
    /// run.
    fn islands_refused(config: &Self::Config) -> Option<String> {
        let _ = config;
        None
    }
}

/// One `animat bench` case of a system: what to measure, as data; the driver's bench is the
/// one place that times it (a warm-up, then the median of several timed passes).
pub struct BenchCase {
    /// The name `--only` selects.
    pub name: &'static str,
    /// Whether it uses the worker threads (else it is timed on one thread).
    pub parallel: bool,
    /// Whether it is long (more than a few seconds): measured only with `--full`.
    pub long: bool,
    /// What is measured.
    pub work: Work,
}

impl fmt::Debug for BenchCase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("BenchCase")
            .field("name", &self.name)
            .field("parallel", &self.parallel)
            .field("long", &self.long)
            .finish()
    }
}

/// What a [`BenchCase`] measures.
pub enum Work {
    /// Whole runs of an experiment text without I/O: the initial population and `generations`
    /// generations (default: the text's, else 200). The files it names (relative to the shipped
    /// `experiments/` folder) are given in `files` with their contents, so that the case runs
    /// from any folder.
    Experiment {
        /// The experiment text.
        text: String,
        /// Generations per timed run (`None`: the text's, else 200).
        generations: Option<u64>,
        /// The files the text names: (path as written in the text, contents).
        files: &'static [(&'static str, &'static [u8])],
        /// What a run counts.
        per_run: PerRun,
    },
    /// A kernel: `prepare` builds it (untimed), then every call of the closure it returns is one
    /// timed pass, which returns how many `unit`s it did and a note on the pass.
    Kernel {
        /// What one pass counts (`steps`, `walking cycles`, `points`, ...).
        unit: &'static str,
        /// Builds the pass (reading data, building learners): not timed.
        prepare: fn() -> Result<Pass>,
    },
}

/// What a timed run of a [`Work::Experiment`] counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PerRun {
    /// Generations per second.
    Generations,
    /// Whole runs per second (a TSK fit is one run).
    Fits,
}

/// One timed pass of a [`Work::Kernel`]: called with the pass's number (0 for the warm-up, then
/// 1, 2, ...), returns the units done and a note on them.
pub type Pass = Box<dyn FnMut(u64) -> Result<(f64, String)>>;

/// A run folder as a system's pictures see it.
pub struct RunFolder<'a, S: System> {
    /// The folder.
    pub dir: &'a Path,
    /// The evolver, built from the run's experiment.
    pub evolver: &'a S::Evolver,
}

impl<S: System> RunFolder<'_, S> {
    /// The newest checkpoint's path and state that decodes as the system's, as a resume picks
    /// it (newer ones that do not decode are passed over).
    pub fn state(&self) -> Result<(PathBuf, State<S::Evolver>)> {
        let (path, state, _) =
            crate::checkpoint::newest_with(&self.dir.join("checkpoints"), |p| {
                load_state::<S::Evolver>(p, S::KIND)
            })?;
        Ok((path, state))
    }
}

/// The `[problem]` table of a system that takes no parameters there.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemType {
    /// The system's kind.
    #[serde(rename = "type")]
    pub kind: String,
}

impl ProblemType {
    /// `[problem] type = kind`.
    pub fn new(kind: &str) -> Self {
        Self { kind: kind.into() }
    }
}

/// The configuration of system `S` in the experiment file `path` (relative to the crate's
/// folder), read, checked and resolved without the driver: for the systems' own unit tests.
#[cfg(test)]
pub(crate) fn shipped<S: System>(path: &str) -> S::Config {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    let text = std::fs::read_to_string(&file).unwrap();
    let src = Src::new(&text, path);
    let mut config: S::Config = toml::from_str(&text).unwrap();
    S::check(&config, &src).unwrap();
    S::resolve(&mut config, file.parent().unwrap(), &src).unwrap();
    config
}
