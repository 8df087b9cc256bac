//! The driver: experiment files, the registry of systems, run folders and every command that
//! works on them.
//!
//! Everything here takes what it runs from the layers below (a [`System`](crate::system::System)
//! chosen by an experiment, its evolver, the executor): the driver reads the experiment, makes
//! the run folder, runs the executor with its log, checkpoints and pictures, and resumes it.
//! Entry points that read an experiment from a file take a [`Registry`], so a library user's
//! own system gets what a built-in one gets:
//!
//! * [`start`], [`resume`], [`inspect`], [`pictures`]: one run in a run folder;
//! * [`seeds`](fn@seeds): one experiment over many seeds, summarised; [`compare`](compare::compare):
//!   methods over seeds, drawn together;
//! * [`bench`](mod@bench): the one timing loop, over the systems' bench cases; [`sweep`]: the cost of a
//!   generation as the sizes grow;
//! * [`optimize`]: a caller's own function optimised by CMA-ES, DE or the GA, resumable;
//! * [`identify`]: TSK identification from data files; [`islands`]: the island model, over
//!   threads or MPI.

pub mod bench;
pub mod compare;
pub mod experiment;
pub mod fis;
pub mod identify;
pub mod islands;
pub mod optimize;
pub mod registry;
pub mod run;
pub mod seeds;
pub mod sweep;

pub use experiment::Experiment;
pub use registry::Registry;
pub use run::{Inspection, RunOptions, Summary, inspect, pictures, resume, start};
pub use seeds::{SeedsOptions, SeedsSummary, seeds};
