//! The files a user names are read safely and their refusals are placed: only regular files of
//! bounded size are read; robot, walker, terrain and prior files are refused naming their own
//! file, field, line and value (never another file's); every number of an experiment is finite;
//! time steps are bounded below; a score that is not a number stops the run.

mod common;

use std::path::Path;

use animat::evolve::{Evolver, Report};
use animat::executor::Executor;
use animat::rng::MasterRng;
use animat_genomes::{Objective, Stats};
use common::*;

/// The error of the shipped experiment `file` with each change made, as text, and the name of
/// the changed file.
fn refused(file: &str, changes: &[(&str, &str)]) -> (String, String) {
    match load_changed(file, changes) {
        (_, Ok(_)) => panic!("{file}: {changes:?} accepted"),
        (name, Err(e)) => (name, e.to_string()),
    }
}

/// The 1-based line of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    1 + text[..text.find(needle).expect("in the text")]
        .matches('\n')
        .count()
}

#[test]
fn devices_folders_and_huge_files_are_not_read() {
    let t = tempdir();
    let robot = "file = \"../arenas/robots/humanoid.toml\"";
    let (_, e) = refused("hip-dfql.toml", &[(robot, "file = \"/dev/zero\"")]);
    assert!(
        e.contains("/dev/zero") && e.contains("not a regular file"),
        "{e}"
    );
    let (_, e) = refused("hip-dfql.toml", &[(robot, "file = \"../arenas/robots\"")]);
    assert!(e.contains("a folder, not a regular file"), "{e}");
    // An experiment file of more than the limit (sparse: it takes no disk).
    let big = t.path().join("big.toml");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(animat::limits::FILE_BYTES + 1)
        .unwrap();
    let e = animat::driver::Experiment::load(&big)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("big.toml") && e.contains("over the limit of 268435456 bytes"),
        "{e}"
    );
    // Data sets and input tables alike.
    let cols = |s: &str| vec![s.to_string()];
    let e = animat::tsk::data::Dataset::load(Path::new("/dev/zero"), &cols("x"), &cols("y"), 1)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("/dev/zero") && e.contains("not a regular file"),
        "{e}"
    );
    let sys =
        animat::fuzzy::FuzzySystem::load(&root().join("experiments/fuzzy/obstacle_prior.fll"))
            .unwrap();
    let e = animat::fuzzy::read_inputs_csv(t.path(), &sys)
        .unwrap_err()
        .to_string();
    assert!(e.contains("a folder, not a regular file"), "{e}");
}

#[test]
fn a_robot_file_is_refused_on_its_own_line_and_a_gait_on_the_experiments() {
    let t = tempdir();
    let shipped = std::fs::read_to_string(root().join("arenas/robots/humanoid.toml")).unwrap();
    let robot = t.path().join("robot.toml");
    std::fs::write(&robot, shipped.replacen("mass = 3.0", "mass = 1e308", 1)).unwrap();
    let (_, e) = refused(
        "hip-dfql.toml",
        &[(
            "file = \"../arenas/robots/humanoid.toml\"",
            &format!("file = \"{}\"", robot.display()),
        )],
    );
    let line = line_of(&shipped, "mass = 3.0");
    assert!(
        e.contains("robot.toml")
            && e.contains(&format!("`thigh.mass` (line {line}) = 1e308"))
            && e.contains("(0, 1000] kg"),
        "{e}"
    );
    // A gait sample too short for any simulation is the experiment's, not the robot's.
    let (name, e) = refused(
        "hip-dfql.toml",
        &[("[robot]", "[task.gait]\nsample = 1e-300\n\n[robot]")],
    );
    assert!(
        e.contains(&name)
            && e.contains("`task.gait.sample` (line")
            && e.contains("1e-300")
            && e.contains("at least 0.0001 s")
            && !e.contains("humanoid.toml"),
        "{e}"
    );
}

#[test]
fn a_walker_file_names_its_own_field_and_line() {
    let t = tempdir();
    let walker = t.path().join("walker.toml");
    std::fs::write(&walker, "height = 0.9\n\ndt = 1e-300\n").unwrap();
    let (_, e) = refused(
        "walker-pgrl.toml",
        &[(
            "file = \"../arenas/robots/walker.toml\"",
            &format!("file = \"{}\"", walker.display()),
        )],
    );
    assert!(
        e.contains("walker.toml: field `dt` (line 3) = 1e-300") && e.contains("at least 0.0001 s"),
        "{e}"
    );
}

#[test]
fn a_terrain_of_too_many_footsteps_is_refused() {
    let t = tempdir();
    let terrain = t.path().join("terrain.toml");
    let heights = vec!["0.0"; animat::limits::TERRAIN_STEPS + 1].join(", ");
    std::fs::write(&terrain, format!("# flat\nheights = [{heights}]\n")).unwrap();
    let (_, e) = refused(
        "hip-dfql-steps.toml",
        &[(
            "file = \"../arenas/terrains/steps.toml\"",
            &format!("file = \"{}\"", terrain.display()),
        )],
    );
    assert!(
        e.contains("terrain.toml: field `heights` (line 2) = 1001")
            && e.contains("at most 1000 footsteps"),
        "{e}"
    );
}

#[test]
fn a_prior_with_an_infinite_parameter_is_refused_naming_the_term() {
    let t = tempdir();
    let shipped =
        std::fs::read_to_string(root().join("experiments/fuzzy/obstacle_prior.fll")).unwrap();
    let prior = t.path().join("prior.fll");
    let bad = shipped.replacen(
        "term: medium Triangle 0 127.5 255",
        "term: medium Triangle 0 127.5 inf",
        1,
    );
    assert_ne!(bad, shipped);
    std::fs::write(&prior, &bad).unwrap();
    let (_, e) = refused(
        "obstacle-fql-prior.toml",
        &[(
            "file = \"fuzzy/obstacle_prior.fll\"",
            &format!("file = \"{}\"", prior.display()),
        )],
    );
    let line = line_of(&bad, "term: medium");
    assert!(
        e.contains("prior.fll")
            && e.contains(&format!(".medium` (line {line}) has a parameter inf")),
        "{e}"
    );
}

#[test]
fn every_number_of_an_experiment_is_finite() {
    for (file, from, to, field) in [
        (
            "onemax.toml",
            "crossover_rate = 0.9",
            "crossover_rate = inf",
            "ga.crossover_rate",
        ),
        (
            "rastrigin.toml",
            "sigma = 0.1",
            "sigma = nan",
            "ga.mutation.sigma",
        ),
        (
            "hip-dfql.toml",
            "p_max = 0.3",
            "p_max = -inf",
            "inputs.p_max",
        ),
    ] {
        let (name, e) = refused(file, &[(from, to)]);
        let text = std::fs::read_to_string(root().join("experiments").join(file)).unwrap();
        let line = line_of(&text, from);
        assert!(
            e.contains(&name)
                && e.contains(&format!("`{field}` (line {line})"))
                && e.contains("must be a finite number"),
            "{file}: {e}"
        );
    }
}

/// An evolver whose third generation scores infinity.
#[derive(Debug)]
struct Overflows;

impl Evolver for Overflows {
    type State = u64;
    type Best = u64;

    fn objective(&self) -> Objective {
        Objective::Maximize
    }

    fn init(&self, _: &mut MasterRng) -> animat::Result<(u64, Report<u64>)> {
        Ok((0, report(1.0)))
    }

    fn step(&self, s: &mut u64, generation: u64, _: &mut MasterRng) -> animat::Result<Report<u64>> {
        *s += 1;
        Ok(report(if generation == 3 { f64::INFINITY } else { 1.0 }))
    }
}

fn report(score: f64) -> Report<u64> {
    Report {
        stats: Stats {
            best: score,
            mean: score,
            worst: score,
            std: 0.0,
        },
        evaluations: 1,
        champion: Some((score, 0)),
        extra: Vec::new(),
    }
}

#[test]
fn a_score_that_is_not_a_number_stops_the_run_naming_the_generation() {
    let t = tempdir();
    let log = t.path().join("log.jsonl");
    let mut exec = Executor::new(Overflows)
        .terminate(animat::executor::Termination {
            generations: Some(10),
            target: None,
        })
        .observe(animat::observe::JsonlLog::new(log.clone()));
    let e = exec.run(exec.init(1, "").unwrap()).unwrap_err().to_string();
    assert!(
        e.contains("generation 3") && e.contains("best score is inf"),
        "{e}"
    );
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(!text.contains("null") && !text.contains("inf"), "{text}");
    assert_eq!(text.lines().count(), 3, "generations 0 to 2 logged: {text}");
}

/// Every real option of the command line is read by one parser that refuses what is not finite
/// (checked on the source, so that a new option cannot miss it), and it does refuse.
#[test]
fn every_real_option_is_finite() {
    let main = std::fs::read_to_string(root().join("src/main.rs")).unwrap();
    let lines: Vec<&str> = main.lines().collect();
    let mut reals = 0;
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim();
        if t.starts_with("//") || !(t.ends_with(": f64,") || t.ends_with(": Option<f64>,")) {
            continue;
        }
        let arg = lines[..i]
            .iter()
            .rev()
            .find(|l| l.trim().starts_with("#[arg("))
            .unwrap();
        assert!(
            arg.contains("value_parser = finite"),
            "src/main.rs:{}: `{t}` is not read with `finite`",
            i + 1
        );
        reals += 1;
    }
    assert!(reals >= 8, "{reals} real options found");
    for args in [
        &["seeds", "experiments/onemax.toml", "--threshold", "nan"][..],
        &["run", "experiments/onemax.toml", "--stop-grace", "inf"],
        &["identify", "x.csv", "--radius", "1e400"],
        &["identify", "x.csv", "--budget-work", "nan"],
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_animat"))
            .args(args)
            .current_dir(root())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("is not a finite number"), "{args:?}: {err}");
    }
}

/// An experiment whose generation would take more than its `[budget]` is refused before
/// anything runs, saying the estimate and the fields it is made of; the default budget is
/// generous, and raising it admits the run.
#[test]
fn the_work_budget_refuses_a_generation_too_long_and_names_its_fields() {
    let (name, e) = refused(
        "hip-ga-dfql.toml",
        &[
            ("trials = 3", "trials = 100000"),
            ("[ga]", "[budget]\nwork = 1e9\n\n[ga]"),
        ],
    );
    assert!(
        e.contains(&name)
            && e.contains("raise `[budget] work`")
            && e.contains("ga.population 8 x problem.trials 100000 x task.cycles 40")
            && e.contains("over the budget of 1.000e9 steps"),
        "{e}"
    );
    // The same with the default budget is admitted.
    let (_, ok) = load_changed("hip-ga-dfql.toml", &[("trials = 3", "trials = 100000")]);
    ok.expect("the default budget admits hours of work");
    let (_, e) = refused("onemax.toml", &[("[ga]", "[budget]\nwork = -1\n\n[ga]")]);
    assert!(
        e.contains("`budget.work`") && e.contains("a positive number"),
        "{e}"
    );
}

/// `identify --budget-work` and `--budget-memory` are the budget of one epoch: an identification
/// over it is refused before anything is written, naming the estimate and the option to raise;
/// a budget that is not a positive number is refused naming the option; one that admits it runs.
#[test]
fn identify_takes_a_budget_of_its_own() {
    let t = tempdir();
    let data = root().join("tests/data/tsk/mg_train.csv");
    let out = t.path().join("out");
    let identify = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_animat"))
            .args(["identify", data.to_str().unwrap(), "--inputs", "1,2,3,4"])
            .args(["--outputs", "5", "--grid", "2", "--epochs", "1"])
            .args(["--out", out.to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap()
    };
    // 16 rules, 80 unknowns: 580 rows x 80 x 80 = 3.712e6 steps.
    let o = identify(&["--budget-work", "1e6"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("estimated at 3.712e6 steps")
            && err.contains("rules (tsk.mfs ^ inputs) 16")
            && err.contains("over the budget of 1.000e6 steps")
            && err.contains("raise `--budget-work`"),
        "{err}"
    );
    let o = identify(&["--budget-memory", "1000"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("raise `--budget-memory`"),
        "{err}"
    );
    for v in ["0", "-1"] {
        let o = identify(&[&format!("--budget-work={v}")]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success()
                && err.contains(&format!("`--budget-work` = {v}: a positive number")),
            "{err}"
        );
    }
    assert!(!out.exists(), "nothing written");
    let o = identify(&["--budget-work", "4e6"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("model.fis").is_file());
}

/// `identify --grid 3` on eight inputs (6 561 rules, 59 049 unknowns) would need some 56 GB
/// for its least squares: refused by the memory budget before any work, naming the rules.
#[test]
fn identification_too_large_for_memory_is_refused_before_it_starts() {
    let t = tempdir();
    let csv = t.path().join("wide.csv");
    let mut text = String::from("a,b,c,d,e,f,g,h,y\n");
    for r in 0..50 {
        let row: Vec<String> = (0..9)
            .map(|k| format!("{}", (r * 7 + k * 3) % 11))
            .collect();
        text.push_str(&row.join(","));
        text.push('\n');
    }
    std::fs::write(&csv, text).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_animat"))
        .args([
            "identify",
            csv.to_str().unwrap(),
            "--inputs",
            "a,b,c,d,e,f,g,h",
            "--outputs",
            "y",
            "--grid",
            "3",
            "--out",
            t.path().join("out").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("over the budget") && err.contains("rules (tsk.mfs ^ inputs) 6561"),
        "{err}"
    );
    assert!(!t.path().join("out").exists(), "nothing was written");
}
