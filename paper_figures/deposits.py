"""Final deposits for several slope angles with the cumulative mass along x (Zhao 2017 Fig. 6).

One panel per run (last snapshot; disks at true size, vertical exaggeration stated), S1
granular from the validation case ``deblasio2015_s1_dem`` and, once scene ``s2_zhao2017`` exists,
the bonded S2 block coloured by fragment (``dem.observables.snapshot_fragments``: connected
components of intact bonds with ≥ 10 disks; debris grey).  Bottom: the cumulative mass
fraction vs x of every run.

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> from paper_figures.synthetic import kink_result
>>> data = {"s1_kink": {60.0: kink_result(60.0, n=6)},
...         "s2_zhao2017": {70.0: kink_result(70.0, n=30, bonded=True)}}
>>> [p.suffix for p in make(Path(tempfile.mkdtemp()), data=data)]
['.png', '.pdf', '.txt']
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.collections import EllipseCollection

from paper_figures import style
from paper_figures.core import RunLog, check_tier, command_line, slope_of
from paper_figures.dem_data import (
    S1,
    S2,
    family_label,
    key_label,
    normalise,
    ordered,
    run_scene_names,
    s1_specs,
    s2_specs,
    scene_runs,
)

NAME = "deposits"
MAX_RATIO = 6.0  # largest horizontal/vertical data ratio of a full-width deposit panel
MIN_DISK_PT = 1.6  # disks drawn smaller than this (points) become dots of this size


def deposit_extent(snapshots: list[dict[str, Any]]) -> tuple[float, float, float, int]:
    """Common frame (m) of the deposits ``snapshots``: x from behind the kink (x = 0) or the
    rearmost disk to the 99.9th percentile of all positions, top at the 99.5th percentile of
    the disks' tops, padded by four (two, at the top) of the largest radii; and the number
    of disks beyond the far end.

    The far end is a percentile because one disk ejected far ahead would squeeze every panel
    (the figures count those disks in their captions), the top because a few disks left on a
    steep slope would.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.r_[np.linspace(0.0, 1.0, 2000), 50.0]
    >>> sn = {"x": x, "y": np.zeros(x.size), "radius": np.full(x.size, 0.01)}
    >>> lo, hi, top, n = deposit_extent([sn])
    >>> round(lo, 3), hi < 2.0, round(top, 3), n
    (-0.04, True, 0.03, 1)
    """
    pad = 4.0 * max(float(np.max(sn["radius"])) for sn in snapshots)
    xs = np.concatenate([np.asarray(sn["x"], float) for sn in snapshots])
    ys = np.concatenate([np.asarray(sn["y"], float) + np.asarray(sn["radius"], float)
                         for sn in snapshots])
    x_end = float(np.percentile(xs, 99.9)) + pad
    return (float(min(xs.min(), 0.0)) - pad, x_end, float(np.percentile(ys, 99.5)) + pad / 2,
            int(np.count_nonzero(xs > x_end)))


def fragment_labels(result: Any, snapshot: dict[str, Any]) -> np.ndarray | None:
    """Fragment id per disk (−1 debris) of a bonded snapshot, None without bonds.

    Uses ``dem.observables.snapshot_fragments``.

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> r = kink_result(70.0, n=30, bonded=True)
    >>> fragment_labels(r, r.snapshots[-1]).shape
    (30,)
    >>> fragment_labels(kink_result(60.0, n=3), {}) is None
    True
    """
    bonds = getattr(result, "bonds", None) or {}
    if not len(bonds.get("i", ())):
        return None
    from dem.observables import snapshot_fragments

    return np.asarray(snapshot_fragments(snapshot, bonds).labels)


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw the final deposits and the cumulative mass curves; write PNG, PDF and caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
    cache : Path, optional
        Run cache (default the validation job's).
    data : mapping, optional
        ``{scene: {slope_deg: Result}}`` instead of runs (tests).

    Returns
    -------
    list of Path

    Examples
    --------
    >>> import tempfile
    >>> make(Path(tempfile.mkdtemp()))  # doctest: +SKIP
    """
    from dem.observables.runout import mass_passing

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
    # common extent per scene: the deposits of all its runs, padded by two disk diameters
    extent: dict[str, tuple[float, float, float]] = {}
    beyond: dict[str, int] = {}
    for scene, runs in groups.items():
        x0, x1, y1, beyond[scene] = deposit_extent([r.snapshots[-1] for r in runs.values()])
        extent[scene] = (x0, x1, y1)
    nrow = max(len(runs) for runs in groups.values())
    ncol = len(groups)
    exag_txt: list[str] = []
    dots: dict[str, bool] = {}
    letters = iter("abcdefghijklmnopqrstuvwxyz")
    with style.figure_style():
        fig = style.figure(height=0.85 * nrow + 2.3)
        gs = fig.add_gridspec(2, ncol, height_ratios=[0.85 * nrow, 2.0])
        for j, (scene, runs) in enumerate(groups.items()):
            sub = gs[0, j].subgridspec(nrow, 1)
            cax = fig.add_subplot(gs[1, j])
            x0, x1, ytop = extent[scene]
            # horizontal/vertical data ratio of a panel; exaggerate y beyond MAX_RATIO
            exag = max(1.0, (x1 - x0) / (1.15 * ytop) / (MAX_RATIO * ncol / 2))
            items = ordered(runs)
            for k, (key, r) in enumerate(items):
                ax = fig.add_subplot(sub[k, 0])
                sn = r.snapshots[-1]
                x, y, rad = (np.asarray(sn[c], float) for c in ("x", "y", "radius"))
                labels = fragment_labels(r, sn)
                if labels is None:
                    colors = [style.COLORS[k % 6]] * x.size
                else:
                    cyc = list(style.COLORS[:7])
                    colors = ["0.7" if lab < 0 else cyc[lab % len(cyc)] for lab in labels]
                # display size of a disk (points) at its true horizontal size
                width_pt = 72.0 * style.DOUBLE_COLUMN / ncol * 0.85
                d_pt = float(np.median(2 * rad)) / (x1 - x0) * width_pt
                if d_pt >= MIN_DISK_PT:
                    # units="x": disks stay round at their true horizontal size under exaggeration
                    ax.add_collection(EllipseCollection(
                        2 * rad, 2 * rad, np.zeros_like(rad), units="x", offsets=np.c_[x, y],
                        offset_transform=ax.transData, facecolors=colors, edgecolors="none"))
                else:
                    ax.scatter(x, y, s=MIN_DISK_PT**2, c=colors, lw=0)
                    dots[scene] = True
                beta = slope_of(r, float("nan"))
                tb = np.tan(np.radians(beta)) if beta < 90 else np.inf
                xs_ = max(x0, -1.1 * ytop / tb) if np.isfinite(tb) else 0.0
                ax.plot([xs_, 0.0, x1], [-xs_ * tb if np.isfinite(tb) else 1.1 * ytop, 0.0, 0.0],
                        color="0.35", lw=0.8)
                ax.set_xlim(x0, x1)
                ax.set_ylim(-0.05 * ytop, 1.1 * ytop)
                ax.set_aspect(exag)
                ax.set_ylabel("y (m)")
                ax.text(0.995, 0.95, f"{key_label(key)}, t = {float(sn['t']):.3g} s"
                        + ("" if labels is None else
                           f", {int(labels.max()) + 1} fragment{'s' if labels.max() != 0 else ''}"),
                        transform=ax.transAxes, ha="right", va="top", fontsize=6.5)
                if k == 0:
                    ax.set_title(family_label(scene, runs)
                                 + (f", vert. exag. {exag:.0f}x" if exag > 1.05 else ""),
                                 fontsize=7, loc="right")
                if k == len(items) - 1:
                    ax.set_xlabel("x (m), kink at 0")
                ax.grid(False)
                style.panel_label(ax, next(letters))
                xs_c, P = mass_passing(x, np.asarray(sn["mass"], float))
                cax.plot(xs_c, P, color=style.COLORS[k % 6], label=key_label(key))
            exag_txt.append(f"{run_scene_names(scene, runs)}: {exag:.1f}x" + (f" (disks smaller than {MIN_DISK_PT:g} pt drawn "
                                                       f"as {MIN_DISK_PT:g}-pt dots)" if dots.get(scene) else ""))
            cax.set_xlim(x0, x1)
            cax.axvline(0.0, color="k", lw=0.6, ls=":")
            cax.set_xlabel("x (m), kink at 0")
            cax.set_ylabel("cumulative mass fraction (–)")
            cax.set_title(f"{run_scene_names(scene, runs)}: mass at or behind x", fontsize=7.5)
            cax.set_ylim(0, 1.02)
            cax.legend(loc="lower right")
            style.panel_label(cax, next(letters))
        paths = style.save(fig, out_dir, NAME)
    missing = "" if S2 in groups else (" Bonded S2 deposits coloured by fragment are added when scene "
                                         "'s2_zhao2017' (the bonded DEM) exists.")
    paths.append(style.write_caption(
        out_dir, NAME, title="final deposits and cumulative mass along x [Zhao et al. 2017, Fig. 6]",
        shows=("Upper panels: the last snapshot of each run, disks at true size in x and y (m; kink at "
               "x = 0, slope drawn grey), vertical exaggeration per scene "
               + ", ".join(exag_txt) + " (1x = equal scales; disks are drawn round at their true "
               "horizontal size, the vertical positions stretched). S1 disks are one colour per run"
               + ("; S2 disks are coloured by fragment (dem.observables.snapshot_fragments, ≥ 10 bonded "
                  "disks), debris grey" if S2 in groups else "")
               + ". Bottom: cumulative mass fraction (dimensionless) at or behind x vs x (m) for every run, one panel per scene."
               + " The x axes end at the 99.9th percentile of the final disk positions of a scene's runs"
               " plus four radii; beyond it (outside the frame, all runs together): "
               + ", ".join(f"{run_scene_names(scene, groups[scene])} {n} disk{'s' if n != 1 else ''}"
                           for scene, n in beyond.items())
               + "." + missing),
        data=log.text(),
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
