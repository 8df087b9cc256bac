//! # animat-genomes
//!
//! Heritable encodings and the operators that breed them. A genome knows nothing of arenas or of
//! fuzzy logic: it is data plus the variation operators that act on it.
//!
//! * [`Genome`]: the bound every encoding meets (`Clone + Send + Sync + serde`), with a
//!   [`Genome::phenotype`] view that an arena evaluates.
//! * Encodings: [`BitString`] (bits packed into `u64` words), [`RealVector`] (with [`Bounds`]),
//!   and fuzzy rules as integer fields ([`FuzzyRule`]) in variable-length [`RuleSet`]s.
//! * Operators as values: [`Selection`] ([`Tournament`], [`Rank`], [`Roulette`], [`Proportional`]),
//!   [`Crossover`] ([`OnePoint`], [`TwoPoint`], [`Uniform`], [`SbxBounded`]) and [`Mutation`]
//!   ([`BitFlip`], [`Gaussian`], [`Polynomial`]). Every stochastic function takes its generator explicitly.
//! * [`Population`]: genomes with their scores, and per-generation [`Stats`].
//!
//! ```
//! use animat_genomes::{BitFlip, BitString, Crossover, Mutation, OnePoint};
//! use rand::SeedableRng;
//! use rand_xoshiro::Xoshiro256PlusPlus;
//!
//! let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
//! let mut a = BitString::random(100, &mut rng);
//! let mut b = BitString::zeros(100);
//! OnePoint.crossover(&mut a, &mut b, &mut rng);
//! BitFlip::new(0.01).mutate(&mut a, &mut rng);
//! assert_eq!(a.len(), 100);
//! ```

mod bits;
mod crossover;
mod exp_log;
mod mutation;
mod population;
mod real;
mod rules;
mod selection;

pub use bits::BitString;
pub use crossover::{Crossover, OnePoint, SbxBounded, TwoPoint, Uniform};
pub use mutation::{BernoulliSkip, BitFlip, Gaussian, Mutation, Polynomial};
pub use population::{Objective, Population, Stats};
pub use real::{Bounds, RealVector};
pub use rules::{FuzzyRule, RuleCrossover, RuleMutation, RuleSet, RuleSetShape, RuleShape};
pub use selection::{Proportional, Rank, Roulette, Selection, Tournament};

/// `e^x` with glibc's bits on any machine (the port SBX uses; the platform's `exp` for
/// `|x| >= 512`, infinities and NaN): for evolvers whose results must not depend on the C library
/// or the CPU.
pub fn exp(x: f64) -> f64 {
    let mut out = [0.0];
    exp_log::exp_lanes(&[x], &mut out);
    out[0]
}

/// `ln x` with glibc's bits on any machine (the port SBX uses).
pub fn ln(x: f64) -> f64 {
    let mut out = [0.0];
    exp_log::ln_lanes(&[x], &mut out);
    out[0]
}

use serde::Serialize;
use serde::de::DeserializeOwned;

/// A heritable encoding.
///
/// A genome is plain data: it can be cloned, sent between threads and serialized into a
/// checkpoint. Variation happens through operator values ([`Mutation`], [`Crossover`]) so that one
/// genome can be bred in several ways; fitness is never a method of the genome (the problem's data
/// lives in the arena, not in every individual).
///
/// [`Genome::phenotype`] is the view an arena evaluates: a bit string shows its packed words, a
/// real vector its values, and a custom genome usually shows itself.
pub trait Genome:
    Clone + Send + Sync + Serialize + DeserializeOwned + std::fmt::Debug + 'static
{
    /// What an arena sees of this genome.
    type Phenotype: ?Sized;
    /// The view of this genome that an arena evaluates.
    fn phenotype(&self) -> &Self::Phenotype;
    /// The genome's size where it varies (rules in a rule set), for logs; `None` otherwise.
    fn size(&self) -> Option<usize> {
        None
    }
}

/// Errors from building operators or genomes with invalid parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GenomeError {
    /// A parameter is outside its valid range.
    #[error("parameter `{name}` = {value} is out of range: {expected}")]
    OutOfRange {
        /// The parameter's name.
        name: &'static str,
        /// The offending value, as text.
        value: String,
        /// What would have been accepted.
        expected: &'static str,
    },
}

/// Checks that a probability lies in `[0, 1]` (and is not NaN).
pub(crate) fn check_probability(name: &'static str, p: f64) -> Result<f64, GenomeError> {
    if (0.0..=1.0).contains(&p) {
        Ok(p)
    } else {
        Err(GenomeError::OutOfRange {
            name,
            value: p.to_string(),
            expected: "a probability in [0, 1]",
        })
    }
}

/// Checks that a distribution index (SBX's, polynomial mutation's) is a finite number > 0.
pub(crate) fn check_eta(eta: f64) -> Result<f64, GenomeError> {
    if eta.is_finite() && eta > 0.0 {
        Ok(eta)
    } else {
        Err(GenomeError::OutOfRange {
            name: "eta",
            value: eta.to_string(),
            expected: "a finite number > 0",
        })
    }
}
