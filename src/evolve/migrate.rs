//! Exchanging individuals between populations: what the island model needs of an evolver.
//!
//! An evolver that implements [`Migrate`] can run as islands. A system declares it through
//! [`Migration`], a value that carries the evolver's migration operations without the
//! `Migrate` bound, so that code generic over any evolver (the driver's islands) can use it.

use animat_genomes::{Genome, Population};

use crate::arenas::Arena;
use crate::evolve::ga::best_first;
use crate::evolve::{Breeder, Evolver, Ga, Learns};

/// An evolver whose populations can exchange individuals: the island model's one need.
pub trait Migrate: Evolver {
    /// The population size (migrants must be fewer).
    fn population(&self) -> usize;
    /// The individuals of `state` from best to worst (their indices, ties to the lower index):
    /// the order [`Migrate::emigrants`] and [`Migrate::immigrate`] take, ranked once per round.
    fn ranking(&self, state: &Self::State) -> Vec<usize>;
    /// Copies of the best `m` individuals of `state` by its `ranking`, with their scores, best
    /// first.
    fn emigrants(&self, state: &Self::State, ranking: &[usize], m: usize)
    -> Vec<(f64, Self::Best)>;
    /// Replaces the worst `migrants.len()` individuals of `state` by its `ranking` (ties: the
    /// higher index first) by copies of `migrants`, which keep their scores.
    fn immigrate(&self, state: &mut Self::State, ranking: &[usize], migrants: &[(f64, Self::Best)]);
}

impl<A, B, L> Migrate for Ga<A, B, L>
where
    B: Breeder,
    A: Arena<<B::Genome as Genome>::Phenotype>,
    L: Learns<B::Genome>,
{
    fn population(&self) -> usize {
        self.params().population
    }

    fn ranking(&self, state: &Self::State) -> Vec<usize> {
        let mut order = Vec::new();
        best_first(self.objective(), &state.population.scores, &mut order);
        order
    }

    fn emigrants(&self, state: &Self::State, ranking: &[usize], m: usize) -> Vec<(f64, B::Genome)> {
        emigrants(&state.population, ranking, m)
    }

    fn immigrate(&self, state: &mut Self::State, ranking: &[usize], migrants: &[(f64, B::Genome)]) {
        immigrate(&mut state.population, ranking, migrants);
    }
}

/// Copies of the best `m` individuals of `pop` by `ranking`, with their scores: [`Migrate::emigrants`]
/// of an evolver whose state is a population.
pub(crate) fn emigrants<G: Clone>(
    pop: &Population<G>,
    ranking: &[usize],
    m: usize,
) -> Vec<(f64, G)> {
    ranking
        .iter()
        .take(m)
        .map(|&i| (pop.scores[i], pop.genomes[i].clone()))
        .collect()
}

/// Replaces the worst `migrants.len()` individuals of `pop` by `ranking` with copies of
/// `migrants`: [`Migrate::immigrate`] of an evolver whose state is a population.
pub(crate) fn immigrate<G: Clone>(
    pop: &mut Population<G>,
    ranking: &[usize],
    migrants: &[(f64, G)],
) {
    for (&i, (score, genome)) in ranking.iter().rev().zip(migrants) {
        pop.scores[i] = *score;
        pop.genomes[i].clone_from(genome);
    }
}

/// The migration operations of an evolver type, as a value: [`Migration::of`] for an evolver
/// that implements [`Migrate`]. A system returns it from
/// [`System::migration`](crate::system::System::migration) to run as islands.
pub struct Migration<E: Evolver> {
    population: fn(&E) -> usize,
    ranking: fn(&E, &E::State) -> Vec<usize>,
    emigrants: EmigrantsFn<E>,
    immigrate: ImmigrateFn<E>,
}

/// [`Migrate::emigrants`] as a function pointer.
type EmigrantsFn<E> = fn(&E, &<E as Evolver>::State, &[usize], usize) -> Vec<Migrant<E>>;
/// [`Migrate::immigrate`] as a function pointer.
type ImmigrateFn<E> = fn(&E, &mut <E as Evolver>::State, &[usize], &[Migrant<E>]);
/// A migrant of evolver `E`: its score and the individual.
type Migrant<E> = (f64, <E as Evolver>::Best);

impl<E: Evolver> Clone for Migration<E> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<E: Evolver> Copy for Migration<E> {}

impl<E: Evolver> std::fmt::Debug for Migration<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Migration")
    }
}

impl<E: Migrate> Migration<E> {
    /// The operations of [`Migrate`] for `E`.
    pub fn of() -> Self {
        Self {
            population: E::population,
            ranking: E::ranking,
            emigrants: E::emigrants,
            immigrate: E::immigrate,
        }
    }
}

impl<E: Evolver> Migration<E> {
    /// `evolver` with these operations: an evolver that implements [`Migrate`], with the same
    /// state (so its checkpoints are `evolver`'s).
    pub fn attach(self, evolver: E) -> Migrating<E> {
        Migrating {
            inner: evolver,
            ops: self,
        }
    }
}

/// An evolver with its [`Migration`] attached ([`Migration::attach`]): steps as the evolver
/// does and migrates by the attached operations.
pub struct Migrating<E: Evolver> {
    inner: E,
    ops: Migration<E>,
}

impl<E: Evolver> Migrating<E> {
    /// The evolver inside.
    pub fn inner(&self) -> &E {
        &self.inner
    }
}

impl<E: Evolver> Evolver for Migrating<E> {
    type State = E::State;
    type Best = E::Best;

    super::delegated_evolver!(|s| s.inner);
}

impl<E: Evolver> Migrate for Migrating<E> {
    fn population(&self) -> usize {
        (self.ops.population)(&self.inner)
    }
    fn ranking(&self, state: &Self::State) -> Vec<usize> {
        (self.ops.ranking)(&self.inner, state)
    }
    fn emigrants(
        &self,
        state: &Self::State,
        ranking: &[usize],
        m: usize,
    ) -> Vec<(f64, Self::Best)> {
        (self.ops.emigrants)(&self.inner, state, ranking, m)
    }
    fn immigrate(
        &self,
        state: &mut Self::State,
        ranking: &[usize],
        migrants: &[(f64, Self::Best)],
    ) {
        (self.ops.immigrate)(&self.inner, state, ranking, migrants)
    }
}
