//! A learner trained in two stages, as the DFQL hip-gait paper trains its controllers: a coarse
//! stage (its own environment: reward and adjustments) until a stopping rule, whose learnt state
//! is then handed over as the initial knowledge of a separate fine stage (another environment).
//! One iteration is one trial of the stage that is running.

use serde::{Deserialize, Serialize};

use animat_arenas::Environment;

use super::{LearnState, Learner, LearnerEvolver, Traced};
use crate::evolve::{Evolver, Report};
use crate::rng::MasterRng;
use crate::{Error, Result};

/// Which stages a run trains.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stages {
    /// The coarse stage until its stopping rule, then the fine stage from its result.
    #[default]
    Both,
    /// The coarse stage only (its stopping rule marks the state that is kept; learning goes on).
    Coarse,
    /// The fine stage only, from the fine learner's own initial state (a prior rule base).
    Fine,
}

/// The stage of a trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// The coarse stage.
    Coarse,
    /// The fine stage.
    Fine,
}

impl Phase {
    /// 1 for the coarse stage, 2 for the fine one (the log's `stage`).
    pub fn number(self) -> f64 {
        match self {
            Phase::Coarse => 1.0,
            Phase::Fine => 2.0,
        }
    }
}

/// When the coarse stage ends: after `budget` trials, or when the trial's `criterion` (a number
/// of its report, minimised) has not fallen below its lowest value so far for `patience`
/// trials in a row, whichever comes first.
#[derive(Clone, Debug, PartialEq)]
pub struct StopRule {
    /// The report's number watched (the hip: `p_last`, P at the trial's last cycle).
    pub criterion: &'static str,
    /// Trials without a new lowest value that end the stage.
    pub patience: u64,
    /// Trials that end the stage at the latest.
    pub budget: u64,
}

/// A learner whose fine stage starts from what its coarse stage learnt.
pub trait Handoff: Learner {
    /// The fine stage's initial state made from the coarse stage's final state `coarse` (drawing
    /// what it draws from `rng`).
    fn handoff(&self, coarse: &Self::State, rng: &mut MasterRng) -> Result<Self::State>;
}

impl<L: Handoff> Handoff for super::Team<L> {
    fn handoff(&self, coarse: &Self::State, rng: &mut MasterRng) -> Result<Self::State> {
        self.parts()
            .iter()
            .zip(coarse)
            .map(|(p, s)| p.learner.handoff(s, rng))
            .collect()
    }
}

/// The state of a [`Staged`] run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StagedState<S> {
    /// The stage that is running.
    pub phase: Phase,
    /// The running stage's learner and its first and latest trials.
    pub current: LearnState<S>,
    /// The coarse stage as its stopping rule found it (its rule base is what the fine stage
    /// starts from); `None` before.
    pub coarse: Option<LearnState<S>>,
    /// The fine stage's initial state (handed over or its own); `None` before.
    pub fine_start: Option<S>,
    /// Trials of the running stage so far.
    pub stage_trials: u64,
    /// The lowest criterion of the coarse stage so far.
    pub lowest: f64,
    /// Coarse trials since the lowest one.
    pub since_lowest: u64,
    /// The trial the coarse stage's stopping rule ended it at.
    pub converged: Option<u64>,
}

/// A learner trained in stages: the coarse stage in `coarse`'s environment, then (for
/// [`Stages::Both`]) the fine stage in `fine`'s, from the coarse stage's final state through
/// [`Handoff::handoff`]. Its reports are those of the trial's stage with `stage` (1, 2) and
/// `stage_trial` (1, 2, ... within the stage) added, and `converged` (the trial the coarse stage
/// ended at, 0 before).
pub struct Staged<L, E> {
    coarse: LearnerEvolver<L, E>,
    fine: LearnerEvolver<L, E>,
    stages: Stages,
    stop: StopRule,
}

impl<L: Handoff, E: Environment + Clone + Sync + Traced> Staged<L, E> {
    /// The two stages, which run, and when the coarse one ends.
    pub fn new(
        coarse: LearnerEvolver<L, E>,
        fine: LearnerEvolver<L, E>,
        stages: Stages,
        stop: StopRule,
    ) -> Self {
        Self {
            coarse,
            fine,
            stages,
            stop,
        }
    }

    /// The coarse stage.
    pub fn coarse(&self) -> &LearnerEvolver<L, E> {
        &self.coarse
    }

    /// The fine stage.
    pub fn fine(&self) -> &LearnerEvolver<L, E> {
        &self.fine
    }

    /// Which stages run.
    pub fn stages(&self) -> Stages {
        self.stages
    }
}

impl<L: Handoff, E: Environment + Clone + Sync + Traced> Evolver for Staged<L, E> {
    type State = StagedState<L::State>;
    type Best = L::State;

    fn objective(&self) -> animat_genomes::Objective {
        animat_genomes::Objective::Maximize
    }

    fn init(&self, rng: &mut MasterRng) -> Result<(Self::State, Report<L::State>)> {
        let (phase, ev) = match self.stages {
            Stages::Fine => (Phase::Fine, &self.fine),
            _ => (Phase::Coarse, &self.coarse),
        };
        let (current, report) = ev.init(rng)?;
        Ok((
            StagedState {
                phase,
                fine_start: (phase == Phase::Fine).then(|| current.learner.clone()),
                current,
                coarse: None,
                stage_trials: 0,
                lowest: f64::INFINITY,
                since_lowest: 0,
                converged: None,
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
        let ev = match state.phase {
            Phase::Coarse => &self.coarse,
            Phase::Fine => &self.fine,
        };
        let mut report = ev.step(&mut state.current, generation, rng)?;
        state.stage_trials += 1;
        report.extra.push(("stage".into(), state.phase.number()));
        report
            .extra
            .push(("stage_trial".into(), state.stage_trials as f64));
        if state.phase == Phase::Coarse && state.converged.is_none() {
            let c = self.stop.criterion;
            let value = report
                .extra
                .iter()
                .find(|(n, _)| n == c)
                .map(|(_, v)| *v)
                .ok_or_else(|| {
                    Error::Other(format!("the stopping rule's `{c}` is not reported"))
                })?;
            if value < state.lowest {
                state.lowest = value;
                state.since_lowest = 0;
            } else {
                state.since_lowest += 1;
            }
            if state.since_lowest >= self.stop.patience || state.stage_trials >= self.stop.budget {
                state.converged = Some(generation);
                state.coarse = Some(state.current.clone());
                if self.stages == Stages::Both {
                    let fine = self.fine.learner().handoff(&state.current.learner, rng)?;
                    state.fine_start = Some(fine.clone());
                    state.current = LearnState {
                        learner: fine,
                        first: None,
                        last: None,
                    };
                    state.phase = Phase::Fine;
                    state.stage_trials = 0;
                }
            }
        }
        report
            .extra
            .push(("converged".into(), state.converged.unwrap_or(0) as f64));
        Ok(report)
    }
}
