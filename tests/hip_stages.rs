//! The hip's two training stages (the DFQL hip-gait paper's coarse offline stage and fine online
//! stage): the coarse stage stops by its rule and saves its rule bases in the run folder, the
//! fine stage starts from exactly those, each stage runs alone, and random FQL draws its
//! membership functions per run seed.

mod common;

use animat::driver::experiment::Experiment;
use animat::executor::{State, load_state};
use animat::fuzzy::FuzzySystem;
use animat::learn::{Dfql, DfqlState, Learner, Phase, Stages};
use animat::system::System;
use animat::system::hip::{HipDfql, HipFql};
use common::*;

type DfqlRun = <HipDfql as System>::Evolver;
type FqlRun = <HipFql as System>::Evolver;

/// `hip-dfql.toml` with the coarse stage ending by its budget after `coarse` trials.
fn dfql(coarse: u64) -> Experiment {
    let mut exp = shipped("hip-dfql.toml");
    let c = exp.config_mut::<HipDfql>().unwrap();
    c.task.coarse_trials = coarse;
    c.task.patience = 100;
    exp.checkpoint.every_generations = 1;
    exp.checkpoint.keep = 100;
    exp
}

fn checkpoint<E: animat::Evolver>(dir: &std::path::Path, kind: &str, g: u64) -> State<E> {
    let p = dir.join(format!("checkpoints/ckpt-{g:010}.bin"));
    load_state::<E>(&p, kind).unwrap()
}

/// The EBF units of a DFQL state: centres, widths and rules.
type Units<'a> = (&'a Vec<Vec<f64>>, &'a Vec<Vec<f64>>, &'a Vec<Vec<usize>>);

fn units(s: &DfqlState) -> Units<'_> {
    (&s.centres, &s.widths, &s.rules)
}

/// The initial state of a DFQL controller started from the saved rule base `file`.
fn from_file(exp: &Experiment, file: &std::path::Path) -> DfqlState {
    let c = exp.config::<HipDfql>().unwrap();
    let ranges = vec![(0.0, 0.5 * c.task.gait.step_length), (0.0, c.inputs.p_max)];
    let sys = FuzzySystem::load(file).unwrap();
    Dfql::new(c.dfql.clone(), ranges)
        .unwrap()
        .with_prior(&sys, "saved")
        .unwrap()
        .init(&mut animat::rng::master(99))
        .unwrap()
}

#[test]
fn the_fine_stage_starts_from_the_coarse_stage_saved_rule_bases() {
    let exp = dfql(3);
    let d = tempdir();
    run_to(&exp, d.path(), 5, 1);
    // The switch's checkpoint (trial 3): the coarse stage as it ended and the fine stage's start.
    let s = checkpoint::<DfqlRun>(d.path(), HipDfql::KIND, 3).evolver;
    assert_eq!(s.phase, Phase::Fine);
    assert_eq!(s.converged, Some(3));
    let coarse = s.coarse.as_ref().unwrap();
    let start = s.fine_start.as_ref().unwrap();
    assert_eq!(start, &s.current.learner, "no fine trial yet");
    for (k, part) in ["ed", "sd"].iter().enumerate() {
        let file = d.path().join(format!("coarse-{part}.fll"));
        let saved = from_file(&exp, &file);
        // The fine stage's first units are the saved ones, bit for bit.
        assert_eq!(units(&start[k]), units(&saved), "{part}");
        assert!(!saved.rules.is_empty());
        // They are the coarse stage's final units (widths through the file's sigma).
        assert_eq!(coarse.learner[k].rules, saved.rules);
        assert_eq!(coarse.learner[k].centres, saved.centres);
        for (a, b) in coarse.learner[k]
            .widths
            .iter()
            .flatten()
            .zip(saved.widths.iter().flatten())
        {
            assert!((a - b).abs() <= 1e-15 * a.abs(), "{a} {b}");
        }
        // The q-values are reset (the fine reward means another thing): each rule's best
        // coarse action starts at k_q = 1, the others in [0, 1/2]; the file lists the coarse
        // q-values in comments.
        let na = 5;
        let text = std::fs::read_to_string(&file).unwrap();
        for j in 0..start[k].rules.len() {
            let cq = &coarse.learner[k].q[j * na..(j + 1) * na];
            let best = (0..na).fold(0, |b, a| if cq[a] > cq[b] { a } else { b });
            let fq = &start[k].q[j * na..(j + 1) * na];
            assert_eq!(fq[best], 1.0, "{part} rule {j}");
            assert!(
                fq.iter()
                    .enumerate()
                    .all(|(a, &q)| a == best || (0.0..=0.5).contains(&q))
            );
            let listed: Vec<String> = cq.iter().map(|q| format!("{q:?}")).collect();
            assert!(
                text.contains(&format!("#   rule {}: {}", j + 1, listed.join(" "))),
                "{part} rule {j}"
            );
        }
    }
    // The fine stage's trials then learn on from there.
    let after = checkpoint::<DfqlRun>(d.path(), HipDfql::KIND, 5).evolver;
    assert_eq!(after.current.last.as_ref().unwrap().trial, 5);
    assert_eq!(after.fine_start, s.fine_start);
    assert_ne!(after.current.learner, s.current.learner);
}

#[test]
fn each_stage_runs_alone() {
    // Coarse alone with the same seed: the same coarse stage, the same saved rule bases.
    let both = tempdir();
    run_to(&dfql(3), both.path(), 4, 1);
    let mut alone = dfql(3);
    alone.config_mut::<HipDfql>().unwrap().dfql.stage = Stages::Coarse;
    let c = tempdir();
    run_to(&alone, c.path(), 4, 1);
    for f in ["coarse-ed.fll", "coarse-sd.fll"] {
        let a = std::fs::read_to_string(both.path().join(f)).unwrap();
        let b = std::fs::read_to_string(c.path().join(f)).unwrap();
        assert_eq!(a, b, "{f}");
    }
    let log = animat::plot::read_log(c.path()).unwrap();
    let stage: Vec<f64> = log.iter().map(|l| l["stage"].as_f64().unwrap()).collect();
    assert_eq!(stage, [1.0; 4]);
    assert_eq!(log[3]["converged"], 3.0);

    // Fine alone from a coarse run's rule bases: its start is the two-stage run's fine start.
    let mut fine = dfql(3);
    {
        let cfg = fine.config_mut::<HipDfql>().unwrap();
        cfg.dfql.stage = Stages::Fine;
        cfg.prior.ed = Some(both.path().join("coarse-ed.fll").display().to_string());
        cfg.prior.sd = Some(both.path().join("coarse-sd.fll").display().to_string());
    }
    let f = tempdir();
    run_to(&fine, f.path(), 2, 1);
    let log = animat::plot::read_log(f.path()).unwrap();
    assert_eq!(log[0]["stage"], 2.0);
    assert_eq!(log[0]["stage_trial"], 1.0);
    let s = checkpoint::<DfqlRun>(f.path(), HipDfql::KIND, 1).evolver;
    let reference = checkpoint::<DfqlRun>(both.path(), HipDfql::KIND, 3).evolver;
    for (a, b) in s
        .fine_start
        .as_ref()
        .unwrap()
        .iter()
        .zip(reference.fine_start.as_ref().unwrap())
    {
        assert_eq!(units(a), units(b));
    }
    assert!(s.coarse.is_none());
}

#[test]
fn the_coarse_stage_stops_when_p_has_not_improved_for_patience_trials() {
    let mut exp = shipped("hip-dfql.toml");
    {
        let c = exp.config_mut::<HipDfql>().unwrap();
        c.task.patience = 2;
        c.task.coarse_trials = 100;
        c.task.cycles = 8;
    }
    let d = tempdir();
    run_to(&exp, d.path(), 14, 1);
    let log = animat::plot::read_log(d.path()).unwrap();
    let p: Vec<f64> = log.iter().map(|l| l["p_last"].as_f64().unwrap()).collect();
    let stage: Vec<f64> = log.iter().map(|l| l["stage"].as_f64().unwrap()).collect();
    // The rule by hand: the first trial t with no new lowest P in trials t-1 and t.
    let mut lowest = f64::INFINITY;
    let mut since = 0;
    let mut expected = None;
    for (t, &v) in p.iter().enumerate() {
        if v < lowest {
            lowest = v;
            since = 0;
        } else {
            since += 1;
        }
        if since >= 2 {
            expected = Some(t + 1);
            break;
        }
    }
    let t = expected.expect("the coarse stage converged within 14 trials");
    assert!(t >= 3);
    assert_eq!(log[t - 1]["converged"].as_f64().unwrap(), t as f64);
    assert!(stage[..t].iter().all(|&s| s == 1.0), "{stage:?}");
    assert!(stage[t..].iter().all(|&s| s == 2.0), "{stage:?}");
}

#[test]
fn stage_fields_are_checked_naming_the_field() {
    for (changes, says) in [
        (
            vec![("k_q = 1.0", "k_q = 1.0\nstage = \"fine\"")],
            vec!["dfql", "stage", "fine", "[prior]"],
        ),
        (
            vec![("k_q = 1.0", "k_q = 1.0\nstage = \"half\"")],
            vec!["half"],
        ),
        (
            vec![("patience = 5", "patience = 0")],
            vec!["patience", "0"],
        ),
        (
            vec![("coarse_trials = 30", "coarse_trials = 100001")],
            vec!["coarse_trials", "100001"],
        ),
    ] {
        let (_, r) = load_changed("hip-dfql.toml", &changes);
        let e = r.unwrap_err().to_string();
        for s in says {
            assert!(e.contains(s), "{s}: {e}");
        }
    }
    // A life of hip-ga-dfql is coarse-stage trials: it takes no stage.
    let (_, r) = load_changed(
        "hip-ga-dfql.toml",
        &[("k_q = 1.0", "k_q = 1.0\nstage = \"fine\"")],
    );
    let e = r.unwrap_err().to_string();
    assert!(e.contains("stage") && e.contains("fine"), "{e}");
}

#[test]
fn random_fql_draws_its_membership_functions_per_run_seed() {
    let mfs = |name: &str, seed: u64| -> Vec<String> {
        let mut exp = shipped(name);
        exp.seed = seed;
        exp.checkpoint.every_generations = 1;
        let d = tempdir();
        run_to(&exp, d.path(), 1, 1);
        let s = checkpoint::<FqlRun>(d.path(), HipFql::KIND, 1).evolver;
        s.current
            .learner
            .iter()
            .map(|p| format!("{:?}", p.fql))
            .collect()
    };
    let a1 = mfs("hip-fql-random.toml", 1);
    assert_eq!(
        a1,
        mfs("hip-fql-random.toml", 1),
        "the same seed, the same MFs"
    );
    assert_ne!(a1, mfs("hip-fql-random.toml", 2), "another seed, other MFs");
    assert_ne!(a1[0], a1[1], "the two controllers draw their own");
    let e1 = mfs("hip-fql-expert.toml", 1);
    assert_eq!(
        e1,
        mfs("hip-fql-expert.toml", 2),
        "expert MFs do not depend on the seed"
    );
}

#[test]
fn fql_and_dfql_start_their_q_values_by_one_rule() {
    // Every rule's q-values start uniform in [0, k_q / 2] with k_q = 1 (FQL: q_spread = 0.5).
    let fql = shipped("hip-fql-expert.toml").build::<HipFql>().unwrap();
    let s = fql
        .coarse()
        .learner()
        .init(&mut animat::rng::master(4))
        .unwrap();
    for part in &s {
        let q: Vec<f64> = (0..part.table.q.len())
            .map(|k| part.table.q.get(k))
            .collect();
        assert_eq!(q.len(), 25 * 5);
        assert!(q.iter().all(|q| (0.0..=0.5).contains(q)), "{q:?}");
        let mean = q.iter().sum::<f64>() / q.len() as f64;
        assert!((mean - 0.25).abs() < 0.05, "{mean}");
    }
    let dfql = shipped("hip-dfql.toml").build::<HipDfql>().unwrap();
    let d = &dfql.coarse().learner().parts()[0].learner;
    let mut st = d.init(&mut animat::rng::master(4)).unwrap();
    let mut rng = animat::rng::master(5);
    assert!(d.grow(&mut st, &[0.1, 0.1], &mut rng));
    assert!(st.q.iter().all(|q| (0.0..=0.5).contains(q)), "{:?}", st.q);
}
