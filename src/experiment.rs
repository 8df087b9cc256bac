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
//! type = "onemax"            # or "rastrigin" (with `dims`)
//! bits = 100
//!
//! [ga]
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
//! Unknown fields, wrong types and out-of-range values are refused with a message that names the
//! file, the field, its line and the value.

use std::path::Path;

use animat_arenas::{OneMax, Rastrigin};
use animat_genomes::{
    BitFlip, BitString, Bounds, Gaussian, OnePoint, RealVector, SbxBounded, TwoPoint, Uniform,
};
use animat_genomes::{Crossover as _, Mutation as _};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::checkpoint::CheckpointPolicy;
use crate::evolve::{Breeder, Ga, GaParams, Select};
use crate::fcs::FitnessWeights;
use crate::learn::{Fql, FqlParams, LearnerEvolver, course_inputs};
use crate::{Error, Result};
use animat_arenas::{CourseLayout, CourseRobot, ObstacleCourse};
use animat_genomes::{RuleCrossover, RuleMutation, RuleSetShape, RuleShape};

/// A whole experiment file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    /// A name for the run (used for the default output folder).
    pub name: String,
    /// The seed of the master generator.
    #[serde(default)]
    pub seed: u64,
    /// Total generations to run (the command line's `--generations` overrides it).
    #[serde(default)]
    pub generations: Option<u64>,
    /// Stop when the best score reaches this value.
    #[serde(default)]
    pub target: Option<f64>,
    /// Worker threads (0 = all cores). Results do not depend on it.
    #[serde(default)]
    pub threads: usize,
    /// Checkpoint policy.
    #[serde(default)]
    pub checkpoint: CheckpointPolicy,
    /// What is evolved and how it is scored.
    pub problem: Problem,
    /// The genetic algorithm.
    #[serde(default)]
    pub ga: Option<GaSpec>,
    /// Fuzzy Q-learning (for the obstacle course).
    #[serde(default)]
    pub fql: Option<FqlParams>,
    /// The obstacle course's box and obstacles (default: the paper's).
    #[serde(default)]
    pub course: Option<CourseLayout>,
    /// The obstacle course's robot (default: see [`CourseRobot`]).
    #[serde(default)]
    pub robot: Option<CourseRobot>,
    /// The maze of the classifier systems.
    #[serde(default)]
    pub maze: Option<MazeSpec>,
    /// The Michigan classifier system (for the maze; without it the maze runs Pittsburgh).
    #[serde(default)]
    pub michigan: Option<crate::fcs::MichiganParams>,
}

/// The problem an experiment solves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", try_from = "Raw")]
pub enum Problem {
    /// Maximise the ones of a bit string.
    Onemax {
        /// String length.
        bits: usize,
    },
    /// Minimise Rastrigin in `[-5.12, 5.12]^dims`.
    Rastrigin {
        /// Dimension.
        dims: usize,
    },
    /// Learn obstacle avoidance in the infrared obstacle course (`[fql]`, `[course]`, `[robot]`).
    ObstacleCourse,
    /// Evolve maze controllers with the Pittsburgh fuzzy classifier system (`[maze]`, `[ga]`).
    Maze,
}

/// Crossover, as written in an experiment file.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", try_from = "Raw")]
pub enum CrossoverSpec {
    /// One cut point.
    OnePoint,
    /// Two cut points.
    TwoPoint,
    /// Each gene swapped with probability `swap`.
    Uniform {
        /// Swap probability.
        swap: f64,
    },
    /// Rule sets: at rule boundaries, one cut point in each parent.
    Rules,
    /// Bounded simulated binary crossover (real genomes).
    Sbx {
        /// Distribution index.
        eta: f64,
        /// Per-gene crossing probability (0.5 in DEAP, the default).
        gene_rate: f64,
    },
}

/// Mutation, as written in an experiment file.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", try_from = "Raw")]
pub enum MutationSpec {
    /// Flip each bit with probability `rate` (default 1/L).
    BitFlip {
        /// Per-bit probability.
        rate: Option<f64>,
    },
    /// Rule sets: redraw each field with `field_rate`, insert a rule with `insert_rate`, delete
    /// one with `delete_rate`.
    Rules {
        /// Per-field redraw probability.
        field_rate: f64,
        /// Probability of inserting a rule.
        insert_rate: f64,
        /// Probability of deleting a rule.
        delete_rate: f64,
    },
    /// Add N(0, sigma^2) to each gene with probability `rate` (default 1/n), clipped to the box.
    Gaussian {
        /// Standard deviation.
        sigma: f64,
        /// Per-gene probability.
        rate: Option<f64>,
    },
}

/// The `[maze]` table: the layout, the rule sets and the fitness of the Pittsburgh system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MazeSpec {
    /// The layout file (relative to the experiment file).
    pub layout: String,
    /// Whether input fields may be "don't care".
    #[serde(default = "yes")]
    pub dont_care: bool,
    /// Smallest rule set.
    #[serde(default = "two")]
    pub min_rules: usize,
    /// Largest rule set.
    #[serde(default = "forty")]
    pub max_rules: usize,
    /// Rules of a random rule set.
    #[serde(default = "twelve")]
    pub initial_rules: usize,
    /// Rules below this strength do not act (straight ahead when none does).
    #[serde(default)]
    pub min_firing: f64,
    /// Pittsburgh: order each parent's rules by their credit in an episode before crossover, so
    /// strong rules stay together (Grefenstette). Off by default.
    #[serde(default)]
    pub gather_strong_rules: bool,
    /// The robot.
    #[serde(default)]
    pub robot: animat_arenas::SonarRobot,
    /// The fitness weights.
    #[serde(default)]
    pub weights: FitnessWeights,
}

fn yes() -> bool {
    true
}
fn two() -> usize {
    2
}
fn forty() -> usize {
    40
}
fn twelve() -> usize {
    12
}

impl MazeSpec {
    /// The rule-set shape.
    pub fn shape(&self) -> RuleSetShape {
        RuleSetShape {
            rule: RuleShape::maze(self.dont_care),
            min_rules: self.min_rules,
            max_rules: self.max_rules,
            initial_rules: self.initial_rules,
        }
    }
}

/// The fields of any tagged table of an experiment (`[problem]`, `crossover`, `mutation`), read
/// as a plain struct so that a wrong type is reported at its own field and line; serde would
/// buffer a tagged enum and lose both.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    #[serde(rename = "type")]
    kind: String,
    bits: Option<usize>,
    dims: Option<usize>,
    swap: Option<f64>,
    eta: Option<f64>,
    gene_rate: Option<f64>,
    rate: Option<f64>,
    sigma: Option<f64>,
    field_rate: Option<f64>,
    insert_rate: Option<f64>,
    delete_rate: Option<f64>,
}

impl Raw {
    /// Refuses any field that is set but not in `allowed`.
    fn only(&self, allowed: &[&str]) -> std::result::Result<(), String> {
        let set = [
            ("bits", self.bits.is_some()),
            ("dims", self.dims.is_some()),
            ("swap", self.swap.is_some()),
            ("eta", self.eta.is_some()),
            ("gene_rate", self.gene_rate.is_some()),
            ("rate", self.rate.is_some()),
            ("sigma", self.sigma.is_some()),
            ("field_rate", self.field_rate.is_some()),
            ("insert_rate", self.insert_rate.is_some()),
            ("delete_rate", self.delete_rate.is_some()),
        ];
        match set.iter().find(|(f, on)| *on && !allowed.contains(f)) {
            Some((f, _)) => Err(format!("type `{}` takes no field `{f}`", self.kind)),
            None => Ok(()),
        }
    }

    fn need<T>(&self, v: Option<T>, field: &str) -> std::result::Result<T, String> {
        v.ok_or_else(|| format!("type `{}` needs field `{field}`", self.kind))
    }
}

impl TryFrom<Raw> for Problem {
    type Error = String;
    fn try_from(r: Raw) -> std::result::Result<Self, String> {
        match r.kind.as_str() {
            "onemax" => {
                r.only(&["bits"])?;
                Ok(Problem::Onemax {
                    bits: r.need(r.bits, "bits")?,
                })
            }
            "rastrigin" => {
                r.only(&["dims"])?;
                Ok(Problem::Rastrigin {
                    dims: r.need(r.dims, "dims")?,
                })
            }
            "obstacle-course" => r.only(&[]).map(|_| Problem::ObstacleCourse),
            "maze" => r.only(&[]).map(|_| Problem::Maze),
            k => Err(format!(
                "unknown problem type `{k}` (onemax, rastrigin, obstacle-course, maze)"
            )),
        }
    }
}

impl TryFrom<Raw> for CrossoverSpec {
    type Error = String;
    fn try_from(r: Raw) -> std::result::Result<Self, String> {
        match r.kind.as_str() {
            "one-point" => r.only(&[]).map(|_| CrossoverSpec::OnePoint),
            "two-point" => r.only(&[]).map(|_| CrossoverSpec::TwoPoint),
            "rules" => r.only(&[]).map(|_| CrossoverSpec::Rules),
            "uniform" => {
                r.only(&["swap"])?;
                Ok(CrossoverSpec::Uniform {
                    swap: r.need(r.swap, "swap")?,
                })
            }
            "sbx" => {
                r.only(&["eta", "gene_rate"])?;
                Ok(CrossoverSpec::Sbx {
                    eta: r.need(r.eta, "eta")?,
                    gene_rate: r.gene_rate.unwrap_or(0.5),
                })
            }
            k => Err(format!(
                "unknown crossover type `{k}` (one-point, two-point, uniform, sbx)"
            )),
        }
    }
}

impl TryFrom<Raw> for MutationSpec {
    type Error = String;
    fn try_from(r: Raw) -> std::result::Result<Self, String> {
        match r.kind.as_str() {
            "bit-flip" => {
                r.only(&["rate"])?;
                Ok(MutationSpec::BitFlip { rate: r.rate })
            }
            "gaussian" => {
                r.only(&["sigma", "rate"])?;
                Ok(MutationSpec::Gaussian {
                    sigma: r.need(r.sigma, "sigma")?,
                    rate: r.rate,
                })
            }
            "rules" => {
                r.only(&["field_rate", "insert_rate", "delete_rate"])?;
                Ok(MutationSpec::Rules {
                    field_rate: r.need(r.field_rate, "field_rate")?,
                    insert_rate: r.need(r.insert_rate, "insert_rate")?,
                    delete_rate: r.need(r.delete_rate, "delete_rate")?,
                })
            }
            k => Err(format!(
                "unknown mutation type `{k}` (bit-flip, gaussian, rules)"
            )),
        }
    }
}

/// The `[ga]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaSpec {
    /// Population size.
    pub population: usize,
    /// Elite count.
    #[serde(default = "crate::evolve::ga::one")]
    pub elitism: usize,
    /// Pair crossover probability.
    #[serde(default = "crate::evolve::ga::cx_rate")]
    pub crossover_rate: f64,
    /// Offspring mutation probability.
    #[serde(default = "crate::evolve::ga::one_f")]
    pub mutation_rate: f64,
    /// Parent selection.
    #[serde(default = "crate::evolve::ga::tournament3")]
    pub selection: Select,
    /// Crossover operator.
    pub crossover: CrossoverSpec,
    /// Mutation operator.
    pub mutation: MutationSpec,
}

impl GaSpec {
    /// The GA's own parameters.
    pub fn params(&self) -> GaParams {
        GaParams {
            population: self.population,
            elitism: self.elitism,
            crossover_rate: self.crossover_rate,
            mutation_rate: self.mutation_rate,
            selection: self.selection,
            split: Default::default(),
        }
    }
}

/// Bit-string breeding from an experiment file.
#[derive(Clone, Debug)]
pub struct BitBreeder {
    bits: usize,
    crossover: CrossoverSpec,
    mutation: BitFlip,
}

impl Breeder for BitBreeder {
    type Genome = BitString;
    fn random<R: Rng + ?Sized>(&self, rng: &mut R) -> BitString {
        BitString::random(self.bits, rng)
    }
    fn crossover<R: Rng + ?Sized>(&self, a: &mut BitString, b: &mut BitString, rng: &mut R) {
        match self.crossover {
            CrossoverSpec::OnePoint => OnePoint.crossover(a, b, rng),
            CrossoverSpec::TwoPoint => TwoPoint.crossover(a, b, rng),
            CrossoverSpec::Uniform { swap } => Uniform { swap }.crossover(a, b, rng),
            CrossoverSpec::Sbx { .. } | CrossoverSpec::Rules => {
                unreachable!("refused by Experiment::check")
            }
        }
    }
    fn mutate<R: Rng + ?Sized>(&self, g: &mut BitString, rng: &mut R) {
        self.mutation.mutate(g, rng);
    }
}

/// Real-vector breeding from an experiment file.
#[derive(Clone, Debug)]
pub struct RealBreeder {
    dims: usize,
    bounds: Bounds,
    crossover: CrossoverSpec,
    sbx: Option<SbxBounded>,
    mutation: Gaussian,
}

impl Breeder for RealBreeder {
    type Genome = RealVector;
    fn random<R: Rng + ?Sized>(&self, rng: &mut R) -> RealVector {
        RealVector::random(self.dims, self.bounds, rng)
    }
    fn crossover<R: Rng + ?Sized>(&self, a: &mut RealVector, b: &mut RealVector, rng: &mut R) {
        match (self.crossover, &self.sbx) {
            (CrossoverSpec::OnePoint, _) => OnePoint.crossover(a, b, rng),
            (CrossoverSpec::TwoPoint, _) => TwoPoint.crossover(a, b, rng),
            (CrossoverSpec::Uniform { swap }, _) => Uniform { swap }.crossover(a, b, rng),
            (CrossoverSpec::Sbx { .. }, Some(sbx)) => sbx.crossover(a, b, rng),
            (CrossoverSpec::Sbx { .. }, None) => unreachable!("built with the SBX operator"),
            (CrossoverSpec::Rules, _) => unreachable!("refused by Experiment::check"),
        }
    }
    fn mutate<R: Rng + ?Sized>(&self, g: &mut RealVector, rng: &mut R) {
        self.mutation.mutate(g, rng);
    }
}

/// An experiment built into its evolver.
pub enum Built {
    /// A GA on OneMax.
    OneMax(Ga<OneMax, BitBreeder>),
    /// A GA on Rastrigin.
    Rastrigin(Ga<Rastrigin, RealBreeder>),
    /// The Michigan fuzzy classifier system in a maze.
    Michigan(Box<crate::fcs::Michigan>),
    /// The Pittsburgh fuzzy classifier system in a maze.
    Pittsburgh(Box<Ga<crate::fcs::MazeTask, crate::fcs::RuleBreeder>>),
    /// Fuzzy Q-learning in the obstacle course (boxed: it is much larger than the GAs).
    Fql(Box<LearnerEvolver<Fql, ObstacleCourse>>),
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
struct Src<'a> {
    text: &'a str,
    file: &'a str,
}

impl Src<'_> {
    /// ` (line N)` for `key` in `table`, or nothing when it cannot be found.
    fn at(&self, table: &str, key: &str) -> String {
        locate(self.text, table, key).map_or(String::new(), |l| format!(" (line {l})"))
    }

    /// A message about the whole file.
    fn msg(&self, message: impl Into<String>) -> Error {
        Error::Experiment {
            file: self.file.to_string(),
            message: message.into(),
        }
    }

    /// `field `table.key` (line N) = value: expected`.
    fn field(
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
    fn param(&self, table: &str, e: Error) -> Error {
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
    /// Parses experiment text (`file` names it in messages) and checks it.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        let exp: Experiment = toml::from_str(text).map_err(|e| Error::Experiment {
            file: file.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        exp.check(text, file)?;
        Ok(exp)
    }

    /// Reads and checks an experiment file. Relative paths inside it (a prior rule base) are
    /// relative to the file's folder; they are made absolute here, so the copy of the experiment
    /// in a run folder still finds them.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let name = path.display().to_string();
        let mut exp = Self::parse(&text, &name)?;
        // A relative path in the file is relative to the file's folder; made absolute here.
        let resolve = |given: &str, table: &str, key: &str| -> Result<String> {
            let p = Path::new(given);
            let full = if p.is_absolute() {
                p.to_path_buf()
            } else {
                path.parent().unwrap_or(Path::new(".")).join(p)
            };
            let full = full.canonicalize().map_err(|e| Error::Experiment {
                file: name.clone(),
                message: format!(
                    "field `{table}.{key}`{} = \"{given}\": {e}",
                    locate(&text, table, key).map_or(String::new(), |l| format!(" (line {l})"))
                ),
            })?;
            Ok(full.display().to_string())
        };
        if let Some(m) = exp.maze.as_mut() {
            m.layout = resolve(&m.layout, "maze", "layout")?;
            // The layout must load and fit the robot now, not at the first generation.
            let layout = animat_arenas::MazeLayout::load(Path::new(&m.layout))?;
            animat_arenas::Maze::new(layout, m.robot.clone(), &m.layout)?;
        }
        if let Some(prior) = exp.fql.as_mut().and_then(|f| f.prior.as_mut()) {
            prior.file = resolve(&prior.file, "fql", "prior.file")?;
        }
        Ok(exp)
    }

    /// The experiment as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("experiment serializes")
    }

    /// The part of the experiment that decides the result (problem and algorithm, seed), as the
    /// TOML stored in every checkpoint. Run control (generations, target, threads, checkpoints)
    /// is left out, so that a run to N and a run to k resumed to N have the same state.
    pub fn model_toml(&self) -> String {
        #[derive(Serialize)]
        struct Model<'a> {
            name: &'a str,
            seed: u64,
            problem: &'a Problem,
            ga: &'a Option<GaSpec>,
            fql: &'a Option<FqlParams>,
            course: &'a Option<CourseLayout>,
            robot: &'a Option<CourseRobot>,
            maze: &'a Option<MazeSpec>,
            michigan: &'a Option<crate::fcs::MichiganParams>,
        }
        toml::to_string(&Model {
            name: &self.name,
            seed: self.seed,
            problem: &self.problem,
            ga: &self.ga,
            fql: &self.fql,
            course: &self.course,
            robot: &self.robot,
            maze: &self.maze,
            michigan: &self.michigan,
        })
        .expect("model serializes")
    }

    /// The kind written into checkpoint headers.
    pub fn kind(&self) -> &'static str {
        match self.problem {
            Problem::Onemax { .. } => "ga/onemax",
            Problem::Rastrigin { .. } => "ga/rastrigin",
            Problem::ObstacleCourse => "fql/obstacle",
            Problem::Maze if self.michigan.is_some() => "michigan/maze",
            Problem::Maze => "pittsburgh/maze",
        }
    }

    fn check(&self, text: &str, file: &str) -> Result<()> {
        let src = Src { text, file };
        match self.problem {
            Problem::Onemax { bits } if bits < 2 => {
                return Err(src.field("problem", "bits", bits, "at least 2"));
            }
            Problem::Rastrigin { dims } if dims < 1 => {
                return Err(src.field("problem", "dims", dims, "at least 1"));
            }
            _ => {}
        }
        let c = &self.checkpoint;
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
        if let Some(t) = self.target
            && !t.is_finite()
        {
            return Err(src.field("", "target", t, "a finite number"));
        }
        // Tables that belong to another problem are refused rather than ignored.
        let course = self.problem == Problem::ObstacleCourse;
        let maze = self.problem == Problem::Maze;
        for (table, given, allowed, owner) in [
            (
                "fql",
                self.fql.is_some(),
                course,
                "the obstacle-course problem",
            ),
            (
                "course",
                self.course.is_some(),
                course,
                "the obstacle-course problem",
            ),
            (
                "robot",
                self.robot.is_some(),
                course,
                "the obstacle-course problem",
            ),
            ("maze", self.maze.is_some(), maze, "the maze problem"),
            (
                "michigan",
                self.michigan.is_some(),
                maze,
                "the maze problem",
            ),
            (
                "ga",
                self.ga.is_some(),
                !course && self.michigan.is_none(),
                "the GA problems and Pittsburgh",
            ),
        ] {
            if given && !allowed {
                return Err(src.msg(format!(
                    "table `[{table}]` is for {owner}, not `{}`",
                    self.kind()
                )));
            }
        }
        if course {
            return self.check_fql(&src);
        }
        if let Some(m) = &self.michigan {
            m.check().map_err(|e| src.param("michigan", e))?;
            return self.check_maze(&src);
        }
        let Some(ga) = &self.ga else {
            return Err(src.msg("missing table `[ga]`"));
        };
        ga.params().check().map_err(|e| src.param("ga", e))?;
        // Which genome the problem evolves decides which operators fit.
        #[derive(PartialEq)]
        enum Family {
            Bits,
            Reals,
            Rules,
        }
        let family = match self.problem {
            Problem::Rastrigin { .. } => Family::Reals,
            Problem::Maze => Family::Rules,
            _ => Family::Bits,
        };
        let name = |f: &Family| match f {
            Family::Bits => "a bit-string or real-valued problem",
            Family::Reals => "a real-valued problem",
            Family::Rules => "a rule-set problem (the maze)",
        };
        // Cut-point and uniform crossovers fit bits and reals; SBX only reals; `rules` only rules.
        let (cx_family, cx_type) = match ga.crossover {
            CrossoverSpec::Sbx { .. } => (Family::Reals, "sbx"),
            CrossoverSpec::Rules => (Family::Rules, "rules"),
            CrossoverSpec::OnePoint => (Family::Bits, "one-point"),
            CrossoverSpec::TwoPoint => (Family::Bits, "two-point"),
            CrossoverSpec::Uniform { .. } => (Family::Bits, "uniform"),
        };
        let cx_ok = cx_family == family || (cx_family == Family::Bits && family == Family::Reals);
        if !cx_ok {
            return Err(src.field(
                "ga",
                "crossover.type",
                format!("\"{cx_type}\""),
                &format!("this crossover needs {}", name(&cx_family)),
            ));
        }
        match ga.crossover {
            CrossoverSpec::Uniform { swap } if !(0.0..=1.0).contains(&swap) => {
                return Err(src.field("ga", "crossover.swap", swap, "a probability in [0, 1]"));
            }
            CrossoverSpec::Sbx { eta, .. } if !(eta.is_finite() && eta > 0.0) => {
                return Err(src.field("ga", "crossover.eta", eta, "a finite number > 0"));
            }
            CrossoverSpec::Sbx { gene_rate, .. } if !(0.0..=1.0).contains(&gene_rate) => {
                return Err(src.field(
                    "ga",
                    "crossover.gene_rate",
                    gene_rate,
                    "a probability in [0, 1]",
                ));
            }
            _ => {}
        }
        let (m_family, m_type) = match ga.mutation {
            MutationSpec::BitFlip { .. } => (Family::Bits, "bit-flip"),
            MutationSpec::Gaussian { .. } => (Family::Reals, "gaussian"),
            MutationSpec::Rules { .. } => (Family::Rules, "rules"),
        };
        if m_family != family {
            let needs = if m_family == Family::Bits {
                "a bit-string problem"
            } else {
                name(&m_family)
            };
            return Err(src.field(
                "ga",
                "mutation.type",
                format!("\"{m_type}\""),
                &format!("this mutation needs {needs}"),
            ));
        }
        let probability = "a probability in [0, 1]";
        match ga.mutation {
            MutationSpec::BitFlip { rate: Some(r) }
            | MutationSpec::Gaussian { rate: Some(r), .. }
                if !(0.0..=1.0).contains(&r) =>
            {
                return Err(src.field("ga", "mutation.rate", r, probability));
            }
            MutationSpec::Gaussian { sigma, .. } if !(sigma.is_finite() && sigma >= 0.0) => {
                return Err(src.field("ga", "mutation.sigma", sigma, "a finite number >= 0"));
            }
            MutationSpec::Rules {
                field_rate,
                insert_rate,
                delete_rate,
            } => {
                for (k, v) in [
                    ("field_rate", field_rate),
                    ("insert_rate", insert_rate),
                    ("delete_rate", delete_rate),
                ] {
                    if !(0.0..=1.0).contains(&v) {
                        return Err(src.field("ga", &format!("mutation.{k}"), v, probability));
                    }
                }
            }
            _ => {}
        }
        if family == Family::Rules {
            return self.check_maze(&src);
        }
        Ok(())
    }

    fn check_maze(&self, src: &Src<'_>) -> Result<()> {
        let Some(m) = &self.maze else {
            return Err(src.msg("missing table `[maze]` (the layout and the rule sets)"));
        };
        m.shape().check().map_err(|e| src.param("maze", e.into()))?;
        if !(m.min_firing.is_finite() && (0.0..1.0).contains(&m.min_firing)) {
            return Err(src.field("maze", "min_firing", m.min_firing, "a strength in [0, 1)"));
        }
        let w = m.weights;
        for (k, v) in [
            ("weights.goal", w.goal),
            ("weights.route", w.route),
            ("weights.generality", w.generality),
        ] {
            if !v.is_finite() {
                return Err(src.field("maze", k, v, "a finite number"));
            }
        }
        Ok(())
    }

    fn check_fql(&self, src: &Src<'_>) -> Result<()> {
        let Some(fql) = &self.fql else {
            return Err(src.msg("missing table `[fql]`"));
        };
        fql.check().map_err(|e| src.param("fql", e))?;
        let built = ObstacleCourse::new(
            self.course.clone().unwrap_or_default(),
            self.robot.clone().unwrap_or_default(),
            src.file,
        );
        match built {
            Ok(_) => Ok(()),
            Err(animat_arenas::ArenaError::Layout {
                field,
                value,
                reason,
                ..
            }) => {
                // `course.rects[0]` or `robot.noise/bias/steps`: the table and the key to find.
                let (table, key) = field.split_once('.').unwrap_or(("course", field.as_str()));
                let key = key.split(['[', '/']).next().unwrap_or(key);
                Err(src.msg(format!(
                    "field `{field}`{} = {value}: {reason}",
                    src.at(table, key)
                )))
            }
            Err(e) => Err(e.into()),
        }
    }

    /// Builds the evolver.
    pub fn build(&self) -> Result<Built> {
        if let (Problem::Maze, Some(mp)) = (&self.problem, &self.michigan) {
            let m = self
                .maze
                .as_ref()
                .ok_or_else(|| Error::Other("missing [maze]".into()))?;
            let layout = animat_arenas::MazeLayout::load(Path::new(&m.layout))?;
            let maze = animat_arenas::Maze::new(layout, m.robot.clone(), &m.layout)?;
            let task = crate::fcs::MazeTask::new(
                maze,
                crate::fcs::maze_controller(m.robot.range, m.min_firing),
                m.weights,
            );
            return Ok(Built::Michigan(Box::new(crate::fcs::Michigan::new(
                mp.clone(),
                task,
                RuleShape::maze(m.dont_care),
            )?)));
        }
        if self.problem == Problem::Maze {
            let m = self
                .maze
                .as_ref()
                .ok_or_else(|| Error::Other("missing [maze]".into()))?;
            let ga = self
                .ga
                .as_ref()
                .ok_or_else(|| Error::Other("missing [ga]".into()))?;
            let layout = animat_arenas::MazeLayout::load(Path::new(&m.layout))?;
            let maze = animat_arenas::Maze::new(layout, m.robot.clone(), &m.layout)?;
            let task = crate::fcs::MazeTask::new(
                maze,
                crate::fcs::maze_controller(m.robot.range, m.min_firing),
                m.weights,
            );
            let shape = m.shape();
            let MutationSpec::Rules {
                field_rate,
                insert_rate,
                delete_rate,
            } = ga.mutation
            else {
                return Err(Error::Other("the maze needs `rules` mutation".into()));
            };
            let breeder = crate::fcs::RuleBreeder {
                shape,
                crossover: RuleCrossover {
                    min_rules: shape.min_rules,
                    max_rules: shape.max_rules,
                },
                mutation: RuleMutation {
                    shape,
                    field_rate,
                    insert_rate,
                    delete_rate,
                }
                .check()?,
                gather: m
                    .gather_strong_rules
                    .then(|| std::sync::Arc::new(task.clone())),
            };
            return Ok(Built::Pittsburgh(Box::new(Ga::new(
                ga.params(),
                task,
                breeder,
            )?)));
        }
        if self.problem == Problem::ObstacleCourse {
            let params = self
                .fql
                .clone()
                .ok_or_else(|| Error::Other("missing [fql]".into()))?;
            let course = ObstacleCourse::new(
                self.course.clone().unwrap_or_default(),
                self.robot.clone().unwrap_or_default(),
                "experiment",
            )?;
            let steps = course.robot().steps;
            let mut fql = Fql::new(params.clone(), course_inputs())?;
            if let Some(prior) = &params.prior {
                let sys = crate::fuzzy::FuzzySystem::load(std::path::Path::new(&prior.file))?;
                fql = fql.with_prior(&sys, prior.value)?;
            }
            return Ok(Built::Fql(Box::new(LearnerEvolver::new(
                fql, course, steps,
            ))));
        }
        let ga = self
            .ga
            .as_ref()
            .ok_or_else(|| Error::Other("missing [ga]".into()))?;
        Ok(match self.problem {
            Problem::ObstacleCourse | Problem::Maze => unreachable!("built above"),
            Problem::Onemax { bits } => {
                let rate = match ga.mutation {
                    MutationSpec::BitFlip { rate } => rate.unwrap_or(1.0 / bits as f64),
                    MutationSpec::Gaussian { .. } | MutationSpec::Rules { .. } => {
                        return Err(Error::Other("only bit flips mutate bits".into()));
                    }
                };
                let breeder = BitBreeder {
                    bits,
                    crossover: ga.crossover,
                    mutation: BitFlip::checked(rate)?,
                };
                Built::OneMax(Ga::new(ga.params(), OneMax::new(bits), breeder)?)
            }
            Problem::Rastrigin { dims } => {
                let bounds = Bounds::new(Rastrigin::BOX.0, Rastrigin::BOX.1)?;
                let mutation = match ga.mutation {
                    MutationSpec::Gaussian { sigma, rate } => {
                        Gaussian::new(sigma, rate.unwrap_or(1.0 / dims as f64), Some(bounds))?
                    }
                    MutationSpec::BitFlip { .. } | MutationSpec::Rules { .. } => {
                        return Err(Error::Other("only Gaussian mutation mutates reals".into()));
                    }
                };
                let sbx = match ga.crossover {
                    CrossoverSpec::Sbx { eta, gene_rate } => {
                        Some(SbxBounded::new(eta, bounds)?.with_gene_rate(gene_rate)?)
                    }
                    _ => None,
                };
                let breeder = RealBreeder {
                    dims,
                    bounds,
                    crossover: ga.crossover,
                    sbx,
                    mutation,
                };
                Built::Rastrigin(Ga::new(ga.params(), Rastrigin::new(dims), breeder)?)
            }
        })
    }
}
