//! Every count of a configuration or of the command line has an upper bound (in
//! `animat::limits`): a count above it, or below its least value, is refused naming the file, the
//! field, its line and the value (or the option and the value) before anything is allocated.

mod common;

use std::process::Command;

use common::*;

/// The error of `file` with `from` replaced by `to` (the first time it occurs).
fn load_error(file: &str, changes: &[(&str, &str)]) -> (String, String) {
    match load_changed(file, changes) {
        (_, Ok(_)) => panic!("{file}: {changes:?} accepted"),
        (name, Err(e)) => (name, e.to_string()),
    }
}

/// `file` with `from` replaced by `to` is refused naming the file, `field`, `value` and the
/// line `line` of `from`.
fn refused(file: &str, from: &str, to: &str, field: &str, value: &str) {
    let text = std::fs::read_to_string(root().join("experiments").join(file)).unwrap();
    let line = text[..text.find(from).unwrap()].lines().count()
        + usize::from(text[..text.find(from).unwrap()].ends_with('\n'));
    let (name, e) = load_error(file, &[(from, to)]);
    assert!(e.contains(&name), "{file}: names the experiment file: {e}");
    assert!(
        e.contains(&format!("`{field}`")),
        "{file}: names `{field}`: {e}"
    );
    assert!(e.contains(value), "{file}: names `{value}`: {e}");
    assert!(
        e.contains(&format!("(line {line})")),
        "{file}: names line {line}: {e}"
    );
}

const MAX: &str = "9223372036854775807";
const BIG: &str = "4294967297";

/// Each count field above its bound, at 2^63 - 1 and at 2^32 + 1.
#[test]
fn counts_of_the_systems_above_their_bounds_are_refused() {
    let cases: &[(&str, &str, &str, &str)] = &[
        ("hip-dfql.toml", "cycles = 40", "cycles = {}", "task.cycles"),
        (
            "hip-ga-dfql.toml",
            "cycles = 40",
            "cycles = {}",
            "task.cycles",
        ),
        (
            "hip-fql-expert.toml",
            "cycles = 40",
            "cycles = {}",
            "task.cycles",
        ),
        (
            "hip-ga-dfql.toml",
            "trials = 3",
            "trials = {}",
            "problem.trials",
        ),
        (
            "obstacle-evolved.toml",
            "trials = 5",
            "trials = {}",
            "problem.trials",
        ),
        (
            "obstacle-evolved.toml",
            "fresh_lives = 10",
            "fresh_lives = {}",
            "problem.fresh_lives",
        ),
        (
            "hinton-nowlan.toml",
            "trials = 1000",
            "trials = {}",
            "problem.trials",
        ),
        (
            "walker-pgrl.toml",
            "policies = 16",
            "policies = {}",
            "pgrl.policies",
        ),
        (
            "walker-pgrl.toml",
            "strides = 1",
            "strides = {}",
            "walk.strides",
        ),
        (
            "walker-ga.toml",
            "strides = 1",
            "strides = {}",
            "walk.strides",
        ),
        (
            "walker-ga.toml",
            "population = 16",
            "population = {}",
            "ga.population",
        ),
        ("mackey-glass.toml", "mfs = 2", "mfs = {}", "tsk.mfs"),
        ("mackey-glass.toml", "lag = 0", "lag = {}", "data.lag"),
        (
            "rastrigin-islands.toml",
            "count = 4",
            "count = {}",
            "islands.count",
        ),
        (
            "rastrigin-islands.toml",
            "every = 10",
            "every = {}",
            "islands.every",
        ),
        (
            "rastrigin-islands.toml",
            "migrants = 2",
            "migrants = {}",
            "islands.migrants",
        ),
        ("onemax.toml", "keep = 3", "keep = {}", "checkpoint.keep"),
        (
            "walker-ga.toml",
            "every_generations = 10",
            "every_generations = {}",
            "checkpoint.every_generations",
        ),
        (
            "onemax.toml",
            "generations = 200",
            "generations = {}",
            "generations",
        ),
        (
            "maze-pittsburgh.toml",
            "max_rules = 40",
            "max_rules = {}",
            "maze.max_rules",
        ),
        (
            "maze-michigan-corporations.toml",
            "max_size = 4",
            "max_size = {}",
            "michigan.corporations.max_size",
        ),
        (
            "maze-michigan-accuracy.toml",
            "theta = 5",
            "theta = {}",
            "michigan.accuracy.theta",
        ),
    ];
    for &(file, from, to, field) in cases {
        for v in [MAX, BIG] {
            // The walker's gait cycles and the islands' generations between rounds take 2^32 + 1.
            let v = if v == BIG && (field == "islands.every" || field.contains("generations")) {
                "1000000000000"
            } else {
                v
            };
            refused(file, from, &to.replace("{}", v), field, v);
        }
    }
    refused(
        "walker-pgrl.toml",
        "gait_cycles = 80",
        &format!("gait_cycles = {MAX}"),
        "walk.gait_cycles",
        MAX,
    );
}

#[test]
fn counts_below_their_least_value_are_refused() {
    refused(
        "hip-dfql.toml",
        "cycles = 40",
        "cycles = 0",
        "task.cycles",
        "0",
    );
    refused(
        "hip-ga-dfql.toml",
        "trials = 3",
        "trials = 0",
        "problem.trials",
        "0",
    );
    refused(
        "walker-ga.toml",
        "strides = 1",
        "strides = 0",
        "walk.strides",
        "0",
    );
    refused("mackey-glass.toml", "mfs = 2", "mfs = 1", "tsk.mfs", "1");
    refused(
        "onemax.toml",
        "keep = 3",
        "keep = 0",
        "checkpoint.keep",
        "0",
    );
}

#[test]
fn every_bound_is_named_and_the_message_tells_it() {
    use animat::limits;
    assert_eq!(
        limits::count(0, 1, limits::SEEDS),
        Err("from 1 to 100000".into())
    );
    assert_eq!(limits::count(7, 0, 5), Err("at most 5".into()));
    assert_eq!(limits::count(5, 0, 5), Ok(()));
    let e = limits::option("seeds", 0, 1, limits::SEEDS)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--seeds") && e.contains("= 0"), "{e}");
}

fn animat(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_animat"))
        .args(args)
        .output()
        .expect("animat runs");
    assert!(!o.status.success(), "animat {args:?} succeeded");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `animat args` fails naming `option` and `value`, and wrote no folder.
fn option_refused(args: &[&str], option: &str, value: &str) {
    let e = animat(args);
    // The library's refusal quotes the option `so`; the command line's parser, 'so <VALUE>'.
    assert!(
        e.contains(&format!("`{option}`")) || e.contains(&format!("'{option} <")),
        "{args:?}: names {option}: {e}"
    );
    assert!(
        e.to_lowercase().contains(&value.to_lowercase()),
        "{args:?}: names {value}: {e}"
    );
}

fn exp(name: &str) -> String {
    root().join("experiments").join(name).display().to_string()
}

#[test]
fn count_options_out_of_their_bounds_are_refused() {
    let t = tempdir();
    let out = t.path().join("out");
    let out = out.to_str().unwrap();
    let onemax = exp("onemax.toml");
    for v in ["0", BIG, MAX] {
        option_refused(
            &["seeds", &onemax, "--seeds", v, "--out", out],
            "--seeds",
            v,
        );
        option_refused(
            &[
                "compare", &onemax, "--metric", "best", "--seeds", v, "--out", out,
            ],
            "--seeds",
            v,
        );
    }
    for v in ["nan", "inf"] {
        option_refused(
            &[
                "seeds",
                &onemax,
                "--seeds",
                "2",
                "--threshold",
                v,
                "--out",
                out,
            ],
            "--threshold",
            v,
        );
    }
    for cmd in ["run", "seeds"] {
        option_refused(
            &[cmd, &onemax, "--generations", MAX, "--out", out],
            "--generations",
            MAX,
        );
    }
    option_refused(&["bench", "--runs", "0"], "--runs", "0");
    option_refused(&["bench", "--runs", BIG], "--runs", BIG);
    assert!(!t.path().join("out").exists(), "nothing written");
}

#[test]
fn identify_count_options_out_of_their_bounds_are_refused() {
    let t = tempdir();
    let out = t.path().join("out");
    let data = root().join("tests/data/tsk/mg_train.csv");
    let base = [
        "identify",
        data.to_str().unwrap(),
        "--inputs",
        "1,2,3,4",
        "--outputs",
        "5",
        "--out",
        out.to_str().unwrap(),
    ];
    let with = |extra: &[&str]| -> Vec<String> {
        base.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    for (option, v) in [
        ("--epochs", MAX),
        ("--epochs", "0"),
        ("--lag", MAX),
        ("--grid", BIG),
        ("--grid", "1"),
    ] {
        let args = with(&[option, v]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        option_refused(&args, option, v);
    }
    assert!(!out.exists(), "nothing written");
}
