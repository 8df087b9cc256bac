//! # animat-arenas
//!
//! Simulated worlds that controllers are scored in. An arena knows nothing of fuzzy logic or of
//! genomes: it takes numbers (actions, candidate solutions) and gives numbers back (observations,
//! rewards, scores).
//!
//! * [`Environment`]: a step-wise world for lifetime learners (`reset`, then `step` per action).
//! * [`Arena`]: an episodic evaluator for evolution (`evaluate(candidate, rng) -> score`).
//! * Benchmarks: [`OneMax`] and [`Rastrigin`], defined exactly as the baselines' workloads; the
//!   [`Sphere`] and [`Rosenbrock`]'s valley.
//! * [`Objectives`]: an evaluator of several objectives at once, for multi-objective evolution;
//!   the test problems [`Zdt`] (ZDT1, ZDT2, ZDT3) and [`Dtlz2`] with their true fronts
//!   ([`KnownFront`]).
//! * [`ObstacleCourse`]: the infrared obstacle course of the fuzzy Q-learning robot.
//! * [`humanoid`]: a sagittal-plane humanoid walking with given hip parameters (multi-link ZMP).
//! * [`Maze`]: the sonar robot's maze of the fuzzy classifier systems, layouts in `arenas/layouts/`.
//! * [`Walker`]: the FSR biped walker of the posture controller, walker files in `arenas/robots/`.
//! * [`biped`]: a kinematic 12-joint biped with a static force model (identification data).
//!
//! ```
//! use animat_arenas::{Arena, Rastrigin};
//! use rand::SeedableRng;
//!
//! let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
//! let f = Rastrigin::new(3).evaluate(&[0.0, 0.0, 0.0][..], &mut rng).unwrap();
//! assert_eq!(f, 0.0);
//! ```

mod benchmarks;
pub mod biped;
mod course;
pub mod files;
pub mod fixed;
mod geometry;
pub mod humanoid;
mod maze;
mod moo;
mod walker;

pub use benchmarks::{OneMax, Rastrigin, Rosenbrock, Sphere, cos_2pi, rastrigin_sum};
pub use course::{COURSE_ACTIONS, CourseLayout, CourseRobot, ObstacleCourse, Trace};
pub use maze::{
    DistanceField, Ending, FIELD_CELL, Maze, MazeLayout, Proximity, SONAR_ANGLES, SonarRobot,
};
pub use moo::{Dtlz2, KnownFront, UNIT_BOX, ZDT3_PIECES, Zdt, ZdtKind, unit_ball_orthant};

pub use walker::{Carry, G, MIN_DT, Sense, Side, Stride, Walker, WalkerSpec, fsr_read, fsr_zmp};

use rand::Rng;

/// Errors an arena reports instead of panicking.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ArenaError {
    /// The candidate does not fit the arena (wrong length, say).
    #[error("candidate does not fit the arena: {0}")]
    Candidate(String),
    /// The simulation produced a non-finite value.
    #[error("simulation diverged: {0}")]
    Diverged(String),
    /// A layout or arena file is malformed.
    #[error("{file}: field `{field}`{} = {value}: {reason}", line.map_or(String::new(), |l| format!(" (line {l})")))]
    Layout {
        /// The file.
        file: String,
        /// The field (dotted path; `-` for the file as a whole).
        field: String,
        /// The offending value, as text.
        value: String,
        /// What is wrong with it.
        reason: String,
        /// The field's line in the file, when it is known.
        line: Option<usize>,
    },
}

impl ArenaError {
    /// A [`ArenaError::Layout`] of `file`: `field` = `value` is refused for `reason` (its line is
    /// found later, by [`ArenaError::placed`], when the file's text is at hand).
    pub fn layout(
        file: &str,
        field: &str,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        ArenaError::Layout {
            file: file.into(),
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
            line: None,
        }
    }

    /// This error with the line of its field in `text` (the file's TOML text) filled in.
    pub fn placed(self, text: &str) -> Self {
        match self {
            ArenaError::Layout {
                file,
                field,
                value,
                reason,
                line: None,
            } => ArenaError::Layout {
                line: files::line_of_field(text, &field),
                file,
                field,
                value,
                reason,
            },
            e => e,
        }
    }
}

/// Refuses the first of `values` (field, value, largest value, unit) that is not in `(0, max]`,
/// naming `file`, the field and the value: the one check of a file's physical sizes.
pub(crate) fn positive_within(
    file: &str,
    values: &[(&str, f64, f64, &str)],
) -> Result<(), ArenaError> {
    match values.iter().find(|(_, v, max, _)| !(*v > 0.0 && v <= max)) {
        Some((field, v, max, unit)) => Err(ArenaError::layout(
            file,
            field,
            format!("{v:?}"),
            format!("must be in (0, {max}] {unit}"),
        )),
        None => Ok(()),
    }
}

/// An episodic evaluator: scores one candidate.
///
/// `C` is what the arena reads: a slice of numbers for a benchmark function, a controller for a
/// robot arena. `evaluate` must be a pure function of the candidate and the generator, so that a
/// run is reproducible for any thread count.
pub trait Arena<C: ?Sized>: Sync {
    /// Scores `candidate`; stochastic arenas draw from `rng` only.
    fn evaluate<R: Rng + ?Sized>(&self, candidate: &C, rng: &mut R) -> Result<f64, ArenaError>;

    /// True when smaller scores are better (a cost), false for a fitness (the default).
    fn lower_is_better(&self) -> bool {
        false
    }

    /// Whether the arena scores a whole generation in one call, [`Arena::evaluate_batch`]
    /// (false, the default: the evolvers score candidates one by one with
    /// [`Arena::evaluate`], in parallel). An arena whose cost lies in a call to something
    /// outside Rust (a function of another language over an array of the whole generation)
    /// answers true; the evolvers that support it (CMA-ES, differential evolution, the GA
    /// without lifetime learning) then call `evaluate_batch` once per generation instead.
    fn batched(&self) -> bool {
        false
    }

    /// Scores every one of `candidates` into `scores` (as long), in one call; called only
    /// when [`Arena::batched`] says so. Such an arena draws no randomness: the scores must be
    /// a function of the candidates alone. The default refuses (an arena that is not batched).
    fn evaluate_batch(&self, candidates: &[&C], scores: &mut [f64]) -> Result<(), ArenaError> {
        let _ = scores;
        Err(ArenaError::Candidate(format!(
            "this arena scores candidates one at a time, not a batch of {}",
            candidates.len()
        )))
    }
}

/// An evaluator of several objectives at once: what a multi-objective evolver (NSGA-II) scores
/// a candidate in, where [`Arena`] gives one score.
///
/// Each objective has its own direction ([`Objectives::lower_is_better`]) and name; the
/// evaluation writes all of them into a caller's buffer, so the hot loop allocates nothing. Like
/// [`Arena::evaluate`], [`Objectives::evaluate_into`] must be a pure function of the candidate
/// and the generator, so that a run is reproducible for any thread count; it may return
/// non-finite values, which the evolver refuses (naming the generation and the arena).
///
/// ```
/// use animat_arenas::{ArenaError, Objectives};
/// use rand::Rng;
///
/// /// Schaffer's problem: minimise x^2 and (x - 2)^2.
/// struct Schaffer;
/// impl Objectives<[f64]> for Schaffer {
///     fn count(&self) -> usize {
///         2
///     }
///     fn label(&self) -> String {
///         "Schaffer's problem".into()
///     }
///     fn evaluate_into<R: Rng + ?Sized>(
///         &self,
///         x: &[f64],
///         _: &mut R,
///         out: &mut [f64],
///     ) -> Result<(), ArenaError> {
///         out[0] = x[0] * x[0];
///         out[1] = (x[0] - 2.0) * (x[0] - 2.0);
///         Ok(())
///     }
/// }
/// let mut rng = <rand_xoshiro::Xoshiro256PlusPlus as rand::SeedableRng>::seed_from_u64(1);
/// let mut f = [0.0; 2];
/// Schaffer.evaluate_into(&[1.0][..], &mut rng, &mut f).unwrap();
/// assert_eq!(f, [1.0, 1.0]);
/// assert!(Schaffer.lower_is_better(1));
/// assert_eq!(Schaffer.name(1), "f2");
/// ```
pub trait Objectives<C: ?Sized>: Sync {
    /// How many objectives every evaluation gives (at least 1).
    fn count(&self) -> usize;

    /// True when smaller values of objective `k` (from 0) are better, a cost (the default), false
    /// when larger ones are, a fitness.
    fn lower_is_better(&self, k: usize) -> bool {
        let _ = k;
        true
    }

    /// The name of objective `k` (from 0), for logs, files and pictures: `f1`, `f2`, ... by
    /// default.
    fn name(&self, k: usize) -> String {
        format!("f{}", k + 1)
    }

    /// What the arena is, for messages ("ZDT1 with 30 variables").
    fn label(&self) -> String;

    /// Writes the [`count`](Objectives::count) objectives of `candidate` into `out` (of that
    /// length); stochastic arenas draw from `rng` only.
    fn evaluate_into<R: Rng + ?Sized>(
        &self,
        candidate: &C,
        rng: &mut R,
        out: &mut [f64],
    ) -> Result<(), ArenaError>;

    /// Whether the arena scores a whole generation in one call,
    /// [`Objectives::evaluate_batch`], as [`Arena::batched`] (false, the default).
    fn batched(&self) -> bool {
        false
    }

    /// Writes the objectives of every one of `candidates` into `out`, row by row (candidate
    /// `i`'s objective `k` at `i * count + k`), in one call; called only when
    /// [`Objectives::batched`] says so, and drawing no randomness. The default refuses.
    fn evaluate_batch(&self, candidates: &[&C], out: &mut [f64]) -> Result<(), ArenaError> {
        let _ = out;
        Err(ArenaError::Candidate(format!(
            "this arena scores candidates one at a time, not a batch of {}",
            candidates.len()
        )))
    }
}

/// What one [`Environment::step`] gives besides the new observation.
///
/// Gymnasium's convention, with one addition for worlds that go on after a terminal state:
///
/// | `terminated` | `truncated` | `restarted` | for a learner | the episode |
/// |---|---|---|---|---|
/// | false | false | - | bootstraps from the observation | goes on |
/// | false | true | - | bootstraps (a time limit is not a state of the task) | ends |
/// | true | any | false | `V = 0`, traces cleared | ends |
/// | true | false | true | `V = 0`, traces cleared; the observation is the new life's first | goes on |
///
/// The obstacle course is the last row: a collision ends a life (terminal for learning), the
/// robot is put at a new pose and the trial goes on, like Gymnasium's autoreset within one
/// episode. [`Step::done`] says whether the episode is over.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The reward for the action just taken.
    pub reward: f64,
    /// The action led to a terminal state: nothing that follows is its consequence, so a
    /// learner takes the value of the next state as 0.
    pub terminated: bool,
    /// The episode was cut short by a limit outside the task (the step limit): the observation
    /// is a state like any other and a learner still bootstraps from it.
    pub truncated: bool,
    /// Only with `terminated`: the environment has begun a new life within the same episode (a
    /// respawn) and the observation written is that life's first; the episode goes on.
    pub restarted: bool,
}

impl Step {
    /// A step within the episode: not terminal, not truncated.
    pub fn running(reward: f64) -> Self {
        Self {
            reward,
            terminated: false,
            truncated: false,
            restarted: false,
        }
    }

    /// True when the episode is over: truncated, or terminated without a new life.
    pub fn done(&self) -> bool {
        self.truncated || (self.terminated && !self.restarted)
    }
}

/// A step-wise world for lifetime learners.
///
/// Observations are written into a caller-owned buffer of [`Environment::observation_size`]
/// numbers, so the hot loop allocates nothing.
pub trait Environment: Send {
    /// Number of observation values.
    fn observation_size(&self) -> usize;
    /// Number of action values.
    fn action_size(&self) -> usize;
    /// Starts an episode and writes the first observation.
    fn reset<R: Rng + ?Sized>(&mut self, rng: &mut R, observation: &mut [f64]);
    /// Applies `action`, advances one control period and writes the next observation (after a
    /// terminal step with [`Step::restarted`], the first observation of the new life).
    fn step<R: Rng + ?Sized>(
        &mut self,
        action: &[f64],
        rng: &mut R,
        observation: &mut [f64],
    ) -> Result<Step, ArenaError>;

    /// Numbers of the episode so far worth logging (collisions, ...), by name.
    fn counters(&self) -> Vec<(&'static str, f64)> {
        Vec::new()
    }
}
