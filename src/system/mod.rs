//! Systems: what an experiment file can run, one module each.
//!
//! A [`System`] is one algorithm in one arena (the GA on OneMax, the Pittsburgh classifier system
//! in the maze, fuzzy Q-learning in the obstacle course, ...). It owns its part of the experiment
//! file (a serde struct, [`System::Config`]), its checks, how it builds its [`Evolver`], its
//! pictures and its bench workloads. The experiment file is a common header (name, seed,
//! generations, target, threads, `[checkpoint]`) plus `[problem] type = "<kind>"`, which chooses
//! the system, plus the system's own tables.
//!
//! [`SYSTEMS`] lists the systems the command line knows; adding one is a module that implements
//! [`System`] and one line there. A library user can run a system of their own without the
//! registry through [`Experiment::parse_as`](crate::experiment::Experiment::parse_as).
//!
//! An iterative trainer that is not evolutionary (an epoch of TSK hybrid learning, say) is a
//! system too: its [`Evolver::step`] is one epoch, its state the model's parameters, its report's
//! score the epoch's error (with [`Objective::Minimize`]); it then gets the log, checkpoints,
//! Ctrl-C, resume and the many-seed command like any evolver.

pub mod benchmarks;
pub mod ga;
pub mod hinton_nowlan;
pub mod hip;
pub mod hip_ga;
pub mod maze;
pub mod michigan;
pub mod obstacle;
pub mod obstacle_ga;
pub mod pittsburgh;
pub mod tsk;
pub mod walker;
pub mod walker_ga;

use std::any::Any;
use std::fmt;
use std::path::{Path, PathBuf};

use animat_genomes::Objective;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::Result;
use crate::bench::Measurement;
use crate::evolve::Evolver;
use crate::executor::{Executor, State, Termination, load_state};
use crate::experiment::{Experiment, Src};
use crate::run::{Resume, RunOptions, Summary};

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

    /// The `animat bench` workloads of this system.
    fn workloads() -> Vec<Workload> {
        Vec::new()
    }

    /// How the system runs as an island model (`[islands]`), if it can: a system whose evolver
    /// exchanges individuals ([`Migrate`](crate::islands::Migrate)) sets
    /// `Some(crate::islands::run_system::<Self>)`. `None` (the default) refuses `[islands]`.
    const ISLANDS: Option<IslandsFn<Self::Config>> = None;
}

/// How a system runs as islands ([`System::ISLANDS`]): from its configuration, the experiment,
/// the run folder and where to resume from, as [`Chosen::run`].
pub type IslandsFn<C> = fn(&C, &Experiment, &Path, Option<Resume>, &RunOptions) -> Result<Summary>;

/// One `animat bench` workload: its name and how to measure it `runs` times.
#[derive(Clone, Copy, Debug)]
pub struct Workload {
    /// The name `--only` selects.
    pub name: &'static str,
    /// Measures the workload: the median of `runs` timed runs after a warm-up.
    pub measure: fn(runs: usize) -> Result<Measurement>,
    /// Whether it uses the worker threads (else it is timed on one).
    pub parallel: bool,
}

/// A run folder as a system's pictures see it.
pub struct RunFolder<'a, S: System> {
    /// The folder.
    pub dir: &'a Path,
    /// The evolver, built from the run's experiment.
    pub evolver: &'a S::Evolver,
}

impl<S: System> RunFolder<'_, S> {
    /// The newest good checkpoint's path and state.
    pub fn state(&self) -> Result<(PathBuf, State<S::Evolver>)> {
        let (path, _, _) = crate::checkpoint::newest_good(&self.dir.join("checkpoints"))?;
        let state = load_state(&path, S::KIND)?;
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

/// A system's configuration with its type erased: what an [`Experiment`] holds.
pub trait Chosen: Send + Sync + fmt::Debug {
    /// The system's kind.
    fn kind(&self) -> &'static str;
    /// The configuration as TOML tables (the system's part of the experiment file).
    fn tables(&self) -> toml::Table;
    /// The files the experiment reads.
    fn files(&self) -> Vec<PathBuf>;
    /// Checks the configuration.
    fn check(&self, src: &Src<'_>) -> Result<()>;
    /// Whether larger or smaller scores are better (the built evolver's objective).
    fn objective(&self) -> Result<Objective>;
    /// Runs the experiment in a run folder.
    fn run(
        &self,
        exp: &Experiment,
        dir: &Path,
        from: Option<Resume>,
        opts: &RunOptions,
    ) -> Result<Summary>;
    /// Draws the system's pictures of the run folder `dir`.
    fn pictures(&self, dir: &Path) -> Result<Vec<PathBuf>>;
    /// Reads the checkpoint at `path` whole, as a resume would (checksum, kind, state layout and
    /// payload): an error if a resume could not continue from it.
    fn probe(&self, path: &Path) -> Result<String>;
    /// Runs `generations` generations from `seed` without I/O: (seconds, best score).
    fn time(&self, seed: u64, generations: u64) -> Result<(f64, f64)>;
    /// A copy.
    fn clone_box(&self) -> Box<dyn Chosen>;
    /// Whether `other` is the same system with an equal configuration.
    fn same(&self, other: &dyn Chosen) -> bool;
    /// For downcasting to [`Configured`].
    fn as_any(&self) -> &dyn Any;
    /// For downcasting to [`Configured`].
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

impl Clone for Box<dyn Chosen> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

impl PartialEq for dyn Chosen {
    fn eq(&self, other: &Self) -> bool {
        self.same(other)
    }
}

/// A system's configuration: the [`Chosen`] of system `S`.
pub struct Configured<S: System> {
    /// The configuration.
    pub config: S::Config,
}

impl<S: System> fmt::Debug for Configured<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Configured")
            .field("kind", &S::KIND)
            .field("config", &self.config)
            .finish()
    }
}

impl<S: System> Chosen for Configured<S> {
    fn kind(&self) -> &'static str {
        S::KIND
    }
    fn tables(&self) -> toml::Table {
        toml::Table::try_from(&self.config).expect("a configuration serializes to TOML tables")
    }
    fn files(&self) -> Vec<PathBuf> {
        S::files(&self.config)
    }
    fn check(&self, src: &Src<'_>) -> Result<()> {
        S::check(&self.config, src)
    }
    fn objective(&self) -> Result<Objective> {
        Ok(S::build(&self.config)?.objective())
    }
    fn run(
        &self,
        exp: &Experiment,
        dir: &Path,
        from: Option<Resume>,
        opts: &RunOptions,
    ) -> Result<Summary> {
        if exp.islands.is_some() {
            let islands = islands_of::<S>().map_err(|why| {
                crate::Error::Other(format!("{}: {why}", dir.join("experiment.toml").display()))
            })?;
            return islands(&self.config, exp, dir, from, opts);
        }
        crate::run::drive(S::build(&self.config)?, exp, dir, from, opts)
    }
    fn pictures(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        let evolver = S::build(&self.config)?;
        S::pictures(
            &self.config,
            &RunFolder::<S> {
                dir,
                evolver: &evolver,
            },
        )
    }
    fn time(&self, seed: u64, generations: u64) -> Result<(f64, f64)> {
        time_run(S::build(&self.config)?, seed, generations)
    }
    fn probe(&self, path: &Path) -> Result<String> {
        Ok(load_state::<S::Evolver>(path, S::KIND)?.digest())
    }
    fn clone_box(&self) -> Box<dyn Chosen> {
        Box::new(Configured::<S> {
            config: self.config.clone(),
        })
    }
    fn same(&self, other: &dyn Chosen) -> bool {
        other
            .as_any()
            .downcast_ref::<Configured<S>>()
            .is_some_and(|o| o.config == self.config)
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// Runs `evolver` for `generations` from `seed` without observers or checkpoints: (seconds, best).
pub fn time_run<E: Evolver>(evolver: E, seed: u64, generations: u64) -> Result<(f64, f64)> {
    let t0 = std::time::Instant::now();
    let mut exec = Executor::new(evolver).terminate(Termination {
        generations: Some(generations),
        target: None,
    });
    let state = exec.run(exec.init(seed, "")?)?;
    Ok((t0.elapsed().as_secs_f64(), state.best_score()))
}

/// Reads a system's part of an experiment text.
type ParseFn = fn(&str, &Src<'_>, Option<&Path>) -> Result<Box<dyn Chosen>>;

/// A system in the registry.
#[derive(Clone, Copy)]
pub struct Entry {
    /// Its kind (`[problem] type`).
    pub kind: &'static str,
    /// One line on what it does.
    pub about: &'static str,
    /// Its `animat bench` workloads.
    pub workloads: fn() -> Vec<Workload>,
    /// The names of its top-level tables.
    pub tables: fn() -> &'static [&'static str],
    /// Whether it runs as islands ([`System::ISLANDS`] is set).
    pub islands: bool,
    parse: ParseFn,
}

impl fmt::Debug for Entry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Entry").field("kind", &self.kind).finish()
    }
}

impl Entry {
    /// Reads the system's part of the experiment `text` (paths resolved against `base` when
    /// given) and checks it.
    pub fn parse(&self, text: &str, src: &Src<'_>, base: Option<&Path>) -> Result<Box<dyn Chosen>> {
        (self.parse)(text, src, base)
    }
}

/// The registry entry of system `S`.
pub const fn entry<S: System>() -> Entry {
    Entry {
        kind: S::KIND,
        about: S::ABOUT,
        workloads: S::workloads,
        tables: field_names::<S::Config>,
        islands: S::ISLANDS.is_some(),
        parse: parse_config::<S>,
    }
}

/// The systems the command line knows.
pub static SYSTEMS: &[Entry] = &[
    entry::<benchmarks::OneMaxGa>(),
    entry::<benchmarks::RastriginGa>(),
    entry::<pittsburgh::MazePittsburgh>(),
    entry::<michigan::MazeMichigan>(),
    entry::<obstacle::ObstacleFql>(),
    entry::<hinton_nowlan::HintonNowlanSystem>(),
    entry::<obstacle_ga::EvolvedObstacleFql>(),
    entry::<tsk::TskIdentify>(),
    entry::<hip::HipDfql>(),
    entry::<hip::HipFql>(),
    entry::<walker::WalkerPgrl>(),
    entry::<hip_ga::HipGaDfql>(),
    entry::<walker_ga::WalkerGa>(),
];

/// The registry entry of `kind`.
pub fn find(kind: &str) -> Option<&'static Entry> {
    SYSTEMS.iter().find(|e| e.kind == kind)
}

/// Reads, resolves and checks the configuration of system `S` from the experiment `text`.
pub fn parse_config<S: System>(
    text: &str,
    src: &Src<'_>,
    base: Option<&Path>,
) -> Result<Box<dyn Chosen>> {
    let config = read_config::<S>(text, src, base)?;
    Ok(Box::new(Configured::<S> { config }))
}

/// How system `S` runs as islands, or why it cannot (naming the systems that can): the one
/// check that a system runs as islands, for experiment files and for experiments made in code.
fn islands_of<S: System>() -> std::result::Result<IslandsFn<S::Config>, String> {
    S::ISLANDS.ok_or_else(|| {
        let can: Vec<&str> = SYSTEMS
            .iter()
            .filter(|e| e.islands)
            .map(|e| e.kind)
            .collect();
        format!(
            "`{}` cannot run as islands (the systems that can: {})",
            S::KIND,
            can.join(", ")
        )
    })
}

/// Reads system `S`'s configuration: refuses top-level keys that are neither the common header's
/// nor the system's, and `[islands]` if `S` cannot run as islands, then reads the tables,
/// resolves their paths and checks them.
pub(crate) fn read_config<S: System>(
    text: &str,
    src: &Src<'_>,
    base: Option<&Path>,
) -> Result<S::Config> {
    let tables = field_names::<S::Config>();
    let top: toml::Table = toml::from_str(text).map_err(|e| src.toml(e))?;
    for key in top.keys() {
        if !crate::experiment::COMMON.contains(&key.as_str()) && !tables.contains(&key.as_str()) {
            let line = crate::experiment::locate_key(text, key)
                .map_or(String::new(), |l| format!(" (line {l})"));
            let mut known: Vec<&str> = crate::experiment::COMMON.to_vec();
            known.extend(tables.iter().copied());
            return Err(src.msg(format!(
                "`{key}`{line} is not part of a `{}` experiment (its fields and tables: {})",
                S::KIND,
                known.join(", ")
            )));
        }
    }
    if top.contains_key("islands") {
        islands_of::<S>().map_err(|why| {
            let line = crate::experiment::locate_key(text, "islands")
                .map_or(String::new(), |l| format!(" (line {l})"));
            src.msg(format!("`[islands]`{line}: {why}"))
        })?;
    }
    let mut config: S::Config = toml::from_str(text).map_err(|e| src.toml(e))?;
    // Values first (so an error in the experiment file is reported against it), then the files
    // it names.
    S::check(&config, src)?;
    if let Some(base) = base {
        S::resolve(&mut config, base, src)?;
    }
    Ok(config)
}

/// The field names of a struct that derives `Deserialize`, as serde's derive declares them.
pub fn field_names<T: DeserializeOwned>() -> &'static [&'static str] {
    use serde::de::{self, Visitor};
    struct Probe<'a>(&'a mut &'static [&'static str]);
    impl<'de> de::Deserializer<'de> for Probe<'_> {
        type Error = de::value::Error;
        fn deserialize_any<V: Visitor<'de>>(
            self,
            _: V,
        ) -> std::result::Result<V::Value, Self::Error> {
            Err(de::Error::custom("not a struct"))
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _name: &'static str,
            fields: &'static [&'static str],
            _visitor: V,
        ) -> std::result::Result<V::Value, Self::Error> {
            *self.0 = fields;
            Err(de::Error::custom("field names probed"))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
            option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
            ignored_any
        }
    }
    let mut fields: &'static [&'static str] = &[];
    let _ = T::deserialize(Probe(&mut fields));
    fields
}
