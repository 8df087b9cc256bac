//! The learner mode's hooks on a toy world: terminal steps within a trial, truncation at the
//! step limit, the learner's generator and metrics, and named per-step traces in episodes.

use animat::arenas::{ArenaError, Environment, Step};
use animat::evolve::Evolver;
use animat::learn::{Episode, LearnState, Learner, LearnerEvolver, Traced};
use animat::rng::MasterRng;
use rand::{Rng, RngExt};

/// A corridor: the observation is the position, each step moves one cell. At `wall` the walker
/// hits a wall (terminal) and, when `respawn`, starts again at 0 within the same episode; the
/// episode's own limit is `limit` steps.
#[derive(Clone)]
struct Corridor {
    wall: u32,
    respawn: bool,
    limit: u32,
    pos: u32,
    steps: u32,
    seen: Vec<f64>,
    desired: Vec<f64>,
}

impl Corridor {
    fn new(wall: u32, respawn: bool, limit: u32) -> Self {
        Self {
            wall,
            respawn,
            limit,
            pos: 0,
            steps: 0,
            seen: Vec::new(),
            desired: Vec::new(),
        }
    }
}

impl Environment for Corridor {
    fn observation_size(&self) -> usize {
        1
    }
    fn action_size(&self) -> usize {
        1
    }
    fn reset<R: Rng + ?Sized>(&mut self, _rng: &mut R, observation: &mut [f64]) {
        self.pos = 0;
        self.steps = 0;
        self.seen.clear();
        self.desired.clear();
        observation[0] = 0.0;
    }
    fn step<R: Rng + ?Sized>(
        &mut self,
        action: &[f64],
        _rng: &mut R,
        observation: &mut [f64],
    ) -> Result<Step, ArenaError> {
        self.steps += 1;
        self.pos += 1;
        self.desired.push(action[0]);
        let terminated = self.pos == self.wall;
        if terminated && self.respawn {
            self.pos = 0;
        }
        observation[0] = self.pos as f64;
        self.seen.push(observation[0]);
        Ok(Step {
            reward: if terminated { -1.0 } else { 1.0 },
            terminated,
            truncated: self.steps >= self.limit,
            restarted: terminated && self.respawn,
        })
    }
}

impl Traced for Corridor {
    fn traces(&self) -> Vec<(String, Vec<f64>)> {
        vec![
            ("position".into(), self.seen.clone()),
            ("desired".into(), self.desired.clone()),
        ]
    }
}

/// Records every step it is given, and draws one number from the generator per step.
struct Recorder;

#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct Seen {
    /// (reward, terminated, truncated, next observation, a draw from the learn generator).
    steps: Vec<(f64, bool, bool, f64, u32)>,
}

impl Learner for Recorder {
    type State = Seen;
    fn init(&self, _rng: &mut MasterRng) -> animat::Result<Seen> {
        Ok(Seen::default())
    }
    fn begin_trial(&self, state: &mut Seen, _trial: u64) {
        state.steps.clear();
    }
    fn act<R: Rng + ?Sized>(
        &self,
        state: &mut Seen,
        _trial: u64,
        _observation: &[f64],
        _rng: &mut R,
        action: &mut [f64],
    ) {
        action[0] = state.steps.len() as f64 * 0.5;
    }
    fn learn<R: Rng + ?Sized>(&self, state: &mut Seen, step: &Step, next: &[f64], rng: &mut R) {
        let draw = rng.random_range(0..1000u32);
        state
            .steps
            .push((step.reward, step.terminated, step.truncated, next[0], draw));
    }
    fn metrics(&self, state: &Seen) -> Vec<(String, f64)> {
        let terminal = state.steps.iter().filter(|s| s.1).count();
        vec![("terminal_steps".into(), terminal as f64)]
    }
}

fn flags(s: &Seen) -> Vec<(bool, bool)> {
    s.steps.iter().map(|s| (s.1, s.2)).collect()
}

#[test]
fn a_respawn_is_terminal_for_learning_and_the_trial_goes_on_to_its_limit() {
    // Wall at 3 with respawn, no limit of its own within 6 steps: the trial runs 6 steps, the
    // third is terminal, the sixth is truncated by the trial's step limit.
    let run = LearnerEvolver::new(Recorder, Corridor::new(3, true, 100), 6);
    let mut s = Seen::default();
    let (ep, _) = run.trial(&mut s, 1, 7).unwrap();
    assert_eq!(ep.rewards, vec![1.0, 1.0, -1.0, 1.0, 1.0, -1.0]);
    let (f, t) = (false, true);
    assert_eq!(
        flags(&s),
        vec![(f, f), (f, f), (t, f), (f, f), (f, f), (t, t)]
    );
    // After the terminal step the learner saw the new life's first observation (0).
    let next: Vec<f64> = s.steps.iter().map(|s| s.3).collect();
    assert_eq!(next, vec![1.0, 2.0, 0.0, 1.0, 2.0, 0.0]);
}

#[test]
fn a_terminal_step_without_respawn_ends_the_trial_and_the_environment_limit_truncates() {
    let run = LearnerEvolver::new(Recorder, Corridor::new(4, false, 100), 50);
    let mut s = Seen::default();
    let (ep, _) = run.trial(&mut s, 1, 7).unwrap();
    assert_eq!(ep.rewards.len(), 4);
    assert_eq!(s.steps.last().map(|s| (s.1, s.2)), Some((true, false)));
    // The environment's own limit (5 steps) before the wall at 9: truncated, and the end.
    let run = LearnerEvolver::new(Recorder, Corridor::new(9, false, 5), 50);
    let (ep, _) = run.trial(&mut s, 1, 7).unwrap();
    assert_eq!(ep.rewards.len(), 5);
    assert_eq!(s.steps.last().map(|s| (s.1, s.2)), Some((false, true)));
}

#[test]
fn learn_draws_from_the_trial_generator_reproducibly() {
    let run = LearnerEvolver::new(Recorder, Corridor::new(3, true, 100), 20);
    let draws = |seed| {
        let mut s = Seen::default();
        run.trial(&mut s, 1, seed).unwrap();
        s.steps.iter().map(|s| s.4).collect::<Vec<_>>()
    };
    assert_eq!(draws(1), draws(1));
    assert_ne!(draws(1), draws(2));
}

#[test]
fn episodes_carry_named_traces_and_the_report_the_learner_metrics() {
    let run = LearnerEvolver::new(Recorder, Corridor::new(3, true, 100), 5);
    let mut rng = animat::rng::master(1);
    let (mut state, _) = run.init(&mut rng).unwrap();
    let report = run.step(&mut state, 1, &mut rng).unwrap();
    let metric = report.extra.iter().find(|(k, _)| k == "terminal_steps");
    assert_eq!(metric, Some(&("terminal_steps".to_string(), 1.0)));
    let LearnState { first, .. } = &state;
    let ep = first.as_ref().unwrap();
    assert_eq!(ep.trace("position"), Some(&[1.0, 2.0, 0.0, 1.0, 2.0][..]));
    assert_eq!(ep.trace("desired"), Some(&[0.0, 0.5, 1.0, 1.5, 2.0][..]));
    assert_eq!(ep.trace("zmp_x"), None);
    // Traces go into checkpoints with the episode.
    let cfg = bincode::config::standard();
    let bytes = bincode::serde::encode_to_vec(ep, cfg).unwrap();
    let (back, _): (Episode, usize) = bincode::serde::decode_from_slice(&bytes, cfg).unwrap();
    assert_eq!(&back, ep);
    // JSON without the field (an episode from before traces existed) reads as no traces.
    let json = serde_json::json!({"trial": 1, "rewards": [1.0], "positions": [], "collisions": []});
    let old: Episode = serde_json::from_value(json).unwrap();
    assert!(old.traces.is_empty());
}
