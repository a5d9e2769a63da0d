"""Shared pieces of the DEM cases: requirements and small helpers (private module).

Examples
--------
>>> DEM_ENGINE.name
'dem engine'
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from validation.core import Requirement
from validation.sweep import dem_available

#: The DEM engine (``dem.load_scene``, ``dem.run``, ``dem.load_result``).  Its absence is
#: an error (verdict "error: dem engine not available"), not a pending feature.
DEM_ENGINE = Requirement("dem engine", dem_available, "the DEM engine", missing_verdict="error")


def _bonded_available() -> str | None:
    why = dem_available()
    if why is not None:
        return why
    missing = [m for m in ("dem.observables.fragments", "dem.effects.bonds")
               if importlib.util.find_spec(m) is None]
    if missing:
        return f"the bonded-particle DEM is not there yet ({', '.join(missing)} missing)"
    return None


#: The bonded-particle model and fragment analysis (``dem.effects.bonds``,
#: ``dem.observables.fragments``).  Cases that need it report "not run" until it exists.
BONDED_DEM = Requirement("the bonded-particle DEM", _bonded_available, "the bonded DEM", missing_verdict="not run")


def scene_requirement(name: str, provided_by: str = "the DEM engine") -> Requirement:
    """Requirement that ``dem`` ships the named scene (``dem.scene_names()``); missing → error.

    Examples
    --------
    >>> scene_requirement("s1_kink").name
    "scene 's1_kink'"
    """

    def check() -> str | None:
        why = dem_available()
        if why is not None:
            return why
        import dem

        names = list(dem.scene_names()) if callable(getattr(dem, "scene_names", None)) else []
        return None if name in names else f"dem.scene_names() has no {name!r} (has {names})"

    return Requirement(f"scene {name!r}", check, provided_by, missing_verdict="error")


def scene_value(scene: str, overrides: Mapping[str, Any], name: str) -> Any:
    """A parameter of the resolved scene, named as :func:`dem.load_scene` overrides name it.

    ``overrides[name]`` when the run sets it, else :func:`dem.scene.scene_value` of
    ``dem.load_scene(scene, **overrides)`` (a shortcut of the scene's ``[overrides]`` or a
    key path such as ``effects__gravity__g``; a key left out gives its declared default).

    Examples
    --------
    >>> scene_value("s1_kink", {}, "slope_deg"), scene_value("s1_kink", {"slope_deg": 40.0},
    ...                                                      "slope_deg")
    (60.0, 40.0)
    """
    if name in overrides:
        return overrides[name]
    import dem
    from dem.scene import scene_value as value_in

    return value_in(dem.load_scene(scene, **dict(overrides)).to_dict(), name)


def convergence_order(n: Sequence[float], err: Sequence[float]) -> float:
    """Slope of log(error) vs log(n) by least squares (−0.5: Monte Carlo-like; −1: first order).

    Errors of exactly zero are ignored; NaN when fewer than two points remain.

    Examples
    --------
    >>> round(convergence_order([10, 100, 1000], [1.0, 0.1, 0.01]), 6)
    -1.0
    """
    pts = [(math.log(a), math.log(b)) for a, b in zip(n, err, strict=True) if b > 0 and a > 0]
    if len(pts) < 2:
        return math.nan
    x, y = np.array(pts).T
    return float(np.polyfit(x, y, 1)[0])
