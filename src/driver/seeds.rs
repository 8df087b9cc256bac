//! Many seeds of one experiment: what `animat seeds` does.

use std::path::{Path, PathBuf};

use animat_genomes::Objective;

use super::experiment::Experiment;
use super::run::{RunOptions, Summary, start, thread_pool};
use crate::checkpoint;
use crate::stats::quartiles;
use crate::{Error, Result};

/// Options of a many-seed run.
#[derive(Clone, Debug, Default)]
pub struct SeedsOptions {
    /// The seeds, one run each.
    pub seeds: Vec<u64>,
    /// Total generations of each run (overrides the experiment's).
    pub generations: Option<u64>,
    /// Runs at the same time (0 = one per core); each run uses one thread.
    pub threads: usize,
    /// A score to reach: the summary tells, per seed, the first generation whose best so far
    /// reaches it.
    pub threshold: Option<f64>,
}

/// One generation of a many-seed summary: the generation and, per metric, (q1, median, q3).
pub type Row = (u64, Vec<(f64, f64, f64)>);

/// What a many-seed run found.
#[derive(Clone, Debug)]
pub struct SeedsSummary {
    /// Each seed's run.
    pub runs: Vec<(u64, Summary)>,
    /// The metrics summarised (log fields).
    pub metrics: Vec<String>,
    /// Per generation: the generation and, per metric, (q1, median, q3) across seeds.
    pub table: Vec<Row>,
    /// Per seed: the first generation whose best so far reached the threshold.
    pub reached: Vec<(u64, Option<u64>)>,
    /// Per seed: the best genome's size (`size` in the log) at that generation, if logged.
    pub size_at_threshold: Vec<Option<f64>>,
    /// Per seed: the evaluations done when the threshold was reached (the whole generation's:
    /// what CMA-ES's "evaluations to target" counts).
    pub evaluations_at_threshold: Vec<Option<u64>>,
    /// Per seed: generations whose best score got worse by more than 30 % of the previous one
    /// (the Michigan "sawtooth"), by the evolver's objective (see [`worse_by`]).
    pub drops: Vec<usize>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// Whether `next` is worse than `prev` by more than `share` of `|prev|` for `objective` (a
/// score to maximise that falls, a cost to minimise that rises).
pub fn worse_by(objective: Objective, prev: f64, next: f64, share: f64) -> bool {
    let margin = share * prev.abs();
    margin > 0.0
        && match objective {
            Objective::Maximize => next < prev - margin,
            Objective::Minimize => next > prev + margin,
        }
}

/// Runs `exp` once per seed into `dir/seed-<s>/`, in parallel, then writes `dir/summary.csv`
/// (median and quartiles of every logged number per generation), `dir/seeds.csv` (per seed: final
/// generation, best, digest, generation reaching the threshold) and `dir/summary.png`.
pub fn seeds(exp: &Experiment, dir: &Path, opts: &SeedsOptions) -> Result<SeedsSummary> {
    use rayon::prelude::*;
    let n = opts.seeds.len() as u64;
    crate::limits::option("seeds", n, 1, crate::limits::SEEDS)?;
    super::run::check_generations(opts.generations)?;
    if let Some(t) = opts.threshold
        && !t.is_finite()
    {
        return Err(Error::param("--threshold", t, "a finite number"));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let pool = thread_pool(opts.threads)?;
    let runs: Vec<(u64, Summary)> = pool.install(|| {
        opts.seeds
            .par_iter()
            .map(|&s| {
                let mut e = exp.clone();
                e.seed = s;
                let run_opts = RunOptions {
                    generations: opts.generations,
                    threads: Some(1),
                    stop: None,
                    progress: false,
                };
                start(&e, &dir.join(format!("seed-{s}")), &run_opts).map(|r| (s, r))
            })
            .collect::<Result<Vec<_>>>()
    })?;
    let logs: Vec<Vec<serde_json::Value>> = runs
        .iter()
        .map(|(s, _)| crate::plot::read_log(&dir.join(format!("seed-{s}"))))
        .collect::<Result<_>>()?;
    // The evaluations so far are summarised too (evaluations to a target, with `compare
    // --each-end`).
    let skip = ["generation", "seconds", "trial", "std"];
    let metrics: Vec<String> = logs
        .first()
        .and_then(|l| l.first())
        .and_then(|v| v.as_object())
        .map(|o| {
            o.keys()
                .filter(|k| !skip.contains(&k.as_str()))
                .cloned()
                .collect()
        })
        .unwrap_or_default();
    // A learner's best, mean and worst are its trial's reward again.
    let metrics: Vec<String> = if metrics.iter().any(|m| m == "reward") {
        metrics
            .into_iter()
            .filter(|m| !["best", "mean", "worst"].contains(&m.as_str()))
            .collect()
    } else {
        metrics
    };
    let generations = logs.iter().map(|l| l.len()).min().unwrap_or(0);
    let mut table = Vec::with_capacity(generations);
    for g in 0..generations {
        let gen_no = logs[0][g]["generation"].as_u64().unwrap_or(g as u64);
        let cells: Vec<(f64, f64, f64)> = metrics
            .iter()
            .map(|m| {
                let [q1, med, q3] =
                    quartiles(logs.iter().filter_map(|l| l[g][m].as_f64()).collect());
                (q1, med, q3)
            })
            .collect();
        table.push((gen_no, cells));
    }
    let objective = exp.system.objective()?;
    let minimize = objective == Objective::Minimize;
    let reached = runs
        .iter()
        .zip(&logs)
        .map(|((s, _), l)| {
            let g = opts.threshold.and_then(|t| {
                l.iter().find_map(|v| {
                    let b = v["best_so_far"].as_f64()?;
                    let ok = if minimize { b <= t } else { b >= t };
                    ok.then(|| v["generation"].as_u64()).flatten()
                })
            });
            (*s, g)
        })
        .collect::<Vec<_>>();
    let size_at_threshold: Vec<Option<f64>> = reached
        .iter()
        .zip(&logs)
        .map(|((_, g), l)| {
            g.and_then(|g| l.iter().find(|v| v["generation"].as_u64() == Some(g))?["size"].as_f64())
        })
        .collect();

    let evaluations_at_threshold: Vec<Option<u64>> = reached
        .iter()
        .zip(&logs)
        .map(|((_, g), l)| {
            g.and_then(|g| {
                l.iter().find(|v| v["generation"].as_u64() == Some(g))?["evaluations"].as_u64()
            })
        })
        .collect();
    let drops: Vec<usize> = logs
        .iter()
        .map(|l| {
            let b: Vec<f64> = l.iter().filter_map(|v| v["best"].as_f64()).collect();
            b.windows(2)
                .filter(|w| worse_by(objective, w[0], w[1], 0.3))
                .count()
        })
        .collect();
    let mut csv = String::from("generation");
    for m in &metrics {
        csv.push_str(&format!(",{m}_q1,{m}_median,{m}_q3"));
    }
    csv.push('\n');
    for (g, cells) in &table {
        csv.push_str(&g.to_string());
        for (a, b, c) in cells {
            csv.push_str(&format!(",{a:?},{b:?},{c:?}"));
        }
        csv.push('\n');
    }
    let summary_csv = dir.join("summary.csv");
    checkpoint::write_atomic(&summary_csv, csv.as_bytes())?;
    let mut seeds_csv = String::from(
        "seed,generation,best,reached_threshold_at,size_at_threshold,drops_30,digest,evaluations,evaluations_at_threshold\n",
    );
    for (((((s, r), (_, g)), z), d), e) in runs
        .iter()
        .zip(&reached)
        .zip(&size_at_threshold)
        .zip(&drops)
        .zip(&evaluations_at_threshold)
    {
        seeds_csv.push_str(&format!(
            "{s},{},{:?},{},{},{d},{},{},{}\n",
            r.generation,
            r.best,
            g.map_or(String::new(), |g| g.to_string()),
            z.map_or(String::new(), |z| z.to_string()),
            r.digest,
            r.evaluations,
            e.map_or(String::new(), |e| e.to_string()),
        ));
    }
    let seeds_path = dir.join("seeds.csv");
    checkpoint::write_atomic(&seeds_path, seeds_csv.as_bytes())?;

    let main = if metrics.iter().any(|m| m == "reward") {
        "reward"
    } else {
        "best"
    };
    let mut files = vec![summary_csv, seeds_path];
    if let Some(k) = metrics.iter().position(|m| m == main) {
        let p = dir.join("summary.png");
        let rows: Vec<(f64, [f64; 3])> = table
            .iter()
            .map(|(g, c)| (*g as f64, [c[k].0, c[k].1, c[k].2]))
            .collect();
        let one_score = logs
            .iter()
            .all(|l| crate::plot::one_score_per_generation(l));
        crate::plot::quartiles(
            &p,
            &format!("{main} over {} seeds: median and quartiles", runs.len()),
            "generation",
            main,
            &rows,
            one_score,
        )?;
        files.push(p);
    }
    Ok(SeedsSummary {
        runs,
        metrics,
        table,
        reached,
        size_at_threshold,
        evaluations_at_threshold,
        drops,
        files,
    })
}

/// The seeds `first`, `first + 1`, ... (`seeds` of them), or an error naming `--seeds` when it is
/// not from 1 to [`limits::SEEDS`](crate::limits::SEEDS), or both options when the last seed
/// would pass `u64::MAX`.
pub fn seed_range(first: u64, seeds: u64) -> Result<Vec<u64>> {
    crate::limits::option("seeds", seeds, 1, crate::limits::SEEDS)?;
    let last = first.checked_add(seeds - 1).ok_or_else(|| {
        Error::Other(format!(
            "--first {first} --seeds {seeds}: the seeds would pass {} (the largest seed)",
            u64::MAX
        ))
    })?;
    Ok((first..=last).collect())
}
