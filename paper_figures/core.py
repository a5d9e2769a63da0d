"""Shared machinery of the figure modules: availability, the run cache, scene values, captions.

DEM data come from :func:`validation.sweep.sweep` with :func:`validation.sweep.dem_runner`
and the cache of the main validation job (default :data:`DEFAULT_CACHE`): a run the
validation already did is read back, never recomputed; a missing run is computed once and
stored there for next time.

Examples
--------
>>> from paper_figures.core import FigureUnavailable, scene_available
>>> scene_available("s1_kink")
True
>>> str(FigureUnavailable("needs scene 'x' (the bonded DEM)"))
"needs scene 'x' (the bonded DEM)"
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import shlex
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from paper_figures.study_folder import STUDY_FOLDER

__all__ = [
    "DEFAULT_CACHE",
    "TIERS",
    "FigureUnavailable",
    "RunLog",
    "scene_available",
    "require_scene",
    "require_module",
    "load_runs",
    "slope_of",
    "gravity_of",
    "total_mass",
    "command_line",
    "check_tier",
]

#: The cache of ``python -m validation --out validation_out`` (relative to the working dir).
DEFAULT_CACHE = Path("validation_out") / ".rockboost_cache"
TIERS = ("fast", "full")
#: Missing runs from which the sweep runs on dask (2 worker processes) instead of in-process.
DASK_MIN_RUNS = 4

#: Scenes of the bonded-particle DEM and the issue that provides them.
BONDED_SCENES = {"s2_zhao2017": "the bonded DEM", "s3_zhao2018": "the bonded DEM", "s4_lin2022": "the bonded DEM"}


class FigureUnavailable(RuntimeError):
    """A figure cannot be made yet (missing scene, module or tool); the message says why.

    The CLI reports it as ``skipped: <message>``; it is never swallowed silently.

    Examples
    --------
    >>> try:
    ...     raise FigureUnavailable("needs scene 's2_zhao2017' (the bonded DEM)")
    ... except FigureUnavailable as exc:
    ...     print(exc)
    needs scene 's2_zhao2017' (the bonded DEM)
    """


def check_tier(tier: str) -> str:
    """Validate ``tier`` ("fast" or "full").

    Examples
    --------
    >>> check_tier("fast")
    'fast'
    """
    if tier not in TIERS:
        raise ValueError(f"tier must be one of {TIERS}; got {tier!r}")
    return tier


def scene_available(name: str) -> bool:
    """True when ``dem.scene_names()`` lists ``name``.

    Examples
    --------
    >>> scene_available("no_such_scene")
    False
    """
    try:
        import dem

        return name in dem.scene_names()
    except Exception:  # pragma: no cover - dem is part of the distribution
        return False


def require_scene(name: str, issue: str | None = None) -> None:
    """Raise :class:`FigureUnavailable` ``"needs scene 'NAME' (issue N)"`` when it is missing.

    Examples
    --------
    >>> require_scene("s1_kink")
    >>> require_scene("no_such_scene", "a test")
    Traceback (most recent call last):
    ...
    paper_figures.core.FigureUnavailable: needs scene 'no_such_scene' (a test)
    """
    if not scene_available(name):
        who = issue or BONDED_SCENES.get(name, "the bonded DEM")
        raise FigureUnavailable(f"needs scene {name!r} ({who})")


def require_module(module: str, names: Sequence[str] = (), issue: str = "the bonded DEM") -> Any:
    """Import ``module`` and check it has ``names``; else :class:`FigureUnavailable`.

    Examples
    --------
    >>> require_module("math", ["sqrt"]).__name__
    'math'
    >>> require_module("dem.no_such_module")
    Traceback (most recent call last):
    ...
    paper_figures.core.FigureUnavailable: needs module dem.no_such_module (the bonded DEM)
    """
    try:
        found = importlib.util.find_spec(module) is not None
    except ModuleNotFoundError:
        found = False
    if not found:
        raise FigureUnavailable(f"needs module {module} ({issue})")
    mod = importlib.import_module(module)
    missing = [n for n in names if not hasattr(mod, n)]
    if missing:
        raise FigureUnavailable(f"needs {module}.{', '.join(missing)} ({issue})")
    return mod



@dataclass
class RunLog:
    """Where each DEM run of a figure came from (for the caption and the CLI line).

    Examples
    --------
    >>> log = RunLog()
    >>> log.add("s1_kink(slope_deg=60.0)", cached=True, seconds=0.5)
    >>> log.summary()
    '1 DEM run (1 from the cache, 0 computed)'
    """

    cache: str = ""
    entries: list[tuple[str, bool, float]] = field(default_factory=list)
    injected: bool = False
    #: runs read from a study folder (``--study``): (label, folder, wall s, resumed — the
    #: wall time is then that of the run's last part); runs the study folder lacks and that
    #: were therefore left out of the figure: labels
    study: list[tuple[str, str, float, bool]] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)

    def add(self, label: str, *, cached: bool, seconds: float) -> None:
        self.entries.append((label, cached, seconds))

    def summary(self) -> str:
        if self.injected:
            return "data injected by the caller"
        n = len(self.entries)
        k = sum(1 for _, c, _ in self.entries if c)
        m = len(self.study)
        if n == 0 and m:
            text = f"{m} DEM run{'s' if m != 1 else ''} from a study folder"
        else:
            text = f"{n} DEM run{'s' if n != 1 else ''} ({k} from the cache, {n - k} computed)"
            if m:
                text += f", {m} from a study folder"
        if self.missing:
            text += f", {len(self.missing)} left out (not in the study folder)"
        return text

    def text(self) -> str:
        """Caption text: every run, whether cached, and the cache folder."""
        if self.injected:
            return "injected by the caller (make(..., data=...)); no DEM run."
        lines = [self.summary() + (f"; cache {self.cache}" if self.entries else "")]
        for label, cached, sec in self.entries:
            lines.append(f"  {label}: {'read from the cache' if cached else 'computed now'} "
                         f"(run wall time {sec:.1f} s)")
        for label, folder, sec, resumed in self.study:
            part = ", last part of a resumed run" if resumed else ""
            lines.append(f"  {label}: read from the study folder {folder} (python -m validation study; "
                         f"run wall time {sec / 60:.1f} min{part})")
        for label in self.missing:
            lines.append(f"  {label}: not in the study folder, left out of this figure")
        return "\n".join(lines)


def load_records(specs: Sequence[Any], cache: Path | str | None, log: RunLog | None = None, *,
                 tier: str = "fast") -> dict[Any, Any]:
    """``RunSpec -> validation.sweep`` record (``ok``, ``payload``, ``seconds``, ``cached``)
    for ``specs``, through the validation sweep and its cache.

    Runs found in ``cache`` are read back; the others are computed by
    ``validation.sweep.sweep(..., dem_runner(), cache)``, which stores them there.  Runs are
    executed in this process (``use_dask=False``) unless at least :data:`DASK_MIN_RUNS` are
    missing (then on a 2-worker dask ``LocalCluster``).  Failed runs are returned as failed
    records (``ok`` False, ``error`` the message); :func:`load_runs` raises on them.

    Examples
    --------
    >>> from validation.core import RunSpec
    >>> import tempfile
    >>> spec = RunSpec("free_fall", {})
    >>> recs = load_records([spec], tempfile.mkdtemp())   # doctest: +SKIP
    >>> recs[spec].ok                                     # doctest: +SKIP
    True
    """
    from validation.sweep import cache_key, dem_runner, sweep

    cache_dir = Path(cache) if cache is not None else DEFAULT_CACHE
    runner = dem_runner()
    missing = 0
    for s in specs:
        key = cache_key(runner.scene_hash(s.scene, dict(s.overrides)), runner.code_version)
        missing += not (cache_dir / key).is_dir()
    use_dask = missing >= DASK_MIN_RUNS
    if missing:
        print(f"    computing {missing} DEM run(s) not in {cache_dir}"
              f"{' on dask (2 workers)' if use_dask else ''} ...", flush=True)
    t0 = time.perf_counter()
    try:
        recs = sweep(list(specs), runner, cache_dir, use_dask=use_dask, progress=False)
    except Exception as exc:  # dask cluster failed to start (e.g. an unguarded __main__ script)
        if not use_dask:
            raise
        print(f"    dask unavailable ({type(exc).__name__}: {exc}); running in this process",
              flush=True)
        recs = sweep(list(specs), runner, cache_dir, use_dask=False, progress=False)
    if missing:
        print(f"    ... done in {time.perf_counter() - t0:.1f} s", flush=True)
    if log is not None:
        for s in specs:
            log.add(s.label(), cached=recs[s].cached, seconds=recs[s].seconds)
        log.cache = str(cache_dir)
    return {s: recs[s] for s in specs}


def load_runs(specs: Sequence[Any], cache: Path | str | None, log: RunLog | None = None, *,
              tier: str = "fast") -> dict[Any, Any]:
    """``RunSpec -> dem.Result`` for ``specs``, through the validation sweep and its cache
    (:func:`load_records`).

    Raises
    ------
    RuntimeError
        When a run fails (its message names the run).

    Examples
    --------
    >>> from validation.core import RunSpec
    >>> import tempfile
    >>> spec = RunSpec("free_fall", {})
    >>> res = load_runs([spec], tempfile.mkdtemp())   # doctest: +SKIP
    >>> "px" in res[spec].series                      # doctest: +SKIP
    True
    """
    recs = load_records(specs, cache, log, tier=tier)
    out = {}
    for s in specs:
        rec = recs[s]
        if not rec.ok:
            raise RuntimeError(f"DEM run {s.label()} failed: {rec.error}")
        out[s] = rec.payload
    return out


def slope_of(result: Any, default: float = math.nan) -> float:
    """Slope angle β (deg) of a run's kink terrain (``default`` for any other terrain).

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> slope_of(kink_result(60.0, n=3))
    60.0
    """
    return float(result.param("terrain__slope_deg", default))


def gravity_of(result: Any) -> float:
    """Gravitational acceleration g (m/s²) of a run's scene (9.81 when not declared).

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> gravity_of(kink_result(60.0, n=3, gravity=1962.0))
    1962.0
    """
    return float(result.param("effects__gravity__g", 9.81))


def total_mass(result: Any) -> float:
    """Mass of all disks (kg) from the first snapshot.

    Examples
    --------
    >>> class R:
    ...     snapshots = [{"mass": np.array([1.0, 2.0])}]
    >>> total_mass(R())
    3.0
    """
    return float(np.sum(result.snapshots[0]["mass"]))


def command_line(name: str, tier: str, cache: Path | str | None, out_dir: Path | str) -> str:
    """The exact command that regenerates one figure (and any DEM run it needs).

    Examples
    --------
    >>> command_line("deposits", "fast", None, "figures_out")
    'python -m paper_figures --out figures_out --tier fast --cache validation_out/.rockboost_cache deposits'
    """
    c = Path(cache) if cache is not None else DEFAULT_CACHE
    study = ["--study", str(STUDY_FOLDER[0])] if tier == "full" and STUDY_FOLDER else []
    return " ".join(shlex.quote(a) for a in
                    ["python", "-m", "paper_figures", "--out", str(out_dir), "--tier", tier,
                     *study, "--cache", str(c), name])


def as_mapping(data: Any) -> Mapping[Any, Any] | None:
    """``data`` when it is a non-empty mapping, else None (helper for ``data=`` injection).

    Examples
    --------
    >>> as_mapping({1: 2}), as_mapping(None)
    ({1: 2}, None)
    """
    return data if isinstance(data, Mapping) and data else None
