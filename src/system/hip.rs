//! The humanoid's hip trajectory tuned by reinforcement learning (the DFQL hip-gait paper): two controllers, one
//! for `Xed` and one for `Xsd`, trained together on one fuzzy reward; one learner step is one
//! walking cycle, one iteration one trial of cycles.
//!
//! * `hip-dfql`: dynamic fuzzy Q-learning, no rules at the start.
//! * `hip-fql`: the FQL baselines, 25 predefined rules (5 x 5 Gaussian MFs) per controller,
//!   `random` or `expert` MFs.
//!
//! Each controller reads its own parameter and the last cycle's performance index P.

use std::path::{Path, PathBuf};

use animat_arenas::humanoid::{HIP_SERIES, HipTask, HipTaskConfig, HumanoidRobot, Terrain};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use super::{BenchCase, Pass, ProblemType, RunFolder, Src, System, Work};
use crate::Result;
use crate::fuzzy::{Mf, Term, Variable};
use crate::learn::{
    Dfql, DfqlParams, Episode, Fql, FqlParams, LearnState, LearnerEvolver, Part, Team, Traced,
};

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
    /// Prior rule bases (seed section H; default none: DFQL starts with no rules).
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

type DfqlRun = LearnerEvolver<Team<Dfql>, HipTask>;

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

    fn evolver(c: &HipDfqlConfig) -> Result<DfqlRun> {
        Ok(
            LearnerEvolver::new(parts(controllers(c)?), c.make_task()?, c.task.cycles)
                .with_step_log(&DFQL_STEP_LOG),
        )
    }

    fn pictures(c: &HipDfqlConfig, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        let (_, state) = run.state()?;
        let mut out = hip_pictures(run.dir, &state.evolver, &["ed_rules", "sd_rules"])?;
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
    /// `[range/20, range/4]` (ours), drawn from `seed`.
    pub kind: MfKind,
    /// The seed of the random MFs (the same MFs for every run seed, ours).
    #[serde(default)]
    pub seed: u64,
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

type FqlRun = LearnerEvolver<Team<Fql>, HipTask>;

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

    fn evolver(c: &HipFqlConfig) -> Result<FqlRun> {
        let task = c.make_task()?;
        let [rx, rp] = c.input_ranges();
        let mut rng = crate::rng::MasterRng::seed_from_u64(c.mfs.seed);
        let mut make = |name: &str| -> Result<Fql> {
            let inputs = vec![
                baseline_variable(name, rx, c.mfs.kind, &mut rng),
                baseline_variable("p", rp, c.mfs.kind, &mut rng),
            ];
            Fql::new(c.fql.clone(), inputs)
        };
        let ed = make("xed")?;
        let sd = make("xsd")?;
        Ok(LearnerEvolver::new(parts([ed, sd]), task, c.task.cycles).with_step_log(&STEP_LOG))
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

fn hip_pictures<S>(dir: &Path, state: &LearnState<S>, rules: &[&str]) -> Result<Vec<PathBuf>> {
    use crate::plot::{Series, column, lines, read_log, step_column};
    use plotters::style::RGBColor;
    let log = read_log(dir)?;
    let mut out = Vec::new();
    // The last cycle of each trial, and every walking cycle of every trial (the log's
    // per-cycle columns).
    for (file, title, x, p, margin) in [
        (
            "p-per-trial.png",
            "last cycle of each trial",
            "trial",
            column(&log, "p_last"),
            column(&log, "margin_last"),
        ),
        (
            "p-per-cycle.png",
            "every walking cycle of every trial (each trial starts from the starting parameters)",
            "walking cycle",
            step_column(&log, "p"),
            step_column(&log, "margin"),
        ),
    ] {
        let path = dir.join(file);
        let p_line = Series {
            label: "P (mean |ZMP error|)",
            points: p,
            color: RGBColor(0, 90, 200),
        };
        let margin_line = Series {
            label: "stability margin",
            points: margin,
            color: RGBColor(200, 40, 40),
        };
        lines(&path, title, x, "m", &[p_line, margin_line])?;
        out.push(path);
    }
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
            "DFQL rules after each walking cycle (all trials)",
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
    for (which, ep) in [("first", &state.first), ("last", &state.last)] {
        let Some(ep) = ep else { continue };
        let p = dir.join(format!("cycles-{which}.png"));
        lines(
            &p,
            &format!("trial {}: per walking cycle", ep.trial),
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
                "trial {}: ZMP at the start and after the last cycle",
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
        let mut state = crate::learn::Learner::init(run.learner(), &mut crate::rng::master(1))?;
        let mut steps = 0;
        for t in 0..trials {
            steps += run
                .trial(&mut state, t + 1, k * trials + t)?
                .0
                .rewards
                .len();
        }
        Ok((
            steps as f64,
            format!("two DFQL controllers, {trials} trials of 40 walking cycles, arena included"),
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
                coarse_cycles: 5,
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
        let ep = a.last.unwrap();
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
