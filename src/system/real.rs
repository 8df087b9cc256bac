//! Real-valued test functions (the sphere, Rosenbrock's valley, Rastrigin) minimised by the
//! generational GA (`[ga]`), CMA-ES (`[cmaes]`) or differential evolution (`[de]`): the
//! experiment file has exactly one of the three tables, which chooses the evolver.

use std::fmt;
use std::marker::PhantomData;

use animat_arenas::{Arena, Rastrigin, Rosenbrock, Sphere};
use animat_genomes::{Bounds, Objective, RealVector};
use serde::{Deserialize, Serialize};

use super::ga::{Family, GaSpec, RealBreeder};
use super::{BenchCase, Cost, PerRun, System, Work};
use crate::config::Src;
use crate::evolve::batch::Split;
use crate::evolve::cmaes::{CmaEs, CmaParams, CmaState};
use crate::evolve::de::{De, DeParams, DeState, Strategy};
use crate::evolve::{Evolver, Ga, GaState, Migrate, Migration, Report};
use crate::rng::MasterRng;
use crate::{Error, Result, limits};

/// A test function over `[low, high]^n` that the real-valued systems minimise.
pub trait Function: Arena<[f64]> + Clone + fmt::Debug + Send + Sync + 'static {
    /// The system's kind (`[problem] type`).
    const KIND: &'static str;
    /// Its name in messages.
    const NAME: &'static str;
    /// The default search box of every coordinate.
    const BOX: (f64, f64);
    /// The smallest dimension it is defined for.
    const MIN_DIMS: usize;
    /// The function in `dims` dimensions.
    fn of(dims: usize) -> Self;
}

impl Function for Sphere {
    const KIND: &'static str = "sphere";
    const NAME: &'static str = "the sphere";
    const BOX: (f64, f64) = Sphere::BOX;
    const MIN_DIMS: usize = 1;
    fn of(dims: usize) -> Self {
        Sphere::new(dims)
    }
}

impl Function for Rosenbrock {
    const KIND: &'static str = "rosenbrock";
    const NAME: &'static str = "Rosenbrock's valley";
    const BOX: (f64, f64) = Rosenbrock::BOX;
    const MIN_DIMS: usize = 2;
    fn of(dims: usize) -> Self {
        Rosenbrock::new(dims)
    }
}

impl Function for Rastrigin {
    const KIND: &'static str = "rastrigin";
    const NAME: &'static str = "Rastrigin";
    const BOX: (f64, f64) = Rastrigin::BOX;
    const MIN_DIMS: usize = 1;
    fn of(dims: usize) -> Self {
        Rastrigin::new(dims)
    }
}

/// `[problem]` of a real-valued test function.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FunctionProblem {
    /// The function (`"sphere"`, `"rosenbrock"`, `"rastrigin"`).
    #[serde(rename = "type")]
    pub kind: String,
    /// Dimension.
    pub dims: usize,
    /// The search box `[low, high]` of every coordinate (default: the function's own).
    #[serde(
        default,
        rename = "box",
        deserialize_with = "animat_arenas::fixed::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub bounds: Option<[f64; 2]>,
}

/// Where CMA-ES may search.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CmaBounds {
    /// In the problem's box (projection with a penalty; see [`crate::evolve::cmaes`]).
    #[default]
    Box,
    /// Anywhere (the box only gives the default mean and step size).
    None,
}

/// The initial mean: one value for every coordinate, or one per coordinate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Mean {
    /// The same value everywhere.
    All(f64),
    /// One value per coordinate.
    Each(Vec<f64>),
}

/// The `[cmaes]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CmaesSpec {
    /// The initial mean (default: the box's centre).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean: Option<Mean>,
    /// The initial step size (default: 0.3 of the box's width).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    /// The population size `lambda` (default `4 + floor(3 ln n)`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub population: Option<usize>,
    /// `"box"` (the default) or `"none"`.
    #[serde(default)]
    pub bounds: CmaBounds,
    /// IPOP restarts after the first run (default 0).
    #[serde(default)]
    pub restarts: u32,
    /// The population's factor at each restart (default 2).
    #[serde(default = "two")]
    pub increase: f64,
    /// `tolfun` (default 1e-12).
    #[serde(default = "tol_fun")]
    pub tol_fun: f64,
    /// `tolx` (default 1e-12 sigma).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tol_x: Option<f64>,
    /// `conditioncov` (default 1e14).
    #[serde(default = "max_condition")]
    pub max_condition: f64,
    /// Evaluations after which the run stops (default: none; the run's generations limit it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_evaluations: Option<u64>,
    /// How evaluations are split over the threads (as the GA's `split`).
    #[serde(default)]
    pub split: Split,
}

fn two() -> f64 {
    2.0
}
fn tol_fun() -> f64 {
    1e-12
}
fn max_condition() -> f64 {
    1e14
}
fn half() -> f64 {
    0.5
}
fn cr() -> f64 {
    0.9
}
fn rand1bin() -> Strategy {
    Strategy::Rand1Bin
}

/// The `[de]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeSpec {
    /// Population size (default 10 n, at least 4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub population: Option<usize>,
    /// `"rand/1/bin"` (the default) or `"current-to-best/1/bin"`.
    #[serde(default = "rand1bin")]
    pub strategy: Strategy,
    /// The differential weight `F` (default 0.5).
    #[serde(default = "half")]
    pub f: f64,
    /// The crossover probability `CR` (default 0.9).
    #[serde(default = "cr")]
    pub cr: f64,
    /// jDE self-adaptation of `F` and `CR` (default false).
    #[serde(default)]
    pub jde: bool,
    /// How evaluations are split over the threads (as the GA's `split`).
    #[serde(default)]
    pub split: Split,
}

/// The tables of a real-valued test function's experiment: `[problem]` and one evolver table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FunctionConfig {
    /// `[problem] type`, `dims`, `box`.
    pub problem: FunctionProblem,
    /// The GA.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ga: Option<GaSpec>,
    /// CMA-ES.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cmaes: Option<CmaesSpec>,
    /// Differential evolution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub de: Option<DeSpec>,
}

impl FunctionConfig {
    /// The box of every coordinate.
    fn bounds<F: Function>(&self) -> (f64, f64) {
        self.problem.bounds.map_or(F::BOX, |[lo, hi]| (lo, hi))
    }

    /// The evolver table the experiment chose (after [`System::check`]: exactly one).
    pub(crate) fn chosen(&self) -> Option<Chosen<'_>> {
        Chosen::of(self.ga.as_ref(), self.cmaes.as_ref(), self.de.as_ref())
    }

    /// CMA-ES's default mean: the box's centre.
    fn centre<F: Function>(&self) -> Vec<f64> {
        let (lo, hi) = self.bounds::<F>();
        vec![(lo + hi) / 2.0; self.problem.dims]
    }
}

/// The evolver table of an experiment whose individuals are real vectors in a box: `[ga]`,
/// `[cmaes]` or `[de]`. The test functions and `fis-tune` choose their evolver with it.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Chosen<'a> {
    /// The generational GA.
    Ga(&'a GaSpec),
    /// CMA-ES.
    Cmaes(&'a CmaesSpec),
    /// Differential evolution.
    De(&'a DeSpec),
}

impl<'a> Chosen<'a> {
    /// The first table given, if any.
    pub(crate) fn of(
        ga: Option<&'a GaSpec>,
        cmaes: Option<&'a CmaesSpec>,
        de: Option<&'a DeSpec>,
    ) -> Option<Self> {
        ga.map(Chosen::Ga)
            .or(cmaes.map(Chosen::Cmaes))
            .or(de.map(Chosen::De))
    }

    /// The table's name.
    pub(crate) fn table(self) -> &'static str {
        match self {
            Chosen::Ga(_) => "ga",
            Chosen::Cmaes(_) => "cmaes",
            Chosen::De(_) => "de",
        }
    }

    /// CMA-ES's parameters for `dims` coordinates in `(lo, hi)`; `centre` is the mean when the
    /// table gives none.
    fn cma_params(c: &CmaesSpec, dims: usize, (lo, hi): (f64, f64), centre: Vec<f64>) -> CmaParams {
        let mean = match &c.mean {
            None => centre,
            Some(Mean::All(x)) => vec![*x; dims],
            Some(Mean::Each(v)) => v.clone(),
        };
        let mut p = CmaParams::new(mean, c.sigma.unwrap_or(0.3 * (hi - lo)));
        p.population = c.population;
        p.bounds = (c.bounds == CmaBounds::Box).then_some((lo, hi));
        p.restarts = c.restarts;
        p.increase = c.increase;
        p.tol_fun = c.tol_fun;
        p.tol_x = c.tol_x;
        p.max_condition = c.max_condition;
        p.max_evaluations = c.max_evaluations;
        p.split = c.split;
        p
    }

    /// DE's parameters for `dims` coordinates in `bounds`.
    fn de_params(d: &DeSpec, dims: usize, bounds: (f64, f64)) -> DeParams {
        DeParams {
            population: d.population.unwrap_or((10 * dims).max(4)),
            dims,
            bounds,
            strategy: d.strategy,
            f: d.f,
            cr: d.cr,
            jde: d.jde,
            split: d.split,
        }
    }

    /// The largest population a generation evaluates (CMA-ES: after its last restart).
    pub(crate) fn largest_population(self, dims: usize, bounds: (f64, f64)) -> f64 {
        match self {
            Chosen::Ga(g) => g.population as f64,
            Chosen::Cmaes(c) => {
                let l0 = c
                    .population
                    .unwrap_or_else(|| CmaParams::default_population(dims));
                l0 as f64 * c.increase.powi(c.restarts as i32)
            }
            Chosen::De(d) => Self::de_params(d, dims, bounds).population as f64,
        }
    }

    /// Checks the table for `dims` coordinates in `bounds` (`centre`: CMA-ES's default mean),
    /// and the memory of its largest population.
    pub(crate) fn check(
        self,
        dims: usize,
        bounds: (f64, f64),
        centre: Vec<f64>,
        src: &Src<'_>,
    ) -> Result<()> {
        // Checked before the population's memory, so that the estimate never overflows.
        match self {
            Chosen::Ga(ga) => ga.check(Family::Reals, src)?,
            Chosen::Cmaes(cm) => Self::check_cmaes(cm, dims, bounds, centre, src)?,
            Chosen::De(d) => {
                if let Some(p) = d.population {
                    src.count("de", "population", p as u64, 4, limits::POPULATION as u64)?;
                }
                Self::de_params(d, dims, bounds)
                    .check()
                    .map_err(|e| src.param("de", e))?;
            }
        }
        let pop = self.largest_population(dims, bounds);
        if pop > limits::POPULATION as f64
            || limits::population_bytes(pop as usize, dims as u128 * 8).is_none()
        {
            return Err(src.field(
                self.table(),
                "population",
                pop,
                &format!(
                    "{pop} vectors of {dims} numbers need about {}, more than the {} allowed",
                    limits::bytes(3 * pop as u128 * dims as u128 * 8),
                    limits::bytes(limits::POPULATION_BYTES)
                ),
            ));
        }
        Ok(())
    }

    fn check_cmaes(
        cm: &CmaesSpec,
        dims: usize,
        bounds: (f64, f64),
        centre: Vec<f64>,
        src: &Src<'_>,
    ) -> Result<()> {
        if let Some(Mean::Each(v)) = &cm.mean
            && v.len() != dims
        {
            return Err(src.field(
                "cmaes",
                "mean",
                format!("{} values", v.len()),
                &format!("one value, or {dims} (problem.dims)"),
            ));
        }
        if let Some(p) = cm.population {
            src.count(
                "cmaes",
                "population",
                p as u64,
                2,
                limits::POPULATION as u64,
            )?;
        }
        if let Some(m) = cm.max_evaluations {
            src.count("cmaes", "max_evaluations", m, 1, u64::MAX / 2)?;
        }
        src.count("cmaes", "restarts", cm.restarts as u64, 0, 60)?;
        Self::cma_params(cm, dims, bounds, centre)
            .check()
            .map_err(|e| src.param("cmaes", e))
    }

    /// The work and memory of a generation of `dims` coordinates.
    pub(crate) fn cost(self, dims: usize, bounds: (f64, f64)) -> Cost {
        let (pop, dims) = (self.largest_population(dims, bounds), dims as f64);
        let table = format!("{}.population", self.table());
        let table = table.as_str();
        if let Chosen::Cmaes(_) = self {
            // Sampling and the covariance update are lambda n^2 (an eigendecomposition, n^3, is
            // done at most every n / lambda generations or so).
            return Cost::of(
                &[(table, pop), ("problem.dims", dims), ("problem.dims", dims)],
                8.0 * (3.0 * dims * dims + 2.0 * pop * dims),
            );
        }
        Cost::of(
            &[(table, pop), ("problem.dims", dims)],
            3.0 * pop * dims * 8.0,
        )
    }

    /// The evolver of the table in `arena`, over `dims` coordinates in `bounds` (`centre`:
    /// CMA-ES's default mean).
    pub(crate) fn evolver<A: Arena<[f64]>>(
        self,
        arena: A,
        dims: usize,
        bounds: (f64, f64),
        centre: Vec<f64>,
    ) -> Result<FunctionEvolver<A>> {
        Ok(match self {
            Chosen::Ga(ga) => {
                let breeder = RealBreeder::new(dims, Bounds::new(bounds.0, bounds.1)?, ga)?;
                FunctionEvolver::Ga(Ga::new(ga.params(), arena, breeder)?)
            }
            Chosen::Cmaes(cm) => FunctionEvolver::Cmaes(CmaEs::new(
                Self::cma_params(cm, dims, bounds, centre),
                arena,
            )?),
            Chosen::De(d) => FunctionEvolver::De(De::new(Self::de_params(d, dims, bounds), arena)?),
        })
    }
}

/// Refuses an experiment of `kind` unless exactly one of `tables` (name, given) is given,
/// naming the tables given and their lines.
pub(crate) fn exactly_one(kind: &str, tables: &[(&str, bool)], src: &Src<'_>) -> Result<()> {
    let chosen: Vec<&str> = tables
        .iter()
        .filter(|(_, on)| *on)
        .map(|(t, _)| *t)
        .collect();
    if chosen.len() == 1 {
        return Ok(());
    }
    let given = if chosen.is_empty() {
        "none".to_string()
    } else {
        chosen
            .iter()
            .map(|t| {
                let line = animat_arenas::files::line_of_key(src.text, t)
                    .map_or(String::new(), |l| format!(" (line {l})"));
                format!("[{t}]{line}")
            })
            .collect::<Vec<_>>()
            .join(" and ")
    };
    let names: Vec<String> = tables.iter().map(|(t, _)| format!("[{t}]")).collect();
    let (last, first) = names.split_last().expect("at least one table");
    Err(src.msg(format!(
        "a `{kind}` experiment has exactly one evolver table, {} or {last}; it has {given}",
        first.join(", ")
    )))
}

/// The system minimising the test function `F` with the GA, CMA-ES or DE.
pub struct Minimise<F>(PhantomData<F>);

impl<F> fmt::Debug for Minimise<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Minimise")
    }
}

/// The evolver a real-valued experiment chose, scoring vectors in the arena `A` (a test
/// function, a controller's error on data).
pub enum FunctionEvolver<A> {
    /// The generational GA.
    Ga(Ga<A, RealBreeder>),
    /// CMA-ES.
    Cmaes(CmaEs<A>),
    /// Differential evolution.
    De(De<A>),
}

impl<A> fmt::Debug for FunctionEvolver<A> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Ga(_) => "FunctionEvolver::Ga",
            Self::Cmaes(_) => "FunctionEvolver::Cmaes",
            Self::De(_) => "FunctionEvolver::De",
        })
    }
}

/// The state of a [`FunctionEvolver`]: its evolver's.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum FunctionState {
    /// The GA's population.
    Ga(GaState<RealVector>),
    /// CMA-ES's distribution (boxed: its matrices make it much larger than the others).
    Cmaes(Box<CmaState>),
    /// DE's population.
    De(DeState),
}

fn mismatch() -> Error {
    Error::Other("the state is of another evolver than the experiment's".into())
}

impl<A: Arena<[f64]>> Evolver for FunctionEvolver<A> {
    type State = FunctionState;
    type Best = RealVector;

    fn objective(&self) -> Objective {
        match self {
            Self::Ga(e) => e.objective(),
            Self::Cmaes(e) => e.objective(),
            Self::De(e) => e.objective(),
        }
    }

    fn init(&self, rng: &mut MasterRng) -> Result<(FunctionState, Report<RealVector>)> {
        Ok(match self {
            Self::Ga(e) => {
                let (s, r) = e.init(rng)?;
                (FunctionState::Ga(s), r)
            }
            Self::Cmaes(e) => {
                let (s, r) = e.init(rng)?;
                (FunctionState::Cmaes(Box::new(s)), r)
            }
            Self::De(e) => {
                let (s, r) = e.init(rng)?;
                (FunctionState::De(s), r)
            }
        })
    }

    fn step(
        &self,
        state: &mut FunctionState,
        generation: u64,
        rng: &mut MasterRng,
    ) -> Result<Report<RealVector>> {
        match (self, state) {
            (Self::Ga(e), FunctionState::Ga(s)) => e.step(s, generation, rng),
            (Self::Cmaes(e), FunctionState::Cmaes(s)) => e.step(s, generation, rng),
            (Self::De(e), FunctionState::De(s)) => e.step(s, generation, rng),
            _ => Err(mismatch()),
        }
    }

    fn finished(&self, state: &FunctionState) -> Option<String> {
        match (self, state) {
            (Self::Cmaes(e), FunctionState::Cmaes(s)) => e.finished(s),
            _ => None,
        }
    }
}

/// Islands of the GA or of DE exchange individuals; CMA-ES keeps a distribution, not a
/// population, so it neither sends nor takes migrants (an experiment with `[islands]` and
/// `[cmaes]` is refused when it is read or run: [`System::islands_refused`]).
impl<A: Arena<[f64]>> Migrate for FunctionEvolver<A> {
    fn population(&self) -> usize {
        match self {
            Self::Ga(e) => e.population(),
            Self::Cmaes(e) => e.params().population.unwrap_or(0),
            Self::De(e) => e.population(),
        }
    }

    fn ranking(&self, state: &FunctionState) -> Vec<usize> {
        match (self, state) {
            (Self::Ga(e), FunctionState::Ga(s)) => e.ranking(s),
            (Self::De(e), FunctionState::De(s)) => e.ranking(s),
            _ => Vec::new(),
        }
    }

    fn emigrants(
        &self,
        state: &FunctionState,
        ranking: &[usize],
        m: usize,
    ) -> Vec<(f64, RealVector)> {
        match (self, state) {
            (Self::Ga(e), FunctionState::Ga(s)) => e.emigrants(s, ranking, m),
            (Self::De(e), FunctionState::De(s)) => e.emigrants(s, ranking, m),
            _ => Vec::new(),
        }
    }

    fn immigrate(
        &self,
        state: &mut FunctionState,
        ranking: &[usize],
        migrants: &[(f64, RealVector)],
    ) {
        match (self, state) {
            (Self::Ga(e), FunctionState::Ga(s)) => e.immigrate(s, ranking, migrants),
            (Self::De(e), FunctionState::De(s)) => e.immigrate(s, ranking, migrants),
            _ => {}
        }
    }
}

impl<F: Function> System for Minimise<F> {
    const KIND: &'static str = F::KIND;
    const ABOUT: &'static str =
        "a real-valued test function (`dims`, `box`) minimised by [ga], [cmaes] or [de]";
    type Config = FunctionConfig;
    type Evolver = FunctionEvolver<F>;

    fn check(c: &FunctionConfig, src: &Src<'_>) -> Result<()> {
        let dims = c.problem.dims;
        if !(F::MIN_DIMS..=limits::DIMS).contains(&dims) {
            return Err(src.field(
                "problem",
                "dims",
                dims,
                &format!("from {} to {}", F::MIN_DIMS, limits::DIMS),
            ));
        }
        if let Some([lo, hi]) = c.problem.bounds
            && lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less)
        {
            return Err(src.field(
                "problem",
                "box",
                format!("[{lo}, {hi}]"),
                "[low, high] with low below high",
            ));
        }
        exactly_one(
            F::KIND,
            &[
                ("ga", c.ga.is_some()),
                ("cmaes", c.cmaes.is_some()),
                ("de", c.de.is_some()),
            ],
            src,
        )?;
        match c.chosen() {
            Some(t) => t.check(dims, c.bounds::<F>(), c.centre::<F>(), src),
            None => Ok(()),
        }
    }

    fn migration() -> Option<Migration<Self::Evolver>> {
        Some(Migration::of())
    }

    fn islands_refused(c: &FunctionConfig) -> Option<String> {
        c.cmaes.is_some().then(|| {
            "CMA-ES keeps a distribution, not a population, and cannot run as islands ([ga] \
             and [de] can)"
                .to_string()
        })
    }

    fn cost(c: &FunctionConfig) -> Result<Cost> {
        let t = c.chosen().ok_or_else(|| no_table(F::KIND))?;
        Ok(t.cost(c.problem.dims, c.bounds::<F>()))
    }

    fn evolver(c: &FunctionConfig) -> Result<Self::Evolver> {
        let t = c.chosen().ok_or_else(|| no_table(F::KIND))?;
        t.evolver(
            F::of(c.problem.dims),
            c.problem.dims,
            c.bounds::<F>(),
            c.centre::<F>(),
        )
    }

    fn bench() -> Vec<BenchCase> {
        let case = |name, text: &str| BenchCase {
            name,
            parallel: true,
            long: false,
            work: Work::Experiment {
                text: text.into(),
                generations: None,
                files: &[],
                per_run: PerRun::Generations,
            },
        };
        match F::KIND {
            "rastrigin" => vec![case("rastrigin-200", RASTRIGIN_200)],
            "sphere" => vec![case("cmaes-sphere-10", CMAES_SPHERE_10)],
            _ => Vec::new(),
        }
    }
}

fn no_table(kind: &str) -> Error {
    Error::Other(format!(
        "a `{kind}` experiment needs an evolver table: [ga], [cmaes] or [de]"
    ))
}

/// The sphere minimised by CMA-ES.
pub type SphereSystem = Minimise<Sphere>;
/// Rosenbrock's valley minimised by the GA, CMA-ES or DE.
pub type RosenbrockSystem = Minimise<Rosenbrock>;
/// Rastrigin minimised by the GA, CMA-ES or DE.
pub type RastriginSystem = Minimise<Rastrigin>;

/// The shipped Rastrigin N = 200 experiment (the GA baselines' workload).
pub const RASTRIGIN_200: &str = include_str!("../../experiments/rastrigin.toml");
/// The shipped 10-D sphere by CMA-ES (pycma's set-up: mean 3, sigma 2, to 1e-8).
pub const CMAES_SPHERE_10: &str = include_str!("../../experiments/sphere-cmaes.toml");
