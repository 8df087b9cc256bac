//! The Michigan fuzzy classifier system in the maze (Pipe and Carse): the population is the rules of
//! one rule set, credited rule by rule from one episode per generation.

use std::path::{Path, PathBuf};

use animat_genomes::RuleShape;
use serde::{Deserialize, Serialize};

use super::maze::MazeSpec;
use super::{BenchCase, PerRun, ProblemType, RunFolder, System, Work};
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
        if c.michigan.rules > crate::limits::RULES {
            return Err(src.field(
                "michigan",
                "rules",
                c.michigan.rules,
                &format!("at most {}", crate::limits::RULES),
            ));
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
