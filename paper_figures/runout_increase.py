"""Runout increase ΔR/R = F² + 2F vs the boost F (SI Text S6), with the Zhao 2017 boosts.

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> [p.suffix for p in make(Path(tempfile.mkdtemp()))]
['.png', '.pdf', '.txt']
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

import boost
from paper_figures import style
from paper_figures.boost_vs_slope import table_points
from paper_figures.core import check_tier, command_line

NAME = "runout_increase"


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw ΔR/R vs F (linear and log-log); write PNG, PDF and caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
    cache, data : optional
        Unused (analytic figure).

    Returns
    -------
    list of Path

    Examples
    --------
    >>> import tempfile
    >>> len(make(Path(tempfile.mkdtemp())))
    3
    """
    check_tier(tier)
    tab = table_points()
    with style.figure_style():
        fig, (ax, bx) = style.subplots(1, 2, height=2.9)
        for a, F in ((ax, np.linspace(0.0, 1.5, 301)), (bx, np.logspace(-3, 1, 301))):
            a.plot(F, boost.runout_increase(F), color="k", label="ΔR/R = F² + 2F (SI 16)")
            a.plot(F, 2 * F, color="0.5", ls="--", lw=1.0, label="small-F limit 2F")
            for lab, col, mk, key in (("Zhao 2017 Table 2, analytic", style.COLORS[0], "s", "analytic"),
                                      ("Zhao 2017 Table 2, 3D DEM", style.COLORS[1], "D", "dem")):
                Fp = tab[key]
                a.plot(Fp, boost.runout_increase(Fp), mk, color=col, mfc="w", mew=1.2, label=lab)
                if a is ax:
                    for b, f in zip(tab["slope_deg"], Fp, strict=True):
                        if f <= 1.5:
                            a.annotate(f"{b:g}°", (f, float(boost.runout_increase(f))), fontsize=6,
                                       xytext=(4, -8 if key == "dem" else 4),
                                       textcoords="offset points", color=col)
            a.set_xlabel("boost F = ΔU$_x$/U$_x$ (–)")
            a.set_ylabel("runout increase ΔR/R (–)")
        ax.set_xlim(0, 1.5)
        ax.set_ylim(0, 5.0)
        ax.set_title("linear axes")
        ax.legend(loc="upper left")
        style.panel_label(ax, "a")
        bx.set_xscale("log")
        bx.set_yscale("log")
        bx.set_title("log-log axes")
        style.panel_label(bx, "b")
        paths = style.save(fig, out_dir, NAME)
    paths.append(style.write_caption(
        out_dir, NAME, title="runout increase vs boost [De Blasio & Crosta 2015, SI Text S6]",
        shows=("Relative runout increase ΔR/R (dimensionless) of a frictional slider (R = U_x²/(2μg)) "
               "whose horizontal speed is raised by the fraction F: ΔR/R = F² + 2F "
               "(boost.runout_increase, black) and its small-F limit 2F (dashed); (a) linear axes, "
               "(b) log-log. Markers: the boosts of Zhao et al. 2017 Table 2 (analytic row: squares; "
               "3D DEM row: diamonds, labelled with the slope angle) mapped through the same formula."),
        data="closed form boost.runout_increase and validation/reference/zhao2017_table2_momentum_boost.csv; no DEM run.",
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
