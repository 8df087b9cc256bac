//! Fixtures shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `tests/data/peers`: the baselines' reference data, copied into the repository (see
/// `tests/data/README.md` for where each file came from).
pub fn peer_data() -> PathBuf {
    root().join("tests/data/peers")
}

/// The first 10 000 rows of the baselines' fuzzy inputs (see `tests/data/README.md`).
pub fn peer_inputs_csv() -> PathBuf {
    peer_data().join("fuzzy_inputs_first10000.csv")
}

/// The baselines' fuzzy inputs: the first `n` rows (at most 10 000) of 5 numbers.
pub fn peer_inputs(n: usize) -> Vec<[f64; 5]> {
    assert!(
        n <= 10_000,
        "the repository holds the first 10 000 of the baselines' inputs, not {n}"
    );
    let text = std::fs::read_to_string(peer_inputs_csv()).expect("peer inputs");
    text.lines()
        .skip(1)
        .take(n)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("number")).collect();
            [v[0], v[1], v[2], v[3], v[4]]
        })
        .collect()
}

/// fuzzylite's outputs for the first 1000 inputs.
pub fn peer_expected() -> Vec<f64> {
    let text = std::fs::read_to_string(peer_data().join("fuzzy_expected_fuzzylite_first1000.csv"))
        .expect("expected");
    text.lines()
        .skip(1)
        .map(|l| l.trim().parse().expect("number"))
        .collect()
}

/// A fresh temporary folder.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}

use animat::driver::experiment::Experiment;
use animat::driver::run::{self, RunOptions, Summary};

/// A shipped experiment, with a smaller checkpoint interval so that tests see several.
pub fn shipped(name: &str) -> Experiment {
    let mut e =
        Experiment::load(&root().join("experiments").join(name)).expect("shipped experiment");
    e.checkpoint.every_generations = 7;
    e.checkpoint.keep = 3;
    e
}

/// Runs `exp` to `generations` in `dir` with `threads` threads.
pub fn run_to(
    exp: &Experiment,
    dir: &std::path::Path,
    generations: u64,
    threads: usize,
) -> Summary {
    run::start(
        exp,
        dir,
        &RunOptions {
            generations: Some(generations),
            threads: Some(threads),
            ..RunOptions::default()
        },
    )
    .expect("run")
}

/// Resumes the run in `dir` to `generations`.
pub fn resume_to(dir: &std::path::Path, generations: u64, threads: usize) -> Summary {
    run::resume(
        &animat::driver::Registry::builtin(),
        dir,
        &RunOptions {
            generations: Some(generations),
            threads: Some(threads),
            ..RunOptions::default()
        },
    )
    .expect("resume")
}

/// The `generation` field of every line of a run's log.
pub fn logged_generations(dir: &std::path::Path) -> Vec<u64> {
    std::fs::read_to_string(dir.join("log.jsonl"))
        .expect("log")
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("json line");
            v["generation"].as_u64().expect("generation")
        })
        .collect()
}

/// Runs `evolver` from `seed` for `generations` in a pool of `threads` threads: the final
/// digest and the executor (for its evolver).
pub fn digest_in_pool<E: animat::Evolver + Send>(
    evolver: E,
    generations: u64,
    threads: usize,
    seed: u64,
) -> (String, animat::Executor<E>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut exec = animat::Executor::new(evolver).terminate(animat::Termination {
            generations: Some(generations),
            target: None,
        });
        let state = exec.run(exec.init(seed, "in a pool").unwrap()).unwrap();
        (state.digest(), exec)
    })
}

/// The shipped experiment `file` with each `(from, to)` replaced once (each must occur), loaded
/// from a temporary file beside the shipped one (so relative paths resolve as they do there):
/// the temporary file's name, as messages show it, and what loading it gave.
pub fn load_changed(file: &str, changes: &[(&str, &str)]) -> (String, animat::Result<Experiment>) {
    let text = std::fs::read_to_string(root().join("experiments").join(file)).expect("shipped");
    let mut bad = text.clone();
    for (from, to) in changes {
        let before = bad.clone();
        bad = bad.replacen(from, to, 1);
        assert_ne!(bad, before, "{file}: `{from}` not found");
    }
    let t = tempfile::Builder::new()
        .suffix(".toml")
        .tempfile_in(root().join("experiments"))
        .expect("temp file");
    std::fs::write(t.path(), &bad).expect("written");
    let name = t.path().file_name().unwrap().to_string_lossy().into_owned();
    (name, Experiment::load(t.path()))
}

/// A run's log lines as JSON, `seconds` (wall time) removed.
pub fn log_without_seconds(dir: &std::path::Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(dir.join("log.jsonl"))
        .expect("log")
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).expect("json line");
            v.as_object_mut().expect("object").remove("seconds");
            v
        })
        .collect()
}

/// Runs the `animat` binary with `args`.
pub fn animat(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_animat"))
        .args(args)
        .output()
        .expect("animat runs")
}

/// Runs the `animat` binary with `args`, which must succeed: its standard output.
pub fn ok(args: &[&str]) -> String {
    let o = animat(args);
    assert!(
        o.status.success(),
        "animat {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// The value of the line `key: value` of a command's output.
pub fn field(out: &str, key: &str) -> String {
    out.lines()
        .find_map(|l| l.strip_prefix(&format!("{key}: ")))
        .unwrap_or_else(|| panic!("no `{key}:` in {out}"))
        .to_string()
}

/// What [`killed_and_resumed`] saw: the generation of the newest checkpoint after the kill, and
/// the output of the resume and of the fresh run to the same generation.
pub struct Killed {
    /// The newest checkpoint's generation after the kill.
    pub at: u64,
    /// `animat resume`'s output.
    pub resumed: String,
    /// The fresh run's output.
    pub fresh: String,
}

/// Runs the experiment `file` with the binary into `dir` without end, kills it with SIGKILL
/// once its log has more than `lines` lines (no chance to clean up, like a power loss), then
/// resumes the run to `more` generations past its newest checkpoint, which it must say it
/// resumed from, and runs `file` afresh into `fresh` to the same generation.
pub fn killed_and_resumed(
    file: &std::path::Path,
    dir: &std::path::Path,
    fresh: &std::path::Path,
    lines: usize,
    more: u64,
) -> Killed {
    let s = |p: &std::path::Path| p.to_str().unwrap().to_string();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_animat"))
        .args([
            "run",
            &s(file),
            "--out",
            &s(dir),
            "--generations",
            "100000000",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("animat runs");
    let log = dir.join("log.jsonl");
    // At most a minute (a slow machine), looking every 10 ms.
    for _ in 0..6000 {
        if std::fs::read_to_string(&log).is_ok_and(|t| t.lines().count() > lines) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child.kill().expect("SIGKILL");
    child.wait().expect("the killed run");
    let at: u64 = field(&ok(&["inspect", &s(dir)]), "generation")
        .parse()
        .expect("a generation");
    let target = (at + more).to_string();
    let resumed = ok(&["resume", &s(dir), "--generations", &target]);
    assert!(
        resumed.contains(&format!("resumed from generation {at}")),
        "{resumed}"
    );
    let fresh = ok(&[
        "run",
        &s(file),
        "--out",
        &s(fresh),
        "--generations",
        &target,
    ]);
    Killed { at, resumed, fresh }
}
