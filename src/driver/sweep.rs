//! `animat bench --sweep`: how the cost of a generation (or an evaluation) grows with the work.
//!
//! Four sweeps, each over one size with everything else held at the benchmark's values: OneMax
//! over the string length (population 100) and over the population (100 bits), Rastrigin over the
//! dimension (population 200), and the baselines' fuzzy controller over its rule count (its 50 rules
//! cycled or cut to the count wanted). Each point is a median after a warm-up: of single
//! generations (timed by the executor, after the build and the initial population) over a few
//! runs, or of short passes over the controller's inputs; in seconds per generation (per
//! evaluation for the controller). The fitted exponent
//! is the least-squares slope of `log cost` against `log size`, so 1 means linear.

use std::path::Path;
use std::sync::{Arc, Mutex};

use serde::Serialize;

use super::experiment::Experiment;
use crate::Result;
use crate::evolve::Evolver;
use crate::executor::{Executor, State, Termination};
use crate::observe::Observer;
use crate::system::System;
use crate::system::benchmarks::OneMaxGa;
use crate::system::real::RastriginSystem;

/// One measured point of a sweep.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    /// The size swept (bits, individuals, dimensions, rules).
    pub size: f64,
    /// Median seconds per generation (per evaluation for the controller).
    pub seconds: f64,
}

/// One sweep: its name, what is swept, the points and the fitted exponent.
#[derive(Clone, Debug, Serialize)]
pub struct Sweep {
    /// `onemax-bits`, `onemax-population`, `rastrigin-dims` or `fuzzy-rules`.
    pub name: &'static str,
    /// What the size counts.
    pub size: &'static str,
    /// What a cost is the cost of.
    pub per: &'static str,
    /// The points, smallest size first.
    pub points: Vec<Point>,
    /// Least-squares slope of `ln seconds` against `ln size`.
    pub exponent: f64,
}

/// The sizes of each sweep: the quick default (seconds) or the full range (`--full`).
pub(crate) fn sizes(full: bool) -> [(&'static str, Vec<usize>); 4] {
    if full {
        [
            (
                "onemax-bits",
                vec![100, 300, 1_000, 3_000, 10_000, 30_000, 100_000],
            ),
            ("onemax-population", vec![100, 300, 1_000, 3_000, 10_000]),
            ("rastrigin-dims", vec![10, 30, 100, 300, 1_000]),
            ("fuzzy-rules", vec![5, 10, 25, 50, 100, 200, 400]),
        ]
    } else {
        [
            ("onemax-bits", vec![100, 1_000, 10_000]),
            ("onemax-population", vec![100, 1_000, 10_000]),
            ("rastrigin-dims", vec![10, 100, 1_000]),
            ("fuzzy-rules", vec![10, 50, 200]),
        ]
    }
}

/// The slope of the least-squares line through `(ln size, ln seconds)`; NaN for fewer than two
/// distinct sizes.
pub(crate) fn exponent(points: &[Point]) -> f64 {
    let xy: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.size > 0.0 && p.seconds > 0.0)
        .map(|p| (p.size.ln(), p.seconds.ln()))
        .collect();
    let n = xy.len() as f64;
    let mx = xy.iter().map(|p| p.0).sum::<f64>() / n;
    let my = xy.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if xy.len() < 2 || sxx == 0.0 {
        f64::NAN
    } else {
        sxy / sxx
    }
}

/// Generations per timed run: about the same work (genes times generations) at every size, at
/// least 3 and at most 200.
fn generations(genes_per_generation: usize, budget: usize) -> u64 {
    (budget / genes_per_generation.max(1)).clamp(3, 200) as u64
}

/// Each generation's seconds in a run of `evolver` from `seed` (no checkpoints, no other
/// observer): the differences between the executor's own clock at successive generations, as
/// it hands it to its observers, so that neither the build nor the initial population enters.
fn generation_times<E: Evolver>(evolver: E, seed: u64, generations: u64) -> Result<Vec<f64>> {
    /// Keeps the clock reading of every generation it sees.
    struct Clock(Arc<Mutex<Vec<f64>>>);
    impl<E: Evolver> Observer<E> for Clock {
        fn observe(&mut self, _: &State<E>, seconds: f64) -> Result<()> {
            self.0
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(seconds);
            Ok(())
        }
    }
    let seen = Arc::new(Mutex::new(Vec::new()));
    let mut exec = Executor::new(evolver)
        .terminate(Termination {
            generations: Some(generations),
            target: None,
        })
        .observe(Clock(seen.clone()));
    // The run's clock starts after the initial population: its first reading is generation
    // 0's record, each later one a generation's end.
    exec.run(exec.init(seed, "")?)?;
    let t = seen.lock().unwrap_or_else(|e| e.into_inner());
    Ok(t.windows(2).map(|w| w[1] - w[0]).collect())
}

/// Median seconds per generation of the GA experiment `text` of system `S`, over every
/// generation of `runs` runs (seeds 0, 1, ...) after a warm-up run. The median of single
/// generations (each 10 us to 10 ms here) is the cost of a generation that was not preempted:
/// the mean of a whole run's generations, taken before, moved by 2 to 3 times from one sweep to
/// the next on the shared machine.
fn ga_point<S: System>(
    text: &str,
    (size, genes): (usize, usize),
    budget: usize,
    runs: usize,
) -> Result<Point> {
    let exp = Experiment::parse_in(text, "sweep", None)?;
    let gens = generations(genes, budget);
    generation_times(exp.build::<S>()?, 12345, gens)?;
    let mut secs = Vec::new();
    for r in 0..runs {
        secs.extend(generation_times(exp.build::<S>()?, r as u64, gens)?);
    }
    Ok(Point {
        size: size as f64,
        seconds: crate::stats::median(secs),
    })
}

fn onemax(bits: usize, population: usize) -> String {
    format!(
        "name = \"sweep\"\nseed = 1\n[problem]\ntype = \"onemax\"\nbits = {bits}\n[ga]\n\
         population = {population}\nselection = {{ type = \"tournament\", size = 3 }}\n\
         crossover = {{ type = \"one-point\" }}\nmutation = {{ type = \"bit-flip\" }}\n"
    )
}

fn rastrigin(dims: usize) -> String {
    format!(
        "name = \"sweep\"\nseed = 1\n[problem]\ntype = \"rastrigin\"\ndims = {dims}\n[ga]\n\
         population = 200\nselection = {{ type = \"tournament\", size = 3 }}\n\
         crossover = {{ type = \"sbx\", eta = 20.0, gene_rate = 0.5 }}\n\
         mutation = {{ type = \"gaussian\", sigma = 0.1 }}\n"
    )
}

/// Rows per timed pass of the controller: a pass (0.05 to 1 ms at 5 to 400 rules) is shorter
/// than the scheduler's slice, so on a shared machine most passes run without being preempted.
/// (Passes of 2 000 rows, 1.5 ms and more from 50 rules up, were preempted more often than not
/// at a load of 4 to 8 on two cores, and each preemption added the other tenants' slices to
/// the pass: the medians of those sweeps stepped up 3 to 10 times past 50 rules while the
/// engine's own cost grew smoothly.)
const PASS_ROWS: usize = 200;

/// Median seconds per evaluation of the baselines' controller with `rules` rules (its 50 rules cycled
/// or cut): over passes of [`PASS_ROWS`] generated rows, ten passes (2 000 rows) a run, after a
/// warm-up run; the time of a pass is what [`time_rows`](super::bench::time_rows) measures.
fn fuzzy_point(rules: usize, runs: usize) -> Result<Point> {
    let mut sys = super::bench::peer_controller()?;
    let base = sys.rules.clone();
    sys.rules = base.iter().cycle().take(rules).cloned().collect();
    let (rows, _) = super::bench::fuzzy_inputs(&sys, None)?;
    let rows = &rows[..10 * PASS_ROWS];
    let mut engine = sys.engine()?;
    let mut out = vec![0.0; sys.outputs.len()];
    let mut run = || {
        rows.chunks(PASS_ROWS)
            .map(|pass| {
                Ok(super::bench::time_rows(&mut engine, pass, &mut out)? / pass.len() as f64)
            })
            .collect::<Result<Vec<f64>>>()
    };
    run()?;
    let mut secs = Vec::new();
    for _ in 0..runs.max(3) {
        secs.extend(run()?);
    }
    Ok(Point {
        size: rules as f64,
        seconds: crate::stats::median(secs),
    })
}

/// Runs the four sweeps (`full`: the whole range; else the quick one), `runs` timed runs a point,
/// on one worker thread of its own (the parallel split does not enter the cost).
pub fn run(full: bool, runs: usize) -> Result<Vec<Sweep>> {
    super::run::thread_pool(1)?.install(|| run_here(full, runs))
}

fn run_here(full: bool, runs: usize) -> Result<Vec<Sweep>> {
    crate::limits::option("runs", runs as u64, 1, crate::limits::RUNS)?;
    // Genes (bits, numbers) handled per timed run: the quick sweep's budget is a fifth.
    let budget = if full { 50_000_000 } else { 10_000_000 };
    let mut out = Vec::new();
    for (name, sizes) in sizes(full) {
        let mut points = Vec::new();
        let (size, per) = match name {
            "onemax-bits" => ("bits", "generation"),
            "onemax-population" => ("individuals", "generation"),
            "rastrigin-dims" => ("dimensions", "generation"),
            _ => ("rules", "evaluation"),
        };
        for &n in &sizes {
            let p = match name {
                "onemax-bits" => ga_point::<OneMaxGa>(&onemax(n, 100), (n, n * 100), budget, runs)?,
                "onemax-population" => {
                    ga_point::<OneMaxGa>(&onemax(100, n), (n, 100 * n), budget, runs)?
                }
                "rastrigin-dims" => {
                    ga_point::<RastriginSystem>(&rastrigin(n), (n, 200 * n), budget, runs)?
                }
                _ => fuzzy_point(n, runs)?,
            };
            // Progress: a point takes up to a few seconds.
            eprintln!(
                "sweep {name}: {n} {size}: {:.3} us per {per}",
                p.seconds * 1e6
            );
            points.push(p);
        }
        out.push(Sweep {
            name,
            size,
            per,
            exponent: exponent(&points),
            points,
        });
    }
    Ok(out)
}

/// The sweeps as a Markdown table: one row per point, the exponent on each sweep's first row.
pub fn table(sweeps: &[Sweep]) -> String {
    let mut s =
        String::from("| sweep | size | cost (one thread) | fitted exponent |\n|---|---|---|---|\n");
    for w in sweeps {
        for (i, p) in w.points.iter().enumerate() {
            let exp = if i == 0 {
                format!("{:.2}", w.exponent)
            } else {
                String::new()
            };
            s += &format!(
                "| {} | {} {} | {:.3} us per {} | {} |\n",
                w.name,
                p.size,
                w.size,
                p.seconds * 1e6,
                w.per,
                exp
            );
        }
    }
    s
}

/// Draws the sweeps on log-log axes (base 10, each cost relative to the sweep's smallest size,
/// so that all four share the axes) into a PNG at `path`, the fitted exponent in each label.
pub fn picture(sweeps: &[Sweep], path: &Path) -> Result<()> {
    let labels: Vec<String> = sweeps
        .iter()
        .map(|w| format!("{} (exponent {:.2})", w.name, w.exponent))
        .collect();
    let series: Vec<crate::plot::Series<'_>> = sweeps
        .iter()
        .zip(&labels)
        .enumerate()
        .map(|(i, (w, label))| {
            let (s0, c0) = w.points.first().map_or((1.0, 1.0), |p| (p.size, p.seconds));
            crate::plot::Series {
                label,
                points: w
                    .points
                    .iter()
                    .map(|p| ((p.size / s0).log10(), (p.seconds / c0).log10()))
                    .collect(),
                color: crate::plot::PALETTE[i % crate::plot::PALETTE.len()],
            }
        })
        .collect();
    crate::plot::lines(
        path,
        "Cost against size (log-log; slope = exponent)",
        "log10(size / smallest size)",
        "log10(cost / cost at the smallest size)",
        &series,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_time_per_generation() {
        let exp = Experiment::parse_in(&onemax(64, 20), "sweep", None).unwrap();
        let t = generation_times(exp.build::<OneMaxGa>().unwrap(), 3, 7).unwrap();
        assert_eq!(t.len(), 7, "{t:?}");
        assert!(t.iter().all(|s| s.is_finite() && *s >= 0.0), "{t:?}");
    }

    #[test]
    fn exponent_of_a_power_law() {
        let pts: Vec<Point> = [10.0, 100.0, 1000.0]
            .iter()
            .map(|&s: &f64| Point {
                size: s,
                seconds: 3e-6 * s.powf(1.5),
            })
            .collect();
        assert!((exponent(&pts) - 1.5).abs() < 1e-12);
        assert!(exponent(&pts[..1]).is_nan());
    }
}
