//! The MPI transport (cargo feature `mpi`): one island per rank, over rsmpi and OpenMPI.
//!
//! `mpirun -np K animat run FILE.toml --out DIR` starts K ranks; rank r runs island r and the
//! islands' bytes travel by `MPI_Allgatherv` (the byte counts first, by `MPI_Allgather`). The
//! command line starts MPI with [`start`] only when a launcher's environment says it was started
//! by one, so the same binary without `mpirun` runs every island in one process on threads.

use std::ops::Range;

use mpi::datatype::PartitionMut;
use mpi::environment::Universe;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

use super::transport::{Transport, launched_ranks};
use crate::{Error, Result};

/// MPI, started for this process; finalised when dropped (keep it until the end of `main`).
pub struct Started {
    _universe: Universe,
}

/// Starts MPI if the process was started by `mpirun` (the environment says so), with calls
/// from one thread at a time (the run loop runs on a rayon worker). `None` otherwise, or when
/// MPI was already started.
pub fn start() -> Option<Started> {
    if std::env::var_os("OMPI_COMM_WORLD_SIZE").is_none()
        && std::env::var_os("PMI_SIZE").is_none()
        && std::env::var_os("PMIX_RANK").is_none()
    {
        return None;
    }
    let (universe, _) = mpi::initialize_with_threading(mpi::Threading::Serialized)?;
    Some(Started {
        _universe: universe,
    })
}

/// One island per rank of `MPI_COMM_WORLD`.
pub struct Mpi {
    rank: usize,
    size: usize,
}

impl Mpi {
    /// The world communicator, when MPI was started and has more than one rank (one rank runs
    /// its islands on threads).
    pub fn world() -> Option<Self> {
        if !mpi::environment::is_initialized() || mpi::environment::is_finalized() {
            return None;
        }
        let world = SimpleCommunicator::world();
        let (rank, size) = (world.rank() as usize, world.size() as usize);
        (size > 1).then_some(Self { rank, size })
    }
}

impl Transport for Mpi {
    fn count(&self) -> usize {
        self.size
    }
    fn local(&self) -> Range<usize> {
        self.rank..self.rank + 1
    }
    fn all_gather(&self, local: Vec<Vec<u8>>) -> Result<Vec<Vec<u8>>> {
        let world = SimpleCommunicator::world();
        let mine = local.concat();
        let n = i32::try_from(mine.len()).map_err(|_| {
            Error::Other(format!(
                "rank {}: {} bytes to send, more than MPI's 2^31 - 1",
                self.rank,
                mine.len()
            ))
        })?;
        let mut counts = vec![0i32; self.size];
        world.all_gather_into(&n, &mut counts[..]);
        let mut displs = Vec::with_capacity(self.size);
        let mut total = 0i64;
        for &c in &counts {
            displs.push(i32::try_from(total).map_err(|_| {
                Error::Other("the islands' bytes exceed MPI's 2^31 - 1".to_string())
            })?);
            total += i64::from(c);
        }
        let mut buf = vec![0u8; total as usize];
        {
            let mut part = PartitionMut::new(&mut buf[..], &counts[..], &displs[..]);
            world.all_gather_varcount_into(&mine[..], &mut part);
        }
        let mut out = Vec::with_capacity(self.size);
        for (c, d) in counts.iter().zip(&displs) {
            out.push(buf[*d as usize..(*d + *c) as usize].to_vec());
        }
        Ok(out)
    }
    fn describe(&self) -> String {
        format!("mpirun started {} ranks (one island each)", self.size)
    }
}

/// The ranks the launcher says it started (1 without one).
pub fn ranks() -> usize {
    launched_ranks()
}
