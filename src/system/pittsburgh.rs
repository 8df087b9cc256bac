//! The Pittsburgh fuzzy classifier system in the maze (Pipe and Carse): the generational GA over
//! variable-length rule sets, each scored by one episode of the sonar robot ([`MazePittsburgh`],
//! with `[ga]`); and the same rule sets evolved by NSGA-II for their score and their size at
//! once ([`MazePittsburghNsga2`], with `[nsga2]`): a front of controllers from a few rules to
//! many, the trade between accuracy and interpretability that the multi-objective genetic fuzzy
//! systems of Ishibuchi and colleagues study.

use std::path::{Path, PathBuf};

use animat_genomes::{RuleCrossover, RuleMutation};
use serde::{Deserialize, Serialize};

use super::ga::{Family, GaSpec, MutationSpec};
use super::maze::MazeSpec;
use super::{BenchCase, Cost, PerRun, ProblemType, RunFolder, System, Work};
use crate::config::Src;
use crate::evolve::batch::Split;
use crate::evolve::{Evolver, Ga, Nsga2, Nsga2Params};
use crate::fcs::{MAZE_INPUTS, MazeObjective, MazeObjectives, MazeTask, RuleBreeder};
use crate::{Error, Result, limits};

/// The tables of a Pittsburgh experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PittsburghConfig {
    /// `[problem] type = "maze-pittsburgh"`.
    pub problem: ProblemType,
    /// The maze, the rule sets and the fitness.
    pub maze: MazeSpec,
    /// The GA (crossover and mutation `rules`).
    pub ga: GaSpec,
}

/// The Pittsburgh fuzzy classifier system.
#[derive(Debug)]
pub struct MazePittsburgh;

impl System for MazePittsburgh {
    const KIND: &'static str = "maze-pittsburgh";
    const ABOUT: &'static str =
        "the Pittsburgh fuzzy classifier system in the maze, [maze] and [ga]";
    type Config = PittsburghConfig;
    type Evolver = Ga<MazeTask, RuleBreeder>;

    fn check(c: &PittsburghConfig, src: &Src<'_>) -> Result<()> {
        c.ga.check(Family::Rules, src)?;
        c.maze.check(src)
    }

    fn resolve(c: &mut PittsburghConfig, base: &Path, src: &Src<'_>) -> Result<()> {
        c.maze.resolve(base, src)
    }

    fn files(c: &PittsburghConfig) -> Vec<PathBuf> {
        c.maze.files()
    }

    fn cost(c: &PittsburghConfig) -> Result<Cost> {
        Ok(rule_set_cost("ga", c.ga.population, &c.maze))
    }

    fn evolver(c: &PittsburghConfig) -> Result<Self::Evolver> {
        let task = c.maze.task()?;
        let breeder = rule_breeder(&c.maze, &c.ga.mutation, "ga.mutation", &task)?;
        Ga::new(c.ga.params(), task, breeder)
    }

    fn migration() -> Option<crate::evolve::Migration<Self::Evolver>> {
        Some(crate::evolve::Migration::of())
    }

    fn pictures(_: &PittsburghConfig, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        let (path, state) = run.state()?;
        Ok(vec![super::maze::maze_picture(
            run.dir,
            &path,
            run.evolver.arena(),
            state.best.as_ref(),
        )?])
    }

    fn bench() -> Vec<BenchCase> {
        vec![BenchCase {
            name: "pittsburgh-maze",
            parallel: true,
            long: false,
            work: Work::Experiment {
                text: MAZE_PITTSBURGH.into(),
                generations: None,
                files: &[(
                    "../arenas/layouts/cluttered.toml",
                    include_bytes!("../../arenas/layouts/cluttered.toml"),
                )],
                per_run: PerRun::Generations,
            },
        }]
    }
}

/// A generation's cost: `population` episodes (of the evolver's `table`) of at most
/// `maze.robot.steps` control steps with at most `maze.max_rules` rules; its memory, the
/// population's rule sets (and their offspring's).
fn rule_set_cost(table: &str, population: usize, maze: &MazeSpec) -> Cost {
    let (pop, rules) = (population as f64, maze.max_rules as f64);
    Cost::of(
        &[
            (&format!("{table}.population"), pop),
            ("maze.robot.steps", maze.robot.steps as f64),
            ("maze.max_rules", rules),
        ],
        3.0 * pop * rules * 128.0,
    )
}

/// The breeder of rule sets of `maze`'s shape with the rule `mutation` (of the table field
/// `field`, for its message), gathering strong rules by their credit in `task` when the maze
/// table asks.
fn rule_breeder(
    maze: &MazeSpec,
    mutation: &MutationSpec,
    field: &str,
    task: &MazeTask,
) -> Result<RuleBreeder> {
    let shape = maze.shape();
    let MutationSpec::Rules {
        field_rate,
        insert_rate,
        delete_rate,
    } = *mutation
    else {
        return Err(Error::param(
            field,
            format!("{mutation:?}"),
            "`rules` mutation (the maze evolves rule sets)",
        ));
    };
    Ok(RuleBreeder {
        shape,
        crossover: RuleCrossover {
            min_rules: shape.min_rules,
            max_rules: shape.max_rules,
        },
        mutation: RuleMutation {
            shape,
            field_rate,
            insert_rate,
            delete_rate,
        }
        .check()?,
        gather: maze
            .gather_strong_rules
            .then(|| std::sync::Arc::new(task.clone())),
    })
}

fn yes() -> bool {
    true
}

fn score_and_rules() -> Vec<MazeObjective> {
    vec![MazeObjective::Score, MazeObjective::Rules]
}

/// The `[nsga2]` table of a Pittsburgh experiment: NSGA-II over rule sets, bred by the rule
/// crossover (at rule boundaries) and the rule mutation, as the GA breeds them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleNsga2Spec {
    /// Population size (parents, and offspring per generation).
    pub population: usize,
    /// Probability that a pair of parents is crossed (default 0.9).
    #[serde(default = "crate::evolve::ga::cx_rate")]
    pub crossover_rate: f64,
    /// Probability that a child is mutated (default 1).
    #[serde(default = "crate::evolve::ga::one_f")]
    pub mutation_rate: f64,
    /// The rule mutation: `{ type = "rules", field_rate, insert_rate, delete_rate }`.
    pub mutation: MutationSpec,
    /// The objectives, in order: `"score"` (the episode's fitness, maximised) and one or both
    /// of `"rules"` (rules held) and `"terms"` (conditions that are not "don't care"), minimised
    /// (default `["score", "rules"]`).
    #[serde(default = "score_and_rules")]
    pub objectives: Vec<MazeObjective>,
    /// The hypervolume's reference point, one number per objective (default: 0 for the score,
    /// `max_rules + 1` rules, `5 max_rules + 1` terms: worse than any rule set).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Vec<f64>>,
    /// How evaluations are split over the worker threads: `"auto"` (the default) or
    /// `"always"` (every pool thread gets work, for tests of the parallel path). Never changes a
    /// result.
    #[serde(default)]
    pub split: Split,
    /// Copies last ([`Nsga2Params::distinct`]; default true): rule sets whose objectives tie
    /// with another's survive only after every distinct point, so that the population holds
    /// many points of the front rather than copies of a few.
    #[serde(default = "yes")]
    pub distinct: bool,
}

impl RuleNsga2Spec {
    /// The reference point: the table's, or the default beyond every rule set of `maze`.
    pub fn reference(&self, maze: &MazeSpec) -> Vec<f64> {
        self.reference.clone().unwrap_or_else(|| {
            let rules = maze.max_rules as f64;
            self.objectives
                .iter()
                .map(|o| match o {
                    MazeObjective::Score => 0.0,
                    MazeObjective::Rules => rules + 1.0,
                    MazeObjective::Terms => MAZE_INPUTS.len() as f64 * rules + 1.0,
                })
                .collect()
        })
    }
}

/// The tables of a Pittsburgh experiment evolved by NSGA-II.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PittsburghNsga2Config {
    /// `[problem] type = "maze-pittsburgh"`.
    pub problem: ProblemType,
    /// The maze, the rule sets and the score.
    pub maze: MazeSpec,
    /// NSGA-II.
    pub nsga2: RuleNsga2Spec,
}

/// The Pittsburgh fuzzy classifier system's rule sets evolved by NSGA-II for their score and
/// their size: the `maze-pittsburgh` experiments with `[nsga2]` instead of `[ga]`.
///
/// The score the log, `inspect`, `seeds` and `compare` follow is the first front's hypervolume
/// against the reference point; a run folder has `front.json` (every rule set of the final
/// first front with its objectives), `front.png` (the first fronts of generation 0 and of the
/// last generation), the two ends of the front as FLL controllers (`front-best.fll`, the best
/// score; `front-smallest.fll`, the fewest rules or terms) and their paths
/// (`path-front-best.png`, `path-front-smallest.png`).
#[derive(Debug)]
pub struct MazePittsburghNsga2;

impl System for MazePittsburghNsga2 {
    const KIND: &'static str = "maze-pittsburgh";
    const ABOUT: &'static str = "the Pittsburgh rule sets evolved by NSGA-II for score and size \
                                 (`objectives`), [maze] and [nsga2]";
    type Config = PittsburghNsga2Config;
    type Evolver = Nsga2<MazeObjectives, RuleBreeder>;

    fn check(c: &PittsburghNsga2Config, src: &Src<'_>) -> Result<()> {
        c.maze.check(src)?;
        let n = &c.nsga2;
        src.count(
            "nsga2",
            "population",
            n.population as u64,
            2,
            limits::POPULATION as u64,
        )?;
        n.mutation.check("nsga2", Family::Rules, src)?;
        for (key, p) in [
            ("crossover_rate", n.crossover_rate),
            ("mutation_rate", n.mutation_rate),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return Err(src.field("nsga2", key, p, "a probability in [0, 1]"));
            }
        }
        let names: Vec<&str> = n.objectives.iter().map(|o| o.name()).collect();
        let shown = format!("{names:?}");
        if n.objectives.len() < 2 {
            return Err(src.field(
                "nsga2",
                "objectives",
                shown,
                "two or three of \"score\", \"rules\", \"terms\"",
            ));
        }
        // The arena's own rules (score among them, none twice).
        MazeObjectives::check(&n.objectives)
            .map_err(|e| src.field("nsga2", "objectives", &shown, &e))?;
        if let Some(r) = &n.reference {
            let shown = format!("{r:?}");
            if r.len() != n.objectives.len() {
                return Err(src.field(
                    "nsga2",
                    "reference",
                    shown,
                    &format!("{} numbers, one per objective", n.objectives.len()),
                ));
            }
            if let Some(k) =
                (0..r.len()).find(|&k| n.objectives[k] != MazeObjective::Score && r[k] <= 0.0)
            {
                return Err(src.field(
                    "nsga2",
                    "reference",
                    shown,
                    &format!(
                        "`{}` must be above 0 (no rule set could dominate the reference)",
                        names[k]
                    ),
                ));
            }
        }
        Ok(())
    }

    fn resolve(c: &mut PittsburghNsga2Config, base: &Path, src: &Src<'_>) -> Result<()> {
        c.maze.resolve(base, src)
    }

    fn files(c: &PittsburghNsga2Config) -> Vec<PathBuf> {
        c.maze.files()
    }

    fn cost(c: &PittsburghNsga2Config) -> Result<Cost> {
        Ok(rule_set_cost("nsga2", c.nsga2.population, &c.maze))
    }

    fn evolver(c: &PittsburghNsga2Config) -> Result<Self::Evolver> {
        let task = c.maze.task()?;
        let breeder = rule_breeder(&c.maze, &c.nsga2.mutation, "nsga2.mutation", &task)?;
        let arena = MazeObjectives::new(task, c.nsga2.objectives.clone()).map_err(|e| {
            Error::param("nsga2.objectives", format!("{:?}", c.nsga2.objectives), &e)
        })?;
        let params = Nsga2Params {
            population: c.nsga2.population,
            crossover_rate: c.nsga2.crossover_rate,
            mutation_rate: c.nsga2.mutation_rate,
            reference: c.nsga2.reference(&c.maze),
            split: c.nsga2.split,
            distinct: c.nsga2.distinct,
        };
        Nsga2::new(params, arena, breeder)
    }

    fn pictures(_: &PittsburghNsga2Config, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        front_files(run)
    }

    fn bench() -> Vec<BenchCase> {
        vec![BenchCase {
            name: "pittsburgh-maze-nsga2",
            parallel: true,
            long: false,
            work: Work::Experiment {
                text: MAZE_PITTSBURGH_NSGA2.into(),
                generations: None,
                files: &[(
                    "../arenas/layouts/cluttered.toml",
                    include_bytes!("../../arenas/layouts/cluttered.toml"),
                )],
                per_run: PerRun::Generations,
            },
        }]
    }
}

/// One rule set of `front.json`.
#[derive(Serialize)]
struct FrontMember<'a> {
    objectives: &'a [f64],
    rules: usize,
    terms: usize,
    rule_set: &'a animat_genomes::RuleSet,
}

/// `front.json`: the final population's first front.
#[derive(Serialize)]
struct FrontListing<'a> {
    generation: u64,
    objectives: Vec<String>,
    reference: &'a [f64],
    hypervolume: f64,
    front: Vec<FrontMember<'a>>,
}

/// Writes `front.json`, `front.png`, the front's two ends as FLL controllers and their paths.
fn front_files(run: &RunFolder<'_, MazePittsburghNsga2>) -> Result<Vec<PathBuf>> {
    use super::moo::{FrontDots, draw_fronts};
    use plotters::style::RGBColor;
    let (_, state) = run.state()?;
    let evolver = run.evolver;
    let pop = &state.evolver;
    let arena = evolver.arena();
    let names: Vec<String> = arena.objectives().iter().map(|o| o.name().into()).collect();
    let reference = &evolver.params().reference;
    let last = pop.first_front();
    let hypervolume = evolver.hypervolume(pop);
    let listing = FrontListing {
        generation: state.generation,
        objectives: names.clone(),
        reference,
        hypervolume,
        front: last
            .iter()
            .map(|&i| FrontMember {
                objectives: pop.objectives_of(i),
                rules: pop.genomes[i].rules.len(),
                terms: crate::fcs::terms(&pop.genomes[i]),
                rule_set: &pop.genomes[i],
            })
            .collect(),
    };
    let json = run.dir.join("front.json");
    let text = serde_json::to_string_pretty(&listing)
        .map_err(|e| Error::Other(format!("{}: {e}", json.display())))?;
    crate::checkpoint::write_atomic(&json, text.as_bytes())?;

    // Generation 0, made again: a run starts from the master generator of its seed.
    let (start, _) = evolver.init(&mut crate::rng::master(state.seed))?;
    let final_label = format!("generation {}", state.generation);
    let png = run.dir.join("front.png");
    draw_fronts(
        &png,
        &format!("maze rule sets: first fronts, hypervolume {hypervolume:.4}"),
        &names,
        &[
            FrontDots::first_front(&final_label, pop, RGBColor(0, 90, 200)),
            FrontDots::first_front("generation 0", &start, RGBColor(230, 120, 20)),
        ],
    )?;
    let mut out = vec![png, json];

    // The ends: the best score (fewest rules, then terms, among equals) and the smallest rule
    // set by the first size objective (best score among equals).
    let score_at = arena
        .objectives()
        .iter()
        .position(|&o| o == MazeObjective::Score)
        .unwrap_or(0);
    let size_at = (0..names.len()).find(|&k| k != score_at).unwrap_or(0);
    let size = |i: usize| pop.objectives_of(i)[size_at];
    let score = |i: usize| pop.objectives_of(i)[score_at];
    let best = last.iter().copied().max_by(|&a, &b| {
        score(a)
            .total_cmp(&score(b))
            .then(size(b).total_cmp(&size(a)))
    });
    let smallest = last.iter().copied().min_by(|&a, &b| {
        size(a)
            .total_cmp(&size(b))
            .then(score(b).total_cmp(&score(a)))
    });
    for (end, name, label) in [
        (best, "best", "best score"),
        (smallest, "smallest", "smallest"),
    ] {
        let Some(i) = end else { continue };
        let rules = &pop.genomes[i];
        let fll = run.dir.join(format!("front-{name}.fll"));
        let sys = crate::fcs::decode(rules, arena.task().template());
        crate::checkpoint::write_atomic(&fll, sys.to_fll().as_bytes())?;
        let path = run.dir.join(format!("path-front-{name}.png"));
        super::maze::path_picture(
            &path,
            arena.task(),
            rules,
            &format!(
                "generation {}, front's {label}: score {:.3}",
                state.generation,
                score(i)
            ),
            &format!("front's {label}"),
        )?;
        out.extend([fll, path]);
    }
    Ok(out)
}

/// The shipped Pittsburgh experiment evolved by NSGA-II for score and rules.
pub(crate) const MAZE_PITTSBURGH_NSGA2: &str =
    include_str!("../../experiments/maze-pittsburgh-nsga2.toml");

/// The shipped Pittsburgh classifier-system experiment (cluttered maze, population 50, 2000
/// steps).
pub(crate) const MAZE_PITTSBURGH: &str = include_str!("../../experiments/maze-pittsburgh.toml");
