"""Front/rear sub-block velocity and energy change vs joint strength (Lin 2022 Fig. 6).

Needs scene ``s4_lin2022`` (override ``config`` = T1…T6).  Sub-blocks are taken from
the initial block frame (``dem.observables.block_frame``, u from the front): with one joint (T1–T3)
front = u < l/2, rear = u > l/2; with two joints (T4–T6) front = u < l/3, rear = u > 2l/3
(joints equally divide the block, docs/scenes.md#s4-lin2022).  "Before" and "after" are those
of ``dem.observables.sub_blocks.transition_changes``: the last snapshot before any disk
reaches the arc, and the moment the front sub-block's mass centre passes the arc's end
(interpolated between the two snapshots around it, every disk's velocity with it).  φ_v =
(v_af − v_be)/v_be and φ_e = (E_af − E_be)/E_be come from ``dem.observables.velocity_change``.

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> from paper_figures.synthetic import kink_result
>>> data = {c: kink_result(30.0, n=30, bonded=True, seed=k, config=c)
...         for k, c in enumerate(("T1", "T2", "T4"))}
>>> [p.suffix for p in make(Path(tempfile.mkdtemp()), data=data)]
['.png', '.pdf', '.txt']
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from paper_figures import style
from paper_figures.bonded import bonded_runs
from paper_figures.core import RunLog, check_tier, command_line
from paper_figures.dem_data import LIN_JOINT_STRENGTH_PA, LIN_N_JOINTS, S4, ordered, s4_specs

NAME = "lin_velocity_change"


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw φ_v and φ_e of front, rear and whole vs joint strength; write PNG, PDF, caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
    cache : Path, optional
    data : mapping, optional
        ``{config: Result}`` of bonded runs (tests).

    Raises
    ------
    FigureUnavailable
        "needs scene 's4_lin2022' (the bonded DEM)" while the scene does not exist.

    Examples
    --------
    >>> import tempfile
    >>> make(Path(tempfile.mkdtemp()))  # doctest: +SKIP
    """
    check_tier(tier)
    log = RunLog()
    runs = bonded_runs(S4, s4_specs(tier), tier, cache, data, log)
    from dem.observables.sub_blocks import transition_changes

    rows = []
    t_after: dict[str, float] = {}
    check: dict[str, float] = {}
    for cfg, r in ordered(runs):
        nj = LIN_N_JOINTS.get(str(cfg), 1)
        # the validation case's definitions of the sub-blocks and of before/after
        o = transition_changes(r, n_joints=nj)
        ch = o["changes"]
        rows.append((cfg, nj, LIN_JOINT_STRENGTH_PA.get(str(cfg), np.nan), ch))
        t_after[str(cfg)] = float(o["t_after"])
        check[str(cfg)] = abs(float(ch["whole"].phi_v) - float(o["whole_phi_v_series"]))
    with style.figure_style():
        fig, axes = style.subplots(1, 2, height=2.8)
        for j, (attr, lab) in enumerate((("phi_v", "velocity change φ$_v$ (–)"),
                                         ("phi_e", "kinetic-energy change φ$_e$ (–)"))):
            ax = axes[j]
            for k, part in enumerate(("front", "rear", "whole", "middle")):
                for nj, mk, ls in ((1, "o", "-"), (2, "s", "--")):
                    pts = [(s / 1e6, getattr(ch[part], attr)) for _, n, s, ch in rows
                           if n == nj and part in ch]
                    if not pts:
                        continue
                    x, y = np.array(pts).T
                    ax.plot(x, y, mk + ls, color=style.COLORS[k], mfc="w" if nj == 2 else None,
                            label=f"{part}, {nj} joint{'s' if nj > 1 else ''}")
            ax.axhline(0.0, color="k", lw=0.5)
            # the strengths of all six configurations, whichever runs are present
            smax = max(LIN_JOINT_STRENGTH_PA.values()) / 1e6
            ax.set_xlim(-0.05 * smax, 1.05 * smax)
            ax.set_xlabel("joint tensile strength (MPa)")
            ax.set_ylabel(lab)
            style.panel_label(ax, "ab"[j])
        axes[0].legend(loc="best", ncol=2)
        fig.suptitle("S4 (Lin 2022): sub-block changes across the joint separation", fontsize=8)
        paths = style.save(fig, out_dir, NAME)
    txt = "; ".join(f"{c}: " + ", ".join(f"{p} φ_v = {ch[p].phi_v:.3f}" for p in ("front", "middle", "rear", "whole")
                                         if p in ch) for c, _, _, ch in rows)
    paths.append(style.write_caption(
        out_dir, NAME, title="front/rear sub-block velocity change vs joint strength [Lin et al. 2022, Fig. 6]",
        shows=("(a) Relative change of the mean horizontal velocity φ_v = (v_af − v_be)/v_be and (b) of the "
               "translational kinetic energy φ_e (dimensionless) of the front and rear sub-blocks, the "
               "middle one (two joints only) and the whole block vs the joint tensile strength (MPa: 0, "
               "4.39, 8.61 for T1/T4, T2/T5, T3/T6); circles: one joint (T1-T3), squares: two joints "
               "(T4-T6). Sub-blocks from the initial block frame (one joint: halves; two joints: "
               "thirds); before = the last snapshot before any disk reaches the arc, after = the moment "
               "t_x the front sub-block's mass centre passes the end of the arc, interpolated linearly "
               "between the two snapshots around it, every disk's velocity with it "
               "(dem.observables.sub_blocks.transition_changes). " + txt + ". t_x (s): "
               + ", ".join(f"{c} {t:.3g}" for c, t in t_after.items())
               + ". Check: the whole block's φ_v at t_x from its momentum series (sampled at the output "
               "interval) differs from the interpolated one by at most "
               + (f"{max(v for v in check.values() if np.isfinite(v)):.3g}" if any(np.isfinite(v) for v in check.values()) else "n/a (no series)")
               + " (docs/study/README.md: the first snapshot past the arc moved φ_v by up to 0.1)."),
        data=log.text(),
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
