"""The Python page's DEAP-to-animat example runs and does what the page says."""

import re

import numpy as np


def test_the_onemax_translation_runs(repo, capsys):
    text = (repo / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    (code,) = [b for b in blocks if "animat.maximize" in b and 'genome="bits"' in b]
    scope: dict = {}
    exec(compile(code, "docs/python.md", "exec"), scope)
    r = scope["r"]
    assert r.best.shape == (100,) and r.best_score == r.best.sum()
    assert r.generations == 40 and r.evaluations == 300 * 41
    assert capsys.readouterr().out.startswith(str(r.best_score))
    assert np.isin(r.best, [0, 1]).all()
