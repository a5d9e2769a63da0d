"""Energy budget vs time and the balance residual (Zhao 2017 Fig. 5b).

One run: the bonded S2 block at 70° when scene ``s2_zhao2017`` exists (it adds the
fragmentation energy), else the S1 granular run at 60° of the validation case ``deblasio2015_s1_dem``.
(a) potential (relative to its final value), kinetic, elastic, dissipated and fragmentation
energy and their sum vs time, over E₀; (b) the relative balance residual
(E_p + E_k + E_el + E_frag + E_diss − W_ext − E₀)/E_scale of ``Result.energy_balance()``.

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
from paper_figures.core import RunLog, check_tier, command_line, slope_of
from paper_figures.dem_data import S1, S2, normalise, ordered, s1_specs, s2_specs, scene_runs

NAME = "energy_budget"
S1_SLOPE, S2_SLOPE = 60.0, 70.0


def pick_run(tier: str, cache: Path | None, data: Any, log: RunLog) -> tuple[str, Any]:
    """``(scene, Result)`` of the run to show (see the module docstring).

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> pick_run("fast", None, kink_result(60.0, n=3), RunLog())[0]
    's1_kink'
    """
    inj = normalise(data, S1)
    for scene, specs, slope in ((S2, s2_specs, S2_SLOPE), (S1, s1_specs, S1_SLOPE)):
        if inj is not None:
            runs = inj.get(scene)
            if runs:
                log.injected = True
                return scene, runs.get(slope, ordered(runs)[0][1])
            continue
        chosen = [s for s in specs(tier) if float(s.overrides.get("slope_deg", -1)) == slope]
        runs = scene_runs(scene, chosen[:1], None, cache, log, tier=tier, required=False)
        if runs:
            return scene, next(iter(runs.values()))
    raise ValueError("no run to show (injected data has neither s1_kink nor s2_zhao2017)")


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw the energy terms and the balance residual; write PNG, PDF and caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
    cache : Path, optional
        Run cache (default the validation job's).
    data : dem.Result or mapping, optional
        The run to show instead (tests).

    Returns
    -------
    list of Path

    Examples
    --------
    >>> import tempfile
    >>> make(Path(tempfile.mkdtemp()))  # doctest: +SKIP
    """
    check_tier(tier)
    log = RunLog()
    scene, r = pick_run(tier, cache, data, log)
    label = str(r.param("scene__name", scene))  # e.g. the study-size variant
    s = r.series
    bal = r.energy_balance()
    e0 = float(bal["e0"][0])
    t = np.asarray(s["t"])
    pot = np.asarray(s["potential"])
    terms = [("potential E$_p$ − E$_p$(end)", pot - pot[-1]),
             ("kinetic E$_k$", np.asarray(s["kinetic"])),
             ("elastic E$_{el}$", np.asarray(s["elastic"])),
             ("dissipated E$_{diss}$", np.asarray(s["dissipated"]))]
    has_frag = "fragmentation_energy" in s
    if has_frag:
        terms.append(("fragmentation E$_{frag}$", np.asarray(s["fragmentation_energy"])))
    scale_e = float(pot[0] - pot[-1] + s["kinetic"][0]) or 1.0  # released energy
    tf, tunit = style.si_scale(float(t[-1]), "s")
    with style.figure_style():
        fig, (ax, bx) = style.subplots(2, 1, width=style.SINGLE_COLUMN * 1.7, height=4.6,
                                       sharex=True, gridspec_kw={"height_ratios": [2.2, 1.0]})
        for k, (lab, y) in enumerate(terms):
            ax.plot(t / tf, y / scale_e, color=style.COLORS[k], label=lab)
        total = sum(y for _, y in terms)
        ax.plot(t / tf, total / scale_e, color="k", ls="--", lw=1.0, label="sum")
        try:
            tc = float(r.first_floor_contact()["t"])
            for a in (ax, bx):
                a.axvline(tc / tf, color="0.5", lw=0.7, ls=":")
            ax.text(tc / tf, 1.02, " first floor contact", fontsize=6.5, color="0.4",
                    transform=ax.get_xaxis_transform(), va="bottom")
        except Exception:
            pass
        ax.set_ylabel("energy / ΔE$_{released}$ (–)")
        ax.legend(loc="center right")
        style.panel_label(ax, "a")
        bx.plot(t / tf, bal["residual"], color=style.COLORS[0])
        bx.axhline(0.0, color="k", lw=0.5)
        bx.set_ylabel("balance residual (–)")
        bx.set_xlabel(f"time t ({tunit})")
        bx.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
        style.panel_label(bx, "b")
        fig.suptitle(f"{label}, β = {slope_of(r, float('nan')):g}°: ΔE$_{{released}}$ = "
                     f"{scale_e:.3g} J, E$_0$ = {e0:.3g} J", fontsize=8)
        paths = style.save(fig, out_dir, NAME)
    worst = float(np.max(np.abs(bal["residual"])))
    paths.append(style.write_caption(
        out_dir, NAME, title="energy budget vs time [Zhao et al. 2017, Fig. 5b]",
        shows=(f"Run of scene {label} at β = {slope_of(r, float('nan')):g}°. (a) Energy terms "
               "divided by the released energy ΔE = E_p(0) − E_p(end) + E_k(0) (J; value in the "
               "title) vs time: potential E_p − E_p(end), kinetic, elastic (contact springs"
               + (", bonds" if has_frag else "") + "), dissipated (dashpot + friction work, "
               "accumulated directly)" + (", fragmentation energy" if has_frag else
                                          "; no fragmentation energy: S1 has no bonds")
               + "; dashed: their sum (constant when the balance closes). (b) Relative residual of "
               "E_0 + W_ext = E_p + E_k + E_el + E_frag + E_diss (Result.energy_balance(), "
               f"dimensionless; max |residual| = {worst:.2g}). The dotted line is the first floor contact."
               + ("" if scene == S2 else " The bonded S2 run (scene 's2_zhao2017') replaces "
                  "this one when it exists.")),
        data=log.text(),
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
