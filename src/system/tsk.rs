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
//! test = "../tests/data/tsk/mg_test.csv"     # optional: measured at the end, never for a choice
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
//! is the error goal. The test data play no part in the run: the pictures of the run folder
//! measure the best epoch's model on them at the end, beside the training and check data
//! (`fit.csv`), and draw the membership functions before and after learning (`mfs.png`), the
//! model against the check data (`model-check.png`) and the errors per epoch (`rmse.png`).

use std::path::{Path, PathBuf};

use animat_genomes::{Objective, Stats};
use serde::{Deserialize, Serialize};

use super::{BenchCase, Cost, Pass, PerRun, ProblemType, RunFolder, System, Work};
use crate::config::Src;
use crate::evolve::{Evolver, Report};
use crate::rng::MasterRng;
use crate::tsk::{Dataset, Fit, Hybrid, HybridParams, MfShape, TskModel, rmse_all};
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
    /// The check CSV (same columns), if any: the score, so it chooses the best epoch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check: Option<String>,
    /// The test CSV (same columns), if any: measured on the chosen model only, never used for a
    /// choice.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub test: Option<String>,
    /// The input columns (names, or 1-based numbers).
    pub inputs: Vec<String>,
    /// The output columns.
    pub outputs: Vec<String>,
    /// Outputs of row `t + lag` against inputs of row `t` (1 = one step ahead).
    #[serde(default)]
    pub lag: usize,
}

impl DataSpec {
    /// Loads the training, check and test data; a check or test file whose columns differ from
    /// the training file's is refused naming it.
    pub(crate) fn load(&self) -> Result<Sets> {
        let load = |p: &str| Dataset::load(Path::new(p), &self.inputs, &self.outputs, self.lag);
        let train = load(&self.train)?;
        let other = |p: &Option<String>| -> Result<Option<Dataset>> {
            let Some(p) = p else { return Ok(None) };
            let d = load(p)?;
            if d.inputs != train.inputs || d.outputs != train.outputs {
                return Err(Error::Other(format!(
                    "{p}: the columns {:?} -> {:?} differ from the training data's {:?} -> {:?}",
                    d.inputs, d.outputs, train.inputs, train.outputs
                )));
            }
            Ok(Some(d))
        };
        let (check, test) = (other(&self.check)?, other(&self.test)?);
        Ok(Sets { train, check, test })
    }
}

/// The data of an identification.
#[derive(Clone, Debug)]
pub struct Sets {
    /// Training data: the least squares and the gradient.
    pub train: Dataset,
    /// Check data: the score, which chooses the best epoch.
    pub check: Option<Dataset>,
    /// Test data: measured on the chosen model only.
    pub test: Option<Dataset>,
}

impl Sets {
    /// `model`'s measures on each set there is: `("train" | "check" | "test", fit)`.
    pub fn fits(&self, model: &TskModel) -> Result<Vec<(&'static str, Fit)>> {
        [
            ("train", Some(&self.train)),
            ("check", self.check.as_ref()),
            ("test", self.test.as_ref()),
        ]
        .into_iter()
        .filter_map(|(name, d)| Some((name, d?)))
        .map(|(name, d)| Ok((name, crate::tsk::measure(model, d)?)))
        .collect()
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
    /// Clustering squash factor (`r_b = squash radius`; the paper's 1.5, MATLAB's 1.25).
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
    pub(crate) fn params(&self) -> HybridParams {
        HybridParams {
            ridge: self.ridge,
            step_size: self.step_size,
            ..HybridParams::default()
        }
    }

    /// The membership function shape.
    pub(crate) fn shape(&self) -> MfShape {
        self.mf.unwrap_or(match self.init {
            Init::Cluster => MfShape::Gauss,
            Init::Grid => MfShape::Bell,
        })
    }

    /// The initial model for `train`.
    pub(crate) fn model(&self, train: &Dataset) -> Result<TskModel> {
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
        src.count("tsk", "mfs", self.mfs as u64, 2, crate::limits::MFS)
    }
}

/// Checks a `[data]` table: columns given, each once, and the lag.
pub(crate) fn check_data(d: &DataSpec, src: &Src<'_>) -> Result<()> {
    if d.inputs.is_empty() {
        return Err(src.field("data", "inputs", "[]", "at least one column"));
    }
    if d.outputs.is_empty() {
        return Err(src.field("data", "outputs", "[]", "at least one column"));
    }
    if let Some((key, column)) = crate::tsk::data::repeated_column(&d.inputs, &d.outputs) {
        return Err(src.field(
            "data",
            key,
            format!("\"{column}\""),
            "each column once, and no output also an input",
        ));
    }
    src.count("data", "lag", d.lag as u64, 0, crate::limits::LAG)
}

/// Makes a `[data]` table's paths absolute (relative to `base`) and loads its files, refusing
/// one that does not exist or does not read.
pub(crate) fn resolve_data(d: &mut DataSpec, base: &Path, src: &Src<'_>) -> Result<()> {
    d.train = src.resolve(base, &d.train, "data", "train")?;
    if let Some(p) = &d.check {
        d.check = Some(src.resolve(base, p, "data", "check")?);
    }
    if let Some(p) = &d.test {
        d.test = Some(src.resolve(base, p, "data", "test")?);
    }
    d.load().map_err(|e| src.msg(format!("[data]: {e}")))?;
    Ok(())
}

/// The files of a `[data]` table.
pub(crate) fn data_files(d: &DataSpec) -> Vec<PathBuf> {
    let mut v = vec![PathBuf::from(&d.train)];
    v.extend(d.check.iter().map(PathBuf::from));
    v.extend(d.test.iter().map(PathBuf::from));
    v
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
    /// Test data: not read by the epochs or their reports, only by the pictures at the end.
    pub test: Option<Dataset>,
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
        check_data(&c.data, src)?;
        c.tsk.check(src)
    }

    fn resolve(c: &mut TskConfig, base: &Path, src: &Src<'_>) -> Result<()> {
        resolve_data(&mut c.data, base, src)
    }

    fn files(c: &TskConfig) -> Vec<PathBuf> {
        data_files(&c.data)
    }

    fn pictures(c: &TskConfig, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        let (_, state) = run.state()?;
        let Some(best) = &state.best else {
            return Ok(Vec::new());
        };
        let ev = run.evolver;
        let sets = Sets {
            train: ev.train.clone(),
            check: ev.check.clone(),
            test: ev.test.clone(),
        };
        let before = c.tsk.model(&sets.train)?;
        pictures(
            run.dir,
            &before,
            &best.individual,
            best.generation + 1,
            &sets,
        )
    }

    fn bench() -> Vec<BenchCase> {
        vec![
            BenchCase {
                name: "tsk-mg-grid",
                parallel: false,
                long: false,
                work: Work::Experiment {
                    text: MG_GRID.into(),
                    generations: None,
                    files: MG_FILES,
                    per_run: PerRun::Fits,
                },
            },
            BenchCase {
                name: "tsk-mg-grid-30",
                parallel: false,
                long: true,
                work: Work::Experiment {
                    text: MG_GRID.replace("generations = 9", "generations = 29"),
                    generations: None,
                    files: MG_FILES,
                    per_run: PerRun::Fits,
                },
            },
            BenchCase {
                name: "tsk-mg-grid-step05",
                parallel: false,
                long: true,
                work: Work::Experiment {
                    text: MG_GRID.replace("step_size = 0.01", "step_size = 0.05"),
                    generations: None,
                    files: MG_FILES,
                    per_run: PerRun::Fits,
                },
            },
            BenchCase {
                name: "tsk-mg-cluster",
                parallel: false,
                long: false,
                work: Work::Experiment {
                    text: MG_CLUSTER.into(),
                    generations: None,
                    files: MG_FILES,
                    per_run: PerRun::Fits,
                },
            },
            BenchCase {
                name: "tsk-subclust-100k",
                parallel: true,
                long: true,
                work: Work::Kernel {
                    unit: "points",
                    prepare: || subclust_pass(100_000, 5),
                },
            },
            BenchCase {
                name: "tsk-identify-1k-4",
                parallel: true,
                long: false,
                work: Work::Kernel {
                    unit: "samples",
                    prepare: || identify_pass(1_000, 4),
                },
            },
            BenchCase {
                name: "tsk-identify-10k-4",
                parallel: true,
                long: true,
                work: Work::Kernel {
                    unit: "samples",
                    prepare: || identify_pass(10_000, 4),
                },
            },
            BenchCase {
                name: "tsk-identify-100k-4",
                parallel: true,
                long: true,
                work: Work::Kernel {
                    unit: "samples",
                    prepare: || identify_pass(100_000, 4),
                },
            },
            BenchCase {
                name: "tsk-identify-1k-12",
                parallel: true,
                long: false,
                work: Work::Kernel {
                    unit: "samples",
                    prepare: || identify_pass(1_000, 12),
                },
            },
            BenchCase {
                name: "tsk-identify-10k-12",
                parallel: true,
                long: true,
                work: Work::Kernel {
                    unit: "samples",
                    prepare: || identify_pass(10_000, 12),
                },
            },
            BenchCase {
                name: "tsk-identify-100k-12",
                parallel: true,
                long: true,
                work: Work::Kernel {
                    unit: "samples",
                    prepare: || identify_pass(100_000, 12),
                },
            },
        ]
    }

    fn cost(c: &TskConfig) -> Result<Cost> {
        // One epoch: the least-squares fit of the consequents dominates, a QR decomposition of
        // the (samples + unknowns) x unknowns matrix (the ridge's rows below the samples'):
        // (samples + unknowns) x unknowns^2 steps, two such matrices of memory.
        let text = crate::config::read(Path::new(&c.data.train))?;
        let rows = text.lines().filter(|l| !l.trim().is_empty()).count();
        let samples = rows.saturating_sub(1 + c.data.lag).max(1) as f64;
        let inputs = c.data.inputs.len() as f64;
        let (rules_field, rules) = match c.tsk.init {
            Init::Grid => ("rules (tsk.mfs ^ inputs)", (c.tsk.mfs as f64).powf(inputs)),
            // Clustering finds at most one centre per sample, and about one per cube of the
            // radius's side in the unit hypercube.
            Init::Cluster => (
                "rules (at most (1 / tsk.radius) ^ inputs)",
                (1.0 / c.tsk.radius).ceil().powf(inputs).min(samples),
            ),
        };
        let unknowns = rules * (inputs + 1.0) * c.data.outputs.len() as f64;
        let rows = samples + unknowns;
        let mut cost = Cost::of(
            &[
                ("rows (samples of data.train + unknowns)", rows),
                ("unknowns", unknowns),
                ("unknowns again", unknowns),
            ],
            2.0 * 8.0 * rows * unknowns,
        );
        cost.made_of = format!(
            "{}; unknowns = {rules_field} {rules} x (inputs + 1) {} x outputs {}",
            cost.made_of,
            inputs + 1.0,
            c.data.outputs.len()
        );
        Ok(cost)
    }

    fn evolver(c: &TskConfig) -> Result<TskEvolver> {
        let Sets { train, check, test } = c.data.load()?;
        Ok(TskEvolver {
            train,
            check,
            test,
            spec: c.tsk.clone(),
        })
    }
}

/// The pictures and results of an identification in `dir`: `mfs.png` (each input's membership
/// functions before learning, `before`, and after, the model of the chosen `epoch`),
/// `model-check.png` (each output of the data and of the model over the check samples, or the
/// training samples without check data), `rmse.png` (training and check RMSE per epoch, from the
/// log, the chosen epoch marked) and `fit.csv` (VAF, RMSE and NDEI per output on the training,
/// check and test data).
pub(crate) fn pictures(
    dir: &Path,
    before: &TskModel,
    after: &TskModel,
    epoch: u64,
    sets: &Sets,
) -> Result<Vec<PathBuf>> {
    use crate::plot::{Panel, Series, column, lines, panels, read_log};
    use plotters::style::RGBColor;
    const BEFORE: RGBColor = RGBColor(170, 170, 170);
    const AFTER: RGBColor = RGBColor(0, 90, 200);
    const DATA: RGBColor = RGBColor(0, 0, 0);
    const MODEL: RGBColor = RGBColor(210, 60, 30);
    let mut out = Vec::new();
    let after_label = format!("after (epoch {epoch})");
    let mf_panels: Vec<Panel<'_>> = (0..before.inputs.len())
        .map(|i| {
            let (lo, hi) = before.input_ranges[i];
            let curve = |p: &crate::tsk::Premise| -> Vec<(f64, f64)> {
                (0..=200)
                    .map(|k| lo + (hi - lo) * k as f64 / 200.0)
                    .map(|x| (x, p.mu(x)))
                    .collect()
            };
            let mut series = Vec::new();
            for (k, (b, a)) in before.mfs[i].iter().zip(&after.mfs[i]).enumerate() {
                let first = k == 0;
                series.push(Series {
                    label: if first { &after_label } else { "" },
                    points: curve(a),
                    color: AFTER,
                });
                series.push(Series {
                    label: if first { "before learning" } else { "" },
                    points: curve(b),
                    color: BEFORE,
                });
            }
            Panel {
                title: before.inputs[i].clone(),
                x_label: "input",
                y_label: "membership",
                series,
            }
        })
        .collect();
    let p = dir.join("mfs.png");
    panels(
        &p,
        "membership functions of each input, before and after learning",
        2,
        &mf_panels,
    )?;
    out.push(p);

    let (shown, which) = match &sets.check {
        Some(c) => (c, "check"),
        None => (&sets.train, "training (no check data)"),
    };
    let fit = crate::tsk::measure(after, shown)?;
    let yhat = after.predict(&shown.x);
    let m = after.outputs.len();
    let out_panels: Vec<Panel<'_>> = (0..m)
        .map(|o| {
            let indexed = |v: &[f64]| -> Vec<(f64, f64)> {
                v.iter()
                    .skip(o)
                    .step_by(m)
                    .enumerate()
                    .map(|(k, y)| ((k + 1) as f64, *y))
                    .collect()
            };
            Panel {
                title: format!(
                    "{}: VAF {}, RMSE {:.6}",
                    after.outputs[o],
                    fit.vaf[o].map_or("-".into(), |v| format!("{v:.2}")),
                    fit.rmse[o]
                ),
                x_label: "sample",
                y_label: "output",
                series: vec![
                    Series {
                        label: "data",
                        points: indexed(&shown.y),
                        color: DATA,
                    },
                    Series {
                        label: "model",
                        points: indexed(&yhat),
                        color: MODEL,
                    },
                ],
            }
        })
        .collect();
    let p = dir.join("model-check.png");
    panels(
        &p,
        &format!("the model of epoch {epoch} against the {which} data"),
        1,
        &out_panels,
    )?;
    out.push(p);

    let log = read_log(dir)?;
    let per_epoch = |field: &str| -> Vec<(f64, f64)> {
        column(&log, field)
            .into_iter()
            .map(|(g, e)| (g + 1.0, e))
            .collect()
    };
    let (train, check) = (per_epoch("train_rmse"), per_epoch("check_rmse"));
    let errors = || train.iter().chain(&check).map(|p| p.1);
    let (lo, hi) = (
        errors().fold(f64::INFINITY, f64::min),
        errors().fold(f64::NEG_INFINITY, f64::max),
    );
    let mut series = vec![Series {
        label: "training",
        points: train.clone(),
        color: AFTER,
    }];
    if !check.is_empty() {
        series.push(Series {
            label: "check",
            points: check.clone(),
            color: MODEL,
        });
    }
    let chosen = format!("epoch {epoch}, chosen");
    if lo.is_finite() && hi.is_finite() {
        series.push(Series {
            label: &chosen,
            points: vec![(epoch as f64, lo), (epoch as f64, hi)],
            color: BEFORE,
        });
    }
    let p = dir.join("rmse.png");
    lines(&p, "error per epoch", "epoch", "RMSE", &series)?;
    out.push(p);

    let mut csv = String::from("set,output,epoch,vaf,rmse,ndei\n");
    for (name, fit) in sets.fits(after)? {
        for (o, output) in after.outputs.iter().enumerate() {
            let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:?}"));
            csv.push_str(&format!(
                "{name},{output},{epoch},{},{:?},{}\n",
                opt(fit.vaf[o]),
                fit.rmse[o],
                opt(fit.ndei[o])
            ));
        }
    }
    let p = dir.join("fit.csv");
    crate::checkpoint::write_atomic(&p, csv.as_bytes())?;
    out.push(p);
    Ok(out)
}

/// The shipped Mackey-Glass experiment: 16-rule grid, ten epochs.
pub(crate) const MG_GRID: &str = include_str!("../../experiments/mackey-glass.toml");
/// The shipped Mackey-Glass experiment: subtractive clustering, ten epochs.
pub(crate) const MG_CLUSTER: &str = include_str!("../../experiments/mackey-glass-cluster.toml");

/// The data files the shipped Mackey-Glass experiments name, as their text names them.
const MG_FILES: &[(&str, &[u8])] = &[
    (
        "../tests/data/tsk/mg_train.csv",
        include_bytes!("../../tests/data/tsk/mg_train.csv"),
    ),
    (
        "../tests/data/tsk/mg_check.csv",
        include_bytes!("../../tests/data/tsk/mg_check.csv"),
    ),
    (
        "../tests/data/tsk/mg_test.csv",
        include_bytes!("../../tests/data/tsk/mg_test.csv"),
    ),
];

/// Subtractive clustering of `n` seeded uniform points in `[0, 1]^dims` (radius 0.5, squash
/// 1.5), on the worker threads: points per pass.
fn subclust_pass(n: usize, dims: usize) -> Result<Pass> {
    use rand::RngExt;
    let mut rng = crate::rng::master(7);
    let pts: Vec<f64> = (0..n * dims).map(|_| rng.random::<f64>()).collect();
    Ok(Box::new(move |_| {
        let centres = crate::tsk::subclust(&pts, dims, 0.5, 1.5)?.centres.len();
        Ok((
            n as f64,
            format!("{n} points x {dims} dims, {centres} centres"),
        ))
    }))
}

/// `n` seeded samples of `dims` inputs lying near a two-dimensional manifold (as the joint
/// angles of a gait lie near its phase and amplitude), with one smooth output: the data of the
/// identification-time workloads.
pub(crate) fn manifold_data(n: usize, dims: usize, seed: u64) -> Result<Dataset> {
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

/// A whole identification (subtractive clustering with radius 0.5 and squash 1.5, then ten
/// epochs of hybrid learning) on [`manifold_data`] of `n` samples and `dims` inputs, on the
/// worker threads: samples per pass.
fn identify_pass(n: usize, dims: usize) -> Result<Pass> {
    let data = manifold_data(n, dims, 11)?;
    let params = HybridParams::default();
    Ok(Box::new(move |_| {
        let model = TskModel::from_clusters(&data, 0.5, 1.5, MfShape::Gauss)?;
        let mut h = Hybrid::start(model, &data, &params)?;
        for _ in 1..10 {
            h.epoch(&data, &params)?;
        }
        let fit = crate::tsk::measure(&h.model, &data)?;
        Ok((
            n as f64,
            format!(
                "{n} samples x {dims} inputs: {} rules, 10 epochs, train VAF {:.2}",
                h.model.n_rules(),
                fit.vaf[0].unwrap_or(f64::NAN)
            ),
        ))
    }))
}
