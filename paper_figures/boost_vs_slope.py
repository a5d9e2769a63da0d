"""Boost F vs slope angle β: the SI sector formula, the lab-frame model and Zhao 2017 Table 2.

Both models depend on the speeds only through v/U (U the speed along the slope at impact),
so the curves are drawn for v/U ∈ {0.5, 1, 2} and ε ∈ {0, 0.5} with M_f/M = 1.  The black
curve is the lab-frame ejection model (ours) at v = U, ε = 0: with nothing fitted it nearly
reproduces the "analytical" row of Zhao et al. (2017, Table 2), which the sector formula's
fixed angular shape cannot.  The table's 3D bonded DEM row is shown too.

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> paths = make(Path(tempfile.mkdtemp()))
>>> [p.name for p in paths]
['boost_vs_slope.png', 'boost_vs_slope.pdf', 'boost_vs_slope.txt']
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

import boost
from paper_figures import style
from paper_figures.core import check_tier, command_line
from validation.reference import load_table

NAME = "boost_vs_slope"
SPEED_RATIOS = (0.5, 1.0, 2.0)
RESTITUTIONS = (0.0, 0.5)
IMPACT_SPEED = 20.0  # m/s (Table 2's "impact velocity of 20 m/s"; only v/U matters)
TABLE = "zhao2017_table2_momentum_boost"


def table_points() -> dict[str, np.ndarray]:
    """Zhao 2017 Table 2 finite rows: ``slope_deg``, ``analytic`` and ``dem`` ratios.

    Examples
    --------
    >>> t = table_points()
    >>> t["slope_deg"].tolist(), t["analytic"].tolist()
    ([50.0, 60.0, 70.0, 80.0], [0.077, 0.179, 0.452, 1.296])
    """
    rows = [r for r in load_table(TABLE).rows if math.isfinite(float(r["analytic_ratio"]))]
    return {"slope_deg": np.array([float(r["slope_deg"]) for r in rows]),
            "analytic": np.array([float(r["analytic_ratio"]) for r in rows]),
            "dem": np.array([float(r["dem_ratio"]) for r in rows])}


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw F(β) curves with the Table 2 points; write PNG, PDF and caption.

    Parameters
    ----------
    out_dir : Path
        Output folder.
    tier : {"fast", "full"}
        "full" samples β more finely.
    cache : Path, optional
        Unused (no DEM run).
    data : optional
        Unused.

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
    beta = np.linspace(1.0, 88.0, 175 if tier == "fast" else 870)
    tab = table_points()
    with style.figure_style():
        fig, ax = style.subplots(1, 1, width=style.DOUBLE_COLUMN, height=3.4)
        for k, ratio in enumerate(SPEED_RATIOS):
            for j, eps in enumerate(RESTITUTIONS):
                F = boost.boost_ratio(beta, ratio * IMPACT_SPEED, IMPACT_SPEED, 1.0, eps)
                ax.plot(beta, F, color=style.COLORS[k], ls=style.LINESTYLES[j], lw=1.1,
                        label=f"SI sector formula, v/U = {ratio:g}, ε = {eps:g}")
        lab = boost.lab_frame_boost_ratio(beta, IMPACT_SPEED, IMPACT_SPEED, restitution=0.0,
                                          method="exact")
        ax.plot(beta, lab, color="k", lw=2.0, label="lab-frame model (ours), v = U, ε = 0")
        ax.plot(tab["slope_deg"], tab["analytic"], "s", color="k", mfc="w", ms=6, mew=1.3,
                label="Zhao 2017 Table 2, analytic row", zorder=5)
        ax.plot(tab["slope_deg"], tab["dem"], "D", color=style.COLORS[4], ms=5,
                label="Zhao 2017 Table 2, 3D DEM", zorder=5)
        ax.set_yscale("log")
        ax.set_ylim(1e-3, 30.0)
        ax.set_xlim(0.0, 90.0)
        ax.set_xticks(range(0, 91, 10))
        ax.set_xlabel("slope angle β (°)")
        ax.set_ylabel("boost ratio F = ΔP$_x$/P$_x$ (–)")
        ax.set_title("Momentum boost at the kink, M$_f$/M = 1")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        paths = style.save(fig, out_dir, NAME)
    lab_at = boost.lab_frame_boost_ratio(tab["slope_deg"], IMPACT_SPEED, IMPACT_SPEED,
                                         restitution=0.0, method="exact")
    rel = ", ".join(f"{b:g}°: {m:.3f} vs {t:.3f}" for b, m, t in
                    zip(tab["slope_deg"], lab_at, tab["analytic"], strict=True))
    paths.append(style.write_caption(
        out_dir, NAME, title="momentum boost ratio F vs slope angle β [Zhao et al. 2017, Table 2]",
        shows=("Boost ratio F = ΔP_x/P_x (dimensionless, log scale) vs slope angle β (degrees) of "
               "the SI sector formula (boost.boost_ratio, M_f/M = 1) for v/U = 0.5, 1, 2 (colours) "
               "and restitution ε = 0 (solid), 0.5 (dashed), and of the lab-frame ejection model "
               "(ours, boost.lab_frame_boost_ratio, method='exact', v = U = 20 m/s, ε = 0; thick "
               "black). Open squares: the 'analytical' row of Zhao et al. 2017 Table 2; diamonds: "
               "its 3D DEM row. The lab-frame model at v = U nearly reproduces the analytic row "
               f"with nothing fitted ({rel}); the sector formula's fixed angular shape cannot."),
        data=f"closed forms of boost/ and validation/reference/{TABLE}.csv; no DEM run.",
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
