//! The GA benchmark OneMax, exactly the baselines' workload; Rastrigin, the sphere and
//! Rosenbrock's valley (by the GA, CMA-ES or DE) are in [`real`](super::real).

use animat_arenas::OneMax;
use serde::{Deserialize, Serialize};

use super::ga::{BitBreeder, Family, GaSpec};
use super::{BenchCase, Cost, PerRun, System, Work};
use crate::config::Src;
use crate::evolve::Ga;
use crate::{Result, limits};

/// `[problem]` of OneMax.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OneMaxProblem {
    /// `"onemax"`.
    #[serde(rename = "type")]
    pub kind: String,
    /// String length.
    pub bits: usize,
}

/// The tables of a OneMax experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OneMaxConfig {
    /// `[problem] type = "onemax"`, `bits`.
    pub problem: OneMaxProblem,
    /// The GA.
    pub ga: GaSpec,
}

/// The generational GA maximising the ones of a bit string.
#[derive(Debug)]
pub struct OneMaxGa;

impl System for OneMaxGa {
    const KIND: &'static str = "onemax";
    const ABOUT: &'static str = "the GA on OneMax (`bits`), [ga]";
    type Config = OneMaxConfig;
    type Evolver = Ga<OneMax, BitBreeder>;

    fn check(c: &OneMaxConfig, src: &Src<'_>) -> Result<()> {
        let bits = c.problem.bits;
        if !(2..=limits::BITS).contains(&bits) {
            return Err(src.field(
                "problem",
                "bits",
                bits,
                &format!("from 2 to {}", limits::BITS),
            ));
        }
        // Checked before the GA's table so that the memory estimate never overflows.
        c.ga.check(Family::Bits, src)?;
        if limits::population_bytes(c.ga.population, bits.div_ceil(64) as u128 * 8).is_none() {
            return Err(src.field(
                "ga",
                "population",
                c.ga.population,
                &format!(
                    "{} strings of {bits} bits need about {}, more than the {} allowed",
                    c.ga.population,
                    limits::bytes(3 * c.ga.population as u128 * bits.div_ceil(8) as u128),
                    limits::bytes(limits::POPULATION_BYTES)
                ),
            ));
        }
        Ok(())
    }

    fn migration() -> Option<crate::evolve::Migration<Self::Evolver>> {
        Some(crate::evolve::Migration::of())
    }

    fn cost(c: &OneMaxConfig) -> Result<Cost> {
        let (pop, bits) = (c.ga.population as f64, c.problem.bits as f64);
        Ok(Cost::of(
            &[("ga.population", pop), ("problem.bits", bits)],
            3.0 * pop * (bits / 64.0).ceil() * 8.0,
        ))
    }

    fn evolver(c: &OneMaxConfig) -> Result<Self::Evolver> {
        let breeder = BitBreeder::new(c.problem.bits, &c.ga)?;
        Ga::new(c.ga.params(), OneMax::new(c.problem.bits), breeder)
    }

    fn bench() -> Vec<BenchCase> {
        vec![
            BenchCase {
                name: "onemax-100",
                parallel: true,
                long: false,
                work: Work::Experiment {
                    text: ONEMAX_100.into(),
                    generations: None,
                    files: &[],
                    per_run: PerRun::Generations,
                },
            },
            BenchCase {
                name: "onemax-1000",
                parallel: true,
                long: false,
                work: Work::Experiment {
                    text: ONEMAX_1000.into(),
                    generations: None,
                    files: &[],
                    per_run: PerRun::Generations,
                },
            },
        ]
    }
}

/// The shipped OneMax N = 100 experiment (the baselines' workload).
pub const ONEMAX_100: &str = include_str!("../../experiments/onemax.toml");
/// The shipped OneMax N = 1000 experiment.
pub const ONEMAX_1000: &str = include_str!("../../experiments/onemax-1000.toml");
