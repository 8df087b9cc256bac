//! Several single-output learners side by side, each reading its own part of the observation and
//! writing one action value, all learning from the same reward.

use rand::Rng;

use animat_arenas::Step;

use super::Learner;
use crate::Result;
use crate::rng::MasterRng;

/// Learners trained together on one shared reward: part `k` reads the observation values at
/// `parts[k].inputs` and writes action value `k`. Its state is the parts' states in order; its
/// metrics are the parts' metrics, each name prefixed by the part's name and `_`.
#[derive(Clone, Debug)]
pub struct Team<L> {
    parts: Vec<Part<L>>,
}

/// One learner of a [`Team`].
#[derive(Clone, Debug)]
pub struct Part<L> {
    /// Its name (a prefix of its metrics).
    pub name: String,
    /// The learner.
    pub learner: L,
    /// The observation values it reads, in order.
    pub inputs: Vec<usize>,
}

impl<L> Team<L> {
    /// The learners side by side.
    pub fn new(parts: Vec<Part<L>>) -> Self {
        Self { parts }
    }

    /// The parts.
    pub fn parts(&self) -> &[Part<L>] {
        &self.parts
    }
}

fn gather(x: &[f64], idx: &[usize], out: &mut Vec<f64>) {
    out.clear();
    out.extend(idx.iter().map(|&i| x[i]));
}

impl<L: Learner> Learner for Team<L> {
    type State = Vec<L::State>;

    fn init(&self, rng: &mut MasterRng) -> Result<Self::State> {
        self.parts.iter().map(|p| p.learner.init(rng)).collect()
    }

    fn begin_trial(&self, state: &mut Self::State, trial: u64) {
        for (p, s) in self.parts.iter().zip(state) {
            p.learner.begin_trial(s, trial);
        }
    }

    fn act<R: Rng + ?Sized>(
        &self,
        state: &mut Self::State,
        trial: u64,
        observation: &[f64],
        rng: &mut R,
        action: &mut [f64],
    ) {
        let mut x = Vec::new();
        for (k, (p, s)) in self.parts.iter().zip(state).enumerate() {
            gather(observation, &p.inputs, &mut x);
            p.learner
                .act(s, trial, &x, rng, std::slice::from_mut(&mut action[k]));
        }
    }

    fn learn<R: Rng + ?Sized>(
        &self,
        state: &mut Self::State,
        step: &Step,
        next: &[f64],
        rng: &mut R,
    ) {
        let mut x = Vec::new();
        for (p, s) in self.parts.iter().zip(state) {
            gather(next, &p.inputs, &mut x);
            p.learner.learn(s, step, &x, rng);
        }
    }

    fn metrics(&self, state: &Self::State) -> Vec<(String, f64)> {
        self.parts
            .iter()
            .zip(state)
            .flat_map(|(p, s)| {
                p.learner
                    .metrics(s)
                    .into_iter()
                    .map(|(n, v)| (format!("{}_{n}", p.name), v))
            })
            .collect()
    }
}
