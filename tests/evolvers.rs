//! CMA-ES and differential evolution as a GA run is: the same digest at any thread count with a
//! forced parallel split, resume (after a stop or a kill -9) equal to an uninterrupted run, the
//! evolver's own convergence as a stop, and the evolver tables refused when they clash.

mod common;

use animat::driver::experiment::Experiment;
use animat::evolve::batch::Split;
use animat::executor::Stopped;
use animat::system::real::{RastriginSystem, SphereSystem};
use common::*;

/// `exp` with its CMA-ES or DE table's split forced (every pool thread evaluates).
fn forced(exp: &Experiment) -> Experiment {
    let mut exp = exp.clone();
    if let Some(c) = exp.config_mut::<SphereSystem>() {
        c.cmaes.as_mut().expect("[cmaes]").split = Split::Always;
    } else {
        let c = exp.config_mut::<RastriginSystem>().expect("rastrigin");
        if let Some(cm) = c.cmaes.as_mut() {
            cm.split = Split::Always;
        }
        if let Some(de) = c.de.as_mut() {
            de.split = Split::Always;
        }
    }
    exp
}

/// IPOP on Rastrigin with loose `tolfun` and `tolx`, so that restarts come within about a
/// hundred generations.
fn quick_ipop() -> Experiment {
    let mut exp = shipped("rastrigin-ipop.toml");
    let c = exp.config_mut::<RastriginSystem>().unwrap();
    let cm = c.cmaes.as_mut().unwrap();
    cm.tol_fun = 0.1;
    cm.tol_x = Some(0.05);
    exp
}

/// The digest of `exp` run for `gens` generations in a pool of `threads`.
fn digest(exp: &Experiment, gens: u64, threads: usize) -> String {
    if let Ok(e) = exp.build::<SphereSystem>() {
        digest_in_pool(e, gens, threads, 1).0
    } else {
        digest_in_pool(exp.build::<RastriginSystem>().unwrap(), gens, threads, 1).0
    }
}

#[test]
fn forced_split_gives_one_digest_at_1_2_and_4_threads() {
    for (name, exp, gens) in [
        ("sphere-cmaes", shipped("sphere-cmaes.toml"), 60),
        ("rastrigin-ipop", quick_ipop(), 120),
        ("rastrigin-de", shipped("rastrigin-de.toml"), 30),
    ] {
        // Built and run without a folder: the split is part of the experiment's model, which a
        // run folder's state records.
        let auto = digest(&exp, gens, 2);
        for threads in [1, 2, 4] {
            assert_eq!(
                digest(&forced(&exp), gens, threads),
                auto,
                "{name}: forced split, {threads} threads"
            );
        }
    }
}

#[test]
fn resume_equals_uninterrupted_across_restarts() {
    let exp = quick_ipop();
    let wd = tempdir();
    let ipop = run_to(&exp, wd.path(), 300, 1).digest;
    // The run restarted at least twice by generation 300; it is stopped just before and just
    // after its first restart.
    let log = log_without_seconds(wd.path());
    let restarts: Vec<f64> = log
        .iter()
        .map(|l| l["restarts"].as_f64().unwrap())
        .collect();
    let first = restarts.iter().position(|&r| r >= 1.0).expect("a restart");
    assert!(restarts[300] >= 2.0 && first > 10, "{restarts:?}");
    for (name, exp, stop, gens) in [
        ("rastrigin-ipop", exp.clone(), first as u64 - 5, 300),
        ("rastrigin-ipop", exp.clone(), first as u64 + 5, 300),
        ("rastrigin-de", shipped("rastrigin-de.toml"), 17, 40),
    ] {
        let whole = if name == "rastrigin-ipop" {
            ipop.clone()
        } else {
            run_to(&exp, tempdir().path(), gens, 1).digest
        };
        for threads in [1, 2] {
            let part = tempdir();
            run_to(&exp, part.path(), stop, threads);
            let rest = resume_to(part.path(), gens, threads);
            assert_eq!(rest.resumed_from, Some(stop));
            assert_eq!(rest.digest, whole, "{name}: resumed at {threads} threads");
            assert_eq!(
                logged_generations(part.path()),
                (0..=gens).collect::<Vec<_>>()
            );
        }
    }
}

#[test]
fn cmaes_stops_when_it_has_converged() {
    let mut exp = shipped("sphere-cmaes.toml");
    exp.target = None;
    let d = tempdir();
    let s = run_to(&exp, d.path(), 5000, 1);
    assert_eq!(s.stopped, Stopped::Converged);
    assert!(
        s.generation < 5000 && s.best < 1e-12,
        "{} {}",
        s.generation,
        s.best
    );
    // Resuming a converged run does nothing more.
    let again = resume_to(d.path(), 6000, 1);
    assert_eq!((again.generation, again.digest), (s.generation, s.digest));
}

#[test]
fn kill_9_during_a_run_and_resume_gives_the_uninterrupted_digest() {
    // Without a target and with many restarts the run is long enough to be killed in the middle.
    let t = tempdir();
    for (file, table) in [
        ("rastrigin-ipop.toml", "cmaes"),
        ("rastrigin-de.toml", "de"),
    ] {
        let text = std::fs::read_to_string(root().join("experiments").join(file)).unwrap();
        let text = text
            .replace("target = 1e-8\n", "")
            .replace("[checkpoint]\n", "[checkpoint]\nevery_generations = 5\n");
        let path = t.path().join(file);
        std::fs::write(&path, text).unwrap();
        let dir = t.path().join(format!("{table}-run"));
        let fresh = t.path().join(format!("{table}-fresh"));
        let k = killed_and_resumed(&path, &dir, &fresh, 30, 12);
        assert!(k.at >= 5, "{table}: killed at {}", k.at);
        assert_eq!(
            field(&k.resumed, "digest"),
            field(&k.fresh, "digest"),
            "{table}"
        );
    }
}

#[test]
fn evolver_tables_are_refused_when_they_clash() {
    let (name, r) = load_changed("sphere-cmaes.toml", &[("[cmaes]", "[de]\n\n[cmaes]")]);
    let e = r.unwrap_err().to_string();
    assert!(
        e.contains(&name) && e.contains("exactly one evolver table") && e.contains("[de] (line"),
        "{e}"
    );
    let (_, r) = load_changed("sphere-cmaes.toml", &[("\n[cmaes]", "\n[nothing]")]);
    let e = r.unwrap_err().to_string();
    assert!(e.contains("nothing"), "{e}");
    let (_, r) = load_changed(
        "sphere-cmaes.toml",
        &[("[cmaes]\nmean = 3.0", "[cmaes]\nmean = [1.0, 2.0]")],
    );
    let e = r.unwrap_err().to_string();
    assert!(
        e.contains("cmaes.mean") && e.contains("2 values") && e.contains("line"),
        "{e}"
    );
    let (_, r) = load_changed("sphere-cmaes.toml", &[("sigma = 2.0", "sigma = -2.0")]);
    let e = r.unwrap_err().to_string();
    assert!(e.contains("cmaes.sigma") && e.contains("-2"), "{e}");
    let (_, r) = load_changed(
        "rastrigin-ipop.toml",
        &[(
            "[checkpoint]",
            "[islands]\ncount = 2\nevery = 10\nmigrants = 2\ntopology = \"ring\"\n\n[checkpoint]",
        )],
    );
    let e = r.unwrap_err().to_string();
    assert!(e.contains("[islands]") && e.contains("CMA-ES"), "{e}");
    // Built in code past the file's check, the run refuses it too.
    let cmaes = shipped("rastrigin-ipop.toml")
        .config::<RastriginSystem>()
        .unwrap()
        .cmaes
        .clone();
    let mut islands = shipped("rastrigin-islands.toml");
    let c = islands.config_mut::<RastriginSystem>().unwrap();
    c.ga = None;
    c.cmaes = cmaes;
    let t = tempdir();
    let e = animat::driver::run::start(
        &islands,
        t.path(),
        &animat::driver::run::RunOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("experiment.toml") && e.contains("CMA-ES"), "{e}");
    let (_, r) = load_changed("rastrigin-de.toml", &[("f = 0.5", "f = 3.0")]);
    let e = r.unwrap_err().to_string();
    assert!(e.contains("de.f") && e.contains('3'), "{e}");
    let (_, r) = load_changed("rastrigin-de.toml", &[("rand/1/bin\"", "rand/2/exp\"")]);
    let e = r.unwrap_err().to_string();
    assert!(e.contains("rand/2/exp") && e.contains("line"), "{e}");
    let (_, r) = load_changed("rastrigin-ipop.toml", &[("restarts = 9", "restarts = 61")]);
    let e = r.unwrap_err().to_string();
    assert!(e.contains("cmaes.restarts") && e.contains("61"), "{e}");
}

/// The best score of seed 1 after 100 generations, pinned bit for bit at 1 and 2 threads: any
/// change to the algorithms' arithmetic or draws shows here. The figures do not depend on the
/// machine or the C library (see the CMA-ES page).
#[test]
fn best_scores_are_pinned() {
    for (file, pinned) in [
        ("sphere-cmaes.toml", 0.000028195736250788875),
        ("rastrigin-ipop.toml", 18.980240224366838),
        ("rastrigin-de.toml", 11.360957200303076),
    ] {
        let exp = shipped(file);
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let (best, made) = pool
                .install(|| exp.system.runner(exp.seed, 100).and_then(|run| run()))
                .unwrap();
            assert_eq!(made, 100);
            assert_eq!(best.to_bits(), f64::to_bits(pinned), "{file}: {best}");
        }
    }
}
