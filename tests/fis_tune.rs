//! `fis-tune`: a controller with perturbed membership functions tuned back to its original's
//! outputs (measured on held-out rows), the tuned controller written in its own format, one
//! digest at any thread count with a forced split, resume equal to an uninterrupted run, the
//! NSGA-II front, and bad input refused naming the file, the field and the value.

mod common;

use animat::driver::experiment::Experiment;
use animat::evolve::batch::Split;
use animat::fuzzy::FuzzySystem;
use animat::system::fis_tune::{FisTune, FisTuneConfig};
use common::*;

/// The RMSE columns of a run's `fit.csv`: (data set, given, tuned).
fn fit(dir: &std::path::Path) -> Vec<(String, f64, f64)> {
    std::fs::read_to_string(dir.join("fit.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].to_string(),
                f[2].parse().unwrap(),
                f[3].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn perturbed_membership_functions_are_tuned_back_to_the_original_outputs() {
    let exp = shipped("fis-tune.toml");
    let d = tempdir();
    let s = run_to(&exp, d.path(), 300, 2);
    let rows = fit(d.path());
    let check = rows.iter().find(|r| r.0 == "check").expect("check row");
    // The perturbed controller is 0.15 from the original's outputs on the held-out rows (of an
    // output in [-1, 1]); tuned for 300 generations from seed 1, less than 0.02 (0.0098; the
    // documentation gives the spread over seeds at the shipped 1500 generations).
    assert!(check.1 > 0.1, "{rows:?}");
    assert!(check.2 < 0.02, "{rows:?}");
    assert!(s.best < 0.02 && s.best < rows[0].1 / 5.0, "{}", s.best);
    // The tuned controller is written as FLL, as the one given, and reads back with its
    // terms in order; its outputs give the RMSE the run found.
    let tuned = FuzzySystem::load(&d.path().join("tuned.fll")).unwrap();
    tuned.check().unwrap();
    for v in &tuned.inputs {
        for t in &v.terms {
            let p = t.mf.params();
            assert!(p.windows(2).all(|w| w[0] <= w[1]), "{}: {:?}", v.name, t.mf);
        }
    }
    let data = root().join("tests/data/fis-tune/obstacle_train.csv");
    let out = ok(&[
        "fis",
        "eval",
        d.path().join("tuned.fll").to_str().unwrap(),
        data.to_str().unwrap(),
    ]);
    let targets: Vec<f64> = std::fs::read_to_string(&data)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    let got: Vec<f64> = out.lines().skip(1).map(|l| l.parse().unwrap()).collect();
    let rmse = (got
        .iter()
        .zip(&targets)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        / got.len() as f64)
        .sqrt();
    assert!((rmse - rows[0].2).abs() < 1e-9, "{rmse} {}", rows[0].2);
    // The error picture and the check RMSE per generation in the log.
    assert!(d.path().join("error.png").is_file());
    let log = log_without_seconds(d.path());
    assert!(log.iter().all(|l| l["check_rmse"].as_f64().is_some()));
}

/// `exp` with its evolver table's split forced (every pool thread evaluates).
fn forced(exp: &Experiment) -> Experiment {
    let mut exp = exp.clone();
    let c: &mut FisTuneConfig = exp.config_mut::<FisTune>().unwrap();
    if let Some(t) = c.cmaes.as_mut() {
        t.split = Split::Always;
    }
    if let Some(t) = c.de.as_mut() {
        t.split = Split::Always;
    }
    if let Some(t) = c.ga.as_mut() {
        t.split = Split::Always;
    }
    if let Some(t) = c.nsga2.as_mut() {
        t.split = Split::Always;
    }
    exp
}

/// The shipped obstacle experiment with `[cmaes]` replaced by `table`.
fn with_table(table: &str) -> Experiment {
    let (_, r) = load_changed("fis-tune.toml", &[("[cmaes]\nsigma = 0.1", table)]);
    let mut e = r.unwrap();
    e.checkpoint.every_generations = 3;
    e
}

fn tables() -> Vec<(&'static str, Experiment)> {
    vec![
        ("cmaes", shipped("fis-tune.toml")),
        ("de", with_table("[de]\npopulation = 12")),
        ("ga", {
            let mut e = with_table(
                "[ga]\npopulation = 12\ncrossover = { type = \"sbx\", eta = 15 }\n\
                 mutation = { type = \"gaussian\", sigma = 0.05 }",
            );
            e.config_mut::<FisTune>().unwrap().tune.window = 0.2;
            e
        }),
        ("nsga2", {
            let mut e = shipped("fis-tune-nsga2.toml");
            e.config_mut::<FisTune>()
                .unwrap()
                .nsga2
                .as_mut()
                .unwrap()
                .population = 12;
            e
        }),
    ]
}

#[test]
fn forced_split_gives_one_digest_at_1_2_and_4_threads() {
    for (name, exp) in tables() {
        let auto = digest_in_pool(exp.build::<FisTune>().unwrap(), 4, 2, 1).0;
        for threads in [1, 2, 4] {
            let e = forced(&exp).build::<FisTune>().unwrap();
            assert_eq!(
                digest_in_pool(e, 4, threads, 1).0,
                auto,
                "{name}: forced split, {threads} threads"
            );
        }
    }
}

#[test]
fn resume_equals_uninterrupted() {
    for (name, exp) in tables() {
        let whole = run_to(&exp, tempdir().path(), 8, 1).digest;
        let part = tempdir();
        run_to(&exp, part.path(), 4, 2);
        let rest = resume_to(part.path(), 8, 2);
        assert_eq!(rest.resumed_from, Some(4), "{name}");
        assert_eq!(rest.digest, whole, "{name}");
        assert_eq!(logged_generations(part.path()), (0..=8).collect::<Vec<_>>());
    }
}

#[test]
fn nsga2_gives_a_front_of_rule_counts_with_its_files() {
    let mut exp = shipped("fis-tune-nsga2.toml");
    exp.config_mut::<FisTune>()
        .unwrap()
        .nsga2
        .as_mut()
        .unwrap()
        .population = 20;
    let d = tempdir();
    run_to(&exp, d.path(), 30, 2);
    let front: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("front.json")).unwrap())
            .unwrap();
    assert_eq!(front["objectives"], serde_json::json!(["rmse", "rules"]));
    let members = front["front"].as_array().unwrap();
    let points: Vec<(f64, f64)> = members
        .iter()
        .map(|m| (m["rmse"].as_f64().unwrap(), m["count"].as_f64().unwrap()))
        .collect();
    // Least RMSE first; along the front fewer rules never come with a smaller error, and each
    // member's count is the number of rules it lists.
    assert!(
        points
            .windows(2)
            .all(|w| w[0].0 <= w[1].0 && w[0].1 >= w[1].1),
        "{points:?}"
    );
    for m in members {
        assert_eq!(
            m["rules"].as_array().unwrap().len() as f64,
            m["count"].as_f64().unwrap()
        );
    }
    let counts: std::collections::BTreeSet<u64> = points.iter().map(|p| p.1 as u64).collect();
    assert!(counts.len() >= 3, "{counts:?}");
    assert!(d.path().join("front.png").is_file());
    // The tuned controller is the front's least-RMSE member with its masked rules left out.
    let tuned = FuzzySystem::load(&d.path().join("tuned.fll")).unwrap();
    assert_eq!(tuned.rules.len() as f64, points[0].1);
}

#[test]
fn consequents_of_a_tsk_controller_are_tuned_when_asked() {
    let (_, r) = load_changed(
        "fis-tune-mackey-glass.toml",
        &[("consequents = false", "consequents = true")],
    );
    let exp = r.unwrap();
    let with = exp.build::<FisTune>().unwrap();
    let without = shipped("fis-tune-mackey-glass.toml")
        .build::<FisTune>()
        .unwrap();
    // 4 inputs x 2 bells x 3 parameters; then 16 rules x 5 linear coefficients.
    assert_eq!(without.coder.len(), 24);
    assert_eq!(with.coder.len(), 24 + 80);
    let d = tempdir();
    run_to(&exp, d.path(), 3, 1);
    let tuned = FuzzySystem::load(&d.path().join("tuned.fis")).unwrap();
    let given = FuzzySystem::load(&root().join("experiments/fuzzy/mg_grid.fis")).unwrap();
    assert_ne!(tuned.outputs[0].var.terms, given.outputs[0].var.terms);
}

/// A refusal: the shipped file, the changes made to it, what the message must hold.
type Case = (
    &'static str,
    &'static [(&'static str, &'static str)],
    &'static [&'static str],
);

#[test]
fn bad_input_is_refused_naming_the_file_the_field_and_the_value() {
    let cases: &[Case] = &[
        (
            "fis-tune.toml",
            &[("[cmaes]", "[de]\n\n[cmaes]")],
            &["exactly one evolver table", "[de] (line", "[cmaes] (line"],
        ),
        (
            "fis-tune.toml",
            &[(
                "inputs = [\"left\", \"front\", \"right\"]",
                "inputs = [\"left\", \"front\"]",
            )],
            &[
                "data.inputs",
                "[\"left\", \"front\"]",
                "3 columns",
                "obstacle_perturbed.fll",
            ],
        ),
        (
            "fis-tune.toml",
            &[("\"fuzzy/obstacle_perturbed.fll\"", "\"fuzzy/missing.fll\"")],
            &["tune.controller", "missing.fll"],
        ),
        (
            "fis-tune.toml",
            &[("controller = ", "consequents = true\ncontroller = ")],
            &["tune.consequents", "true", "Mamdani"],
        ),
        (
            "fis-tune.toml",
            &[("controller = ", "window = 0\ncontroller = ")],
            &["tune.window", "= 0", "(0, 1]"],
        ),
        (
            "fis-tune.toml",
            &[(
                "controller = ",
                "objectives = [\"rmse\", \"rules\"]\ncontroller = ",
            )],
            &["tune.objectives", "[\"rmse\"] with [cmaes]"],
        ),
        (
            "fis-tune.toml",
            &[("sigma = 0.1", "sigma = 0.1\nmean = 0.5")],
            &["cmaes.mean", "controller's own parameters"],
        ),
        (
            "fis-tune-nsga2.toml",
            &[("[\"rmse\", \"rules\"]", "[\"rmse\", \"leaves\"]")],
            &["tune.objectives", "leaves"],
        ),
        (
            "fis-tune.toml",
            &[("outputs = [\"action\"]", "outputs = [\"nothing\"]")],
            &["[data]", "nothing"],
        ),
    ];
    for (file, changes, wanted) in cases {
        let (name, r) = load_changed(file, changes);
        let e = r.expect_err(&format!("{changes:?} refused")).to_string();
        assert!(e.contains(&name), "{e}");
        for w in *wanted {
            assert!(e.contains(w), "`{w}` not in: {e}");
        }
    }
    // A controller whose variable has no finite range.
    let t = tempdir();
    let text = std::fs::read_to_string(root().join("experiments/fuzzy/obstacle_perturbed.fll"))
        .unwrap()
        .replacen("range: 0 255", "range: 0 inf", 1);
    let bad = t.path().join("open.fll");
    std::fs::write(&bad, text).unwrap();
    let (_, r) = load_changed(
        "fis-tune.toml",
        &[(
            "\"fuzzy/obstacle_perturbed.fll\"",
            &format!("{:?}", bad.display().to_string()),
        )],
    );
    let e = r.unwrap_err().to_string();
    assert!(
        e.contains("open.fll") && e.contains("`left`") && e.contains("inf"),
        "{e}"
    );
}
