//! How islands talk: one collective operation, the all-gather, behind [`Transport`].
//!
//! Everything the islands agree on (migrants, the stop decision, when to checkpoint, where a
//! resume continues, the final summary) is one [`Transport::all_gather`] of bytes: every island's
//! bytes, in island order, to everyone. The threads transport runs every island in one process,
//! so its all-gather is the identity; the MPI transport (`islands::mpi`, with the `mpi`
//! feature) runs one island per rank and gathers with `MPI_Allgatherv`. Since the bytes are the
//! same, so are the results.

use std::ops::Range;

use crate::Result;

/// The islands of a run and how their bytes reach each other.
pub trait Transport {
    /// Islands in the archipelago.
    fn count(&self) -> usize;
    /// The islands this process runs (ascending).
    fn local(&self) -> Range<usize>;
    /// Every island's bytes, in island order: `local` holds the bytes of this process's islands
    /// (in the order of [`Transport::local`]). A collective: every process calls it at the same
    /// point of the run.
    fn all_gather(&self, local: Vec<Vec<u8>>) -> Result<Vec<Vec<u8>>>;
    /// How the islands were started, for messages (`"the threads transport runs 4 islands"`).
    fn describe(&self) -> String;
}

/// Every island in this process, stepped on the rayon pool.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Threads {
    count: usize,
}

impl Threads {
    /// `count` islands in this process.
    pub fn new(count: usize) -> Self {
        Self { count }
    }
}

impl Transport for Threads {
    fn count(&self) -> usize {
        self.count
    }
    fn local(&self) -> Range<usize> {
        0..self.count
    }
    fn all_gather(&self, local: Vec<Vec<u8>>) -> Result<Vec<Vec<u8>>> {
        Ok(local)
    }
    fn describe(&self) -> String {
        format!("the threads transport runs {} islands", self.count)
    }
}

/// The most islands the threads transport runs in one process: each island keeps its log file
/// open and is stepped on the same cores (more run under `mpirun`, one island per rank).
pub const MAX_THREAD_ISLANDS: usize = 256;

/// The environment variables by which a launcher says it started this process: OpenMPI's
/// and PMI's world size, and PMIx's rank (PMIx keeps the size out of the environment).
const LAUNCHER: [&str; 3] = ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"];

/// Whether a launcher (`mpirun`, `mpiexec`, `srun`) started this process, by its environment
/// (whatever the number of ranks): the one detector of launchers.
#[cfg_attr(not(feature = "mpi"), allow(dead_code))]
pub(crate) fn launched() -> bool {
    launched_in(|v| std::env::var(v).ok())
}

fn launched_in(env: impl Fn(&str) -> Option<String>) -> bool {
    LAUNCHER.iter().any(|v| env(v).is_some())
}

/// The ranks by the environment `env`: the world size OpenMPI or PMI gives; under a
/// launcher that only tells the rank (PMIx), at least that rank + 1 (so a rank above 0 knows
/// that there are several, and rank 0 counts itself alone); 1 without a launcher.
pub(crate) fn ranks_in(env: impl Fn(&str) -> Option<String>) -> usize {
    let number = |v: &str| env(v)?.parse::<usize>().ok();
    let [ompi, pmi, pmix] = LAUNCHER;
    number(ompi)
        .or_else(|| number(pmi))
        .or_else(|| number(pmix).map(|r| r + 1))
        .unwrap_or(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&str, &str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |v| vars.iter().find(|p| p.0 == v).map(|p| p.1.to_string())
    }

    #[test]
    fn every_launcher_is_detected_and_its_ranks_counted() {
        assert!(!launched_in(env(&[])));
        assert_eq!(ranks_in(env(&[])), 1);
        assert!(launched_in(env(&[("OMPI_COMM_WORLD_SIZE", "4")])));
        let ompi = [("OMPI_COMM_WORLD_SIZE", "4"), ("PMIX_RANK", "0")];
        assert_eq!(ranks_in(env(&ompi)), 4);
        assert_eq!(ranks_in(env(&[("PMI_SIZE", "3")])), 3);
        // A PMIx-only launcher: detected, and a rank above 0 sees several ranks.
        assert!(launched_in(env(&[("PMIX_RANK", "0")])));
        assert_eq!(ranks_in(env(&[("PMIX_RANK", "0")])), 1);
        assert_eq!(ranks_in(env(&[("PMIX_RANK", "2")])), 3);
    }
}
