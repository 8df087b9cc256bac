//! # animat
//!
//! A framework for evolving and teaching fuzzy controllers: generic genomes and populations,
//! a reproducible parallel executor with checkpoints, and a fuzzy inference engine that agrees
//! with fuzzylite.
//!
//! * [`Evolver`]: one generation (or trial) at a time; [`Ga`] is the generational GA.
//! * [`Executor`]: the loop, termination, [`observe`]rs (JSONL log, progress bar) and
//!   [`checkpoint`]s; [`State`] is everything a run needs to continue, bit for bit.
//! * [`fuzzy`]: Mamdani and TSK systems, membership functions, norms, defuzzifiers, and the
//!   `.fis`, FLL and FCL formats.
//! * [`tsk`]: TSK neuro-fuzzy identification (subtractive clustering, hybrid learning, VAF).
//! * [`experiment`]: TOML experiment files as the command line runs them; [`system`]: the
//!   systems they choose from (one module each, listed in [`system::SYSTEMS`]).
//!
//! ```
//! use animat::prelude::*;
//!
//! // OneMax on 64 bits, the peers' GA: tournaments of 3, one-point crossover, bit flips.
//! let ga = Ga::new(
//!     GaParams { population: 30, ..GaParams::default() },
//!     OneMax::new(64),
//!     Operators {
//!         init: |r: &mut MasterRng| BitString::random(64, r),
//!         crossover: OnePoint,
//!         mutation: BitFlip::new(1.0 / 64.0),
//!     },
//! )?;
//! let mut exec = Executor::new(ga)
//!     .terminate(Termination { generations: Some(40), target: None })
//!     .keep_history();
//! let state = exec.run(exec.init(7, "")?)?;
//! assert_eq!(exec.history().len(), 41);
//! assert!(state.best_score() >= 50.0);
//! # Ok::<(), animat::Error>(())
//! ```

pub mod bench;
pub mod checkpoint;
pub mod compare;
pub mod error;
pub mod evolve;
pub mod executor;
pub mod experiment;
pub mod fcs;
pub mod fuzzy;
pub mod islands;
pub mod learn;
pub mod limits;
pub mod observe;
pub mod plot;
pub mod rng;
pub mod run;
pub mod sweep;
pub mod system;
pub mod tsk;

pub use error::{Error, Result};
pub use evolve::{Breeder, Evolver, Ga, GaParams, Operators, Report};
pub use executor::{Best, Checkpointing, Executor, Record, State, Stopped, Termination};

/// The arena crate, re-exported.
pub use animat_arenas as arenas;
/// The genome crate, re-exported.
pub use animat_genomes as genomes;

/// Everything a custom experiment needs: `use animat::prelude::*;`.
pub mod prelude {
    pub use crate::checkpoint::CheckpointPolicy;
    pub use crate::evolve::{Breeder, Evolver, Ga, GaParams, Operators, Report, Select};
    pub use crate::executor::{Best, Checkpointing, Executor, Record, State, Stopped, Termination};
    pub use crate::fuzzy::{FuzzySystem, Mf};
    pub use crate::observe::{JsonlLog, Mode, Observer, Progress, When};
    pub use crate::rng::{MasterRng, WorkerRng};
    pub use crate::{Error, Result};
    pub use animat_arenas::{Arena, ArenaError, Environment, OneMax, Rastrigin, Step};
    pub use animat_genomes::{
        BitFlip, BitString, Bounds, Crossover, Gaussian, Genome, Mutation, Objective, OnePoint,
        Population, Rank, RealVector, Roulette, SbxBounded, Selection, Stats, Tournament, TwoPoint,
        Uniform,
    };
    pub use rand::{Rng, RngExt, SeedableRng};
}

/// The README's examples, compiled and run as doctests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
