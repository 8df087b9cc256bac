//! DFQL as a lifetime learner in the hip task (`hip-ga-dfql`): what Lamarck means for
//! hyper-parameters, reproducibility at 1 and 2 threads with the forced split, resume, and bad
//! values named.

mod common;

use animat::driver::experiment::Experiment;
use animat::evolve::Evolver;
use animat::evolve::batch::Split;
use animat::rng;
use animat::system::hip_ga::HipGaDfql;
use common::*;

/// A shipped `hip-ga-dfql` experiment with a budget that runs in seconds.
fn small(file: &str) -> Experiment {
    let mut e = shipped(file);
    let c = e.config_mut::<HipGaDfql>().unwrap();
    c.ga.population = 4;
    c.problem.trials = 2;
    c.task.cycles = 6;
    e
}

#[test]
fn a_lamarckian_genome_after_its_life_is_the_one_it_was_born_with() {
    // DFQL changes its rule base, not its hyper-parameters: the learner writes nothing back, so
    // the population after the lives is the population born, with the lives' scores.
    let innate = small("hip-ga-dfql.toml").build::<HipGaDfql>().unwrap();
    let (born, _) = innate.init(&mut rng::master(3)).unwrap();
    for file in ["hip-lamarck.toml", "hip-baldwin.toml"] {
        let ga = small(file).build::<HipGaDfql>().unwrap();
        let mut master = rng::master(3);
        let (mut state, _) = ga.init(&mut master).unwrap();
        assert_eq!(state.population.genomes, born.population.genomes, "{file}");
        assert_eq!(state.population.scores, born.population.scores, "{file}");
        assert!(
            state
                .population
                .scores
                .iter()
                .all(|p| p.is_finite() && *p >= 0.0),
            "{file}: P of every life {:?}",
            state.population.scores
        );
        // The lives differ: P depends on the genes.
        let mut ps = state.population.scores.clone();
        ps.sort_by(f64::total_cmp);
        ps.dedup();
        assert!(ps.len() > 1, "{file}: {ps:?}");
        let before = state.population.genomes.clone();
        ga.step(&mut state, 1, &mut master).unwrap();
        assert_ne!(state.population.genomes, before, "{file}: offspring bred");
    }
}

#[test]
fn baldwin_lamarck_and_innate_are_the_same_run_and_reproducible_at_1_and_2_threads_and_resume() {
    let mut digests = Vec::new();
    for file in ["hip-baldwin.toml", "hip-lamarck.toml", "hip-ga-dfql.toml"] {
        let exp = small(file);
        let (auto, _) = digest_in_pool(exp.build::<HipGaDfql>().unwrap(), 2, 1, 11);
        for threads in [1, 2] {
            let forced = exp.build::<HipGaDfql>().unwrap().with_split(Split::Always);
            let (digest, _) = digest_in_pool(forced, 2, threads, 11);
            assert_eq!(digest, auto, "{file}, forced split, {threads} threads");
        }
        let whole = tempdir();
        let reference = run_to(&exp, whole.path(), 3, 2);
        let part = tempdir();
        run_to(&exp, part.path(), 1, 1);
        let rest = resume_to(part.path(), 3, 2);
        assert_eq!(rest.resumed_from, Some(1), "{file}");
        assert_eq!(rest.digest, reference.digest, "{file}: resume");
        digests.push(auto);
    }
    assert_eq!(digests[0], digests[1], "Lamarck writes nothing back");
    assert_eq!(
        digests[0], digests[2],
        "without lifetime the evaluation is the life"
    );
}

#[test]
fn bad_ranges_and_trials_are_named() {
    let text = include_str!("../experiments/hip-baldwin.toml");
    for (from, to, words) in [
        (
            "trials = 3",
            "trials = 0",
            &["bad.toml", "problem.trials", "0"][..],
        ),
        (
            "alpha = [0.01, 0.5]",
            "alpha = [0.0, 0.5]",
            &["bad.toml", "problem.alpha", "[0, 0.5]", "alpha"][..],
        ),
        (
            "completeness = [0.1, 0.9]",
            "completeness = [0.9, 0.1]",
            &["bad.toml", "problem.completeness", "[0.9, 0.1]"][..],
        ),
        (
            "k_e = [0.05, 2.0]",
            "k_e = [0.05, nan]",
            &["bad.toml", "problem.k_e", "NaN"][..],
        ),
        (
            "mutation = { type = \"gaussian\", sigma = 0.1 }",
            "mutation = { type = \"bit-flip\" }",
            &["bad.toml", "ga.mutation.type", "bit-flip"][..],
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let e = Experiment::parse(&text.replace(from, to), "bad.toml")
            .unwrap_err()
            .to_string();
        for w in words {
            assert!(e.contains(w), "{to}: {e}");
        }
    }
}
