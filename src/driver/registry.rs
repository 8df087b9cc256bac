//! The registry of systems: which `[problem] type` names which [`System`], as a value that every
//! driver entry point that reads an experiment takes.
//!
//! [`Registry::builtin`] holds the systems animat ships; [`Registry::with`] adds a system of the
//! library user's own, which then gets everything a built-in one gets: experiment files,
//! run folders, resume, inspect, pictures, many seeds, compare and bench.
//!
//! One kind may have several systems, told apart by their tables ([`Registry::with_variant`]):
//! `maze-pittsburgh` is the GA with `[ga]` and NSGA-II with `[nsga2]`, two systems with their
//! own evolvers, states and pictures under one `[problem] type`.
//!
//! ```
//! use animat::driver::Registry;
//! let registry = Registry::builtin();
//! assert!(registry.find("onemax").is_some());
//! assert!(registry.find("no-such-system").is_none());
//! ```

use std::any::Any;
use std::fmt;
use std::path::{Path, PathBuf};

use animat_genomes::Objective;
use serde::de::DeserializeOwned;

use super::experiment::Experiment;
use super::run::{Resume, RunOptions, Summary};
use crate::config::Src;
use crate::evolve::Evolver;
use crate::executor::{Executor, Termination, load_state};
use crate::limits::Cost;
use crate::system::{self, BenchCase, RunFolder, System};
use crate::{Error, Result};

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
    /// The estimated work and memory of one generation ([`System::cost`]).
    fn cost(&self) -> Result<Cost>;
    /// Draws the system's pictures of the run folder `dir`.
    fn pictures(&self, dir: &Path) -> Result<Vec<PathBuf>>;
    /// Reads the checkpoint at `path` whole, as a resume would (checksum, kind, state layout and
    /// payload): an error if a resume could not continue from it.
    fn probe(&self, path: &Path) -> Result<String>;
    /// Builds the evolver and returns a run of `generations` generations from `seed` without
    /// I/O (the initial population included), which returns the best score.
    fn runner(&self, seed: u64, generations: u64) -> Result<Runner>;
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
            let migration = S::migration().ok_or_else(|| {
                Error::Other(format!(
                    "{}: {}",
                    dir.join("experiment.toml").display(),
                    cannot_run_as_islands(S::KIND, None)
                ))
            })?;
            if let Some(why) = S::islands_refused(&self.config) {
                return Err(Error::Other(format!(
                    "{}: {why}",
                    dir.join("experiment.toml").display()
                )));
            }
            return super::islands::drive(
                migration.attach(S::build(&self.config)?),
                exp,
                dir,
                from,
                opts,
            );
        }
        super::run::drive(S::build(&self.config)?, exp, dir, from, opts)
    }
    fn cost(&self) -> Result<Cost> {
        S::cost(&self.config)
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
    fn runner(&self, seed: u64, generations: u64) -> Result<Runner> {
        let evolver = S::build(&self.config)?;
        Ok(Box::new(move || run_bare(evolver, seed, generations)))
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

/// A run built and ready ([`Chosen::runner`]): runs and returns the best score and the
/// generations it made.
pub(crate) type Runner = Box<dyn FnOnce() -> Result<(f64, u64)> + Send>;

/// Runs `evolver` for `generations` from `seed` without observers or checkpoints: the best score
/// and the generations made (fewer when the evolver converged first).
pub(crate) fn run_bare<E: Evolver>(evolver: E, seed: u64, generations: u64) -> Result<(f64, u64)> {
    let mut exec = Executor::new(evolver).terminate(Termination {
        generations: Some(generations),
        target: None,
    });
    let state = exec.run(exec.init(seed, "")?)?;
    Ok((state.best_score(), state.generation))
}

/// Reads a system's part of an experiment text.
type ParseFn = fn(&Registry, &str, &Src<'_>, Option<&Path>) -> Result<Box<dyn Chosen>>;

/// A system in the registry.
#[derive(Clone, Copy)]
pub struct Entry {
    /// Its kind (`[problem] type`).
    pub kind: &'static str,
    /// One line on what it does.
    pub about: &'static str,
    /// Its `animat bench` cases.
    pub bench: fn() -> Vec<BenchCase>,
    /// Whether it runs as islands ([`System::migration`] is set).
    pub islands: bool,
    /// The tables of its experiment file (the fields of [`System::Config`]): among the systems
    /// of one kind, those only it has choose it.
    pub tables: &'static [&'static str],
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
    pub fn parse(
        &self,
        registry: &Registry,
        text: &str,
        src: &Src<'_>,
        base: Option<&Path>,
    ) -> Result<Box<dyn Chosen>> {
        (self.parse)(registry, text, src, base)
    }
}

/// The registry entry of system `S`.
pub(crate) fn entry<S: System>() -> Entry {
    Entry {
        kind: S::KIND,
        about: S::ABOUT,
        bench: S::bench,
        islands: S::migration().is_some(),
        tables: field_names::<S::Config>(),
        parse: parse_config::<S>,
    }
}

/// The systems an experiment can choose from, by `[problem] type`.
#[derive(Clone, Debug)]
pub struct Registry {
    entries: Vec<Entry>,
}

impl Default for Registry {
    fn default() -> Self {
        Self::builtin()
    }
}

impl Registry {
    /// No system at all (add them with [`Registry::with`]).
    pub fn empty() -> Self {
        Self {
            entries: Vec::new(),
        }
    }

    /// The systems animat ships, the ones the command line knows.
    pub fn builtin() -> Self {
        use system::*;
        Self::empty()
            .with::<benchmarks::OneMaxGa>()
            .with::<real::RastriginSystem>()
            .with::<real::SphereSystem>()
            .with::<real::RosenbrockSystem>()
            .with::<pittsburgh::MazePittsburgh>()
            .with_variant::<pittsburgh::MazePittsburghNsga2>()
            .with::<michigan::MazeMichigan>()
            .with::<obstacle::ObstacleFql>()
            .with::<hinton_nowlan::HintonNowlanSystem>()
            .with::<obstacle_ga::EvolvedObstacleFql>()
            .with::<tsk::TskIdentify>()
            .with::<hip::HipDfql>()
            .with::<hip::HipFql>()
            .with::<walker::WalkerPgrl>()
            .with::<hip_ga::HipGaDfql>()
            .with::<walker_ga::WalkerGa>()
            .with::<moo::Zdt1Nsga2>()
            .with::<moo::Zdt2Nsga2>()
            .with::<moo::Zdt3Nsga2>()
            .with::<moo::Dtlz2Nsga2>()
            .with::<fis_tune::FisTune>()
    }

    /// This registry and system `S`, which replaces every system of the same kind.
    pub fn with<S: System>(mut self) -> Self {
        self.entries.retain(|e| e.kind != S::KIND);
        self.entries.push(entry::<S>());
        self
    }

    /// This registry and system `S` beside the systems of its kind: an experiment of the kind
    /// is read by the one system whose own tables (those no other system of the kind has) it
    /// has, so each must have one at least (an evolver's table, say). `S` replaces a system of
    /// the kind with the same tables.
    ///
    /// ```
    /// use animat::driver::Registry;
    /// use animat::system::pittsburgh::{MazePittsburgh, MazePittsburghNsga2};
    /// let registry = Registry::empty()
    ///     .with::<MazePittsburgh>()
    ///     .with_variant::<MazePittsburghNsga2>();
    /// assert_eq!(registry.variants("maze-pittsburgh").count(), 2);
    /// ```
    pub fn with_variant<S: System>(mut self) -> Self {
        let new = entry::<S>();
        self.entries
            .retain(|e| !(e.kind == new.kind && e.tables == new.tables));
        self.entries.push(new);
        self
    }

    /// The first entry of `kind`.
    pub fn find(&self, kind: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.kind == kind)
    }

    /// Every entry of `kind` (one, unless [`Registry::with_variant`] added more).
    pub fn variants<'a>(&'a self, kind: &'a str) -> impl Iterator<Item = &'a Entry> + 'a {
        self.entries.iter().filter(move |e| e.kind == kind)
    }

    /// The system of `kind` that the experiment `text` chooses: the only one of its kind, or
    /// the one whose own tables the text has. None when the registry has no system of `kind`.
    pub(crate) fn choose<'a>(
        &'a self,
        kind: &'a str,
        text: &str,
        src: &Src<'_>,
    ) -> Result<Option<&'a Entry>> {
        let variants: Vec<&Entry> = self.variants(kind).collect();
        if variants.len() <= 1 {
            return Ok(variants.first().copied());
        }
        let top: toml::Table = toml::from_str(text).map_err(|e| src.toml(e))?;
        // Each system's own tables: those no other system of the kind has.
        let own = |v: &Entry| -> Vec<&'static str> {
            v.tables
                .iter()
                .copied()
                .filter(|t| variants.iter().filter(|w| w.tables.contains(t)).count() == 1)
                .collect()
        };
        let shown = |t: &str| {
            let line = animat_arenas::files::line_of_key(text, t)
                .map_or(String::new(), |l| format!(" (line {l})"));
            format!("[{t}]{line}")
        };
        let mut choices = Vec::new();
        let mut given = Vec::new();
        let mut chosen = Vec::new();
        for v in &variants {
            let mine = own(v);
            choices.extend(mine.iter().map(|t| format!("[{t}]")));
            let present: Vec<&str> = mine.into_iter().filter(|t| top.contains_key(*t)).collect();
            if !present.is_empty() {
                given.extend(present.iter().map(|t| shown(t)));
                chosen.push(*v);
            }
        }
        if let [one] = chosen[..] {
            return Ok(Some(one));
        }
        // A table no system of the kind has: the first system names it as not its own.
        let known = |k: &str| {
            super::experiment::COMMON.contains(&k) || variants.iter().any(|v| v.tables.contains(&k))
        };
        if chosen.is_empty() && top.keys().any(|k| !known(k)) {
            return Ok(Some(variants[0]));
        }
        let given = if given.is_empty() {
            "none".to_string()
        } else {
            given.join(" and ")
        };
        Err(src.msg(format!(
            "a `{kind}` experiment has exactly one of the tables {}; it has {given}",
            choices.join(", ")
        )))
    }

    /// Every entry, in the order they were added.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// Every bench case of every system.
    pub(crate) fn bench_cases(&self) -> Vec<BenchCase> {
        self.entries.iter().flat_map(|e| (e.bench)()).collect()
    }

    /// Parses experiment text (`file` names it in messages) and checks it; relative paths in it
    /// are relative to the folder `base` (made absolute here) or, without one, to the working
    /// folder.
    pub fn parse(&self, text: &str, file: &str, base: Option<&Path>) -> Result<Experiment> {
        Experiment::parse_with(self, text, file, base)
    }

    /// Reads and checks an experiment file to run it; relative paths inside it are relative to
    /// the file's folder (made absolute, so that the copy in a run folder still finds them). An
    /// `[islands]` count this process cannot run is refused naming the file, field, line and
    /// value.
    pub fn load(&self, path: &Path) -> Result<Experiment> {
        Experiment::load_with(self, path)
    }
}

/// Reads, resolves and checks the configuration of system `S` from the experiment `text`.
pub(crate) fn parse_config<S: System>(
    registry: &Registry,
    text: &str,
    src: &Src<'_>,
    base: Option<&Path>,
) -> Result<Box<dyn Chosen>> {
    let config = read_config::<S>(registry, text, src, base)?;
    Ok(Box::new(Configured::<S> { config }))
}

/// Why system `kind` cannot run as islands, naming those of `registry` that can.
fn cannot_run_as_islands(kind: &str, registry: Option<&Registry>) -> String {
    let can = registry.map_or(String::new(), |r| {
        let can: Vec<&str> = r
            .entries
            .iter()
            .filter(|e| e.islands)
            .map(|e| e.kind)
            .collect();
        format!(" (the systems that can: {})", can.join(", "))
    });
    format!("`{kind}` cannot run as islands{can}")
}

/// Reads system `S`'s configuration: refuses top-level keys that are neither the common header's
/// nor the system's, and `[islands]` if `S` cannot run as islands, then reads the tables,
/// resolves their paths and checks them.
pub(crate) fn read_config<S: System>(
    registry: &Registry,
    text: &str,
    src: &Src<'_>,
    base: Option<&Path>,
) -> Result<S::Config> {
    let tables = field_names::<S::Config>();
    let top: toml::Table = toml::from_str(text).map_err(|e| src.toml(e))?;
    for key in top.keys() {
        if !super::experiment::COMMON.contains(&key.as_str()) && !tables.contains(&key.as_str()) {
            let line = animat_arenas::files::line_of_key(text, key)
                .map_or(String::new(), |l| format!(" (line {l})"));
            let mut known: Vec<&str> = super::experiment::COMMON.to_vec();
            known.extend(tables.iter().copied());
            // The tables of the kind's other systems too (`[nsga2]` beside `[ga]`, say).
            for t in registry.variants(S::KIND).flat_map(|e| e.tables.iter()) {
                if !known.contains(t) {
                    known.push(t);
                }
            }
            return Err(src.msg(format!(
                "`{key}`{line} is not part of a `{}` experiment (its fields and tables: {})",
                S::KIND,
                known.join(", ")
            )));
        }
    }
    // Every number of every table is finite (TOML writes `inf` and `nan`): refused by name here,
    // so that no system's check can miss one.
    if let Some((field, x)) = animat_arenas::files::non_finite(&top) {
        return Err(src.dotted(&field, x, "must be a finite number"));
    }
    let islands_at = || {
        animat_arenas::files::line_of_key(text, "islands")
            .map_or(String::new(), |l| format!(" (line {l})"))
    };
    if top.contains_key("islands") && S::migration().is_none() {
        return Err(src.msg(format!(
            "`[islands]`{}: {}",
            islands_at(),
            cannot_run_as_islands(S::KIND, Some(registry))
        )));
    }
    let mut config: S::Config = toml::from_str(text).map_err(|e| src.toml(e))?;
    if top.contains_key("islands")
        && let Some(why) = S::islands_refused(&config)
    {
        return Err(src.msg(format!("`[islands]`{}: {why}", islands_at())));
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::pittsburgh::{MazePittsburgh, MazePittsburghNsga2};

    #[test]
    fn a_kind_holds_its_variants_until_one_replaces_them_all() {
        let r = Registry::empty()
            .with::<MazePittsburgh>()
            .with_variant::<MazePittsburghNsga2>()
            .with_variant::<MazePittsburghNsga2>();
        assert_eq!(
            r.variants("maze-pittsburgh").count(),
            2,
            "same tables: replaced"
        );
        let r = r.with::<MazePittsburgh>();
        let left: Vec<_> = r.variants("maze-pittsburgh").collect();
        assert_eq!(left.len(), 1);
        assert!(left[0].tables.contains(&"ga"));
    }
}
