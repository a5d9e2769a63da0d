"""Horizontal and vertical momentum vs normalised time for several slope angles (Zhao 2017 Fig. 8a).

Rows: S1 granular (the runs of the validation case ``deblasio2015_s1_dem``) and, once the bonded scenes are present
scene ``s2_zhao2017``, the bonded S2 block.  Time is (t − t_c)/sqrt(2H/g), counted from the
first floor contact t_c of each run, with H the drop (release) height of the scene and g its
gravity.

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> from paper_figures.synthetic import kink_result
>>> data = {"s1_kink": {b: kink_result(b, n=6) for b in (50.0, 70.0)}}
>>> [p.suffix for p in make(Path(tempfile.mkdtemp()), data=data)]
['.png', '.pdf', '.txt']
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from paper_figures import style
from paper_figures.core import RunLog, check_tier, command_line, gravity_of
from paper_figures.dem_data import (
    S1,
    S2,
    family_label,
    key_label,
    normalise,
    ordered,
    s1_specs,
    s2_specs,
    scene_runs,
)

NAME = "momentum_vs_time"
#: where the scenes keep the drop height H (m): S2's block ``release_height``, S1's mass
#: ``drop_height`` (key paths of :meth:`dem.Result.param`)
HEIGHT_PARAMS = ("particles__block__release_height", "particles__mass__drop_height")


def drop_height(result: Any) -> float | None:
    """Drop height H (m) of a run's scene (:data:`HEIGHT_PARAMS`), None when it has none.

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> drop_height(kink_result(60.0, n=3, drop_height=40.0))
    40.0
    """
    for name in HEIGHT_PARAMS:
        h = result.param(name, None)
        if h is not None:
            return float(h)
    return None


def time_scale(result: Any) -> tuple[float, str]:
    """``(sqrt(2H/g) (s), axis label)``; (1 s, a label in s) when the scene has no drop height.

    H is the scene's drop height (:func:`drop_height`).

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> round(time_scale(kink_result(60.0, n=3))[0], 3)   # sqrt(2 * 40 m / 9.81 m/s^2)
    2.856
    """
    H = drop_height(result)
    if H is None:
        return 1.0, "time since first floor contact t − t$_c$ (s)"
    g = gravity_of(result)
    return math.sqrt(2.0 * float(H) / g), "normalised time (t − t$_c$)/√(2H/g) (–)"


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw p_x(t) and p_y(t) per scene and slope; write PNG, PDF and caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
        Selects the runs (``deblasio2015_s1_dem.runs(tier)``; S2 slopes).
    cache : Path, optional
        Run cache (default the validation job's).
    data : mapping, optional
        ``{scene: {slope_deg: Result}}`` (or ``{slope_deg: Result}`` for S1) instead of runs.

    Returns
    -------
    list of Path

    Examples
    --------
    >>> import tempfile
    >>> make(Path(tempfile.mkdtemp()))  # doctest: +SKIP
    """
    check_tier(tier)
    log = RunLog()
    inj = normalise(data, S1)
    groups: dict[str, dict[Any, Any]] = {}
    s1 = scene_runs(S1, s1_specs(tier), inj, cache, log, tier=tier, required=True)
    assert s1 is not None
    groups[S1] = s1
    s2 = scene_runs(S2, s2_specs(tier), inj, cache, log, tier=tier, required=False)
    if s2:
        groups[S2] = s2
    hg: dict[str, tuple[Any, float]] = {}
    with style.figure_style():
        nrow = len(groups)
        fig, axes = style.subplots(nrow, 2, height=2.7 * nrow, squeeze=False)
        for row, (scene, runs) in enumerate(groups.items()):
            ymax = max(max(float(np.max(np.abs(r.series["px"]))), float(np.max(np.abs(r.series["py"]))))
                       for r in runs.values())
            fac, unit = style.si_scale(ymax, "kg m/s")
            xlabel = "t"
            for k, (beta, r) in enumerate(ordered(runs)):
                ts, xlabel = time_scale(r)
                hg[scene] = (drop_height(r), gravity_of(r))
                try:
                    tc = float(r.first_floor_contact()["t"])
                except Exception:
                    tc = 0.0
                t = (np.asarray(r.series["t"]) - tc) / ts
                c = style.COLORS[k % len(style.COLORS)]
                lab = key_label(beta)
                axes[row, 0].plot(t, np.asarray(r.series["px"]) / fac, color=c, label=lab)
                axes[row, 1].plot(t, np.asarray(r.series["py"]) / fac, color=c, label=lab)
                try:
                    ev = r.first_floor_contact()
                    for j, key in enumerate(("px", "py")):
                        axes[row, j].plot([(ev["t"] - tc) / ts], [ev[key] / fac], "o", color=c, mfc="w",
                                          ms=4)
                except Exception:
                    pass
            for j, comp in enumerate(("horizontal momentum p$_x$", "vertical momentum p$_y$")):
                ax = axes[row, j]
                ax.set_xlabel(xlabel)
                ax.set_ylabel(f"{comp} ({unit})")
                ax.set_title(family_label(scene, runs), fontsize=7.5)
                ax.axhline(0.0, color="k", lw=0.5)
                style.panel_label(ax, "abcdef"[2 * row + j])
            axes[row, 1].legend(loc="lower right", title="○ first floor contact", title_fontsize=6.5)
        paths = style.save(fig, out_dir, NAME)
    missing = "" if S2 in groups else (" The bonded S2 row is absent: scene 's2_zhao2017' (the bonded DEM) "
                                         "does not exist yet.")
    paths.append(style.write_caption(
        out_dir, NAME, title="momentum components vs normalised time [Zhao et al. 2017, Fig. 8a]",
        shows=("Total horizontal (left) and vertical (right) momentum of the mobile disks (kg m/s, SI "
               "prefix on the axis) vs normalised time since the first floor contact (t − t_c)/√(2H/g) (H the "
               "drop/release height of the scene, g its gravity: "
               + "; ".join(f"{sc}: H = {h} m, g = {g:g} m/s²" for sc, (h, g) in hg.items())
               + ") for each slope angle β; open circles (at 0): the first floor contact, where p_h0 of the boost "
               "is taken. Rows: " + ", ".join(family_label(s, r) for s, r in groups.items()) + "."
               + missing),
        data=log.text(),
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
