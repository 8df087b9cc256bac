//! Fuzzy Q-learning in the infrared obstacle course (the FQL obstacle-avoidance paper): one iteration is one trial of
//! the learner.

use std::path::{Path, PathBuf};

use animat_arenas::{CourseLayout, CourseRobot, ObstacleCourse};
use serde::{Deserialize, Serialize};

use super::{BenchCase, Cost, Pass, ProblemType, RunFolder, Src, System, Work};
use crate::Result;
use crate::executor::State;
use crate::learn::{Fql, FqlParams, LearnerEvolver, course_inputs};

type FqlRun = LearnerEvolver<Fql, ObstacleCourse>;

/// The tables of an obstacle-course experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObstacleConfig {
    /// `[problem] type = "obstacle-fql"`.
    pub problem: ProblemType,
    /// Fuzzy Q-learning.
    pub fql: FqlParams,
    /// The box and its obstacles (default: the paper's).
    #[serde(default)]
    pub course: CourseLayout,
    /// The robot and its sensors (default: see [`CourseRobot`]).
    #[serde(default)]
    pub robot: CourseRobot,
}

/// The rules of the fuzzy Q-learner's grid over the course's sensor readings.
pub(super) fn grid_rules() -> f64 {
    course_inputs()
        .iter()
        .map(|v| v.terms.len() as f64)
        .product()
}

/// Fuzzy Q-learning of obstacle avoidance in the infrared obstacle course.
#[derive(Debug)]
pub struct ObstacleFql;

impl System for ObstacleFql {
    const KIND: &'static str = "obstacle-fql";
    const ABOUT: &'static str = "fuzzy Q-learning in the obstacle course, [fql], [course], [robot]";
    type Config = ObstacleConfig;
    type Evolver = FqlRun;

    fn check(c: &ObstacleConfig, src: &Src<'_>) -> Result<()> {
        c.fql.check().map_err(|e| src.param("fql", e))?;
        match ObstacleCourse::new(c.course.clone(), c.robot.clone(), src.file) {
            Ok(course) => {
                // The learner's rule grid is built over one input per sensor reading: a robot
                // with another number of sensors would feed it the wrong observation.
                use animat_arenas::Environment;
                let inputs = course_inputs().len();
                if course.observation_size() != inputs {
                    return Err(src.field(
                        "robot",
                        "sensor_angles",
                        format!("{:?}", c.robot.sensor_angles),
                        &format!(
                            "{} sensors, but the fuzzy Q-learner reads {inputs} (left, front, right)",
                            course.observation_size()
                        ),
                    ));
                }
                Ok(())
            }
            Err(e) => Err(src.arena(e, &["course", "robot"])),
        }
    }

    fn resolve(c: &mut ObstacleConfig, base: &Path, src: &Src<'_>) -> Result<()> {
        if let Some(prior) = c.fql.prior.as_mut() {
            prior.file = src.resolve(base, &prior.file, "fql", "prior.file")?;
            // A prior that cannot be read or does not fit is refused before the run.
            Self::evolver(c)?;
        }
        Ok(())
    }

    fn files(c: &ObstacleConfig) -> Vec<PathBuf> {
        c.fql.prior.iter().map(|p| PathBuf::from(&p.file)).collect()
    }

    fn cost(c: &ObstacleConfig) -> Result<Cost> {
        Ok(Cost::of(
            &[
                ("robot.steps", c.robot.steps as f64),
                ("rules of the grid", grid_rules()),
                ("fql.actions", c.fql.actions.len() as f64),
            ],
            1e6,
        ))
    }

    fn evolver(c: &ObstacleConfig) -> Result<FqlRun> {
        let course = ObstacleCourse::new(c.course.clone(), c.robot.clone(), "experiment")?;
        let steps = course.robot().steps;
        let mut fql = Fql::new(c.fql.clone(), course_inputs())?;
        if let Some(prior) = &c.fql.prior {
            let sys = crate::fuzzy::FuzzySystem::load_prior(Path::new(&prior.file))?;
            fql = fql.with_prior(&sys, prior.value)?;
        }
        Ok(LearnerEvolver::new(fql, course, steps))
    }

    fn pictures(c: &ObstacleConfig, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        let (_, state) = run.state()?;
        fql_pictures(run.dir, &c.course, &state)
    }

    fn bench() -> Vec<BenchCase> {
        vec![BenchCase {
            name: "fql-steps",
            parallel: false,
            long: false,
            work: Work::Kernel {
                unit: "steps",
                prepare: fql_pass,
            },
        }]
    }
}

fn fql_pictures(dir: &Path, layout: &CourseLayout, state: &State<FqlRun>) -> Result<Vec<PathBuf>> {
    use crate::plot::{Series, Shape, Track, column, lines, read_log, world};
    use plotters::style::RGBColor;
    let log = read_log(dir)?;
    let mut out = Vec::new();
    let p = dir.join("reward.png");
    lines(
        &p,
        "reward and collisions per trial",
        "trial",
        "per trial",
        &[
            Series {
                label: "total reward",
                points: column(&log, "reward"),
                color: RGBColor(0, 90, 200),
            },
            Series {
                label: "collisions x 10",
                points: column(&log, "collisions")
                    .into_iter()
                    .map(|(x, y)| (x, 10.0 * y))
                    .collect(),
                color: RGBColor(200, 40, 40),
            },
        ],
    )?;
    out.push(p);
    let mut shapes: Vec<Shape> = layout
        .rects
        .iter()
        .map(|r| Shape::Rect(r[0], r[1], r[2], r[3]))
        .collect();
    shapes.extend(
        layout
            .circles
            .iter()
            .map(|c| Shape::Circle(c[0], c[1], c[2])),
    );
    for (name, ep) in [
        ("first", &state.evolver.first),
        ("last", &state.evolver.last),
    ] {
        let Some(ep) = ep else { continue };
        let p = dir.join(format!("steps-{name}.png"));
        // A step plot: each step's reward held over its step.
        let pts: Vec<(f64, f64)> = ep
            .rewards
            .iter()
            .enumerate()
            .flat_map(|(i, &r)| [(i as f64, r), (i as f64 + 1.0, r)])
            .collect();
        lines(
            &p,
            &format!("reward per step, trial {}", ep.trial),
            "step",
            "reward",
            &[Series {
                label: "reward",
                points: pts,
                color: RGBColor(0, 90, 200),
            }],
        )?;
        out.push(p);
        let p = dir.join(format!("path-{name}.png"));
        let title = format!(
            "trial {}: path, {} collisions (x)",
            ep.trial,
            ep.collisions.len()
        );
        // Each respawn after a collision starts a new piece of path; draw the pieces apart.
        let mut tracks = Vec::new();
        let mut pieces: Vec<&[(f64, f64)]> = Vec::new();
        let mut start = 0;
        for k in 1..ep.positions.len() {
            let (a, b) = (ep.positions[k - 1], ep.positions[k]);
            if (a.0 - b.0).hypot(a.1 - b.1) > 0.05 {
                pieces.push(&ep.positions[start..k]);
                start = k;
            }
        }
        pieces.push(&ep.positions[start..]);
        for (k, piece) in pieces.iter().enumerate() {
            tracks.push(Track {
                label: if k == 0 { "path" } else { "" },
                points: piece,
                marks: if k == 0 { &ep.collisions } else { &[] },
                color: RGBColor(0, 90, 200),
            });
        }
        world(&p, &title, (layout.width, layout.height), &shapes, &tracks)?;
        out.push(p);
    }
    Ok(out)
}

/// The shipped fuzzy Q-learning experiment (27 rules, the obstacle course).
pub const OBSTACLE_FQL: &str = include_str!("../../experiments/obstacle-fql.toml");

/// Learner steps of the shipped 27-rule FQL experiment: whole trials (the course's simulation
/// included), 20 trials a pass, each pass from a fresh learner (a trained learner collides
/// less and so steps differently).
fn fql_pass() -> Result<Pass> {
    let config: ObstacleConfig = toml::from_str(OBSTACLE_FQL)
        .map_err(|e| crate::Error::Other(format!("experiments/obstacle-fql.toml: {e}")))?;
    let run = ObstacleFql::build(&config)?;
    let trials = 20;
    Ok(Box::new(move |k| {
        let mut state = crate::learn::Learner::init(run.learner(), &mut crate::rng::master(1))?;
        let mut steps = 0usize;
        for t in 0..trials {
            let (ep, _) = run.trial(&mut state, t + 1, k * trials + t)?;
            steps += ep.rewards.len();
        }
        Ok((
            steps as f64,
            format!(
                "27 rules x 5 actions, {trials} trials of 600 steps, course simulation included"
            ),
        ))
    }))
}
