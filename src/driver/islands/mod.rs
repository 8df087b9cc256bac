//! The island model: K populations of one GA-based system, exchanging their best individuals.
//!
//! An experiment with an `[islands]` table runs K islands of its system (the GA benchmarks and
//! Pittsburgh), each a population of `[ga] population` individuals:
//!
//! ```toml
//! [islands]
//! count = 4          # K islands
//! every = 10         # a migration round every 10 generations
//! migrants = 2       # M individuals sent by each island per round
//! topology = "ring"  # island i sends to i + 1 (mod K); "full": to every other island
//! ```
//!
//! **Migration** is synchronous: after generation g (g a multiple of `every`) every island sends
//! copies of its best M to its neighbours, and each island replaces its worst M by the best M it
//! received (on the ring, exactly its predecessor's M; fully connected, the best M of all the
//! others' migrants, ties to the lower island). Migrants keep the scores they earned on their
//! own island; they are not evaluated again (the arena is the same on every island). The log
//! line of generation g is made before its migration; the checkpoint of g after it.
//!
//! **Seeds**: island i's master generator is the run's (from `seed`) advanced by i Xoshiro256++
//! jumps (2^128 draws each), so the islands' streams never overlap and the result depends only
//! on the seed and K, never on the transport or the thread count.
//!
//! **Transports** ([`Transport`]): threads (every island in one process) or MPI (one island per
//! rank; cargo feature `mpi`). Both give the same per-island states, bit for bit.
//!
//! **Run folder**: `DIR/experiment.toml`, `DIR/log.jsonl` (the archipelago per generation: best
//! and worst over the islands, mean of the means, pooled standard deviation, evaluations of all
//! islands), `DIR/best.json` (the best island's best) and, per island,
//! `DIR/islands/<i>/{log.jsonl, best.json, checkpoints/}`. Every island writes its checkpoint at
//! the same generations: a checkpoint is written when any process's policy says it is due (a
//! reduction), and the stop signal and the target are agreed the same way, so Ctrl-C on one
//! rank ends every rank at the same generation with its checkpoint. A resume continues from
//! the newest generation every island has a good checkpoint of; a checkpoint round prunes
//! older checkpoints only once every island has written its own.
//!
//! **Failures**: every all-gather carries each island's value or its error, so an error of one
//! process between two collectives is told to the others at the next one and every process
//! stops there, naming the island (rank) that failed.

mod launch;
mod transport;

#[cfg(feature = "mpi")]
pub mod mpi;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use animat_genomes::Objective;
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

pub use launch::{choose, launched_ranks, refuse_ranks};
pub use transport::{MAX_THREAD_ISLANDS, Threads, Transport};

use super::experiment::Experiment;
use super::run::{
    Resume, RunOptions, Summary, continue_from, pictures_of, prepare_folder, remove_strays,
    thread_pool, write_json,
};
use crate::checkpoint::{self, Header};
use crate::config::Src;
use crate::evolve::ga::best_first;
use crate::evolve::{Evolver, Migrate};
use crate::executor::{Best, Checkpointing, Executor, Record, State, Stopped, Termination};
use crate::observe::{JsonlLog, Observer, Progress};
use crate::{Error, Result, rng};

/// Who sends migrants to whom.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Topology {
    /// Island i sends to island i + 1 (mod K).
    Ring,
    /// Every island sends to every other.
    Full,
}

fn ring() -> Topology {
    Topology::Ring
}

/// The `[islands]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IslandSpec {
    /// K, the number of islands.
    pub count: usize,
    /// Generations between migration rounds.
    pub every: u64,
    /// M, the individuals each island sends per round (and each island replaces).
    pub migrants: usize,
    /// Who sends to whom (`"ring"`, the default, or `"full"`).
    #[serde(default = "ring")]
    pub topology: Topology,
}

impl IslandSpec {
    /// Checks the values, naming the field.
    pub(crate) fn check(&self, src: &Src<'_>) -> Result<()> {
        src.count(
            "islands",
            "count",
            self.count as u64,
            1,
            crate::limits::ISLANDS,
        )?;
        src.count(
            "islands",
            "every",
            self.every,
            1,
            crate::limits::GENERATIONS,
        )?;
        src.count(
            "islands",
            "migrants",
            self.migrants as u64,
            1,
            crate::limits::POPULATION as u64,
        )?;
        Ok(())
    }

    /// Refuses a count of islands that the transport this process was started for cannot run
    /// (more than the threads transport holds, or other than mpirun's ranks), naming the file,
    /// the field, its line and the value: checked when an experiment is loaded to run.
    pub(crate) fn check_room(&self, src: &Src<'_>) -> Result<()> {
        launch::room(self.count).map_err(|why| src.field("islands", "count", self.count, &why))
    }

    /// The islands that send to island `i`, in island order.
    pub(crate) fn senders(&self, i: usize) -> Vec<usize> {
        let k = self.count;
        match self.topology {
            _ if k < 2 => Vec::new(),
            Topology::Ring => vec![(i + k - 1) % k],
            Topology::Full => (0..k).filter(|&j| j != i).collect(),
        }
    }

    /// Whether generation `g` ends with a migration round.
    pub(crate) fn migrates_after(&self, g: u64) -> bool {
        self.count > 1 && g > 0 && g.is_multiple_of(self.every)
    }
}

/// Individuals with their scores, per island (in island order): what islands send, and what
/// they receive, in a migration round.
pub(crate) type PerIsland<B> = Vec<Vec<(f64, B)>>;

/// One migration round over the states of all K islands in one place, the archipelago's
/// own round with the identity for its all-gather (what the threads transport has): returns
/// what each island received. An error when `states` are not `spec.count`.
pub fn migrate_all<E: Migrate>(
    evolver: &E,
    spec: &IslandSpec,
    states: &mut [E::State],
) -> Result<PerIsland<E::Best>> {
    if states.len() != spec.count {
        return Err(Error::Other(format!(
            "islands: {} states to migrate between, but [islands] count = {}",
            states.len(),
            spec.count
        )));
    }
    let mut all: Vec<&mut E::State> = states.iter_mut().collect();
    migrate(evolver, spec, 0, &mut all, Ok)
}

/// A migration round of the islands `first..first + states.len()` (this process's, `states`
/// their evolver states in island order): each island is ranked once, sends copies of its
/// best M, `gather` brings every island's emigrants (the all-gather, in island order), and
/// each replaces its worst M by the migrants it takes ([`choose_migrants`]). Returns what each
/// of them received.
fn migrate<E: Migrate>(
    evolver: &E,
    spec: &IslandSpec,
    first: usize,
    states: &mut [&mut E::State],
    gather: impl FnOnce(PerIsland<E::Best>) -> Result<PerIsland<E::Best>>,
) -> Result<PerIsland<E::Best>> {
    let rankings: Vec<Vec<usize>> = states.iter().map(|s| evolver.ranking(s)).collect();
    let mine = states
        .iter()
        .zip(&rankings)
        .map(|(s, r)| evolver.emigrants(s, r, spec.migrants))
        .collect();
    let sent = gather(mine)?;
    if sent.len() != spec.count {
        return Err(Error::Other(format!(
            "islands: migrants of {} islands received, but [islands] count = {}",
            sent.len(),
            spec.count
        )));
    }
    let objective = evolver.objective();
    Ok(states
        .iter_mut()
        .zip(&rankings)
        .enumerate()
        .map(|(k, (s, r))| {
            let incoming = choose_migrants(objective, spec, first + k, &sent);
            evolver.immigrate(s, r, &incoming);
            incoming
        })
        .collect())
}

/// The migrants island `i` takes of what every island `sent` (in island order): its senders'
/// emigrants in sender order, the best M of them.
fn choose_migrants<B: Clone>(
    objective: Objective,
    spec: &IslandSpec,
    i: usize,
    sent: &[Vec<(f64, B)>],
) -> Vec<(f64, B)> {
    let pool: Vec<&(f64, B)> = spec.senders(i).into_iter().flat_map(|j| &sent[j]).collect();
    if pool.len() <= spec.migrants {
        return pool.into_iter().cloned().collect();
    }
    let scores: Vec<f64> = pool.iter().map(|p| p.0).collect();
    let mut order = Vec::new();
    best_first(objective, &scores, &mut order);
    order
        .into_iter()
        .take(spec.migrants)
        .map(|k| pool[k].clone())
        .collect()
}

/// The folder of all islands of the run folder `dir`.
pub(crate) fn islands_root(dir: &Path) -> PathBuf {
    dir.join("islands")
}

/// The folder of island `i` of the run folder `dir`.
pub(crate) fn island_dir(dir: &Path, i: usize) -> PathBuf {
    islands_root(dir).join(i.to_string())
}

fn checkpoints_of(dir: &Path, i: usize) -> PathBuf {
    island_dir(dir, i).join("checkpoints")
}

/// How an island ended: what the summary shows of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IslandEnd {
    /// The island.
    pub island: usize,
    /// Its best score so far.
    pub best: f64,
    /// Its evaluations so far.
    pub evaluations: u64,
    /// The digest of its state.
    pub digest: String,
    /// Wall times of this session on the island's process (with threads, of all islands
    /// together), in microseconds: the median generation's step (evaluations included).
    pub step_us: f64,
    /// The median all-gather of a generation's reports (the synchronisation every generation).
    pub sync_us: f64,
    /// The median migration round (choosing, encoding, the all-gather, decoding, replacing);
    /// NaN without one.
    pub migration_us: f64,
}

impl IslandEnd {
    /// Whether two ends are of the same state (everything but the wall times).
    pub fn same(&self, o: &Self) -> bool {
        (
            self.island,
            self.best.to_bits(),
            self.evaluations,
            &self.digest,
        ) == (o.island, o.best.to_bits(), o.evaluations, &o.digest)
    }
}

fn median_us(v: Vec<f64>) -> f64 {
    crate::stats::median(v) * 1e6
}

/// One island's checkpoint, as `animat inspect` shows it.
#[derive(Clone, Debug)]
pub struct IslandCheckpoint {
    /// The island.
    pub island: usize,
    /// The checkpoint file.
    pub path: PathBuf,
    /// Its header.
    pub header: Header,
    /// The digest of its state.
    pub digest: String,
}

fn decode<T: DeserializeOwned>(bytes: &[u8], what: &str) -> Result<T> {
    bincode::serde::decode_from_slice(bytes, bincode::config::standard())
        .map(|(v, _)| v)
        .map_err(|e| Error::Other(format!("islands: {what} received do not decode: {e}")))
}

/// Whether the run folder `dir` holds island checkpoints already.
pub(crate) fn run_in(dir: &Path) -> Result<bool> {
    for i in island_folders(dir)? {
        if !checkpoint::list(&checkpoints_of(dir, i))?.is_empty() {
            return Ok(true);
        }
    }
    Ok(false)
}

/// Whether this process writes the run folder's shared files: always, except on MPI ranks
/// other than 0.
pub(crate) fn leader() -> bool {
    #[cfg(feature = "mpi")]
    if let Some(m) = mpi::Mpi::world() {
        return m.local().start == 0;
    }
    true
}

/// The island folders (`islands/<i>/`, with or without checkpoints) of the run folder `dir`.
fn island_folders(dir: &Path) -> Result<Vec<usize>> {
    let root = islands_root(dir);
    let rd = match std::fs::read_dir(&root) {
        Ok(rd) => rd,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(Error::io(&root, e)),
    };
    let mut out = Vec::new();
    for e in rd {
        let e = e.map_err(|e| Error::io(&root, e))?;
        if let Some(i) = e.file_name().to_str().and_then(|s| s.parse::<usize>().ok())
            && e.path().is_dir()
        {
            out.push(i);
        }
    }
    out.sort_unstable();
    Ok(out)
}

/// Refuses a run folder whose island folders are not `0..count` (naming both counts); returns
/// the islands without a checkpoint yet (of a run stopped before its first checkpoint round was
/// complete).
fn check_on_disk(dir: &Path, count: usize) -> Result<Vec<usize>> {
    let found = island_folders(dir)?;
    if found.len() != count || found.iter().enumerate().any(|(k, &i)| k != i) {
        return Err(Error::Other(format!(
            "{}: the run has {} islands (folders {found:?}), but {count} islands were asked \
             for; a run resumes only with its own number of islands",
            islands_root(dir).display(),
            found.len()
        )));
    }
    Ok(found
        .into_iter()
        .filter(|&i| checkpoint::list(&checkpoints_of(dir, i)).map_or(true, |l| l.is_empty()))
        .collect())
}

/// [`check_on_disk`], refusing a run of which some island has no checkpoint, naming the island
/// (for what reads a run's checkpoints without running it: `inspect`, pictures).
fn check_all_saved(dir: &Path, count: usize) -> Result<()> {
    let missing = check_on_disk(dir, count)?;
    if !missing.is_empty() {
        return Err(Error::Other(format!(
            "{}: island{} {missing:?} {} no checkpoint (the run stopped before its first \
             checkpoint round was complete), so there is nothing to read yet; `animat resume {}` \
             runs it again from generation 0",
            islands_root(dir).display(),
            if missing.len() == 1 { "" } else { "s" },
            if missing.len() == 1 { "has" } else { "have" },
            dir.display(),
        )));
    }
    Ok(())
}

/// The generations of island `i`'s checkpoints that a resume of `exp` can continue from,
/// newest first.
fn usable_generations(exp: &Experiment, dir: &Path, i: usize) -> Result<Vec<u64>> {
    Ok(checkpoint::list(&checkpoints_of(dir, i))?
        .into_iter()
        .filter_map(|(g, p)| exp.system.probe(&p).is_ok().then_some(g))
        .collect())
}

/// The newest generation in every list (each newest first), if any.
fn common_newest(lists: &[Vec<u64>]) -> Option<u64> {
    let first = lists.first()?;
    first
        .iter()
        .copied()
        .find(|g| lists.iter().all(|l| l.contains(g)))
}

/// Each of `islands`' checkpoints at the newest generation all of them have a usable
/// checkpoint of: what a resume continues from (all islands on this machine's disk).
pub(crate) fn newest_common(
    exp: &Experiment,
    dir: &Path,
    islands: std::ops::Range<usize>,
) -> Result<Vec<IslandCheckpoint>> {
    check_all_saved(dir, islands.len())?;
    let lists: Vec<Vec<u64>> = islands
        .clone()
        .map(|i| usable_generations(exp, dir, i))
        .collect::<Result<_>>()?;
    let g = common_newest(&lists).ok_or_else(|| no_common(dir, &lists))?;
    islands
        .map(|i| {
            let path = checkpoints_of(dir, i).join(checkpoint::file_name(g));
            let v = checkpoint::read(&path)?;
            Ok(IslandCheckpoint {
                island: i,
                digest: v.digest(),
                header: v.header,
                path,
            })
        })
        .collect()
}

fn no_common(dir: &Path, lists: &[Vec<u64>]) -> Error {
    let each: Vec<String> = lists
        .iter()
        .enumerate()
        .map(|(i, l)| format!("island {i}: {l:?}"))
        .collect();
    Error::Other(format!(
        "{}: no generation has a usable checkpoint of every island ({})",
        islands_root(dir).display(),
        each.join("; ")
    ))
}

/// What each process tells the others of each of its islands after every generation.
#[derive(Serialize, Deserialize)]
struct Tick<B> {
    /// Why this island would stop now ([`Executor::why_stop`]), if it would.
    stop: Option<Stopped>,
    /// Whether this process wishes a checkpoint now (its islands' executors say one is due,
    /// [`Executor::checkpoint_due`]).
    due: bool,
    /// The island's newest record.
    record: Option<Record>,
    /// The island's best, only when it may lead the archipelago now ([`may_lead`]): so the
    /// process of island 0 shows the leading island's best, and a best travels only when it
    /// may be shown.
    best: Option<Best<B>>,
}

/// Whether an island's `best` (its state at `generation`) may be the archipelago's best now,
/// so that it is sent: nothing was shown yet (`shown`: the archipelago's best score before
/// this generation), or it was found in this generation and is at least as good as `shown`.
/// Since a best so far only improves, an island that does not send leads only if it led
/// before, and then its best was sent already.
fn may_lead<B>(best: &Best<B>, generation: u64, shown: Option<f64>, objective: Objective) -> bool {
    shown.is_none_or(|s| best.generation == generation && !objective.better(s, best.score))
}

/// The island whose best so far leads the archipelago by the ticks' records (ties to the
/// lower island: the one [`combine`] takes its best so far from).
fn leading<B>(ticks: &[Tick<B>], objective: Objective) -> Option<usize> {
    let mut lead: Option<(usize, f64)> = None;
    for (i, t) in ticks.iter().enumerate() {
        if let Some(r) = &t.record
            && lead.is_none_or(|(_, b)| objective.better(r.best_so_far, b))
        {
            lead = Some((i, r.best_so_far));
        }
    }
    lead.map(|(i, _)| i)
}

/// Takes in a generation's ticks on every process: the archipelago's best score into `shown`,
/// and on the process that shows the archipelago the leading island's best into `best` when
/// it was sent (else the leader led before and `best` holds its best already).
fn follow<B>(
    ticks: &mut [Tick<B>],
    objective: Objective,
    shown: &mut Option<f64>,
    best: Option<&mut Option<Best<B>>>,
) {
    let Some(l) = leading(ticks, objective) else {
        return;
    };
    *shown = ticks[l].record.as_ref().map(|r| r.best_so_far);
    if let (Some(view), Some(b)) = (best, ticks[l].best.take()) {
        *view = Some(b);
    }
}

/// Why the archipelago stops, from its islands' reasons ([`Executor::why_stop`]): the first
/// by precedence, so any island's target, then the generation limit, then any process's
/// signal.
fn agreed(reasons: impl IntoIterator<Item = Option<Stopped>>) -> Option<Stopped> {
    reasons.into_iter().flatten().min()
}

/// One island this process runs: its state and the executor that makes its generations.
struct Island<E: Evolver> {
    index: usize,
    state: State<E>,
    exec: Executor<E>,
}

/// The archipelago's record: best and worst over the islands, the mean of their means, the
/// pooled standard deviation, all evaluations.
fn combine(records: &[Record], objective: Objective) -> Record {
    let pick = |f: fn(&Record) -> f64, best: bool| {
        records
            .iter()
            .map(f)
            .reduce(|a, b| if objective.better(b, a) == best { b } else { a })
    };
    let n = records.len().max(1) as f64;
    let mean = records.iter().map(|r| r.mean).sum::<f64>() / n;
    let var = records
        .iter()
        .map(|r| r.std * r.std + (r.mean - mean) * (r.mean - mean))
        .sum::<f64>()
        / n;
    Record {
        generation: records.first().map_or(0, |r| r.generation),
        best: pick(|r| r.best, true).unwrap_or(f64::NAN),
        mean,
        worst: pick(|r| r.worst, false).unwrap_or(f64::NAN),
        std: var.sqrt(),
        evaluations: records.iter().map(|r| r.evaluations).sum(),
        best_so_far: pick(|r| r.best_so_far, true).unwrap_or(f64::NAN),
        extra: Vec::new(),
    }
}

fn spec_of(exp: &Experiment) -> Result<&IslandSpec> {
    exp.islands
        .as_ref()
        .ok_or_else(|| Error::Other("the experiment has no [islands] table".into()))
}

/// Runs `evolver` (built from `exp`, which has `[islands]`) as islands in the run folder `dir`,
/// on the transport the process was started for ([`choose`]).
pub(crate) fn drive<E>(
    evolver: E,
    exp: &Experiment,
    dir: &Path,
    from: Option<Resume>,
    opts: &RunOptions,
) -> Result<Summary>
where
    E: Migrate + Send,
{
    let spec = spec_of(exp)?;
    let transport = choose(spec.count)
        .map_err(|e| Error::Other(format!("{}: {e}", dir.join("experiment.toml").display())))?;
    drive_on(evolver, exp, dir, from.is_some(), opts, transport.as_ref())
}

/// Runs `evolver` as islands on `transport`: from the start, or (`resume`) from the newest
/// generation every island has a usable checkpoint of.
pub fn drive_on<E, T>(
    evolver: E,
    exp: &Experiment,
    dir: &Path,
    resume: bool,
    opts: &RunOptions,
    transport: &T,
) -> Result<Summary>
where
    E: Migrate + Send,
    T: Transport + Sync + ?Sized,
{
    let spec = spec_of(exp)?.clone();
    let file = dir.join("experiment.toml");
    if transport.count() != spec.count {
        return Err(Error::IslandCount {
            experiment: file,
            expected: spec.count,
            found: transport.describe(),
        });
    }
    if spec.migrants >= evolver.population() {
        return Err(Error::Other(format!(
            "{}: field `islands.migrants` = {}: fewer than the population ({})",
            file.display(),
            spec.migrants,
            evolver.population()
        )));
    }
    let pool = thread_pool(opts.threads.unwrap_or(exp.threads))?;
    pool.install(|| archipelago(evolver, exp, &spec, dir, resume, opts, transport))
}

/// The executor of island `i` of the run folder `dir`: `exp`'s termination, its log
/// (`islands/<i>/log.jsonl`) and checkpoints (`islands/<i>/checkpoints/`), the stop signal.
fn island_executor<E: Evolver + Send>(
    evolver: &Arc<E>,
    exp: &Experiment,
    dir: &Path,
    i: usize,
    opts: &RunOptions,
) -> Executor<Arc<E>> {
    let exec = Executor::new(evolver.clone())
        .terminate(Termination {
            generations: exp.generations,
            target: exp.target,
        })
        .checkpoint(Checkpointing {
            dir: checkpoints_of(dir, i),
            kind: exp.kind().to_string(),
            policy: exp.checkpoint.clone(),
        })
        .observe(JsonlLog::new(island_dir(dir, i).join("log.jsonl")));
    match &opts.stop {
        Some(stop) => exec.stop_signal(stop.clone()),
        None => exec,
    }
}

/// The states of the islands `local` at the newest generation every island has a usable
/// checkpoint of (agreed with the other processes); newer checkpoints are moved aside.
fn resumed_states<E: Evolver, T: Transport + ?Sized>(
    exp: &Experiment,
    dir: &Path,
    local: std::ops::Range<usize>,
    transport: &T,
) -> Result<Vec<State<E>>> {
    let kind = exp.kind();
    let mine: Vec<Vec<u64>> = local
        .clone()
        .map(|i| usable_generations(exp, dir, i))
        .collect::<Result<_>>()
        .map_err(|e| tell(transport, e))?;
    let lists = agree(transport, mine, "checkpoint lists")?;
    let g = common_newest(&lists).ok_or_else(|| no_common(dir, &lists))?;
    local
        .map(|i| {
            let ckpts = checkpoints_of(dir, i);
            let path = ckpts.join(checkpoint::file_name(g));
            let state: State<E> = crate::executor::load_state(&path, kind)?;
            // Checkpoints ahead of the common generation (an island that wrote one more
            // before a crash) are kept, out of the way of the checkpoints to come.
            continue_from(exp, dir, &path, &state, "bin.ahead")?;
            Ok(state)
        })
        .collect::<Result<_>>()
        .map_err(|e| tell(transport, e))
}

fn archipelago<E, T>(
    evolver: E,
    exp: &Experiment,
    spec: &IslandSpec,
    dir: &Path,
    resume: bool,
    opts: &RunOptions,
    transport: &T,
) -> Result<Summary>
where
    E: Migrate + Send,
    T: Transport + Sync + ?Sized,
{
    let t0 = Instant::now();
    let local = transport.local();
    let first = local.start == 0;
    let model = exp.model_toml()?;
    let evolver = Arc::new(evolver);
    let objective = evolver.objective();
    // An error of this process between two collectives is told to the others at the next one
    // (`told`), so that every process returns there instead of waiting for this one.
    let told = |e: Error| tell(transport, e);
    // Before the island folders are made, so that it sees the run's own. A run stopped before
    // any island wrote its first checkpoint starts again from its seed: the same run, from
    // generation 0.
    let asked_resume = resume;
    let resume = resume
        && !island_folders(dir).map_err(told)?.is_empty()
        && check_on_disk(dir, spec.count).map_err(told)?.is_empty();
    for i in local.clone() {
        prepare_folder(&island_dir(dir, i)).map_err(told)?;
        remove_strays(&island_dir(dir, i)).map_err(told)?;
    }
    // One executor per island of this process, all driving the one evolver.
    let mut execs: Vec<Executor<Arc<E>>> = local
        .clone()
        .map(|i| island_executor(&evolver, exp, dir, i, opts))
        .collect();

    // The initial states: fresh, or at the newest generation all islands can continue from.
    let states: Vec<State<Arc<E>>> = if resume {
        resumed_states(exp, dir, local.clone(), transport)?
    } else {
        let rngs = island_rngs(exp.seed, local.clone());
        execs
            .par_iter_mut()
            .zip(rngs)
            .map(|(exec, r)| exec.init_with(exp.seed, r, &model))
            .collect::<Result<_>>()
            .map_err(told)?
    };
    let resumed_from = asked_resume.then(|| states[0].generation);
    let mut islands: Vec<Island<Arc<E>>> = local
        .clone()
        .zip(execs.into_iter().zip(states))
        .map(|(index, (exec, state))| Island { index, state, exec })
        .collect();
    for isl in &mut islands {
        isl.exec.start(&isl.state).map_err(told)?;
    }
    // The archipelago's log and progress bar, on the process of island 0: they see a state
    // whose record and best are the archipelago's (island 0's state otherwise).
    let mut view: Option<State<Arc<E>>> = first.then(|| {
        let s = &islands[0].state;
        State {
            config: String::new(),
            seed: s.seed,
            generation: s.generation,
            evaluations: s.evaluations,
            rng: s.rng.clone(),
            evolver: s.evolver.clone(),
            records: s.records,
            record: s.record.clone(),
            best: None,
        }
    });
    let mut whole: Vec<Box<dyn Observer<Arc<E>>>> = Vec::new();
    if let Some(v) = view.as_mut() {
        whole.push(Box::new(JsonlLog::new(dir.join("log.jsonl"))));
        if opts.progress {
            whole.push(Box::new(Progress::new(exp.generations)));
        }
        for o in &mut whole {
            o.start(v).map_err(told)?;
        }
    }
    let wrote_initial = islands[0].state.generation == 0 && islands[0].state.record.is_some();
    let started = Instant::now();

    // One all-gather per generation: stop reasons, checkpoint wishes, records and the bests
    // that may lead; then every process follows the leader (`shown`, the view's best).
    let mut shown: Option<f64> = None;
    let gather = |islands: &[Island<Arc<E>>],
                  shown: &mut Option<f64>,
                  view: &mut Option<State<Arc<E>>>|
     -> Result<Vec<Tick<E::Best>>> {
        // This process wishes a checkpoint when each of its islands' executors does: they
        // count the same generations, and the first island's save lasts from its write to the
        // end of the round (all islands written, the collective, its prune), so its budget of
        // `[checkpoint]` is that of all the process's islands together.
        let due = islands.iter().all(|isl| isl.exec.checkpoint_due());
        let mine = islands
            .iter()
            .map(|isl| {
                let s = &isl.state;
                Tick {
                    stop: isl.exec.why_stop(s),
                    due,
                    record: s.record.clone(),
                    best: s
                        .best
                        .as_ref()
                        .filter(|b| may_lead(b, s.generation, *shown, objective))
                        .cloned(),
                }
            })
            .collect();
        let mut ticks = agree(transport, mine, "generation reports")?;
        follow(
            &mut ticks,
            objective,
            shown,
            view.as_mut().map(|v| &mut v.best),
        );
        Ok(ticks)
    };
    let show = |view: &mut Option<State<Arc<E>>>,
                whole: &mut Vec<Box<dyn Observer<Arc<E>>>>,
                ticks: &[Tick<E::Best>],
                islands: &[Island<Arc<E>>]|
     -> Result<()> {
        let Some(v) = view.as_mut() else {
            return Ok(());
        };
        let records: Vec<Record> = ticks.iter().filter_map(|t| t.record.clone()).collect();
        if records.len() != ticks.len() {
            return Ok(());
        }
        let r = combine(&records, objective);
        let s = &islands[0].state;
        v.generation = s.generation;
        v.records = s.records;
        v.evaluations = r.evaluations;
        v.record = Some(r);
        for o in whole.iter_mut() {
            o.observe(v, started.elapsed().as_secs_f64())?;
        }
        Ok(())
    };
    let (mut step_t, mut sync_t, mut mig_t) = (Vec::new(), Vec::new(), Vec::new());
    let mut ticks = gather(&islands, &mut shown, &mut view)?;
    if wrote_initial {
        show(&mut view, &mut whole, &ticks, &islands).map_err(told)?;
    }
    let stopped = loop {
        if let Some(why) = agreed(ticks.iter().map(|t| t.stop)) {
            break why;
        }
        // Every island's generation, its record and its log line (made before the migration).
        let t = Instant::now();
        islands
            .par_iter_mut()
            .try_for_each(|isl| isl.exec.step(&mut isl.state))
            .map_err(told)?;
        step_t.push(t.elapsed().as_secs_f64());
        if spec.migrates_after(islands[0].state.generation) {
            let t = Instant::now();
            let mut states: Vec<&mut E::State> = islands
                .iter_mut()
                .map(|isl| &mut isl.state.evolver)
                .collect();
            migrate(&*evolver, spec, local.start, &mut states, |mine| {
                agree(transport, mine, "migrants")
            })?;
            mig_t.push(t.elapsed().as_secs_f64());
        }
        let t = Instant::now();
        ticks = gather(&islands, &mut shown, &mut view)?;
        sync_t.push(t.elapsed().as_secs_f64());
        show(&mut view, &mut whole, &ticks, &islands).map_err(told)?;
        if ticks.iter().any(|t| t.due) {
            write_all(&mut islands, &mut whole, transport)?;
        }
    };
    // The islands made the same generations and checkpoints, so they agree on the last one.
    if islands.iter().any(|isl| isl.exec.final_checkpoint_due()) {
        write_all(&mut islands, &mut whole, transport)?;
    }
    for isl in &mut islands {
        isl.exec.finish(&isl.state, stopped).map_err(told)?;
        if let Some(b) = &isl.state.best {
            write_json(&island_dir(dir, isl.index).join("best.json"), b).map_err(told)?;
        }
    }
    if let Some(v) = view.as_ref() {
        for o in &mut whole {
            o.finish(v).map_err(told)?;
        }
    }
    // The end of every island, to the process of island 0.
    let (step_us, sync_us, migration_us) = (median_us(step_t), median_us(sync_t), median_us(mig_t));
    let mine = islands
        .iter()
        .map(|isl| {
            let end = IslandEnd {
                island: isl.index,
                best: isl.state.best_score(),
                evaluations: isl.state.evaluations,
                digest: isl.state.digest(),
                step_us,
                sync_us,
                migration_us,
            };
            let best = isl
                .state
                .best
                .as_ref()
                .map(serde_json::to_string_pretty)
                .transpose()
                .map_err(|e| Error::Other(e.to_string()));
            best.map(|b| (end, b))
        })
        .collect::<Result<_>>()
        .map_err(told)?;
    // The last collective: an error after it is this process's alone (`main` then ends every
    // rank with MPI_Abort).
    let ends: Vec<(IslandEnd, Option<String>)> = agree(transport, mine, "island summaries")?;
    let generation = islands[0].state.generation;
    let mut summary = Summary {
        dir: dir.to_owned(),
        generation,
        best: f64::NAN,
        evaluations: ends.iter().map(|e| e.0.evaluations).sum(),
        digest: String::new(),
        stopped,
        seconds: t0.elapsed().as_secs_f64(),
        skipped: Vec::new(),
        resumed_from,
        pictures: Vec::new(),
        warnings: Vec::new(),
        islands: Vec::new(),
        secondary: !first,
    };
    if !first {
        return Ok(summary);
    }
    // The best island (ties to the lower one) gives the run's best.json.
    let mut champion: Option<usize> = None;
    for (i, (e, _)) in ends.iter().enumerate() {
        if !e.best.is_nan() && champion.is_none_or(|c| objective.better(e.best, ends[c].0.best)) {
            champion = Some(i);
        }
    }
    if let Some(c) = champion {
        summary.best = ends[c].0.best;
        if let Some(json) = &ends[c].1 {
            checkpoint::write_atomic(&dir.join("best.json"), json.as_bytes())?;
        }
    }
    let digests: Vec<&str> = ends.iter().map(|e| e.0.digest.as_str()).collect();
    summary.digest = blake3::hash(digests.join("\n").as_bytes())
        .to_hex()
        .to_string();
    summary.islands = ends.into_iter().map(|e| e.0).collect();
    match pictures_of(exp, dir) {
        Ok(p) => summary.pictures = p,
        Err(e) => summary.warnings.push(format!("pictures not drawn: {e}")),
    }
    Ok(summary)
}

/// A checkpoint round: flushes the logs, writes every local island's checkpoint (its
/// executor's [`save_unpruned`](Executor::save_unpruned)), waits until every island has
/// written its own (a collective), and only then prunes the older ones, so that a crash in
/// the middle of a round leaves the previous round on every island (even with
/// `[checkpoint] keep = 1`).
fn write_all<E: Evolver, T: Transport + ?Sized>(
    islands: &mut [Island<E>],
    whole: &mut [Box<dyn Observer<E>>],
    transport: &T,
) -> Result<()> {
    let written = (|| -> Result<Vec<()>> {
        for o in whole.iter_mut() {
            o.flush()?;
        }
        for isl in islands.iter_mut() {
            isl.exec.save_unpruned(&isl.state)?;
        }
        Ok(vec![(); islands.len()])
    })()
    .map_err(|e| tell(transport, e))?;
    agree(transport, written, "checkpoint round")?;
    for isl in islands.iter_mut() {
        isl.exec
            .prune_checkpoints()
            .map_err(|e| tell(transport, e))?;
    }
    Ok(())
}
/// The all-gather of every island's value (`local`: this process's islands, in order), with
/// an error vote: when another process told a failure instead ([`tell`]), every process
/// returns the error naming the rank that failed.
fn agree<T, Tr>(transport: &Tr, local: Vec<T>, what: &str) -> Result<Vec<T>>
where
    T: Serialize + DeserializeOwned,
    Tr: Transport + ?Sized,
{
    let mine = local
        .iter()
        .map(|v| checkpoint::encode(&Ok::<&T, &str>(v)))
        .collect();
    let all = transport.all_gather(mine)?;
    let mut out = Vec::with_capacity(all.len());
    for (i, b) in all.iter().enumerate() {
        match decode::<std::result::Result<T, String>>(b, what)? {
            Ok(v) => out.push(v),
            Err(msg) => {
                return Err(Error::Other(format!(
                    "island {i} (MPI rank {i}) failed: {msg}\nevery island stopped with it"
                )));
            }
        }
    }
    Ok(out)
}

/// Tells the other processes of the run that this one failed with `e`, in the collective they
/// wait in ([`agree`] there returns the failure), and gives `e` back to return.
fn tell<Tr: Transport + ?Sized>(transport: &Tr, e: Error) -> Error {
    let msg = e.to_string();
    let mine = transport
        .local()
        .map(|_| checkpoint::encode(&Err::<(), &str>(&msg)))
        .collect();
    // Whatever the others answer, this process stops with its own error.
    let _ = transport.all_gather(mine);
    e
}

/// The master generators of the islands `local`: island i's is the run's advanced by i
/// Xoshiro256++ jumps, made by jumping one generator along (not from the start per island).
fn island_rngs(seed: u64, local: std::ops::Range<usize>) -> Vec<rng::MasterRng> {
    let mut r = rng::master(seed);
    for _ in 0..local.start {
        r.jump();
    }
    local
        .map(|_| {
            let mine = r.clone();
            r.jump();
            mine
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(count: usize, topology: Topology) -> IslandSpec {
        IslandSpec {
            count,
            every: 1,
            migrants: 2,
            topology,
        }
    }

    #[test]
    fn senders_of_ring_and_full() {
        let r = spec(4, Topology::Ring);
        assert_eq!(r.senders(0), vec![3]);
        assert_eq!(r.senders(2), vec![1]);
        let f = spec(3, Topology::Full);
        assert_eq!(f.senders(1), vec![0, 2]);
        assert!(spec(1, Topology::Ring).senders(0).is_empty());
    }

    #[test]
    fn full_topology_takes_the_best_m_of_the_pool() {
        let f = spec(3, Topology::Full);
        let sent: Vec<Vec<(f64, usize)>> = (0..3)
            .map(|j| vec![(j as f64 + 0.5, j), (j as f64 * 10.0, j)])
            .collect();
        let got = choose_migrants(Objective::Minimize, &f, 1, &sent);
        // From island 0: 0.5, 0.0; from island 2: 2.5, 20.0 -> the two smallest.
        assert_eq!(got, vec![(0.0, 0), (0.5, 0)]);
    }

    fn tick(best_so_far: f64, best: Option<(u64, &'static str)>) -> Tick<&'static str> {
        Tick {
            stop: None,
            due: false,
            record: Some(Record {
                generation: 7,
                best: best_so_far,
                mean: best_so_far,
                worst: best_so_far,
                std: 0.0,
                evaluations: 10,
                best_so_far,
                extra: Vec::new(),
            }),
            best: best.map(|(generation, individual)| Best {
                score: best_so_far,
                generation,
                individual,
            }),
        }
    }

    #[test]
    fn the_view_shows_the_leading_islands_best() {
        let min = Objective::Minimize;
        // Island 1 leads (ties to the lower island: island 2's equal best is not shown).
        let mut ticks = vec![
            tick(5.0, Some((0, "zero"))),
            tick(2.0, Some((3, "one"))),
            tick(2.0, Some((7, "two"))),
        ];
        let (mut shown, mut view) = (None, None);
        follow(&mut ticks, min, &mut shown, Some(&mut view));
        assert_eq!(shown, Some(2.0));
        let b = view.clone().expect("a best shown");
        assert_eq!((b.individual, b.generation, b.score), ("one", 3, 2.0));
        // Next generation island 0 improves but not past island 1: it does not send, and
        // the view keeps island 1's best.
        let zero = Best {
            score: 3.0,
            generation: 8,
            individual: "zero",
        };
        assert!(!may_lead(&zero, 8, shown, min));
        let mut ticks = vec![tick(3.0, None), tick(2.0, None), tick(2.0, None)];
        follow(&mut ticks, min, &mut shown, Some(&mut view));
        assert_eq!(view.as_ref().map(|b| b.individual), Some("one"));
        // Then island 0 reaches island 1's best: it sends, and leads (the lower island).
        let zero = Best { score: 2.0, ..zero };
        assert!(may_lead(&zero, 8, shown, min));
        assert!(
            !may_lead(&zero, 9, shown, min),
            "found before this generation"
        );
        let mut ticks = vec![
            tick(2.0, Some((8, "zero"))),
            tick(2.0, None),
            tick(2.0, None),
        ];
        follow(&mut ticks, min, &mut shown, Some(&mut view));
        assert_eq!(
            view.map(|b| (b.individual, b.generation)),
            Some(("zero", 8))
        );
        // Before anything was shown every island sends.
        assert!(may_lead(&zero, 9, None, min));
    }

    #[test]
    fn the_islands_stop_for_the_first_reason_by_precedence() {
        use Stopped::{Generations, Signal, Target};
        assert_eq!(agreed([None, None]), None);
        assert_eq!(agreed([Some(Signal), None]), Some(Signal));
        assert_eq!(agreed([Some(Signal), Some(Generations)]), Some(Generations));
        assert_eq!(
            agreed([Some(Generations), Some(Signal), Some(Target)]),
            Some(Target)
        );
    }

    #[test]
    fn combined_record_pools_the_islands() {
        let r = |best: f64, mean: f64, std: f64| Record {
            generation: 3,
            best,
            mean,
            worst: mean + 1.0,
            std,
            evaluations: 10,
            best_so_far: best,
            extra: Vec::new(),
        };
        let c = combine(&[r(1.0, 2.0, 0.0), r(3.0, 4.0, 0.0)], Objective::Minimize);
        assert_eq!((c.best, c.worst, c.mean, c.std), (1.0, 5.0, 3.0, 1.0));
        assert_eq!(c.evaluations, 20);
    }
}
