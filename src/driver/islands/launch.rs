//! Which transport a process runs its islands on, and refusing a launcher's ranks where no
//! islands run: the one place that knows both the threads and the MPI transport.

use super::transport::{MAX_THREAD_ISLANDS, Threads, Transport, ranks_in};
use crate::Result;

/// The transport of a run of `count` islands: MPI when the process was started by `mpirun`
/// with more than one rank (in a build with the `mpi` feature), else threads (at most
/// [`MAX_THREAD_ISLANDS`]).
pub fn choose(count: usize) -> Result<Box<dyn Transport + Sync>> {
    #[cfg(feature = "mpi")]
    if let Some(t) = super::mpi::Mpi::world() {
        return Ok(Box::new(t));
    }
    let ranks = launched_ranks();
    if ranks > 1 {
        return Err(crate::Error::Other(format!(
            "started by mpirun with {ranks} ranks, but {}: build with `cargo build --release \
             --features mpi` (or run without mpirun: the threads transport runs all {count} \
             islands in one process)",
            if cfg!(feature = "mpi") {
                "MPI was not initialised"
            } else {
                "this animat was built without the `mpi` feature"
            }
        )));
    }
    room(count)
        .map_err(|why| crate::Error::Other(format!("field `islands.count` = {count}: {why}")))?;
    Ok(Box::new(Threads::new(count)))
}

/// Whether the transport this process runs its islands on ([`choose`]) holds `count` islands:
/// under MPI one island per rank, on threads at most [`MAX_THREAD_ISLANDS`]; `Err` says why not,
/// for a refusal of `islands.count`. A launcher's ranks without MPI are [`choose`]'s to refuse.
pub(crate) fn room(count: usize) -> std::result::Result<(), String> {
    #[cfg(feature = "mpi")]
    if let Some(t) = super::mpi::Mpi::world() {
        if count != t.count() {
            return Err(format!(
                "{}, but an island run takes one rank per island: run it under `mpirun -np \
                 {count}`",
                t.describe()
            ));
        }
        return Ok(());
    }
    if count > MAX_THREAD_ISLANDS && launched_ranks() <= 1 {
        return Err(format!(
            "the threads transport runs at most {MAX_THREAD_ISLANDS} islands in one process \
             (each keeps its log file open); run more under `mpirun -np {count}` (built with \
             `--features mpi`), one island per rank"
        ));
    }
    Ok(())
}

/// Refuses work that is not an island run (`what` names it: the experiment file, or the
/// command) when a launcher started more than one rank: every rank would run the same full
/// copy into the same folder, racing each other's writes.
pub fn refuse_ranks(what: &str) -> Result<()> {
    let ranks = launched_ranks();
    if ranks > 1 {
        return Err(crate::Error::Other(format!(
            "{what}: mpirun started {ranks} ranks, but this runs no islands (only an experiment \
             with an [islands] table runs one island per rank); every rank would run the same \
             copy into the same folder: run it without mpirun (or with -np 1)"
        )));
    }
    Ok(())
}

/// The number of ranks the launcher started: MPI's world size when MPI runs (built with the
/// `mpi` feature), else what the environment says (the variables of `transport::launched`); 1 when not
/// started by a launcher.
pub fn launched_ranks() -> usize {
    #[cfg(feature = "mpi")]
    if let Some(m) = super::mpi::Mpi::world() {
        return m.count();
    }
    ranks_in(|v| std::env::var(v).ok())
}
