"""Helpers of the bonded-DEM figures: runs, fragments, block frame, impact measures.

Everything here reads a :class:`dem.Result` (series, snapshots with ``bond_broken``,
``bonds``) and the pure functions of :mod:`dem.observables`.  When the scene or the modules
are missing the figures raise :class:`~paper_figures.core.FigureUnavailable`.

Examples
--------
>>> from paper_figures.synthetic import kink_result
>>> r = kink_result(70.0, n=30, bonded=True)
>>> len(final_fragments(r)) >= 1
True
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from paper_figures.core import RunLog, require_module, slope_of, total_mass
from paper_figures.dem_data import normalise, scene_runs

__all__ = ["bonded_runs", "final_fragments", "initial_frame", "impact_strain_rate_of",
           "damage_of", "OBSERVABLES_API"]

#: the functions of :mod:`dem.observables` the bonded figures use
OBSERVABLES_API = ("snapshot_fragments", "size_distribution", "fit_size_distribution",
                   "damage_ratio", "block_frame", "damage_by_subdomain", "impact_strain_rate",
                   "velocity_change")


def bonded_runs(scene: str, specs: list[Any], tier: str, cache: Path | None, data: Any,
                log: RunLog) -> dict[Any, Any]:
    """``{key: Result}`` of a bonded scene, or :class:`FigureUnavailable` (scene/modules missing).

    Examples
    --------
    >>> bonded_runs("s2_zhao2017", [], "fast", None, None, RunLog())  # doctest: +SKIP
    Traceback (most recent call last):
    ...
    paper_figures.core.FigureUnavailable: needs scene 's2_zhao2017' (the bonded DEM)
    """
    inj = normalise(data, scene)
    if inj is None:
        from paper_figures.core import require_scene

        require_scene(scene)
    require_module("dem.observables", OBSERVABLES_API)
    runs = scene_runs(scene, specs, inj, cache, log, tier=tier, required=True)
    assert runs is not None
    return runs


def final_fragments(result: Any, snapshot: int = -1) -> Any:
    """``dem.observables.FragmentTable`` of one snapshot (default the last).

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> t = final_fragments(kink_result(70.0, n=30, bonded=True))
    >>> t.labels.shape
    (30,)
    """
    from dem.observables import snapshot_fragments

    return snapshot_fragments(result.snapshots[snapshot], result.bonds)


def initial_frame(result: Any) -> Any:
    """``dem.observables.block_frame`` of the first snapshot (u from the front, v from the base).

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> f = initial_frame(kink_result(70.0, n=12, bonded=True))
    >>> f.length > f.height > 0
    True
    """
    from dem.observables import block_frame

    s = result.snapshots[0]
    return block_frame(s["x"], s["y"], slope_of(result, 0.0), s["radius"])


def impact_strain_rate_of(result: Any) -> float:
    """v_v/l (1/s): vertical speed of the mass centre at the first floor contact over the
    initial block length along the slope (``dem.observables.impact_strain_rate``).

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> impact_strain_rate_of(kink_result(70.0, n=12, bonded=True)) > 0
    True
    """
    from dem.observables import impact_strain_rate

    ev = result.first_floor_contact()
    v_v = float(ev["py"]) / total_mass(result)
    return float(impact_strain_rate(v_v, initial_frame(result).length))


def damage_of(result: Any, snapshot: int = -1) -> float:
    """Damage ratio D (broken / initial bonds) of one snapshot (``dem.observables.damage_ratio``).

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> 0 <= damage_of(kink_result(70.0, n=12, bonded=True)) <= 1
    True
    """
    from dem.observables import damage_ratio

    return float(damage_ratio(np.asarray(result.snapshots[snapshot]["bond_broken"], bool)))
