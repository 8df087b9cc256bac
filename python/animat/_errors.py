"""The exceptions animat raises: one base class, and a subclass per kind of failure."""

from __future__ import annotations

from typing import Optional


class AnimatError(Exception):
    """Anything animat refuses or fails at; the text is the command line's (without
    ``error:``), with one ``caused by:`` line per underlying error."""


class ConfigError(AnimatError):
    """An invalid experiment file, setting or parameter.

    Attributes ``file`` (the file as messages name it, ``settings`` for a function's
    settings), ``field`` (a dotted path such as ``ga.population``), ``line`` (the field's line
    in the file) and ``value`` (the offending value as written), each ``None`` when unknown.
    """

    file: Optional[str] = None
    field: Optional[str] = None
    line: Optional[int] = None
    value: Optional[str] = None


class CheckpointError(AnimatError):
    """A checkpoint was refused (damaged, of another kind) or belongs to another run."""


class RunFolderError(AnimatError):
    """A run folder cannot be used: it already holds a run, or is missing or unreadable."""
