"""Fragment size distributions with Weibull fits (Zhao 2017 Fig. 7); needs scene s2_zhao2017.

Per slope angle: the cumulative mass fraction passing P(d) of the final fragments
(``dem.observables.snapshot_fragments`` → ``size_distribution``) vs the nominal size
d = sqrt(A_f/A_0), and the Rosin–Rammler fit P = 1 − exp(−(d/d_c)^ν) of
``dem.observables.fit_size_distribution``.  Without the scene :func:`make` raises
:class:`~paper_figures.core.FigureUnavailable`.

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> from paper_figures.synthetic import kink_result
>>> data = {b: kink_result(b, n=60, bonded=True, seed=int(b)) for b in (50.0, 90.0)}
>>> [p.suffix for p in make(Path(tempfile.mkdtemp()), data=data)]
['.png', '.pdf', '.txt']
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from paper_figures import style
from paper_figures.bonded import bonded_runs, final_fragments
from paper_figures.core import RunLog, check_tier, command_line
from paper_figures.dem_data import S2, key_label, ordered, s2_specs

NAME = "fragment_sizes"


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw P(d) and the Weibull fits per slope; write PNG, PDF and caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
    cache : Path, optional
        Run cache (default the validation job's).
    data : mapping, optional
        ``{slope_deg: Result}`` of bonded runs (tests).

    Raises
    ------
    FigureUnavailable
        "needs scene 's2_zhao2017' (the bonded DEM)" while the scene does not exist.

    Examples
    --------
    >>> import tempfile
    >>> make(Path(tempfile.mkdtemp()))  # doctest: +SKIP
    """
    check_tier(tier)
    log = RunLog()
    runs = bonded_runs(S2, s2_specs(tier), tier, cache, data, log)
    from dem.observables import fit_size_distribution, size_distribution

    fits = []
    with style.figure_style():
        fig, ax = style.subplots(1, 1, width=style.DOUBLE_COLUMN, height=3.2)
        for k, (key, r) in enumerate(ordered(runs)):
            table = final_fragments(r)
            dist = size_distribution(table)
            fit = fit_size_distribution(table)
            c = style.COLORS[k % len(style.COLORS)]
            ax.plot(dist.size, dist.passing, "o", color=c, mfc="w", ms=3.5,
                    label=f"{key_label(key)}: {len(table)} fragment{'s' if len(table) != 1 else ''}")
            if fit.weibull is not None:
                w = fit.weibull
                d = np.logspace(np.log10(max(dist.size.min() / 2, 1e-4)), 0, 200)
                ax.plot(d, 1 - np.exp(-((d / w.d_c) ** w.nu)), color=c,
                        label=f"  Weibull d$_c$ = {w.d_c:.3f}, ν = {w.nu:.2f}, R² = {w.r_squared:.2f}")
                fits.append(f"{key_label(key)}: d_c = {w.d_c:.4g}, nu = {w.nu:.3g}, R² = {w.r_squared:.3g}")
            else:
                fits.append(f"{key_label(key)}: no Weibull fit ({fit.reason})")
        ax.set_xscale("log")
        ax.set_ylim(0, 1.02)
        ax.set_xlabel("nominal size d = √(A$_f$/A$_0$) (–)")
        ax.set_ylabel("cumulative mass fraction passing P(d) (–)")
        ax.set_title("S2 bonded block: fragment sizes")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        paths = style.save(fig, out_dir, NAME)
    paths.append(style.write_caption(
        out_dir, NAME, title="fragment size distributions with Weibull fits [Zhao et al. 2017, Fig. 7]",
        shows=("Cumulative mass fraction passing P(d) (dimensionless) of the fragments of the final "
               "snapshot (connected sets of ≥ 10 disks joined by intact bonds, "
               "dem.observables.snapshot_fragments) vs their nominal size d = sqrt(A_f/A_0) "
               "(dimensionless, log scale), one colour per slope angle β; lines: Rosin-Rammler fits "
               "P = 1 − exp(−(d/d_c)^ν) (dem.observables.fit_size_distribution, mass-weighted MLE). "
               + "; ".join(fits) + "."),
        data=log.text(),
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
