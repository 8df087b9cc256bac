//! The Pittsburgh fuzzy classifier system in the maze (Pipe and Carse): the generational GA over
//! variable-length rule sets, each scored by one episode of the sonar robot.

use std::path::{Path, PathBuf};

use animat_genomes::{RuleCrossover, RuleMutation};
use serde::{Deserialize, Serialize};

use super::ga::{Family, GaSpec, MutationSpec};
use super::maze::MazeSpec;
use super::{BenchCase, Cost, PerRun, ProblemType, RunFolder, System, Work};
use crate::config::Src;
use crate::evolve::Ga;
use crate::fcs::{MazeTask, RuleBreeder};
use crate::{Error, Result};

/// The tables of a Pittsburgh experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PittsburghConfig {
    /// `[problem] type = "maze-pittsburgh"`.
    pub problem: ProblemType,
    /// The maze, the rule sets and the fitness.
    pub maze: MazeSpec,
    /// The GA (crossover and mutation `rules`).
    pub ga: GaSpec,
}

/// The Pittsburgh fuzzy classifier system.
#[derive(Debug)]
pub struct MazePittsburgh;

impl System for MazePittsburgh {
    const KIND: &'static str = "maze-pittsburgh";
    const ABOUT: &'static str =
        "the Pittsburgh fuzzy classifier system in the maze, [maze] and [ga]";
    type Config = PittsburghConfig;
    type Evolver = Ga<MazeTask, RuleBreeder>;

    fn check(c: &PittsburghConfig, src: &Src<'_>) -> Result<()> {
        c.ga.check(Family::Rules, src)?;
        c.maze.check(src)
    }

    fn resolve(c: &mut PittsburghConfig, base: &Path, src: &Src<'_>) -> Result<()> {
        c.maze.resolve(base, src)
    }

    fn files(c: &PittsburghConfig) -> Vec<PathBuf> {
        c.maze.files()
    }

    fn cost(c: &PittsburghConfig) -> Result<Cost> {
        let (pop, rules) = (c.ga.population as f64, c.maze.max_rules as f64);
        Ok(Cost::of(
            &[
                ("ga.population", pop),
                ("maze.robot.steps", c.maze.robot.steps as f64),
                ("maze.max_rules", rules),
            ],
            3.0 * pop * rules * 128.0,
        ))
    }

    fn evolver(c: &PittsburghConfig) -> Result<Self::Evolver> {
        let task = c.maze.task()?;
        let shape = c.maze.shape();
        let MutationSpec::Rules {
            field_rate,
            insert_rate,
            delete_rate,
        } = c.ga.mutation
        else {
            return Err(Error::param(
                "ga.mutation",
                format!("{:?}", c.ga.mutation),
                "`rules` mutation (the maze evolves rule sets)",
            ));
        };
        let breeder = RuleBreeder {
            shape,
            crossover: RuleCrossover {
                min_rules: shape.min_rules,
                max_rules: shape.max_rules,
            },
            mutation: RuleMutation {
                shape,
                field_rate,
                insert_rate,
                delete_rate,
            }
            .check()?,
            gather: c
                .maze
                .gather_strong_rules
                .then(|| std::sync::Arc::new(task.clone())),
        };
        Ga::new(c.ga.params(), task, breeder)
    }

    fn migration() -> Option<crate::evolve::Migration<Self::Evolver>> {
        Some(crate::evolve::Migration::of())
    }

    fn pictures(_: &PittsburghConfig, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        let (path, state) = run.state()?;
        Ok(vec![super::maze::maze_picture(
            run.dir,
            &path,
            run.evolver.arena(),
            state.best.as_ref(),
        )?])
    }

    fn bench() -> Vec<BenchCase> {
        vec![BenchCase {
            name: "pittsburgh-maze",
            parallel: true,
            long: false,
            work: Work::Experiment {
                text: MAZE_PITTSBURGH.into(),
                generations: None,
                files: &[(
                    "../arenas/layouts/cluttered.toml",
                    include_bytes!("../../arenas/layouts/cluttered.toml"),
                )],
                per_run: PerRun::Generations,
            },
        }]
    }
}

/// The shipped Pittsburgh classifier-system experiment (cluttered maze, population 50, 2000
/// steps).
pub(crate) const MAZE_PITTSBURGH: &str = include_str!("../../experiments/maze-pittsburgh.toml");
