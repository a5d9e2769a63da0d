"""Tangjia Valley S5 (2D, synthetic profile): fragmentation, temperatures and energy over time.

One run of the validation case ``tangjia2020_s5_dem`` (scene ``s5_tangjia_ci``, seed 1): in the
fast tier its 40 s run (the 30 s settle phase and the first 10 s of the shaking), in the full
tier its 120 s run (settle, 45 s of shaking, 45 s under gravity); the study-size run is made by
``examples/tangjia_run.py``, not here.  The shaking window is shaded.  (a) damage ratio and
fragmentation energy vs time; (b) fragment count (≥ 10 disks) and F_D vs time; (c)
mass-weighted granular temperatures T_v and T_R; (d) the dissipation since the start of the
shaking split into friction, collisions (normal dashpots) and other damping
(:func:`dem.observables.tangjia.energy_partition_tangjia`).  No published Tangjia curves are
drawn: they are not given.

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> from paper_figures.synthetic import kink_result
>>> [p.suffix for p in make(Path(tempfile.mkdtemp()), data=kink_result(60.0, n=6, bonded=True))]
['.png', '.pdf', '.txt']
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from paper_figures import style
from paper_figures.core import RunLog, check_tier, command_line, load_runs

NAME = "tangjia"


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw the four panels; write PNG, PDF and caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
    cache : Path, optional
        Run cache (default the validation job's).
    data : dem.Result, optional
        The run to show instead (tests).

    Returns
    -------
    list of Path

    Examples
    --------
    >>> import tempfile
    >>> make(Path(tempfile.mkdtemp()))  # doctest: +SKIP
    """
    from dem.observables.snapshot import snapshot_observables
    from dem.observables.tangjia import energy_partition_tangjia, shaking_window
    from validation.cases.tangjia2020_s5_dem import FAST, FULL

    check_tier(tier)
    log = RunLog()
    if data is not None:
        r, log.injected = data, True
    else:
        spec = FAST if tier == "fast" else FULL[0]
        r = load_runs([spec], cache, log, tier=tier)[spec]
    try:
        window: tuple[float, float] | None = shaking_window(r)
    except ValueError:             # a run without base shaking (tests): no window to shade
        window = None
    s = r.series
    t = np.asarray(s["t"])
    obs = [snapshot_observables(r, sn, fits=True) for sn in r.snapshots]
    ts = np.array([o["t"] for o in obs])
    t_start = window[0] if window else float(t[0])
    ep = energy_partition_tangjia(s, t_start)
    parts = [("friction", "friction_share"), ("collisions\n(dashpots)", "collision_share"),
             ("other damping", "other_damping_share")]
    with style.figure_style():
        fig, axs = style.subplots(2, 2, width=style.DOUBLE_COLUMN, height=4.8)
        ax = axs[0, 0]
        ax.plot(t, s["damage"], color=style.COLORS[0], label="damage ratio D")
        ax.set_ylabel("damage ratio D (–)")
        ax2 = ax.twinx()
        ax2.plot(t, np.asarray(s["fragmentation_energy"]) / 1e6, color=style.COLORS[1],
                 label="E$_{frag}$")
        ax2.set_ylabel("fragmentation energy (MJ)", color=style.COLORS[1])
        ax.yaxis.label.set_color(style.COLORS[0])
        lines = ax.get_lines() + ax2.get_lines()
        ax.legend(lines, [ln.get_label() for ln in lines], loc="upper left")
        ax.set_xlabel("time t (s)")
        style.panel_label(ax, "a")
        bx = axs[0, 1]
        bx.plot(ts, [o["n_fragments"] for o in obs], "o-", ms=2.5, color=style.COLORS[2],
                label="fragments (≥ 10 disks)")
        bx.plot(ts, [o["F_D"] if o["F_D"] is not None else np.nan for o in obs], "s-", ms=2.5,
                color=style.COLORS[3], label="F$_D$ = M / m$_{max}$")
        if any(o["n_fragments"] > 0 for o in obs):
            bx.set_yscale("log")
        bx.set_xlabel("time t (s)")
        bx.set_ylabel("count, F$_D$ (–)")
        bx.legend(loc="upper left")
        style.panel_label(bx, "b")
        cx = axs[1, 0]
        cx.plot(ts, [o["T_v"] for o in obs], color=style.COLORS[0], label="T$_v$ (m²/s²)")
        cx.plot(ts, [o["T_R"] for o in obs], color=style.COLORS[1], label="T$_R$ (1/s²)")
        cx.set_xlabel("time t (s)")
        cx.set_ylabel("granular temperature (units in legend)")
        cx.legend(loc="upper left")
        style.panel_label(cx, "c")
        if window:
            t_hi = min(window[1], float(t[-1]))
            for a in (ax, bx, cx):
                a.axvspan(window[0], t_hi, color="0.9", zorder=0, lw=0)
        dx = axs[1, 1]
        vals = [ep[k] if np.isfinite(ep[k]) else 0.0 for _, k in parts]
        dx.bar(range(len(parts)), vals, color=style.COLORS[: len(parts)])
        dx.set_xticks(range(len(parts)), [lab for lab, _ in parts], rotation=15, fontsize=6.5)
        dx.set_ylim(0.0, 1.0)
        dx.set_ylabel("share of the dissipation since the shaking start (–)")
        style.panel_label(dx, "d")
        fig.suptitle(f"{r.meta.get('scene_name', 'run')}: shaking from t = {t_start:.3g} s; "
                     f"dissipated since then {ep['total']:.3g} J, "
                     f"W$_{{ext}}$ = {ep['w_ext']:.3g} J", fontsize=8)
        paths = style.save(fig, out_dir, NAME)
    paths.append(style.write_caption(
        out_dir, NAME, title="Tangjia Valley S5: fragmentation, granular temperature and energy "
        "partition over time (2D bonded DEM, synthetic profile and record)",
        shows=("Run of scene s5_tangjia_ci (radii x 2.45 of the study scene), seed 1: 30 s "
               "settle under gravity, then the synthetic record (shaded: the shaking window; "
               "the fast tier stops 10 s into it, the full tier runs the scene's 120 s). (a) "
               "damage ratio (broken / initial bonds; the debonded joints count as broken, so "
               "D starts at about 0.2) and fragmentation energy (elastic energy of "
               "the bonds at breakage) vs time; (b) number of fragments of >= 10 bonded disks "
               "and the degree of fragmentation F_D = M/m_max; (c) mass-weighted granular "
               "temperatures about the local rigid-body motion in neighbourhoods of 5 d50 "
               "(dem.observables.granular); (d) shares of the energy dissipated since the start "
               "of the shaking: friction (disk-disk incl. the tangential dashpot, and "
               "disk-terrain), collisions (normal dashpots, the paper's viscous damping) and "
               "other (local) damping. No published curves: the study's results are not given "
               "to rockboost."),
        data=log.text(),
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
