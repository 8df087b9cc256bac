//! The humanoid hip systems: resume equals an uninterrupted run, the pictures, and bad
//! robot files refused with the file, the field and the value.

mod common;

use animat::driver::experiment::Experiment;
use common::*;

fn load(name: &str) -> Experiment {
    Experiment::load(&root().join("experiments").join(name)).unwrap()
}

/// A shipped hip experiment whose coarse stage ends by its budget after `coarse` trials.
fn with_coarse_budget(name: &str, coarse: u64) -> Experiment {
    use animat::system::hip::{HipDfql, HipFql};
    let mut exp = load(name);
    if let Some(c) = exp.config_mut::<HipDfql>() {
        c.task.coarse_trials = coarse;
        c.task.patience = 100;
    } else {
        let c = exp.config_mut::<HipFql>().unwrap();
        c.task.coarse_trials = coarse;
        c.task.patience = 100;
    }
    exp.checkpoint.every_generations = 1;
    exp
}

#[test]
fn hip_runs_resume_exactly_across_the_stage_switch_and_draw() {
    for name in [
        "hip-dfql.toml",
        "hip-dfql-oracle.toml",
        "hip-fql-expert.toml",
        "hip-fql-random.toml",
    ] {
        // Trials 1-4 are the coarse stage, 5-8 the fine one; resumes from before the switch,
        // from the switch's own checkpoint and from after it equal the uninterrupted run.
        let exp = with_coarse_budget(name, 4);
        let whole = tempdir();
        let reference = run_to(&exp, whole.path(), 8, 1);
        for stop_at in [3, 4, 5] {
            let part = tempdir();
            run_to(&exp, part.path(), stop_at, 1);
            let rest = resume_to(part.path(), 8, 1);
            assert_eq!(rest.digest, reference.digest, "{name} from {stop_at}");
            assert_eq!(logged_generations(part.path()), (1..=8).collect::<Vec<_>>());
        }
        let part = whole;
        let log = animat::plot::read_log(part.path()).unwrap();
        let stage: Vec<f64> = log.iter().map(|l| l["stage"].as_f64().unwrap()).collect();
        assert_eq!(stage, [1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0], "{name}");
        let within: Vec<f64> = log
            .iter()
            .map(|l| l["stage_trial"].as_f64().unwrap())
            .collect();
        assert_eq!(within, [1.0, 2.0, 3.0, 4.0, 1.0, 2.0, 3.0, 4.0], "{name}");
        assert_eq!(log[2]["converged"], 0.0, "{name}");
        assert_eq!(log[3]["converged"], 4.0, "{name}");
        assert_eq!(log[0]["cycles"], 40.0, "{name}");
        assert!(log[0]["p_last"].as_f64().unwrap() > 0.0);
        // Every cycle is in the log: the last is the trial's p_last, their mean its p_mean.
        for line in &log {
            let p: Vec<f64> = (1..=40)
                .map(|k| line[format!("p.{k}")].as_f64().unwrap())
                .collect();
            assert!(line.get("p.41").is_none());
            assert_eq!(p[39], line["p_last"].as_f64().unwrap(), "{name}");
            let mean = p.iter().sum::<f64>() / 40.0;
            assert!(
                (mean - line["p_mean"].as_f64().unwrap()).abs() < 1e-12,
                "{name}"
            );
            assert_eq!(line["margin.40"], line["margin_last"], "{name}");
        }
        let per_cycle = animat::plot::step_column(&log, "p");
        assert_eq!(per_cycle.len(), 8 * 40);
        assert_eq!(per_cycle[40], (41.0, log[1]["p.1"].as_f64().unwrap()));
        if name.starts_with("hip-dfql") {
            assert!(log[7]["ed_rules"].as_f64().unwrap() >= 1.0);
            assert_eq!(log[7]["ed_rules.40"], log[7]["ed_rules"]);
            assert!(part.path().join("rules.png").exists());
            for f in ["coarse-ed.fll", "coarse-sd.fll"] {
                assert!(part.path().join(f).exists(), "{name}: {f}");
            }
        } else {
            assert!(log[0].get("ed_rules_learnt.1").is_none(), "{name}");
            assert!(!part.path().join("coarse-ed.fll").exists(), "{name}");
        }
        for f in [
            "zmp-coarse.png",
            "zmp-fine.png",
            "cycles-coarse.png",
            "cycles-fine.png",
            "p-per-trial.png",
            "p-per-cycle.png",
            "hip-x.png",
            "hip-z.png",
        ] {
            assert!(part.path().join(f).exists(), "{name}: {f}");
        }
    }
}

#[test]
fn bad_robot_files_are_refused_with_the_field() {
    let d = tempdir();
    let robot = std::fs::read_to_string(root().join("arenas/robots/humanoid.toml")).unwrap();
    let exp = std::fs::read_to_string(root().join("experiments/hip-dfql.toml")).unwrap();
    for (from, to, field) in [
        ("mass = 2.0", "mass = 0.0", "shank.mass"),
        (
            "length = 0.40 # thigh",
            "length = 0.25 # thigh",
            "thigh.length",
        ),
        ("toe = 0.13", "toe = -0.1", "toe"),
    ] {
        let bad = d.path().join("bad-robot.toml");
        std::fs::write(&bad, robot.replace(from, to)).unwrap();
        let e = Experiment::parse_in(
            &exp.replace("../arenas/robots/humanoid.toml", bad.to_str().unwrap()),
            "hip.toml",
            Some(&root().join("experiments")),
        )
        .unwrap_err()
        .to_string();
        let value = to
            .split('=')
            .nth(1)
            .unwrap()
            .split('#')
            .next()
            .unwrap()
            .trim();
        let value = value.trim_end_matches(".0");
        assert!(
            e.contains("bad-robot.toml") && e.contains(field) && e.contains(value),
            "{e}"
        );
    }
    let e = Experiment::parse_in(
        &exp.replace("../arenas/robots/humanoid.toml", "missing.toml"),
        "hip.toml",
        Some(&root().join("experiments")),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("missing.toml"), "{e}");
    let e = Experiment::parse_in(
        &exp.replace("xed = 0.10", "xed = 0.5"),
        "hip.toml",
        Some(&root().join("experiments")),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("hip.toml") && e.contains("xed") && e.contains("0.5"),
        "{e}"
    );
}

#[test]
fn bad_terrain_files_are_refused_with_the_field() {
    let d = tempdir();
    let exp = std::fs::read_to_string(root().join("experiments/hip-dfql-steps.toml")).unwrap();
    let bad = d.path().join("bad-terrain.toml");
    std::fs::write(&bad, "heights = [0.0, 0.02, 0.3]\n").unwrap();
    let e = Experiment::parse_in(
        &exp.replace("../arenas/terrains/steps.toml", bad.to_str().unwrap()),
        "hip.toml",
        Some(&root().join("experiments")),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("bad-terrain.toml") && e.contains("heights[2]") && e.contains("0.3"),
        "{e}"
    );
    // The terrain changes the run.
    let (mut flat, mut steps) = (load("hip-dfql.toml"), load("hip-dfql-steps.toml"));
    flat.checkpoint.every_generations = 0;
    steps.checkpoint.every_generations = 0;
    let (a, b) = (tempdir(), tempdir());
    let ra = run_to(&flat, a.path(), 2, 1);
    let rb = run_to(&steps, b.path(), 2, 1);
    assert_ne!(ra.digest, rb.digest);
}
