//! Evolved fuzzy Q-learning controllers in the infrared obstacle course: the GA evolves FQL's
//! initial q-table, and with `[ga] lifetime` every individual learns in its life.
//!
//! The genome is the initial q-table (27 rules x 5 actions = 135 reals in `[q_low, q_high]`,
//! rule-major like [`FqlState::q`](crate::learn::FqlState)), not the inputs' membership
//! functions. An individual lives `trials` trials of the course:
//!
//! * with `lifetime` (Baldwinian or Lamarckian): `trials` trials of fuzzy Q-learning as
//!   `obstacle-fql` runs them (exploration `epsilon(T)` for trial `T = 1, 2, ...`), starting from
//!   its genome's q-table; the genome it ended with is its final q-table, clipped to
//!   `[q_low, q_high]`;
//! * without (evolution alone): the same `trials` trials acting greedily on its genome's q-table
//!   (no exploration, no update), so every setting simulates the same steps per individual.
//!
//! Either way the score is the total reward of its last trial.

use animat_arenas::{Arena, ArenaError, CourseLayout, CourseRobot, Environment, ObstacleCourse};
use animat_genomes::{Bounds, RealVector};
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::ga::{Family, GaSpec, RealBreeder};
use super::obstacle::{ObstacleConfig, ObstacleFql};
use super::{ProblemType, System};
use crate::evolve::{Ga, Learns, Life};
use crate::experiment::Src;
use crate::learn::{Epsilon, Fql, FqlParams, FqlState, Learner, LearnerEvolver};
use crate::{Error, Result, rng};

/// `[problem]` of the evolved FQL controllers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvolvedFqlProblem {
    /// `"obstacle-ga-fql"`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Trials per life (at least 1); the score is the last one's total reward.
    pub trials: u64,
    /// Smallest initial q-value of the genome (-10: the least a reward of -1 per step
    /// discounted by 0.9 can add up to).
    #[serde(default = "q_low")]
    pub q_low: f64,
    /// Largest initial q-value (10).
    #[serde(default = "q_high")]
    pub q_high: f64,
}

fn q_low() -> f64 {
    -10.0
}
fn q_high() -> f64 {
    10.0
}

/// The tables of an evolved-FQL experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvolvedFqlConfig {
    /// `[problem] type = "obstacle-ga-fql"`, `trials`, `q_low`, `q_high`.
    pub problem: EvolvedFqlProblem,
    /// Fuzzy Q-learning in the individual's life (no `prior`, no `q_init`: the genome is the
    /// initial q-table).
    pub fql: FqlParams,
    /// The box and its obstacles (default: the paper's).
    #[serde(default)]
    pub course: CourseLayout,
    /// The robot and its sensors.
    #[serde(default)]
    pub robot: CourseRobot,
    /// The GA over real vectors (`lifetime` to learn).
    pub ga: GaSpec,
}

impl EvolvedFqlConfig {
    fn obstacle(&self, fql: FqlParams) -> ObstacleConfig {
        ObstacleConfig {
            problem: ProblemType::new(ObstacleFql::KIND),
            fql,
            course: self.course.clone(),
            robot: self.robot.clone(),
        }
    }
}

/// The arena and the learner: lives of `trials` trials in the course.
pub struct EvolvedFql {
    /// FQL as the individual learns.
    learning: LearnerEvolver<Fql, ObstacleCourse>,
    /// The same controller acting greedily, for lives without learning.
    greedy: Fql,
    trials: u64,
    bounds: Bounds,
}

impl EvolvedFql {
    /// The same arena and learner (a second copy for the GA's two roles).
    pub fn twin(&self) -> Self {
        let env = self.learning.environment();
        Self {
            learning: LearnerEvolver::new(
                self.learning.learner().clone(),
                env.clone(),
                env.robot().steps,
            ),
            greedy: self.greedy.clone(),
            trials: self.trials,
            bounds: self.bounds,
        }
    }

    /// The number of genes: rules x actions.
    pub fn genes(&self) -> usize {
        self.learning.learner().rule_count() * self.learning.learner().params().actions.len()
    }

    /// The learner's state with the genome's q-table.
    fn born(&self, fql: &Fql, genes: &[f64], seed: u64) -> Result<FqlState> {
        let mut state = fql.init(&mut rng::master(seed))?;
        if genes.len() != state.q.len() {
            return Err(ArenaError::Candidate(format!(
                "{} genes, expected {} initial q-values",
                genes.len(),
                state.q.len()
            ))
            .into());
        }
        for (k, &v) in genes.iter().enumerate() {
            state.q.set(k, v);
        }
        Ok(state)
    }

    /// Runs `trials` learning trials from `genes`: the last trial's total reward and the final
    /// state.
    pub fn learn<R: Rng + ?Sized>(&self, genes: &[f64], rng: &mut R) -> Result<(f64, FqlState)> {
        let mut state = self.born(self.learning.learner(), genes, rng.next_u64())?;
        let mut last = 0.0;
        for t in 1..=self.trials {
            let (episode, _) = self.learning.trial(&mut state, t, rng.next_u64())?;
            last = episode.rewards.iter().sum();
        }
        Ok((last, state))
    }

    /// Runs `trials` greedy trials from `genes` without learning: the last one's total reward.
    pub fn act<R: Rng + ?Sized>(&self, genes: &[f64], rng: &mut R) -> Result<f64> {
        let fql = &self.greedy;
        let mut state = self.born(fql, genes, rng.next_u64())?;
        let template = self.learning.environment();
        let steps = template.robot().steps;
        let mut last = 0.0;
        for t in 1..=self.trials {
            let mut r = rng::worker(rng.next_u64());
            let mut env = template.clone();
            let mut obs = vec![0.0; env.observation_size()];
            let mut action = vec![0.0; env.action_size()];
            env.reset(&mut r, &mut obs);
            fql.begin_trial(&mut state, t);
            let mut total = 0.0;
            for _ in 0..steps {
                fql.act(&mut state, t, &obs, &mut r, &mut action);
                let s = env.step(&action, &mut r, &mut obs)?;
                total += s.reward;
                if s.done() {
                    break;
                }
            }
            last = total;
        }
        Ok(last)
    }
}

impl Arena<[f64]> for EvolvedFql {
    /// Evolution alone: `trials` greedy trials, the last one's total reward.
    fn evaluate<R: Rng + ?Sized>(&self, genes: &[f64], rng: &mut R) -> Result<f64, ArenaError> {
        self.act(genes, rng).map_err(|e| match e {
            Error::Arena(a) => a,
            e => ArenaError::Diverged(e.to_string()),
        })
    }
}

impl Learns<RealVector> for EvolvedFql {
    /// `trials` trials of fuzzy Q-learning; learned: the final q-table, clipped to the bounds.
    fn live<R: Rng + ?Sized>(&self, g: &RealVector, rng: &mut R) -> Result<Life<RealVector>> {
        let (score, state) = self.learn(&g.values, rng)?;
        let values = (0..state.q.len())
            .map(|k| self.bounds.clip(state.q.get(k)))
            .collect();
        Ok(Life {
            score,
            learned: Some(RealVector { values }),
        })
    }
}

/// Evolved FQL controllers in the obstacle course.
#[derive(Debug)]
pub struct EvolvedObstacleFql;

impl System for EvolvedObstacleFql {
    const KIND: &'static str = "obstacle-ga-fql";
    const ABOUT: &'static str = "the GA evolving FQL's initial q-table in the obstacle course, learning ([ga] lifetime) or not";
    type Config = EvolvedFqlConfig;
    type Evolver = Ga<EvolvedFql, RealBreeder, EvolvedFql>;

    fn check(c: &EvolvedFqlConfig, src: &Src<'_>) -> Result<()> {
        let p = &c.problem;
        if p.trials < 1 {
            return Err(src.field("problem", "trials", p.trials, "at least 1"));
        }
        if !(p.q_low.is_finite() && p.q_high.is_finite() && p.q_low < p.q_high) {
            return Err(src.field(
                "problem",
                "q_high",
                p.q_high,
                &format!("a finite number above q_low = {}", p.q_low),
            ));
        }
        if let Some(prior) = &c.fql.prior {
            return Err(src.field(
                "fql",
                "prior.file",
                &prior.file,
                "no prior: the genome is the initial q-table",
            ));
        }
        if c.fql.q_init != 0.0 {
            return Err(src.field(
                "fql",
                "q_init",
                c.fql.q_init,
                "no q_init: the genome is the initial q-table",
            ));
        }
        ObstacleFql::check(&c.obstacle(c.fql.clone()), src)?;
        c.ga.check_learning(Family::Reals, src)
    }

    fn evolver(c: &EvolvedFqlConfig) -> Result<Self::Evolver> {
        let learning = ObstacleFql::evolver(&c.obstacle(c.fql.clone()))?;
        let greedy_params = FqlParams {
            epsilon: Epsilon {
                numerator: 0.0,
                offset: 1.0,
            },
            ..c.fql.clone()
        };
        let greedy = ObstacleFql::evolver(&c.obstacle(greedy_params))?
            .learner()
            .clone();
        let bounds = Bounds::new(c.problem.q_low, c.problem.q_high)?;
        let world = EvolvedFql {
            learning,
            greedy,
            trials: c.problem.trials,
            bounds,
        };
        let breeder = RealBreeder::new(world.genes(), bounds, &c.ga)?;
        let learner = world.twin();
        Ga::learning(c.ga.params(), world, breeder, learner)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::Experiment;
    use std::path::Path;

    fn world() -> EvolvedFql {
        let exp = Experiment::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/obstacle-baldwin.toml"),
        )
        .unwrap();
        let ga = exp.build::<EvolvedObstacleFql>().unwrap();
        EvolvedFql {
            trials: 2,
            ..ga.learner().twin()
        }
    }

    #[test]
    fn the_learned_genome_is_the_final_q_table_and_lives_are_reproducible() {
        let w = world();
        assert_eq!(w.genes(), 27 * 5);
        let g = RealVector::random(w.genes(), w.bounds, &mut rng::master(1));
        let life = w.live(&g, &mut rng::worker(9)).unwrap();
        let again = w.live(&g, &mut rng::worker(9)).unwrap();
        assert_eq!(
            life, again,
            "a life is a function of the genome and the generator"
        );
        // Replayed by hand: the same generator, the same trials, the same final q-table.
        let (score, state) = w.learn(&g.values, &mut rng::worker(9)).unwrap();
        assert_eq!(life.score, score);
        let learned = life.learned.unwrap();
        let q: Vec<f64> = (0..state.q.len())
            .map(|k| state.q.get(k).clamp(-10.0, 10.0))
            .collect();
        assert_eq!(learned.values, q);
        assert_ne!(
            learned.values, g.values,
            "two trials of learning moved q-values"
        );
        // Without learning the genome is not changed and the score is a greedy trial's.
        let plain = w.evaluate(&g.values[..], &mut rng::worker(9)).unwrap();
        assert!(plain.is_finite() && plain <= 600.0);
        // A genome of the wrong length is refused, not indexed out of bounds.
        assert!(
            w.live(
                &RealVector {
                    values: vec![0.0; 3]
                },
                &mut rng::worker(1)
            )
            .is_err()
        );
    }
}
