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
//!
//! With `[problem] fresh_lives = M`, every generation's champion (the best-scoring individual
//! of the population) lives `M` more lives of the same kind on fresh seeds, and the log gets the
//! median and mean of their last-trial rewards and collisions (`fresh_reward`,
//! `fresh_reward_mean`, `fresh_collisions`, `fresh_collisions_mean`): an unbiased score of the
//! controller the run would hand over at that point, where the population's best is the largest
//! of many noisy single lives. The seeds come from a copy of the run's generator (see
//! [`fresh_seeds`]), so re-scoring changes nothing of the evolution; those lives are not counted
//! as evaluations.

use std::path::PathBuf;

use animat_arenas::{Arena, ArenaError, CourseLayout, CourseRobot, Environment, ObstacleCourse};
use animat_genomes::{Bounds, RealVector};
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::ga::{Family, GaSpec, RealBreeder};
use super::obstacle::{ObstacleConfig, ObstacleFql};
use super::{BenchCase, Cost, Pass, ProblemType, RunFolder, System, Work};
use crate::config::Src;
use crate::evolve::batch::Split;
use crate::evolve::{Evolver, Ga, GaState, Learns, Life, Report};
use crate::learn::{Epsilon, Fql, FqlParams, FqlState, Learner, LearnerEvolver};
use crate::rng::MasterRng;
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
    /// Fresh lives of every generation's champion, for the log (0, the default: none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fresh_lives: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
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
    pub(crate) fn twin(&self) -> Self {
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
    pub(crate) fn genes(&self) -> usize {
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

    /// Runs `trials` learning trials from `genes`: the last trial's outcome and the final state.
    pub(crate) fn learn<R: Rng + ?Sized>(
        &self,
        genes: &[f64],
        rng: &mut R,
    ) -> Result<(Outcome, FqlState)> {
        let mut state = self.born(self.learning.learner(), genes, rng.next_u64())?;
        let (mut last, mut steps) = (Outcome::default(), 0);
        for t in 1..=self.trials {
            let (episode, counters) = self.learning.trial(&mut state, t, rng.next_u64())?;
            last = Outcome::of(&episode, &counters);
            steps += last.steps;
        }
        Ok((Outcome { steps, ..last }, state))
    }

    /// Runs `trials` greedy trials from `genes` without learning: the last one's outcome.
    pub(crate) fn act<R: Rng + ?Sized>(&self, genes: &[f64], rng: &mut R) -> Result<Outcome> {
        let fql = &self.greedy;
        let mut state = self.born(fql, genes, rng.next_u64())?;
        let template = self.learning.environment();
        let steps = template.robot().steps;
        let (mut last, mut life_steps) = (Outcome::default(), 0);
        for t in 1..=self.trials {
            let mut r = rng::worker(rng.next_u64());
            let mut env = template.clone();
            let mut obs = vec![0.0; env.observation_size()];
            let mut action = vec![0.0; env.action_size()];
            env.reset(&mut r, &mut obs);
            fql.begin_trial(&mut state, t);
            let mut total = 0.0;
            let mut done = 0;
            for _ in 0..steps {
                fql.act(&mut state, t, &obs, &mut r, &mut action);
                let s = env.step(&action, &mut r, &mut obs)?;
                total += s.reward;
                done += 1;
                if s.done() {
                    break;
                }
            }
            life_steps += done;
            last = Outcome {
                reward: total,
                collisions: env.collisions() as f64,
                steps: life_steps,
            };
        }
        Ok(last)
    }

    /// One life of `genes` as the GA lives it: learning (`learns`) or greedy; its last trial.
    pub(crate) fn life<R: Rng + ?Sized>(
        &self,
        genes: &[f64],
        learns: bool,
        rng: &mut R,
    ) -> Result<Outcome> {
        if learns {
            Ok(self.learn(genes, rng)?.0)
        } else {
            self.act(genes, rng)
        }
    }

    /// Lives one life of `genes` per seed (in parallel as `split` says; the outcomes do not
    /// depend on the thread count): the last trial of each.
    pub(crate) fn lives(
        &self,
        genes: &[f64],
        learns: bool,
        seeds: &[u64],
        split: Split,
    ) -> Result<Vec<Outcome>> {
        crate::evolve::batch::evaluate(seeds, seeds, split, |_, _, r| self.life(genes, learns, r))
    }
}

/// What a life ends with: its last trial's total reward and collisions, and the steps it
/// simulated (all its trials).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outcome {
    /// Total reward of the last trial (at most its steps).
    pub reward: f64,
    /// Collisions in the last trial.
    pub collisions: f64,
    /// Steps simulated in the whole life.
    pub steps: usize,
}

impl Outcome {
    /// The outcome of a life of one learning trial: its episode and the course's counters.
    pub fn of(episode: &crate::learn::Episode, counters: &[(&'static str, f64)]) -> Self {
        let collisions = counters
            .iter()
            .find(|(k, _)| *k == "collisions")
            .map_or(0.0, |c| c.1);
        Outcome {
            reward: episode.rewards.iter().sum(),
            collisions,
            steps: episode.rewards.len(),
        }
    }
}

/// `lives` seeds for fresh lives, drawn from a copy of the run's generator `rng` (as it stands
/// after a generation) mixed with a constant, so the run's own generator is not advanced and the
/// evolution is the same with or without re-scoring; a resumed run draws the same ones.
pub fn fresh_seeds(rng: &MasterRng, lives: usize) -> Vec<u64> {
    /// Separates the fresh lives' stream from the run's.
    const FRESH: u64 = 0xF2E5_11FE_5EED_0012;
    let mut r = rng::master(rng.clone().next_u64() ^ FRESH);
    let mut seeds = Vec::new();
    rng::seeds(&mut r, lives, &mut seeds);
    seeds
}

/// The log's numbers of fresh lives: median and mean of the rewards and of the collisions.
pub(crate) fn fresh_summary(outcomes: &[Outcome]) -> Vec<(String, f64)> {
    let stat = |f: fn(&Outcome) -> f64| {
        let mut v: Vec<f64> = outcomes.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
        (crate::stats::quantile(&v, 0.5), mean)
    };
    let (reward, reward_mean) = stat(|o| o.reward);
    let (collisions, collisions_mean) = stat(|o| o.collisions);
    vec![
        ("fresh_reward".into(), reward),
        ("fresh_reward_mean".into(), reward_mean),
        ("fresh_collisions".into(), collisions),
        ("fresh_collisions_mean".into(), collisions_mean),
    ]
}

impl Arena<[f64]> for EvolvedFql {
    /// Evolution alone: `trials` greedy trials, the last one's total reward.
    fn evaluate<R: Rng + ?Sized>(&self, genes: &[f64], rng: &mut R) -> Result<f64, ArenaError> {
        self.act(genes, rng).map(|o| o.reward).map_err(|e| match e {
            Error::Arena(a) => a,
            e => ArenaError::Diverged(e.to_string()),
        })
    }
}

impl Learns<RealVector> for EvolvedFql {
    /// `trials` trials of fuzzy Q-learning; learned: the final q-table, clipped to the bounds.
    fn live<R: Rng + ?Sized>(&self, g: &RealVector, rng: &mut R) -> Result<Life<RealVector>> {
        let (last, state) = self.learn(&g.values, rng)?;
        let values = (0..state.q.len())
            .map(|k| self.bounds.clip(state.q.get(k)))
            .collect();
        Ok(Life {
            score: last.reward,
            learned: Some(RealVector { values }),
        })
    }
}

/// The GA of evolved FQL controllers, whose champion of every generation lives `fresh_lives`
/// fresh lives for the log (see the module's documentation).
pub struct EvolvedFqlGa {
    ga: Ga<EvolvedFql, RealBreeder, EvolvedFql>,
    fresh_lives: usize,
}

impl EvolvedFqlGa {
    /// The GA.
    pub(crate) fn ga(&self) -> &Ga<EvolvedFql, RealBreeder, EvolvedFql> {
        &self.ga
    }

    /// The lifetime learner (also the arena: the same lives, learning or not).
    pub(crate) fn learner(&self) -> &EvolvedFql {
        self.ga.learner()
    }

    /// The same GA with the evaluations (and fresh lives) split as `split` says (results are
    /// unchanged).
    pub fn with_split(self, split: Split) -> Self {
        Self {
            ga: self.ga.with_split(split),
            ..self
        }
    }

    /// The champion `genes` living `fresh_lives` lives on the seeds [`fresh_seeds`] draws from
    /// `rng`: learning if the GA's individuals learn, else greedy, as they were scored.
    pub(crate) fn rescore(&self, genes: &[f64], rng: &MasterRng) -> Result<Vec<Outcome>> {
        let seeds = fresh_seeds(rng, self.fresh_lives);
        let learns = self.ga.params().lifetime.is_some();
        self.ga
            .learner()
            .lives(genes, learns, &seeds, self.ga.params().split)
    }

    fn with_fresh(
        &self,
        mut report: Report<RealVector>,
        rng: &MasterRng,
    ) -> Result<Report<RealVector>> {
        if self.fresh_lives > 0
            && let Some((_, champion)) = &report.champion
        {
            let outcomes = self.rescore(&champion.values, rng)?;
            report.extra.extend(fresh_summary(&outcomes));
        }
        Ok(report)
    }
}

impl Evolver for EvolvedFqlGa {
    type State = GaState<RealVector>;
    type Best = RealVector;

    fn objective(&self) -> animat_genomes::Objective {
        self.ga.objective()
    }

    fn init(&self, rng: &mut MasterRng) -> Result<(Self::State, Report<RealVector>)> {
        let (state, report) = self.ga.init(rng)?;
        Ok((state, self.with_fresh(report, rng)?))
    }

    fn step(
        &self,
        state: &mut Self::State,
        generation: u64,
        rng: &mut MasterRng,
    ) -> Result<Report<RealVector>> {
        let report = self.ga.step(state, generation, rng)?;
        self.with_fresh(report, rng)
    }
}

/// Evolved FQL controllers in the obstacle course.
#[derive(Debug)]
pub struct EvolvedObstacleFql;

impl System for EvolvedObstacleFql {
    const KIND: &'static str = "obstacle-ga-fql";
    const ABOUT: &'static str = "the GA evolving FQL's initial q-table in the obstacle course, learning ([ga] lifetime) or not";
    type Config = EvolvedFqlConfig;
    type Evolver = EvolvedFqlGa;

    fn check(c: &EvolvedFqlConfig, src: &Src<'_>) -> Result<()> {
        let p = &c.problem;
        src.count("problem", "trials", p.trials, 1, crate::limits::TRIALS)?;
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
        src.count(
            "problem",
            "fresh_lives",
            p.fresh_lives as u64,
            0,
            crate::limits::FRESH_LIVES,
        )?;
        ObstacleFql::check(&c.obstacle(c.fql.clone()), src)?;
        c.ga.check_learning(Family::Reals, src)
    }

    fn cost(c: &EvolvedFqlConfig) -> Result<Cost> {
        let pop = c.ga.population as f64;
        Ok(Cost::of(
            &[
                ("ga.population", pop),
                ("problem.trials", c.problem.trials as f64),
                ("robot.steps", c.robot.steps as f64),
                ("rules of the grid", super::obstacle::grid_rules()),
                ("fql.actions", c.fql.actions.len() as f64),
            ],
            3.0 * pop * 1e5,
        ))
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
        Ok(EvolvedFqlGa {
            ga: Ga::learning(c.ga.params(), world, breeder, learner)?,
            fresh_lives: c.problem.fresh_lives,
        })
    }

    /// `fresh.png`: the champion's fresh lives (median reward, collisions x 10) against the
    /// population's best and mean, per generation (when `fresh_lives` is set).
    fn pictures(c: &EvolvedFqlConfig, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        use crate::plot::{Series, column, lines, read_log};
        use plotters::style::RGBColor;
        if c.problem.fresh_lives == 0 {
            return Ok(Vec::new());
        }
        let log = read_log(run.dir)?;
        let p = run.dir.join("fresh.png");
        let collisions = column(&log, "fresh_collisions");
        lines(
            &p,
            &format!(
                "champion on {} fresh lives (medians) and the population",
                c.problem.fresh_lives
            ),
            "generation",
            "last-trial reward",
            &[
                Series {
                    label: "champion, fresh lives",
                    points: column(&log, "fresh_reward"),
                    color: RGBColor(0, 90, 200),
                },
                Series {
                    label: "champion, fresh collisions x 10",
                    points: collisions.into_iter().map(|(x, y)| (x, 10.0 * y)).collect(),
                    color: RGBColor(200, 40, 40),
                },
                Series {
                    label: "population best (one life each)",
                    points: column(&log, "best"),
                    color: RGBColor(120, 120, 120),
                },
                Series {
                    label: "population mean",
                    points: column(&log, "mean"),
                    color: RGBColor(0, 150, 70),
                },
            ],
        )?;
        Ok(vec![p])
    }

    fn bench() -> Vec<BenchCase> {
        vec![
            BenchCase {
                name: "obstacle-life-learning",
                parallel: false,
                long: false,
                work: Work::Kernel {
                    unit: "steps",
                    prepare: || life_pass(true),
                },
            },
            BenchCase {
                name: "obstacle-life-greedy",
                parallel: false,
                long: false,
                work: Work::Kernel {
                    unit: "steps",
                    prepare: || life_pass(false),
                },
            },
        ]
    }
}

/// Simulated steps per second of lives of the shipped evolved-FQL experiment (5 trials of 600
/// steps from a random genome), learning or greedy, on one thread: `runs` timed passes of 10
/// lives after a warm-up pass.
fn life_pass(learns: bool) -> Result<Pass> {
    let text = include_str!("../../experiments/obstacle-baldwin.toml");
    let config = obstacle_baldwin(text)?;
    let ga = EvolvedObstacleFql::build(&config)?;
    Ok(Box::new(move |k| {
        let world = ga.learner();
        let breeder = ga.ga().breeder();
        let mut r = rng::master(k);
        let genomes: Vec<RealVector> = (0..10)
            .map(|_| crate::evolve::Breeder::random(breeder, &mut r))
            .collect();
        let mut steps = 0;
        for g in &genomes {
            steps += world
                .life(&g.values, learns, &mut rng::worker(r.next_u64()))?
                .steps;
        }
        let how = if learns {
            "learning (exploration and an FQL update every step)"
        } else {
            "greedy (no exploration, no update)"
        };
        Ok((
            steps as f64,
            format!("lives of 5 trials of 600 steps from random genomes, {how}"),
        ))
    }))
}

/// The configuration of the shipped Baldwinian evolved-FQL experiment (its system's tables).
fn obstacle_baldwin(text: &str) -> Result<EvolvedFqlConfig> {
    let config: EvolvedFqlConfig = toml::from_str(text)
        .map_err(|e| crate::Error::Other(format!("experiments/obstacle-baldwin.toml: {e}")))?;
    Ok(config)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world() -> EvolvedFql {
        let config =
            crate::system::shipped::<EvolvedObstacleFql>("experiments/obstacle-baldwin.toml");
        let ga = EvolvedObstacleFql::build(&config).unwrap();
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
        let (last, state) = w.learn(&g.values, &mut rng::worker(9)).unwrap();
        assert_eq!(life.score, last.reward);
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

    #[test]
    fn fresh_lives_are_reproducible_by_seed_and_are_the_lives_the_ga_scores() {
        let w = world();
        let g = RealVector::random(w.genes(), w.bounds, &mut rng::master(3));
        for learns in [true, false] {
            let seeds = fresh_seeds(&rng::master(5), 6);
            assert_eq!(
                seeds,
                fresh_seeds(&rng::master(5), 6),
                "a function of the generator"
            );
            assert_ne!(seeds, fresh_seeds(&rng::master(6), 6));
            let a = w.lives(&g.values, learns, &seeds, Split::Auto).unwrap();
            let b = w.lives(&g.values, learns, &seeds, Split::Always).unwrap();
            assert_eq!(a, b, "the split changes nothing");
            assert_eq!(a.len(), 6);
            // Each is the life the GA would live on that seed: the score it would get.
            for (o, &s) in a.iter().zip(&seeds) {
                let score = if learns {
                    w.live(&g, &mut rng::worker(s)).unwrap().score
                } else {
                    w.evaluate(&g.values[..], &mut rng::worker(s)).unwrap()
                };
                assert_eq!(o.reward, score, "learns = {learns}");
                assert_eq!(o.steps, 2 * 600, "two trials of 600 steps");
                assert!(o.reward <= 600.0 && o.collisions >= 0.0 && o.collisions.fract() == 0.0);
            }
            let other = w
                .lives(
                    &g.values,
                    learns,
                    &fresh_seeds(&rng::master(6), 6),
                    Split::Auto,
                )
                .unwrap();
            assert_ne!(a, other, "other seeds, other lives");
        }
        let summary = fresh_summary(&[
            Outcome {
                reward: 10.0,
                collisions: 1.0,
                steps: 600,
            },
            Outcome {
                reward: 40.0,
                collisions: 0.0,
                steps: 600,
            },
            Outcome {
                reward: 20.0,
                collisions: 5.0,
                steps: 600,
            },
        ]);
        let get = |k: &str| summary.iter().find(|(n, _)| n == k).unwrap().1;
        assert_eq!(get("fresh_reward"), 20.0);
        assert_eq!(get("fresh_reward_mean"), 70.0 / 3.0);
        assert_eq!(get("fresh_collisions"), 1.0);
        assert_eq!(get("fresh_collisions_mean"), 2.0);
    }

    #[test]
    fn re_scoring_the_champion_logs_its_fresh_lives_and_changes_nothing_of_the_evolution() {
        for file in ["obstacle-baldwin.toml", "obstacle-evolved.toml"] {
            let mut c =
                crate::system::shipped::<EvolvedObstacleFql>(&format!("experiments/{file}"));
            c.ga.population = 6;
            c.problem.trials = 2;
            c.robot.steps = 100;
            c.problem.fresh_lives = 4;
            let with = EvolvedObstacleFql::build(&c).unwrap();
            c.problem.fresh_lives = 0;
            let without = EvolvedObstacleFql::build(&c).unwrap();
            let (mut r1, mut r2) = (rng::master(21), rng::master(21));
            let (mut s1, rep1) = with.init(&mut r1).unwrap();
            let (mut s2, rep2) = without.init(&mut r2).unwrap();
            let mut reports = vec![(rep1, rep2, r1.clone())];
            for generation in 1..=2 {
                let a = with.step(&mut s1, generation, &mut r1).unwrap();
                let b = without.step(&mut s2, generation, &mut r2).unwrap();
                reports.push((a, b, r1.clone()));
            }
            assert_eq!(
                s1, s2,
                "{file}: the same population with and without re-scoring"
            );
            assert_eq!(r1, r2, "{file}: the run's generator was not advanced");
            for (a, b, r) in reports {
                assert!(b.extra.iter().all(|(k, _)| !k.starts_with("fresh")));
                let (_, champion) = a.champion.clone().unwrap();
                // The logged numbers are the champion's lives on the seeds of the generator
                // as it stood after the generation.
                let learns = file.contains("baldwin");
                let by_hand = with
                    .learner()
                    .lives(&champion.values, learns, &fresh_seeds(&r, 4), Split::Auto)
                    .unwrap();
                let fresh: Vec<_> = a
                    .extra
                    .iter()
                    .filter(|(k, _)| k.starts_with("fresh"))
                    .cloned()
                    .collect();
                assert_eq!(fresh, fresh_summary(&by_hand), "{file}");
                assert_eq!(a.stats, b.stats);
            }
        }
    }
}
