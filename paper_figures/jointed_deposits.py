"""Jointed-block deposits and damage per subdomain (Zhao 2018 Figs 5–6); needs s3_zhao2018.

Per joint configuration (override ``config``): the final deposit coloured by
fragment, and the damage ratio in six diagonal layers from the bottom front to the top rear
of the initial block (``dem.observables.damage_by_subdomain`` in the frame of
``dem.observables.block_frame``).

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> from paper_figures.synthetic import kink_result
>>> data = {c: kink_result(70.0, n=60, bonded=True, seed=k, config=c)
...         for k, c in enumerate(("T1", "T2"))}
>>> [p.suffix for p in make(Path(tempfile.mkdtemp()), data=data)]
['.png', '.pdf', '.txt']
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from paper_figures import style
from paper_figures.bonded import bonded_runs, final_fragments, initial_frame
from paper_figures.core import RunLog, check_tier, command_line
from paper_figures.dem_data import S3, ordered, s3_specs
from paper_figures.deposits import deposit_extent

NAME = "jointed_deposits"
N_LAYERS = 6


def family(config: str) -> str:
    """The configuration family of a name: "TJ" (Zhao 2018's three random joint sets),
    "T" (intact and orthogonal joints) or "" (anything else).

    Examples
    --------
    >>> family("TJ3"), family("T3"), family("custom")
    ('TJ', 'T', '')
    """
    for prefix in ("TJ", "T"):
        if config.startswith(prefix) and config[len(prefix):].isdigit():
            return prefix
    return ""


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw deposits per configuration and the per-layer damage; write PNG, PDF and caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
        "fast": T1, T2, T4, TJ1; "full": T1-T6 and TJ1-TJ6.
    cache : Path, optional
    data : mapping, optional
        ``{config: Result}`` of bonded runs (tests).

    Raises
    ------
    FigureUnavailable
        "needs scene 's3_zhao2018' (the bonded DEM)" while the scene does not exist.

    Examples
    --------
    >>> import tempfile
    >>> make(Path(tempfile.mkdtemp()))  # doctest: +SKIP
    """
    check_tier(tier)
    log = RunLog()
    runs = bonded_runs(S3, s3_specs(tier), tier, cache, data, log)
    from dem.observables import damage_by_subdomain

    items = ordered(runs)
    n = len(items)
    ncol = 2
    nrow = math.ceil(n / ncol)
    with style.figure_style():
        fig = style.figure(height=1.1 * nrow + 2.6)
        gs = fig.add_gridspec(nrow + 1, ncol, height_ratios=[1.0] * nrow + [2.2])
        # one damage panel per family (T, TJ): at most six bars per layer, colours unique
        fams = list(dict.fromkeys(family(cfg) for cfg, _ in items))
        bxs = ({fams[0]: fig.add_subplot(gs[nrow, :])} if len(fams) == 1 else
               {f: fig.add_subplot(gs[nrow, q]) for q, f in enumerate(fams[:ncol])})
        for f in fams[ncol:]:  # more families than columns: share the last panel
            bxs[f] = bxs[fams[ncol - 1]]
        # one x range for all deposits (that of the deposits figure), so that their runouts
        # compare at a glance
        x_lo, x_hi, _, n_beyond = deposit_extent([r.snapshots[-1] for _, r in items])
        summary = []
        for k, (cfg, r) in enumerate(items):
            ax = fig.add_subplot(gs[k // ncol, k % ncol])
            s = r.snapshots[-1]
            table = final_fragments(r)
            cyc = list(style.COLORS[:7])
            colors = ["0.7" if lab < 0 else cyc[lab % len(cyc)] for lab in table.labels]
            rad = np.asarray(s["radius"], float)
            x, y = np.asarray(s["x"], float), np.asarray(s["y"], float)
            # the deposit is ~100x longer than thick: dots, vertical axis stretched
            ax.scatter(x, y, s=3.0, c=colors, lw=0)
            ax.set_xlim(x_lo, x_hi)
            ytop = float(np.percentile(y + rad, 99.5))
            ax.set_ylim(0.0, 1.3 * ytop)
            ax.grid(False)
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
            ax.set_title(f"{cfg}: {len(table)} fragment{'' if len(table) == 1 else 's'} "
                         "(vertical axis stretched)", fontsize=7.5)
            f = initial_frame(r)
            broken = np.asarray(s["bond_broken"], bool)
            dmg = damage_by_subdomain(f.u, f.v, broken, r.bonds["i"], r.bonds["j"], f.length,
                                      f.height, n_layers=N_LAYERS)
            grp = [c for c, _ in items if bxs[family(c)] is bxs[family(cfg)]]
            q, m_ = grp.index(cfg), len(grp)
            width = 0.8 / m_
            bxs[family(cfg)].bar(np.arange(N_LAYERS) + (q - (m_ - 1) / 2) * width, dmg.damage,
                                 width, color=style.COLORS[q % len(style.COLORS)], label=cfg)
            summary.append(f"{cfg}: D per layer " + ", ".join(f"{d:.2f}" for d in dmg.damage))
        for bx in dict.fromkeys(bxs.values()):
            bx.set_xticks(np.arange(N_LAYERS), ["1\nbottom front"]
                          + [str(i + 1) for i in range(1, N_LAYERS - 1)] + [f"{N_LAYERS}\ntop rear"])
            bx.set_xlabel("subdomain (diagonal layer of the initial block)")
            bx.set_ylabel("damage ratio D (–)")
            bx.set_ylim(0, 1)
            bx.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0),
                      ncol=6 if len(fams) == 1 else 3, frameon=False, fontsize=7)
        fig.suptitle("S3 jointed blocks at the 70° kink: final deposits (coloured by fragment) and damage "
                     "per subdomain", fontsize=8)
        paths = style.save(fig, out_dir, NAME)
    paths.append(style.write_caption(
        out_dir, NAME, title="jointed-block deposits and per-subdomain damage [Zhao et al. 2018, Figs 5-6]",
        shows=("Upper panels: final deposit of each joint configuration (x, y in m; the same x range in every "
               f"panel, ending at the 99.9th percentile of all final positions plus four radii, {n_beyond} "
               f"disk{'' if n_beyond == 1 else 's'} of all runs beyond it; the vertical axis is "
               "stretched, not to scale, as the deposit is about 100 times longer than thick; disks drawn "
               "as dots, a few disks above the 99.5th height percentile are outside the frame), "
               "coloured by fragment (≥ 10 disks joined by intact bonds), debris grey. Bottom: damage "
               "ratio (broken/initial bonds, dimensionless) in six diagonal layers of the initial block "
               "from the bottom front (1) to the top rear (6), dem.observables.damage_by_subdomain; joints "
               "count as broken; one panel per family (T1–T6, TJ1–TJ6) when both are shown. " + "; ".join(summary) + "."),
        data=log.text(),
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
