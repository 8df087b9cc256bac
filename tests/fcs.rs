//! The Pittsburgh fuzzy classifier system in the maze: reproducible, resumable, and refusing bad
//! maze files.

mod common;

use animat::experiment::Experiment;
use animat::system::michigan::MazeMichigan;
use animat::system::pittsburgh::MazePittsburgh;
use common::*;

fn small() -> Experiment {
    let mut e = Experiment::load(&root().join("experiments/maze-pittsburgh.toml")).unwrap();
    let c = e.config_mut::<MazePittsburgh>().unwrap();
    c.maze.robot.steps = 300;
    c.ga.population = 16;
    e.checkpoint = animat::checkpoint::CheckpointPolicy::every(2, 3);
    e
}

#[test]
fn resume_and_thread_count_do_not_change_the_run() {
    let exp = small();
    let whole = tempdir();
    let reference = run_to(&exp, whole.path(), 7, 1);
    for threads in [2, 4] {
        let d = tempdir();
        assert_eq!(
            run_to(&exp, d.path(), 7, threads).digest,
            reference.digest,
            "{threads} threads"
        );
    }
    let part = tempdir();
    run_to(&exp, part.path(), 3, 2);
    let rest = resume_to(part.path(), 7, 1);
    assert_eq!(rest.digest, reference.digest);
    assert_eq!(logged_generations(part.path()), (0..=7).collect::<Vec<_>>());
    // The log carries the best rule set's size; the picture of its path is drawn.
    let log = animat::plot::read_log(part.path()).unwrap();
    assert!(log.iter().all(|v| {
        v["size"]
            .as_f64()
            .is_some_and(|s| (2.0..=40.0).contains(&s))
    }));
    assert!(part.path().join("path-best.png").exists());
}

#[test]
fn evolution_improves_on_random_rule_sets() {
    let mut exp = small();
    exp.config_mut::<MazePittsburgh>().unwrap().maze.robot.steps = 600;
    let d = tempdir();
    run_to(&exp, d.path(), 8, 2);
    let log = animat::plot::read_log(d.path()).unwrap();
    let (first, last) = (
        log[0]["mean"].as_f64().unwrap(),
        log[8]["mean"].as_f64().unwrap(),
    );
    assert!(last > first, "mean fitness {first} -> {last}");
}

#[test]
fn bad_maze_files_are_refused_naming_file_field_and_value() {
    let t = tempdir();
    let good = std::fs::read_to_string(root().join("arenas/layouts/cluttered.toml")).unwrap();
    let exp_text =
        std::fs::read_to_string(root().join("experiments/maze-pittsburgh.toml")).unwrap();
    let exp_file = t.path().join("exp.toml");
    std::fs::write(
        &exp_file,
        exp_text.replace("../arenas/layouts/cluttered.toml", "maze.toml"),
    )
    .unwrap();
    for (from, to, field, value) in [
        (
            "[6.5, 2.5, 7.0, 6.0]",
            "[6.5, 2.5, 10.5, 6.0]",
            "obstacles[4]",
            "10.5",
        ),
        (
            "start = [1.0, 9.0, -90.0]",
            "start = [2.7, 5.0, -90.0]",
            "start",
            "2.7",
        ),
        ("size = 10.0", "size = -10.0", "size", "-10"),
        ("goal = [9.0, 1.0]", "goal = [9.0, \"one\"]", "goal", "one"),
    ] {
        let bad = good.replace(from, to);
        assert_ne!(bad, good, "{from}");
        std::fs::write(t.path().join("maze.toml"), bad).unwrap();
        let e = Experiment::load(&exp_file).unwrap_err().to_string();
        assert!(
            e.contains("maze.toml") && e.contains(field) && e.contains(value),
            "{field}: {e}"
        );
    }
    std::fs::remove_file(t.path().join("maze.toml")).unwrap();
    let e = Experiment::load(&exp_file).unwrap_err().to_string();
    assert!(e.contains("maze.layout") && e.contains("maze.toml"), "{e}");
}

fn michigan() -> Experiment {
    let mut e = Experiment::load(&root().join("experiments/maze-michigan.toml")).unwrap();
    e.config_mut::<MazeMichigan>().unwrap().maze.robot.steps = 300;
    e.checkpoint = animat::checkpoint::CheckpointPolicy::every(5, 3);
    e
}

#[test]
fn michigan_resumes_exactly_at_any_thread_count() {
    let exp = michigan();
    assert_eq!(exp.kind(), "maze-michigan");
    let whole = tempdir();
    let reference = run_to(&exp, whole.path(), 30, 1);
    let part = tempdir();
    run_to(&exp, part.path(), 12, 2);
    assert_eq!(resume_to(part.path(), 30, 2).digest, reference.digest);
    assert_eq!(
        logged_generations(part.path()),
        (0..=30).collect::<Vec<_>>()
    );
    assert!(part.path().join("path-best.png").exists());
}

#[test]
fn corporations_stay_whole_and_bounded() {
    use animat::evolve::Evolver;
    let mut exp = michigan();
    let c = exp.config_mut::<MazeMichigan>().unwrap();
    c.maze.robot.steps = 2000;
    c.michigan.corporations = Some(animat::fcs::Corporations {
        link_rate: 1.0,
        max_size: 3,
    });
    let m = exp.build::<MazeMichigan>().unwrap();
    let mut rng = animat::rng::master(5);
    let (mut state, _) = m.init(&mut rng).unwrap();
    let mut seen = 0;
    for g in 1..=150 {
        m.step(&mut state, g, &mut rng).unwrap();
        assert_eq!(state.rules.len(), 40);
        let ids: Vec<u64> = state.rules.iter().map(|r| r.id).collect();
        // Every link joins two rules of the population, and no corporation outgrows its limit.
        assert!(
            state
                .links
                .iter()
                .all(|(a, b)| ids.contains(a) && ids.contains(b)),
            "dangling link at {g}"
        );
        let units = state.units();
        assert!(units.iter().all(|u| u.len() <= 3), "{units:?}");
        assert_eq!(units.iter().map(|u| u.len()).sum::<usize>(), 40);
        seen += units.iter().filter(|u| u.len() > 1).count();
    }
    assert!(seen > 0, "corporations were formed");
}

#[test]
fn bad_michigan_parameters_are_refused() {
    let text = std::fs::read_to_string(root().join("experiments/maze-michigan.toml")).unwrap();
    let t = tempdir();
    for (from, to, field) in [
        ("elite = 10", "elite = 40", "michigan.elite"),
        (
            "mutation_rate = 0.1",
            "mutation_rate = 1.1",
            "michigan.mutation_rate",
        ),
        (
            "credit = \"plain\"",
            "credit = { td = { decay = 1.0 } }",
            "michigan.credit",
        ),
    ] {
        let f = t.path().join("m.toml");
        std::fs::write(
            &f,
            text.replace(from, to).replace(
                "../arenas/layouts/cluttered.toml",
                &root()
                    .join("arenas/layouts/cluttered.toml")
                    .display()
                    .to_string(),
            ),
        )
        .unwrap();
        let e = Experiment::load(&f).unwrap_err().to_string();
        assert!(e.contains("m.toml") && e.contains(field), "{field}: {e}");
    }
}

#[test]
fn gathering_strong_rules_orders_parents_by_credit_and_stays_reproducible() {
    use animat::evolve::Breeder;
    let mut exp = small();
    exp.config_mut::<MazePittsburgh>()
        .unwrap()
        .maze
        .gather_strong_rules = true;
    let ga = exp.build::<MazePittsburgh>().unwrap();
    let task = ga.arena();
    let mut rng = animat::rng::master(9);
    // Crossover only moves rules between the two parents: together they keep every rule.
    let shape = exp.config::<MazePittsburgh>().unwrap().maze.shape();
    let breeder = animat::fcs::RuleBreeder {
        shape,
        crossover: animat::genomes::RuleCrossover {
            min_rules: shape.min_rules,
            max_rules: shape.max_rules,
        },
        mutation: animat::genomes::RuleMutation {
            shape,
            field_rate: 0.0,
            insert_rate: 0.0,
            delete_rate: 0.0,
        },
        gather: Some(std::sync::Arc::new(task.clone())),
    };
    // Each parent's rules ordered by their credit in an episode (strongest first, ties by
    // position): the order gathering must give them before the cut.
    let by_credit = |s: &animat::genomes::RuleSet| {
        let credit = task.credits(s, &mut animat::rng::worker(1)).unwrap();
        assert_eq!(credit.len(), s.rules.len());
        let mut order: Vec<usize> = (0..s.rules.len()).collect();
        order.sort_by(|&i, &j| credit[j].total_cmp(&credit[i]).then(i.cmp(&j)));
        order
            .into_iter()
            .map(|i| s.rules[i].clone())
            .collect::<Vec<_>>()
    };
    let mut reordered = 0;
    for _ in 0..20 {
        let (mut a, mut b) = (shape.random(&mut rng), shape.random(&mut rng));
        let (sa, sb) = (by_credit(&a), by_credit(&b));
        // Parents whose credit order is their own order cannot tell gathering from none.
        reordered += usize::from(sa != a.rules || sb != b.rules);
        let mut before: Vec<_> = a.rules.iter().chain(&b.rules).cloned().collect();
        breeder.crossover(&mut a, &mut b, &mut rng);
        let mut after: Vec<_> = a.rules.iter().chain(&b.rules).cloned().collect();
        before.sort_by(|x, y| x.fields.cmp(&y.fields));
        after.sort_by(|x, y| x.fields.cmp(&y.fields));
        assert_eq!(before, after, "crossover keeps every rule");
        // The children are `sa[..i] + sb[j..]` and `sb[..j] + sa[i..]` for some cuts i, j:
        // the parents were ordered by credit before they were cut.
        let cut = (0..=sa.len()).any(|i| {
            (0..=sb.len()).any(|j| {
                a.rules == [&sa[..i], &sb[j..]].concat() && b.rules == [&sb[..j], &sa[i..]].concat()
            })
        });
        assert!(cut, "children are cuts of the credit-ordered parents");
    }
    assert!(
        reordered >= 10,
        "{reordered} of 20 pairs were reordered by credit"
    );
    // And runs with it are the same at any thread count.
    let d1 = tempdir();
    let d2 = tempdir();
    assert_eq!(
        run_to(&exp, d1.path(), 4, 1).digest,
        run_to(&exp, d2.path(), 4, 2).digest
    );
}

#[test]
fn generality_counts_rules_held_so_bloat_does_not_pay() {
    use animat::fcs::Generality;
    let exp = small();
    let task = exp.build::<MazePittsburgh>().unwrap().arena().clone();
    let shape = exp.config::<MazePittsburgh>().unwrap().maze.shape();
    let mut rng = animat::rng::master(11);
    // A rule set with a rule that never fires; a copy of that rule changes nothing the robot
    // does (max aggregation of two equal rules), only the size of the set.
    let (set, idle) = loop {
        let s = shape.random(&mut rng);
        let ep = task
            .episode(&s, &mut animat::rng::worker(0), false)
            .unwrap();
        if let Some(k) = ep.fired.iter().position(|&n| n == 0) {
            break (s, k);
        }
    };
    let mut bloated = set.clone();
    bloated.rules.push(set.rules[idle].clone());
    let score = |t: &animat::fcs::MazeTask, s: &animat::genomes::RuleSet| {
        t.episode(s, &mut animat::rng::worker(0), true).unwrap()
    };
    let held = task
        .clone()
        .with_generality(Generality::Held, shape.max_rules);
    let (a, b) = (score(&held, &set), score(&held, &bloated));
    assert!(a.positions.len() > 1);
    assert_eq!(
        a.positions, b.positions,
        "the copy changes nothing the robot does"
    );
    let w = exp
        .config::<MazePittsburgh>()
        .unwrap()
        .maze
        .weights
        .generality;
    let expected = w / shape.max_rules as f64;
    assert!(
        (a.fitness - b.fitness - expected).abs() < 1e-12,
        "one more rule held costs {expected}: {} -> {}",
        a.fitness,
        b.fitness
    );
    // The earlier form paid for the idle copy.
    let fired = task
        .clone()
        .with_generality(Generality::Fired, shape.max_rules);
    assert!(score(&fired, &bloated).fitness > score(&fired, &set).fitness);
}
