//! The systems' registry and the experiment file's common header: the system is chosen by
//! `[problem] type`, tables of another system are refused, built configurations are validated,
//! and a run does not resume after a file it reads was edited.

mod common;

use animat::driver::Registry;
use animat::driver::experiment::Experiment;
use animat::driver::registry::field_names;
use animat::system::benchmarks::OneMaxGa;
use animat::system::ga::CrossoverSpec;
use animat::system::michigan::MazeMichigan;
use animat::system::pittsburgh::MazePittsburgh;
use animat::system::real::RastriginSystem;
use common::*;

#[test]
fn every_registered_system_has_a_shipped_experiment_and_distinct_kind() {
    let registry = Registry::builtin();
    let mut kinds: Vec<&str> = registry.entries().iter().map(|e| e.kind).collect();
    kinds.sort();
    kinds.dedup();
    // Systems of one kind are told apart by tables only each of them has.
    for k in &kinds {
        let variants: Vec<_> = registry.variants(k).collect();
        for v in &variants {
            let own = v
                .tables
                .iter()
                .filter(|t| variants.iter().filter(|w| w.tables.contains(t)).count() == 1)
                .count();
            assert!(
                variants.len() == 1 || own > 0,
                "`{k}`: a system with no table of its own"
            );
        }
    }
    let dir = root().join("experiments");
    let shipped: Vec<Experiment> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "toml").then(|| Experiment::load(&p).unwrap())
        })
        .collect();
    // Every system, each of a kind's too, has a shipped experiment: one whose tables are its.
    for entry in registry.entries() {
        assert!(
            shipped.iter().any(|e| e.kind() == entry.kind
                && e.system
                    .tables()
                    .keys()
                    .all(|t| entry.tables.contains(&t.as_str()))),
            "no shipped `{}` experiment with the tables {:?}",
            entry.kind,
            entry.tables
        );
    }
}

#[test]
fn the_system_is_chosen_by_type_not_by_which_tables_are_there() {
    let text = std::fs::read_to_string(root().join("experiments/maze-michigan.toml")).unwrap();
    // A Michigan file relabelled Pittsburgh: its [michigan] table is refused by name, not
    // silently used or ignored.
    let e = Experiment::parse(
        &text.replace("type = \"maze-michigan\"", "type = \"maze-pittsburgh\""),
        "m.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("m.toml") && e.contains("`michigan`") && e.contains("maze-pittsburgh"),
        "{e}"
    );
    // The old, implicit name is refused with the new names.
    let e = Experiment::parse(
        &text.replace("type = \"maze-michigan\"", "type = \"maze\""),
        "m.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("maze-pittsburgh") && e.contains("maze-michigan"),
        "{e}"
    );
    // A field of another system's [problem] is refused at its line.
    let onemax = std::fs::read_to_string(root().join("experiments/onemax.toml")).unwrap();
    let e = Experiment::parse(
        &onemax.replace("bits = 100", "bits = 100\ndims = 3"),
        "o.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("dims") && e.contains("line 11"), "{e}");
}

#[test]
fn field_names_lists_a_configs_tables() {
    assert_eq!(
        field_names::<animat::system::pittsburgh::PittsburghConfig>(),
        ["problem", "maze", "ga"]
    );
}

#[test]
fn build_validates_what_it_builds() {
    // A configuration changed in code, past the file's checks: build refuses it, never panics.
    let mut exp = shipped("onemax.toml");
    exp.config_mut::<OneMaxGa>().unwrap().ga.crossover = CrossoverSpec::Rules;
    let e = exp.build::<OneMaxGa>().err().expect("refused").to_string();
    assert!(e.contains("crossover"), "{e}");
    exp.config_mut::<OneMaxGa>().unwrap().ga.crossover = CrossoverSpec::Sbx {
        eta: 20.0,
        gene_rate: 0.5,
    };
    assert!(exp.build::<OneMaxGa>().is_err());
    exp.config_mut::<OneMaxGa>().unwrap().ga.population = 1;
    assert!(exp.build::<OneMaxGa>().is_err());
    // And the wrong system is named.
    let e = exp
        .build::<RastriginSystem>()
        .expect_err("refused")
        .to_string();
    assert!(e.contains("onemax") && e.contains("rastrigin"), "{e}");
    let mut maze = shipped("maze-pittsburgh.toml");
    maze.config_mut::<MazePittsburgh>().unwrap().maze.min_firing = f64::NAN;
    assert!(maze.build::<MazePittsburgh>().is_err());
    let mut mich = shipped("maze-michigan.toml");
    mich.config_mut::<MazeMichigan>().unwrap().michigan.elite = 1000;
    assert!(mich.build::<MazeMichigan>().is_err());
}

#[test]
fn a_run_does_not_resume_after_its_layout_was_edited() {
    let t = tempdir();
    let layout = t.path().join("maze.toml");
    std::fs::copy(root().join("arenas/layouts/cluttered.toml"), &layout).unwrap();
    let text = std::fs::read_to_string(root().join("experiments/maze-pittsburgh.toml"))
        .unwrap()
        .replace("../arenas/layouts/cluttered.toml", "maze.toml");
    let file = t.path().join("exp.toml");
    std::fs::write(&file, text).unwrap();
    let mut exp = Experiment::load(&file).unwrap();
    let c = exp.config_mut::<MazePittsburgh>().unwrap();
    c.maze.robot.steps = 200;
    c.ga.population = 8;
    let run = t.path().join("run");
    run_to(&exp, &run, 2, 1);
    // The same contents resume; edited contents are refused, naming the file.
    resume_to(&run, 3, 1);
    let edited = std::fs::read_to_string(&layout)
        .unwrap()
        .replace("size = 10.0", "size = 10.5");
    std::fs::write(&layout, edited).unwrap();
    let e = animat::driver::run::resume(
        &animat::driver::Registry::builtin(),
        &run,
        &animat::driver::run::RunOptions {
            generations: Some(4),
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("maze.toml") && e.contains("edited"), "{e}");
}

#[test]
fn drops_count_worsening_by_the_objective() {
    use animat::driver::seeds::worse_by;
    use animat::genomes::Objective;
    assert!(worse_by(Objective::Maximize, 1.0, 0.6, 0.3));
    assert!(!worse_by(Objective::Maximize, 1.0, 0.8, 0.3));
    // For a cost, a drop is a rise; a fall is an improvement.
    assert!(worse_by(Objective::Minimize, 10.0, 14.0, 0.3));
    assert!(!worse_by(Objective::Minimize, 10.0, 5.0, 0.3));
    // Negative scores: worse by a share of the magnitude.
    assert!(worse_by(Objective::Maximize, -1.0, -1.5, 0.3));
}

#[test]
fn a_course_robot_whose_sensors_do_not_fit_the_learner_is_refused() {
    let text = std::fs::read_to_string(root().join("experiments/obstacle-fql.toml")).unwrap();
    for angles in ["[45.0, -45.0]", "[60.0, 30.0, 0.0, -30.0]"] {
        let bad = text.replace("[45.0, 0.0, -45.0]", angles);
        assert_ne!(bad, text);
        let e = Experiment::parse(&bad, "fql.toml").unwrap_err().to_string();
        assert!(
            e.contains("fql.toml") && e.contains("robot.sensor_angles") && e.contains("line "),
            "{e}"
        );
    }
}
