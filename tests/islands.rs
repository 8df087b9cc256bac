//! The island model: migration, reproducibility, resume, refused counts, and (built with
//! `--features mpi`) the MPI transport under `mpirun -np 2` against the threads transport.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use animat::experiment::Experiment;
use animat::islands::{IslandSpec, Topology, migrate_all};
use animat::prelude::*;
use animat::run::{self, RunOptions};
use common::*;

/// A small Rastrigin experiment on `count` islands.
fn text(count: usize, topology: &str) -> String {
    format!(
        r#"
name = "islands-test"
seed = 5
generations = 30

[problem]
type = "rastrigin"
dims = 10

[ga]
population = 20
crossover = {{ type = "sbx", eta = 20.0 }}
mutation = {{ type = "gaussian", sigma = 0.1 }}

[islands]
count = {count}
every = 3
migrants = 2
topology = "{topology}"

[checkpoint]
every_generations = 5
keep = 2
"#
    )
}

/// The same island states (wall times aside).
fn same(a: &[animat::islands::IslandEnd], b: &[animat::islands::IslandEnd]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.same(y))
}

fn parse(text: &str) -> Experiment {
    Experiment::parse(text, "islands.toml").expect("experiment")
}

fn write_exp(dir: &Path, text: &str) -> std::path::PathBuf {
    let f = dir.join("islands.toml");
    std::fs::write(&f, text).unwrap();
    f
}

#[test]
fn migration_moves_exactly_m_individuals_along_the_ring() {
    let bits = 64;
    let ga = Ga::new(
        GaParams {
            population: 6,
            ..GaParams::default()
        },
        OneMax::new(bits),
        Operators {
            init: move |r: &mut MasterRng| BitString::random(bits, r),
            crossover: OnePoint,
            mutation: BitFlip::new(1.0 / bits as f64),
        },
    )
    .unwrap();
    let spec = IslandSpec {
        count: 3,
        every: 1,
        migrants: 2,
        topology: Topology::Ring,
    };
    let mut states: Vec<_> = (0..3)
        .map(|i| ga.init(&mut animat::rng::master(100 + i)).unwrap().0)
        .collect();
    let before = states.clone();
    let received = migrate_all(&ga, &spec, &mut states);
    let rank = |scores: &[f64]| {
        let mut o: Vec<usize> = (0..scores.len()).collect();
        o.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]));
        o
    };
    for i in 0..3 {
        let from = (i + 2) % 3;
        let sent = rank(&before[from].population.scores);
        // Island i received copies of its predecessor's best two, with their scores.
        let expected: Vec<(f64, BitString)> = sent[..2]
            .iter()
            .map(|&k| {
                (
                    before[from].population.scores[k],
                    before[from].population.genomes[k].clone(),
                )
            })
            .collect();
        assert_eq!(received[i], expected, "island {i}");
        // Exactly two individuals changed: its worst two, now the migrants.
        let old = &before[i].population;
        let new = &states[i].population;
        let changed: Vec<usize> = (0..6)
            .filter(|&k| old.genomes[k] != new.genomes[k] || old.scores[k] != new.scores[k])
            .collect();
        assert_eq!(changed.len(), 2, "island {i}: {changed:?}");
        let worst = rank(&old.scores);
        let mut worst2 = worst[4..].to_vec();
        worst2.sort();
        assert_eq!(changed, worst2, "island {i}: the worst two are replaced");
        for &k in &changed {
            assert!(
                expected
                    .iter()
                    .any(|(s, g)| *s == new.scores[k] && *g == new.genomes[k]),
                "island {i}: slot {k} holds a migrant with its own score"
            );
        }
    }
}

#[test]
fn same_states_at_any_thread_count_and_seeds_differ_per_island() {
    let t = tempdir();
    let e = parse(&text(3, "ring"));
    let a = run_to(&e, &t.path().join("a"), 20, 1);
    let b = run_to(&e, &t.path().join("b"), 20, 2);
    assert_eq!(a.islands.len(), 3);
    assert!(same(&a.islands, &b.islands));
    assert_ne!(a.islands[0].digest, a.islands[1].digest);
    assert_eq!(a.evaluations, 3 * (20 + 20 * 19));
    // The archipelago's log has one line per generation; each island has its own.
    assert_eq!(
        logged_generations(&t.path().join("a")),
        (0..=20).collect::<Vec<_>>()
    );
    assert_eq!(
        logged_generations(&t.path().join("a/islands/2")),
        (0..=20).collect::<Vec<_>>()
    );
}

/// Islands stepped on rayon through one GA whose evaluation is itself split over the pool (a
/// broadcast to every thread): no island waits for another's buffers (that deadlocked), and the
/// states are those of one thread.
#[test]
fn islands_with_parallel_evaluation_run_and_equal_one_thread() {
    let t = tempdir();
    let text = text(3, "ring").replace("[ga]\n", "[ga]\nsplit = \"always\"\n");
    assert!(text.contains("split = \"always\""));
    let e = parse(&text);
    let a = run_to(&e, &t.path().join("a"), 12, 1);
    let b = run_to(&e, &t.path().join("b"), 12, 2);
    assert_eq!(a.islands.len(), 3);
    assert!(same(&a.islands, &b.islands));
}

#[test]
fn one_island_is_the_plain_ga() {
    let t = tempdir();
    let one = parse(&text(1, "ring"));
    let mut plain = one.clone();
    plain.islands = None;
    let a = run_to(&one, &t.path().join("a"), 15, 1);
    let b = run_to(&plain, &t.path().join("b"), 15, 1);
    assert_eq!(a.best.to_bits(), b.best.to_bits());
    assert_eq!(a.evaluations, b.evaluations);
}

#[test]
fn migration_changes_the_run_and_full_differs_from_ring() {
    let t = tempdir();
    let ring = run_to(&parse(&text(3, "ring")), &t.path().join("r"), 12, 1);
    let full = run_to(&parse(&text(3, "full")), &t.path().join("f"), 12, 1);
    let mut none = parse(&text(3, "ring"));
    none.islands.as_mut().unwrap().every = 1000;
    let alone = run_to(&none, &t.path().join("n"), 12, 1);
    // Before the first round (generation 3) the islands are the same in all three runs.
    assert!(!same(&ring.islands, &full.islands));
    assert!(!same(&ring.islands, &alone.islands));
}

#[test]
fn resume_equals_uninterrupted() {
    let t = tempdir();
    let e = parse(&text(3, "ring"));
    let whole = run_to(&e, &t.path().join("whole"), 30, 2);
    let part = t.path().join("part");
    run_to(&e, &part, 13, 2);
    let r = resume_to(&part, 30, 1);
    assert_eq!(r.resumed_from, Some(13));
    assert!(same(&r.islands, &whole.islands));
    assert_eq!(logged_generations(&part), (0..=30).collect::<Vec<_>>());
    let i = run::inspect(&part).unwrap();
    let digests: Vec<String> = i.islands.iter().map(|c| c.digest.clone()).collect();
    let expected: Vec<String> = whole.islands.iter().map(|c| c.digest.clone()).collect();
    assert_eq!(digests, expected);
}

#[test]
fn resume_continues_from_the_newest_generation_every_island_has() {
    let t = tempdir();
    let e = parse(&text(2, "ring"));
    let whole = run_to(&e, &t.path().join("whole"), 30, 1);
    let part = t.path().join("part");
    run_to(&e, &part, 20, 1);
    // Island 1's newest checkpoint is lost (a crash while it was written): both go on from 15.
    std::fs::remove_file(part.join("islands/1/checkpoints/ckpt-0000000020.bin")).unwrap();
    let r = resume_to(&part, 30, 1);
    assert_eq!(r.resumed_from, Some(15));
    assert!(same(&r.islands, &whole.islands));
    assert!(
        part.join("islands/0/checkpoints/ckpt-0000000020.bin.ahead")
            .exists()
    );
}

#[test]
fn another_island_count_is_refused_naming_both() {
    let t = tempdir();
    let dir = t.path().join("r");
    run_to(&parse(&text(2, "ring")), &dir, 10, 1);
    let f = dir.join("experiment.toml");
    let edited = std::fs::read_to_string(&f)
        .unwrap()
        .replace("count = 2", "count = 3");
    std::fs::write(&f, edited).unwrap();
    let err = run::resume(&dir, &RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("2 islands") && err.contains("3 islands"),
        "{err}"
    );
}

#[test]
fn stop_signal_ends_every_island_at_one_generation_with_checkpoints() {
    let t = tempdir();
    let dir = t.path().join("r");
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let s = run::start(
        &parse(&text(3, "ring")),
        &dir,
        &RunOptions {
            stop: Some(flag),
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert_eq!(s.stopped, Stopped::Signal);
    for i in 0..3 {
        let list = animat::checkpoint::list(&dir.join(format!("islands/{i}/checkpoints"))).unwrap();
        assert_eq!(list.first().map(|c| c.0), Some(s.generation), "island {i}");
    }
}

#[test]
fn bad_island_tables_are_refused() {
    let e = Experiment::parse(&text(0, "ring"), "islands.toml").unwrap_err();
    assert!(e.to_string().contains("islands.count"), "{e}");
    let e = Experiment::parse(&text(2, "star"), "islands.toml").unwrap_err();
    assert!(e.to_string().contains("star"), "{e}");
    let t = tempdir();
    let big = text(2, "ring").replace("migrants = 2", "migrants = 20");
    let e = run::start(&parse(&big), &t.path().join("r"), &RunOptions::default()).unwrap_err();
    assert!(e.to_string().contains("islands.migrants"), "{e}");
    let michigan = std::fs::read_to_string(root().join("experiments/maze-michigan.toml")).unwrap()
        + "\n[islands]\ncount = 2\nevery = 1\nmigrants = 1\n";
    let e = Experiment::parse_in(&michigan, "m.toml", Some(&root().join("experiments")))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("cannot run as islands") && e.contains("rastrigin"),
        "{e}"
    );
}

#[test]
fn shipped_island_experiments_parse() {
    for f in ["rastrigin-islands.toml", "maze-pittsburgh-islands.toml"] {
        let e = Experiment::load(&root().join("experiments").join(f)).unwrap();
        assert!(e.islands.is_some(), "{f}");
    }
}

fn animat(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_animat"))
        .args(args)
        .output()
        .expect("animat runs")
}

#[cfg(feature = "mpi")]
fn mpirun(np: usize, args: &[&str]) -> Output {
    Command::new("mpirun")
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .args(["--oversubscribe", "-np", &np.to_string()])
        .arg(env!("CARGO_BIN_EXE_animat"))
        .args(args)
        .output()
        .expect("mpirun runs (install openmpi-bin)")
}

fn digests(o: &Output) -> Vec<String> {
    assert!(
        o.status.success(),
        "failed: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter_map(|l| l.strip_prefix("digest: ").map(str::to_string))
        .collect()
}

#[test]
fn the_cli_prints_one_digest_per_island_in_run_and_inspect() {
    let t = tempdir();
    let f = write_exp(t.path(), &text(3, "ring"));
    let dir = t.path().join("r");
    let run = digests(&animat(&[
        "run",
        f.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]));
    assert_eq!(run.len(), 3);
    assert_eq!(digests(&animat(&["inspect", dir.to_str().unwrap()])), run);
}

/// Threads and `mpirun -np 2` give the same per-island digests; a resume under mpirun equals
/// the uninterrupted run, from an MPI checkpoint and from a threads one; another rank count is
/// refused naming both counts.
#[cfg(feature = "mpi")]
#[test]
fn mpi_ranks_equal_threads() {
    let t = tempdir();
    let f = write_exp(t.path(), &text(2, "ring"));
    let f = f.to_str().unwrap();
    let d = |n: &str| t.path().join(n).display().to_string();
    let threads = digests(&animat(&["run", f, "--out", &d("threads")]));
    assert_eq!(threads.len(), 2);
    let ranks = digests(&mpirun(2, &["run", f, "--out", &d("mpi")]));
    assert_eq!(ranks, threads, "mpirun -np 2 against threads");
    assert_eq!(digests(&animat(&["inspect", &d("mpi")])), threads);

    // Interrupted at 13 under MPI, resumed under MPI.
    digests(&mpirun(
        2,
        &["run", f, "--out", &d("part"), "--generations", "13"],
    ));
    let resumed = digests(&mpirun(2, &["resume", &d("part"), "--generations", "30"]));
    assert_eq!(resumed, threads, "mpirun resume against uninterrupted");

    // A threads checkpoint resumed under MPI with the same count.
    digests(&animat(&[
        "run",
        f,
        "--out",
        &d("tpart"),
        "--generations",
        "13",
    ]));
    let resumed = digests(&mpirun(2, &["resume", &d("tpart"), "--generations", "30"]));
    assert_eq!(resumed, threads, "threads checkpoint resumed under mpirun");

    // Three ranks for a two-island run.
    let o = mpirun(3, &["resume", &d("tpart")]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("count = 2") && err.contains("3 ranks"),
        "names both counts: {err}"
    );
}
