//! TSK identification as a system (`[problem] type = "tsk-identify"`): hybrid learning of a
//! first-order TSK model on a data set, one epoch per generation, so the log, progress bar,
//! Ctrl-C, checkpoints and resume work as for any evolver.
//!
//! ```toml
//! name = "mackey-glass"
//! generations = 9            # generation 0 is the first epoch: ten epochs
//!
//! [problem]
//! type = "tsk-identify"
//!
//! [data]
//! train = "../tests/data/tsk/mg_train.csv"   # relative to the experiment file
//! check = "../tests/data/tsk/mg_check.csv"   # optional: the score and the best model use it
//! inputs = ["x_t18", "x_t12", "x_t6", "x_t"] # column names (or 1-based numbers)
//! outputs = ["y"]
//! lag = 0                    # outputs of row t + lag against inputs of row t
//!
//! [tsk]
//! init = "grid"              # or "cluster" (subtractive clustering)
//! mfs = 2                    # grid: membership functions per input
//! # radius = 0.5, squash = 1.5 (cluster); mf = "bell" | "gauss"; ridge = 1e-6; step_size = 0.01
//! ```
//!
//! The score of a generation is the RMSE on the check data when given, else on the training
//! data (minimised); the run's best is the model of the best epoch. The experiment's `target`
//! is the error goal.

use std::path::{Path, PathBuf};

use animat_genomes::{Objective, Stats};
use serde::{Deserialize, Serialize};

use super::{ProblemType, System, Workload};
use crate::evolve::{Evolver, Report};
use crate::experiment::Src;
use crate::rng::MasterRng;
use crate::tsk::{Dataset, Hybrid, HybridParams, MfShape, TskModel, rmse_all};
use crate::{Error, Result};

/// How the initial model is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Init {
    /// Subtractive clustering on the joint input-output data (as `genfis2`): one rule per centre.
    Cluster,
    /// A grid partition (as `genfis1`): `mfs` membership functions per input, every combination.
    Grid,
}

/// The `[data]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataSpec {
    /// The training CSV (relative to the experiment file).
    pub train: String,
    /// The check CSV (same columns), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check: Option<String>,
    /// The input columns (names, or 1-based numbers).
    pub inputs: Vec<String>,
    /// The output columns.
    pub outputs: Vec<String>,
    /// Outputs of row `t + lag` against inputs of row `t` (1 = one step ahead).
    #[serde(default)]
    pub lag: usize,
}

impl DataSpec {
    /// Loads the training and check data.
    pub fn load(&self) -> Result<(Dataset, Option<Dataset>)> {
        let load = |p: &str| Dataset::load(Path::new(p), &self.inputs, &self.outputs, self.lag);
        let train = load(&self.train)?;
        let check = self.check.as_deref().map(load).transpose()?;
        Ok((train, check))
    }
}

/// The `[tsk]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TskSpec {
    /// How the initial model is built (default: clustering).
    #[serde(default = "cluster")]
    pub init: Init,
    /// Clustering radius in the unit hypercube.
    #[serde(default = "half")]
    pub radius: f64,
    /// Clustering squash factor (`r_b = squash radius`; the seed's 1.5, MATLAB's 1.25).
    #[serde(default = "one_and_half")]
    pub squash: f64,
    /// Grid: membership functions per input.
    #[serde(default = "two")]
    pub mfs: usize,
    /// Membership function shape (default: Gaussian for clustering, bell for the grid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mf: Option<MfShape>,
    /// Ridge of the consequents' least squares.
    #[serde(default = "ridge")]
    pub ridge: f64,
    /// Initial step size of the premise gradient step.
    #[serde(default = "step")]
    pub step_size: f64,
}

fn cluster() -> Init {
    Init::Cluster
}
fn half() -> f64 {
    0.5
}
fn one_and_half() -> f64 {
    1.5
}
fn two() -> usize {
    2
}
fn ridge() -> f64 {
    1e-6
}
fn step() -> f64 {
    0.01
}

impl Default for TskSpec {
    fn default() -> Self {
        Self {
            init: Init::Cluster,
            radius: half(),
            squash: one_and_half(),
            mfs: two(),
            mf: None,
            ridge: ridge(),
            step_size: step(),
        }
    }
}

impl TskSpec {
    /// The hybrid-learning settings.
    pub fn params(&self) -> HybridParams {
        HybridParams {
            ridge: self.ridge,
            step_size: self.step_size,
            ..HybridParams::default()
        }
    }

    /// The membership function shape.
    pub fn shape(&self) -> MfShape {
        self.mf.unwrap_or(match self.init {
            Init::Cluster => MfShape::Gauss,
            Init::Grid => MfShape::Bell,
        })
    }

    /// The initial model for `train`.
    pub fn model(&self, train: &Dataset) -> Result<TskModel> {
        match self.init {
            Init::Cluster => TskModel::from_clusters(train, self.radius, self.squash, self.shape()),
            Init::Grid => TskModel::grid(train, self.mfs, self.shape()),
        }
    }

    fn check(&self, src: &Src<'_>) -> Result<()> {
        let pos = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(src.field("tsk", key, v, "a positive number"))
            }
        };
        pos("radius", self.radius)?;
        pos("squash", self.squash)?;
        pos("step_size", self.step_size)?;
        if !(self.ridge.is_finite() && self.ridge >= 0.0) {
            return Err(src.field("tsk", "ridge", self.ridge, "a number >= 0"));
        }
        if self.mfs < 2 {
            return Err(src.field("tsk", "mfs", self.mfs, "at least 2"));
        }
        Ok(())
    }
}

/// The tables of an identification experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TskConfig {
    /// `[problem] type = "tsk-identify"`.
    pub problem: ProblemType,
    /// The data.
    pub data: DataSpec,
    /// The model and its learning.
    #[serde(default)]
    pub tsk: TskSpec,
}

/// Hybrid learning of a TSK model.
#[derive(Debug)]
pub struct TskIdentify;

/// The evolver: the data and the settings; the state is the [`Hybrid`] learning.
#[derive(Debug)]
pub struct TskEvolver {
    /// Training data.
    pub train: Dataset,
    /// Check data.
    pub check: Option<Dataset>,
    /// The settings.
    pub spec: TskSpec,
}

impl TskEvolver {
    fn report(&self, h: &Hybrid) -> Report<TskModel> {
        let train = h.error();
        let check = self.check.as_ref().map(|c| rmse_all(&h.model, c));
        let score = check.unwrap_or(train);
        let mut extra = vec![
            ("train_rmse".to_string(), train),
            ("step_size".to_string(), h.step_size),
            ("rules".to_string(), h.model.n_rules() as f64),
        ];
        if let Some(c) = check {
            extra.push(("check_rmse".to_string(), c));
        }
        Report {
            stats: Stats::of(&[score], Objective::Minimize),
            evaluations: self.train.len() as u64,
            champion: Some((score, h.model.clone())),
            extra,
        }
    }
}

impl Evolver for TskEvolver {
    type State = Hybrid;
    type Best = TskModel;

    fn objective(&self) -> Objective {
        Objective::Minimize
    }

    fn init(&self, _rng: &mut MasterRng) -> Result<(Hybrid, Report<TskModel>)> {
        let model = self.spec.model(&self.train)?;
        let h = Hybrid::start(model, &self.train, &self.spec.params())?;
        let r = self.report(&h);
        Ok((h, r))
    }

    fn step(
        &self,
        state: &mut Hybrid,
        _generation: u64,
        _rng: &mut MasterRng,
    ) -> Result<Report<TskModel>> {
        state.epoch(&self.train, &self.spec.params())?;
        Ok(self.report(state))
    }
}

impl System for TskIdentify {
    const KIND: &'static str = "tsk-identify";
    const ABOUT: &'static str = "TSK neuro-fuzzy identification by hybrid learning (one epoch per generation), [data] and [tsk]";
    type Config = TskConfig;
    type Evolver = TskEvolver;

    fn check(c: &TskConfig, src: &Src<'_>) -> Result<()> {
        if c.data.inputs.is_empty() {
            return Err(src.field("data", "inputs", "[]", "at least one column"));
        }
        if c.data.outputs.is_empty() {
            return Err(src.field("data", "outputs", "[]", "at least one column"));
        }
        c.tsk.check(src)
    }

    fn resolve(c: &mut TskConfig, base: &Path, src: &Src<'_>) -> Result<()> {
        c.data.train = src.resolve(base, &c.data.train, "data", "train")?;
        if let Some(p) = &c.data.check {
            c.data.check = Some(src.resolve(base, p, "data", "check")?);
        }
        c.data.load().map_err(|e| src.msg(format!("[data]: {e}")))?;
        Ok(())
    }

    fn files(c: &TskConfig) -> Vec<PathBuf> {
        let mut v = vec![PathBuf::from(&c.data.train)];
        v.extend(c.data.check.iter().map(PathBuf::from));
        v
    }

    fn workloads() -> Vec<Workload> {
        vec![
            Workload {
                name: "tsk-mg-grid",
                measure: |runs| measure_fit("tsk-mg-grid", MG_GRID, runs),
                parallel: false,
            },
            Workload {
                name: "tsk-mg-grid-30",
                measure: |runs| {
                    let text = MG_GRID.replace("generations = 9", "generations = 29");
                    measure_fit("tsk-mg-grid-30", &text, runs)
                },
                parallel: false,
            },
            Workload {
                name: "tsk-mg-grid-step05",
                measure: |runs| {
                    let text = MG_GRID.replace("step_size = 0.01", "step_size = 0.05");
                    measure_fit("tsk-mg-grid-step05", &text, runs)
                },
                parallel: false,
            },
            Workload {
                name: "tsk-mg-cluster",
                measure: |runs| measure_fit("tsk-mg-cluster", MG_CLUSTER, runs),
                parallel: false,
            },
            Workload {
                name: "tsk-subclust-100k",
                measure: |runs| measure_subclust(100_000, 5, runs),
                parallel: true,
            },
            Workload {
                name: "tsk-identify-1k-4",
                measure: |runs| measure_identify(1_000, 4, runs),
                parallel: true,
            },
            Workload {
                name: "tsk-identify-10k-4",
                measure: |runs| measure_identify(10_000, 4, runs),
                parallel: true,
            },
            Workload {
                name: "tsk-identify-100k-4",
                measure: |runs| measure_identify(100_000, 4, runs),
                parallel: true,
            },
            Workload {
                name: "tsk-identify-1k-12",
                measure: |runs| measure_identify(1_000, 12, runs),
                parallel: true,
            },
            Workload {
                name: "tsk-identify-10k-12",
                measure: |runs| measure_identify(10_000, 12, runs),
                parallel: true,
            },
            Workload {
                name: "tsk-identify-100k-12",
                measure: |runs| measure_identify(100_000, 12, runs),
                parallel: true,
            },
        ]
    }

    fn evolver(c: &TskConfig) -> Result<TskEvolver> {
        let (train, check) = c.data.load()?;
        if let Some(ch) = &check
            && (ch.inputs != train.inputs || ch.outputs != train.outputs)
        {
            return Err(Error::Other(format!(
                "the check data's columns {:?} -> {:?} differ from the training data's {:?} -> {:?}",
                ch.inputs, ch.outputs, train.inputs, train.outputs
            )));
        }
        Ok(TskEvolver {
            train,
            check,
            spec: c.tsk.clone(),
        })
    }
}

/// What `animat identify` is asked.
#[derive(Clone, Debug)]
pub struct IdentifyOptions {
    /// The training CSV.
    pub train: PathBuf,
    /// The check CSV.
    pub check: Option<PathBuf>,
    /// Input columns.
    pub inputs: Vec<String>,
    /// Output columns.
    pub outputs: Vec<String>,
    /// Outputs of row `t + lag` against inputs of row `t`.
    pub lag: usize,
    /// The model and its learning (`init = grid` for `--grid`).
    pub tsk: TskSpec,
    /// Epochs (MATLAB's count: at least 1).
    pub epochs: u64,
    /// The error goal: stop when the score (check RMSE with check data, else training RMSE)
    /// reaches it.
    pub goal: Option<f64>,
    /// The run folder; the model is saved there as `model.fis` and `model.json`.
    pub out: PathBuf,
    /// Show a progress bar.
    pub progress: bool,
    /// The stop signal (Ctrl-C).
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// What `animat identify` found.
#[derive(Clone, Debug)]
pub struct Identified {
    /// The model of the best epoch.
    pub model: TskModel,
    /// The epoch it comes from (1-based).
    pub epoch: u64,
    /// Its measures on the training data.
    pub train: crate::tsk::Fit,
    /// Its measures on the check data.
    pub check: Option<crate::tsk::Fit>,
    /// The run.
    pub summary: crate::run::Summary,
    /// The files written: `model.fis`, `model.json`.
    pub files: Vec<PathBuf>,
}

/// Identifies a TSK model as `animat identify` does: builds the experiment in memory, runs it
/// through [`crate::run::start`] in `opts.out` (log, checkpoints, `best.json`, resumable with
/// `animat resume`), then measures the best epoch's model and saves it as `.fis` and JSON.
pub fn identify(opts: &IdentifyOptions) -> Result<Identified> {
    use crate::experiment::Experiment;
    use crate::system::Configured;
    if opts.epochs < 1 {
        return Err(Error::param("epochs", opts.epochs, "at least 1"));
    }
    if let Some(g) = opts.goal
        && !(g.is_finite() && g >= 0.0)
    {
        return Err(Error::param("goal", g, "an error >= 0"));
    }
    let cwd = std::env::current_dir().map_err(|e| Error::io(".", e))?;
    let text = |p: &Path| p.display().to_string();
    let mut config = TskConfig {
        problem: ProblemType::new(TskIdentify::KIND),
        data: DataSpec {
            train: text(&opts.train),
            check: opts.check.as_deref().map(text),
            inputs: opts.inputs.clone(),
            outputs: opts.outputs.clone(),
            lag: opts.lag,
        },
        tsk: opts.tsk.clone(),
    };
    let src = Src::new("", "animat identify");
    TskIdentify::check(&config, &src)?;
    TskIdentify::resolve(&mut config, &cwd, &src)?;
    let name = opts
        .train
        .file_stem()
        .map_or("tsk".to_string(), |s| s.to_string_lossy().into_owned());
    let exp = Experiment {
        name: format!("identify-{name}"),
        seed: 0,
        generations: Some(opts.epochs - 1),
        target: opts.goal,
        threads: 0,
        checkpoint: Default::default(),
        islands: None,
        system: Box::new(Configured::<TskIdentify> {
            config: config.clone(),
        }),
    };
    let summary = crate::run::start(
        &exp,
        &opts.out,
        &crate::run::RunOptions {
            generations: None,
            threads: None,
            stop: opts.stop.clone(),
            progress: opts.progress,
        },
    )?;
    let best_path = opts.out.join("best.json");
    let best_text = std::fs::read_to_string(&best_path).map_err(|e| Error::io(&best_path, e))?;
    let best: crate::executor::Best<TskModel> = serde_json::from_str(&best_text)
        .map_err(|e| Error::Other(format!("{}: {e}", best_path.display())))?;
    let mut model = best.individual;
    model.name = name;
    let (train, check) = config.data.load()?;
    let train_fit = crate::tsk::measure(&model, &train)?;
    let check_fit = check
        .as_ref()
        .map(|c| crate::tsk::measure(&model, c))
        .transpose()?;
    let fis = opts.out.join("model.fis");
    model.to_system().save(&fis)?;
    let json_path = opts.out.join("model.json");
    let json = serde_json::to_string_pretty(&model).map_err(|e| Error::Other(e.to_string()))?;
    crate::checkpoint::write_atomic(&json_path, json.as_bytes())?;
    Ok(Identified {
        model,
        epoch: best.generation + 1,
        train: train_fit,
        check: check_fit,
        summary,
        files: vec![fis, json_path],
    })
}

/// The shipped Mackey-Glass experiment: 16-rule grid, ten epochs.
pub const MG_GRID: &str = include_str!("../../experiments/mackey-glass.toml");
/// The shipped Mackey-Glass experiment: subtractive clustering, ten epochs.
pub const MG_CLUSTER: &str = include_str!("../../experiments/mackey-glass-cluster.toml");

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Fits per second of the experiment `text` (paths relative to the crate's `experiments/`) on
/// one thread: each fit is the whole identification (initial model, every epoch), the data
/// already read; `runs` timed fits after a warm-up.
pub fn measure_fit(workload: &str, text: &str, runs: usize) -> Result<crate::bench::Measurement> {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    let exp = crate::experiment::Experiment::parse_in(text, workload, Some(&base))?;
    let gens = exp.generations.unwrap_or(9);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| Error::Other(e.to_string()))?;
    pool.install(|| {
        exp.system.time(0, gens)?;
        let mut secs = Vec::new();
        let mut best = f64::NAN;
        for _ in 0..runs.max(1) {
            let (s, b) = exp.system.time(0, gens)?;
            secs.push(s);
            best = b;
        }
        let rates: Vec<f64> = secs.iter().map(|s| 1.0 / s).collect();
        Ok(crate::bench::Measurement {
            workload: workload.to_string(),
            per_sec: median(rates.clone()),
            unit: "fits",
            runs: rates,
            threads: 1,
            note: format!(
                "{} epochs, median {:.4} s per fit, check RMSE {best:.6}",
                gens + 1,
                median(secs)
            ),
        })
    })
}

/// Points per second of subtractive clustering on `n` seeded uniform points in `[0, 1]^dims`
/// (radius 0.5, squash 1.5), on the worker threads.
pub fn measure_subclust(n: usize, dims: usize, runs: usize) -> Result<crate::bench::Measurement> {
    use rand::RngExt;
    let mut rng = crate::rng::master(7);
    let pts: Vec<f64> = (0..n * dims).map(|_| rng.random::<f64>()).collect();
    let mut secs = Vec::new();
    let mut centres = 0;
    for _ in 0..runs.max(1) {
        let t0 = std::time::Instant::now();
        centres = crate::tsk::subclust(&pts, dims, 0.5, 1.5)?.centres.len();
        secs.push(t0.elapsed().as_secs_f64());
    }
    let rates: Vec<f64> = secs.iter().map(|s| n as f64 / s).collect();
    Ok(crate::bench::Measurement {
        workload: format!("tsk-subclust-{n}"),
        per_sec: median(rates.clone()),
        unit: "points",
        runs: rates,
        threads: rayon::current_num_threads(),
        note: format!(
            "{n} points x {dims} dims, {centres} centres, median {:.3} s",
            median(secs)
        ),
    })
}

/// `n` seeded samples of `dims` inputs lying near a two-dimensional manifold (as the joint
/// angles of a gait lie near its phase and amplitude), with one smooth output: the data of the
/// identification-time workloads.
pub fn manifold_data(n: usize, dims: usize, seed: u64) -> Result<Dataset> {
    use rand::RngExt;
    let mut rng = crate::rng::master(seed);
    let mut x = Vec::with_capacity(n * dims);
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        let phase: f64 = rng.random();
        let amp: f64 = rng.random();
        let mut acc = 0.0;
        for i in 0..dims {
            let noise: f64 = rng.random_range(-0.01..0.01);
            let v =
                (std::f64::consts::TAU * phase + 0.7 * i as f64).sin() * (0.5 + 0.5 * amp) + noise;
            acc += v * v;
            x.push(v);
        }
        y.push(acc / dims as f64 + phase * amp);
    }
    let inputs = (1..=dims).map(|i| format!("x{i}")).collect();
    Dataset::new(inputs, vec!["y".into()], x, y)
}

/// Samples per second of a whole identification (subtractive clustering with radius 0.5 and
/// squash 1.5, then ten epochs of hybrid learning) on [`manifold_data`] of `n` samples and
/// `dims` inputs, on the worker threads.
pub fn measure_identify(n: usize, dims: usize, runs: usize) -> Result<crate::bench::Measurement> {
    let data = manifold_data(n, dims, 11)?;
    let params = HybridParams::default();
    let mut secs = Vec::new();
    let mut note = String::new();
    for _ in 0..runs.max(1) {
        let t0 = std::time::Instant::now();
        let model = TskModel::from_clusters(&data, 0.5, 1.5, MfShape::Gauss)?;
        let t_cluster = t0.elapsed().as_secs_f64();
        let mut h = Hybrid::start(model, &data, &params)?;
        for _ in 1..10 {
            h.epoch(&data, &params)?;
        }
        let total = t0.elapsed().as_secs_f64();
        secs.push(total);
        let fit = crate::tsk::measure(&h.model, &data)?;
        note = format!(
            "{n} samples x {dims} inputs: {} rules, clustering {t_cluster:.3} s, 10 epochs {:.3} s, train VAF {:.2}",
            h.model.n_rules(),
            total - t_cluster,
            fit.vaf[0].unwrap_or(f64::NAN)
        );
    }
    let rates: Vec<f64> = secs.iter().map(|s| n as f64 / s).collect();
    Ok(crate::bench::Measurement {
        workload: format!("tsk-identify-{n}-{dims}"),
        per_sec: median(rates.clone()),
        unit: "samples",
        runs: rates,
        threads: rayon::current_num_threads(),
        note: format!("{note}; median {:.3} s", median(secs)),
    })
}
