//! End-to-end tests of the `animat` command line.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;

fn exp(name: &str) -> String {
    root().join("experiments").join(name).display().to_string()
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn run_inspect_resume() {
    let t = tempdir();
    let a = t.path().join("a");
    let b = t.path().join("b");
    let out = ok(&[
        "run",
        &exp("rastrigin.toml"),
        "--out",
        p(&a),
        "--generations",
        "60",
        "--threads",
        "2",
    ]);
    assert!(
        out.contains("log.jsonl"),
        "tells where the results are: {out}"
    );
    let digest = field(&out, "digest");
    assert_eq!(field(&ok(&["inspect", p(&a)]), "digest"), digest);
    assert_eq!(field(&ok(&["inspect", p(&a)]), "generation"), "60");

    ok(&[
        "run",
        &exp("rastrigin.toml"),
        "--out",
        p(&b),
        "--generations",
        "25",
        "--threads",
        "1",
    ]);
    let resumed = ok(&["resume", p(&b), "--generations", "60", "--threads", "2"]);
    assert_eq!(field(&resumed, "digest"), digest, "25 + resume to 60 == 60");
    let ckpt = animat::checkpoint::list(&b.join("checkpoints")).unwrap()[0]
        .1
        .clone();
    assert_eq!(
        field(&ok(&["inspect", p(&ckpt)]), "digest"),
        digest,
        "inspect of a file"
    );
    assert!(b.join("best.json").exists());
    // Pictures: drawn at the end of a run, and again on demand.
    std::fs::remove_file(b.join("fitness.png")).unwrap();
    let plotted = ok(&["plot", p(&b)]);
    assert!(plotted.contains("fitness.png"), "{plotted}");
    let png = std::fs::read(b.join("fitness.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(
        png.len() > 10_000,
        "a drawn chart, not an empty image: {} bytes",
        png.len()
    );
}

#[test]
fn seed_changes_the_run() {
    let t = tempdir();
    let a = ok(&[
        "run",
        &exp("onemax.toml"),
        "--out",
        p(&t.path().join("a")),
        "--generations",
        "5",
        "--seed",
        "1",
    ]);
    let b = ok(&[
        "run",
        &exp("onemax.toml"),
        "--out",
        p(&t.path().join("b")),
        "--generations",
        "5",
        "--seed",
        "2",
    ]);
    assert_ne!(field(&a, "digest"), field(&b, "digest"));
}

#[cfg(unix)]
#[test]
fn ctrl_c_finishes_the_generation_checkpoints_and_resumes_exactly() {
    stop_signal_finishes_the_generation_checkpoints_and_resumes_exactly("INT");
}

#[cfg(unix)]
#[test]
fn sigterm_finishes_the_generation_checkpoints_and_resumes_exactly() {
    stop_signal_finishes_the_generation_checkpoints_and_resumes_exactly("TERM");
}

/// Sends `signal` to a process with the shell's own `kill` (no package needed for it).
#[cfg(unix)]
fn kill(signal: &str, pid: u32) {
    let status = Command::new("sh")
        .args(["-c", &format!("kill -{signal} {pid}")])
        .status()
        .unwrap();
    assert!(status.success());
}

#[cfg(unix)]
fn stop_signal_finishes_the_generation_checkpoints_and_resumes_exactly(signal: &str) {
    let t = tempdir();
    let dir = t.path().join("run");
    let child = Command::new(env!("CARGO_BIN_EXE_animat"))
        .args([
            "run",
            &exp("onemax-1000.toml"),
            "--out",
            p(&dir),
            "--generations",
            "100000000",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run is under way (its log has lines), then send SIGINT as Ctrl-C does.
    let log = dir.join("log.jsonl");
    for _ in 0..200 {
        if std::fs::read_to_string(&log)
            .map(|s| s.lines().count() > 3)
            .unwrap_or(false)
        {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(25));
    }
    kill(signal, child.id());
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        out.status.code(),
        Some(130),
        "{stdout} {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("stopped by signal") && stdout.contains("animat resume"),
        "{stdout}"
    );
    let stopped_at: u64 = field(&stdout, "generation")
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(
        logged_generations(&dir),
        (0..=stopped_at).collect::<Vec<_>>()
    );

    let target = (stopped_at + 5).to_string();
    let resumed = ok(&["resume", p(&dir), "--generations", &target]);
    let fresh = ok(&[
        "run",
        &exp("onemax-1000.toml"),
        "--out",
        p(&t.path().join("fresh")),
        "--generations",
        &target,
    ]);
    assert_eq!(field(&resumed, "digest"), field(&fresh, "digest"));
}

/// A generation that does not end in time (a fuzzy Q-learning trial of 10^7 steps) is left
/// after `--stop-grace` seconds of a stop signal, without a checkpoint.
#[cfg(unix)]
#[test]
fn a_generation_that_does_not_end_is_left_after_the_grace_time() {
    let t = tempdir();
    let file = t.path().join("slow.toml");
    let text = std::fs::read_to_string(exp("obstacle-fql.toml"))
        .unwrap()
        .replace("\nsteps = 600\n", "\nsteps = 10000000\n");
    std::fs::write(&file, text).unwrap();
    let dir = t.path().join("run");
    let child = Command::new(env!("CARGO_BIN_EXE_animat"))
        .args(["run", p(&file), "--out", p(&dir), "--stop-grace", "0.5"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The run folder's experiment is written before any work, after the handler is set.
    for _ in 0..400 {
        if dir.join("experiment.toml").exists() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(25));
    }
    std::thread::sleep(std::time::Duration::from_millis(200));
    let sent = std::time::Instant::now();
    kill("TERM", child.id());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(
        stderr.contains("did not end within --stop-grace 0.5 s"),
        "{stderr}"
    );
    // Promptly: the grace time, not the generation (which would take hours).
    assert!(sent.elapsed().as_secs_f64() < 30.0);
    assert!(
        std::fs::read_dir(dir.join("checkpoints"))
            .unwrap()
            .flatten()
            .all(|e| !e.file_name().to_string_lossy().ends_with(".bin")),
        "no checkpoint was written"
    );
    let o = animat(&["run", p(&file), "--stop-grace", "nan"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--stop-grace"),
        "{o:?}"
    );
}

/// A run killed before its first checkpoint (its folder has the experiment, a log and the
/// temporary files of interrupted writes, but no checkpoint) resumes from generation 0 as the
/// same run; the strays are removed.
#[test]
fn a_run_killed_before_its_first_checkpoint_resumes_from_its_start() {
    let t = tempdir();
    let dir = t.path().join("run");
    let fresh = ok(&[
        "run",
        &exp("onemax.toml"),
        "--out",
        p(&dir),
        "--generations",
        "7",
    ]);
    let ckpts = dir.join("checkpoints");
    for e in std::fs::read_dir(&ckpts).unwrap().flatten() {
        std::fs::remove_file(e.path()).unwrap();
    }
    // What a kill leaves: a half-written log line, a checkpoint being written, a log rewrite,
    // and (of an island resume) checkpoints moved aside.
    let mut log = std::fs::read_to_string(dir.join("log.jsonl")).unwrap();
    log.truncate(log.len() / 2);
    std::fs::write(dir.join("log.jsonl"), log).unwrap();
    let strays = [
        ckpts.join(".ckpt-0000000003.bin.tmp"),
        dir.join("log.jsonl.tmp"),
        ckpts.join("ckpt-0000000009.bin.ahead"),
    ];
    for f in &strays {
        std::fs::write(f, b"partial").unwrap();
    }
    let damaged = ckpts.join("ckpt-0000000008.bin.damaged");
    std::fs::write(&damaged, b"kept").unwrap();
    let resumed = ok(&["resume", p(&dir)]);
    assert_eq!(field(&resumed, "digest"), field(&fresh, "digest"));
    assert_eq!(logged_generations(&dir), (0..=7).collect::<Vec<_>>());
    for f in &strays {
        assert!(!f.exists(), "{} removed", f.display());
    }
    assert!(damaged.exists(), "a damaged checkpoint is kept");
}

#[test]
fn fis_eval_reproduces_fuzzylite_and_reads_back_exactly() {
    let t = tempdir();
    // The first 1000 rows of the baselines' inputs.
    let all = std::fs::read_to_string(peer_inputs_csv()).unwrap();
    let head: Vec<&str> = all.lines().take(1001).collect();
    let inputs = t.path().join("in.csv");
    std::fs::write(&inputs, head.join("\n") + "\n").unwrap();
    let out = t.path().join("out.csv");
    let fll = peer_data().join("fuzzy_controller.fll");
    ok(&["fis", "eval", p(&fll), p(&inputs), "--out", p(&out)]);
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("out"));
    let ours: Vec<f64> = lines.map(|l| l.parse().unwrap()).collect();
    let expected = peer_expected();
    assert_eq!(ours.len(), 1000);
    // Printed values read back to exactly what the engine computes.
    let sys = animat::fuzzy::FuzzySystem::load(&fll).unwrap();
    let mut e = sys.engine().unwrap();
    for (row, (y, want)) in peer_inputs(1000).iter().zip(ours.iter().zip(&expected)) {
        assert_eq!(e.eval1(row).unwrap().to_bits(), y.to_bits());
        assert!((y - want).abs() < 1e-12);
    }
    // Columns in another order are matched by name.
    let swapped: String = head
        .iter()
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            format!("{},{},{},{},{}\n", c[4], c[3], c[2], c[1], c[0])
        })
        .collect();
    std::fs::write(&inputs, swapped).unwrap();
    let again = ok(&["fis", "eval", p(&fll), p(&inputs)]);
    assert_eq!(again, text);
}

#[test]
fn fis_convert_round_trips() {
    let t = tempdir();
    let fll = peer_data().join("fuzzy_controller.fll");
    let fis = t.path().join("c.fis");
    let fcl = t.path().join("c.fcl");
    let back = t.path().join("back.fll");
    ok(&["fis", "convert", p(&fll), p(&fis)]);
    ok(&["fis", "convert", p(&fll), p(&fcl)]);
    ok(&["fis", "convert", p(&fis), p(&back)]);
    assert!(
        std::fs::read_to_string(&fcl)
            .unwrap()
            .contains("FUNCTION_BLOCK")
    );
    let a = animat::fuzzy::FuzzySystem::load(&fis).unwrap();
    let b = animat::fuzzy::FuzzySystem::load(&back).unwrap();
    assert_eq!(a.rules, b.rules);
}

#[test]
fn user_errors_are_clear_and_exit_nonzero() {
    let t = tempdir();
    let bad = t.path().join("bad.csv");
    std::fs::write(&bad, "in1,in2,in3,in4,in5\n1,2,3,4,x\n").unwrap();
    let o = animat(&[
        "fis",
        "eval",
        p(&peer_data().join("fuzzy_controller.fll")),
        p(&bad),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("bad.csv")
            && err.contains("line 2")
            && err.contains("in5")
            && err.contains("`x`"),
        "{err}"
    );

    let o = animat(&["resume", p(&t.path().join("nothing"))]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("experiment.toml"),
        "{err}"
    );

    let o = animat(&[
        "fis",
        "convert",
        p(&peer_data().join("fuzzy_controller.fll")),
        p(&t.path().join("x.docx")),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("x.docx"), "{err}");
}

#[test]
fn bench_json_lines() {
    let out = ok(&[
        "bench",
        "--json",
        "--runs",
        "1",
        "--only",
        "onemax-100,fuzzy-peer",
        "--fuzzy-inputs",
        p(&peer_inputs_csv()),
    ]);
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0]["workload"], "onemax-100");
    assert_eq!(lines[0]["unit"], "generations");
    assert_eq!(lines[1]["workload"], "fuzzy-peer");
    assert_eq!(lines[1]["unit"], "evaluations");
    assert!(lines.iter().all(|l| l["per_sec"].as_f64().unwrap() > 0.0));
}

#[test]
fn bench_runs_from_an_empty_folder_with_the_files_its_cases_name() {
    // The Mackey-Glass case reads two data files: they travel with the binary, so the bench runs
    // from any folder (after `cargo install`, say).
    let t = tempdir();
    let o = Command::new(env!("CARGO_BIN_EXE_animat"))
        .current_dir(t.path())
        .args([
            "bench",
            "--json",
            "--runs",
            "1",
            "--only",
            "tsk-mg-grid,walker-strides",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0]["unit"], "fits");
    assert_eq!(lines[1]["unit"], "strides");
    assert_eq!(
        std::fs::read_dir(t.path()).unwrap().count(),
        0,
        "the bench leaves nothing in the folder it ran from"
    );
    // An unknown case is refused with the cases' names.
    let o = animat(&["bench", "--only", "no-such-case"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("no-such-case") && err.contains("onemax-100"),
        "{err}"
    );
}

#[test]
fn kill_9_loses_at_most_the_trial_in_progress_and_resumes_exactly() {
    let t = tempdir();
    let dir = t.path().join("run");
    let file = root().join("experiments/obstacle-fql.toml");
    let k = killed_and_resumed(&file, &dir, &t.path().join("fresh"), 8, 4);
    // The newest checkpoint is the last finished trial (checkpoints after every trial).
    assert!(k.at >= 8, "stopped at {}", k.at);
    assert_eq!(field(&k.resumed, "digest"), field(&k.fresh, "digest"));
    assert_eq!(logged_generations(&dir), (1..=k.at + 4).collect::<Vec<_>>());
}

/// NSGA-II killed with SIGKILL mid-run (no chance to clean up) resumes from its newest
/// checkpoint to the digest of an uninterrupted run, its log exactly once per generation.
#[test]
fn nsga2_killed_with_9_resumes_to_the_uninterrupted_run() {
    let t = tempdir();
    let file = t.path().join("zdt1.toml");
    let text = std::fs::read_to_string(root().join("experiments/zdt1.toml"))
        .unwrap()
        .replace("max_overhead = 0.015", "every_generations = 25");
    std::fs::write(&file, text).unwrap();
    let dir = t.path().join("run");
    // Killed once a checkpoint is there (the log has passed generation 25).
    let k = killed_and_resumed(&file, &dir, &t.path().join("fresh"), 60, 30);
    assert!(k.at >= 25 && k.at.is_multiple_of(25), "stopped at {}", k.at);
    assert_eq!(field(&k.resumed, "digest"), field(&k.fresh, "digest"));
    assert_eq!(
        logged_generations(&dir),
        (0..=k.at + 30).collect::<Vec<_>>()
    );
}

#[test]
fn seeds_summarises_many_runs() {
    let t = tempdir();
    let out = ok(&[
        "seeds",
        &exp("obstacle-fql.toml"),
        "--seeds",
        "3",
        "--generations",
        "4",
        "--out",
        p(t.path()),
    ]);
    assert!(
        out.contains("3 runs") && out.contains("collisions"),
        "{out}"
    );
    let csv = std::fs::read_to_string(t.path().join("summary.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("generation,") && header.contains("reward_median"),
        "{header}"
    );
    assert_eq!(lines.count(), 4, "one row per trial");
    let seeds = std::fs::read_to_string(t.path().join("seeds.csv")).unwrap();
    assert_eq!(seeds.lines().count(), 4, "a header and one row per seed");
    // Each seed's run is an ordinary run folder, here compared with a run of its own.
    let one = ok(&[
        "run",
        &exp("obstacle-fql.toml"),
        "--seed",
        "2",
        "--generations",
        "4",
        "--out",
        p(&t.path().join("one")),
    ]);
    assert!(seeds.contains(&field(&one, "digest")));
    assert!(t.path().join("summary.png").exists());
}
