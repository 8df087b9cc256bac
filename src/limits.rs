//! Upper bounds on every size and count a user's file or command line sets.
//!
//! Each is far above what a researcher sets by intent and low enough that no check passes a value
//! that would exhaust memory, overflow an allocation or run for ever. A value above its bound is
//! refused with the file, field, line and value before anything is allocated.

/// Individuals in a population.
pub const POPULATION: usize = 1_000_000;
/// Genes of a bit string (OneMax `bits`).
pub const BITS: usize = 100_000_000;
/// Genes of a real vector (Rastrigin `dims`).
pub const DIMS: usize = 10_000_000;
/// Bytes a population of genomes may take (three copies are alive during a generation).
pub const POPULATION_BYTES: u128 = 8 << 30;
/// Control steps of one episode or trial.
pub const STEPS: usize = 10_000_000;
/// Rules of a rule set or of a Michigan population.
pub const RULES: usize = 100_000;
/// Worker threads.
pub const THREADS: usize = 1024;
/// Samples of a numeric defuzzifier.
pub const RESOLUTION: usize = 1_000_000;

/// The memory a population of `population` genomes of `bytes_per_genome` bytes needs while it
/// breeds (parents, children and elites), or `None` when it is over [`POPULATION_BYTES`].
pub fn population_bytes(population: usize, bytes_per_genome: u128) -> Option<u128> {
    let need = 3 * population as u128 * bytes_per_genome;
    (need <= POPULATION_BYTES).then_some(need)
}

/// `n` bytes for messages: "3.2 GiB".
pub fn bytes(n: u128) -> String {
    let gib = n as f64 / (1u64 << 30) as f64;
    if gib >= 1.0 {
        format!("{gib:.1} GiB")
    } else {
        format!("{:.1} MiB", n as f64 / (1u64 << 20) as f64)
    }
}
