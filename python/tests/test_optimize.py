"""minimize and maximize with a Python fitness: results, reproducibility, checkpoints, errors."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import animat


def sphere(X):
    return (X**2).sum(axis=1)


def same(a, b):
    assert a.digest == b.digest
    assert np.array_equal(a.best, b.best)
    assert a.best_score == b.best_score
    assert (a.evaluations, a.generations) == (b.evaluations, b.generations)


@pytest.mark.parametrize(
    "algorithm,settings",
    [("cmaes", {}), ("de", {"population": 40}), ("ga", {"population": 60})],
)
def test_each_algorithm_minimises_the_sphere_one_call_per_generation(algorithm, settings):
    calls = []

    def f(X):
        calls.append(X.shape)
        return sphere(X)

    r = animat.minimize(f, [(-5, 5)] * 4, algorithm=algorithm, generations=150, seed=3, **settings)
    assert r.best.shape == (4,) and r.best.dtype == np.float64
    assert r.best_score < 1e-2
    assert r.best_score == pytest.approx(sphere(r.best[None, :])[0])
    assert len(calls) == r.generations + 1
    assert sum(n for n, _ in calls) == r.evaluations
    assert all(d == 4 for _, d in calls)
    assert r.folder is None


def test_cmaes_converges_and_stops_by_target():
    r = animat.minimize(sphere, [(-5, 5)] * 10, generations=2000, target=1e-8)
    assert r.stopped == "target" and r.best_score <= 1e-8


def test_reproducible_by_seed_whatever_the_threads():
    a = animat.minimize(sphere, [(-5, 5)] * 3, algorithm="de", generations=30, seed=9)
    b = animat.minimize(sphere, [(-5, 5)] * 3, algorithm="de", generations=30, seed=9, threads=2)
    c = animat.minimize(sphere, [(-5, 5)] * 3, algorithm="de", generations=30, seed=10)
    same(a, b)
    assert a.digest != c.digest


def test_per_individual_functions_give_the_vectorised_run():
    a = animat.minimize(sphere, [(-5, 5)] * 3, generations=40)
    b = animat.minimize(lambda x: float((x**2).sum()), [(-5, 5)] * 3, generations=40,
                        vectorized=False)
    same(a, b)


def test_maximize_and_bits():
    r = animat.maximize(lambda X: X.sum(axis=1), genome="bits", length=100, algorithm="ga",
                        generations=200, seed=1)
    assert r.best.dtype == np.uint8 and r.best.shape == (100,)
    assert r.best_score == r.best.sum() == 100
    seen = []
    animat.maximize(lambda X: seen.append(X.copy()) or X.sum(axis=1), genome="bits", length=70,
                    algorithm="ga", generations=1, population=10)
    assert seen[0].shape == (10, 70) and set(np.unique(seen[0])) <= {0, 1}


def test_per_coordinate_bounds_are_kept():
    lo, hi = np.array([-1.0, 10.0, 100.0]), np.array([1.0, 20.0, 300.0])
    seen = []

    def f(X):
        seen.append(X.copy())
        return ((X - [0.5, 12.0, 250.0]) ** 2).sum(axis=1)

    r = animat.minimize(f, list(zip(lo, hi)), algorithm="de", generations=100)
    allx = np.concatenate(seen)
    assert (allx >= lo).all() and (allx <= hi).all()
    assert np.allclose(r.best, [0.5, 12.0, 250.0], atol=1e-2)


def test_ga_settings_as_in_an_experiment_file():
    r = animat.maximize(lambda X: X.sum(axis=1), genome="bits", length=64, algorithm="ga",
                        generations=20, population=30, elitism=2,
                        selection={"type": "tournament", "size": 2},
                        crossover={"type": "uniform", "swap": 0.5},
                        mutation={"type": "bit-flip", "rate": 0.02})
    assert r.evaluations == 30 + 20 * 28


def test_bad_arguments_raise_python_errors():
    with pytest.raises(TypeError, match="callable"):
        animat.minimize(3, [(0, 1)])  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="pairs"):
        animat.minimize(sphere, (0, 1))
    with pytest.raises(ValueError, match="pairs"):
        animat.minimize(sphere, [(0, 1, 2)])
    with pytest.raises(ValueError, match="low must be below high"):
        animat.minimize(sphere, [(0, 1), (1, 1)])
    with pytest.raises(ValueError, match="low must be below high"):
        animat.minimize(sphere, [(0, np.nan)])
    with pytest.raises(ValueError, match="algorithm"):
        animat.minimize(sphere, [(0, 1)], algorithm="pso")
    with pytest.raises(ValueError, match="length"):
        animat.maximize(sphere, genome="bits", algorithm="ga")
    with pytest.raises(ValueError, match="algorithm='ga'"):
        animat.maximize(sphere, genome="bits", length=8)
    with pytest.raises(TypeError):
        animat.minimize(sphere, [(0, 1)], generations=2.5)  # type: ignore[arg-type]
    with pytest.raises(animat.ConfigError) as e:
        animat.minimize(sphere, [(0, 1)] * 2, sigma=-1.0)
    assert (e.value.file, e.value.field, e.value.value) == ("settings", "cmaes.sigma", "-1")
    assert str(e.value) == "settings: field `cmaes.sigma` = -1: a positive number"
    with pytest.raises(animat.ConfigError, match="colour"):
        animat.minimize(sphere, [(0, 1)] * 2, algorithm="de", colour=3)
    with pytest.raises(animat.ConfigError, match="population"):
        animat.minimize(sphere, [(0, 1)] * 2, algorithm="de", population=2)
    with pytest.raises(ValueError, match="setting `sigma`"):
        animat.minimize(sphere, [(0, 1)] * 2, sigma=object())


def test_bad_fitness_results():
    with pytest.raises(ValueError, match="must return 6 scores"):
        animat.minimize(lambda X: X, [(0, 1)] * 2, population=6)
    with pytest.raises(animat.AnimatError, match="not a finite number"):
        animat.minimize(lambda X: np.full(len(X), np.nan), [(0, 1)] * 2)
    with pytest.raises(ValueError):
        animat.minimize(lambda X: ["a"] * len(X), [(0, 1)] * 2)


def test_an_exception_of_the_fitness_reaches_the_caller_and_the_checkpoints_stand(tmp_path):
    calls = [0]

    def flaky(X):
        calls[0] += 1
        if calls[0] == 8:
            raise KeyError("boom")
        return sphere(X)

    d = tmp_path / "run"
    kw = dict(algorithm="de", generations=12, seed=4, checkpoint_dir=d, checkpoint_every=2)
    with pytest.raises(KeyError, match="boom"):
        animat.minimize(flaky, [(-5, 5)] * 3, **kw)
    r = animat.minimize(sphere, [(-5, 5)] * 3, **kw)
    assert r.resumed_from == 6
    same(r, animat.minimize(sphere, [(-5, 5)] * 3, algorithm="de", generations=12, seed=4))
    assert r.folder == str(d)
    assert (d / "best.json").is_file() and len(animat.read_log(d)) == 13
    with pytest.raises(animat.CheckpointError, match="cannot resume"):
        animat.minimize(sphere, [(-5, 5)] * 3, **{**kw, "seed": 5, "f": 0.7})


SCRIPT = """
import sys, time
import numpy as np
import animat

def f(X):
    time.sleep(0.03)
    return (X ** 2).sum(axis=1)

r = animat.minimize(f, [(-5, 5)] * 5, algorithm="cmaes", generations=60, seed=2,
                    checkpoint_dir=sys.argv[1], checkpoint_every=1)
print("finished", r.generations)
"""


def test_a_run_killed_with_sigkill_resumes_to_the_uninterrupted_result(tmp_path):
    d = tmp_path / "run"
    p = subprocess.Popen([sys.executable, "-c", SCRIPT, str(d)])
    try:
        deadline = time.time() + 120
        while time.time() < deadline:
            ck = list((d / "checkpoints").glob("ckpt-*.bin")) if d.exists() else []
            if len(ck) >= 3 and p.poll() is None:
                break
            if p.poll() is not None:
                pytest.fail("the run ended before it was killed")
            time.sleep(0.02)
        os.kill(p.pid, signal.SIGKILL)
    finally:
        p.wait()
    assert p.returncode == -signal.SIGKILL
    i = animat.inspect(d)
    assert 0 < i.generation < 60

    def f(X):
        return (X**2).sum(axis=1)

    args = dict(algorithm="cmaes", generations=60, seed=2)
    r = animat.minimize(f, [(-5, 5)] * 5, checkpoint_dir=d, checkpoint_every=1, **args)
    assert r.resumed_from is not None and r.resumed_from >= i.generation
    same(r, animat.minimize(f, [(-5, 5)] * 5, **args))


@pytest.fixture
def ctrl_c():
    """SIGINT raising KeyboardInterrupt, as in an interactive Python (a process started in the
    background by a shell inherits SIGINT ignored, and Python then leaves it so)."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def test_ctrl_c_ends_the_generation_writes_a_checkpoint_then_raises(tmp_path, ctrl_c):
    calls = [0]

    def f(X):
        calls[0] += 1
        if calls[0] == 5:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.2)
        return sphere(X)

    d = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        animat.minimize(f, [(-5, 5)] * 3, generations=400, checkpoint_dir=d, tol_fun=0.0)
    i = animat.inspect(d)
    assert 4 <= i.generation < 400
    r = animat.minimize(sphere, [(-5, 5)] * 3, generations=400, checkpoint_dir=d, tol_fun=0.0)
    assert r.resumed_from == i.generation
    same(r, animat.minimize(sphere, [(-5, 5)] * 3, generations=400, tol_fun=0.0))


def test_a_setting_named_like_an_argument_goes_in_options():
    f = lambda X: ((X - 10.0) ** 2).sum(axis=1)  # noqa: E731
    boxed = animat.minimize(f, [(-1, 1)] * 2, generations=200)
    free = animat.minimize(f, [(-1, 1)] * 2, generations=400, sigma=2.0,
                           options={"bounds": "none"})
    assert np.allclose(boxed.best, 1.0) and np.allclose(free.best, 10.0, atol=1e-3)


def zdt1(X):
    g = 1 + 9 * X[:, 1:].mean(axis=1)
    f1 = X[:, 0]
    return np.stack([f1, g * (1 - np.sqrt(f1 / g))], axis=1)


def test_nsga2_finds_a_front_of_a_two_objective_function(tmp_path):
    kw = dict(algorithm="nsga2", population=40, generations=60, seed=2, reference=[1.1, 1.1])
    r = animat.minimize(zdt1, [(0, 1)] * 6, **kw)
    assert r.best.ndim == 2 and r.best.shape[1] == 6 and len(r.best) >= 5
    assert r.front_scores.shape == (len(r.best), 2)
    assert np.allclose(zdt1(r.best), r.front_scores)
    assert 0.5 < r.best_score < 1.21
    d = tmp_path / "run"
    half = animat.minimize(zdt1, [(0, 1)] * 6, checkpoint_dir=d, checkpoint_every=5,
                           **{**kw, "generations": 30})
    assert half.generations == 30
    again = animat.minimize(zdt1, [(0, 1)] * 6, checkpoint_dir=d, **kw)
    assert again.resumed_from == 30
    same(again, r)
    with pytest.raises(ValueError, match="reference"):
        animat.minimize(zdt1, [(0, 1)] * 6, algorithm="nsga2")
    with pytest.raises(ValueError, match="40x2 array"):
        animat.minimize(lambda X: X[:, 0], [(0, 1)] * 6, **kw)
    with pytest.raises(ValueError, match="40x3 array"):
        animat.minimize(zdt1, [(0, 1)] * 6, **{**kw, "reference": [1.1, 1.1, 1.1]})
    with pytest.raises(animat.ConfigError, match="crossover_rate"):
        animat.minimize(zdt1, [(0, 1)] * 6, **{**kw, "crossover_rate": 2.0})


def test_a_checkpoint_folder_resumes_only_with_its_own_seed_and_bounds(tmp_path):
    def f(X):
        return (X ** 2).sum(axis=1)

    box = [(0.0, 1.0), (0.0, 2.0)]
    d = tmp_path / "run"
    animat.minimize(f, box, algorithm="de", generations=5, seed=1, checkpoint_dir=d)
    with pytest.raises(animat.AnimatError, match="seed 1, not 7"):
        animat.minimize(f, box, algorithm="de", generations=10, seed=7, checkpoint_dir=d)
    with pytest.raises(animat.RunFolderError, match="bounds"):
        animat.minimize(f, [(-10.0, 10.0), (5.0, 9.0)], algorithm="de", generations=10,
                        seed=1, checkpoint_dir=d)
    r = animat.minimize(f, box, algorithm="de", generations=10, seed=1, checkpoint_dir=d)
    assert r.resumed_from == 5 and r.generations == 10


def test_a_folder_of_ones_own_keeps_its_files(tmp_path):
    (tmp_path / ".notes.tmp").write_text("mine")
    (tmp_path / "log.jsonl.tmp").write_text("mine too")
    animat.minimize(lambda X: (X ** 2).sum(axis=1), [(-1.0, 1.0)] * 2, algorithm="de",
                    generations=3, checkpoint_dir=tmp_path)
    assert (tmp_path / ".notes.tmp").read_text() == "mine"
    assert (tmp_path / "log.jsonl.tmp").read_text() == "mine too"


def test_an_argument_the_package_turned_into_a_field_is_named_as_the_argument():
    with pytest.raises(animat.ConfigError, match="argument `length` = 1") as e:
        animat.maximize(lambda X: X.sum(axis=1), genome="bits", length=1, algorithm="ga",
                        generations=2)
    assert e.value.field == "length" and e.value.value == "1"
    # A setting keeps its table's name, as in an experiment file.
    with pytest.raises(animat.ConfigError, match="de.population") as e:
        animat.minimize(lambda X: (X ** 2).sum(axis=1), [(-1.0, 1.0)] * 3, algorithm="de",
                        population=1, generations=2)
    assert e.value.field == "de.population"
