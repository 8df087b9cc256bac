//! The Pittsburgh fuzzy classifier system in the maze: reproducible, resumable, and refusing bad
//! maze files.

mod common;

use animat::driver::experiment::Experiment;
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
    // Scored as one unit, corporations last (with the mean they die out by generation 150).
    c.michigan.corporations = corporations(1.0, 3, "sum", "sequence");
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
    // Then, with no new links and children equal to their parents (no mutation, no crossover),
    // every corporation of a generation is one of the previous generation's kept whole (the
    // same rules) or a whole copy of one (new rules, made one after the other, equal to its
    // members in order, with as many links), and a corporation is kept whole or not at all.
    let c = exp.config_mut::<MazeMichigan>().unwrap();
    c.michigan.corporations = corporations(0.0, 3, "sum", "sequence");
    c.michigan.mutation_rate = 0.0;
    c.michigan.crossover_rate = 0.0;
    // An odd elite, so that keeping part of a corporation would be possible.
    c.michigan.elite = 9;
    let copier = exp.build::<MazeMichigan>().unwrap();
    let (mut kept, mut copied) = (0, 0);
    for g in 151..=190 {
        let old = state.clone();
        copier.step(&mut state, g, &mut rng).unwrap();
        let old_units: Vec<Vec<u64>> = old
            .units()
            .into_iter()
            .map(|u| u.iter().map(|&i| old.rules[i].id).collect())
            .collect();
        let links_within = |s: &animat::fcs::MichiganState, ids: &[u64]| {
            s.links
                .iter()
                .filter(|(a, b)| ids.contains(a) && ids.contains(b))
                .count()
        };
        for u in state.units().into_iter().filter(|u| u.len() > 1) {
            let mut ids: Vec<u64> = u.iter().map(|&i| state.rules[i].id).collect();
            ids.sort_unstable();
            let fresh = ids.iter().filter(|&&id| id >= old.next_id).count();
            if fresh == 0 {
                assert!(
                    old_units.iter().any(|o| {
                        let mut o = o.clone();
                        o.sort_unstable();
                        o == ids
                    }),
                    "generation {g}: {ids:?} was not a corporation"
                );
                kept += 1;
                continue;
            }
            assert_eq!(
                fresh,
                ids.len(),
                "generation {g}: {ids:?} mixes old and new"
            );
            assert_eq!(ids[ids.len() - 1] - ids[0] + 1, ids.len() as u64, "{ids:?}");
            let rules: Vec<_> = ids
                .iter()
                .map(|id| &state.rules.iter().find(|r| r.id == *id).unwrap().rule)
                .collect();
            let source = old.units().into_iter().find(|o| {
                o.len() == ids.len() && o.iter().zip(&rules).all(|(&i, r)| &old.rules[i].rule == *r)
            });
            let source = source.unwrap_or_else(|| panic!("generation {g}: {ids:?} copies none"));
            let source_ids: Vec<u64> = source.iter().map(|&i| old.rules[i].id).collect();
            assert_eq!(
                links_within(&state, &ids),
                links_within(&old, &source_ids),
                "generation {g}: links of the copy {ids:?}"
            );
            copied += 1;
        }
        for o in old_units.iter().filter(|o| o.len() > 1) {
            let present = o
                .iter()
                .filter(|id| state.rules.iter().any(|r| r.id == **id))
                .count();
            assert!(
                present == 0 || present == o.len(),
                "generation {g}: {o:?} split"
            );
        }
    }
    assert!(kept > 0 && copied > 0, "kept {kept}, copied {copied}");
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

/// Corporations of the given settings, through the experiment file's own names.
fn corporations(
    link_rate: f64,
    max_size: usize,
    score: &str,
    link: &str,
) -> Option<animat::fcs::Corporations> {
    Some(
        serde_json::from_value(serde_json::json!({
            "link_rate": link_rate,
            "max_size": max_size,
            "score": score,
            "link": link,
        }))
        .unwrap(),
    )
}

fn michigan_accuracy() -> Experiment {
    let mut e = Experiment::load(&root().join("experiments/maze-michigan-accuracy.toml")).unwrap();
    e.config_mut::<MazeMichigan>().unwrap().maze.robot.steps = 300;
    e
}

#[test]
fn michigan_accuracy_needs_experience_to_be_a_parent_or_elite() {
    use animat::evolve::Evolver;
    let exp = michigan_accuracy();
    let theta = exp
        .config::<MazeMichigan>()
        .unwrap()
        .michigan
        .accuracy
        .unwrap()
        .theta;
    assert_eq!(theta, 5, "the documented default");
    let m = exp.build::<MazeMichigan>().unwrap();
    let mut rng = animat::rng::master(3);
    let (mut state, _) = m.init(&mut rng).unwrap();
    for r in &mut state.rules {
        r.experience = theta;
    }
    // A rule with a high (inherited, never tested) fitness but too little experience is
    // neither kept nor a parent; with enough experience it is the best of both.
    state.rules[7].fitness = 1e6;
    state.rules[7].experience = theta - 1;
    let plan = m.plan(&state);
    assert_eq!(plan.units[0], vec![7], "ranked by fitness");
    assert!(!plan.elite.contains(&7), "{:?}", plan.elite);
    assert!(plan.parents.iter().all(|u| !u.contains(&7)));
    assert_eq!(plan.elite.len(), 10);
    state.rules[7].experience = theta;
    let plan = m.plan(&state);
    assert_eq!(plan.elite[0], 7);
    assert_eq!(plan.parents[0], vec![7]);
    // Right after the first episode no rule has the experience: nothing is a parent.
    let (state, _) = m.init(&mut rng).unwrap();
    assert!(state.rules.iter().all(|r| r.experience <= 1));
    let plan = m.plan(&state);
    assert!(plan.elite.is_empty() && plan.parents.is_empty());
}

#[test]
fn michigan_accuracy_moves_fitness_only_with_experience() {
    use animat::evolve::Evolver;
    let exp = michigan_accuracy();
    let a = exp
        .config::<MazeMichigan>()
        .unwrap()
        .michigan
        .accuracy
        .unwrap();
    let m = exp.build::<MazeMichigan>().unwrap();
    let mut rng = animat::rng::master(4);
    let (mut state, _) = m.init(&mut rng).unwrap();
    let mut children = 0;
    for g in 1..=40 {
        let old = state.clone();
        let plan = m.plan(&old);
        let top = old.rules.iter().map(|r| r.fitness).fold(0.0, f64::max);
        m.step(&mut state, g, &mut rng).unwrap();
        assert_eq!(state.rules.len(), 40);
        // Steady state: `offspring` rules are replaced, the elite is never among them.
        let new: Vec<_> = state.rules.iter().filter(|r| r.id >= old.next_id).collect();
        assert_eq!(new.len(), a.offspring, "generation {g}");
        for &i in &plan.elite {
            assert!(state.rules.iter().any(|r| r.id == old.rules[i].id));
        }
        for r in &state.rules {
            let fired = r.strength > 0.0;
            match old.rules.iter().find(|o| o.id == r.id) {
                Some(o) => {
                    assert_eq!(r.experience, o.experience + fired as u64);
                    if !fired {
                        // No experience, no change.
                        assert_eq!(
                            (r.fitness, r.prediction, r.error),
                            (o.fitness, o.prediction, o.error)
                        );
                    }
                }
                None => {
                    children += 1;
                    assert_eq!(r.experience, fired as u64);
                    if !fired {
                        // A child starts at a tenth of its parents' fitness (or XCS's initial
                        // 0.01 when no rule could be a parent yet).
                        assert!(
                            r.fitness <= (0.1 * top).max(0.01) + 1e-12,
                            "generation {g}: child fitness {} against best {top}",
                            r.fitness
                        );
                    }
                }
            }
        }
    }
    assert_eq!(children, 40 * a.offspring);
}

#[test]
fn michigan_deletion_vote_follows_xcs() {
    use animat::evolve::Evolver;
    let exp = michigan_accuracy();
    let a = exp
        .config::<MazeMichigan>()
        .unwrap()
        .michigan
        .accuracy
        .unwrap();
    assert_eq!((a.theta_del, a.delta, a.offspring), (20, 0.1, 4));
    let m = exp.build::<MazeMichigan>().unwrap();
    let (state, _) = m.init(&mut animat::rng::master(2)).unwrap();
    let mut r = state.rules[0].clone();
    r.set_size = 6.0;
    r.fitness = 0.001;
    // Inexperienced: the vote is the set size whatever the fitness.
    r.experience = 20;
    assert_eq!(a.deletion_vote(&r, 1.0), 6.0);
    // Experienced and below a tenth of the mean: raised by mean / fitness.
    r.experience = 21;
    assert!((a.deletion_vote(&r, 1.0) - 6000.0).abs() < 1e-6);
    // A fitness of 0 gives a large but finite vote.
    r.fitness = 0.0;
    let v = a.deletion_vote(&r, 1.0);
    assert!(v.is_finite() && v > 6000.0, "{v}");
    // Experienced and fit enough: the set size again.
    r.fitness = 0.2;
    assert_eq!(a.deletion_vote(&r, 1.0), 6.0);
}

#[test]
fn corporations_scored_by_sum_rank_as_one_unit() {
    use animat::evolve::Evolver;
    let mut exp = michigan();
    let mut plans = Vec::new();
    for score in ["mean", "sum"] {
        exp.config_mut::<MazeMichigan>()
            .unwrap()
            .michigan
            .corporations = corporations(0.2, 4, score, "sequence");
        let m = exp.build::<MazeMichigan>().unwrap();
        let (mut state, _) = m.init(&mut animat::rng::master(6)).unwrap();
        for r in &mut state.rules {
            r.fitness = 0.0;
        }
        // A corporation of three rules of fitness 1 against a single rule of fitness 2.
        for i in 0..3 {
            state.rules[i].fitness = 1.0;
        }
        state.rules[3].fitness = 2.0;
        let ids: Vec<u64> = state.rules.iter().map(|r| r.id).collect();
        state.links = vec![(ids[0], ids[1]), (ids[1], ids[2])];
        assert_eq!(
            m.unit_fitness(&state, &[0, 1, 2]),
            if score == "sum" { 3.0 } else { 1.0 }
        );
        plans.push(m.plan(&state));
    }
    assert_eq!(plans[0].units[..2], [vec![3], vec![0, 1, 2]]);
    assert_eq!(plans[1].units[..2], [vec![0, 1, 2], vec![3]]);
    assert_eq!(plans[1].elite[..4], [0, 1, 2, 3]);
}

#[test]
fn corporations_linked_by_credit_join_rules_that_both_earned() {
    use animat::evolve::Evolver;
    let mut exp = michigan();
    let mut picks = Vec::new();
    for link in ["sequence", "credit"] {
        exp.config_mut::<MazeMichigan>()
            .unwrap()
            .michigan
            .corporations = corporations(1.0, 4, "mean", link);
        let m = exp.build::<MazeMichigan>().unwrap();
        let (mut state, _) = m.init(&mut animat::rng::master(6)).unwrap();
        for (i, r) in state.rules.iter_mut().enumerate() {
            r.credit = if i == 1 { -0.5 } else { 0.5 };
        }
        state.rules[5].credit = 0.0;
        // (0, 1) followed each other most, but rule 1 lost; (4, 5) next, but rule 5 earned
        // nothing; (2, 3) both earned.
        let transitions = [((0, 1), 9), ((4, 5), 7), ((2, 3), 5), ((6, 7), 5)]
            .into_iter()
            .collect();
        picks.push(m.link_candidate(&state, &transitions));
    }
    assert_eq!(picks, [Some((0, 1)), Some((2, 3))]);
}

#[test]
fn michigan_in_investigative_mode_scores_the_distance_travelled() {
    use animat::evolve::Evolver;
    for name in [
        "maze-michigan-investigate.toml",
        "maze-michigan-investigate-td.toml",
        "maze-michigan-investigate-accuracy.toml",
        "maze-michigan-investigate-corporations.toml",
    ] {
        let mut exp = Experiment::load(&root().join("experiments").join(name)).unwrap();
        exp.config_mut::<MazeMichigan>().unwrap().maze.robot.steps = 300;
        let m = exp.build::<MazeMichigan>().unwrap();
        let mut rng = animat::rng::master(8);
        let (state, report) = m.init(&mut rng).unwrap();
        let set = state.rule_set();
        let episode = m
            .task()
            .episode(&set, &mut animat::rng::worker(1), false)
            .unwrap();
        assert!(episode.goal_distance.0.is_nan(), "{name}: no goal");
        // 300 steps of 0.1 s at 0.1 m/s: at most 3 m, and the fitness is metres.
        assert!(
            report.stats.best > 0.0 && report.stats.best <= 3.0 + 1e-9,
            "{name}: {}",
            report.stats.best
        );
    }
}

#[test]
fn michigan_accuracy_and_corporate_sum_resume_exactly() {
    // The state's experience, set sizes and links go through the checkpoints.
    let mut exp = michigan_accuracy();
    exp.checkpoint = animat::checkpoint::CheckpointPolicy::every(5, 3);
    exp.config_mut::<MazeMichigan>()
        .unwrap()
        .michigan
        .corporations = corporations(1.0, 4, "sum", "credit");
    let whole = tempdir();
    let reference = run_to(&exp, whole.path(), 30, 1);
    let part = tempdir();
    run_to(&exp, part.path(), 12, 2);
    assert_eq!(resume_to(part.path(), 30, 1).digest, reference.digest);
}
