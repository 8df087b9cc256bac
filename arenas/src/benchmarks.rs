//! The baselines' GA benchmark functions (the workloads docs/benchmarks.md compares).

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
        dims_match(x, self.dims, "Rastrigin")?;
        Ok(10.0 * self.dims as f64 + rastrigin_sum(x))
    }

    fn lower_is_better(&self) -> bool {
        true
    }
}

/// The sphere: `f(x) = sum(x_i^2)`, to minimise; the minimum is `f(0) = 0`. Its box (for
/// evolvers that draw the initial population from one) is `[-5.12, 5.12]^n`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Sphere {
    /// Dimension `n`.
    pub dims: usize,
}

impl Sphere {
    /// The search box of every coordinate.
    pub const BOX: (f64, f64) = (-5.12, 5.12);

    /// The sphere in `dims` dimensions.
    pub fn new(dims: usize) -> Self {
        Self { dims }
    }
}

impl Arena<[f64]> for Sphere {
    #[inline]
    fn evaluate<R: Rng + ?Sized>(&self, x: &[f64], _rng: &mut R) -> Result<f64, ArenaError> {
        dims_match(x, self.dims, "sphere")?;
        Ok(x.iter().map(|v| v * v).sum())
    }

    fn lower_is_better(&self) -> bool {
        true
    }
}

/// Rosenbrock's valley: `f(x) = sum_{i<n} 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2`, to minimise; the
/// minimum is `f(1, ..., 1) = 0`. Its box is `[-2.048, 2.048]^n` (De Jong's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rosenbrock {
    /// Dimension `n` (at least 2).
    pub dims: usize,
}

impl Rosenbrock {
    /// The search box of every coordinate.
    pub const BOX: (f64, f64) = (-2.048, 2.048);

    /// Rosenbrock's function in `dims` dimensions.
    pub fn new(dims: usize) -> Self {
        Self { dims }
    }
}

impl Arena<[f64]> for Rosenbrock {
    #[inline]
    fn evaluate<R: Rng + ?Sized>(&self, x: &[f64], _rng: &mut R) -> Result<f64, ArenaError> {
        dims_match(x, self.dims, "Rosenbrock")?;
        Ok(x.windows(2)
            .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
            .sum())
    }

    fn lower_is_better(&self) -> bool {
        true
    }
}

/// Refuses a candidate whose length is not the function's dimension.
fn dims_match(x: &[f64], dims: usize, name: &str) -> Result<(), ArenaError> {
    if x.len() == dims {
        Ok(())
    } else {
        Err(ArenaError::Candidate(format!(
            "{} values for a {dims}-dimensional {name}",
            x.len()
        )))
    }
}

/// `sum(x_i^2 - 10 cos(2 pi x_i))`, added from the first term to the last (the order of the plain
/// loop, so the same bits): the terms are computed [`LANES`] at a time by a branch-free kernel the
/// compiler vectorises, and only the additions run one by one.
///
/// Compiled twice: for the baseline x86-64 (SSE2 pairs) and for AVX2 (fours), chosen once at run
/// time by the CPU (the `multiversion` crate). Both run the same IEEE operations in the same order
/// (no fused multiply-add: Rust never contracts), so the bits are the same on every machine;
/// a test compares them.
#[multiversion::multiversion(targets("x86_64+avx2"))]
pub fn rastrigin_sum(x: &[f64]) -> f64 {
    rastrigin_sum_lanes(x)
}

/// [`rastrigin_sum`] for whatever target features the caller was compiled with.
#[inline(always)]
fn rastrigin_sum_lanes(x: &[f64]) -> f64 {
    // -0.0, as `Iterator::sum` starts (the sum of nothing is -0.0 there too).
    let mut sum = -0.0;
    let mut chunks = x.chunks_exact(LANES);
    for c in &mut chunks {
        let c: &[f64; LANES] = c.try_into().expect("chunks_exact");
        for t in rastrigin_terms(c) {
            sum += t;
        }
    }
    let rest = chunks.remainder();
    let mut pad = [0.0; LANES];
    pad[..rest.len()].copy_from_slice(rest);
    for &t in &rastrigin_terms(&pad)[..rest.len()] {
        sum += t;
    }
    sum
}

/// Terms per call of the vectorised Rastrigin kernel: 16, so that the Horner chains of the
/// cosine's polynomial are eight SSE2 pairs in flight (with 8 the chains' latency, not the
/// arithmetic, bounded the kernel).
pub const LANES: usize = 16;

/// `x_i^2 - 10 cos(2 pi x_i)` for `LANES` values; the chunk of huge values (never in the box)
/// goes through the scalar [`cos_2pi`].
#[inline(always)]
fn rastrigin_terms(x: &[f64; LANES]) -> [f64; LANES] {
    let mut t = [0.0; LANES];
    // Every lane tested, without a jump per lane (`all` stops at the first false one, a compare
    // and branch each), so the test is a few vector compares.
    if x.iter()
        .fold(true, |all, v| all & (v.abs() < ROUND_TRICK_LIMIT))
    {
        let c = cos_2pi_lanes(x);
        for i in 0..LANES {
            t[i] = x[i] * x[i] - 10.0 * c[i];
        }
    } else {
        for i in 0..LANES {
            t[i] = x[i] * x[i] - 10.0 * cos_2pi(x[i]);
        }
    }
    t
}

/// [`cos_2pi_reduced`] of `LANES` values, the same operations on each, but with the polynomial's
/// Horner steps taken across the lanes (coefficient by coefficient), so that `LANES` independent
/// chains are in flight: one value's chain is a latency-bound sequence of 22 dependent
/// operations, and the lanes of one step are independent.
#[inline(always)]
fn cos_2pi_lanes(x: &[f64; LANES]) -> [f64; LANES] {
    let mut z = [0.0; LANES];
    let mut flip = [false; LANES];
    for i in 0..LANES {
        let nearest = (x[i] + SHIFT) - SHIFT;
        let s = (x[i] - nearest).abs();
        flip[i] = s > 0.25;
        let t = if flip[i] { 0.5 - s } else { s };
        let y = std::f64::consts::TAU * t;
        z[i] = y * y;
    }
    let mut p = [COS_TAYLOR[11]; LANES];
    for &c in COS_TAYLOR[..11].iter().rev() {
        for i in 0..LANES {
            p[i] = p[i] * z[i] + c;
        }
    }
    for i in 0..LANES {
        if flip[i] {
            p[i] = -p[i];
        }
    }
    p
}

/// Below this magnitude the 1.5 * 2^52 trick rounds exactly to the nearest integer.
const ROUND_TRICK_LIMIT: f64 = 4.0e15;

/// 1.5 * 2^52: `(x + SHIFT) - SHIFT` is `x` rounded to the nearest integer (exact for
/// `|x| < 2^51`).
const SHIFT: f64 = 6_755_399_441_055_744.0;

/// `cos(2 pi x)`, as accurate as libm's cosine of an exactly reduced argument (within 1e-15,
/// pinned by a test) and several times faster on the hot path of Rastrigin.
///
/// The period is removed exactly (`x - round(x)` has no rounding error), the rest is folded into
/// `[0, 1/4]` by symmetry without branches, and an even Taylor polynomial of degree 22 finishes
/// it; its truncation error there is below 1e-19.
#[inline]
pub fn cos_2pi(x: f64) -> f64 {
    if x.abs() < ROUND_TRICK_LIMIT {
        cos_2pi_reduced(x)
    } else {
        // Huge periods of a function that is only ever used in [-5.12, 5.12].
        cos_2pi_of_offset((x - x.round()).abs())
    }
}

/// [`cos_2pi`] for `|x| < 4e15`, without a branch (so that loops over it vectorise).
#[inline(always)]
fn cos_2pi_reduced(x: f64) -> f64 {
    let nearest = (x + SHIFT) - SHIFT;
    cos_2pi_of_offset((x - nearest).abs()) // [0, 1/2], exact
}

/// `cos(2 pi s)` for `s` in `[0, 1/2]`.
#[inline(always)]
fn cos_2pi_of_offset(s: f64) -> f64 {
    use std::f64::consts::TAU;
    // cos(2 pi s) = -cos(2 pi (1/2 - s)): fold into t in [0, 1/4].
    let flip = s > 0.25;
    let t = if flip { 0.5 - s } else { s };
    let y = TAU * t;
    let z = y * y;
    let mut p = COS_TAYLOR[11];
    for &c in COS_TAYLOR[..11].iter().rev() {
        p = p * z + c;
    }
    if flip { -p } else { p }
}

/// The even Taylor coefficients of the cosine, `(-1)^k / (2k)!` for `k` in `0..12`.
const COS_TAYLOR: [f64; 12] = [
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

    /// On a machine with AVX2 this compares the AVX2 build of the kernel with the baseline
    /// build's scalar loop.
    #[test]
    fn vectorised_sum_is_the_plain_loop_to_the_bit() {
        use rand::RngExt;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(4);
        for n in [0, 1, 7, 8, 9, 15, 16, 17, 30, 100] {
            for _ in 0..50 {
                let mut x: Vec<f64> = (0..n).map(|_| rng.random_range(-5.12..5.12)).collect();
                if n == 9 {
                    x[3] = 1e16 + 0.5; // a huge value takes the scalar path
                }
                let plain = x.iter().map(|&v| v * v - 10.0 * cos_2pi(v)).sum::<f64>();
                assert_eq!(rastrigin_sum(&x).to_bits(), plain.to_bits(), "n = {n}");
            }
        }
    }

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
