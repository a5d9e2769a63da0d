"""Damage ratio, fragment number and nominal size vs impact strain rate (Zhao 2017 Figs 9–10).

Needs scene ``s2_zhao2017`` (the bonded DEM).  Per slope angle: impact strain rate v_v/l (vertical
speed of the mass centre at the first floor contact over the initial block length along the
slope, ``dem.observables.impact_strain_rate``), final damage ratio D
(``dem.observables.damage_ratio``), number of fragments (≥ 10 bonded disks) and their mean
nominal size.  Zhao et al.'s reported damage ratios at 40° and 90° are plotted at their strain
rates sqrt(2gH) sin β / l (H = 0.425 m, g = 1962 m/s², l = 0.095 m).

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> from paper_figures.synthetic import kink_result
>>> data = {b: kink_result(b, n=60, bonded=True, seed=int(b)) for b in (50.0, 90.0)}
>>> [p.suffix for p in make(Path(tempfile.mkdtemp()), data=data)]
['.png', '.pdf', '.txt']
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from paper_figures import style
from paper_figures.bonded import bonded_runs, damage_of, final_fragments, impact_strain_rate_of
from paper_figures.core import RunLog, check_tier, command_line
from paper_figures.dem_data import S2, key_label, ordered, s2_specs
from validation.reference import ref

NAME = "damage_vs_strain_rate"
ZHAO_H, ZHAO_G, ZHAO_L = 0.425, 1962.0, 0.095  # m, m/s^2, m (docs/scenes.md#s2-zhao2017)


def zhao_points() -> list[tuple[float, float, float]]:
    """``(slope_deg, strain_rate (1/s), damage)`` reported by Zhao et al. 2017.

    Examples
    --------
    >>> [(b, round(e), d) for b, e, d in zhao_points()]
    [(40.0, 276, 0.396), (90.0, 430, 0.649)]
    """
    out = []
    for b in (40.0, 90.0):
        d = ref("zhao2017_reported_values", "damage_ratio", condition=f"slope {b:g} deg").value
        rate = math.sqrt(2 * ZHAO_G * ZHAO_H) * math.sin(math.radians(b)) / ZHAO_L
        out.append((b, rate, d))
    return out


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw D, fragment count and mean nominal size vs strain rate; write PNG, PDF, caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
    cache : Path, optional
    data : mapping, optional
        ``{slope_deg: Result}`` of bonded runs (tests).

    Raises
    ------
    FigureUnavailable
        "needs scene 's2_zhao2017' (the bonded DEM)" while the scene does not exist.

    Examples
    --------
    >>> import tempfile
    >>> make(Path(tempfile.mkdtemp()))  # doctest: +SKIP
    """
    check_tier(tier)
    log = RunLog()
    runs = bonded_runs(S2, s2_specs(tier), tier, cache, data, log)
    rows = []
    for key, r in ordered(runs):
        table = final_fragments(r)
        rows.append((key, impact_strain_rate_of(r), damage_of(r), len(table),
                     float(np.mean(table.size)) if len(table) else math.nan))
    rate = np.array([x[1] for x in rows])
    with style.figure_style():
        fig, axes = style.subplots(1, 3, height=2.7)
        for ax, j, lab in zip(axes, (2, 3, 4), ("damage ratio D (–)", "number of fragments (–)",
                                                "mean nominal size d (–)"), strict=True):
            y = np.array([x[j] for x in rows], float)
            ax.plot(rate, y, "o-", color=style.COLORS[0], label="rockboost 2D DEM (S2)")
            for (key, e, *_), yy in zip(rows, y, strict=True):
                ax.annotate(f"{key:g}°" if isinstance(key, float) else str(key), (e, yy), fontsize=6, xytext=(3, 3), textcoords="offset points")
            ax.set_xlabel("impact strain rate v$_v$/l (1/s)")
            ax.set_ylabel(lab)
        for b, e, d in zhao_points():
            axes[0].plot([e], [d], "s", color=style.COLORS[1], mfc="w",
                         label="Zhao 2017 (3D), reported" if b == 40.0 else None)
        axes[0].legend(loc="upper left")  # the damage rises to the right
        for k, ax in enumerate(axes):
            style.panel_label(ax, "abc"[k])
        fig.suptitle("S2 bonded block: damage and fragmentation vs impact strain rate", fontsize=8)
        paths = style.save(fig, out_dir, NAME)
    table_txt = "; ".join(f"{key_label(k)}: rate {e:.4g} 1/s, D = {d:.3f}, N = {n}, d = {s:.3f}"
                          for k, e, d, n, s in rows)
    paths.append(style.write_caption(
        out_dir, NAME, title="damage, fragment number and size vs impact strain rate [Zhao et al. 2017, Figs 9-10]",
        shows=("(a) Final damage ratio D = broken/initial bonds, (b) number of fragments (≥ 10 disks "
               "joined by intact bonds), (c) their mean nominal size d = sqrt(A_f/A_0) (all "
               "dimensionless) vs the impact strain rate v_v/l (1/s; v_v the vertical speed of the "
               "mass centre at the first floor contact, l the initial block length along the slope), "
               "one point per slope angle. Squares: Zhao et al. 2017's reported D at 40° and 90° at "
               "their v_v/l = sqrt(2gH) sin β/l (3D, for the trend). " + table_txt + "."),
        data=log.text(),
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
