//! The GA over the walker's posture controller (the comparison with PGRL).
//!
//! The genome is the same ten output cores PGRL tunes (x's five, then y's five), each in
//! `[-u, u]` (`[posture] output`); an individual's cores are ordered per axis as PGRL's are
//! projected ([`order_cores`]) before they act. Its score is the cumulative ZMP error of
//! `strides` strides of `step_length` m, each from rest (minimised): the cost of one PGRL policy.
//! The initial population is drawn uniformly in the box (the GA's own start; PGRL starts from
//! the untuned cores). One evaluation is one policy scored, so a run's `evaluations` column
//! counts strides (times `strides`) as PGRL's does.

use std::path::{Path, PathBuf};

use animat_arenas::{Arena, ArenaError};
use animat_genomes::Bounds;
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::ga::{Family, GaSpec, RealBreeder};
use super::walker::{
    PostureSpec, WalkerObjective, WalkerProblem, WalkerRef, check_posture, check_strides,
    load_walker,
};
use super::{Cost, System};
use crate::config::Src;
use crate::evolve::Ga;
use crate::learn::{PostureRanges, order_cores};
use crate::{Error, Result};

/// `[walk]` of the GA: the stride an individual is scored on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaWalkSpec {
    /// Step length, m (0 to 0.2).
    pub step_length: f64,
    /// Strides per individual, each from rest (the paper's PGRL: 1).
    pub strides: usize,
}

/// The tables of a `walker-ga` experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WalkerGaConfig {
    /// `[problem] type = "walker-ga"`.
    pub problem: WalkerProblem,
    /// The GA over real vectors (`sbx` or a cut crossover, `gaussian` mutation; `sigma` in m).
    pub ga: GaSpec,
    /// The stride an individual is scored on.
    pub walk: GaWalkSpec,
    /// The controller's ranges (the genes lie in `[-output, output]`).
    #[serde(default)]
    pub posture: PostureSpec,
    /// The walker.
    #[serde(default)]
    pub robot: WalkerRef,
}

/// The walker as the GA's arena: the cores' cost, ordered first.
pub struct WalkerCores {
    objective: WalkerObjective,
}

impl WalkerCores {
    /// The arena scoring cores with `objective`'s first step length.
    pub fn new(objective: WalkerObjective) -> Self {
        Self { objective }
    }

    /// The objective.
    pub fn objective(&self) -> &WalkerObjective {
        &self.objective
    }

    /// The posture cores an individual's `genes` stand for with the controller's `ranges`:
    /// ordered per axis as PGRL projects its theta ([`order_cores`]). Every reader of a GA
    /// run's genes (the arena, `examples/walker_eval`) decodes them here.
    pub fn cores(genes: &[f64], ranges: &PostureRanges) -> Vec<f64> {
        let mut cores = genes.to_vec();
        order_cores(&mut cores, ranges);
        cores
    }
}

impl Arena<[f64]> for WalkerCores {
    fn evaluate<R: Rng + ?Sized>(&self, genes: &[f64], rng: &mut R) -> Result<f64, ArenaError> {
        let cores = Self::cores(genes, &self.objective.ranges());
        self.objective
            .stride_cost(&cores, 0, rng)
            .map_err(|e| match e {
                Error::Arena(a) => a,
                e => ArenaError::Candidate(e.to_string()),
            })
    }

    /// The cumulative ZMP error is a cost.
    fn lower_is_better(&self) -> bool {
        true
    }
}

/// The GA evolving the walker's ten output cores.
#[derive(Debug)]
pub struct WalkerGa;

impl System for WalkerGa {
    const KIND: &'static str = "walker-ga";
    const ABOUT: &'static str = "the GA over the FSR walker's ten posture cores (the PGRL comparison), [ga], [walk], [posture], [robot]";
    type Config = WalkerGaConfig;
    type Evolver = Ga<WalkerCores, RealBreeder>;

    fn check(c: &WalkerGaConfig, src: &Src<'_>) -> Result<()> {
        check_strides("step_length", &[c.walk.step_length], c.walk.strides, src)?;
        check_posture(&c.posture, src)?;
        let most = crate::limits::WALKERS;
        src.count("ga", "population", c.ga.population as u64, 0, most)?;
        c.ga.check(Family::Reals, src)
    }

    fn resolve(c: &mut WalkerGaConfig, base: &Path, src: &Src<'_>) -> Result<()> {
        c.robot.resolve(base, src)
    }

    fn files(c: &WalkerGaConfig) -> Vec<PathBuf> {
        c.robot.files()
    }

    fn cost(c: &WalkerGaConfig) -> Result<Cost> {
        let pop = c.ga.population as f64;
        Ok(Cost::of(
            &[
                ("ga.population", pop),
                ("walk.strides", c.walk.strides as f64),
                (
                    "samples a stride (the poses / dt)",
                    super::walker::stride_samples(&c.robot)?,
                ),
            ],
            3.0 * pop * 1e4,
        ))
    }

    fn evolver(c: &WalkerGaConfig) -> Result<Self::Evolver> {
        let ranges = c.posture.ranges();
        let objective = WalkerObjective::single(
            load_walker(&c.robot)?,
            ranges,
            c.walk.step_length,
            c.walk.strides,
        );
        let bounds = Bounds::new(-ranges.output, ranges.output)?;
        let breeder = RealBreeder::new(10, bounds, &c.ga)?;
        Ga::new(c.ga.params(), WalkerCores::new(objective), breeder)
    }
}
