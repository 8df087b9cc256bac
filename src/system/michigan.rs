//! The Michigan fuzzy classifier system in the maze (Pipe and Carse): the population is the rules of
//! one rule set, credited rule by rule from one episode per generation.

use std::path::{Path, PathBuf};

use animat_genomes::RuleShape;
use serde::{Deserialize, Serialize};

use super::maze::MazeSpec;
use super::{BenchCase, Cost, PerRun, ProblemType, RunFolder, System, Work};
use crate::Result;
use crate::config::Src;
use crate::fcs::{Michigan, MichiganParams};

/// The tables of a Michigan experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MichiganConfig {
    /// `[problem] type = "maze-michigan"`.
    pub problem: ProblemType,
    /// The maze, the rules' shape and the fitness.
    pub maze: MazeSpec,
    /// The Michigan system's parameters.
    pub michigan: MichiganParams,
}

/// The Michigan fuzzy classifier system.
#[derive(Debug)]
pub struct MazeMichigan;

impl System for MazeMichigan {
    const KIND: &'static str = "maze-michigan";
    const ABOUT: &'static str =
        "the Michigan fuzzy classifier system in the maze, [maze] and [michigan]";
    type Config = MichiganConfig;
    type Evolver = Michigan;

    fn check(c: &MichiganConfig, src: &Src<'_>) -> Result<()> {
        let m = &c.michigan;
        let rules = crate::limits::RULES as u64;
        src.count("michigan", "rules", m.rules as u64, 0, rules)?;
        if let Some(a) = &m.accuracy {
            let most = crate::limits::GENERATIONS;
            src.count("michigan", "accuracy.theta", a.theta, 0, most)?;
            src.count("michigan", "accuracy.theta_del", a.theta_del, 0, most)?;
        }
        if let Some(k) = &m.corporations {
            let size = k.max_size as u64;
            src.count("michigan", "corporations.max_size", size, 0, rules)?;
        }
        c.michigan.check().map_err(|e| src.param("michigan", e))?;
        c.maze.check(src)
    }

    fn resolve(c: &mut MichiganConfig, base: &Path, src: &Src<'_>) -> Result<()> {
        c.maze.resolve(base, src)
    }

    fn files(c: &MichiganConfig) -> Vec<PathBuf> {
        c.maze.files()
    }

    fn cost(c: &MichiganConfig) -> Result<Cost> {
        let rules = c.michigan.rules as f64;
        Ok(Cost::of(
            &[
                ("maze.robot.steps", c.maze.robot.steps as f64),
                ("michigan.rules", rules),
            ],
            3.0 * rules * 128.0,
        ))
    }

    fn evolver(c: &MichiganConfig) -> Result<Michigan> {
        Michigan::new(
            c.michigan.clone(),
            c.maze.task()?,
            RuleShape::maze(c.maze.dont_care),
        )
    }

    fn pictures(_: &MichiganConfig, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        let (path, state) = run.state()?;
        Ok(vec![super::maze::maze_picture(
            run.dir,
            &path,
            run.evolver.task(),
            state.best.as_ref(),
        )?])
    }

    fn bench() -> Vec<BenchCase> {
        vec![BenchCase {
            name: "michigan-maze",
            parallel: false,
            long: false,
            work: Work::Experiment {
                text: MAZE_MICHIGAN.into(),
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

/// The shipped Michigan classifier-system experiment (cluttered maze, 40 rules, 2000 steps).
pub(crate) const MAZE_MICHIGAN: &str = include_str!("../../experiments/maze-michigan.toml");
