"""rockboost analytics: closed-form and reduced-order models of the fragmentation boost.

Everything here is in SI units (m, s, kg, J, Pa); angles are in degrees where the
parameter name ends in ``_deg`` and nowhere else.  Models follow De Blasio & Crosta
(2015, GRL, Supporting Information); choices the paper leaves open are marked
"ours" in the docstrings.  ``boost`` never imports ``dem``.

Examples
--------
>>> import boost
>>> round(float(boost.boost_ratio(70.0, 10.0, 20.0)), 4)
0.4241

``import boost`` stays light (NumPy only): SciPy is imported inside the functions that use it,
and :mod:`boost.symbolic` (SymPy) on first access of ``boost.symbolic``.
"""

import importlib as _importlib
from typing import Any as _Any

from boost.fragments import fit_fractal, fit_weibull, fragmentation_degree
from boost.materials import (
    contact_time,
    damping_ratio_from_restitution,
    p_wave_speed,
    restitution_from_damping_ratio,
    rock_mass_ucs,
)
from boost.powerlaw import (
    fragment_count,
    population_boost_ratio,
    powerlaw_moment,
    sample_fragment_masses,
)
from boost.runout import fahrboschung_deg, mobility_ratio, runout_increase, sliding_runout
from boost.sectors import boost_ratio, lab_frame_boost_ratio, momentum_gain
from boost.two_clast import TwoClastResult, critical_slope_deg, two_clast

__all__ = [
    "symbolic",
    "boost_ratio",
    "momentum_gain",
    "lab_frame_boost_ratio",
    "two_clast",
    "TwoClastResult",
    "critical_slope_deg",
    "powerlaw_moment",
    "sample_fragment_masses",
    "population_boost_ratio",
    "fragment_count",
    "sliding_runout",
    "runout_increase",
    "mobility_ratio",
    "fahrboschung_deg",
    "fit_weibull",
    "fit_fractal",
    "fragmentation_degree",
    "p_wave_speed",
    "rock_mass_ucs",
    "contact_time",
    "damping_ratio_from_restitution",
    "restitution_from_damping_ratio",
]

_LAZY_SUBMODULES = ("symbolic",)


def __getattr__(name: str) -> _Any:
    """Import the heavy submodule ``boost.symbolic`` (SymPy) on first access.

    Examples
    --------
    >>> import boost
    >>> boost.symbolic.__name__
    'boost.symbolic'
    """
    if name in _LAZY_SUBMODULES:
        module = _importlib.import_module(f"boost.{name}")
        globals()[name] = module
        return module
    raise AttributeError(f"module 'boost' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
