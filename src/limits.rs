//! Upper bounds on every size and count a user's file or command line sets.
//!
//! Each is far above what a researcher sets by intent and low enough that no check passes a value
//! that would exhaust memory, overflow an allocation or run for ever. A value above its bound is
//! refused with the file, field, line and value before anything is allocated.

/// Individuals in a population.
pub const POPULATION: usize = 1_000_000;
/// Individuals in a population of walkers (`walker-ga`: each lives whole simulated walks).
pub const WALKERS: u64 = 100_000;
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
/// Generations (trials, epochs of a learner) of one run: `generations`, `--generations`.
pub const GENERATIONS: u64 = 1_000_000_000;
/// Seeds of `seeds --seeds` and `compare --seeds`.
pub const SEEDS: u64 = 100_000;
/// Learning trials of one life of a learning individual (a GA over DFQL or FQL: `trials`).
pub const TRIALS: u64 = 100_000;
/// Random guesses of one Hinton-Nowlan life (`problem.trials`).
pub const GUESSES: u64 = 100_000_000;
/// Walking cycles of one trial of the humanoid's hip (`task.cycles`).
pub const CYCLES: u64 = 100_000;
/// Gait cycles of a whole PGRL run of the walker (`walk.gait_cycles`).
pub const GAIT_CYCLES: u64 = 100_000_000;
/// Strides of one walk of the walker (`walk.strides`).
pub const STRIDES: u64 = 1000;
/// Policies of one PGRL iteration (`pgrl.policies`).
pub const POLICIES: u64 = 10_000;
/// Islands of an island model (`islands.count`).
pub const ISLANDS: u64 = 4096;
/// Lives of fresh individuals scored besides the evolved ones (`problem.fresh_lives`).
pub const FRESH_LIVES: u64 = 100_000;
/// Epochs of hybrid learning of a TSK model (`identify --epochs`).
pub const EPOCHS: u64 = 10_000_000;
/// Membership functions per input of a TSK grid (`tsk.mfs`, `identify --grid`).
pub const MFS: u64 = 100;
/// Rows between a TSK model's inputs and its outputs (`tsk.lag`, `identify --lag`).
pub const LAG: u64 = 10_000_000;
/// Checkpoints kept of a run (`checkpoint.keep`).
pub const KEEP: u64 = 10_000;
/// Timed runs of one benchmark workload (`bench --runs`).
pub const RUNS: u64 = 10_000;
/// The largest magnitude of a value of TSK identification data (a CSV cell, a data set's
/// value). The least squares of the consequents and their QR and SVD sum squares of the values
/// over the samples: at this bound the squares (1e200) and their sums stay far from overflow, and
/// the SVD converges; a cell of 1e160 (squares beyond the largest `f64`) made it loop for ever.
pub const TSK_VALUE: f64 = 1e100;

/// The shortest sampling and control period of a walker file (`dt`), s.
pub use animat_arenas::MIN_DT as MIN_WALKER_DT;
/// Bytes of a file read on a user's behalf (an experiment, a robot, terrain, layout or walker
/// file, a controller, a data set); only regular files are read.
pub use animat_arenas::files::FILE_BYTES;
/// The shortest ZMP sampling period of the humanoid's gait (`task.gait.sample`), s.
pub use animat_arenas::humanoid::MIN_SAMPLE;
/// Footsteps of a terrain file (`heights`).
pub use animat_arenas::humanoid::TERRAIN_STEPS;

/// Whether `value` is a count from `min` to `max`: `Err` holds what was expected ("from 1 to
/// 100000", or "at most 100000" when `min` is 0), for [`Src::count`](crate::config::Src::count)
/// and [`option`]. Every count of a configuration or of the command line is checked with it.
pub fn count(value: u64, min: u64, max: u64) -> Result<(), String> {
    if (min..=max).contains(&value) {
        Ok(())
    } else if min == 0 {
        Err(format!("at most {max}"))
    } else {
        Err(format!("from {min} to {max}"))
    }
}

/// A count given on the command line as `--name value`, checked with [`count`]; the refusal names
/// the option and the value.
pub fn option(name: &str, value: u64, min: u64, max: u64) -> crate::Result<()> {
    count(value, min, max).map_err(|expected| crate::Error::Param {
        field: format!("--{name}"),
        value: value.to_string(),
        expected,
    })
}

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

/// Steps (simulated samples, rule activations, multiply-adds) one generation may take by default:
/// 10^12, hours of work at the speeds this crate runs at; `[budget] work` of an experiment sets
/// another.
pub const WORK: f64 = 1e12;
/// Bytes one generation may hold by default: 8 GiB; `[budget] memory` (bytes) sets another.
pub const MEMORY: f64 = (8u64 << 30) as f64;

/// The work and memory one generation of an experiment may take (`[budget]`), checked against
/// its system's estimate ([`Cost`]) before anything runs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Budget {
    /// Steps of one generation ([`WORK`] by default).
    pub work: f64,
    /// Bytes of one generation ([`MEMORY`] by default).
    pub memory: f64,
}

impl Default for Budget {
    fn default() -> Self {
        Self {
            work: WORK,
            memory: MEMORY,
        }
    }
}

/// The work and memory of one generation of a system, estimated from its configuration
/// ([`System::cost`](crate::system::System::cost)), with the fields that make them.
#[derive(Clone, Debug, PartialEq)]
pub struct Cost {
    /// Steps of one generation: simulated samples, rule activations, multiply-adds.
    pub work: f64,
    /// Bytes alive while a generation runs.
    pub memory: f64,
    /// How the work is made, naming the fields: `ga.population 8 x problem.trials 3 x ...`.
    pub made_of: String,
}

impl Cost {
    /// The cost whose work is the product of `factors` (the field or quantity, its value) and
    /// which holds `memory` bytes.
    pub fn of(factors: &[(&str, f64)], memory: f64) -> Self {
        let work = factors.iter().map(|(_, v)| v).product::<f64>();
        let made_of = factors
            .iter()
            .map(|(f, v)| format!("{f} {v}"))
            .collect::<Vec<_>>()
            .join(" x ");
        Self {
            work,
            memory,
            made_of,
        }
    }
}

impl Budget {
    /// Refuses `cost` if it is over the budget, naming the estimate, the fields it is made of and
    /// the `[budget]` field to raise; `what` names the experiment.
    pub fn admit(&self, cost: &Cost, what: &str) -> crate::Result<()> {
        self.admit_named(cost, what, |key| {
            (format!("budget.{key}"), format!("`[budget] {key}`"))
        })
    }

    /// [`Budget::admit`] of a budget given on the command line as `{option}work` and
    /// `{option}memory` (`--budget-`): the refusal names the option to raise.
    pub fn admit_options(&self, cost: &Cost, what: &str, option: &str) -> crate::Result<()> {
        self.admit_named(cost, what, |key| {
            (format!("{option}{key}"), format!("`{option}{key}`"))
        })
    }

    /// Refuses `cost` if over the budget; `name` gives the field of a key (`work`, `memory`)
    /// and how the message tells to raise it.
    fn admit_named(
        &self,
        cost: &Cost,
        what: &str,
        name: impl Fn(&str) -> (String, String),
    ) -> crate::Result<()> {
        for (key, need, allowed, unit) in [
            ("work", cost.work, self.work, "steps"),
            ("memory", cost.memory, self.memory, "bytes"),
        ] {
            // A NaN estimate is over any budget.
            use std::cmp::Ordering::{Equal, Less};
            if !matches!(need.partial_cmp(&allowed), Some(Less | Equal)) {
                let (field, raise) = name(key);
                return Err(crate::Error::Config {
                    file: what.to_string(),
                    field: Some(field),
                    line: None,
                    value: Some(format!("{need:.3e}")),
                    message: format!(
                        "one generation is estimated at {need:.3e} {unit} ({}), over the budget \
                         of {allowed:.3e} {unit}: lower those fields, or raise {raise}",
                        cost.made_of
                    ),
                });
            }
        }
        Ok(())
    }

    /// Refuses a budget that is not a positive finite number of steps and bytes.
    pub fn check(&self, src: &crate::config::Src<'_>) -> crate::Result<()> {
        for (key, v) in [("work", self.work), ("memory", self.memory)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(src.field("budget", key, v, "a positive number"));
            }
        }
        Ok(())
    }
}
