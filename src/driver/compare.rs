//! `animat compare`: logged numbers of several methods over seeds in one picture per number (the
//! hip seed's figure 9: performance per trial of DFQL and the FQL baselines), the median over
//! seeds of each method with its first and third quartiles.
//!
//! A method is an `animat seeds` folder (its `summary.csv` is read) or an experiment file, which
//! is first run once per seed into `OUT/<label>/` (as `animat seeds` does). The pictures are
//! `OUT/compare-<metric>.png`; `OUT/compare.csv` holds every row drawn and, for every pair of
//! methods at the last generation (and at each `--at` generation), the difference of their
//! medians, a two-sided Mann-Whitney U test with Holm's correction over the pairs, and Vargha and
//! Delaney's A12 (see [`Pair`]).

use std::path::{Path, PathBuf};

use super::registry::Registry;
use super::seeds::{SeedsOptions, seeds};
use crate::plot::{MedianBand, PALETTE, bands};
use crate::stats::{MannWhitney, a12, holm, mann_whitney_u, median, quartiles};
use crate::{Error, Result};

/// Per generation of a seeds folder: `(generation, [q1, median, q3])` of one logged number.
pub(crate) type Quartiles = Vec<(f64, [f64; 3])>;

/// Median and quartiles of `metric` per generation in a seeds folder's `summary.csv`.
pub fn read_summary(dir: &Path, metric: &str) -> Result<Quartiles> {
    let csv = SummaryCsv::read(dir)?;
    csv.quartiles(metric)?.ok_or_else(|| csv.no_column(metric))
}

/// Median and quartiles of the per-step series `metric.1`, `metric.2`, ... (`metric.K`, the last
/// column in a row) of a seeds folder's `summary.csv`, joined across the generations: step `k`
/// of generation `g` is drawn at `(g - 1) K + k` (the hip trials' walking cycles, 1 to 40 in
/// trial 1, 41 to 80 in trial 2, ...). A folder without `metric.1` is an error naming the file.
pub fn read_steps(dir: &Path, metric: &str) -> Result<Quartiles> {
    let csv = SummaryCsv::read(dir)?;
    csv.steps(metric)?
        .ok_or_else(|| csv.no_column(&format!("{metric}.1")))
}

/// A seeds folder's `summary.csv`, read once: its header and its rows split into cells (every
/// number and every per-step column is then looked up in memory).
struct SummaryCsv {
    path: PathBuf,
    header: Vec<String>,
    /// `(line number, cells)` of each non-empty row.
    rows: Vec<(usize, Vec<String>)>,
}

impl SummaryCsv {
    /// Reads `dir/summary.csv`.
    fn read(dir: &Path) -> Result<Self> {
        let path = dir.join("summary.csv");
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        let mut lines = text.lines();
        let cells = |l: &str| l.split(',').map(str::to_string).collect::<Vec<_>>();
        let header = cells(lines.next().unwrap_or(""));
        let rows = lines
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
            .map(|(i, l)| (i + 2, cells(l)))
            .collect();
        Ok(Self { path, header, rows })
    }

    /// The message for a metric the file has no columns of (listing the ones it has).
    fn no_column(&self, metric: &str) -> Error {
        let logged: Vec<&str> = self
            .header
            .iter()
            .filter_map(|h| h.strip_suffix("_median"))
            .collect();
        let logged = if logged.is_empty() {
            "it holds no logged number: no generation was logged".to_string()
        } else {
            format!("the logged numbers are: {}", logged.join(", "))
        };
        Error::Other(format!(
            "{}: no column `{metric}_q1` ({logged})",
            self.path.display()
        ))
    }

    /// Median and quartiles of `metric` per generation, `None` when the file has no columns of
    /// it (a cell that is not a number is an error naming the file, line and column).
    fn quartiles(&self, metric: &str) -> Result<Option<Quartiles>> {
        let col = |suffix: &str| {
            let name = format!("{metric}_{suffix}");
            self.header.iter().position(|h| *h == name)
        };
        let (Some(a), Some(b), Some(c)) = (col("q1"), col("median"), col("q3")) else {
            return Ok(None);
        };
        self.rows
            .iter()
            .map(|(line, cells)| {
                let num = |k: usize| -> Result<f64> {
                    cells
                        .get(k)
                        .and_then(|v| v.parse::<f64>().ok())
                        .ok_or_else(|| {
                            Error::Other(format!(
                                "{}: line {line}: column `{}` is not a number",
                                self.path.display(),
                                self.header.get(k).map_or("?", String::as_str)
                            ))
                        })
                };
                Ok((num(0)?, [num(a)?, num(b)?, num(c)?]))
            })
            .collect::<Result<_>>()
            .map(Some)
    }

    /// The per-step series of `metric` joined across the generations (see [`read_steps`]),
    /// `None` when the file has no `metric.1`.
    fn steps(&self, metric: &str) -> Result<Option<Quartiles>> {
        let Some(first) = self.quartiles(&format!("{metric}.1"))? else {
            return Ok(None);
        };
        let mut per_step = vec![first];
        while let Some(q) = self.quartiles(&format!("{metric}.{}", per_step.len() + 1))? {
            per_step.push(q);
        }
        let k_max = per_step.len() as f64;
        let mut rows: Quartiles = per_step
            .iter()
            .enumerate()
            .flat_map(|(k, q)| {
                q.iter()
                    .map(move |(g, v)| ((g - 1.0) * k_max + (k + 1) as f64, *v))
            })
            .collect();
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(Some(rows))
    }
}

/// One method of a comparison: where its runs are, and its label in the pictures.
#[derive(Clone, Debug, PartialEq)]
pub struct Method {
    /// The label (default: the experiment's name, or the folder's name).
    pub label: String,
    /// A seeds folder, or an experiment file to run first.
    pub source: Source,
}

/// Where a [`Method`]'s runs come from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// An `animat seeds` folder holding `summary.csv`.
    Folder(PathBuf),
    /// An experiment file, run once per seed into `OUT/<label>/`.
    Experiment(PathBuf),
}

impl Method {
    /// Reads `[LABEL=]PATH`: a `.toml` file is an experiment, a folder a seeds folder; anything
    /// else is refused naming the path. An experiment's systems are `registry`'s.
    pub fn parse(registry: &Registry, arg: &str) -> Result<Self> {
        let (label, path) = match arg.split_once('=') {
            Some((l, p)) if !l.is_empty() => (Some(l.to_string()), PathBuf::from(p)),
            _ => (None, PathBuf::from(arg)),
        };
        let source = if path.is_dir() {
            Source::Folder(path.clone())
        } else if path.is_file() && path.extension().is_some_and(|e| e == "toml") {
            Source::Experiment(path.clone())
        } else {
            return Err(Error::Other(format!(
                "{}: neither a seeds folder nor an experiment file (.toml)",
                path.display()
            )));
        };
        let label = match (label, &source) {
            (Some(l), _) => l,
            (None, Source::Experiment(p)) => registry.load(p)?.name,
            (None, Source::Folder(p)) => p
                .file_name()
                .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into()),
        };
        Ok(Self { label, source })
    }
}

/// The options of [`compare`].
#[derive(Clone, Debug)]
pub struct CompareOptions {
    /// The logged numbers, one picture each.
    pub metrics: Vec<String>,
    /// Each generation is drawn at `generation * x_scale` (say 40 for the walking cycles of a
    /// hip trial).
    pub x_scale: f64,
    /// The x axis's label.
    pub x_label: String,
    /// The pictures' title (default: the metric); the seed count is added.
    pub title: Option<String>,
    /// Draw the per-step series of each metric ([`read_steps`]: every walking cycle of every
    /// trial) instead of its number per generation; `x_scale` is then unused and the pictures
    /// are `OUT/compare-<metric>-per-step.png`.
    pub per_step: bool,
    /// Generations at which every pair of methods is tested, besides the last (`--at`).
    pub at: Vec<u64>,
    /// At the end of the runs, take each run at its own last logged value of the metric
    /// (`--each-end`), not every run of a method at the last generation they all reached: for
    /// runs that stop at a target or converge at generations of their own (the evaluations a
    /// CMA-ES run needed to reach 1e-8, say). The pair's generations are then each method's
    /// longest run's.
    pub each_end: bool,
    /// The seeds and budget of the methods given as experiment files.
    pub runs: SeedsOptions,
}

/// Two methods compared on one logged number at one generation, over their seeds' runs.
///
/// The test is [`mann_whitney_u`] (two-sided) of the first method's values against the second's;
/// `p_holm` is Holm's correction of `p` ([`holm`]) over the family of every pair of methods
/// compared on that number at that generation. `a12` is the probability that a run of the first
/// method logs a larger value than a run of the second ([`a12`]; Cliff's delta is `2 a12 - 1`):
/// whether larger is better depends on the number (a cost or a score).
#[derive(Clone, Debug, PartialEq)]
pub struct Pair {
    /// The logged number.
    pub metric: String,
    /// The generation (trial) of the first method compared.
    pub generation: u64,
    /// The second method's: the same unless both are compared at their own last generation.
    pub generation_b: u64,
    /// The first method's label.
    pub a: String,
    /// The second method's label.
    pub b: String,
    /// The runs (seeds) of each.
    pub n: (usize, usize),
    /// First quartile, median and third quartile of the first method's values.
    pub quartiles_a: [f64; 3],
    /// The median of the second method's values.
    pub median_b: f64,
    /// The first method's median less the second's.
    pub median_difference: f64,
    /// U (of the first method), the two-sided p-value and whether it is exact.
    pub test: MannWhitney,
    /// `test.p` after Holm's correction over the pairs of this number at this generation (or at
    /// the methods' last generations).
    pub p_holm: f64,
    /// Vargha and Delaney's A12 of the first method against the second.
    pub a12: f64,
}

/// What [`compare`] wrote.
#[derive(Clone, Debug)]
pub struct Compared {
    /// Per method and metric: `(label, metric, rows)`, rows as [`read_summary`].
    pub rows: Vec<(String, String, Quartiles)>,
    /// `(label, metric, why)` of each method a metric was not drawn for (it does not log it).
    pub skipped: Vec<(String, String, String)>,
    /// `(label, why)` of each method left out of the tests: a folder without per-seed runs
    /// (`seeds.csv`), whose summary is drawn.
    pub untested: Vec<(String, String)>,
    /// Every pair of methods at each [`CompareOptions::at`] and at each method's last
    /// generation, per metric in the order given, the pairs in the order of the methods.
    pub pairs: Vec<Pair>,
    /// The pictures and `compare.csv`.
    pub files: Vec<PathBuf>,
}

/// Checks the options and the methods before any run: at least one method and one metric,
/// distinct labels, a positive scale.
fn check(methods: &[Method], opts: &CompareOptions) -> Result<()> {
    if methods.is_empty() {
        return Err(Error::Other("compare: no method given".into()));
    }
    if opts.metrics.is_empty() {
        return Err(Error::Other("compare: no --metric given".into()));
    }
    if !(opts.x_scale > 0.0 && opts.x_scale.is_finite()) {
        return Err(Error::param("x-scale", opts.x_scale, "a positive number"));
    }
    for &g in &opts.at {
        crate::limits::option("at", g, 1, crate::limits::GENERATIONS)?;
    }
    if methods
        .iter()
        .any(|m| matches!(m.source, Source::Experiment(_)))
    {
        let n = opts.runs.seeds.len() as u64;
        crate::limits::option("seeds", n, 1, crate::limits::SEEDS)?;
        super::run::check_generations(opts.runs.generations)?;
    }
    for (i, m) in methods.iter().enumerate() {
        if methods[..i].iter().any(|o| o.label == m.label) {
            return Err(Error::Other(format!(
                "compare: two methods are labelled `{}` (give LABEL=PATH)",
                m.label
            )));
        }
        if m.label.contains(['/', '\\']) || m.label == "." || m.label == ".." {
            return Err(Error::Other(format!(
                "compare: label `{}` cannot name a folder",
                m.label
            )));
        }
    }
    Ok(())
}

/// Runs the methods given as experiment files (each once per seed into `out/<label>/`, telling
/// `progress` first), then draws every metric of every method that logs it into
/// `out/compare-<metric>.png` (`-per-step.png` with [`CompareOptions::per_step`]): per method a
/// median line and thin lighter lines for the first and third quartiles, and writes
/// `out/compare.csv` (label, metric, generation or step, q1, median, q3). A
/// metric no method logs is an error naming a summary and what it holds.
pub fn compare(
    registry: &Registry,
    methods: &[Method],
    opts: &CompareOptions,
    out: &Path,
    mut progress: impl FnMut(&str),
) -> Result<Compared> {
    check(methods, opts)?;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let mut folders = Vec::with_capacity(methods.len());
    for m in methods {
        let dir = match &m.source {
            Source::Folder(d) => d.clone(),
            Source::Experiment(f) => {
                let exp = registry.load(f)?;
                let dir = out.join(&m.label);
                progress(&format!(
                    "{}: {} seeds of {} into {}",
                    m.label,
                    opts.runs.seeds.len(),
                    f.display(),
                    dir.display()
                ));
                seeds(&exp, &dir, &opts.runs)?;
                dir
            }
        };
        folders.push((m.label.clone(), dir));
    }
    // Each seed's log, read once for every metric's tests (`None`: a folder without seeds.csv).
    let runs: Vec<Option<SeedLogs>> = folders
        .iter()
        .map(|(_, d)| SeedLogs::read(d))
        .collect::<Result<_>>()?;
    let seeds: Vec<usize> = runs
        .iter()
        .map(|r| r.as_ref().map_or(0, |r| r.logs.len()))
        .collect();
    let untested = folders
        .iter()
        .zip(&runs)
        .filter(|(_, r)| r.is_none())
        .map(|((label, dir), _)| {
            let why = format!(
                "{}: not found, so no per-seed values to test",
                dir.join("seeds.csv").display()
            );
            (label.clone(), why)
        })
        .collect();
    // Each summary is read once, for every metric.
    let summaries: Vec<SummaryCsv> = folders
        .iter()
        .map(|(_, d)| SummaryCsv::read(d))
        .collect::<Result<_>>()?;
    let mut rows = Vec::new();
    let mut files = Vec::new();
    let x = if opts.per_step { "step" } else { "generation" };
    let mut csv = format!(
        "label,metric,{x},q1,median,q3,against,generation,generation_against,n,n_against,median_difference,u,p,p_holm,a12,test\n"
    );
    let mut skipped = Vec::new();
    let mut pairs = Vec::new();
    for metric in &opts.metrics {
        // A number only some methods log (DFQL's rule counts) is drawn for those; one that no
        // method logs is an error, and so is any other problem of a method's summary.
        let read: Vec<Option<Quartiles>> = summaries
            .iter()
            .map(|csv| {
                if opts.per_step {
                    csv.steps(metric)
                } else {
                    csv.quartiles(metric)
                }
            })
            .collect::<Result<_>>()?;
        if read.iter().all(Option::is_none) {
            let Some(first) = summaries.first() else {
                return Err(Error::Other("compare: no methods given".into()));
            };
            return Err(if opts.per_step {
                first.no_column(&format!("{metric}.1"))
            } else {
                first.no_column(metric)
            });
        }
        let mut data: Vec<(usize, Quartiles)> = Vec::new();
        for (k, r) in read.into_iter().enumerate() {
            match r {
                Some(d) => data.push((k, d)),
                None => skipped.push((
                    folders[k].0.clone(),
                    metric.clone(),
                    format!("{}: not logged", folders[k].1.join("summary.csv").display()),
                )),
            }
        }
        let labels: Vec<String> = folders
            .iter()
            .zip(&seeds)
            .map(|((l, _), n)| format!("{l} ({n} seeds)"))
            .collect();
        // Colours by method, the same in every picture.
        let scale = if opts.per_step { 1.0 } else { opts.x_scale };
        let series: Vec<MedianBand<'_>> = data
            .iter()
            .map(|(k, d)| MedianBand {
                label: &labels[*k],
                color: PALETTE[k % PALETTE.len()],
                rows: d.iter().map(|(g, q)| (g * scale, *q)).collect(),
            })
            .collect();
        let title = format!(
            "{}: median (thick) and quartiles (thin) over seeds",
            opts.title
                .clone()
                .unwrap_or_else(|| metric.replace('_', " "))
        );
        let p = if opts.per_step {
            out.join(format!("compare-{metric}-per-step.png"))
        } else {
            out.join(format!("compare-{metric}.png"))
        };
        bands(&p, &title, &opts.x_label, metric, &series)?;
        files.push(p);
        for (k, d) in data {
            let label = &folders[k].0;
            for (g, [a, b, c]) in &d {
                csv.push_str(&format!(
                    "{label},{metric},{g},{a:?},{b:?},{c:?},,,,,,,,,,,\n"
                ));
            }
            rows.push((label.clone(), metric.clone(), d));
        }
        let tested = test_pairs(&folders, &runs, metric, &opts.at, opts.each_end)?;
        for t in &tested {
            let x = if opts.per_step {
                String::new()
            } else {
                t.generation.to_string()
            };
            let [q1, med, q3] = t.quartiles_a;
            csv.push_str(&format!(
                "{},{metric},{x},{q1:?},{med:?},{q3:?},{},{},{},{},{},{:?},{:?},{:?},{:?},{:?},{}\n",
                t.a,
                t.b,
                t.generation,
                t.generation_b,
                t.n.0,
                t.n.1,
                t.median_difference,
                t.test.u,
                t.test.p,
                t.p_holm,
                t.a12,
                if t.test.exact { "exact" } else { "normal" }
            ));
        }
        pairs.extend(tested);
    }
    let p = out.join("compare.csv");
    crate::checkpoint::write_atomic(&p, csv.as_bytes())?;
    files.push(p);
    Ok(Compared {
        rows,
        skipped,
        untested,
        pairs,
        files,
    })
}

/// The runs of a seeds folder: per seed (the rows of its `seeds.csv`), the path and lines of its
/// `seed-<s>/log.jsonl`.
struct SeedLogs {
    logs: Vec<(PathBuf, Vec<serde_json::Value>)>,
}

impl SeedLogs {
    /// Reads the logs of the seeds `dir/seeds.csv` lists; `None` when the folder has no
    /// `seeds.csv` (a summary alone: drawn, not tested). A seed that is not a number, or a listed
    /// seed without its log, is an error naming the file.
    fn read(dir: &Path) -> Result<Option<Self>> {
        let p = dir.join("seeds.csv");
        let text = match std::fs::read_to_string(&p) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(Error::io(&p, e)),
        };
        let mut logs = Vec::new();
        for (i, line) in text.lines().enumerate().skip(1) {
            if line.trim().is_empty() {
                continue;
            }
            let cell = line.split(',').next().unwrap_or("");
            let seed: u64 = cell.trim().parse().map_err(|_| {
                Error::Other(format!(
                    "{}: line {}: column `seed` is `{cell}`, not a seed",
                    p.display(),
                    i + 1
                ))
            })?;
            let run = dir.join(format!("seed-{seed}"));
            let log = crate::plot::read_log(&run)?;
            logs.push((run.join("log.jsonl"), log));
        }
        Ok(Some(Self { logs }))
    }

    /// Whether the runs log `metric` (as a number or as per-step columns `metric.K`).
    fn logs(&self, metric: &str) -> bool {
        let first = format!("{metric}.1");
        self.logs.iter().any(|(_, l)| {
            l.iter()
                .any(|v| v.get(metric).is_some() || v.get(&first).is_some())
        })
    }

    /// The last generation at which every run logs `metric` (0 when one logs none).
    fn last(&self, metric: &str) -> u64 {
        self.logs
            .iter()
            .map(|(_, l)| {
                l.iter()
                    .rev()
                    .find(|v| value_of(v, metric).is_some())
                    .and_then(|v| v.get("generation")?.as_u64())
                    .unwrap_or(0)
            })
            .min()
            .unwrap_or(0)
    }

    /// Each run's last value of `metric`, and the latest generation of those values; a run
    /// that logs none is an error naming its log.
    fn ends(&self, metric: &str) -> Result<(u64, Vec<f64>)> {
        let mut latest = 0;
        let values = self
            .logs
            .iter()
            .map(|(path, l)| {
                let (g, v) = l
                    .iter()
                    .rev()
                    .find_map(|v| {
                        let g = v.get("generation")?.as_u64()?;
                        Some((g, value_of(v, metric)?))
                    })
                    .ok_or_else(|| {
                        Error::Other(format!("{}: no line logs `{metric}`", path.display()))
                    })?;
                latest = latest.max(g);
                Ok(v)
            })
            .collect::<Result<_>>()?;
        Ok((latest, values))
    }

    /// Each run's `metric` at `generation`; a run without it is an error naming its log.
    fn at(&self, metric: &str, generation: u64) -> Result<Vec<f64>> {
        self.logs
            .iter()
            .map(|(path, l)| {
                l.iter()
                    .find(|v| v.get("generation").and_then(|g| g.as_u64()) == Some(generation))
                    .and_then(|v| value_of(v, metric))
                    .ok_or_else(|| {
                        Error::Other(format!(
                            "{}: generation {generation} logs no number `{metric}`",
                            path.display()
                        ))
                    })
            })
            .collect()
    }
}

/// The number `metric` of a log line: the field itself, else its last per-step column
/// `metric.K` (the value at the generation's end). Null (not finite) is no number.
fn value_of(line: &serde_json::Value, metric: &str) -> Option<f64> {
    if let Some(v) = line.get(metric) {
        return v.as_f64();
    }
    let mut last = None;
    for k in 1.. {
        match line.get(format!("{metric}.{k}")) {
            Some(v) => last = Some(v),
            None => break,
        }
    }
    last?.as_f64()
}

/// Every pair of the methods whose runs log `metric`: at each of `at` (the same generation for
/// every method; one beyond a method's last is an error), then each method at its own last
/// generation (the last every run of it logs the metric: the end of the run, so methods whose
/// generations cost differently are compared on their budgets), or with `each_end` each run at
/// its own last value. Each generation of `at`, and the end, is one family for Holm's
/// correction. Methods without per-seed runs are left out.
fn test_pairs(
    folders: &[(String, PathBuf)],
    runs: &[Option<SeedLogs>],
    metric: &str,
    at: &[u64],
    each_end: bool,
) -> Result<Vec<Pair>> {
    let tested: Vec<(&str, &SeedLogs)> = folders
        .iter()
        .zip(runs)
        .filter_map(|((label, _), r)| Some((label.as_str(), r.as_ref()?)))
        .filter(|(_, r)| r.logs(metric))
        .collect();
    if tested.len() < 2 {
        return Ok(Vec::new());
    }
    let last: Vec<u64> = tested.iter().map(|(_, r)| r.last(metric)).collect();
    let mut at = at.to_vec();
    at.sort_unstable();
    at.dedup();
    for &g in &at {
        if let Some(k) = last.iter().position(|&l| g > l) {
            return Err(Error::Other(format!(
                "--at {g}: beyond generation {}, the last at which every run of {} logs `{metric}`",
                last[k], tested[k].0
            )));
        }
    }
    let at_each = |gens: &[u64]| -> Result<Vec<Vec<f64>>> {
        tested
            .iter()
            .zip(gens)
            .map(|((_, r), &g)| r.at(metric, g))
            .collect()
    };
    let mut families: Vec<(Vec<u64>, Vec<Vec<f64>>)> = Vec::new();
    for &g in &at {
        let gens = vec![g; tested.len()];
        families.push((gens.clone(), at_each(&gens)?));
    }
    if each_end {
        let ends: Vec<(u64, Vec<f64>)> = tested
            .iter()
            .map(|(_, r)| r.ends(metric))
            .collect::<Result<_>>()?;
        let (gens, values) = ends.into_iter().unzip();
        families.push((gens, values));
    } else if last.iter().all(|&l| l > 0) && !families.iter().any(|(g, _)| *g == last) {
        families.push((last.clone(), at_each(&last)?));
    }
    let mut out = Vec::new();
    for (gens, values) in families {
        let mut family = Vec::new();
        for i in 0..tested.len() {
            for j in i + 1..tested.len() {
                let (x, y) = (&values[i], &values[j]);
                let Some(test) = mann_whitney_u(x, y) else {
                    continue;
                };
                let median_b = median(y.clone());
                family.push(Pair {
                    metric: metric.to_string(),
                    generation: gens[i],
                    generation_b: gens[j],
                    a: tested[i].0.to_string(),
                    b: tested[j].0.to_string(),
                    n: (x.len(), y.len()),
                    quartiles_a: quartiles(x.clone()),
                    median_b,
                    median_difference: median(x.clone()) - median_b,
                    test,
                    p_holm: f64::NAN,
                    a12: a12(x, y),
                });
            }
        }
        let adjusted = holm(&family.iter().map(|p| p.test.p).collect::<Vec<_>>());
        for (p, h) in family.iter_mut().zip(adjusted) {
            p.p_holm = h;
        }
        out.extend(family);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reg() -> Registry {
        Registry::builtin()
    }

    fn folder(dir: &Path, name: &str, rows: &str) -> PathBuf {
        let a = dir.join(name);
        std::fs::create_dir_all(&a).unwrap();
        std::fs::write(
            a.join("summary.csv"),
            format!("generation,p_q1,p_median,p_q3\n{rows}"),
        )
        .unwrap();
        a
    }

    fn opts(metric: &str) -> CompareOptions {
        CompareOptions {
            metrics: vec![metric.into()],
            x_scale: 40.0,
            x_label: "cycles".into(),
            title: None,
            per_step: false,
            at: Vec::new(),
            each_end: false,
            runs: SeedsOptions::default(),
        }
    }

    #[test]
    fn reads_summaries_and_draws_them() {
        let dir = tempfile::tempdir().unwrap();
        let a = folder(dir.path(), "a", "1,0.1,0.2,0.3\n2,0.05,0.1,0.2\n");
        let b = folder(dir.path(), "b", "1,0.2,0.3,0.4\n2,0.15,0.2,0.25\n");
        assert_eq!(
            read_summary(&a, "p").unwrap(),
            vec![(1.0, [0.1, 0.2, 0.3]), (2.0, [0.05, 0.1, 0.2])]
        );
        let e = read_summary(&a, "q").unwrap_err().to_string();
        assert!(
            e.contains("summary.csv") && e.contains("q_q1") && e.contains("p"),
            "{e}"
        );
        // A summary of runs that logged no generation says so.
        let none = dir.path().join("none");
        std::fs::create_dir_all(&none).unwrap();
        std::fs::write(none.join("summary.csv"), "generation\n").unwrap();
        let e = read_summary(&none, "p").unwrap_err().to_string();
        assert!(
            e.contains("p_q1") && e.contains("no generation was logged"),
            "{e}"
        );
        let methods = [
            Method::parse(&reg(), &a.display().to_string()).unwrap(),
            Method::parse(&reg(), &format!("B={}", b.display())).unwrap(),
        ];
        assert_eq!(methods[0].label, "a");
        assert_eq!(methods[1].label, "B");
        let out = dir.path().join("out");
        let c = compare(&reg(), &methods, &opts("p"), &out, |_| {}).unwrap();
        let png = std::fs::read(out.join("compare-p.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
        assert_eq!(csv.lines().count(), 5, "{csv}");
        assert!(csv.contains("B,p,2,0.15,0.2,0.25"), "{csv}");
        assert_eq!(c.rows.len(), 2);
        // A missing metric names the folder's file and what it holds.
        let e = compare(&reg(), &methods, &opts("q"), &out, |_| {})
            .unwrap_err()
            .to_string();
        assert!(e.contains("a/summary.csv") && e.contains("p"), "{e}");
        // A number only one method logs is drawn for it; the other is said to be left out.
        let r = dir.path().join("r");
        std::fs::create_dir_all(&r).unwrap();
        std::fs::write(
            r.join("summary.csv"),
            "generation,p_q1,p_median,p_q3,r_q1,r_median,r_q3\n1,0,0,0,1,2,3\n",
        )
        .unwrap();
        let two = [
            methods[0].clone(),
            Method::parse(&reg(), &r.display().to_string()).unwrap(),
        ];
        let c = compare(&reg(), &two, &opts("r"), &out, |_| {}).unwrap();
        assert_eq!(
            c.rows,
            vec![("r".into(), "r".into(), vec![(1.0, [1.0, 2.0, 3.0])])]
        );
        assert_eq!(c.skipped.len(), 1);
        assert_eq!((&c.skipped[0].0[..], &c.skipped[0].1[..]), ("a", "r"));
        assert!(out.join("compare-r.png").exists());
        // Any other problem of a method's summary is an error, not a method left out: a row
        // that is not a number, a folder without a summary.
        let bad = folder(dir.path(), "bad", "1,0,0,0\n2,0,x,0\n");
        let with_bad = [
            two[1].clone(),
            Method::parse(&reg(), &bad.display().to_string()).unwrap(),
        ];
        let e = compare(&reg(), &with_bad, &opts("p"), &out, |_| {})
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad/summary.csv") && e.contains("line 3"), "{e}");
        let empty = dir.path().join("empty");
        std::fs::create_dir_all(&empty).unwrap();
        let with_empty = [
            two[1].clone(),
            Method::parse(&reg(), &empty.display().to_string()).unwrap(),
        ];
        let e = compare(&reg(), &with_empty, &opts("p"), &out, |_| {})
            .unwrap_err()
            .to_string();
        assert!(e.contains("empty/summary.csv"), "{e}");
    }

    /// A seeds folder whose seed `k` logs `p = runs[k][g - 1]` at generations 1, 2, ...: its
    /// summary (a placeholder: only the tests read the logs), seeds.csv and the logs.
    fn seeds_folder(dir: &Path, name: &str, runs: &[Vec<f64>]) -> PathBuf {
        let a = folder(dir, name, "1,0,0,0\n2,0,0,0\n");
        let mut seeds = String::from("seed,generation,best\n");
        for (k, run) in runs.iter().enumerate() {
            let s = k + 1;
            seeds.push_str(&format!("{s},{},0\n", run.len()));
            let d = a.join(format!("seed-{s}"));
            std::fs::create_dir_all(&d).unwrap();
            let log: String = run
                .iter()
                .enumerate()
                .map(|(g, v)| format!("{{\"generation\":{},\"p\":{v}}}\n", g + 1))
                .collect();
            std::fs::write(d.join("log.jsonl"), log).unwrap();
        }
        std::fs::write(a.join("seeds.csv"), seeds).unwrap();
        a
    }

    #[test]
    fn each_end_takes_every_run_at_its_own_last_value() {
        let dir = tempfile::tempdir().unwrap();
        // Runs that stop at generations of their own (a target reached): a's end values are
        // [1, 2, 3] at generations 3, 1, 2; b's [10, 20, 30] at 2, 4, 1. At the last generation
        // every run reached (1) the values are others.
        let a = seeds_folder(
            dir.path(),
            "a",
            &[vec![9.0, 9.0, 1.0], vec![2.0], vec![9.0, 3.0]],
        );
        let b = seeds_folder(
            dir.path(),
            "b",
            &[vec![0.0, 10.0], vec![0.0, 0.0, 0.0, 20.0], vec![30.0]],
        );
        let methods: Vec<Method> = [&a, &b]
            .iter()
            .map(|d| Method::parse(&reg(), &d.display().to_string()).unwrap())
            .collect();
        let mut o = opts("p");
        let common = compare(&reg(), &methods, &o, &dir.path().join("common"), |_| {}).unwrap();
        assert_eq!(common.pairs.len(), 1);
        assert_eq!(
            (common.pairs[0].generation, common.pairs[0].generation_b),
            (1, 1)
        );
        assert_eq!(common.pairs[0].quartiles_a[1], 9.0);
        o.each_end = true;
        let ends = compare(&reg(), &methods, &o, &dir.path().join("ends"), |_| {}).unwrap();
        assert_eq!(ends.pairs.len(), 1);
        let p = &ends.pairs[0];
        // Each method's longest run, its medians, and every value of a below every value of b.
        assert_eq!((p.generation, p.generation_b), (3, 4));
        assert_eq!(p.quartiles_a[1], 2.0);
        assert_eq!(p.median_difference, 2.0 - 20.0);
        assert_eq!((p.test.u, p.a12), (0.0, 0.0));
    }

    #[test]
    fn every_pair_is_tested_at_the_last_generation_and_at_each_at() {
        let dir = tempfile::tempdir().unwrap();
        // Generation 2: a is [1.1, 3.4, 2.2, 5.0, 4.1] and b [6.3, 2.9, 7.7, 8.0, 5.5, 9.1]
        // (U = 3, exact p = 2/66); c is b shifted by 10, above everything.
        let a2 = [1.1, 3.4, 2.2, 5.0, 4.1];
        let b2 = [6.3, 2.9, 7.7, 8.0, 5.5, 9.1];
        let runs = |v: &[f64]| -> Vec<Vec<f64>> { v.iter().map(|&x| vec![x * 0.5, x]).collect() };
        let a = seeds_folder(dir.path(), "a", &runs(&a2));
        let b = seeds_folder(dir.path(), "b", &runs(&b2));
        let c = seeds_folder(dir.path(), "c", &runs(&b2.map(|x| x + 10.0)));
        let methods: Vec<Method> = [&a, &b, &c]
            .iter()
            .map(|d| Method::parse(&reg(), &d.display().to_string()).unwrap())
            .collect();
        let out = dir.path().join("out");
        let mut o = opts("p");
        o.at = vec![1];
        let r = compare(&reg(), &methods, &o, &out, |_| {}).unwrap();
        // Three pairs at generation 1, three at the last (2).
        assert_eq!(r.pairs.len(), 6);
        let ab = r
            .pairs
            .iter()
            .find(|p| p.generation == 2 && p.a == "a" && p.b == "b")
            .unwrap();
        assert_eq!(ab.n, (5, 6));
        assert_eq!(ab.test.u, 3.0);
        assert!(ab.test.exact && (ab.test.p - 2.0 / 66.0).abs() < 1e-12);
        assert_eq!(ab.a12, 3.0 / 30.0);
        assert_eq!(ab.median_difference, 3.4 - (6.3 + 7.7) / 2.0);
        // Holm over the three pairs of generation 2: b against c and a against c are complete
        // separations (exact p = 2/462 and 2/924).
        let at2: Vec<&Pair> = r.pairs.iter().filter(|p| p.generation == 2).collect();
        let ps: Vec<f64> = at2.iter().map(|p| p.test.p).collect();
        assert!((ps[1] - 2.0 / 462.0).abs() < 1e-12 && (ps[2] - 2.0 / 924.0).abs() < 1e-12);
        for (p, h) in at2.iter().zip(holm(&ps)) {
            assert_eq!(p.p_holm, h);
        }
        assert!(
            (at2[0].p_holm - 2.0 / 66.0).abs() < 1e-12,
            "the largest p times 1"
        );
        assert!((at2[2].p_holm - 3.0 * 2.0 / 924.0).abs() < 1e-12);
        assert_eq!(at2[1].a12, 0.0);
        // compare.csv carries them: a row per pair after the quartiles.
        let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
        let pair_rows: Vec<&str> = csv.lines().filter(|l| l.contains(",b,2,")).collect();
        assert_eq!(pair_rows.len(), 1, "{csv}");
        assert!(pair_rows[0].starts_with("a,p,2,"), "{csv}");
        assert!(
            pair_rows[0].ends_with(&format!(",3.0,{:?},{:?},0.1,exact", ab.test.p, ab.p_holm)),
            "{csv}"
        );
        // An --at beyond the last generation is refused naming it.
        let refused = |ms: &[Method], at: u64| {
            let mut o = opts("p");
            o.at = vec![at];
            compare(&reg(), ms, &o, &out, |_| {})
                .unwrap_err()
                .to_string()
        };
        let e = refused(&methods, 3);
        assert!(e.contains("--at 3") && e.contains("generation 2"), "{e}");
        assert!(refused(&methods, 0).contains("--at"));
        // A method of more generations is compared at its own end, the others at theirs.
        let a_and = |d: &Path| {
            [
                methods[0].clone(),
                Method::parse(&reg(), &d.display().to_string()).unwrap(),
            ]
        };
        let with_e = a_and(&seeds_folder(
            dir.path(),
            "e",
            &b2.map(|x| vec![0.0, 0.0, x]),
        ));
        let r = compare(&reg(), &with_e, &opts("p"), &out, |_| {}).unwrap();
        assert_eq!(r.pairs.len(), 1);
        let ae = &r.pairs[0];
        assert_eq!((ae.generation, ae.generation_b), (2, 3));
        assert_eq!((ae.test.u, ae.p_holm), (3.0, ae.test.p));
        let e = refused(&with_e, 3);
        assert!(
            e.contains("--at 3: beyond generation 2") && e.contains(" a "),
            "{e}"
        );
        // A folder holding only a summary is drawn, not tested, and said to be.
        let with_d = a_and(&folder(dir.path(), "d", "1,0,0,0\n2,0,0,0\n"));
        let r = compare(&reg(), &with_d, &opts("p"), &out, |_| {}).unwrap();
        assert!(r.pairs.is_empty());
        assert_eq!(r.untested.len(), 1);
        assert!(r.untested[0].0 == "d" && r.untested[0].1.contains("seeds.csv"));
        // A run that logs no number where the others do is an error naming its log.
        std::fs::write(b.join("seed-2/log.jsonl"), "{\"generation\":1,\"p\":1}\n{\"generation\":2,\"p\":null}\n{\"generation\":3,\"p\":1}\n").unwrap();
        let e = refused(&methods, 2);
        assert!(
            e.contains("seed-2/log.jsonl") && e.contains("generation 2"),
            "{e}"
        );
    }

    #[test]
    fn per_step_columns_are_joined_across_generations() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a");
        std::fs::create_dir_all(&a).unwrap();
        std::fs::write(
            a.join("summary.csv"),
            "generation,p_q1,p_median,p_q3,p.1_q1,p.1_median,p.1_q3,p.2_q1,p.2_median,p.2_q3\n\
             1,0,0,0,1,2,3,4,5,6\n2,0,0,0,7,8,9,10,11,12\n",
        )
        .unwrap();
        let rows = read_steps(&a, "p").unwrap();
        assert_eq!(
            rows,
            vec![
                (1.0, [1.0, 2.0, 3.0]),
                (2.0, [4.0, 5.0, 6.0]),
                (3.0, [7.0, 8.0, 9.0]),
                (4.0, [10.0, 11.0, 12.0]),
            ]
        );
        let e = read_steps(&a, "q").unwrap_err().to_string();
        assert!(e.contains("summary.csv") && e.contains("q.1_q1"), "{e}");
        let mut o = opts("p");
        o.per_step = true;
        let out = dir.path().join("out");
        let m = Method::parse(&reg(), &a.display().to_string()).unwrap();
        let c = compare(&reg(), &[m], &o, &out, |_| {}).unwrap();
        assert_eq!(c.rows[0].2, rows);
        assert!(out.join("compare-p-per-step.png").exists());
        let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
        assert!(
            csv.starts_with("label,metric,step,") && csv.contains("a,p,3,7.0,8.0,9.0"),
            "{csv}"
        );
    }

    #[test]
    fn bad_methods_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let a = folder(dir.path(), "a", "1,0.1,0.2,0.3\n");
        let e = Method::parse(&reg(), "nowhere/at-all")
            .unwrap_err()
            .to_string();
        assert!(e.contains("nowhere/at-all"), "{e}");
        let m = Method::parse(&reg(), &a.display().to_string()).unwrap();
        let e = compare(
            &reg(),
            &[m.clone(), m.clone()],
            &opts("p"),
            dir.path(),
            |_| {},
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("two methods are labelled `a`"), "{e}");
        let mut o = opts("p");
        o.x_scale = 0.0;
        let e = compare(&reg(), &[m], &o, dir.path(), |_| {})
            .unwrap_err()
            .to_string();
        assert!(e.contains("x-scale"), "{e}");
    }
}
