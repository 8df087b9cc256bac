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

use super::transport::Transport;
use crate::{Error, Result};

/// MPI, started for this process; finalised when dropped (keep it until the end of `main`).
pub struct Started {
    _universe: Universe,
}

/// Starts MPI if the process was started by `mpirun` (the environment says so), with calls
/// from one thread at a time (the run loop runs on a rayon worker). `None` otherwise, or when
/// MPI was already started; an error when the MPI library provides less than
/// `MPI_THREAD_SERIALIZED` (calls from a thread other than the main one would be unsafe).
pub fn start() -> Result<Option<Started>> {
    if !super::transport::launched() {
        return Ok(None);
    }
    let Some((universe, provided)) = mpi::initialize_with_threading(mpi::Threading::Serialized)
    else {
        return Ok(None);
    };
    check_threading(provided)?;
    Ok(Some(Started {
        _universe: universe,
    }))
}

/// Refuses an MPI threading level below `MPI_THREAD_SERIALIZED`.
fn check_threading(provided: mpi::Threading) -> Result<()> {
    use mpi::Threading::{Multiple, Serialized};
    if matches!(provided, Serialized | Multiple) {
        return Ok(());
    }
    Err(Error::Other(format!(
        "the MPI library provides the threading level {provided:?}, but the islands call MPI \
         from a worker thread and need MPI_THREAD_SERIALIZED or MPI_THREAD_MULTIPLE; use an \
         MPI built with thread support (OpenMPI: --enable-mpi-thread-multiple)"
    )))
}

/// Ends every rank of `MPI_COMM_WORLD` with `code` (`MPI_Abort`): what a rank does after an
/// error when other ranks may be waiting for it in a collective. Returns (doing nothing)
/// when MPI was not started or runs one rank.
pub fn abort_others(code: i32) {
    if Mpi::world().is_some() {
        SimpleCommunicator::world().abort(code);
    }
}

/// One island per rank of `MPI_COMM_WORLD`.
pub(crate) struct Mpi {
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
        // Too many bytes is told to every rank (as the count -1) so that all stop here.
        let n = i32::try_from(mine.len()).unwrap_or(-1);
        let mut counts = vec![0i32; self.size];
        world.all_gather_into(&n, &mut counts[..]);
        let displs = displacements(&counts)?;
        let total: usize = counts.iter().map(|&c| c as usize).sum();
        let mut buf = vec![0u8; total];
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

/// The offset of each rank's bytes in the gathered buffer, from the byte counts of all ranks:
/// an error when a rank had more than 2^31 - 1 bytes (count -1) or all together have (MPI
/// counts and offsets are `i32`). Every rank computes the same answer from the same counts.
fn displacements(counts: &[i32]) -> Result<Vec<i32>> {
    if let Some(r) = counts.iter().position(|&c| c < 0) {
        return Err(Error::Other(format!(
            "islands: rank {r} has more than 2^31 - 1 bytes to send (MPI's limit)"
        )));
    }
    let mut displs = Vec::with_capacity(counts.len());
    let mut total = 0i64;
    for &c in counts {
        displs.push(total);
        total += i64::from(c);
    }
    if total > i64::from(i32::MAX) {
        return Err(Error::Other(format!(
            "islands: the ranks have {total} bytes to send together, more than MPI's 2^31 - 1"
        )));
    }
    Ok(displs.into_iter().map(|d| d as i32).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn displacements_add_up_and_refuse_more_than_i32() {
        assert_eq!(displacements(&[3, 0, 5]).unwrap(), vec![0, 3, 3]);
        let e = displacements(&[i32::MAX, 1]).unwrap_err().to_string();
        assert!(e.contains("2147483648 bytes"), "{e}");
        let e = displacements(&[4, -1]).unwrap_err().to_string();
        assert!(e.contains("rank 1"), "{e}");
    }

    #[test]
    fn threading_below_serialized_is_refused() {
        assert!(check_threading(mpi::Threading::Serialized).is_ok());
        assert!(check_threading(mpi::Threading::Multiple).is_ok());
        let e = check_threading(mpi::Threading::Funneled).unwrap_err();
        assert!(e.to_string().contains("MPI_THREAD_SERIALIZED"), "{e}");
    }
}
