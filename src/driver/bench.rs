//! `animat bench`: the one timing loop, over the bench cases of a registry's systems and the
//! baselines' fuzzy controller.
//!
//! A case of a system ([`BenchCase`]) is data: an experiment text, timed as whole runs
//! (creating and evaluating the initial population, then its generations, without I/O, as the
//! baselines time theirs), or a kernel whose passes count their own units. Each figure is the
//! median of several timed passes after one warm-up pass that is not counted. The fuzzy figure
//! is evaluations per second over every row of the inputs, one `eval` call per row, on one
//! thread. Every case runs from any folder: the files an experiment case names travel with it
//! and are written to a temporary folder for the run.

use std::path::{Component, Path, PathBuf};
use std::time::Instant;

use rand::RngExt;
use serde::Serialize;

use super::registry::Registry;
use super::run::thread_pool;
use crate::fuzzy::FuzzySystem;
use crate::system::{BenchCase, PerRun, Work};
use crate::{Error, Result};

/// The baselines' fuzzy controller (fuzzylite FLL: 5 inputs, 50 rules).
pub(crate) const PEER_CONTROLLER: &str =
    include_str!("../../experiments/fuzzy/peer_controller.fll");

/// The name of the baselines' fuzzy-controller case.
pub(crate) const FUZZY_PEER: &str = "fuzzy-peer";

/// One measured case.
#[derive(Clone, Debug, Serialize)]
pub struct Measurement {
    /// The case's name.
    pub workload: String,
    /// The median rate.
    pub per_sec: f64,
    /// What is counted: `generations`, `evaluations`, `steps`, `fits`, ...
    pub unit: &'static str,
    /// Every timed pass's rate.
    pub runs: Vec<f64>,
    /// Worker threads used.
    pub threads: usize,
    /// What was run, or the final best scores.
    pub note: String,
}

/// What `animat bench` measures.
#[derive(Clone, Debug, Default)]
pub struct BenchOptions {
    /// Timed passes per case (after one warm-up); at least 1.
    pub runs: usize,
    /// Worker threads of the parallel cases (0 = all cores).
    pub threads: usize,
    /// Only the cases of these names (empty: every case, the long ones only with `full`).
    pub only: Vec<String>,
    /// The long cases too.
    pub full: bool,
    /// The baselines' fuzzy inputs (a CSV whose header names the controller's inputs); `None`:
    /// 100 000 rows drawn from a seeded generator.
    pub fuzzy_inputs: Option<PathBuf>,
}

/// The names of every case of `registry`, and the baselines' fuzzy controller, in order.
pub(crate) fn names(registry: &Registry) -> Vec<&'static str> {
    let mut v: Vec<&'static str> = registry.bench_cases().iter().map(|c| c.name).collect();
    v.push(FUZZY_PEER);
    v
}

/// Measures the cases `opts` selects, calling `report` with each measurement as it is made.
/// An error if `opts.only` names a case that does not exist.
pub fn run(
    registry: &Registry,
    opts: &BenchOptions,
    mut report: impl FnMut(&Measurement),
) -> Result<Vec<Measurement>> {
    let all = names(registry);
    if let Some(bad) = opts.only.iter().find(|o| !all.contains(&o.as_str())) {
        return Err(Error::Other(format!(
            "--only {bad}: no such case (the cases: {})",
            all.join(", ")
        )));
    }
    let want = |name: &str, long: bool| {
        if opts.only.is_empty() {
            opts.full || !long
        } else {
            opts.only.iter().any(|o| o == name)
        }
    };
    crate::limits::option("runs", opts.runs as u64, 1, crate::limits::RUNS)?;
    let runs = opts.runs;
    let pool = thread_pool(opts.threads)?;
    let one = thread_pool(1)?;
    let mut out = Vec::new();
    for case in registry.bench_cases() {
        if want(case.name, case.long) {
            let p = if case.parallel { &pool } else { &one };
            let m = p.install(|| measure(registry, &case, runs))?;
            report(&m);
            out.push(m);
        }
    }
    if want(FUZZY_PEER, false) {
        let sys = peer_controller()?;
        let (rows, note) = fuzzy_inputs(&sys, opts.fuzzy_inputs.as_deref())?;
        let m = measure_fuzzy(&sys, &rows, runs, note)?;
        report(&m);
        out.push(m);
    }
    Ok(out)
}

/// Times `passes + 1` passes (the first, number 0, a warm-up that is not counted): each is made
/// ready by `setup` (not timed), then `pass` runs it and returns the units it did and a note.
/// Returns the rates of the timed passes and the last note: the one timing loop of the bench.
fn timed<P>(
    passes: usize,
    mut setup: impl FnMut(u64) -> Result<P>,
    mut pass: impl FnMut(P) -> Result<(f64, String)>,
) -> Result<(Vec<f64>, String)> {
    pass(setup(0)?)?;
    let mut rates = Vec::with_capacity(passes);
    let mut note = String::new();
    for k in 1..=passes as u64 {
        let ready = setup(k)?;
        let t0 = Instant::now();
        let (units, n) = pass(ready)?;
        rates.push(units / t0.elapsed().as_secs_f64());
        note = n;
    }
    Ok((rates, note))
}

/// Measures one case of `registry` (on the current thread pool): `runs` timed passes after a
/// warm-up.
pub(crate) fn measure(registry: &Registry, case: &BenchCase, runs: usize) -> Result<Measurement> {
    let (unit, rates, note) = match &case.work {
        Work::Experiment {
            text,
            generations,
            files,
            per_run,
        } => {
            let dir = Scratch::new(case.name)?;
            let base = dir.write(files)?;
            let exp = registry.parse(text, case.name, Some(&base))?;
            let gens = generations.or(exp.generations).unwrap_or(200);
            let mut bests = Vec::new();
            let mut made = Vec::new();
            let (rates, _) = timed(
                runs,
                |k| exp.system.runner(k, gens),
                |run| {
                    let (best, done) = run()?;
                    bests.push(best);
                    made.push(done);
                    Ok((
                        match per_run {
                            // An evolver that converges before the limit (CMA-ES) made fewer.
                            PerRun::Generations => done as f64,
                            PerRun::Fits => 1.0,
                        },
                        String::new(),
                    ))
                },
            )?;
            // The warm-up's best is not shown.
            bests.remove(0);
            made.remove(0);
            let gens = if made.iter().all(|&m| m == gens) {
                gens.to_string()
            } else {
                format!("{made:?}")
            };
            let unit = match per_run {
                PerRun::Generations => "generations",
                PerRun::Fits => "fits",
            };
            (
                unit,
                rates,
                format!("{gens} generations; final best {bests:?}"),
            )
        }
        Work::Kernel { unit, prepare } => {
            let mut pass = prepare()?;
            let (rates, note) = timed(runs, Ok, &mut pass)?;
            (*unit, rates, note)
        }
    };
    Ok(Measurement {
        workload: case.name.to_string(),
        per_sec: crate::stats::median(rates.clone()),
        unit,
        runs: rates,
        threads: rayon::current_num_threads(),
        note,
    })
}

/// A temporary folder for the files of one experiment case, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Result<Self> {
        use std::sync::atomic::{AtomicU64, Ordering};
        static COUNT: AtomicU64 = AtomicU64::new(0);
        let dir = std::env::temp_dir().join(format!(
            "animat-bench-{}-{name}-{}",
            std::process::id(),
            COUNT.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        Ok(Self(dir))
    }

    /// Writes `files` (paths relative to an `experiments/` folder) under the scratch folder and
    /// returns that `experiments/` folder, the base of the case's relative paths.
    fn write(&self, files: &[(&str, &[u8])]) -> Result<PathBuf> {
        let base = self.0.join("root").join("experiments");
        std::fs::create_dir_all(&base).map_err(|e| Error::io(&base, e))?;
        for (rel, bytes) in files {
            let mut path = base.clone();
            for c in Path::new(rel).components() {
                match c {
                    Component::ParentDir => {
                        path.pop();
                    }
                    Component::Normal(p) => path.push(p),
                    _ => {
                        return Err(Error::Other(format!(
                            "bench file {rel}: a path relative to experiments/ is expected"
                        )));
                    }
                }
            }
            if !path.starts_with(&self.0) {
                return Err(Error::Other(format!(
                    "bench file {rel}: leaves the case's folder"
                )));
            }
            if let Some(parent) = path.parent() {
                std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
            }
            std::fs::write(&path, bytes).map_err(|e| Error::io(&path, e))?;
        }
        Ok(base)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The baselines' fuzzy inputs: read from `path` when given, else 100 000 rows drawn uniformly
/// in `[0, 5]^inputs` from a seeded generator (the throughput does not depend on the values).
pub fn fuzzy_inputs(sys: &FuzzySystem, path: Option<&Path>) -> Result<(Vec<Vec<f64>>, String)> {
    if let Some(p) = path {
        return Ok((
            crate::fuzzy::read_inputs_csv(p, sys)?,
            p.display().to_string(),
        ));
    }
    let mut rng = crate::rng::master(42);
    let rows = (0..100_000)
        .map(|_| {
            (0..sys.inputs.len())
                .map(|_| 5.0 * rng.random::<f64>())
                .collect()
        })
        .collect();
    Ok((
        rows,
        "100000 generated rows (uniform in [0, 5], seed 42)".into(),
    ))
}

/// Evaluates every row of `rows` in turn, one `eval` call a row (`out`: the outputs' buffer),
/// keeping the outputs alive so that the work is not optimised away.
fn eval_rows(engine: &mut crate::fuzzy::Engine, rows: &[Vec<f64>], out: &mut [f64]) -> Result<()> {
    let mut acc = 0.0;
    for r in rows {
        engine.eval(r, out)?;
        acc += out[0];
    }
    std::hint::black_box(acc);
    Ok(())
}

/// Seconds `engine` takes to evaluate every row of `rows` in turn ([`eval_rows`]).
pub(crate) fn time_rows(
    engine: &mut crate::fuzzy::Engine,
    rows: &[Vec<f64>],
    out: &mut [f64],
) -> Result<f64> {
    let t0 = Instant::now();
    eval_rows(engine, rows, out)?;
    Ok(t0.elapsed().as_secs_f64())
}

/// Measures evaluations per second of `sys` over `rows`, on the calling thread.
pub(crate) fn measure_fuzzy(
    sys: &FuzzySystem,
    rows: &[Vec<f64>],
    runs: usize,
    note: String,
) -> Result<Measurement> {
    let mut engine = sys.engine()?;
    let mut out = vec![0.0; sys.outputs.len()];
    let (rates, _) = timed(runs.max(1), Ok, |_: u64| {
        eval_rows(&mut engine, rows, &mut out)?;
        Ok((rows.len() as f64, String::new()))
    })?;
    Ok(Measurement {
        workload: FUZZY_PEER.into(),
        per_sec: crate::stats::median(rates.clone()),
        unit: "evaluations",
        runs: rates,
        threads: 1,
        note,
    })
}

/// The baselines' fuzzy controller as animat reads it.
pub fn peer_controller() -> Result<FuzzySystem> {
    FuzzySystem::from_fll(PEER_CONTROLLER, "experiments/fuzzy/peer_controller.fll")
        .map_err(Error::from)
}
