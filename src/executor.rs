//! The executor: owns the loop of any [`Evolver`], its termination, observers and checkpoints.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use animat_genomes::Objective;
use serde::{Deserialize, Serialize};

use crate::checkpoint::{self, CheckpointPolicy, Header};
use crate::evolve::{Evolver, Report};
use crate::rng::{self, MasterRng};
use crate::{Error, Result};

/// Watches a run: called once at the start, after each generation, and at the end.
pub trait Observer<E: Evolver>: Send {
    /// Called once before the first generation of this session of the run.
    fn start(&mut self, _state: &State<E>) -> Result<()> {
        Ok(())
    }
    /// Called with the state after each generation (and for a fresh run, after generation 0).
    /// `seconds` is the wall time since this session of the run started.
    fn observe(&mut self, state: &State<E>, seconds: f64) -> Result<()>;
    /// Called before every checkpoint is written: whatever the checkpoint covers must be on
    /// disk when it returns (a log flushes and syncs here).
    fn flush(&mut self) -> Result<()> {
        Ok(())
    }
    /// Called once when the run returns.
    fn finish(&mut self, _state: &State<E>) -> Result<()> {
        Ok(())
    }
}

/// One line of a run's log: the statistics of one generation (or trial).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The generation (0 = the initial population).
    pub generation: u64,
    /// Best score of this generation.
    pub best: f64,
    /// Mean score.
    pub mean: f64,
    /// Worst score.
    pub worst: f64,
    /// Standard deviation of the scores.
    pub std: f64,
    /// Evaluations so far, all generations included.
    pub evaluations: u64,
    /// Best score of the whole run so far.
    pub best_so_far: f64,
    /// Further numbers the evolver reported (name, value).
    pub extra: Vec<(String, f64)>,
}

/// The best individual of a run so far.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Best<B> {
    /// Its score.
    pub score: f64,
    /// The generation it was found in.
    pub generation: u64,
    /// The individual.
    pub individual: B,
}

/// Everything a run needs to continue: the unit of checkpoints and digests.
///
/// No wall-clock time is stored here, so the digest of a state depends only on the run's
/// configuration, seed and generation count, never on the machine, thread count or speed.
///
/// Nor does it hold the run's history: only the newest generation's [`Record`], so its size (and
/// a checkpoint's) does not grow with the run. The history is the log (one line per record,
/// see [`JsonlLog`](crate::observe::JsonlLog)), or in memory [`Executor::history`].
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct State<E: Evolver> {
    /// The experiment this run belongs to (free text; the command line stores the experiment's
    /// model configuration as TOML here).
    pub config: String,
    /// The seed the run started from.
    pub seed: u64,
    /// Generations (iterations) done; 0 after the initial evaluation.
    pub generation: u64,
    /// Evaluations done so far.
    pub evaluations: u64,
    /// The master generator.
    pub rng: MasterRng,
    /// The evolver's own state (population, learner tables, ...).
    pub evolver: E::State,
    /// How many records the run has made: one per generation, generation 0 included when it
    /// evaluated anything (a learner's initialisation does not), so the run's records are the
    /// generations `generation + 1 - records ..= generation`.
    pub records: u64,
    /// The record of generation `generation` (none before anything was evaluated).
    pub record: Option<Record>,
    /// The best individual so far.
    pub best: Option<Best<E::Best>>,
}

impl<E: Evolver> State<E> {
    /// The digest of this state (hex BLAKE3 of its bincode encoding).
    pub fn digest(&self) -> String {
        checkpoint::digest(self)
    }

    /// The best score so far, NaN when there is none.
    pub fn best_score(&self) -> f64 {
        self.best.as_ref().map_or(f64::NAN, |b| b.score)
    }
}

/// When a run stops.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Termination {
    /// Stop when this many generations have been done in total (counted from the start of the
    /// run, not from a resume).
    #[serde(default)]
    pub generations: Option<u64>,
    /// Stop as soon as the best score so far reaches this value (or beats it).
    #[serde(default)]
    pub target: Option<f64>,
}

/// Why a run stopped.
///
/// Ordered by precedence, the order [`Executor`] asks in: when several reasons hold (for
/// several islands, say), the least one is the run's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Stopped {
    /// The target score was reached.
    Target,
    /// The evolver has converged by its own stopping criteria ([`Evolver::finished`]: CMA-ES's
    /// tolerances, say) and has nothing more to do.
    Converged,
    /// The generation limit was reached.
    Generations,
    /// The stop signal was raised (Ctrl-C); the generation in progress was finished.
    Signal,
    /// No limit was set and nothing stopped the run: never returned.
    Never,
}

/// Where a run's checkpoints go and how often.
#[derive(Clone, Debug)]
pub struct Checkpointing {
    /// The folder of checkpoint files.
    pub dir: PathBuf,
    /// The kind written into each header (which evolver the state belongs to).
    pub kind: String,
    /// When to write.
    pub policy: CheckpointPolicy,
}

/// A shared evolver is an evolver: several executors can drive one (each with its own state,
/// observers and checkpoints). Its state and best are the evolver's own, so a state of
/// `&E` encodes, digests and checkpoints exactly as one of `E`.
impl<E: Evolver + ?Sized> Evolver for &E {
    type State = E::State;
    type Best = E::Best;

    crate::evolve::delegated_evolver!(|s| (**s));
}

/// An evolver shared by [`Arc`], as by a reference (see the `&E` implementation): the
/// executors driving it need no lifetime.
impl<E: Evolver + Send + ?Sized> Evolver for Arc<E> {
    type State = E::State;
    type Best = E::Best;

    crate::evolve::delegated_evolver!(|s| (**s));
}

/// Runs an [`Evolver`] one generation at a time.
///
/// [`Executor::run`] runs to the end in one call:
///
/// ```
/// use animat::prelude::*;
///
/// let ga = Ga::new(
///     GaParams { population: 20, ..GaParams::default() },
///     OneMax::new(32),
///     Operators { init: |r: &mut MasterRng| BitString::random(32, r), crossover: OnePoint, mutation: BitFlip::new(1.0 / 32.0) },
/// ).unwrap();
/// let mut exec = Executor::new(ga)
///     .terminate(Termination { generations: Some(30), target: None })
///     .keep_history();
/// let state = exec.run(exec.init(42, "").unwrap()).unwrap();
/// assert_eq!(state.generation, 30);
/// assert!(state.best_score() > 24.0);
/// // Generations 0 to 30, one record each; the state holds only the last.
/// assert_eq!(exec.history().len(), 31);
/// assert_eq!(exec.history().last(), state.record.as_ref());
/// ```
///
/// A caller that needs to act between generations (exchange individuals with other
/// populations, say, or agree with other processes on when to stop) drives the same loop
/// itself, step by step: [`start`](Executor::start), then while
/// [`why_stop`](Executor::why_stop) says nothing a [`step`](Executor::step) and, when
/// [`checkpoint_due`](Executor::checkpoint_due), a [`save`](Executor::save); at the end the
/// final [`save`](Executor::save) and [`finish`](Executor::finish). This is all `run` does:
///
/// ```
/// use animat::prelude::*;
///
/// let ga = Ga::new(
///     GaParams { population: 20, ..GaParams::default() },
///     OneMax::new(32),
///     Operators { init: |r: &mut MasterRng| BitString::random(32, r), crossover: OnePoint, mutation: BitFlip::new(1.0 / 32.0) },
/// ).unwrap();
/// let dir = tempfile::tempdir().unwrap();
/// let mut exec = Executor::new(&ga)
///     .terminate(Termination { generations: Some(30), target: None })
///     .checkpoint(Checkpointing {
///         dir: dir.path().to_owned(),
///         kind: "onemax".into(),
///         policy: CheckpointPolicy::every(10, 2),
///     });
/// let mut state = exec.init(42, "").unwrap();
/// exec.start(&state).unwrap(); // the observers see generation 0
/// let why = loop {
///     if let Some(why) = exec.why_stop(&state) {
///         break why;
///     }
///     exec.step(&mut state).unwrap(); // one generation, shown to the observers
///     // ... here the state may be changed before it is saved ...
///     if exec.checkpoint_due() {
///         exec.save(&state).unwrap();
///     }
/// };
/// if exec.final_checkpoint_due() {
///     exec.save(&state).unwrap();
/// }
/// exec.finish(&state, why).unwrap();
/// assert_eq!(exec.stopped(), Some(Stopped::Generations));
///
/// // The same run as `run` makes, bit for bit (the executor above borrowed the evolver).
/// let mut whole = Executor::new(&ga).terminate(Termination { generations: Some(30), target: None });
/// assert_eq!(whole.run(whole.init(42, "").unwrap()).unwrap().digest(), state.digest());
/// let saved = animat::checkpoint::list(dir.path()).unwrap();
/// assert_eq!(saved.iter().map(|c| c.0).collect::<Vec<_>>(), vec![30, 20]);
/// ```
pub struct Executor<E: Evolver> {
    evolver: E,
    termination: Termination,
    observers: Vec<Box<dyn Observer<E>>>,
    checkpointing: Option<Checkpointing>,
    stop: Arc<AtomicBool>,
    stopped: Option<Stopped>,
    history: Option<Vec<Record>>,
    session: Session,
}

/// The clocks and counts of the session [`Executor::start`] began.
#[derive(Clone, Copy, Debug)]
struct Session {
    /// When the session started (the observers' `seconds` count from here).
    started: Instant,
    /// When the last checkpoint was written (or the session started).
    last_save: Instant,
    /// How long the last checkpoint took to write, flushing included (none yet).
    last_cost: Option<f64>,
    /// Generations made since the last checkpoint (or the start).
    since_save: u64,
    /// Whether the session began with a fresh run's generation 0 (shown to the observers).
    fresh: bool,
    /// When the last save began, until its prune ends it ([`Executor::save_unpruned`]).
    open_save: Option<Instant>,
}

impl Session {
    fn new() -> Self {
        let now = Instant::now();
        Self {
            started: now,
            last_save: now,
            last_cost: None,
            since_save: 0,
            fresh: false,
            open_save: None,
        }
    }
}

impl<E: Evolver> Executor<E> {
    /// An executor for `evolver`, with no limit, observer or checkpoint yet.
    pub fn new(evolver: E) -> Self {
        Self {
            evolver,
            termination: Termination::default(),
            observers: Vec::new(),
            checkpointing: None,
            stop: Arc::new(AtomicBool::new(false)),
            stopped: None,
            history: None,
            session: Session::new(),
        }
    }

    /// Keeps in memory every record the observers see (see [`Executor::history`]). Off by
    /// default: a long run's history belongs in its log, not in memory.
    pub fn keep_history(mut self) -> Self {
        self.history.get_or_insert_with(Vec::new);
        self
    }

    /// The records of every generation the observers have been shown so far
    /// ([`Executor::start`] and [`Executor::step`], as [`Executor::run`] calls them), in
    /// order: for a fresh run generation 0 (if it evaluated anything) onwards, for a resumed
    /// run the generations after the resumed one. Empty unless [`Executor::keep_history`] was
    /// called.
    pub fn history(&self) -> &[Record] {
        self.history.as_deref().unwrap_or(&[])
    }

    /// Sets when to stop.
    pub fn terminate(mut self, termination: Termination) -> Self {
        self.termination = termination;
        self
    }

    /// Adds an observer.
    pub fn observe(mut self, observer: impl Observer<E> + 'static) -> Self {
        self.observers.push(Box::new(observer));
        self
    }

    /// Writes checkpoints as `checkpointing` says.
    pub fn checkpoint(mut self, checkpointing: Checkpointing) -> Self {
        self.checkpointing = Some(checkpointing);
        self
    }

    /// Uses `flag` as the stop signal: when it becomes true the executor finishes the generation in
    /// progress, writes a checkpoint and returns.
    pub fn stop_signal(mut self, flag: Arc<AtomicBool>) -> Self {
        self.stop = flag;
        self
    }

    /// The stop signal (set it to true to stop the run cleanly).
    pub fn stop_flag(&self) -> Arc<AtomicBool> {
        self.stop.clone()
    }

    /// Why the last [`Executor::run`] returned (the reason given to [`Executor::finish`]).
    pub fn stopped(&self) -> Option<Stopped> {
        self.stopped
    }

    /// The evolver.
    pub fn evolver(&self) -> &E {
        &self.evolver
    }

    /// Builds the initial state: the master generator from `seed`, the evolver's generation 0.
    pub fn init(&self, seed: u64, config: &str) -> Result<State<E>> {
        self.init_with(seed, rng::master(seed), config)
    }

    /// The state to continue from: the newest checkpoint in the executor's checkpoint folder
    /// ([`Executor::checkpoint`]) whose state decodes as this evolver's, of its `kind`, with the
    /// reasons newer ones could not be used (a damaged or foreign file is skipped, never
    /// removed). An error without checkpointing, or when no checkpoint is usable
    /// ([`CheckpointError::NoneUsable`](crate::checkpoint::CheckpointError::NoneUsable)).
    /// Check `state.config` against the run's configuration before continuing: the driver
    /// refuses a resume whose model differs.
    ///
    /// ```
    /// use animat::prelude::*;
    /// let dir = tempfile::tempdir().unwrap();
    /// let exec = |generations| {
    ///     let ga = Ga::new(
    ///         GaParams { population: 20, ..GaParams::default() },
    ///         OneMax::new(32),
    ///         Operators {
    ///             init: |r: &mut MasterRng| BitString::random(32, r),
    ///             crossover: OnePoint,
    ///             mutation: BitFlip::new(1.0 / 32.0),
    ///         },
    ///     )
    ///     .unwrap();
    ///     Executor::new(ga)
    ///         .terminate(Termination { generations: Some(generations), target: None })
    ///         .checkpoint(Checkpointing {
    ///             dir: dir.path().to_owned(),
    ///             kind: "example/onemax".into(),
    ///             policy: CheckpointPolicy::default(),
    ///         })
    /// };
    /// let mut first = exec(10);
    /// first.run(first.init(3, "")?)?;
    /// let mut more = exec(25);
    /// let (state, skipped) = more.resume()?;
    /// assert_eq!((state.generation, skipped.len()), (10, 0));
    /// let resumed = more.run(state)?;
    /// let mut whole = exec(25);
    /// let uninterrupted = whole.run(whole.init(3, "")?)?;
    /// assert_eq!(resumed.digest(), uninterrupted.digest());
    /// # Ok::<(), animat::Error>(())
    /// ```
    pub fn resume(&self) -> Result<(State<E>, Vec<String>)> {
        let c = self.checkpointing.as_ref().ok_or_else(|| {
            Error::Other(
                "resume: the executor has no checkpoint folder (Executor::checkpoint)".into(),
            )
        })?;
        let (_, state, skipped) = checkpoint::newest_with(&c.dir, |p| load_state::<E>(p, &c.kind))?;
        Ok((state, skipped))
    }

    /// Builds the initial state as [`Executor::init`] does, but from the master generator
    /// `rng` (one of several streams jumped apart from the seed's, say); `seed` is the run's
    /// seed as the state records it.
    pub fn init_with(&self, seed: u64, mut rng: MasterRng, config: &str) -> Result<State<E>> {
        let (evolver, report) = self.evolver.init(&mut rng)?;
        let mut state = State {
            config: config.to_owned(),
            seed,
            generation: 0,
            evaluations: 0,
            rng,
            evolver,
            records: 0,
            record: None,
            best: None,
        };
        if report.evaluations > 0 || report.champion.is_some() {
            // An initialisation that evaluated nothing (a learner's, before any trial) makes
            // no record; every later generation makes one.
            self.absorb(&mut state, report)?;
        }
        Ok(state)
    }

    /// Takes in an iteration's report, making the record of `state.generation`.
    fn absorb(&self, state: &mut State<E>, report: Report<E::Best>) -> Result<()> {
        // A score that is not a number would be logged as `null` and compared as nothing: the
        // run stops there, before the record is made or the best replaced.
        let s = &report.stats;
        let champion = report
            .champion
            .as_ref()
            .map(|(score, _)| ("champion", *score));
        let scores = [
            ("best", s.best),
            ("mean", s.mean),
            ("worst", s.worst),
            ("std", s.std),
        ];
        if let Some((what, value)) = scores
            .into_iter()
            .chain(champion)
            .find(|(_, v)| !v.is_finite())
        {
            return Err(Error::NonFiniteScore {
                generation: state.generation,
                kind: self
                    .checkpointing
                    .as_ref()
                    .map_or_else(|| "run".to_string(), |c| c.kind.clone()),
                what: what.to_string(),
                value,
            });
        }
        let objective = self.evolver.objective();
        state.evaluations += report.evaluations;
        if let Some((score, individual)) = report.champion {
            let better = match &state.best {
                None => true,
                Some(b) => objective.better(score, b.score),
            };
            if better {
                state.best = Some(Best {
                    score,
                    generation: state.generation,
                    individual,
                });
            }
        }
        state.records += 1;
        state.record = Some(Record {
            generation: state.generation,
            best: report.stats.best,
            mean: report.stats.mean,
            worst: report.stats.worst,
            std: report.stats.std,
            evaluations: state.evaluations,
            best_so_far: state.best_score(),
            extra: report.extra,
        });
        Ok(())
    }

    fn reached_target(&self, state: &State<E>) -> bool {
        match (self.termination.target, &state.best) {
            (Some(t), Some(b)) => match self.evolver.objective() {
                Objective::Maximize => b.score >= t,
                Objective::Minimize => b.score <= t,
            },
            _ => false,
        }
    }

    /// Why a run at `state` stops now, if it does: the target, then the evolver's own
    /// convergence, then the generation limit, then the stop signal (in [`Stopped`]'s order).
    pub fn why_stop(&self, state: &State<E>) -> Option<Stopped> {
        if self.reached_target(state) {
            Some(Stopped::Target)
        } else if self.evolver.finished(&state.evolver).is_some() {
            Some(Stopped::Converged)
        } else if self
            .termination
            .generations
            .is_some_and(|g| state.generation >= g)
        {
            Some(Stopped::Generations)
        } else if self.stop.load(Ordering::SeqCst) {
            Some(Stopped::Signal)
        } else {
            None
        }
    }

    /// Begins a session of the run at `state` (fresh from [`Executor::init`], or loaded from a
    /// checkpoint): starts the clocks of the observers' `seconds` and of the checkpoint
    /// policy, calls every observer's [`start`](Observer::start), and for a fresh run shows
    /// them generation 0.
    pub fn start(&mut self, state: &State<E>) -> Result<()> {
        self.session = Session {
            fresh: state.generation == 0 && state.record.is_some(),
            ..Session::new()
        };
        for o in &mut self.observers {
            o.start(state)?;
        }
        if self.session.fresh {
            self.show(state)?;
        }
        Ok(())
    }

    /// Makes one generation of `state`: the evolver's step, its record (and the best so
    /// far), then shows it to the observers. Checks no termination: ask
    /// [`Executor::why_stop`] first.
    pub fn step(&mut self, state: &mut State<E>) -> Result<()> {
        let generation = state.generation + 1;
        let report = self
            .evolver
            .step(&mut state.evolver, generation, &mut state.rng)?;
        state.generation = generation;
        self.absorb(state, report)?;
        self.session.since_save += 1;
        self.show(state)
    }

    /// Whether the checkpoint policy says a checkpoint is due now, by the generations and
    /// time since the last one and what that one cost (false without checkpointing).
    pub fn checkpoint_due(&self) -> bool {
        let s = &self.session;
        self.checkpointing.as_ref().is_some_and(|c| {
            c.policy.due(
                s.since_save,
                s.last_save.elapsed().as_secs_f64(),
                s.last_cost,
            )
        })
    }

    /// Whether a run that stops now writes a final checkpoint: with checkpointing, when a
    /// generation was made since the last checkpoint, and always for a fresh run (so even a
    /// run stopped at generation 0 leaves one).
    pub fn final_checkpoint_due(&self) -> bool {
        self.checkpointing.is_some() && (self.session.since_save > 0 || self.session.fresh)
    }

    /// Writes the checkpoint of `state` (if checkpointing is set), keeping the newest K:
    /// first flushes the observers (what the checkpoint covers is on disk before it), then
    /// restarts the policy's count and clock. Returns the file written.
    pub fn save(&mut self, state: &State<E>) -> Result<Option<PathBuf>> {
        let path = self.save_unpruned(state)?;
        self.prune_checkpoints()?;
        Ok(path)
    }

    /// [`Executor::save`], keeping every older checkpoint: for runs of several executors that
    /// must all have written theirs before any older one goes. Then
    /// [`Executor::prune_checkpoints`] ends the save: the policy counts its cost until then,
    /// waiting for the others included (as the share of time checkpoints take).
    pub fn save_unpruned(&mut self, state: &State<E>) -> Result<Option<PathBuf>> {
        let Some(c) = &self.checkpointing else {
            return Ok(None);
        };
        let t = Instant::now();
        for o in &mut self.observers {
            o.flush()?;
        }
        let path = write_checkpoint_unpruned(c, state)?;
        let s = &mut self.session;
        s.since_save = 0;
        s.open_save = Some(t);
        s.last_cost = Some(t.elapsed().as_secs_f64());
        s.last_save = Instant::now();
        Ok(Some(path))
    }

    /// Deletes all but the newest K checkpoints (nothing without checkpointing), ending the
    /// save in progress ([`Executor::save_unpruned`]).
    pub fn prune_checkpoints(&mut self) -> Result<()> {
        let Some(c) = &self.checkpointing else {
            return Ok(());
        };
        checkpoint::prune(&c.dir, c.policy.keep)?;
        let s = &mut self.session;
        if let Some(t) = s.open_save.take() {
            s.last_cost = Some(t.elapsed().as_secs_f64());
            s.last_save = Instant::now();
        }
        Ok(())
    }

    /// Ends the session at `state`, which stopped for `why`: calls every observer's
    /// [`finish`](Observer::finish), and [`Executor::stopped`] says `why` from now on. (The
    /// final checkpoint is the caller's: see [`Executor::final_checkpoint_due`].)
    pub fn finish(&mut self, state: &State<E>, why: Stopped) -> Result<()> {
        for o in &mut self.observers {
            o.finish(state)?;
        }
        self.stopped = Some(why);
        Ok(())
    }

    /// Writes a checkpoint of `state` now (if checkpointing is set), keeping the newest K,
    /// outside the loop: the observers are not flushed and the policy's clock goes on (see
    /// [`Executor::save`]).
    pub fn write_checkpoint(&self, state: &State<E>) -> Result<Option<PathBuf>> {
        let Some(c) = &self.checkpointing else {
            return Ok(None);
        };
        Ok(Some(write_checkpoint(c, state)?))
    }

    /// Shows the state's newest record to the observers (and keeps it, with a history).
    fn show(&mut self, state: &State<E>) -> Result<()> {
        if let (Some(h), Some(r)) = (self.history.as_mut(), state.record.as_ref()) {
            h.push(r.clone());
        }
        let seconds = self.session.started.elapsed().as_secs_f64();
        for o in &mut self.observers {
            o.observe(state, seconds)?;
        }
        Ok(())
    }

    /// Runs from `state` until a termination condition holds, and returns the final state.
    ///
    /// Observers see the state's last record first (so a fresh run logs generation 0), then every
    /// new generation. A checkpoint is written by the policy, when the stop signal is raised, and
    /// at the end.
    pub fn run(&mut self, mut state: State<E>) -> Result<State<E>> {
        self.start(&state)?;
        let stopped = loop {
            if let Some(why) = self.why_stop(&state) {
                break why;
            }
            if let Err(e) = self.step(&mut state) {
                // What was logged of the generations before the failing one is kept.
                for o in &mut self.observers {
                    let _ = o.flush();
                }
                return Err(e);
            }
            if self.checkpoint_due() {
                self.save(&state)?;
            }
        };
        if self.final_checkpoint_due() {
            self.save(&state)?;
        }
        self.finish(&state, stopped)?;
        Ok(state)
    }
}

/// Writes one checkpoint of `state` by `c` and prunes old ones.
fn write_checkpoint<E: Evolver>(c: &Checkpointing, state: &State<E>) -> Result<PathBuf> {
    let path = write_checkpoint_unpruned(c, state)?;
    checkpoint::prune(&c.dir, c.policy.keep)?;
    Ok(path)
}

/// Writes the checkpoint of `state` as [`write_checkpoint`] does, but keeps every older one
/// (see [`Executor::save_unpruned`]).
fn write_checkpoint_unpruned<E: Evolver>(c: &Checkpointing, state: &State<E>) -> Result<PathBuf> {
    std::fs::create_dir_all(&c.dir).map_err(|e| Error::io(&c.dir, e))?;
    let payload = checkpoint::encode(state);
    let header = Header {
        version: checkpoint::FORMAT_VERSION,
        state_version: checkpoint::STATE_VERSION,
        kind: c.kind.clone(),
        generation: state.generation,
        best: state.best_score(),
    };
    let path = c.dir.join(checkpoint::file_name(state.generation));
    checkpoint::write_atomic(&path, &checkpoint::to_bytes(&header, &payload))?;
    Ok(path)
}

/// Loads the state in the checkpoint at `path`, checking that it is of `kind`.
pub fn load_state<E: Evolver>(path: &Path, kind: &str) -> Result<State<E>> {
    let v = checkpoint::read(path)?;
    if v.header.kind != kind {
        return Err(checkpoint::CheckpointError::Kind {
            path: path.to_owned(),
            found: v.header.kind,
            expected: kind.to_owned(),
        }
        .into());
    }
    Ok(v.decode(path)?)
}
