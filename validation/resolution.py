"""Resolution series of a scene family: the same body at several disk sizes × seeds.

A scene's bonded blocks (``[particles.<set>]`` with ``generator = "bonded_block"``) keep
their length and height while their disk radii ``r_min``, ``r_max`` are multiplied by a
size factor ``f``: ``f = 1`` is the scene as shipped, ``f = 1/6.5`` the ``*_study`` radii of
S2/S3.  :func:`resolution_runs` yields one :class:`~validation.core.RunSpec` per (size,
seed) — its overrides set the radii and ``seed`` (the packing's random draw) on top of the
caller's overrides (e.g. ``slope_deg``, a ``run__stop`` rule) — and
:func:`resolution_study` runs them with the cached sweep runner
(:func:`validation.sweep.sweep`), measures an observable on each result and extrapolates
it to zero disk size (:func:`dem.observables.convergence.extrapolate`: ``q0 + C h^p``, the
seed spread propagated by a parametric bootstrap, the model uncertainty against a
first-order fit).

The disk size ``h`` of a resolution is the mean radius ``f (r_min + r_max) / 2`` of the
first scaled set (m).  Cost grows about as ``f^-3`` for a fixed contact stiffness (disks
``∝ f^-2``, time step ``∝ f``): a stop rule that ends a boost-only run after the impact
(``run__stop = {"rule": "settled", "series": "boost", ...}``, :mod:`dem.stop_rules`)
keeps the finer sizes affordable.

Examples
--------
>>> runs = resolution_runs("s2_zhao2017", [1.0, 0.8, 0.6], seeds=[1, 2, 3],
...                        overrides={"slope_deg": 70.0})
>>> len(runs), runs[1].factor, runs[1].seed, round(runs[1].h * 1e3, 3)
(9, 1.0, 2, 1.5)
>>> sorted(runs[3].spec.overrides)
['particles__block__r_max', 'particles__block__r_min', 'seed', 'slope_deg']
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dem.observables.convergence import Extrapolation, extrapolate
from validation.core import RunSpec

__all__ = ["ResolutionRun", "ResolutionStudy", "resolution_runs", "resolution_study",
           "size_overrides"]


@dataclass(frozen=True)
class ResolutionRun:
    """One run of a resolution series.

    Attributes
    ----------
    factor : float
        Radius factor against the scene as shipped.
    seed : int
        ``run.seed`` (the packing's random draw).
    h : float
        Mean disk radius of the run (m).
    spec : RunSpec
        What the sweep runs (``dem.load_scene(spec.scene, **spec.overrides)``).
    """

    factor: float
    seed: int
    h: float
    spec: RunSpec


def size_overrides(scene: str, factor: float,
                   overrides: Mapping[str, Any] | None = None) -> tuple[dict[str, float], float]:
    """The overrides that scale a scene's bonded-block radii by ``factor``, and the mean
    disk radius (m) they give.

    Raises :class:`ValueError` (one line) for a factor that is not > 0 or a scene without a
    bonded block to scale.

    Examples
    --------
    >>> ov, h = size_overrides("slide_and_stop", 0.5)
    >>> ov, round(h, 4)
    ({'particles__block__r_min': 0.01, 'particles__block__r_max': 0.0166}, 0.0133)
    """
    import dem

    if not (isinstance(factor, int | float) and np.isfinite(factor) and factor > 0):
        raise ValueError(f"size factor {factor!r}: expected a number > 0")
    table = dem.load_scene(scene, **dict(overrides or {})).to_dict()
    out: dict[str, float] = {}
    h = None
    for name, pset in (table.get("particles") or {}).items():
        if pset.get("generator") != "bonded_block":
            continue
        for key in ("r_min", "r_max"):
            out[f"particles__{name}__{key}"] = float(pset[key]) * float(factor)
        if h is None:
            h = 0.5 * (float(pset["r_min"]) + float(pset["r_max"])) * float(factor)
    if h is None:
        raise ValueError(f"scene {scene!r} has no bonded_block particle set whose radii a "
                         "resolution series could scale (the other generators fix their "
                         "disk count or radius list)")
    return out, h


def resolution_runs(scene: str, factors: Sequence[float], seeds: Sequence[int],
                    overrides: Mapping[str, Any] | None = None) -> list[ResolutionRun]:
    """One run per (size factor, seed), in that order.

    Parameters
    ----------
    scene : str
        Scene name or path (``dem.load_scene``).
    factors : sequence of float
        Radius factors (> 0, distinct; ≥ 3 for an extrapolation with a fitted order).
    seeds : sequence of int
        Packing seeds (distinct), the same at every size.
    overrides : mapping, optional
        Overrides common to all runs (JSON-able), e.g. ``{"slope_deg": 70.0}``.

    Examples
    --------
    >>> [r.factor for r in resolution_runs("slide_and_stop", [1.0, 0.5], [1])]
    [1.0, 0.5]
    """
    if len(set(factors)) != len(factors) or not factors:
        raise ValueError(f"factors = {list(factors)!r}: give distinct size factors")
    if (not seeds or len(set(seeds)) != len(seeds)
            or not all(isinstance(s, int | np.integer) and s >= 0 for s in seeds)):
        raise ValueError(f"seeds = {list(seeds)!r}: give distinct integer seeds >= 0")
    base = dict(overrides or {})
    runs = []
    for f in factors:
        sized, h = size_overrides(scene, f, base)
        for s in seeds:
            runs.append(ResolutionRun(float(f), int(s), h,
                                      RunSpec(scene, {**base, **sized, "seed": int(s)})))
    return runs


@dataclass
class ResolutionStudy:
    """A measured resolution series and its extrapolation.

    Attributes
    ----------
    runs : list of ResolutionRun
    values : ndarray, shape (n_sizes, n_seeds)
        The observable of each run (rows in the order of the factors).
    extrapolation : Extrapolation
        ``q0 ± uncertainty`` at zero disk size (:func:`dem.observables.convergence.extrapolate`).
    run_seconds : ndarray, shape (n_sizes, n_seeds)
        Wall time of each run (s; a cached run keeps the time it took when it ran).
    wall_s : float
        Wall time of this call (s).
    cached : int
        Runs found in the cache.
    """

    runs: list[ResolutionRun]
    values: np.ndarray
    extrapolation: Extrapolation
    run_seconds: np.ndarray
    wall_s: float
    cached: int = 0
    factors: list[float] = field(default_factory=list)

    def table_rows(self) -> list[dict[str, Any]]:
        """One row per size: factor, h (mm), seeds, mean, std, sem, run seconds."""
        st = self.extrapolation.sizes
        return [{"factor": f, "h_mm": float(1e3 * st.h[i]), "seeds": int(st.n[i]),
                 "mean": float(st.mean[i]), "std": float(st.std[i]), "sem": float(st.sem[i]),
                 "run_s": float(np.sum(self.run_seconds[i]))}
                for i, f in enumerate(self.factors)]


def resolution_study(scene: str, factors: Sequence[float], seeds: Sequence[int],
                     measure: Callable[[Any], float], cache_dir: str | Path, *,
                     overrides: Mapping[str, Any] | None = None, p: float | None = None,
                     p_ref: float = 1.0, n_boot: int = 4000, use_dask: bool = True,
                     scheduler: str | None = None, n_workers: int = 2,
                     progress: bool = False) -> ResolutionStudy:
    """Run a resolution series (cached sweep) and extrapolate ``measure`` to zero disk size.

    Parameters
    ----------
    scene, factors, seeds, overrides
        As :func:`resolution_runs`.
    measure : callable
        ``measure(result) -> float`` on each ``dem.Result``, e.g.
        ``lambda r: r.momentum_boost()``.
    cache_dir : path
        The sweep's cache (finished runs are reused).
    p, p_ref, n_boot
        As :func:`dem.observables.convergence.extrapolate`.
    use_dask, scheduler, n_workers, progress
        As :func:`validation.sweep.sweep`.

    Raises
    ------
    RuntimeError
        When a run failed (the message names it).

    Examples
    --------
    The block mass (from its momentum at launch, U = 2 m/s) of slide_and_stop at three
    disk sizes × two packings, ten steps each: finer disks fill the block's edges better.

    >>> import tempfile
    >>> st = resolution_study("slide_and_stop", [1.0, 0.8, 0.6], [1, 2],
    ...                       lambda r: float(r.series["px"][0]) / 2.0, tempfile.mkdtemp(),
    ...                       overrides={"n_steps": 10}, use_dask=False)
    >>> st.values.shape, bool(st.extrapolation.q0 > st.values.max()), st.cached
    ((3, 2), True, 0)
    """
    from validation.sweep import dem_runner, sweep

    t0 = time.perf_counter()
    runs = resolution_runs(scene, factors, seeds, overrides)
    recs = sweep([r.spec for r in runs], dem_runner(), cache_dir, use_dask=use_dask,
                 scheduler=scheduler, n_workers=n_workers, progress=progress)
    failed = [r for r in runs if not recs[r.spec].ok]
    if failed:
        raise RuntimeError(f"run {failed[0].spec.label()} failed: {recs[failed[0].spec].error}")
    shape = (len(factors), len(seeds))
    values = np.array([float(measure(recs[r.spec].payload)) for r in runs]).reshape(shape)
    secs = np.array([recs[r.spec].seconds for r in runs]).reshape(shape)
    h = [runs[i * len(seeds)].h for i in range(len(factors))]
    ext = extrapolate(h, list(values), p=p, p_ref=p_ref, n_boot=n_boot)
    return ResolutionStudy(runs=runs, values=values, extrapolation=ext, run_seconds=secs,
                           wall_s=time.perf_counter() - t0,
                           cached=sum(recs[r.spec].cached for r in runs),
                           factors=[float(f) for f in factors])
