"""Power-law moments I_n through s = 0 (SI Text S5): continuity of ``boost.powerlaw_moment``.

I_n = K Aⁿ (C^s − c^s)/s with s = 1 − α − nγ, and K Aⁿ ln(C/c) at s = 0.  (a) I₀, I₁, I₂ vs
the mass exponent α straddling their s = 0 points; (b) the zoom |s| ≤ 1e-6: I₁(s)/I₁(0) − 1
is a straight line through zero, as the high-precision reference (mpmath, 50 digits) says;
(c) relative error against that reference for |s| from 1e-16 to 1e-6: rockboost stays at
rounding while the naive formula (C^s − c^s)/s in floating point loses digits as s → 0.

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
from boost.powerlaw import truncated_power_integral
from paper_figures import style
from paper_figures.core import check_tier, command_line

NAME = "powerlaw_continuity"
K, A, GAMMA = 1.0, 1.0, 0.25       # kg^alpha, m/s kg^gamma, speed exponent
M_MIN, M_MAX = 1.0, 1.0e18         # kg (C/c = 1e18, as in real rock avalanches)
ZOOM = 1e-6


def reference_integral(s: np.ndarray, c: float = M_MIN, C: float = M_MAX) -> np.ndarray:
    """(C^s − c^s)/s (ln(C/c) at s = 0) with mpmath at 50 digits, rounded to float.

    Examples
    --------
    >>> round(float(reference_integral(np.array([0.0]), 1.0, 10.0)[0]), 12)
    2.302585092994
    """
    import mpmath

    with mpmath.workdps(50):
        out = []
        for x in np.asarray(s, float):
            xm = mpmath.mpf(float(x))
            if xm == 0:
                out.append(float(mpmath.log(mpmath.mpf(C) / c)))
            else:
                out.append(float((mpmath.power(C, xm) - mpmath.power(c, xm)) / xm))
    return np.array(out)


def naive_integral(s: np.ndarray, c: float = M_MIN, C: float = M_MAX) -> np.ndarray:
    """The textbook formula (C**s − c**s)/s in float64 (NaN at s = 0).

    Examples
    --------
    >>> naive_integral(np.array([1.0]), 1.0, 10.0).tolist()
    [9.0]
    """
    s = np.asarray(s, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(s == 0, np.nan, (C**s - c**s) / np.where(s == 0, 1.0, s))


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw the three continuity panels; write PNG, PDF and caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
        "full" uses more points (and more mpmath reference values).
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
    nz = 81 if tier == "fast" else 401
    with style.figure_style():
        fig, axes = style.subplots(1, 3, height=2.9)
        ax, bx, cx = axes
        # (a) wide view vs alpha
        alpha = np.linspace(-0.5, 2.0, 501)
        for n in (0, 1, 2):
            a0 = 1.0 - n * GAMMA
            I = boost.powerlaw_moment(n, K, alpha, A, GAMMA, M_MIN, M_MAX)
            (ln,) = ax.plot(alpha, I, color=style.COLORS[n], label=f"I$_{n}$ (s = 0 at α = {a0:g})")
            ax.plot([a0], [boost.powerlaw_moment(n, K, a0, A, GAMMA, M_MIN, M_MAX)], "o",
                    color=ln.get_color(), mfc="w")
        ax.set_yscale("log")
        ax.set_xlabel("mass exponent α (–)")
        ax.set_ylabel("moment I$_n$ (kg (m/s)$^n$)")
        ax.set_title("moments vs exponent")
        ax.legend(loc="upper right")
        style.panel_label(ax, "a")
        # (b) zoom |s| <= 1e-6 around s = 0 for I_1
        s = np.linspace(-ZOOM, ZOOM, nz)
        alpha_s = 1.0 - GAMMA - s
        I1 = np.asarray(boost.powerlaw_moment(1, K, alpha_s, A, GAMMA, M_MIN, M_MAX))
        I0 = float(boost.powerlaw_moment(1, K, 1.0 - GAMMA, A, GAMMA, M_MIN, M_MAX))
        ref = K * A * reference_integral(s)
        dev_ref, dev = ref / I0 - 1.0, I1 / I0 - 1.0
        yexp = int(np.floor(np.log10(float(np.max(np.abs(dev_ref))))))
        bx.plot(s / ZOOM, dev_ref / 10.0**yexp, color="0.6", lw=3.0, label="mpmath reference (50 digits)")
        bx.plot(s / ZOOM, dev / 10.0**yexp, ".", color=style.COLORS[1], ms=3, label="boost.powerlaw_moment")
        bx.axvline(0.0, color="k", lw=0.6, ls=":")
        bx.set_xlabel("s = 1 − α − γ (×10$^{-6}$, –)")
        bx.set_ylabel(f"I$_1$(s)/I$_1$(0) − 1 (×10$^{{{yexp}}}$, –)")
        bx.set_title("zoom |s| ≤ 10$^{-6}$ (n = 1)")
        bx.legend(loc="lower right")
        style.panel_label(bx, "b")
        # (c) relative error vs |s|
        sa = np.logspace(-16, -6, 41 if tier == "fast" else 161)
        ref_c = reference_integral(sa)
        rb = np.asarray(truncated_power_integral(sa, M_MIN, M_MAX))
        nv = naive_integral(sa)
        tiny = 1e-17  # exact agreement drawn at the floor
        cx.plot(sa, np.maximum(np.abs(rb / ref_c - 1.0), tiny), "o-", ms=2.5,
                color=style.COLORS[1], label="boost (exprel formula)")
        cx.plot(sa, np.maximum(np.abs(nv / ref_c - 1.0), tiny), "s-", ms=2.5,
                color=style.COLORS[0], label="naive (C$^s$ − c$^s$)/s")
        cx.axhline(np.finfo(float).eps, color="k", lw=0.6, ls=":")
        cx.text(1e-16, np.finfo(float).eps * 1.5, "machine ε", fontsize=6.5, va="bottom")
        cx.set_xscale("log")
        cx.set_yscale("log")
        cx.set_ylim(tiny / 2, 10.0)
        cx.set_xlabel("s (–)")
        cx.set_ylabel("relative error vs mpmath (–)")
        cx.set_title("accuracy as s → 0")
        cx.legend(loc="upper right")
        style.panel_label(cx, "c")
        fig.suptitle(f"K = {K:g} kg$^α$, A = {A:g} m/s kg$^γ$, γ = {GAMMA:g}, "
                     f"c = {M_MIN:g} kg, C = {M_MAX:.0e} kg", fontsize=8)
        paths = style.save(fig, out_dir, NAME)
    paths.append(style.write_caption(
        out_dir, NAME, title="power-law moments are continuous through s = 0 [De Blasio & Crosta 2015, SI Text S5]",
        shows=("(a) Moments I_n = ∫ K m^-α (A m^-γ)^n dm (kg (m/s)^n, log scale) from "
               "boost.powerlaw_moment for n = 0, 1, 2 vs the mass exponent α; circles mark s = 1 − α − nγ "
               "= 0, where the formula switches from (C^s − c^s)/s to ln(C/c) — the curves pass "
               "through smoothly. (b) Zoom |s| ≤ 1e-6: I_1(s)/I_1(0) − 1 (dimensionless) from "
               "rockboost (dots) on the 50-digit mpmath reference (grey): a straight line through 0, "
               "no jump. (c) Relative error vs the mpmath reference for s from 1e-16 to 1e-6 (log-log): "
               "rockboost stays at rounding (errors of exactly 0 are drawn at 1e-17), the naive "
               "float formula loses digits as s → 0. "
               f"Inputs: K = {K:g}, A = {A:g}, γ = {GAMMA:g}, c = {M_MIN:g} kg, C = {M_MAX:.0e} kg."),
        data="closed forms of boost.powerlaw and an mpmath reference; no DEM run.",
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
