//! DFQL from a prior rule base (the DFQL paper's section on prior knowledge; the shipped one is the oracle prior baseline): the rules DFQL starts with are the
//! ones in the shipped files, the first cycle of a trial acts as those rules say, learning goes
//! on from them, and a prior that does not fit is refused naming its file.

mod common;

use animat::driver::experiment::Experiment;
use animat::learn::{DfqlState, Learner};
use animat::system::hip::HipDfql;
use common::*;

/// One rule of a prior file read here by hand: per input `(mean, sigma)` of its Gaussian term,
/// and the peak of its output term.
#[derive(Debug)]
struct FileRule {
    premise: Vec<(f64, f64)>,
    peak: f64,
}

/// An input of a prior file: its name and its terms `(name, mean, sigma)`.
type FileInput = (String, Vec<(String, f64, f64)>);

/// Reads the Gaussian input terms, the triangle output terms and the rules of a prior FLL file
/// (the subset of FLL the shipped priors use), independently of the library's reader.
fn read_prior(path: &std::path::Path) -> (Vec<String>, Vec<FileRule>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut inputs: Vec<FileInput> = Vec::new();
    let mut outputs: Vec<(String, f64)> = Vec::new();
    let mut in_output = false;
    let mut rules = Vec::new();
    for line in text.lines().map(str::trim) {
        if let Some(name) = line.strip_prefix("InputVariable:") {
            inputs.push((name.trim().to_string(), Vec::new()));
            in_output = false;
        } else if line.starts_with("OutputVariable:") {
            in_output = true;
        } else if let Some(t) = line.strip_prefix("term:") {
            let w: Vec<&str> = t.split_whitespace().collect();
            if in_output {
                assert_eq!(w[1], "Triangle", "{line}");
                outputs.push((w[0].to_string(), w[3].parse().unwrap()));
            } else {
                assert_eq!(w[1], "Gaussian", "{line}");
                let (m, s) = (w[2].parse().unwrap(), w[3].parse().unwrap());
                inputs.last_mut().unwrap().1.push((w[0].to_string(), m, s));
            }
        } else if let Some(r) = line.strip_prefix("rule:") {
            // "if A is a and B is b then y is c"
            let w: Vec<&str> = r.split_whitespace().collect();
            let then = w.iter().position(|&x| x == "then").unwrap();
            let premise = w[1..then]
                .split(|&x| x == "and")
                .zip(&inputs)
                .map(|(clause, (name, terms))| {
                    assert_eq!(clause[0], name, "{line}");
                    let t = terms.iter().find(|t| t.0 == clause[2]).unwrap();
                    (t.1, t.2)
                })
                .collect();
            let out = w.last().unwrap();
            let peak = outputs.iter().find(|o| o.0 == *out).unwrap().1;
            rules.push(FileRule { premise, peak });
        }
    }
    (inputs.into_iter().map(|i| i.0).collect(), rules)
}

fn prior_experiment() -> Experiment {
    Experiment::load(&root().join("experiments/hip-dfql-oracle.toml")).unwrap()
}

/// The greedy global action of the file's rules at `x` (DFQL's actions are the output's peaks
/// here: -1, -0.5, 0, 0.5, 1) and the largest raw firing strength.
fn file_action(rules: &[FileRule], x: [f64; 2]) -> (f64, f64) {
    let f: Vec<f64> = rules
        .iter()
        .map(|r| {
            r.premise
                .iter()
                .zip(x)
                .map(|(&(m, s), x)| (-(x - m) * (x - m) / (2.0 * s * s)).exp())
                .product()
        })
        .collect();
    let total: f64 = f.iter().sum();
    let a = f.iter().zip(rules).map(|(f, r)| f * r.peak).sum::<f64>() / total;
    (a, f.iter().copied().fold(0.0, f64::max))
}

#[test]
fn dfql_starts_from_the_rules_in_the_prior_files_and_learns_on_from_them() {
    let exp = prior_experiment();
    let run = exp.build::<HipDfql>().unwrap();
    let dir = root().join("experiments/fuzzy");
    let files = [
        read_prior(&dir.join("hip_prior_ed.fll")),
        read_prior(&dir.join("hip_prior_sd.fll")),
    ];
    assert_eq!(files[0].0, ["xed", "p"]);
    assert_eq!(files[1].0, ["xsd", "p"]);
    let start: Vec<DfqlState> = run
        .coarse()
        .learner()
        .init(&mut animat::rng::master(1))
        .unwrap();
    let na = 5;
    for (s, (_, rules)) in start.iter().zip(&files) {
        assert_eq!(s.rules.len(), rules.len());
        for (j, r) in rules.iter().enumerate() {
            for (k, &(m, sigma)) in r.premise.iter().enumerate() {
                let mf = s.rules[j][k];
                assert_eq!(s.centres[k][mf], m, "rule {j} input {k}");
                // DFQL's exp(-((x-c)/w)^2) is the file's exp(-(x-c)^2 / (2 sigma^2)).
                assert!((s.widths[k][mf] - sigma * 2f64.sqrt()).abs() < 1e-15);
            }
            // The file's consequent is the rule's best action, q = k_q = 1; the others below.
            let q = &s.q[j * na..(j + 1) * na];
            let best = ((r.peak + 1.0) / 0.5).round() as usize;
            assert_eq!(q[best], 1.0, "rule {j}: {q:?}");
            assert!(
                q.iter()
                    .enumerate()
                    .all(|(a, &v)| a == best || (0.0..=0.5).contains(&v))
            );
        }
    }
    // The first cycle of a trial moves the parameters as the file's rules say: at (0.10, 0.10)
    // with the starting P the rules cover the input (no new rule) and the action is theirs.
    let mut state = start.clone();
    let (ep, _) = run.coarse().trial(&mut state, 1, 11).unwrap();
    let env = run.coarse().environment();
    let p0 = animat_arenas::humanoid::evaluate_cycle(env.robot(), &env.config().gait, 0.10, 0.10)
        .unwrap()
        .p;
    let d = env.config().coarse_step;
    for (k, (name, rules)) in [("xed", &files[0].1), ("xsd", &files[1].1)]
        .into_iter()
        .enumerate()
    {
        let (a, top) = file_action(rules, [0.10, p0]);
        assert!(top >= 0.5, "{name}: the prior covers the start ({top})");
        let moved = ep.trace(name).unwrap()[0] - 0.10;
        assert!(
            (moved - a * d).abs() < 1e-12,
            "{name}: moved {moved}, rules say {}",
            a * d
        );
        // Learning goes on from the prior: its rules are kept first, their q-values learnt.
        let s = &state[k];
        assert!(s.rules.len() >= rules.len());
        assert_eq!(s.rules[..rules.len()], start[k].rules[..]);
        assert_ne!(s.q[..rules.len() * na], start[k].q[..]);
    }
    // The two starts differ from DFQL without a prior, which starts with no rules.
    let plain = shipped("hip-dfql.toml").build::<HipDfql>().unwrap();
    let none = plain
        .coarse()
        .learner()
        .init(&mut animat::rng::master(1))
        .unwrap();
    assert!(none.iter().all(|s| s.rules.is_empty()));
}

#[test]
fn a_prior_that_does_not_fit_is_refused_naming_its_file() {
    let d = tempdir();
    let good = std::fs::read_to_string(root().join("experiments/fuzzy/hip_prior_ed.fll")).unwrap();
    let exp = std::fs::read_to_string(root().join("experiments/hip-dfql-oracle.toml")).unwrap();
    let bad = d.path().join("bad-prior.fll");
    let refused = |text: String| {
        Experiment::parse_in(&text, "hip.toml", Some(&root().join("experiments")))
            .unwrap_err()
            .to_string()
    };
    // A term DFQL cannot make a unit of, and what DFQL would read otherwise: a minimum AND, a
    // weighted rule.
    for (from, to, says) in [
        (
            "term: good Gaussian 0.09 0.03",
            "term: good Triangle 0.06 0.09 0.12",
            "`good`",
        ),
        (
            "conjunction: AlgebraicProduct",
            "conjunction: Minimum",
            "AlgebraicProduct",
        ),
        (
            "then adjust is hold\n",
            "then adjust is hold with 0.5\n",
            "weight",
        ),
    ] {
        assert!(good.contains(from), "{from}");
        std::fs::write(&bad, good.replacen(from, to, 1)).unwrap();
        let e = refused(exp.replace("fuzzy/hip_prior_ed.fll", bad.to_str().unwrap()));
        assert!(e.contains("bad-prior.fll") && e.contains(says), "{e}");
    }
    let e = refused(exp.replace("fuzzy/hip_prior_sd.fll", "fuzzy/missing.fll"));
    assert!(e.contains("missing.fll"), "{e}");
}

#[test]
fn a_run_from_the_prior_resumes_exactly_and_a_prior_edit_is_refused() {
    let mut exp = prior_experiment();
    exp.checkpoint.every_generations = 1;
    let whole = tempdir();
    let reference = run_to(&exp, whole.path(), 4, 1);
    let part = tempdir();
    run_to(&exp, part.path(), 2, 1);
    let rest = resume_to(part.path(), 4, 1);
    assert_eq!(rest.digest, reference.digest);
    let log = animat::plot::read_log(part.path()).unwrap();
    assert!(log[0]["ed_rules"].as_f64().unwrap() >= 4.0, "{:?}", log[0]);

    // The prior files are part of the model: a run whose prior was edited does not resume.
    let d = tempdir();
    let prior = d.path().join("prior_ed.fll");
    std::fs::copy(root().join("experiments/fuzzy/hip_prior_ed.fll"), &prior).unwrap();
    let text = std::fs::read_to_string(root().join("experiments/hip-dfql-oracle.toml")).unwrap();
    let file = d.path().join("exp.toml");
    let robot = root().join("arenas/robots/humanoid.toml");
    let sd = root().join("experiments/fuzzy/hip_prior_sd.fll");
    std::fs::write(
        &file,
        text.replace("fuzzy/hip_prior_ed.fll", prior.to_str().unwrap())
            .replace("fuzzy/hip_prior_sd.fll", sd.to_str().unwrap())
            .replace("../arenas/robots/humanoid.toml", robot.to_str().unwrap()),
    )
    .unwrap();
    let mut exp = Experiment::load(&file).unwrap();
    exp.checkpoint.every_generations = 1;
    let run = d.path().join("run");
    run_to(&exp, &run, 1, 1);
    let edited = std::fs::read_to_string(&prior)
        .unwrap()
        .replace("good Gaussian 0.09", "good Gaussian 0.10");
    std::fs::write(&prior, edited).unwrap();
    let e = animat::driver::run::resume(
        &animat::driver::Registry::builtin(),
        &run,
        &animat::driver::run::RunOptions {
            generations: Some(2),
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("prior_ed.fll"), "{e}");
}
