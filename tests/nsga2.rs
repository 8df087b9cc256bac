//! NSGA-II end to end: the same run at any thread count and through resume, the run folder's
//! fronts, ZDT1's hypervolume after 200 generations, and
//! bad `[nsga2]` tables refused by file, field, line and value.

mod common;

use std::collections::BTreeSet;
use std::sync::Mutex;

use animat::arenas::{Objectives, Zdt, ZdtKind};
use animat::driver::experiment::Experiment;
use animat::driver::run::{self, RunOptions};
use animat::evolve::batch::Split;
use animat::evolve::{Nsga2, Nsga2Params, SbxPolynomial, pareto};
use animat::prelude::*;
use animat::system::System;
use animat::system::moo::{Dtlz2Nsga2, Zdt1Nsga2};
use common::*;

/// A shipped experiment's text with each `(from, to)` replaced once, parsed; checkpoints every
/// 7 generations.
fn changed(file: &str, changes: &[(&str, &str)]) -> Experiment {
    let mut text = std::fs::read_to_string(root().join("experiments").join(file)).unwrap();
    for (from, to) in changes {
        let before = text.clone();
        text = text.replacen(from, to, 1);
        assert_ne!(text, before, "{file}: `{from}` not found");
    }
    let mut e = Experiment::parse(&text, file).unwrap();
    e.checkpoint.every_generations = 7;
    e.checkpoint.keep = 3;
    e
}

/// The configuration of system `S` in `exp`.
fn config<S: System>(exp: &Experiment) -> S::Config {
    exp.system
        .as_any()
        .downcast_ref::<animat::driver::registry::Configured<S>>()
        .expect("the experiment's system")
        .config
        .clone()
}

/// ZDT1, noting on which of rayon's threads each offspring was scored.
struct Seen {
    zdt: Zdt,
    threads: Mutex<BTreeSet<Option<usize>>>,
}

impl Objectives<[f64]> for Seen {
    fn count(&self) -> usize {
        2
    }
    fn label(&self) -> String {
        "ZDT1, watched".into()
    }
    fn evaluate_into<R: Rng + ?Sized>(
        &self,
        x: &[f64],
        rng: &mut R,
        out: &mut [f64],
    ) -> std::result::Result<(), ArenaError> {
        self.threads
            .lock()
            .unwrap()
            .insert(rayon::current_thread_index());
        self.zdt.evaluate_into(x, rng, out)
    }
}

#[test]
fn forced_split_gives_one_digest_at_1_2_and_4_threads() {
    let nsga2 = |split| {
        let params = Nsga2Params {
            population: 40,
            crossover_rate: 0.9,
            mutation_rate: 1.0,
            reference: vec![1.1, 1.1],
            split,
            distinct: false,
        };
        let breeder =
            SbxPolynomial::new(30, Bounds::new(0.0, 1.0).unwrap(), 15.0, 0.5, 20.0, None).unwrap();
        let arena = Seen {
            zdt: Zdt::new(ZdtKind::Zdt1, 30).unwrap(),
            threads: Mutex::new(BTreeSet::new()),
        };
        Nsga2::new(params, arena, breeder).unwrap()
    };
    let (auto, _) = digest_in_pool(nsga2(Split::Auto), 15, 1, 5);
    for threads in [1, 2, 4] {
        let (digest, exec) = digest_in_pool(nsga2(Split::Always), 15, threads, 5);
        assert_eq!(digest, auto, "forced split, {threads} threads");
        let seen = exec.evolver().arena().threads.lock().unwrap().clone();
        let all: BTreeSet<Option<usize>> = (0..threads).map(Some).collect();
        assert_eq!(seen, all, "{threads} threads took part");
    }
    // From experiment files: `split = "always"` at 1, 2 and 4 threads, the same logs.
    for file in ["zdt1.toml", "dtlz2.toml"] {
        let forced = changed(file, &[("[nsga2]\n", "[nsga2]\nsplit = \"always\"\n")]);
        let logs: Vec<_> = [1, 2, 4]
            .iter()
            .map(|&t| {
                let d = tempdir();
                let digest = run_to(&forced, d.path(), 12, t).digest;
                (digest, log_without_seconds(d.path()))
            })
            .collect();
        assert_eq!(logs[0], logs[1], "{file}: 1 vs 2 threads");
        assert_eq!(logs[0], logs[2], "{file}: 1 vs 4 threads");
        let auto = changed(file, &[]);
        let d = tempdir();
        run_to(&auto, d.path(), 12, 2);
        assert_eq!(log_without_seconds(d.path()), logs[0].1, "{file}: auto");
    }
}

#[test]
fn resume_equals_uninterrupted_at_1_and_2_threads() {
    for file in ["zdt1.toml", "zdt3.toml", "dtlz2.toml"] {
        let exp = shipped(file);
        let whole = run_to(&exp, tempdir().path(), 40, 1);
        for threads in [1, 2] {
            let part = tempdir();
            assert_eq!(run_to(&exp, part.path(), 17, threads).generation, 17);
            let rest = resume_to(part.path(), 40, threads);
            assert_eq!(rest.resumed_from, Some(17));
            assert_eq!(rest.digest, whole.digest, "{file}: 17 + resume to 40");
            assert_eq!(
                logged_generations(part.path()),
                (0..=40).collect::<Vec<_>>()
            );
        }
    }
}

/// The run folder's `front.json` is the final population's first front, its hypervolume the
/// log's, and `front.png` is drawn; generation 0's front, made again for the picture, is the
/// one the log saw.
#[test]
fn the_run_folder_holds_the_final_front() {
    for file in ["zdt2.toml", "dtlz2.toml"] {
        let exp = shipped(file);
        let d = tempdir();
        run_to(&exp, d.path(), 30, 2);
        assert!(d.path().join("front.png").exists(), "{file}");
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.path().join("front.json")).unwrap())
                .unwrap();
        let log = log_without_seconds(d.path());
        let last = log.last().unwrap();
        let members = json["front"].as_array().unwrap();
        assert_eq!(members.len() as f64, last["front_size"].as_f64().unwrap());
        assert_eq!(json["hypervolume"], last["hypervolume"]);
        assert_eq!(json["generation"], 30);
        let m = json["objectives"].as_array().unwrap().len();
        let points: Vec<f64> = members
            .iter()
            .flat_map(|x| {
                x["objectives"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
            })
            .collect();
        let costs = vec![true; m];
        // Mutually non-dominated, and of the hypervolume the log says (to the last bits, which
        // serde_json's reading of decimals may miss).
        assert_eq!(pareto::non_dominated_sort(&points, m, &costs).len(), 1);
        let reference: Vec<f64> = json["reference"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let hv = pareto::hypervolume(&points, m, &reference, &costs);
        let logged = last["hypervolume"].as_f64().unwrap();
        assert!((hv - logged).abs() < 1e-12, "{file}: {hv} vs {logged}");
        assert!(json["true_hypervolume"].as_f64().unwrap() > last["hypervolume"].as_f64().unwrap());
    }
    // Generation 0 made again from the seed is the logged one.
    let exp = shipped("zdt1.toml");
    let d = tempdir();
    run_to(&exp, d.path(), 3, 1);
    let c = config::<Zdt1Nsga2>(&exp);
    let evolver = Zdt1Nsga2::build(&c).unwrap();
    let (start, report) = evolver.init(&mut animat::rng::master(exp.seed)).unwrap();
    assert_eq!(
        report.stats.best,
        log_without_seconds(d.path())[0]["hypervolume"]
            .as_f64()
            .unwrap()
    );
    assert_eq!(evolver.hypervolume(&start), report.stats.best);
}

/// The shipped ZDT1 run (N = 100, 200 generations) reaches pymoo's hypervolume: the median over
/// five seeds of the final front's hypervolume against (1.1, 1.1) is at least 0.8675 (the true
/// front's is 0.87667; pymoo 0.6.2's median over ten seeds is 0.8680).
#[test]
fn zdt1_reaches_the_hypervolume_of_pymoo() {
    let exp = shipped("zdt1.toml");
    let c = config::<Zdt1Nsga2>(&exp);
    let mut finals: Vec<f64> = (1..=5)
        .map(|seed| {
            let mut exec = Executor::new(Zdt1Nsga2::build(&c).unwrap()).terminate(Termination {
                generations: Some(200),
                target: None,
            });
            let state = exec.run(exec.init(seed, "").unwrap()).unwrap();
            exec.evolver().hypervolume(&state.evolver)
        })
        .collect();
    finals.sort_by(f64::total_cmp);
    assert!(finals[2] >= 0.8675, "median {} of {finals:?}", finals[2]);
    assert!(finals[0] > 0.86, "{finals:?}");
    assert!(finals[4] < 0.87667, "{finals:?}");
}

/// DTLZ2 with three objectives: after 100 generations the hypervolume is what pymoo 0.6.2's
/// NSGA-II reaches (0.697 to 0.705 over seeds 1 to 3, against (1.1, 1.1, 1.1)), below the true
/// front's 1.331 - pi/6 = 0.807: crowding distance spreads a front of three objectives poorly.
#[test]
fn dtlz2_approaches_its_true_front() {
    let exp = shipped("dtlz2.toml");
    let c = config::<Dtlz2Nsga2>(&exp);
    let mut exec = Executor::new(Dtlz2Nsga2::build(&c).unwrap()).terminate(Termination {
        generations: Some(100),
        target: None,
    });
    let state = exec.run(exec.init(1, "").unwrap()).unwrap();
    let hv = exec.evolver().hypervolume(&state.evolver);
    let exact = 1.331 - std::f64::consts::PI / 6.0;
    assert!(hv > 0.68 && hv < exact, "{hv} vs {exact}");
}

#[test]
fn bad_tables_are_refused_by_file_field_line_and_value() {
    for (file, from, to, field, value, line) in [
        (
            "zdt1.toml",
            "population = 100",
            "population = 1",
            "nsga2.population",
            "1",
            15,
        ),
        (
            "zdt1.toml",
            "reference = [1.1, 1.1]",
            "reference = [1.1, 1.1, 1.1]",
            "nsga2.reference",
            "[1.1, 1.1, 1.1]",
            20,
        ),
        (
            "zdt1.toml",
            "reference = [1.1, 1.1]",
            "reference = [1.1, -0.5]",
            "nsga2.reference",
            "objective 2 must be above 0",
            20,
        ),
        (
            "zdt1.toml",
            "variables = 30",
            "variables = 1",
            "problem.variables",
            "1",
            12,
        ),
        (
            "zdt1.toml",
            "crossover_rate = 0.9",
            "crossover_rate = 1.5",
            "nsga2.crossover_rate",
            "1.5",
            16,
        ),
        (
            "zdt1.toml",
            "{ eta = 15.0, gene_rate = 0.5 }",
            "{ eta = 0.0, gene_rate = 0.5 }",
            "nsga2.crossover.eta",
            "0",
            18,
        ),
        (
            "zdt1.toml",
            "{ eta = 20.0 }",
            "{ eta = 20.0, rate = 2.0 }",
            "nsga2.mutation.rate",
            "2",
            19,
        ),
        (
            "dtlz2.toml",
            "objectives = 3",
            "objectives = 5",
            "problem.objectives",
            "from 2 to 4",
            11,
        ),
        (
            "dtlz2.toml",
            "variables = 12",
            "variables = 2",
            "problem.variables",
            "from 3",
            12,
        ),
    ] {
        let (name, got) = load_changed(file, &[(from, to)]);
        let e = got.unwrap_err().to_string();
        assert!(e.contains(&name), "{field}: {e}");
        assert!(e.contains(field), "{field}: {e}");
        assert!(e.contains(value), "{field}: {e}");
        assert!(e.contains(&format!("line {line}")), "{field}: {e}");
    }
    // A field of another problem, or a misspelt one, is refused by name.
    let (_, got) = load_changed("zdt1.toml", &[("variables = 30", "objectives = 3")]);
    let e = got.unwrap_err().to_string();
    assert!(e.contains("objectives") && e.contains("line 12"), "{e}");
    let (_, got) = load_changed("zdt1.toml", &[("population = 100", "populaton = 100")]);
    let e = got.unwrap_err().to_string();
    assert!(e.contains("populaton"), "{e}");
    // A budget too small for the sort of 2N points is refused before anything runs.
    let exp = changed(
        "zdt1.toml",
        &[("[problem]", "[budget]\nwork = 1e4\n\n[problem]")],
    );
    let e = run::start(&exp, tempdir().path(), &RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("[budget] work") && e.contains("nsga2.population 100"),
        "{e}"
    );
}
