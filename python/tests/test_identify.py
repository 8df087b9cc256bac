"""identify: a TSK model from numpy arrays, as `animat identify` finds it from the CSV files."""

import numpy as np
import pytest

import animat


def mackey_glass(repo, name):
    a = np.loadtxt(repo / "tests" / "data" / "tsk" / f"mg_{name}.csv", delimiter=",",
                   skiprows=1)
    return a[:, :4], a[:, 4]


def test_mackey_glass_is_identified_and_predicts(repo, tmp_path):
    X, y = mackey_glass(repo, "train")
    Xc, yc = mackey_glass(repo, "check")
    m = animat.identify(X, y, Xc, yc, epochs=5, out=tmp_path / "run")
    assert m.inputs == ["x1", "x2", "x3", "x4"] and m.outputs == ["y1"]
    assert len(m.rules) >= 1 and 1 <= m.epoch <= m.epochs == 5
    assert m.train["rmse"][0] < 0.05 and m.check["rmse"][0] < 0.05
    p = m.predict(Xc)
    assert p.shape == (len(Xc),)
    assert np.sqrt(np.mean((p - yc) ** 2)) == pytest.approx(m.check["rmse"][0], rel=1e-9)
    m.save(tmp_path / "m.fis")
    fs = animat.FuzzySystem.load(tmp_path / "m.fis")
    assert np.abs(fs.eval(Xc)[:, 0] - p).max() < 1e-9
    assert (tmp_path / "run" / "model.fis").is_file()
    assert animat.inspect(tmp_path / "run").kind == "tsk-identify"


def test_without_a_folder_nothing_is_kept_and_a_grid_works(repo):
    X, y = mackey_glass(repo, "train")
    m = animat.identify(X[:, :2], y, grid=2, epochs=2)
    assert m.folder is None and m.check is None
    assert len(m.rules) == 4
    assert m.predict(X[:5, :2]).shape == (5,)


def test_bad_data_and_options(repo):
    X, y = mackey_glass(repo, "train")
    with pytest.raises(ValueError, match="rows"):
        animat.identify(X, y[:-1])
    bad = X.copy()
    bad[3, 1] = np.inf
    with pytest.raises(ValueError, match="row 4, column 2"):
        animat.identify(bad, y)
    with pytest.raises(ValueError, match="both"):
        animat.identify(X, y, X_check=X)
    with pytest.raises(ValueError, match="columns"):
        animat.identify(X, y, X[:, :2], y)
    with pytest.raises(animat.ConfigError, match="mf"):
        animat.identify(X, y, mf="triangle")
    with pytest.raises(ValueError):
        animat.identify(X, y, epochs=0)
    with pytest.raises(animat.AnimatError):
        animat.identify(X, y, radius=-1.0)
    m = animat.identify(X, y, epochs=1)
    with pytest.raises(ValueError, match="columns"):
        m.predict(X[:, :3])


def test_an_occupied_folder_is_refused_before_its_data_are_touched(repo, tmp_path):
    X, y = mackey_glass(repo, "train")
    animat.identify(X, y, epochs=2, out=tmp_path / "run")
    data = (tmp_path / "run" / "data" / "train.csv").read_bytes()
    with pytest.raises(animat.RunFolderError, match="already holds a run"):
        animat.identify(X[:100] * 2.0, y[:100], epochs=2, out=tmp_path / "run")
    assert (tmp_path / "run" / "data" / "train.csv").read_bytes() == data
