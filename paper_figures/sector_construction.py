"""The sector construction of the SI (Fig. S3): ejection directions A, B, C at the kink.

(a) Velocity space at the kink (β = 60°, v = 20 m/s): the three sectors of ejection angle γ,
one example fragment per sector with its velocity before (solid) and after (dashed) meeting
the terrain, and for the sector-B fragment the decomposition into the slope-parallel part
(kept) and the slope-normal part (reversed with restitution ε).  (b) The resulting
x-velocity v_x'(γ)/v over a full turn for ε = 0 and 0.5, with its mean
⟨v_x⟩/v = (1+ε) sin β (1 + sin β)/(2π) (``boost.momentum_gain``).

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> [p.suffix for p in make(Path(tempfile.mkdtemp()))]
['.png', '.pdf', '.txt']
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.patches import Wedge

import boost
from paper_figures import style
from paper_figures.core import check_tier, command_line

NAME = "sector_construction"
BETA_DEG = 60.0
SPEED = 20.0  # m/s
EPS = 0.5
EXAMPLES_DEG = {"A": 25.0, "B": 190.0, "C": 300.0}


def vx_after(gamma: np.ndarray, beta_deg: float, eps: float) -> np.ndarray:
    """x-velocity per unit ejection speed after the terrain, per sector (docs/model.md#sector-boost).

    Examples
    --------
    >>> vx_after(np.array([0.0]), 60.0, 0.0).tolist()
    [1.0]
    >>> g = np.linspace(0.0, 2 * np.pi, 200001)[:-1]
    >>> round(float(vx_after(g, 60.0, 0.5).mean()), 5) == round(
    ...     float(boost.momentum_gain(60.0, 1.0, 1.0, restitution=0.5)), 5)
    True
    """
    b = math.radians(beta_deg)
    g = np.mod(gamma, 2 * np.pi)
    out = np.cos(g)
    in_b = (g >= np.pi - b) & (g < 1.5 * np.pi)
    out = np.where(in_b, np.cos(g) - (1 + eps) * math.sin(b) * np.sin(g + b), out)
    return out


def _bounce(w: np.ndarray, n: np.ndarray, eps: float) -> np.ndarray:
    return w - (1 + eps) * float(np.dot(w, n)) * n


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw the sector construction and v_x'(γ); write PNG, PDF and caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
        Unused beyond validation (the figure is analytic).
    cache, data : optional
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
    b = math.radians(BETA_DEG)
    t = np.array([-math.cos(b), math.sin(b)])      # up-slope direction
    n = np.array([math.sin(b), math.cos(b)])       # outward slope normal
    v = SPEED
    with style.figure_style():
        fig, (ax, bx) = style.subplots(1, 2, width=style.DOUBLE_COLUMN, height=3.3,
                                       gridspec_kw={"width_ratios": [1.0, 1.25]})
        # sectors (angles in degrees for Wedge)
        R = 1.35 * v
        sectors = {"A": (0.0, 180.0 - BETA_DEG, "free flight"),
                   "B": (180.0 - BETA_DEG, 270.0, "hits the slope"),
                   "C": (270.0, 360.0, "hits the floor")}
        colors = {"A": style.COLORS[5], "B": style.COLORS[1], "C": style.COLORS[2]}
        for key, (a0, a1, what) in sectors.items():
            ax.add_patch(Wedge((0, 0), R, a0, a1, color=colors[key], alpha=0.13, lw=0))
            am = math.radians({"A": 60.0, "B": 240.0, "C": 335.0}[key])
            ax.text(0.8 * R * math.cos(am), 0.8 * R * math.sin(am), f"{key}\n{what}",
                    ha="center", va="center", fontsize=7, color=colors[key], fontweight="bold")
        # terrain: slope up-left, floor to the right
        L = 1.45 * v
        ax.plot([0, L * t[0]], [0, L * t[1]], color="0.3", lw=2.5, solid_capstyle="butt")
        ax.plot([0, L], [0, 0], color="0.3", lw=2.5)
        lp = 0.62 * L * t + 2.2 * n
        ax.text(lp[0], lp[1], f"slope, β = {BETA_DEG:g}°", rotation=-BETA_DEG, ha="center",
                va="center", fontsize=7, color="0.3", rotation_mode="anchor")
        ax.text(0.98 * L, -1.2, "floor", ha="right", va="top", fontsize=7, color="0.3")

        def arrow(p0: np.ndarray, d: np.ndarray, **kw: Any) -> None:
            ax.annotate("", xy=tuple(p0 + d), xytext=tuple(p0),
                        arrowprops={"arrowstyle": "-|>", "lw": kw.pop("lw", 1.4),
                                    "color": kw.pop("color", "k"), "ls": kw.pop("ls", "-"),
                                    "shrinkA": 0, "shrinkB": 0, "mutation_scale": 9})

        for key, gdeg in EXAMPLES_DEG.items():
            g = math.radians(gdeg)
            w = v * np.array([math.cos(g), math.sin(g)])
            arrow(np.zeros(2), w, color=colors[key])
            ax.text(*(1.06 * w), f"γ = {gdeg:g}°", fontsize=6.5, color=colors[key],
                    ha="left" if w[0] >= 0 else "right", va="bottom" if w[1] >= 0 else "top")
            if key == "B":
                wn = float(np.dot(w, n)) * n
                wt = float(np.dot(w, t)) * t
                arrow(np.zeros(2), wt, color="0.25", lw=1.0)
                arrow(wt, wn, color="0.25", lw=1.0)
                ax.text(*(0.5 * wt - 1.2 * n), "∥ kept", fontsize=6.5,
                        ha="right", va="center", color="0.25")
                ax.text(*(wt + 0.5 * wn + 1.5 * t), "⊥ reversed, × ε", fontsize=6.5,
                        ha="right", va="bottom", color="0.25")
                wb = _bounce(w, n, EPS)
                arrow(np.zeros(2), wb, color=colors[key], ls="--")
                ax.text(*(1.06 * wb), f"after bounce, ε = {EPS:g}", fontsize=6.5,
                        color=colors[key], ha="left", va="bottom")
            elif key == "C":
                wc = np.array([w[0], 0.0])
                arrow(np.zeros(2), wc, color=colors[key], ls="--")
                ax.text(wc[0] + 0.5, -0.8, "v$_x$ kept", fontsize=6.5, color=colors[key], ha="left",
                        va="top")
        ax.set_aspect("equal")
        ax.set_xlim(-1.5 * v, 1.5 * v)
        ax.set_ylim(-1.5 * v, 1.5 * v)
        ax.set_xlabel("velocity v$_x$ (m/s)")
        ax.set_ylabel("velocity v$_y$ (m/s)")
        ax.set_title(f"ejection at the kink, v = {v:g} m/s")
        style.panel_label(ax, "a")

        # (b) v_x'(gamma)
        g = np.linspace(0.0, 2 * np.pi, 721)
        for key, (a0, a1, _) in sectors.items():
            bx.axvspan(math.radians(a0), math.radians(a1), color=colors[key], alpha=0.13, lw=0)
            bx.text(math.radians(0.5 * (a0 + a1)), 1.12, key, ha="center", va="center",
                    color=colors[key], fontweight="bold")
        bx.plot(g, np.cos(g), color="0.6", lw=0.9, ls=":", label="no terrain: cos γ")
        for j, eps in enumerate((0.0, EPS)):
            (ln,) = bx.plot(g, vx_after(g, BETA_DEG, eps), color=style.COLORS[j * 3],
                            ls=style.LINESTYLES[j], label=f"v$_x$'/v, ε = {eps:g}")
            mean = float(boost.momentum_gain(BETA_DEG, 1.0, 1.0, restitution=eps))
            bx.axhline(mean, color=ln.get_color(), lw=0.8, ls="-.")
            bx.text(0.05, mean + 0.02, f"mean {mean:.3f}", ha="left", va="bottom",
                    fontsize=6.5, color=ln.get_color())
        bx.set_xlim(0, 2 * np.pi)
        bx.set_ylim(-1.3, 1.25)
        bx.set_xticks(np.arange(0, 2 * np.pi + 0.01, np.pi / 2),
                      ["0", "π/2", "π", "3π/2", "2π"])
        bx.set_xlabel("ejection angle γ (rad)")
        bx.set_ylabel("x-velocity after the terrain v$_x$'/v (–)")
        bx.set_title(f"sector integrand, β = {BETA_DEG:g}°")
        bx.legend(loc="lower left")
        style.panel_label(bx, "b")
        paths = style.save(fig, out_dir, NAME)
    paths.append(style.write_caption(
        out_dir, NAME, title="the sector construction at the kink [De Blasio & Crosta 2015, SI Fig. S3]",
        shows=(f"(a) Velocity space (m/s) at the kink for β = {BETA_DEG:g}°, ejection speed v = "
               f"{v:g} m/s: sector A (γ in [0, π−β), free flight), B ([π−β, 3π/2), hits the slope) "
               "and C ([3π/2, 2π), hits the floor). One fragment per sector (γ = "
               + ", ".join(f"{k}: {g:g}°" for k, g in EXAMPLES_DEG.items())
               + "): solid = ejection velocity, dashed = after the terrain. For B the grey arrows "
               "decompose it into the slope-parallel part (kept) and the slope-normal part "
               f"(reversed with restitution ε = {EPS:g}); for C the floor keeps v_x. "
               "(b) x-velocity after the terrain per unit ejection speed vs γ (rad) for ε = 0 and "
               f"{EPS:g}; horizontal lines: the means (1+ε) sin β (1+sin β)/(2π) from "
               "boost.momentum_gain, equal to the averages of the curves."),
        data="closed forms (docs/model.md#sector-boost, boost.momentum_gain); no DEM run.",
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
