//! The humanoid's hip trajectory tuned by reinforcement learning (the DFQL hip-gait paper): two controllers, one
//! for `Xed` and one for `Xsd`, trained together on one fuzzy reward; one learner step is one
//! walking cycle, one iteration one trial of cycles. Training has two stages ([`Staged`]): a
//! coarse stage (steps of `coarse_step`, reward on P and its change) until its stopping rule,
//! then a fine stage (steps of `fine_step`, reward on the stability margin) that starts from the
//! coarse stage's rule base.
//!
//! * `hip-dfql`: dynamic fuzzy Q-learning, no rules at the start.
//! * `hip-fql`: the FQL baselines, 25 predefined rules (5 x 5 Gaussian MFs) per controller,
//!   `random` (drawn per run from the run's generator) or `expert` MFs.
//!
//! Each controller reads its own parameter and the last cycle's performance index P.

use std::path::{Path, PathBuf};

use animat_arenas::humanoid::{
    HIP_SERIES, HipStage, HipTask, HipTaskConfig, HumanoidRobot, Terrain,
};
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use super::{BenchCase, Cost, Pass, ProblemType, RunFolder, Src, System, Work};
use crate::Result;
use crate::fuzzy::{Mf, Term, Variable};
use crate::learn::{
    Dfql, DfqlParams, Episode, Fql, FqlParams, FqlState, Handoff, LearnState, Learner,
    LearnerEvolver, Part, Staged, StagedState, Stages, StopRule, Team, Traced,
};
use crate::rng::MasterRng;

impl Traced for HipTask {
    /// Per cycle: `p`, `margin`, `outside`, `xed`, `xsd`, `reward`; and the ZMP (`zmp`), the
    /// ideal ZMP (`ideal`) and the stable region's edges (`lo`, `hi`) of the trial's starting
    /// parameters (suffix `_start`) and of its last cycle (suffix `_end`).
    fn traces(&self) -> Vec<(String, Vec<f64>)> {
        let mut out: Vec<(String, Vec<f64>)> = HIP_SERIES
            .iter()
            .zip(self.series())
            .map(|(n, v)| (n.to_string(), v.clone()))
            .collect();
        let (first, last) = self.cycles();
        for (suffix, c) in [("start", first), ("end", last)] {
            let Some(c) = c else { continue };
            out.push((format!("zmp_{suffix}"), c.zmp.clone()));
            out.push((format!("ideal_{suffix}"), c.ideal.clone()));
            out.push((
                format!("lo_{suffix}"),
                c.region.iter().map(|r| r.0).collect(),
            ));
            out.push((
                format!("hi_{suffix}"),
                c.region.iter().map(|r| r.1).collect(),
            ));
        }
        out
    }
}

/// The robot: a robot file, or the default robot.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotRef {
    /// A robot file (TOML, see `arenas/robots/humanoid.toml`); relative to the experiment file.
    #[serde(default)]
    pub file: Option<String>,
}

/// Uneven ground: a terrain file, or flat ground.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainRef {
    /// A terrain file (TOML `heights = [...]`, see `arenas/terrains/steps.toml`); relative to
    /// the experiment file.
    #[serde(default)]
    pub file: Option<String>,
}

/// The controllers' inputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Inputs {
    /// The range of P, `[0, p_max]` m (ours: 0.3): for the MF reuse distance of DFQL and the MF
    /// grid of FQL.
    pub p_max: f64,
}

impl Default for Inputs {
    fn default() -> Self {
        Self { p_max: 0.3 }
    }
}

fn load_robot(r: &RobotRef) -> Result<HumanoidRobot> {
    match &r.file {
        Some(f) => Ok(HumanoidRobot::load(Path::new(f))?),
        None => Ok(HumanoidRobot::default()),
    }
}

/// The tables every hip system reads alike: `[task]`, `[robot]`, `[terrain]` and `[inputs]`.
/// A system's configuration lends them ([`HipWorld::world`], [`HipWorld::world_mut`]); checking
/// them, resolving their files, listing the files read, building the task and the controllers'
/// input ranges are written here once.
pub(super) trait HipWorld {
    /// The task, the robot, the ground and the inputs' ranges.
    fn world(&self) -> (&HipTaskConfig, &RobotRef, &TerrainRef, &Inputs);

    /// The task, and the robot and the ground to resolve.
    fn world_mut(&mut self) -> (&HipTaskConfig, &mut RobotRef, &mut TerrainRef);

    /// Checks the inputs' ranges and the task: against the default robot, or without a robot
    /// when a robot file is named (it is read in [`HipWorld::resolve_world`], its path being
    /// relative to the experiment file, and the task is checked against it there).
    fn check_world(&self, src: &Src<'_>) -> Result<()> {
        let (task, robot, _, inputs) = self.world();
        src.count(
            "task",
            "cycles",
            task.cycles as u64,
            1,
            crate::limits::CYCLES,
        )?;
        for (key, v) in [
            ("coarse_trials", task.coarse_trials),
            ("patience", task.patience),
        ] {
            src.count("task", key, v, 1, crate::limits::TRIALS)?;
        }
        if !(inputs.p_max > 0.0 && inputs.p_max.is_finite()) {
            return Err(src.field("inputs", "p_max", inputs.p_max, "a positive number"));
        }
        let checked = if robot.file.is_none() {
            HipTask::new(task.clone(), HumanoidRobot::default(), src.file).map(|_| ())
        } else {
            task.check(src.file)
        };
        checked.map_err(|e| arena_error(e, src))
    }

    /// Makes the robot and terrain paths absolute (relative to `base`) and loads both files,
    /// checking the task against the robot.
    fn resolve_world(&mut self, base: &Path, src: &Src<'_>) -> Result<()> {
        let (task, robot, terrain) = self.world_mut();
        if let Some(f) = robot.file.as_mut() {
            *f = src.resolve(base, f, "robot", "file")?;
            let robot = HumanoidRobot::load(Path::new(f))?;
            robot
                .fits(&task.gait, src.file, f)
                .and_then(|()| HipTask::new(task.clone(), robot, src.file))
                .map_err(|e| arena_error(e, src))?;
        }
        if let Some(f) = terrain.file.as_mut() {
            *f = src.resolve(base, f, "terrain", "file")?;
            Terrain::load(Path::new(f))?;
        }
        Ok(())
    }

    /// What one trial's work is made of: its walking cycles, each of `period / sample` ZMP
    /// samples of the robot's bodies.
    fn trial_cost(&self) -> Vec<(&'static str, f64)> {
        let (task, _, _, _) = self.world();
        let samples = (task.gait.period / task.gait.sample).round().max(1.0);
        vec![
            ("task.cycles", task.cycles as f64),
            (
                "samples a cycle (task.gait.period / task.gait.sample)",
                samples,
            ),
        ]
    }

    /// One trial's [`Cost`] (a trial is a generation of a lifetime learner); its log of
    /// cycles is what it holds.
    fn world_cost(&self) -> Cost {
        let (task, _, _, _) = self.world();
        Cost::of(&self.trial_cost(), 1e6 + task.cycles as f64 * 64.0)
    }

    /// The robot and terrain files the experiment reads.
    fn world_files(&self) -> Vec<PathBuf> {
        let (_, robot, terrain, _) = self.world();
        robot
            .file
            .iter()
            .chain(&terrain.file)
            .map(PathBuf::from)
            .collect()
    }

    /// The task on the robot and the ground.
    fn make_task(&self) -> Result<HipTask> {
        let (task, robot, terrain, _) = self.world();
        let r = load_robot(robot)?;
        let mut t = HipTask::new(task.clone(), r, "experiment")?;
        if let Some(f) = &terrain.file {
            t = t.with_terrain(&Terrain::load(Path::new(f))?, f)?;
        }
        Ok(t)
    }

    /// The controllers' input ranges: the own parameter's `[0, Ds / 2]` and P's `[0, p_max]`.
    fn input_ranges(&self) -> [(f64, f64); 2] {
        let (task, _, _, inputs) = self.world();
        [(0.0, 0.5 * task.gait.step_length), (0.0, inputs.p_max)]
    }
}

/// The hip world's tables of a configuration with the fields `task`, `robot`, `terrain` and
/// `inputs`.
macro_rules! hip_world {
    ($config:ty) => {
        impl HipWorld for $config {
            fn world(&self) -> (&HipTaskConfig, &RobotRef, &TerrainRef, &Inputs) {
                (&self.task, &self.robot, &self.terrain, &self.inputs)
            }
            fn world_mut(&mut self) -> (&HipTaskConfig, &mut RobotRef, &mut TerrainRef) {
                (&self.task, &mut self.robot, &mut self.terrain)
            }
        }
    };
}
pub(super) use hip_world;

hip_world!(HipDfqlConfig);
hip_world!(HipFqlConfig);

fn arena_error(e: animat_arenas::ArenaError, src: &Src<'_>) -> crate::Error {
    src.arena(e, &["task"])
}

pub(super) fn parts<L: Clone>(l: [L; 2]) -> Team<L> {
    let [ed, sd] = l;
    Team::new(vec![
        Part {
            name: "ed".into(),
            learner: ed,
            inputs: vec![0, 2],
        },
        Part {
            name: "sd".into(),
            learner: sd,
            inputs: vec![1, 2],
        },
    ])
}

/// The two stages of a hip run: the coarse stage's team and the fine stage's in the task of
/// each stage, the coarse stage ending by `[task] patience` and `coarse_trials` on P at a
/// trial's last cycle (`p_last`).
fn staged<L: Handoff>(
    coarse: Team<L>,
    fine: Team<L>,
    task: HipTask,
    stages: Stages,
    log: &[&str],
) -> Staged<Team<L>, HipTask> {
    let c = task.config().clone();
    let stage = |learner: Team<L>, s: HipStage| {
        LearnerEvolver::new(learner, task.clone().with_stage(s), c.cycles).with_step_log(log)
    };
    Staged::new(
        stage(coarse, HipStage::Coarse),
        stage(fine, HipStage::Fine),
        stages,
        StopRule {
            criterion: "p_last",
            patience: c.patience,
            budget: c.coarse_trials,
        },
    )
}

/// The tables of a `hip-dfql` experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HipDfqlConfig {
    /// `[problem] type = "hip-dfql"`.
    pub problem: ProblemType,
    /// DFQL, the same parameters for both controllers.
    #[serde(default)]
    pub dfql: DfqlParams,
    /// The task (gait, start, cycles, stages, rewards).
    #[serde(default)]
    pub task: HipTaskConfig,
    /// The robot.
    #[serde(default)]
    pub robot: RobotRef,
    /// The ground (default flat).
    #[serde(default)]
    pub terrain: TerrainRef,
    /// The inputs' ranges.
    #[serde(default)]
    pub inputs: Inputs,
    /// Rule bases the first stage starts from (the paper's section H): with `[dfql] stage = "fine"`
    /// a coarse run's `coarse-ed.fll`, `coarse-sd.fll` (required); else optional (default
    /// none: DFQL starts with no rules).
    #[serde(default)]
    pub prior: HipPrior,
}

/// Prior rule bases of the two DFQL controllers: `.fll` or `.fis` Mamdani controllers with
/// Gaussian terms on (own parameter, P) and one output in units of `d` (see
/// [`Dfql::with_prior`]); paths relative to the experiment file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HipPrior {
    /// The Xed controller's prior.
    #[serde(default)]
    pub ed: Option<String>,
    /// The Xsd controller's prior.
    #[serde(default)]
    pub sd: Option<String>,
}

/// The two controllers' DFQL learners (`Xed`'s, `Xsd`'s), each from its prior rule base when
/// `[prior]` names one: what the run starts with, and what `resolve` builds to refuse a prior
/// that does not fit before the run.
fn controllers(c: &HipDfqlConfig) -> Result<[Dfql; 2]> {
    let d = Dfql::new(c.dfql.clone(), c.input_ranges().to_vec())?;
    let with_prior = |file: &Option<String>| match file {
        Some(f) => d
            .clone()
            .with_prior(&crate::fuzzy::FuzzySystem::load_prior(Path::new(f))?, f),
        None => Ok(d.clone()),
    };
    Ok([with_prior(&c.prior.ed)?, with_prior(&c.prior.sd)?])
}

type DfqlRun = Staged<Team<Dfql>, HipTask>;

/// The names of the inputs and the output of a saved rule base of controller `part` (`ed`,
/// `sd`).
fn rule_base_names(part: &str) -> [String; 3] {
    [format!("x{part}"), "p".into(), "adjust".into()]
}

/// The FLL text of a DFQL controller's rule base `s` (see [`Dfql::rule_base`]), its q-values
/// in comments above it: what the coarse stage saves and a fine stage reads as its prior.
pub fn rule_base_fll(d: &Dfql, s: &crate::learn::DfqlState, part: &str) -> String {
    let [x, p, out] = rule_base_names(part);
    let mut sys = d.rule_base(s, &[&x, &p], &out);
    sys.name = format!("coarse_{part}");
    let mut text = format!(
        "# The coarse stage's rule base of the {x} controller (hip-dfql). Each rule's consequent is\n\
         # its action with the largest q-value; a fine stage started from this file gives that\n\
         # action q = k_q and the others uniform in [0, k_q / 2].\n\
         # q-values per rule, actions {:?}:\n",
        d.params().actions
    );
    for j in 0..s.rules.len() {
        let q: Vec<String> = d.q_values(s, j).iter().map(|q| format!("{q:?}")).collect();
        text.push_str(&format!("#   rule {}: {}\n", j + 1, q.join(" ")));
    }
    text.push_str(&sys.to_fll());
    text
}

/// The per-cycle numbers in each trial's log line (`p.1` ... `p.40`, ...; see
/// [`LearnerEvolver::with_step_log`]): P and the margin of every cycle.
pub(crate) const STEP_LOG: [&str; 2] = ["p", "margin"];

/// [`STEP_LOG`] and DFQL's rule counts after every cycle.
pub(crate) const DFQL_STEP_LOG: [&str; 4] = ["p", "margin", "ed_rules", "sd_rules"];

/// DFQL of the humanoid's two hip parameters.
#[derive(Debug)]
pub struct HipDfql;

impl System for HipDfql {
    const KIND: &'static str = "hip-dfql";
    const ABOUT: &'static str = "dynamic fuzzy Q-learning of a humanoid's hip trajectory (ZMP), [dfql], [task], [robot], [terrain], [inputs]";
    type Config = HipDfqlConfig;
    type Evolver = DfqlRun;

    fn check(c: &HipDfqlConfig, src: &Src<'_>) -> Result<()> {
        c.dfql.check().map_err(|e| src.param("dfql", e))?;
        if c.dfql.stage == Stages::Fine && (c.prior.ed.is_none() || c.prior.sd.is_none()) {
            return Err(src.field(
                "dfql",
                "stage",
                "fine",
                "`[prior] ed` and `sd` too: a coarse run's coarse-ed.fll and coarse-sd.fll",
            ));
        }
        c.check_world(src)
    }

    fn resolve(c: &mut HipDfqlConfig, base: &Path, src: &Src<'_>) -> Result<()> {
        c.resolve_world(base, src)?;
        for (key, f) in [("ed", &mut c.prior.ed), ("sd", &mut c.prior.sd)] {
            if let Some(f) = f.as_mut() {
                *f = src.resolve(base, f, "prior", key)?;
            }
        }
        // A prior that does not fit is refused before the run (`[dfql]` and the inputs'
        // ranges were checked before).
        controllers(c).map(|_| ())
    }

    fn files(c: &HipDfqlConfig) -> Vec<PathBuf> {
        let mut f = c.world_files();
        f.extend(c.prior.ed.iter().chain(&c.prior.sd).map(PathBuf::from));
        f
    }

    fn cost(c: &HipDfqlConfig) -> Result<Cost> {
        Ok(c.world_cost())
    }

    fn evolver(c: &HipDfqlConfig) -> Result<DfqlRun> {
        let d = Dfql::new(c.dfql.clone(), c.input_ranges().to_vec())?;
        let (first, plain) = (parts(controllers(c)?), parts([d.clone(), d]));
        // The prior starts the first stage that runs; the fine stage of a two-stage run starts
        // from the coarse stage's rule base.
        let (coarse, fine) = match c.dfql.stage {
            Stages::Fine => (plain, first),
            _ => (first, plain),
        };
        Ok(staged(
            coarse,
            fine,
            c.make_task()?,
            c.dfql.stage,
            &DFQL_STEP_LOG,
        ))
    }

    /// The pictures, and the coarse stage's rule bases `coarse-ed.fll`, `coarse-sd.fll` once its
    /// stopping rule has ended it.
    fn pictures(c: &HipDfqlConfig, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        let (_, state) = run.state()?;
        let s = &state.evolver;
        let mut out = Vec::new();
        if let Some(coarse) = &s.coarse {
            let team = run.evolver.coarse().learner();
            for (part, st) in team.parts().iter().zip(&coarse.learner) {
                let p = run.dir.join(format!("coarse-{}.fll", part.name));
                crate::checkpoint::write_atomic(
                    &p,
                    rule_base_fll(&part.learner, st, &part.name).as_bytes(),
                )?;
                out.push(p);
            }
        }
        out.extend(hip_pictures(run.dir, s, &["ed_rules", "sd_rules"])?);
        out.extend(trajectory_pictures(run.dir, &c.task, &c.robot)?);
        Ok(out)
    }

    fn bench() -> Vec<BenchCase> {
        vec![
            BenchCase {
                name: "hip-cycles",
                parallel: false,
                long: false,
                work: Work::Kernel {
                    unit: "walking cycles",
                    prepare: cycle_pass,
                },
            },
            BenchCase {
                name: "hip-dfql-steps",
                parallel: false,
                long: false,
                work: Work::Kernel {
                    unit: "steps",
                    prepare: dfql_pass,
                },
            },
        ]
    }
}

/// How the FQL baselines' MFs are made.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mfs {
    /// `expert`: 5 evenly spaced centres per input (ends included), neighbours crossing at 0.5,
    /// `sigma = (d/2) / sqrt(2 ln 2)`; `random`: centres uniform in the range, widths uniform in
    /// `[range/20, range/4]` (ours), drawn from the run's generator when it starts (other MFs
    /// for every run seed).
    pub kind: MfKind,
}

/// [`Mfs::kind`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MfKind {
    /// Evenly spaced, crossing at 0.5.
    Expert,
    /// Random centres and widths.
    Random,
}

/// The tables of a `hip-fql` experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HipFqlConfig {
    /// `[problem] type = "hip-fql"`.
    pub problem: ProblemType,
    /// FQL, the same parameters for both controllers.
    pub fql: FqlParams,
    /// The MFs.
    pub mfs: Mfs,
    /// The task.
    #[serde(default)]
    pub task: HipTaskConfig,
    /// The robot.
    #[serde(default)]
    pub robot: RobotRef,
    /// The ground (default flat).
    #[serde(default)]
    pub terrain: TerrainRef,
    /// The inputs' ranges.
    #[serde(default)]
    pub inputs: Inputs,
}

type FqlRun = Staged<Team<HipFqlLearner>, HipTask>;

/// One FQL controller of the hip whose MFs are drawn when the run starts, from the run's
/// generator ([`MfKind::Random`]; the expert MFs draw nothing): its state holds the learner
/// built on them.
#[derive(Clone, Debug)]
pub struct HipFqlLearner {
    params: FqlParams,
    kind: MfKind,
    /// The own parameter's name and range, and P's range.
    name: String,
    ranges: [(f64, f64); 2],
}

/// The state of a [`HipFqlLearner`]: the FQL learner on the run's MFs, and its table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HipFqlState {
    /// The learner (its MFs and rules).
    pub fql: Fql,
    /// Its q-values and traces.
    pub table: FqlState,
}

impl Learner for HipFqlLearner {
    type State = HipFqlState;

    fn init(&self, rng: &mut MasterRng) -> Result<HipFqlState> {
        let [rx, rp] = self.ranges;
        let inputs = vec![
            baseline_variable(&self.name, rx, self.kind, rng),
            baseline_variable("p", rp, self.kind, rng),
        ];
        let fql = Fql::new(self.params.clone(), inputs)?;
        let table = fql.init(rng)?;
        Ok(HipFqlState { fql, table })
    }

    fn begin_trial(&self, s: &mut HipFqlState, trial: u64) {
        s.fql.begin_trial(&mut s.table, trial);
    }

    fn act<R: Rng + ?Sized>(
        &self,
        s: &mut HipFqlState,
        trial: u64,
        x: &[f64],
        rng: &mut R,
        action: &mut [f64],
    ) {
        s.fql.act(&mut s.table, trial, x, rng, action);
    }

    fn learn<R: Rng + ?Sized>(
        &self,
        s: &mut HipFqlState,
        step: &animat_arenas::Step,
        next: &[f64],
        rng: &mut R,
    ) {
        s.fql.learn(&mut s.table, step, next, rng);
    }
}

/// The fine stage keeps the coarse stage's MFs and rules; its q-values are drawn afresh as at
/// the start (uniform in `[q_init, q_init + q_spread]`), except that each rule's best coarse
/// action (the first of equal ones) starts at `q_init + 2 q_spread`: DFQL's rule (`k_q`, the
/// others in `[0, k_q / 2]`) with `k_q = 2 q_spread` above `q_init`.
impl Handoff for HipFqlLearner {
    fn handoff(&self, coarse: &HipFqlState, rng: &mut MasterRng) -> Result<HipFqlState> {
        let fql = coarse.fql.clone();
        let mut table = fql.init(rng)?;
        let na = self.params.actions.len();
        let top = self.params.q_init + 2.0 * self.params.q_spread;
        for i in 0..fql.rule_count() {
            let q = |j: usize| coarse.table.q.get(i * na + j);
            let best = (0..na).fold(0, |b, j| if q(j) > q(b) { j } else { b });
            table.q.set(i * na + best, top);
        }
        Ok(HipFqlState { fql, table })
    }
}

/// The five Gaussian MFs of one input of the FQL baselines.
pub(crate) fn baseline_variable(
    name: &str,
    range: (f64, f64),
    kind: MfKind,
    rng: &mut crate::rng::MasterRng,
) -> Variable {
    let (lo, hi) = range;
    let w = hi - lo;
    let d = w / 4.0;
    let terms = (0..5)
        .map(|k| {
            let (mean, sigma) = match kind {
                MfKind::Expert => (lo + k as f64 * d, 0.5 * d / (2.0 * 2f64.ln()).sqrt()),
                MfKind::Random => (
                    lo + w * rng.random::<f64>(),
                    w * (0.05 + 0.2 * rng.random::<f64>()),
                ),
            };
            Term {
                name: format!("m{k}"),
                mf: Mf::Gaussian { mean, sigma },
            }
        })
        .collect();
    Variable {
        name: name.into(),
        range,
        terms,
    }
}

/// FQL baselines of the humanoid's two hip parameters.
#[derive(Debug)]
pub struct HipFql;

impl System for HipFql {
    const KIND: &'static str = "hip-fql";
    const ABOUT: &'static str = "fuzzy Q-learning baselines (5 x 5 random or expert MFs) of a humanoid's hip trajectory, [fql], [mfs], [task], [robot], [terrain], [inputs]";
    type Config = HipFqlConfig;
    type Evolver = FqlRun;

    fn check(c: &HipFqlConfig, src: &Src<'_>) -> Result<()> {
        c.fql.check().map_err(|e| src.param("fql", e))?;
        if c.fql.prior.is_some() {
            return Err(src.field("fql", "prior", "a prior", "none (not supported here)"));
        }
        c.check_world(src)
    }

    fn resolve(c: &mut HipFqlConfig, base: &Path, src: &Src<'_>) -> Result<()> {
        c.resolve_world(base, src)
    }

    fn files(c: &HipFqlConfig) -> Vec<PathBuf> {
        c.world_files()
    }

    fn cost(c: &HipFqlConfig) -> Result<Cost> {
        Ok(c.world_cost())
    }

    fn evolver(c: &HipFqlConfig) -> Result<FqlRun> {
        let [rx, rp] = c.input_ranges();
        let make = |name: &str| HipFqlLearner {
            params: c.fql.clone(),
            kind: c.mfs.kind,
            name: name.into(),
            ranges: [rx, rp],
        };
        let team = parts([make("xed"), make("xsd")]);
        Ok(staged(
            team.clone(),
            team,
            c.make_task()?,
            Stages::Both,
            &STEP_LOG,
        ))
    }

    fn pictures(c: &HipFqlConfig, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        let (_, state) = run.state()?;
        let mut out = hip_pictures(run.dir, &state.evolver, &[])?;
        out.extend(trajectory_pictures(run.dir, &c.task, &c.robot)?);
        Ok(out)
    }
}

/// The hip trajectory over one walking cycle (step 0, the rear ankle at x = 0) for the starting
/// parameters and those of the last trial's end (from the log): `hip-x.png` and `hip-z.png`,
/// the spline knots marked by crosses.
pub fn trajectory_pictures(
    dir: &Path,
    task: &HipTaskConfig,
    robot: &RobotRef,
) -> Result<Vec<PathBuf>> {
    use crate::plot::{Series, lines, read_log};
    use animat_arenas::humanoid::Walk;
    use plotters::style::RGBColor;
    let log = read_log(dir)?;
    let last = log.last();
    let get = |k: &str, d: f64| last.and_then(|v| v[k].as_f64()).unwrap_or(d);
    let end = (get("xed_last", task.xed), get("xsd_last", task.xsd));
    let r = load_robot(robot)?;
    let g = &task.gait;
    let (ds, tc, td) = (g.step_length, g.period, g.double_support);
    let n = 180;
    let times: Vec<f64> = (0..=n).map(|i| i as f64 * tc / n as f64).collect();
    let mut curves = Vec::new();
    for (xed, xsd) in [(task.xed, task.xsd), end] {
        let w = Walk::new(g, r.ankle_height, xed, xsd)?;
        let hip: Vec<(f64, f64)> = times.iter().map(|&t| w.hip(t)).collect();
        curves.push((xed, xsd, hip));
    }
    let cross = |t: f64, y: f64, dt: f64, dy: f64| {
        [
            vec![(t - dt, y - dy), (t + dt, y + dy)],
            vec![(t - dt, y + dy), (t + dt, y - dy)],
        ]
    };
    let colors = [RGBColor(200, 40, 40), RGBColor(0, 90, 200)];
    let mut out = Vec::new();
    for (axis, file) in [(0usize, "hip-x.png"), (1, "hip-z.png")] {
        let labels: Vec<String> = curves
            .iter()
            .zip(["start", "end of the last trial"])
            .map(|((xed, xsd, _), which)| format!("{which}: Xed = {xed:.3}, Xsd = {xsd:.3} m"))
            .collect();
        let mut series = Vec::new();
        for (k, (xed, xsd, hip)) in curves.iter().enumerate() {
            series.push(Series {
                label: &labels[k],
                points: times
                    .iter()
                    .zip(hip)
                    .map(|(&t, h)| (t, if axis == 0 { h.0 } else { h.1 }))
                    .collect(),
                color: colors[k],
            });
            let knots: Vec<(f64, f64)> = if axis == 0 {
                vec![(0.0, *xed), (td, ds - xsd), (tc, ds + xed)]
            } else {
                vec![(0.5 * td, g.h_min), (td + 0.5 * (tc - td), g.h_max)]
            };
            let dy = if axis == 0 { 0.006 } else { 0.0006 };
            for (t, y) in knots {
                for c in cross(t, y, 0.01, dy) {
                    series.push(Series {
                        label: "",
                        points: c,
                        color: RGBColor(0, 0, 0),
                    });
                }
            }
        }
        let p = dir.join(file);
        let (title, y) = if axis == 0 {
            (
                "hip x over one walking cycle (x: spline knots)",
                "hip x (m, rear ankle at 0)",
            )
        } else {
            (
                "hip height over one walking cycle (the same for every Xed, Xsd; x: knots)",
                "hip z (m)",
            )
        };
        lines(&p, title, "time in the cycle (s)", y, &series)?;
        out.push(p);
    }
    Ok(out)
}

/// The stages of `state` that have run: the coarse one (as its stopping rule ended it, or
/// running) and the fine one, each with its name.
fn stages_of<S>(state: &StagedState<S>) -> Vec<(&'static str, &LearnState<S>)> {
    let mut out = Vec::new();
    match (state.phase, &state.coarse) {
        (crate::learn::Phase::Coarse, _) => out.push(("coarse", &state.current)),
        (crate::learn::Phase::Fine, coarse) => {
            if let Some(c) = coarse {
                out.push(("coarse", c));
            }
            out.push(("fine", &state.current));
        }
    }
    out
}

fn hip_pictures<S>(dir: &Path, state: &StagedState<S>, rules: &[&str]) -> Result<Vec<PathBuf>> {
    use crate::plot::{Series, column, lines, read_log, step_column};
    use plotters::style::RGBColor;
    let log = read_log(dir)?;
    let mut out = Vec::new();
    // The last cycle of each trial, by stage (the log's `stage`: 1 coarse, 2 fine).
    let stage = column(&log, "stage");
    let of_stage = |points: Vec<(f64, f64)>, k: f64| -> Vec<(f64, f64)> {
        points
            .into_iter()
            .zip(&stage)
            .filter(|(_, s)| s.1 == k)
            .map(|(p, _)| p)
            .collect()
    };
    let path = dir.join("p-per-trial.png");
    let (p, margin) = (column(&log, "p_last"), column(&log, "margin_last"));
    let series = [
        (
            "P, coarse stage",
            of_stage(p.clone(), 1.0),
            RGBColor(0, 90, 200),
        ),
        ("P, fine stage", of_stage(p, 2.0), RGBColor(0, 170, 230)),
        (
            "margin, coarse stage",
            of_stage(margin.clone(), 1.0),
            RGBColor(200, 40, 40),
        ),
        (
            "margin, fine stage",
            of_stage(margin, 2.0),
            RGBColor(230, 130, 40),
        ),
    ];
    let series: Vec<Series> = series
        .into_iter()
        .filter(|(_, points, _)| !points.is_empty())
        .map(|(label, points, color)| Series {
            label,
            points,
            color,
        })
        .collect();
    lines(
        &path,
        "last cycle of each trial (coarse stage, then fine stage)",
        "trial",
        "m",
        &series,
    )?;
    out.push(path);
    let path = dir.join("p-per-cycle.png");
    lines(
        &path,
        "every walking cycle of every trial (each trial starts from the starting parameters)",
        "walking cycle",
        "m",
        &[
            Series {
                label: "P (mean |ZMP error|)",
                points: step_column(&log, "p"),
                color: RGBColor(0, 90, 200),
            },
            Series {
                label: "stability margin",
                points: step_column(&log, "margin"),
                color: RGBColor(200, 40, 40),
            },
        ],
    )?;
    out.push(path);
    if !rules.is_empty() {
        let p = dir.join("rules.png");
        let colors = [RGBColor(0, 90, 200), RGBColor(200, 40, 40)];
        let series: Vec<Series> = rules
            .iter()
            .zip(colors)
            .map(|(n, color)| Series {
                label: n,
                points: step_column(&log, n),
                color,
            })
            .collect();
        lines(
            &p,
            "DFQL rules after each walking cycle (all trials, both stages)",
            "walking cycle",
            "rules",
            &series,
        )?;
        out.push(p);
    }
    let series = |ep: &Episode, name: &str| -> Vec<(f64, f64)> {
        ep.trace(name)
            .unwrap_or(&[])
            .iter()
            .enumerate()
            .map(|(k, &v)| ((k + 1) as f64, v))
            .collect()
    };
    // Figure 8 of each stage: the ZMP of the starting parameters and of the stage's last
    // trial's last cycle.
    for (which, st) in stages_of(state) {
        let Some(ep) = &st.last else { continue };
        let p = dir.join(format!("cycles-{which}.png"));
        lines(
            &p,
            &format!("{which} stage, trial {}: per walking cycle", ep.trial),
            "cycle",
            "m",
            &[
                Series {
                    label: "P",
                    points: series(ep, "p"),
                    color: RGBColor(0, 90, 200),
                },
                Series {
                    label: "margin",
                    points: series(ep, "margin"),
                    color: RGBColor(200, 40, 40),
                },
                Series {
                    label: "Xed",
                    points: series(ep, "xed"),
                    color: RGBColor(0, 150, 60),
                },
                Series {
                    label: "Xsd",
                    points: series(ep, "xsd"),
                    color: RGBColor(150, 100, 0),
                },
            ],
        )?;
        out.push(p);
        let p = dir.join(format!("zmp-{which}.png"));
        let t = |name: &str| -> Vec<(f64, f64)> {
            ep.trace(name)
                .unwrap_or(&[])
                .iter()
                .enumerate()
                .map(|(k, &v)| (k as f64 * 0.01, v))
                .collect()
        };
        crate::plot::lines_over_bands(
            &p,
            &format!(
                "{which} stage, trial {}: ZMP before (starting parameters) and after its last cycle",
                ep.trial
            ),
            "time in the cycle (s, 10 ms samples)",
            "x (m, rear ankle at 0)",
            &[crate::plot::Band {
                label: "stable region (support polygon)",
                lower: t("lo_end"),
                upper: t("hi_end"),
                color: RGBColor(205, 235, 205),
            }],
            &[
                Series {
                    label: "ZMP, starting parameters",
                    points: t("zmp_start"),
                    color: RGBColor(200, 40, 40),
                },
                Series {
                    label: "ZMP, last cycle",
                    points: t("zmp_end"),
                    color: RGBColor(0, 90, 200),
                },
                Series {
                    label: "ideal ZMP",
                    points: t("ideal_end"),
                    color: RGBColor(0, 0, 0),
                },
            ],
        )?;
        out.push(p);
    }
    Ok(out)
}

/// Figure 9 of the DFQL hip-gait paper over many seeds: for each method (a label and the run
/// folders of its seeds, as `animat seeds` or `compare` writes them), the median and quartiles
/// over seeds of P at each trial's last cycle (`p_last`) per trial of each stage, one picture a
/// stage: `learning-coarse.png` (x: the trial within the coarse stage; a seed whose coarse
/// stage has ended no longer counts) and `learning-fine.png` (x: the trial within the fine
/// stage), written into `out`.
pub fn learning_curves(out: &Path, methods: &[(&str, Vec<PathBuf>)]) -> Result<Vec<PathBuf>> {
    use crate::plot::{MedianBand, PALETTE, bands, per_x_quartiles, read_log};
    let mut per_stage: [Vec<MedianBand<'_>>; 2] = [Vec::new(), Vec::new()];
    for (k, (label, dirs)) in methods.iter().enumerate() {
        let mut runs: [Vec<Vec<(f64, f64)>>; 2] = [Vec::new(), Vec::new()];
        for d in dirs {
            let log = read_log(d)?;
            let mut seed: [Vec<(f64, f64)>; 2] = [Vec::new(), Vec::new()];
            for row in &log {
                let get = |n: &str| row[n].as_f64();
                if let (Some(st), Some(t), Some(p)) =
                    (get("stage"), get("stage_trial"), get("p_last"))
                    && (st == 1.0 || st == 2.0)
                {
                    seed[st as usize - 1].push((t, p));
                }
            }
            for (r, s) in runs.iter_mut().zip(seed) {
                r.push(s);
            }
        }
        for (bands, r) in per_stage.iter_mut().zip(&runs) {
            bands.push(MedianBand {
                label,
                color: PALETTE[k % PALETTE.len()],
                rows: per_x_quartiles(r),
            });
        }
    }
    let mut written = Vec::new();
    for (which, b) in ["coarse", "fine"].iter().zip(&per_stage) {
        let p = out.join(format!("learning-{which}.png"));
        let seeds = methods.first().map_or(0, |m| m.1.len());
        bands(
            &p,
            &format!(
                "{which} stage: P at each trial's last cycle, median (thick) and quartiles of {seeds} seeds (those still in the stage)"
            ),
            &format!("trial of the {which} stage"),
            "P (m)",
            b,
        )?;
        written.push(p);
    }
    Ok(written)
}

fn cycle_pass() -> Result<Pass> {
    use animat_arenas::humanoid::{Gait, evaluate_cycle};
    let (r, g) = (HumanoidRobot::default(), Gait::default());
    Ok(Box::new(move |_| {
        let n = 200;
        for k in 0..n {
            let x = 0.2 * (k as f64 / n as f64);
            std::hint::black_box(evaluate_cycle(&r, &g, x, 0.2 - x)?);
        }
        Ok((
            n as f64,
            "default robot and gait, 90 ZMP samples a cycle".into(),
        ))
    }))
}

fn dfql_pass() -> Result<Pass> {
    let c = HipDfqlConfig {
        problem: ProblemType::new(HipDfql::KIND),
        dfql: DfqlParams::default(),
        task: HipTaskConfig::default(),
        robot: RobotRef::default(),
        terrain: TerrainRef::default(),
        inputs: Inputs::default(),
        prior: HipPrior::default(),
    };
    let run = HipDfql::build(&c)?;
    let trials = 5;
    Ok(Box::new(move |k| {
        // Every pass starts from a fresh learner: each times the first trials of learning.
        let coarse = run.coarse();
        let mut state = Learner::init(coarse.learner(), &mut crate::rng::master(1))?;
        let mut steps = 0;
        for t in 0..trials {
            steps += coarse
                .trial(&mut state, t + 1, k * trials + t)?
                .0
                .rewards
                .len();
        }
        Ok((
            steps as f64,
            format!(
                "two DFQL controllers, {trials} coarse-stage trials of 40 walking cycles, arena included"
            ),
        ))
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::Evolver;

    fn dfql() -> HipDfqlConfig {
        HipDfqlConfig {
            problem: ProblemType::new(HipDfql::KIND),
            dfql: DfqlParams::default(),
            task: HipTaskConfig {
                cycles: 10,
                coarse_trials: 2,
                ..HipTaskConfig::default()
            },
            robot: RobotRef::default(),
            terrain: TerrainRef::default(),
            inputs: Inputs::default(),
            prior: HipPrior::default(),
        }
    }

    #[test]
    fn dfql_trials_are_reproducible_and_grow_rules() {
        let run = HipDfql::build(&dfql()).unwrap();
        let go = || {
            let mut rng = crate::rng::master(5);
            let (mut s, _) = run.init(&mut rng).unwrap();
            let mut reports = Vec::new();
            for g in 1..=3 {
                reports.push(run.step(&mut s, g, &mut rng).unwrap().extra);
            }
            (s, reports)
        };
        let (a, ra) = go();
        let (b, rb) = go();
        assert_eq!(a, b);
        assert_eq!(ra, rb);
        let rules = ra[2].iter().find(|(n, _)| n == "ed_rules").unwrap().1;
        assert!(rules >= 1.0);
        // Trials 1 and 2 are the coarse stage (its budget), trial 3 the fine one, which
        // started from the coarse stage's units.
        let get = |r: &[(String, f64)], k: &str| r.iter().find(|(n, _)| n == k).unwrap().1;
        let stages: Vec<f64> = ra.iter().map(|r| get(r, "stage")).collect();
        assert_eq!(stages, vec![1.0, 1.0, 2.0]);
        assert_eq!(get(&ra[1], "converged"), 2.0);
        assert_eq!(get(&ra[2], "stage_trial"), 1.0);
        let coarse = a.coarse.as_ref().unwrap();
        let start = a.fine_start.as_ref().unwrap();
        for (c, f) in coarse.learner.iter().zip(start) {
            assert_eq!((&c.centres, &c.rules), (&f.centres, &f.rules));
            for (wc, wf) in c.widths.iter().flatten().zip(f.widths.iter().flatten()) {
                assert!((wc - wf).abs() < 1e-15 * wc.abs().max(1.0), "{wc} {wf}");
            }
        }
        assert_eq!(coarse.last.as_ref().unwrap().trial, 2);
        let ep = a.current.last.unwrap();
        assert_eq!(ep.trial, 3);
        assert_eq!(ep.rewards.len(), 10);
        let p = ep.trace("p").unwrap();
        assert_eq!(p.len(), 10);
        // The log's p_mean is the mean P of the trial's cycles, p_last its last.
        let get = |k: &str| ra[2].iter().find(|(n, _)| n == k).unwrap().1;
        assert_eq!(get("p_mean"), p.iter().sum::<f64>() / 10.0);
        assert_eq!(get("p_last"), p[9]);
        assert_eq!(ep.trace("zmp_start").unwrap().len(), 90);
        // Every cycle's P and rule counts are in the log line too (`p.1` ... `p.10`).
        for (k, &v) in p.iter().enumerate() {
            assert_eq!(get(&format!("p.{}", k + 1)), v);
        }
        assert!(ra[2].iter().all(|(n, _)| n != "p.11"));
        let rules = ep.trace("ed_rules").unwrap();
        assert_eq!(rules.len(), 10);
        assert!(rules.windows(2).all(|w| w[0] <= w[1]), "{rules:?}");
        assert_eq!(get("ed_rules.10"), get("ed_rules"));
        assert_eq!(get("sd_rules.10"), get("sd_rules"));
        // The first cycle of the first trial already has the rule made at its input.
        let first = ra[0].iter().find(|(n, _)| n == "ed_rules.1").unwrap().1;
        assert!(first >= 1.0 && first <= get("ed_rules.1"));
    }

    #[test]
    fn expert_mfs_cross_at_one_half() {
        let mut rng = crate::rng::master(1);
        let v = baseline_variable("x", (0.0, 0.2), MfKind::Expert, &mut rng);
        let m = |t: usize, x: f64| v.terms[t].mf.membership(x, 0.0);
        assert!((m(0, 0.025) - 0.5).abs() < 1e-12 && (m(1, 0.025) - 0.5).abs() < 1e-12);
        assert!((m(4, 0.2) - 1.0).abs() < 1e-12);
    }
}
