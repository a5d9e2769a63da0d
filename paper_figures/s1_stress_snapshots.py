"""DEM S1 at the kink coloured by the stress proxy, and the stress maximum along the path.

One S1 run (β = 60°, snapshots every 0.05 s via ``run__snapshot_interval``).  (a–c) Disks
near the kink before the first floor contact, at the stress peak and after it, coloured by
σ_i = (Σ_j |T_ij| + |Z_i|)/(2RT) (log scale, Pa).  (d) The maximum of σ over all snapshots
in bins of one disk diameter along x (kink at x = 0, slope at x < 0), with the run's
recorded peak (every step, not only at snapshots).  De Blasio & Crosta's point: the maximum
is at the kink.

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> from paper_figures.synthetic import kink_result
>>> paths = make(Path(tempfile.mkdtemp()), data=kink_result(60.0, n=12))
>>> [p.suffix for p in paths]
['.png', '.pdf', '.txt']
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import EllipseCollection
from matplotlib.colors import LogNorm

from paper_figures import style
from paper_figures.core import RunLog, check_tier, command_line, slope_of
from paper_figures.dem_data import stress_run, stress_spec

NAME = "s1_stress_snapshots"
MAX_WINDOW_X = 110.0  # m, right edge of the snapshot panels at most


def pick_snapshots(result: Any) -> list[tuple[str, int]]:
    """Indices of the snapshots before impact, at the stress peak and after it.

    "before": the last snapshot at least 0.5 s before the first floor contact (or the first);
    "at": the snapshot closest to the time of the run's stress peak (``Result.stress_peak()``);
    "after": the first snapshot 2 s after that (or the last).

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> [k for k, _ in pick_snapshots(kink_result(60.0, n=6))]
    ['before impact', 'at the stress peak', 'after impact']
    """
    ts = np.array([float(s["t"]) for s in result.snapshots])
    t_c = float(result.first_floor_contact()["t"])
    t_p = float(result.stress_peak()["t"])
    before = int(np.searchsorted(ts, t_c - 0.5, side="right") - 1)
    at = int(np.argmin(np.abs(ts - t_p)))
    after = int(min(np.searchsorted(ts, t_p + 2.0), ts.size - 1))
    return [("before impact", max(before, 0)), ("at the stress peak", at), ("after impact", after)]


def window(result: Any, indices: list[int]) -> tuple[tuple[float, float], tuple[float, float]]:
    """x and y limits (m) holding every disk of the given snapshots (x capped at 110 m).

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> (x0, x1), (y0, y1) = window(kink_result(60.0, n=6), [0, 5])
    >>> x0 < 0 < x1 and y0 < 0 < y1
    True
    """
    xs = np.concatenate([np.asarray(result.snapshots[i]["x"]) for i in indices])
    ys = np.concatenate([np.asarray(result.snapshots[i]["y"]) for i in indices])
    r = float(np.max(result.snapshots[0]["radius"]))
    x0 = min(float(xs.min()) - 2 * r, -2 * r)
    x1 = min(max(float(xs.max()) + 2 * r, 2 * r), MAX_WINDOW_X)
    return (x0, x1), (-2 * r, float(ys.max()) + 2 * r)


def disks(ax: Any, x: np.ndarray, y: np.ndarray, r: np.ndarray, c: np.ndarray, norm: Any,
          cmap: str = "inferno") -> Any:
    """Draw disks of true radius (data units) coloured by ``c``; returns the collection.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> col = disks(ax, np.zeros(2), np.zeros(2), np.ones(2), np.ones(2), LogNorm(0.1, 10))
    >>> plt.close(fig)
    """
    cm = plt.get_cmap(cmap).with_extremes(under="0.85")
    col = EllipseCollection(2 * r, 2 * r, np.zeros_like(r), units="xy", offsets=np.c_[x, y],
                            offset_transform=ax.transData, cmap=cm, norm=norm,
                            edgecolors="0.3", linewidths=0.2)
    col.set_array(np.asarray(c, float))
    ax.add_collection(col)
    return col


def terrain(ax: Any, slope_deg: float, x_min: float, x_max: float) -> None:
    """Draw the slope (x < 0) and the floor (x > 0) of a kink at the origin.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots(); terrain(ax, 60.0, -10.0, 10.0); plt.close(fig)
    """
    tb = np.tan(np.radians(slope_deg)) if slope_deg < 90 else 1e6
    xs = min(x_min, 0.0)
    ax.plot([xs, 0.0, x_max], [-xs * tb, 0.0, 0.0], color="0.35", lw=1.2, zorder=0)


def stress_norm(result: Any) -> LogNorm:
    """Log colour scale from max σ / 1e4 to max σ over the snapshots (Pa).

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> n = stress_norm(kink_result(60.0, n=6)); round(n.vmax / n.vmin)
    10000
    """
    smax = max(float(np.max(s["stress_proxy"])) for s in result.snapshots)
    smax = smax if smax > 0 else 1.0
    return LogNorm(vmin=smax / 1e4, vmax=smax)


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw three stress snapshots and the stress profile; write PNG, PDF and caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
        Sets the run (``deblasio2015_s1_dem.N_PARTICLES[tier]`` disks).
    cache : Path, optional
        Run cache (default the validation job's).
    data : dem.Result, optional
        Use this run instead (tests).

    Returns
    -------
    list of Path

    Examples
    --------
    >>> import tempfile
    >>> make(Path(tempfile.mkdtemp()))  # doctest: +SKIP
    """
    from dem.observables.force_front import peak_stress_profile

    check_tier(tier)
    log = RunLog()
    res = stress_run(tier, cache, data, log)
    beta = slope_of(res, 60.0)
    picks = pick_snapshots(res)
    norm = stress_norm(res)
    peak = res.stress_peak()
    with style.figure_style():
        wx, wy = window(res, [i for _, i in picks])
        top = 2.0 * (wy[1] - wy[0]) / (wx[1] - wx[0]) + 0.75
        fig = style.figure(height=top + 2.1)
        gs = fig.add_gridspec(2, 3, height_ratios=[top, 2.1])
        axes = [fig.add_subplot(gs[0, k]) for k in range(3)]
        px = fig.add_subplot(gs[1, :])
        col = None
        for k, (ax, (label, i)) in enumerate(zip(axes, picks, strict=True)):
            s = res.snapshots[i]
            sig = np.asarray(s["stress_proxy"], float)
            terrain(ax, beta, wx[0], wx[1])
            col = disks(ax, s["x"], s["y"], s["radius"], sig, norm)
            ax.set_xlim(*wx)
            ax.set_ylim(*wy)
            ax.set_aspect("equal")
            ax.set_title(f"{label}, t = {float(s['t']):.2f} s", fontsize=7.5)
            ax.set_xlabel("x (m)")
            if k == 0:
                ax.set_ylabel("y (m)")
            style.panel_label(ax, "abc"[k])
        assert col is not None
        cb = fig.colorbar(col, ax=axes, shrink=0.8, pad=0.01, extend="min")
        cb.set_label("stress proxy σ (Pa)")
        xc, smax = peak_stress_profile(res.snapshots)
        px.semilogy(xc, smax, drawstyle="steps-mid", color=style.COLORS[0],
                    label="max σ over all snapshots, per disk-diameter bin")
        px.axvline(0.0, color="k", lw=0.8, ls="--", label="kink (x = 0)")
        px.plot([peak["x"]], [peak["sigma"]], "*", color=style.COLORS[1], ms=10,
                label=f"run peak (every step): x = {peak['x']:.1f} m, t = {peak['t']:.2f} s")
        px.set_xlabel("position along the path x (m); slope at x < 0, floor at x > 0")
        px.set_ylabel("max stress proxy σ (Pa)")
        px.legend(loc="upper right")
        style.panel_label(px, "d")
        fig.suptitle(f"DEM S1 (s1_kink), β = {beta:g}°, {len(res.snapshots[0]['x'])} disks",
                     fontsize=8.5)
        paths = style.save(fig, out_dir, NAME)
    spec = stress_spec(tier)
    paths.append(style.write_caption(
        out_dir, NAME, title="S1 stress proxy at the kink [De Blasio & Crosta 2015, Figs 1-2]",
        shows=(f"DEM S1 (scene s1_kink, β = {beta:g}°): (a-c) disks (true size, x and y in m, kink at "
               "the origin) coloured by the stress proxy σ_i = (Σ_j|T_ij| + |Z_i|)/(2RT) on a log "
               "colour scale (Pa; disks below 1e-4 of the maximum, e.g. without contacts, light grey) at "
               + ", ".join(f"{lab} (t = {float(res.snapshots[i]['t']):.2f} s)" for lab, i in picks)
               + ". 'before' is ≥ 0.5 s before the first floor contact, 'at' the snapshot closest "
               "to the run's stress peak, 'after' 2 s later. (d) Maximum σ (Pa, log) over all "
               "snapshots per x-bin one disk diameter wide vs position x (m); the star is the run's "
               "peak recorded at every step (Result.stress_peak()); the dashed line the kink."),
        data=(f"run {spec.label()} (snapshot interval {spec.overrides['run__snapshot_interval']} s). "
              + log.text()),
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
