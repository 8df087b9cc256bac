//! The FSR biped walker's posture controller tuned by PGRL (the PGRL walker paper): `walker-pgrl`.
//!
//! Theta is the Mamdani posture controller's ten output cores (x's five, then y's five), from the
//! untuned `[-u, -u/2, 0, u/2, u]` per axis. A policy's cost is the mean over `strides` strides of
//! the current step length of the stride's cumulative ZMP error (m, summed over its samples);
//! one generation is one PGRL iteration (`policies` policies, each in a stride from rest with one
//! seed each, or with `consecutive` on consecutive strides of one walk from rest, left, right,
//! left, ...). The curriculum `step_lengths` is PGRL's stages: `gait_cycles` gait cycles (two
//! strides each) per step length, the cores carried from one to the next.
//!
//! The log has `step_length`, `gait_cycle` (gait cycles learnt at that step length after the
//! iteration: `policies x strides / 2` per iteration), `theta_cost` (theta re-evaluated once per
//! iteration on one stride from rest: the learning curve the pictures draw), `policies_mean`
//! (the mean cost of the iteration's policies), `carried_cost` (on a step length's first
//! iteration: the carried cores at the new length, its gait cycle 0) and `theta0 .. theta9`.

use std::path::{Path, PathBuf};

use animat_arenas::{Carry, Side, Stride, Walker, WalkerSpec};
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::{BenchCase, Cost, Pass, PerRun, RunFolder, System, Work};

#[path = "walker_plot.rs"]
mod walker_plot;
use crate::config::Src;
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

/// `[walk]`: what one policy's cost is, and the curriculum of step lengths.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkSpec {
    /// The curriculum's step lengths in order, m (the paper: 0.01, 0.02, ..., 0.09); the cores
    /// learnt at one are carried to the next, and the last goes on past its gait cycles.
    pub step_lengths: Vec<f64>,
    /// Gait cycles (two strides each) of learning per step length (the paper: 80); a whole number
    /// of iterations (`policies x strides / 2` gait cycles each).
    pub gait_cycles: u64,
    /// Strides per policy (the paper: 1).
    pub strides: usize,
    /// Score an iteration's policies on consecutive strides of one walk (left, right, left, ...;
    /// the sway carries over, as on the hardware) instead of in parallel strides from rest
    /// (the default).
    #[serde(default)]
    pub consecutive: bool,
}

impl WalkSpec {
    /// Gait cycles per PGRL iteration of `policies` policies.
    pub(crate) fn cycles_per_iteration(&self, policies: usize) -> f64 {
        (policies * self.strides) as f64 / 2.0
    }

    /// PGRL iterations of `policies` policies per step length: `gait_cycles` over the gait
    /// cycles of one iteration; `None` unless that is a positive whole number.
    pub(crate) fn iterations(&self, policies: usize) -> Option<u64> {
        let whole = self.gait_cycles as f64 / self.cycles_per_iteration(policies);
        (self.gait_cycles > 0 && whole.fract() == 0.0).then_some(whole as u64)
    }
}

/// `[posture]`: the controller's ranges (ours; see [`PostureRanges`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PostureSpec {
    /// ZMP error range `[-e, e]`, m.
    pub error: f64,
    /// Error change per sample range `[-de, de]`, m.
    pub change: f64,
    /// Output (the ankle's displacement, its shift of the centre of pressure) range `[-u, u]`, m.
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
    /// The controller's ranges.
    pub(crate) fn ranges(&self) -> PostureRanges {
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

impl WalkerRef {
    /// Makes the walker file's path absolute (relative to `base`) and loads it, so that a bad
    /// file is refused now.
    pub(crate) fn resolve(&mut self, base: &Path, src: &Src<'_>) -> Result<()> {
        if let Some(f) = self.file.as_mut() {
            *f = src.resolve(base, f, "robot", "file")?;
            load_walker(self)?;
        }
        Ok(())
    }

    /// The walker file, if any (hashed into the run's model).
    pub(crate) fn files(&self) -> Vec<PathBuf> {
        self.file.iter().map(PathBuf::from).collect()
    }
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

/// A policy's cost: the mean cumulative ZMP error of `strides` strides of the stage's step length.
pub struct WalkerObjective {
    walker: Walker,
    ranges: PostureRanges,
    steps: Vec<f64>,
    /// PGRL iterations per step length.
    iterations: u64,
    strides: usize,
    consecutive: bool,
    cycles_per_iteration: f64,
}

/// One stride of a walk with the posture controller `p`: standing on `side`, from `from`.
pub fn posture_stride<R: Rng + ?Sized>(
    walker: &Walker,
    p: &mut Posture,
    step: f64,
    side: Side,
    from: Option<Carry>,
    rng: &mut R,
    keep_trace: bool,
) -> Result<Stride> {
    let mut failed = None;
    let s = walker.walk_stride(
        step,
        side,
        from,
        |(e, de)| match p.act(e, de) {
            Ok(u) => u,
            Err(err) => {
                failed.get_or_insert(err);
                [0.0; 2]
            }
        },
        rng,
        keep_trace,
    )?;
    match failed {
        Some(err) => Err(err),
        None => Ok(s),
    }
}

impl WalkerObjective {
    /// The objective of one step length (no curriculum), each policy scored on `strides`
    /// strides from rest: what the GA comparison scores.
    pub fn single(walker: Walker, ranges: PostureRanges, step: f64, strides: usize) -> Self {
        Self {
            walker,
            ranges,
            steps: vec![step],
            iterations: u64::MAX,
            strides,
            consecutive: false,
            cycles_per_iteration: 0.0,
        }
    }

    /// The mean cumulative ZMP error of `strides` strides from rest of the cores `theta` at
    /// stage `stage`'s step length (the cores as given: not ordered).
    pub fn stride_cost<R: Rng + ?Sized>(
        &self,
        theta: &[f64],
        stage: usize,
        rng: &mut R,
    ) -> Result<f64> {
        self.policy_cost(theta, stage, None, rng)
    }

    /// The walker.
    pub(crate) fn walker(&self) -> &Walker {
        &self.walker
    }

    /// The controller's ranges.
    pub(crate) fn ranges(&self) -> PostureRanges {
        self.ranges
    }

    /// The curriculum's step lengths, m.
    pub(crate) fn steps(&self) -> &[f64] {
        &self.steps
    }

    /// Walks `strides` consecutive strides of `step` m with `cores` from rest (left first);
    /// the strides, traced if `keep_trace`.
    pub fn walk<R: Rng + ?Sized>(
        &self,
        cores: &[f64],
        step: f64,
        strides: usize,
        rng: &mut R,
        keep_trace: bool,
    ) -> Result<Vec<Stride>> {
        let mut p = Posture::new(cores, self.ranges)?;
        let mut walk = (Side::Left, None);
        self.strides(&mut p, step, strides, Some(&mut walk), rng, keep_trace)
    }

    /// The mean error of `strides` strides of `theta` at stage `stage`: each from rest on the
    /// left foot, or with `walk` (the next stride's side and start) continuing a walk.
    fn policy_cost<R: Rng + ?Sized>(
        &self,
        theta: &[f64],
        stage: usize,
        walk: Option<&mut (Side, Option<Carry>)>,
        rng: &mut R,
    ) -> Result<f64> {
        let mut p = Posture::new(theta, self.ranges)?;
        let strides = self.strides(&mut p, self.steps[stage], self.strides, walk, rng, false)?;
        let total = strides.iter().fold(0.0, |t, s| t + s.error);
        Ok(total / self.strides as f64)
    }

    /// Walks `n` strides of `step` m with the controller `p`: with `walk` (the next stride's
    /// side and start, updated after every stride) the strides of one walk, else each from rest
    /// on the left foot; traced if `keep_trace`.
    fn strides<R: Rng + ?Sized>(
        &self,
        p: &mut Posture,
        step: f64,
        n: usize,
        mut walk: Option<&mut (Side, Option<Carry>)>,
        rng: &mut R,
        keep_trace: bool,
    ) -> Result<Vec<Stride>> {
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            let (side, from) = walk.as_deref().copied().unwrap_or((Side::Left, None));
            let s = posture_stride(&self.walker, p, step, side, from, rng, keep_trace)?;
            if let Some(w) = walk.as_deref_mut() {
                *w = (side.other(), s.end);
            }
            out.push(s);
        }
        Ok(out)
    }
}

impl PgrlObjective for WalkerObjective {
    fn cost(&self, theta: &[f64], stage: usize, rng: &mut WorkerRng) -> Result<f64> {
        self.policy_cost(theta, stage, None, rng)
    }

    fn project(&self, theta: &mut [f64]) {
        order_cores(theta, &self.ranges);
    }

    fn stages(&self) -> Vec<u64> {
        vec![self.iterations; self.steps.len()]
    }

    /// The consecutive strides of one walk from rest: policy `j` walks strides
    /// `j * strides ..`, the sides alternating from the left and the sway carried over.
    fn cost_in_sequence(
        &self,
        policies: &[Vec<f64>],
        stage: usize,
        rng: &mut WorkerRng,
    ) -> Option<Result<Vec<f64>>> {
        if !self.consecutive {
            return None;
        }
        let mut walk = (Side::Left, None);
        Some(
            policies
                .iter()
                .map(|theta| self.policy_cost(theta, stage, Some(&mut walk), rng))
                .collect(),
        )
    }

    /// `step_length` (m) and `gait_cycle` (gait cycles learnt at this step length).
    fn columns(&self, stage: usize, iterations: u64) -> Vec<(String, f64)> {
        vec![
            ("step_length".into(), self.steps[stage]),
            (
                "gait_cycle".into(),
                iterations as f64 * self.cycles_per_iteration,
            ),
        ]
    }
}

/// The control samples of one stride of the walker a `[robot]` table names.
pub(crate) fn stride_samples(r: &WalkerRef) -> Result<f64> {
    Ok(load_walker(r)?.spec().pose_samples().iter().sum::<usize>() as f64)
}

/// The walker a `[robot]` table names.
pub(crate) fn load_walker(r: &WalkerRef) -> Result<Walker> {
    match &r.file {
        None => Ok(Walker::new(WalkerSpec::default(), "default walker")?),
        Some(f) => {
            let text = crate::config::read(Path::new(f))?;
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
        check_walk(&c.walk, src)?;
        src.count(
            "pgrl",
            "policies",
            c.pgrl.policies as u64,
            0,
            crate::limits::POLICIES,
        )?;
        if c.walk.iterations(c.pgrl.policies).is_none() {
            let per = c.walk.cycles_per_iteration(c.pgrl.policies);
            return Err(src.field(
                "walk",
                "gait_cycles",
                c.walk.gait_cycles,
                &format!(
                    "a positive multiple of the {per} gait cycles of one iteration \
                     ({} policies x {} strides / 2)",
                    c.pgrl.policies, c.walk.strides
                ),
            ));
        }
        check_posture(&c.posture, src)?;
        c.pgrl
            .check(10)
            .map_err(|e| src.msg(format!("table `[pgrl]`: {e}")))
    }

    fn resolve(c: &mut WalkerPgrlConfig, base: &Path, src: &Src<'_>) -> Result<()> {
        c.robot.resolve(base, src)
    }

    fn files(c: &WalkerPgrlConfig) -> Vec<PathBuf> {
        c.robot.files()
    }

    fn cost(c: &WalkerPgrlConfig) -> Result<Cost> {
        // One iteration walks every policy (and the unperturbed one) over the strides.
        Ok(Cost::of(
            &[
                ("pgrl.policies + 1", c.pgrl.policies as f64 + 1.0),
                ("walk.strides", c.walk.strides as f64),
                (
                    "samples a stride (the poses / dt)",
                    stride_samples(&c.robot)?,
                ),
            ],
            1e7,
        ))
    }

    fn evolver(c: &WalkerPgrlConfig) -> Result<Self::Evolver> {
        let ranges = c.posture.ranges();
        let iterations = c.walk.iterations(c.pgrl.policies).ok_or_else(|| {
            Error::Other(format!(
                "walker-pgrl: `[walk] gait_cycles` = {}: not a whole number of iterations",
                c.walk.gait_cycles
            ))
        })?;
        let objective = WalkerObjective {
            walker: load_walker(&c.robot)?,
            ranges,
            steps: c.walk.step_lengths.clone(),
            iterations,
            strides: c.walk.strides,
            consecutive: c.walk.consecutive,
            cycles_per_iteration: c.walk.cycles_per_iteration(c.pgrl.policies),
        };
        Pgrl::new(c.pgrl.clone(), objective, untuned_cores(&ranges).to_vec())
    }

    fn pictures(_c: &WalkerPgrlConfig, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        walker_plot::pgrl_pictures(run.dir, run.evolver.objective_fn())
    }

    fn bench() -> Vec<BenchCase> {
        vec![
            BenchCase {
                name: "walker-strides",
                parallel: false,
                long: false,
                work: Work::Kernel {
                    unit: "strides",
                    prepare: stride_pass,
                },
            },
            BenchCase {
                name: "walker-pgrl",
                parallel: true,
                long: true,
                work: Work::Experiment {
                    text: include_str!("../../experiments/walker-pgrl.toml").into(),
                    generations: None,
                    files: &[(
                        "../arenas/robots/walker.toml",
                        include_bytes!("../../arenas/robots/walker.toml"),
                    )],
                    per_run: PerRun::Generations,
                },
            },
        ]
    }
}

/// Strides per second of the default walker with the untuned posture controller: 200 strides
/// of 3 cm from rest per timed pass (where it does not fall, so every stride is simulated
/// whole), on one thread.
fn stride_pass() -> Result<Pass> {
    let w = Walker::new(WalkerSpec::default(), "default walker")?;
    let ranges = PostureRanges::default();
    let o = WalkerObjective::single(w, ranges, 0.03, 1);
    let cores = untuned_cores(&ranges);
    Ok(Box::new(move |_| {
        let mut r = crate::rng::worker(7);
        let n = 200;
        for _ in 0..n {
            std::hint::black_box(o.stride_cost(&cores, 0, &mut r)?);
        }
        Ok((
            n as f64,
            "default walker, untuned posture controller, 3 cm strides from rest (180 samples)"
                .into(),
        ))
    }))
}

/// Checks `[walk]`: the step lengths and strides.
pub(crate) fn check_walk(w: &WalkSpec, src: &Src<'_>) -> Result<()> {
    if w.step_lengths.is_empty() || w.step_lengths.len() > 100 {
        return Err(src.field(
            "walk",
            "step_lengths",
            format!("{:?}", w.step_lengths),
            "from 1 to 100 step lengths",
        ));
    }
    check_strides("step_lengths", &w.step_lengths, w.strides, src)?;
    src.count(
        "walk",
        "gait_cycles",
        w.gait_cycles,
        0,
        crate::limits::GAIT_CYCLES,
    )
}

/// Checks `[walk]`'s step lengths (field `key`: every one from 0 to 0.2 m) and `strides`
/// (from 1 to 1000): what PGRL's and the GA's walks share.
pub(crate) fn check_strides(key: &str, steps: &[f64], strides: usize, src: &Src<'_>) -> Result<()> {
    for &l in steps {
        if !(l.is_finite() && (0.0..=0.2).contains(&l)) {
            return Err(src.field("walk", key, l, "a length from 0 to 0.2 m"));
        }
    }
    src.count("walk", "strides", strides as u64, 1, crate::limits::STRIDES)
}

/// Checks `[posture]`: every range a positive number of m, at most 1.
pub(crate) fn check_posture(p: &PostureSpec, src: &Src<'_>) -> Result<()> {
    for (key, v) in [
        ("error", p.error),
        ("change", p.change),
        ("output", p.output),
    ] {
        if !(v.is_finite() && v > 0.0 && v <= 1.0) {
            return Err(src.field("posture", key, v, "a positive number of m, at most 1"));
        }
    }
    Ok(())
}
