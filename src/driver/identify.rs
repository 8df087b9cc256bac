//! TSK identification from data files: what `animat identify` does.
//!
//! The identification is the `tsk-identify` system run in a run folder like any other (log,
//! checkpoints, `best.json`, resumable with `animat resume`); afterwards the best epoch's model
//! is measured and saved as `.fis` and JSON beside them.

use std::path::{Path, PathBuf};

use super::experiment::Experiment;
use super::registry::Configured;
use super::run::{RunOptions, Summary, start};
use crate::config::Src;
use crate::limits::Budget;
use crate::system::tsk::{DataSpec, Init, TskConfig, TskIdentify, TskSpec};
use crate::system::{ProblemType, System};
use crate::tsk::TskModel;
use crate::{Error, Result};

/// What `animat identify` is asked.
#[derive(Clone, Debug)]
pub struct IdentifyOptions {
    /// The training CSV.
    pub train: PathBuf,
    /// The check CSV: it chooses the best epoch.
    pub check: Option<PathBuf>,
    /// The test CSV: measured on the chosen model only.
    pub test: Option<PathBuf>,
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
    /// The work and memory one epoch may take (`--budget-work`, `--budget-memory`; the
    /// library's default, [`Budget::default`], unless given): an identification estimated over
    /// it is refused before anything runs.
    pub budget: Budget,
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
    /// Its measures on the test data (never used to choose the epoch).
    pub test: Option<crate::tsk::Fit>,
    /// The run.
    pub summary: Summary,
    /// The files written: `model.fis`, `model.json`, then the run's pictures and `fit.csv`.
    pub files: Vec<PathBuf>,
}

/// Identifies a TSK model as `animat identify` does: builds the experiment in memory, runs it
/// through [`start`] in `opts.out` (log, checkpoints, `best.json`, resumable with
/// `animat resume`), then measures the best epoch's model and saves it as `.fis` and JSON.
pub fn identify(opts: &IdentifyOptions) -> Result<Identified> {
    crate::limits::option("epochs", opts.epochs, 1, crate::limits::EPOCHS)?;
    if let Some((option, column)) = crate::tsk::data::repeated_column(&opts.inputs, &opts.outputs) {
        return Err(Error::Param {
            field: format!("--{option}"),
            value: column,
            expected: "each column once, and no output also an input".into(),
        });
    }
    crate::limits::option("lag", opts.lag as u64, 0, crate::limits::LAG)?;
    if opts.tsk.init == Init::Grid {
        crate::limits::option("grid", opts.tsk.mfs as u64, 2, crate::limits::MFS)?;
    }
    if let Some(g) = opts.goal
        && !(g.is_finite() && g >= 0.0)
    {
        return Err(Error::param("--goal", g, "an error >= 0"));
    }
    for (option, v) in [
        ("--budget-work", opts.budget.work),
        ("--budget-memory", opts.budget.memory),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::param(option, v, "a positive number"));
        }
    }
    let cwd = std::env::current_dir().map_err(|e| Error::io(".", e))?;
    let text = |p: &Path| p.display().to_string();
    let mut config = TskConfig {
        problem: ProblemType::new(TskIdentify::KIND),
        data: DataSpec {
            train: text(&opts.train),
            check: opts.check.as_deref().map(text),
            test: opts.test.as_deref().map(text),
            inputs: opts.inputs.clone(),
            outputs: opts.outputs.clone(),
            lag: opts.lag,
        },
        tsk: opts.tsk.clone(),
    };
    let src = Src::new("", "animat identify");
    TskIdentify::check(&config, &src)?;
    TskIdentify::resolve(&mut config, &cwd, &src)?;
    opts.budget
        .admit_options(&TskIdentify::cost(&config)?, "animat identify", "--budget-")?;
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
        budget: opts.budget,
        system: Box::new(Configured::<TskIdentify> {
            config: config.clone(),
        }),
    };
    let summary = start(
        &exp,
        &opts.out,
        &RunOptions {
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
    let sets = config.data.load()?;
    let fits = sets.fits(&model)?;
    let fit = |set: &str| {
        fits.iter()
            .find(|(name, _)| *name == set)
            .map(|(_, f)| f.clone())
    };
    let (check_fit, test_fit) = (fit("check"), fit("test"));
    let train_fit = crate::tsk::measure(&model, &sets.train)?;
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
        test: test_fit,
        files: [fis, json_path]
            .into_iter()
            .chain(summary.pictures.iter().cloned())
            .collect(),
        summary,
    })
}
