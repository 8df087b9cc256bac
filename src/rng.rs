//! The portable, serializable generators animat uses everywhere.
//!
//! Results must be the same on every machine and for every thread count, so animat never uses
//! `thread_rng`, entropy or `StdRng`. The master generator of a run is [`MasterRng`]
//! (Xoshiro256++), whose state is part of every checkpoint; per-individual generators are built
//! from seeds the master draws sequentially ([`seeds`]), so parallel work cannot change a result.

use rand::{Rng, SeedableRng};

/// The master generator of a run: Xoshiro256++ (portable, serde-serializable).
pub type MasterRng = rand_xoshiro::Xoshiro256PlusPlus;

/// The generator of one individual (or one pair of offspring) inside a parallel loop.
pub type WorkerRng = rand_xoshiro::Xoshiro256PlusPlus;

/// A master generator from a run's seed.
pub fn master(seed: u64) -> MasterRng {
    MasterRng::seed_from_u64(seed)
}

/// A worker generator from a seed drawn by the master.
pub fn worker(seed: u64) -> WorkerRng {
    WorkerRng::seed_from_u64(seed)
}

/// Draws `n` seeds sequentially from `rng` into `out` (cleared first).
pub fn seeds<R: Rng + ?Sized>(rng: &mut R, n: usize, out: &mut Vec<u64>) {
    out.clear();
    out.extend((0..n).map(|_| rng.next_u64()));
}
