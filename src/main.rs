//! The `animat` command line.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use animat::driver::bench::{self, BenchOptions};
use animat::driver::compare::{CompareOptions, Method};
use animat::driver::islands::refuse_ranks;
use animat::driver::seeds::{Row, seed_range};
use animat::driver::{self, Registry, RunOptions, SeedsOptions, SeedsSummary, Summary};
use animat::executor::Stopped;
use animat::stats::quartiles;
use animat::{Error, Result};
use clap::{Parser, Subcommand};

/// Evolve and teach fuzzy controllers.
#[derive(Parser, Debug)]
#[command(name = "animat", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Seconds a run may take, after a stop signal (Ctrl-C, SIGTERM), to end its generation and
    /// write its checkpoint before it exits without them (a second signal exits at once).
    #[arg(long, global = true, default_value_t = 60.0, value_name = "SECONDS", value_parser = finite)]
    stop_grace: f64,
}

/// A real number given on the command line: refused unless finite (`nan`, `inf` and numbers
/// beyond the largest double are not), so that no option passes a NaN on.
fn finite(s: &str) -> std::result::Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(x) => Err(format!("{x} is not a finite number")),
        Err(e) => Err(format!("`{s}` is not a number ({e})")),
    }
}

/// `--stop-grace`, set once in `main`.
static STOP_GRACE: std::sync::OnceLock<f64> = std::sync::OnceLock::new();

#[derive(Subcommand, Debug)]
enum Command {
    /// Run an experiment file; writes DIR/log.jsonl, DIR/checkpoints/ and DIR/best.json.
    Run {
        /// The experiment (TOML).
        file: PathBuf,
        /// The run folder (default: runs/<name>-seed<seed>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// The seed (overrides the file's).
        #[arg(long)]
        seed: Option<u64>,
        /// Worker threads (0 = all cores); results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Total generations (overrides the file's).
        #[arg(long)]
        generations: Option<u64>,
    },
    /// Run an experiment once per seed, in parallel; writes DIR/seed-<s>/, DIR/summary.csv,
    /// DIR/seeds.csv and DIR/summary.png.
    Seeds {
        /// The experiment (TOML).
        file: PathBuf,
        /// How many seeds.
        #[arg(long, default_value_t = 10)]
        seeds: u64,
        /// The first seed (the seeds are FIRST, FIRST+1, ...).
        #[arg(long, default_value_t = 1)]
        first: u64,
        /// The folder (default: runs/<name>-seeds).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Total generations of each run (overrides the file's).
        #[arg(long)]
        generations: Option<u64>,
        /// Runs at the same time (0 = one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Report the first generation each run's best so far reaches this.
        #[arg(long, value_parser = finite)]
        threshold: Option<f64>,
    },
    /// Compare methods over seeds: per logged number one picture of every method's median and
    /// quartiles (OUT/compare-<metric>.png), and every pair of methods at the last generation
    /// (and each --at) tested (median difference, Mann-Whitney U, p, Holm's p, A12), printed and
    /// in OUT/compare.csv. A method is a seeds folder or an experiment file, run first once per
    /// seed into OUT/<label>/.
    Compare {
        /// The methods, each `[LABEL=]PATH`: a seeds folder or an experiment (TOML).
        methods: Vec<String>,
        /// A logged number (a column of summary.csv without its _median suffix); repeatable.
        #[arg(long, required = true)]
        metric: Vec<String>,
        /// The folder of the pictures (and of the runs of experiment files).
        #[arg(long)]
        out: PathBuf,
        /// How many seeds for experiment files.
        #[arg(long, default_value_t = 30)]
        seeds: u64,
        /// The first seed (the seeds are FIRST, FIRST+1, ...).
        #[arg(long, default_value_t = 1)]
        first: u64,
        /// Total generations of each run of an experiment file (overrides the file's).
        #[arg(long)]
        generations: Option<u64>,
        /// Runs at the same time (0 = one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Test every pair of methods at this generation (trial) too, besides the last;
        /// repeatable.
        #[arg(long)]
        at: Vec<u64>,
        /// At the end, test each run at its own last logged value, not at the last generation
        /// every run reached (for runs that stop at a target or converge: evaluations to 1e-8).
        #[arg(long)]
        each_end: bool,
        /// Draw generation g at g * X_SCALE (e.g. 40 walking cycles per hip trial).
        #[arg(long, default_value_t = 1.0, value_parser = finite)]
        x_scale: f64,
        /// The x axis's label.
        #[arg(long, default_value = "generation")]
        x_label: String,
        /// The title (default: the metric).
        #[arg(long)]
        title: Option<String>,
        /// Draw each metric's per-step columns (METRIC.1, METRIC.2, ...: the hip trials' walking
        /// cycles) joined over the generations, into OUT/compare-<metric>-per-step.png.
        #[arg(long)]
        per_step: bool,
    },
    /// Continue a run from its newest good checkpoint.
    Resume {
        /// The run folder.
        dir: PathBuf,
        /// Total generations to reach (counted from the start of the run).
        #[arg(long)]
        generations: Option<u64>,
        /// Worker threads (0 = all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Print the generation, best score and digest of a run folder or checkpoint file.
    Inspect {
        /// A run folder or a checkpoint file.
        path: PathBuf,
    },
    /// Draw the pictures of a run folder (finished or checkpointed): DIR/fitness.png, ...
    Plot {
        /// The run folder.
        dir: PathBuf,
    },
    /// Fuzzy controllers: evaluate and convert.
    Fis {
        #[command(subcommand)]
        command: FisCommand,
    },
    /// Identify a first-order TSK model from data (subtractive clustering or a grid, then
    /// hybrid learning); prints the rules and the train/check/test VAF and RMSE, saves
    /// DIR/model.fis, DIR/model.json, DIR/fit.csv and the pictures mfs.png, model-check.png and
    /// rmse.png (the run folder also holds the log and checkpoints).
    Identify(IdentifyArgs),
    /// Measure the shipped benchmark workloads.
    Bench {
        /// One JSON object per line: workload, per_sec, unit (and the runs).
        #[arg(long)]
        json: bool,
        /// Timed runs per workload (after one warm-up run).
        #[arg(long, default_value_t = 5)]
        runs: usize,
        /// Worker threads for the GA workloads (0 = all cores).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// The baselines' fuzzy inputs (a CSV whose header names the controller's inputs);
        /// without it, 100 000 rows drawn from a seeded generator.
        #[arg(long)]
        fuzzy_inputs: Option<PathBuf>,
        /// Only these workloads (comma-separated).
        #[arg(long, value_delimiter = ',')]
        only: Vec<String>,
        /// Instead of the workloads: how the cost grows with the work (OneMax over length and
        /// population, Rastrigin over dimension, the controller over rules): a table, the fitted
        /// exponents and a log-log picture. Quick (under a minute) unless --full. Always on one
        /// thread.
        #[arg(long)]
        sweep: bool,
        /// The long cases too (whole TSK fits of 10 000 and 100 000 samples, the walker's PGRL
        /// run, ...: several minutes); with --sweep, the whole range (OneMax to 100 000 bits and
        /// 10 000 individuals, Rastrigin to 1 000 dimensions, the controller to 400 rules).
        #[arg(long)]
        full: bool,
        /// With --sweep: where the log-log picture goes.
        #[arg(long, default_value = "bench-sweep.png", requires = "sweep")]
        picture: PathBuf,
    },
}

#[derive(Subcommand, Debug)]
enum FisCommand {
    /// Evaluate a .fis or .fll controller on a CSV of inputs (header = input names; other
    /// columns are ignored).
    Eval {
        /// The controller.
        controller: PathBuf,
        /// The inputs.
        inputs: PathBuf,
        /// Write the outputs here instead of stdout.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Convert between .fis, .fll and .fcl (by extension; .fcl is written only).
    Convert {
        /// The controller to read (.fis or .fll).
        input: PathBuf,
        /// The file to write (.fis, .fll or .fcl).
        output: PathBuf,
    },
}

fn print_summary(s: &Summary) {
    if s.secondary {
        // An MPI rank other than 0: rank 0 prints the run's summary.
        return;
    }
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(g) = s.resumed_from {
        println!("resumed from generation {g}");
    }
    for k in &s.skipped {
        eprintln!("warning: skipped damaged checkpoint (kept as *.damaged): {k}");
    }
    let why = match s.stopped {
        Stopped::Generations => "generation limit",
        Stopped::Target => "target reached",
        Stopped::Converged => "converged",
        Stopped::Signal => "stopped by signal",
        Stopped::Never => "finished",
    };
    println!("generation: {} ({why})", s.generation);
    println!("best: {}", s.best);
    println!("evaluations: {}", s.evaluations);
    println!("seconds: {:.3}", s.seconds);
    if s.islands.is_empty() {
        println!("digest: {}", s.digest);
        println!(
            "results: {0}/log.jsonl, {0}/best.json, {0}/checkpoints/",
            s.dir.display()
        );
    } else {
        // One line per island, in island order.
        for i in &s.islands {
            println!(
                "island {}: best {}, evaluations {}; median µs per generation: step {:.0}, \
                 sync {:.0}; per migration round {:.0}",
                i.island, i.best, i.evaluations, i.step_us, i.sync_us, i.migration_us
            );
        }
        for i in &s.islands {
            println!("digest: {}", i.digest);
        }
        println!(
            "results: {0}/log.jsonl, {0}/best.json, {0}/islands/<i>/",
            s.dir.display()
        );
    }
    for p in &s.pictures {
        println!("picture: {}", p.display());
    }
    if s.stopped == Stopped::Signal {
        println!("continue with: animat resume {}", s.dir.display());
    }
}

fn print_seeds(m: &SeedsSummary) {
    println!(
        "{} runs; median [first quartile, third quartile] across seeds:",
        m.runs.len()
    );
    let n = m.table.len();
    let window = (n / 10).clamp(1, 10);
    for (k, name) in m.metrics.iter().enumerate() {
        let mean_median = |rows: &[Row]| {
            let v: Vec<f64> = rows.iter().map(|r| r.1[k].1).collect();
            v.iter().sum::<f64>() / v.len().max(1) as f64
        };
        if let (Some(first), Some(last)) = (m.table.first(), m.table.last()) {
            let (a, b, c) = first.1[k];
            let (d, e, f) = last.1[k];
            println!(
                "  {name:<12} generation {}: {b:.4} [{a:.4}, {c:.4}]   generation {}: {e:.4} [{d:.4}, {f:.4}]   mean of medians, first {window}: {:.4}, last {window}: {:.4}",
                first.0,
                last.0,
                mean_median(&m.table[..window]),
                mean_median(&m.table[n - window..])
            );
        }
    }
    let reached: Vec<u64> = m.reached.iter().filter_map(|r| r.1).collect();
    if m.reached.iter().any(|r| r.1.is_some()) || !reached.is_empty() {
        let [q1, med, q3] = quartiles(reached.iter().map(|&g| g as f64).collect());
        println!(
            "  threshold reached by {}/{} runs; generation median {med} [{q1}, {q3}]",
            reached.len(),
            m.reached.len(),
        );
        let evals: Vec<f64> = m
            .evaluations_at_threshold
            .iter()
            .flatten()
            .map(|&e| e as f64)
            .collect();
        if !evals.is_empty() {
            let [q1, med, q3] = quartiles(evals);
            println!("  evaluations when reaching it: median {med} [{q1}, {q3}]");
        }
    }
    let sizes: Vec<f64> = m.size_at_threshold.iter().flatten().copied().collect();
    if !sizes.is_empty() {
        let [q1, med, q3] = quartiles(sizes);
        println!("  best rule-set size when reaching it: median {med} [{q1}, {q3}]");
    }
    let [q1, med, q3] = quartiles(m.drops.iter().map(|&x| x as f64).collect());
    println!("  generations whose best fell by more than 30 %: median {med} [{q1}, {q3}]");
    for f in &m.files {
        println!("wrote {}", f.display());
    }
}

/// The flag a stop signal raises. SIGINT (Ctrl-C), SIGTERM and SIGHUP alike: the first asks the
/// run to end its generation, write a checkpoint and exit with status 130; a second, or the
/// `--stop-grace` time passing first (a generation that does not end), exits at once with
/// status 130, and a resume continues from the last checkpoint written.
fn stop_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let grace = *STOP_GRACE.get().unwrap_or(&60.0);
    // If a handler cannot be installed the run still works; a signal then just kills it.
    let _ = ctrlc::set_handler(move || {
        if f.swap(true, Ordering::SeqCst) {
            eprintln!("second stop signal: exiting now, without a checkpoint of this generation");
            std::process::exit(130);
        }
        eprintln!(
            "\nstopping after this generation (a second Ctrl-C or SIGTERM exits at once; so \
             does the generation not ending within --stop-grace {grace} s)"
        );
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_secs_f64(grace));
            eprintln!(
                "the generation did not end within --stop-grace {grace} s of the stop signal: \
                 exiting now; a resume continues from the last checkpoint written"
            );
            std::process::exit(130);
        });
    });
    flag
}

fn write_out(path: Option<&Path>, text: &str) -> Result<()> {
    match path {
        Some(p) => animat::checkpoint::write_atomic(p, text.as_bytes()).map_err(Error::from),
        None => {
            use std::io::Write;
            std::io::stdout()
                .write_all(text.as_bytes())
                .map_err(|e| Error::io("<stdout>", e))
        }
    }
}

/// The exit status of a run: 130 when it was stopped by a signal.
fn status(stopped: Stopped) -> ExitCode {
    if stopped == Stopped::Signal {
        ExitCode::from(130)
    } else {
        ExitCode::SUCCESS
    }
}

fn main_inner(cli: Cli) -> Result<ExitCode> {
    let registry = Registry::builtin();
    let interactive = |generations, threads| RunOptions {
        generations,
        threads,
        stop: Some(stop_flag()),
        progress: true,
    };
    match cli.command {
        Command::Run {
            file,
            out,
            seed,
            threads,
            generations,
        } => {
            let mut exp = driver::run::load_to_run(&registry, &file)?;
            if let Some(s) = seed {
                exp.seed = s;
            }
            let dir = out.unwrap_or_else(|| {
                PathBuf::from("runs").join(format!("{}-seed{}", exp.name, exp.seed))
            });
            let s = driver::start(&exp, &dir, &interactive(generations, threads))?;
            print_summary(&s);
            Ok(status(s.stopped))
        }
        Command::Seeds {
            file,
            seeds,
            first,
            out,
            generations,
            threads,
            threshold,
        } => {
            refuse_ranks(&format!("animat seeds {}", file.display()))?;
            let exp = registry.load(&file)?;
            let dir =
                out.unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-seeds", exp.name)));
            let opts = SeedsOptions {
                seeds: seed_range(first, seeds)?,
                generations,
                threads,
                threshold,
            };
            print_seeds(&driver::seeds(&exp, &dir, &opts)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Resume {
            dir,
            generations,
            threads,
        } => {
            let s = driver::resume(&registry, &dir, &interactive(generations, threads))?;
            print_summary(&s);
            Ok(status(s.stopped))
        }
        Command::Inspect { path } => print_inspection(&driver::inspect(&registry, &path)?),
        Command::Compare {
            methods,
            metric,
            out,
            seeds,
            first,
            generations,
            threads,
            x_scale,
            x_label,
            title,
            per_step,
            at,
            each_end,
        } => {
            refuse_ranks("animat compare")?;
            let methods = methods
                .iter()
                .map(|m| Method::parse(&registry, m))
                .collect::<Result<Vec<_>>>()?;
            let opts = CompareOptions {
                metrics: metric,
                x_scale,
                x_label,
                title,
                per_step,
                at,
                each_end,
                runs: SeedsOptions {
                    seeds: seed_range(first, seeds)?,
                    generations,
                    threads,
                    threshold: None,
                },
            };
            let c =
                driver::compare::compare(&registry, &methods, &opts, &out, |m| eprintln!("{m}"))?;
            print_compared(&c, per_step);
            Ok(ExitCode::SUCCESS)
        }
        Command::Plot { dir } => {
            for p in driver::pictures(&registry, &dir)? {
                println!("wrote {}", p.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Fis { command } => match command {
            FisCommand::Eval {
                controller,
                inputs,
                out,
            } => {
                write_out(out.as_deref(), &driver::fis::eval(&controller, &inputs)?)?;
                Ok(ExitCode::SUCCESS)
            }
            FisCommand::Convert { input, output } => {
                let lost = driver::fis::convert(&input, &output)?;
                eprintln!("wrote {}", output.display());
                if !lost.is_empty() {
                    eprintln!(
                        "warning: {} does not carry every setting of {}:",
                        output.display(),
                        input.display()
                    );
                    for l in lost {
                        eprintln!("  {l}");
                    }
                }
                Ok(ExitCode::SUCCESS)
            }
        },
        Command::Identify(args) => identify(args),
        Command::Bench {
            json,
            runs,
            threads,
            fuzzy_inputs,
            only,
            sweep,
            full,
            picture,
        } => {
            if sweep {
                let sweeps = driver::run::thread_pool(threads)?
                    .install(|| driver::sweep::run(full, runs))?;
                if json {
                    for w in &sweeps {
                        println!(
                            "{}",
                            serde_json::to_string(w).map_err(|e| Error::Other(e.to_string()))?
                        );
                    }
                } else {
                    print!("{}", driver::sweep::table(&sweeps));
                }
                driver::sweep::picture(&sweeps, &picture)?;
                eprintln!("picture: {}", picture.display());
                return Ok(ExitCode::SUCCESS);
            }
            let opts = BenchOptions {
                runs,
                threads,
                only,
                full,
                fuzzy_inputs,
            };
            bench::run(&registry, &opts, |m| report(m, json))?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn print_inspection(i: &driver::Inspection) -> Result<ExitCode> {
    for k in &i.skipped {
        eprintln!("warning: skipped damaged checkpoint: {k}");
    }
    if i.islands.is_empty() {
        println!("checkpoint: {}", i.path.display());
        println!("kind: {}", i.header.kind);
        println!("generation: {}", i.header.generation);
        println!("best: {}", i.header.best);
        println!("digest: {}", i.digest);
    } else {
        println!("kind: {}", i.header.kind);
        println!("generation: {}", i.header.generation);
        println!("islands: {}", i.islands.len());
        for c in &i.islands {
            println!(
                "island {}: {} (best {})",
                c.island,
                c.path.display(),
                c.header.best
            );
        }
        // One digest line per island, in island order.
        for c in &i.islands {
            println!("digest: {}", c.digest);
        }
    }
    if let Some(p) = &i.problem {
        eprintln!("error: a resume could not continue from it: {p}");
        return Ok(ExitCode::FAILURE);
    }
    if !i.decoded {
        println!(
            "payload: not decoded (no experiment.toml beside it); only the checksum was verified"
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn print_compared(c: &driver::compare::Compared, per_step: bool) {
    println!("median [first quartile, third quartile] across seeds:");
    let x = if per_step { "step" } else { "generation" };
    for (label, metric, rows) in &c.rows {
        if let (Some(a), Some(z)) = (rows.first(), rows.last()) {
            let f = |r: &(f64, [f64; 3])| format!("{:.4} [{:.4}, {:.4}]", r.1[1], r.1[0], r.1[2]);
            println!(
                "  {label:<24} {metric:<14} {x} {}: {}   {x} {}: {}",
                a.0,
                f(a),
                z.0,
                f(z)
            );
        }
    }
    for (label, metric, why) in &c.skipped {
        println!("  {label:<24} {metric:<14} left out of its picture ({why})");
    }
    for (label, why) in &c.untested {
        println!("  {label:<24} left out of the tests ({why})");
    }
    if !c.pairs.is_empty() {
        println!(
            "pairs (two-sided Mann-Whitney U of A against B; Holm's p over the pairs of one \
             metric and generation; A12 = P(A > B), ties one half):"
        );
        println!(
            "  {:<14} {:>10}  {:<20} {:<20} {:>7} {:>10} {:>10} {:>8} {:>9} {:>9} {:>6}",
            "metric", "generation", "A", "B", "n", "median A", "A - B", "U", "p", "Holm p", "A12"
        );
    }
    for t in &c.pairs {
        println!(
            "  {:<14} {:>10}  {:<20} {:<20} {:>7} {:>10.4} {:>10.4} {:>8} {:>9.2e} {:>9.2e} {:>6.3}",
            t.metric,
            if t.generation == t.generation_b {
                t.generation.to_string()
            } else {
                format!("{}/{}", t.generation, t.generation_b)
            },
            t.a,
            t.b,
            format!("{}/{}", t.n.0, t.n.1),
            t.quartiles_a[1],
            t.median_difference,
            t.test.u,
            t.test.p,
            t.p_holm,
            t.a12
        );
    }
    for p in &c.files {
        println!("wrote {}", p.display());
    }
}

/// The arguments of `animat identify`.
#[derive(clap::Args, Debug)]
struct IdentifyArgs {
    /// The training data (CSV with a header).
    data: PathBuf,
    /// Input columns (names or 1-based numbers, comma-separated).
    #[arg(long)]
    inputs: String,
    /// Output columns (names or 1-based numbers, comma-separated).
    #[arg(long)]
    outputs: String,
    /// Check data (same columns): the best epoch is chosen on it.
    #[arg(long)]
    check: Option<PathBuf>,
    /// Test data (same columns): measured on the chosen model only, never used to choose.
    #[arg(long)]
    test: Option<PathBuf>,
    /// Subtractive clustering radius (unit hypercube).
    #[arg(long, default_value_t = 0.5, value_parser = finite)]
    radius: f64,
    /// Squash factor (r_b = squash * radius).
    #[arg(long, default_value_t = 1.5, value_parser = finite)]
    squash: f64,
    /// A grid partition with this many membership functions per input instead of clustering.
    #[arg(long)]
    grid: Option<usize>,
    /// Membership functions: gauss or bell (default: gauss for clustering, bell for a grid).
    #[arg(long)]
    mf: Option<String>,
    /// Ridge of the consequents' least squares.
    #[arg(long, default_value_t = 1e-6, value_parser = finite)]
    ridge: f64,
    /// Initial step size of the premise gradient step (MATLAB: 0.01).
    #[arg(long, default_value_t = 0.01, value_parser = finite)]
    step_size: f64,
    /// Epochs of hybrid learning.
    #[arg(long, default_value_t = 10)]
    epochs: u64,
    /// Error goal: stop when the RMSE (on the check data when given) reaches it.
    #[arg(long, value_parser = finite)]
    goal: Option<f64>,
    /// Outputs of row t+K against inputs of row t (1 = one step ahead).
    #[arg(long, default_value_t = 0)]
    lag: usize,
    /// The run folder (default: runs/identify-<data file name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Steps one epoch may take (as an experiment's `[budget] work`): an identification
    /// estimated over it is refused before it starts.
    #[arg(long, default_value_t = animat::limits::WORK, value_parser = finite)]
    budget_work: f64,
    /// Bytes one epoch may hold (as an experiment's `[budget] memory`).
    #[arg(long, default_value_t = animat::limits::MEMORY, value_parser = finite)]
    budget_memory: f64,
}

fn identify(a: IdentifyArgs) -> Result<ExitCode> {
    use animat::driver::identify::IdentifyOptions;
    use animat::system::tsk::{Init, TskSpec};
    use animat::tsk::MfShape;
    let mf = match a.mf.as_deref() {
        None => None,
        Some("gauss") => Some(MfShape::Gauss),
        Some("bell") => Some(MfShape::Bell),
        Some(o) => return Err(Error::param("--mf", o, "gauss or bell")),
    };
    let stem = a
        .data
        .file_stem()
        .map_or("data".into(), |s| s.to_string_lossy().into_owned());
    let out = a
        .out
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("identify-{stem}")));
    let opts = IdentifyOptions {
        train: a.data,
        check: a.check,
        test: a.test,
        inputs: animat::tsk::data::columns(&a.inputs),
        outputs: animat::tsk::data::columns(&a.outputs),
        lag: a.lag,
        tsk: TskSpec {
            init: if a.grid.is_some() {
                Init::Grid
            } else {
                Init::Cluster
            },
            radius: a.radius,
            squash: a.squash,
            mfs: a.grid.unwrap_or(2),
            mf,
            ridge: a.ridge,
            step_size: a.step_size,
        },
        epochs: a.epochs,
        goal: a.goal,
        budget: animat::limits::Budget {
            work: a.budget_work,
            memory: a.budget_memory,
        },
        out,
        progress: true,
        stop: Some(stop_flag()),
    };
    let r = driver::identify::identify(&opts)?;
    for line in r.model.rules_text() {
        println!("{line}");
    }
    println!(
        "rules: {} (best epoch {} of {}; {})",
        r.model.n_rules(),
        r.epoch,
        r.summary.generation + 1,
        match r.summary.stopped {
            Stopped::Target => "error goal reached",
            Stopped::Signal => "stopped by signal",
            _ => "epoch limit",
        }
    );
    println!("train: {}", r.train.line());
    match &r.check {
        Some(c) => println!("check: {}", c.line()),
        None => println!("check: no check data (--check)"),
    }
    if let Some(t) = &r.test {
        println!("test:  {} (the model the check data chose)", t.line());
    }
    println!("seconds: {:.3}", r.summary.seconds);
    for f in &r.files {
        println!("wrote {}", f.display());
    }
    Ok(status(r.summary.stopped))
}

fn report(m: &bench::Measurement, json: bool) {
    if json {
        println!(
            "{}",
            serde_json::to_string(m).expect("measurement serializes")
        );
    } else {
        println!(
            "{:<14} {:>12.1} {}/s  (median of {}, {} thread{}; {})",
            m.workload,
            m.per_sec,
            m.unit,
            m.runs.len(),
            m.threads,
            if m.threads == 1 { "" } else { "s" },
            m.note
        );
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if !(0.0..=1e6).contains(&cli.stop_grace) {
        print_error(&Error::param(
            "--stop-grace",
            cli.stop_grace,
            "seconds from 0 to 1000000",
        ));
        return ExitCode::from(2);
    }
    let _ = STOP_GRACE.set(cli.stop_grace);
    // Under mpirun, MPI runs until the end of main (islands, one per rank).
    #[cfg(feature = "mpi")]
    let _mpi = match animat::driver::islands::mpi::start() {
        Ok(m) => m,
        Err(e) => {
            print_error(&e);
            return ExitCode::FAILURE;
        }
    };
    match main_inner(cli) {
        Ok(code) => code,
        Err(e) => {
            print_error(&e);
            // Other ranks may wait for this one in a collective: end them all.
            #[cfg(feature = "mpi")]
            animat::driver::islands::mpi::abort_others(1);
            ExitCode::FAILURE
        }
    }
}

fn print_error(e: &Error) {
    eprintln!("error: {e}");
    let mut src = std::error::Error::source(e);
    while let Some(s) = src {
        eprintln!("  caused by: {s}");
        src = s.source();
    }
}
