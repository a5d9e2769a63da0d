"""Contact-law closed forms the engine needs, taken from :mod:`boost.materials`.

One import point so that every effect derives damping and time scales the same way
(linear spring–dashpot, MODEL.md §7).

Examples
--------
>>> round(contact_time(1e5, 0.5), 6)
0.007025
"""

from __future__ import annotations

from boost.materials import contact_time
from boost.materials import damping_ratio_from_restitution as damping_ratio

__all__ = ["contact_time", "damping_ratio"]
