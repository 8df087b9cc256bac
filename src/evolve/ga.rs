//! A generational genetic algorithm with elitism.

use animat_arenas::Arena;
use animat_genomes::{
    Crossover, Genome, Mutation, Objective, Population, Proportional, Rank, Roulette, Selection,
    Tournament,
};
use std::sync::Mutex;

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use super::batch::{Batch, Split};
use super::{Evolver, Report};
use crate::rng::{self, MasterRng, WorkerRng};
use crate::{Error, Result};

/// How a genome is made, recombined and mutated.
///
/// Implement it for your own genome, or bundle existing operator values with [`Operators`].
pub trait Breeder: Sync {
    /// The genome bred.
    type Genome: Genome;
    /// A random genome for the initial population.
    fn random<R: Rng + ?Sized>(&self, rng: &mut R) -> Self::Genome;
    /// Recombines two parents in place.
    fn crossover<R: Rng + ?Sized>(&self, a: &mut Self::Genome, b: &mut Self::Genome, rng: &mut R);
    /// Mutates a child in place.
    fn mutate<R: Rng + ?Sized>(&self, g: &mut Self::Genome, rng: &mut R);
    /// Numbers of a population's genomes worth logging each generation (allele frequencies,
    /// say), by name; they go into the report's `extra`. None by default.
    fn census(&self, genomes: &[Self::Genome]) -> Vec<(String, f64)> {
        let _ = genomes;
        Vec::new()
    }
}

/// How what an individual learns during its evaluation enters evolution (`[ga] lifetime`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LifetimeMode {
    /// Baldwinian: the individual is scored by what it achieved after learning, but passes on
    /// the genome it was born with.
    Baldwin,
    /// Lamarckian: the individual is scored after learning and the genome its learner ended with
    /// replaces the one it was born with, in the population and in its offspring.
    Lamarck,
}

/// Learning inside evolution: `[ga] lifetime = { mode = "baldwin" | "lamarck" }`.
///
/// Every new individual (the initial population and every offspring) lives one life through
/// the GA's [`Learns`] learner, with the generator its plain evaluation would have had, so the
/// run stays reproducible at any thread count and through resume. Elites do not learn again:
/// an elite is the same individual carried into the next generation with the score of its one
/// life, exactly as the plain GA keeps an elite's score without evaluating it again. Living
/// again would give the best individuals a second (third, ...) lifetime budget the others do not
/// get, make an elite's score the best of several noisy lives (a selection bias towards luck)
/// and, in Lamarckian mode, let it compound learning generation after generation without
/// reproducing. A Lamarckian elite carries the genome it learned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lifetime {
    /// Baldwinian or Lamarckian.
    pub mode: LifetimeMode,
}

/// What one life gave: the score after learning and, if the learner revised the genome, the
/// genome it ended with.
#[derive(Clone, Debug, PartialEq)]
pub struct Life<G> {
    /// The score the individual earned in its life (after, or while, learning).
    pub score: f64,
    /// The genome the learner ended with; `None` when it learned nothing to write back.
    pub learned: Option<G>,
}

/// An evaluation in which the individual learns: the lifetime learner of a GA with
/// [`Lifetime`].
///
/// `live` must be a pure function of the genome and the generator (draw only from `rng`), so
/// that a run is reproducible for any thread count.
pub trait Learns<G>: Sync {
    /// Lives one life of `genome`: learns, draws only from `rng`, and says what it scored and
    /// what it ended with.
    fn live<R: Rng + ?Sized>(&self, genome: &G, rng: &mut R) -> Result<Life<G>>;
}

/// The learner of a GA whose individuals do not learn (the GA without `lifetime`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Innate;

impl<G> Learns<G> for Innate {
    fn live<R: Rng + ?Sized>(&self, _: &G, _: &mut R) -> Result<Life<G>> {
        Err(Error::param(
            "lifetime",
            "set",
            "no lifetime: this GA's individuals cannot learn",
        ))
    }
}

/// A [`Breeder`] made of an initialiser and two operator values.
#[derive(Clone, Debug)]
pub struct Operators<I, X, M> {
    /// Makes a random genome: `Fn(&mut WorkerRng) -> G`.
    pub init: I,
    /// The crossover operator.
    pub crossover: X,
    /// The mutation operator.
    pub mutation: M,
}

impl<G, I, X, M> Breeder for Operators<I, X, M>
where
    G: Genome,
    I: Fn(&mut MasterRng) -> G + Sync,
    X: Crossover<G> + Sync,
    M: Mutation<G> + Sync,
{
    type Genome = G;
    fn random<R: Rng + ?Sized>(&self, rng: &mut R) -> G {
        // The initialiser takes a concrete generator; seed one from the caller's.
        let mut r = rng::master(rng.next_u64());
        (self.init)(&mut r)
    }
    fn crossover<R: Rng + ?Sized>(&self, a: &mut G, b: &mut G, rng: &mut R) {
        self.crossover.crossover(a, b, rng);
    }
    fn mutate<R: Rng + ?Sized>(&self, g: &mut G, rng: &mut R) {
        self.mutation.mutate(g, rng);
    }
}

/// Parent selection, as a serde value for experiment files (`{ type = "tournament", size = 3 }`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", try_from = "SelectRaw")]
pub enum Select {
    /// Tournament of `size` aspirants.
    Tournament {
        /// Aspirants per tournament.
        size: usize,
    },
    /// Linear ranking.
    Rank {
        /// Selection pressure in `[1, 2]`.
        pressure: f64,
    },
    /// Fitness-proportional, windowed (the worst has weight 0).
    Roulette,
    /// Fitness-proportional on the raw scores (Holland's, Hinton and Nowlan's): maximised,
    /// non-negative scores.
    Proportional,
}

/// The fields of any [`Select`], read as a plain table so that a wrong type is reported at its
/// field (a tagged enum would be buffered by serde and lose the field's position).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SelectRaw {
    #[serde(rename = "type")]
    kind: String,
    size: Option<usize>,
    pressure: Option<f64>,
}

impl TryFrom<SelectRaw> for Select {
    type Error = String;
    fn try_from(r: SelectRaw) -> std::result::Result<Self, String> {
        let only = |ok: bool, field: &str| {
            if ok {
                Ok(())
            } else {
                Err(format!("selection `{}` takes no field `{field}`", r.kind))
            }
        };
        match r.kind.as_str() {
            "tournament" => {
                only(r.pressure.is_none(), "pressure")?;
                Ok(Select::Tournament {
                    size: r.size.ok_or("selection `tournament` needs `size`")?,
                })
            }
            "rank" => {
                only(r.size.is_none(), "size")?;
                Ok(Select::Rank {
                    pressure: r.pressure.ok_or("selection `rank` needs `pressure`")?,
                })
            }
            "roulette" => {
                only(r.size.is_none(), "size")?;
                only(r.pressure.is_none(), "pressure")?;
                Ok(Select::Roulette)
            }
            "proportional" => {
                only(r.size.is_none(), "size")?;
                only(r.pressure.is_none(), "pressure")?;
                Ok(Select::Proportional)
            }
            k => Err(format!(
                "unknown selection type `{k}` (tournament, rank, roulette, proportional)"
            )),
        }
    }
}

impl Select {
    fn run<R: Rng + ?Sized>(
        &self,
        scores: &[f64],
        objective: Objective,
        n: usize,
        rng: &mut R,
        out: &mut Vec<usize>,
    ) {
        match *self {
            Select::Tournament { size } => {
                Tournament { size }.select(scores, objective, n, rng, out)
            }
            Select::Rank { pressure } => Rank { pressure }.select(scores, objective, n, rng, out),
            Select::Roulette => Roulette.select(scores, objective, n, rng, out),
            Select::Proportional => Proportional.select(scores, objective, n, rng, out),
        }
    }

    fn check(&self) -> Result<()> {
        match *self {
            Select::Tournament { size } => Tournament::new(size).map(|_| ())?,
            Select::Rank { pressure } => Rank::new(pressure).map(|_| ())?,
            Select::Roulette | Select::Proportional => {}
        }
        Ok(())
    }
}

/// Parameters of the generational GA.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaParams {
    /// Population size N.
    pub population: usize,
    /// Individuals copied unchanged into the next generation (the best ones).
    #[serde(default = "one")]
    pub elitism: usize,
    /// Probability that a pair of parents is recombined.
    #[serde(default = "cx_rate")]
    pub crossover_rate: f64,
    /// Probability that an offspring is mutated (its operator then decides which genes).
    #[serde(default = "one_f")]
    pub mutation_rate: f64,
    /// Parent selection.
    #[serde(default = "tournament3")]
    pub selection: Select,
    /// How the evaluations are split over threads: `"auto"` (the default; cheap generations
    /// stay on one thread) or `"always"` (every generation through rayon on every thread, for
    /// tests of thread-count independence). Never changes the results.
    #[serde(default)]
    pub split: Split,
    /// Learning inside evolution (see [`Lifetime`]); `None` (the default): individuals do not
    /// learn and the GA runs its plain evaluation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lifetime: Option<Lifetime>,
}

// Serde defaults, shared with the experiment file's `[ga]` table.
pub(crate) fn one() -> usize {
    1
}
pub(crate) fn one_f() -> f64 {
    1.0
}
pub(crate) fn cx_rate() -> f64 {
    0.9
}
pub(crate) fn tournament3() -> Select {
    Select::Tournament { size: 3 }
}

impl Default for GaParams {
    /// The baselines' workload: N = 100, one elite, tournaments of 3, crossover 0.9, every child mutated.
    fn default() -> Self {
        Self {
            population: 100,
            elitism: 1,
            crossover_rate: 0.9,
            mutation_rate: 1.0,
            selection: tournament3(),
            split: Split::Auto,
            lifetime: None,
        }
    }
}

impl GaParams {
    /// Checks every field, naming the first bad one.
    pub fn check(&self) -> Result<()> {
        let bad = |field: &str, value: String, expected: &str| Error::param(field, value, expected);
        if self.population < 2 {
            return Err(bad("population", self.population.to_string(), "at least 2"));
        }
        if self.population > crate::limits::POPULATION {
            return Err(bad(
                "population",
                self.population.to_string(),
                &format!("at most {}", crate::limits::POPULATION),
            ));
        }
        if let Select::Tournament { size } = self.selection
            && size > self.population
        {
            return Err(bad(
                "selection",
                format!("{:?}", self.selection),
                "a tournament no larger than the population",
            ));
        }
        if self.elitism >= self.population {
            return Err(bad(
                "elitism",
                self.elitism.to_string(),
                "smaller than the population",
            ));
        }
        for (f, p) in [
            ("crossover_rate", self.crossover_rate),
            ("mutation_rate", self.mutation_rate),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return Err(bad(f, p.to_string(), "a probability in [0, 1]"));
            }
        }
        self.selection.check().map_err(|e| match e {
            Error::Genome(g) => bad("selection", format!("{:?}", self.selection), &g.to_string()),
            e => e,
        })
    }
}

/// The population a [`Ga`] carries from generation to generation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GaState<G> {
    /// The current, fully evaluated population.
    pub population: Population<G>,
}

/// A generational GA with elitism, evaluating offspring in parallel.
///
/// Each generation: keep the `elitism` best; choose `N - elitism` parents by [`Select`] from the
/// master generator; draw one seed per pair of parents; then, in parallel over pairs, each pair
/// with its own generator is crossed with probability `crossover_rate`, each child is mutated with
/// probability `mutation_rate` and evaluated. With the defaults and N - 1 offspring this is the
/// baselines' workload (docs/benchmarks.md); the result does not depend on the
/// thread count.
/// The parallel loops are [`Batch`]es split as `params.split` says.
///
/// With [`GaParams::lifetime`] set, new individuals are not scored by the arena but live one
/// life through the learner `L` ([`Learns`]; see [`Lifetime`] for the modes and for why elites
/// do not learn again). Without it the learner is [`Innate`] and never called.
pub struct Ga<A, B: Breeder, L = Innate> {
    params: GaParams,
    arena: A,
    breeder: B,
    learner: L,
    objective: Objective,
    /// Evaluates the initial population and the offspring (pairs), measuring their cost.
    batch: Batch,
    /// Buffers reused from generation to generation (no allocation per generation once warm):
    /// a pool, one set per population stepped at once (islands step several through one GA).
    scratch: Mutex<Vec<Scratch<B::Genome>>>,
}

/// What a [`Ga`] generation needs besides the population, kept between generations so that a
/// generation allocates nothing: the previous population's genomes (overwritten in place by
/// `clone_from`, which keeps their buffers) and scores, the parents, the elites and the seeds.
/// None of it is state: a resumed run starts with empty buffers and gives the same results.
#[derive(Debug)]
struct Scratch<G> {
    genomes: Vec<G>,
    scores: Vec<f64>,
    parents: Vec<usize>,
    elites: Vec<usize>,
    seeds: Vec<u64>,
}

impl<G> Default for Scratch<G> {
    fn default() -> Self {
        Self {
            genomes: Vec::new(),
            scores: Vec::new(),
            parents: Vec::new(),
            elites: Vec::new(),
            seeds: Vec::new(),
        }
    }
}

impl<A, B> Ga<A, B, Innate>
where
    B: Breeder,
    A: Arena<<B::Genome as Genome>::Phenotype>,
{
    /// A GA scoring genomes from `breeder` in `arena`; refuses `params.lifetime` (its
    /// individuals have no learner: see [`Ga::learning`]).
    pub fn new(params: GaParams, arena: A, breeder: B) -> Result<Self> {
        if let Some(l) = params.lifetime {
            return Err(Error::param(
                "lifetime",
                format!("{:?}", l.mode).to_lowercase(),
                "no lifetime: this problem's individuals cannot learn",
            ));
        }
        Self::build(params, arena, breeder, Innate)
    }
}

impl<A, B, L> Ga<A, B, L>
where
    B: Breeder,
    A: Arena<<B::Genome as Genome>::Phenotype>,
    L: Learns<B::Genome>,
{
    /// A GA whose individuals learn through `learner` when `params.lifetime` is set (and are
    /// scored in `arena` without learning when it is not).
    pub fn learning(params: GaParams, arena: A, breeder: B, learner: L) -> Result<Self> {
        Self::build(params, arena, breeder, learner)
    }

    fn build(params: GaParams, arena: A, breeder: B, learner: L) -> Result<Self> {
        params.check()?;
        let objective = super::objective_of(&arena);
        if params.selection == Select::Proportional && objective == Objective::Minimize {
            return Err(Error::param(
                "selection",
                "proportional",
                "a maximised score (this arena's is minimised: use roulette, rank or tournament)",
            ));
        }
        Ok(Self {
            arena,
            breeder,
            learner,
            objective,
            batch: Batch::new(params.split),
            scratch: Mutex::new(Vec::new()),
            params,
        })
    }

    /// The lifetime learner.
    pub fn learner(&self) -> &L {
        &self.learner
    }

    /// The parameters.
    pub fn params(&self) -> &GaParams {
        &self.params
    }

    /// The arena.
    pub fn arena(&self) -> &A {
        &self.arena
    }

    /// The breeder.
    pub fn breeder(&self) -> &B {
        &self.breeder
    }

    /// The same GA with the evaluations split as `split` says (results are unchanged).
    pub fn with_split(mut self, split: Split) -> Self {
        self.params.split = split;
        self.batch = Batch::new(split);
        self
    }

    fn evaluate<R: Rng + ?Sized>(
        &self,
        g: &B::Genome,
        rng: &mut R,
        generation: u64,
        index: usize,
    ) -> Result<f64> {
        super::finite(self.arena.evaluate(g.phenotype(), rng)?, generation, index)
    }

    /// The scores of `genomes` of `generation` in one call of a batched arena (see
    /// [`Arena::batched`]), the first of them individual `first` of the population.
    fn evaluate_at_once(
        &self,
        genomes: &[B::Genome],
        generation: u64,
        first: usize,
    ) -> Result<Vec<f64>> {
        let all: Vec<&<B::Genome as Genome>::Phenotype> =
            genomes.iter().map(|g| g.phenotype()).collect();
        super::scores_at_once(&self.arena, &all, generation, first)
    }

    /// Lives one life of `g` (a new individual): its score, and in Lamarckian mode `g` becomes
    /// what the learner ended with.
    fn live(
        &self,
        g: &mut B::Genome,
        mode: LifetimeMode,
        rng: &mut WorkerRng,
        generation: u64,
        index: usize,
    ) -> Result<f64> {
        let life = self.learner.live(g, rng)?;
        if !life.score.is_finite() {
            return Err(Error::NonFinite {
                generation,
                index,
                value: life.score,
            });
        }
        if let (LifetimeMode::Lamarck, Some(learned)) = (mode, life.learned) {
            *g = learned;
        }
        Ok(life.score)
    }

    fn report(&self, pop: &Population<B::Genome>, evaluations: u64) -> Report<B::Genome> {
        let champion = pop.best(self.objective).map(|(g, s)| (s, g.clone()));
        // Genomes of varying size (rule sets) log the best one's size and the mean size.
        let mut extra = Vec::new();
        if let Some(size) = champion.as_ref().and_then(|(_, g)| g.size()) {
            let mean = pop.genomes.iter().filter_map(|g| g.size()).sum::<usize>() as f64
                / pop.len().max(1) as f64;
            extra.push(("size".to_string(), size as f64));
            extra.push(("mean_size".to_string(), mean));
        }
        extra.extend(self.breeder.census(&pop.genomes));
        Report {
            stats: pop.stats(self.objective),
            evaluations,
            champion,
            extra,
        }
    }

    /// Indices of the `k` best individuals (ties by index), into `order` (cleared first).
    fn elites(&self, scores: &[f64], k: usize, order: &mut Vec<usize>) {
        if k == 1 {
            order.clear();
            order.extend(self.objective.best_index(scores));
            return;
        }
        best_first(self.objective, scores, order);
        order.truncate(k);
    }
}

/// Indices of `scores` from best to worst by `objective`, into `order` (cleared first), ties
/// to the lower index: the GA's elites are its head; the islands send its head and replace its
/// tail.
pub(crate) fn best_first(objective: Objective, scores: &[f64], order: &mut Vec<usize>) {
    order.clear();
    order.extend(0..scores.len());
    order.sort_by(|&a, &b| {
        objective
            .fitness(scores[b])
            .total_cmp(&objective.fitness(scores[a]))
    });
}

impl<A, B, L> Evolver for Ga<A, B, L>
where
    B: Breeder,
    A: Arena<<B::Genome as Genome>::Phenotype>,
    L: Learns<B::Genome>,
{
    type State = GaState<B::Genome>;
    type Best = B::Genome;

    fn objective(&self) -> Objective {
        self.objective
    }

    fn init(&self, rng: &mut MasterRng) -> Result<(Self::State, Report<B::Genome>)> {
        let n = self.params.population;
        let mut genomes: Vec<B::Genome> = (0..n).map(|_| self.breeder.random(rng)).collect();
        let mut seeds = Vec::new();
        rng::seeds(rng, n, &mut seeds);
        let scores = match self.params.lifetime {
            None if self.arena.batched() => self.evaluate_at_once(&genomes, 0, 0)?,
            None => self
                .batch
                .evaluate(&genomes, &seeds, |i, g, r| self.evaluate(g, r, 0, i))?,
            Some(life) => {
                // The same generator per individual as the plain evaluation's.
                let mut scores = vec![0.0; n];
                let mut parts: Vec<(&mut B::Genome, &mut f64)> =
                    genomes.iter_mut().zip(scores.iter_mut()).collect();
                self.batch.for_each(&mut parts, &seeds, |i, (g, s), seed| {
                    **s = self.live(g, life.mode, &mut rng::worker(seed), 0, i)?;
                    Ok(())
                })?;
                drop(parts);
                scores
            }
        };
        let population = Population::new(genomes, scores);
        let report = self.report(&population, n as u64);
        Ok((GaState { population }, report))
    }

    fn step(
        &self,
        state: &mut Self::State,
        generation: u64,
        rng: &mut MasterRng,
    ) -> Result<Report<B::Genome>> {
        let p = &self.params;
        // A set of buffers from the pool, held only to take it: a lock held across the
        // evaluation below would serialise islands stepped through one GA, and a rayon worker
        // blocked on it could not run its share of a broadcast (a deadlock). The buffers'
        // contents never reach the result (a resumed run starts with empty ones).
        let pool = || {
            self.scratch
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
        };
        let mut scratch = pool().pop().unwrap_or_default();
        let Scratch {
            genomes,
            scores,
            parents,
            elites,
            seeds,
        } = &mut scratch;
        let pop = &state.population;
        let n = pop.len();
        self.elites(&pop.scores, p.elitism, elites);
        let e = elites.len();
        let n_off = n - e;
        parents.clear();
        p.selection
            .run(&pop.scores, self.objective, n_off, rng, parents);
        rng::seeds(rng, n_off.div_ceil(2), seeds);

        // The next population in the previous one's buffers: elites first, then the children,
        // each child copied from its parent inside the (parallel) task its pair belongs to.
        genomes.truncate(n);
        while genomes.len() < n {
            genomes.push(pop.genomes[0].clone());
        }
        scores.clear();
        scores.resize(n, 0.0);
        for (k, &i) in elites.iter().enumerate() {
            genomes[k].clone_from(&pop.genomes[i]);
            scores[k] = pop.scores[i];
        }
        let parents = &parents[..];
        let elites_len = e;
        // A batched arena scores the children together once they are all bred.
        let at_once = p.lifetime.is_none() && self.arena.batched();
        self.batch.for_each_chunks(
            &mut genomes[e..],
            &mut scores[e..],
            2,
            seeds,
            // The children copied from their parents before their pairs are bred, a group of
            // pairs at a time when split (see `for_each_chunks`).
            |k, children| {
                for (j, child) in children.iter_mut().enumerate() {
                    child.clone_from(&pop.genomes[parents[2 * k + j]]);
                }
            },
            |k, pair, sc, seed| {
                let mut r = rng::worker(seed);
                if let [a, b] = pair
                    && r.random_bool(p.crossover_rate)
                {
                    self.breeder.crossover(a, b, &mut r);
                }
                for (j, (child, s)) in pair.iter_mut().zip(sc.iter_mut()).enumerate() {
                    if r.random_bool(p.mutation_rate) {
                        self.breeder.mutate(child, &mut r);
                    }
                    let seed = r.next_u64();
                    let index = elites_len + 2 * k + j;
                    if at_once {
                        continue;
                    }
                    *s = match p.lifetime {
                        // Seeded only if the arena draws (a pure function draws nothing).
                        None => self.evaluate(
                            child,
                            &mut rng::LazyWorker::new(seed),
                            generation,
                            index,
                        )?,
                        Some(life) => {
                            self.live(child, life.mode, &mut rng::worker(seed), generation, index)?
                        }
                    };
                }
                Ok(())
            },
        )?;
        if at_once {
            let children = self.evaluate_at_once(&genomes[e..], generation, e)?;
            scores[e..].copy_from_slice(&children);
        }

        // The new population takes the buffers; the old one's become the next scratch.
        std::mem::swap(&mut state.population.genomes, genomes);
        std::mem::swap(&mut state.population.scores, scores);
        pool().push(scratch);
        Ok(self.report(&state.population, n_off as u64))
    }
}
