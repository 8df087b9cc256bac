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
//! type = "onemax"            # chooses the system (see `animat::system::SYSTEMS`)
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
//! `[problem] type` chooses the [`System`](crate::system::System), which reads the rest. Unknown
//! fields, wrong types and out-of-range values are refused with a message that names the file,
//! the field, its line and the value.

use std::path::Path;

use serde::Deserialize;

use crate::checkpoint::CheckpointPolicy;
use crate::islands::IslandSpec;
use crate::system::{Chosen, Configured, System};
use crate::{Error, Result};

/// The top-level keys of the common header; every other key belongs to the system.
pub const COMMON: &[&str] = &[
    "name",
    "seed",
    "generations",
    "target",
    "threads",
    "checkpoint",
    "islands",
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
    problem: HeaderProblem,
}

/// `[problem] type`; the table's other keys are the system's.
#[derive(Deserialize)]
struct HeaderProblem {
    #[serde(rename = "type")]
    kind: String,
}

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
        let full = full.canonicalize().map_err(|e| {
            self.msg(format!(
                "field `{table}.{key}`{} = \"{given}\": {e}",
                self.at(table, key)
            ))
        })?;
        Ok(full.display().to_string())
    }

    /// ` (line N)` for `key` in `table`, or nothing when it cannot be found.
    pub fn at(&self, table: &str, key: &str) -> String {
        locate(self.text, table, key).map_or(String::new(), |l| format!(" (line {l})"))
    }

    /// A message about the whole file.
    pub fn msg(&self, message: impl Into<String>) -> Error {
        Error::Experiment {
            file: self.file.to_string(),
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
        self.msg(format!(
            "field `{dotted}`{} = {value}: {expected}",
            self.at(table, key)
        ))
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

impl Experiment {
    /// Parses experiment text (`file` names it in messages) and checks it. Relative paths in it
    /// are left as they are (relative to the working folder); [`Experiment::load`] resolves them.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        Self::parse_in(text, file, None)
    }

    /// Parses experiment text whose relative paths are relative to the folder `base` (made
    /// absolute here), and checks it.
    pub fn parse_in(text: &str, file: &str, base: Option<&Path>) -> Result<Self> {
        let src = Src::new(text, file);
        let header = Self::header(text, &src)?;
        let Some(entry) = crate::system::find(&header.problem.kind) else {
            let kinds: Vec<String> = crate::system::SYSTEMS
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
        let system = entry.parse(text, &src, base)?;
        Ok(Self::assemble(header, system))
    }

    /// Parses experiment text for the system `S`, which need not be in the registry (a system of
    /// the library user's own); `[problem] type` must be `S::KIND`.
    pub fn parse_as<S: System>(text: &str, file: &str, base: Option<&Path>) -> Result<Self> {
        let src = Src::new(text, file);
        let header = Self::header(text, &src)?;
        if header.problem.kind != S::KIND {
            return Err(src.field(
                "problem",
                "type",
                format!("\"{}\"", header.problem.kind),
                &format!("this reader takes `{}`", S::KIND),
            ));
        }
        let system = crate::system::parse_config::<S>(text, &src, base)?;
        Ok(Self::assemble(header, system))
    }

    fn header(text: &str, src: &Src<'_>) -> Result<Header> {
        let h: Header = toml::from_str(text).map_err(|e| src.toml(e))?;
        let c = &h.checkpoint;
        if c.keep == 0 {
            return Err(src.field("checkpoint", "keep", 0, "at least 1"));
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
            system,
        }
    }

    /// Reads and checks an experiment file. Relative paths inside it (a layout, a prior rule
    /// base) are relative to the file's folder; they are made absolute here, so the copy of the
    /// experiment in a run folder still finds them.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let base = path.parent().unwrap_or(Path::new("."));
        let base = if base.as_os_str().is_empty() {
            Path::new(".")
        } else {
            base
        };
        Self::parse_in(&text, &path.display().to_string(), Some(base))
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
        // TOML integers are i64: `run::start` refuses larger seeds; here they saturate.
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
    pub fn model_difference(&self, stored: &str) -> Result<Option<String>> {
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
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    Ok(blake3::hash(&bytes).to_hex().to_string())
}
