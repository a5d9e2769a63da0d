"""Accuracy versus cost: measured error against a reference versus wall time on this machine.

A *study* (:class:`CostStudy`) produces one series of :class:`CostPoint` (method, setting,
error, seconds).  The analytic studies time :func:`boost.lab_frame_boost_ratio` with
``method="quad"`` at several tolerances and ``method="mc"`` at several sample counts, against
``method="exact"``.  The report gets a table (:func:`table_rows`), a log-log figure
(:func:`pareto_plot`) and one sentence per method naming the cheapest setting that reaches
10 %, 1 % and 0.1 % error (:func:`summary_sentences`).  The figure has one panel per
method family (:func:`draw_panels`).

**Adding DEM series** (particles per block, dt safety factor, stiffness): append a
:class:`CostStudy` to :data:`STUDIES` (or pass ``studies=`` to :func:`run_studies`) with

* ``runs(tier) -> list[RunSpec]`` — the DEM runs (executed and cached by the sweep with the
  cases' runs; shared runs are run once), and
* ``measure(results, tier) -> list[CostPoint]`` — ``results[spec]`` is a
  :class:`validation.sweep.RunRecord`: ``.payload`` the ``dem.Result``, ``.seconds`` the run's
  wall time (from the cache metadata, so cached runs keep their original cost); the cost of a
  DEM point is :func:`stepping_seconds`, the run's stepping time without the kernel build
  and its one-off Numba compilation.  Error is
  against the finest run or an exact value; say which in ``CostPoint.reference``.

:data:`DEM_BURST_STUDY` is such a series (burst scene, particles per block vs the exact
lab-frame/sector value), declared with the DEM engine requirement.
"""

from __future__ import annotations

import inspect
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from validation.core import Requirement, RunSpec, fmt

__all__ = [
    "CostPoint",
    "CostStudy",
    "DEM_BURST_DT_STUDY",
    "DEM_BURST_STIFFNESS_STUDY",
    "DEM_BURST_STUDY",
    "STUDIES",
    "StudyResult",
    "cheapest",
    "draw_panels",
    "family",
    "pareto_plot",
    "run_studies",
    "summary_sentences",
    "table_rows",
]

TARGETS: tuple[float, ...] = (0.1, 0.01, 0.001)

# Lab-frame test batch: beta in degrees, v and U in m/s, eps.
SLOPES_DEG = np.linspace(45.0, 85.0, 9)
EJECTION_SPEED, IMPACT_SPEED, RESTITUTION = 20.0, 20.0, 0.3


@dataclass
class CostPoint:
    """One measured (error, cost) point.

    Attributes
    ----------
    method : str
        Series label, e.g. ``"lab-frame quad"``.
    setting : str
        Human-readable setting, e.g. ``"tol=1e-06"``.
    param : float
        The numeric setting (for sorting/plot labels).
    error : float
        Relative error against ``reference`` (dimensionless).
    seconds : float
        Wall time per evaluation (s).
    reference : str
        What the error is measured against.

    Examples
    --------
    >>> CostPoint("m", "n=10", 10, 0.1, 1e-3).error
    0.1
    """

    method: str
    setting: str
    param: float
    error: float
    seconds: float
    reference: str = "exact value"


def _no_runs(tier: str) -> list[RunSpec]:
    return []


@dataclass(frozen=True)
class CostStudy:
    """A series of the accuracy-cost study.

    Parameters
    ----------
    name : str
        Series label.
    describe : str
        One sentence: what is varied, what the reference is, how time is measured.
    measure : callable
        ``measure(results, tier) -> list[CostPoint]``.
    runs : callable
        ``runs(tier) -> list[RunSpec]`` (DEM series; default none).
    requires : tuple of Requirement

    Examples
    --------
    >>> s = CostStudy("demo", "d.", lambda r, t: [CostPoint("demo", "x", 1, 0.5, 1.0)])
    >>> s.measure({}, "fast")[0].error
    0.5
    """

    name: str
    describe: str
    measure: Callable[[Mapping[RunSpec, Any], str], list[CostPoint]]
    runs: Callable[[str], list[RunSpec]] = _no_runs
    requires: tuple[Requirement, ...] = ()


@dataclass
class StudyResult:
    """Points of one study, or the reason it produced none.

    Examples
    --------
    >>> StudyResult("demo", "d.", [], "error: boom").ok
    False
    """

    name: str
    describe: str
    points: list[CostPoint] = field(default_factory=list)
    problem: str | None = None
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        """True when the study produced points.

        Examples
        --------
        >>> StudyResult("demo", "d.", [CostPoint("demo", "x", 1, 0.5, 1.0)]).ok
        True
        """
        return self.problem is None and bool(self.points)


# --------------------------------------------------------------------------------------------
# Timing helpers and the analytic lab-frame studies
# --------------------------------------------------------------------------------------------
def time_per_call(fn: Callable[[], Any], *, min_total_s: float = 0.05, max_repeats: int = 50) -> float:
    """Best wall time of ``fn()`` over repeats (s); repeats until ``min_total_s`` has been spent.

    Examples
    --------
    >>> time_per_call(lambda: sum(range(100))) > 0
    True
    """
    best, total, n = math.inf, 0.0, 0
    while n < max_repeats and (total < min_total_s or n < 3):
        t0 = time.perf_counter()
        fn()
        dt = time.perf_counter() - t0
        best, total, n = min(best, dt), total + dt, n + 1
    return best


def _kw(fn: Callable[..., Any], candidates: Sequence[str], what: str) -> str:
    params = inspect.signature(fn).parameters
    for c in candidates:
        if c in params:
            return c
    raise TypeError(
        f"boost.lab_frame_boost_ratio has no {what} keyword (looked for {list(candidates)}); "
        f"its signature is {inspect.signature(fn)}"
    )


QUAD_TOL_KW = ("rtol", "tol", "epsrel", "quad_tol")
MC_N_KW = ("n_samples", "samples", "n_mc", "n")
MC_RNG_KW = ("rng", "seed", "random_state")
QUAD_TOLS = {"fast": (1e-2, 1e-3, 1e-4, 1e-6, 1e-8, 1e-10), "full": (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-8, 1e-10, 1e-12)}
MC_SAMPLES = {"fast": (100, 1_000, 10_000, 100_000, 1_000_000), "full": (100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000)}
MC_SEEDS = {"fast": 3, "full": 8}


def _exact() -> np.ndarray:
    import boost

    return np.asarray(
        boost.lab_frame_boost_ratio(SLOPES_DEG, EJECTION_SPEED, IMPACT_SPEED, restitution=RESTITUTION,
                                    method="exact"), float)


def _rel_err(approx: Any, exact: np.ndarray) -> float:
    a = np.asarray(approx, float)
    return float(np.max(np.abs(a - exact) / np.abs(exact)))


def measure_quad(results: Mapping[RunSpec, Any], tier: str) -> list[CostPoint]:
    """Lab-frame model by adaptive quadrature at several tolerances vs ``method="exact"``.

    Error: max over the batch of angles of |quad/exact − 1|; time per evaluation: best of
    repeated batch calls divided by the batch size.

    Examples
    --------
    >>> pts = measure_quad({}, "fast")
    >>> pts[0].method, all(p.error < 1e-6 for p in pts)
    ('lab-frame exact', True)
    """
    import boost

    fn = boost.lab_frame_boost_ratio
    kw = _kw(fn, QUAD_TOL_KW, "quadrature-tolerance")
    exact = _exact()
    ref = f"method='exact' at {len(SLOPES_DEG)} angles"
    pts = [CostPoint("lab-frame exact", "closed form", 0.0, 0.0,
                     time_per_call(_exact) / len(SLOPES_DEG), "itself (the reference)")]
    for tol in QUAD_TOLS[tier]:
        def call(tol: float = tol) -> Any:
            return fn(SLOPES_DEG, EJECTION_SPEED, IMPACT_SPEED, restitution=RESTITUTION, method="quad", **{kw: tol})

        err = _rel_err(call(), exact)
        pts.append(CostPoint("lab-frame quad", f"{kw}={tol:g}", tol, err, time_per_call(call) / len(SLOPES_DEG), ref))
    return pts


def measure_mc(results: Mapping[RunSpec, Any], tier: str) -> list[CostPoint]:
    """Lab-frame model by Monte Carlo at several sample counts vs ``method="exact"``.

    Error: mean over :data:`MC_SEEDS` seeds of the max-over-angles relative error (the error
    of one MC estimate is random); time: per evaluation, one seed.

    Examples
    --------
    >>> pts = measure_mc({}, "fast")
    >>> pts[0].error > pts[-1].error  # more samples, smaller error
    True
    """
    import boost
    from validation.core import rng

    fn = boost.lab_frame_boost_ratio
    kw_n = _kw(fn, MC_N_KW, "sample-count")
    kw_rng = _kw(fn, MC_RNG_KW, "random-generator")
    exact = _exact()
    pts = []
    for n in MC_SAMPLES[tier]:
        errs = []
        for k in range(MC_SEEDS[tier]):
            errs.append(_rel_err(fn(SLOPES_DEG, EJECTION_SPEED, IMPACT_SPEED, restitution=RESTITUTION,
                                    method="mc", **{kw_n: n, kw_rng: rng(f"mc:{n}:{k}")}), exact))
        gen = rng(f"mc-timing:{n}")

        def call(n: int = n, gen: np.random.Generator = gen) -> Any:
            return fn(SLOPES_DEG, EJECTION_SPEED, IMPACT_SPEED, restitution=RESTITUTION, method="mc",
                      **{kw_n: n, kw_rng: gen})

        pts.append(CostPoint("lab-frame mc", f"{kw_n}={n:g}", n, float(np.mean(errs)),
                             time_per_call(call) / len(SLOPES_DEG),
                             f"method='exact'; mean of {MC_SEEDS[tier]} seeds"))
    return pts


LAB_FRAME_QUAD = CostStudy(
    "lab-frame quad",
    f"boost.lab_frame_boost_ratio(method='quad') at several tolerances (and 'exact' itself), at "
    f"beta = {SLOPES_DEG[0]:g}-{SLOPES_DEG[-1]:g} deg, v = U = {EJECTION_SPEED:g} m/s, eps = {RESTITUTION:g}; "
    "error = max relative error vs method='exact'; seconds per evaluation (vectorised batch).",
    measure_quad,
)
LAB_FRAME_MC = CostStudy(
    "lab-frame mc",
    "boost.lab_frame_boost_ratio(method='mc') at several sample counts, same inputs; error = mean "
    "over seeds of the max relative error vs method='exact'; seconds per evaluation.",
    measure_mc,
)


# --------------------------------------------------------------------------------------------
# DEM series (declared; run when the dem engine exists)
# --------------------------------------------------------------------------------------------
def stepping_seconds(rec: Any) -> float:
    """Cost of a DEM run for the accuracy-cost plot (s): the stepping time recorded in its
    result (``meta["timing"]["run_s"]``, which excludes building and compiling the kernel,
    a one-off cost that would otherwise land on whichever run a worker does first), else
    the record's whole wall time.

    Examples
    --------
    >>> class R:
    ...     seconds = 2.0
    ...     class payload:
    ...         meta = {"timing": {"run_s": 0.25, "build_s": 1.75}}
    >>> stepping_seconds(R())
    0.25
    """
    timing = getattr(getattr(rec, "payload", None), "meta", {}).get("timing", {})
    run_s = timing.get("run_s") if isinstance(timing, Mapping) else None
    return float(run_s) if run_s is not None and math.isfinite(run_s) else float(rec.seconds)


def _burst_runs(tier: str) -> list[RunSpec]:
    from validation.cases import deblasio2015_burst_dem as b

    return [s for s in b.runs(tier) if s.overrides["mass_speed"] > 0]


def _burst_measure(results: Mapping[RunSpec, Any], tier: str) -> list[CostPoint]:
    from validation.cases import deblasio2015_burst_dem as b
    from validation.cases._dem import scene_value

    pts = []
    for s in _burst_runs(tier):
        slope = float(scene_value(b.SCENE, dict(s.overrides), "slope_deg"))
        ref = b.model(s.overrides, slope)
        rec = results[s]
        err = abs(b.measured(rec.payload, s.overrides) - ref) / abs(ref)
        n = s.overrides["n_particles"]
        pts.append(CostPoint("DEM burst: particles", f"n_particles={n}", n, err, stepping_seconds(rec),
                             "lab-frame model, exact"))
    return pts


def _dem_req() -> tuple[Requirement, ...]:
    from validation.cases._dem import DEM_ENGINE

    return (DEM_ENGINE,)


DEM_BURST_STUDY = CostStudy(
    "DEM burst: particles",
    "DEM burst scene (lab-frame set-up): particles per burst vs the exact lab-frame value; seconds "
    "= stepping time of the run (without building and compiling the kernel; cached runs keep "
    "their measured time).",
    _burst_measure,
    runs=_burst_runs,
    requires=_dem_req(),
)

def _burst_dt_runs(tier: str) -> list[RunSpec]:
    from validation.cases import deblasio2015_burst_dem as b

    return [b.spec(b.DT_SETUP, b.DT_N, s) for s in b.DT_SAFETY]


def _burst_dt_measure(results: Mapping[RunSpec, Any], tier: str) -> list[CostPoint]:
    from validation.cases import deblasio2015_burst_dem as b

    pts = []
    for s in _burst_dt_runs(tier):
        ref = b.model(s.overrides, b.SLOPE_DEG)
        rec = results[s]
        err = abs(b.measured(rec.payload, s.overrides) - ref) / abs(ref)
        pts.append(CostPoint("DEM burst: dt", f"dt={s.overrides['safety']:g} t_c",
                             s.overrides["safety"], err, stepping_seconds(rec), "sector formula"))
    return pts


DEM_BURST_DT_STUDY = CostStudy(
    "DEM burst: dt",
    "DEM burst scene (sector set-up, 128 disks): time step as a fraction of the contact time vs "
    "the sector formula; seconds = stepping time of the run (no kernel compilation).",
    _burst_dt_measure,
    runs=_burst_dt_runs,
    requires=_dem_req(),
)

def _burst_k_runs(tier: str) -> list[RunSpec]:
    from validation.cases import deblasio2015_burst_dem as b

    return [b.spec(b.DT_SETUP, b.DT_N, 0.02, k) for k in b.STIFFNESS]


def _burst_k_measure(results: Mapping[RunSpec, Any], tier: str) -> list[CostPoint]:
    from validation.cases import deblasio2015_burst_dem as b

    pts = []
    for s in _burst_k_runs(tier):
        ref = b.model(s.overrides, b.SLOPE_DEG)
        rec = results[s]
        err = abs(b.measured(rec.payload, s.overrides) - ref) / abs(ref)
        k = s.overrides["stiffness"]
        pts.append(CostPoint("DEM burst: stiffness", f"k_n={k:g} N/m", k, err, stepping_seconds(rec),
                             "sector formula"))
    return pts


DEM_BURST_STIFFNESS_STUDY = CostStudy(
    "DEM burst: stiffness",
    "DEM burst scene (sector set-up, 128 disks, dt = 0.02 t_c): terrain contact stiffness vs the "
    "sector formula; a stiffer contact is shorter, so dt and the cost follow it; seconds = stepping "
    "time of the run (no kernel compilation).",
    _burst_k_measure,
    runs=_burst_k_runs,
    requires=_dem_req(),
)

#: the DEM resolution series: S2 at 70 deg (CI block), boost-only runs at these disk-size
#: factors and seeds (:func:`validation.study.study_points`); the study-size version is
#: ``python -m validation study s2 --values 70 --seeds 3 --sizes 1 0.8 0.64 --boost-only``
RESOLUTION_SIZES = (1.0, 0.8, 0.64)
RESOLUTION_SEEDS = 3


def _resolution_points(tier: str) -> list[Any]:
    from validation.study import study_points

    return study_points("s2", ["70"], RESOLUTION_SEEDS, list(RESOLUTION_SIZES), "ci",
                        boost_only=True)


def _resolution_runs(tier: str) -> list[RunSpec]:
    return [p.spec for p in _resolution_points(tier)]


def resolution_cost_points(values: Mapping[float, Sequence[float]],
                           seconds: Mapping[float, Sequence[float]],
                           h: Mapping[float, float]) -> list[CostPoint]:
    """Cost–uncertainty points of a resolution series: per disk size the relative standard
    uncertainty of the seed mean (sd / √n / |mean|) against the summed stepping time of its
    seeds, and one point for the value extrapolated to zero disk size (its combined
    uncertainty, :func:`dem.observables.convergence.extrapolate`, over |q0|) against the
    summed time of every run.  There is no exact value: the "error" of these points is an
    uncertainty.

    Parameters
    ----------
    values, seconds : mapping
        Disk-size factor → the seeds' values (-) and stepping times (s).
    h : mapping
        Disk-size factor → mean disk radius (m).

    Examples
    --------
    >>> pts = resolution_cost_points({1.0: [0.70, 0.72, 0.68], 0.8: [0.66, 0.65, 0.67],
    ...                               0.64: [0.62, 0.63, 0.61]},
    ...                              {1.0: [1, 1, 1], 0.8: [2, 2, 2], 0.64: [4, 4, 4]},
    ...                              {1.0: 1.5e-3, 0.8: 1.2e-3, 0.64: 0.96e-3})
    >>> [p.setting for p in pts][-1], round(pts[0].error, 4), pts[-1].seconds
    ('extrapolated', 0.0165, 21.0)
    """
    from dem.observables.convergence import extrapolate, size_stats

    sizes = sorted(values, reverse=True)
    st = size_stats([h[f] for f in sizes], [list(values[f]) for f in sizes])
    pts = []
    for i, f in enumerate(sizes):
        if st.n[i] < 2:
            continue
        u = float(st.sem[i]) / abs(float(st.mean[i])) if st.mean[i] else math.inf
        pts.append(CostPoint("DEM S2 70°: disk size", f"size={f:g}", f, u, float(sum(seconds[f])),
                             "seed spread (standard uncertainty of the mean; no exact value)"))
    if len(pts) >= 3:
        e = extrapolate([h[f] for f in sizes], [list(values[f]) for f in sizes])
        total = float(sum(sum(seconds[f]) for f in sizes))
        pts.append(CostPoint("DEM S2 70°: disk size", "extrapolated", 0.0,
                             e.uncertainty / abs(e.q0) if e.q0 else math.inf, total,
                             "combined uncertainty of the zero-disk-size extrapolation"))
    return pts


def _resolution_measure(results: Mapping[RunSpec, Any], tier: str) -> list[CostPoint]:
    values: dict[float, list[float]] = {}
    seconds: dict[float, list[float]] = {}
    h: dict[float, float] = {}
    for p in _resolution_points(tier):
        rec = results[p.spec]
        values.setdefault(p.size, []).append(float(rec.payload.momentum_boost()))
        seconds.setdefault(p.size, []).append(stepping_seconds(rec))
        h[p.size] = p.h
    return resolution_cost_points(values, seconds, h)


DEM_RESOLUTION_STUDY = CostStudy(
    "DEM S2 70°: disk size",
    "S2 at 70 deg, CI block (~530 disks at size 1), boost-only runs (stop rule) at disk sizes "
    "1, 0.8, 0.64 with 3 packing seeds each: the relative standard uncertainty of the seed "
    "mean of the boost at each size (no exact value exists) and of its extrapolation to zero "
    "disk size, against the summed stepping time of the runs it needs.",
    _resolution_measure,
    runs=_resolution_runs,
    requires=_dem_req(),
)

#: The studies of the report, in order.
STUDIES: list[CostStudy] = [LAB_FRAME_QUAD, LAB_FRAME_MC, DEM_BURST_STUDY, DEM_BURST_DT_STUDY,
                            DEM_BURST_STIFFNESS_STUDY, DEM_RESOLUTION_STUDY]


def run_studies(studies: Sequence[CostStudy], results: Mapping[RunSpec, Any], tier: str) -> list[StudyResult]:
    """Measure every study; a study that raises or lacks a requirement reports why (never raises).

    Examples
    --------
    >>> s = CostStudy("demo", "d.", lambda r, t: [CostPoint("demo", "x", 1, 0.5, 1.0)])
    >>> [r.ok for r in run_studies([s], {}, "fast")]
    [True]
    """
    out = []
    for st in studies:
        missing = [r.missing() for r in st.requires if r.missing() is not None]
        if missing:
            out.append(StudyResult(st.name, st.describe, [], "; ".join(m for m in missing if m)))
            continue
        t0 = time.perf_counter()
        try:
            spec_fail = [results[s].error for s in st.runs(tier) if not results[s].ok]
            if spec_fail:
                raise RuntimeError(f"{len(spec_fail)} run(s) failed: {spec_fail[0]}")
            pts = list(st.measure(results, tier))
            out.append(StudyResult(st.name, st.describe, pts, None, time.perf_counter() - t0))
        except Exception as exc:
            out.append(StudyResult(st.name, st.describe, [], f"error: {type(exc).__name__}: {exc}",
                                   time.perf_counter() - t0))
    return out


def cheapest(points: Sequence[CostPoint], target: float) -> CostPoint | None:
    """The cheapest point whose error is at most ``target`` (None when not reached).

    Examples
    --------
    >>> pts = [CostPoint("m", "a", 1, 0.2, 1.0), CostPoint("m", "b", 2, 0.05, 2.0),
    ...        CostPoint("m", "c", 3, 0.001, 5.0)]
    >>> cheapest(pts, 0.1).setting, cheapest(pts, 1e-4)
    ('b', None)
    """
    ok = [p for p in points if p.error <= target and math.isfinite(p.error)]
    return min(ok, key=lambda p: p.seconds) if ok else None


def summary_sentences(results: Sequence[StudyResult], targets: Sequence[float] = TARGETS) -> list[str]:
    """One sentence per method: the cheapest setting reaching each target error.

    Examples
    --------
    >>> r = StudyResult("m", "d.", [CostPoint("m", "n=10", 10, 0.05, 1e-3)])
    >>> summary_sentences([r])[0]
    'm: 10 % error: n=10 (5e-02 at 1e-03 s); 1 %: not reached; 0.1 %: not reached.'
    """
    out = []
    for r in results:
        if not r.ok:
            out.append(f"{r.name}: no points ({r.problem}).")
            continue
        for method in dict.fromkeys(p.method for p in r.points):
            pts = [p for p in r.points if p.method == method]
            parts = []
            for i, t in enumerate(targets):
                c = cheapest(pts, t)
                label = f"{t * 100:g} % error" if i == 0 else f"{t * 100:g} %"
                parts.append(f"{label}: " + (f"{c.setting} ({c.error:.0e} at {c.seconds:.0e} s)" if c else "not reached"))
            out.append(f"{method}: " + "; ".join(parts) + ".")
    return out


def table_rows(results: Sequence[StudyResult]) -> list[dict[str, str]]:
    """Rows (method, setting, error, seconds, reference) of the accuracy-cost table.

    Examples
    --------
    >>> table_rows([StudyResult("m", "d.", [CostPoint("m", "n=10", 10, 0.05, 1e-3)])])[0]["error"]
    '0.05'
    """
    rows = []
    for r in results:
        if not r.ok:
            rows.append({"method": r.name, "setting": "—", "error": "—", "seconds": "—",
                         "reference": r.problem or ""})
        for p in r.points:
            rows.append({"method": p.method, "setting": p.setting, "error": fmt(p.error, 3),
                         "seconds": fmt(p.seconds, 3), "reference": p.reference})
    return rows


def pareto_front(points: Sequence[CostPoint]) -> list[CostPoint]:
    """Points not dominated by a cheaper-and-more-accurate one (sorted by time).

    Examples
    --------
    >>> pts = [CostPoint("m", "a", 1, 0.1, 1.0), CostPoint("m", "b", 2, 0.2, 2.0),
    ...        CostPoint("m", "c", 3, 0.01, 3.0)]
    >>> [p.setting for p in pareto_front(pts)]
    ['a', 'c']
    """
    front, best = [], math.inf
    for p in sorted(points, key=lambda p: (p.seconds, p.error)):
        if p.error < best:
            front.append(p)
            best = p.error
    return front


def family(method: str) -> str:
    """The method family of a series label (one panel of the accuracy-cost figure).

    ``"lab-frame quad"`` → ``"lab-frame model (analytic)"``; ``"DEM burst: dt"`` →
    ``"DEM burst"``; anything else is its own family.

    Examples
    --------
    >>> family("lab-frame mc"), family("DEM burst: stiffness"), family("other")
    ('lab-frame model (analytic)', 'DEM burst', 'other')
    """
    if method.startswith("lab-frame"):
        return "lab-frame model (analytic)"
    return method.split(":")[0].strip()


#: Errors below this are drawn on the panel's floor (the y range stops there).
ERROR_FLOOR = 1e-9


def draw_panels(fig: Any, results: Sequence[StudyResult], *, colors: Sequence[str] | None = None,
                fontsize: float = 7.0) -> list[Any]:
    """Draw the accuracy-cost figure into ``fig``: one panel per method :func:`family`.

    Cost (wall time per evaluation, s) on x, relative error on y, both logarithmic; one
    labelled curve per method, each point labelled by its setting; a zero error (the
    reference itself) is drawn on the panel's floor with a star and the word "exact"; the y
    range spans the panel's non-zero errors from :data:`ERROR_FLOOR` up, and smaller errors
    (e.g. rounding, 1e-16) sit on the floor as downward triangles with one label giving the
    largest of them; dotted lines mark the 10 %, 1 %, 0.1 %
    targets, labelled at the right edge.  Returns the axes.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> r = StudyResult("m", "d.", [CostPoint("m", "n=10", 10, 0.05, 1e-3),
    ...                            CostPoint("m", "exact", 0, 0.0, 1e-4)])
    >>> len(draw_panels(plt.figure(), [r]))
    1
    """
    pts_all = [p for r in results if r.ok for p in r.points]
    fams = list(dict.fromkeys(family(p.method) for p in pts_all))
    if not fams:
        return []
    axes = fig.subplots(1, len(fams), squeeze=False)[0]
    cyc = list(colors) if colors else [f"C{k}" for k in range(10)]
    for ax, fam in zip(axes, fams, strict=True):
        pts = [p for p in pts_all if family(p.method) == fam]
        nonzero = [p.error for p in pts if p.error > 0 and math.isfinite(p.error)]
        top = max(nonzero + [TARGETS[0]]) * 3
        shown = [e for e in nonzero if e >= ERROR_FLOOR]
        low = max(min(shown) if shown else ERROR_FLOOR, ERROR_FLOOR) / 10
        for k, method in enumerate(dict.fromkeys(p.method for p in pts)):
            c = cyc[k % len(cyc)]
            mp = sorted((p for p in pts if p.method == method), key=lambda p: p.seconds)
            ys = [min(max(p.error, low), top) if p.error > 0 else low for p in mp]
            xs = [p.seconds for p in mp]
            ax.plot(xs, ys, "o-", color=c, ms=3.5, lw=1.0, label=method)
            under = [(p, x, y) for p, x, y in zip(mp, xs, ys, strict=True) if 0 < p.error < low]
            for i, (p, x, y) in enumerate(zip(mp, xs, ys, strict=True)):
                if p.error <= 0:
                    ax.plot([x], [y], "*", color=c, ms=9)
                    text = "exact"
                elif p.error < low:
                    ax.plot([x], [y], "v", color=c, ms=6)
                    continue
                else:
                    text = p.setting.split("=")[-1]
                # neighbouring settings (e.g. stiffnesses a factor 2 apart) alternate above
                # and below their points so that their labels do not overlap
                ax.annotate(text, (x, y), fontsize=fontsize - 1.5,
                            xytext=(3, 3) if i % 2 == 0 else (3, -3 - fontsize),
                            textcoords="offset points", color=c)
            if under:  # one label for the points below the axis (their settings: the table)
                worst = max(p.error for p, _, _ in under)
                ax.annotate(f"{len(under)} setting(s): error <= {worst:.1e}, below the axis",
                            (under[0][1], under[0][2]), fontsize=fontsize - 1.5, xytext=(3, 6),
                            textcoords="offset points", color=c)
        for t in TARGETS:
            if low < t < top:
                ax.axhline(t, color="0.6", lw=0.6, ls=":")
                ax.annotate(f"{t * 100:g} %", (1.0, t), xycoords=("axes fraction", "data"),
                            fontsize=fontsize - 1.5, color="0.4", ha="right", va="bottom")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(low / 1.5, top)
        ax.margins(x=0.12)
        ax.set_title(fam, fontsize=fontsize + 1)
        ax.set_xlabel("wall time per evaluation (s)", fontsize=fontsize)
        ax.set_ylabel("relative error (-)", fontsize=fontsize)
        ax.tick_params(which="both", labelsize=fontsize - 1)  # minor labels too (log axes)
        ax.legend(fontsize=fontsize - 1, loc="best")
    return list(axes)


def pareto_plot(results: Sequence[StudyResult], path: str | Path, *, title: str = "") -> Path:
    """The accuracy-cost figure (:func:`draw_panels`: one panel per method family) as a PNG.

    Examples
    --------
    >>> import tempfile
    >>> r = StudyResult("m", "d.", [CostPoint("m", "n=10", 10, 0.05, 1e-3),
    ...                            CostPoint("m", "n=100", 100, 0.01, 1e-2)])
    >>> pareto_plot([r], Path(tempfile.mkdtemp()) / "p.png").suffix
    '.png'
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    n = max(len({family(p.method) for r in results if r.ok for p in r.points}), 1)
    fig = plt.figure(figsize=(4.6 * n, 4.0))
    draw_panels(fig, results)
    fig.suptitle(title or "accuracy vs cost", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
