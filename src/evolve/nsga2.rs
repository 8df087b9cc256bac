//! NSGA-II (Deb, Pratap, Agarwal and Meyarivan 2002): elitist multi-objective evolution by
//! non-dominated sorting and crowding distance.
//!
//! One generation: `N` parents by binary tournaments (the lower rank wins, then the larger
//! crowding distance, then a coin), `N` offspring bred in pairs (crossover with a pair
//! probability, then mutation of each child with a child probability) and evaluated in an
//! [`Objectives`] arena, then `(mu + lambda)` survival: the `2N` parents and offspring sorted
//! into fronts ([`pareto::Sorter`]), whole fronts kept while they fit, and the front that does
//! not fit cut by crowding distance (largest first; the distances of a front are computed on the
//! whole front, and the survivors keep them for the next tournaments, as Deb's code and pymoo
//! do).
//!
//! The executor follows one score per generation: the hypervolume of the first front against
//! the reference point ([`Nsga2Params::reference`]), maximised. The champion of a generation is
//! its whole first front ([`Front`]).
//!
//! Randomness: the tournaments draw from the master generator, then one seed per pair of
//! offspring, from which the pair's breeding and each child's evaluation draw, so the run is
//! the same for any thread count (see [`Batch`]).

use std::sync::Mutex;

use animat_arenas::Objectives;
use animat_genomes::{
    BernoulliSkip, Bounds, Crossover as _, Genome, Objective, Polynomial, RealVector, SbxBounded,
    Stats,
};
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use super::batch::{Batch, Split};
use super::pareto::{self, Sorter};
use super::{Breeder, Evolver, Report};
use crate::rng::{self, MasterRng};
use crate::{Error, Result};

/// Parameters of NSGA-II.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Nsga2Params {
    /// Population size `N` (parents, and offspring per generation); at least 2.
    pub population: usize,
    /// Probability that a pair of parents is recombined (0.9 in Deb's code and pymoo).
    pub crossover_rate: f64,
    /// Probability that an offspring is mutated (its operator then decides which genes); 1 in
    /// Deb's code, 0.9 in pymoo.
    pub mutation_rate: f64,
    /// The reference point of the hypervolume, one value per objective, beyond the front in
    /// every objective's direction (larger for a cost, smaller for a fitness).
    pub reference: Vec<f64>,
    /// How the evaluations are split over threads (never changes the results).
    pub split: Split,
    /// Copies last: an individual whose objectives equal those of another in its front is
    /// kept only after every distinct point of every front (ranked after the last front, with
    /// crowding distance 0), and the crowding distances are those of the distinct points. Off
    /// in Deb's algorithm; on where objectives are counts (rules, terms) and many individuals
    /// tie, which would otherwise fill the population with copies of a few points.
    #[serde(default)]
    pub distinct: bool,
}

impl Nsga2Params {
    /// Checks every field, naming the first bad one.
    pub fn check(&self) -> Result<()> {
        let bad = |field: &str, value: String, expected: &str| Error::param(field, value, expected);
        if !(2..=crate::limits::POPULATION).contains(&self.population) {
            return Err(bad(
                "population",
                self.population.to_string(),
                &format!("from 2 to {}", crate::limits::POPULATION),
            ));
        }
        for (field, p) in [
            ("crossover_rate", self.crossover_rate),
            ("mutation_rate", self.mutation_rate),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return Err(bad(field, p.to_string(), "a probability in [0, 1]"));
            }
        }
        if let Some(v) = self.reference.iter().find(|v| !v.is_finite()) {
            return Err(bad("reference", v.to_string(), "finite numbers"));
        }
        Ok(())
    }
}

/// Everything of an NSGA-II population that changes: the genomes with their objectives, ranks
/// (0 for the first front) and crowding distances, index for index.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Nsga2State<G> {
    /// The individuals.
    pub genomes: Vec<G>,
    /// Their objectives, one row of the arena's count per individual, in the arena's directions.
    pub objectives: Vec<f64>,
    /// Their fronts (0 is the non-dominated one).
    pub rank: Vec<u32>,
    /// Their crowding distances within their fronts (infinite at a front's extremes).
    pub crowding: Vec<f64>,
    /// The largest hypervolume of a first front so far: a generation offers its front as the
    /// champion only when it beats this (the executor would keep no other), so that a
    /// generation copies its front only when it is the best so far.
    pub best_hypervolume: f64,
}

impl<G> Nsga2State<G> {
    /// The number of objectives of each row.
    pub fn objective_count(&self) -> usize {
        self.objectives.len() / self.genomes.len().max(1)
    }

    /// The objectives of individual `i`.
    pub fn objectives_of(&self, i: usize) -> &[f64] {
        let m = self.objective_count();
        &self.objectives[i * m..(i + 1) * m]
    }

    /// The indices of the first front (rank 0).
    pub fn first_front(&self) -> Vec<usize> {
        (0..self.genomes.len())
            .filter(|&i| self.rank[i] == 0)
            .collect()
    }
}

/// One individual of a front with its objectives.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Member<G> {
    /// The genome.
    pub genome: G,
    /// Its objectives, in the arena's directions.
    pub objectives: Vec<f64>,
}

/// A front: every non-dominated individual of a population with its objectives (the best of an
/// NSGA-II generation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Front<G> {
    /// The individuals, in the population's order.
    pub members: Vec<Member<G>>,
}

impl<G: Clone> Front<G> {
    /// The first front of `state`.
    pub fn of(state: &Nsga2State<G>) -> Self {
        Self {
            members: state
                .first_front()
                .into_iter()
                .map(|i| Member {
                    genome: state.genomes[i].clone(),
                    objectives: state.objectives_of(i).to_vec(),
                })
                .collect(),
        }
    }
}

/// Real vectors bred as NSGA-II breeds them: Deb's bounded SBX and bounded polynomial mutation
/// (pymoo's defaults: SBX of index 15, each gene crossed with probability 0.5; polynomial
/// mutation of index 20, each gene with probability `1 / n`).
#[derive(Clone, Debug)]
pub struct SbxPolynomial {
    dims: usize,
    bounds: Bounds,
    sbx: SbxBounded,
    mutation: Polynomial,
    skip: BernoulliSkip,
}

impl SbxPolynomial {
    /// Vectors of `dims` genes in `bounds`: SBX of index `sbx_eta` crossing each gene with
    /// probability `gene_rate`, polynomial mutation of index `mutation_eta` moving each gene
    /// with probability `gene_mutation` (None: `1 / dims`).
    pub fn new(
        dims: usize,
        bounds: Bounds,
        sbx_eta: f64,
        gene_rate: f64,
        mutation_eta: f64,
        gene_mutation: Option<f64>,
    ) -> Result<Self> {
        let rate = gene_mutation.unwrap_or(1.0 / dims.max(1) as f64);
        let mutation = Polynomial::new(mutation_eta, rate, bounds)?;
        Ok(Self {
            dims,
            bounds,
            sbx: SbxBounded::new(sbx_eta, bounds)?.with_gene_rate(gene_rate)?,
            skip: BernoulliSkip::tabled(mutation.rate),
            mutation,
        })
    }
}

impl Breeder for SbxPolynomial {
    type Genome = RealVector;
    fn random<R: Rng + ?Sized>(&self, rng: &mut R) -> RealVector {
        RealVector::random(self.dims, self.bounds, rng)
    }
    fn crossover<R: Rng + ?Sized>(&self, a: &mut RealVector, b: &mut RealVector, rng: &mut R) {
        self.sbx.crossover(a, b, rng);
    }
    fn mutate<R: Rng + ?Sized>(&self, g: &mut RealVector, rng: &mut R) {
        self.mutation.mutate_with(&self.skip, g, rng);
    }
}

/// NSGA-II over genomes bred by `B` and scored in the multi-objective arena `A`.
///
/// ```
/// use animat::evolve::{Nsga2, Nsga2Params, SbxPolynomial, Split};
/// use animat::prelude::*;
/// use animat::arenas::{Zdt, ZdtKind};
///
/// let params = Nsga2Params {
///     population: 40,
///     crossover_rate: 0.9,
///     mutation_rate: 1.0,
///     reference: vec![1.1, 1.1],
///     split: Split::Auto,
///     distinct: false,
/// };
/// let bounds = Bounds::new(0.0, 1.0)?;
/// let breeder = SbxPolynomial::new(10, bounds, 15.0, 0.5, 20.0, None)?;
/// let nsga2 = Nsga2::new(params, Zdt::new(ZdtKind::Zdt1, 10)?, breeder)?;
/// let mut exec = Executor::new(nsga2).terminate(Termination { generations: Some(60), target: None });
/// let state = exec.run(exec.init(1, "")?)?;
/// // The hypervolume of the first front, against (1.1, 1.1) (the true front's is 0.8767).
/// assert!(state.best_score() > 0.8);
/// let front = &state.best.as_ref().unwrap().individual;
/// assert!(front.members.len() > 10);
/// # Ok::<(), animat::Error>(())
/// ```
pub struct Nsga2<A, B: Breeder> {
    params: Nsga2Params,
    arena: A,
    breeder: B,
    minimize: Vec<bool>,
    names: Vec<String>,
    label: String,
    batch: Batch,
    scratch: Mutex<Vec<Scratch<B::Genome>>>,
}

impl<A, B: Breeder> std::fmt::Debug for Nsga2<A, B> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Nsga2")
            .field("arena", &self.label)
            .field("params", &self.params)
            .finish()
    }
}

/// The buffers of a generation, kept between generations (their contents never reach a
/// result: a resumed run starts with empty ones).
struct Scratch<G> {
    parents: Vec<usize>,
    seeds: Vec<u64>,
    children: Vec<G>,
    rows: Vec<Vec<f64>>,
    merged: Vec<f64>,
    sorter: Sorter,
    order: Vec<usize>,
    crowding: Vec<f64>,
    survivors: Vec<(usize, u32, f64)>,
    distinct: Vec<usize>,
    copies: Vec<(usize, u32)>,
    next: Vec<G>,
    next_objectives: Vec<f64>,
}

impl<G> Default for Scratch<G> {
    fn default() -> Self {
        Self {
            parents: Vec::new(),
            seeds: Vec::new(),
            children: Vec::new(),
            rows: Vec::new(),
            merged: Vec::new(),
            sorter: Sorter::new(),
            order: Vec::new(),
            crowding: Vec::new(),
            survivors: Vec::new(),
            distinct: Vec::new(),
            copies: Vec::new(),
            next: Vec::new(),
            next_objectives: Vec::new(),
        }
    }
}

impl<A, B> Nsga2<A, B>
where
    B: Breeder,
    A: Objectives<<B::Genome as Genome>::Phenotype>,
{
    /// NSGA-II with `params` in `arena`, breeding with `breeder`; refuses bad parameters and a
    /// reference point whose length is not the arena's number of objectives.
    pub fn new(params: Nsga2Params, arena: A, breeder: B) -> Result<Self> {
        params.check()?;
        let m = arena.count();
        if m == 0 {
            return Err(Error::Other(format!("{}: no objectives", arena.label())));
        }
        if params.reference.len() != m {
            return Err(Error::param(
                "reference",
                format!("{:?}", params.reference),
                &format!("{m} numbers, one per objective of {}", arena.label()),
            ));
        }
        Ok(Self {
            minimize: (0..m).map(|k| arena.lower_is_better(k)).collect(),
            names: (0..m).map(|k| arena.name(k)).collect(),
            label: arena.label(),
            batch: Batch::new(params.split),
            scratch: Mutex::new(Vec::new()),
            params,
            arena,
            breeder,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &Nsga2Params {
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

    /// Whether each objective is minimised (the arena's directions).
    pub fn minimize(&self) -> &[bool] {
        &self.minimize
    }

    /// The same evolver with the evaluations split as `split` says (results are unchanged).
    pub fn with_split(mut self, split: Split) -> Self {
        self.params.split = split;
        self.batch = Batch::new(split);
        self
    }

    /// The hypervolume of the first front of `state` against the reference point.
    pub fn hypervolume(&self, state: &Nsga2State<B::Genome>) -> f64 {
        let m = self.minimize.len();
        let front: Vec<f64> = state
            .first_front()
            .into_iter()
            .flat_map(|i| state.objectives_of(i).iter().copied())
            .collect();
        pareto::hypervolume(&front, m, &self.params.reference, &self.minimize)
    }

    /// Evaluates `g` into `row`, refusing a non-finite objective by the generation, the
    /// individual, the objective and the arena.
    fn evaluate<R: Rng + ?Sized>(
        &self,
        g: &B::Genome,
        rng: &mut R,
        row: &mut [f64],
        generation: u64,
        index: usize,
    ) -> Result<()> {
        self.arena.evaluate_into(g.phenotype(), rng, row)?;
        match row.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(k) => Err(Error::Other(format!(
                "{}: generation {generation}: individual {index}: objective `{}` is {}, not a \
                 finite number",
                self.label, self.names[k], row[k]
            ))),
        }
    }

    /// The objectives of `genomes` of `generation`, row by row, in one call of a batched
    /// arena (see [`Objectives::batched`]), refused as [`Nsga2::evaluate`] refuses them.
    fn evaluate_at_once<'a>(
        &self,
        genomes: impl Iterator<Item = &'a B::Genome>,
        generation: u64,
    ) -> Result<Vec<f64>>
    where
        B::Genome: 'a,
    {
        let m = self.minimize.len();
        let all: Vec<&<B::Genome as Genome>::Phenotype> = genomes.map(|g| g.phenotype()).collect();
        let mut out = vec![0.0; all.len() * m];
        self.arena.evaluate_batch(&all, &mut out)?;
        match out.iter().position(|v| !v.is_finite()) {
            None => Ok(out),
            Some(j) => Err(Error::Other(format!(
                "{}: generation {generation}: individual {}: objective `{}` is {}, not a \
                 finite number",
                self.label,
                j / m,
                self.names[j % m],
                out[j]
            ))),
        }
    }

    /// Ranks and crowding distances of the rows `points` (the arena's directions), keeping at
    /// most `keep` of them: the chosen `(index, rank, crowding)`, front by front.
    fn survive(&self, points: &[f64], keep: usize, s: &mut Scratch<B::Genome>) {
        let m = self.minimize.len();
        let distinct = self.params.distinct;
        // Copies wait for every distinct point: all of them sorted then.
        let enough = if distinct { points.len() / m } else { keep };
        s.sorter.sort(points, m, &self.minimize, enough);
        s.survivors.clear();
        s.copies.clear();
        let fronts = s.sorter.fronts();
        for k in 0..fronts {
            let mut front = s.sorter.front(k);
            if distinct {
                // A front lists its points in lexicographic order: copies are neighbours.
                s.distinct.clear();
                for (j, &i) in front.iter().enumerate() {
                    let row = |i: usize| &points[i * m..(i + 1) * m];
                    if j > 0 && row(front[j - 1]) == row(i) {
                        s.copies.push((i, k as u32));
                    } else {
                        s.distinct.push(i);
                    }
                }
                front = &s.distinct;
            }
            s.crowding.resize(front.len(), 0.0);
            pareto::crowding_into(points, m, front, &mut s.order, &mut s.crowding);
            let room = keep - s.survivors.len();
            let crowding = &s.crowding;
            if front.len() <= room {
                s.survivors
                    .extend(front.iter().zip(crowding).map(|(&i, &c)| (i, k as u32, c)));
            } else {
                // The most isolated first; ties in the front's order.
                s.order.clear();
                s.order.extend(0..front.len());
                s.order
                    .sort_unstable_by(|&a, &b| crowding[b].total_cmp(&crowding[a]).then(a.cmp(&b)));
                s.survivors.extend(
                    s.order[..room]
                        .iter()
                        .map(|&j| (front[j], k as u32, crowding[j])),
                );
            }
            if s.survivors.len() == keep {
                return;
            }
        }
        // Copies last, front by front, ranked after the last front.
        let room = keep - s.survivors.len();
        s.survivors.extend(
            s.copies
                .iter()
                .take(room)
                .map(|&(i, k)| (i, fronts as u32 + k, 0.0)),
        );
    }

    fn report(
        &self,
        state: &mut Nsga2State<B::Genome>,
        evaluations: u64,
    ) -> Report<Front<B::Genome>> {
        let hv = self.hypervolume(state);
        let size = state.rank.iter().filter(|&&r| r == 0).count() as f64;
        let champion = (hv > state.best_hypervolume).then(|| (hv, Front::of(state)));
        state.best_hypervolume = state.best_hypervolume.max(hv);
        Report {
            stats: Stats::of(&[hv], Objective::Maximize),
            evaluations,
            champion,
            extra: vec![
                ("front_size".to_string(), size),
                ("hypervolume".to_string(), hv),
            ],
        }
    }

    /// A tournament of two distinct individuals: the lower rank, then the larger crowding
    /// distance, then a coin.
    fn tournament(&self, state: &Nsga2State<B::Genome>, rng: &mut MasterRng) -> usize {
        let n = state.genomes.len();
        let a = rng.random_range(0..n);
        let mut b = rng.random_range(0..n - 1);
        if b >= a {
            b += 1;
        }
        match state.rank[a].cmp(&state.rank[b]).then(
            state.crowding[b]
                .partial_cmp(&state.crowding[a])
                .unwrap_or(std::cmp::Ordering::Equal),
        ) {
            std::cmp::Ordering::Less => a,
            std::cmp::Ordering::Greater => b,
            std::cmp::Ordering::Equal => {
                if rng.random_bool(0.5) {
                    a
                } else {
                    b
                }
            }
        }
    }
}

impl<A, B> Evolver for Nsga2<A, B>
where
    B: Breeder,
    A: Objectives<<B::Genome as Genome>::Phenotype>,
{
    type State = Nsga2State<B::Genome>;
    type Best = Front<B::Genome>;

    fn objective(&self) -> Objective {
        Objective::Maximize
    }

    fn init(&self, rng: &mut MasterRng) -> Result<(Self::State, Report<Self::Best>)> {
        let n = self.params.population;
        let m = self.minimize.len();
        let genomes: Vec<B::Genome> = (0..n).map(|_| self.breeder.random(rng)).collect();
        let mut seeds = Vec::new();
        rng::seeds(rng, n, &mut seeds);
        let objectives: Vec<f64> = if self.arena.batched() {
            self.evaluate_at_once(genomes.iter(), 0)?
        } else {
            let rows = self.batch.evaluate(&genomes, &seeds, |i, g, r| {
                let mut row = vec![0.0; m];
                self.evaluate(g, r, &mut row, 0, i)?;
                Ok(row)
            })?;
            rows.into_iter().flatten().collect()
        };
        let mut s = Scratch::default();
        self.survive(&objectives, n, &mut s);
        let (mut rank, mut crowding) = (vec![0; n], vec![0.0; n]);
        for &(i, r, c) in &s.survivors {
            rank[i] = r;
            crowding[i] = c;
        }
        let mut state = Nsga2State {
            genomes,
            objectives,
            rank,
            crowding,
            best_hypervolume: f64::NEG_INFINITY,
        };
        let report = self.report(&mut state, n as u64);
        Ok((state, report))
    }

    fn step(
        &self,
        state: &mut Self::State,
        generation: u64,
        rng: &mut MasterRng,
    ) -> Result<Report<Self::Best>> {
        let p = &self.params;
        let m = self.minimize.len();
        let n = state.genomes.len();
        // Buffers from the pool, held only to take them (as the GA's: no lock across the
        // evaluation).
        let pool = || {
            self.scratch
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
        };
        let mut s = pool().pop().unwrap_or_default();
        s.parents.clear();
        for _ in 0..n {
            let w = self.tournament(state, rng);
            s.parents.push(w);
        }
        rng::seeds(rng, n.div_ceil(2), &mut s.seeds);
        s.children.truncate(n);
        while s.children.len() < n {
            s.children.push(state.genomes[0].clone());
        }
        s.rows.resize_with(n, Vec::new);
        for row in &mut s.rows {
            row.resize(m, 0.0);
        }
        // A batched arena scores the children together once they are all bred.
        let at_once = self.arena.batched();
        {
            let parents = &s.parents[..];
            let pop = &state.genomes;
            self.batch.for_each_chunks(
                &mut s.children,
                &mut s.rows,
                2,
                &s.seeds,
                |k, children| {
                    for (j, child) in children.iter_mut().enumerate() {
                        child.clone_from(&pop[parents[2 * k + j]]);
                    }
                },
                |k, pair, rows, seed| {
                    let mut r = rng::worker(seed);
                    if let [a, b] = pair
                        && r.random_bool(p.crossover_rate)
                    {
                        self.breeder.crossover(a, b, &mut r);
                    }
                    for (j, (child, row)) in pair.iter_mut().zip(rows.iter_mut()).enumerate() {
                        if r.random_bool(p.mutation_rate) {
                            self.breeder.mutate(child, &mut r);
                        }
                        let seed = r.next_u64();
                        if at_once {
                            continue;
                        }
                        self.evaluate(
                            child,
                            &mut rng::LazyWorker::new(seed),
                            row,
                            generation,
                            2 * k + j,
                        )?;
                    }
                    Ok(())
                },
            )?;
        }
        if at_once {
            let all = self.evaluate_at_once(s.children.iter(), generation)?;
            for (row, values) in s.rows.iter_mut().zip(all.chunks_exact(m)) {
                row.copy_from_slice(values);
            }
        }
        // The parents' rows, then the offspring's.
        s.merged.clear();
        s.merged.extend_from_slice(&state.objectives);
        for row in &s.rows {
            s.merged.extend_from_slice(row);
        }
        let merged = std::mem::take(&mut s.merged);
        self.survive(&merged, n, &mut s);
        // The survivors into the next population's buffers.
        s.next.truncate(n);
        while s.next.len() < n {
            s.next.push(state.genomes[0].clone());
        }
        let mut objectives = std::mem::take(&mut s.next_objectives);
        objectives.clear();
        for (k, &(i, r, c)) in s.survivors.iter().enumerate() {
            let from = if i < n {
                &state.genomes[i]
            } else {
                &s.children[i - n]
            };
            s.next[k].clone_from(from);
            objectives.extend_from_slice(&merged[i * m..(i + 1) * m]);
            state.rank[k] = r;
            state.crowding[k] = c;
        }
        s.merged = merged;
        std::mem::swap(&mut state.genomes, &mut s.next);
        s.next_objectives = std::mem::replace(&mut state.objectives, objectives);
        pool().push(s);
        Ok(self.report(state, n as u64))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::{Executor, Termination};
    use animat_arenas::{ArenaError, Zdt, ZdtKind};

    fn zdt1(population: usize, variables: usize) -> Nsga2<Zdt, SbxPolynomial> {
        let params = Nsga2Params {
            population,
            crossover_rate: 0.9,
            mutation_rate: 1.0,
            reference: vec![1.1, 1.1],
            split: Split::Auto,
            distinct: false,
        };
        let b = Bounds::new(0.0, 1.0).unwrap();
        let breeder = SbxPolynomial::new(variables, b, 15.0, 0.5, 20.0, None).unwrap();
        Nsga2::new(params, Zdt::new(ZdtKind::Zdt1, variables).unwrap(), breeder).unwrap()
    }

    /// After every generation the state is what sorting the population from scratch gives:
    /// ranks, crowding distances (of the survivors' whole fronts, so at least what the kept
    /// members alone would give) and the hypervolume reported.
    #[test]
    fn the_state_is_the_population_sorted() {
        let nsga2 = zdt1(30, 8);
        let mut rng = rng::master(4);
        let (mut state, first) = nsga2.init(&mut rng).unwrap();
        let mut best = first.champion.unwrap().0;
        let fronts_sorted = |f: &[usize]| {
            let mut f = f.to_vec();
            f.sort();
            f
        };
        for g in 1..=15 {
            let report = nsga2.step(&mut state, g, &mut rng).unwrap();
            let fronts = pareto::non_dominated_sort(&state.objectives, 2, &[true, true]);
            for (k, f) in fronts.iter().enumerate() {
                for &i in f {
                    assert_eq!(state.rank[i], k as u32, "generation {g}, individual {i}");
                }
            }
            let hv = nsga2.hypervolume(&state);
            assert_eq!(report.stats.best, hv);
            assert_eq!(
                report.extra[0],
                ("front_size".into(), fronts[0].len() as f64)
            );
            // The front is offered when it is the best so far, and is then the whole first
            // front.
            assert_eq!(report.champion.is_some(), hv > best);
            if let Some((score, front)) = report.champion {
                assert_eq!(score, hv);
                assert_eq!(front.members.len(), fronts[0].len());
                for (member, &i) in front.members.iter().zip(&fronts_sorted(&fronts[0])) {
                    assert_eq!(member.objectives, state.objectives_of(i));
                    assert_eq!(member.genome, state.genomes[i]);
                }
            }
            best = best.max(hv);
            assert_eq!(state.best_hypervolume, best);
            // The first front is whole (it fits: at most N of the 2N), so its crowding is its own.
            let c = pareto::crowding_distance(&state.objectives, 2, &fronts[0]);
            for (j, &i) in fronts[0].iter().enumerate() {
                assert_eq!(state.crowding[i], c[j]);
            }
        }
    }

    #[test]
    fn elitism_never_loses_a_non_dominated_point_while_the_front_fits() {
        // While the first front is smaller than N, no point of it is ever dominated by a point
        // of the next generation's first front or lost: the hypervolume never falls.
        let nsga2 = zdt1(60, 10);
        let mut rng = rng::master(9);
        let (mut state, first) = nsga2.init(&mut rng).unwrap();
        let mut last = first.stats.best;
        for g in 1..=40 {
            let before = state.first_front().len();
            let hv = nsga2.step(&mut state, g, &mut rng).unwrap().stats.best;
            if before < 60 && state.first_front().len() < 60 {
                assert!(hv >= last, "generation {g}: {hv} < {last}");
            }
            last = hv;
        }
        assert!(last > 0.6, "{last}");
    }

    struct Broken;
    impl Objectives<[f64]> for Broken {
        fn count(&self) -> usize {
            2
        }
        fn label(&self) -> String {
            "a broken arena".into()
        }
        fn evaluate_into<R: Rng + ?Sized>(
            &self,
            x: &[f64],
            _: &mut R,
            out: &mut [f64],
        ) -> std::result::Result<(), ArenaError> {
            out[0] = x[0];
            out[1] = if x[0] > 0.9 { f64::NAN } else { 1.0 - x[0] };
            Ok(())
        }
    }

    #[test]
    fn copies_survive_after_every_distinct_point_when_asked() {
        // Three copies of (0, 1), then (1, 0), (0.5, 0.5) in the first front, (1, 1) behind.
        let points = [0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.5, 0.5, 1.0, 1.0];
        let survivors = |distinct: bool, keep: usize| {
            let mut nsga2 = zdt1(6, 3);
            nsga2.params.distinct = distinct;
            let mut s = Scratch::default();
            nsga2.survive(&points, keep, &mut s);
            let mut kept = s.survivors.clone();
            kept.sort_by_key(|&(i, _, _)| i);
            kept
        };
        // Deb's: the first front is cut by crowding, and a copy of an end beats (1, 1).
        let deb: Vec<usize> = survivors(false, 4).iter().map(|s| s.0).collect();
        assert!(!deb.contains(&5), "{deb:?}");
        // Copies last: the distinct points of both fronts, ranked 0 and 1.
        let ranks: Vec<(usize, u32)> = survivors(true, 4).iter().map(|s| (s.0, s.1)).collect();
        assert_eq!(ranks, vec![(0, 0), (3, 0), (4, 0), (5, 1)]);
        // Room for copies: ranked after the last front, with no crowding distance.
        let all = survivors(true, 6);
        assert_eq!(all[1], (1, 2, 0.0));
        assert_eq!(all[2], (2, 2, 0.0));
        // The distinct points' crowding: the ends infinite, (0.5, 0.5) between them.
        assert!(all[0].2.is_infinite() && all[3].2.is_infinite() && all[4].2.is_finite());
    }

    #[test]
    fn a_non_finite_objective_is_an_error_naming_the_generation_and_the_arena() {
        let params = Nsga2Params {
            population: 20,
            crossover_rate: 0.9,
            mutation_rate: 1.0,
            reference: vec![2.0, 2.0],
            split: Split::Auto,
            distinct: false,
        };
        let b = Bounds::new(0.0, 1.0).unwrap();
        let breeder = SbxPolynomial::new(3, b, 15.0, 0.5, 20.0, None).unwrap();
        let nsga2 = Nsga2::new(params.clone(), Broken, breeder.clone()).unwrap();
        let mut exec = Executor::new(nsga2).terminate(Termination {
            generations: Some(50),
            target: None,
        });
        let e = exec
            .init(1, "")
            .and_then(|s| exec.run(s))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("a broken arena") && e.contains("generation 0") && e.contains("`f2` is NaN"),
            "{e}"
        );
        // A reference point of the wrong length, or a bad rate, is refused by name.
        let short = Nsga2Params {
            reference: vec![1.0],
            ..params.clone()
        };
        let e = Nsga2::new(short, Broken, breeder.clone())
            .unwrap_err()
            .to_string();
        assert!(e.contains("reference") && e.contains("2 numbers"), "{e}");
        let bad = Nsga2Params {
            crossover_rate: 1.5,
            ..params
        };
        let e = Nsga2::new(bad, Broken, breeder).unwrap_err().to_string();
        assert!(e.contains("crossover_rate") && e.contains("1.5"), "{e}");
    }

    #[test]
    fn an_odd_population_breeds_one_single_child() {
        let nsga2 = zdt1(7, 4);
        let mut rng = rng::master(2);
        let (mut state, _) = nsga2.init(&mut rng).unwrap();
        for g in 1..=5 {
            let r = nsga2.step(&mut state, g, &mut rng).unwrap();
            assert_eq!(r.evaluations, 7);
            assert_eq!(state.genomes.len(), 7);
            assert_eq!(state.objectives.len(), 14);
        }
    }
}
