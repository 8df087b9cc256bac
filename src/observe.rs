//! Observers: statistics logs, progress bars, anything that watches a run.

use std::fs::{self, File, OpenOptions};
use std::io::{BufRead, BufReader, IsTerminal, Write};
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};

use crate::evolve::Evolver;
use crate::executor::{Record, State};
use crate::{Error, Result};

/// Watches a run: called once at the start, after each generation, and at the end.
pub trait Observer<E: Evolver>: Send {
    /// Called once before the first generation of this session of the run.
    fn start(&mut self, _state: &State<E>) -> Result<()> {
        Ok(())
    }
    /// Called with the state after each generation (and for a fresh run, after generation 0).
    /// `seconds` is the wall time since this session of the run started.
    fn observe(&mut self, state: &State<E>, seconds: f64) -> Result<()>;
    /// Called once when the run returns.
    fn finish(&mut self, _state: &State<E>) -> Result<()> {
        Ok(())
    }
}

/// When a wrapped observer is called (argmin's `ObserverMode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// After every generation.
    Always,
    /// After every n-th generation.
    Every(u64),
    /// When the best score so far improved.
    NewBest,
}

/// An observer called only as its [`Mode`] says.
pub struct When<O> {
    mode: Mode,
    inner: O,
    last_best: Option<f64>,
}

impl<O> When<O> {
    /// Wraps `inner` to be called by `mode`.
    pub fn new(mode: Mode, inner: O) -> Self {
        Self {
            mode,
            inner,
            last_best: None,
        }
    }
}

impl<E: Evolver, O: Observer<E>> Observer<E> for When<O> {
    fn start(&mut self, state: &State<E>) -> Result<()> {
        self.inner.start(state)
    }
    fn observe(&mut self, state: &State<E>, seconds: f64) -> Result<()> {
        let call = match self.mode {
            Mode::Always => true,
            Mode::Every(n) => n > 0 && state.generation.is_multiple_of(n),
            Mode::NewBest => {
                let b = state.best_score();
                let new = self.last_best.is_none_or(|l| l.to_bits() != b.to_bits());
                self.last_best = Some(b);
                new
            }
        };
        if call {
            self.inner.observe(state, seconds)
        } else {
            Ok(())
        }
    }
    fn finish(&mut self, state: &State<E>) -> Result<()> {
        self.inner.finish(state)
    }
}

/// The JSON object of one log line.
pub fn record_json(r: &Record, seconds: f64) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    m.insert("generation".into(), r.generation.into());
    m.insert("best".into(), r.best.into());
    m.insert("mean".into(), r.mean.into());
    m.insert("worst".into(), r.worst.into());
    m.insert("std".into(), r.std.into());
    m.insert("best_so_far".into(), r.best_so_far.into());
    m.insert("evaluations".into(), r.evaluations.into());
    m.insert("seconds".into(), seconds.into());
    for (k, v) in &r.extra {
        m.insert(k.clone(), (*v).into());
    }
    serde_json::Value::Object(m)
}

/// Appends one JSON line per generation to a file: `generation, best, mean, worst, std,
/// best_so_far, evaluations, seconds` and any extra numbers of the evolver.
///
/// On a resumed run it first drops the lines after the resumed generation (written after the
/// checkpoint a crash left behind), so the log holds every generation exactly once; `seconds`
/// then continues from the last kept line.
pub struct JsonlLog {
    path: PathBuf,
    file: Option<File>,
    offset: f64,
}

impl JsonlLog {
    /// A log at `path`.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Self {
            path: path.into(),
            file: None,
            offset: 0.0,
        }
    }
}

/// Keeps the lines of `path` whose generation is at most `generation`; returns the `seconds` of
/// the last kept line.
fn trim_log(path: &Path, generation: u64) -> Result<f64> {
    let f = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0.0),
        Err(e) => return Err(Error::io(path, e)),
    };
    let mut kept = String::new();
    let mut seconds = 0.0;
    for line in BufReader::new(f).lines() {
        let line = line.map_err(|e| Error::io(path, e))?;
        // A line cut short by a crash does not parse and is dropped.
        let Ok(v) = serde_json::from_str::<serde_json::Value>(&line) else {
            continue;
        };
        let Some(g) = v.get("generation").and_then(|g| g.as_u64()) else {
            continue;
        };
        if g <= generation {
            kept.push_str(&line);
            kept.push('\n');
            seconds = v.get("seconds").and_then(|s| s.as_f64()).unwrap_or(seconds);
        }
    }
    let tmp = path.with_extension("jsonl.tmp");
    fs::write(&tmp, kept).map_err(|e| Error::io(&tmp, e))?;
    fs::rename(&tmp, path).map_err(|e| Error::io(path, e))?;
    Ok(seconds)
}

impl<E: Evolver> Observer<E> for JsonlLog {
    fn start(&mut self, state: &State<E>) -> Result<()> {
        let fresh = state.generation == 0;
        if fresh {
            File::create(&self.path).map_err(|e| Error::io(&self.path, e))?;
        } else {
            self.offset = trim_log(&self.path, state.generation)?;
        }
        let f = OpenOptions::new()
            .append(true)
            .create(true)
            .open(&self.path)
            .map_err(|e| Error::io(&self.path, e))?;
        self.file = Some(f);
        Ok(())
    }

    fn observe(&mut self, state: &State<E>, seconds: f64) -> Result<()> {
        let (Some(f), Some(r)) = (self.file.as_mut(), state.history.last()) else {
            return Ok(());
        };
        let mut line = record_json(r, self.offset + seconds).to_string();
        line.push('\n');
        f.write_all(line.as_bytes())
            .map_err(|e| Error::io(&self.path, e))
    }

    fn finish(&mut self, _state: &State<E>) -> Result<()> {
        if let Some(f) = self.file.take() {
            f.sync_all().map_err(|e| Error::io(&self.path, e))?;
        }
        Ok(())
    }
}

/// A progress bar on the terminal (nothing when stdout is not a terminal).
pub struct Progress {
    bar: Option<ProgressBar>,
    total: Option<u64>,
}

impl Progress {
    /// A bar up to `total` generations (a spinner when unknown); hidden unless stdout is a
    /// terminal.
    pub fn new(total: Option<u64>) -> Self {
        Self { bar: None, total }
    }
}

impl<E: Evolver> Observer<E> for Progress {
    fn start(&mut self, state: &State<E>) -> Result<()> {
        if !std::io::stdout().is_terminal() {
            return Ok(());
        }
        let bar = match self.total {
            Some(t) => ProgressBar::new(t),
            None => ProgressBar::new_spinner(),
        };
        if let Ok(style) = ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} gen, {per_sec}, eta {eta} {msg}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_position(state.generation);
        self.bar = Some(bar);
        Ok(())
    }

    fn observe(&mut self, state: &State<E>, _seconds: f64) -> Result<()> {
        if let Some(b) = &self.bar {
            b.set_position(state.generation);
            if state.generation.is_multiple_of(16) {
                b.set_message(format!("best {:.6}", state.best_score()));
            }
        }
        Ok(())
    }

    fn finish(&mut self, state: &State<E>) -> Result<()> {
        if let Some(b) = self.bar.take() {
            b.set_message(format!("best {:.6}", state.best_score()));
            b.finish();
        }
        Ok(())
    }
}
