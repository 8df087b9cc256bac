//! The walker-pgrl system (issue 10): resume equals an uninterrupted run, `theta_cost` is logged,
//! PGRL lowers it, and bad values are refused naming the field.

mod common;

use animat::experiment::Experiment;
use common::*;

fn load() -> Experiment {
    Experiment::load(&root().join("experiments").join("walker-pgrl.toml")).unwrap()
}

#[test]
fn walker_pgrl_resumes_exactly_and_logs_theta_cost() {
    let mut exp = load();
    exp.checkpoint.every_generations = 1;
    let whole = tempdir();
    let reference = run_to(&exp, whole.path(), 6, 2);
    let part = tempdir();
    run_to(&exp, part.path(), 3, 1);
    let rest = resume_to(part.path(), 6, 2);
    assert_eq!(rest.digest, reference.digest);
    assert_eq!(logged_generations(part.path()), (0..=6).collect::<Vec<_>>());
    let log = animat::plot::read_log(part.path()).unwrap();
    for line in &log[1..] {
        let t = line["theta_cost"].as_f64().unwrap();
        let m = line["policies_mean"].as_f64().unwrap();
        assert!(t > 0.0 && t.is_finite() && m > 0.0, "{line:?}");
    }
}

#[test]
fn pgrl_lowers_the_walkers_zmp_error() {
    let exp = load();
    let dir = tempdir();
    run_to(&exp, dir.path(), 30, 2);
    let log = animat::plot::read_log(dir.path()).unwrap();
    let cost = |range: std::ops::Range<usize>| {
        let n = range.len() as f64;
        range
            .map(|g| log[g]["theta_cost"].as_f64().unwrap())
            .sum::<f64>()
            / n
    };
    let (first, last) = (cost(0..3), cost(log.len() - 5..log.len()));
    assert!(last < 0.9 * first, "theta_cost first {first}, last {last}");
}

#[test]
fn bad_walker_values_are_refused_naming_the_field() {
    let text = std::fs::read_to_string(root().join("experiments").join("walker-pgrl.toml"))
        .unwrap()
        .replace("step_length = 0.09", "step_length = -0.09")
        .replace("../arenas/robots/walker.toml", "/nonexistent/walker.toml");
    let e = Experiment::parse(&text, "w.toml").unwrap_err().to_string();
    assert!(
        e.contains("w.toml") && e.contains("walk.step_length") && e.contains("-0.09"),
        "{e}"
    );
    let text = text.replace("step_length = -0.09", "step_length = 0.09");
    let e = Experiment::parse_in(&text, "w.toml", Some(&root().join("experiments")))
        .unwrap_err()
        .to_string();
    assert!(e.contains("robot.file") && e.contains("nonexistent"), "{e}");
}
