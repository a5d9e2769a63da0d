"""Two-clast model (SI Text S3): deposit stretching R₂ − R₁ vs slope angle and mass ratio.

A block of mass M reaching the kink with horizontal speed U splits into two clasts; the small
one (M₂) takes the destroyed vertical kinetic energy less the fragmentation energy f as extra
horizontal speed K U; on a floor with friction μ the deposit stretches by
R₂ − R₁ = U² (K² + 2K)/(2 μ g) (``boost.two_clast``).  Below the critical angle β_c the block
does not break and the stretching is zero.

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

import boost
from paper_figures import style
from paper_figures.core import check_tier, command_line

NAME = "two_clast_stretching"
U = 10.0            # m/s, horizontal speed at the kink
MASS = 1.0e6        # kg
FRICTION = 0.5      # floor friction coefficient
GRAVITY = 9.81      # m/s^2
CRITICAL_DEG = 20.0  # choose f so that beta_c = 20 deg
FRAG_ENERGY = 0.5 * MASS * U**2 * math.tan(math.radians(CRITICAL_DEG)) ** 2  # J
MASS_RATIOS = (2.0, 5.0, 10.0, 100.0)
SLOPES = (30.0, 45.0, 60.0, 75.0)


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw R₂ − R₁ vs β (several M/M₂) and vs M/M₂ (several β); write PNG, PDF, caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
        "full" samples more finely.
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
    npts = 300 if tier == "fast" else 2000
    beta = np.linspace(0.0, 85.0, npts)
    ratios = np.logspace(0.0, 3.0, npts)
    with style.figure_style():
        fig, (ax, bx) = style.subplots(1, 2, height=3.0)
        for k, q in enumerate(MASS_RATIOS):
            r = boost.two_clast(beta, U, MASS, MASS / q, FRAG_ENERGY, FRICTION, GRAVITY)
            s = np.where(np.asarray(r.fragmented), r.stretching, np.nan)
            ax.plot(beta, s, color=style.COLORS[k], label=f"M/M$_2$ = {q:g}")
        ax.axvline(CRITICAL_DEG, color="k", lw=0.8, ls="--")
        ax.text(CRITICAL_DEG + 1.0, 0.15, f"β$_c$ = {CRITICAL_DEG:g}°\n(no break below)",
                fontsize=6.5, va="bottom", transform=ax.get_xaxis_transform())
        ax.set_yscale("log")
        ax.set_xlim(0, 85)
        ax.set_ylim(1e-1, 1e5)
        ax.set_xlabel("slope angle β (°)")
        ax.set_ylabel("deposit stretching R$_2$ − R$_1$ (m)")
        ax.set_title("vs slope angle")
        ax.legend(loc="lower right")
        style.panel_label(ax, "a")
        for k, b in enumerate(SLOPES):
            r = boost.two_clast(b, U, MASS, MASS / ratios, FRAG_ENERGY, FRICTION, GRAVITY)
            bx.plot(ratios, r.stretching, color=style.COLORS[k], label=f"β = {b:g}°")
        bx.set_xscale("log")
        bx.set_yscale("log")
        bx.set_xlabel("mass ratio M/M$_2$ (–)")
        bx.set_ylabel("deposit stretching R$_2$ − R$_1$ (m)")
        bx.set_title("vs mass ratio")
        bx.legend(loc="lower right")
        style.panel_label(bx, "b")
        fig.suptitle(f"Two-clast model: U = {U:g} m/s, M = {MASS:.0e} kg, f = {FRAG_ENERGY:.3g} J, "
                     f"μ = {FRICTION:g}, g = {GRAVITY:g} m/s²", fontsize=8)
        paths = style.save(fig, out_dir, NAME)
    paths.append(style.write_caption(
        out_dir, NAME, title="two-clast deposit stretching [De Blasio & Crosta 2015, SI Text S3]",
        shows=("Longitudinal stretching of the deposit R2 − R1 = U²(K² + 2K)/(2μg) (m, log scale) "
               "of the two-clast model (boost.two_clast): (a) vs slope angle β (degrees) for "
               f"M/M2 = {', '.join(f'{q:g}' for q in MASS_RATIOS)}; (b) vs M/M2 for β = "
               f"{', '.join(f'{b:g}' for b in SLOPES)}°. Inputs: horizontal speed U = {U:g} m/s, "
               f"M = {MASS:.0e} kg, fragmentation energy f = {FRAG_ENERGY:.4g} J (chosen so that "
               f"the critical angle tan²β_c = 2f/(MU²) is {CRITICAL_DEG:g}°: no fragmentation, no "
               f"stretching below it, dashed line), floor friction μ = {FRICTION:g}, g = {GRAVITY:g} m/s²."),
        data="closed form boost.two_clast; no DEM run.",
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
