//! Differential evolution (Storn and Price, "Differential Evolution: A Simple and Efficient
//! Heuristic for Global Optimization over Continuous Spaces", 1997), with the self-adaptive
//! control parameters of jDE as an option (Brest, Greiner, Boskovic, Mernik and Zumer,
//! "Self-Adapting Control Parameters in Differential Evolution", 2006).
//!
//! Each generation every member `x_i` of the population gets one trial vector: a mutant
//!
//! * `DE/rand/1`: `v = x_r1 + F (x_r2 - x_r3)`,
//! * `DE/current-to-best/1`: `v = x_i + F (x_best - x_i) + F (x_r1 - x_r2)`,
//!
//! with `r1`, `r2`, `r3` distinct and different from `i`, crossed binomially with `x_i` (each
//! coordinate from the mutant with probability `CR`, and coordinate `j_rand` always), then the
//! trial replaces `x_i` when it is at least as good (one-to-one greedy selection). The trials of
//! a generation are all made from the same population (the synchronous DE of Storn and Price),
//! so they are evaluated in parallel, one seed each, and the result does not depend on the thread
//! count.
//!
//! **jDE**: each member carries its own `F_i` and `CR_i` (initially the run's `F` and `CR`);
//! before its trial is made, `F_i` is redrawn from `U[0.1, 1.0]` with probability 0.1 and `CR_i`
//! from `U[0, 1]` with probability 0.1; the new values survive only with the trial.
//!
//! **Bounds**: the initial population is uniform in the box; a trial coordinate outside it is set
//! halfway between the bound it crossed and the target's coordinate (`(low + x_ij) / 2`), so
//! every trial is inside the box and the population approaches a bound without sticking to it.

use animat_arenas::Arena;
use animat_genomes::{Objective, Population, RealVector};
use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::batch::{Batch, Split};
use super::ga::best_first;
use super::{Evolver, Migrate, Report};
use crate::rng::{self, MasterRng};
use crate::{Error, Result};

/// How a mutant is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Strategy {
    /// `DE/rand/1/bin`: `v = x_r1 + F (x_r2 - x_r3)`.
    #[serde(rename = "rand/1/bin")]
    Rand1Bin,
    /// `DE/current-to-best/1/bin`: `v = x_i + F (x_best - x_i) + F (x_r1 - x_r2)`.
    #[serde(rename = "current-to-best/1/bin")]
    CurrentToBest1Bin,
}

impl Strategy {
    /// The distinct other members a mutant takes.
    fn others(self) -> usize {
        match self {
            Strategy::Rand1Bin => 3,
            Strategy::CurrentToBest1Bin => 2,
        }
    }
}

/// jDE's bounds and probabilities (Brest et al.'s values).
const JDE_TAU: f64 = 0.1;
const JDE_F_LOW: f64 = 0.1;
const JDE_F_SPAN: f64 = 0.9;

/// The settings of a [`De`] run (the `[de]` table of an experiment file).
#[derive(Clone, Debug, PartialEq)]
pub struct DeParams {
    /// Population size `NP`.
    pub population: usize,
    /// Coordinates.
    pub dims: usize,
    /// The box `[low, high]` of every coordinate.
    pub bounds: (f64, f64),
    /// The mutant's rule.
    pub strategy: Strategy,
    /// The differential weight `F` (jDE: every member's initial `F_i`).
    pub f: f64,
    /// The crossover probability `CR` (jDE: every member's initial `CR_i`).
    pub cr: f64,
    /// jDE self-adaptation of `F` and `CR`.
    pub jde: bool,
    /// How evaluations are split over the threads.
    pub split: Split,
}

impl DeParams {
    /// Refuses settings the algorithm cannot run with, naming the field.
    pub fn check(&self) -> Result<()> {
        let need = self.strategy.others() + 1;
        if self.population < need {
            return Err(Error::param(
                "population",
                self.population,
                &format!("at least {need} for this strategy"),
            ));
        }
        if self.dims == 0 {
            return Err(Error::param("dims", 0, "at least 1"));
        }
        let (lo, hi) = self.bounds;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(Error::param(
                "bounds",
                format!("[{lo}, {hi}]"),
                "finite, low below high",
            ));
        }
        if !(self.f.is_finite() && self.f > 0.0 && self.f <= 2.0) {
            return Err(Error::param("f", self.f, "in (0, 2]"));
        }
        if !(0.0..=1.0).contains(&self.cr) {
            return Err(Error::param("cr", self.cr, "in [0, 1]"));
        }
        Ok(())
    }
}

/// Everything of a DE run that changes: what a checkpoint holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DeState {
    /// The population and its scores.
    pub population: Population<RealVector>,
    /// Every member's `F_i` (jDE; the run's `F` otherwise).
    pub f: Vec<f64>,
    /// Every member's `CR_i` (jDE; the run's `CR` otherwise).
    pub cr: Vec<f64>,
}

/// Differential evolution over real vectors in a box.
#[derive(Debug)]
pub struct De<A> {
    params: DeParams,
    arena: A,
    objective: Objective,
    batch: Batch,
}

impl<A: Arena<[f64]>> De<A> {
    /// DE on `arena` with `params` (checked here).
    pub fn new(params: DeParams, arena: A) -> Result<Self> {
        params.check()?;
        let objective = super::objective_of(&arena);
        Ok(Self {
            batch: Batch::new(params.split),
            params,
            arena,
            objective,
        })
    }

    /// The settings.
    pub fn params(&self) -> &DeParams {
        &self.params
    }

    fn evaluate_all(
        &self,
        xs: &[RealVector],
        generation: u64,
        rng: &mut MasterRng,
    ) -> Result<Vec<f64>> {
        let mut seeds = Vec::new();
        rng::seeds(rng, xs.len(), &mut seeds);
        if self.arena.batched() {
            let all: Vec<&[f64]> = xs.iter().map(|x| x.values.as_slice()).collect();
            return super::scores_at_once(&self.arena, &all, generation, 0);
        }
        self.batch.evaluate(xs, &seeds, |i, x, r| {
            super::finite(self.arena.evaluate(&x.values, r)?, generation, i)
        })
    }

    fn report(
        &self,
        pop: &Population<RealVector>,
        evaluations: u64,
        s: &DeState,
    ) -> Report<RealVector> {
        let mut extra = Vec::new();
        if self.params.jde {
            let n = s.f.len() as f64;
            extra.push(("mean_f".to_string(), s.f.iter().sum::<f64>() / n));
            extra.push(("mean_cr".to_string(), s.cr.iter().sum::<f64>() / n));
        }
        Report {
            stats: pop.stats(self.objective),
            evaluations,
            champion: pop.best(self.objective).map(|(g, s)| (s, g.clone())),
            extra,
        }
    }

    /// `k` distinct indices of `0..np`, none equal to `i`, drawn in order.
    fn distinct(rng: &mut MasterRng, np: usize, i: usize, k: usize) -> [usize; 3] {
        let mut r = [usize::MAX; 3];
        for j in 0..k {
            loop {
                let c = rng.random_range(0..np);
                if c != i && !r[..j].contains(&c) {
                    r[j] = c;
                    break;
                }
            }
        }
        r
    }
}

impl<A: Arena<[f64]>> Evolver for De<A> {
    type State = DeState;
    type Best = RealVector;

    fn objective(&self) -> Objective {
        self.objective
    }

    fn init(&self, rng: &mut MasterRng) -> Result<(DeState, Report<RealVector>)> {
        let p = &self.params;
        let (lo, hi) = p.bounds;
        let xs: Vec<RealVector> = (0..p.population)
            .map(|_| RealVector {
                values: (0..p.dims).map(|_| rng.random_range(lo..=hi)).collect(),
            })
            .collect();
        let scores = self.evaluate_all(&xs, 0, rng)?;
        let state = DeState {
            population: Population::new(xs, scores),
            f: vec![p.f; p.population],
            cr: vec![p.cr; p.population],
        };
        let report = self.report(&state.population, p.population as u64, &state);
        Ok((state, report))
    }

    fn step(
        &self,
        state: &mut DeState,
        generation: u64,
        rng: &mut MasterRng,
    ) -> Result<Report<RealVector>> {
        let p = &self.params;
        let (lo, hi) = p.bounds;
        let np = p.population;
        let pop = &state.population;
        let best = pop
            .best(self.objective)
            .map(|(g, _)| g.values.clone())
            .unwrap_or_default();
        let mut trials = Vec::with_capacity(np);
        let mut fs = Vec::with_capacity(np);
        let mut crs = Vec::with_capacity(np);
        for i in 0..np {
            let (mut f, mut cr) = (state.f[i], state.cr[i]);
            if p.jde {
                if rng.random::<f64>() < JDE_TAU {
                    f = JDE_F_LOW + rng.random::<f64>() * JDE_F_SPAN;
                }
                if rng.random::<f64>() < JDE_TAU {
                    cr = rng.random::<f64>();
                }
            }
            let r = Self::distinct(rng, np, i, p.strategy.others());
            let x = &pop.genomes[i].values;
            let g = |k: usize| &pop.genomes[r[k]].values;
            let j_rand = rng.random_range(0..p.dims);
            let mut u = x.clone();
            for j in 0..p.dims {
                if j == j_rand || rng.random::<f64>() < cr {
                    let v = match p.strategy {
                        Strategy::Rand1Bin => g(0)[j] + f * (g(1)[j] - g(2)[j]),
                        Strategy::CurrentToBest1Bin => {
                            x[j] + f * (best[j] - x[j]) + f * (g(0)[j] - g(1)[j])
                        }
                    };
                    u[j] = if v < lo {
                        (lo + x[j]) / 2.0
                    } else if v > hi {
                        (hi + x[j]) / 2.0
                    } else {
                        v
                    };
                }
            }
            trials.push(RealVector { values: u });
            fs.push(f);
            crs.push(cr);
        }
        let scores = self.evaluate_all(&trials, generation, rng)?;
        let pop = &mut state.population;
        for (i, (trial, score)) in trials.into_iter().zip(scores).enumerate() {
            if !self.objective.better(pop.scores[i], score) {
                pop.genomes[i] = trial;
                pop.scores[i] = score;
                state.f[i] = fs[i];
                state.cr[i] = crs[i];
            }
        }
        Ok(self.report(&state.population, np as u64, state))
    }
}

impl<A: Arena<[f64]>> Migrate for De<A> {
    fn population(&self) -> usize {
        self.params.population
    }

    fn ranking(&self, state: &DeState) -> Vec<usize> {
        let mut order = Vec::new();
        best_first(self.objective, &state.population.scores, &mut order);
        order
    }

    fn emigrants(&self, state: &DeState, ranking: &[usize], m: usize) -> Vec<(f64, RealVector)> {
        super::migrate::emigrants(&state.population, ranking, m)
    }

    fn immigrate(&self, state: &mut DeState, ranking: &[usize], migrants: &[(f64, RealVector)]) {
        super::migrate::immigrate(&mut state.population, ranking, migrants);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use animat_arenas::{Rastrigin, Sphere};

    fn params(strategy: Strategy, jde: bool) -> DeParams {
        DeParams {
            population: 40,
            dims: 10,
            bounds: Rastrigin::BOX,
            strategy,
            f: 0.5,
            cr: 0.9,
            jde,
            split: Split::Auto,
        }
    }

    fn best_after<A: Arena<[f64]>>(de: &De<A>, seed: u64, gens: u64) -> (f64, DeState) {
        let mut rng = rng::master(seed);
        let (mut s, _) = de.init(&mut rng).unwrap();
        for g in 1..=gens {
            de.step(&mut s, g, &mut rng).unwrap();
        }
        let best = s.population.best(de.objective()).unwrap().1;
        (best, s)
    }

    #[test]
    fn both_strategies_solve_the_sphere_and_stay_in_the_box() {
        for strategy in [Strategy::Rand1Bin, Strategy::CurrentToBest1Bin] {
            for jde in [false, true] {
                let de = De::new(params(strategy, jde), Sphere::new(10)).unwrap();
                let (best, s) = best_after(&de, 3, 300);
                assert!(best < 1e-6, "{strategy:?} jde {jde}: {best}");
                assert!(
                    s.population
                        .genomes
                        .iter()
                        .flat_map(|g| &g.values)
                        .all(|v| (-5.12..=5.12).contains(v))
                );
            }
        }
    }

    #[test]
    fn the_best_never_gets_worse_and_runs_repeat() {
        let de = De::new(params(Strategy::Rand1Bin, true), Rastrigin::new(10)).unwrap();
        let mut rng = rng::master(4);
        let (mut s, r) = de.init(&mut rng).unwrap();
        let mut best = r.stats.best;
        for g in 1..100 {
            let r = de.step(&mut s, g, &mut rng).unwrap();
            assert!(r.stats.best <= best);
            best = r.stats.best;
        }
        assert!(s.f.iter().any(|&f| f != 0.5), "jDE never changed F");
        assert_eq!(best_after(&de, 4, 99).1, s);
    }

    #[test]
    fn bad_settings_are_refused_by_field() {
        let bad = |f: &dyn Fn(&mut DeParams), field: &str| {
            let mut p = params(Strategy::Rand1Bin, false);
            f(&mut p);
            let e = De::new(p, Sphere::new(10)).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        };
        bad(&|p| p.population = 3, "population");
        bad(&|p| p.f = 0.0, "`f`");
        bad(&|p| p.cr = 1.5, "cr");
        bad(&|p| p.bounds = (1.0, 1.0), "bounds");
    }
}
