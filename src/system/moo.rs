//! NSGA-II on multi-objective test problems: `zdt1`, `zdt2`, `zdt3` (two objectives) and `dtlz2`
//! (two to four), with the `[nsga2]` table.
//!
//! The score the log, `inspect`, `seeds` and `compare` follow is the hypervolume of the first
//! front against the reference point (`[nsga2] reference`), maximised. A run folder's
//! `front.json` lists every non-dominated individual of the final population with its
//! objectives, and `front.png` draws the first and final fronts over the true one.

use std::marker::PhantomData;
use std::path::PathBuf;

use animat_arenas::{Dtlz2, KnownFront, Objectives, UNIT_BOX, Zdt, ZdtKind};
use animat_genomes::Bounds;
use serde::{Deserialize, Serialize};

use super::{BenchCase, Cost, PerRun, RunFolder, System, Work};
use crate::config::Src;
use crate::evolve::batch::Split;
use crate::evolve::{Evolver, Nsga2, Nsga2Params, SbxPolynomial};
use crate::{Result, limits};

/// `[nsga2] crossover`: Deb's bounded SBX.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SbxSpec {
    /// Distribution index (default 15, pymoo's).
    #[serde(default = "fifteen")]
    pub eta: f64,
    /// Probability that a gene of a crossed pair is crossed (default 0.5).
    #[serde(default = "half")]
    pub gene_rate: f64,
}

impl Default for SbxSpec {
    fn default() -> Self {
        Self {
            eta: fifteen(),
            gene_rate: half(),
        }
    }
}

/// `[nsga2] mutation`: Deb's bounded polynomial mutation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolynomialSpec {
    /// Distribution index (default 20).
    #[serde(default = "twenty")]
    pub eta: f64,
    /// Probability that a gene of a mutated child moves (default `1 / variables`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate: Option<f64>,
}

impl Default for PolynomialSpec {
    fn default() -> Self {
        Self {
            eta: twenty(),
            rate: None,
        }
    }
}

fn fifteen() -> f64 {
    15.0
}
fn twenty() -> f64 {
    20.0
}
fn half() -> f64 {
    0.5
}
fn thirty() -> usize {
    30
}
fn three() -> usize {
    3
}

/// The `[nsga2]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Nsga2Spec {
    /// Population size (parents, and offspring per generation).
    pub population: usize,
    /// Probability that a pair of parents is crossed (default 0.9).
    #[serde(default = "crate::evolve::ga::cx_rate")]
    pub crossover_rate: f64,
    /// Probability that a child is mutated (default 1).
    #[serde(default = "crate::evolve::ga::one_f")]
    pub mutation_rate: f64,
    /// The crossover's settings.
    #[serde(default)]
    pub crossover: SbxSpec,
    /// The mutation's settings.
    #[serde(default)]
    pub mutation: PolynomialSpec,
    /// The hypervolume's reference point, one number per objective (default 1.1 in every
    /// objective).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Vec<f64>>,
    /// How evaluations are split over the worker threads: `"auto"` (the default) or
    /// `"always"` (every pool thread gets work, for tests of the parallel path). Never changes a
    /// result.
    #[serde(default)]
    pub split: Split,
    /// Copies last ([`Nsga2Params::distinct`]; default false, Deb's algorithm: real-valued
    /// objectives rarely tie).
    #[serde(default)]
    pub distinct: bool,
}

/// What the `[nsga2]` table needs to know of its problem.
pub(crate) struct Shape<'a> {
    pub(crate) variables: usize,
    pub(crate) objectives: usize,
    /// The least value of each objective on the true front: a reference point must lie beyond it.
    pub(crate) ideal: &'a [f64],
}

impl Nsga2Spec {
    /// The reference point: the table's, or 1.1 in each of `objectives`.
    fn reference(&self, objectives: usize) -> Vec<f64> {
        self.reference
            .clone()
            .unwrap_or_else(|| vec![1.1; objectives])
    }

    /// Checks the table for a problem of `shape`.
    pub(crate) fn check(&self, shape: &Shape<'_>, src: &Src<'_>) -> Result<()> {
        let pop = self.population;
        src.count(
            "nsga2",
            "population",
            pop as u64,
            2,
            limits::POPULATION as u64,
        )?;
        let probability = "a probability in [0, 1]";
        for (key, p) in [
            ("crossover_rate", self.crossover_rate),
            ("mutation_rate", self.mutation_rate),
            ("crossover.gene_rate", self.crossover.gene_rate),
        ]
        .into_iter()
        .chain(self.mutation.rate.map(|r| ("mutation.rate", r)))
        {
            if !(0.0..=1.0).contains(&p) {
                return Err(src.field("nsga2", key, p, probability));
            }
        }
        for (key, eta) in [
            ("crossover.eta", self.crossover.eta),
            ("mutation.eta", self.mutation.eta),
        ] {
            if !(eta.is_finite() && eta > 0.0) {
                return Err(src.field("nsga2", key, eta, "a finite number > 0"));
            }
        }
        if let Some(r) = &self.reference {
            let shown = format!("{r:?}");
            if r.len() != shape.objectives {
                return Err(src.field(
                    "nsga2",
                    "reference",
                    shown,
                    &format!("{} numbers, one per objective", shape.objectives),
                ));
            }
            if let Some(k) = (0..r.len()).find(|&k| r[k] <= shape.ideal[k]) {
                return Err(src.field(
                    "nsga2",
                    "reference",
                    shown,
                    &format!(
                        "objective {} must be above {} (the true front's least value there): no \
                         point could dominate the reference, and the hypervolume would be 0",
                        k + 1,
                        shape.ideal[k]
                    ),
                ));
            }
        }
        if limits::population_bytes(pop, shape.variables as u128 * 8).is_none() {
            return Err(src.field(
                "nsga2",
                "population",
                pop,
                &format!(
                    "{pop} vectors of {} numbers need about {}, more than the {} allowed",
                    shape.variables,
                    limits::bytes(3 * pop as u128 * shape.variables as u128 * 8),
                    limits::bytes(limits::POPULATION_BYTES)
                ),
            ));
        }
        Ok(())
    }

    /// The work of a generation: evaluating and breeding `population` vectors of `variables`
    /// numbers, and sorting the `2 population` parents and offspring, `4 population^2`
    /// comparisons of `objectives` numbers; its memory: the genomes and the sort's bit matrix.
    pub(crate) fn cost(&self, variables: usize, objectives: usize) -> Cost {
        let (n, v, m) = (self.population as f64, variables as f64, objectives as f64);
        Cost::of(
            &[
                ("nsga2.population", n),
                ("objectives", m),
                ("(problem.variables + 4 nsga2.population)", v + 4.0 * n),
            ],
            3.0 * n * v * 8.0 + 4.0 * n * n / 8.0 + 6.0 * n * m * 8.0,
        )
    }

    /// The evolver in `arena` of `variables` variables in `[0, 1]`.
    pub(crate) fn evolver<A: Objectives<[f64]>>(
        &self,
        arena: A,
        variables: usize,
    ) -> Result<Nsga2<A, SbxPolynomial>> {
        let reference = self.reference(arena.count());
        self.evolver_in(arena, variables, UNIT_BOX, reference)
    }

    /// The evolver in `arena` of `variables` variables in `(lo, hi)`, the hypervolume taken
    /// against `reference`.
    pub(crate) fn evolver_in<A: Objectives<[f64]>>(
        &self,
        arena: A,
        variables: usize,
        (lo, hi): (f64, f64),
        reference: Vec<f64>,
    ) -> Result<Nsga2<A, SbxPolynomial>> {
        let breeder = SbxPolynomial::new(
            variables,
            Bounds::new(lo, hi)?,
            self.crossover.eta,
            self.crossover.gene_rate,
            self.mutation.eta,
            self.mutation.rate,
        )?;
        let params = Nsga2Params {
            population: self.population,
            crossover_rate: self.crossover_rate,
            mutation_rate: self.mutation_rate,
            reference,
            split: self.split,
            distinct: self.distinct,
        };
        Nsga2::new(params, arena, breeder)
    }
}

/// `[problem]` of a ZDT problem.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZdtProblem {
    /// `"zdt1"`, `"zdt2"` or `"zdt3"`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Number of variables (default 30).
    #[serde(default = "thirty")]
    pub variables: usize,
}

/// The tables of a ZDT experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ZdtConfig {
    /// `[problem] type`, `variables`.
    pub problem: ZdtProblem,
    /// NSGA-II.
    pub nsga2: Nsga2Spec,
}

/// Which ZDT problem a [`ZdtNsga2`] system runs.
pub trait ZdtVariant: 'static {
    /// The problem.
    const ZDT: ZdtKind;
    /// Its `[problem] type`.
    const KIND: &'static str;
    /// One line on it.
    const ABOUT: &'static str;
    /// The least `f2` on its true front.
    const LEAST_F2: f64;
}

/// ZDT1's marker.
#[derive(Debug)]
pub struct One;
/// ZDT2's marker.
#[derive(Debug)]
pub struct Two;
/// ZDT3's marker.
#[derive(Debug)]
pub struct Three;

impl ZdtVariant for One {
    const ZDT: ZdtKind = ZdtKind::Zdt1;
    const KIND: &'static str = "zdt1";
    const ABOUT: &'static str = "NSGA-II on ZDT1 (convex front; `variables`), [nsga2]";
    const LEAST_F2: f64 = 0.0;
}
impl ZdtVariant for Two {
    const ZDT: ZdtKind = ZdtKind::Zdt2;
    const KIND: &'static str = "zdt2";
    const ABOUT: &'static str = "NSGA-II on ZDT2 (concave front; `variables`), [nsga2]";
    const LEAST_F2: f64 = 0.0;
}
impl ZdtVariant for Three {
    const ZDT: ZdtKind = ZdtKind::Zdt3;
    const KIND: &'static str = "zdt3";
    const ABOUT: &'static str = "NSGA-II on ZDT3 (five pieces of front; `variables`), [nsga2]";
    // The lowest point of the last piece, f1 = 0.8518: 1 - sqrt(f1) - f1 sin(10 pi f1).
    const LEAST_F2: f64 = -0.773_369_012_5;
}

/// NSGA-II on ZDT1, ZDT2 or ZDT3 (by `V`).
#[derive(Debug)]
pub struct ZdtNsga2<V>(PhantomData<fn() -> V>);

/// NSGA-II on ZDT1 (`type = "zdt1"`).
pub type Zdt1Nsga2 = ZdtNsga2<One>;
/// NSGA-II on ZDT2 (`type = "zdt2"`).
pub type Zdt2Nsga2 = ZdtNsga2<Two>;
/// NSGA-II on ZDT3 (`type = "zdt3"`).
pub type Zdt3Nsga2 = ZdtNsga2<Three>;

impl<V: ZdtVariant> System for ZdtNsga2<V> {
    const KIND: &'static str = V::KIND;
    const ABOUT: &'static str = V::ABOUT;
    type Config = ZdtConfig;
    type Evolver = Nsga2<Zdt, SbxPolynomial>;

    fn check(c: &ZdtConfig, src: &Src<'_>) -> Result<()> {
        let v = c.problem.variables;
        src.count("problem", "variables", v as u64, 2, limits::DIMS as u64)?;
        let shape = Shape {
            variables: v,
            objectives: 2,
            ideal: &[0.0, V::LEAST_F2],
        };
        c.nsga2.check(&shape, src)
    }

    fn cost(c: &ZdtConfig) -> Result<Cost> {
        Ok(c.nsga2.cost(c.problem.variables, 2))
    }

    fn evolver(c: &ZdtConfig) -> Result<Self::Evolver> {
        let v = c.problem.variables;
        c.nsga2.evolver(Zdt::new(V::ZDT, v)?, v)
    }

    fn pictures(_: &ZdtConfig, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        fronts(run)
    }

    fn bench() -> Vec<BenchCase> {
        if V::ZDT != ZdtKind::Zdt1 {
            return Vec::new();
        }
        vec![BenchCase {
            name: "nsga2-zdt1",
            parallel: true,
            long: false,
            work: Work::Experiment {
                text: ZDT1.into(),
                generations: None,
                files: &[],
                per_run: PerRun::Generations,
            },
        }]
    }
}

/// `[problem]` of DTLZ2.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dtlz2Problem {
    /// `"dtlz2"`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Number of objectives (default 3).
    #[serde(default = "three")]
    pub objectives: usize,
    /// Number of variables (default `objectives + 9`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variables: Option<usize>,
}

impl Dtlz2Problem {
    /// The number of variables: the table's, or `objectives + 9`.
    pub fn variables(&self) -> usize {
        self.variables.unwrap_or(self.objectives + 9)
    }
}

/// The tables of a DTLZ2 experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dtlz2Config {
    /// `[problem] type = "dtlz2"`, `objectives`, `variables`.
    pub problem: Dtlz2Problem,
    /// NSGA-II.
    pub nsga2: Nsga2Spec,
}

/// Most objectives of `dtlz2`: the exact hypervolume of each generation's front slices the
/// objectives, `O(n^(M-1) log n)`.
pub const DTLZ2_OBJECTIVES: usize = 4;

/// NSGA-II on DTLZ2 (`type = "dtlz2"`).
#[derive(Debug)]
pub struct Dtlz2Nsga2;

impl System for Dtlz2Nsga2 {
    const KIND: &'static str = "dtlz2";
    const ABOUT: &'static str =
        "NSGA-II on DTLZ2 (a sphere's octant; `objectives`, `variables`), [nsga2]";
    type Config = Dtlz2Config;
    type Evolver = Nsga2<Dtlz2, SbxPolynomial>;

    fn check(c: &Dtlz2Config, src: &Src<'_>) -> Result<()> {
        let m = c.problem.objectives;
        src.count(
            "problem",
            "objectives",
            m as u64,
            2,
            DTLZ2_OBJECTIVES as u64,
        )?;
        if let Some(v) = c.problem.variables {
            src.count(
                "problem",
                "variables",
                v as u64,
                m as u64,
                limits::DIMS as u64,
            )?;
        }
        let shape = Shape {
            variables: c.problem.variables(),
            objectives: m,
            ideal: &[0.0; DTLZ2_OBJECTIVES],
        };
        c.nsga2.check(&shape, src)
    }

    fn cost(c: &Dtlz2Config) -> Result<Cost> {
        Ok(c.nsga2.cost(c.problem.variables(), c.problem.objectives))
    }

    fn evolver(c: &Dtlz2Config) -> Result<Self::Evolver> {
        let v = c.problem.variables();
        c.nsga2.evolver(Dtlz2::new(v, c.problem.objectives)?, v)
    }

    fn pictures(_: &Dtlz2Config, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        fronts(run)
    }
}

/// One individual of `front.json`.
#[derive(Serialize)]
struct Listed<'a> {
    variables: &'a [f64],
    objectives: &'a [f64],
}

/// `front.json`: the final population's first front.
#[derive(Serialize)]
struct FrontFile<'a> {
    generation: u64,
    objectives: Vec<String>,
    reference: &'a [f64],
    hypervolume: f64,
    true_hypervolume: Option<f64>,
    front: Vec<Listed<'a>>,
}

/// Writes `front.json` (the final first front) and draws `front.png`: the first front of
/// generation 0 (made again from the run's seed), the final one and samples of the true front;
/// for more than two objectives, every pair of objectives in its own panel.
fn fronts<S, A>(run: &RunFolder<'_, S>) -> Result<Vec<PathBuf>>
where
    S: System<Evolver = Nsga2<A, SbxPolynomial>>,
    A: Objectives<[f64]> + KnownFront,
{
    use plotters::style::RGBColor;
    let (_, state) = run.state()?;
    let evolver = run.evolver;
    let pop = &state.evolver;
    let m = evolver.minimize().len();
    let names: Vec<String> = (0..m).map(|k| evolver.arena().name(k)).collect();
    let reference = &evolver.params().reference;
    let last = pop.first_front();
    let json = run.dir.join("front.json");
    let listing = FrontFile {
        generation: state.generation,
        objectives: names.clone(),
        reference,
        hypervolume: evolver.hypervolume(pop),
        true_hypervolume: evolver.arena().true_hypervolume(reference),
        front: last
            .iter()
            .map(|&i| Listed {
                variables: &pop.genomes[i].values,
                objectives: pop.objectives_of(i),
            })
            .collect(),
    };
    let text = serde_json::to_string_pretty(&listing)
        .map_err(|e| crate::Error::Other(format!("{}: {e}", json.display())))?;
    crate::checkpoint::write_atomic(&json, text.as_bytes())?;

    // Generation 0, made again: a run starts from the master generator of its seed.
    let (start, _) = evolver.init(&mut crate::rng::master(state.seed))?;
    let truth = evolver.arena().true_front(if m == 2 { 400 } else { 600 });
    let final_label = format!("generation {}", state.generation);
    let png = run.dir.join("front.png");
    draw_fronts(
        &png,
        &format!(
            "{}: first fronts, hypervolume {:.5}",
            evolver.arena().label(),
            listing.hypervolume
        ),
        &names,
        &[
            // The true front thin and on top, so that it shows through the final one.
            FrontDots {
                label: "true front",
                points: truth,
                color: RGBColor(60, 60, 60),
                size: 2,
            },
            FrontDots::first_front(&final_label, pop, RGBColor(0, 90, 200)),
            FrontDots::first_front("generation 0", &start, RGBColor(230, 120, 20)),
        ],
    )?;
    Ok(vec![png, json])
}

/// Points of one set in a picture of fronts: each a vector of the objectives.
pub(crate) struct FrontDots<'a> {
    /// The legend's label.
    pub label: &'a str,
    /// The points.
    pub points: Vec<Vec<f64>>,
    /// Their colour.
    pub color: plotters::style::RGBColor,
    /// Their dots' size.
    pub size: u32,
}

impl<'a> FrontDots<'a> {
    /// The first front of `state`, in dots of size 5.
    pub fn first_front<G>(
        label: &'a str,
        state: &crate::evolve::Nsga2State<G>,
        color: plotters::style::RGBColor,
    ) -> Self {
        Self {
            label,
            points: state
                .first_front()
                .into_iter()
                .map(|i| state.objectives_of(i).to_vec())
                .collect(),
            color,
            size: 5,
        }
    }
}

/// Draws the point `sets` (the first on top) against the objectives `names` into `png`, titled
/// `title`: for more than two objectives, every pair of objectives in its own panel.
pub(crate) fn draw_fronts(
    png: &std::path::Path,
    title: &str,
    names: &[String],
    sets: &[FrontDots<'_>],
) -> Result<()> {
    use crate::plot::{DotPanel, Dots, scatter};
    let m = names.len();
    let pairs: Vec<(usize, usize)> = (0..m)
        .flat_map(|a| (a + 1..m).map(move |b| (a, b)))
        .collect();
    let panels: Vec<DotPanel<'_>> = pairs
        .iter()
        .map(|&(a, b)| DotPanel {
            title: format!("{} against {}", names[b], names[a]),
            x_label: &names[a],
            y_label: &names[b],
            dots: sets
                .iter()
                .map(|set| Dots {
                    label: set.label,
                    points: set.points.iter().map(|p| (p[a], p[b])).collect(),
                    color: set.color,
                    size: set.size,
                })
                .collect(),
        })
        .collect();
    scatter(png, title, 3, &panels)
}

/// The shipped ZDT1 experiment (population 100, 200 generations, reference (1.1, 1.1)).
pub const ZDT1: &str = include_str!("../../experiments/zdt1.toml");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_files_build_with_their_defaults() {
        let c = super::super::shipped::<Zdt1Nsga2>("experiments/zdt1.toml");
        let e = Zdt1Nsga2::evolver(&c).unwrap();
        assert_eq!(e.params().reference, vec![1.1, 1.1]);
        assert_eq!(e.params().population, 100);
        let c = super::super::shipped::<Dtlz2Nsga2>("experiments/dtlz2.toml");
        assert_eq!(c.problem.variables(), 12);
        let e = Dtlz2Nsga2::evolver(&c).unwrap();
        assert_eq!(e.params().reference, vec![1.1; 3]);
        let cost =
            Zdt1Nsga2::cost(&super::super::shipped::<Zdt1Nsga2>("experiments/zdt1.toml")).unwrap();
        assert_eq!(cost.work, 100.0 * 2.0 * 430.0);
        assert!(
            cost.made_of.contains("nsga2.population 100"),
            "{}",
            cost.made_of
        );
    }
}
