//! The extension module `animat._animat`: thin bindings over the library; the Python package
//! (`python/animat/__init__.py`) gives them their documented signatures and result objects.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, mpsc};
use std::time::Duration;

use animat::Error;
use animat::arenas::{Arena, ArenaError};
use animat::checkpoint::CheckpointPolicy;
use animat::driver::optimize::{
    OptimizeOptions, Optimized, optimize_bits, optimize_front, optimize_reals,
};
use animat::driver::{Registry, RunOptions, Summary};
use animat::executor::Stopped;
use numpy::ndarray::Array2;
use numpy::{PyArray2, PyReadonlyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::errors::{Class, raised};

/// The Python exception of `e` (a class of `animat._errors`, with its attributes).
fn py_err(py: Python<'_>, e: &Error, folder: Option<&Path>) -> PyErr {
    let r = raised(e, folder);
    let make = || -> PyResult<PyErr> {
        let classes = py.import("animat._errors")?;
        let class = classes.getattr(r.class.name())?;
        let exc = class.call1((r.message.clone(),))?;
        if r.class == Class::Config {
            exc.setattr("file", r.file.clone())?;
            exc.setattr("field", r.field.clone())?;
            exc.setattr("line", r.line)?;
            exc.setattr("value", r.value.clone())?;
        }
        Ok(PyErr::from_value(exc))
    };
    make().unwrap_or_else(|e| e)
}

/// Runs `work` on a thread of its own while this one waits without the GIL, checking Python's
/// signals: a Ctrl-C raises `stop` (the run ends its generation and writes a checkpoint), and
/// once `work` has returned the `KeyboardInterrupt` is raised. A panic in `work` becomes an
/// `animat.AnimatError` naming it an internal error.
fn interruptible<T: Send>(
    py: Python<'_>,
    stop: &Arc<AtomicBool>,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel();
        s.spawn(move || {
            let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work));
            let _ = tx.send(out);
        });
        // Shared with the detached closure, which must be `Send`.
        let rx = Mutex::new(rx);
        let mut interrupted: Option<PyErr> = None;
        let out = loop {
            let next = py.detach(|| {
                rx.lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .recv_timeout(Duration::from_millis(50))
            });
            match next {
                Ok(out) => break out,
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if interrupted.is_none()
                        && let Err(e) = py.check_signals()
                    {
                        stop.store(true, Ordering::SeqCst);
                        interrupted = Some(e);
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(PyRuntimeError::new_err("animat: the run's thread ended"));
                }
            }
        };
        let out = out.map_err(|p| {
            let what = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            py_err(
                py,
                &Error::Other(format!("internal error (please report it): {what}")),
                None,
            )
        })?;
        match interrupted {
            Some(e) => Err(e),
            None => Ok(out),
        }
    })
}

fn stopped_name(s: Stopped) -> &'static str {
    match s {
        Stopped::Generations => "generations",
        Stopped::Target => "target",
        Stopped::Converged => "converged",
        Stopped::Signal => "signal",
        Stopped::Never => "finished",
    }
}

fn summary_dict<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("folder", s.dir.display().to_string())?;
    d.set_item("generation", s.generation)?;
    d.set_item("best_score", s.best)?;
    d.set_item("evaluations", s.evaluations)?;
    let digests: Vec<String> = if s.islands.is_empty() {
        vec![s.digest.clone()]
    } else {
        s.islands.iter().map(|i| i.digest.clone()).collect()
    };
    d.set_item("digests", digests)?;
    d.set_item("stopped", stopped_name(s.stopped))?;
    d.set_item("seconds", s.seconds)?;
    d.set_item("resumed_from", s.resumed_from)?;
    d.set_item("skipped", s.skipped.clone())?;
    d.set_item(
        "pictures",
        s.pictures
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>(),
    )?;
    d.set_item("warnings", s.warnings.clone())?;
    Ok(d)
}

/// Runs the experiment `path` as `animat run` does; returns the summary as a dict.
#[pyfunction]
#[pyo3(signature = (path, out=None, seed=None, threads=None, generations=None))]
fn run<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    seed: Option<u64>,
    threads: Option<usize>,
    generations: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    let registry = Registry::builtin();
    let stop = Arc::new(AtomicBool::new(false));
    let opts = RunOptions {
        generations,
        threads,
        stop: Some(stop.clone()),
        progress: false,
    };
    let folder = out.clone();
    let r = interruptible(py, &stop, || -> animat::Result<Summary> {
        let mut exp = animat::driver::run::load_to_run(&registry, &path)?;
        if let Some(s) = seed {
            exp.seed = s;
        }
        let dir = out.unwrap_or_else(|| {
            PathBuf::from("runs").join(format!("{}-seed{}", exp.name, exp.seed))
        });
        animat::driver::start(&exp, &dir, &opts)
    })?;
    let s = r.map_err(|e| py_err(py, &e, folder.as_deref()))?;
    summary_dict(py, &s)
}

/// Continues the run in `folder` as `animat resume` does.
#[pyfunction]
#[pyo3(signature = (folder, generations=None, threads=None))]
fn resume<'py>(
    py: Python<'py>,
    folder: PathBuf,
    generations: Option<u64>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let registry = Registry::builtin();
    let stop = Arc::new(AtomicBool::new(false));
    let opts = RunOptions {
        generations,
        threads,
        stop: Some(stop.clone()),
        progress: false,
    };
    let r = interruptible(py, &stop, || {
        animat::driver::resume(&registry, &folder, &opts)
    })?;
    let s = r.map_err(|e| py_err(py, &e, Some(&folder)))?;
    summary_dict(py, &s)
}

/// Reads the run folder's (or checkpoint file's) checkpoint as `animat inspect` does.
#[pyfunction]
fn inspect<'py>(py: Python<'py>, folder: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let registry = Registry::builtin();
    let i = py
        .detach(|| animat::driver::inspect(&registry, &folder))
        .map_err(|e| py_err(py, &e, Some(&folder)))?;
    let d = PyDict::new(py);
    d.set_item("checkpoint", i.path.display().to_string())?;
    d.set_item("kind", i.header.kind.clone())?;
    d.set_item("generation", i.header.generation)?;
    d.set_item("best_score", i.header.best)?;
    let digests: Vec<String> = if i.islands.is_empty() {
        vec![i.digest.clone()]
    } else {
        i.islands.iter().map(|c| c.digest.clone()).collect()
    };
    d.set_item("digests", digests)?;
    d.set_item("decoded", i.decoded)?;
    d.set_item("problem", i.problem.clone())?;
    d.set_item("skipped", i.skipped.clone())?;
    Ok(d)
}

/// A fuzzy system of the engine (`.fis`, `.fll`).
#[pyclass(name = "FuzzySystem", module = "animat._animat", frozen)]
struct PyFuzzySystem {
    sys: animat::fuzzy::FuzzySystem,
}

#[pymethods]
impl PyFuzzySystem {
    /// Reads the controller in `path` (`.fis` or `.fll`, by extension).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let sys = py
            .detach(|| animat::fuzzy::FuzzySystem::load(&path))
            .map_err(|e| py_err(py, &e, None))?;
        Ok(Self { sys })
    }

    /// The system's name.
    #[getter]
    fn name(&self) -> String {
        self.sys.name.clone()
    }

    /// The input variables' names, in order.
    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.sys.inputs.iter().map(|v| v.name.clone()).collect()
    }

    /// The output variables' names, in order.
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.sys
            .outputs
            .iter()
            .map(|o| o.var.name.clone())
            .collect()
    }

    /// The number of rules.
    #[getter]
    fn rule_count(&self) -> usize {
        self.sys.rules.len()
    }

    /// Writes the system to `path` in the format of its extension (`.fis`, `.fll`, `.fcl`);
    /// returns what the format did not carry.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<Vec<String>> {
        py.detach(|| -> animat::Result<Vec<String>> {
            self.sys.save(&path)?;
            if path.extension().is_some_and(|e| e != "fcl") {
                let back = animat::fuzzy::FuzzySystem::load(&path)?;
                return Ok(self.sys.differences(&back));
            }
            Ok(Vec::new())
        })
        .map_err(|e| py_err(py, &e, None))
    }

    /// Evaluates the rows of `x` (a C-contiguous 2-D float64 array, one column per input in
    /// order) without the GIL; returns one row per case. With one thread, one engine evaluates
    /// every row in order (as `animat fis eval`); with more (0 = all cores), blocks of rows
    /// are evaluated in parallel by engines of their own, unless the system's language may
    /// carry values from row to row (`lock-previous`, function terms reading outputs: then one
    /// engine, in order, whatever `threads`).
    #[pyo3(signature = (x, threads=1))]
    fn eval_array<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
        threads: usize,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, d) = (x.shape()[0], x.shape()[1]);
        let ni = self.sys.inputs.len();
        if d != ni {
            return Err(PyValueError::new_err(format!(
                "the array has {d} columns; {} has {ni} inputs ({})",
                self.sys.name,
                self.inputs().join(", ")
            )));
        }
        let m = self.sys.outputs.len();
        let data = x.as_slice()?;
        // Rows are independent unless the system's language says more than its plain fields
        // (`lock-previous`, function terms reading outputs: values carried from row to row).
        let carries = self
            .sys
            .language
            .as_ref()
            .is_some_and(|l| !l.is_trivial(&self.sys));
        let out = py
            .detach(|| -> animat::Result<Vec<f64>> {
                animat::driver::run::check_threads(threads)?;
                let mut out = vec![0.0; n * m];
                if ni == 0 || m == 0 || n == 0 {
                    return Ok(out);
                }
                if threads == 1 || carries {
                    self.eval_rows(data, 0, &mut out)?;
                    return Ok(out);
                }
                // Blocks of rows, each by an engine of its own: the same numbers as one engine
                // when no value carries from row to row.
                const ROWS: usize = 2048;
                let pool = animat::driver::run::thread_pool(threads)?;
                let blocks: Vec<(usize, &[f64], &mut [f64])> = data
                    .chunks(ROWS * ni)
                    .zip(out.chunks_mut(ROWS * m))
                    .enumerate()
                    .map(|(k, (x, y))| (k * ROWS, x, y))
                    .collect();
                let results: Vec<animat::Result<()>> = pool.install(|| {
                    use rayon::prelude::*;
                    blocks
                        .into_par_iter()
                        .map(|(first, x, y)| self.eval_rows(x, first, y))
                        .collect()
                });
                results.into_iter().collect::<animat::Result<Vec<()>>>()?;
                Ok(out)
            })
            .map_err(|e| py_err(py, &e, None))?;
        let arr = Array2::from_shape_vec((n, m), out)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(PyArray2::from_owned_array(py, arr))
    }

    /// The system as FLL text (fuzzylite's language).
    fn to_fll(&self) -> String {
        self.sys.to_fll()
    }

    fn __repr__(&self) -> String {
        format!(
            "FuzzySystem({:?}: {} inputs, {} outputs, {} rules)",
            self.sys.name,
            self.sys.inputs.len(),
            self.sys.outputs.len(),
            self.sys.rules.len()
        )
    }
}

impl PyFuzzySystem {
    /// Evaluates the rows `data` (the first of them row `first` of the whole array) into `out`
    /// with one engine, in order.
    fn eval_rows(&self, data: &[f64], first: usize, out: &mut [f64]) -> animat::Result<()> {
        let (ni, m) = (self.sys.inputs.len(), self.sys.outputs.len());
        let mut engine = self.sys.engine()?;
        for (i, (row, y)) in data
            .chunks_exact(ni)
            .zip(out.chunks_exact_mut(m))
            .enumerate()
        {
            engine
                .eval(row, y)
                .map_err(|e| Error::Other(format!("row {}: {e}", first + i + 1)))?;
        }
        Ok(())
    }
}

/// A Python fitness as a batched arena: `fitness(X)` with the whole generation as an (n, d)
/// float64 array (or (n, L) uint8 array of bits) returns n float64 scores (the package's
/// wrapper checks the shape and converts). An exception is kept to be raised to the caller.
struct PyFitness {
    fitness: Py<PyAny>,
    minimize: bool,
    bits: usize,
    /// The objectives of a multi-objective fitness (NSGA-II), 1 otherwise.
    objectives: usize,
    raised: Arc<Mutex<Option<PyErr>>>,
}

impl PyFitness {
    /// Calls the fitness on the array `fill` makes of `n` individuals; its scores (row by row,
    /// as many as `scores` holds: one or `objectives` per individual) go into `scores`.
    fn call(
        &self,
        n: usize,
        fill: impl FnOnce(Python<'_>) -> PyResult<Bound<'_, PyAny>>,
        scores: &mut [f64],
    ) -> Result<(), ArenaError> {
        let r = Python::attach(|py| -> PyResult<()> {
            let x = fill(py)?;
            let y = self.fitness.bind(py).call1((x,))?;
            let y: PyReadonlyArrayDyn<'_, f64> = y.extract()?;
            let y = y.as_slice()?;
            if y.len() != scores.len() {
                return Err(PyValueError::new_err(format!(
                    "the fitness returned {} scores for {n} individuals ({} expected)",
                    y.len(),
                    scores.len()
                )));
            }
            scores.copy_from_slice(y);
            Ok(())
        });
        r.map_err(|e| {
            let text = Python::attach(|py| e.value(py).to_string());
            let mut kept = self.raised.lock().unwrap_or_else(|p| p.into_inner());
            kept.get_or_insert(e);
            ArenaError::Candidate(format!("the fitness function raised an exception: {text}"))
        })
    }
}

impl Arena<[f64]> for PyFitness {
    fn evaluate<R: animat::prelude::Rng + ?Sized>(
        &self,
        x: &[f64],
        _: &mut R,
    ) -> Result<f64, ArenaError> {
        let mut s = [0.0];
        self.evaluate_batch(&[x], &mut s)?;
        Ok(s[0])
    }
    fn lower_is_better(&self) -> bool {
        self.minimize
    }
    fn batched(&self) -> bool {
        true
    }
    fn evaluate_batch(&self, xs: &[&[f64]], scores: &mut [f64]) -> Result<(), ArenaError> {
        self.call(xs.len(), |py| reals(py, xs), scores)
    }
}

/// The (n, d) float64 array of `xs`.
fn reals<'py>(py: Python<'py>, xs: &[&[f64]]) -> PyResult<Bound<'py, PyAny>> {
    let (n, d) = (xs.len(), xs.first().map_or(0, |x| x.len()));
    let flat: Vec<f64> = xs.iter().flat_map(|x| x.iter().copied()).collect();
    let a =
        Array2::from_shape_vec((n, d), flat).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(PyArray2::from_owned_array(py, a).into_any())
}

impl animat::arenas::Objectives<[f64]> for PyFitness {
    fn count(&self) -> usize {
        self.objectives
    }
    fn lower_is_better(&self, _: usize) -> bool {
        self.minimize
    }
    fn label(&self) -> String {
        "the fitness function".into()
    }
    fn evaluate_into<R: animat::prelude::Rng + ?Sized>(
        &self,
        x: &[f64],
        _: &mut R,
        out: &mut [f64],
    ) -> Result<(), ArenaError> {
        animat::arenas::Objectives::evaluate_batch(self, &[x], out)
    }
    fn batched(&self) -> bool {
        true
    }
    fn evaluate_batch(&self, xs: &[&[f64]], out: &mut [f64]) -> Result<(), ArenaError> {
        self.call(xs.len(), |py| reals(py, xs), out)
    }
}

impl Arena<[u64]> for PyFitness {
    fn evaluate<R: animat::prelude::Rng + ?Sized>(
        &self,
        x: &[u64],
        _: &mut R,
    ) -> Result<f64, ArenaError> {
        let mut s = [0.0];
        self.evaluate_batch(&[x], &mut s)?;
        Ok(s[0])
    }
    fn lower_is_better(&self) -> bool {
        self.minimize
    }
    fn batched(&self) -> bool {
        true
    }
    fn evaluate_batch(&self, xs: &[&[u64]], scores: &mut [f64]) -> Result<(), ArenaError> {
        let (n, l) = (xs.len(), self.bits);
        self.call(
            n,
            |py| {
                let mut flat = vec![0u8; n * l];
                for (x, row) in xs.iter().zip(flat.chunks_exact_mut(l.max(1))) {
                    crate::unpack_bits(x, l, row);
                }
                let a = Array2::from_shape_vec((n, l), flat)
                    .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
                Ok(PyArray2::from_owned_array(py, a).into_any())
            },
            scores,
        )
    }
}

/// A Python value of a settings dict as TOML.
fn toml_value(v: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(toml::Value::Table(toml_table(d)?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        return items
            .iter()
            .map(|i| toml_value(i, key))
            .collect::<PyResult<Vec<_>>>()
            .map(toml::Value::Array);
    }
    // numpy scalars and other numbers.
    if let Ok(x) = v.extract::<f64>() {
        return Ok(toml::Value::Float(x));
    }
    Err(PyValueError::new_err(format!(
        "setting `{key}`: {} is not a bool, number, string, list or dict",
        v.repr()?
    )))
}

fn toml_table(d: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let k: String = k.extract()?;
        if v.is_none() {
            continue;
        }
        let value = toml_value(&v, &k)?;
        t.insert(k, value);
    }
    Ok(t)
}

/// How many threads of a [`python_pool`] are still running, and the signal of each end.
type Alive = Arc<(Mutex<usize>, Condvar)>;

/// A pool of `threads` worker threads (0 = all cores) each attached to Python once for its
/// whole life (and detached while it runs rayon's loop): a fitness called from it each
/// generation then only takes the GIL, where a thread never attached would make and delete a
/// Python thread state (and its frame stack) at every call. The counter falls to 0 when every
/// thread has ended (each needs the GIL to detach for good).
fn python_pool(threads: usize) -> animat::Result<(rayon::ThreadPool, Alive)> {
    let threads = animat::driver::run::check_threads(threads)?;
    let alive: Alive = Arc::new((Mutex::new(0), Condvar::new()));
    let count = alive.clone();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .spawn_handler(move |thread| {
            let count = count.clone();
            *count.0.lock().unwrap_or_else(|p| p.into_inner()) += 1;
            let mut b = std::thread::Builder::new();
            if let Some(name) = thread.name() {
                b = b.name(name.to_owned());
            }
            if let Some(size) = thread.stack_size() {
                b = b.stack_size(size);
            }
            b.spawn(move || {
                Python::attach(|py| py.detach(|| thread.run()));
                let (n, ended) = &*count;
                *n.lock().unwrap_or_else(|p| p.into_inner()) -= 1;
                ended.notify_all();
            })?;
            Ok(())
        })
        .build()
        .map_err(|e| Error::Other(format!("cannot start {threads} threads: {e}")))?;
    Ok((pool, alive))
}

/// Waits until every thread of a [`python_pool`] (dropped) has ended.
fn wait_ended(alive: &Alive) {
    let (n, ended) = &**alive;
    let mut n = n.lock().unwrap_or_else(|p| p.into_inner());
    while *n > 0 {
        n = ended.wait(n).unwrap_or_else(|p| p.into_inner());
    }
}

/// Optimises `fitness` (see the package's `minimize`); returns a dict.
#[pyfunction]
#[pyo3(signature = (fitness, minimize, algorithm, settings, seed, generations, target, threads,
    folder, checkpoint_every, low=0.0, high=1.0, dims=0, bits=None, objectives=None))]
#[allow(clippy::too_many_arguments)]
fn optimize<'py>(
    py: Python<'py>,
    fitness: Py<PyAny>,
    minimize: bool,
    algorithm: String,
    settings: &Bound<'py, PyDict>,
    seed: u64,
    generations: u64,
    target: Option<f64>,
    threads: usize,
    folder: Option<PathBuf>,
    checkpoint_every: Option<u64>,
    low: f64,
    high: f64,
    dims: usize,
    bits: Option<usize>,
    objectives: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let settings = toml::to_string(&toml_table(settings)?)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let stop = Arc::new(AtomicBool::new(false));
    let mut opts = OptimizeOptions {
        algorithm,
        settings,
        seed,
        generations,
        target,
        threads,
        dir: folder.clone(),
        checkpoint: match checkpoint_every {
            Some(n) => CheckpointPolicy::every(n, 3),
            None => CheckpointPolicy::default(),
        },
        stop: Some(stop.clone()),
        pool: None,
    };
    let raised = Arc::new(Mutex::new(None));
    let arena = PyFitness {
        fitness,
        minimize,
        bits: bits.unwrap_or(0),
        objectives: objectives.unwrap_or(1),
        raised: raised.clone(),
    };
    let r = interruptible(py, &stop, || -> animat::Result<Optimized> {
        // Built here, without the GIL (its threads attach as they start).
        let (pool, alive) = python_pool(threads)?;
        opts.pool = Some(Arc::new(pool));
        let r = match (bits, objectives) {
            (Some(l), _) => optimize_bits(&opts, l, arena),
            (None, Some(_)) => optimize_front(&opts, (low, high), dims, arena),
            (None, None) => optimize_reals(&opts, (low, high), dims, arena),
        };
        opts.pool = None;
        wait_ended(&alive);
        r
    })?;
    let o = match r {
        Ok(o) => o,
        Err(e) => {
            // The fitness's own exception reaches the caller.
            if let Some(raised) = raised.lock().unwrap_or_else(|p| p.into_inner()).take() {
                return Err(raised);
            }
            return Err(py_err(py, &e, folder.as_deref()));
        }
    };
    let d = PyDict::new(py);
    d.set_item("best", o.best.clone())?;
    d.set_item(
        "front",
        o.front
            .iter()
            .map(|m| (m.genome.values.clone(), m.objectives.clone()))
            .collect::<Vec<_>>(),
    )?;
    d.set_item("best_score", o.best_score)?;
    d.set_item("generations", o.generation)?;
    d.set_item("evaluations", o.evaluations)?;
    d.set_item("digest", o.digest.clone())?;
    d.set_item("stopped", stopped_name(o.stopped))?;
    d.set_item("resumed_from", o.resumed_from)?;
    d.set_item("folder", folder.map(|f| f.display().to_string()))?;
    Ok(d)
}

/// A TSK model found by [`identify`].
#[pyclass(name = "TskModel", module = "animat._animat", frozen)]
struct PyTskModel {
    model: animat::tsk::TskModel,
}

#[pymethods]
impl PyTskModel {
    /// The input columns' names, in order.
    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.model.inputs.clone()
    }

    /// The output columns' names, in order.
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.model.outputs.clone()
    }

    /// The rules, one line each, as `animat identify` prints them.
    #[getter]
    fn rules(&self) -> Vec<String> {
        self.model.rules_text()
    }

    /// The number of rules.
    #[getter]
    fn rule_count(&self) -> usize {
        self.model.n_rules()
    }

    /// The model's outputs for the rows of `x` (C-contiguous float64, one column per input),
    /// without the GIL.
    fn predict_array<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, d) = (x.shape()[0], x.shape()[1]);
        if d != self.model.inputs.len() {
            return Err(PyValueError::new_err(format!(
                "the array has {d} columns; the model has {} inputs",
                self.model.inputs.len()
            )));
        }
        let data = x.as_slice()?;
        let out = py.detach(|| self.model.predict(data));
        let arr = Array2::from_shape_vec((n, self.model.outputs.len()), out)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(PyArray2::from_owned_array(py, arr))
    }

    /// The model as a fuzzy system of the engine.
    fn to_system(&self) -> PyFuzzySystem {
        PyFuzzySystem {
            sys: self.model.to_system(),
        }
    }
}

fn fit_dict<'py>(py: Python<'py>, f: &animat::tsk::Fit) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("rmse", f.rmse.clone())?;
    d.set_item("vaf", f.vaf.clone())?;
    d.set_item("ndei", f.ndei.clone())?;
    Ok(d)
}

/// Identifies a TSK model from CSV files as `animat identify` does (the package's `identify`
/// writes the arrays it is given as CSV in the run folder first).
#[pyfunction]
#[pyo3(signature = (train, check, inputs, outputs, out, radius, squash, grid, mf, ridge,
    step_size, epochs, goal, lag))]
#[allow(clippy::too_many_arguments)]
fn identify<'py>(
    py: Python<'py>,
    train: PathBuf,
    check: Option<PathBuf>,
    inputs: Vec<String>,
    outputs: Vec<String>,
    out: PathBuf,
    radius: f64,
    squash: f64,
    grid: Option<usize>,
    mf: Option<String>,
    ridge: f64,
    step_size: f64,
    epochs: u64,
    goal: Option<f64>,
    lag: usize,
) -> PyResult<Bound<'py, PyDict>> {
    use animat::driver::identify::IdentifyOptions;
    use animat::system::tsk::{Init, TskSpec};
    use animat::tsk::MfShape;
    let mf = match mf.as_deref() {
        None => None,
        Some("gauss") => Some(MfShape::Gauss),
        Some("bell") => Some(MfShape::Bell),
        Some(o) => return Err(py_err(py, &Error::param("mf", o, "gauss or bell"), None)),
    };
    let stop = Arc::new(AtomicBool::new(false));
    let opts = IdentifyOptions {
        train,
        check,
        test: None,
        inputs,
        outputs,
        lag,
        tsk: TskSpec {
            init: if grid.is_some() {
                Init::Grid
            } else {
                Init::Cluster
            },
            radius,
            squash,
            mfs: grid.unwrap_or(2),
            mf,
            ridge,
            step_size,
        },
        epochs,
        goal,
        budget: animat::limits::Budget::default(),
        out: out.clone(),
        progress: false,
        stop: Some(stop.clone()),
    };
    let r = interruptible(py, &stop, || animat::driver::identify::identify(&opts))?
        .map_err(|e| py_err(py, &e, Some(&out)))?;
    let d = PyDict::new(py);
    d.set_item("epoch", r.epoch)?;
    d.set_item("train", fit_dict(py, &r.train)?)?;
    d.set_item(
        "check",
        r.check.as_ref().map(|c| fit_dict(py, c)).transpose()?,
    )?;
    d.set_item("stopped", stopped_name(r.summary.stopped))?;
    d.set_item("epochs", r.summary.generation + 1)?;
    d.set_item("model", Py::new(py, PyTskModel { model: r.model })?)?;
    Ok(d)
}

/// The extension module.
#[pymodule]
fn _animat(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(resume, m)?)?;
    m.add_function(wrap_pyfunction!(inspect, m)?)?;
    m.add_function(wrap_pyfunction!(optimize, m)?)?;
    m.add_function(wrap_pyfunction!(identify, m)?)?;
    m.add_class::<PyFuzzySystem>()?;
    m.add_class::<PyTskModel>()?;
    Ok(())
}
