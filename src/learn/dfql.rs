//! Dynamic fuzzy Q-learning (Er and Deng; the DFQL hip-gait paper): fuzzy Q-learning whose rules are made
//! online, by the epsilon-completeness and the TD-error criteria.

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use animat_arenas::Step;

use super::Learner;
use crate::rng::MasterRng;
use crate::{Error, Result};

/// Parameters of dynamic fuzzy Q-learning (defaults: the issue's).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DfqlParams {
    /// Learning rate (0.05).
    pub alpha: f64,
    /// Discount factor (0.9; the paper gives none).
    pub gamma: f64,
    /// Trace decay (0.95).
    pub lambda: f64,
    /// Probability of a random action in a rule (0.001).
    pub explore: f64,
    /// The discrete actions every rule chooses among.
    pub actions: Vec<f64>,
    /// epsilon-completeness: a rule is made when the largest raw firing strength is below it (0.5).
    pub completeness: f64,
    /// TD criterion: a rule is made when a rule's `xi` exceeds `k_e` (0.4).
    pub k_e: f64,
    /// Forgetting factor `K` of `xi <- K xi + (1 - K) phi delta^2` (0.9, ours).
    pub k_xi: f64,
    /// A new rule reuses an input's MF whose centre is within this fraction of the input's range
    /// (0.1, ours).
    pub k_mf: f64,
    /// q-values of a new rule are uniform in `[0, k_q / 2]` (1.0, ours).
    pub k_q: f64,
    /// Which stages a staged run trains (`both`: coarse, then fine from its rule base; `coarse`;
    /// `fine`, from a prior rule base). The learner itself does not read it.
    pub stage: super::Stages,
}

impl Default for DfqlParams {
    fn default() -> Self {
        Self {
            alpha: 0.05,
            gamma: 0.9,
            lambda: 0.95,
            explore: 0.001,
            actions: vec![-1.0, -0.5, 0.0, 0.5, 1.0],
            completeness: 0.5,
            k_e: 0.4,
            k_xi: 0.9,
            k_mf: 0.1,
            k_q: 1.0,
            stage: super::Stages::Both,
        }
    }
}

impl DfqlParams {
    /// Checks every field; the error names the field and the value.
    pub fn check(&self) -> Result<()> {
        let bad = |f: &str, v: f64, e: &str| Err(Error::param(f, v.to_string(), e));
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return bad("alpha", self.alpha, "a learning rate in (0, 1]");
        }
        if !(0.0..1.0).contains(&self.gamma) {
            return bad("gamma", self.gamma, "a discount factor in [0, 1)");
        }
        if !(0.0..=1.0).contains(&self.lambda) {
            return bad("lambda", self.lambda, "a trace decay in [0, 1]");
        }
        if !(0.0..=1.0).contains(&self.explore) {
            return bad("explore", self.explore, "a probability in [0, 1]");
        }
        if !(self.completeness > 0.0 && self.completeness < 1.0) {
            return bad(
                "completeness",
                self.completeness,
                "a firing strength in (0, 1)",
            );
        }
        if !(self.k_e > 0.0 && self.k_e.is_finite()) {
            return bad("k_e", self.k_e, "a positive number");
        }
        if !(0.0..1.0).contains(&self.k_xi) {
            return bad("k_xi", self.k_xi, "a forgetting factor in [0, 1)");
        }
        if !(0.0..1.0).contains(&self.k_mf) {
            return bad("k_mf", self.k_mf, "a fraction of the range in [0, 1)");
        }
        if !(self.k_q >= 0.0 && self.k_q.is_finite()) {
            return bad("k_q", self.k_q, "a number >= 0");
        }
        if self.actions.is_empty() || self.actions.iter().any(|a| !a.is_finite()) {
            return Err(Error::param(
                "actions",
                format!("{:?}", self.actions),
                "at least one finite action",
            ));
        }
        Ok(())
    }
}

/// The state of a [`Dfql`] learner: its rule base and what learning keeps.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DfqlState {
    /// Per input, the centres of its Gaussian MFs.
    pub centres: Vec<Vec<f64>>,
    /// Per input, the widths of its MFs (`mu = exp(-((x - c) / sigma)^2)`).
    pub widths: Vec<Vec<f64>>,
    /// Per rule, the MF of each input.
    pub rules: Vec<Vec<usize>>,
    /// q-values, rule-major.
    pub q: Vec<f64>,
    /// Eligibility traces, like `q`.
    pub e: Vec<f64>,
    /// The TD-error criterion's `xi` per rule.
    pub xi: Vec<f64>,
    /// The action each rule chose at the last step.
    pub chosen: Vec<usize>,
    /// Normalised firing strengths at the last step.
    pub phi: Vec<f64>,
    /// The last input.
    pub x: Vec<f64>,
    /// `Q(x, a)` of the last step.
    pub q_sa: f64,
    /// The last TD error.
    pub td: f64,
}

/// Dynamic fuzzy Q-learning: one output, inputs with known ranges, no rules at the start.
///
/// EBF rules (Gaussian MFs per input, product AND, normalised strengths `phi_j`), competing
/// discrete actions with q-values, the global action and `Q` as in [`Fql`](super::Fql), TD error
/// and eligibility traces. Exploration: each rule picks a random action with probability
/// `explore`, else its best (ties at random). Rules are made:
/// * in [`Learner::act`], before acting, when the largest raw firing strength at the input is
///   below `completeness` (epsilon-completeness), at the input;
/// * in [`Learner::learn`], after the update, when a rule's `xi_j` (updated by
///   `xi_j <- K xi_j + (1 - K) phi_j delta^2`, 0 at birth) exceeds `k_e`, at the input the TD
///   error was made at; that rule's `xi` starts again from 0 (ours: else it fires every step).
///
/// A new rule reuses, per input, the MF whose centre is within `k_mf` of the range of the
/// input; else a new MF is centred at the input and the widths of all of that input's MFs are
/// set to `max(|c - c_left|, |c - c_right|) / sqrt(ln(1/epsilon))` (one MF alone: half the range
/// in place of the distance, ours). When every MF is reused and the rule exists already, none is
/// made. The new rule's q-values are uniform in `[0, k_q / 2]`, drawn from the generator given.
///
/// With a prior rule base ([`Dfql::with_prior`], the paper's section H) the learner starts from its
/// rules in place of none.
#[derive(Clone, Debug)]
pub struct Dfql {
    params: DfqlParams,
    ranges: Vec<(f64, f64)>,
    prior: Option<PriorBase>,
}

/// A prior rule base as DFQL's initial state: the EBF units and each rule's recommended action.
#[derive(Clone, Debug, PartialEq)]
struct PriorBase {
    units: DfqlState,
    actions: Vec<usize>,
}

impl Dfql {
    /// A learner over inputs with the given ranges (`lo < hi`).
    pub fn new(params: DfqlParams, ranges: Vec<(f64, f64)>) -> Result<Self> {
        params.check()?;
        if ranges.is_empty() || ranges.iter().any(|(lo, hi)| !(lo < hi && hi.is_finite())) {
            return Err(Error::param(
                "ranges",
                format!("{ranges:?}"),
                "at least one input range lo < hi",
            ));
        }
        Ok(Self {
            params,
            ranges,
            prior: None,
        })
    }

    /// Starts from a prior rule base (the paper's section H): a Mamdani controller with one output whose
    /// inputs are this learner's inputs in order, every term of them Gaussian and every rule
    /// naming every input (AND). Its premises become the initial EBF units (the Gaussian
    /// `exp(-(x-c)^2 / (2 s^2))` is DFQL's `exp(-((x-c)/sigma)^2)` with `sigma = sqrt(2) s`;
    /// a term used by several rules is one MF); in each rule the action nearest to the peak of
    /// the rule's output term starts with q-value `k_q`, the others uniform in `[0, k_q / 2]`
    /// (drawn in [`Learner::init`]). Rules are still made online as without a prior. `file`
    /// names the prior in errors.
    pub fn with_prior(mut self, prior: &crate::fuzzy::FuzzySystem, file: &str) -> Result<Self> {
        use crate::fuzzy::{Connective, Mf};
        let bad = |what: String, expected: &str| Err(Error::param(file, what, expected));
        let n = self.ranges.len();
        if prior.inputs.len() != n || prior.outputs.len() != 1 {
            return bad(
                format!(
                    "{} inputs and {} outputs",
                    prior.inputs.len(),
                    prior.outputs.len()
                ),
                &format!("a prior rule base with {n} inputs and one output"),
            );
        }
        if prior.rules.is_empty() {
            return bad("no rules".into(), "at least one rule");
        }
        // What DFQL cannot honour is refused rather than silently read otherwise: its units are
        // products of memberships, unweighted, with one recommended action each.
        if prior.kind != crate::fuzzy::Kind::Mamdani {
            return bad(
                "a TSK rule base".into(),
                "a Mamdani rule base (its output terms give the recommended actions)",
            );
        }
        if prior.and != crate::fuzzy::TNorm::Product {
            return bad(
                format!("conjunction {:?}", prior.and),
                "AlgebraicProduct (DFQL's firing strength is the product)",
            );
        }
        if let Some(r) = prior.rules.iter().position(|r| r.weight != 1.0) {
            return bad(
                format!("rule {} has weight {}", r + 1, prior.rules[r].weight),
                "weight 1 (DFQL does not weight its rules)",
            );
        }
        let mut units = DfqlState {
            centres: vec![Vec::new(); n],
            widths: vec![Vec::new(); n],
            ..DfqlState::default()
        };
        let mut index: Vec<Vec<Option<usize>>> = prior
            .inputs
            .iter()
            .map(|v| vec![None; v.terms.len()])
            .collect();
        let mut actions = Vec::with_capacity(prior.rules.len());
        let out = &prior.outputs[0].var;
        for (r, rule) in prior.rules.iter().enumerate() {
            if rule.connective != Connective::And && rule.antecedent.len() > 1 {
                return bad(
                    format!("rule {} joins its clauses by OR", r + 1),
                    "AND rules",
                );
            }
            let mut unit = Vec::with_capacity(n);
            for (k, t) in rule.antecedent.iter().enumerate() {
                let var = &prior.inputs[k];
                let Some(t) = *t else {
                    return bad(
                        format!("rule {} does not name input `{}`", r + 1, var.name),
                        "every rule naming every input",
                    );
                };
                let m = match index[k][t] {
                    Some(m) => m,
                    None => {
                        let term = &var.terms[t];
                        let Mf::Gaussian { mean, sigma } = term.mf else {
                            return bad(
                                format!("term `{}` of input `{}`", term.name, var.name),
                                "Gaussian terms (DFQL's rules are EBF units)",
                            );
                        };
                        units.centres[k].push(mean);
                        units.widths[k].push(sigma * std::f64::consts::SQRT_2);
                        index[k][t] = Some(units.centres[k].len() - 1);
                        units.centres[k].len() - 1
                    }
                };
                unit.push(m);
            }
            let Some(Some(c)) = rule.consequent.first() else {
                return bad(
                    format!("rule {} names no output term", r + 1),
                    "an output term per rule",
                );
            };
            let y = out.terms[*c].mf.peak();
            let a = super::fql::nearest_action(&self.params.actions, y);
            units.rules.push(unit);
            actions.push(a);
        }
        self.prior = Some(PriorBase { units, actions });
        Ok(self)
    }

    /// The rule base of `s` as a Mamdani controller that [`Dfql::with_prior`] reads back to the
    /// same units: inputs named `inputs` (this learner's ranges), one Gaussian term `m<k>` per
    /// MF (`s = sigma / sqrt(2)`), the output `output` on the actions' range with one triangle
    /// `a<j>` peaked at each action, and per rule (in order, AND, product) the action with the
    /// largest q-value (the first of equal ones). The q-values themselves are not in it (see
    /// [`Dfql::q_values`]).
    pub fn rule_base(
        &self,
        s: &DfqlState,
        inputs: &[&str],
        output: &str,
    ) -> crate::fuzzy::FuzzySystem {
        use crate::fuzzy::{Connective, FuzzySystem, Mf, Output, Rule, Term, Variable};
        let acts = &self.params.actions;
        let mut sys = FuzzySystem::mamdani(output);
        sys.inputs = self
            .ranges
            .iter()
            .enumerate()
            .map(|(k, &range)| Variable {
                name: inputs
                    .get(k)
                    .map_or_else(|| format!("x{k}"), |n| n.to_string()),
                range,
                terms: s.centres[k]
                    .iter()
                    .zip(&s.widths[k])
                    .enumerate()
                    .map(|(m, (&mean, &w))| Term {
                        name: format!("m{m}"),
                        mf: Mf::Gaussian {
                            mean,
                            sigma: w / std::f64::consts::SQRT_2,
                        },
                    })
                    .collect(),
            })
            .collect();
        let lo = acts.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = acts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let half = if hi > lo { 0.5 * (hi - lo) } else { 1.0 };
        sys.outputs = vec![Output {
            var: Variable {
                name: output.into(),
                range: if hi > lo {
                    (lo, hi)
                } else {
                    (lo - 1.0, hi + 1.0)
                },
                terms: acts
                    .iter()
                    .enumerate()
                    .map(|(j, &a)| Term {
                        name: format!("a{j}"),
                        mf: Mf::Triangle {
                            a: a - half,
                            b: a,
                            c: a + half,
                        },
                    })
                    .collect(),
            },
            default: 0.0,
        }];
        let na = acts.len();
        sys.rules = s
            .rules
            .iter()
            .enumerate()
            .map(|(j, r)| {
                let q = &s.q[j * na..(j + 1) * na];
                let best = (0..na).fold(0, |b, a| if q[a] > q[b] { a } else { b });
                Rule {
                    antecedent: r.iter().map(|&m| Some(m)).collect(),
                    consequent: vec![Some(best)],
                    weight: 1.0,
                    connective: Connective::And,
                }
            })
            .collect();
        sys
    }

    /// The q-values of rule `j` of `s`, one per action.
    pub fn q_values<'a>(&self, s: &'a DfqlState, j: usize) -> &'a [f64] {
        let na = self.params.actions.len();
        &s.q[j * na..(j + 1) * na]
    }

    /// The rules of the prior rule base, 0 without one.
    pub fn prior_rules(&self) -> usize {
        self.prior.as_ref().map_or(0, |p| p.actions.len())
    }

    /// The parameters.
    pub fn params(&self) -> &DfqlParams {
        &self.params
    }

    /// Raw firing strengths of every rule at `x`, written into `f`.
    pub fn firing(&self, s: &DfqlState, x: &[f64], f: &mut Vec<f64>) {
        f.clear();
        f.extend(s.rules.iter().map(|r| {
            r.iter()
                .enumerate()
                .map(|(k, &m)| {
                    let z = (x[k] - s.centres[k][m]) / s.widths[k][m];
                    (-z * z).exp()
                })
                .product::<f64>()
        }));
    }

    fn normalise(f: &mut [f64]) {
        let total: f64 = f.iter().sum();
        if total > 0.0 {
            f.iter_mut().for_each(|p| *p /= total);
        }
    }

    fn best(&self, s: &DfqlState, j: usize) -> f64 {
        let na = self.params.actions.len();
        s.q[j * na..(j + 1) * na]
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Makes a rule at `x` (see the type's docs); true when one was made.
    #[allow(clippy::needless_range_loop)]
    pub fn grow<R: Rng + ?Sized>(&self, s: &mut DfqlState, x: &[f64], rng: &mut R) -> bool {
        let p = &self.params;
        let n = self.ranges.len();
        if s.centres.len() != n {
            s.centres = vec![Vec::new(); n];
            s.widths = vec![Vec::new(); n];
        }
        let mut rule = Vec::with_capacity(n);
        let mut fresh = false;
        for k in 0..n {
            let (lo, hi) = self.ranges[k];
            let near = s.centres[k]
                .iter()
                .enumerate()
                .map(|(m, c)| (m, (c - x[k]).abs()))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match near {
                Some((m, d)) if d <= p.k_mf * (hi - lo) => rule.push(m),
                _ => {
                    s.centres[k].push(x[k]);
                    s.widths[k].push(0.0);
                    rule.push(s.centres[k].len() - 1);
                    fresh = true;
                    let scale = (1.0 / p.completeness).ln().sqrt();
                    let cs = s.centres[k].clone();
                    for (m, &c) in cs.iter().enumerate() {
                        let left = cs
                            .iter()
                            .filter(|&&o| o < c)
                            .fold(None, |a: Option<f64>, &o| Some(a.map_or(o, |a| a.max(o))));
                        let right = cs
                            .iter()
                            .filter(|&&o| o > c)
                            .fold(None, |a: Option<f64>, &o| Some(a.map_or(o, |a| a.min(o))));
                        let d = match (left, right) {
                            (None, None) => 0.5 * (hi - lo),
                            (l, r) => l.map_or(0.0, |l| c - l).max(r.map_or(0.0, |r| r - c)),
                        };
                        s.widths[k][m] = d / scale;
                    }
                }
            }
        }
        if !fresh && s.rules.contains(&rule) {
            return false;
        }
        s.rules.push(rule);
        for _ in 0..p.actions.len() {
            s.q.push(rng.random::<f64>() * 0.5 * p.k_q);
            s.e.push(0.0);
        }
        s.xi.push(0.0);
        s.chosen.push(0);
        s.phi.push(0.0);
        true
    }

    fn greedy<R: Rng + ?Sized>(&self, s: &DfqlState, j: usize, rng: &mut R) -> usize {
        let na = self.params.actions.len();
        let best = self.best(s, j);
        let ties: Vec<usize> = (0..na).filter(|&a| s.q[j * na + a] == best).collect();
        if ties.len() == 1 {
            ties[0]
        } else {
            ties[rng.random_range(0..ties.len())]
        }
    }
}

/// The fine stage starts from the coarse stage's rule base as from a prior ([`Dfql::with_prior`]
/// of [`Dfql::rule_base`]): the same units, each rule's best coarse action with q-value `k_q`,
/// the others uniform in `[0, k_q / 2]` (the q-values are reset: the fine reward means another
/// thing). Rules are still made online.
impl super::Handoff for Dfql {
    fn handoff(&self, coarse: &DfqlState, rng: &mut MasterRng) -> Result<DfqlState> {
        let names: Vec<String> = (0..self.ranges.len()).map(|k| format!("x{k}")).collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let sys = self.rule_base(coarse, &names, "y");
        self.clone()
            .with_prior(&sys, "the coarse stage's rule base")?
            .init(rng)
    }
}

impl Learner for Dfql {
    type State = DfqlState;

    fn init(&self, rng: &mut MasterRng) -> Result<DfqlState> {
        let n = self.ranges.len();
        if let Some(prior) = &self.prior {
            let p = &self.params;
            let na = p.actions.len();
            let mut s = prior.units.clone();
            let j = s.rules.len();
            for &best in &prior.actions {
                for a in 0..na {
                    let u = rng.random::<f64>() * 0.5 * p.k_q;
                    s.q.push(if a == best { p.k_q } else { u });
                }
            }
            s.e = vec![0.0; j * na];
            s.xi = vec![0.0; j];
            s.chosen = vec![0; j];
            s.phi = vec![0.0; j];
            return Ok(s);
        }
        Ok(DfqlState {
            centres: vec![Vec::new(); n],
            widths: vec![Vec::new(); n],
            ..DfqlState::default()
        })
    }

    fn begin_trial(&self, s: &mut DfqlState, _trial: u64) {
        s.e.iter_mut().for_each(|e| *e = 0.0);
    }

    fn act<R: Rng + ?Sized>(
        &self,
        s: &mut DfqlState,
        _trial: u64,
        x: &[f64],
        rng: &mut R,
        action: &mut [f64],
    ) {
        let p = &self.params;
        let mut f = std::mem::take(&mut s.phi);
        self.firing(s, x, &mut f);
        if f.iter().copied().fold(0.0, f64::max) < p.completeness && self.grow(s, x, rng) {
            self.firing(s, x, &mut f);
        }
        Self::normalise(&mut f);
        s.phi = f;
        let na = p.actions.len();
        let decay = p.lambda * p.gamma;
        s.e.iter_mut().for_each(|e| *e *= decay);
        let (mut a, mut qsa) = (0.0, 0.0);
        for j in 0..s.rules.len() {
            let phi = s.phi[j];
            if phi <= 0.0 {
                continue;
            }
            let c = if p.explore > 0.0 && rng.random::<f64>() < p.explore {
                rng.random_range(0..na)
            } else {
                self.greedy(s, j, rng)
            };
            s.chosen[j] = c;
            a += phi * p.actions[c];
            qsa += phi * s.q[j * na + c];
            s.e[j * na + c] += phi;
        }
        s.q_sa = qsa;
        s.x.clear();
        s.x.extend_from_slice(x);
        action[0] = a;
    }

    fn learn<R: Rng + ?Sized>(&self, s: &mut DfqlState, step: &Step, next: &[f64], rng: &mut R) {
        let p = &self.params;
        let v = if step.terminated {
            0.0
        } else {
            let mut f = Vec::with_capacity(s.rules.len());
            self.firing(s, next, &mut f);
            Self::normalise(&mut f);
            f.iter()
                .enumerate()
                .filter(|(_, w)| **w > 0.0)
                .map(|(j, w)| w * self.best(s, j))
                .sum()
        };
        let td = step.reward + p.gamma * v - s.q_sa;
        s.td = td;
        for (q, e) in s.q.iter_mut().zip(&s.e) {
            *q += p.alpha * td * e;
        }
        if step.terminated {
            s.e.iter_mut().for_each(|e| *e = 0.0);
        }
        let mut over = None;
        for (j, xi) in s.xi.iter_mut().enumerate() {
            *xi = p.k_xi * *xi + (1.0 - p.k_xi) * s.phi[j] * td * td;
            if *xi > p.k_e && over.is_none() {
                over = Some(j);
            }
        }
        if let Some(j) = over {
            s.xi[j] = 0.0;
            let x = s.x.clone();
            if x.len() == self.ranges.len() {
                self.grow(s, &x, rng);
            }
        }
    }

    fn metrics(&self, s: &DfqlState) -> Vec<(String, f64)> {
        vec![("rules".to_string(), s.rules.len() as f64)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn rng() -> rand_xoshiro::Xoshiro256PlusPlus {
        rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7)
    }

    fn learner() -> Dfql {
        Dfql::new(DfqlParams::default(), vec![(0.0, 1.0), (0.0, 1.0)]).unwrap()
    }

    fn fresh(d: &Dfql) -> DfqlState {
        d.init(&mut crate::rng::master(1)).unwrap()
    }

    #[test]
    fn far_input_makes_a_rule_near_one_does_not() {
        let (d, mut r) = (learner(), rng());
        let mut s = fresh(&d);
        let mut a = [0.0];
        d.act(&mut s, 1, &[0.2, 0.2], &mut r, &mut a);
        assert_eq!(s.rules.len(), 1);
        assert!(s.q.iter().all(|&q| (0.0..=0.5).contains(&q)));
        // Inside epsilon-completeness (firing > 0.5): no rule.
        d.act(&mut s, 1, &[0.3, 0.25], &mut r, &mut a);
        assert_eq!(s.rules.len(), 1);
        // Far from every rule: a rule.
        d.act(&mut s, 1, &[0.95, 0.9], &mut r, &mut a);
        assert_eq!(s.rules.len(), 2);
        assert_eq!(s.centres[0], vec![0.2, 0.95]);
        // Widths from the neighbours: an MF fires epsilon = 0.5 at its farthest neighbour.
        let w = s.widths[0][0];
        assert!((w - 0.75 / 2f64.ln().sqrt()).abs() < 1e-12);
    }

    const PRIOR: &str = "Engine: prior
InputVariable: a
  range: 0 1
  term: lo Gaussian 0.2 0.1
  term: hi Gaussian 0.8 0.1
InputVariable: b
  range: 0 1
  term: mid Gaussian 0.5 0.2
OutputVariable: y
  range: -1 1
  term: down Triangle -1.5 -1 -0.5
  term: hold Triangle -0.5 0 0.5
  term: up Triangle 0.5 1 1.5
RuleBlock: rules
  conjunction: AlgebraicProduct
  rule: if a is lo and b is mid then y is up
  rule: if a is hi and b is mid then y is down
";

    #[test]
    fn a_prior_rule_base_is_the_initial_state() {
        let sys = crate::fuzzy::FuzzySystem::from_fll(PRIOR, "p.fll").unwrap();
        let d = learner().with_prior(&sys, "p.fll").unwrap();
        assert_eq!(d.prior_rules(), 2);
        let s = fresh(&d);
        assert_eq!(s.rules, vec![vec![0, 0], vec![1, 0]]);
        assert_eq!(s.centres, vec![vec![0.2, 0.8], vec![0.5]]);
        assert!((s.widths[0][0] - 0.1 * 2f64.sqrt()).abs() < 1e-15);
        // The same membership as the prior's Gaussian.
        let mut f = Vec::new();
        d.firing(&s, &[0.25, 0.5], &mut f);
        assert!((f[0] - (-0.5f64 * 0.25).exp()).abs() < 1e-12, "{f:?}");
        // Rule 1 recommends up (action 4), rule 2 down (action 0): q = k_q; others in [0, k_q/2].
        let na = 5;
        for (j, best) in [(0, 4), (1, 0)] {
            for a in 0..na {
                let q = s.q[j * na + a];
                if a == best {
                    assert_eq!(q, 1.0);
                } else {
                    assert!((0.0..=0.5).contains(&q), "{q}");
                }
            }
        }
        assert!(s.q.iter().filter(|&&q| q != 1.0).any(|&q| q > 0.0));
        // Greedy at rule 1's centre: the prior's action (+1).
        let (mut r, mut a) = (rng(), [0.0]);
        let mut s2 = s.clone();
        d.act(&mut s2, 1, &[0.2, 0.5], &mut r, &mut a);
        assert_eq!(s2.rules.len(), 2, "inside the prior's rules: no new rule");
        assert!(a[0] > 0.9, "{a:?}");
        // Far from the prior's rules, rules are still made.
        d.act(&mut s2, 1, &[0.5, 0.0], &mut r, &mut a);
        assert_eq!(s2.rules.len(), 3);
        // Reproducible by seed.
        assert_eq!(fresh(&d), s);
    }

    #[test]
    fn a_prior_that_does_not_fit_is_refused() {
        let e = |text: &str| {
            let sys = crate::fuzzy::FuzzySystem::from_fll(text, "p.fll").unwrap();
            learner().with_prior(&sys, "p.fll").unwrap_err().to_string()
        };
        let tri = PRIOR.replace("lo Gaussian 0.2 0.1", "lo Triangle 0 0.2 0.4");
        let m = e(&tri);
        assert!(
            m.contains("p.fll") && m.contains("`lo`") && m.contains("Gaussian"),
            "{m}"
        );
        let partial = PRIOR.replace("if a is lo and b is mid", "if a is lo");
        let m = e(&partial);
        assert!(m.contains("rule 1") && m.contains("`b`"), "{m}");
        let one = Dfql::new(DfqlParams::default(), vec![(0.0, 1.0)]).unwrap();
        let sys = crate::fuzzy::FuzzySystem::from_fll(PRIOR, "p.fll").unwrap();
        let m = one.with_prior(&sys, "p.fll").unwrap_err().to_string();
        assert!(m.contains("2 inputs"), "{m}");
    }

    #[test]
    fn a_new_mf_reuses_a_near_centre() {
        let (d, mut r) = (learner(), rng());
        let mut s = fresh(&d);
        let mut a = [0.0];
        d.act(&mut s, 1, &[0.0, 0.0], &mut r, &mut a);
        d.act(&mut s, 1, &[0.05, 0.9], &mut r, &mut a);
        assert_eq!(s.rules.len(), 2);
        assert_eq!(s.centres[0], vec![0.0]);
        assert_eq!(s.centres[1], vec![0.0, 0.9]);
        assert_eq!(s.rules[1], vec![0, 1]);
    }

    #[test]
    fn td_criterion_makes_a_rule_once_xi_passes_k_e() {
        let (d, mut r) = (learner(), rng());
        let mut s = fresh(&d);
        let mut a = [0.0];
        d.act(&mut s, 1, &[0.5, 0.5], &mut r, &mut a);
        assert_eq!(s.rules.len(), 1);
        // 0.3 away in both inputs: firing exp(-2 * 0.09 ln2 / 0.25) = 0.61 > 0.5, and beyond k_mf.
        let x = [0.8, 0.8];
        let big = Step::running(1.2);
        let mut steps = 0;
        loop {
            d.act(&mut s, 1, &x, &mut r, &mut a);
            assert_eq!(s.rules.len(), 1, "epsilon-completeness made a rule");
            let before = s.xi[0];
            d.learn(&mut s, &big, &x, &mut r);
            steps += 1;
            let xi = (0.9 * before + 0.1 * s.td * s.td).max(0.0);
            if xi > 0.4 {
                assert_eq!(s.rules.len(), 2, "xi {xi} passed k_e without a rule");
                assert_eq!(s.xi, vec![0.0, 0.0]);
                break;
            }
            assert_eq!(s.rules.len(), 1, "a rule at xi = {xi} <= k_e");
            assert!(steps < 100);
        }
        assert!(steps > 1, "xi passed k_e at once: the test shows nothing");
    }

    #[test]
    fn reproducible_for_a_seed() {
        let d = learner();
        let run = || {
            let mut r = rng();
            let mut s = fresh(&d);
            let mut a = [0.0];
            for k in 0..200 {
                let x = [(k as f64 * 0.37).fract(), (k as f64 * 0.61).fract()];
                d.act(&mut s, 1, &x, &mut r, &mut a);
                let y = [(k as f64 * 0.11).fract(), 0.5];
                d.learn(&mut s, &Step::running(a[0] - x[0]), &y, &mut r);
            }
            s
        };
        let (s1, s2) = (run(), run());
        assert_eq!(s1, s2);
        assert!(s1.rules.len() > 2);
    }
}
