"""animat from Python: evolving and teaching fuzzy controllers, on animat's Rust engine.

* Experiments: :func:`run`, :func:`resume`, :func:`inspect`, :func:`read_log` work on run
  folders exactly as ``animat run``, ``animat resume`` and ``animat inspect`` do.
* Fuzzy systems: :class:`FuzzySystem` reads ``.fis`` and ``.fll`` controllers and evaluates
  numpy arrays of cases without holding the GIL.
* Optimisation of a Python function: :func:`minimize` and :func:`maximize` with CMA-ES,
  differential evolution or the GA (real vectors or bit strings); the function gets a whole
  generation as one array per call. Runs are reproducible from their seed and, with
  ``checkpoint_dir``, resume after the process is killed.

Errors raise :class:`AnimatError` or one of its subclasses (:class:`ConfigError`,
:class:`CheckpointError`, :class:`RunFolderError`) with the command line's text. Ctrl-C ends
the generation, writes a checkpoint and then raises ``KeyboardInterrupt``.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _animat
from ._errors import AnimatError, CheckpointError, ConfigError, RunFolderError

__version__ = "0.1.0"

__all__ = [
    "AnimatError",
    "CheckpointError",
    "ConfigError",
    "FuzzySystem",
    "Identified",
    "Inspection",
    "OptimizeResult",
    "RunFolderError",
    "RunResult",
    "identify",
    "inspect",
    "maximize",
    "minimize",
    "read_log",
    "resume",
    "run",
]

PathLike = Union[str, "os.PathLike[str]"]


def _path(p: Any, what: str) -> str:
    if isinstance(p, (str, os.PathLike)):
        return os.fspath(p)
    raise TypeError(f"{what} must be a path (str or os.PathLike), not {type(p).__name__}")


def _count(x: Any, what: str, low: int = 0) -> Optional[int]:
    if x is None:
        return None
    if isinstance(x, bool) or not isinstance(x, (int, np.integer)):
        raise TypeError(f"{what} must be an integer, not {type(x).__name__}")
    if x < low:
        raise ValueError(f"{what} must be at least {low}, not {x}")
    return int(x)


@dataclass(frozen=True)
class RunResult:
    """What a run did (``animat run``'s summary)."""

    folder: str
    """The run folder."""
    generation: int
    """The generation reached."""
    best_score: float
    """The best score so far."""
    evaluations: int
    """Evaluations so far."""
    digests: List[str]
    """The digest of the final state (one per island for an island run)."""
    stopped: str
    """Why the run stopped: ``generations``, ``target``, ``converged`` or ``signal``."""
    seconds: float
    """Wall time of this session."""
    resumed_from: Optional[int] = None
    """The generation resumed from, for a resumed run."""
    skipped: List[str] = field(default_factory=list)
    """Damaged checkpoints skipped when resuming (kept as ``*.damaged``)."""
    pictures: List[str] = field(default_factory=list)
    """The pictures drawn."""
    warnings: List[str] = field(default_factory=list)
    """What went wrong without stopping the run."""

    @property
    def digest(self) -> str:
        """The digest of the final state (island 0's for an island run)."""
        return self.digests[0]


@dataclass(frozen=True)
class Inspection:
    """A run folder's newest usable checkpoint (``animat inspect``)."""

    checkpoint: str
    """The checkpoint file read."""
    kind: str
    """The run's kind (its system)."""
    generation: int
    """The checkpoint's generation."""
    best_score: float
    """The best score so far."""
    digests: List[str]
    """The digest of its state (one per island)."""
    decoded: bool
    """Whether the payload was decoded as the run's experiment."""
    problem: Optional[str] = None
    """Why a resume could not continue from it (a single file inspected)."""
    skipped: List[str] = field(default_factory=list)
    """Newer checkpoints a resume could not continue from."""

    @property
    def digest(self) -> str:
        """The digest of the state (island 0's for an island run)."""
        return self.digests[0]


def run(
    path: PathLike,
    out: Optional[PathLike] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    generations: Optional[int] = None,
) -> RunResult:
    """Runs the experiment file ``path`` as ``animat run`` does.

    ``out`` is the run folder (default ``runs/<name>-seed<seed>``); ``seed``, ``threads``
    (0 = all cores; results do not depend on it) and ``generations`` override the file's.
    Writes the folder's ``log.jsonl``, ``checkpoints/`` and ``best.json``. Raises
    :class:`RunFolderError` when ``out`` already holds a run, :class:`ConfigError` for an
    invalid file. Ctrl-C ends the generation, writes a checkpoint, then raises
    ``KeyboardInterrupt``; :func:`resume` continues.
    """
    r = _animat.run(
        _path(path, "path"),
        None if out is None else _path(out, "out"),
        _count(seed, "seed"),
        _count(threads, "threads"),
        _count(generations, "generations"),
    )
    return RunResult(**r)


def resume(
    folder: PathLike, generations: Optional[int] = None, threads: Optional[int] = None
) -> RunResult:
    """Continues the run in ``folder`` from its newest good checkpoint, as ``animat resume``
    does (``generations``: the new total). The result equals an uninterrupted run's."""
    r = _animat.resume(
        _path(folder, "folder"), _count(generations, "generations"), _count(threads, "threads")
    )
    return RunResult(**r)


def inspect(folder: PathLike) -> Inspection:
    """Reads the newest checkpoint of the run folder ``folder`` that a resume could continue
    from (or one checkpoint file), as ``animat inspect`` does."""
    return Inspection(**_animat.inspect(_path(folder, "folder")))


def read_log(folder: PathLike, as_frame: bool = False) -> Any:
    """The run's log, ``folder/log.jsonl``: a list of dicts, one per generation (``generation``,
    ``best``, ``mean``, ``worst``, ``std``, ``evaluations``, ``best_so_far`` and what the system
    adds); with ``as_frame=True`` a pandas DataFrame (pandas must be installed)."""
    folder = _path(folder, "folder")
    log = os.path.join(folder, "log.jsonl")
    if not os.path.isdir(folder):
        raise RunFolderError(f"{folder}: not a run folder (no such folder)")
    rows = []
    try:
        with open(log, encoding="utf-8") as f:
            for number, line in enumerate(f, 1):
                if not line.strip():
                    continue
                try:
                    rows.append(json.loads(line))
                except json.JSONDecodeError as e:
                    raise RunFolderError(f"{log}: line {number}: not JSON ({e.msg})") from None
    except FileNotFoundError:
        raise RunFolderError(f"{log}: no log: the folder holds no run") from None
    if as_frame:
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("read_log(as_frame=True) needs pandas: pip install pandas") from None
        return pd.DataFrame(rows)
    return rows


class FuzzySystem:
    """A fuzzy controller of animat's engine, read from a ``.fis`` or ``.fll`` file.

    >>> fs = FuzzySystem.load("controller.fll")           # doctest: +SKIP
    >>> y = fs.eval(np.array([[0.1, 0.2], [0.3, 0.4]]))   # doctest: +SKIP
    """

    __slots__ = ("_sys",)

    def __init__(self, _sys: Any) -> None:
        self._sys = _sys

    @classmethod
    def load(cls, path: PathLike) -> "FuzzySystem":
        """Reads the controller in ``path`` (``.fis`` or ``.fll``, by extension)."""
        return cls(_animat.FuzzySystem.load(_path(path, "path")))

    @property
    def name(self) -> str:
        """The system's name."""
        return self._sys.name

    @property
    def inputs(self) -> List[str]:
        """The input variables' names, in order (the columns of :meth:`eval`'s array)."""
        return list(self._sys.inputs)

    @property
    def outputs(self) -> List[str]:
        """The output variables' names, in order (the columns of :meth:`eval`'s result)."""
        return list(self._sys.outputs)

    @property
    def rule_count(self) -> int:
        """The number of rules."""
        return self._sys.rule_count

    def eval(self, X: Any, threads: int = 1) -> np.ndarray:
        """The outputs for the cases of ``X``, computed without the GIL.

        ``X`` is a 2-D array (rows = cases, columns = the inputs in order), a 1-D array of one
        case (the result is then 1-D), or a mapping of input names to 1-D columns (other keys
        are ignored). Returns a float64 array with one column per output. With one thread (the
        default) one engine evaluates all rows in order, as ``animat fis eval`` does (an output
        that is ``lock-previous`` keeps its value across rows); ``threads`` > 1 (0 = all
        cores) splits the rows over threads, with the same result, unless the system may carry
        values from row to row (options of fuzzylite's language such as ``lock-previous``: then
        one engine, in order). Inputs must be finite numbers.
        """
        if isinstance(X, Mapping):
            missing = [n for n in self.inputs if n not in X]
            if missing:
                raise ValueError(
                    f"no column for input `{missing[0]}` (columns: {', '.join(map(str, X))})"
                )
            cols = [np.asarray(X[n], dtype=np.float64) for n in self.inputs]
            if any(c.ndim != 1 for c in cols) or len({len(c) for c in cols}) > 1:
                raise ValueError("the columns must be 1-D and of one length")
            X = np.stack(cols, axis=1) if cols else np.zeros((0, 0))
            one = False
        else:
            X = np.asarray(X, dtype=np.float64)
            one = X.ndim == 1
            if one:
                X = X.reshape(1, -1)
            if X.ndim != 2:
                raise ValueError(f"X must be a 2-D array (cases x inputs), not {X.ndim}-D")
        n_in = len(self.inputs)
        if X.shape[1] != n_in:
            raise ValueError(
                f"X has {X.shape[1]} columns; {self.name} has {n_in} inputs "
                f"({', '.join(self.inputs)})"
            )
        bad = ~np.isfinite(X)
        if bad.any():
            r, c = map(int, np.argwhere(bad)[0])
            raise ValueError(
                f"row {r + 1}: column `{self.inputs[c]}`: {X[r, c]} is not a finite number"
            )
        threads = _count(threads, "threads")
        Y = self._sys.eval_array(np.ascontiguousarray(X), 1 if threads is None else threads)
        return Y[0] if one else Y

    def save(self, path: PathLike) -> List[str]:
        """Writes the system to ``path`` in the format of its extension (``.fis``, ``.fll``,
        ``.fcl``); returns what that format could not carry (empty when nothing was lost)."""
        return list(self._sys.save(_path(path, "path")))

    def to_fll(self) -> str:
        """The system in fuzzylite's language (FLL)."""
        return self._sys.to_fll()

    def __repr__(self) -> str:
        return repr(self._sys)


@dataclass(frozen=True)
class OptimizeResult:
    """What :func:`minimize` or :func:`maximize` found."""

    best: np.ndarray
    """The best individual (real numbers, or 0s and 1s for bits)."""
    best_score: float
    """Its score."""
    generations: int
    """The generation reached (generation 0 is the first evaluation)."""
    evaluations: int
    """Evaluations of the function, counting individuals."""
    folder: Optional[str]
    """The run folder (``checkpoint_dir``), if any."""
    digest: str
    """The digest of the final state (the algorithm's state and the scores it was given)."""
    stopped: str
    """Why the run stopped: ``generations``, ``target``, ``converged`` or ``signal``."""
    resumed_from: Optional[int] = None
    """The generation a ``checkpoint_dir`` run was resumed from."""
    front_scores: Optional[np.ndarray] = None
    """NSGA-II: the objectives of the final first front, one row per member (``best`` then holds
    the members, one row each, and ``best_score`` the front's best hypervolume so far)."""


_ALGORITHMS = ("cmaes", "de", "ga", "nsga2")


def _fitness(f: Callable[..., Any], n_out: int, vectorized: bool, scale: Any) -> Callable:
    """Wraps the user's ``f`` into the function of one generation the engine calls: an
    (n, d) array in, n float64 scores out, checked."""

    def scores(X: np.ndarray) -> np.ndarray:
        if scale is not None:
            lo, width = scale
            X = lo + X * width
        if vectorized:
            y = f(X)
        else:
            y = [f(x) for x in X]
        y = np.asarray(y, dtype=np.float64)
        n = X.shape[0]
        if n_out == 1:
            if y.shape != (n,) and y.size == n:
                y = y.reshape(-1)
            if y.shape != (n,):
                raise ValueError(
                    f"the fitness must return {n} scores (one per row of its "
                    f"{n}x{X.shape[1]} array), not an array of shape {np.shape(y)}"
                )
        elif y.shape != (n, n_out):
            raise ValueError(
                f"the fitness must return an {n}x{n_out} array of scores (one row per row of "
                f"its {n}x{X.shape[1]} array, one column per objective), not {np.shape(y)}"
            )
        return np.ascontiguousarray(y)

    return scores


def _bounds(bounds: Any) -> Tuple[np.ndarray, np.ndarray]:
    try:
        b = np.asarray(bounds, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError("bounds must be a sequence of (low, high) pairs") from None
    if b.ndim == 1 and b.shape == (2,):
        raise ValueError(
            "bounds must be a sequence of (low, high) pairs, one per coordinate: "
            "[(low, high)] * d"
        )
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] == 0:
        raise ValueError(
            f"bounds must be a sequence of (low, high) pairs, one per coordinate, "
            f"not an array of shape {b.shape}"
        )
    lo, hi = b[:, 0], b[:, 1]
    if not (np.isfinite(b).all() and (lo < hi).all()):
        i = int(np.argmax(~(np.isfinite(lo) & np.isfinite(hi) & (lo < hi))))
        raise ValueError(f"bounds[{i}] = ({lo[i]}, {hi[i]}): low must be below high, both finite")
    return lo, hi


# The fields of the documents `minimize` builds that are arguments of the call, not settings.
_ARGUMENTS = {"problem.bits": "length", "problem.dims": "bounds", "problem.box": "bounds"}


def _optimize_call(*args: Any, **kwargs: Any) -> Dict[str, Any]:
    """``_animat.optimize``, its errors naming the call's arguments (``length``, ``bounds``)
    where they name a field of the document the package built from them."""
    try:
        return _animat.optimize(*args, **kwargs)
    except ConfigError as e:
        argument = _ARGUMENTS.get(e.field or "")
        if argument is None:
            raise
        renamed = ConfigError(str(e).replace(f"field `{e.field}`", f"argument `{argument}`"))
        renamed.file, renamed.field, renamed.line, renamed.value = (
            e.file, argument, e.line, e.value
        )
        raise renamed from None


def _same_bounds(folder: str, lo: np.ndarray, hi: np.ndarray) -> None:
    """Records the bounds in ``folder/bounds.json``, or refuses bounds other than those a run
    there was made with (the run's settings hold only the unit cube when the coordinates' boxes
    differ)."""
    path = os.path.join(folder, "bounds.json")
    mine = [[float(a), float(b)] for a, b in zip(lo, hi)]
    if os.path.exists(path):
        try:
            with open(path, encoding="utf-8") as f:
                theirs = json.load(f)
        except (OSError, ValueError) as e:
            raise RunFolderError(f"{path}: not the run's bounds ({e})") from None
        if theirs != mine:
            raise RunFolderError(
                f"{path}: the run in {folder} was made with the bounds {theirs}, not {mine}; a "
                "run resumes only with its own arguments"
            )
        return
    os.makedirs(folder, exist_ok=True)
    tmp = path + ".writing"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(mine, f)
    os.replace(tmp, path)


def _optimize(
    f: Callable[..., Any],
    bounds: Any,
    minimize: bool,
    algorithm: str,
    population: Optional[int],
    generations: int,
    seed: int,
    threads: Optional[int],
    checkpoint_dir: Optional[PathLike],
    vectorized: bool,
    genome: str,
    length: Optional[int],
    target: Optional[float],
    checkpoint_every: Optional[int],
    settings: Dict[str, Any],
) -> OptimizeResult:
    if not callable(f):
        raise TypeError(f"the fitness must be callable, not {type(f).__name__}")
    if algorithm not in _ALGORITHMS:
        raise ValueError(f"algorithm must be one of {', '.join(_ALGORITHMS)}, not {algorithm!r}")
    generations = _count(generations, "generations")
    seed = _count(seed, "seed")
    if generations is None or seed is None:
        raise TypeError("generations and seed are required integers")
    threads = _count(threads, "threads")
    checkpoint_every = _count(checkpoint_every, "checkpoint_every", 1)
    if target is not None and not math.isfinite(float(target)):
        raise ValueError(f"target must be a finite number, not {target}")
    settings = dict(settings)
    if population is not None:
        settings["population"] = _count(population, "population", 1)
    folder = None if checkpoint_dir is None else _path(checkpoint_dir, "checkpoint_dir")
    common = dict(
        minimize=minimize,
        algorithm=algorithm,
        settings=settings,
        seed=seed,
        generations=generations,
        target=None if target is None else float(target),
        threads=1 if threads is None else threads,
        folder=folder,
        checkpoint_every=checkpoint_every,
    )
    if genome == "bits":
        if bounds is not None:
            raise ValueError("bit strings take no bounds (genome='bits', length=L)")
        length = _count(length, "length", 1)
        if length is None:
            raise ValueError("genome='bits' needs length=L, the number of bits")
        if algorithm != "ga":
            raise ValueError(f"genome='bits' needs algorithm='ga', not {algorithm!r}")
        r = _optimize_call(
            _fitness(f, 1, vectorized, None), bits=length, **common  # type: ignore[arg-type]
        )
        best = np.asarray(r["best"], dtype=np.uint8)
    elif genome == "reals":
        if length is not None:
            raise ValueError("length is for genome='bits'; real vectors take bounds")
        lo, hi = _bounds(bounds)
        n_out = 1
        if algorithm == "nsga2":
            ref = settings.get("reference")
            if ref is None:
                raise ValueError(
                    "algorithm='nsga2' needs reference=[r1, ..., rm], the hypervolume's reference "
                    "point: one value per objective, worse than every point of the front"
                )
            n_out = len(ref)
            common["objectives"] = n_out
        same = bool((lo == lo[0]).all() and (hi == hi[0]).all())
        # One box for every coordinate: searched as given. Otherwise in the unit cube, mapped
        # onto each coordinate's range (settings such as sigma are then fractions of it).
        scale = None if same else (lo, hi - lo)
        low, high = (float(lo[0]), float(hi[0])) if same else (0.0, 1.0)
        if folder is not None:
            _same_bounds(folder, lo, hi)
        r = _optimize_call(
            _fitness(f, n_out, vectorized, scale),
            low=low,
            high=high,
            dims=len(lo),
            **common,  # type: ignore[arg-type]
        )
        best = np.asarray(r["best"], dtype=np.float64)
        if algorithm == "nsga2":
            members = r["front"]
            best = np.array([x for x, _ in members], dtype=np.float64).reshape(-1, len(lo))
            r["front_scores"] = np.array([y for _, y in members], dtype=np.float64).reshape(
                -1, n_out
            )
        if scale is not None and best.size:
            best = scale[0] + best * scale[1]
    else:
        raise ValueError(f"genome must be 'reals' or 'bits', not {genome!r}")
    r["best"] = best
    r.pop("front", None)
    return OptimizeResult(**r)


def minimize(
    f: Callable[..., Any],
    /,
    bounds: Optional[Sequence[Tuple[float, float]]] = None,
    algorithm: str = "cmaes",
    population: Optional[int] = None,
    generations: int = 100,
    seed: int = 1,
    threads: Optional[int] = None,
    checkpoint_dir: Optional[PathLike] = None,
    *,
    vectorized: bool = True,
    genome: str = "reals",
    length: Optional[int] = None,
    target: Optional[float] = None,
    checkpoint_every: Optional[int] = None,
    options: Optional[Mapping[str, Any]] = None,
    **settings: Any,
) -> OptimizeResult:
    """Minimises the Python function ``f`` with CMA-ES, differential evolution, the GA or
    NSGA-II.

    ``f`` takes the whole generation as an (n, d) float64 array, one row per individual, and
    returns n scores (one call per generation); with ``vectorized=False`` it takes one
    individual (a 1-D array) and returns one score. ``bounds`` is one ``(low, high)`` pair per
    coordinate. ``algorithm`` is ``"cmaes"``, ``"de"``, ``"ga"`` or ``"nsga2"``;
    ``population`` its population size (default: the algorithm's). ``genome="bits",
    length=L`` evolves bit strings with the GA: ``f`` then gets an (n, L) uint8 array of 0s
    and 1s. With ``algorithm="nsga2"`` ``f`` returns an (n, m) array, one column per objective
    (all minimised), and the ``reference=`` setting, the hypervolume's reference point of m
    values, is required; the result's ``best`` is then the final first front (one row per
    member) and ``front_scores`` its objectives.

    Further keywords are the algorithm's settings, the keys of its experiment-file table
    (``[cmaes]``: ``sigma``, ``mean``, ``restarts``, ``tol_fun``, ...; ``[de]``: ``strategy``,
    ``f``, ``cr``, ``jde``; ``[ga]``: ``elitism``, ``crossover_rate``, ``mutation_rate``,
    ``selection``, ``crossover``, ``mutation`` as dicts), checked as in a file: an unknown or
    invalid one raises :class:`ConfigError`. When all coordinates share one box, settings are
    in its units; otherwise the search runs in the unit cube mapped onto each range, and
    ``sigma`` or ``mean`` are fractions of the ranges.

    ``f`` is positional-only, so that differential evolution's ``f`` setting can be given
    (``minimize(fn, bounds, algorithm="de", f=0.7)``). A setting whose name is taken by an
    argument goes in ``options``: CMA-ES searching outside the box is
    ``options={"bounds": "none"}`` (the box then only gives the default mean and sigma).

    The run is a function of ``seed`` only (``threads`` changes nothing but speed). With
    ``checkpoint_dir`` the run writes a log, checkpoints (every ``checkpoint_every``
    generations, else by its overhead policy) and ``best.json`` there; called again with the
    same arguments after the process was killed, it resumes from the newest checkpoint and
    returns what the uninterrupted run would have (another seed, other settings or other
    bounds are refused). ``target`` stops the run when the best
    score reaches it. An exception raised by ``f`` reaches the caller unchanged; the
    checkpoints written before it stand.
    """
    return _optimize(
        f, bounds, True, algorithm, population, generations, seed, threads, checkpoint_dir,
        vectorized, genome, length, target, checkpoint_every, {**(options or {}), **settings},
    )


def maximize(
    f: Callable[..., Any],
    /,
    bounds: Optional[Sequence[Tuple[float, float]]] = None,
    algorithm: str = "cmaes",
    population: Optional[int] = None,
    generations: int = 100,
    seed: int = 1,
    threads: Optional[int] = None,
    checkpoint_dir: Optional[PathLike] = None,
    *,
    vectorized: bool = True,
    genome: str = "reals",
    length: Optional[int] = None,
    target: Optional[float] = None,
    checkpoint_every: Optional[int] = None,
    options: Optional[Mapping[str, Any]] = None,
    **settings: Any,
) -> OptimizeResult:
    """Maximises the Python function ``f``: :func:`minimize`'s arguments and result, with
    larger scores better (``target`` then a score to reach or exceed)."""
    return _optimize(
        f, bounds, False, algorithm, population, generations, seed, threads, checkpoint_dir,
        vectorized, genome, length, target, checkpoint_every, {**(options or {}), **settings},
    )


def _rows(a: Any, what: str, columns: Optional[int] = None) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 1:
        a = a.reshape(-1, 1)
    if a.ndim != 2 or a.shape[0] == 0 or a.shape[1] == 0:
        raise ValueError(f"{what} must be a non-empty 2-D array (rows x columns), not {a.shape}")
    if columns is not None and a.shape[1] != columns:
        raise ValueError(f"{what} has {a.shape[1]} columns, not {columns}")
    bad = ~np.isfinite(a)
    if bad.any():
        r, c = map(int, np.argwhere(bad)[0])
        raise ValueError(f"{what}: row {r + 1}, column {c + 1}: {a[r, c]} is not a finite number")
    return a


class Identified:
    """A TSK model found by :func:`identify`, with its errors."""

    def __init__(self, r: Dict[str, Any], folder: Optional[str]) -> None:
        self._model = r["model"]
        self.epoch: int = r["epoch"]
        """The epoch the model comes from (1-based; the best on the check data when given)."""
        self.epochs: int = r["epochs"]
        """The epochs run."""
        self.train: Dict[str, List[Any]] = r["train"]
        """Errors on the training data: ``rmse``, ``vaf`` (percent) and ``ndei``, per output."""
        self.check: Optional[Dict[str, List[Any]]] = r["check"]
        """The same on the check data, if any."""
        self.stopped: str = r["stopped"]
        """Why the learning stopped: ``generations`` (the epochs), ``target`` (the goal)."""
        self.folder = folder
        """The run folder (``out``), if one was given."""

    @property
    def inputs(self) -> List[str]:
        """The inputs' names."""
        return list(self._model.inputs)

    @property
    def outputs(self) -> List[str]:
        """The outputs' names."""
        return list(self._model.outputs)

    @property
    def rules(self) -> List[str]:
        """The rules, one line each, as ``animat identify`` prints them."""
        return list(self._model.rules)

    def predict(self, X: Any) -> np.ndarray:
        """The model's outputs for the rows of ``X`` (one column per input): a 2-D array with
        one column per output (1-D for a model of one output)."""
        X = _rows(X, "X", len(self.inputs))
        Y = self._model.predict_array(np.ascontiguousarray(X))
        return Y[:, 0] if Y.shape[1] == 1 else Y

    def fuzzy_system(self) -> FuzzySystem:
        """The model as a :class:`FuzzySystem` of the engine."""
        return FuzzySystem(self._model.to_system())

    def save(self, path: PathLike) -> List[str]:
        """Writes the model as a fuzzy system (``.fis``, ``.fll``, ``.fcl`` by extension)."""
        return self.fuzzy_system().save(path)

    def __repr__(self) -> str:
        return (
            f"Identified({len(self.rules)} rules, epoch {self.epoch}, "
            f"train rmse {self.train['rmse']})"
        )


def identify(
    X: Any,
    y: Any,
    X_check: Any = None,
    y_check: Any = None,
    *,
    out: Optional[PathLike] = None,
    radius: float = 0.5,
    squash: float = 1.5,
    grid: Optional[int] = None,
    mf: Optional[str] = None,
    ridge: float = 1e-6,
    step_size: float = 0.01,
    epochs: int = 10,
    goal: Optional[float] = None,
    lag: int = 0,
) -> Identified:
    """Identifies a TSK model of ``y`` from ``X`` as ``animat identify`` does: subtractive
    clustering (``radius``, ``squash``) or a grid of ``grid`` membership functions per input
    (``mf``: ``"gauss"`` or ``"bell"``), then ``epochs`` of hybrid learning (least squares with
    ``ridge`` for the consequents, a gradient step from ``step_size`` for the premises).

    ``X`` is (rows, inputs), ``y`` (rows,) or (rows, outputs); ``X_check``, ``y_check`` the
    check data, which choose the best epoch. ``goal`` stops at that RMSE; ``lag`` fits the
    outputs of row t + lag against the inputs of row t. ``out`` keeps the run folder (the data
    as CSV, log, checkpoints, ``model.fis``); without it nothing is kept.
    """
    X = _rows(X, "X")
    y = _rows(y, "y")
    if len(y) != len(X):
        raise ValueError(f"X has {len(X)} rows but y has {len(y)}")
    if (X_check is None) != (y_check is None):
        raise ValueError("give both X_check and y_check, or neither")
    check = None
    if X_check is not None:
        Xc = _rows(X_check, "X_check", X.shape[1])
        yc = _rows(y_check, "y_check", y.shape[1])
        if len(Xc) != len(yc):
            raise ValueError(f"X_check has {len(Xc)} rows but y_check has {len(yc)}")
        check = (Xc, yc)
    epochs = _count(epochs, "epochs", 1)
    lag = _count(lag, "lag")
    grid = _count(grid, "grid")
    names_in = [f"x{i + 1}" for i in range(X.shape[1])]
    names_out = [f"y{i + 1}" for i in range(y.shape[1])]
    header = ",".join(names_in + names_out)

    def go(folder: str) -> Dict[str, Any]:
        data = os.path.join(folder, "data")
        os.makedirs(data, exist_ok=True)
        train = os.path.join(data, "train.csv")
        np.savetxt(train, np.hstack([X, y]), delimiter=",", header=header, comments="",
                   fmt="%.17g")
        check_path = None
        if check is not None:
            check_path = os.path.join(data, "check.csv")
            np.savetxt(check_path, np.hstack(check), delimiter=",", header=header,
                       comments="", fmt="%.17g")
        return _animat.identify(
            train, check_path, names_in, names_out, folder, float(radius), float(squash),
            grid, mf, float(ridge), float(step_size), epochs,
            None if goal is None else float(goal), lag,
        )

    if out is not None:
        folder = _path(out, "out")
        # Checked before the data are written: a run's own data are never overwritten.
        if os.path.exists(os.path.join(folder, "experiment.toml")) or os.path.isdir(
            os.path.join(folder, "checkpoints")
        ):
            raise RunFolderError(
                f"{folder} already holds a run; continue it with `animat resume {folder}` or "
                "choose another out"
            )
        return Identified(go(folder), folder)
    with tempfile.TemporaryDirectory(prefix="animat-identify-") as d:
        return Identified(go(d), None)
