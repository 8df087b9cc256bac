//! The peers' GA benchmark functions (`../shared/peers/README.md`, section 1).

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::{Arena, ArenaError};

/// OneMax: the number of one bits, to maximise.
///
/// The candidate is a string of `bits` bits packed into `u64` words, least significant bit
/// first, with the padding bits of the last word zero (as `animat_genomes::BitString` keeps them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct OneMax {
    /// Length of the bit string.
    pub bits: usize,
}

impl OneMax {
    /// OneMax over `bits` bits.
    pub fn new(bits: usize) -> Self {
        Self { bits }
    }
}

impl Arena<[u64]> for OneMax {
    #[inline]
    fn evaluate<R: Rng + ?Sized>(&self, words: &[u64], _rng: &mut R) -> Result<f64, ArenaError> {
        if words.len() != self.bits.div_ceil(64) {
            return Err(ArenaError::Candidate(format!(
                "{} words for a {}-bit OneMax",
                words.len(),
                self.bits
            )));
        }
        Ok(words.iter().map(|w| w.count_ones()).sum::<u32>() as f64)
    }
}

/// Rastrigin: `f(x) = 10 n + sum(x_i^2 - 10 cos(2 pi x_i))`, to minimise; the box is
/// `[-5.12, 5.12]^n` and the minimum is `f(0) = 0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rastrigin {
    /// Dimension `n`.
    pub dims: usize,
}

impl Rastrigin {
    /// The search box of every coordinate.
    pub const BOX: (f64, f64) = (-5.12, 5.12);

    /// Rastrigin in `dims` dimensions.
    pub fn new(dims: usize) -> Self {
        Self { dims }
    }
}

impl Arena<[f64]> for Rastrigin {
    #[inline]
    fn evaluate<R: Rng + ?Sized>(&self, x: &[f64], _rng: &mut R) -> Result<f64, ArenaError> {
        if x.len() != self.dims {
            return Err(ArenaError::Candidate(format!(
                "{} values for a {}-dimensional Rastrigin",
                x.len(),
                self.dims
            )));
        }
        let tau = std::f64::consts::TAU;
        Ok(10.0 * self.dims as f64
            + x.iter()
                .map(|&v| v * v - 10.0 * (tau * v).cos())
                .sum::<f64>())
    }

    fn lower_is_better(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn definitions() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(0);
        assert_eq!(OneMax::new(70).evaluate(&[u64::MAX, 0b101][..], &mut rng), Ok(66.0));
        assert!(OneMax::new(70).evaluate(&[0][..], &mut rng).is_err());
        // Each coordinate at an integer k contributes k^2 (cos = 1 cancels the 10).
        let f = Rastrigin::new(2).evaluate(&[1.0, -2.0][..], &mut rng).unwrap();
        assert!((f - 5.0).abs() < 1e-12);
        // At 0.5 the cosine is -1: 0.25 + 10 + 10 per coordinate.
        let f = Rastrigin::new(1).evaluate(&[0.5][..], &mut rng).unwrap();
        assert!((f - 20.25).abs() < 1e-12);
        assert!(Rastrigin::new(1).lower_is_better());
    }
}
