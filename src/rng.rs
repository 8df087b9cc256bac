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

/// A [`WorkerRng`] seeded only when first drawn from: the same numbers as `worker(seed)`, but an
/// evaluation that draws nothing (OneMax, Rastrigin) does not pay for seeding one.
#[derive(Clone, Debug)]
pub(crate) struct LazyWorker {
    seed: u64,
    rng: Option<WorkerRng>,
}

impl LazyWorker {
    /// The generator `worker(seed)`, made when first used.
    pub fn new(seed: u64) -> Self {
        Self { seed, rng: None }
    }

    #[inline]
    fn get(&mut self) -> &mut WorkerRng {
        let seed = self.seed;
        self.rng.get_or_insert_with(|| worker(seed))
    }
}

impl rand::TryRng for LazyWorker {
    type Error = std::convert::Infallible;
    #[inline]
    fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
        Ok(self.get().next_u32())
    }
    #[inline]
    fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
        Ok(self.get().next_u64())
    }
    #[inline]
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Self::Error> {
        self.get().fill_bytes(dst);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, RngExt};

    #[test]
    fn lazy_worker_draws_what_worker_draws() {
        let mut a = super::worker(77);
        let mut b = super::LazyWorker::new(77);
        let mut x = [0u8; 13];
        let mut y = [0u8; 13];
        a.fill_bytes(&mut x);
        b.fill_bytes(&mut y);
        assert_eq!(x, y);
        for _ in 0..100 {
            assert_eq!(a.random::<f64>(), b.random::<f64>());
            assert_eq!(a.next_u32(), b.next_u32());
        }
    }
}
