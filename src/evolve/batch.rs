//! Seeded batch evaluation over rayon's threads, with results independent of the thread count.
//!
//! Any evolver that scores several things per generation (the [`Ga`](crate::Ga)'s offspring,
//! Pittsburgh's rule sets) draws one seed per item from its master generator and hands items and
//! seeds to a [`Batch`]. Every item is evaluated with a generator made from its own seed only,
//! so which thread runs it, and in which order, changes nothing but the speed.
//!
//! ```
//! use animat::evolve::batch::{Batch, Split};
//! use animat::rng;
//! use rand::RngExt;
//!
//! let mut master = rng::master(7);
//! let items = vec![1.0, 2.0, 3.0];
//! let mut seeds = Vec::new();
//! rng::seeds(&mut master, items.len(), &mut seeds);
//! let f = |_: usize, x: &f64, r: &mut rng::WorkerRng| Ok(x + r.random::<f64>());
//! let auto = Batch::new(Split::Auto).evaluate(&items, &seeds, f).unwrap();
//! let forced = Batch::new(Split::Always).evaluate(&items, &seeds, f).unwrap();
//! assert_eq!(auto, forced);
//! ```

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::rng::{self, WorkerRng};
use crate::{Error, Result};

/// How a batch is split over rayon's threads (`split` in [`GaParams`](crate::GaParams)).
///
/// The choice decides only how fast a batch runs, never what it computes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Split {
    /// In parallel when the pool has more than one thread and the measured work is worth
    /// splitting (at least two tasks of about 20 microseconds; the tasks are then evened out
    /// over the threads, so they can be shorter), else sequentially on the calling thread.
    /// Cheap batches (OneMax with 100 bits) stay sequential.
    #[default]
    Auto,
    /// Always through rayon, whatever the work costs: part `k` runs on the pool's thread
    /// `k mod threads` (a broadcast to every thread), so a pool of `n` threads really runs
    /// the batch on `n` threads when there are at least `n` parts. For tests of the
    /// thread-count independence, which cheap work would otherwise never exercise.
    Always,
}

/// Below this much work (nanoseconds) a parallel task costs more in rayon's overhead than it
/// gains.
const TASK_NS: u64 = 20_000;

/// A seeded batch evaluator: a [`Split`] and the measured cost of a part, which decides (in
/// [`Split::Auto`]) how finely the next batches are split.
#[derive(Debug, Default)]
pub struct Batch {
    split: Split,
    /// Measured nanoseconds of work per part (0 = not yet measured: split finely).
    part_ns: AtomicU64,
}

impl Batch {
    /// A batch evaluator splitting by `split`.
    pub fn new(split: Split) -> Self {
        Self {
            split,
            part_ns: AtomicU64::new(0),
        }
    }

    /// The split.
    pub fn split(&self) -> Split {
        self.split
    }

    /// Evaluates every item with a generator seeded by its own seed (`seeds[i]` for
    /// `items[i]`, through [`rng::worker`]); `f` gets the item's index too. The results are in
    /// the items' order and do not depend on the thread count or the split. On errors, the
    /// error of the first failing item (by index) is returned.
    pub fn evaluate<T: Sync, U: Send>(
        &self,
        items: &[T],
        seeds: &[u64],
        f: impl Fn(usize, &T, &mut WorkerRng) -> Result<U> + Sync,
    ) -> Result<Vec<U>> {
        let mut out: Vec<Option<U>> = (0..items.len()).map(|_| None).collect();
        let mut parts: Vec<(&T, &mut Option<U>)> = items.iter().zip(out.iter_mut()).collect();
        self.for_each(&mut parts, seeds, |k, (item, slot), seed| {
            **slot = Some(f(k, item, &mut rng::worker(seed))?);
            Ok(())
        })?;
        drop(parts);
        Ok(out
            .into_iter()
            .map(|u| u.expect("for_each ran every part"))
            .collect())
    }

    /// Runs `f(k, &mut parts[k], seeds[k])` for every part, in parallel or not as the split
    /// says. A part is whatever the caller makes of its data (the GA: a pair of children and
    /// their two scores); `f` must depend only on its arguments, so that the outcome is the
    /// same on any thread. The error of the first failing part (by index) is returned.
    pub fn for_each<P: Send>(
        &self,
        parts: &mut [P],
        seeds: &[u64],
        f: impl Fn(usize, &mut P, u64) -> Result<()> + Sync,
    ) -> Result<()> {
        // `()` outputs take no memory: this allocates nothing.
        let mut none = vec![(); parts.len()];
        self.for_each_chunks(
            parts,
            &mut none,
            1,
            seeds,
            |_, _| {},
            |k, p, _, s| f(k, &mut p[0], s),
        )
    }

    /// Runs `f(k, items_k, outs_k, seeds[k])` for every chunk `k` of `size` items (the last one
    /// may be shorter) and the matching chunk of `outs`, in parallel or not as the split says,
    /// like [`Batch::for_each`] but without building a list of parts: the GA's pairs of children
    /// and their scores, with no allocation per generation. `items` and `outs` have equal
    /// lengths and there is one seed per chunk. The error of the first failing chunk (by index)
    /// is returned.
    ///
    /// Before `f` runs on them, the chunks are prepared: `prepare(k, items)` with the index `k`
    /// of the first chunk and the items of a group of consecutive chunks of one parallel task
    /// (up to 16; one chunk when the batch runs on the calling thread, and in
    /// [`Split::Always`]), so that the GA copies the parents of a group of pairs
    /// there, and the copies' cache misses (on parents another core wrote) overlap instead of
    /// stalling each pair in turn. Every item is prepared once, before its chunk runs, in any
    /// split; `prepare` must leave the items as `f` would find them whatever the grouping.
    /// After an error, later chunks may or may not be prepared and run (no result of theirs
    /// is returned).
    pub fn for_each_chunks<T: Send, U: Send>(
        &self,
        items: &mut [T],
        outs: &mut [U],
        size: usize,
        seeds: &[u64],
        prepare: impl Fn(usize, &mut [T]) + Sync,
        f: impl Fn(usize, &mut [T], &mut [U], u64) -> Result<()> + Sync,
    ) -> Result<()> {
        let size = size.max(1);
        let chunks = items.len().div_ceil(size);
        if items.len() != outs.len() || chunks != seeds.len() {
            return Err(Error::Other(format!(
                "batch evaluation: {} parts but {} seeds",
                chunks,
                seeds.len()
            )));
        }
        if chunks == 0 {
            return Ok(());
        }
        let threads = rayon::current_num_threads().max(1);
        let (first_error, work) = match self.split {
            Split::Always => {
                let t0 = Instant::now();
                let mut parts: Vec<(&mut [T], &mut [U])> =
                    items.chunks_mut(size).zip(outs.chunks_mut(size)).collect();
                let e = broadcast(&mut parts, seeds, threads, &|k, (t, u), s| {
                    prepare(k, t);
                    f(k, t, u, s)
                });
                // Wall time times the threads used approximates the work.
                (e, t0.elapsed() * threads.min(chunks) as u32)
            }
            Split::Auto => {
                let min_len = self.min_len();
                // Split only into at least two full tasks: a batch of one task and a remnant
                // (OneMax N = 100 at about 0.4 us a pair: 50 pairs, tasks of 50) gains less
                // than waking the other thread costs. Split, the tasks are as many as the
                // measured cost asks for and, when there are at least as many as threads,
                // rounded up to a multiple of the threads, so that no thread is left alone
                // with the last task (5 tasks on 2 threads take 3 task times, 6 shorter ones 3
                // shorter times); their chunks are shared out evenly (to within one).
                let serial = threads <= 1 || 2 * min_len > chunks;
                let tasks = match chunks.div_ceil(min_len) {
                    _ if serial => 1,
                    t if t >= threads => t.next_multiple_of(threads),
                    t => t,
                };
                // One task, timed while it runs: its own time is its work, without the time
                // its thread waited to be scheduled (on a loaded machine the wall time times
                // the threads counted that waiting as work, so cheap batches looked expensive
                // and stayed split, ten times slower).
                // Prepared in groups when split (the misses on what other cores wrote overlap),
                // chunk by chunk when not (this thread wrote the previous generation itself).
                let group = if serial { 1 } else { PREPARE_CHUNKS };
                let task = |first: usize, ts: &mut [T], us: &mut [U], ss: &[u64]| {
                    let t = Instant::now();
                    let e = prepared_chunks(first, ts, us, ss, size, group, &prepare, &f);
                    (e, t.elapsed())
                };
                if serial {
                    task(0, items, outs, seeds)
                } else {
                    let work = AtomicU64::new(0);
                    let e = in_tasks(items, outs, seeds, size, 0, tasks, &|first, ts, us, ss| {
                        let (e, spent) = task(first, ts, us, ss);
                        work.fetch_add(spent.as_nanos() as u64, Ordering::Relaxed);
                        e
                    });
                    (e, Duration::from_nanos(work.into_inner()))
                }
            }
        };
        self.record_cost(chunks, work);
        first_error.map_or(Ok(()), |(_, e)| Err(e))
    }

    /// Parts per parallel task the measured cost per part asks for (a task of about
    /// [`TASK_NS`]); the split then evens the tasks out over the threads.
    fn min_len(&self) -> usize {
        match self.part_ns.load(Ordering::Relaxed) {
            0 => 1,
            ns => (TASK_NS / ns.max(1)).max(1) as usize,
        }
    }

    /// Updates the measured cost per part from `parts` done in `work`.
    fn record_cost(&self, parts: usize, work: Duration) {
        let ns = (work.as_nanos() as u64 / parts.max(1) as u64).max(1);
        let old = self.part_ns.load(Ordering::Relaxed);
        let new = if old == 0 { ns } else { (3 * old + ns) / 4 };
        self.part_ns.store(new, Ordering::Relaxed);
    }
}

/// Chunks a task prepares at a time: enough copies in flight for their cache misses to
/// overlap, few enough that what was prepared is still in the cache when its chunk runs.
const PREPARE_CHUNKS: usize = 16;

/// The chunks of one task (chunk `first` onwards), in groups of `group` chunks: `prepare` on a
/// group's items, then `f` on each of its chunks. The first error (by chunk index) stops the
/// task.
#[allow(clippy::too_many_arguments)]
fn prepared_chunks<T, U>(
    first: usize,
    items: &mut [T],
    outs: &mut [U],
    seeds: &[u64],
    size: usize,
    group: usize,
    prepare: &impl Fn(usize, &mut [T]),
    f: &impl Fn(usize, &mut [T], &mut [U], u64) -> Result<()>,
) -> Option<(usize, Error)> {
    if group <= 1 {
        // One chunk at a time in one loop: the groups' loop with groups of one cost OneMax
        // N = 100 on one thread 5 % (122 000 against 128 000 gens/s, 8 alternating runs).
        let chunks = items.chunks_mut(size).zip(outs.chunks_mut(size)).zip(seeds);
        for (j, ((t, u), &s)) in chunks.enumerate() {
            prepare(first + j, t);
            if let Err(e) = f(first + j, t, u, s) {
                return Some((first + j, e));
            }
        }
        return None;
    }
    for (g, ((ts, us), ss)) in items
        .chunks_mut(size * group)
        .zip(outs.chunks_mut(size * group))
        .zip(seeds.chunks(group))
        .enumerate()
    {
        let k0 = first + g * group;
        prepare(k0, ts);
        for (j, ((t, u), &s)) in ts
            .chunks_mut(size)
            .zip(us.chunks_mut(size))
            .zip(ss)
            .enumerate()
        {
            if let Err(e) = f(k0 + j, t, u, s) {
                return Some((k0 + j, e));
            }
        }
    }
    None
}

/// Runs `run(first, items, outs, seeds)` on `tasks` consecutive runs of chunks (chunk `first`
/// onwards; one seed per chunk of `size` items) of near-equal lengths, in parallel by halving
/// (`rayon::join`), with no allocation; returns the first error by chunk index.
fn in_tasks<T: Send, U: Send>(
    items: &mut [T],
    outs: &mut [U],
    seeds: &[u64],
    size: usize,
    first: usize,
    tasks: usize,
    run: &(impl Fn(usize, &mut [T], &mut [U], &[u64]) -> Option<(usize, Error)> + Sync),
) -> Option<(usize, Error)> {
    let chunks = seeds.len();
    if tasks <= 1 || chunks <= 1 {
        return run(first, items, outs, seeds);
    }
    let left_tasks = tasks / 2;
    // At least one chunk each side (there may be more tasks than chunks), and `left < chunks`,
    // so the cut is inside the items even when the last chunk is short.
    let left = (chunks * left_tasks / tasks).max(1);
    let cut = left * size;
    let (li, ri) = items.split_at_mut(cut);
    let (lo, ro) = outs.split_at_mut(cut);
    let (ls, rs) = seeds.split_at(left);
    let (a, b) = rayon::join(
        || in_tasks(li, lo, ls, size, first, left_tasks, run),
        || in_tasks(ri, ro, rs, size, first + left, tasks - left_tasks, run),
    );
    match (a, b) {
        (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
        (a, b) => a.or(b),
    }
}

/// Evaluates `seeds` with a fresh [`Batch`] of `split` (no cost measured yet); see
/// [`Batch::evaluate`]. An evolver that evaluates every generation should keep a `Batch`, so
/// that [`Split::Auto`] learns what a part costs.
pub fn evaluate<T: Sync, U: Send>(
    items: &[T],
    seeds: &[u64],
    split: Split,
    f: impl Fn(usize, &T, &mut WorkerRng) -> Result<U> + Sync,
) -> Result<Vec<U>> {
    Batch::new(split).evaluate(items, seeds, f)
}

/// [`Split::Always`]: part `k` on thread `k mod threads` of the current pool, every thread
/// taking its share through one broadcast; returns the first error by part index.
fn broadcast<P: Send>(
    parts: &mut [P],
    seeds: &[u64],
    threads: usize,
    f: &(impl Fn(usize, &mut P, u64) -> Result<()> + Sync),
) -> Option<(usize, Error)> {
    type Lane<'a, P> = Vec<(usize, &'a mut P, u64)>;
    let mut lanes: Vec<Lane<'_, P>> = (0..threads).map(|_| Vec::new()).collect();
    for (k, (p, &s)) in parts.iter_mut().zip(seeds).enumerate() {
        lanes[k % threads].push((k, p, s));
    }
    // One lock per lane, each taken once by its own thread: never contended.
    let lanes: Vec<Mutex<Lane<'_, P>>> = lanes.into_iter().map(Mutex::new).collect();
    let errors: Vec<Option<(usize, Error)>> = rayon::broadcast(|ctx| {
        let mut lane = match lanes.get(ctx.index()) {
            Some(l) => l.lock().unwrap_or_else(|e| e.into_inner()),
            None => return None,
        };
        lane.iter_mut()
            .find_map(|(k, p, s)| f(*k, p, *s).err().map(|e| (*k, e)))
    });
    errors.into_iter().flatten().min_by_key(|(k, _)| *k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;
    use std::collections::BTreeSet;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
    }

    #[test]
    fn tasks_cover_the_chunks_once_in_near_equal_runs() {
        for (chunks, size, tasks) in [
            (100, 2, 6),
            (13, 3, 4),
            (7, 1, 7),
            (5, 2, 8),
            (1, 4, 2),
            (2, 1, 3),
            (3, 2, 4),
        ] {
            let n = chunks * size - usize::from(size > 1); // the last chunk one item short
            let mut items = vec![0u8; n];
            let mut outs = vec![0u8; n];
            let seeds: Vec<u64> = (0..chunks as u64).collect();
            let seen = Mutex::new(Vec::new());
            let e = pool(2).install(|| {
                in_tasks(
                    &mut items,
                    &mut outs,
                    &seeds,
                    size,
                    0,
                    tasks,
                    &|first, ts, _, ss| {
                        assert_eq!(ts.len().div_ceil(size), ss.len());
                        assert_eq!(ss.first(), Some(&(first as u64)));
                        seen.lock().unwrap().push((first, ss.len()));
                        None
                    },
                )
            });
            assert!(e.is_none());
            let mut seen = seen.into_inner().unwrap();
            seen.sort();
            assert_eq!(
                seen.len(),
                tasks.min(chunks),
                "{chunks} chunks in {tasks} tasks"
            );
            let mut next = 0;
            for &(first, len) in &seen {
                assert_eq!(first, next);
                next += len;
            }
            assert_eq!(next, chunks);
            let (lo, hi) = (
                seen.iter().map(|t| t.1).min(),
                seen.iter().map(|t| t.1).max(),
            );
            assert!(hi.unwrap() - lo.unwrap() <= 1, "{seen:?}");
        }
    }

    #[test]
    fn every_item_is_prepared_once_before_its_chunk_whatever_the_split() {
        // Items start at 0; `prepare` sets each to its chunk's index + 1 (from the task's first
        // chunk index and the item's place in the task), `f` checks it and records the output.
        for (split, cost, threads) in [
            (Split::Auto, 0, 1),
            (Split::Auto, 1_000_000_000, 2),
            (Split::Auto, 3_000, 2),
            (Split::Always, 0, 3),
        ] {
            let b = Batch::new(split);
            if cost > 0 {
                b.record_cost(1, Duration::from_nanos(cost));
            }
            let mut items = vec![0usize; 37];
            let mut outs = vec![0usize; 37];
            let seeds: Vec<u64> = (0..13).collect();
            pool(threads)
                .install(|| {
                    b.for_each_chunks(
                        &mut items,
                        &mut outs,
                        3,
                        &seeds,
                        |k, ts| {
                            for (j, t) in ts.iter_mut().enumerate() {
                                assert_eq!(*t, 0, "prepared twice");
                                *t = k + j / 3 + 1;
                            }
                        },
                        |k, ts, us, _| {
                            for (t, u) in ts.iter().zip(us.iter_mut()) {
                                assert_eq!(*t, k + 1, "not prepared for chunk {k}");
                                *u = *t;
                            }
                            Ok(())
                        },
                    )
                })
                .unwrap();
            let expected: Vec<usize> = (0..37).map(|i| i / 3 + 1).collect();
            assert_eq!(
                outs, expected,
                "{split:?} at cost {cost} on {threads} threads"
            );
        }
    }

    #[test]
    fn forced_split_runs_on_every_thread_and_gives_the_same_results() {
        let items: Vec<u64> = (0..40).collect();
        let seeds: Vec<u64> = (100..140).collect();
        let reference = Batch::new(Split::Auto)
            .evaluate(
                &items,
                &seeds,
                |_, &x, r| Ok(x + r.random_range(0..1000u64)),
            )
            .unwrap();
        for threads in [1, 2, 4] {
            let seen = Mutex::new(BTreeSet::new());
            let out = pool(threads).install(|| {
                Batch::new(Split::Always)
                    .evaluate(&items, &seeds, |_, &x, r| {
                        seen.lock().unwrap().insert(rayon::current_thread_index());
                        Ok(x + r.random_range(0..1000u64))
                    })
                    .unwrap()
            });
            assert_eq!(out, reference, "{threads} threads");
            let seen = seen.into_inner().unwrap();
            let all: BTreeSet<_> = (0..threads).map(Some).collect();
            assert_eq!(seen, all, "every one of {threads} threads took part");
        }
    }

    #[test]
    fn cheap_work_stays_on_one_thread_in_auto() {
        // Measured as cheap, a small batch is not worth splitting: it runs on the caller.
        let items: Vec<u64> = (0..8).collect();
        let seeds: Vec<u64> = (0..8).collect();
        let b = Batch::new(Split::Auto);
        b.record_cost(1, Duration::from_nanos(10));
        let seen = Mutex::new(BTreeSet::new());
        pool(2).install(|| {
            let here = rayon::current_thread_index();
            b.evaluate(&items, &seeds, |_, &x, _| {
                seen.lock().unwrap().insert(rayon::current_thread_index());
                Ok(x)
            })
            .unwrap();
            assert_eq!(seen.into_inner().unwrap(), BTreeSet::from([here]));
        });
    }

    #[test]
    fn a_split_batch_records_the_cost_of_its_tasks() {
        // Measured as costing a second a part: tasks of one part, so 16 parts on 2 threads
        // take the split path.
        let old = 1_000_000_000;
        let b = Batch::new(Split::Auto);
        b.record_cost(1, Duration::from_nanos(old));
        assert_eq!(b.min_len(), 1);
        let items: Vec<u64> = (0..16).collect();
        let seeds: Vec<u64> = (0..16).collect();
        let out = pool(2)
            .install(|| b.evaluate(&items, &seeds, |_, &x, r| Ok(x + r.random_range(0..9u64))))
            .unwrap();
        assert_eq!(out.len(), 16);
        // The trivial parts' own time (far below a second each) moved the measured cost down,
        // by the running average's quarter weight: (3 old + measured) / 4.
        let now = b.part_ns.load(Ordering::Relaxed);
        assert!(now < old && now >= 3 * old / 4, "{now}");
    }

    #[test]
    fn the_first_error_by_index_is_returned_whatever_the_split() {
        let items: Vec<usize> = (0..30).collect();
        let seeds: Vec<u64> = (0..30).collect();
        let f = |k: usize, _: &usize, _: &mut WorkerRng| -> Result<usize> {
            if k == 7 || k == 20 {
                Err(Error::Other(format!("item {k} failed")))
            } else {
                Ok(k)
            }
        };
        for split in [Split::Auto, Split::Always] {
            for threads in [1, 3] {
                let e = pool(threads)
                    .install(|| evaluate(&items, &seeds, split, f))
                    .unwrap_err();
                assert_eq!(
                    e.to_string(),
                    "item 7 failed",
                    "{split:?}, {threads} threads"
                );
            }
        }
        let e = evaluate(&items, &seeds[..3], Split::Auto, f).unwrap_err();
        assert!(e.to_string().contains("30 parts but 3 seeds"), "{e}");
    }
}
