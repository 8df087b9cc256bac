"""Experiments from Python: run, resume, inspect, read_log, and their errors."""

import os

import pytest

import animat


def test_run_inspect_read_log_and_resume_equal_the_uninterrupted_run(onemax, tmp_path):
    r = animat.run(onemax, out=tmp_path / "a", generations=4)
    assert (r.generation, r.stopped, r.evaluations) == (4, "generations", 100 + 4 * 99)
    assert r.folder == str(tmp_path / "a")
    i = animat.inspect(tmp_path / "a")
    assert (i.kind, i.generation, i.digest, i.decoded) == ("onemax", 4, r.digest, True)
    assert i.best_score == r.best_score
    log = animat.read_log(tmp_path / "a")
    assert [row["generation"] for row in log] == [0, 1, 2, 3, 4]
    assert log[-1]["best_so_far"] == r.best_score
    more = animat.resume(tmp_path / "a", generations=6)
    assert (more.resumed_from, more.generation) == (4, 6)
    whole = animat.run(onemax, out=tmp_path / "b")
    assert whole.digest == more.digest
    assert len(animat.read_log(tmp_path / "a")) == 7


def test_seed_and_threads(onemax, tmp_path):
    one = animat.run(onemax, out=tmp_path / "1", seed=5, threads=1)
    two = animat.run(onemax, out=tmp_path / "2", seed=5, threads=2)
    other = animat.run(onemax, out=tmp_path / "3", seed=6)
    assert one.digest == two.digest != other.digest


def test_read_log_as_frame(onemax, tmp_path):
    animat.run(onemax, out=tmp_path / "a")
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pandas"):
            animat.read_log(tmp_path / "a", as_frame=True)
    else:
        df = animat.read_log(tmp_path / "a", as_frame=True)
        assert list(df["generation"]) == list(range(7))


def test_an_occupied_folder_is_a_run_folder_error_with_the_command_lines_text(onemax, tmp_path):
    animat.run(onemax, out=tmp_path / "a")
    with pytest.raises(animat.RunFolderError) as e:
        animat.run(onemax, out=tmp_path / "a")
    d = tmp_path / "a"
    assert str(e.value) == (
        f"{d} already holds a run; continue it with `animat resume {d}` or choose another --out"
    )
    assert isinstance(e.value, animat.AnimatError)


def test_a_bad_experiment_is_a_config_error_with_its_place(onemax, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(onemax.read_text().replace("population = 100", "population = 0"))
    with pytest.raises(animat.ConfigError) as e:
        animat.run(bad, out=tmp_path / "x")
    assert e.value.file == str(bad)
    assert e.value.field == "ga.population"
    assert e.value.value == "0"
    assert e.value.line == bad.read_text().splitlines().index("population = 0") + 1
    assert str(e.value).startswith(f"{bad}: ")
    assert not (tmp_path / "x").exists()


def test_missing_files_and_folders(tmp_path):
    with pytest.raises(animat.AnimatError, match="no-such.toml"):
        animat.run(tmp_path / "no-such.toml", out=tmp_path / "x")
    with pytest.raises(animat.RunFolderError):
        animat.resume(tmp_path / "nothing")
    with pytest.raises(animat.AnimatError):
        animat.inspect(tmp_path / "nothing")
    with pytest.raises(animat.RunFolderError):
        animat.read_log(tmp_path / "nothing")
    os.mkdir(tmp_path / "empty")
    with pytest.raises(animat.RunFolderError, match="no log"):
        animat.read_log(tmp_path / "empty")


def test_bad_arguments_are_python_errors_not_panics(onemax, tmp_path):
    with pytest.raises(TypeError):
        animat.run(3)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        animat.run(onemax, out=tmp_path / "a", generations=-1)
    with pytest.raises(TypeError):
        animat.run(onemax, out=tmp_path / "a", seed=1.5)  # type: ignore[arg-type]
    with pytest.raises(animat.AnimatError, match="--threads 1000000: at most 1024"):
        animat.run(onemax, out=tmp_path / "a", threads=10**6)
    with pytest.raises(animat.AnimatError, match="generations"):
        animat.run(onemax, out=tmp_path / "b", generations=10**18)


def test_a_damaged_checkpoint_is_skipped_and_a_resume_still_equals(onemax, tmp_path):
    animat.run(onemax, out=tmp_path / "a", generations=4)
    ckpts = sorted((tmp_path / "a" / "checkpoints").glob("*.bin"))
    newest = ckpts[-1]
    newest.write_bytes(newest.read_bytes()[:-7] + b"garbage")
    i = animat.inspect(tmp_path / "a")
    assert i.generation < 4 and i.skipped
    r = animat.resume(tmp_path / "a", generations=6)
    assert r.skipped and r.resumed_from == i.generation
    assert r.digest == animat.run(onemax, out=tmp_path / "b").digest
    with pytest.raises(animat.CheckpointError):
        animat.inspect(newest.with_suffix(".bin.damaged"))


def test_a_torn_log_line_is_named_by_its_number(onemax, tmp_path):
    animat.run(onemax, out=tmp_path / "a")
    log = tmp_path / "a" / "log.jsonl"
    lines = log.read_text().splitlines()
    lines[3] = lines[3][: len(lines[3]) // 2]
    log.write_text("\n".join(lines) + "\n")
    with pytest.raises(animat.RunFolderError, match="line 4"):
        animat.read_log(tmp_path / "a")
