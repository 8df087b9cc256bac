//! Fuzzing of every reader of a user's files: the experiment reader, the FLL and `.fis` readers,
//! the inputs CSV reader and the checkpoint decoder. Each target starts from a real file, damages
//! it (a number replaced by a nasty one, a cut, a byte changed, a line repeated or dropped) and
//! feeds it to the reader, which must answer with a value or an error, never a panic; what it
//! accepts must then build (and, for controllers, evaluate) without a panic either.
//!
//! Accepted experiments go on through the whole path of a run: estimated against a small work
//! budget, built, and run for one generation under a time limit (a case over it stops the
//! suite, naming the case).
//!
//! The suite runs a few hundred cases per target. A long run:
//! `PROPTEST_CASES=100000 cargo test --release --test fuzz -- --nocapture` (the accepted-experiment
//! target prints how many cases were refused, over its budget, and built and run).

mod common;

use std::cell::Cell;
use std::path::Path;

use animat::checkpoint;
use animat::driver::experiment::Experiment;
use animat::fuzzy::FuzzySystem;
use common::*;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// Numbers a careless or hostile file might hold.
const NASTY: &[&str] = &[
    "0",
    "-1",
    "1",
    "2",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "4294967297",
    "9223372036854775807",
    "18446744073709551615",
    "1000000000",
    "0.5",
    "\"x\"",
    "[]",
    "{}",
];

/// One way of damaging a text.
#[derive(Clone, Debug)]
enum Damage {
    /// Replace the `k`-th number (counting from `k` modulo the count) by `NASTY[v]`.
    Number(usize, usize),
    /// Cut the text at a fraction of its length.
    Cut(f64),
    /// Replace the byte at a fraction of the length by `b`.
    Byte(f64, u8),
    /// Repeat the line at a fraction of the lines.
    Repeat(f64),
    /// Drop the line at a fraction of the lines.
    Drop(f64),
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        4 => (any::<usize>(), 0..NASTY.len()).prop_map(|(k, v)| Damage::Number(k, v)),
        1 => (0.0..1.0f64).prop_map(Damage::Cut),
        2 => (0.0..1.0f64, any::<u8>()).prop_map(|(f, b)| Damage::Byte(f, b)),
        1 => (0.0..1.0f64).prop_map(Damage::Repeat),
        1 => (0.0..1.0f64).prop_map(Damage::Drop),
    ]
}

/// The spans of the numbers in `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let s = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut e = i;
            while e < b.len()
                && (b[e].is_ascii_digit() || matches!(b[e], b'.' | b'e' | b'E' | b'-' | b'+'))
            {
                e += 1;
            }
            out.push((s, e));
            i = e;
        } else {
            i += 1;
        }
    }
    out
}

fn apply(text: &str, d: &Damage) -> String {
    let at = |f: f64, n: usize| ((f * n as f64) as usize).min(n.saturating_sub(1));
    match *d {
        Damage::Number(k, v) => {
            let spans = numbers(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (s, e) = spans[k % spans.len()];
            format!("{}{}{}", &text[..s], NASTY[v], &text[e..])
        }
        Damage::Cut(f) => {
            let mut n = at(f, text.len());
            while !text.is_char_boundary(n) {
                n -= 1;
            }
            text[..n].to_string()
        }
        Damage::Byte(f, b) => {
            let mut bytes = text.as_bytes().to_vec();
            if !bytes.is_empty() {
                let k = at(f, bytes.len());
                bytes[k] = b;
            }
            String::from_utf8_lossy(&bytes).into_owned()
        }
        Damage::Repeat(f) | Damage::Drop(f) => {
            let mut lines: Vec<&str> = text.lines().collect();
            if lines.is_empty() {
                return text.to_string();
            }
            let k = at(f, lines.len());
            if matches!(d, Damage::Repeat(_)) {
                lines.insert(k, lines[k]);
            } else {
                lines.remove(k);
            }
            lines.join("\n")
        }
    }
}

/// A runner with `cases` cases unless `PROPTEST_CASES` says otherwise; failures are not
/// persisted (the tree stays clean), and a found case is printed by proptest with its damage.
fn runner(cases: u32) -> TestRunner {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(cases);
    TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    })
}

fn shipped_texts(ext: &str, dir: &Path) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn experiment_reader_never_panics() {
    let dir = root().join("experiments");
    let files = shipped_texts("toml", &dir);
    let n = files.len();
    runner(400)
        .run(&(0..n, damage(), damage()), |(f, d1, d2)| {
            let text = apply(&apply(&files[f].1, &d1), &d2);
            // Read as the shipped file would be (relative paths resolve beside it).
            if let Ok(exp) = Experiment::parse_in(&text, &files[f].0, Some(&dir)) {
                // Whatever is accepted builds, or says why not.
                let _ = exp.system.objective();
                let _ = exp.model_toml();
                let again = Experiment::parse_in(&exp.to_toml(), "again.toml", Some(&dir));
                prop_assert!(again.is_ok(), "{:?}", again.err());
            }
            Ok(())
        })
        .unwrap();
}

/// What a fuzzed experiment may take once accepted: the budget its estimate must be under (far
/// below the default, so that a case is quick), and the wall time of its build and one
/// generation, past which the case is a failure (the process stops, naming it).
const FUZZ_BUDGET: animat::limits::Budget = animat::limits::Budget {
    work: 2e6,
    memory: 256e6,
};
const CASE_SECONDS: u64 = 120;

/// Stops the process, naming the case, if a case runs longer than [`CASE_SECONDS`].
struct Watchdog(std::sync::Arc<std::sync::Mutex<Option<(std::time::Instant, String)>>>);

impl Watchdog {
    fn new() -> Self {
        let case = std::sync::Arc::new(std::sync::Mutex::new(None::<(std::time::Instant, String)>));
        let watched = case.clone();
        std::thread::spawn(move || {
            loop {
                std::thread::sleep(std::time::Duration::from_millis(500));
                let Ok(guard) = watched.lock() else { return };
                if let Some((t0, text)) = guard.as_ref()
                    && t0.elapsed().as_secs() > CASE_SECONDS
                {
                    // Past the test harness's capture of output, which an abort would lose.
                    use std::io::Write;
                    let _ = writeln!(
                        std::io::stderr(),
                        "a case ran over {CASE_SECONDS} s:\n{text}"
                    );
                    std::process::abort();
                }
            }
        });
        Self(case)
    }

    fn watch(&self, text: Option<String>) {
        *self.0.lock().unwrap() = text.map(|t| (std::time::Instant::now(), t));
    }
}

/// Every shipped experiment, damaged, goes through the whole path of a run: read and checked;
/// if accepted and under [`FUZZ_BUDGET`], built and run for one generation, which must end with a
/// score or an error (never a panic) within [`CASE_SECONDS`].
#[test]
fn accepted_experiments_build_and_run_a_generation() {
    let dir = root().join("experiments");
    let files = shipped_texts("toml", &dir);
    let n = files.len();
    let dog = Watchdog::new();
    let (refused, over, ran) = (Cell::new(0u64), Cell::new(0u64), Cell::new(0u64));
    runner(150)
        .run(&(0..n, damage(), damage()), |(f, d1, d2)| {
            let text = apply(&apply(&files[f].1, &d1), &d2);
            let Ok(exp) = Experiment::parse_in(&text, &files[f].0, Some(&dir)) else {
                refused.set(refused.get() + 1);
                return Ok(());
            };
            let admitted = exp
                .system
                .cost()
                .and_then(|c| FUZZ_BUDGET.admit(&c, &files[f].0));
            if admitted.is_err() {
                over.set(over.get() + 1);
                return Ok(());
            }
            dog.watch(Some(text.clone()));
            if let Ok(run) = exp.system.runner(exp.seed, 1) {
                let _ = run();
            }
            dog.watch(None);
            ran.set(ran.get() + 1);
            Ok(())
        })
        .unwrap();
    eprintln!(
        "refused {}, over the fuzz budget {}, built and run {}",
        refused.get(),
        over.get(),
        ran.get()
    );
}

fn controllers() -> Vec<(String, String)> {
    let mut v = shipped_texts("fll", &root().join("experiments/fuzzy"));
    v.extend(shipped_texts("fll", &peer_data()));
    v.extend(shipped_texts("fis", &peer_data()));
    v.extend(shipped_texts("fll", &root().join("tests/data/fuzzylite")));
    v
}

#[test]
fn controller_readers_never_panic() {
    let files = controllers();
    let n = files.len();
    runner(400)
        .run(&(0..n, damage(), damage()), |(f, d1, d2)| {
            let (name, text) = &files[f];
            let text = apply(&apply(text, &d1), &d2);
            let read = if name.ends_with(".fis") {
                FuzzySystem::from_fis(&text, name)
            } else {
                FuzzySystem::from_fll(&text, name)
            };
            if let Ok(sys) = read
                && let Ok(mut engine) = sys.engine()
            {
                let mut y = vec![0.0; sys.outputs.len()];
                for k in 0..5 {
                    let x: Vec<f64> = sys
                        .inputs
                        .iter()
                        .map(|v| v.range.0 + (v.range.1 - v.range.0) * k as f64 / 4.0)
                        .collect();
                    // No panic; an output is finite unless its default is NaN (fuzzylite's
                    // `default: nan`: no rule activated) or fuzzylite's own arithmetic gives NaN
                    // (its tolerance is on), as fuzzylite does.
                    if engine.eval(&x, &mut y).is_ok() {
                        for (o, v) in y.iter().enumerate() {
                            prop_assert!(
                                v.is_finite()
                                    || sys.outputs[o].default.is_nan()
                                    || sys.tolerance > 0.0,
                                "output {o} = {v} at {x:?}"
                            );
                        }
                    }
                }
                // What is read writes and reads back (FLL carries everything).
                let back = FuzzySystem::from_fll(&sys.to_fll(), "back.fll");
                prop_assert!(back.is_ok(), "{:?}", back.err());
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn inputs_csv_reader_never_panics() {
    let sys = FuzzySystem::load(&peer_data().join("fuzzy_controller.fll")).unwrap();
    let csv: String = std::fs::read_to_string(peer_inputs_csv())
        .unwrap()
        .lines()
        .take(30)
        .collect::<Vec<_>>()
        .join("\n");
    let d = tempdir();
    let path = d.path().join("inputs.csv");
    runner(300)
        .run(&(damage(), damage()), |(d1, d2)| {
            std::fs::write(&path, apply(&apply(&csv, &d1), &d2)).unwrap();
            if let Ok(rows) = animat::fuzzy::read_inputs_csv(&path, &sys) {
                prop_assert!(rows.iter().all(|r| r.len() == sys.inputs.len()));
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn checkpoint_decoder_never_panics() {
    type OneMaxState =
        animat::State<<animat::system::benchmarks::OneMaxGa as animat::system::System>::Evolver>;
    let d = tempdir();
    run_to(&shipped("onemax.toml"), d.path(), 5, 1);
    let (_, path) = checkpoint::list(&d.path().join("checkpoints")).unwrap()[0].clone();
    let bytes = std::fs::read(&path).unwrap();
    let good = checkpoint::read(&path).unwrap();
    runner(400)
        .run(
            &(
                proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
                any::<bool>(),
            ),
            |(edits, payload_only)| {
                if payload_only {
                    // Damage behind a valid checksum: only the decoder stands between it and
                    // the run.
                    let mut p = good.payload.clone();
                    for (i, b) in &edits {
                        let k = i.index(p.len());
                        p[k] = *b;
                    }
                    let v = checkpoint::Verified {
                        header: good.header.clone(),
                        payload: p,
                    };
                    let _ = v.decode::<OneMaxState>(&path);
                } else {
                    let mut b = bytes.clone();
                    for (i, x) in &edits {
                        let k = i.index(b.len());
                        b[k] = *x;
                    }
                    if let Ok(v) = checkpoint::from_bytes(&path, &b) {
                        let _ = v.decode::<OneMaxState>(&path);
                    }
                }
                Ok(())
            },
        )
        .unwrap();
}
