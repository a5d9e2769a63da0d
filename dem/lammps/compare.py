"""Run one scene in rockboost and in LAMMPS and compare what both report.

:func:`compare_lammps` exports the scene (:func:`dem.lammps.export.export_scene`), runs
LAMMPS on it (:func:`dem.lammps.runner.run_lammps`, under MPI with ``np > 1``), runs
rockboost on the same scene (:class:`dem.Engine`, sampling at the scene's output
interval exactly as :func:`dem.run` does) and compares

* the histories of horizontal and vertical momentum and of translational, rotational
  and total kinetic energy, aligned **by step** (both codes start from the same state at
  t = 0 with the same dt and sample after the same steps, so t = step · dt in both);
* the mean number of pair contacts per disk (pairs with d < R_i + R_j, LAMMPS's
  ``compute contact/atom``);
* final position statistics (mean, spread, front and tail, per-disk distance);
* speed in particle-steps/s, measured in the same call: LAMMPS's "Loop time" (setup
  excluded), rockboost's warm ``Engine.advance`` (the first chunk, which may compile, is
  reported separately).

The difference of a series q is ``max_t |q_L − q_R| / max_t |q_R|`` over a window (a
normalised maximum: a pointwise ratio is meaningless where q crosses zero).  Windows:
``to_impact`` = [0, t_impact] (t_impact = rockboost's first floor contact), ``through_impact``
= [0, t_through] with t_through the time of the post-impact peak of the horizontal
momentum |p_x| (where the momentum boost is measured) — or the end of the run — and
``full``; ``agree_until`` is the last sample up to which the running difference of the
series stays below 2 %.

Examples
--------
>>> a = {"step": np.arange(5), "px": np.array([0.0, 1.0, 2.0, 3.0, 4.0])}
>>> b = {"step": np.arange(5), "px": np.array([0.0, 1.0, 2.0, 3.1, 4.0])}
>>> round(series_difference(a["px"], b["px"]), 4)
0.025
"""

from __future__ import annotations

import copy
import json
import math
import os
import platform
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dem.effects.base import SceneError
from dem.lammps.export import export_scene
from dem.lammps.runner import LammpsRun, parse_dump, run_lammps
from dem.scene import Scene

__all__ = [
    "BONDED_SERIES",
    "SERIES",
    "Comparison",
    "compare_lammps",
    "compare_series",
    "contacts_per_particle",
    "lammps_series",
    "machine",
    "perturbed",
    "plot_histories",
    "run_rockboost",
    "series_difference",
    "series_names",
    "window_slices",
]

#: Compared series: name -> description.
SERIES = {
    "px": "horizontal momentum sum m v_x (kg m/s)",
    "py": "vertical momentum sum m v_y (kg m/s)",
    "ke": "total kinetic energy (J)",
    "ke_trans": "translational kinetic energy (J)",
    "ke_rot": "rotational kinetic energy (J)",
}
#: Compared where both codes report it (bonded scenes): name -> description.
BONDED_SERIES = {"damage": "fraction of the bonds broken (-)"}
AGREE = 0.02


def series_names(*sets: dict[str, np.ndarray]) -> list[str]:
    """:data:`SERIES` and those of :data:`BONDED_SERIES` that every set holds.

    Examples
    --------
    >>> series_names({"damage": np.zeros(1)}, {})
    ['px', 'py', 'ke', 'ke_trans', 'ke_rot']
    """
    return [*SERIES, *(k for k in BONDED_SERIES if all(k in st for st in sets))]


def machine() -> dict[str, Any]:
    """CPU model (``/proc/cpuinfo``), logical cores and platform.

    Examples
    --------
    >>> machine()["cores"] >= 1
    True
    """
    model = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": model, "cores": os.cpu_count() or 1, "platform": platform.platform()}


def lammps_series(run: LammpsRun) -> dict[str, np.ndarray]:
    """The exported thermo columns of the last run as rockboost-named series.

    Parameters
    ----------
    run : LammpsRun
        A parsed log of an exported ``in.scene`` (:func:`dem.lammps.runner.parse_log`).

    Returns
    -------
    dict of str to ndarray
        ``step``, ``t``, ``px``, ``py``, ``ke_trans``, ``ke_rot``, ``ke``, ``contacts``, and
        ``damage`` for a bonded scene (thermo column ``v_damage``).

    Examples
    --------
    >>> log = '''Step Time v_px v_py c_ke v_ker c_cavg Atoms
    ...        0 0 0 0 0 0 5.75 1080
    ...     1000 0.2 52.5 -50.1 4.12 1.01 2.63 1080
    ... Loop time of 0.1 on 1 procs for 1000 steps with 1080 atoms
    ... '''
    >>> from dem.lammps.runner import parse_log
    >>> s = lammps_series(parse_log(log))
    >>> s["step"].tolist(), s["ke"].tolist()
    ([0, 1000], [0.0, 5.13])
    """
    th = run.thermo
    need = ("Step", "v_px", "v_py", "c_ke", "v_ker", "c_cavg")
    missing = [c for c in need if c not in th]
    if missing:
        raise ValueError(f"LAMMPS log lacks thermo columns {missing}: not an exported in.scene")
    out = {"step": th["Step"].astype(np.int64), "t": th.get("Time", th["Step"] * math.nan),
           "px": th["v_px"], "py": th["v_py"], "ke_trans": th["c_ke"], "ke_rot": th["v_ker"],
           "contacts": th["c_cavg"]}
    out["ke"] = np.round(out["ke_trans"] + out["ke_rot"], 15)
    if "v_damage" in th:
        out["damage"] = th["v_damage"]
    return out


def contacts_per_particle(x: np.ndarray, y: np.ndarray, r: np.ndarray) -> float:
    """Mean number of disk-disk contacts (d < R_i + R_j) per disk.

    Examples
    --------
    >>> import numpy as np
    >>> contacts_per_particle(np.array([0.0, 0.99, 5.0]), np.zeros(3), np.full(3, 0.5))
    0.6666666666666666
    """
    from dem.neighbours import build_pair_list

    n = len(x)
    if n < 2:
        return 0.0
    start, nbr = build_pair_list(x, y, r, 0.0)
    i = np.repeat(np.arange(n), np.diff(start))
    d2 = (x[i] - x[nbr]) ** 2 + (y[i] - y[nbr]) ** 2
    return 2.0 * float(np.sum(d2 < (r[i] + r[nbr]) ** 2)) / n


def run_rockboost(scene: Scene, threads: int = 1, n_steps: int | None = None
                  ) -> dict[str, Any]:
    """Run a scene with :class:`dem.Engine`, sampling as :func:`dem.run`, and time it.

    Parameters
    ----------
    scene : Scene
    threads : int, optional
        Engine threads (1: the serial kernel).
    n_steps : int, optional
        Steps to run (default the scene's).

    Returns
    -------
    dict
        ``series`` (``step``, ``t``, ``px``, ``py``, ``ke``, ``ke_trans``, ``ke_rot``,
        ``contacts``; ``damage`` with bonds), ``final`` (x, y, vx, vy), ``events``, ``timing``
        (``build_s``, ``first_chunk_s``, ``warm_s``, ``warm_steps``,
        ``particle_steps_per_s`` of the warm part).

    Examples
    --------
    >>> import dem
    >>> out = run_rockboost(dem.load_scene("free_fall"), n_steps=20)
    >>> int(out["series"]["step"][-1])
    20
    """
    import dem

    t0 = time.perf_counter()
    eng = dem.Engine(scene, threads=threads) if threads != 1 else dem.Engine(scene)
    build = time.perf_counter() - t0
    total = scene.n_steps if n_steps is None else int(n_steps)
    per = max(1, int(round(scene.run.output_interval / scene.dt)))
    st = eng.state
    rec: dict[str, list[float]] = {k: [] for k in ("step", "contacts")}

    def sample() -> None:
        eng.sample()
        rec["step"].append(eng.step)
        rec["contacts"].append(contacts_per_particle(st["x"], st["y"], eng.r))

    sample()
    first = warm = 0.0
    warm_steps = 0
    while eng.step < total:
        todo = min(per, total - eng.step)
        t1 = time.perf_counter()
        done = eng.advance(todo)
        dt_ = time.perf_counter() - t1
        if first == 0.0:
            first = dt_
        else:
            warm += dt_
            warm_steps += done
        sample()
        eng.check_status()
    ser = eng.series
    kin = np.asarray(ser["kinetic"], float)
    rot = np.asarray(ser["kinetic_rot"], float)
    series = {"step": np.asarray(rec["step"], np.int64), "t": np.asarray(ser["t"], float),
              "px": np.asarray(ser["px"], float), "py": np.asarray(ser["py"], float),
              "ke": kin, "ke_trans": kin - rot, "ke_rot": rot,
              "contacts": np.asarray(rec["contacts"], float)}
    if "bonds" in scene.effects and "damage" in ser:
        series["damage"] = np.asarray(ser["damage"], float)
    n = scene.n_particles
    return {
        "series": series,
        "final": {k: st[s].copy() for k, s in (("x", "x"), ("y", "y"), ("vx", "vx"),
                                               ("vy", "vy"))},
        "events": eng.events(),
        "timing": {"build_s": build, "first_chunk_s": first, "warm_s": warm,
                   "warm_steps": warm_steps, "threads": threads,
                   "particle_steps_per_s": n * warm_steps / warm if warm > 0 else math.nan},
    }


def series_difference(lmp: np.ndarray, rb: np.ndarray) -> float:
    """Normalised maximum difference ``max |lmp − rb| / max |rb|`` (0 when both vanish).

    Examples
    --------
    >>> round(series_difference(np.array([1.0, 2.0]), np.array([1.0, 2.02])), 6)
    0.009901
    """
    scale = float(np.max(np.abs(rb))) if len(rb) else 0.0
    diff = float(np.max(np.abs(lmp - rb))) if len(rb) else 0.0
    if scale == 0.0:
        return 0.0 if diff == 0.0 else math.inf
    return diff / scale


def _agree_until(t: np.ndarray, lmp: np.ndarray, rb: np.ndarray, tol: float = AGREE) -> float:
    """Last time up to which the running normalised difference stays below ``tol``."""
    scale = np.maximum.accumulate(np.abs(rb))
    diff = np.abs(lmp - rb)
    bad = diff > tol * np.where(scale > 0, scale, np.inf)
    bad &= ~((scale == 0) & (diff == 0))
    if not bad.any():
        return float(t[-1])
    k = int(np.argmax(bad))
    return float(t[k - 1]) if k > 0 else 0.0


def window_slices(t: np.ndarray, t_imp: float, t_thr: float) -> dict[str, slice]:
    """Sample ranges of the windows ``to_impact``, ``through_impact`` and ``full``.

    The impact lies between two outputs: ``to_impact`` includes the first sample after it;
    ``through_impact`` runs to the sample at ``t_thr`` (and at least that far).

    Examples
    --------
    >>> window_slices(np.arange(6) * 0.1, 0.25, 0.4)
    {'to_impact': slice(0, 4, None), 'through_impact': slice(0, 5, None), 'full': slice(0, 6, None)}
    """
    i_imp = int(np.searchsorted(t, t_imp, side="left"))
    i_thr = int(np.searchsorted(t, t_thr, side="right"))
    return {"to_impact": slice(0, i_imp + 1), "through_impact": slice(0, max(i_thr, i_imp + 1)),
            "full": slice(0, len(t))}


def perturbed(scene: Scene, eps: float, seed: int) -> Scene:
    """A copy of ``scene`` with positions moved by ``eps`` × radius (Gaussian, ``seed``).

    Parameters
    ----------
    scene : Scene
    eps : float
        Standard deviation of the displacement of x and y, in units of each disk's
        radius (dimensionless, ``0 <= eps <= 1e-3``: a perturbation, not a new packing).
    seed : int
        Seed of ``numpy.random.default_rng``.

    Returns
    -------
    Scene

    Examples
    --------
    >>> import dem
    >>> s = dem.load_scene("free_fall")
    >>> p = perturbed(s, 1e-6, 0)
    >>> bool(abs(p.particles.x - s.particles.x).max() < 1e-4 * s.particles.radius.max())
    True
    """
    if not (math.isfinite(eps) and 0.0 <= eps <= 1e-3):
        raise SceneError(f"perturbation = {eps!r}: expected 0 <= eps <= 1e-3 (a fraction of the "
                         "radius)")
    other = copy.deepcopy(scene)
    rng = np.random.default_rng(seed)
    p = other.particles
    p.x += eps * p.radius * rng.standard_normal(p.n)
    p.y += eps * p.radius * rng.standard_normal(p.n)
    return other


def compare_series(lmp: dict[str, np.ndarray], rb: dict[str, np.ndarray], dt: float,
                   t_impact: float | None) -> dict[str, Any]:
    """Align two sets of series by step and compute the differences (module docstring).

    Parameters
    ----------
    lmp, rb : dict
        Series with ``step`` and the :data:`SERIES` keys (LAMMPS's and rockboost's).
    dt : float
        Time step (s): t = step · dt.
    t_impact : float or None
        Time of the first floor contact (None: no impact; windows ``to_impact`` and
        ``through_impact`` are then the whole run).

    Returns
    -------
    dict
        ``alignment`` (how), ``n_samples``, ``t_impact``, ``t_through``, and per series
        (:func:`series_names`) ``to_impact``, ``through_impact``, ``full`` and
        ``agree_until``.

    Examples
    --------
    >>> s = {"step": np.arange(3), "px": np.ones(3), "py": np.ones(3), "ke": np.ones(3),
    ...      "ke_trans": np.ones(3), "ke_rot": np.zeros(3)}
    >>> compare_series(s, s, 0.1, None)["px"]["full"]
    0.0
    """
    common, il, ir = np.intersect1d(lmp["step"], rb["step"], return_indices=True)
    t = common * dt
    if t_impact is None:
        t_imp = float(t[-1])
    else:
        t_imp = float(t_impact)
    px = rb["px"][ir]
    after = t >= t_imp
    if after.any():
        k = int(np.argmax(np.where(after, np.abs(px), -np.inf)))
        t_thr = float(t[k])
    else:
        t_thr = float(t[-1])
    win = window_slices(t, t_imp, t_thr)
    out: dict[str, Any] = {
        "alignment": "by step: both start at t = 0 from the same state with the same dt and "
                     "sample after the same steps (t = step * dt)",
        "n_samples": int(len(common)), "t_impact": t_impact, "t_through": t_thr,
        "t_end": float(t[-1]),
    }
    for name in series_names(lmp, rb):
        a, b = lmp[name][il], rb[name][ir]
        out[name] = {w: series_difference(a[sl], b[sl]) for w, sl in win.items()}
        out[name]["agree_until"] = _agree_until(t, a, b)
    return out


def _position_stats(x: np.ndarray, y: np.ndarray) -> dict[str, float]:
    return {"mean_x": float(np.mean(x)), "mean_y": float(np.mean(y)),
            "std_x": float(np.std(x)), "std_y": float(np.std(y)),
            "front_x": float(np.max(x)), "tail_x": float(np.min(x)),
            "max_y": float(np.max(y))}


@dataclass
class Comparison:
    """Result of :func:`compare_lammps` (``report()`` is what the CLI prints)."""

    scene: str
    n_particles: int
    n_steps: int
    dt: float
    np: int
    threads: int
    differences: dict[str, Any]
    contacts: dict[str, float]
    final: dict[str, Any]
    speed: dict[str, Any]
    manifest: dict[str, Any]
    lammps: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    rockboost: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    machine: dict[str, Any] = field(default_factory=machine)
    directory: str | None = None
    chaos: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-able summary (without the series)."""
        return {k: getattr(self, k) for k in ("scene", "n_particles", "n_steps", "dt", "np",
                                               "threads", "differences", "contacts", "final",
                                               "speed", "machine", "directory", "chaos")} | {
            "not_exported": self.manifest.get("not_exported", []),
            "warnings": self.manifest.get("warnings", [])}

    def report(self) -> str:
        """Human-readable comparison."""
        d = self.differences
        lines = [f"scene {self.scene}: {self.n_particles} disks, {self.n_steps} steps of "
                 f"dt = {self.dt:.6g} s; LAMMPS {self.np} rank(s), rockboost {self.threads} "
                 "thread(s)",
                 f"time alignment: {d['alignment']}",
                 f"impact (rockboost's first floor contact): t = {_t(d['t_impact'])} s; "
                 f"through impact until the post-impact peak of |p_x|: t = {d['t_through']:.6g} s; "
                 f"run ends t = {d['t_end']:.6g} s ({d['n_samples']} samples)",
                 "difference max|LAMMPS - rockboost| / max|rockboost| over the window:",
                 f"  {'series':<10} {'to impact':>10} {'through':>10} {'full run':>10} "
                 f"{'< 2 % until t':>14}"]
        for name in (k for k in [*SERIES, *BONDED_SERIES] if k in d):
            s = d[name]
            lines.append(f"  {name:<10} {_pc(s['to_impact']):>10} {_pc(s['through_impact']):>10} "
                         f"{_pc(s['full']):>10} {s['agree_until']:>14.6g}")
        if self.chaos is not None:
            ch = self.chaos
            lines.append(f"chaos floor: rockboost vs rockboost with positions perturbed by "
                         f"{ch['perturbation']:.3g} x R (same metric):")
            for name in (k for k in [*SERIES, *BONDED_SERIES] if k in ch):
                s = ch[name]
                lines.append(f"  {name:<10} {_pc(s['to_impact']):>10} "
                             f"{_pc(s['through_impact']):>10} {_pc(s['full']):>10} "
                             f"{s['agree_until']:>14.6g}")
        c = self.contacts
        lines.append(f"pair contacts per disk (mean over samples / final): LAMMPS "
                     f"{c['lammps_mean']:.4g} / {c['lammps_final']:.4g}, rockboost "
                     f"{c['rockboost_mean']:.4g} / {c['rockboost_final']:.4g}")
        f = self.final
        lines.append("final positions (m):      " + "  ".join(
            f"{k}" for k in f["lammps"]))
        lines.append("  LAMMPS    " + "  ".join(f"{v:.6g}" for v in f["lammps"].values()))
        lines.append("  rockboost " + "  ".join(f"{v:.6g}" for v in f["rockboost"].values()))
        lines.append(f"  per-disk distance LAMMPS-rockboost: rms {f['rms_distance']:.4g} m, "
                     f"max {f['max_distance']:.4g} m (radius {f['radius']:.4g} m)")
        sp = self.speed
        lines.append(f"speed (particle-steps/s, same call): LAMMPS {sp['lammps']:.4g} "
                     f"({self.np} rank(s), loop time {sp['lammps_loop_s']:.4g} s), rockboost "
                     f"{sp['rockboost']:.4g} (warm advance, {self.threads} thread(s); first "
                     f"chunk {sp['rockboost_first_chunk_s']:.3g} s incl. any compile), ratio "
                     f"rockboost/LAMMPS {sp['ratio']:.3g}")
        lines.append(f"machine: {self.machine['cpu']}, {self.machine['cores']} cores")
        for item in self.manifest.get("not_exported", []):
            lines.append(f"NOT EXPORTED: {item['effect']}: {item['reason']}")
        for w in self.manifest.get("warnings", []):
            lines.append(f"WARNING: {w}")
        return "\n".join(lines)

    def plot(self, path: str | Path) -> Path:
        """Write a PNG of the five series of both codes and their difference."""
        d = self.differences
        return plot_histories(
            self.lammps, self.rockboost, self.dt, path,
            diff_title="|LAMMPS - rockboost| / running max|rockboost|",
            marks=((d["t_impact"], "-"), (d["t_through"], "--")),
            suptitle=f"{self.scene}: rockboost vs LAMMPS ({self.n_particles} disks; grey: "
                     "impact, dashed: post-impact peak of |p_x|)")


def plot_histories(lm: dict[str, np.ndarray], rb: dict[str, np.ndarray], dt: float,
                   path: str | Path, *, suptitle: str, diff_title: str,
                   marks: tuple[tuple[float | None, str], ...] = ()) -> Path:
    """PNG of the :data:`SERIES` of LAMMPS (``lm``) and rockboost (``rb``), aligned by step,
    and of their running normalised difference.

    Where a series ``q`` comes with ``q_se`` (ensemble means), a ±2 SE band is drawn.
    ``marks`` are ``(t, line style)`` pairs drawn as grey verticals on every panel (``t``
    None: not drawn).  Returns the path written.

    Examples
    --------
    >>> import tempfile
    >>> s = {"step": np.arange(3), **{k: np.arange(3.0) for k in SERIES}}
    >>> other = {k: v + 0.01 if k != "step" else v for k, v in s.items()}
    >>> p = plot_histories(other, s, 0.1, Path(tempfile.mkdtemp()) / "h.png", suptitle="x",
    ...                    diff_title="d", marks=((0.1, "-"), (None, "--")))
    >>> p.is_file()
    True
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    common, il, ir = np.intersect1d(lm["step"], rb["step"], return_indices=True)
    t = common * dt
    names = series_names(lm, rb)
    ncol = 3 if len(names) <= 5 else 4
    fig, axes = plt.subplots(2, ncol, figsize=(4.3 * ncol, 6.5), constrained_layout=True)
    panels = [*names, "diff"] + [""] * (2 * ncol - len(names) - 1)
    for ax, name in zip(axes.ravel(), panels, strict=True):
        if not name:
            ax.axis("off")
            continue
        if name == "diff":
            for key in names:
                sc = np.maximum.accumulate(np.abs(rb[key][ir]))
                with np.errstate(divide="ignore", invalid="ignore"):
                    rel = np.abs(lm[key][il] - rb[key][ir]) / np.where(sc > 0, sc, np.nan)
                ax.semilogy(t, rel, label=key)
            ax.axhline(AGREE, color="k", lw=0.8, ls=":")
            ax.set_title(diff_title, fontsize=9)
        else:
            for src, idx, lab, ls in ((rb, ir, "rockboost", "-"), (lm, il, "LAMMPS", "--")):
                mu = src[name][idx]
                ax.plot(t, mu, ls, label=lab)
                if f"{name}_se" in src:
                    se = src[f"{name}_se"][idx]
                    ax.fill_between(t, mu - 2 * se, mu + 2 * se, alpha=0.25)
            ax.set_title({**SERIES, **BONDED_SERIES}[name], fontsize=9)
        ax.legend(fontsize=7)
        for tt, ls in marks:
            if tt is not None:
                ax.axvline(tt, color="grey", lw=0.7, ls=ls)
        ax.set_xlabel("t (s)")
    fig.suptitle(suptitle, fontsize=10)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _pc(x: float) -> str:
    return f"{100 * x:.3g} %" if math.isfinite(x) else "inf"


def _t(x: float | None) -> str:
    return "none" if x is None else f"{x:.6g}"


def compare_lammps(scene: Scene, *, out: str | Path | None = None, nprocs: int = 1,
                   threads: int = 1, timeout: float | None = 3600.0,
                   quiet: bool = True, perturbation: float | None = None) -> Comparison:
    """Export ``scene``, run LAMMPS and rockboost on it and compare (module docstring).

    Parameters
    ----------
    scene : Scene
        A scene that :func:`~dem.lammps.export.export_scene` accepts.
    out : path, optional
        Folder for the export, LAMMPS's log and dump and ``compare.json`` (default: a
        temporary folder, deleted).
    nprocs : int, optional
        LAMMPS MPI ranks (``-var bal 1`` is set when nprocs > 1).
    threads : int, optional
        rockboost engine threads.
    timeout : float, optional
        Seconds allowed to LAMMPS.
    quiet : bool, optional
        Do not print the export summary.
    perturbation : float, optional
        Also run rockboost from positions perturbed by this fraction of the radius
        (Gaussian, seed 0) and report the same differences between the two rockboost runs
        (``Comparison.chaos``): the floor below which LAMMPS and rockboost cannot agree
        when round-off is amplified by the dynamics.

    Returns
    -------
    Comparison

    Raises
    ------
    LammpsNotFound
        If ``lmp`` (or ``mpirun``) is missing.
    SceneError
        If the scene cannot be exported, or ``perturbation`` is outside 0 … 1e-3
        (:func:`perturbed`; checked before LAMMPS runs).

    Examples
    --------
    >>> import dem
    >>> c = compare_lammps(dem.load_scene("bench_kink", n_particles=100))  # doctest: +SKIP
    >>> c.differences["px"]["full"] < 0.02  # doctest: +SKIP
    True
    """
    # the perturbed copy first: a bad perturbation is refused before LAMMPS runs
    other = perturbed(scene, perturbation, 0) if perturbation else None
    with tempfile.TemporaryDirectory(prefix="rockboost_cmp_") as tmp:
        d = Path(out) if out is not None else Path(tmp)
        ex = export_scene(scene, d, quiet=quiet)
        run = run_lammps(ex.input_path, {"bal": 1 if nprocs > 1 else 0}, np=nprocs,
                         log_path=d / "log.lammps", cwd=d, timeout=timeout)
        dump = parse_dump((d / "final.dump").read_text())
    lm = lammps_series(run)
    rbo = run_rockboost(scene, threads=threads)
    rb = rbo["series"]
    ev = rbo["events"].get("first_floor_contact")
    t_imp = float(ev["t"]) if ev else None
    diffs = compare_series(lm, rb, scene.dt, t_imp)
    chaos = None
    if other is not None:
        chaos = compare_series(run_rockboost(other, threads=threads)["series"], rb, scene.dt,
                               t_imp)
        chaos["perturbation"] = perturbation
    order = np.argsort(dump["id"])
    xl, yl = dump["x"][order], dump["y"][order]
    xr, yr = rbo["final"]["x"], rbo["final"]["y"]
    dist = np.hypot(xl - xr, yl - yr)
    final = {"lammps": _position_stats(xl, yl), "rockboost": _position_stats(xr, yr),
             "rms_distance": float(np.sqrt(np.mean(dist**2))),
             "max_distance": float(np.max(dist)),
             "radius": float(np.median(scene.particles.radius))}
    contacts = {"lammps_mean": float(np.mean(lm["contacts"])),
                "lammps_final": float(lm["contacts"][-1]),
                "rockboost_mean": float(np.mean(rb["contacts"])),
                "rockboost_final": float(rb["contacts"][-1])}
    lrate = run.particle_steps_per_second
    rrate = rbo["timing"]["particle_steps_per_s"]
    speed = {"lammps": lrate, "lammps_loop_s": run.last.loop_time, "rockboost": rrate,
             "rockboost_first_chunk_s": rbo["timing"]["first_chunk_s"],
             "rockboost_build_s": rbo["timing"]["build_s"],
             "ratio": rrate / lrate if lrate and math.isfinite(lrate) else math.nan}
    cmp = Comparison(scene=scene.name, n_particles=scene.n_particles, n_steps=scene.n_steps,
                     dt=scene.dt, np=nprocs, threads=threads, differences=diffs,
                     contacts=contacts, final=final, speed=speed, manifest=ex.manifest,
                     lammps=lm, rockboost=rb, directory=str(out) if out is not None else None,
                     chaos=chaos)
    if out is not None:
        (Path(out) / "compare.json").write_text(json.dumps(cmp.to_dict(), indent=2,
                                                           default=float))
    return cmp
