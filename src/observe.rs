//! Observers: statistics logs, progress bars, anything that watches a run.

use std::fs::{self, File, OpenOptions};
use std::io::{BufRead, BufReader, BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use crate::evolve::Evolver;
pub use crate::executor::Observer;
use crate::executor::{Record, State};
use crate::{Error, Result};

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
pub(crate) fn record_json(r: &Record, seconds: f64) -> String {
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
/// The log is the run's history: a checkpoint holds only its newest generation's record. Lines
/// are buffered and written at least every second, and flushed and synced before every
/// checkpoint, so the log always covers what the newest checkpoint covers. On a resumed run the
/// log is rewritten for the resumed state: lines after the resumed generation (written after the
/// checkpoint a crash left behind) are dropped, as are repeated lines and a last line cut short;
/// the generations after it are run again and logged anew. So the log holds every generation
/// exactly once; `seconds` continues from the last line.
///
/// A line of the resumed generation itself, if missing, is rebuilt from the state's record with
/// `seconds` null. A missing older line cannot be rebuilt (no checkpoint holds it, and syncing
/// before every checkpoint means no crash loses it): resuming then fails with an error naming
/// the log and the missing generations, and the log is left as it was.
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

/// `5`, `5..=9` or `5..=9, 12, 20..=21`: a sorted list of generations as ranges.
fn ranges(gens: &[(u64, u64)]) -> String {
    let shown: Vec<String> = gens
        .iter()
        .take(8)
        .map(|&(a, b)| {
            if a == b {
                a.to_string()
            } else {
                format!("{a}..={b}")
            }
        })
        .collect();
    let more = if gens.len() > 8 {
        format!(" and {} more ranges", gens.len() - 8)
    } else {
        String::new()
    };
    format!("{}{more}", shown.join(", "))
}

/// Rewrites the log at `path` for a run resumed at `state`; returns the `seconds` of the last
/// line kept. The log is read and rewritten one line at a time (into a temporary file, synced
/// and renamed over it), so its length costs no memory; on an error it is left as it was.
fn rebuild_log<E: Evolver>(path: &Path, state: &State<E>) -> Result<f64> {
    let tmp = path.with_extension("jsonl.tmp");
    let result = rewrite_log(path, &tmp, state);
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn rewrite_log<E: Evolver>(path: &Path, tmp: &Path, state: &State<E>) -> Result<f64> {
    let io = |p: &Path| {
        let p = p.to_owned();
        move |e| Error::io(p, e)
    };
    let mut kept = BufWriter::with_capacity(1 << 16, File::create(tmp).map_err(io(tmp))?);
    let last = state.generation;
    // The generations the run has records of (none when `records` is 0).
    let first = (last + 1).saturating_sub(state.records);
    let mut next = first; // The next generation the rewritten log needs.
    let mut missing: Vec<(u64, u64)> = Vec::new();
    let mut out_of_order: Option<u64> = None;
    let mut seconds = 0.0;
    let mut absent = false;
    match File::open(path) {
        Ok(f) => {
            for line in BufReader::new(f).lines() {
                let line = line.map_err(|e| Error::io(path, e))?;
                // A line cut short by a crash does not parse and is dropped.
                let Ok(v) = serde_json::from_str::<serde_json::Value>(&line) else {
                    continue;
                };
                let Some(g) = v.get("generation").and_then(|g| g.as_u64()) else {
                    continue;
                };
                if state.records == 0 || g < first || g > last {
                    continue;
                }
                if g < next {
                    // A repeat is dropped; a line filling an earlier gap came out of order.
                    if missing.iter().any(|&(a, b)| (a..=b).contains(&g)) {
                        out_of_order.get_or_insert(g);
                    }
                    continue;
                }
                if g > next {
                    missing.push((next, g - 1));
                }
                next = g + 1;
                if missing.is_empty() {
                    if let Some(s) = v.get("seconds").and_then(|s| s.as_f64()) {
                        seconds = s;
                    }
                    kept.write_all(line.as_bytes()).map_err(io(tmp))?;
                    kept.write_all(b"\n").map_err(io(tmp))?;
                }
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => absent = true,
        Err(e) => return Err(Error::io(path, e)),
    }
    if state.records > 0 && next <= last {
        match &state.record {
            // Only the resumed generation's own line can come back, from the state's record.
            Some(r) if next == last && r.generation == last && missing.is_empty() && !absent => {
                let mut line = record_json(r, f64::NAN);
                line.push('\n');
                kept.write_all(line.as_bytes()).map_err(io(tmp))?;
            }
            _ => missing.push((next, last)),
        }
    }
    if !missing.is_empty() {
        let what = match (absent, out_of_order) {
            (true, _) => "does not exist".to_string(),
            (false, Some(g)) => format!(
                "the line of generation {g} is out of order (lines must be in generation order)"
            ),
            (false, None) => format!("no line for generation {}", ranges(&missing)),
        };
        return Err(Error::Other(format!(
            "{}: {what}; the run resumes at generation {last} from a checkpoint, which keeps only \
             that generation's statistics, so the log must hold generations {first}..={last} and \
             lost lines cannot be rebuilt: put them back from a copy of the log",
            path.display(),
        )));
    }
    let f = kept
        .into_inner()
        .map_err(|e| Error::io(tmp, e.into_error()))?;
    f.sync_all().map_err(io(tmp))?;
    drop(f);
    fs::rename(tmp, path).map_err(io(path))?;
    sync_parent(path);
    Ok(seconds)
}

/// Syncs the folder holding `path`, so that a file created or renamed there survives a power cut.
fn sync_parent(path: &Path) {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if let Ok(d) = File::open(dir) {
        // Not every platform can fsync a folder; the rename itself is what matters most.
        let _ = d.sync_all();
    }
}

impl<E: Evolver> Observer<E> for JsonlLog {
    fn start(&mut self, state: &State<E>) -> Result<()> {
        if state.generation == 0 {
            File::create(&self.path).map_err(|e| Error::io(&self.path, e))?;
            // The log's name must outlive a power cut as surely as the checkpoints do.
            sync_parent(&self.path);
        } else {
            self.offset = rebuild_log(&self.path, state)?;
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
        let (Some(f), Some(r)) = (self.file.as_mut(), state.record.as_ref()) else {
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
