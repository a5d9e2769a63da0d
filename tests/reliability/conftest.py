"""Shared pieces of the reliability suites: a tiny scene, subprocess helpers, the tally.

The tally counts what the fuzzing suites drew, refused and ran; it is printed at the end of
the pytest session (``reliability tally``) so that a run of the suites states its figures.
"""

from __future__ import annotations

import collections
import copy
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

#: inputs drawn / refused (SceneError) / run to completion / stopped by a guard, per suite
TALLY: dict[str, collections.Counter[str]] = collections.defaultdict(collections.Counter)

#: three disks above a floor, with gravity, contacts and the terrain (one kernel)
TINY: dict[str, Any] = {
    "scene": {"name": "tiny", "thickness": 0.1},
    "terrain": {"generator": "polyline", "points": [[-1.0, 0.0], [1.0, 0.0]], "tag": "floor"},
    "particles": {"ball": {"generator": "list", "x": [-0.2, 0.0, 0.2], "y": [0.1, 0.3, 0.1],
                           "radius": 0.05, "density": 2650.0, "vx": [0.5, 0.0, -0.5]}},
    "effects": {"gravity": {}, "contact": {"stiffness": 1e5, "restitution": 0.5},
                "terrain": {"stiffness": 1e5, "restitution": 0.5, "friction": 0.0}},
    "run": {"duration": 0.2, "dt": "auto", "safety": 0.05, "output_interval": 0.01,
            "max_steps": 3000},
}


def tiny(**changes: Any) -> dict[str, Any]:
    """A copy of :data:`TINY` with ``section.key`` paths set (``run.duration=0.1``)."""
    t = copy.deepcopy(TINY)
    for path, value in changes.items():
        keys = path.split(".")
        cur = t
        for k in keys[:-1]:
            cur = cur.setdefault(k, {})
        cur[keys[-1]] = value
    return t


def write_toml(table: dict[str, Any], path: Path) -> Path:
    """Write a scene table as TOML (the few value types the scenes use)."""

    def val(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return repr(v)

    lines: list[str] = []

    def table_out(name: str, t: dict[str, Any]) -> None:
        scalars = {k: v for k, v in t.items() if not isinstance(v, dict)}
        subs = {k: v for k, v in t.items() if isinstance(v, dict)}
        if scalars or not subs:
            lines.append(f"[{name}]")
            lines.extend(f"{k} = {val(v)}" for k, v in scalars.items())
        for k, v in subs.items():
            table_out(f"{name}.{k}", v)

    for name, t in table.items():
        table_out(name, t)
    path.write_text("\n".join(lines) + "\n")
    return path


def one_line(text: str) -> bool:
    """True when ``text`` is one non-empty line without a traceback."""
    text = text.strip()
    return bool(text) and "\n" not in text and "Traceback" not in text


def run_cli(*args: str, cwd: Path | None = None, env: dict[str, str] | None = None,
            timeout: float = 240) -> subprocess.CompletedProcess[str]:
    """``python -m <args>`` in a subprocess; returns its completed process."""
    e = {**os.environ, **(env or {})}
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True,
                          cwd=cwd, env=e, timeout=timeout, check=False)


def pytest_terminal_summary(terminalreporter: Any) -> None:
    """Print the tally of the fuzzing suites."""
    if not TALLY:
        return
    terminalreporter.section("reliability tally")
    for suite, c in sorted(TALLY.items()):
        terminalreporter.write_line(
            f"{suite}: drawn {c['drawn']}, refused {c['refused']}, ran {c['ran']}, "
            f"stopped by a guard {c['guard']}, loaded only {c['loaded']}")


@pytest.fixture(scope="session")
def warm_kernel() -> None:
    """Compile the tiny scene's kernel once (later runs load it from the cache)."""
    import dem

    dem.run(dem.load_scene(tiny(**{"run.duration": 0.01})), progress=False)
