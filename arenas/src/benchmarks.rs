//! The peers' GA benchmark functions (the workloads the README's "Performance" section compares).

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
        Ok(10.0 * self.dims as f64 + x.iter().map(|&v| v * v - 10.0 * cos_2pi(v)).sum::<f64>())
    }

    fn lower_is_better(&self) -> bool {
        true
    }
}

/// `cos(2 pi x)`, as accurate as libm's cosine of an exactly reduced argument (within 1e-15,
/// pinned by a test) and several times faster on the hot path of Rastrigin.
///
/// The period is removed exactly (`x - round(x)` has no rounding error), the rest is folded into
/// `[0, 1/4]` by symmetry without branches, and an even Taylor polynomial of degree 22 finishes
/// it; its truncation error there is below 1e-19.
#[inline]
pub fn cos_2pi(x: f64) -> f64 {
    use std::f64::consts::TAU;
    // Round to nearest by the 1.5 * 2^52 trick (exact for |x| < 2^51; other x are huge periods
    // of a function that is only ever used in [-5.12, 5.12]).
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    let nearest = if x.abs() < 4.0e15 {
        (x + SHIFT) - SHIFT
    } else {
        x.round()
    };
    let s = (x - nearest).abs(); // [0, 1/2], exact
    // cos(2 pi s) = -cos(2 pi (1/2 - s)): fold into t in [0, 1/4].
    let flip = s > 0.25;
    let t = if flip { 0.5 - s } else { s };
    let y = TAU * t;
    let z = y * y;
    const C: [f64; 12] = [
        1.0,
        -1.0 / 2.0,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 20_922_789_888_000.0,
        -1.0 / 6_402_373_705_728_000.0,
        1.0 / 2_432_902_008_176_640_000.0,
        -1.0 / 1_124_000_727_777_607_680_000.0,
    ];
    let mut p = C[11];
    for &c in C[..11].iter().rev() {
        p = p * z + c;
    }
    if flip { -p } else { p }
}

#[cfg(test)]
mod tests {
    #[test]
    fn cos_2pi_agrees_with_libm() {
        let mut worst: f64 = 0.0;
        let n = 200_000;
        for i in 0..=n {
            let x = -6.0 + 12.0 * i as f64 / n as f64;
            let a = super::cos_2pi(x);
            // Reduce the period exactly first, so libm's argument is off by at most pi * 2^-53.
            let b = (std::f64::consts::TAU * (x - x.round())).cos();
            worst = worst.max((a - b).abs());
        }
        assert!(worst < 1e-15, "max |cos_2pi - cos| = {worst:e}");
        for k in -5..=5 {
            assert_eq!(super::cos_2pi(k as f64), 1.0);
            assert_eq!(super::cos_2pi(k as f64 + 0.5), -1.0);
            assert!(super::cos_2pi(k as f64 + 0.25).abs() < 1e-16);
        }
    }

    use super::*;
    use rand::SeedableRng;

    #[test]
    fn definitions() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(0);
        assert_eq!(
            OneMax::new(70).evaluate(&[u64::MAX, 0b101][..], &mut rng),
            Ok(66.0)
        );
        assert!(OneMax::new(70).evaluate(&[0][..], &mut rng).is_err());
        // Each coordinate at an integer k contributes k^2 (cos = 1 cancels the 10).
        let f = Rastrigin::new(2)
            .evaluate(&[1.0, -2.0][..], &mut rng)
            .unwrap();
        assert!((f - 5.0).abs() < 1e-12);
        // At 0.5 the cosine is -1: 0.25 + 10 + 10 per coordinate.
        let f = Rastrigin::new(1).evaluate(&[0.5][..], &mut rng).unwrap();
        assert!((f - 20.25).abs() < 1e-12);
        assert!(Rastrigin::new(1).lower_is_better());
    }
}
