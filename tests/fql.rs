//! Fuzzy Q-learning: every equation of the paper on a hand-computed two-rule example, and the
//! learner mode of the executor.

mod common;

use animat::arenas::Step;
use animat::fuzzy::{Mf, Term, Variable};
use animat::learn::{Epsilon, Fql, FqlParams, FqlState, Learner, QStore, QTable};
use common::*;

/// One input on [0, 1] with two terms, low = Tri(0, 0, 1) and high = Tri(0, 1, 1): two rules.
fn two_rules(store: QStore) -> Fql {
    let input = Variable {
        name: "x".into(),
        range: (0.0, 1.0),
        terms: vec![
            Term {
                name: "low".into(),
                mf: Mf::Triangle {
                    a: 0.0,
                    b: 0.0,
                    c: 1.0,
                },
            },
            Term {
                name: "high".into(),
                mf: Mf::Triangle {
                    a: 0.0,
                    b: 1.0,
                    c: 1.0,
                },
            },
        ],
    };
    let params = FqlParams {
        alpha: 0.1,
        gamma: 0.9,
        lambda: 0.3,
        // epsilon = 0: greedy, so the example is deterministic.
        epsilon: Epsilon {
            numerator: 0.0,
            offset: 10.0,
        },
        actions: vec![-1.0, 1.0],
        q_store: store,
        ..FqlParams::default()
    };
    Fql::new(params, vec![input]).unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

/// The example's table q = [[0.2, 0.5], [0.4, -0.1]] (rule-major), after one greedy act at
/// x = 0.25.
fn example_after_act(fql: &Fql, rng: &mut animat::rng::MasterRng) -> FqlState {
    let mut s = fql.init(rng).unwrap();
    for (k, v) in [0.2, 0.5, 0.4, -0.1].into_iter().enumerate() {
        s.q.set(k, v);
    }
    fql.begin_trial(&mut s, 1);
    fql.act(&mut s, 1, &[0.25], rng, &mut [0.0]);
    s
}

fn step(reward: f64, terminated: bool, truncated: bool) -> Step {
    Step {
        reward,
        terminated,
        truncated,
        restarted: terminated,
    }
}

#[test]
fn every_equation_on_a_hand_computed_example() {
    let fql = two_rules(QStore::Float);
    let mut rng = animat::rng::master(0);
    let mut s = fql.init(&mut rng).unwrap();
    // q = [[0.2, 0.5], [0.4, -0.1]] (rule-major).
    for (k, v) in [0.2, 0.5, 0.4, -0.1].into_iter().enumerate() {
        s.q.set(k, v);
    }
    fql.begin_trial(&mut s, 1);
    let mut a = [0.0];
    // x = 0.25: phi = (0.75, 0.25). Greedy: rule 0 takes action 1 (+1), rule 1 action 0 (-1).
    fql.act(&mut s, 1, &[0.25], &mut rng, &mut a);
    assert!(close(s.phi[0], 0.75) && close(s.phi[1], 0.25));
    assert_eq!(s.chosen, vec![1, 0]);
    // eq. 2: a = 0.75 * 1 + 0.25 * (-1) = 0.5
    assert!(close(a[0], 0.5), "{}", a[0]);
    // eq. 3: Q = 0.75 * 0.5 + 0.25 * 0.4 = 0.475
    assert!(close(s.q_sa, 0.475), "{}", s.q_sa);
    // eq. 6: the chosen actions' traces are phi; the others 0.
    assert!(close(s.e[1], 0.75) && close(s.e[2], 0.25) && s.e[0] == 0.0 && s.e[3] == 0.0);
    // Reward 1, next state y = 0.5: phi(y) = (0.5, 0.5).
    // eq. 4: V(y) = 0.5 * max(0.2, 0.5) + 0.5 * max(0.4, -0.1) = 0.45
    assert!(close(fql.value(&s.q, &[0.5, 0.5]), 0.45));
    fql.learn(&mut s, &Step::running(1.0), &[0.5], &mut rng);
    // TD error: 1 + 0.9 * 0.45 - 0.475 = 0.93
    assert!(close(s.td, 0.93), "{}", s.td);
    // eq. 7: q[0,1] += 0.1 * 0.93 * 0.75; q[1,0] += 0.1 * 0.93 * 0.25; the others unchanged.
    assert!(close(s.q.get(1), 0.5 + 0.06975), "{}", s.q.get(1));
    assert!(close(s.q.get(2), 0.4 + 0.02325), "{}", s.q.get(2));
    assert!(close(s.q.get(0), 0.2) && close(s.q.get(3), -0.1));

    // Second step at y = 0.5: traces decay by lambda * gamma = 0.27 before the new choice adds phi.
    fql.act(&mut s, 1, &[0.5], &mut rng, &mut a);
    assert_eq!(s.chosen, vec![1, 0]);
    assert!(close(s.e[1], 0.75 * 0.27 + 0.5), "{}", s.e[1]);
    assert!(close(s.e[2], 0.25 * 0.27 + 0.5), "{}", s.e[2]);
    // A new trial clears the traces.
    fql.begin_trial(&mut s, 2);
    assert!(s.e.iter().all(|&e| e == 0.0));
}

#[test]
fn a_terminal_step_uses_v_zero_and_clears_the_traces() {
    let fql = two_rules(QStore::Float);
    let mut rng = animat::rng::master(0);
    let mut s = example_after_act(&fql, &mut rng);
    // As in the example: phi(0.25) = (0.75, 0.25), rule 0 chose action 1, rule 1 action 0,
    // Q = 0.475, traces e[0,1] = 0.75 and e[1,0] = 0.25.
    assert!(close(s.q_sa, 0.475) && close(s.e[1], 0.75) && close(s.e[2], 0.25));
    // A collision: reward -1, terminal; y = 0.5 is the first observation of the new life, where
    // V would be 0.45 but must not count.
    fql.learn(&mut s, &step(-1.0, true, false), &[0.5], &mut rng);
    // TD error: -1 + 0 - 0.475 = -1.475 (bootstrapping would give -1 + 0.9 * 0.45 - 0.475 = -1.07).
    assert!(close(s.td, -1.475), "{}", s.td);
    // q[0,1] += 0.1 * (-1.475) * 0.75; q[1,0] += 0.1 * (-1.475) * 0.25.
    assert!(close(s.q.get(1), 0.5 - 0.110625), "{}", s.q.get(1));
    assert!(close(s.q.get(2), 0.4 - 0.036875), "{}", s.q.get(2));
    assert!(close(s.q.get(0), 0.2) && close(s.q.get(3), -0.1));
    // Both rules fired, so both moved from their initial values.
    assert_eq!(fql.rules_learnt(&s), 2);
    // Traces are cleared: the new life starts with no credit for the old one's actions.
    assert!(s.e.iter().all(|&e| e == 0.0), "{:?}", s.e);
    // The next act at y = 0.5 puts phi(y) = 0.5 on the chosen actions (still 1 and 0: 0.389 >
    // 0.2 and 0.363 > -0.1), with nothing decayed from before (it would be 0.27 * 0.75 + 0.5).
    fql.act(&mut s, 1, &[0.5], &mut rng, &mut [0.0]);
    assert_eq!(s.chosen, vec![1, 0]);
    assert!(close(s.e[1], 0.5) && close(s.e[2], 0.5) && s.e[0] == 0.0 && s.e[3] == 0.0);
}

#[test]
fn a_truncated_step_bootstraps_and_keeps_the_traces() {
    let fql = two_rules(QStore::Float);
    let mut rng = animat::rng::master(0);
    let mut s = example_after_act(&fql, &mut rng);
    // The trial's time limit at y = 0.5: V(y) = 0.45 still counts.
    fql.learn(&mut s, &step(-1.0, false, true), &[0.5], &mut rng);
    assert!(close(s.td, -1.0 + 0.9 * 0.45 - 0.475), "{}", s.td);
    assert!(close(s.q.get(1), 0.5 + 0.1 * s.td * 0.75), "{}", s.q.get(1));
    assert!(close(s.e[1], 0.75) && close(s.e[2], 0.25));
    // Terminal and truncated at once (a collision on the last step): terminal wins.
    let mut s = example_after_act(&fql, &mut rng);
    fql.learn(&mut s, &step(-1.0, true, true), &[0.5], &mut rng);
    assert!(close(s.td, -1.475), "{}", s.td);
    // From a fresh table at x = 0 only rule 0 fires (phi = (1, 0)): one rule learnt.
    let mut s = fql.init(&mut rng).unwrap();
    assert_eq!(fql.rules_learnt(&s), 0);
    fql.begin_trial(&mut s, 1);
    fql.act(&mut s, 1, &[0.0], &mut rng, &mut [0.0]);
    fql.learn(&mut s, &Step::running(1.0), &[0.0], &mut rng);
    assert_eq!(fql.rules_learnt(&s), 1);
}

#[test]
fn rules_learnt_appears_in_every_trial_log_line() {
    use animat::prelude::*;
    let exp =
        animat::driver::experiment::Experiment::load(&root().join("experiments/obstacle-fql.toml"))
            .unwrap();
    let run = exp
        .build::<animat::system::obstacle::ObstacleFql>()
        .unwrap();
    // A fresh learner has learnt no rule.
    let fresh = run.learner().init(&mut animat::rng::master(1)).unwrap();
    assert_eq!(run.learner().rules_learnt(&fresh), 0);
    let d = tempdir();
    let log = d.path().join("log.jsonl");
    let mut exec = Executor::new(run)
        .terminate(Termination {
            generations: Some(3),
            target: None,
        })
        .observe(JsonlLog::new(&log));
    let state = exec
        .run(exec.init(exp.seed, &exp.model_toml().unwrap()).unwrap())
        .unwrap();
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3, "one line per trial");
    let learnt: Vec<f64> = lines
        .iter()
        .map(|v| {
            v["rules_learnt"]
                .as_f64()
                .expect("rules_learnt in the line")
        })
        .collect();
    // 600 steps move the q-values of some of the 27 rules.
    assert!(learnt.iter().all(|&n| n > 0.0 && n <= 27.0), "{learnt:?}");
    let now = exec
        .evolver()
        .learner()
        .rules_learnt(&state.evolver.learner);
    assert_eq!(learnt[2], now as f64);
}

#[test]
fn fixed_point_rounds_every_update_to_its_grid() {
    let fql = two_rules(QStore::I16);
    let mut rng = animat::rng::master(0);
    let mut s = fql.init(&mut rng).unwrap();
    s.q.set(1, 0.5);
    assert!(matches!(s.q, QTable::Fixed { frac: 8, .. }));
    fql.begin_trial(&mut s, 1);
    let mut a = [0.0];
    fql.act(&mut s, 1, &[0.25], &mut rng, &mut a);
    fql.learn(&mut s, &Step::running(1.0), &[0.5], &mut rng);
    // Every stored value is a multiple of 2^-8.
    for k in 0..4 {
        let v = s.q.get(k) * 256.0;
        assert_eq!(v, v.round(), "entry {k} = {}", s.q.get(k));
    }
    // Q8.8 saturates instead of wrapping.
    s.q.set(0, 1e6);
    assert_eq!(s.q.get(0), 32767.0 / 256.0);
}

#[test]
fn learner_runs_resume_exactly() {
    // (The learner is sequential: a thread count cannot change it, so none is compared here;
    // `seeds_in_parallel_equal_seeds_alone` checks that runs side by side do not interfere.)
    let mut exp =
        animat::driver::experiment::Experiment::load(&root().join("experiments/obstacle-fql.toml"))
            .unwrap();
    exp.checkpoint.every_generations = 1;
    let whole = tempdir();
    let reference = run_to(&exp, whole.path(), 12, 1);
    assert_eq!(reference.generation, 12);
    let part = tempdir();
    run_to(&exp, part.path(), 5, 2);
    let rest = resume_to(part.path(), 12, 2);
    assert_eq!(rest.digest, reference.digest);
    // One log line per trial, trials 1..=12, with the reward, collisions and steps.
    assert_eq!(
        logged_generations(part.path()),
        (1..=12).collect::<Vec<_>>()
    );
    let line = std::fs::read_to_string(part.path().join("log.jsonl")).unwrap();
    let v: serde_json::Value = serde_json::from_str(line.lines().next().unwrap()).unwrap();
    for key in ["trial", "reward", "collisions", "steps"] {
        assert!(v.get(key).is_some(), "{key} in {v}");
    }
    assert_eq!(v["steps"], 600.0);
    // Pictures of the learner.
    for f in [
        "reward.png",
        "steps-first.png",
        "steps-last.png",
        "path-first.png",
        "path-last.png",
    ] {
        assert!(part.path().join(f).exists(), "{f}");
    }
}

#[test]
fn learning_reduces_collisions() {
    // Not the statistic (that is in the README, over 10 seeds): three seeded runs of 100 trials
    // whose last 10 trials collide far less than their first 10. It fails if learning breaks.
    let mut exp =
        animat::driver::experiment::Experiment::load(&root().join("experiments/obstacle-fql.toml"))
            .unwrap();
    exp.checkpoint.every_generations = 0;
    let (mut first, mut last) = (0.0, 0.0);
    for seed in 1..=3 {
        exp.seed = seed;
        let d = tempdir();
        run_to(&exp, d.path(), 100, 1);
        let log = animat::plot::read_log(d.path()).unwrap();
        let coll: Vec<f64> = log
            .iter()
            .map(|v| v["collisions"].as_f64().unwrap())
            .collect();
        first += coll[..10].iter().sum::<f64>();
        last += coll[90..].iter().sum::<f64>();
    }
    assert!(
        last < first / 2.0,
        "collisions in trials 1-10: {first}, 91-100: {last}"
    );
}

#[test]
fn bad_learner_parameters_are_refused() {
    let good = std::fs::read_to_string(root().join("experiments/obstacle-fql.toml")).unwrap();
    for (from, to, field) in [
        ("alpha = 0.2", "alpha = 0.0", "fql.alpha"),
        ("alpha = 0.2", "alpha = 1.5", "fql.alpha"),
        ("gamma = 0.9", "gamma = 1.0", "fql.gamma"),
        ("lambda = 0.3", "lambda = -0.1", "fql.lambda"),
        (
            "epsilon = { numerator = 2.0, offset = 10.0 }",
            "epsilon = { numerator = 20.0, offset = 1.0 }",
            "fql.epsilon",
        ),
        (
            "epsilon = { numerator = 2.0, offset = 10.0 }",
            "epsilon = { numerator = 2.0, offset = 0.0 }",
            "fql.epsilon",
        ),
        (
            "circles = [[0.72, 0.30, 0.07]]",
            "circles = [[0.98, 0.30, 0.07]]",
            "course.circles[0]",
        ),
        ("steps = 600", "steps = 0", "robot.steps"),
    ] {
        let text = good.replace(from, to);
        assert_ne!(text, good, "{from}");
        let e = animat::driver::experiment::Experiment::parse(&text, "fql.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("fql.toml") && e.contains(field), "{field}: {e}");
        assert!(e.contains("line "), "{field}: names the line: {e}");
    }
}

#[test]
fn prior_knowledge_sets_initial_q_values() {
    let exp = animat::driver::experiment::Experiment::load(
        &root().join("experiments/obstacle-fql-prior.toml"),
    )
    .unwrap();
    let run = exp
        .build::<animat::system::obstacle::ObstacleFql>()
        .unwrap();
    let s = run.learner().init(&mut animat::rng::master(1)).unwrap();
    let q: Vec<f64> = (0..s.q.len()).map(|k| s.q.get(k)).collect();
    assert_eq!(q.len(), 27 * 5);
    // One recommended action per rule starts at the prior's value, the rest at 0.
    for rule in q.chunks(5) {
        assert_eq!(rule.iter().filter(|&&v| v == 0.5).count(), 1, "{rule:?}");
    }
    // Rule 0 is (left far, front far, right far): the prior says go forward (action 2).
    assert_eq!(q[..5], [0.0, 0.0, 0.5, 0.0, 0.0]);
    // A missing prior file is named with its field and line.
    let text = std::fs::read_to_string(root().join("experiments/obstacle-fql-prior.toml")).unwrap();
    let t = tempdir();
    let f = t.path().join("x.toml");
    std::fs::write(
        &f,
        text.replace("fuzzy/obstacle_prior.fll", "fuzzy/missing.fll"),
    )
    .unwrap();
    let e = animat::driver::experiment::Experiment::load(&f)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("fql.prior.file") && e.contains("missing.fll"),
        "{e}"
    );
}

#[test]
fn seeds_in_parallel_equal_seeds_alone() {
    // `animat seeds` runs learners side by side on a pool; shared state between runs (a global
    // generator, a cache) would make a run depend on its neighbours.
    let exp =
        animat::driver::experiment::Experiment::load(&root().join("experiments/obstacle-fql.toml"))
            .unwrap();
    let d = tempdir();
    let many = animat::driver::seeds::seeds(
        &exp,
        d.path(),
        &animat::driver::SeedsOptions {
            seeds: vec![3, 4, 5, 6],
            generations: Some(4),
            threads: 2,
            threshold: None,
        },
    )
    .unwrap();
    for (seed, s) in &many.runs {
        let mut e = exp.clone();
        e.seed = *seed;
        let alone = tempdir();
        assert_eq!(
            run_to(&e, alone.path(), 4, 1).digest,
            s.digest,
            "seed {seed}"
        );
    }
    // Different seeds are different runs.
    assert_ne!(many.runs[0].1.digest, many.runs[1].1.digest);
}
