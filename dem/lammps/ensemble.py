"""Ensemble comparison of rockboost and LAMMPS: means over perturbed runs of both codes.

A granular flow through a slope break is chaotic: a perturbation of 1e-12 of a radius
grows until two runs of the *same* code differ by 5–30 % in p_x, p_y or E_k after the
impact (:func:`dem.lammps.compare.compare_lammps` with ``perturbation``).  Trajectory by
trajectory no two codes can agree more closely than that floor.  What can be compared —
and what a user of either code relies on — are the statistics of the flow.
:func:`compare_ensemble` therefore runs ``members`` copies of the scene whose initial
positions are perturbed by ``perturbation`` × R (Gaussian, member ``m`` uses seed ``m``;
the *same* perturbed state is given to both codes), in LAMMPS and in rockboost, and compares
the **ensemble-mean histories** with the metric of :mod:`dem.lammps.compare`
(``max_t |mean_L − mean_R| / max_t |mean_R|`` over the windows to impact, through impact
and the full run; the impact and the post-impact peak of |p_x| are those of rockboost's
ensemble mean).

Two yardsticks come with it, both for the same number of members:

* ``control`` — the same metric between rockboost's ensemble and a second rockboost
  ensemble (seeds ``members … 2·members − 1``): what finite sampling alone produces;
* ``sampling_floor`` — ``max_t 2·sqrt(SE_L² + SE_R²) / max_t |mean_R|`` per window, with
  SE the standard error of each code's mean at time t (a 2σ band of the difference).

The difference of means is *consistent* when it is below the sampling floor, and it
*agrees within 2 %* when it is below 0.02 (:data:`dem.lammps.compare.AGREE`).

Examples
--------
>>> import numpy as np
>>> m = _mean_series([{"step": np.arange(3), "px": np.array([0.0, 1.0, 2.0])},
...                   {"step": np.arange(3), "px": np.array([0.0, 3.0, 2.0])}], ("px",))
>>> m["px"].tolist(), m["px_se"].tolist()
([0.0, 2.0, 2.0], [0.0, 1.0, 0.0])
"""

from __future__ import annotations

import json
import math
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dem.lammps.compare import (
    AGREE,
    compare_series,
    lammps_series,
    machine,
    perturbed,
    plot_histories,
    run_rockboost,
    series_names,
    window_slices,
)
from dem.lammps.export import export_scene
from dem.lammps.runner import run_lammps
from dem.scene import Scene

__all__ = ["EnsembleComparison", "compare_ensemble", "perturbed"]

WINDOWS = ("to_impact", "through_impact", "full")


def _mean_series(members: Sequence[dict[str, np.ndarray]], names: Sequence[str]
                 ) -> dict[str, np.ndarray]:
    """Mean and standard error (``<name>_se``) over members, on their common steps."""
    steps = members[0]["step"]
    for mb in members[1:]:
        steps = np.intersect1d(steps, mb["step"])
    out: dict[str, np.ndarray] = {"step": steps}
    for name in names:
        rows = np.array([mb[name][np.searchsorted(mb["step"], steps)] for mb in members])
        out[name] = rows.mean(axis=0)
        k = rows.shape[0]
        out[f"{name}_se"] = (rows.std(axis=0, ddof=1) / math.sqrt(k) if k > 1
                             else np.full(len(steps), math.nan))
    return out


def _floor(lm: dict[str, np.ndarray], rb: dict[str, np.ndarray], dt: float, t_imp: float,
           t_thr: float) -> dict[str, dict[str, float]]:
    common, il, ir = np.intersect1d(lm["step"], rb["step"], return_indices=True)
    win = window_slices(common * dt, t_imp, t_thr)
    out = {}
    for name in series_names(lm, rb):
        band = 2.0 * np.sqrt(lm[f"{name}_se"][il] ** 2 + rb[f"{name}_se"][ir] ** 2)
        ref = np.abs(rb[name][ir])
        out[name] = {}
        for w, sl in win.items():
            scale = float(np.max(ref[sl])) if len(ref[sl]) else 0.0
            out[name][w] = float(np.max(band[sl])) / scale if scale > 0 else math.nan
    return out


@dataclass
class EnsembleComparison:
    """Result of :func:`compare_ensemble` (``report()`` is what the CLI prints)."""

    scene: str
    n_particles: int
    n_steps: int
    dt: float
    members: int
    perturbation: float
    np: int
    threads: int
    differences: dict[str, Any]
    control: dict[str, Any]
    sampling_floor: dict[str, dict[str, float]]
    single: dict[str, dict[str, float]]
    impact: dict[str, float]
    speed: dict[str, float]
    seconds: float
    lammps: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    rockboost: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    machine: dict[str, Any] = field(default_factory=machine)

    def agrees(self, series: str = "px", window: str = "through_impact") -> bool:
        """Whether the ensemble means of ``series`` differ by at most 2 % over ``window``."""
        return bool(self.differences[series][window] <= AGREE)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able summary (without the series)."""
        keys = ("scene", "n_particles", "n_steps", "dt", "members", "perturbation", "np",
                "threads", "differences", "control", "sampling_floor", "single", "impact",
                "speed", "seconds", "machine")
        return {k: getattr(self, k) for k in keys}

    def report(self) -> str:
        """Human-readable comparison."""
        d, c, f = self.differences, self.control, self.sampling_floor
        lines = [
            f"scene {self.scene}: {self.n_particles} disks, {self.n_steps} steps of dt = "
            f"{self.dt:.6g} s; ensemble of {self.members} members per code, positions perturbed "
            f"by {self.perturbation:.3g} x R (member m: seed m, the same state in both codes)",
            f"impact (rockboost's first floor contact): mean t = {self.impact['mean']:.6g} s "
            f"(members {self.impact['min']:.6g} ... {self.impact['max']:.6g} s); through impact "
            f"until the post-impact peak of the mean |p_x|: t = {d['t_through']:.6g} s",
            "ensemble means: max|mean_L - mean_R| / max|mean_R| over the window; control = the same "
            "between two rockboost ensembles; 2 SE = sampling band of the difference; single = "
            "median over members of the per-trajectory difference",
            f"  {'series':<9}" + "".join(f"{w.replace('_', ' '):>34}" for w in WINDOWS),
            f"  {'':<9}" + "".join(f"{'L-R  control   2 SE  single':>34}" for _ in WINDOWS),
        ]
        for name in (k for k in d if k in f):
            cells = "".join(
                f"{_pc(d[name][w]):>10}{_pc(c[name][w]):>9}{_pc(f[name][w]):>8}"
                f"{_pc(self.single[name][w]):>7}" for w in WINDOWS)
            lines.append(f"  {name:<9}{cells}")
        verdict = [f"{n} {'agrees' if self.agrees(n) else 'differs'}" for n in f]
        lines.append("through impact, within 2 %: " + ", ".join(verdict))
        sp = self.speed
        lines.append(f"speed (particle-steps/s, mean over members): LAMMPS {sp['lammps']:.4g} "
                     f"({self.np} rank(s)), rockboost {sp['rockboost']:.4g} ({self.threads} "
                     f"thread(s)); ratio {sp['ratio']:.3g}; {self.seconds:.0f} s in all")
        lines.append(f"machine: {self.machine['cpu']}, {self.machine['cores']} cores")
        return "\n".join(lines)

    def plot(self, path: str | Path) -> Path:
        """PNG of the ensemble means ± 2 SE of both codes and their difference."""
        return plot_histories(
            self.lammps, self.rockboost, self.dt, path,
            diff_title="|mean_L - mean_R| / running max|mean_R|",
            marks=((self.impact["mean"], "-"), (self.differences["t_through"], "--")),
            suptitle=f"{self.scene}: ensemble means ± 2 SE, {self.members} members per code "
                     "(grey: impact, dashed: post-impact peak of |p_x|)")


def _pc(x: float) -> str:
    return f"{100 * x:.2g}%" if math.isfinite(x) else "-"


def compare_ensemble(scene: Scene, *, members: int = 32, perturbation: float = 1e-6,
                     nprocs: int = 1, threads: int = 1, timeout: float | None = 3600.0,
                     control: bool = True, out: str | Path | None = None,
                     progress: Callable[[str], None] | None = None) -> EnsembleComparison:
    """Compare the ensemble-mean histories of LAMMPS and rockboost (module docstring).

    Parameters
    ----------
    scene : Scene
        A scene that :func:`~dem.lammps.export.export_scene` accepts.
    members : int, optional
        Runs per code (``>= 2``); the cost is ``members`` runs of each code, plus
        ``members`` more rockboost runs for the control.
    perturbation : float, optional
        Displacement of the initial positions in units of the radius (``0 < eps <= 1e-3``).
    nprocs, threads : int, optional
        LAMMPS MPI ranks and rockboost threads per run.
    timeout : float, optional
        Seconds allowed to each LAMMPS run.
    control : bool, optional
        Also run the second rockboost ensemble (``EnsembleComparison.control``).
    out : path, optional
        Write ``ensemble.json`` (the summary) there.
    progress : callable, optional
        Called with one line per finished member.

    Returns
    -------
    EnsembleComparison

    Raises
    ------
    ValueError
        If ``members < 2`` or the perturbation is out of range.
    LammpsNotFound
        If ``lmp`` is missing.

    Examples
    --------
    >>> import dem
    >>> c = compare_ensemble(dem.load_scene("s1_kink", slope_deg=60), members=4)  # doctest: +SKIP
    >>> c.differences["px"]["through_impact"] < c.single["px"]["through_impact"]  # doctest: +SKIP
    True
    """
    if int(members) != members or members < 2:
        raise ValueError(f"members = {members!r}: expected an integer >= 2")
    if not (0.0 < perturbation <= 1e-3):
        raise ValueError(f"perturbation = {perturbation!r}: expected 0 < eps <= 1e-3 "
                         "(a fraction of the radius)")
    t0 = time.perf_counter()
    lm_runs, rb_runs, rb_ctrl, impacts, singles = [], [], [], [], []
    rates = {"lammps": [], "rockboost": []}
    for m in range(members):
        sm = perturbed(scene, perturbation, m)
        with tempfile.TemporaryDirectory(prefix="rockboost_ens_") as tmp:
            ex = export_scene(sm, tmp, quiet=True)
            run = run_lammps(ex.input_path, {"bal": 1 if nprocs > 1 else 0}, np=nprocs,
                             log_path=Path(tmp) / "log.lammps", cwd=tmp, timeout=timeout)
        lm = lammps_series(run)
        rbo = run_rockboost(sm, threads=threads)
        ev = rbo["events"].get("first_floor_contact")
        t_imp = float(ev["t"]) if ev else float(rbo["series"]["t"][-1])
        impacts.append(t_imp)
        lm_runs.append(lm)
        rb_runs.append(rbo["series"])
        singles.append(compare_series(lm, rbo["series"], scene.dt, t_imp))
        rates["lammps"].append(run.particle_steps_per_second)
        rates["rockboost"].append(rbo["timing"]["particle_steps_per_s"])
        if control:
            rb_ctrl.append(run_rockboost(perturbed(scene, perturbation, members + m),
                                         threads=threads)["series"])
        if progress is not None:
            progress(f"member {m + 1}/{members}: impact t = {t_imp:.6g} s, single-run p_x "
                     f"difference through impact {100 * singles[-1]['px']['through_impact']:.3g} %")
    names = tuple(series_names(*lm_runs, *rb_runs))
    mean_l, mean_r = _mean_series(lm_runs, names), _mean_series(rb_runs, names)
    t_imp = float(np.mean(impacts))
    diffs = compare_series(mean_l, mean_r, scene.dt, t_imp)
    ctrl: dict[str, Any] = {}
    if control:
        ctrl = compare_series(_mean_series(rb_ctrl, names), mean_r, scene.dt, t_imp)
    else:
        ctrl = {n: {w: math.nan for w in WINDOWS} for n in names}
    floor = _floor(mean_l, mean_r, scene.dt, t_imp, diffs["t_through"])
    single = {n: {w: float(np.median([s[n][w] for s in singles])) for w in WINDOWS}
              for n in names}
    lr, rr = float(np.mean(rates["lammps"])), float(np.mean(rates["rockboost"]))
    res = EnsembleComparison(
        scene=scene.name, n_particles=scene.n_particles, n_steps=scene.n_steps, dt=scene.dt,
        members=int(members), perturbation=float(perturbation), np=nprocs, threads=threads,
        differences=diffs, control=ctrl, sampling_floor=floor, single=single,
        impact={"mean": t_imp, "min": float(np.min(impacts)), "max": float(np.max(impacts))},
        speed={"lammps": lr, "rockboost": rr, "ratio": rr / lr if lr else math.nan},
        seconds=time.perf_counter() - t0, lammps=mean_l, rockboost=mean_r)
    if out is not None:
        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out) / "ensemble.json").write_text(json.dumps(res.to_dict(), indent=2,
                                                            default=float))
    return res
