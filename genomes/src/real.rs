use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::{Genome, GenomeError};

/// A closed box `[low, high]` shared by every gene of a [`RealVector`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    /// Lower bound (inclusive).
    pub low: f64,
    /// Upper bound (inclusive).
    pub high: f64,
}

impl Bounds {
    /// A box `[low, high]`; refuses NaN, infinite or inverted bounds.
    pub fn new(low: f64, high: f64) -> Result<Self, GenomeError> {
        if !(low.is_finite() && high.is_finite() && low < high) {
            return Err(GenomeError::OutOfRange {
                name: "bounds",
                value: format!("[{low}, {high}]"),
                expected: "finite bounds with low < high",
            });
        }
        Ok(Self { low, high })
    }

    /// Clips `x` into the box.
    #[inline]
    pub fn clip(&self, x: f64) -> f64 {
        x.clamp(self.low, self.high)
    }
}

/// A vector of real genes.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct RealVector {
    /// The genes.
    pub values: Vec<f64>,
}

/// `clone_from` reuses the target's buffer (the GA copies parents into last generation's
/// genomes this way, allocating nothing).
impl Clone for RealVector {
    fn clone(&self) -> Self {
        Self {
            values: self.values.clone(),
        }
    }
    fn clone_from(&mut self, source: &Self) {
        self.values.clone_from(&source.values);
    }
}

impl RealVector {
    /// `n` genes drawn uniformly in `bounds`.
    pub fn random<R: Rng + ?Sized>(n: usize, bounds: Bounds, rng: &mut R) -> Self {
        Self {
            values: (0..n)
                .map(|_| bounds.low + (bounds.high - bounds.low) * rng.random::<f64>())
                .collect(),
        }
    }

    /// Number of genes.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// True when there are no genes.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

impl Genome for RealVector {
    type Phenotype = [f64];
    fn phenotype(&self) -> &[f64] {
        &self.values
    }
}
