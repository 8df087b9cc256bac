//! Reproducibility: resume equals an uninterrupted run, thread count changes nothing, seeds pin
//! results.

mod common;

use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use animat::driver::experiment::Experiment;
use animat::evolve::batch::Split;
use animat::prelude::*;
use animat::system::benchmarks::OneMaxGa;
use animat::system::pittsburgh::MazePittsburgh;
use common::*;

#[test]
fn resume_equals_uninterrupted_at_1_and_2_threads() {
    for file in ["onemax.toml", "rastrigin.toml"] {
        let exp = shipped(file);
        let full = tempdir();
        let whole = run_to(&exp, full.path(), 40, 1);
        assert_eq!(whole.generation, 40);
        for threads in [1, 2] {
            let part = tempdir();
            let first = run_to(&exp, part.path(), 17, threads);
            assert_eq!(first.generation, 17);
            let rest = resume_to(part.path(), 40, threads);
            assert_eq!(rest.resumed_from, Some(17));
            assert_eq!(
                rest.digest, whole.digest,
                "{file}: 17 + resume to 40 at {threads} threads"
            );
            assert_eq!(
                logged_generations(part.path()),
                (0..=40).collect::<Vec<_>>(),
                "{file}: log"
            );
        }
    }
}

#[test]
fn thread_count_does_not_change_the_result() {
    for file in ["onemax-1000.toml", "rastrigin.toml"] {
        let exp = shipped(file);
        let digests: Vec<String> = [1, 2, 4]
            .iter()
            .map(|&t| {
                let d = tempdir();
                run_to(&exp, d.path(), 12, t).digest
            })
            .collect();
        assert_eq!(digests[0], digests[1], "{file}: 1 vs 2 threads");
        assert_eq!(digests[0], digests[2], "{file}: 1 vs 4 threads");
    }
}

/// An arena that notes on which of rayon's threads it was evaluated, for the forced-split tests.
struct Seen<A> {
    inner: A,
    threads: Mutex<BTreeSet<Option<usize>>>,
}

impl<A> Seen<A> {
    fn new(inner: A) -> Self {
        Self {
            inner,
            threads: Mutex::new(BTreeSet::new()),
        }
    }
}

impl<C: ?Sized, A: Arena<C>> Arena<C> for Seen<A> {
    fn evaluate<R: Rng + ?Sized>(&self, c: &C, rng: &mut R) -> Result<f64, ArenaError> {
        self.threads
            .lock()
            .unwrap()
            .insert(rayon::current_thread_index());
        self.inner.evaluate(c, rng)
    }
    fn lower_is_better(&self) -> bool {
        self.inner.lower_is_better()
    }
}

/// The pool's threads, as `rayon::current_thread_index` names them.
fn all_threads(threads: usize) -> BTreeSet<Option<usize>> {
    (0..threads).map(Some).collect()
}

#[test]
fn forced_split_gives_one_digest_at_1_2_and_4_threads_for_the_ga() {
    // OneMax with 100 bits and N = 100 is too cheap for the automatic split to ever go
    // parallel; forced, every thread of the pool evaluates offspring.
    let Ok(ga) = shipped("onemax.toml").build::<OneMaxGa>() else {
        panic!("onemax")
    };
    let (auto, _) = digest_in_pool(ga, 15, 2, 5);
    for threads in [1, 2, 4] {
        let Ok(ga) = shipped("onemax.toml").build::<OneMaxGa>() else {
            panic!("onemax")
        };
        let forced = Ga::new(
            ga.params().clone(),
            Seen::new(*ga.arena()),
            ga.breeder().clone(),
        )
        .unwrap()
        .with_split(Split::Always);
        assert_eq!(forced.params().split, Split::Always);
        let (digest, exec) = digest_in_pool(forced, 15, threads, 5);
        assert_eq!(digest, auto, "OneMax, forced split, {threads} threads");
        let seen = exec.evolver().arena().threads.lock().unwrap().clone();
        assert_eq!(seen, all_threads(threads), "{threads} threads took part");
    }
}

#[test]
fn forced_split_gives_one_digest_at_1_2_and_4_threads_for_pittsburgh() {
    fn small() -> Experiment {
        let mut e = shipped("maze-pittsburgh.toml");
        let c = e.config_mut::<MazePittsburgh>().unwrap();
        c.maze.robot.steps = 200;
        c.ga.population = 10;
        e
    }
    let ga = small().build::<MazePittsburgh>().unwrap();
    let (auto, _) = digest_in_pool(ga, 3, 1, 5);
    for threads in [1, 2, 4] {
        let ga = small().build::<MazePittsburgh>().unwrap();
        let forced = Ga::new(
            ga.params().clone(),
            Seen::new(ga.arena().clone()),
            ga.breeder().clone(),
        )
        .unwrap()
        .with_split(Split::Always);
        let (digest, exec) = digest_in_pool(forced, 3, threads, 5);
        assert_eq!(digest, auto, "Pittsburgh, forced split, {threads} threads");
        let seen = exec.evolver().arena().threads.lock().unwrap().clone();
        assert_eq!(seen, all_threads(threads), "{threads} threads took part");
    }
}

#[test]
fn split_setting_reads_from_toml_and_defaults_to_auto() {
    let p: GaParams = toml::from_str("population = 10").unwrap();
    assert_eq!(p.split, Split::Auto);
    let p: GaParams = toml::from_str("population = 10\nsplit = \"always\"").unwrap();
    assert_eq!(p.split, Split::Always);
    let e = toml::from_str::<GaParams>("population = 10\nsplit = \"sometimes\"")
        .unwrap_err()
        .to_string();
    assert!(e.contains("sometimes") && e.contains("always"), "{e}");
}

#[test]
fn a_crash_after_the_last_checkpoint_loses_only_unsaved_generations() {
    // Run to 20 with checkpoints every 7: the newest is at 20 (the final one), the ones before at
    // 14 and 7. Remove the final checkpoint to simulate a crash after generation 20 was logged.
    let exp = shipped("onemax.toml");
    let whole = tempdir();
    let reference = run_to(&exp, whole.path(), 30, 2);
    let d = tempdir();
    run_to(&exp, d.path(), 20, 2);
    std::fs::remove_file(d.path().join("checkpoints/ckpt-0000000020.bin")).unwrap();
    let s = resume_to(d.path(), 30, 1);
    assert_eq!(s.resumed_from, Some(14));
    assert_eq!(s.digest, reference.digest);
    // The log lines 15..=20 written before the "crash" were replaced, not repeated.
    assert_eq!(logged_generations(d.path()), (0..=30).collect::<Vec<_>>());
}

#[test]
fn stop_signal_finishes_the_generation_checkpoints_and_resumes_exactly() {
    let exp = shipped("rastrigin.toml");
    let whole = tempdir();
    let reference = run_to(&exp, whole.path(), 25, 2);

    struct RaiseAt(u64, Arc<AtomicBool>);
    impl<E: Evolver> Observer<E> for RaiseAt {
        fn observe(&mut self, state: &State<E>, _: f64) -> animat::Result<()> {
            if state.generation == self.0 {
                self.1.store(true, Ordering::SeqCst);
            }
            Ok(())
        }
    }
    // The command line raises the flag from Ctrl-C; here an observer raises it at generation 11.
    let d = tempdir();
    let flag = Arc::new(AtomicBool::new(false));
    let mut e = exp.clone();
    e.generations = Some(25);
    let ga = e.build::<animat::system::real::RastriginSystem>().unwrap();
    let mut exec = Executor::new(ga)
        .terminate(Termination {
            generations: Some(25),
            target: None,
        })
        .checkpoint(Checkpointing {
            dir: d.path().join("checkpoints"),
            kind: e.kind().into(),
            policy: e.checkpoint.clone(),
        })
        .observe(RaiseAt(11, flag.clone()))
        .observe(JsonlLog::new(d.path().join("log.jsonl")))
        .stop_signal(flag);
    let state = exec
        .run(exec.init(e.seed, &e.model_toml().unwrap()).unwrap())
        .unwrap();
    assert_eq!(exec.stopped(), Some(Stopped::Signal));
    assert_eq!(state.generation, 11);
    let newest = animat::checkpoint::list(&d.path().join("checkpoints")).unwrap()[0].0;
    assert_eq!(newest, 11, "a checkpoint is written at the stop");
    // Resume it through the run-folder machinery.
    std::fs::write(d.path().join("experiment.toml"), e.to_toml()).unwrap();
    let s = resume_to(d.path(), 25, 2);
    assert_eq!(s.digest, reference.digest);
}

#[test]
fn target_stops_early() {
    let mut exp = shipped("onemax.toml");
    exp.target = Some(90.0);
    let d = tempdir();
    let s = run_to(&exp, d.path(), 200, 1);
    assert_eq!(s.stopped, Stopped::Target);
    assert!(s.best >= 90.0 && s.generation < 200, "{s:?}");
}

/// Value stability (as rand pins its generators' outputs): a seeded run's results are pinned, so
/// an accidental change of behaviour shows. If a change of the algorithm is intended, update the
/// numbers and say so in the commit.
#[test]
fn value_stability_onemax_50_generations() {
    let exp = shipped("onemax.toml");
    let d = tempdir();
    run_to(&exp, d.path(), 50, 2);
    let log = std::fs::read_to_string(d.path().join("log.jsonl")).unwrap();
    let best: Vec<f64> = log
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["best"]
                .as_f64()
                .unwrap()
        })
        .collect();
    assert_eq!(best.len(), 51);
    assert_eq!(best[0], PINNED_ONEMAX_GEN0);
    assert_eq!(best[50], PINNED_ONEMAX_GEN50);
    assert_eq!(
        best.iter().filter(|&&b| b == 100.0).count(),
        PINNED_ONEMAX_AT_100
    );
}

/// Value stability of Rastrigin-30 (the SBX, Gaussian and cosine kernels): the final best
/// scores of the benchmark's 200-generation runs from seeds 0 and 3, at 1 and 2 threads, pinned
/// to the last bit. They are the figures the unoptimised kernels gave before the performance
/// pass, which changed how the kernels compute but not what.
#[test]
fn value_stability_rastrigin_200_generations() {
    let exp = shipped("rastrigin.toml");
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for (seed, pinned) in PINNED_RASTRIGIN_BEST {
            let best = pool
                .install(|| exp.system.runner(seed, 200).and_then(|run| run()))
                .unwrap()
                .0;
            assert_eq!(
                best.to_bits(),
                pinned.to_bits(),
                "seed {seed}, {threads} threads: {best}"
            );
        }
    }
}

const PINNED_RASTRIGIN_BEST: [(u64, f64); 2] = [(0, 18.962160307666068), (3, 15.98680834968303)];

const PINNED_ONEMAX_GEN0: f64 = 65.0;
const PINNED_ONEMAX_GEN50: f64 = 100.0;
const PINNED_ONEMAX_AT_100: usize = 12;

#[test]
fn library_types_are_send_sync_and_serde_round_trip() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<BitString>();
    send_sync::<RealVector>();
    send_sync::<animat::fuzzy::FuzzySystem>();
    send_sync::<animat::fuzzy::Engine>();
    send_sync::<Record>();
    fn round_trip<
        T: serde::Serialize + serde::de::DeserializeOwned + PartialEq + std::fmt::Debug,
    >(
        v: &T,
    ) {
        let b = bincode::serde::encode_to_vec(v, bincode::config::standard()).unwrap();
        let (back, _): (T, usize) =
            bincode::serde::decode_from_slice(&b, bincode::config::standard()).unwrap();
        assert_eq!(&back, v);
    }
    let mut rng = animat::rng::master(3);
    round_trip(&BitString::random(77, &mut rng));
    round_trip(&RealVector::random(
        5,
        Bounds::new(-1.0, 1.0).unwrap(),
        &mut rng,
    ));
    round_trip(&Population::new(vec![1u8, 2], vec![0.5, 1.5]));
    round_trip(&animat::driver::bench::peer_controller().unwrap());
    round_trip(&Stats::of(&[1.0, 2.0], Objective::Maximize));
}
