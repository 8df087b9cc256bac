use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::{BitString, Bounds, GenomeError, RealVector, check_probability};

/// Changes a genome in place.
pub trait Mutation<G> {
    /// Mutates `g` in place.
    fn mutate<R: Rng + ?Sized>(&self, g: &mut G, rng: &mut R);
}

/// Independent Bernoulli(`p`) trials over `0..n` by geometric skipping, with `ln(1 - p)`
/// computed once: what [`BitFlip`] and [`Gaussian`] draw per genome, prepared once per operator
/// so that a mutation costs one logarithm per chosen gene (and one more to end).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BernoulliSkip {
    p: f64,
    ln_q: f64,
}

impl BernoulliSkip {
    /// Trials of probability `p` (at most 0: none chosen; at least 1: all chosen).
    pub fn new(p: f64) -> Self {
        Self {
            p,
            ln_q: (-p).ln_1p(),
        }
    }

    /// Calls `f(i, rng)` for each index of `0..n` chosen independently with probability `p`.
    #[inline]
    pub fn for_each<R: Rng + ?Sized>(
        &self,
        n: usize,
        rng: &mut R,
        mut f: impl FnMut(usize, &mut R),
    ) {
        let p = self.p;
        if p <= 0.0 || n == 0 {
            return;
        }
        if p >= 1.0 {
            for i in 0..n {
                f(i, rng);
            }
            return;
        }
        let mut i = 0usize;
        loop {
            // U in (0, 1]; gap = floor(ln U / ln(1-p)) ~ Geometric(p) (failures before a success).
            // The ratio is >= 0 (or -0), so floor(x) >= m <=> x >= m for the integer m, and
            // floor is the truncation of `as`: no call to floor.
            let u = 1.0 - rng.random::<f64>();
            let gap = u.ln() / self.ln_q;
            if gap >= (n - i) as f64 {
                return;
            }
            i += gap as usize;
            f(i, rng);
            i += 1;
            if i >= n {
                return;
            }
        }
    }
}

/// Flips every bit independently with probability `rate` (DEAP's `mutFlipBit`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BitFlip {
    /// Per-bit flip probability.
    pub rate: f64,
}

impl BitFlip {
    /// Bit flip with per-bit probability `rate`; panics on a rate outside `[0, 1]` (use
    /// [`BitFlip::checked`] for user input).
    pub fn new(rate: f64) -> Self {
        Self::checked(rate).expect("bit-flip rate in [0, 1]")
    }

    /// Bit flip with per-bit probability `rate`, refusing a rate outside `[0, 1]`.
    pub fn checked(rate: f64) -> Result<Self, GenomeError> {
        Ok(Self {
            rate: check_probability("rate", rate)?,
        })
    }
}

impl BitFlip {
    /// [`Mutation::mutate`] with the trials prepared once (`skip` must be
    /// `BernoulliSkip::new(self.rate)`; the result is the same).
    #[inline]
    pub fn mutate_with<R: Rng + ?Sized>(
        &self,
        skip: &BernoulliSkip,
        g: &mut BitString,
        rng: &mut R,
    ) {
        skip.for_each(g.len(), rng, |i, _| g.flip(i));
    }
}

impl Mutation<BitString> for BitFlip {
    fn mutate<R: Rng + ?Sized>(&self, g: &mut BitString, rng: &mut R) {
        self.mutate_with(&BernoulliSkip::new(self.rate), g, rng);
    }
}

/// Adds `N(0, sigma^2)` to each gene independently with probability `rate`, then clips to
/// `bounds` when given (DEAP's `mutGaussian` with a clipping decorator).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gaussian {
    /// Standard deviation of the perturbation.
    pub sigma: f64,
    /// Per-gene mutation probability.
    pub rate: f64,
    /// Box to clip the mutated genes into.
    #[serde(default)]
    pub bounds: Option<Bounds>,
}

impl Gaussian {
    /// Gaussian mutation; refuses a negative or non-finite `sigma` or a rate outside `[0, 1]`.
    pub fn new(sigma: f64, rate: f64, bounds: Option<Bounds>) -> Result<Self, GenomeError> {
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(GenomeError::OutOfRange {
                name: "sigma",
                value: sigma.to_string(),
                expected: "a finite number >= 0",
            });
        }
        Ok(Self {
            sigma,
            rate: check_probability("rate", rate)?,
            bounds,
        })
    }
}

impl Gaussian {
    /// [`Mutation::mutate`] with the trials prepared once (`skip` must be
    /// `BernoulliSkip::new(self.rate)`; the result is the same).
    #[inline]
    pub fn mutate_with<R: Rng + ?Sized>(
        &self,
        skip: &BernoulliSkip,
        g: &mut RealVector,
        rng: &mut R,
    ) {
        let values = &mut g.values;
        skip.for_each(values.len(), rng, |i, rng| {
            let z: f64 = StandardNormal.sample(rng);
            let x = values[i] + self.sigma * z;
            values[i] = match self.bounds {
                Some(b) => b.clip(x),
                None => x,
            };
        });
    }
}

impl Mutation<RealVector> for Gaussian {
    fn mutate<R: Rng + ?Sized>(&self, g: &mut RealVector, rng: &mut R) {
        self.mutate_with(&BernoulliSkip::new(self.rate), g, rng);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn bernoulli_skipping_has_the_right_rate_per_position() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let n = 50;
        let trials = 40_000;
        let mut hits = vec![0u32; n];
        for _ in 0..trials {
            BernoulliSkip::new(0.1).for_each(n, &mut rng, |i, _| hits[i] += 1);
        }
        for (i, &h) in hits.iter().enumerate() {
            let f = h as f64 / trials as f64;
            assert!((f - 0.1).abs() < 0.006, "position {i}: rate {f}");
        }
    }

    #[test]
    fn bit_flip_extremes() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
        let mut g = BitString::zeros(77);
        BitFlip::new(1.0).mutate(&mut g, &mut rng);
        assert_eq!(g.count_ones(), 77);
        BitFlip::new(0.0).mutate(&mut g, &mut rng);
        assert_eq!(g.count_ones(), 77);
        assert!(BitFlip::checked(1.5).is_err());
        assert!(BitFlip::checked(f64::NAN).is_err());
    }

    #[test]
    fn gaussian_clips() {
        let b = Bounds::new(-1.0, 1.0).unwrap();
        let m = Gaussian::new(10.0, 1.0, Some(b)).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let mut g = RealVector {
            values: vec![0.0; 100],
        };
        m.mutate(&mut g, &mut rng);
        assert!(g.values.iter().all(|x| (-1.0..=1.0).contains(x)));
        assert!(g.values.iter().any(|&x| x == 1.0 || x == -1.0));
    }
}
