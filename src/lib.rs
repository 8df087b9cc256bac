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
//! * [`system`]: the systems an experiment file chooses from, one module each;
//!   [`driver`]: experiment files, the [`Registry`](driver::Registry) of systems, run folders,
//!   run/resume/inspect/plot, many seeds, compare, bench, identify and islands.
//!
//! ```
//! use animat::prelude::*;
//!
//! // OneMax on 64 bits, the baselines' GA: tournaments of 3, one-point crossover, bit flips.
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

// The crate is in four layers, each importing only from the layers below it (a test in
// tests/layers.rs keeps it so): core, systems, driver, and the command line (src/main.rs).

// Core: knows no experiment file and no run folder.
pub mod checkpoint;
pub mod config;
pub mod error;
pub mod evolve;
pub mod executor;
pub mod fcs;
pub mod fuzzy;
pub mod learn;
pub mod limits;
pub mod observe;
pub mod plot;
pub mod rng;
pub mod stats;
pub mod tsk;

// Systems: one module each, configuration -> evolver.
pub mod system;

// Driver: experiment files, the registry, run folders, and the commands on them.
pub mod driver;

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

/// The README's and the documentation's examples, compiled and run as doctests.
#[cfg(doctest)]
mod doc_examples {
    macro_rules! pages {
        ($($name:ident = $file:literal),* $(,)?) => {
            $(
                #[doc = include_str!(concat!("../", $file))]
                pub struct $name;
            )*
        };
    }
    pages! {
        Readme = "README.md",
        GettingStarted = "docs/getting-started.md",
        ExperimentFiles = "docs/experiment-files.md",
        CommandLine = "docs/command-line.md",
        Runs = "docs/runs.md",
        Islands = "docs/islands.md",
        Extending = "docs/extending.md",
        Fuzzy = "docs/fuzzy.md",
        Benchmarks = "docs/benchmarks.md",
        Limitations = "docs/limitations.md",
    }
}
