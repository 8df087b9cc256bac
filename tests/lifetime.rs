//! Learning inside evolution: `[ga] lifetime` (Baldwinian and Lamarckian), reproducible at any
//! thread count and through resume, and Hinton and Nowlan's experiment.

mod common;

use std::collections::BTreeSet;
use std::convert::Infallible;
use std::sync::Mutex;

use rand::TryRng;

use animat::driver::experiment::Experiment;
use animat::evolve::batch::Split;
use animat::evolve::{Learns, Life, Lifetime, LifetimeMode};
use animat::prelude::*;
use animat::rng;
use animat::system::hinton_nowlan::{
    Allele, Alleles, HintonNowlan, HintonNowlanSystem, fitness, found_at,
};
use common::*;

/// A learner on bit strings that records what each individual was born with and ended with:
/// it sets up to `k` bits chosen at random to 1 and scores the ones it ends with.
struct Climb {
    k: usize,
    lives: Mutex<Vec<(BitString, BitString)>>,
}

impl Climb {
    fn new(k: usize) -> Self {
        Self {
            k,
            lives: Mutex::new(Vec::new()),
        }
    }
    fn take(&self) -> Vec<(BitString, BitString)> {
        std::mem::take(&mut self.lives.lock().unwrap())
    }
}

impl Learns<BitString> for Climb {
    fn live<R: Rng + ?Sized>(&self, g: &BitString, rng: &mut R) -> animat::Result<Life<BitString>> {
        let mut learned = g.clone();
        for _ in 0..self.k {
            let i = rng.random_range(0..g.len());
            learned.set(i, true);
        }
        self.lives
            .lock()
            .unwrap()
            .push((g.clone(), learned.clone()));
        Ok(Life {
            score: learned.count_ones() as f64,
            learned: Some(learned),
        })
    }
}

fn operators() -> Operators<impl Fn(&mut MasterRng) -> BitString + Sync, OnePoint, BitFlip> {
    Operators {
        init: |r: &mut MasterRng| BitString::random(64, r),
        crossover: OnePoint,
        mutation: BitFlip::new(1.0 / 64.0),
    }
}

fn params(mode: Option<LifetimeMode>) -> GaParams {
    GaParams {
        population: 30,
        elitism: 2,
        lifetime: mode.map(|mode| Lifetime { mode }),
        ..GaParams::default()
    }
}

fn sorted(mut v: Vec<BitString>) -> Vec<BitString> {
    v.sort_by(|a, b| a.words().cmp(b.words()));
    v
}

#[test]
fn lamarckian_genomes_are_what_the_learner_ended_with_baldwinian_ones_are_unchanged() {
    let plain = Ga::new(params(None), OneMax::new(64), operators()).unwrap();
    let (plain_state, _) = plain.init(&mut rng::master(3)).unwrap();
    for mode in [LifetimeMode::Baldwin, LifetimeMode::Lamarck] {
        let ga = Ga::learning(
            params(Some(mode)),
            OneMax::new(64),
            operators(),
            Climb::new(8),
        )
        .unwrap();
        let mut master = rng::master(3);
        let (mut state, _) = ga.init(&mut master).unwrap();
        let lives = ga.learner().take();
        assert_eq!(
            lives.len(),
            30,
            "{mode:?}: every initial individual lived once"
        );
        let pop = &state.population;
        // Born the same as without learning: the learner draws only from its own generator.
        let born: Vec<BitString> = lives.iter().map(|(b, _)| b.clone()).collect();
        assert_eq!(
            sorted(born.clone()),
            sorted(plain_state.population.genomes.clone())
        );
        let learned: Vec<BitString> = lives.iter().map(|(_, l)| l.clone()).collect();
        assert_ne!(
            sorted(born.clone()),
            sorted(learned.clone()),
            "learning changed genomes"
        );
        match mode {
            LifetimeMode::Baldwin => {
                assert_eq!(pop.genomes, plain_state.population.genomes, "{mode:?}");
            }
            LifetimeMode::Lamarck => {
                assert_eq!(sorted(pop.genomes.clone()), sorted(learned.clone()));
            }
        }
        // Either way the score is the learned one.
        let mut scores: Vec<f64> = lives.iter().map(|(_, l)| l.count_ones() as f64).collect();
        let mut got = pop.scores.clone();
        scores.sort_by(f64::total_cmp);
        got.sort_by(f64::total_cmp);
        assert_eq!(got, scores, "{mode:?}: scores after learning");

        // A generation: 28 offspring live, the 2 elites do not learn again.
        let elites: Vec<BitString> = {
            let mut order: Vec<usize> = (0..30).collect();
            order.sort_by(|&a, &b| pop.scores[b].total_cmp(&pop.scores[a]));
            order[..2].iter().map(|&i| pop.genomes[i].clone()).collect()
        };
        ga.step(&mut state, 1, &mut master).unwrap();
        let lives = ga.learner().take();
        assert_eq!(lives.len(), 28, "{mode:?}: only offspring live");
        let pop = &state.population;
        assert_eq!(
            pop.genomes[..2],
            elites[..],
            "{mode:?}: elites carried over"
        );
        let offspring = pop.genomes[2..].to_vec();
        let expected: Vec<BitString> = lives
            .into_iter()
            .map(|(b, l)| match mode {
                LifetimeMode::Baldwin => b,
                LifetimeMode::Lamarck => l,
            })
            .collect();
        assert_eq!(
            sorted(offspring),
            sorted(expected),
            "{mode:?}: offspring genomes"
        );
        if mode == LifetimeMode::Lamarck {
            for (g, &s) in pop.genomes.iter().zip(&pop.scores) {
                assert_eq!(
                    g.count_ones() as f64,
                    s,
                    "a Lamarckian genome scores its ones"
                );
            }
        }
    }
}

#[test]
fn a_ga_without_a_learner_refuses_lifetime() {
    let e = Ga::new(
        params(Some(LifetimeMode::Lamarck)),
        OneMax::new(64),
        operators(),
    )
    .err()
    .expect("refused")
    .to_string();
    assert!(e.contains("lifetime") && e.contains("lamarck"), "{e}");
}

/// A learner that notes on which of rayon's threads it lived.
struct Seen<L> {
    inner: L,
    threads: Mutex<BTreeSet<Option<usize>>>,
}

impl<G, L: Learns<G>> Learns<G> for Seen<L> {
    fn live<R: Rng + ?Sized>(&self, g: &G, rng: &mut R) -> animat::Result<Life<G>> {
        self.threads
            .lock()
            .unwrap()
            .insert(rayon::current_thread_index());
        self.inner.live(g, rng)
    }
}

fn hinton_nowlan(mode: Option<LifetimeMode>, population: usize) -> Experiment {
    let mut e = shipped("hinton-nowlan.toml");
    let c = e.config_mut::<HintonNowlanSystem>().unwrap();
    c.ga.lifetime = mode.map(|mode| Lifetime { mode });
    c.ga.population = population;
    e
}

#[test]
fn learning_gives_one_digest_at_1_2_and_4_threads_with_the_forced_split() {
    for mode in [LifetimeMode::Baldwin, LifetimeMode::Lamarck] {
        let exp = hinton_nowlan(Some(mode), 200);
        let (auto, _) = digest_in_pool(exp.build::<HintonNowlanSystem>().unwrap(), 12, 2, 11);
        for threads in [1, 2, 4] {
            let ga = exp.build::<HintonNowlanSystem>().unwrap();
            let forced = Ga::learning(
                ga.params().clone(),
                *ga.arena(),
                ga.breeder().clone(),
                Seen {
                    inner: *ga.learner(),
                    threads: Mutex::new(BTreeSet::new()),
                },
            )
            .unwrap()
            .with_split(Split::Always);
            let (digest, exec) = digest_in_pool(forced, 12, threads, 11);
            assert_eq!(digest, auto, "{mode:?}, forced split, {threads} threads");
            let seen = exec.evolver().learner().threads.lock().unwrap().clone();
            let all: BTreeSet<_> = (0..threads).map(Some).collect();
            assert_eq!(seen, all, "{mode:?}: {threads} threads learned");
        }
    }
}

#[test]
fn learning_resumes_exactly() {
    for mode in [LifetimeMode::Baldwin, LifetimeMode::Lamarck] {
        let exp = hinton_nowlan(Some(mode), 300);
        let whole = tempdir();
        let reference = run_to(&exp, whole.path(), 20, 2);
        for threads in [1, 2] {
            let part = tempdir();
            run_to(&exp, part.path(), 9, threads);
            let rest = resume_to(part.path(), 20, threads);
            assert_eq!(rest.resumed_from, Some(9));
            assert_eq!(rest.digest, reference.digest, "{mode:?}, {threads} threads");
        }
    }
}

#[test]
fn baldwin_lamarck_and_innate_runs_differ() {
    // The setting is not ignored: three modes, three different runs of the same seed.
    let digests: BTreeSet<String> = [
        None,
        Some(LifetimeMode::Baldwin),
        Some(LifetimeMode::Lamarck),
    ]
    .into_iter()
    .map(|m| {
        digest_in_pool(
            hinton_nowlan(m, 200).build::<HintonNowlanSystem>().unwrap(),
            8,
            1,
            11,
        )
        .0
    })
    .collect();
    assert_eq!(digests.len(), 3);
}

/// Replays a fixed sequence of draws (then zeros) as a generator.
struct Sequence(Vec<u64>, usize);

impl TryRng for Sequence {
    type Error = Infallible;
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        Ok(self.try_next_u64()? as u32)
    }
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        let v = self.0.get(self.1).copied().unwrap_or(0);
        self.1 += 1;
        Ok(v)
    }
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        dst.fill(0);
        Ok(())
    }
}

#[test]
fn hinton_nowlan_fitness_of_a_hand_made_individual_with_known_guesses() {
    let world = HintonNowlan {
        loci: 20,
        trials: 1000,
    };
    // Eighteen 1s and two ?; the guesses of trial t are the low bits of draw t: bit 0 for the
    // first ? (locus 3), bit 1 for the second (locus 17). Trials 1-3 miss, trial 4 guesses both.
    let g = Alleles::parse("111?1111111111111?11").unwrap();
    assert_eq!(g.0.len(), 20);
    let guesses = vec![0b00, 0b01, 0b10 | 0b100, 0b11 | 0b1000];
    let life = world.live(&g, &mut Sequence(guesses.clone(), 0)).unwrap();
    // n = 1000 - 4 trials left: 1 + 19 * 996 / 1000.
    assert!((life.score - 19.924).abs() < 1e-12, "{}", life.score);
    assert_eq!(life.learned, Some(Alleles::parse(&"1".repeat(20)).unwrap()));
    let mut it = guesses.iter().copied();
    assert_eq!(found_at(&g.0, 1000, || it.next().unwrap_or(0)), Some(4));
    // The same guesses with only 3 trials never find it: fitness 1, nothing learned.
    let short = HintonNowlan { trials: 3, ..world };
    let life = short.live(&g, &mut Sequence(guesses.clone(), 0)).unwrap();
    assert_eq!((life.score, life.learned), (1.0, None));
    // Found at the very last trial: no trial left, fitness 1.
    assert_eq!(fitness(Some(4), 4), 1.0);
    // A fixed 0 is never right, whatever the guesses.
    let wrong = Alleles::parse("011?1111111111111?11").unwrap();
    let life = world
        .live(&wrong, &mut Sequence(vec![u64::MAX; 10], 0))
        .unwrap();
    assert_eq!(life.score, 1.0);
    // Born right: found at the first trial without guessing; the same without learning.
    let right = Alleles(vec![Allele::One; 20]);
    assert!((world.live(&right, &mut Sequence(vec![], 0)).unwrap().score - 19.981).abs() < 1e-12);
    assert!((world.evaluate(&right.0[..], &mut rng::worker(1)).unwrap() - 19.981).abs() < 1e-12);
    // Without learning a ? stays undecided: the hand-made individual scores 1.
    assert_eq!(world.evaluate(&g.0[..], &mut rng::worker(1)).unwrap(), 1.0);
    // A genome of the wrong length is refused.
    assert!(
        world
            .live(&Alleles(vec![Allele::One; 3]), &mut rng::worker(1))
            .is_err()
    );
}

#[test]
fn the_log_has_the_allele_frequencies_and_learning_finds_the_needle() {
    let d = tempdir();
    run_to(
        &hinton_nowlan(Some(LifetimeMode::Baldwin), 1000),
        d.path(),
        30,
        2,
    );
    let log = animat::plot::read_log(d.path()).unwrap();
    for line in &log {
        let f = |k: &str| line[k].as_f64().unwrap_or_else(|| panic!("{k} logged"));
        assert!((f("correct") + f("incorrect") + f("undecided") - 1.0).abs() < 1e-9);
    }
    let first = &log[0];
    let last = log.last().unwrap();
    assert!((first["undecided"].as_f64().unwrap() - 0.5).abs() < 0.03);
    // Hinton and Nowlan's figure 2: incorrect alleles vanish, correct ones spread.
    assert!(last["incorrect"].as_f64().unwrap() < 0.02, "{last}");
    assert!(last["correct"].as_f64().unwrap() > 0.5, "{last}");
    assert!(d.path().join("alleles.png").exists());
}

#[test]
fn lifetime_is_refused_where_individuals_cannot_learn_and_bad_values_are_named() {
    let onemax = include_str!("../experiments/onemax.toml");
    let e = Experiment::parse(
        &onemax.replace("[ga]\n", "[ga]\nlifetime = { mode = \"baldwin\" }\n"),
        "bad.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("bad.toml") && e.contains("ga.lifetime.mode") && e.contains("baldwin"),
        "{e}"
    );
    let hn = include_str!("../experiments/hinton-nowlan.toml");
    for (from, to, words) in [
        (
            "mode = \"baldwin\"",
            "mode = \"darwin\"",
            &["bad.toml", "darwin", "lamarck"][..],
        ),
        ("zeros = 0.25", "zeros = 0.8", &["problem.zeros", "0.8"][..]),
        ("loci = 20", "loci = 65", &["problem.loci", "65"][..]),
        (
            "mutation = { type = \"redraw\" }",
            "mutation = { type = \"bit-flip\" }",
            &["ga.mutation.type", "bit-flip"][..],
        ),
        (
            "crossover = { type = \"one-point\" }",
            "crossover = { type = \"sbx\", eta = 2.0 }",
            &["ga.crossover.type", "sbx"][..],
        ),
    ] {
        assert!(hn.contains(from), "{from}");
        let e = Experiment::parse(&hn.replace(from, to), "bad.toml")
            .unwrap_err()
            .to_string();
        for w in words {
            assert!(e.contains(w), "{to}: {e}");
        }
    }
    // Raw proportional selection needs a maximised score.
    let rastrigin = include_str!("../experiments/rastrigin.toml");
    let text = rastrigin
        .lines()
        .map(|l| {
            if l.starts_with("selection") {
                "selection = { type = \"proportional\" }"
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(text.contains("proportional"));
    let e = match Experiment::parse(&text, "bad.toml") {
        Err(e) => e.to_string(),
        Ok(exp) => exp.system.objective().unwrap_err().to_string(),
    };
    assert!(e.contains("selection") && e.contains("maximised"), "{e}");
}

fn small_obstacle(file: &str) -> Experiment {
    use animat::system::obstacle_ga::EvolvedObstacleFql;
    let mut e = shipped(file);
    let c = e.config_mut::<EvolvedObstacleFql>().unwrap();
    c.ga.population = 6;
    c.problem.trials = 2;
    c.robot.steps = 100;
    e
}

#[test]
fn evolved_fql_controllers_are_reproducible_at_1_2_and_4_threads_and_through_resume() {
    use animat::system::obstacle_ga::EvolvedObstacleFql;
    for file in [
        "obstacle-baldwin.toml",
        "obstacle-lamarck.toml",
        "obstacle-evolved.toml",
    ] {
        let exp = small_obstacle(file);
        let (auto, _) = digest_in_pool(exp.build::<EvolvedObstacleFql>().unwrap(), 3, 1, 11);
        for threads in [2, 4] {
            let forced = exp
                .build::<EvolvedObstacleFql>()
                .unwrap()
                .with_split(Split::Always);
            let (digest, _) = digest_in_pool(forced, 3, threads, 11);
            assert_eq!(digest, auto, "{file}, forced split, {threads} threads");
        }
        let whole = tempdir();
        let reference = run_to(&exp, whole.path(), 4, 2);
        // Every generation's champion is re-scored on fresh lives: in the log and a picture.
        let log = std::fs::read_to_string(whole.path().join("log.jsonl")).unwrap();
        assert_eq!(log.lines().count(), 5, "{file}");
        for line in log.lines() {
            let v: serde_json::Value = serde_json::from_str(line).unwrap();
            let (r, c) = (v["fresh_reward"].as_f64(), v["fresh_collisions"].as_f64());
            assert!(
                r.is_some_and(|r| r <= 100.0) && c.is_some_and(|c| c >= 0.0),
                "{line}"
            );
        }
        assert!(whole.path().join("fresh.png").is_file(), "{file}");
        let part = tempdir();
        run_to(&exp, part.path(), 2, 1);
        let rest = resume_to(part.path(), 4, 2);
        assert_eq!(rest.resumed_from, Some(2), "{file}");
        assert_eq!(rest.digest, reference.digest, "{file}: resume");
    }
}

#[test]
fn evolved_fql_refuses_a_prior_and_an_initial_q_value() {
    let text = include_str!("../experiments/obstacle-baldwin.toml");
    for (to, words) in [
        (
            "q_store = \"float\"\nq_init = 0.5",
            &["bad.toml", "fql.q_init", "0.5", "genome"][..],
        ),
        (
            "q_store = \"float\"\nprior = { file = \"fuzzy/obstacle_prior.fll\", value = 1.0 }",
            &["bad.toml", "fql.prior.file", "genome"][..],
        ),
    ] {
        let e = Experiment::parse(&text.replace("q_store = \"float\"", to), "bad.toml")
            .unwrap_err()
            .to_string();
        for w in words {
            assert!(e.contains(w), "{to}: {e}");
        }
    }
    let e = Experiment::parse(&text.replace("trials = 5", "trials = 0"), "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("problem.trials") && e.contains('0'), "{e}");
    assert!(text.contains("fresh_lives = 10"));
    let e = Experiment::parse(
        &text.replace("fresh_lives = 10", "fresh_lives = 1000000"),
        "bad.toml",
    )
    .unwrap_err()
    .to_string();
    for w in ["bad.toml", "problem.fresh_lives", "1000000", "at most"] {
        assert!(e.contains(w), "{e}");
    }
}
