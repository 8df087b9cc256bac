//! The Michigan fuzzy classifier system: the population is the rules of one rule set.
//!
//! Each generation the whole population acts as one controller for one maze episode, and every
//! rule earns a credit from the rewards of the steps it fired in, weighted by its firing
//! strength. The fittest rules are the parents; an elite is kept (and so re-evaluated in the
//! next episode); the rest is replaced by their offspring. Options, all off by default:
//! temporal-difference credit ([`Credit::Td`]), XCS-style accuracy-based fitness
//! ([`Accuracy`]: experience, a steady state with deletion by vote, and parents and elite only
//! among experienced rules) and corporations of rules that fire in sequence
//! ([`Corporations`]), kept as a petgraph graph and scored (by their members' mean or sum),
//! kept and deleted as one unit.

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

/// XCS-style accuracy-based fitness (Wilson 1995; Butz and Wilson's algorithmic description).
///
/// A rule's experience is the number of episodes it fired in; only rules that fired are
/// updated. Each keeps a prediction `p` of its payoff (its credit per unit of firing strength),
/// an error `eps` (both by the moyenne adaptative modifiee: rate `1 / exp` while
/// `exp < 1 / beta`, then `beta`), an estimate of how many rules fire with it, an accuracy
/// `k = 1 if eps < e0 else alpha (eps / e0)^-nu`, and a fitness that moves by `beta` towards its
/// accuracy relative to the other rules that fired. A child starts with experience 0 and its
/// parents' fitness times 0.1 (XCS's fitness reduction).
///
/// Selection is steady state: each generation `offspring` rules are deleted and replaced by
/// children. Only rules of experience at least `theta` may be parents or in the elite (which is
/// never deleted); until some rule is that experienced, the children are random rules. A rule's
/// deletion vote is its estimate of the rules firing with it, raised by `mean fitness / its
/// fitness` when its experience exceeds `theta_del` and its fitness is below `delta` times the
/// population's mean.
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
    /// Experience (episodes fired in) a rule needs to be a parent or in the elite (default 5).
    #[serde(default = "five")]
    pub theta: u64,
    /// Experience beyond which low fitness raises a rule's deletion vote (default 20).
    #[serde(default = "twenty")]
    pub theta_del: u64,
    /// Fraction of the mean fitness below which an experienced rule's vote is raised
    /// (default 0.1).
    #[serde(default = "tenth")]
    pub delta: f64,
    /// Rules deleted and replaced by children each generation (default 4).
    #[serde(default = "four")]
    pub offspring: usize,
}

/// XCS's fitness reduction of a child.
const FITNESS_REDUCTION: f64 = 0.1;
/// XCS's initial fitness of a rule without parents.
const INITIAL_FITNESS: f64 = 0.01;
/// The largest factor by which low fitness raises a deletion vote.
const MAX_VOTE_FACTOR: f64 = 1e9;

impl Default for Accuracy {
    fn default() -> Self {
        Self {
            beta: 0.2,
            e0: 0.001,
            alpha: 0.1,
            nu: 5.0,
            theta: five(),
            theta_del: twenty(),
            delta: tenth(),
            offspring: four(),
        }
    }
}

impl Accuracy {
    /// XCS's deletion vote of `rule` in a population of mean fitness `mean_fitness`: its
    /// estimate of how many rules fire with it, times `mean_fitness / fitness` (at most
    /// 1e9, so that votes stay finite) if its experience exceeds `theta_del` and
    /// its fitness is below `delta mean_fitness`.
    pub fn deletion_vote(&self, rule: &MichiganRule, mean_fitness: f64) -> f64 {
        let vote = rule.set_size.max(0.0);
        if rule.experience > self.theta_del && rule.fitness < self.delta * mean_fitness {
            let factor = if rule.fitness > 0.0 {
                (mean_fitness / rule.fitness).min(MAX_VOTE_FACTOR)
            } else {
                MAX_VOTE_FACTOR
            };
            vote * factor
        } else {
            vote
        }
    }
}

/// How a corporation is scored when units are ranked.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum CorporateScore {
    /// The mean of its members' fitness.
    #[default]
    Mean,
    /// As one unit, by the sum of its members' fitness (Wilson and Goldberg 1989).
    Sum,
}

/// Which pairs of rules may be linked into a corporation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Linking {
    /// The two different rules that most often led in consecutive steps.
    #[default]
    Sequence,
    /// As `sequence`, among the pairs both of whose rules earned a positive credit in the
    /// episode (links formed by credit).
    Credit,
}

/// Corporations (Wilson and Goldberg 1989): after each episode the pair of different rules that
/// most often lead in consecutive steps (among those `link` allows) is linked, with probability
/// `link_rate`, if the corporation it makes has at most `max_size` rules.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Corporations {
    /// Probability of making the link each generation.
    pub link_rate: f64,
    /// Largest corporation.
    pub max_size: usize,
    /// How a corporation is scored (default `mean`).
    #[serde(default)]
    pub score: CorporateScore,
    /// Which pairs may be linked (default `sequence`).
    #[serde(default)]
    pub link: Linking,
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
fn five() -> u64 {
    5
}
fn twenty() -> u64 {
    20
}
fn four() -> usize {
    4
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
        if let Some(a) = self.accuracy {
            // Finite and plausible: nu of 1e308 or an infinite e0 would make every accuracy 0
            // or 1 and the fitness meaningless.
            let ok = |v: f64, hi: f64| v.is_finite() && v > 0.0 && v <= hi;
            if !(ok(a.beta, 1.0) && ok(a.e0, 1e6) && ok(a.alpha, 1.0) && ok(a.nu, 100.0)) {
                return bad(
                    "accuracy",
                    format!("{a:?}"),
                    "beta and alpha in (0, 1], e0 in (0, 1e6], nu in (0, 100]",
                );
            }
            if !(a.delta > 0.0 && a.delta <= 1.0) {
                return bad("accuracy.delta", a.delta.to_string(), "in (0, 1]");
            }
            if a.offspring == 0 || a.offspring > self.rules - self.elite {
                return bad(
                    "accuracy.offspring",
                    a.offspring.to_string(),
                    "between 1 and the rules less the elite",
                );
            }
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
    /// Episodes it fired in (accuracy mode).
    pub experience: u64,
    /// Estimate of how many rules fire with it, by strength (accuracy mode).
    pub set_size: f64,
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

/// What a generation keeps and breeds from (see [`Michigan::plan`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// All units (corporations and single rules, as indices into the rules), best first.
    pub units: Vec<Vec<usize>>,
    /// The rules kept unchanged and never deleted: the best eligible units up to `elite` rules.
    pub elite: Vec<usize>,
    /// The units parents are drawn from: the best eligible units covering `parents` rules.
    pub parents: Vec<Vec<usize>>,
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
        let mut together = vec![0.0; n];
        let mut last_lead: Option<usize> = None;
        let mut transitions = Transitions::new();
        let credit_kind = self.params.credit;
        let episode = self.task.run(&set, &mut rng::worker(seed), false, |s, r| {
            let mut lead = None;
            let mut top = 0.0;
            let firing = s.iter().filter(|&&sk| sk > 0.0).count() as f64;
            for (k, &sk) in s.iter().enumerate() {
                together[k] += sk * firing;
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
                        r.experience += 1;
                        let rate = if (r.experience as f64) < 1.0 / a.beta {
                            1.0 / r.experience as f64
                        } else {
                            a.beta
                        };
                        let payoff = r.credit / r.strength;
                        r.prediction += rate * (payoff - r.prediction);
                        r.error += rate * ((payoff - r.prediction).abs() - r.error);
                        r.set_size += rate * (together[k] / r.strength - r.set_size);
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
        let mean = |f: fn(&MichiganRule) -> f64| like.iter().map(|r| f(r)).sum::<f64>() / m;
        let fitness = match self.params.accuracy {
            None => mean(|r| r.fitness),
            Some(_) if like.is_empty() => INITIAL_FITNESS,
            Some(_) => FITNESS_REDUCTION * mean(|r| r.fitness),
        };
        let id = state.next_id;
        state.next_id += 1;
        MichiganRule {
            id,
            rule,
            credit: 0.0,
            strength: 0.0,
            fitness,
            prediction: mean(|r| r.prediction),
            error: mean(|r| r.error),
            experience: 0,
            set_size: if like.is_empty() {
                1.0
            } else {
                mean(|r| r.set_size)
            },
        }
    }

    /// The fitness by which `unit` (indices into `state.rules`) is ranked: its members' mean,
    /// or their sum with [`CorporateScore::Sum`].
    pub fn unit_fitness(&self, state: &MichiganState, unit: &[usize]) -> f64 {
        let sum: f64 = unit.iter().map(|&i| state.rules[i].fitness).sum();
        match self.params.corporations.map(|c| c.score) {
            Some(CorporateScore::Sum) => sum,
            _ => sum / unit.len().max(1) as f64,
        }
    }

    /// Whether every member of `unit` may be a parent or in the elite: with accuracy-based
    /// fitness, an experience of at least `theta`; otherwise always.
    pub fn eligible(&self, state: &MichiganState, unit: &[usize]) -> bool {
        self.params
            .accuracy
            .is_none_or(|a| unit.iter().all(|&i| state.rules[i].experience >= a.theta))
    }

    /// The pair of rules (indices, smaller first) to link after an episode whose leading rules
    /// followed each other as `transitions` counts: the most frequent pair (ties to the smaller
    /// indices), with [`Linking::Credit`] among the pairs both of whose rules earned a positive
    /// credit in the episode; `None` without corporations or a pair.
    pub fn link_candidate(
        &self,
        state: &MichiganState,
        transitions: &BTreeMap<(usize, usize), usize>,
    ) -> Option<(usize, usize)> {
        let c = self.params.corporations?;
        let rules = &state.rules;
        transitions
            .iter()
            .filter(|((a, b), _)| {
                c.link == Linking::Sequence || (rules[*a].credit > 0.0 && rules[*b].credit > 0.0)
            })
            .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
            .map(|(k, _)| *k)
    }

    /// Which units the next generation keeps and breeds from, by the state's fitness.
    pub fn plan(&self, state: &MichiganState) -> Plan {
        let p = &self.params;
        let mut units = state.units();
        let fit: Vec<f64> = units.iter().map(|u| self.unit_fitness(state, u)).collect();
        let mut order: Vec<usize> = (0..units.len()).collect();
        order.sort_by(|&a, &b| fit[b].total_cmp(&fit[a]).then(units[a].cmp(&units[b])));
        units = order.iter().map(|&k| units[k].clone()).collect();
        let mut elite = Vec::new();
        let mut parents = Vec::new();
        let mut covered = 0;
        for u in units.iter().filter(|u| self.eligible(state, u)) {
            if elite.len() + u.len() <= p.elite {
                elite.extend(u);
            }
            if covered < p.parents {
                parents.push(u.clone());
                covered += u.len();
            }
        }
        Plan {
            units,
            elite,
            parents,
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
        let plan = self.plan(state);
        let old = state.rules.clone();
        // Survivors: the elite; with accuracy-based fitness also every rule not deleted.
        let mut keep: Vec<usize> = plan.elite.clone();
        if let Some(a) = p.accuracy {
            let mean_fitness = old.iter().map(|r| r.fitness).sum::<f64>() / old.len() as f64;
            let mut deletable: Vec<&Vec<usize>> = plan
                .units
                .iter()
                .filter(|u| !u.iter().any(|i| plan.elite.contains(i)))
                .collect();
            deletable.sort();
            let mut deleted = 0;
            while deleted < a.offspring && !deletable.is_empty() {
                let votes: Vec<f64> = deletable
                    .iter()
                    .map(|u| {
                        u.iter()
                            .map(|&i| a.deletion_vote(&old[i], mean_fitness))
                            .sum()
                    })
                    .collect();
                let total: f64 = votes.iter().sum();
                let k = if total > 0.0 && total.is_finite() {
                    let mut x = rng.random_range(0.0..total);
                    votes
                        .iter()
                        .position(|&v| {
                            x -= v;
                            x < 0.0
                        })
                        .unwrap_or(votes.len() - 1)
                } else {
                    rng.random_range(0..deletable.len())
                };
                deleted += deletable.remove(k).len();
            }
            let mut rest: Vec<usize> = deletable.into_iter().flatten().copied().collect();
            rest.sort_unstable();
            keep.extend(rest);
        }
        let parent_units: Vec<&Vec<usize>> = plan.parents.iter().collect();
        let parent_fit: Vec<f64> = parent_units
            .iter()
            .map(|u| self.unit_fitness(state, u))
            .collect();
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
            if parent_units.is_empty() {
                // No rule is experienced enough to be a parent yet: a random rule.
                let r = self.shape.random_rule(rng);
                let nr = self.new_rule(state, r, &[]);
                next.push(nr);
                continue;
            }
            let pick = |rng: &mut MasterRng| {
                let a = rng.random_range(0..parent_units.len());
                let b = rng.random_range(0..parent_units.len());
                parent_units[if parent_fit[a] >= parent_fit[b] { a } else { b }]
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
            if let Some((a, b)) = self.link_candidate(state, &transitions)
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
