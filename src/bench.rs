//! The `animat bench` workloads: the peers' GA runs and the peer fuzzy controller.
//!
//! A GA figure is generations per second of one whole run (creating and evaluating the initial
//! population, then 200 generations), as the peers time theirs; the fuzzy figure is evaluations
//! per second over every row of the inputs, one `eval` call per row, single-threaded. Each figure
//! is the median of several runs after one warm-up run that is not counted.

use std::path::Path;
use std::time::Instant;

use rand::RngExt;
use serde::Serialize;

use crate::experiment::Experiment;
use crate::fuzzy::FuzzySystem;
use crate::{Error, Result};

/// The shipped OneMax N = 100 experiment.
pub const ONEMAX_100: &str = include_str!("../experiments/onemax.toml");
/// The shipped OneMax N = 1000 experiment.
pub const ONEMAX_1000: &str = include_str!("../experiments/onemax-1000.toml");
/// The shipped Rastrigin N = 200 experiment.
pub const RASTRIGIN_200: &str = include_str!("../experiments/rastrigin.toml");
/// The shipped fuzzy Q-learning experiment.
pub const OBSTACLE_FQL: &str = include_str!("../experiments/obstacle-fql.toml");
/// The shipped Pittsburgh classifier-system experiment (cluttered maze, population 50, 2000 steps).
pub const MAZE_PITTSBURGH: &str = include_str!("../experiments/maze-pittsburgh.toml");
/// The shipped Michigan classifier-system experiment (cluttered maze, 40 rules, 2000 steps).
pub const MAZE_MICHIGAN: &str = include_str!("../experiments/maze-michigan.toml");
/// The peer fuzzy controller (fuzzylite FLL).
pub const PEER_CONTROLLER: &str = include_str!("../experiments/fuzzy/peer_controller.fll");

/// One measured workload.
#[derive(Clone, Debug, Serialize)]
pub struct Measurement {
    /// `onemax-100`, `onemax-1000`, `rastrigin-200` or `fuzzy-peer`.
    pub workload: String,
    /// The median rate.
    pub per_sec: f64,
    /// `generations` or `evaluations`.
    pub unit: &'static str,
    /// Every timed run's rate.
    pub runs: Vec<f64>,
    /// Worker threads used.
    pub threads: usize,
    /// Where the inputs came from, or the final best scores.
    pub note: String,
}

/// The median of `v` (NaN when empty).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Measures the experiment `text` (its relative paths relative to the crate's `experiments/`
/// folder, where the shipped files live): `runs` timed runs (seeds 0, 1, ...) after a warm-up,
/// each of `generations` generations (default: the file's, else 200), in generations per second.
pub fn measure_text(
    workload: &str,
    text: &str,
    generations: Option<u64>,
    runs: usize,
) -> Result<Measurement> {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    let exp = Experiment::parse_in(text, workload, Some(&base))?;
    let gens = generations.or(exp.generations).unwrap_or(200);
    exp.system.time(12345, gens)?;
    let mut rates = Vec::new();
    let mut bests = Vec::new();
    for r in 0..runs {
        let (secs, best) = exp.system.time(r as u64, gens)?;
        rates.push(gens as f64 / secs);
        bests.push(best);
    }
    Ok(Measurement {
        workload: workload.to_string(),
        per_sec: median(rates.clone()),
        unit: "generations",
        runs: rates,
        threads: rayon::current_num_threads(),
        note: format!("{gens} generations; final best {bests:?}"),
    })
}

/// Every workload of every registered system (`fuzzy-peer`, which is no system's, is measured
/// by the caller with [`measure_fuzzy`]).
pub fn workloads() -> Vec<crate::system::Workload> {
    crate::system::SYSTEMS
        .iter()
        .flat_map(|e| (e.workloads)())
        .collect()
}

/// The peer fuzzy inputs: read from `path` when it exists, else 100 000 rows drawn uniformly in
/// `[0, 5]^5` from a seeded generator (the throughput does not depend on the values).
pub fn fuzzy_inputs(sys: &FuzzySystem, path: Option<&Path>) -> Result<(Vec<Vec<f64>>, String)> {
    if let Some(p) = path
        && p.exists()
    {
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

/// Seconds `engine` takes to evaluate every row of `rows` in turn, one `eval` call a row (`out`:
/// the outputs' buffer).
pub fn time_rows(
    engine: &mut crate::fuzzy::Engine,
    rows: &[Vec<f64>],
    out: &mut [f64],
) -> Result<f64> {
    let t0 = Instant::now();
    let mut acc = 0.0;
    for r in rows {
        engine.eval(r, out)?;
        acc += out[0];
    }
    std::hint::black_box(acc);
    Ok(t0.elapsed().as_secs_f64())
}

/// Measures evaluations per second of `sys` over `rows`, single-threaded.
pub fn measure_fuzzy(
    sys: &FuzzySystem,
    rows: &[Vec<f64>],
    runs: usize,
    note: String,
) -> Result<Measurement> {
    let mut engine = sys.engine()?;
    let mut out = vec![0.0; sys.outputs.len()];
    let mut pass = |engine: &mut crate::fuzzy::Engine| {
        Ok(rows.len() as f64 / time_rows(engine, rows, &mut out)?)
    };
    pass(&mut engine)?;
    let rates = (0..runs)
        .map(|_| pass(&mut engine))
        .collect::<Result<Vec<_>>>()?;
    Ok(Measurement {
        workload: "fuzzy-peer".into(),
        per_sec: median(rates.clone()),
        unit: "evaluations",
        runs: rates,
        threads: 1,
        note,
    })
}

/// Measures learner steps per second of the shipped 27-rule FQL experiment: whole trials (the
/// course's simulation included), `runs` timed runs of `trials` trials each after a warm-up.
pub fn measure_fql(runs: usize, trials: u64) -> Result<Measurement> {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    let exp = Experiment::parse_in(OBSTACLE_FQL, "obstacle-fql", Some(&base))?;
    let run = exp.build::<crate::system::obstacle::ObstacleFql>()?;
    // Every pass, the warm-up included, starts from a fresh learner: each times the same
    // `trials` first trials of learning (a trained learner collides less and so steps
    // differently).
    let pass = |seed0: u64| -> Result<f64> {
        let mut state = crate::learn::Learner::init(run.learner(), &mut crate::rng::master(1))?;
        let t0 = Instant::now();
        let mut steps = 0usize;
        for t in 0..trials {
            let (ep, _) = run.trial(&mut state, t + 1, seed0 + t)?;
            steps += ep.rewards.len();
        }
        Ok(steps as f64 / t0.elapsed().as_secs_f64())
    };
    pass(1_000_000)?;
    let rates = (0..runs)
        .map(|r| pass(r as u64 * trials))
        .collect::<Result<Vec<_>>>()?;
    Ok(Measurement {
        workload: "fql-steps".into(),
        per_sec: median(rates.clone()),
        unit: "steps",
        runs: rates,
        threads: 1,
        note: format!(
            "27 rules x 5 actions, {trials} trials of 600 steps, course simulation included"
        ),
    })
}

/// The peer controller as animat reads it.
pub fn peer_controller() -> Result<FuzzySystem> {
    FuzzySystem::from_fll(PEER_CONTROLLER, "experiments/fuzzy/peer_controller.fll")
        .map_err(Error::from)
}
