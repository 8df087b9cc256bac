//! Optimising a caller's own function (an [`Arena`] built in code, not a system of an
//! experiment file) with CMA-ES, differential evolution or the GA, optionally in a run folder
//! with a log and checkpoints that a later call resumes from.
//!
//! The algorithm's settings are the keys of its experiment-file table (`[cmaes]`, `[de]` or
//! `[ga]`, see the evolvers' pages), given as TOML text, and they are checked as an experiment
//! file's are, with the same messages. An arena that scores a whole generation in one call
//! ([`Arena::batched`]) is called once per generation (a function of another language over an
//! array, say); the run is reproducible from its seed either way.
//!
//! ```
//! use animat::arenas::Sphere;
//! use animat::driver::optimize::{OptimizeOptions, optimize_reals};
//!
//! let opts = OptimizeOptions {
//!     generations: 200,
//!     ..OptimizeOptions::new("cmaes", 1)
//! };
//! let r = optimize_reals(&opts, (-5.0, 5.0), 4, Sphere::new(4)).unwrap();
//! assert!(r.best_score < 1e-8);
//! assert_eq!(r.best.len(), 4);
//! ```

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use animat_arenas::{Arena, Objectives, Sphere};
use animat_genomes::{BitString, RealVector};
use serde::Serialize;

use crate::checkpoint::{self, CheckpointPolicy};
use crate::config::Src;
use crate::evolve::{Evolver, Front, Ga, Member};
use crate::executor::{Checkpointing, Executor, State, Stopped, Termination, load_state};
use crate::observe::JsonlLog;
use crate::system::System;
use crate::system::benchmarks::{OneMaxConfig, OneMaxGa};
use crate::system::ga::BitBreeder;
use crate::system::moo::Nsga2Spec;
use crate::system::real::{FunctionConfig, Minimise};
use crate::{Error, Result};

/// How to optimise: the algorithm, its settings and the run's limits.
#[derive(Clone, Debug)]
pub struct OptimizeOptions {
    /// `"cmaes"`, `"de"` or `"ga"`.
    pub algorithm: String,
    /// The algorithm's settings: the keys of its experiment-file table, as TOML text (empty:
    /// the defaults).
    pub settings: String,
    /// The seed.
    pub seed: u64,
    /// Total generations (generation 0, the first evaluation, not counted).
    pub generations: u64,
    /// Stop as soon as the best score reaches this value.
    pub target: Option<f64>,
    /// Worker threads (0 = all cores); results do not depend on it.
    pub threads: usize,
    /// The run folder (log, checkpoints, `best.json`, `settings.toml`); a run folder holding
    /// checkpoints of the same settings is resumed from its newest good one. `None`: nothing
    /// is written.
    pub dir: Option<PathBuf>,
    /// When checkpoints are written (in a run folder).
    pub checkpoint: CheckpointPolicy,
    /// The stop signal (Ctrl-C): the generation ends, a checkpoint is written, the run returns
    /// with [`Stopped::Signal`].
    pub stop: Option<Arc<AtomicBool>>,
    /// The pool to run on, instead of one of `threads` threads built for the run (a caller
    /// whose arena needs something of every worker thread, such as an embedding language's
    /// per-thread state, builds it).
    pub pool: Option<Arc<rayon::ThreadPool>>,
}

impl OptimizeOptions {
    /// `algorithm` with its default settings from `seed`, 100 generations, one thread, no run
    /// folder.
    pub fn new(algorithm: &str, seed: u64) -> Self {
        Self {
            algorithm: algorithm.into(),
            settings: String::new(),
            seed,
            generations: 100,
            target: None,
            threads: 1,
            dir: None,
            checkpoint: CheckpointPolicy::default(),
            stop: None,
            pool: None,
        }
    }
}

/// What an optimisation found.
#[derive(Clone, Debug)]
pub struct Optimized {
    /// The best individual (a bit string as 0s and 1s).
    pub best: Vec<f64>,
    /// Its score.
    pub best_score: f64,
    /// The generation reached.
    pub generation: u64,
    /// Evaluations done, all sessions of the run together.
    pub evaluations: u64,
    /// The digest of the final state.
    pub digest: String,
    /// Why the run stopped.
    pub stopped: Stopped,
    /// The generation a run folder's run was resumed from.
    pub resumed_from: Option<u64>,
    /// Damaged checkpoints skipped when resuming (each kept, renamed `*.damaged`).
    pub skipped: Vec<String>,
    /// Of several objectives ([`optimize_front`]): the final population's first front, each
    /// member with its objectives (then `best` is empty and `best_score` the front's
    /// hypervolume); empty for one objective.
    pub front: Vec<Member<RealVector>>,
}

/// An individual as numbers.
trait Numbers {
    fn numbers(&self) -> Vec<f64>;
}

impl Numbers for RealVector {
    fn numbers(&self) -> Vec<f64> {
        self.values.clone()
    }
}

impl Numbers for BitString {
    fn numbers(&self) -> Vec<f64> {
        (0..self.len()).map(|i| f64::from(self.get(i))).collect()
    }
}

/// The text messages name the settings by.
const FILE: &str = "settings";

/// Minimises or maximises (as `arena` says, [`Arena::lower_is_better`]) a function of `dims`
/// numbers, each in `bounds`, with `opts.algorithm` (`cmaes`, `de` or `ga`).
pub fn optimize_reals<A>(
    opts: &OptimizeOptions,
    bounds: (f64, f64),
    dims: usize,
    arena: A,
) -> Result<Optimized>
where
    A: Arena<[f64]> + Send,
{
    let defaults = match opts.algorithm.as_str() {
        "cmaes" | "de" => "",
        // The defaults of the shipped GA experiments on real vectors.
        "ga" => {
            "population = 100\ncrossover = { type = \"sbx\", eta = 20.0, gene_rate = 0.5 }\n\
             mutation = { type = \"gaussian\", sigma = 0.1 }\n"
        }
        a => return Err(Error::param("algorithm", a, "\"cmaes\", \"de\" or \"ga\"")),
    };
    let (lo, hi) = bounds;
    let text = document(
        &reals(dims, bounds),
        &opts.algorithm,
        &opts.settings,
        defaults,
    )?;
    // Checked without the text, which the caller did not write: messages name no line.
    let src = Src::new("", FILE);
    let c: FunctionConfig = toml::from_str(&text).map_err(|e| src.toml(e))?;
    <Minimise<Sphere> as System>::check(&c, &src)?;
    let model = model(&text, &arena_direction(&arena));
    let kind = format!("optimize/{}", opts.algorithm);
    let table = c.chosen().expect("checked: one evolver table");
    let centre = vec![(lo + hi) / 2.0; dims];
    drive(
        table.evolver(arena, dims, bounds, centre)?,
        &model,
        &kind,
        opts,
    )
}

/// Minimises or maximises a function of bit strings of `length` bits with the GA (the only
/// `opts.algorithm` for bits: `ga`); the arena reads each string as words of 64 bits, the
/// first bit the lowest of the first word.
pub fn optimize_bits<A>(opts: &OptimizeOptions, length: usize, arena: A) -> Result<Optimized>
where
    A: Arena<[u64]> + Send,
{
    require(opts, "ga", "bit strings")?;
    // The defaults of the shipped OneMax experiment.
    let defaults = "population = 100\ncrossover_rate = 0.9\nmutation_rate = 1.0\n\
                    crossover = { type = \"one-point\" }\nmutation = { type = \"bit-flip\" }\n";
    let problem = format!("type = \"onemax\"\nbits = {length}\n");
    let text = document(&problem, "ga", &opts.settings, defaults)?;
    // Checked without the text, which the caller did not write: messages name no line.
    let src = Src::new("", FILE);
    let c: OneMaxConfig = toml::from_str(&text).map_err(|e| src.toml(e))?;
    OneMaxGa::check(&c, &src)?;
    let model = model(&text, &arena_direction(&arena));
    let breeder = BitBreeder::new(length, &c.ga)?;
    drive(
        Ga::new(c.ga.params(), arena, breeder)?,
        &model,
        "optimize/ga-bits",
        opts,
    )
}

/// Minimises (or maximises, as `arena` says of every objective) the [`Objectives`] of a function
/// of `dims` numbers, each in `bounds`, with NSGA-II (`opts.algorithm` = `nsga2`; the settings
/// are the keys of an experiment's `[nsga2]` table, `reference` required: the hypervolume's
/// reference point, one value per objective, beyond the front). The result's `front` is the
/// final population's first front and `best_score` its hypervolume.
pub fn optimize_front<A>(
    opts: &OptimizeOptions,
    bounds: (f64, f64),
    dims: usize,
    arena: A,
) -> Result<Optimized>
where
    A: Objectives<[f64]> + Send,
{
    require(opts, "nsga2", "several objectives")?;
    let (lo, hi) = bounds;
    let text = document(
        &reals(dims, bounds),
        "nsga2",
        &opts.settings,
        "population = 100\n",
    )?;
    let src = Src::new("", FILE);
    let doc: toml::Table = toml::from_str(&text).map_err(|e| src.toml(e))?;
    let spec: Nsga2Spec = doc["nsga2"]
        .clone()
        .try_into()
        .map_err(|e: toml::de::Error| src.msg(format!("[nsga2]: {}", e.message())))?;
    let reference = spec.reference.clone().ok_or_else(|| {
        Error::param(
            "reference",
            "none",
            "one value per objective, beyond the front (the hypervolume's reference point)",
        )
    })?;
    crate::limits::option("dims", dims as u64, 1, crate::limits::DIMS as u64)?;
    // The table's own checks (no true front known: any reference point of the right length).
    let m = arena.count();
    let ideal = vec![f64::NEG_INFINITY; m];
    let shape = crate::system::moo::Shape {
        variables: dims,
        objectives: m,
        ideal: &ideal,
    };
    spec.check(&shape, &src)?;
    let direction = if arena.lower_is_better(0) {
        "minimize"
    } else {
        "maximize"
    };
    let model = model(&text, direction);
    drive_with(
        spec.evolver_in(arena, dims, (lo, hi), reference)?,
        &model,
        "optimize/nsga2",
        opts,
        |state| (Vec::new(), Front::of(&state.evolver).members),
    )
}

/// Refuses `opts.algorithm` unless it is `algorithm`, the one for `what`.
fn require(opts: &OptimizeOptions, algorithm: &str, what: &str) -> Result<()> {
    if opts.algorithm == algorithm {
        return Ok(());
    }
    Err(Error::param(
        "algorithm",
        &opts.algorithm,
        &format!("\"{algorithm}\" (the algorithm for {what})"),
    ))
}

/// The `[problem]` keys of a function of `dims` numbers in `bounds`.
fn reals(dims: usize, (lo, hi): (f64, f64)) -> String {
    format!("type = \"function\"\ndims = {dims}\nbox = [{lo:?}, {hi:?}]\n")
}

fn arena_direction<C: ?Sized, A: Arena<C>>(arena: &A) -> String {
    if arena.lower_is_better() {
        "minimize".into()
    } else {
        "maximize".into()
    }
}

/// The run's model: what a resume must find again in the checkpoint.
fn model(text: &str, direction: &str) -> String {
    format!("# {direction}\n{text}")
}

/// The experiment-file text of the run: `[problem]` with the keys `problem`, and the
/// `[algorithm]` table of `settings` (TOML keys) with the keys of `defaults` it does not set.
fn document(problem: &str, algorithm: &str, settings: &str, defaults: &str) -> Result<String> {
    let src = Src::new(settings, FILE);
    let given: toml::Table = toml::from_str(settings).map_err(|e| src.toml(e))?;
    let parse = |t: &str| toml::from_str::<toml::Table>(t).map_err(|e| Error::Other(e.to_string()));
    let mut table = parse(defaults)?;
    table.extend(given);
    let mut doc = toml::Table::new();
    doc.insert("problem".into(), toml::Value::Table(parse(problem)?));
    doc.insert(algorithm.into(), toml::Value::Table(table));
    toml::to_string(&doc).map_err(|e| Error::Other(e.to_string()))
}

/// Runs `evolver` by `opts`: in memory, or in the run folder `opts.dir`, resumed from its
/// checkpoints when it holds some.
fn drive<E>(evolver: E, model: &str, kind: &str, opts: &OptimizeOptions) -> Result<Optimized>
where
    E: Evolver + Send,
    E::Best: Serialize + Numbers,
{
    drive_with(evolver, model, kind, opts, |state| {
        let best = state
            .best
            .as_ref()
            .map_or_else(Vec::new, |b| b.individual.numbers());
        (best, Vec::new())
    })
}

/// [`drive`], with the best individual and the front taken from the final state by `outcome`.
fn drive_with<E>(
    evolver: E,
    model: &str,
    kind: &str,
    opts: &OptimizeOptions,
    outcome: impl FnOnce(&State<E>) -> (Vec<f64>, Vec<Member<RealVector>>) + Send,
) -> Result<Optimized>
where
    E: Evolver + Send,
    E::Best: Serialize,
{
    crate::limits::option(
        "generations",
        opts.generations,
        0,
        crate::limits::GENERATIONS,
    )?;
    let own;
    let pool = match &opts.pool {
        Some(p) => p.as_ref(),
        None => {
            own = super::run::thread_pool(opts.threads)?;
            &own
        }
    };
    pool.install(|| {
        let mut exec = Executor::new(evolver).terminate(Termination {
            generations: Some(opts.generations),
            target: opts.target,
        });
        if let Some(stop) = &opts.stop {
            exec = exec.stop_signal(stop.clone());
        }
        let (state, resumed_from, skipped) = match &opts.dir {
            None => (exec.init(opts.seed, model)?, None, Vec::new()),
            Some(dir) => {
                // A folder of the caller's own: strays are removed only from a run's folder.
                let a_run = dir.join("settings.toml").exists();
                super::run::prepare_folder(dir)?;
                if a_run {
                    super::run::remove_strays(dir)?;
                }
                let checkpoints = dir.join("checkpoints");
                exec = exec
                    .checkpoint(Checkpointing {
                        dir: checkpoints.clone(),
                        kind: kind.into(),
                        policy: opts.checkpoint.clone(),
                    })
                    .observe(JsonlLog::new(dir.join("log.jsonl")));
                let found = resume_state::<E>(dir, &checkpoints, model, kind, opts.seed)?;
                checkpoint::write_atomic(&dir.join("settings.toml"), model.as_bytes())?;
                match found {
                    Some((state, skipped)) => {
                        let g = state.generation;
                        (state, Some(g), skipped)
                    }
                    None => (exec.init(opts.seed, model)?, None, Vec::new()),
                }
            }
        };
        let state = exec.run(state)?;
        if let (Some(dir), Some(b)) = (&opts.dir, &state.best) {
            super::run::write_json(&dir.join("best.json"), b)?;
        }
        let (best, front) = outcome(&state);
        Ok(Optimized {
            best,
            front,
            best_score: state.best_score(),
            generation: state.generation,
            evaluations: state.evaluations,
            digest: state.digest(),
            stopped: exec.stopped().unwrap_or(Stopped::Never),
            resumed_from,
            skipped,
        })
    })
}

/// The state to continue from in the run folder `dir`, none when it has no checkpoint yet;
/// refused when the checkpoint's model is not `model` (other settings, bounds, algorithm or
/// direction) or its seed not `seed`.
#[allow(clippy::type_complexity)]
fn resume_state<E: Evolver>(
    dir: &Path,
    checkpoints: &Path,
    model: &str,
    kind: &str,
    seed: u64,
) -> Result<Option<(State<E>, Vec<String>)>> {
    if checkpoint::list(checkpoints)?.is_empty() {
        return Ok(None);
    }
    let (path, state, skipped) =
        checkpoint::newest_with(checkpoints, |p| load_state::<E>(p, kind))?;
    if state.config != model {
        return Err(Error::ModelDiffers {
            experiment: dir.join("settings.toml"),
            checkpoint: path,
            why: "the run was made with other settings, bounds, algorithm or direction".into(),
        });
    }
    if state.seed != seed {
        return Err(Error::ModelDiffers {
            experiment: dir.join("settings.toml"),
            checkpoint: path,
            why: format!("the run was made from seed {}, not {seed}", state.seed),
        });
    }
    super::run::set_aside_newer(&path, state.generation, "bin.damaged")?;
    Ok(Some((state, skipped)))
}
