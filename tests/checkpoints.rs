//! Damaged checkpoints are refused with a clear error, and resume falls back to the last good one;
//! checkpoints do not grow with the run, and the log stays exactly-once across resumes.

mod common;

use std::path::{Path, PathBuf};

use animat::checkpoint::{self, CheckpointError};
use animat::driver::run::RunOptions;
use common::*;

fn newest(dir: &Path) -> PathBuf {
    checkpoint::list(&dir.join("checkpoints")).unwrap()[0]
        .1
        .clone()
}

/// Runs OneMax to 21 (checkpoints at 7, 14, 21), damages the newest with `damage`, checks the
/// error `read` gives, then checks that resume uses generation 14, keeps the damaged file and ends
/// where an undamaged run ends.
fn damaged(damage: impl Fn(&mut Vec<u8>), expect: impl Fn(&CheckpointError) -> bool, label: &str) {
    let exp = shipped("onemax.toml");
    let reference = {
        let d = tempdir();
        run_to(&exp, d.path(), 30, 1).digest
    };
    let d = tempdir();
    run_to(&exp, d.path(), 21, 2);
    let path = newest(d.path());
    let mut bytes = std::fs::read(&path).unwrap();
    damage(&mut bytes);
    std::fs::write(&path, &bytes).unwrap();

    let err = checkpoint::read(&path).unwrap_err();
    assert!(expect(&err), "{label}: unexpected error {err:?}");
    let msg = err.to_string();
    assert!(
        msg.contains("ckpt-0000000021.bin"),
        "{label}: the message names the file: {msg}"
    );

    let s = resume_to(d.path(), 30, 2);
    assert_eq!(s.resumed_from, Some(14), "{label}");
    assert_eq!(s.skipped.len(), 1, "{label}: {:?}", s.skipped);
    assert_eq!(s.digest, reference, "{label}");
    assert!(
        path.with_extension("bin.damaged").exists(),
        "{label}: the damaged file is kept"
    );
}

#[test]
fn corrupted_checkpoint() {
    damaged(
        |b| {
            let i = b.len() / 2;
            b[i] ^= 0x40;
        },
        |e| matches!(e, CheckpointError::Corrupted { .. }),
        "corrupted",
    );
}

#[test]
fn truncated_checkpoint() {
    damaged(
        |b| b.truncate(b.len() - 100),
        |e| matches!(e, CheckpointError::Truncated { .. }),
        "truncated",
    );
}

#[test]
fn wrong_magic() {
    damaged(
        |b| b[..8].copy_from_slice(b"NOTANIMT"),
        |e| matches!(e, CheckpointError::WrongMagic { .. }),
        "magic",
    );
}

#[test]
fn future_version() {
    damaged(
        |b| b[8..12].copy_from_slice(&99u32.to_le_bytes()),
        |e| matches!(e, CheckpointError::Version { found: 99, .. }),
        "version",
    );
}

#[test]
fn empty_file() {
    damaged(
        |b| b.clear(),
        |e| matches!(e, CheckpointError::Truncated { .. }),
        "empty",
    );
}

#[test]
fn no_usable_checkpoint_is_an_error_naming_the_folder() {
    let d = tempdir();
    let exp = shipped("onemax.toml");
    run_to(&exp, d.path(), 3, 1);
    for (_, p) in checkpoint::list(&d.path().join("checkpoints")).unwrap() {
        std::fs::write(&p, b"garbage").unwrap();
    }
    let err = animat::driver::run::resume(
        &animat::driver::Registry::builtin(),
        d.path(),
        &Default::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("no usable checkpoint") && err.contains("checkpoints"),
        "{err}"
    );
}

#[test]
fn keeps_the_last_k_and_writes_atomically() {
    let d = tempdir();
    let exp = shipped("onemax.toml"); // every 7, keep 3
    run_to(&exp, d.path(), 40, 1);
    let gens: Vec<u64> = checkpoint::list(&d.path().join("checkpoints"))
        .unwrap()
        .iter()
        .map(|x| x.0)
        .collect();
    assert_eq!(gens, vec![40, 35, 28]);
    // No temporary file is left behind.
    let names: Vec<String> = std::fs::read_dir(d.path().join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names
            .iter()
            .all(|n| n.starts_with("ckpt-") && n.ends_with(".bin")),
        "{names:?}"
    );
}

#[test]
fn starting_over_an_existing_run_is_refused() {
    let d = tempdir();
    let exp = shipped("onemax.toml");
    run_to(&exp, d.path(), 3, 1);
    let err = animat::driver::run::start(&exp, d.path(), &Default::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("already holds a run") && err.contains("resume"),
        "{err}"
    );
}

#[test]
fn a_checkpoint_of_another_kind_is_refused() {
    let d = tempdir();
    run_to(&shipped("onemax.toml"), d.path(), 3, 1);
    // Put a Rastrigin experiment file in front of OneMax checkpoints.
    std::fs::copy(
        root().join("experiments/rastrigin.toml"),
        d.path().join("experiment.toml"),
    )
    .unwrap();
    let err = animat::driver::run::resume(
        &animat::driver::Registry::builtin(),
        d.path(),
        &Default::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("`onemax`") || (err.contains("onemax") && err.contains("rastrigin")),
        "{err}"
    );
}

/// Resumes the run in `dir` to `generations`, returning the error as text.
fn resume_err(dir: &Path, generations: u64) -> String {
    animat::driver::run::resume(
        &animat::driver::Registry::builtin(),
        dir,
        &RunOptions {
            generations: Some(generations),
            threads: Some(1),
            ..RunOptions::default()
        },
    )
    .expect_err("resume must fail")
    .to_string()
}

#[test]
fn checkpoint_size_does_not_depend_on_the_generation() {
    use animat::prelude::*;
    let d = tempdir();
    let ga = Ga::new(
        GaParams {
            population: 20,
            ..GaParams::default()
        },
        OneMax::new(100),
        Operators {
            init: |r: &mut MasterRng| BitString::random(100, r),
            crossover: OnePoint,
            mutation: BitFlip::new(0.01),
        },
    )
    .unwrap();
    let until = |g| Termination {
        generations: Some(g),
        target: None,
    };
    // Only the checkpoints at the end of each run: at 100 and at 5 000.
    let policy = CheckpointPolicy {
        max_overhead: 0.0,
        ..CheckpointPolicy::default()
    };
    let mut exec = Executor::new(ga)
        .terminate(until(100))
        .checkpoint(Checkpointing {
            dir: d.path().to_owned(),
            kind: "ga/onemax".into(),
            policy,
        });
    let state = exec.run(exec.init(5, "").unwrap()).unwrap();
    let mut exec = exec.terminate(until(5000));
    let state = exec.run(state).unwrap();
    assert_eq!(state.generation, 5000);
    assert_eq!(state.records, 5001);
    let size = |g| {
        std::fs::metadata(d.path().join(checkpoint::file_name(g)))
            .unwrap()
            .len()
    };
    let (at100, at5000) = (size(100), size(5000));
    // Only varints grow (generation, evaluations: 1 to 3 and 3 to 5 bytes each, a few times).
    assert!(
        at100.abs_diff(at5000) <= 16,
        "checkpoint at 100: {at100} bytes, at 5000: {at5000} bytes"
    );
    // And the state in it is the whole state: it resumes where the run is.
    fn load_for<E: Evolver>(_: &Executor<E>, path: &Path) -> State<E> {
        animat::executor::load_state(path, "ga/onemax").unwrap()
    }
    let back = load_for(&exec, &d.path().join(checkpoint::file_name(5000)));
    assert_eq!(back.digest(), state.digest());
    assert_eq!(back.record.as_ref().map(|r| r.generation), Some(5000));
}

#[test]
fn a_crash_after_a_checkpoint_regenerates_the_unsaved_lines_once() {
    let exp = shipped("onemax.toml"); // every 7
    let whole = tempdir();
    run_to(&exp, whole.path(), 30, 1);
    // Run to 20 (checkpoints at 7, 14, 20), then "crash" before the checkpoint at 20: it is gone,
    // lines 15..=20 are in the log, the last cut short by the crash.
    let d = tempdir();
    run_to(&exp, d.path(), 20, 1);
    std::fs::remove_file(d.path().join("checkpoints/ckpt-0000000020.bin")).unwrap();
    let log = d.path().join("log.jsonl");
    let text = std::fs::read_to_string(&log).unwrap();
    let cut = text.trim_end().len() - 20;
    std::fs::write(&log, &text[..cut]).unwrap();

    let s = resume_to(d.path(), 30, 1);
    assert_eq!(s.resumed_from, Some(14));
    assert_eq!(logged_generations(d.path()), (0..=30).collect::<Vec<_>>());
    // Generations 15..=20 were run again and logged with the same numbers.
    assert_eq!(
        log_without_seconds(d.path()),
        log_without_seconds(whole.path())
    );
}

#[test]
fn lost_log_lines_older_than_the_checkpoint_are_an_error_naming_the_log() {
    let exp = shipped("onemax.toml");
    let reference = {
        let d = tempdir();
        run_to(&exp, d.path(), 30, 1)
    };
    let d = tempdir();
    run_to(&exp, d.path(), 20, 1);
    let log = d.path().join("log.jsonl");
    let good = std::fs::read_to_string(&log).unwrap();
    // Delete generations 5..=9 and 12.
    let damaged: String = good
        .lines()
        .enumerate()
        .filter(|(i, _)| !(5..=9).contains(i) && *i != 12)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    std::fs::write(&log, &damaged).unwrap();
    let err = resume_err(d.path(), 30);
    assert!(
        err.contains("log.jsonl")
            && err.contains("no line for generation 5..=9, 12")
            && err.contains("generations 0..=20"),
        "{err}"
    );
    // Nothing was changed: the log, and the checkpoints (no run happened).
    assert_eq!(std::fs::read_to_string(&log).unwrap(), damaged);
    assert!(!d.path().join("log.jsonl.tmp").exists());
    assert_eq!(
        checkpoint::list(&d.path().join("checkpoints")).unwrap()[0].0,
        20
    );

    // A log whose lines came out of order says so.
    let mut lines: Vec<&str> = good.lines().collect();
    lines.swap(3, 4);
    std::fs::write(&log, lines.join("\n") + "\n").unwrap();
    let err = resume_err(d.path(), 30);
    assert!(
        err.contains("the line of generation 3 is out of order"),
        "{err}"
    );

    // A missing log is no log of generations 0..=20 either.
    std::fs::remove_file(&log).unwrap();
    let err = resume_err(d.path(), 30);
    assert!(
        err.contains("log.jsonl: does not exist") && err.contains("0..=20"),
        "{err}"
    );

    // With the lines put back, the run resumes and ends as an uninterrupted one.
    std::fs::write(&log, &good).unwrap();
    let s = resume_to(d.path(), 30, 1);
    assert_eq!(s.digest, reference.digest);
    assert_eq!(logged_generations(d.path()), (0..=30).collect::<Vec<_>>());
}

#[test]
fn the_resumed_generations_own_line_comes_back_from_the_checkpoint() {
    let exp = shipped("onemax.toml");
    let d = tempdir();
    run_to(&exp, d.path(), 20, 1);
    let before = log_without_seconds(d.path());
    let log = d.path().join("log.jsonl");
    let text = std::fs::read_to_string(&log).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    std::fs::write(&log, lines[..20].join("\n") + "\n").unwrap();
    resume_to(d.path(), 25, 1);
    assert_eq!(logged_generations(d.path()), (0..=25).collect::<Vec<_>>());
    let after = log_without_seconds(d.path());
    // The line of generation 20 is rebuilt from the checkpoint's record: same numbers, no time.
    assert_eq!(after[..=20], before[..]);
    let rebuilt: serde_json::Value = serde_json::from_str(
        std::fs::read_to_string(&log)
            .unwrap()
            .lines()
            .nth(20)
            .unwrap(),
    )
    .unwrap();
    assert!(rebuilt["seconds"].is_null(), "{rebuilt}");
    // The time of the lines after it continues from the last line that had one.
    let line21: serde_json::Value = serde_json::from_str(
        std::fs::read_to_string(&log)
            .unwrap()
            .lines()
            .nth(21)
            .unwrap(),
    )
    .unwrap();
    let line19: serde_json::Value = serde_json::from_str(lines[19]).unwrap();
    assert!(line21["seconds"].as_f64().unwrap() >= line19["seconds"].as_f64().unwrap());
}

/// Rewrites the checkpoint at `path` with `header` (re-checksummed: a well-formed file).
fn rewrite_header(path: &Path, header: impl Fn(&mut checkpoint::Header)) {
    let mut v = checkpoint::read(path).unwrap();
    header(&mut v.header);
    std::fs::write(path, checkpoint::to_bytes(&v.header, &v.payload)).unwrap();
}

#[test]
fn a_checkpoint_of_another_state_layout_is_refused_by_name_but_inspected() {
    let exp = shipped("onemax.toml");
    let d = tempdir();
    run_to(&exp, d.path(), 21, 1);
    let all: Vec<PathBuf> = checkpoint::list(&d.path().join("checkpoints"))
        .unwrap()
        .into_iter()
        .map(|(_, p)| p)
        .collect();
    assert_eq!(all.len(), 3);
    let path = newest(d.path());
    let digest = checkpoint::read(&path).unwrap().digest();
    assert_eq!(
        checkpoint::read(&path).unwrap().header.state_version,
        checkpoint::STATE_VERSION
    );
    // A format 2 header saying layout 1, a format 1 file (which has no layout field and was
    // always layout 1), and a layout from the future: on every checkpoint of the run, as after
    // an upgrade of animat.
    for (format, layout) in [(2, 1), (1, 1), (2, checkpoint::STATE_VERSION + 1)] {
        for p in &all {
            rewrite_header(p, |h| {
                h.version = format;
                h.state_version = layout;
            });
        }
        let v = checkpoint::read(&path).unwrap();
        assert_eq!((v.header.version, v.header.state_version), (format, layout));
        let want = format!(
            "ckpt-0000000021.bin: written by state layout {layout}, this build reads {}",
            checkpoint::STATE_VERSION
        );
        // `animat inspect` of the file shows its header and digest, and says it is unusable.
        let i = animat::driver::run::inspect(&animat::driver::Registry::builtin(), &path).unwrap();
        assert_eq!(i.header.generation, 21);
        assert_eq!(i.digest, digest);
        assert!(
            i.problem.as_deref().is_some_and(|p| p.contains(&want)),
            "{:?}",
            i.problem
        );
        // Inspect of the folder and resume find no checkpoint to continue from, and say why.
        let err = animat::driver::run::inspect(&animat::driver::Registry::builtin(), d.path())
            .unwrap_err()
            .to_string();
        assert!(err.contains(&want), "format {format}: {err}");
        let err = resume_err(d.path(), 30);
        assert!(err.contains(&want), "format {format}: {err}");
    }
    // Back to this build's layout, the same payloads resume; nothing was renamed.
    for p in &all {
        rewrite_header(p, |h| {
            h.version = checkpoint::FORMAT_VERSION;
            h.state_version = checkpoint::STATE_VERSION;
        });
    }
    assert!(
        animat::driver::run::inspect(&animat::driver::Registry::builtin(), &path)
            .unwrap()
            .problem
            .is_none()
    );
    assert_eq!(resume_to(d.path(), 30, 1).resumed_from, Some(21));
}

#[test]
fn resume_falls_back_past_a_checkpoint_that_does_not_decode() {
    let exp = shipped("onemax.toml");
    let whole = tempdir();
    let reference = run_to(&exp, whole.path(), 30, 1);
    let d = tempdir();
    run_to(&exp, d.path(), 21, 1);
    let path = newest(d.path());
    // A well-formed file (valid checksum) whose payload is not a OneMax state.
    let mut v = checkpoint::read(&path).unwrap();
    v.payload.truncate(v.payload.len() / 2);
    std::fs::write(&path, checkpoint::to_bytes(&v.header, &v.payload)).unwrap();
    assert!(checkpoint::read(&path).is_ok(), "the checksum verifies");
    // Inspect does not vouch for it.
    let i = animat::driver::run::inspect(&animat::driver::Registry::builtin(), &path).unwrap();
    assert!(i.problem.is_some());
    let i = animat::driver::run::inspect(&animat::driver::Registry::builtin(), d.path()).unwrap();
    assert_eq!(i.header.generation, 14);
    assert_eq!(i.skipped.len(), 1, "{:?}", i.skipped);
    // Resume continues from the older good one, keeps the bad one aside, ends as an
    // uninterrupted run.
    let s = resume_to(d.path(), 30, 1);
    assert_eq!(s.resumed_from, Some(14));
    assert_eq!(s.skipped.len(), 1);
    assert_eq!(s.digest, reference.digest);
    assert!(path.with_extension("bin.damaged").exists());
}

#[test]
fn an_unwritable_or_misshapen_run_folder_is_found_before_the_work() {
    let exp = shipped("onemax.toml");
    let d = tempdir();
    // `checkpoints` is a file: said plainly, not "File exists".
    std::fs::write(d.path().join("checkpoints"), b"").unwrap();
    let err = animat::driver::run::start(&exp, d.path(), &Default::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("is a file, not a folder"), "{err}");
    assert!(!d.path().join("log.jsonl").exists(), "nothing was run");
    // A leftover temporary file of a failed first checkpoint does not block a run.
    let e = tempdir();
    std::fs::create_dir_all(e.path().join("checkpoints")).unwrap();
    std::fs::write(
        e.path().join("checkpoints/ckpt-0000000005.bin.tmp"),
        b"half",
    )
    .unwrap();
    let s = run_to(&exp, e.path(), 10, 1);
    assert_eq!(s.generation, 10);
}
