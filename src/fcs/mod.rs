//! Fuzzy classifier systems for the sonar robot in the maze (Pipe and Carse).
//!
//! A rule of six integer fields ([`FuzzyRule`]) decodes into a Mamdani rule of the maze
//! controller ([`maze_controller`]): five inputs on `[0, 5]` m with three triangular MFs each,
//! one output on `[-1, 1]` with 17, product AND, centroid. The Pittsburgh system is the
//! generational [`Ga`](crate::Ga) over [`RuleSet`]s scored by [`MazeTask`], one episode each,
//! in parallel.

mod michigan;

pub use michigan::{
    Accuracy, CorporateScore, Corporations, Credit, Linking, Michigan, MichiganParams,
    MichiganRule, MichiganState, Plan,
};

use animat_arenas::{Arena, ArenaError, Ending, Environment, Maze, Objectives};
use animat_genomes::{FuzzyRule, RuleCrossover, RuleMutation, RuleSet, RuleSetShape};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::evolve::Breeder;
use crate::fuzzy::{Connective, FuzzySystem, Mf, Output, Rule, Term, Variable};

/// The names of the maze controller's inputs, in the order of a rule's fields.
pub(crate) const MAZE_INPUTS: [&str; 5] = ["front", "left45", "left90", "right45", "right90"];

/// The maze controller with no rules: inputs on `[0, range]` with `near`, `mid` and `far`
/// (equally spaced triangles, shoulders at the ends), output `turn` on `[-1, 1]` with 17
/// triangles `t00..t16` (t_k peaks at -1 + k/8), product AND, minimum implication, maximum
/// aggregation, centroid over 200 midpoints. Below `min_firing` (or with no rule firing) the
/// output is 0: straight ahead, as in the paper.
pub fn maze_controller(range: f64, min_firing: f64) -> FuzzySystem {
    let h = range / 2.0;
    let inputs = MAZE_INPUTS
        .iter()
        .map(|n| Variable {
            name: n.to_string(),
            range: (0.0, range),
            terms: vec![
                Term {
                    name: "near".into(),
                    mf: Mf::Triangle {
                        a: -h,
                        b: 0.0,
                        c: h,
                    },
                },
                Term {
                    name: "mid".into(),
                    mf: Mf::Triangle {
                        a: 0.0,
                        b: h,
                        c: range,
                    },
                },
                Term {
                    name: "far".into(),
                    mf: Mf::Triangle {
                        a: h,
                        b: range,
                        c: range + h,
                    },
                },
            ],
        })
        .collect();
    let terms = (0..17)
        .map(|k| {
            let c = -1.0 + 0.125 * k as f64;
            Term {
                name: format!("t{k:02}"),
                mf: Mf::Triangle {
                    a: c - 0.125,
                    b: c,
                    c: c + 0.125,
                },
            }
        })
        .collect();
    // FuzzySystem::mamdani's norms and centroid are exactly the maze controller's.
    let mut sys = FuzzySystem::mamdani("maze_controller");
    sys.inputs = inputs;
    sys.outputs = vec![Output {
        var: Variable {
            name: "turn".into(),
            range: (-1.0, 1.0),
            terms,
        },
        default: 0.0,
    }];
    sys.min_firing = min_firing;
    sys
}

/// The fuzzy rule a genome's rule stands for: input field `f` is term `f - 1` (0 = don't care),
/// the output field is term `out - 1`.
pub(crate) fn decode_rule(rule: &FuzzyRule) -> Rule {
    Rule {
        antecedent: rule
            .inputs()
            .iter()
            .map(|&f| (f > 0).then(|| f as usize - 1))
            .collect(),
        consequent: vec![Some(rule.output() as usize - 1)],
        weight: 1.0,
        connective: Connective::And,
    }
}

/// The maze controller with the rules of `set`.
pub(crate) fn decode(set: &RuleSet, template: &FuzzySystem) -> FuzzySystem {
    let mut sys = template.clone();
    sys.rules = set.rules.iter().map(decode_rule).collect();
    sys
}

/// Weights of the Pittsburgh fitness.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FitnessWeights {
    /// Final proximity to the goal: `1 - final distance / start distance` (at least 0).
    pub goal: f64,
    /// Route: progress made per metre travelled, `(start - final distance) / max(path, start distance)`.
    pub route: f64,
    /// Generality (parsimony): see [`Generality`] for what it counts.
    pub generality: f64,
}

/// What the generality term of the Pittsburgh fitness counts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Generality {
    /// `1 - rules held / max_rules`: a smaller rule set scores higher, whether its rules fire or
    /// not (the default; the paper's claim about don't care is about rule-set size).
    #[default]
    Held,
    /// `1 - rules that fired / rules held`: the earlier form, which rises whenever a rule that
    /// never fires is added, and so rewards bloat. Kept to compare with.
    Fired,
}

impl Default for FitnessWeights {
    fn default() -> Self {
        Self {
            goal: 1.0,
            route: 0.3,
            generality: 0.1,
        }
    }
}

/// What one maze episode of a rule set did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MazeEpisode {
    /// How it ended.
    pub ending: Ending,
    /// Steps taken.
    pub steps: usize,
    /// Metres travelled.
    pub path_length: f64,
    /// Distance to the goal at the start and at the end (NaN without a goal).
    pub goal_distance: (f64, f64),
    /// How many control steps each rule fired in.
    pub fired: Vec<usize>,
    /// Positions (when recorded).
    pub positions: Vec<(f64, f64)>,
    /// The fitness.
    pub fitness: f64,
}

/// Scores a rule set by one episode of the maze: with a goal, the weighted sum of
/// [`FitnessWeights`]; in investigative mode (no goal), the distance travelled without a
/// collision.
#[derive(Clone, Debug)]
pub struct MazeTask {
    maze: Maze,
    template: FuzzySystem,
    weights: FitnessWeights,
    generality: Generality,
    max_rules: usize,
}

impl MazeTask {
    /// A task in `maze` with the controller template and fitness weights; the generality term
    /// counts rules held against at most 40 (see [`MazeTask::with_generality`]).
    pub fn new(maze: Maze, template: FuzzySystem, weights: FitnessWeights) -> Self {
        Self {
            maze,
            template,
            weights,
            generality: Generality::Held,
            max_rules: 40,
        }
    }

    /// What the generality term counts, and the largest rule set (the `max_rules` of
    /// [`Generality::Held`], at least 1).
    pub fn with_generality(mut self, generality: Generality, max_rules: usize) -> Self {
        self.generality = generality;
        self.max_rules = max_rules.max(1);
        self
    }

    /// The maze.
    pub fn maze(&self) -> &Maze {
        &self.maze
    }

    /// The controller template.
    pub fn template(&self) -> &FuzzySystem {
        &self.template
    }

    /// The credit of every rule of `set` in one episode: `sum_t s(t) r(t)`, the reward of the
    /// steps it fired in, by firing strength (as the Michigan system credits its rules).
    pub fn credits<R: Rng + ?Sized>(
        &self,
        set: &RuleSet,
        rng: &mut R,
    ) -> Result<Vec<f64>, ArenaError> {
        let mut credit = vec![0.0; set.rules.len()];
        self.run(set, rng, false, |s, r| {
            for (c, &sk) in credit.iter_mut().zip(s) {
                *c += sk * r;
            }
        })?;
        Ok(credit)
    }

    /// Runs one episode of `set`; `record` keeps the positions.
    pub fn episode<R: Rng + ?Sized>(
        &self,
        set: &RuleSet,
        rng: &mut R,
        record: bool,
    ) -> Result<MazeEpisode, ArenaError> {
        self.run(set, rng, record, |_, _| {})
    }

    /// Runs one episode of `set`, calling `on_step(strengths, reward)` after every control step
    /// with each rule's firing strength in that step and the reward the step earned (progress
    /// towards the goal in metres, or the distance travelled without a goal).
    pub fn run<R: Rng + ?Sized>(
        &self,
        set: &RuleSet,
        rng: &mut R,
        record: bool,
        mut on_step: impl FnMut(&[f64], f64),
    ) -> Result<MazeEpisode, ArenaError> {
        let sys = decode(set, &self.template);
        let mut engine = sys
            .engine()
            .map_err(|e| ArenaError::Candidate(e.to_string()))?;
        let mut env = self.maze.clone();
        env.set_recording(record);
        let mut obs = [0.0; 5];
        env.reset(rng, &mut obs);
        let (x0, y0, _) = env.pose();
        // Straight-line or geodesic, as the maze was built ([maze] proximity).
        let d0 = env.proximity_distance(x0, y0);
        let mut fired = vec![0usize; set.rules.len()];
        let mut steps = 0;
        loop {
            let u = engine
                .eval1(&obs)
                .map_err(|e| ArenaError::Candidate(e.to_string()))?;
            for (f, &s) in fired.iter_mut().zip(engine.strengths()) {
                *f += (s > 0.0) as usize;
            }
            steps += 1;
            let st = env.step(&[u], rng, &mut obs)?;
            on_step(engine.strengths(), st.reward);
            if st.done() {
                break;
            }
        }
        let (x, y, _) = env.pose();
        let d1 = env.proximity_distance(x, y);
        let path = env.path_length();
        let fitness = if d0.is_nan() {
            if env.ending() == Ending::Collision {
                path - env.robot().speed * env.robot().dt
            } else {
                path
            }
        } else {
            let w = self.weights;
            let proximity = (1.0 - d1 / d0).max(0.0);
            let route = ((d0 - d1) / path.max(d0)).max(0.0);
            let generality = match self.generality {
                Generality::Held => 1.0 - set.rules.len() as f64 / self.max_rules as f64,
                Generality::Fired => {
                    let active = fired.iter().filter(|&&n| n > 0).count();
                    1.0 - active as f64 / set.rules.len().max(1) as f64
                }
            };
            w.goal * proximity + w.route * route + w.generality * generality
        };
        Ok(MazeEpisode {
            ending: env.ending(),
            steps,
            path_length: path,
            goal_distance: (d0, d1),
            fired,
            positions: env.trajectory().to_vec(),
            fitness,
        })
    }
}

impl Arena<RuleSet> for MazeTask {
    fn evaluate<R: Rng + ?Sized>(&self, set: &RuleSet, rng: &mut R) -> Result<f64, ArenaError> {
        Ok(self.episode(set, rng, false)?.fitness)
    }
}

/// One objective of a rule set in the maze ([`MazeObjectives`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MazeObjective {
    /// The episode's fitness ([`MazeTask`]'s weighted sum), maximised.
    Score,
    /// The rules held, minimised.
    Rules,
    /// The terms read: input conditions that are not "don't care", over every rule,
    /// minimised.
    Terms,
}

impl MazeObjective {
    /// Its name in experiment files, logs and pictures.
    pub fn name(self) -> &'static str {
        match self {
            Self::Score => "score",
            Self::Rules => "rules",
            Self::Terms => "terms",
        }
    }

    /// Its value for `set`, whose episode scored `score`.
    pub fn of(self, set: &RuleSet, score: f64) -> f64 {
        match self {
            Self::Score => score,
            Self::Rules => set.rules.len() as f64,
            Self::Terms => terms(set) as f64,
        }
    }
}

/// The input conditions of `set` that are not "don't care" (field 0), over every rule: what a
/// person reads of the rule base besides the rules' consequents.
pub fn terms(set: &RuleSet) -> usize {
    set.rules
        .iter()
        .map(|r| r.inputs().iter().filter(|&&f| f > 0).count())
        .sum()
}

/// A rule set in the maze judged by several objectives at once: its score in one episode and
/// the size of what a person must read (rules, terms), for multi-objective evolution
/// ([`Nsga2`](crate::evolve::Nsga2)): accuracy against interpretability, as in the
/// multi-objective genetic fuzzy systems of Ishibuchi and colleagues.
#[derive(Clone, Debug)]
pub struct MazeObjectives {
    task: MazeTask,
    objectives: Vec<MazeObjective>,
}

impl MazeObjectives {
    /// `objectives` of rule sets in `task`: at least one, none twice, `score` among them
    /// (without it, the smallest rule set would be the only answer).
    pub fn new(task: MazeTask, objectives: Vec<MazeObjective>) -> Result<Self, String> {
        Self::check(&objectives)?;
        Ok(Self { task, objectives })
    }

    /// Whether `objectives` can judge rule sets: at least one, none twice, `score` among them;
    /// if not, what they must be.
    pub fn check(objectives: &[MazeObjective]) -> Result<(), String> {
        if !objectives.contains(&MazeObjective::Score) {
            return Err("`score` among them (without it the smallest rule set wins)".into());
        }
        for (i, o) in objectives.iter().enumerate() {
            if objectives[..i].contains(o) {
                return Err(format!("each objective once (`{}` is twice)", o.name()));
            }
        }
        Ok(())
    }

    /// The task that scores an episode.
    pub fn task(&self) -> &MazeTask {
        &self.task
    }

    /// The objectives, in order.
    pub fn objectives(&self) -> &[MazeObjective] {
        &self.objectives
    }
}

impl Objectives<RuleSet> for MazeObjectives {
    fn count(&self) -> usize {
        self.objectives.len()
    }

    fn lower_is_better(&self, k: usize) -> bool {
        self.objectives[k] != MazeObjective::Score
    }

    fn name(&self, k: usize) -> String {
        self.objectives[k].name().to_string()
    }

    fn label(&self) -> String {
        let names: Vec<&str> = self.objectives.iter().map(|o| o.name()).collect();
        format!("rule sets in the maze ({})", names.join(", "))
    }

    fn evaluate_into<R: Rng + ?Sized>(
        &self,
        set: &RuleSet,
        rng: &mut R,
        out: &mut [f64],
    ) -> Result<(), ArenaError> {
        let score = self.task.episode(set, rng, false)?.fitness;
        for (o, v) in self.objectives.iter().zip(out.iter_mut()) {
            *v = o.of(set, score);
        }
        Ok(())
    }
}

/// Breeds rule sets: random sets of the shape, crossover at rule boundaries, field, insertion
/// and deletion mutation.
#[derive(Clone, Debug)]
pub struct RuleBreeder {
    /// Shape of random rule sets.
    pub shape: RuleSetShape,
    /// The crossover.
    pub crossover: RuleCrossover,
    /// The mutation.
    pub mutation: RuleMutation,
    /// Per-rule credit within a rule set (Grefenstette): before crossover each parent's rules
    /// are ordered by the credit they earn in an episode of this task (strongest first), so a
    /// cut keeps strong rules together. Costs one extra episode per parent crossed.
    pub gather: Option<std::sync::Arc<MazeTask>>,
}

impl Breeder for RuleBreeder {
    type Genome = RuleSet;
    fn random<R: Rng + ?Sized>(&self, rng: &mut R) -> RuleSet {
        self.shape.random(rng)
    }
    fn crossover<R: Rng + ?Sized>(&self, a: &mut RuleSet, b: &mut RuleSet, rng: &mut R) {
        if let Some(task) = &self.gather {
            for g in [&mut *a, &mut *b] {
                // An episode that fails (it cannot for a valid rule set) leaves the order as is.
                if let Ok(credit) = task.credits(g, rng) {
                    let mut order: Vec<usize> = (0..g.rules.len()).collect();
                    order.sort_by(|&i, &j| credit[j].total_cmp(&credit[i]).then(i.cmp(&j)));
                    g.rules = order.into_iter().map(|i| g.rules[i].clone()).collect();
                }
            }
        }
        animat_genomes::Crossover::crossover(&self.crossover, a, b, rng);
    }
    fn mutate<R: Rng + ?Sized>(&self, g: &mut RuleSet, rng: &mut R) {
        animat_genomes::Mutation::mutate(&self.mutation, g, rng);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rule_decodes_into_its_antecedent_and_consequent() {
        // 0 = don't care; fields count from 1: front far, 45L don't care, 90L near, 45R mid,
        // 90R don't care, output t16 (a hard clockwise turn).
        let r = FuzzyRule {
            fields: vec![3, 0, 1, 2, 0, 17],
        };
        let d = decode_rule(&r);
        assert_eq!(d.antecedent, vec![Some(2), None, Some(0), Some(1), None]);
        assert_eq!(d.consequent, vec![Some(16)]);
        let sys = decode(&RuleSet { rules: vec![r] }, &maze_controller(5.0, 0.0));
        // The decoded system holds the rule, and its first antecedent names `far` of `front`.
        assert_eq!(sys.rules.len(), 1);
        let front = sys.rules[0].antecedent[0].expect("front is set");
        assert_eq!(sys.inputs[0].terms[front].name, "far");
        assert_eq!(
            sys.outputs[0].var.terms[16].mf,
            Mf::Triangle {
                a: 0.875,
                b: 1.0,
                c: 1.125
            }
        );
        // Fires fully with front at 5 m, 90L at 0 m, 45R at 2.5 m: the output is t16's centroid
        // within [-1, 1] (the right half-triangle clipped at 1).
        let mut e = sys.engine().unwrap();
        let y = e.eval1(&[5.0, 1.0, 0.0, 2.5, 4.0]).unwrap();
        assert!(y > 0.9 && y < 1.0, "{y}");
        // With no rule firing the robot goes straight ahead.
        assert_eq!(e.eval1(&[0.0, 1.0, 0.0, 2.5, 4.0]).unwrap(), 0.0);
    }
}
