//! Evolved FQL controllers in the obstacle course, the four settings on one budget:
//! evolution alone (`obstacle-evolved.toml`), learning alone (`obstacle-fql-1050.toml`),
//! Baldwinian (`obstacle-baldwin.toml`) and Lamarckian (`obstacle-lamarck.toml`), each run for
//! seeds 1..=N with `animat seeds` (`run::many`) into `OUT/<file stem>/`.
//!
//! `cargo run --release --example obstacle_settings -- OUT [SEEDS]` (SEEDS defaults to 10)
//!
//! Then, at the budgets where the GA ends a generation (simulated steps = lives x trials x
//! steps), per setting and over seeds (median and quartiles):
//!
//! * the GA settings: the generation's champion re-scored on `fresh_lives` fresh lives (the log's
//!   `fresh_reward` and `fresh_collisions`, medians over those lives), and the population's mean
//!   score;
//! * learning alone: the median reward and collisions of the `fresh_lives` trials that end at
//!   that budget, and at the end its final controller (the last checkpoint's q-table) lives as
//!   many fresh trials (seeds from a copy of the run's generator, as the GA's fresh lives).
//!
//! Writes `OUT/settings.csv`, `OUT/reward-steps.png`, `OUT/collisions-steps.png`, and prints a
//! Markdown table.

use std::path::{Path, PathBuf};
use std::time::Instant;

use animat::arenas::ObstacleCourse;
use animat::driver::experiment::Experiment;
use animat::driver::seeds::{self, SeedsOptions};
use animat::learn::{Fql, LearnerEvolver};
use animat::plot::{MedianBand, bands, read_log};
use animat::stats::median;
use animat::stats::quartiles;
use animat::system::System;
use animat::system::obstacle::ObstacleFql;
use animat::system::obstacle_ga::{EvolvedObstacleFql, Outcome, fresh_seeds};
use plotters::style::RGBColor;

/// The settings: label, experiment file, colour.
const SETTINGS: [(&str, &str, RGBColor); 4] = [
    (
        "evolution alone",
        "obstacle-evolved.toml",
        RGBColor(120, 120, 120),
    ),
    (
        "learning alone",
        "obstacle-fql-1050.toml",
        RGBColor(0, 150, 70),
    ),
    ("Baldwinian", "obstacle-baldwin.toml", RGBColor(0, 90, 200)),
    ("Lamarckian", "obstacle-lamarck.toml", RGBColor(210, 60, 30)),
];

/// Learning alone's evolver.
type FqlRun = LearnerEvolver<Fql, ObstacleCourse>;

/// One budget point over seeds: (steps, reward, collisions, population mean), each as
/// [first quartile, median, third quartile].
type Row = (f64, [f64; 3], [f64; 3], [f64; 3]);

/// Per seed, per budget point: (steps, reward, collisions, population mean or NaN).
type Curve = Vec<(f64, f64, f64, f64)>;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> animat::Result<()> {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "runs/obstacle-settings".into()),
    );
    let n: u64 = match args.next() {
        None => 10,
        Some(a) => a
            .parse()
            .map_err(|_| animat::Error::Other(format!("SEEDS = {a}: expected a whole number")))?,
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    let seeds: Vec<u64> = (1..=n).collect();

    // The GA's budget points (lives so far after each generation) and its lives' length, from
    // the Baldwinian file; the three GA files share them.
    let ga_exp = Experiment::load(&root.join("obstacle-baldwin.toml"))?;
    let c = ga_exp
        .config::<EvolvedObstacleFql>()
        .ok_or_else(|| animat::Error::Other("obstacle-baldwin.toml: not obstacle-ga-fql".into()))?;
    let (trials, steps) = (c.problem.trials, c.robot.steps as u64);
    let lives = c.problem.fresh_lives.max(1);

    let mut curves: Vec<Vec<Curve>> = Vec::new();
    let mut finals: Vec<Vec<Vec<Outcome>>> = Vec::new();
    let mut budget: Vec<u64> = Vec::new();
    for (label, file, _) in SETTINGS {
        let t0 = Instant::now();
        eprintln!("{label} ({file}): {n} seeds ...");
        let exp = Experiment::load(&root.join(file))?;
        let stem = file.trim_end_matches(".toml");
        let dir = out.join(stem);
        seeds::seeds(
            &exp,
            &dir,
            &SeedsOptions {
                seeds: seeds.clone(),
                ..SeedsOptions::default()
            },
        )?;
        let mut per_seed = Vec::new();
        let mut fresh = Vec::new();
        for &s in &seeds {
            let seed_dir = dir.join(format!("seed-{s}"));
            let log = read_log(&seed_dir)?;
            let num = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap_or(f64::NAN);
            if exp.system.kind() == ObstacleFql::KIND {
                // One line per trial: the `lives` trials ending at each of the GA's budgets.
                let rows = log.iter().map(|v| (num(v, "reward"), num(v, "collisions")));
                let rows: Vec<(f64, f64)> = rows.collect();
                let curve = budget
                    .iter()
                    .map(|&b| {
                        let end = (b / steps) as usize;
                        let window =
                            &rows[end.saturating_sub(lives).min(rows.len())..end.min(rows.len())];
                        (
                            b as f64,
                            median(window.iter().map(|r| r.0).collect()),
                            median(window.iter().map(|r| r.1).collect()),
                            f64::NAN,
                        )
                    })
                    .collect();
                per_seed.push(curve);
                fresh.push(final_trials(&exp, &seed_dir, lives)?);
            } else {
                let curve: Curve = log
                    .iter()
                    .map(|v| {
                        (
                            num(v, "evaluations") * (trials * steps) as f64,
                            num(v, "fresh_reward"),
                            num(v, "fresh_collisions"),
                            num(v, "mean"),
                        )
                    })
                    .collect();
                if budget.is_empty() {
                    budget = curve.iter().map(|p| p.0 as u64).collect();
                }
                per_seed.push(curve);
            }
        }
        curves.push(per_seed);
        finals.push(fresh);
        eprintln!("  done in {:.1} s", t0.elapsed().as_secs_f64());
    }

    // Quartiles over seeds at each budget point.
    let table: Vec<Vec<Row>> = curves
        .iter()
        .map(|per_seed| {
            (0..per_seed.iter().map(Vec::len).min().unwrap_or(0))
                .map(|k| {
                    let col = |f: fn(&(f64, f64, f64, f64)) -> f64| {
                        quartiles(per_seed.iter().map(|c| f(&c[k])).collect())
                    };
                    (per_seed[0][k].0, col(|p| p.1), col(|p| p.2), col(|p| p.3))
                })
                .collect()
        })
        .collect();

    let mut csv = String::from(
        "setting,steps,reward_q1,reward_median,reward_q3,collisions_q1,collisions_median,collisions_q3,mean_q1,mean_median,mean_q3\n",
    );
    for ((label, _, _), rows) in SETTINGS.iter().zip(&table) {
        for (x, r, c, m) in rows {
            csv.push_str(&format!(
                "{label},{x},{},{},{},{},{},{},{},{},{}\n",
                r[0], r[1], r[2], c[0], c[1], c[2], m[0], m[1], m[2]
            ));
        }
    }
    std::fs::create_dir_all(&out).map_err(|e| animat::Error::io(out.clone(), e))?;
    let csv_path = out.join("settings.csv");
    std::fs::write(&csv_path, csv).map_err(|e| animat::Error::io(csv_path.clone(), e))?;

    let picture = |name: &str, what: &str, pick: fn(&Row) -> [f64; 3]| {
        let series: Vec<MedianBand<'_>> = SETTINGS
            .iter()
            .zip(&table)
            .map(|((label, _, color), rows)| MedianBand {
                label,
                color: *color,
                rows: rows.iter().map(|r| (r.0, pick(r))).collect(),
            })
            .collect();
        bands(
            &out.join(name),
            &format!("{what} of the controller, {n} seeds: median (thick), quartiles (thin)"),
            "simulated steps",
            what,
            &series,
        )
    };
    picture("reward-steps.png", "last-trial reward", |r| r.1)?;
    picture("collisions-steps.png", "last-trial collisions", |r| r.2)?;

    println!("| simulated steps | setting | reward | collisions | population mean |");
    println!("|---|---|---|---|---|");
    let q = |v: [f64; 3]| {
        if v[1].is_nan() {
            "-".to_string()
        } else {
            format!("{:.1} [{:.1}, {:.1}]", v[1], v[0], v[2])
        }
    };
    let points = table.first().map_or(0, Vec::len);
    for k in [0, points / 2, points.saturating_sub(1)] {
        for ((label, _, _), rows) in SETTINGS.iter().zip(&table) {
            if let Some((x, r, c, m)) = rows.get(k) {
                println!("| {x} | {label} | {} | {} | {} |", q(*r), q(*c), q(*m));
            }
        }
    }
    for ((label, _, _), fresh) in SETTINGS.iter().zip(&finals) {
        if fresh.is_empty() {
            continue;
        }
        let r = quartiles(
            fresh
                .iter()
                .map(|f| median(f.iter().map(|o| o.reward).collect()))
                .collect(),
        );
        let c = quartiles(
            fresh
                .iter()
                .map(|f| median(f.iter().map(|o| o.collisions).collect()))
                .collect(),
        );
        println!(
            "\n{label}, final controller on {lives} fresh trials (median per seed, then over seeds): reward {}, collisions {}",
            q(r),
            q(c)
        );
    }
    println!(
        "\nwrote {}, reward-steps.png, collisions-steps.png",
        csv_path.display()
    );
    Ok(())
}

/// `lives` fresh trials of a learning-alone run's final controller (its last checkpoint's
/// learner, trial number one past the run's), seeds from a copy of the run's generator.
fn final_trials(exp: &Experiment, dir: &Path, lives: usize) -> animat::Result<Vec<Outcome>> {
    let run = exp.build::<ObstacleFql>()?;
    let (path, _, _) = animat::checkpoint::newest_good(&dir.join("checkpoints"))?;
    let state = animat::executor::load_state::<FqlRun>(&path, ObstacleFql::KIND)?;
    fresh_seeds(&state.rng, lives)
        .into_iter()
        .map(|seed| {
            let mut learner = state.evolver.learner.clone();
            let (episode, counters) = run.trial(&mut learner, state.generation + 1, seed)?;
            Ok(Outcome::of(&episode, &counters))
        })
        .collect()
}
