//! DFQL as a lifetime learner in the hip task: the GA evolves three of dynamic fuzzy
//! Q-learning's hyper-parameters, and every individual lives `trials` trials of DFQL of the
//! humanoid's hip trajectory (as `hip-dfql` runs them) with them.
//!
//! The genome is a real vector of 3 genes in `[0, 1]`, decoded linearly into
//! `[dfql] completeness` (the epsilon of epsilon-completeness), `k_e` (the TD-error criterion)
//! and `alpha` (the learning rate), each in the range `[problem]` gives it; the other `[dfql]`
//! fields are the same for every individual. Both controllers (`Xed`, `Xsd`) get the decoded
//! parameters and start with no rules.
//!
//! The score is the performance index P (m) of the last walking cycle of the individual's last
//! trial, **minimised**.
//!
//! The hyper-parameters do not change during a life, so the three settings mean:
//!
//! * `lifetime = { mode = "baldwin" }`: the individual learns, is scored by what it learned and
//!   passes on the genome it was born with;
//! * `lifetime = { mode = "lamarck" }`: the same, and the genome it ended with is the one it was
//!   born with (the learner writes nothing back: what DFQL learns is a rule base, which is not in
//!   this genome), so a Lamarckian run is the Baldwinian run;
//! * no `lifetime`: hyper-parameters are expressed only by learning, so evaluating an
//!   individual is the same life of `trials` trials of DFQL.

use std::path::{Path, PathBuf};

use animat_arenas::humanoid::{HipTask, HipTaskConfig};
use animat_arenas::{Arena, ArenaError};
use animat_genomes::{Bounds, RealVector};
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::ga::{Family, GaSpec, RealBreeder};
use super::hip::{HipWorld, Inputs, RobotRef, TerrainRef, hip_world, parts};
use super::{Cost, System};
use crate::config::Src;
use crate::evolve::{Ga, Learns, Life};
use crate::learn::{Dfql, DfqlParams, Learner, LearnerEvolver, Team};
use crate::{Error, Result, rng};

/// `[problem]` of `hip-ga-dfql`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HipGaDfqlProblem {
    /// `"hip-ga-dfql"`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Trials per life (at least 1); the score is the P of the last one's last cycle.
    pub trials: u64,
    /// The range gene 0 is decoded into: DFQL's epsilon-completeness (`[0.1, 0.9]`).
    #[serde(
        default = "completeness",
        deserialize_with = "animat_arenas::fixed::array"
    )]
    pub completeness: [f64; 2],
    /// The range of gene 1: DFQL's TD criterion `k_e` (`[0.05, 2.0]`).
    #[serde(default = "k_e", deserialize_with = "animat_arenas::fixed::array")]
    pub k_e: [f64; 2],
    /// The range of gene 2: DFQL's learning rate `alpha` (`[0.01, 0.5]`).
    #[serde(default = "alpha", deserialize_with = "animat_arenas::fixed::array")]
    pub alpha: [f64; 2],
}

fn completeness() -> [f64; 2] {
    [0.1, 0.9]
}
fn k_e() -> [f64; 2] {
    [0.05, 2.0]
}
fn alpha() -> [f64; 2] {
    [0.01, 0.5]
}

/// The tables of a `hip-ga-dfql` experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HipGaDfqlConfig {
    /// `[problem] type = "hip-ga-dfql"`, `trials` and the genes' ranges.
    pub problem: HipGaDfqlProblem,
    /// DFQL of both controllers; `completeness`, `k_e` and `alpha` are the genome's.
    #[serde(default)]
    pub dfql: DfqlParams,
    /// The task (gait, start, cycles, stages, rewards).
    #[serde(default)]
    pub task: HipTaskConfig,
    /// The robot.
    #[serde(default)]
    pub robot: RobotRef,
    /// The ground (default flat).
    #[serde(default)]
    pub terrain: TerrainRef,
    /// The inputs' ranges.
    #[serde(default)]
    pub inputs: Inputs,
    /// The GA over real vectors in `[0, 1]` (`lifetime` to learn).
    pub ga: GaSpec,
}

hip_world!(HipGaDfqlConfig);

/// The hip task and the DFQL template: lives of `trials` trials.
#[derive(Clone)]
pub struct HipLives {
    task: HipTask,
    base: DfqlParams,
    ranges: Vec<(f64, f64)>,
    genes: [[f64; 2]; 3],
    cycles: usize,
    trials: u64,
}

/// The number of genes: completeness, `k_e`, `alpha`.
pub(crate) const GENES: usize = 3;

impl HipLives {
    /// The DFQL parameters a genome decodes to (genes clipped to `[0, 1]`); a genome of the
    /// wrong length or with a non-finite gene is refused.
    pub(crate) fn decode(&self, genes: &[f64]) -> Result<DfqlParams> {
        if genes.len() != GENES {
            return Err(ArenaError::Candidate(format!(
                "{} genes, expected {GENES} (completeness, k_e, alpha)",
                genes.len()
            ))
            .into());
        }
        if let Some(v) = genes.iter().find(|v| !v.is_finite()) {
            return Err(ArenaError::Candidate(format!("gene {v} is not a finite number")).into());
        }
        let at = |k: usize| {
            let [lo, hi] = self.genes[k];
            lo + genes[k].clamp(0.0, 1.0) * (hi - lo)
        };
        Ok(DfqlParams {
            completeness: at(0),
            k_e: at(1),
            alpha: at(2),
            ..self.base.clone()
        })
    }

    /// Runs `trials` trials of DFQL with the genome's parameters: the P of the last trial's
    /// last cycle and the P of every trial's last cycle.
    pub(crate) fn learn<R: Rng + ?Sized>(
        &self,
        genes: &[f64],
        rng: &mut R,
    ) -> Result<(f64, Vec<f64>)> {
        let d = Dfql::new(self.decode(genes)?, self.ranges.clone())?;
        let run: LearnerEvolver<Team<Dfql>, HipTask> =
            LearnerEvolver::new(parts([d.clone(), d]), self.task.clone(), self.cycles);
        let mut state = run.learner().init(&mut rng::master(rng.next_u64()))?;
        let mut ps = Vec::with_capacity(self.trials as usize);
        for t in 1..=self.trials {
            let (episode, _) = run.trial(&mut state, t, rng.next_u64())?;
            let p = episode
                .trace("p")
                .and_then(|p| p.last().copied())
                .ok_or_else(|| Error::Other(format!("trial {t}: no walking cycle, no P")))?;
            if !p.is_finite() {
                return Err(Error::Other(format!(
                    "trial {t}: P = {p}, not a finite number"
                )));
            }
            ps.push(p);
        }
        Ok((*ps.last().expect("at least one trial"), ps))
    }
}

impl Arena<[f64]> for HipLives {
    /// No lifetime: the same life (hyper-parameters act only through learning).
    fn evaluate<R: Rng + ?Sized>(&self, genes: &[f64], rng: &mut R) -> Result<f64, ArenaError> {
        self.learn(genes, rng).map(|(p, _)| p).map_err(|e| match e {
            Error::Arena(a) => a,
            e => ArenaError::Diverged(e.to_string()),
        })
    }

    /// P is a cost.
    fn lower_is_better(&self) -> bool {
        true
    }
}

impl Learns<RealVector> for HipLives {
    /// `trials` trials of DFQL; nothing to write back (the genome is not what DFQL changes).
    fn live<R: Rng + ?Sized>(&self, g: &RealVector, rng: &mut R) -> Result<Life<RealVector>> {
        let (score, _) = self.learn(&g.values, rng)?;
        Ok(Life {
            score,
            learned: None,
        })
    }
}

/// DFQL's hyper-parameters evolved in the hip task.
#[derive(Debug)]
pub struct HipGaDfql;

impl System for HipGaDfql {
    const KIND: &'static str = "hip-ga-dfql";
    const ABOUT: &'static str = "the GA evolving DFQL's completeness, k_e and alpha in the hip task, every individual learning for [problem] trials, P minimised";
    type Config = HipGaDfqlConfig;
    type Evolver = Ga<HipLives, RealBreeder, HipLives>;

    fn check(c: &HipGaDfqlConfig, src: &Src<'_>) -> Result<()> {
        let p = &c.problem;
        src.count("problem", "trials", p.trials, 1, crate::limits::TRIALS)?;
        for (name, [lo, hi]) in [
            ("completeness", p.completeness),
            ("k_e", p.k_e),
            ("alpha", p.alpha),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(src.field(
                    "problem",
                    name,
                    format!("[{lo}, {hi}]"),
                    "a range [low, high] of finite numbers, low <= high",
                ));
            }
            for v in [lo, hi] {
                let mut d = c.dfql.clone();
                match name {
                    "completeness" => d.completeness = v,
                    "k_e" => d.k_e = v,
                    _ => d.alpha = v,
                }
                if let Err(e) = d.check() {
                    return Err(src.field(
                        "problem",
                        name,
                        format!("[{lo}, {hi}]"),
                        &format!("a range DFQL accepts ({e})"),
                    ));
                }
            }
        }
        c.dfql.check().map_err(|e| src.param("dfql", e))?;
        if c.dfql.stage != crate::learn::Stages::Both {
            return Err(src.field(
                "dfql",
                "stage",
                format!("{:?}", c.dfql.stage).to_lowercase(),
                "none (a life's trials are coarse-stage trials)",
            ));
        }
        c.check_world(src)?;
        c.ga.check_learning(Family::Reals, src)
    }

    fn resolve(c: &mut HipGaDfqlConfig, base: &Path, src: &Src<'_>) -> Result<()> {
        c.resolve_world(base, src)
    }

    fn files(c: &HipGaDfqlConfig) -> Vec<PathBuf> {
        c.world_files()
    }

    fn cost(c: &HipGaDfqlConfig) -> Result<Cost> {
        let pop = c.ga.population as f64;
        let mut factors = vec![
            ("ga.population", pop),
            ("problem.trials", c.problem.trials as f64),
        ];
        factors.extend(c.trial_cost());
        Ok(Cost::of(&factors, 3.0 * pop * 1e6))
    }

    fn evolver(c: &HipGaDfqlConfig) -> Result<Self::Evolver> {
        let world = HipLives {
            task: c.make_task()?,
            base: c.dfql.clone(),
            ranges: c.input_ranges().to_vec(),
            genes: [c.problem.completeness, c.problem.k_e, c.problem.alpha],
            cycles: c.task.cycles,
            trials: c.problem.trials,
        };
        let bounds = Bounds::new(0.0, 1.0)?;
        let breeder = RealBreeder::new(GENES, bounds, &c.ga)?;
        let learner = world.clone();
        Ga::learning(c.ga.params(), world, breeder, learner)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world() -> HipLives {
        let config = crate::system::shipped::<HipGaDfql>("experiments/hip-lamarck.toml");
        let ga = HipGaDfql::build(&config).unwrap();
        HipLives {
            trials: 2,
            cycles: 10,
            ..ga.learner().clone()
        }
    }

    #[test]
    fn a_life_is_trials_of_dfql_with_the_decoded_parameters_and_writes_nothing_back() {
        let w = world();
        let d = w.decode(&[0.0, 0.5, 1.0]).unwrap();
        assert_eq!(d.completeness, 0.1);
        assert!((d.k_e - 1.025).abs() < 1e-12, "{}", d.k_e);
        assert_eq!(d.alpha, 0.5);
        assert_eq!(
            d.gamma, w.base.gamma,
            "the other fields are the experiment's"
        );
        let g = RealVector {
            values: vec![0.3, 0.2, 0.6],
        };
        let life = w.live(&g, &mut rng::worker(9)).unwrap();
        assert_eq!(life, w.live(&g, &mut rng::worker(9)).unwrap());
        assert_eq!(
            life.learned, None,
            "Lamarck: the genome ends as it was born"
        );
        let (p, ps) = w.learn(&g.values, &mut rng::worker(9)).unwrap();
        assert_eq!(ps.len(), 2);
        assert_eq!(life.score, p);
        assert!(p.is_finite() && p >= 0.0, "{p}");
        assert_eq!(
            w.evaluate(&g.values[..], &mut rng::worker(9)).unwrap(),
            p,
            "no lifetime: the same life"
        );
        // Other hyper-parameters, another life.
        let other = w.learn(&[0.9, 0.9, 0.05], &mut rng::worker(9)).unwrap().1;
        assert_ne!(other, ps);
        assert!(w.decode(&[0.5; 2]).is_err());
        assert!(w.decode(&[0.5, f64::NAN, 0.5]).is_err());
    }
}
