//! Evolvers: one generation at a time, driven by the [`Executor`](crate::Executor).
//!
//! [`batch`] is the seeded parallel evaluation any evolver can use for the several things it
//! scores per generation (the [`Ga`] does).
//!
//! [`Nsga2`] is the multi-objective evolver; [`pareto`] holds its tools (non-dominated sorting,
//! crowding distance, hypervolume).

/// The methods of [`Evolver`] for a wrapper that steps as the evolver it reaches with `$inner`
/// from `$s` (its `self`) does, with the same state and best: a reference, an `Arc`, an evolver
/// with migration attached.
macro_rules! delegated_evolver {
    (|$s:ident| $inner:expr) => {
        fn objective(&self) -> animat_genomes::Objective {
            let $s = self;
            $inner.objective()
        }

        fn init(
            &self,
            rng: &mut $crate::rng::MasterRng,
        ) -> $crate::Result<(Self::State, $crate::evolve::Report<Self::Best>)> {
            let $s = self;
            $inner.init(rng)
        }

        fn step(
            &self,
            state: &mut Self::State,
            generation: u64,
            rng: &mut $crate::rng::MasterRng,
        ) -> $crate::Result<$crate::evolve::Report<Self::Best>> {
            let $s = self;
            $inner.step(state, generation, rng)
        }

        fn finished(&self, state: &Self::State) -> Option<String> {
            let $s = self;
            $inner.finished(state)
        }
    };
}
pub(crate) use delegated_evolver;

pub mod batch;
pub mod cmaes;
pub mod de;
pub(crate) mod ga;
mod migrate;
pub mod nsga2;
pub mod pareto;

pub use batch::{Batch, Split};
pub use cmaes::{CmaEs, CmaParams, CmaState};
pub use de::{De, DeParams, DeState, Strategy as DeStrategy};
pub use ga::{
    Breeder, Ga, GaParams, GaState, Innate, Learns, Life, Lifetime, LifetimeMode, Operators, Select,
};
pub use migrate::{Migrate, Migrating, Migration};
pub use nsga2::{Front, Member, Nsga2, Nsga2Params, Nsga2State, SbxPolynomial};

use animat_genomes::{Objective, Stats};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::Result;
use crate::rng::MasterRng;

/// Whether `arena` maximises or minimises its score.
pub(crate) fn objective_of<C: ?Sized, A: crate::arenas::Arena<C>>(arena: &A) -> Objective {
    if arena.lower_is_better() {
        Objective::Minimize
    } else {
        Objective::Maximize
    }
}

/// `score` of individual `index` of `generation`, refused when it is not a finite number.
pub(crate) fn finite(score: f64, generation: u64, index: usize) -> Result<f64> {
    if score.is_finite() {
        Ok(score)
    } else {
        Err(crate::Error::NonFinite {
            generation,
            index,
            value: score,
        })
    }
}

/// The scores of `candidates` of `generation` from an arena that scores a whole batch at once
/// ([`Arena::batched`](crate::arenas::Arena::batched)), each refused when it is not a finite
/// number (naming the individual's index, `first` for the first candidate).
pub(crate) fn scores_at_once<C: ?Sized, A: crate::arenas::Arena<C>>(
    arena: &A,
    candidates: &[&C],
    generation: u64,
    first: usize,
) -> Result<Vec<f64>> {
    let mut scores = vec![0.0; candidates.len()];
    arena.evaluate_batch(candidates, &mut scores)?;
    for (i, &s) in scores.iter().enumerate() {
        finite(s, generation, first + i)?;
    }
    Ok(scores)
}

/// What one iteration of an evolver reports to the executor.
#[derive(Clone, Debug, PartialEq)]
pub struct Report<B> {
    /// Statistics of this generation's scores.
    pub stats: Stats,
    /// Evaluations (episodes, fitness calls) done in this iteration.
    pub evaluations: u64,
    /// The best individual of this generation with its score, if the evolver has one to offer.
    pub champion: Option<(f64, B)>,
    /// Further per-iteration numbers for the log (collisions, steps, rule count, ...).
    pub extra: Vec<(String, f64)>,
}

/// An algorithm that improves something one iteration at a time: a generation of a GA or a
/// classifier system, a trial of a lifetime learner.
///
/// The evolver itself is configuration (arena, operators, parameters) and never changes; all
/// that changes lives in [`Evolver::State`], which the executor stores in checkpoints together
/// with the master generator. An evolver must draw randomness only from the `rng` it is given
/// (or from generators seeded by it), so that a resumed run equals an uninterrupted one.
pub trait Evolver: Sync {
    /// Everything that changes from one iteration to the next (population, learner tables, ...).
    type State: Clone + Serialize + DeserializeOwned + Send + std::fmt::Debug;
    /// What is kept of the best individual (a genome, a rule base, ...).
    type Best: Clone + Serialize + DeserializeOwned + Send + std::fmt::Debug;

    /// Whether larger or smaller scores are better.
    fn objective(&self) -> Objective;

    /// Builds and evaluates the initial state (generation 0).
    fn init(&self, rng: &mut MasterRng) -> Result<(Self::State, Report<Self::Best>)>;

    /// Advances `state` by one iteration; `generation` is the number of the iteration being made.
    fn step(
        &self,
        state: &mut Self::State,
        generation: u64,
        rng: &mut MasterRng,
    ) -> Result<Report<Self::Best>>;

    /// Why the evolver has nothing more to do at `state`, if it has converged by its own
    /// criteria (CMA-ES's tolerances on the step size and the scores, say): the run then stops
    /// with [`Stopped::Converged`](crate::Stopped::Converged). `None` (the default) leaves the
    /// stopping to the run's generation limit and target.
    fn finished(&self, state: &Self::State) -> Option<String> {
        let _ = state;
        None
    }
}
