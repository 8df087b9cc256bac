//! Optimising a caller's function (`driver::optimize`): an arena scoring a whole generation in
//! one call gives the run its per-candidate twin gives, one call per generation; a run folder
//! resumes to the uninterrupted run's state; settings are checked as experiment files are.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use animat::arenas::{Arena, ArenaError, OneMax, Sphere};
use animat::checkpoint::CheckpointPolicy;
use animat::driver::optimize::{OptimizeOptions, Optimized, optimize_bits, optimize_reals};
use rand::Rng;

/// `A`, scoring a batch at once (and counting the calls).
struct AtOnce<A> {
    inner: A,
    calls: Arc<AtomicU64>,
}

impl<A> AtOnce<A> {
    fn new(inner: A) -> Self {
        Self {
            inner,
            calls: Arc::new(AtomicU64::new(0)),
        }
    }
}

impl<C: ?Sized, A: Arena<C>> Arena<C> for AtOnce<A> {
    fn evaluate<R: Rng + ?Sized>(&self, _: &C, _: &mut R) -> Result<f64, ArenaError> {
        panic!("a batched arena is scored in batches")
    }
    fn lower_is_better(&self) -> bool {
        self.inner.lower_is_better()
    }
    fn batched(&self) -> bool {
        true
    }
    fn evaluate_batch(&self, candidates: &[&C], scores: &mut [f64]) -> Result<(), ArenaError> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        let mut rng = animat::rng::worker(0);
        for (c, s) in candidates.iter().zip(scores.iter_mut()) {
            *s = self.inner.evaluate(c, &mut rng)?;
        }
        Ok(())
    }
}

fn opts(algorithm: &str, settings: &str, generations: u64) -> OptimizeOptions {
    OptimizeOptions {
        settings: settings.into(),
        generations,
        ..OptimizeOptions::new(algorithm, 7)
    }
}

fn same(a: &Optimized, b: &Optimized) {
    assert_eq!(a.digest, b.digest);
    assert_eq!(a.best, b.best);
    assert_eq!(a.best_score.to_bits(), b.best_score.to_bits());
    assert_eq!(a.evaluations, b.evaluations);
}

#[test]
fn a_batched_arena_runs_as_its_per_candidate_twin_with_one_call_per_generation() {
    for (algorithm, settings) in [
        ("cmaes", ""),
        ("de", "population = 12\njde = true"),
        ("ga", "population = 20\nelitism = 2"),
    ] {
        let o = opts(algorithm, settings, 15);
        let plain = optimize_reals(&o, (-5.0, 5.0), 3, Sphere::new(3)).unwrap();
        let arena = AtOnce::new(Sphere::new(3));
        let calls = arena.calls.clone();
        let batched = optimize_reals(&o, (-5.0, 5.0), 3, arena).unwrap();
        same(&plain, &batched);
        assert_eq!(calls.load(Ordering::Relaxed), 16, "{algorithm}");
    }
    let o = opts("ga", "population = 30", 10);
    let plain = optimize_bits(&o, 70, OneMax::new(70)).unwrap();
    let arena = AtOnce::new(OneMax::new(70));
    let calls = arena.calls.clone();
    let batched = optimize_bits(&o, 70, arena).unwrap();
    same(&plain, &batched);
    assert_eq!(calls.load(Ordering::Relaxed), 11);
    assert_eq!(batched.best.len(), 70);
    assert_eq!(batched.best.iter().sum::<f64>(), batched.best_score);
}

#[test]
fn a_run_folder_resumes_to_the_uninterrupted_state_and_refuses_other_settings() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let mut o = opts("de", "population = 10", 8);
    o.checkpoint = CheckpointPolicy::every(2, 2);
    o.dir = Some(run.clone());
    let first = optimize_reals(&o, (-5.0, 5.0), 2, Sphere::new(2)).unwrap();
    assert_eq!((first.generation, first.resumed_from), (8, None));
    o.generations = 20;
    let resumed = optimize_reals(&o, (-5.0, 5.0), 2, Sphere::new(2)).unwrap();
    assert_eq!(resumed.resumed_from, Some(8));
    let whole = optimize_reals(
        &opts("de", "population = 10", 20),
        (-5.0, 5.0),
        2,
        Sphere::new(2),
    )
    .unwrap();
    same(&resumed, &whole);
    assert!(run.join("best.json").is_file() && run.join("log.jsonl").is_file());
    let lines = std::fs::read_to_string(run.join("log.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), 21);

    o.settings = "population = 11".into();
    let e = optimize_reals(&o, (-5.0, 5.0), 2, Sphere::new(2)).unwrap_err();
    assert!(e.to_string().contains("cannot resume"), "{e}");
}

#[test]
fn settings_are_checked_as_an_experiment_files_table() {
    let e = optimize_reals(
        &opts("cmaes", "sigma = -1.0", 5),
        (0.0, 1.0),
        2,
        Sphere::new(2),
    )
    .unwrap_err();
    assert!(e.to_string().contains("sigma"), "{e}");
    let e =
        optimize_reals(&opts("de", "colour = 3", 5), (0.0, 1.0), 2, Sphere::new(2)).unwrap_err();
    assert!(e.to_string().contains("colour"), "{e}");
    let e = optimize_reals(&opts("pso", "", 5), (0.0, 1.0), 2, Sphere::new(2)).unwrap_err();
    assert!(e.to_string().contains("algorithm"), "{e}");
    let e = optimize_bits(&opts("cmaes", "", 5), 10, OneMax::new(10)).unwrap_err();
    assert!(e.to_string().contains("bit strings"), "{e}");
    let e = optimize_reals(&opts("de", "", 5), (1.0, 0.0), 2, Sphere::new(2)).unwrap_err();
    assert!(e.to_string().contains("box"), "{e}");
}

/// `A`'s objectives, scored a batch at once.
struct FrontAtOnce<A> {
    inner: A,
    calls: Arc<AtomicU64>,
}

impl<A: animat::arenas::Objectives<[f64]>> animat::arenas::Objectives<[f64]> for FrontAtOnce<A> {
    fn count(&self) -> usize {
        self.inner.count()
    }
    fn label(&self) -> String {
        self.inner.label()
    }
    fn evaluate_into<R: Rng + ?Sized>(
        &self,
        _: &[f64],
        _: &mut R,
        _: &mut [f64],
    ) -> Result<(), ArenaError> {
        panic!("a batched arena is scored in batches")
    }
    fn batched(&self) -> bool {
        true
    }
    fn evaluate_batch(&self, xs: &[&[f64]], out: &mut [f64]) -> Result<(), ArenaError> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        let m = self.inner.count();
        let mut rng = animat::rng::worker(0);
        for (x, row) in xs.iter().zip(out.chunks_exact_mut(m)) {
            self.inner.evaluate_into(x, &mut rng, row)?;
        }
        Ok(())
    }
}

#[test]
fn nsga2_with_a_batched_arena_runs_as_with_its_per_candidate_twin() {
    use animat::arenas::{Zdt, ZdtKind};
    use animat::evolve::{Nsga2, Nsga2Params, SbxPolynomial, Split};
    use animat::executor::{Executor, Termination};
    use animat::genomes::Bounds;
    let run = |batched: bool| {
        let breeder =
            SbxPolynomial::new(6, Bounds::new(0.0, 1.0).unwrap(), 15.0, 0.5, 20.0, None).unwrap();
        let params = Nsga2Params {
            population: 20,
            crossover_rate: 0.9,
            mutation_rate: 0.9,
            reference: vec![1.1, 1.1],
            split: Split::Auto,
            distinct: false,
        };
        let zdt = Zdt::new(ZdtKind::Zdt1, 6).unwrap();
        let end = Termination {
            generations: Some(12),
            target: None,
        };
        let calls = Arc::new(AtomicU64::new(0));
        let digest = if batched {
            let arena = FrontAtOnce {
                inner: zdt,
                calls: calls.clone(),
            };
            let mut e = Executor::new(Nsga2::new(params, arena, breeder).unwrap()).terminate(end);
            e.run(e.init(3, "").unwrap()).unwrap().digest()
        } else {
            let mut e = Executor::new(Nsga2::new(params, zdt, breeder).unwrap()).terminate(end);
            e.run(e.init(3, "").unwrap()).unwrap().digest()
        };
        (digest, calls.load(Ordering::Relaxed))
    };
    let (plain, none) = run(false);
    let (batched, calls) = run(true);
    assert_eq!(plain, batched);
    assert_eq!((none, calls), (0, 13));
}

#[test]
fn optimize_front_runs_nsga2_with_the_nsga2_tables_settings() {
    use animat::arenas::{Zdt, ZdtKind};
    use animat::driver::optimize::optimize_front;
    let zdt = || Zdt::new(ZdtKind::Zdt1, 6).unwrap();
    let o = opts("nsga2", "population = 24\nreference = [1.1, 1.1]", 30);
    let plain = optimize_front(&o, (0.0, 1.0), 6, zdt()).unwrap();
    let calls = Arc::new(AtomicU64::new(0));
    let batched = FrontAtOnce {
        inner: zdt(),
        calls: calls.clone(),
    };
    let at_once = optimize_front(&o, (0.0, 1.0), 6, batched).unwrap();
    same(&plain, &at_once);
    assert_eq!(calls.load(Ordering::Relaxed), 31);
    assert!(plain.best.is_empty() && !plain.front.is_empty());
    assert!(plain.best_score > 0.0 && plain.best_score < 1.21);
    assert!(plain.front.iter().all(|m| m.objectives.len() == 2));
    for (settings, word) in [
        ("population = 24", "reference"),
        ("reference = [1.1]", "reference"),
        ("reference = [1.1, 1.1]\npopulation = 1", "population"),
        ("reference = [1.1, 1.1]\ncolour = 1", "colour"),
    ] {
        let e = optimize_front(&opts("nsga2", settings, 3), (0.0, 1.0), 6, zdt()).unwrap_err();
        assert!(e.to_string().contains(word), "{settings}: {e}");
    }
}
