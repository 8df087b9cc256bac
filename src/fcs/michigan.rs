//! The Michigan fuzzy classifier system: the population is the rules of one rule set.
//!
//! Each generation the whole population acts as one controller for one maze episode, and every
//! rule earns a credit from the rewards of the steps it fired in, weighted by its firing
//! strength. The fittest rules are the parents; an elite is kept (and so re-evaluated in the
//! next episode); the rest is replaced by their offspring. Options, all off by default:
//! temporal-difference credit ([`Credit::Td`]), XCS-style accuracy-based fitness
//! ([`Accuracy`]) and corporations of rules that fire in sequence ([`Corporations`]), kept as a
//! petgraph graph and scored, kept and deleted as one unit.

use std::collections::BTreeMap;

use animat_genomes::{FuzzyRule, Objective, RuleSet, RuleShape, Stats};
use petgraph::graphmap::UnGraphMap;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use super::MazeTask;
use crate::evolve::{Evolver, Report};
use crate::rng::{self, MasterRng};
use crate::{Error, Result};

/// How often each pair of different rules (by index, smaller first) led in consecutive steps.
type Transitions = BTreeMap<(usize, usize), usize>;

/// How a rule's credit is computed from an episode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Credit {
    /// `sum_t s(t) r(t)`: the reward of the steps it fired in, by strength.
    #[default]
    Plain,
    /// Eligibility traces: `e <- decay e + s(t)`, credit `+= r(t) e`, so a rule that fired
    /// before a reward shares in it.
    Td {
        /// Trace decay per step (gamma lambda), in [0, 1).
        decay: f64,
    },
}

/// XCS-style accuracy-based fitness (Wilson 1995): each rule keeps a prediction `p` of its
/// payoff (its credit per unit of firing strength), an error `eps`, an accuracy
/// `k = 1 if eps < e0 else alpha (eps / e0)^-nu`, and a fitness that moves by `beta` towards its
/// accuracy relative to the other rules that fired.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Accuracy {
    /// Learning rate.
    pub beta: f64,
    /// Error below which a rule is accurate.
    pub e0: f64,
    /// Accuracy fall-off factor.
    pub alpha: f64,
    /// Accuracy fall-off exponent.
    pub nu: f64,
}

impl Default for Accuracy {
    fn default() -> Self {
        Self {
            beta: 0.2,
            e0: 0.001,
            alpha: 0.1,
            nu: 5.0,
        }
    }
}

/// Corporations (Wilson and Goldberg 1989): after each episode the pair of different rules that
/// most often lead in consecutive steps is linked, with probability `link_rate`, if the
/// corporation it makes has at most `max_size` rules.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Corporations {
    /// Probability of making the link each generation.
    pub link_rate: f64,
    /// Largest corporation.
    pub max_size: usize,
}

/// Parameters of the Michigan system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MichiganParams {
    /// Rules in the population (the rule set).
    pub rules: usize,
    /// Rules kept unchanged each generation (the fittest units).
    pub elite: usize,
    /// Rules among which parents are chosen (the fittest units).
    pub parents: usize,
    /// Probability that two single-rule parents are crossed (one cut among the six fields).
    #[serde(default = "half")]
    pub crossover_rate: f64,
    /// Per-field redraw probability of a child.
    #[serde(default = "tenth")]
    pub mutation_rate: f64,
    /// Credit assignment.
    #[serde(default)]
    pub credit: Credit,
    /// Accuracy-based fitness, when set.
    #[serde(default)]
    pub accuracy: Option<Accuracy>,
    /// Corporations, when set.
    #[serde(default)]
    pub corporations: Option<Corporations>,
}

fn half() -> f64 {
    0.5
}
fn tenth() -> f64 {
    0.1
}

impl MichiganParams {
    /// Checks every field.
    pub fn check(&self) -> Result<()> {
        let bad =
            |field: &str, value: String, expected: &str| Err(Error::param(field, value, expected));
        if self.rules < 2 {
            return bad("rules", self.rules.to_string(), "at least 2");
        }
        if self.elite >= self.rules {
            return bad("elite", self.elite.to_string(), "fewer than the rules");
        }
        if self.parents == 0 || self.parents > self.rules {
            return bad(
                "parents",
                self.parents.to_string(),
                "between 1 and the rules",
            );
        }
        for (f, v) in [
            ("crossover_rate", self.crossover_rate),
            ("mutation_rate", self.mutation_rate),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return bad(f, v.to_string(), "a probability in [0, 1]");
            }
        }
        if let Credit::Td { decay } = self.credit
            && !(0.0..1.0).contains(&decay)
        {
            return bad("credit.decay", decay.to_string(), "in [0, 1)");
        }
        if let Some(a) = self.accuracy
            && !(a.beta > 0.0 && a.beta <= 1.0 && a.e0 > 0.0 && a.alpha > 0.0 && a.nu > 0.0)
        {
            return bad(
                "accuracy",
                format!("{a:?}"),
                "beta in (0, 1], e0, alpha, nu > 0",
            );
        }
        if let Some(c) = self.corporations
            && !((0.0..=1.0).contains(&c.link_rate) && c.max_size >= 2)
        {
            return bad(
                "corporations",
                format!("{c:?}"),
                "link_rate in [0, 1], max_size >= 2",
            );
        }
        Ok(())
    }
}

/// One rule of the population, with what the system knows of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MichiganRule {
    /// A stable identity (for corporations).
    pub id: u64,
    /// The rule.
    pub rule: FuzzyRule,
    /// Its credit in the last episode.
    pub credit: f64,
    /// Its summed firing strength in the last episode.
    pub strength: f64,
    /// The fitness selection uses.
    pub fitness: f64,
    /// Payoff prediction (accuracy mode).
    pub prediction: f64,
    /// Prediction error (accuracy mode).
    pub error: f64,
}

/// The population of a Michigan run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MichiganState {
    /// The rules.
    pub rules: Vec<MichiganRule>,
    /// The next rule identity.
    pub next_id: u64,
    /// Corporation links between rule identities.
    pub links: Vec<(u64, u64)>,
}

impl MichiganState {
    /// The rules as a rule set.
    pub fn rule_set(&self) -> RuleSet {
        RuleSet {
            rules: self.rules.iter().map(|r| r.rule.clone()).collect(),
        }
    }

    /// The corporations and single rules, as groups of indices into `rules`, in index order.
    pub fn units(&self) -> Vec<Vec<usize>> {
        let mut g: UnGraphMap<u64, ()> = UnGraphMap::new();
        for r in &self.rules {
            g.add_node(r.id);
        }
        for &(a, b) in &self.links {
            if g.contains_node(a) && g.contains_node(b) {
                g.add_edge(a, b, ());
            }
        }
        let index: BTreeMap<u64, usize> = self
            .rules
            .iter()
            .enumerate()
            .map(|(i, r)| (r.id, i))
            .collect();
        let mut units: Vec<Vec<usize>> = petgraph::algo::tarjan_scc(&g)
            .into_iter()
            .map(|c| {
                let mut v: Vec<usize> = c.iter().map(|id| index[id]).collect();
                v.sort_unstable();
                v
            })
            .collect();
        units.sort();
        units
    }
}

/// The Michigan fuzzy classifier system in a maze.
pub struct Michigan {
    params: MichiganParams,
    task: MazeTask,
    shape: RuleShape,
}

impl Michigan {
    /// A Michigan system for `task`, with rules of `shape`.
    pub fn new(params: MichiganParams, task: MazeTask, shape: RuleShape) -> Result<Self> {
        params.check()?;
        Ok(Self {
            params,
            task,
            shape,
        })
    }

    /// The maze task.
    pub fn task(&self) -> &MazeTask {
        &self.task
    }

    /// Runs the population's episode and updates every rule's credit and fitness; returns the
    /// rule set's fitness and the leading-rule transitions.
    fn evaluate(&self, state: &mut MichiganState, seed: u64) -> Result<(f64, Transitions)> {
        let set = state.rule_set();
        let n = set.rules.len();
        let mut credit = vec![0.0; n];
        let mut strength = vec![0.0; n];
        let mut trace = vec![0.0; n];
        let mut last_lead: Option<usize> = None;
        let mut transitions = Transitions::new();
        let credit_kind = self.params.credit;
        let episode = self.task.run(&set, &mut rng::worker(seed), false, |s, r| {
            let mut lead = None;
            let mut top = 0.0;
            for (k, &sk) in s.iter().enumerate() {
                strength[k] += sk;
                match credit_kind {
                    Credit::Plain => credit[k] += sk * r,
                    Credit::Td { decay } => {
                        trace[k] = decay * trace[k] + sk;
                        credit[k] += trace[k] * r;
                    }
                }
                if sk > top {
                    top = sk;
                    lead = Some(k);
                }
            }
            if let (Some(a), Some(b)) = (last_lead, lead)
                && a != b
            {
                *transitions.entry((a.min(b), a.max(b))).or_default() += 1;
            }
            last_lead = lead.or(last_lead);
        })?;
        for (k, r) in state.rules.iter_mut().enumerate() {
            r.credit = credit[k];
            r.strength = strength[k];
        }
        match self.params.accuracy {
            None => state.rules.iter_mut().for_each(|r| r.fitness = r.credit),
            Some(a) => {
                let mut kappa = vec![0.0; n];
                for (k, r) in state.rules.iter_mut().enumerate() {
                    if r.strength > 0.0 {
                        let payoff = r.credit / r.strength;
                        r.error += a.beta * ((payoff - r.prediction).abs() - r.error);
                        r.prediction += a.beta * (payoff - r.prediction);
                        kappa[k] = if r.error < a.e0 {
                            1.0
                        } else {
                            a.alpha * (r.error / a.e0).powf(-a.nu)
                        };
                    }
                }
                let total: f64 = kappa.iter().sum();
                for (k, r) in state.rules.iter_mut().enumerate() {
                    if r.strength > 0.0 && total > 0.0 {
                        r.fitness += a.beta * (kappa[k] / total - r.fitness);
                    }
                }
            }
        }
        if !episode.fitness.is_finite() {
            return Err(Error::NonFinite {
                generation: 0,
                index: 0,
                value: episode.fitness,
            });
        }
        Ok((episode.fitness, transitions))
    }

    fn new_rule(
        &self,
        state: &mut MichiganState,
        rule: FuzzyRule,
        like: &[&MichiganRule],
    ) -> MichiganRule {
        let m = like.len().max(1) as f64;
        let id = state.next_id;
        state.next_id += 1;
        MichiganRule {
            id,
            rule,
            credit: 0.0,
            strength: 0.0,
            fitness: like.iter().map(|r| r.fitness).sum::<f64>() / m,
            prediction: like.iter().map(|r| r.prediction).sum::<f64>() / m,
            error: like.iter().map(|r| r.error).sum::<f64>() / m,
        }
    }

    fn mutate<R: Rng + ?Sized>(&self, rule: &mut FuzzyRule, rng: &mut R) {
        let n = rule.fields.len();
        for (k, f) in rule.fields.iter_mut().enumerate() {
            if rng.random_bool(self.params.mutation_rate) {
                *f = if k + 1 == n {
                    rng.random_range(1..=self.shape.output_mfs)
                } else {
                    let lo = if self.shape.dont_care { 0 } else { 1 };
                    rng.random_range(lo..=self.shape.input_mfs)
                };
            }
        }
    }

    fn report(&self, state: &MichiganState, fitness: f64) -> Report<RuleSet> {
        let fired = state.rules.iter().filter(|r| r.strength > 0.0).count();
        let corps = state.units().iter().filter(|u| u.len() > 1).count();
        let mean_credit =
            state.rules.iter().map(|r| r.credit).sum::<f64>() / state.rules.len().max(1) as f64;
        Report {
            stats: Stats {
                best: fitness,
                mean: fitness,
                worst: fitness,
                std: 0.0,
            },
            evaluations: 1,
            champion: Some((fitness, state.rule_set())),
            extra: vec![
                ("rules_fired".into(), fired as f64),
                ("corporations".into(), corps as f64),
                ("mean_credit".into(), mean_credit),
            ],
        }
    }
}

impl Evolver for Michigan {
    type State = MichiganState;
    type Best = RuleSet;

    fn objective(&self) -> Objective {
        Objective::Maximize
    }

    fn init(&self, rng: &mut MasterRng) -> Result<(MichiganState, Report<RuleSet>)> {
        let mut state = MichiganState {
            rules: Vec::new(),
            next_id: 0,
            links: Vec::new(),
        };
        for _ in 0..self.params.rules {
            let r = self.shape.random_rule(rng);
            let nr = self.new_rule(&mut state, r, &[]);
            state.rules.push(nr);
        }
        let (fitness, _) = self.evaluate(&mut state, rng.next_u64())?;
        Ok((state.clone(), self.report(&state, fitness)))
    }

    fn step(
        &self,
        state: &mut MichiganState,
        _generation: u64,
        rng: &mut MasterRng,
    ) -> Result<Report<RuleSet>> {
        let p = &self.params;
        // Units (corporations and single rules) by fitness, best first; a unit's fitness is the
        // mean of its members'.
        let mut units = state.units();
        let old = state.rules.clone();
        let fit = |u: &Vec<usize>| u.iter().map(|&i| old[i].fitness).sum::<f64>() / u.len() as f64;
        units.sort_by(|a, b| fit(b).total_cmp(&fit(a)).then(a.cmp(b)));
        let mut keep: Vec<usize> = Vec::new();
        for u in &units {
            if keep.len() + u.len() <= p.elite {
                keep.extend(u);
            }
        }
        let mut parent_units: Vec<&Vec<usize>> = Vec::new();
        let mut covered = 0;
        for u in &units {
            if covered >= p.parents {
                break;
            }
            parent_units.push(u);
            covered += u.len();
        }
        let kept_ids: Vec<u64> = keep.iter().map(|&i| old[i].id).collect();
        let mut next: Vec<MichiganRule> = keep.iter().map(|&i| old[i].clone()).collect();
        let old_links = state.links.clone();
        let mut links: Vec<(u64, u64)> = old_links
            .iter()
            .copied()
            .filter(|(a, b)| kept_ids.contains(a) && kept_ids.contains(b))
            .collect();
        let mut misses = 0;
        while next.len() < p.rules {
            let pick = |rng: &mut MasterRng| {
                let a = rng.random_range(0..parent_units.len());
                let b = rng.random_range(0..parent_units.len());
                parent_units[if fit(parent_units[a]) >= fit(parent_units[b]) {
                    a
                } else {
                    b
                }]
            };
            let u = pick(rng);
            if u.len() == 1 {
                let mut child = old[u[0]].rule.clone();
                let mut like = vec![&old[u[0]]];
                if rng.random_bool(p.crossover_rate) {
                    let v = pick(rng);
                    let mate = &old[v[rng.random_range(0..v.len())]];
                    let cut = rng.random_range(1..child.fields.len());
                    child.fields[cut..].copy_from_slice(&mate.rule.fields[cut..]);
                    like.push(mate);
                }
                self.mutate(&mut child, rng);
                let nr = self.new_rule(state, child, &like);
                next.push(nr);
            } else if next.len() + u.len() <= p.rules {
                // A corporation reproduces whole: crossover never splits it.
                let first = state.next_id;
                for &i in u {
                    let mut child = old[i].rule.clone();
                    self.mutate(&mut child, rng);
                    let nr = self.new_rule(state, child, &[&old[i]]);
                    next.push(nr);
                }
                let ids: Vec<u64> = (first..state.next_id).collect();
                for &(a, b) in &old_links {
                    let (ia, ib) = (
                        u.iter().position(|&i| old[i].id == a),
                        u.iter().position(|&i| old[i].id == b),
                    );
                    if let (Some(x), Some(y)) = (ia, ib) {
                        links.push((ids[x], ids[y]));
                    }
                }
            } else {
                misses += 1;
                if misses > 1000 {
                    // Only corporations too big for the room left: fill with random rules.
                    let r = self.shape.random_rule(rng);
                    let nr = self.new_rule(state, r, &[]);
                    next.push(nr);
                }
            }
        }
        state.rules = next;
        state.links = links;
        let (fitness, transitions) = self.evaluate(state, rng.next_u64())?;
        if let Some(c) = p.corporations {
            // Link the pair of rules that most often followed each other.
            let best = transitions
                .iter()
                .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
                .map(|(k, _)| *k);
            if let Some((a, b)) = best
                && rng.random_bool(c.link_rate)
            {
                let units = state.units();
                let size_of =
                    |i: usize| units.iter().find(|u| u.contains(&i)).map_or(1, |u| u.len());
                let same = units.iter().any(|u| u.contains(&a) && u.contains(&b));
                if !same && size_of(a) + size_of(b) <= c.max_size {
                    state.links.push((state.rules[a].id, state.rules[b].id));
                }
            }
        }
        Ok(self.report(state, fitness))
    }
}
