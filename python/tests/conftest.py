"""Shared paths: the repository's experiments and test data."""

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def repo() -> Path:
    return REPO


@pytest.fixture
def onemax(tmp_path: Path) -> Path:
    """A short OneMax experiment (the shipped one, 6 generations, checkpoints every 2)."""
    text = (REPO / "experiments" / "onemax.toml").read_text()
    text = text.replace("generations = 200", "generations = 6")
    text = text.replace("max_overhead = 0.015", "every_generations = 2")
    p = tmp_path / "onemax.toml"
    p.write_text(text)
    return p
