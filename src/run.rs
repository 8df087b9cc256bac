//! Running experiments in run folders: what `animat run`, `resume` and `inspect` do.
//!
//! A run folder holds `experiment.toml` (the effective experiment), `log.jsonl` (one line per
//! generation), `checkpoints/ckpt-<generation>.bin` and `best.json` (the best individual).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use serde::Serialize;

use crate::checkpoint;
use crate::evolve::Evolver;
use crate::executor::{Checkpointing, Executor, State, Stopped, Termination, load_state};
use crate::experiment::{Built, Experiment};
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
}

/// Draws the pictures of the run in `dir` (the curves of its log), as `animat plot` does.
pub fn pictures(dir: &Path) -> Result<Vec<PathBuf>> {
    Ok(vec![crate::plot::fitness(dir)?])
}

fn checkpoint_dir(dir: &Path) -> PathBuf {
    dir.join("checkpoints")
}

/// Starts a new run of `exp` in `dir` (which must not hold a run already).
pub fn start(exp: &Experiment, dir: &Path, opts: &RunOptions) -> Result<Summary> {
    if !checkpoint::list(&checkpoint_dir(dir))?.is_empty() {
        return Err(Error::Other(format!(
            "{} already holds a run; continue it with `animat resume {}` or choose another --out",
            dir.display(),
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut exp = exp.clone();
    if let Some(g) = opts.generations {
        exp.generations = Some(g);
    }
    let path = dir.join("experiment.toml");
    checkpoint::write_atomic(&path, exp.to_toml().as_bytes())?;
    dispatch(&exp, dir, None, opts)
}

/// Continues the run in `dir` from its newest good checkpoint.
pub fn resume(dir: &Path, opts: &RunOptions) -> Result<Summary> {
    let path = dir.join("experiment.toml");
    let mut exp = Experiment::load(&path)?;
    if let Some(g) = opts.generations
        && exp.generations != Some(g)
    {
        exp.generations = Some(g);
        checkpoint::write_atomic(&path, exp.to_toml().as_bytes())?;
    }
    let (ckpt, _, skipped) = checkpoint::newest_good(&checkpoint_dir(dir))?;
    // Damaged newer files are kept, but moved out of the way of the checkpoints to come.
    for (_, p) in checkpoint::list(&checkpoint_dir(dir))? {
        if p > ckpt {
            let to = p.with_extension("bin.damaged");
            std::fs::rename(&p, &to).map_err(|e| Error::io(&p, e))?;
        }
    }
    dispatch(&exp, dir, Some((ckpt, skipped)), opts)
}

fn dispatch(
    exp: &Experiment,
    dir: &Path,
    from: Option<(PathBuf, Vec<String>)>,
    opts: &RunOptions,
) -> Result<Summary> {
    match exp.build()? {
        Built::OneMax(ga) => drive(ga, exp, dir, from, opts),
        Built::Rastrigin(ga) => drive(ga, exp, dir, from, opts),
    }
}

fn drive<E>(
    evolver: E,
    exp: &Experiment,
    dir: &Path,
    from: Option<(PathBuf, Vec<String>)>,
    opts: &RunOptions,
) -> Result<Summary>
where
    E: Evolver + Send,
    E::Best: Serialize,
{
    let threads = opts.threads.unwrap_or(exp.threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Other(format!("cannot start {threads} threads: {e}")))?;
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
        let model = exp.model_toml();
        let (state, skipped, resumed_from) = match from {
            None => (exec.init(exp.seed, &model)?, Vec::new(), None),
            Some((path, skipped)) => {
                let state: State<E> = load_state(&path, kind)?;
                if state.config != model {
                    return Err(Error::Other(format!(
                        "{}: the experiment differs from the one the checkpoint {} was made with; \
                         a run resumes only with its own experiment",
                        dir.join("experiment.toml").display(),
                        path.display()
                    )));
                }
                let g = state.generation;
                (state, skipped, Some(g))
            }
        };
        let state = exec.run(state)?;
        if let Some(b) = &state.best {
            let json = serde_json::to_string_pretty(b).map_err(|e| Error::Other(e.to_string()))?;
            checkpoint::write_atomic(&dir.join("best.json"), json.as_bytes())?;
        }
        let pictures = pictures(dir)?;
        Ok(Summary {
            pictures,
            dir: dir.to_owned(),
            generation: state.generation,
            best: state.best_score(),
            evaluations: state.evaluations,
            digest: state.digest(),
            stopped: exec.stopped().unwrap_or(Stopped::Never),
            seconds: t0.elapsed().as_secs_f64(),
            skipped,
            resumed_from,
        })
    })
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
    /// Newer checkpoints skipped because they are damaged.
    pub skipped: Vec<String>,
}

/// Reads a run folder's newest good checkpoint, or one checkpoint file.
pub fn inspect(path: &Path) -> Result<Inspection> {
    if path.is_dir() {
        let dir = if checkpoint_dir(path).is_dir() {
            checkpoint_dir(path)
        } else {
            path.to_owned()
        };
        let (p, v, skipped) = checkpoint::newest_good(&dir)?;
        Ok(Inspection {
            path: p,
            digest: v.digest(),
            header: v.header,
            skipped,
        })
    } else {
        let v = checkpoint::read(path)?;
        Ok(Inspection {
            path: path.to_owned(),
            digest: v.digest(),
            header: v.header,
            skipped: Vec::new(),
        })
    }
}
