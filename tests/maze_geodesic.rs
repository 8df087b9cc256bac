//! Geodesic proximity in the maze: where a wall stands between the robot and
//! the goal, the fitness's proximity measures the free path round it, so heading for the way
//! round scores more than driving into the wall; the `[maze] proximity` setting reads from the
//! experiment file and defaults to geodesic.

mod common;

use animat::arenas::{Ending, Proximity};
use animat::driver::experiment::Experiment;
use animat::fcs::{MazeEpisode, MazeTask};
use animat::genomes::{FuzzyRule, RuleSet};
use animat::system::pittsburgh::MazePittsburgh;
use common::*;

fn task(file: &str, proximity: Option<Proximity>) -> MazeTask {
    let mut e = Experiment::load(&root().join("experiments").join(file)).unwrap();
    let c = e.config_mut::<MazePittsburgh>().unwrap();
    if let Some(p) = proximity {
        c.maze.proximity = p;
    }
    c.maze.task().unwrap()
}

fn set(rules: &[[u8; 6]]) -> RuleSet {
    RuleSet {
        rules: rules
            .iter()
            .map(|f| FuzzyRule {
                fields: f.iter().map(|&v| v as _).collect(),
            })
            .collect(),
    }
}

fn run(task: &MazeTask, s: &RuleSet) -> MazeEpisode {
    task.episode(s, &mut animat::rng::worker(0), true).unwrap()
}

/// Straight ahead whatever the sonar reads (output t08 = 0): in the U-turn the robot, which
/// starts heading right, drives along the top towards the gap round the wall's end and hits the
/// right side of the world.
fn towards_the_gap() -> RuleSet {
    set(&[[0, 0, 0, 0, 0, 9], [0, 0, 0, 0, 0, 9]])
}

/// Turn clockwise hard while the front is clear (far), straight on when something is ahead
/// (near or mid): the robot turns down towards the goal and drives into the wall between.
fn into_the_wall() -> RuleSet {
    set(&[[3, 0, 0, 0, 0, 17], [1, 0, 0, 0, 0, 9], [2, 0, 0, 0, 0, 9]])
}

#[test]
fn in_the_u_turn_heading_for_the_way_round_beats_driving_into_the_wall() {
    let geo = task("maze-pittsburgh-u-turn.toml", None);
    assert_eq!(geo.maze().proximity(), Proximity::Geodesic);
    let straight = task("maze-pittsburgh-u-turn.toml", Some(Proximity::Straight));
    let (gap, wall) = (towards_the_gap(), into_the_wall());
    for t in [&geo, &straight] {
        let (a, b) = (run(t, &gap), run(t, &wall));
        assert_eq!((a.ending, b.ending), (Ending::Collision, Ending::Collision));
        // The gap run ends at the right side of the world, the wall run on the wall's top face.
        let (ax, ay) = *a.positions.last().unwrap();
        let (bx, by) = *b.positions.last().unwrap();
        assert!(
            ax > 9.8 && (ay - 7.0).abs() < 0.05,
            "gap run ends at ({ax}, {ay})"
        );
        assert!(
            bx < 8.0 && (by - 5.4).abs() < 0.05,
            "wall run ends at ({bx}, {by})"
        );
    }
    let prox = |e: &MazeEpisode| 1.0 - e.goal_distance.1 / e.goal_distance.0;
    // Straight-line proximity is deceived: the wall's face is nearer the goal as the crow flies.
    let (a, b) = (run(&straight, &gap), run(&straight, &wall));
    assert!(
        prox(&a) < 0.0 && prox(&b) > 0.15,
        "{} {}",
        prox(&a),
        prox(&b)
    );
    assert!(
        b.fitness > a.fitness,
        "straight: {} {}",
        a.fitness,
        b.fitness
    );
    // Geodesic proximity is not: the gap run is a third of the way there, the wall run less.
    let (a, b) = (run(&geo, &gap), run(&geo, &wall));
    assert!(
        (a.goal_distance.0 - 14.9).abs() < 0.3,
        "{:?}",
        a.goal_distance
    );
    assert!(
        prox(&a) > 0.3 && prox(&a) > prox(&b) + 0.1,
        "{} {}",
        prox(&a),
        prox(&b)
    );
    assert!(
        a.fitness > b.fitness,
        "geodesic: {} {}",
        a.fitness,
        b.fitness
    );
}

#[test]
fn the_proximity_setting_reads_from_the_file_defaults_to_geodesic_and_refuses_bad_values() {
    // Without the line: geodesic.
    let t = tempdir();
    let text = std::fs::read_to_string(root().join("experiments/maze-pittsburgh-straight.toml"))
        .unwrap()
        .replace(
            "../arenas/layouts/cluttered.toml",
            &root()
                .join("arenas/layouts/cluttered.toml")
                .display()
                .to_string(),
        );
    let unset = text.replace("proximity = \"straight\"\n", "");
    assert!(!unset.contains("proximity ="));
    std::fs::write(t.path().join("unset.toml"), &unset).unwrap();
    let mut e = Experiment::load(&t.path().join("unset.toml")).unwrap();
    let c = e.config_mut::<MazePittsburgh>().unwrap();
    assert_eq!(c.maze.proximity, Proximity::Geodesic);
    assert_eq!(
        c.maze.task().unwrap().maze().proximity(),
        Proximity::Geodesic
    );
    assert_eq!(
        task("maze-pittsburgh-straight.toml", None)
            .maze()
            .proximity(),
        Proximity::Straight
    );
    // What the run folder stores reads back with the setting.
    let e = Experiment::load(&root().join("experiments/maze-pittsburgh-straight.toml")).unwrap();
    assert!(
        e.to_toml().contains("proximity = \"straight\""),
        "{}",
        e.to_toml()
    );
    // A bad value names the file, the field and the value.
    let bad = t.path().join("bad.toml");
    std::fs::write(
        &bad,
        text.replace("proximity = \"straight\"", "proximity = \"euclidean\""),
    )
    .unwrap();
    let err = Experiment::load(&bad).unwrap_err().to_string();
    assert!(
        err.contains("bad.toml") && err.contains("proximity") && err.contains("euclidean"),
        "{err}"
    );
}

#[test]
fn a_goal_the_robot_cannot_reach_is_refused_with_geodesic_proximity_only() {
    // Close the U-turn's gap: the wall runs across the world.
    let t = tempdir();
    let layout = std::fs::read_to_string(root().join("arenas/layouts/u-turn.toml"))
        .unwrap()
        .replace("[0.0, 4.75, 8.0, 5.25]", "[0.0, 4.75, 10.0, 5.25]");
    std::fs::write(t.path().join("closed.toml"), layout).unwrap();
    let exp = std::fs::read_to_string(root().join("experiments/maze-pittsburgh-u-turn.toml"))
        .unwrap()
        .replace("../arenas/layouts/u-turn.toml", "closed.toml");
    std::fs::write(t.path().join("exp.toml"), &exp).unwrap();
    let err = Experiment::load(&t.path().join("exp.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("closed.toml") && err.contains("goal") && err.contains("no free path"),
        "{err}"
    );
    std::fs::write(
        t.path().join("exp.toml"),
        exp.replace("proximity = \"geodesic\"", "proximity = \"straight\""),
    )
    .unwrap();
    Experiment::load(&t.path().join("exp.toml")).unwrap();
}

#[test]
fn reaching_the_goal_scores_proximity_near_one_and_the_step_limits_allow_the_routes() {
    for (file, route) in [
        ("maze-pittsburgh-u-turn.toml", 14.9),
        ("maze-pittsburgh-s-corridor.toml", 21.2),
    ] {
        let t = task(file, None);
        let m = t.maze();
        let [x, y, _] = m.layout().start;
        let d0 = m.proximity_distance(x, y);
        assert!((d0 - route).abs() < 0.3, "{file}: {d0}");
        // At most 1 cm a step: the limit covers twice the shortest path.
        let per_step = m.robot().speed * m.robot().dt;
        assert!(m.robot().steps as f64 * per_step > 2.0 * d0, "{file}");
        // At the goal's edge the remaining distance is the goal radius.
        let [gx, gy] = m.layout().goal.unwrap();
        let d1 = m.proximity_distance(gx - m.robot().goal_radius, gy);
        assert!(1.0 - d1 / d0 > 0.97, "{file}: {d1} of {d0}");
    }
}

/// Replays the best rule set of every `seed-*` run folder under `$ANIMAT_REPLAY` (the output of
/// `animat seeds`) and prints how its episode ends, so "the fraction of runs that reach the
/// goal" can be counted:
/// `ANIMAT_REPLAY=/tmp/F/maze-pittsburgh-u-turn cargo test --release --test maze_geodesic -- --ignored --nocapture`
#[test]
#[ignore]
fn replay_best_of_seed_runs() {
    let Ok(dir) = std::env::var("ANIMAT_REPLAY") else {
        panic!("set ANIMAT_REPLAY to a folder written by `animat seeds`");
    };
    for dir in dir.split(',') {
        let mut seeds: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.join("best.json").exists())
            .collect();
        seeds.sort();
        let mut goal = 0;
        for s in &seeds {
            let mut e = Experiment::load(&s.join("experiment.toml")).unwrap();
            let best: animat::Best<RuleSet> =
                serde_json::from_str(&std::fs::read_to_string(s.join("best.json")).unwrap())
                    .unwrap();
            let c = e.config_mut::<MazePittsburgh>().unwrap();
            let t = c.maze.task().unwrap();
            let ep = run(&t, &best.individual);
            // The same final position under the other measure, for the record.
            c.maze.proximity = match c.maze.proximity {
                Proximity::Geodesic => Proximity::Straight,
                Proximity::Straight => Proximity::Geodesic,
            };
            let other = run(&c.maze.task().unwrap(), &best.individual);
            goal += (ep.ending == Ending::Goal) as usize;
            println!(
                "{}: {:?} after {} steps, fitness {:.4} (logged {:.4}), d {:.2} -> {:.2}, other measure d {:.2} -> {:.2}",
                s.display(),
                ep.ending,
                ep.steps,
                ep.fitness,
                best.score,
                ep.goal_distance.0,
                ep.goal_distance.1,
                other.goal_distance.0,
                other.goal_distance.1
            );
            // The same episode (to rounding: debug and release builds may differ in the last bit).
            assert!(
                (ep.fitness - best.score).abs() < 1e-9,
                "{}: the replay scores {} against {}",
                s.display(),
                ep.fitness,
                best.score
            );
        }
        println!("{dir}: {goal} of {} reached the goal", seeds.len());
    }
}
