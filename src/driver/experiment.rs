//! Experiment files (TOML) as the command line runs them.
//!
//! ```toml
//! name = "onemax-100"
//! seed = 1
//! generations = 200          # total generations of the run
//! # target = 100.0           # stop early when the best score reaches this
//! # threads = 0              # 0 = all cores
//!
//! [problem]
//! type = "onemax"            # chooses the system (see `animat::driver::Registry`)
//! bits = 100
//!
//! [ga]                       # the system's own tables
//! population = 100
//! elitism = 1
//! crossover_rate = 0.9
//! mutation_rate = 1.0
//! selection = { type = "tournament", size = 3 }
//! crossover = { type = "one-point" }
//! mutation = { type = "bit-flip", rate = 0.01 }
//!
//! [checkpoint]
//! max_overhead = 0.015       # checkpoints take at most 5 % of the run (the default)
//! keep = 3
//! ```
//!
//! The common header (name, seed, generations, target, threads, `[checkpoint]`) is read here;
//! `[problem] type` chooses the [`System`], which reads the rest. Unknown
//! fields, wrong types and out-of-range values are refused with a message that names the file,
//! the field, its line and the value.

use std::path::Path;

use serde::Deserialize;

use super::islands::IslandSpec;
use super::registry::{Chosen, Configured, Registry};
use crate::checkpoint::CheckpointPolicy;
use crate::config::Src;
use crate::limits::Budget;
use crate::system::System;
use crate::{Error, Result};

/// The top-level keys of the common header; every other key belongs to the system.
pub(crate) const COMMON: &[&str] = &[
    "name",
    "seed",
    "generations",
    "target",
    "threads",
    "checkpoint",
    "islands",
    "budget",
];

/// A whole experiment: the common header and the chosen system's configuration.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// A name for the run (used for the default output folder).
    pub name: String,
    /// The seed of the master generator.
    pub seed: u64,
    /// Total generations to run (the command line's `--generations` overrides it).
    pub generations: Option<u64>,
    /// Stop when the best score reaches this value.
    pub target: Option<f64>,
    /// Worker threads (0 = all cores). Results do not depend on it.
    pub threads: usize,
    /// Checkpoint policy.
    pub checkpoint: CheckpointPolicy,
    /// The island model (`[islands]`): `None` runs one population.
    pub islands: Option<IslandSpec>,
    /// The work and memory one generation may take (`[budget]`), checked before a run starts.
    pub budget: Budget,
    /// The system and its configuration (`[problem] type` and the system's tables).
    pub system: Box<dyn Chosen>,
}

impl PartialEq for Experiment {
    fn eq(&self, o: &Self) -> bool {
        self.name == o.name
            && self.seed == o.seed
            && self.generations == o.generations
            && self.target == o.target
            && self.threads == o.threads
            && self.checkpoint == o.checkpoint
            && self.islands == o.islands
            && self.budget == o.budget
            && self.system.same(o.system.as_ref())
    }
}

/// The common header as read from the file; other keys are the system's.
#[derive(Deserialize)]
struct Header {
    name: String,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    generations: Option<u64>,
    #[serde(default)]
    target: Option<f64>,
    #[serde(default)]
    threads: usize,
    #[serde(default)]
    checkpoint: CheckpointPolicy,
    #[serde(default)]
    islands: Option<IslandSpec>,
    #[serde(default)]
    budget: Budget,
    problem: HeaderProblem,
}

/// `[problem] type`; the table's other keys are the system's.
#[derive(Deserialize)]
struct HeaderProblem {
    #[serde(rename = "type")]
    kind: String,
}

impl Experiment {
    /// Parses experiment text of a built-in system (`file` names it in messages) and checks it.
    /// Relative paths in it are left as they are (relative to the working folder);
    /// [`Experiment::load`] resolves them. [`Registry::parse`] reads the systems of a registry.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        Self::parse_in(text, file, None)
    }

    /// Parses experiment text of a built-in system whose relative paths are relative to the
    /// folder `base` (made absolute here), and checks it.
    pub fn parse_in(text: &str, file: &str, base: Option<&Path>) -> Result<Self> {
        Self::parse_with(&Registry::builtin(), text, file, base)
    }

    /// Parses experiment text of a system of `registry` (see [`Registry::parse`]).
    pub(crate) fn parse_with(
        registry: &Registry,
        text: &str,
        file: &str,
        base: Option<&Path>,
    ) -> Result<Self> {
        let src = Src::new(text, file);
        let header = Self::header(text, &src)?;
        let Some(entry) = registry.choose(&header.problem.kind, text, &src)? else {
            let kinds: Vec<String> = registry
                .entries()
                .iter()
                .map(|e| format!("`{}` ({})", e.kind, e.about))
                .collect();
            let hint = match header.problem.kind.as_str() {
                "maze" => {
                    " (the maze's systems are now chosen by name: `maze-pittsburgh` or `maze-michigan`)"
                }
                "obstacle-course" => " (now `obstacle-fql`)",
                _ => "",
            };
            return Err(src.field(
                "problem",
                "type",
                format!("\"{}\"", header.problem.kind),
                &format!(
                    "unknown problem type{hint}; the systems are: {}",
                    kinds.join(", ")
                ),
            ));
        };
        // The system refuses `[islands]` if it cannot run as islands.
        let system = entry.parse(registry, text, &src, base)?;
        header.budget.check(&src)?;
        if base.is_some() {
            // With its files found, a generation's cost can be estimated now, before any run.
            header.budget.admit(&system.cost()?, file)?;
        }
        Ok(Self::assemble(header, system))
    }

    fn header(text: &str, src: &Src<'_>) -> Result<Header> {
        let h: Header = toml::from_str(text).map_err(|e| src.toml(e))?;
        let c = &h.checkpoint;
        src.count("checkpoint", "keep", c.keep as u64, 1, crate::limits::KEEP)?;
        src.count(
            "checkpoint",
            "every_generations",
            c.every_generations,
            0,
            crate::limits::GENERATIONS,
        )?;
        if let Some(g) = h.generations {
            src.count("", "generations", g, 0, crate::limits::GENERATIONS)?;
        }
        if let Some(s) = c.every_seconds
            && !(s.is_finite() && s > 0.0)
        {
            return Err(src.field("checkpoint", "every_seconds", s, "a number of seconds > 0"));
        }
        if !(0.0..1.0).contains(&c.max_overhead) {
            return Err(src.field(
                "checkpoint",
                "max_overhead",
                c.max_overhead,
                "a fraction in [0, 1)",
            ));
        }
        if h.threads > crate::limits::THREADS {
            return Err(src.field(
                "",
                "threads",
                h.threads,
                &format!("at most {} (0 = all cores)", crate::limits::THREADS),
            ));
        }
        if let Some(t) = h.target
            && !t.is_finite()
        {
            return Err(src.field("", "target", t, "a finite number"));
        }
        if let Some(i) = &h.islands {
            i.check(src)?;
        }
        Ok(h)
    }

    fn assemble(h: Header, system: Box<dyn Chosen>) -> Self {
        Self {
            name: h.name,
            seed: h.seed,
            generations: h.generations,
            target: h.target,
            threads: h.threads,
            checkpoint: h.checkpoint,
            islands: h.islands,
            budget: h.budget,
            system,
        }
    }

    /// Reads and checks an experiment file of a built-in system. Relative paths inside it (a
    /// layout, a prior rule base) are relative to the file's folder; they are made absolute
    /// here, so the copy of the experiment in a run folder still finds them. An `[islands]` count
    /// this process cannot run (more islands than the threads transport holds, or other than the
    /// ranks mpirun started) is refused naming the file, field, line and value.
    /// [`Registry::load`] reads the systems of a registry.
    pub fn load(path: &Path) -> Result<Self> {
        Self::load_with(&Registry::builtin(), path)
    }

    /// Reads and checks an experiment file of a system of `registry` to run it: an `[islands]`
    /// count the process cannot run (more islands than the threads transport holds, or other
    /// than the ranks mpirun started) is refused here, naming the file, `islands.count`, its line
    /// and value.
    pub(crate) fn load_with(registry: &Registry, path: &Path) -> Result<Self> {
        let (exp, text) = Self::read_text(registry, path)?;
        if let Some(spec) = &exp.islands {
            spec.check_room(&Src::new(&text, &path.display().to_string()))?;
        }
        Ok(exp)
    }

    /// Reads and checks an experiment file of a system of `registry` to look at a run of it
    /// (`inspect`, `plot`): whether this process could run its islands is not asked.
    pub(crate) fn read_with(registry: &Registry, path: &Path) -> Result<Self> {
        Ok(Self::read_text(registry, path)?.0)
    }

    /// The experiment file at `path`, read and checked, and its text.
    fn read_text(registry: &Registry, path: &Path) -> Result<(Self, String)> {
        let text = crate::config::read(path)?;
        let base = path.parent().unwrap_or(Path::new("."));
        let base = if base.as_os_str().is_empty() {
            Path::new(".")
        } else {
            base
        };
        let exp = Self::parse_with(registry, &text, &path.display().to_string(), Some(base))?;
        Ok((exp, text))
    }

    /// The system's kind (`[problem] type`), also written into checkpoint headers.
    pub fn kind(&self) -> &'static str {
        self.system.kind()
    }

    /// The configuration of system `S`, if that is the system chosen.
    pub fn config<S: System>(&self) -> Option<&S::Config> {
        self.system
            .as_any()
            .downcast_ref::<Configured<S>>()
            .map(|c| &c.config)
    }

    /// The configuration of system `S` to change, if that is the system chosen.
    pub fn config_mut<S: System>(&mut self) -> Option<&mut S::Config> {
        self.system
            .as_any_mut()
            .downcast_mut::<Configured<S>>()
            .map(|c| &mut c.config)
    }

    /// Builds the evolver of system `S` (checking the configuration again, since it may have
    /// been changed in code); an error if another system is chosen.
    pub fn build<S: System>(&self) -> Result<S::Evolver> {
        let config = self.config::<S>().ok_or_else(|| {
            Error::Other(format!(
                "experiment `{}` is a `{}` experiment, not `{}`",
                self.name,
                self.kind(),
                S::KIND
            ))
        })?;
        S::build(config)
    }

    fn header_table(&self, run_control: bool) -> toml::Table {
        let mut t = toml::Table::new();
        t.insert("name".into(), self.name.clone().into());
        // TOML integers are i64: `driver::start` refuses larger seeds; here they saturate.
        t.insert(
            "seed".into(),
            toml::Value::Integer(i64::try_from(self.seed).unwrap_or(i64::MAX)),
        );
        // The islands decide the result: part of the model.
        if let Some(i) = &self.islands {
            t.insert(
                "islands".into(),
                toml::Table::try_from(i).expect("islands serialize").into(),
            );
        }
        if run_control {
            if let Some(g) = self.generations {
                t.insert("generations".into(), toml::Value::Integer(g as i64));
            }
            if let Some(x) = self.target {
                t.insert("target".into(), x.into());
            }
            t.insert("threads".into(), toml::Value::Integer(self.threads as i64));
            t.insert(
                "checkpoint".into(),
                toml::Table::try_from(&self.checkpoint)
                    .expect("checkpoint policy serializes")
                    .into(),
            );
            if self.budget != Budget::default() {
                t.insert(
                    "budget".into(),
                    toml::Table::try_from(self.budget)
                        .expect("budget serializes")
                        .into(),
                );
            }
        }
        t
    }

    /// The experiment as TOML, read back by [`Experiment::parse`] to an equal experiment.
    pub fn to_toml(&self) -> String {
        let mut t = self.header_table(true);
        t.extend(self.system.tables());
        toml::to_string(&t).expect("experiment serializes")
    }

    /// The part of the experiment that decides the result, as the TOML stored in every
    /// checkpoint and compared on resume: the name, the seed, the system's whole configuration
    /// (serialized by the code that reads it) and, in `[files]`, the BLAKE3 hash of the contents
    /// of every file the experiment reads. Run control (generations, target, threads,
    /// checkpoints) is left out, so that a run to N and a run to k resumed to N have the same
    /// state.
    pub fn model_toml(&self) -> Result<String> {
        let mut t = self.header_table(false);
        t.extend(self.system.tables());
        let mut files = toml::Table::new();
        for f in self.system.files() {
            files.insert(f.display().to_string(), hash_file(&f)?.into());
        }
        if !files.is_empty() {
            t.insert("files".into(), files.into());
        }
        Ok(toml::to_string(&t).expect("model serializes"))
    }

    /// Why `stored` (the model of a checkpoint) differs from this experiment's model, naming an
    /// edited file when that is the reason; `None` when they are equal.
    pub(crate) fn model_difference(&self, stored: &str) -> Result<Option<String>> {
        let now = self.model_toml()?;
        if now == stored {
            return Ok(None);
        }
        let files = |text: &str| -> Vec<(String, String)> {
            let t: toml::Table = toml::from_str(text).unwrap_or_default();
            t.get("files")
                .and_then(|f| f.as_table())
                .map(|f| {
                    f.iter()
                        .map(|(k, v)| (k.clone(), v.as_str().unwrap_or("").to_string()))
                        .collect()
                })
                .unwrap_or_default()
        };
        let (then, current) = (files(stored), files(&now));
        for (path, hash) in &then {
            match current.iter().find(|(p, _)| p == path) {
                Some((_, h)) if h != hash => {
                    return Ok(Some(format!(
                        "{path} was edited after the run started (its contents hash to {}…, the run \
                         was made with {}…); restore it or start a new run",
                        &h[..12.min(h.len())],
                        &hash[..12.min(hash.len())]
                    )));
                }
                _ => {}
            }
        }
        Ok(Some(
            "the experiment differs from the one the run was made with".into(),
        ))
    }
}

/// The hex BLAKE3 hash of a file's contents.
fn hash_file(path: &Path) -> Result<String> {
    let bytes = animat_arenas::files::read_bytes(path).map_err(|e| Error::io(path, e))?;
    Ok(blake3::hash(&bytes).to_hex().to_string())
}
