//! Fuzzy Q-learning (Glorennec and Jouffe; the FQL obstacle-avoidance paper): rules with competing discrete actions.

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use animat_arenas::Step;

use super::Learner;
use crate::fuzzy::{FuzzySystem, Mf, Term, Variable};
use crate::rng::MasterRng;
use crate::{Error, Result};

/// The exploration schedule `epsilon = numerator / (offset + T)` for trial `T` (the paper: 2/(10+T)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Epsilon {
    /// Numerator (>= 0; 0 = always greedy).
    pub numerator: f64,
    /// Offset (> 0).
    pub offset: f64,
}

impl Epsilon {
    /// The exploration probability in trial `trial`.
    pub fn at(&self, trial: u64) -> f64 {
        (self.numerator / (self.offset + trial as f64)).clamp(0.0, 1.0)
    }
}

/// How q-values are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum QStore {
    /// 64-bit floats.
    #[default]
    Float,
    /// Signed 32-bit fixed point with 16 fraction bits (Q16.16), as an embedded robot keeps
    /// its table in EEPROM; every update is rounded to the nearest step of 2^-16.
    I32,
    /// Signed 16-bit fixed point with 8 fraction bits (Q8.8); steps of 2^-8.
    I16,
}

/// A q-table in one of the [`QStore`] formats.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum QTable {
    /// Floats.
    Float(Vec<f64>),
    /// Fixed point: raw integers, fraction bits, and the integer range of the format.
    Fixed {
        /// Raw values.
        raw: Vec<i32>,
        /// Fraction bits.
        frac: u32,
        /// Smallest raw value.
        min: i32,
        /// Largest raw value.
        max: i32,
    },
}

impl QTable {
    fn new(store: QStore, init: &[f64]) -> Self {
        match store {
            QStore::Float => QTable::Float(init.to_vec()),
            QStore::I32 | QStore::I16 => {
                let (frac, min, max) = if store == QStore::I32 {
                    (16, i32::MIN, i32::MAX)
                } else {
                    (8, i16::MIN as i32, i16::MAX as i32)
                };
                let mut t = QTable::Fixed {
                    raw: vec![0; init.len()],
                    frac,
                    min,
                    max,
                };
                for (k, &v) in init.iter().enumerate() {
                    t.set(k, v);
                }
                t
            }
        }
    }

    /// The value at `k`.
    #[inline]
    pub fn get(&self, k: usize) -> f64 {
        match self {
            QTable::Float(v) => v[k],
            QTable::Fixed { raw, frac, .. } => raw[k] as f64 / (1u64 << frac) as f64,
        }
    }

    /// Sets the value at `k` (rounded and saturated in fixed point).
    #[inline]
    pub fn set(&mut self, k: usize, x: f64) {
        match self {
            QTable::Float(v) => v[k] = x,
            QTable::Fixed {
                raw,
                frac,
                min,
                max,
            } => {
                let r = (x * (1u64 << *frac) as f64)
                    .round()
                    .clamp(*min as f64, *max as f64);
                raw[k] = r as i32;
            }
        }
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        match self {
            QTable::Float(v) => v.len(),
            QTable::Fixed { raw, .. } => raw.len(),
        }
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A prior rule base that sets the initial q-values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Prior {
    /// A `.fll` or `.fis` controller with the same inputs (in order) and one output.
    pub file: String,
    /// The initial q-value of the action the prior recommends in each rule.
    #[serde(default = "one")]
    pub value: f64,
}

fn one() -> f64 {
    1.0
}

/// Parameters of fuzzy Q-learning.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FqlParams {
    /// Learning rate (the paper: 0.0001).
    #[serde(default = "alpha")]
    pub alpha: f64,
    /// Discount factor (0.9).
    #[serde(default = "gamma")]
    pub gamma: f64,
    /// Trace decay (0.3).
    #[serde(default = "lambda")]
    pub lambda: f64,
    /// Exploration schedule (2 / (10 + T)).
    #[serde(default = "epsilon")]
    pub epsilon: Epsilon,
    /// The discrete actions every rule chooses among (the course's five by default).
    #[serde(default = "actions")]
    pub actions: Vec<f64>,
    /// Initial q-value of every rule and action.
    #[serde(default)]
    pub q_init: f64,
    /// The initial q-values (a prior's too) are uniform in `[q, q + q_spread]` above `q_init` or
    /// the prior's value, drawn from the run's
    /// generator when the learner starts (default 0: exactly those, ties broken at random). The
    /// hip baselines set 0.5 with `q_init = 0`, DFQL's rule with `k_q = 1`.
    #[serde(default)]
    pub q_spread: f64,
    /// How q-values are stored.
    #[serde(default)]
    pub q_store: QStore,
    /// Initial q-values from a rule base.
    #[serde(default)]
    pub prior: Option<Prior>,
}

fn alpha() -> f64 {
    1e-4
}
fn gamma() -> f64 {
    0.9
}
fn lambda() -> f64 {
    0.3
}
fn epsilon() -> Epsilon {
    Epsilon {
        numerator: 2.0,
        offset: 10.0,
    }
}
fn actions() -> Vec<f64> {
    animat_arenas::COURSE_ACTIONS.to_vec()
}

impl Default for FqlParams {
    fn default() -> Self {
        Self {
            alpha: alpha(),
            gamma: gamma(),
            lambda: lambda(),
            epsilon: epsilon(),
            actions: actions(),
            q_init: 0.0,
            q_spread: 0.0,
            q_store: QStore::Float,
            prior: None,
        }
    }
}

impl FqlParams {
    /// Checks every field; the error names the field and the value.
    pub fn check(&self) -> Result<()> {
        let bad =
            |field: &str, value: String, expected: &str| Err(Error::param(field, value, expected));
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return bad("alpha", self.alpha.to_string(), "a learning rate in (0, 1]");
        }
        if !(0.0..1.0).contains(&self.gamma) {
            return bad(
                "gamma",
                self.gamma.to_string(),
                "a discount factor in [0, 1)",
            );
        }
        if !(0.0..=1.0).contains(&self.lambda) {
            return bad("lambda", self.lambda.to_string(), "a trace decay in [0, 1]");
        }
        let e = self.epsilon;
        if !(e.numerator >= 0.0
            && e.numerator.is_finite()
            && e.offset > 0.0
            && e.offset.is_finite())
        {
            return bad(
                "epsilon",
                format!("{} / ({} + T)", e.numerator, e.offset),
                "numerator >= 0 and offset > 0",
            );
        }
        if e.numerator / (e.offset + 1.0) > 1.0 {
            return bad(
                "epsilon",
                format!("{} / ({} + T)", e.numerator, e.offset),
                "a probability: numerator <= offset + 1",
            );
        }
        if self.actions.is_empty() || self.actions.iter().any(|a| !a.is_finite()) {
            return bad(
                "actions",
                format!("{:?}", self.actions),
                "at least one finite action",
            );
        }
        if !self.q_init.is_finite() {
            return bad("q_init", self.q_init.to_string(), "a finite number");
        }
        if !(self.q_spread >= 0.0 && self.q_spread.is_finite()) {
            return bad("q_spread", self.q_spread.to_string(), "a number >= 0");
        }
        if let Some(p) = &self.prior
            && !p.value.is_finite()
        {
            return bad("prior.value", p.value.to_string(), "a finite number");
        }
        Ok(())
    }
}

/// Fuzzy Q-learning over a grid of rules: one rule per combination of the inputs' terms.
///
/// Each rule `i` holds one q-value per action `j`. Per step (the paper's eqs. 2 to 7), with
/// `phi_i` the normalised firing strength of rule `i`:
/// * every firing rule picks an action `i°`, at random with probability `epsilon(T)`, else its
///   best (`i*`; ties broken at random);
/// * the action is `a = sum phi_i a[i°]`, its value `Q = sum phi_i q[i, i°]`;
/// * traces decay by `lambda gamma` and the chosen actions gain `phi_i`;
/// * after the reward `r` and the next state `y`: `V(y) = sum phi_i(y) q[i, i*]`,
///   `dQ = r + gamma V(y) - Q`, and every `q[i, j] += alpha dQ e[i, j]`;
/// * on a terminal step ([`Step::terminated`]: the course's collision) `V(y) = 0`, so
///   `dQ = r - Q`, and the traces are cleared after the update: the next life does not credit
///   the actions of the last. A truncated step (the trial's time limit) bootstraps as usual.
///
/// Its log metric ([`Learner::metrics`]) is `rules_learnt`: the rules whose q-values have moved
/// from their initial values (`q_init` or the prior's; with `q_spread > 0` every rule counts).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fql {
    params: FqlParams,
    inputs: Vec<Variable>,
    /// The term of each input in each rule, rule-major.
    rules: Vec<Vec<usize>>,
    initial: Vec<f64>,
}

/// The state of an [`Fql`] learner.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FqlState {
    /// q-values, rule-major (`q[i * actions + j]`).
    pub q: QTable,
    /// Eligibility traces, like `q`.
    pub e: Vec<f64>,
    /// The action each rule chose at the last step (meaningful where `phi > 0`).
    pub chosen: Vec<usize>,
    /// Normalised firing strengths at the last step.
    pub phi: Vec<f64>,
    /// `Q(x, a)` of the last step.
    pub q_sa: f64,
    /// The last inferred action.
    pub action: f64,
    /// The last TD error.
    pub td: f64,
}

/// The default inputs of the obstacle course: three readings on `[0, 255]`, each with `far`
/// (left shoulder, 1 at 0), `medium` (peak at 127.5) and `near` (right shoulder, 1 at 255).
pub fn course_inputs() -> Vec<Variable> {
    ["left", "front", "right"]
        .iter()
        .map(|n| Variable {
            name: n.to_string(),
            range: (0.0, 255.0),
            terms: vec![
                Term {
                    name: "far".into(),
                    mf: Mf::Triangle {
                        a: 0.0,
                        b: 0.0,
                        c: 127.5,
                    },
                },
                Term {
                    name: "medium".into(),
                    mf: Mf::Triangle {
                        a: 0.0,
                        b: 127.5,
                        c: 255.0,
                    },
                },
                Term {
                    name: "near".into(),
                    mf: Mf::Triangle {
                        a: 127.5,
                        b: 255.0,
                        c: 255.0,
                    },
                },
            ],
        })
        .collect()
}

/// The index of the action nearest to `y` (the first of equally near ones): the action a
/// prior rule recommends. `actions` is not empty (checked with the parameters).
pub(super) fn nearest_action(actions: &[f64], y: f64) -> usize {
    (0..actions.len())
        .min_by(|&a, &b| (actions[a] - y).abs().total_cmp(&(actions[b] - y).abs()))
        .expect("at least one action")
}

impl Fql {
    /// A learner over `inputs` (all combinations of their terms are the rules).
    pub fn new(params: FqlParams, inputs: Vec<Variable>) -> Result<Self> {
        params.check()?;
        if inputs.is_empty() || inputs.iter().any(|v| v.terms.is_empty()) {
            return Err(Error::Param {
                field: "inputs".into(),
                value: format!("{} inputs", inputs.len()),
                expected: "at least one input, each with terms".into(),
            });
        }
        let mut rules: Vec<Vec<usize>> = vec![Vec::new()];
        for v in &inputs {
            rules = rules
                .into_iter()
                .flat_map(|r| {
                    (0..v.terms.len()).map(move |t| {
                        let mut r = r.clone();
                        r.push(t);
                        r
                    })
                })
                .collect();
        }
        let initial = vec![params.q_init; rules.len() * params.actions.len()];
        Ok(Self {
            params,
            inputs,
            rules,
            initial,
        })
    }

    /// Sets the initial q-values from a prior rule base: in each rule, the action nearest to
    /// what `prior` outputs at the rule's centre (every input at its term's peak) starts at
    /// `value`.
    pub fn with_prior(mut self, prior: &FuzzySystem, value: f64) -> Result<Self> {
        if prior.inputs.len() != self.inputs.len() || prior.outputs.len() != 1 {
            return Err(Error::Param {
                field: "prior.file".into(),
                value: format!(
                    "`{}` with {} inputs and {} outputs",
                    prior.name,
                    prior.inputs.len(),
                    prior.outputs.len()
                ),
                expected: format!("{} inputs and one output", self.inputs.len()),
            });
        }
        let mut engine = prior.engine()?;
        let na = self.params.actions.len();
        for (i, r) in self.rules.iter().enumerate() {
            let centre: Vec<f64> = r
                .iter()
                .zip(&self.inputs)
                .map(|(&t, v)| v.terms[t].mf.peak())
                .collect();
            let y = engine.eval1(&centre)?;
            let j = nearest_action(&self.params.actions, y);
            self.initial[i * na + j] = value;
        }
        Ok(self)
    }

    /// The parameters.
    pub fn params(&self) -> &FqlParams {
        &self.params
    }

    /// Number of rules.
    pub fn rule_count(&self) -> usize {
        self.rules.len()
    }

    /// Number of rules of `state` with at least one q-value that differs from its initial value
    /// (as stored: rounded to the grid in fixed point, so updates too small for the grid do not
    /// count).
    pub fn rules_learnt(&self, state: &FqlState) -> usize {
        let init = QTable::new(self.params.q_store, &self.initial);
        let na = self.params.actions.len();
        (0..self.rules.len())
            .filter(|&i| (i * na..(i + 1) * na).any(|k| state.q.get(k) != init.get(k)))
            .count()
    }

    /// Writes the normalised firing strength of every rule at `x` into `phi` (all 0 when no
    /// rule fires).
    pub fn strengths(&self, x: &[f64], phi: &mut [f64]) {
        // Each input's memberships once (at most 8 terms an input on the stack), then the
        // products per rule.
        let mut mu = [[0.0f64; 8]; 8];
        let small = self.inputs.len() <= 8 && self.inputs.iter().all(|v| v.terms.len() <= 8);
        if small {
            for (k, (v, &xk)) in self.inputs.iter().zip(x).enumerate() {
                for (t, term) in v.terms.iter().enumerate() {
                    mu[k][t] = term.mf.membership(xk, 0.0);
                }
            }
        }
        let mut total = 0.0;
        for (p, r) in phi.iter_mut().zip(&self.rules) {
            let mut s = 1.0;
            for (k, &t) in r.iter().enumerate() {
                s *= if small {
                    mu[k][t]
                } else {
                    self.inputs[k].terms[t].mf.membership(x[k], 0.0)
                };
                if s == 0.0 {
                    break;
                }
            }
            *p = s;
            total += s;
        }
        if total > 0.0 {
            phi.iter_mut().for_each(|p| *p /= total);
        }
    }

    fn best(&self, q: &QTable, i: usize) -> (usize, f64) {
        let na = self.params.actions.len();
        let mut b = (0, q.get(i * na));
        for j in 1..na {
            let v = q.get(i * na + j);
            if v > b.1 {
                b = (j, v);
            }
        }
        b
    }

    /// The best action of rule `i`, ties broken uniformly at random (a fresh table is all ties;
    /// always taking the first would make the untrained robot turn right forever).
    fn greedy<R: Rng + ?Sized>(&self, q: &QTable, i: usize, rng: &mut R) -> usize {
        let na = self.params.actions.len();
        let (_, best) = self.best(q, i);
        let ties = (0..na).filter(|&j| q.get(i * na + j) == best).count();
        if ties == 1 {
            return self.best(q, i).0;
        }
        let mut k = rng.random_range(0..ties);
        for j in 0..na {
            if q.get(i * na + j) == best {
                if k == 0 {
                    return j;
                }
                k -= 1;
            }
        }
        unreachable!("a tie was counted")
    }

    /// `V(x) = sum phi_i max_j q[i, j]` for normalised strengths `phi`.
    pub fn value(&self, q: &QTable, phi: &[f64]) -> f64 {
        phi.iter()
            .enumerate()
            .filter(|(_, p)| **p > 0.0)
            .map(|(i, p)| p * self.best(q, i).1)
            .sum()
    }
}

impl Learner for Fql {
    type State = FqlState;

    fn init(&self, rng: &mut MasterRng) -> Result<FqlState> {
        let n = self.rules.len();
        let spread = self.params.q_spread;
        let initial: Vec<f64> = if spread > 0.0 {
            self.initial
                .iter()
                .map(|&q| q + spread * rng.random::<f64>())
                .collect()
        } else {
            self.initial.clone()
        };
        Ok(FqlState {
            q: QTable::new(self.params.q_store, &initial),
            e: vec![0.0; self.initial.len()],
            chosen: vec![0; n],
            phi: vec![0.0; n],
            q_sa: 0.0,
            action: 0.0,
            td: 0.0,
        })
    }

    fn begin_trial(&self, state: &mut FqlState, _trial: u64) {
        state.e.iter_mut().for_each(|e| *e = 0.0);
    }

    fn act<R: Rng + ?Sized>(
        &self,
        s: &mut FqlState,
        trial: u64,
        x: &[f64],
        rng: &mut R,
        action: &mut [f64],
    ) {
        let p = &self.params;
        let na = p.actions.len();
        let eps = p.epsilon.at(trial);
        self.strengths(x, &mut s.phi);
        let decay = p.lambda * p.gamma;
        s.e.iter_mut().for_each(|e| *e *= decay);
        let (mut a, mut qsa) = (0.0, 0.0);
        for i in 0..self.rules.len() {
            let phi = s.phi[i];
            if phi <= 0.0 {
                continue;
            }
            let j = if eps > 0.0 && rng.random::<f64>() < eps {
                rng.random_range(0..na)
            } else {
                self.greedy(&s.q, i, rng)
            };
            s.chosen[i] = j;
            a += phi * p.actions[j];
            qsa += phi * s.q.get(i * na + j);
            s.e[i * na + j] += phi;
        }
        s.q_sa = qsa;
        s.action = a;
        action[0] = a;
    }

    fn learn<R: Rng + ?Sized>(&self, s: &mut FqlState, step: &Step, next: &[f64], _rng: &mut R) {
        let p = &self.params;
        // A terminal state has no future: V = 0. Any other state, the one at the trial's time
        // limit included, bootstraps from V(y).
        let v = if step.terminated {
            0.0
        } else {
            let mut phi = std::mem::take(&mut s.phi);
            self.strengths(next, &mut phi);
            let v = self.value(&s.q, &phi);
            s.phi = phi;
            v
        };
        let td = step.reward + p.gamma * v - s.q_sa;
        s.td = td;
        for k in 0..s.e.len() {
            let e = s.e[k];
            if e != 0.0 {
                let q = s.q.get(k) + p.alpha * td * e;
                s.q.set(k, q);
            }
        }
        if step.terminated {
            s.e.iter_mut().for_each(|e| *e = 0.0);
        }
    }

    fn metrics(&self, s: &FqlState) -> Vec<(String, f64)> {
        vec![("rules_learnt".to_string(), self.rules_learnt(s) as f64)]
    }
}
