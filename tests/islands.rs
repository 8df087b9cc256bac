//! The island model: migration, reproducibility, resume, refused counts, and (built with
//! `--features mpi`) the MPI transport under `mpirun -np 2` against the threads transport.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use animat::driver::experiment::Experiment;
use animat::driver::islands::{IslandSpec, Topology, migrate_all};
use animat::driver::run::{self, RunOptions};
use animat::prelude::*;
use common::*;

/// A OneMax GA of `bits` bits and `population` individuals, one-point crossover and bit flips
/// at `rate` (a macro: the GA's type names its closure).
macro_rules! onemax_ga {
    ($bits:expr, $population:expr, $rate:expr) => {{
        let bits: usize = $bits;
        Ga::new(
            GaParams {
                population: $population,
                ..GaParams::default()
            },
            OneMax::new(bits),
            Operators {
                init: move |r: &mut MasterRng| BitString::random(bits, r),
                crossover: OnePoint,
                mutation: BitFlip::new($rate),
            },
        )
        .unwrap()
    }};
}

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
fn same(
    a: &[animat::driver::islands::IslandEnd],
    b: &[animat::driver::islands::IslandEnd],
) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.same(y))
}

fn parse(text: &str) -> Experiment {
    Experiment::parse(text, "islands.toml").expect("experiment")
}

/// Why a resume of the run in `dir` fails.
fn resume_error(dir: &Path) -> String {
    run::resume(
        &animat::driver::Registry::builtin(),
        dir,
        &RunOptions::default(),
    )
    .unwrap_err()
    .to_string()
}

/// Asserts that a resume of the run in `dir` (2 islands on disk, 3 asked for, or the other
/// way round) is refused naming both counts.
fn refused_naming_2_and_3_islands(dir: &Path) {
    let err = resume_error(dir);
    assert!(
        err.contains("2 islands") && err.contains("3 islands"),
        "{err}"
    );
}

fn write_exp(dir: &Path, text: &str) -> std::path::PathBuf {
    let f = dir.join("islands.toml");
    std::fs::write(&f, text).unwrap();
    f
}

#[test]
fn migration_moves_exactly_m_individuals_along_the_ring() {
    let ga = onemax_ga!(64, 6, 1.0 / 64.0);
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
    let received = migrate_all(&ga, &spec, &mut states).unwrap();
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
    // The states of another number of islands are refused.
    let e = migrate_all(&ga, &spec, &mut states[..2]).unwrap_err();
    assert!(e.to_string().contains("count = 3"), "{e}");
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
    // Bit for bit: the final states are the same bytes but for the stored model (the island
    // run's names its [islands] table), their digests those of the same state.
    let state = |p: std::path::PathBuf| -> (String, Vec<u8>) {
        let v = animat::checkpoint::read(&p).unwrap();
        let (config, used): (String, usize) =
            bincode::serde::decode_from_slice(&v.payload, bincode::config::standard()).unwrap();
        (config, v.payload[used..].to_vec())
    };
    let name = animat::checkpoint::file_name(15);
    let (ca, sa) = state(t.path().join("a/islands/0/checkpoints").join(&name));
    let (cb, sb) = state(t.path().join("b/checkpoints").join(&name));
    assert_eq!(ca, one.model_toml().unwrap());
    assert_eq!(cb, plain.model_toml().unwrap());
    assert!(sa == sb, "the island's state differs from the plain GA's");
    // Both digests are of the island's state bytes, each with its own run's model.
    let mut bytes = animat::checkpoint::encode(&cb);
    bytes.extend_from_slice(&sa);
    assert_eq!(blake3::hash(&bytes).to_hex().to_string(), b.digest);
    assert_eq!(a.islands.len(), 1);
    let mut bytes = animat::checkpoint::encode(&ca);
    bytes.extend_from_slice(&sa);
    assert_eq!(
        blake3::hash(&bytes).to_hex().to_string(),
        a.islands[0].digest
    );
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
    let i = run::inspect(&animat::driver::Registry::builtin(), &part).unwrap();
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
    refused_naming_2_and_3_islands(&dir);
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
    // A registry of the system alone refuses it the same way, naming the line.
    let e = animat::driver::Registry::empty()
        .with::<animat::system::michigan::MazeMichigan>()
        .parse(&michigan, "m.toml", Some(&root().join("experiments")))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("m.toml") && e.contains("line") && e.contains("cannot run as islands"),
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
        err.contains("experiment.toml: field `islands.count` (line ")
            && err.contains(") = 2: ")
            && err.contains("3 ranks"),
        "names the file, the field, its line and both counts: {err}"
    );
}

#[test]
fn a_failed_checkpoint_round_leaves_the_previous_round_on_every_island() {
    let t = tempdir();
    let e = parse(&text(2, "ring").replace("keep = 2", "keep = 1"));
    let whole = run_to(&e, &t.path().join("whole"), 15, 1);
    let part = t.path().join("part");
    run_to(&e, &part, 5, 1);
    // Island 1 cannot write its checkpoint of generation 10 (its temporary file's name is a
    // folder): the round fails after island 0 wrote its own, as if the run crashed there.
    let block = part.join("islands/1/checkpoints/.ckpt-0000000010.bin.tmp");
    std::fs::create_dir(&block).unwrap();
    let opts = RunOptions {
        generations: Some(15),
        threads: Some(1),
        ..RunOptions::default()
    };
    run::resume(&animat::driver::Registry::builtin(), &part, &opts).unwrap_err();
    let ckpt = |i: usize, g: u64| {
        part.join(format!("islands/{i}/checkpoints"))
            .join(animat::checkpoint::file_name(g))
    };
    assert!(ckpt(0, 10).exists());
    assert!(
        ckpt(0, 5).exists() && ckpt(1, 5).exists(),
        "generation 5 is kept until every island has written 10"
    );
    std::fs::remove_dir(&block).unwrap();
    let r = resume_to(&part, 15, 1);
    assert_eq!(r.resumed_from, Some(5));
    assert!(same(&r.islands, &whole.islands));
    // After complete rounds, keep = 1 holds on every island.
    for i in 0..2 {
        let list =
            animat::checkpoint::list(&part.join(format!("islands/{i}/checkpoints"))).unwrap();
        assert_eq!(
            list.iter().map(|c| c.0).collect::<Vec<_>>(),
            vec![15],
            "island {i}"
        );
    }
}

#[test]
fn a_run_stopped_before_its_first_checkpoint_round_resumes_from_its_start() {
    let t = tempdir();
    let dir = t.path().join("r");
    let whole = run_to(&parse(&text(3, "ring")), &dir, 4, 1);
    // A crash in the first round: island 2 never wrote a checkpoint (islands 0 and 1 did).
    let ckpts = dir.join("islands/2/checkpoints");
    for (_, p) in animat::checkpoint::list(&ckpts).unwrap() {
        std::fs::remove_file(p).unwrap();
    }
    let again = resume_to(&dir, 4, 2);
    assert_eq!(again.resumed_from, Some(0));
    assert_eq!(again.digest, whole.digest);
    assert!(same(&again.islands, &whole.islands));
    // No island folder at all (killed before any was made): from the start too.
    std::fs::remove_dir_all(dir.join("islands")).unwrap();
    assert_eq!(resume_to(&dir, 4, 1).digest, whole.digest);
    // A missing island folder is a count mismatch, naming both counts.
    std::fs::remove_dir_all(dir.join("islands/2")).unwrap();
    refused_naming_2_and_3_islands(&dir);
}

/// More islands than the threads transport holds: refused when the experiment file is loaded
/// (to run it, as `run`, `seeds` and `compare` do), naming the user's file, the field, its line
/// and the value; one built in code is still refused when it starts, naming the run's copy.
#[test]
fn the_threads_transport_refuses_more_islands_than_it_can_hold() {
    let t = tempdir();
    let n = animat::driver::islands::MAX_THREAD_ISLANDS + 1;
    let f = write_exp(t.path(), &text(n, "ring"));
    let e = animat::driver::Registry::builtin()
        .load(&f)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(&format!("{}: ", f.display()))
            && e.contains(&format!("field `islands.count` (line 16) = {n}"))
            && e.contains("mpirun"),
        "{e}"
    );
    let e2 = Experiment::load(&f).unwrap_err().to_string();
    assert_eq!(e2, e);
    let e3 = run::load_to_run(&animat::driver::Registry::builtin(), &f)
        .unwrap_err()
        .to_string();
    assert_eq!(e3, e);
    // The CLI says the same before it makes the run folder.
    let out = t.path().join("r-cli");
    let o = animat(&["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&e), "{err}");
    assert!(!out.exists(), "nothing written");
    // At the bound, the file loads.
    let at = write_exp(
        t.path(),
        &text(animat::driver::islands::MAX_THREAD_ISLANDS, "ring"),
    );
    Experiment::load(&at).unwrap();
    // Built in code (parsed, not loaded from a file): refused as it starts.
    let e = run::start(
        &parse(&text(n, "ring")),
        &t.path().join("r"),
        &RunOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("experiment.toml")
            && e.contains(&format!("islands.count` = {n}"))
            && e.contains("mpirun"),
        "{e}"
    );
}

#[test]
fn seeds_past_the_largest_are_refused_naming_the_options() {
    let t = tempdir();
    let f = root().join("experiments/onemax.toml");
    let o = animat(&[
        "seeds",
        f.to_str().unwrap(),
        "--first",
        &u64::MAX.to_string(),
        "--seeds",
        "2",
        "--out",
        t.path().join("s").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("--first {} --seeds 2", u64::MAX)),
        "{err}"
    );
}

/// What `animat ARGS` says on stderr started as two ranks (under `mpirun -np 2`; without the
/// `mpi` feature the launcher's environment is enough), asserting that it fails.
fn refused_under_two_ranks(args: &[&str]) -> String {
    #[cfg(feature = "mpi")]
    let o = mpirun(2, args);
    #[cfg(not(feature = "mpi"))]
    let o = Command::new(env!("CARGO_BIN_EXE_animat"))
        .env("OMPI_COMM_WORLD_SIZE", "2")
        .args(args)
        .output()
        .unwrap();
    assert!(!o.status.success());
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A run that is not islands, started as several ranks: refused before any work, naming the
/// file and the rank count (without the `mpi` feature the launcher's environment is enough).
#[test]
fn a_plain_run_under_several_ranks_is_refused() {
    let t = tempdir();
    let f = root().join("experiments/onemax.toml");
    let f = f.to_str().unwrap();
    let out = t.path().join("r");
    let args = [
        "run",
        f,
        "--out",
        out.to_str().unwrap(),
        "--generations",
        "3",
    ];
    let err = refused_under_two_ranks(&args);
    assert!(
        err.contains("onemax.toml") && err.contains("2 ranks"),
        "{err}"
    );
    assert!(
        !out.join("checkpoints").exists()
            || animat::checkpoint::list(&out.join("checkpoints"))
                .unwrap()
                .is_empty()
    );
}

/// A resume of a run that is not islands, started as several ranks: refused as a run is,
/// naming the run's experiment file and the rank count, before any generation.
#[test]
fn a_plain_resume_under_several_ranks_is_refused() {
    let t = tempdir();
    let f = root().join("experiments/onemax.toml");
    let out = t.path().join("r");
    let out = out.to_str().unwrap();
    let o = animat(&[
        "run",
        f.to_str().unwrap(),
        "--out",
        out,
        "--generations",
        "3",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let args = ["resume", out, "--generations", "6"];
    let err = refused_under_two_ranks(&args);
    assert!(
        err.contains("r/experiment.toml") && err.contains("2 ranks"),
        "{err}"
    );
    assert_eq!(
        logged_generations(Path::new(out)),
        (0..=3).collect::<Vec<_>>()
    );
}

/// Ranks in one process, for tests: each a thread running its own island, the all-gather
/// through shared slots and a barrier (what `MPI_Allgatherv` does between processes).
struct Ranks {
    rank: usize,
    shared: std::sync::Arc<(std::sync::Mutex<Vec<Vec<u8>>>, std::sync::Barrier)>,
}

impl animat::driver::islands::Transport for Ranks {
    fn count(&self) -> usize {
        self.shared.0.lock().unwrap().len()
    }
    fn local(&self) -> std::ops::Range<usize> {
        self.rank..self.rank + 1
    }
    fn all_gather(&self, local: Vec<Vec<u8>>) -> animat::Result<Vec<Vec<u8>>> {
        let (slots, barrier) = &*self.shared;
        slots.lock().unwrap()[self.rank] = local.concat();
        barrier.wait();
        let all = slots.lock().unwrap().clone();
        barrier.wait();
        Ok(all)
    }
    fn describe(&self) -> String {
        format!("{} test ranks", self.count())
    }
}

/// Runs a two-island OneMax run in `dir` as two ranks; each rank's result (or `None` for a
/// rank still waiting after two minutes: a hang).
fn two_ranks(dir: &Path) -> Vec<Option<animat::Result<run::Summary>>> {
    let text = r#"
name = "ranks-test"
seed = 3
generations = 12

[problem]
type = "onemax"
bits = 32

[ga]
population = 10
crossover = { type = "one-point" }
mutation = { type = "bit-flip", rate = 0.03 }

[islands]
count = 2
every = 2
migrants = 1

[checkpoint]
every_generations = 5
keep = 1
"#;
    let exp = parse(text);
    let shared = std::sync::Arc::new((
        std::sync::Mutex::new(vec![Vec::new(); 2]),
        std::sync::Barrier::new(2),
    ));
    let mut rx = Vec::new();
    for rank in 0..2 {
        let (tx, r) = std::sync::mpsc::channel();
        let (exp, dir, shared) = (exp.clone(), dir.to_owned(), shared.clone());
        std::thread::spawn(move || {
            let ga = onemax_ga!(32, 10, 0.03);
            let t = Ranks { rank, shared };
            let opts = RunOptions {
                threads: Some(1),
                ..RunOptions::default()
            };
            let _ = tx.send(animat::driver::islands::drive_on(
                ga, &exp, &dir, false, &opts, &t,
            ));
        });
        rx.push(r);
    }
    rx.iter()
        .map(|r| r.recv_timeout(std::time::Duration::from_secs(120)).ok())
        .collect()
}

/// Asserts that rank 0 returned (did not wait for rank 1 forever) with rank 1's failure.
fn rank_0_names_rank_1(r: &[Option<animat::Result<run::Summary>>]) {
    let e0 = r[0]
        .as_ref()
        .expect("rank 0 returned")
        .as_ref()
        .unwrap_err();
    assert!(
        e0.to_string().contains("island 1 (MPI rank 1) failed"),
        "{e0}"
    );
}

#[test]
fn an_error_on_one_rank_stops_every_rank_naming_it() {
    let t = tempdir();
    // Both ranks run when nothing fails.
    let ok = two_ranks(&t.path().join("ok"));
    assert!(ok.iter().all(|r| matches!(r, Some(Ok(_)))), "{ok:?}");

    // Rank 1 cannot prepare its island folder (a file is in its place).
    let dir = t.path().join("folder");
    std::fs::create_dir_all(dir.join("islands")).unwrap();
    std::fs::write(dir.join("islands/1"), b"").unwrap();
    let r = two_ranks(&dir);
    rank_0_names_rank_1(&r);
    let e1 = r[1]
        .as_ref()
        .expect("rank 1 returned")
        .as_ref()
        .unwrap_err();
    assert!(e1.to_string().contains("islands/1"), "{e1}");

    // Rank 1 cannot write its checkpoint of generation 5, in the middle of the run.
    let dir = t.path().join("ckpt");
    let ckpts = dir.join("islands/1/checkpoints");
    std::fs::create_dir_all(ckpts.join(".ckpt-0000000005.bin.tmp")).unwrap();
    let r = two_ranks(&dir);
    rank_0_names_rank_1(&r);
    assert!(r[1].as_ref().expect("rank 1 returned").is_err());
}
