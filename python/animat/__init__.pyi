"""Type stubs of the animat package."""

import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._errors import AnimatError as AnimatError
from ._errors import CheckpointError as CheckpointError
from ._errors import ConfigError as ConfigError
from ._errors import RunFolderError as RunFolderError

__version__: str

PathLike = Union[str, "os.PathLike[str]"]

class RunResult:
    folder: str
    generation: int
    best_score: float
    evaluations: int
    digests: List[str]
    stopped: str
    seconds: float
    resumed_from: Optional[int]
    skipped: List[str]
    pictures: List[str]
    warnings: List[str]
    @property
    def digest(self) -> str: ...

class Inspection:
    checkpoint: str
    kind: str
    generation: int
    best_score: float
    digests: List[str]
    decoded: bool
    problem: Optional[str]
    skipped: List[str]
    @property
    def digest(self) -> str: ...

class OptimizeResult:
    best: np.ndarray
    best_score: float
    generations: int
    evaluations: int
    folder: Optional[str]
    digest: str
    stopped: str
    resumed_from: Optional[int]
    front_scores: Optional[np.ndarray]

class FuzzySystem:
    @classmethod
    def load(cls, path: PathLike) -> "FuzzySystem": ...
    @property
    def name(self) -> str: ...
    @property
    def inputs(self) -> List[str]: ...
    @property
    def outputs(self) -> List[str]: ...
    @property
    def rule_count(self) -> int: ...
    def eval(
        self, X: Union[npt.ArrayLike, Mapping[str, npt.ArrayLike]], threads: int = 1
    ) -> npt.NDArray[np.float64]: ...
    def save(self, path: PathLike) -> List[str]: ...
    def to_fll(self) -> str: ...

def run(
    path: PathLike,
    out: Optional[PathLike] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    generations: Optional[int] = None,
) -> RunResult: ...
def resume(
    folder: PathLike, generations: Optional[int] = None, threads: Optional[int] = None
) -> RunResult: ...
def inspect(folder: PathLike) -> Inspection: ...
def read_log(folder: PathLike, as_frame: bool = False) -> Any: ...

Fitness = Callable[[npt.NDArray[Any]], npt.ArrayLike]

def minimize(
    f: Fitness,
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
) -> OptimizeResult: ...
def maximize(
    f: Fitness,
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
) -> OptimizeResult: ...

class Identified:
    epoch: int
    epochs: int
    train: Dict[str, List[Any]]
    check: Optional[Dict[str, List[Any]]]
    stopped: str
    folder: Optional[str]
    @property
    def inputs(self) -> List[str]: ...
    @property
    def outputs(self) -> List[str]: ...
    @property
    def rules(self) -> List[str]: ...
    def predict(self, X: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def fuzzy_system(self) -> FuzzySystem: ...
    def save(self, path: PathLike) -> List[str]: ...

def identify(
    X: npt.ArrayLike,
    y: npt.ArrayLike,
    X_check: Optional[npt.ArrayLike] = None,
    y_check: Optional[npt.ArrayLike] = None,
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
) -> Identified: ...
