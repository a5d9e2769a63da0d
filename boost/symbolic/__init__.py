"""Symbolic (sympy) derivations behind every closed form in :mod:`boost`.

Each function returns a sympy expression (or a small dict of them); the numeric
modules are tested against these at random points.  Split by topic:
:mod:`boost.symbolic.sectors` (sector integrals, lab-frame sector boundaries) and
:mod:`boost.symbolic.populations` (power-law moments, two-clast energy balance,
runout, fractal dimension).
"""

from boost.symbolic.populations import *  # noqa: F401,F403
from boost.symbolic.sectors import *  # noqa: F401,F403
