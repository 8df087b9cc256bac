//! Lifetime learners and the executor's learner mode.
//!
//! A [`Learner`] adapts a controller while it acts in an [`Environment`]. [`LearnerEvolver`] turns
//! it into an [`Evolver`] whose iteration is one trial, so the executor's run, resume, inspect,
//! logs, checkpoints and observers work for learners exactly as for evolutionary algorithms,
//! with `--generations` counting trials.

mod dfql;
mod fql;
mod pgrl;
mod posture;
mod split;
mod stages;

pub use dfql::{Dfql, DfqlParams, DfqlState};
pub use fql::{Epsilon, Fql, FqlParams, FqlState, Prior, QStore, QTable, course_inputs};
pub use pgrl::{Pgrl, PgrlObjective, PgrlParams, PgrlState, applied_signs, pgrl_step};
pub use posture::{Posture, PostureRanges, order_cores, posture_system, untuned_cores};
pub use split::{Part, Team};
pub use stages::{Handoff, Phase, Staged, StagedState, Stages, StopRule};

use animat_arenas::{Environment, Step};
use animat_genomes::{Objective, Stats};
use rand::Rng;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::evolve::{Evolver, Report};
use crate::rng::{self, MasterRng};
use crate::{Error, Result};

/// Something that learns while it acts.
///
/// Its whole state (tables, traces, counters) is the serde value [`Learner::State`], so it goes
/// into checkpoints; the learner itself is configuration and never changes.
pub trait Learner: Sync {
    /// Everything that changes while it learns.
    type State: Clone + Serialize + DeserializeOwned + Send + std::fmt::Debug;

    /// The initial state.
    fn init(&self, rng: &mut MasterRng) -> Result<Self::State>;

    /// Called when trial `trial` (1-based) starts: clears what does not carry over (traces).
    fn begin_trial(&self, state: &mut Self::State, trial: u64);

    /// Chooses the action for `observation` during trial `trial`, writing it into `action`.
    fn act<R: Rng + ?Sized>(
        &self,
        state: &mut Self::State,
        trial: u64,
        observation: &[f64],
        rng: &mut R,
        action: &mut [f64],
    );

    /// Learns from the last action's [`Step`] and the observation `next` it led to.
    ///
    /// On a terminal step ([`Step::terminated`]) nothing follows the action: the learner takes
    /// the next state's value as 0 and forgets what led there (traces), since `next` belongs to
    /// a new life when the environment [`restarted`](Step::restarted). On any other step,
    /// truncated ones included (a time limit is not a state of the task), it bootstraps from
    /// `next`. Learners that grow (new rules with random values) draw from `rng` only.
    fn learn<R: Rng + ?Sized>(
        &self,
        state: &mut Self::State,
        step: &Step,
        next: &[f64],
        rng: &mut R,
    );

    /// Named numbers of `state` for each trial's log line (rule counts, ...); none by default.
    /// The names must differ from the trial's own (`trial`, `reward`, `steps`) and from the
    /// environment's counters.
    fn metrics(&self, _state: &Self::State) -> Vec<(String, f64)> {
        Vec::new()
    }
}

/// What is kept of one trial for pictures: rewards per step, positions, collisions, and any
/// named per-step series the environment traces.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// The trial's number.
    pub trial: u64,
    /// The reward of every step.
    pub rewards: Vec<f64>,
    /// Positions (when the environment records them).
    pub positions: Vec<(f64, f64)>,
    /// Collision points (when the environment records them).
    pub collisions: Vec<(f64, f64)>,
    /// Named per-step series from [`Traced::traces`] (a biped's ZMP x and y, the desired ZMP,
    /// ...), in the environment's order. They go into checkpoints with the episode (only the
    /// first and the latest trial are kept), so an environment should trace a few numbers a
    /// step, not its whole state.
    #[serde(default)]
    pub traces: Vec<(String, Vec<f64>)>,
}

impl Episode {
    /// The trace named `name`, if the environment recorded one.
    pub fn trace(&self, name: &str) -> Option<&[f64]> {
        self.traces
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
}

/// An environment that can tell where its agent went, for [`Episode`]s.
pub trait Traced {
    /// Positions of this episode.
    fn positions(&self) -> Vec<(f64, f64)> {
        Vec::new()
    }
    /// Collision points of this episode.
    fn collision_points(&self) -> Vec<(f64, f64)> {
        Vec::new()
    }
    /// Named per-step series of this episode, for [`Episode::traces`] (none by default).
    fn traces(&self) -> Vec<(String, Vec<f64>)> {
        Vec::new()
    }
}

impl Traced for animat_arenas::ObstacleCourse {
    fn positions(&self) -> Vec<(f64, f64)> {
        self.trace().positions.clone()
    }
    fn collision_points(&self) -> Vec<(f64, f64)> {
        self.trace().collisions.clone()
    }
}

/// The state of a learner run: the learner's own, and the first and latest trials' episodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearnState<S> {
    /// The learner's state.
    pub learner: S,
    /// The first trial.
    pub first: Option<Episode>,
    /// The latest trial.
    pub last: Option<Episode>,
}

/// A learner in an environment, as an [`Evolver`]: one iteration is one trial.
///
/// Each trial draws one seed from the master generator, clones the environment template,
/// resets it and runs until the environment says the episode is done ([`Step::done`]) or for
/// `max_steps` steps, whichever comes first; the last step at `max_steps` is handed to the
/// learner as truncated. Terminal steps within the episode (the course's collisions) reach the
/// learner as such and the trial goes on from the environment's new observation. The report's
/// scores are the trial's total reward; its extra numbers are `trial`, `reward`, `steps`, the
/// environment's counters (collisions, ...) and the learner's [`Learner::metrics`], and per
/// step the series named by [`LearnerEvolver::with_step_log`].
pub struct LearnerEvolver<L, E> {
    learner: L,
    env: E,
    max_steps: usize,
    step_log: Vec<String>,
}

impl<L: Learner, E: Environment + Clone + Sync + Traced> LearnerEvolver<L, E> {
    /// A learner in copies of `env`; a trial stops after `max_steps` steps even when the
    /// environment does not end it.
    pub fn new(learner: L, env: E, max_steps: usize) -> Self {
        Self {
            learner,
            env,
            max_steps,
            step_log: Vec::new(),
        }
    }

    /// Also logs every step of a trial: for each of `names`, a per-step series of the episode
    /// (an environment trace, or one of the learner's [`Learner::metrics`], which is then
    /// recorded after every step into the episode's traces under its name) goes into the
    /// trial's log line as `<name>.1`, `<name>.2`, ... (step 1, 2, ...). A name that neither
    /// the environment nor the learner has is not logged.
    pub fn with_step_log(mut self, names: &[&str]) -> Self {
        self.step_log = names.iter().map(|n| n.to_string()).collect();
        self
    }

    /// The learner.
    pub fn learner(&self) -> &L {
        &self.learner
    }

    /// The environment template.
    pub fn environment(&self) -> &E {
        &self.env
    }

    /// Runs one trial of `state` with the generator seeded by `seed`.
    pub fn trial(
        &self,
        state: &mut L::State,
        trial: u64,
        seed: u64,
    ) -> Result<(Episode, Vec<(&'static str, f64)>)> {
        let mut r = rng::worker(seed);
        let mut env = self.env.clone();
        let mut obs = vec![0.0; env.observation_size()];
        let mut next = vec![0.0; env.observation_size()];
        let mut action = vec![0.0; env.action_size()];
        env.reset(&mut r, &mut obs);
        self.learner.begin_trial(state, trial);
        let mut rewards = Vec::with_capacity(self.max_steps);
        let mut metrics: Vec<(String, Vec<f64>)> = Vec::new();
        // Whether the step log names any of the learner's metrics (their names are fixed): if
        // not (it names only the environment's traces), they are not computed every step.
        let log_metrics = !self.step_log.is_empty()
            && self
                .learner
                .metrics(state)
                .iter()
                .any(|(name, _)| self.step_log.contains(name));
        for k in 0..self.max_steps {
            self.learner.act(state, trial, &obs, &mut r, &mut action);
            let mut s = env.step(&action, &mut r, &mut next)?;
            if !s.reward.is_finite() {
                return Err(Error::NonFinite {
                    generation: trial,
                    index: k,
                    value: s.reward,
                });
            }
            if let Some((i, v)) = next.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(Error::Other(format!(
                    "trial {trial}, step {}: observation value {i} is {v}, not a finite number",
                    k + 1
                )));
            }
            if k + 1 == self.max_steps {
                s.truncated = true;
            }
            self.learner.learn(state, &s, &next, &mut r);
            if log_metrics {
                for (name, v) in self.learner.metrics(state) {
                    if !self.step_log.contains(&name) {
                        continue;
                    }
                    match metrics.iter_mut().find(|(n, _)| *n == name) {
                        Some((_, series)) => series.push(v),
                        None => metrics.push((name, vec![v])),
                    }
                }
            }
            rewards.push(s.reward);
            std::mem::swap(&mut obs, &mut next);
            if s.done() {
                break;
            }
        }
        let episode = Episode {
            trial,
            rewards,
            positions: env.positions(),
            collisions: env.collision_points(),
            traces: env.traces().into_iter().chain(metrics).collect(),
        };
        Ok((episode, env.counters()))
    }
}

impl<L: Learner, E: Environment + Clone + Sync + Traced> Evolver for LearnerEvolver<L, E> {
    type State = LearnState<L::State>;
    type Best = L::State;

    fn objective(&self) -> Objective {
        Objective::Maximize
    }

    fn init(&self, rng: &mut MasterRng) -> Result<(Self::State, Report<L::State>)> {
        let learner = self.learner.init(rng)?;
        let nan = f64::NAN;
        // No trial yet: a report with no evaluations, which the executor does not record.
        let report = Report {
            stats: Stats {
                best: nan,
                mean: nan,
                worst: nan,
                std: nan,
            },
            evaluations: 0,
            champion: None,
            extra: Vec::new(),
        };
        Ok((
            LearnState {
                learner,
                first: None,
                last: None,
            },
            report,
        ))
    }

    fn step(
        &self,
        state: &mut Self::State,
        generation: u64,
        rng: &mut MasterRng,
    ) -> Result<Report<L::State>> {
        let seed = rng.next_u64();
        let (episode, counters) = self.trial(&mut state.learner, generation, seed)?;
        let total: f64 = episode.rewards.iter().sum();
        let steps = episode.rewards.len();
        let mut extra = vec![
            ("trial".to_string(), generation as f64),
            ("reward".to_string(), total),
            ("steps".to_string(), steps as f64),
        ];
        extra.extend(counters.into_iter().map(|(k, v)| (k.to_string(), v)));
        extra.extend(self.learner.metrics(&state.learner));
        for name in &self.step_log {
            let series = episode.trace(name).unwrap_or(&[]);
            extra.extend(
                series
                    .iter()
                    .enumerate()
                    .map(|(k, &v)| (format!("{name}.{}", k + 1), v)),
            );
        }
        if state.first.is_none() {
            state.first = Some(episode.clone());
        }
        state.last = Some(episode);
        Ok(Report {
            stats: Stats {
                best: total,
                mean: total,
                worst: total,
                std: 0.0,
            },
            evaluations: 1,
            champion: Some((total, state.learner.clone())),
            extra,
        })
    }
}
