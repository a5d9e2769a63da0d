"""Fake cheap runners for testing the sweep and the CLI without the DEM (importable by workers).

:func:`fake_runner` returns a :class:`~validation.sweep.Runner` whose runs are instantaneous,
whose payload is a small dict, and which counts its calls with marker files in a folder (so
calls made in dask worker processes are counted too).  ``fail_after=k`` makes every call after
the k-th raise — a stand-in for a sweep that is killed part-way.

Examples
--------
>>> import tempfile
>>> from validation.core import RunSpec
>>> from validation.sweep import sweep
>>> calls = tempfile.mkdtemp()
>>> r = fake_runner(calls)
>>> recs = sweep([RunSpec("fake", {"x": 2.0})], r, tempfile.mkdtemp(), use_dask=False, progress=False)
>>> next(iter(recs.values())).payload["value"], count_calls(calls)
(4.0, 1)
"""

from __future__ import annotations

import hashlib
import json
import os
import time
import uuid
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from validation.sweep import Runner

__all__ = ["FakeRun", "count_calls", "fake_runner", "fake_scene_hash"]


def fake_scene_hash(scene: str, overrides: Mapping[str, Any]) -> str:
    """Content hash of (scene, overrides) — stands in for ``Scene.content_hash()``.

    Examples
    --------
    >>> fake_scene_hash("a", {"x": 1}) == fake_scene_hash("a", {"x": 1})
    True
    """
    text = json.dumps({"scene": scene, "overrides": dict(overrides)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class FakeRun:
    """The run function of :func:`fake_runner` (a picklable callable).

    Examples
    --------
    >>> import tempfile
    >>> FakeRun(tempfile.mkdtemp())("s", {"x": 3.0})["value"]
    9.0
    """

    calls_dir: str
    fail_after: int | None = None
    sleep_s: float = 0.0

    def __call__(self, scene: str, overrides: Mapping[str, Any]) -> dict[str, Any]:
        d = Path(self.calls_dir)
        d.mkdir(parents=True, exist_ok=True)
        if self.fail_after is not None and count_calls(d) >= self.fail_after:
            raise RuntimeError(f"simulated crash after {self.fail_after} runs")
        (d / f"call-{os.getpid()}-{uuid.uuid4().hex}").write_text(json.dumps({"scene": scene, **dict(overrides)}))
        if self.sleep_s:
            time.sleep(self.sleep_s)
        x = float(overrides.get("x", 1.0))
        return {"scene": scene, "overrides": dict(overrides), "value": x * x, "pid": os.getpid()}


def count_calls(calls_dir: str | os.PathLike[str]) -> int:
    """Number of runs a :class:`FakeRun` has executed (marker files in ``calls_dir``).

    Examples
    --------
    >>> import tempfile
    >>> count_calls(tempfile.mkdtemp())
    0
    """
    d = Path(calls_dir)
    return len(list(d.glob("call-*"))) if d.is_dir() else 0


def fake_runner(calls_dir: str | os.PathLike[str], *, fail_after: int | None = None, sleep_s: float = 0.0,
                code_version: str = "fake-1") -> Runner:
    """A cheap fake :class:`~validation.sweep.Runner` (payload ``{"value": x**2, ...}``).

    Parameters
    ----------
    calls_dir : path
        Folder where each executed run leaves a marker file.
    fail_after : int, optional
        Raise ``RuntimeError`` in every run once this many runs have executed.
    sleep_s : float
        Seconds each run sleeps (to make runs "in flight" observable).
    code_version : str
        Part of the cache key.

    Examples
    --------
    >>> import tempfile
    >>> fake_runner(tempfile.mkdtemp()).name
    'fake'
    """
    return Runner(run=FakeRun(str(calls_dir), fail_after, sleep_s), scene_hash=fake_scene_hash,
                  code_version=code_version, name="fake")
