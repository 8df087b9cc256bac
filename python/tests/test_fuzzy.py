"""FuzzySystem against fuzzylite's reference outputs shipped in tests/data, and its errors."""

import threading

import numpy as np
import pytest

import animat


def csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def test_the_baselines_controller_agrees_with_fuzzylite(repo):
    peers = repo / "tests" / "data" / "peers"
    fs = animat.FuzzySystem.load(peers / "fuzzy_controller.fll")
    assert fs.inputs == ["in1", "in2", "in3", "in4", "in5"] and fs.outputs == ["out"]
    assert fs.rule_count == 50
    _, x = csv(peers / "fuzzy_inputs_first10000.csv")
    _, expected = csv(peers / "fuzzy_expected_fuzzylite_first1000.csv")
    y = fs.eval(x)
    assert y.shape == (10000, 1) and y.dtype == np.float64
    assert np.abs(y[:1000, 0] - expected[:, 0]).max() < 1e-12


@pytest.mark.parametrize("name", ["two_blocks_mamdani", "two_blocks_tsk"])
def test_two_blocks_agree_with_fuzzylite(repo, name):
    data = repo / "tests" / "data" / "fuzzylite"
    fs = animat.FuzzySystem.load(data / f"{name}.fll")
    header, table = csv(data / f"{name}.csv")
    x = table[:, [header.index(n) for n in fs.inputs]]
    expected = table[:, [header.index(n) for n in fs.outputs]]
    assert np.abs(fs.eval(x) - expected).max() < 1e-9
    # A dict of named columns (other keys ignored), and one case as a 1-D array.
    cols = {n: table[:, header.index(n)] for n in header}
    assert np.array_equal(fs.eval(cols), fs.eval(x))
    assert np.array_equal(fs.eval(x[3]), fs.eval(x)[3])


def test_save_and_load_back_in_every_format(repo, tmp_path):
    fs = animat.FuzzySystem.load(repo / "tests" / "data" / "peers" / "fuzzy_controller.fll")
    x = np.random.default_rng(1).uniform(0, 5, size=(200, 5))
    for ext in ["fis", "fll"]:
        lost = fs.save(tmp_path / f"c.{ext}")
        back = animat.FuzzySystem.load(tmp_path / f"c.{ext}")
        assert isinstance(lost, list)
        if not lost:
            assert np.abs(back.eval(x) - fs.eval(x)).max() < 1e-12
    assert fs.save(tmp_path / "c.fcl") == []
    assert "FUNCTION_BLOCK" in (tmp_path / "c.fcl").read_text()
    assert fs.to_fll().startswith("Engine:")


def test_bad_inputs_raise_python_errors(repo, tmp_path):
    fs = animat.FuzzySystem.load(repo / "tests" / "data" / "peers" / "fuzzy_controller.fll")
    with pytest.raises(ValueError, match="5 inputs"):
        fs.eval(np.zeros((3, 4)))
    with pytest.raises(ValueError, match="2-D"):
        fs.eval(np.zeros((2, 3, 5)))
    x = np.ones((4, 5))
    x[2, 3] = np.nan
    with pytest.raises(ValueError, match="row 3: column `in4`: nan is not a finite number"):
        fs.eval(x)
    with pytest.raises(ValueError, match="no column for input `in5`"):
        fs.eval({"in1": [1.0], "in2": [1.0], "in3": [1.0], "in4": [1.0]})
    with pytest.raises(ValueError):
        fs.eval([["a", "b", "c", "d", "e"]])
    assert fs.eval(np.zeros((0, 5))).shape == (0, 1)
    # Non-contiguous and integer arrays are converted.
    wide = np.ones((6, 10))
    assert np.array_equal(fs.eval(wide[:, ::2]), fs.eval(np.ones((6, 5))))
    assert np.array_equal(fs.eval(np.ones((2, 5), dtype=int)), fs.eval(np.ones((2, 5))))
    with pytest.raises(animat.AnimatError, match="no-such.fll"):
        animat.FuzzySystem.load(tmp_path / "no-such.fll")
    (tmp_path / "bad.fll").write_text("Engine: x\nInputVariable: a\n  range: 1 0\n")
    with pytest.raises(animat.AnimatError):
        animat.FuzzySystem.load(tmp_path / "bad.fll")
    (tmp_path / "c.txt").write_text("")
    with pytest.raises(animat.AnimatError):
        animat.FuzzySystem.load(tmp_path / "c.txt")


def test_threads_evaluating_at_once_agree(repo):
    """Two threads evaluating at once (each without the GIL) give what one gives."""
    fs = animat.FuzzySystem.load(repo / "tests" / "data" / "peers" / "fuzzy_controller.fll")
    x = np.random.default_rng(2).uniform(0, 5, size=(20000, 5))
    alone = fs.eval(x)
    out = [None, None]

    def work(k):
        out[k] = fs.eval(x)

    ts = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert all(np.array_equal(o, alone) for o in out)


@pytest.mark.parametrize(
    "path",
    [
        "fuzzylite/two_blocks_mamdani.fll",
        "fuzzylite/two_blocks_tsk.fll",
        "peers/fuzzy_controller.fll",
        "fuzzylite/lang/option_lock_previous.fll",
    ],
)
def test_threads_give_the_one_engine_result(repo, path):
    fs = animat.FuzzySystem.load(repo / "tests" / "data" / path)
    x = np.random.default_rng(3).uniform(-1, 11, size=(9000, len(fs.inputs)))
    one = fs.eval(x)
    np.testing.assert_array_equal(fs.eval(x, threads=2), one)
    np.testing.assert_array_equal(fs.eval(x, threads=0), one)
    with pytest.raises(animat.AnimatError, match="threads"):
        fs.eval(x, threads=5000)
