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
//! The commands that run go through the library functions the command line calls, with damaged
//! inputs and options: `identify` (a small copy of the shipped TSK data with damaged cells, rows
//! and columns; the grid, radius, epochs, columns, lag and check and test files), `seeds` and
//! `compare` (damaged shipped experiments; the seed counts, thresholds, generations and `--at`
//! generations). Each case ends with a result or an error (a refusal) within the time limit,
//! never a panic.
//!
//! The suite runs tens to a few hundred cases per target. A long run:
//! `PROPTEST_CASES=100000 cargo test --release --test fuzz -- --nocapture` (the targets that run
//! print how many cases were refused, over the fuzz budget, and accepted).

mod common;

use std::cell::Cell;
use std::path::{Path, PathBuf};

use animat::checkpoint;
use animat::driver::Registry;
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

fn damage() -> impl Strategy<Value = Damage> + Clone {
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

    /// Watches the case `text` until the guard is dropped (also when the case panics).
    fn watch(&self, text: String) -> Watching<'_> {
        *self.0.lock().unwrap() = Some((std::time::Instant::now(), text));
        Watching(self)
    }
}

/// A case being watched by a [`Watchdog`].
struct Watching<'a>(&'a Watchdog);

impl Drop for Watching<'_> {
    fn drop(&mut self) {
        if let Ok(mut g) = self.0.0.lock() {
            *g = None;
        }
    }
}

/// How the cases of a target ended: printed (with `--nocapture`) every 10 000 cases and at its
/// end. A case that panics, aborts or runs over [`CASE_SECONDS`] fails the target instead.
struct Tally {
    /// The target, for the printed lines.
    target: &'static str,
    /// When the target started.
    started: std::time::Instant,
    /// Refused: an error.
    refused: Cell<u64>,
    /// Accepted, but estimated over the fuzz budget: not run.
    over: Cell<u64>,
    /// Accepted and run to its end.
    accepted: Cell<u64>,
}

impl Tally {
    fn new(target: &'static str) -> Self {
        Self {
            target,
            started: std::time::Instant::now(),
            refused: Cell::default(),
            over: Cell::default(),
            accepted: Cell::default(),
        }
    }

    fn add(&self, c: &Cell<u64>) {
        c.set(c.get() + 1);
        if (self.refused.get() + self.over.get() + self.accepted.get()).is_multiple_of(10_000) {
            self.report();
        }
    }

    /// Counts a refusal, which must say what is wrong.
    fn refused(&self, e: &animat::Error) -> Result<(), TestCaseError> {
        self.add(&self.refused);
        prop_assert!(!e.to_string().trim().is_empty(), "an empty error: {e:?}");
        Ok(())
    }

    fn over(&self) -> Result<(), TestCaseError> {
        self.add(&self.over);
        Ok(())
    }

    fn accepted(&self) {
        self.add(&self.accepted);
    }

    /// Counts how a case ended that may be over the fuzz budget (`Ok(None)`); `check` asserts
    /// what an accepted one gave.
    fn ended<T>(
        &self,
        result: animat::Result<Option<T>>,
        check: impl FnOnce(T) -> Result<(), TestCaseError>,
    ) -> Result<(), TestCaseError> {
        match result {
            Err(e) => self.refused(&e),
            Ok(None) => self.over(),
            Ok(Some(v)) => {
                self.accepted();
                check(v)
            }
        }
    }

    fn report(&self) {
        let (r, o, a) = (self.refused.get(), self.over.get(), self.accepted.get());
        eprintln!(
            "{}: {} cases: refused {r}, over the fuzz budget {o}, accepted {a}; {:.1} s",
            self.target,
            r + o + a,
            self.started.elapsed().as_secs_f64()
        );
    }
}

/// A fresh folder for each case of a target, in a temporary folder of its own.
struct CaseFolders {
    root: tempfile::TempDir,
    made: Cell<u64>,
}

impl CaseFolders {
    fn new() -> Self {
        Self {
            root: tempdir(),
            made: Cell::new(0),
        }
    }

    /// The next case's folder, made empty (the caller removes it when done).
    fn next(&self) -> PathBuf {
        self.made.set(self.made.get() + 1);
        let case = self.root.path().join(format!("case-{}", self.made.get()));
        std::fs::create_dir_all(&case).unwrap();
        case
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
    let tally = Tally::new("accepted experiments");
    runner(150)
        .run(&(0..n, damage(), damage()), |(f, d1, d2)| {
            let text = apply(&apply(&files[f].1, &d1), &d2);
            let exp = match Experiment::parse_in(&text, &files[f].0, Some(&dir)) {
                Ok(exp) => exp,
                Err(e) => return tally.refused(&e),
            };
            let admitted = exp
                .system
                .cost()
                .and_then(|c| FUZZ_BUDGET.admit(&c, &files[f].0));
            if admitted.is_err() {
                return tally.over();
            }
            let watching = dog.watch(text.clone());
            if let Ok(run) = exp.system.runner(exp.seed, 1) {
                let _ = run();
            }
            drop(watching);
            tally.accepted();
            Ok(())
        })
        .unwrap();
    tally.report();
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

/// Real numbers an option may be given: the command line passes only finite ones, a library
/// caller any.
const REALS: &[f64] = &[
    0.0,
    -0.0,
    -1.0,
    1e-320,
    0.01,
    0.1,
    0.5,
    1.0,
    1.5,
    40.0,
    1e308,
    -1e308,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
];

/// `usual` nine times in ten, else one of `others`: a case damages a few of its many options,
/// so that some cases pass the checks and run.
fn mostly<T: Clone + std::fmt::Debug + 'static>(
    usual: T,
    others: &'static [T],
) -> impl Strategy<Value = T> + Clone {
    prop_oneof![9 => Just(usual), 1 => prop::sample::select(others)]
}

/// One way of damaging a CSV: its text, or a whole column.
#[derive(Clone, Debug)]
enum CsvDamage {
    Text(Damage),
    /// Drop the column `k` (modulo the columns of each row).
    DropColumn(usize),
    /// Repeat the column `k` beside itself.
    RepeatColumn(usize),
    /// Swap the columns `k` and `k + 1` of the header only.
    SwapNames(usize),
}

fn csv_damage() -> impl Strategy<Value = CsvDamage> + Clone {
    prop_oneof![
        6 => damage().prop_map(CsvDamage::Text),
        1 => (0..6usize).prop_map(CsvDamage::DropColumn),
        1 => (0..6usize).prop_map(CsvDamage::RepeatColumn),
        1 => (0..6usize).prop_map(CsvDamage::SwapNames),
    ]
}

/// Up to two damages of a CSV (none in a third of the cases).
fn csv_damages() -> impl Strategy<Value = Vec<CsvDamage>> + Clone {
    prop::collection::vec(csv_damage(), 0..=2)
}

fn apply_csv_all(text: &str, ds: &[CsvDamage]) -> String {
    ds.iter().fold(text.to_string(), |t, d| apply_csv(&t, d))
}

fn apply_csv(text: &str, d: &CsvDamage) -> String {
    let per_row = |f: &dyn Fn(usize, &mut Vec<&str>)| -> String {
        text.lines()
            .enumerate()
            .map(|(i, l)| {
                let mut cells: Vec<&str> = l.split(',').collect();
                f(i, &mut cells);
                cells.join(",")
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    match *d {
        CsvDamage::Text(ref d) => apply(text, d),
        CsvDamage::DropColumn(k) => per_row(&|_, c| {
            let n = c.len();
            c.remove(k % n);
        }),
        CsvDamage::RepeatColumn(k) => per_row(&|_, c| {
            let k = k % c.len();
            c.insert(k, c[k]);
        }),
        CsvDamage::SwapNames(k) => per_row(&|i, c| {
            if i == 0 && c.len() > 1 {
                let k = k % (c.len() - 1);
                c.swap(k, k + 1);
            }
        }),
    }
}

/// The first `rows` rows of the shipped TSK data `name` (with its header).
fn tsk_data(name: &str, rows: usize) -> String {
    std::fs::read_to_string(root().join("tests/data/tsk").join(name))
        .unwrap()
        .lines()
        .take(rows + 1)
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// What an identification's `--check` or `--test` is.
#[derive(Clone, Debug, Default)]
enum DataFile {
    #[default]
    None,
    /// The shipped set's small copy, damaged.
    Copy(Vec<CsvDamage>),
    /// The training file itself.
    Train,
    /// A file that is not there.
    Missing,
    /// A folder.
    Folder,
}

fn data_file() -> impl Strategy<Value = DataFile> + Clone {
    prop_oneof![
        6 => Just(DataFile::None),
        4 => csv_damages().prop_map(DataFile::Copy),
        1 => Just(DataFile::Train),
        1 => Just(DataFile::Missing),
        1 => Just(DataFile::Folder),
    ]
}

/// The work one epoch of a fuzzed identification may take: a grid of 2 on 4 inputs (16 rules)
/// and clustering with any radius on the 40 rows (at most 40 rules) are under it, a grid of 3 on
/// 4 inputs (81 rules) is over.
const IDENTIFY_BUDGET: animat::limits::Budget = animat::limits::Budget {
    work: 2e7,
    memory: 256e6,
};

/// The options of one fuzzed identification, as the command line would give them.
#[derive(Clone, Debug, Default)]
struct IdentifyCase {
    train: Vec<CsvDamage>,
    check: DataFile,
    test: DataFile,
    inputs: &'static str,
    outputs: &'static str,
    grid: Option<usize>,
    mf: Option<animat::tsk::MfShape>,
    reals: [f64; 4],
    epochs: u64,
    lag: usize,
    goal: Option<f64>,
    budget: f64,
    out_is_file: bool,
}

impl IdentifyCase {
    /// The case with the shipped data's small copies undamaged (each file given is a copy).
    fn clean_data(self) -> Self {
        let clean = |f: DataFile| match f {
            DataFile::None => DataFile::None,
            _ => DataFile::Copy(Vec::new()),
        };
        Self {
            train: Vec::new(),
            check: clean(self.check),
            test: clean(self.test),
            ..self
        }
    }

    /// The case with the command line's default options (its files and its grid or clustering
    /// kept).
    fn clean_options(self) -> Self {
        Self {
            inputs: "x_t18,x_t12,x_t6,x_t",
            outputs: "y",
            reals: [0.5, 1.5, 1e-6, 0.01],
            epochs: self.epochs.clamp(1, 2),
            budget: IDENTIFY_BUDGET.work,
            train: self.train,
            check: self.check,
            test: self.test,
            grid: self.grid,
            mf: self.mf,
            ..Self::default()
        }
    }
}

/// A third of the cases damage the data only, a third the options only, a third both.
fn identify_case() -> impl Strategy<Value = IdentifyCase> {
    let any = any_identify_case();
    prop_oneof![
        any.clone().prop_map(IdentifyCase::clean_options),
        any.clone().prop_map(IdentifyCase::clean_data),
        any,
    ]
}

fn any_identify_case() -> impl Strategy<Value = IdentifyCase> + Clone {
    use animat::tsk::MfShape;
    let inputs = mostly(
        "x_t18,x_t12,x_t6,x_t",
        &[
            "1,2,3,4",
            "x_t6,x_t",
            "4",
            "",
            " , ",
            "0",
            "6",
            "99999999999999999999",
            "x_t,x_t",
            "x_t,4",
            "y",
            "x_t18,y",
            "\u{e9},x_t",
            "-1",
        ],
    );
    let outputs = mostly("y", &["5", "x_t", "", "0", "y,y", "6", "y,x_t6"]);
    let grid = prop_oneof![
        4 => Just(None),
        4 => Just(Some(2)),
        1 => prop::sample::select(&[Some(0), Some(1), Some(3), Some(5), Some(101), Some(usize::MAX)][..]),
    ];
    let mf = prop::sample::select(vec![None, Some(MfShape::Gauss), Some(MfShape::Bell)]);
    let reals = (
        mostly(0.5, REALS),
        mostly(1.5, REALS),
        mostly(1e-6, REALS),
        mostly(0.01, REALS),
    )
        .prop_map(|(a, b, c, d)| [a, b, c, d]);
    let epochs = prop_oneof![9 => 1..=2u64, 1 => prop::sample::select(&[0, 3, animat::limits::EPOCHS + 1, u64::MAX][..])];
    let lag = mostly(
        0usize,
        &[1, 6, 39, 40, 41, 10_000_000, 10_000_001, usize::MAX],
    );
    let goal = prop_oneof![9 => Just(None), 1 => prop::sample::select(REALS).prop_map(Some)];
    let budget = mostly(
        IDENTIFY_BUDGET.work,
        &[0.0, -1.0, f64::NAN, f64::INFINITY, 1.0],
    );
    (
        csv_damages(),
        data_file(),
        data_file(),
        inputs,
        outputs,
        grid,
        mf,
        reals,
        (epochs, lag, goal, budget),
        prop::bool::weighted(0.05),
    )
        .prop_map(
            |(
                train,
                check,
                test,
                inputs,
                outputs,
                grid,
                mf,
                reals,
                (epochs, lag, goal, budget),
                out_is_file,
            )| {
                IdentifyCase {
                    train,
                    check,
                    test,
                    inputs,
                    outputs,
                    grid,
                    mf,
                    reals,
                    epochs,
                    lag,
                    goal,
                    budget,
                    out_is_file,
                }
            },
        )
}

/// `animat identify` on a small copy of the shipped TSK data (40 rows), its cells, rows and
/// columns damaged, with damaged options: every case ends with a model or an error within
/// [`CASE_SECONDS`], under a small work budget of its own ([`IDENTIFY_BUDGET`]).
#[test]
fn identify_runs_or_refuses() {
    use animat::driver::identify::{IdentifyOptions, identify};
    use animat::system::tsk::{Init, TskSpec};
    let train = tsk_data("mg_train.csv", 40);
    let check = tsk_data("mg_check.csv", 40);
    let test = tsk_data("mg_test.csv", 40);
    let cases = CaseFolders::new();
    let dog = Watchdog::new();
    let tally = Tally::new("identify");
    runner(40)
        .run(&identify_case(), |c| {
            let case = cases.next();
            let train_path = case.join("train.csv");
            std::fs::write(&train_path, apply_csv_all(&train, &c.train)).unwrap();
            let file = |which: &DataFile, name: &str, clean: &str| -> Option<PathBuf> {
                let p = case.join(name);
                match which {
                    DataFile::None => return None,
                    DataFile::Copy(dmg) => std::fs::write(&p, apply_csv_all(clean, dmg)).unwrap(),
                    DataFile::Train => return Some(train_path.clone()),
                    DataFile::Missing => {}
                    DataFile::Folder => std::fs::create_dir_all(&p).unwrap(),
                }
                Some(p)
            };
            let out = case.join("out");
            if c.out_is_file {
                std::fs::write(&out, "").unwrap();
            }
            let [radius, squash, ridge, step_size] = c.reals;
            let opts = IdentifyOptions {
                train: train_path.clone(),
                check: file(&c.check, "check.csv", &check),
                test: file(&c.test, "test.csv", &test),
                inputs: animat::tsk::data::columns(c.inputs),
                outputs: animat::tsk::data::columns(c.outputs),
                lag: c.lag,
                tsk: TskSpec {
                    init: if c.grid.is_some() {
                        Init::Grid
                    } else {
                        Init::Cluster
                    },
                    radius,
                    squash,
                    mfs: c.grid.unwrap_or(2),
                    mf: c.mf,
                    ridge,
                    step_size,
                },
                epochs: c.epochs,
                goal: c.goal,
                budget: animat::limits::Budget {
                    work: c.budget,
                    ..IDENTIFY_BUDGET
                },
                out: out.clone(),
                progress: false,
                stop: None,
            };
            let watching = dog.watch(format!("{c:#?}"));
            let result = identify(&opts);
            drop(watching);
            let r = match result {
                Ok(r) => r,
                Err(e) => {
                    std::fs::remove_dir_all(&case).unwrap();
                    return tally.refused(&e);
                }
            };
            tally.accepted();
            prop_assert!(r.epoch >= 1 && r.epoch <= c.epochs, "epoch {}", r.epoch);
            for f in &r.files {
                prop_assert!(f.is_file(), "{} not written", f.display());
            }
            // The model evaluates, and the saved `.fis` reads back.
            prop_assert!(r.model.to_system().engine().is_ok());
            let saved = FuzzySystem::load(&opts.out.join("model.fis"));
            prop_assert!(saved.is_ok(), "{:?}", saved.err());
            std::fs::remove_dir_all(&case).unwrap();
            Ok(())
        })
        .unwrap();
    tally.report();
}

/// A shipped experiment's text with its relative paths made absolute (beside the shipped
/// file), so that a damaged copy written elsewhere still finds its files.
fn anchored(text: &str) -> String {
    let dir = root().join("experiments");
    let dir = dir.display();
    text.replace("\"../", &format!("\"{dir}/../"))
        .replace("\"fuzzy/", &format!("\"{dir}/fuzzy/"))
}

/// The seeds, generations, threads and threshold of `seeds` (and of `compare`'s runs), as the
/// command line gives them: `(first, seeds)` go through `seed_range`.
#[derive(Clone, Debug)]
struct RunsCase {
    first: u64,
    seeds: u64,
    generations: Option<u64>,
    threads: usize,
    threshold: Option<f64>,
}

impl RunsCase {
    /// The case with options the command line accepts (its counts kept within them).
    fn clean(self) -> Self {
        Self {
            first: 1,
            seeds: self.seeds.clamp(1, 3),
            generations: Some(self.generations.map_or(1, |g| g.min(2))),
            threads: self.threads.min(2),
            threshold: self.threshold.filter(|t| t.is_finite()),
        }
    }
}

/// Up to two damages of a text (none in a third of the cases).
fn damages() -> impl Strategy<Value = Vec<Damage>> + Clone {
    prop::collection::vec(damage(), 0..=2)
}

fn apply_all(text: &str, ds: &[Damage]) -> String {
    ds.iter().fold(text.to_string(), |t, d| apply(&t, d))
}

/// A damaged shipped experiment (the index of the file, its damages) with the options of its
/// runs: a third of the cases damage the file only, a third the options only, a third both.
fn experiment_and_runs(files: usize) -> impl Strategy<Value = ((usize, Vec<Damage>), RunsCase)> {
    let any = ((0..files, damages()), runs_case());
    prop_oneof![
        any.clone().prop_map(|(f, o)| (f, o.clean())),
        any.clone().prop_map(|((f, _), o)| ((f, Vec::new()), o)),
        any,
    ]
}

fn runs_case() -> impl Strategy<Value = RunsCase> + Clone {
    use animat::limits::{GENERATIONS, SEEDS, THREADS};
    (
        mostly(1u64, &[0, i64::MAX as u64, u64::MAX - 1, u64::MAX]),
        prop_oneof![9 => 1..=3u64, 1 => prop::sample::select(&[0, SEEDS + 1, u64::MAX][..])],
        prop_oneof![
            9 => (0..=2u64).prop_map(Some),
            1 => prop::sample::select(&[Some(GENERATIONS + 1), Some(u64::MAX)][..]),
        ],
        mostly(1usize, &[0, 2, THREADS + 1, usize::MAX]),
        prop_oneof![9 => Just(None), 1 => prop::sample::select(REALS).prop_map(Some)],
    )
        .prop_map(|(first, seeds, generations, threads, threshold)| RunsCase {
            first,
            seeds,
            generations,
            threads,
            threshold,
        })
}

/// The shipped experiments, anchored (see [`anchored`]).
fn anchored_experiments() -> Vec<(String, String)> {
    shipped_texts("toml", &root().join("experiments"))
        .into_iter()
        .map(|(name, text)| (name, anchored(&text)))
        .collect()
}

/// Loads the experiment file `path` as the command line does and estimates it against
/// [`FUZZ_BUDGET`]: `Ok(None)` when it is over (not to be run here), `Err` when refused.
fn load_within_budget(registry: &Registry, path: &Path) -> animat::Result<Option<Experiment>> {
    let exp = registry.load(path)?;
    let cost = exp.system.cost()?;
    Ok(FUZZ_BUDGET.admit(&cost, "fuzz").is_ok().then_some(exp))
}

/// What the targets that run damaged shipped experiments share.
struct ExperimentTarget {
    /// The shipped experiments, anchored.
    files: Vec<(String, String)>,
    registry: Registry,
    cases: CaseFolders,
    dog: Watchdog,
    tally: Tally,
}

impl ExperimentTarget {
    fn new(name: &'static str) -> Self {
        Self {
            files: anchored_experiments(),
            registry: Registry::builtin(),
            cases: CaseFolders::new(),
            dog: Watchdog::new(),
            tally: Tally::new(name),
        }
    }
}

/// `animat seeds` of a damaged shipped experiment with damaged options: every case ends with
/// its runs and summary or an error within [`CASE_SECONDS`] (experiments whose generation is
/// estimated over [`FUZZ_BUDGET`] are loaded, not run).
#[test]
fn seeds_run_or_refuse() {
    use animat::driver::seeds::{SeedsOptions, seed_range, seeds};
    let t = ExperimentTarget::new("seeds");
    let (files, registry, cases, dog) = (&t.files, &t.registry, &t.cases, &t.dog);
    runner(24)
        .run(&experiment_and_runs(files.len()), |((f, ds), o)| {
            let case = cases.next();
            let path = case.join(&files[f].0);
            let text = apply_all(&files[f].1, &ds);
            std::fs::write(&path, &text).unwrap();
            let result = (|| {
                let Some(exp) = load_within_budget(registry, &path)? else {
                    return Ok(None);
                };
                let opts = SeedsOptions {
                    seeds: seed_range(o.first, o.seeds)?,
                    generations: o.generations,
                    threads: o.threads,
                    threshold: o.threshold,
                };
                let _watching = dog.watch(format!("{o:?}\n{text}"));
                let s = seeds(&exp, &case.join("out"), &opts)?;
                Ok(Some((s, opts.seeds.len())))
            })();
            std::fs::remove_dir_all(&case).unwrap();
            t.tally.ended(result, |(s, n)| {
                prop_assert_eq!(s.runs.len(), n);
                prop_assert_eq!(s.reached.len(), n);
                Ok(())
            })
        })
        .unwrap();
    t.tally.report();
}

/// One method of a fuzzed comparison, as `[LABEL=]PATH`.
#[derive(Clone, Debug)]
enum MethodCase {
    /// A damaged shipped experiment (the index of the file, its damages), with a label or not.
    Experiment(usize, Vec<Damage>, Option<&'static str>),
    /// A folder without a summary.
    EmptyFolder,
    /// A path that is not there.
    Missing,
}

/// The options of a fuzzed comparison besides its runs': metrics, `--at`, `--x-scale`,
/// `--per-step`.
type CompareCase = (Vec<&'static str>, Vec<u64>, f64, bool);

/// Labels of methods with undamaged files: distinct.
const LABELS: &[&str] = &["a", "b", "c"];

/// Methods, the comparison's options and its runs': a third of the cases damage the methods
/// only, a third the options only, a third both.
fn compare_case(files: usize) -> impl Strategy<Value = (Vec<MethodCase>, CompareCase, RunsCase)> {
    let method = prop_oneof![
        16 => (
            0..files,
            damages(),
            mostly(None, &[Some("a"), Some("b"), Some("a/b"), Some("."), Some(".."), Some("")]),
        )
            .prop_map(|(f, ds, l)| MethodCase::Experiment(f, ds, l)),
        1 => Just(MethodCase::EmptyFolder),
        1 => Just(MethodCase::Missing),
    ];
    let methods = prop_oneof![
        9 => prop::collection::vec(method, 1..=3),
        1 => Just(Vec::new()),
    ];
    // Every system logs `best_so_far`; some do not log the others.
    let metric = mostly(
        "best_so_far",
        &["best", "mean", "worst", "reward", "p_last", "nope", ""],
    );
    let options = (
        prop_oneof![9 => prop::collection::vec(metric, 1..=2), 1 => Just(Vec::new())],
        prop::collection::vec(
            mostly(1u64, &[0, 2, 3, animat::limits::GENERATIONS + 1]),
            0..=2,
        ),
        mostly(1.0, REALS),
        prop::bool::weighted(0.1),
    );
    let any = (methods, options, runs_case());
    let clean_methods = |ms: Vec<MethodCase>| -> Vec<MethodCase> {
        ms.into_iter()
            .enumerate()
            .map(|(k, m)| match m {
                MethodCase::Experiment(f, _, _) => {
                    MethodCase::Experiment(f, Vec::new(), Some(LABELS[k]))
                }
                other => other,
            })
            .collect()
    };
    prop_oneof![
        any.clone().prop_map(|(m, _, o)| (
            m,
            (vec!["best_so_far"], Vec::new(), 1.0, false),
            o.clean()
        )),
        any.clone()
            .prop_map(move |(m, c, o)| (clean_methods(m), c, o)),
        any,
    ]
}

/// `animat compare` of damaged shipped experiments (and of folders that are not seeds folders)
/// with damaged options: every case ends with its pictures and tests or an error within
/// [`CASE_SECONDS`] (cases of an experiment over [`FUZZ_BUDGET`] are loaded, not run).
#[test]
fn compare_runs_or_refuses() {
    use animat::driver::compare::{CompareOptions, Method, compare};
    use animat::driver::seeds::{SeedsOptions, seed_range};
    let t = ExperimentTarget::new("compare");
    let (files, registry, cases, dog) = (&t.files, &t.registry, &t.cases, &t.dog);
    runner(24)
        .run(
            &compare_case(files.len()),
            |(methods, (metrics, at, x_scale, per_step), o)| {
                let case = cases.next();
                let mut args = Vec::new();
                let mut texts = String::new();
                for (k, m) in methods.iter().enumerate() {
                    let path = case.join(format!("m{k}"));
                    let arg = match m {
                        MethodCase::Experiment(f, ds, label) => {
                            let path = path.join(&files[*f].0);
                            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
                            let text = apply_all(&files[*f].1, ds);
                            std::fs::write(&path, &text).unwrap();
                            texts.push_str(&text);
                            match label {
                                Some(l) => format!("{l}={}", path.display()),
                                None => path.display().to_string(),
                            }
                        }
                        MethodCase::EmptyFolder => {
                            std::fs::create_dir_all(&path).unwrap();
                            path.display().to_string()
                        }
                        MethodCase::Missing => path.display().to_string(),
                    };
                    args.push(arg);
                }
                let result = (|| {
                    // As the command line: the methods, then the seeds, then the comparison.
                    let methods = args
                        .iter()
                        .map(|a| Method::parse(registry, a))
                        .collect::<animat::Result<Vec<_>>>()?;
                    for m in &methods {
                        if let animat::driver::compare::Source::Experiment(p) = &m.source
                            && load_within_budget(registry, p)?.is_none()
                        {
                            return Ok(None);
                        }
                    }
                    let opts = CompareOptions {
                        metrics: metrics.iter().map(|m| m.to_string()).collect(),
                        x_scale,
                        x_label: "generation".into(),
                        title: None,
                        per_step,
                        at: at.clone(),
                        // Each run's own end in the cases of an odd number of `--at`.
                        each_end: at.len() % 2 == 1,
                        runs: SeedsOptions {
                            seeds: seed_range(o.first, o.seeds)?,
                            generations: o.generations,
                            threads: o.threads,
                            threshold: None,
                        },
                    };
                    let _watching = dog.watch(format!("{args:?} {opts:?}\n{texts}"));
                    compare(registry, &methods, &opts, &case.join("out"), |_| {}).map(Some)
                })();
                let checked = match &result {
                    Ok(Some(c)) => c.files.iter().find(|f| !f.is_file()).cloned(),
                    _ => None,
                };
                std::fs::remove_dir_all(&case).unwrap();
                t.tally.ended(result, |_| {
                    prop_assert!(checked.is_none(), "{checked:?} not written");
                    Ok(())
                })
            },
        )
        .unwrap();
    t.tally.report();
}
