//! Observers: statistics logs, progress bars, anything that watches a run.

use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::{BufRead, BufReader, BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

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
    /// Called before every checkpoint is written: whatever the checkpoint covers must be on
    /// disk when it returns (a log flushes and syncs here).
    fn flush(&mut self) -> Result<()> {
        Ok(())
    }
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
    fn flush(&mut self) -> Result<()> {
        self.inner.flush()
    }
    fn finish(&mut self, state: &State<E>) -> Result<()> {
        self.inner.finish(state)
    }
}

/// The JSON text of one log line (no newline).
pub fn record_json(r: &Record, seconds: f64) -> String {
    use std::fmt::Write as _;
    // Written by hand: this runs every generation, and building a serde_json map costs more
    // than a cheap generation. Non-finite numbers are JSON null; names are plain identifiers.
    fn num(out: &mut String, x: f64) {
        if x.is_finite() {
            let _ = write!(out, "{x:?}");
        } else {
            out.push_str("null");
        }
    }
    let mut s = String::with_capacity(160);
    let _ = write!(s, "{{\"generation\":{}", r.generation);
    for (k, v) in [
        ("best", r.best),
        ("mean", r.mean),
        ("worst", r.worst),
        ("std", r.std),
        ("best_so_far", r.best_so_far),
    ] {
        let _ = write!(s, ",\"{k}\":");
        num(&mut s, v);
    }
    let _ = write!(s, ",\"evaluations\":{},\"seconds\":", r.evaluations);
    num(&mut s, seconds);
    for (k, v) in &r.extra {
        s.push(',');
        s.push_str(&serde_json::Value::String(k.clone()).to_string());
        s.push(':');
        num(&mut s, *v);
    }
    s.push('}');
    s
}

/// Appends one JSON line per generation to a file: `generation, best, mean, worst, std,
/// best_so_far, evaluations, seconds` and any extra numbers of the evolver.
///
/// Lines are buffered and written at least every second, and flushed and synced before every
/// checkpoint, so the log always covers what the newest checkpoint covers. On a resumed run the
/// log is rebuilt for the resumed state: lines after the resumed generation (written after the
/// checkpoint a crash left behind) are dropped, and a generation of the state's history that has
/// no line (lost with the page cache in a power cut) gets one from the history, with `seconds`
/// null. So the log holds every generation exactly once; `seconds` continues from the last line.
pub struct JsonlLog {
    path: PathBuf,
    file: Option<BufWriter<File>>,
    offset: f64,
    last_write: Instant,
}

impl JsonlLog {
    /// A log at `path`.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Self {
            path: path.into(),
            file: None,
            offset: 0.0,
            last_write: Instant::now(),
        }
    }
}

/// Rewrites the log at `path` for a run resumed at the end of `history`; returns the `seconds`
/// of the last line kept.
fn rebuild_log(path: &Path, history: &[Record]) -> Result<f64> {
    let mut lines: BTreeMap<u64, (String, Option<f64>)> = BTreeMap::new();
    match File::open(path) {
        Ok(f) => {
            for line in BufReader::new(f).lines() {
                let line = line.map_err(|e| Error::io(path, e))?;
                // A line cut short by a crash does not parse and is dropped.
                let Ok(v) = serde_json::from_str::<serde_json::Value>(&line) else {
                    continue;
                };
                if let Some(g) = v.get("generation").and_then(|g| g.as_u64()) {
                    let secs = v.get("seconds").and_then(|s| s.as_f64());
                    lines.entry(g).or_insert((line, secs));
                }
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(Error::io(path, e)),
    }
    let mut kept = String::new();
    let mut seconds = 0.0;
    for r in history {
        match lines.get(&r.generation) {
            Some((line, secs)) => {
                kept.push_str(line);
                seconds = secs.unwrap_or(seconds);
            }
            None => kept.push_str(&record_json(r, f64::NAN)),
        }
        kept.push('\n');
    }
    let tmp = path.with_extension("jsonl.tmp");
    fs::write(&tmp, kept).map_err(|e| Error::io(&tmp, e))?;
    fs::rename(&tmp, path).map_err(|e| Error::io(path, e))?;
    Ok(seconds)
}

impl<E: Evolver> Observer<E> for JsonlLog {
    fn start(&mut self, state: &State<E>) -> Result<()> {
        if state.generation == 0 {
            File::create(&self.path).map_err(|e| Error::io(&self.path, e))?;
        } else {
            self.offset = rebuild_log(&self.path, &state.history)?;
        }
        let f = OpenOptions::new()
            .append(true)
            .create(true)
            .open(&self.path)
            .map_err(|e| Error::io(&self.path, e))?;
        self.file = Some(BufWriter::with_capacity(1 << 16, f));
        self.last_write = Instant::now();
        Ok(())
    }

    fn observe(&mut self, state: &State<E>, seconds: f64) -> Result<()> {
        let (Some(f), Some(r)) = (self.file.as_mut(), state.history.last()) else {
            return Ok(());
        };
        let mut line = record_json(r, self.offset + seconds);
        line.push('\n');
        f.write_all(line.as_bytes())
            .map_err(|e| Error::io(&self.path, e))?;
        // Someone may be watching the log: let it out at least every second.
        if self.last_write.elapsed().as_secs_f64() >= 1.0 {
            f.flush().map_err(|e| Error::io(&self.path, e))?;
            self.last_write = Instant::now();
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        if let Some(f) = self.file.as_mut() {
            f.flush().map_err(|e| Error::io(&self.path, e))?;
            f.get_ref()
                .sync_data()
                .map_err(|e| Error::io(&self.path, e))?;
        }
        Ok(())
    }

    fn finish(&mut self, _state: &State<E>) -> Result<()> {
        if let Some(mut f) = self.file.take() {
            f.flush().map_err(|e| Error::io(&self.path, e))?;
            f.get_ref()
                .sync_all()
                .map_err(|e| Error::io(&self.path, e))?;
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
