"""paper_figures: every figure of the rockboost papers, regenerated with one command.

One module per figure, each with ``make(out_dir, *, tier="fast", cache=None, data=None) ->
list[Path]`` (PNG + PDF, or GIF, and a caption ``NAME.txt``).  ``python -m paper_figures``
makes them all (``--list`` names them); DEM runs come from the validation job's cache
(``validation_out/.rockboost_cache`` by default) and are computed there only when missing.

=========================  ==========================================================
name                       corresponds to
=========================  ==========================================================
boost_vs_slope             Zhao et al. 2017 Table 2 (F vs β, sector + lab-frame models)
sector_construction        De Blasio & Crosta 2015 SI Fig. S3
two_clast_stretching       SI Text S3 (deposit stretching R₂ − R₁)
powerlaw_continuity        SI Text S5 (moments I_n through s = 0)
runout_increase            SI Text S6 (ΔR/R vs F)
s1_stress_snapshots        De Blasio & Crosta Figs 1–2 (stress proxy at the kink)
momentum_vs_time           Zhao et al. 2017 Fig. 8a
energy_budget              Zhao et al. 2017 Fig. 5b
deposits                   Zhao et al. 2017 Fig. 6
fragment_sizes             Zhao et al. 2017 Fig. 7
damage_vs_strain_rate      Zhao et al. 2017 Figs 9–10
jointed_deposits           Zhao et al. 2018 Figs 5–6
lin_velocity_change        Lin et al. 2022 Fig. 6
accuracy_cost              accuracy-cost Pareto plot (validation.accuracy_cost)
impact_animation           animation (GIF) of one S1 impact
=========================  ==========================================================

Examples
--------
>>> import tempfile
>>> import paper_figures
>>> paper_figures.names()[:2]
['boost_vs_slope', 'sector_construction']
>>> paths = paper_figures.make("runout_increase", tempfile.mkdtemp())
>>> sorted(p.suffix for p in paths)
['.pdf', '.png', '.txt']
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

from paper_figures.core import DEFAULT_CACHE, FigureUnavailable

__all__ = ["FIGURES", "DEFAULT_CACHE", "FigureUnavailable", "names", "module", "make"]

#: Figure name -> one-line description (the module ``paper_figures.<name>`` makes it).
FIGURES: dict[str, str] = {
    "boost_vs_slope": "boost F vs slope for several v/U and eps, Zhao 2017 Table 2 points [Zhao 2017 Table 2]",
    "sector_construction": "velocity vectors in sectors A, B, C and the slope decomposition [SI Fig. S3]",
    "two_clast_stretching": "two-clast deposit stretching R2 - R1 vs slope and M/M2 [SI Text S3]",
    "powerlaw_continuity": "power-law moments I_n through s = 0, continuity [SI Text S5]",
    "runout_increase": "runout increase dR/R vs boost F [SI Text S6]",
    "s1_stress_snapshots": "DEM S1 snapshots coloured by stress proxy, max stress vs x [De Blasio & Crosta Figs 1-2]",
    "momentum_vs_time": "horizontal/vertical momentum vs normalised time, several slopes [Zhao 2017 Fig. 8a]",
    "energy_budget": "energy budget vs time and balance residual [Zhao 2017 Fig. 5b]",
    "deposits": "final deposits for several slopes and cumulative mass along x [Zhao 2017 Fig. 6]",
    "fragment_sizes": "fragment size distributions with Weibull fits [Zhao 2017 Fig. 7]",
    "damage_vs_strain_rate": "damage, fragment number, nominal size vs impact strain rate [Zhao 2017 Figs 9-10]",
    "jointed_deposits": "jointed-block deposits and per-subdomain damage [Zhao 2018 Figs 5-6]",
    "lin_velocity_change": "front/rear sub-block velocity change vs joint strength [Lin 2022 Fig. 6]",
    "accuracy_cost": "accuracy-cost Pareto plot (validation.accuracy_cost)",
    "impact_animation": "GIF animation of one S1 impact coloured by stress proxy",
    "tangjia": "S5 Tangjia: damage, fragmentation energy, fragments and temperatures over time",
}


def names() -> list[str]:
    """Figure names in their order.

    Examples
    --------
    >>> len(names()) >= 15
    True
    """
    return list(FIGURES)


def module(name: str) -> Any:
    """The module that makes figure ``name``.

    Raises
    ------
    KeyError
        For an unknown name (the message lists the known ones).

    Examples
    --------
    >>> module("deposits").__name__
    'paper_figures.deposits'
    """
    if name not in FIGURES:
        raise KeyError(f"unknown figure {name!r}; known: {', '.join(FIGURES)}")
    return importlib.import_module(f"paper_figures.{name}")


def make(name: str, out_dir: str | Path, *, tier: str = "fast", cache: str | Path | None = None,
         data: Any = None) -> list[Path]:
    """Make figure ``name`` into ``out_dir``; see the module's ``make``.

    Raises
    ------
    FigureUnavailable
        When the figure needs something that does not exist yet.

    Examples
    --------
    >>> import tempfile
    >>> [p.name for p in make("runout_increase", tempfile.mkdtemp())][0]
    'runout_increase.png'
    """
    cache_path = Path(cache) if cache is not None else None
    return module(name).make(Path(out_dir), tier=tier, cache=cache_path, data=data)
