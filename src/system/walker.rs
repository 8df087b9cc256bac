//! The FSR biped walker's posture controller tuned by PGRL (seed 002, issue 10): `walker-pgrl`.
//!
//! Theta is the Mamdani posture controller's ten output cores (x's five, then y's five), from the
//! untuned `[-u, -u/2, 0, u/2, u]` per axis. A policy's cost is the mean over `strides` strides of
//! step length `step_length` of the stride's cumulative ZMP error (m, summed over its samples);
//! one generation is one PGRL iteration (`policies` policies, each from the same kind of start
//! state, one seed each). The log's `theta_cost` is theta re-evaluated once per iteration (the
//! learning curve), `policies_mean` the mean cost of the iteration's policies.

use std::path::{Path, PathBuf};

use animat_arenas::{Walker, WalkerSpec};
use serde::{Deserialize, Serialize};

use super::System;
use crate::experiment::Src;
use crate::learn::untuned_cores;
use crate::learn::{Pgrl, PgrlObjective, PgrlParams, Posture, PostureRanges, order_cores};
use crate::rng::WorkerRng;
use crate::{Error, Result};

/// `[problem]` of `walker-pgrl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkerProblem {
    /// `"walker-pgrl"`.
    #[serde(rename = "type")]
    pub kind: String,
}

/// `[walk]`: what one policy's cost is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkSpec {
    /// Step length, m (the seed: 0.01 to 0.09).
    pub step_length: f64,
    /// Strides per policy (the seed: 1).
    pub strides: usize,
}

/// `[posture]`: the controller's ranges (ours; see [`PostureRanges`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PostureSpec {
    /// ZMP error range `[-e, e]`, m.
    pub error: f64,
    /// Error change per sample range `[-de, de]`, m.
    pub change: f64,
    /// Output (ankle increment per sample) range `[-u, u]`, m.
    pub output: f64,
}

impl Default for PostureSpec {
    fn default() -> Self {
        let r = PostureRanges::default();
        Self {
            error: r.error,
            change: r.change,
            output: r.output,
        }
    }
}

impl PostureSpec {
    fn ranges(&self) -> PostureRanges {
        PostureRanges {
            error: self.error,
            change: self.change,
            output: self.output,
        }
    }
}

/// `[robot]`: a walker file, or the default walker.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkerRef {
    /// A walker file (TOML, see `arenas/robots/walker.toml`); relative to the experiment file.
    #[serde(default)]
    pub file: Option<String>,
}

/// The tables of a `walker-pgrl` experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WalkerPgrlConfig {
    /// `[problem] type = "walker-pgrl"`.
    pub problem: WalkerProblem,
    /// PGRL's parameters (`eps` in m).
    pub pgrl: PgrlParams,
    /// The stride a policy is scored on.
    pub walk: WalkSpec,
    /// The controller's ranges.
    #[serde(default)]
    pub posture: PostureSpec,
    /// The walker.
    #[serde(default)]
    pub robot: WalkerRef,
}

/// A policy's cost: the mean cumulative ZMP error of `strides` strides of `step` m.
pub struct WalkerObjective {
    walker: Walker,
    ranges: PostureRanges,
    step: f64,
    strides: usize,
}

impl PgrlObjective for WalkerObjective {
    fn cost(&self, theta: &[f64], rng: &mut WorkerRng) -> Result<f64> {
        let mut p = Posture::new(theta, self.ranges)?;
        let mut total = 0.0;
        for _ in 0..self.strides {
            let mut failed = None;
            let s = self.walker.stride(
                self.step,
                |(e, de)| match p.act(e, de) {
                    Ok(u) => u,
                    Err(err) => {
                        failed.get_or_insert(err);
                        [0.0; 2]
                    }
                },
                rng,
                false,
            )?;
            if let Some(err) = failed {
                return Err(err);
            }
            total += s.error;
        }
        Ok(total / self.strides as f64)
    }

    fn project(&self, theta: &mut [f64]) {
        order_cores(theta, &self.ranges);
    }
}

fn load_walker(r: &WalkerRef) -> Result<Walker> {
    match &r.file {
        None => Ok(Walker::new(WalkerSpec::default(), "default walker")?),
        Some(f) => {
            let text = std::fs::read_to_string(f)
                .map_err(|e| Error::Other(format!("walker file {f}: {e}")))?;
            let spec = WalkerSpec::from_toml(&text, f)?;
            Ok(Walker::new(spec, f)?)
        }
    }
}

/// PGRL over the walker's posture controller.
#[derive(Debug)]
pub struct WalkerPgrl;

impl System for WalkerPgrl {
    const KIND: &'static str = "walker-pgrl";
    const ABOUT: &'static str =
        "PGRL of the FSR walker's posture controller, [pgrl], [walk], [posture], [robot]";
    type Config = WalkerPgrlConfig;
    type Evolver = Pgrl<WalkerObjective>;

    fn check(c: &WalkerPgrlConfig, src: &Src<'_>) -> Result<()> {
        let l = c.walk.step_length;
        if !(l.is_finite() && (0.0..=0.2).contains(&l)) {
            return Err(src.field("walk", "step_length", l, "a length from 0 to 0.2 m"));
        }
        if !(1..=1000).contains(&c.walk.strides) {
            return Err(src.field("walk", "strides", c.walk.strides, "from 1 to 1000"));
        }
        for (key, v) in [
            ("error", c.posture.error),
            ("change", c.posture.change),
            ("output", c.posture.output),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 1.0) {
                return Err(src.field("posture", key, v, "a positive number of m, at most 1"));
            }
        }
        if c.pgrl.policies > 10_000 {
            return Err(src.field("pgrl", "policies", c.pgrl.policies, "at most 10000"));
        }
        c.pgrl
            .check(10)
            .map_err(|e| src.msg(format!("table `[pgrl]`: {e}")))
    }

    fn resolve(c: &mut WalkerPgrlConfig, base: &Path, src: &Src<'_>) -> Result<()> {
        if let Some(f) = c.robot.file.as_mut() {
            *f = src.resolve(base, f, "robot", "file")?;
            load_walker(&c.robot)?;
        }
        Ok(())
    }

    fn files(c: &WalkerPgrlConfig) -> Vec<PathBuf> {
        c.robot.file.iter().map(PathBuf::from).collect()
    }

    fn evolver(c: &WalkerPgrlConfig) -> Result<Self::Evolver> {
        let ranges = c.posture.ranges();
        let objective = WalkerObjective {
            walker: load_walker(&c.robot)?,
            ranges,
            step: c.walk.step_length,
            strides: c.walk.strides,
        };
        Pgrl::new(c.pgrl.clone(), objective, untuned_cores(&ranges).to_vec())
    }
}
