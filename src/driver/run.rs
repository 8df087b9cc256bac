//! Running experiments in run folders: what `animat run`, `resume` and `inspect` do.
//!
//! A run folder holds `experiment.toml` (the effective experiment), `log.jsonl` (one line per
//! generation), `checkpoints/ckpt-<generation>.bin` and `best.json` (the best individual).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use serde::Serialize;

use super::experiment::Experiment;
use super::islands;
use super::registry::Registry;
use crate::checkpoint;
use crate::evolve::Evolver;
use crate::executor::{Checkpointing, Executor, Stopped, Termination, load_state};
use crate::observe::{JsonlLog, Progress};
use crate::{Error, Result};

/// How to run: the command line's options.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Total generations (overrides the experiment's).
    pub generations: Option<u64>,
    /// Worker threads (overrides the experiment's; 0 = all cores).
    pub threads: Option<usize>,
    /// The stop signal (Ctrl-C).
    pub stop: Option<Arc<AtomicBool>>,
    /// Show a progress bar when stdout is a terminal.
    pub progress: bool,
}

/// What a run did.
#[derive(Clone, Debug)]
pub struct Summary {
    /// The run folder.
    pub dir: PathBuf,
    /// The generation reached.
    pub generation: u64,
    /// The best score so far.
    pub best: f64,
    /// Evaluations so far.
    pub evaluations: u64,
    /// The digest of the final state.
    pub digest: String,
    /// Why the run stopped.
    pub stopped: Stopped,
    /// Wall time of this session of the run.
    pub seconds: f64,
    /// Damaged checkpoints skipped when resuming (each kept, renamed `*.damaged`).
    pub skipped: Vec<String>,
    /// The generation resumed from, for a resumed run.
    pub resumed_from: Option<u64>,
    /// The pictures drawn of the run.
    pub pictures: Vec<PathBuf>,
    /// What went wrong without stopping the run (a picture that could not be drawn).
    pub warnings: Vec<String>,
    /// For an island run, each island's end in island order (empty for one population; then
    /// `best`, `evaluations` and `digest` are the whole run's).
    pub islands: Vec<islands::IslandEnd>,
    /// Whether this process ran only its share of an island run (an MPI rank other than 0):
    /// the summary is rank 0's to print.
    pub secondary: bool,
}

/// Draws the pictures of the run in `dir`, as `animat plot` does: the curves of its log
/// (`fitness.png`) and the system's own (the best controller's path in the maze; for a learner
/// in the obstacle course the reward and collisions per trial, the reward per step and the
/// paths of the first and latest trial).
pub fn pictures(registry: &Registry, dir: &Path) -> Result<Vec<PathBuf>> {
    pictures_of(
        &Experiment::read_with(registry, &dir.join("experiment.toml"))?,
        dir,
    )
}

/// [`pictures`] of the run of `exp` in `dir`, with the experiment at hand (not read again, so
/// what its system built at parse, such as the maze's distance field, is reused).
pub(crate) fn pictures_of(exp: &Experiment, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = vec![crate::plot::fitness(dir)?];
    if let Some(spec) = &exp.islands {
        // The whole run's curves, then each island's.
        for i in 0..spec.count {
            out.push(crate::plot::fitness(&islands::island_dir(dir, i))?);
        }
        return Ok(out);
    }
    out.extend(exp.system.pictures(dir)?);
    Ok(out)
}

fn checkpoint_dir(dir: &Path) -> PathBuf {
    dir.join("checkpoints")
}

/// Starts a new run of `exp` in `dir` (which must not hold a run already).
pub fn start(exp: &Experiment, dir: &Path, opts: &RunOptions) -> Result<Summary> {
    check_threads(opts.threads.unwrap_or(exp.threads))?;
    check_generations(opts.generations)?;
    // The run folder's experiment.toml must hold the seed, and TOML integers are i64.
    if i64::try_from(exp.seed).is_err() {
        return Err(Error::Other(format!(
            "seed {}: at most {} (the run folder's experiment.toml stores it as a TOML integer)",
            exp.seed,
            i64::MAX
        )));
    }
    exp.budget.admit(&exp.system.cost()?, &exp.name)?;
    prepare_folder(dir)?;
    if islands::leader() {
        remove_strays(dir)?;
    }
    if !checkpoint::list(&checkpoint_dir(dir))?.is_empty() || islands::run_in(dir)? {
        return Err(Error::RunFolderOccupied {
            dir: dir.to_owned(),
        });
    }
    let mut exp = exp.clone();
    if let Some(g) = opts.generations {
        exp.generations = Some(g);
    }
    let path = dir.join("experiment.toml");
    // Of an island run over MPI, rank 0 writes it.
    if islands::leader() {
        checkpoint::write_atomic(&path, exp.to_toml().as_bytes())?;
    }
    exp.system.run(&exp, dir, None, opts)
}

/// Loads the experiment `file` to run or resume it: refused, naming the file, when it runs no
/// islands and a launcher started several ranks (each rank would run the same copy into the
/// same folder; an island run takes one island per rank).
pub fn load_to_run(registry: &Registry, file: &Path) -> Result<Experiment> {
    let exp = registry.load(file)?;
    if exp.islands.is_none() {
        islands::refuse_ranks(&file.display().to_string())?;
    }
    Ok(exp)
}

/// Continues the run in `dir` from its newest good checkpoint.
pub fn resume(registry: &Registry, dir: &Path, opts: &RunOptions) -> Result<Summary> {
    check_generations(opts.generations)?;
    let path = dir.join("experiment.toml");
    // Loading the experiment checks its `[budget]`.
    let mut exp = load_to_run(registry, &path)?;
    if let Some(g) = opts.generations
        && exp.generations != Some(g)
    {
        exp.generations = Some(g);
        // Of an island run over MPI, rank 0 writes it.
        if islands::leader() {
            checkpoint::write_atomic(&path, exp.to_toml().as_bytes())?;
        }
    }
    prepare_folder(dir)?;
    if islands::leader() {
        remove_strays(dir)?;
    }
    // `drive` picks the newest checkpoint of the run's `checkpoints/` whose state decodes, as
    // it decodes it (once); the islands agree on the generation to continue from (see
    // `islands::drive`).
    exp.system.run(&exp, dir, Some(Resume), opts)
}

/// The newest checkpoint of the run folder `dir` that a resume of `exp` can continue from: its
/// checksum verifies and its state decodes as the experiment's (kind, layout and payload);
/// newer ones that do not are skipped with the reason. Nothing is renamed here.
pub(crate) fn newest_usable(
    exp: &Experiment,
    dir: &Path,
) -> Result<(PathBuf, String, Vec<String>)> {
    Ok(checkpoint::newest_with(&checkpoint_dir(dir), |p| {
        exp.system.probe(p)
    })?)
}

/// Makes sure the run folder `dir` and its `checkpoints/` can be written before any work is
/// done: a run that computes for hours and then cannot write its checkpoint has lost it all.
pub(crate) fn prepare_folder(dir: &Path) -> Result<()> {
    for d in [dir.to_path_buf(), checkpoint_dir(dir)] {
        if d.exists() && !d.is_dir() {
            return Err(Error::Other(format!(
                "{} is a file, not a folder: the run needs a folder there",
                d.display()
            )));
        }
        std::fs::create_dir_all(&d).map_err(|e| Error::io(&d, e))?;
    }
    for f in ["log.jsonl", "best.json", "experiment.toml"] {
        let p = dir.join(f);
        if p.is_dir() {
            return Err(Error::Other(format!(
                "{} is a folder: the run writes a file there",
                p.display()
            )));
        }
    }
    for d in [dir.to_path_buf(), checkpoint_dir(dir)] {
        let probe = d.join(".animat-write-test");
        std::fs::write(&probe, b"").map_err(|e| {
            Error::Other(format!(
                "{}: cannot write there ({e}); the run would compute and then lose its results",
                d.display()
            ))
        })?;
        let _ = std::fs::remove_file(&probe);
    }
    Ok(())
}

/// Removes what an interrupted run leaves in its folder `dir` and that nothing reads: the
/// temporary files of atomic writes (`.NAME.tmp`, `log.jsonl.tmp`) and checkpoints an island
/// resume moved aside as ahead of the generation it continued from (`*.bin.ahead`; the run has
/// since written its own). Damaged checkpoints (`*.bin.damaged`) are kept for inspection.
///
/// Only the process that writes the folder may call it (of an MPI island run, rank 0 for the run
/// folder, each rank for its own islands' folders): another's atomic write in progress is a
/// `.NAME.tmp` too.
pub(crate) fn remove_strays(dir: &Path) -> Result<()> {
    for d in [dir.to_path_buf(), checkpoint_dir(dir)] {
        remove_strays_in(&d)?;
    }
    Ok(())
}

fn remove_strays_in(dir: &Path) -> Result<()> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        let stray = (name.starts_with('.') && name.ends_with(".tmp"))
            || name == "log.jsonl.tmp"
            || name.ends_with(".bin.ahead");
        if stray && entry.file_type().is_ok_and(|t| t.is_file()) {
            let p = entry.path();
            std::fs::remove_file(&p).map_err(|e| Error::io(&p, e))?;
        }
    }
    Ok(())
}

/// `threads` if it is at most [`limits::THREADS`](crate::limits::THREADS) (0 = all cores).
pub fn check_threads(threads: usize) -> Result<usize> {
    if threads > crate::limits::THREADS {
        return Err(Error::Other(format!(
            "--threads {threads}: at most {} worker threads (0 = all cores)",
            crate::limits::THREADS
        )));
    }
    Ok(threads)
}

/// Refuses `--generations` above [`limits::GENERATIONS`](crate::limits::GENERATIONS).
pub(crate) fn check_generations(generations: Option<u64>) -> Result<()> {
    match generations {
        Some(g) => crate::limits::option("generations", g, 0, crate::limits::GENERATIONS),
        None => Ok(()),
    }
}

/// A pool of `threads` worker threads (0 = all cores), checked by `check_threads`: the one
/// builder of every command that runs on a pool of its own.
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool> {
    let threads = check_threads(threads)?;
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Other(format!("cannot start {threads} threads: {e}")))
}

/// That a run continues from its checkpoints: from the newest one in the run folder's
/// `checkpoints/` whose state decodes as the run's (newer damaged ones are kept but renamed
/// `*.damaged`), or, for an island run, from the newest generation every island can continue
/// from.
#[derive(Clone, Copy, Debug)]
pub struct Resume;

/// Runs `evolver` (built from `exp`) in the run folder `dir`, from its start or from a checkpoint.
pub(crate) fn drive<E>(
    evolver: E,
    exp: &Experiment,
    dir: &Path,
    from: Option<Resume>,
    opts: &RunOptions,
) -> Result<Summary>
where
    E: Evolver + Send,
    E::Best: Serialize,
{
    let pool = thread_pool(opts.threads.unwrap_or(exp.threads))?;
    pool.install(|| {
        let t0 = Instant::now();
        let kind = exp.kind();
        let mut exec = Executor::new(evolver)
            .terminate(Termination {
                generations: exp.generations,
                target: exp.target,
            })
            .checkpoint(Checkpointing {
                dir: checkpoint_dir(dir),
                kind: kind.to_string(),
                policy: exp.checkpoint.clone(),
            })
            .observe(JsonlLog::new(dir.join("log.jsonl")));
        if opts.progress {
            exec = exec.observe(Progress::new(exp.generations));
        }
        if let Some(stop) = &opts.stop {
            exec = exec.stop_signal(stop.clone());
        }
        let (state, skipped, resumed_from) = match from {
            None => (exec.init(exp.seed, &exp.model_toml()?)?, Vec::new(), None),
            // A run stopped before its first checkpoint starts again from its seed: the same
            // run, from generation 0 (its log is rewritten from there).
            Some(Resume) if checkpoint::list(&checkpoint_dir(dir))?.is_empty() => (
                exec.init(exp.seed, &exp.model_toml()?)?,
                Vec::new(),
                Some(0),
            ),
            Some(Resume) => {
                let checkpoints = checkpoint_dir(dir);
                let (path, state, skipped) =
                    checkpoint::newest_with(&checkpoints, |p| load_state::<E>(p, kind))?;
                // Damaged newer files are kept, but moved out of the way of the checkpoints to
                // come.
                continue_from(exp, dir, &path, &state, "bin.damaged")?;
                let g = state.generation;
                (state, skipped, Some(g))
            }
        };
        let state = exec.run(state).map_err(|e| {
            // Say where the run can go on from; the log and an earlier best.json are kept.
            match checkpoint::newest_good(&checkpoint_dir(dir)) {
                Ok((p, _, _)) => Error::Other(format!(
                    "{e}\nthe last good checkpoint is {}; continue with `animat resume {}`",
                    p.display(),
                    dir.display()
                )),
                Err(_) => e,
            }
        })?;
        if let Some(b) = &state.best {
            write_json(&dir.join("best.json"), b)?;
        }
        // A picture that cannot be drawn is a warning: the run and its summary stand.
        let mut warnings = Vec::new();
        let pictures = match pictures_of(exp, dir) {
            Ok(p) => p,
            Err(e) => {
                warnings.push(format!("pictures not drawn: {e}"));
                Vec::new()
            }
        };
        Ok(Summary {
            pictures,
            warnings,
            dir: dir.to_owned(),
            generation: state.generation,
            best: state.best_score(),
            evaluations: state.evaluations,
            digest: state.digest(),
            stopped: exec.stopped().unwrap_or(Stopped::Never),
            seconds: t0.elapsed().as_secs_f64(),
            skipped,
            resumed_from,
            islands: Vec::new(),
            secondary: false,
        })
    })
}

/// Checks that the checkpoint at `path` (whose state is `state`) was made with `exp`'s model,
/// then moves every checkpoint of its folder newer than it out of the way of the checkpoints
/// to come, renamed `*.<suffix>` (kept, not deleted): what a resume does before it continues.
/// A refused resume renames nothing.
pub(crate) fn continue_from<E: Evolver>(
    exp: &Experiment,
    dir: &Path,
    path: &Path,
    state: &crate::executor::State<E>,
    suffix: &str,
) -> Result<()> {
    if let Some(why) = exp.model_difference(&state.config)? {
        return Err(Error::ModelDiffers {
            experiment: dir.join("experiment.toml"),
            checkpoint: path.to_owned(),
            why,
        });
    }
    set_aside_newer(path, state.generation, suffix)
}

/// Moves every checkpoint beside `path` newer than `generation` out of the way of the
/// checkpoints to come, renamed `*.<suffix>` (kept, not deleted).
pub(crate) fn set_aside_newer(path: &Path, generation: u64, suffix: &str) -> Result<()> {
    let folder = path.parent().unwrap_or(Path::new("."));
    for (g, p) in checkpoint::list(folder)? {
        if g > generation {
            let to = p.with_extension(suffix);
            std::fs::rename(&p, &to).map_err(|e| Error::io(&p, e))?;
        }
    }
    Ok(())
}

/// Writes `v` as pretty JSON to `path`, atomically (`best.json`).
pub(crate) fn write_json<T: Serialize>(path: &Path, v: &T) -> Result<()> {
    let json = serde_json::to_string_pretty(v).map_err(|e| Error::Other(e.to_string()))?;
    checkpoint::write_atomic(path, json.as_bytes()).map_err(Error::from)
}

/// What `animat inspect` shows of a checkpoint.
#[derive(Clone, Debug)]
pub struct Inspection {
    /// The checkpoint file read.
    pub path: PathBuf,
    /// Its header.
    pub header: checkpoint::Header,
    /// The digest of its state.
    pub digest: String,
    /// Whether the payload was decoded as the run's experiment (false when no `experiment.toml`
    /// is beside the checkpoints, so only the checksum vouches for it).
    pub decoded: bool,
    /// Why a resume could not continue from this checkpoint (for a single file inspected).
    pub problem: Option<String>,
    /// Newer checkpoints skipped because a resume could not continue from them.
    pub skipped: Vec<String>,
    /// For an island run folder: each island's checkpoint at the generation a resume would
    /// continue from, in island order (`path`, `header` and `digest` above are island 0's).
    pub islands: Vec<islands::IslandCheckpoint>,
}

/// Reads a run folder's newest checkpoint that a resume could continue from, or one checkpoint
/// file. The payload is decoded with the run's experiment when it is there
/// (`DIR/experiment.toml`, or `../experiment.toml` of a file in `DIR/checkpoints/`), so inspect
/// never vouches for a checkpoint resume would refuse.
pub fn inspect(registry: &Registry, path: &Path) -> Result<Inspection> {
    let experiment_of = |run: &Path| -> Result<Option<Experiment>> {
        let f = run.join("experiment.toml");
        if f.is_file() {
            Experiment::read_with(registry, &f).map(Some)
        } else {
            Ok(None)
        }
    };
    if path.is_dir() {
        let (run, dir) = if checkpoint_dir(path).is_dir() {
            (path.to_owned(), checkpoint_dir(path))
        } else {
            (
                path.parent().unwrap_or(Path::new(".")).to_owned(),
                path.to_owned(),
            )
        };
        if let Some(exp) = experiment_of(&run)? {
            if let Some(spec) = &exp.islands {
                let all = islands::newest_common(&exp, &run, 0..spec.count)?;
                let first = &all[0];
                return Ok(Inspection {
                    path: first.path.clone(),
                    header: first.header.clone(),
                    digest: first.digest.clone(),
                    decoded: true,
                    problem: None,
                    skipped: Vec::new(),
                    islands: all,
                });
            }
            let (p, digest, skipped) = newest_usable(&exp, &run)?;
            let v = checkpoint::read(&p)?;
            return Ok(Inspection {
                path: p,
                digest,
                header: v.header,
                decoded: true,
                problem: None,
                skipped,
                islands: Vec::new(),
            });
        }
        let (p, v, skipped) = checkpoint::newest_good(&dir)?;
        Ok(Inspection {
            path: p,
            digest: v.digest(),
            header: v.header,
            decoded: false,
            problem: None,
            skipped,
            islands: Vec::new(),
        })
    } else {
        let v = checkpoint::read(path)?;
        let run = path.parent().and_then(Path::parent);
        let exp = match run {
            Some(r) => experiment_of(r)?,
            None => None,
        };
        let (decoded, problem) = match exp {
            Some(exp) => match exp.system.probe(path) {
                Ok(_) => (true, None),
                Err(e) => (false, Some(e.to_string())),
            },
            None => (false, None),
        };
        Ok(Inspection {
            path: path.to_owned(),
            digest: v.digest(),
            header: v.header,
            decoded,
            problem,
            skipped: Vec::new(),
            islands: Vec::new(),
        })
    }
}
