//! The Pittsburgh rule sets evolved by NSGA-II (`maze-pittsburgh` with `[nsga2]`): a front of
//! controllers from one rule to many, the same run at any thread count and through resume, and
//! the experiment's tables chosen and checked by name.

mod common;

use animat::driver::experiment::Experiment;
use animat::evolve::batch::Split;
use animat::fuzzy::FuzzySystem;
use animat::system::pittsburgh::{MazePittsburgh, MazePittsburghNsga2};
use common::*;

const FILE: &str = "maze-pittsburgh-nsga2.toml";

/// The shipped experiment made small: population 12, episodes of 300 steps.
fn small() -> Experiment {
    let mut e = shipped(FILE);
    let c = e
        .config_mut::<MazePittsburghNsga2>()
        .expect("the NSGA-II system");
    c.nsga2.population = 12;
    c.maze.robot.steps = 300;
    e.checkpoint.every_generations = 2;
    e
}

#[test]
fn the_shipped_run_ends_with_a_front_from_one_rule_to_many() {
    let exp = shipped(FILE);
    assert!(exp.config::<MazePittsburgh>().is_none());
    let dir = tempdir();
    run_to(&exp, dir.path(), 40, 2);
    animat::driver::run::pictures(&animat::driver::Registry::builtin(), dir.path())
        .expect("pictures");
    let text = std::fs::read_to_string(dir.path().join("front.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["objectives"], serde_json::json!(["score", "rules"]));
    let front: Vec<(f64, f64, u64)> = v["front"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            let o = m["objectives"].as_array().unwrap();
            (
                o[0].as_f64().unwrap(),
                o[1].as_f64().unwrap(),
                m["rules"].as_u64().unwrap(),
            )
        })
        .collect();
    assert!(front.len() >= 5, "{front:?}");
    for (i, a) in front.iter().enumerate() {
        assert_eq!(a.1, a.2 as f64, "the objective is the rule count");
        for b in &front[i + 1..] {
            // Distinct, and neither dominates the other: more rules only for a better score.
            assert!(a.1 != b.1, "two points with {} rules: {front:?}", a.1);
            assert_eq!(a.1 < b.1, a.0 < b.0, "{a:?} and {b:?} in one front");
        }
    }
    let fewest = front.iter().map(|m| m.2).min().unwrap();
    let most = front.iter().map(|m| m.2).max().unwrap();
    assert_eq!(fewest, 1, "{front:?}");
    assert!(most >= 5, "{front:?}");
    // The ends as controllers that read back with their rules, and their paths.
    for (name, rules) in [("best", most), ("smallest", fewest)] {
        let fll = dir.path().join(format!("front-{name}.fll"));
        let sys = FuzzySystem::from_fll(&std::fs::read_to_string(&fll).unwrap(), "end").unwrap();
        assert_eq!(sys.rules.len() as u64, rules, "{name}");
        assert!(dir.path().join(format!("path-front-{name}.png")).exists());
    }
    assert!(dir.path().join("front.png").exists());
}

#[test]
fn forced_split_gives_one_digest_at_1_2_and_4_threads_and_resume_gives_it_too() {
    let mut forced = small();
    forced
        .config_mut::<MazePittsburghNsga2>()
        .unwrap()
        .nsga2
        .split = Split::Always;
    let mut digests = Vec::new();
    let forced_dir = tempdir();
    for threads in [1, 2, 4] {
        let dir = tempdir();
        digests.push(run_to(&forced, dir.path(), 5, threads).digest);
        if threads == 4 {
            std::fs::rename(
                dir.path().join("log.jsonl"),
                forced_dir.path().join("log.jsonl"),
            )
            .unwrap();
        }
    }
    assert_eq!(digests[0], digests[1]);
    assert_eq!(digests[0], digests[2]);
    let exp = small();
    let whole = tempdir();
    let uninterrupted = run_to(&exp, whole.path(), 5, 2).digest;
    // The split never changes a result (the digests differ: the experiment is part of it).
    assert_eq!(
        log_without_seconds(forced_dir.path()),
        log_without_seconds(whole.path())
    );
    let parts = tempdir();
    run_to(&exp, parts.path(), 2, 1);
    assert_eq!(resume_to(parts.path(), 5, 2).digest, uninterrupted);
    assert_eq!(
        log_without_seconds(parts.path()),
        log_without_seconds(whole.path())
    );
}

#[test]
fn copies_wait_so_the_population_holds_more_distinct_points() {
    // The same run with copies kept as Deb's algorithm keeps them: its final population holds
    // fewer distinct points (copies of a few points of the front crowd out the rest).
    let distinct_points = |distinct: bool| {
        let mut e = small();
        let c = e.config_mut::<MazePittsburghNsga2>().unwrap();
        c.nsga2.distinct = distinct;
        c.nsga2.population = 30;
        let mut exec = animat::Executor::new(e.build::<MazePittsburghNsga2>().unwrap()).terminate(
            animat::Termination {
                generations: Some(15),
                target: None,
            },
        );
        let state = exec.run(exec.init(3, "").unwrap()).unwrap();
        let pop = &state.evolver;
        let mut rows: Vec<Vec<u64>> = (0..pop.genomes.len())
            .map(|i| pop.objectives_of(i).iter().map(|x| x.to_bits()).collect())
            .collect();
        rows.sort();
        rows.dedup();
        // With copies last, the first front holds no two equal points.
        if distinct {
            let front = pop.first_front();
            let mut points: Vec<Vec<u64>> = front
                .iter()
                .map(|&i| pop.objectives_of(i).iter().map(|x| x.to_bits()).collect())
                .collect();
            points.sort();
            points.dedup();
            assert_eq!(points.len(), front.len());
        }
        rows.len()
    };
    let with = distinct_points(true);
    let without = distinct_points(false);
    assert!(with > without, "distinct {with}, with copies {without}");
}

#[test]
fn the_tables_choose_the_system_and_bad_ones_are_refused_by_name() {
    // Both evolvers' tables, or neither: refused naming them and their lines.
    let ga = "[ga]\npopulation = 50\nselection = { type = \"tournament\", size = 3 }\n\
              crossover = { type = \"rules\" }\n\
              mutation = { type = \"rules\", field_rate = 0.02, insert_rate = 0.1, delete_rate = 0.1 }\n\n[checkpoint]";
    let (name, both) = load_changed(FILE, &[("[checkpoint]", ga)]);
    let e = both.unwrap_err().to_string();
    assert!(
        e.contains(&name) && e.contains("[ga] (line") && e.contains("[nsga2] (line"),
        "{e}"
    );
    // A table of no system of the kind: named, with every system's tables.
    let (name, unknown) = load_changed(FILE, &[("[nsga2]", "[unused]")]);
    let e = unknown.unwrap_err().to_string();
    assert!(
        e.contains(&name) && e.contains("`unused` (line") && e.contains("ga, nsga2"),
        "{e}"
    );
    let text = std::fs::read_to_string(root().join("experiments").join(FILE)).unwrap();
    let (head, tail) = text.split_once("[nsga2]").unwrap();
    let neither = format!("{head}{}", &tail[tail.find("[checkpoint]").unwrap()..]);
    let e = Experiment::parse(&neither, "neither.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("neither.toml") && e.contains("[ga], [nsga2]") && e.contains("none"),
        "{e}"
    );
    for (from, to, field) in [
        (
            "objectives = [\"score\", \"rules\"]",
            "objectives = [\"rules\", \"terms\"]",
            "objectives",
        ),
        (
            "objectives = [\"score\", \"rules\"]",
            "objectives = [\"score\", \"score\"]",
            "objectives",
        ),
        (
            "objectives = [\"score\", \"rules\"]",
            "objectives = [\"score\"]",
            "objectives",
        ),
        (
            "# reference = [0.0, 41.0]",
            "reference = [0.0]",
            "reference",
        ),
        (
            "# reference = [0.0, 41.0]",
            "reference = [0.0, 0.0]",
            "reference",
        ),
        ("population = 50", "population = 1", "population"),
        (
            "field_rate = 0.02",
            "field_rate = 1.5",
            "mutation.field_rate",
        ),
        (
            "type = \"rules\", field_rate",
            "type = \"gaussian\", sigma = 0.1, field",
            "mutation",
        ),
    ] {
        let (name, got) = load_changed(FILE, &[(from, to)]);
        let e = got.map(|_| ()).unwrap_err().to_string();
        assert!(
            e.contains(&name) && e.contains(field) && e.contains("line"),
            "{to}: {e}"
        );
    }
    // NSGA-II sends no migrants: [islands] is refused.
    let (_, islands) = load_changed(
        FILE,
        &[(
            "[checkpoint]",
            "[islands]\ncount = 2\nevery = 5\nmigrants = 1\n\n[checkpoint]",
        )],
    );
    let e = islands.unwrap_err().to_string();
    assert!(
        e.contains("[islands]") && e.contains("cannot run as islands"),
        "{e}"
    );
}
