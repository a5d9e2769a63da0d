"""Column layouts of the tables that scenes, effects and the kernel share.

Each layout is a tuple of column names; the dict beside it maps a name to its column.
This module imports nothing from :mod:`dem`, so every module may import it; the
generated kernel declares the same columns as constants (``SEG_x0``, ``BP_kn`` ...)
written from these tuples (:mod:`dem.kernel.layout`).

Examples
--------
>>> SEG["length"], BS["broken"], TAGS["floor"]
(6, 3, 1)
"""

from __future__ import annotations

#: columns of the terrain segment table ``seg`` (one row per straight segment): start
#: and end point (m), unit direction, length (m), tag (:data:`TAGS`), the joined next
#: and previous segment (-1: an open end), and the material: normal stiffness (N/m),
#: damping ratio, Coulomb friction, tangential stiffness (N/m)
SEG_COLUMNS = (
    "x0", "y0", "x1", "y1", "ux", "uy", "length", "tag", "next", "prev",
    "kn", "zeta", "mu", "kt",
)
SEG = {name: i for i, name in enumerate(SEG_COLUMNS)}

#: the terrain tags (column ``tag`` of the segment table)
TAG_SLOPE = 0
TAG_FLOOR = 1
TAG_OTHER = 2
TAGS = {"slope": TAG_SLOPE, "floor": TAG_FLOOR, "other": TAG_OTHER}

#: columns of the static per-bond table (``BondSet.prm``)
BPRM = ("kn", "ks", "km", "area", "inertia", "rbar", "sigma_t", "cohesion", "tan_phi")
#: the kernel's table ``bprm``: :data:`BPRM` and the reciprocals the breakage test
#: multiplies by (a division costs several multiplications), from
#: :func:`dem.effects.bonds.kernel_table`
KERNEL_BPRM = BPRM + ("inv_ft_max", "inv_fs_max", "inv_m_max", "inv_area", "rbar_over_i")
BP = {k: i for i, k in enumerate(KERNEL_BPRM)}
#: columns of the dynamic per-bond state ``bst``
BST = ("fn", "fs", "m", "broken")
BS = {k: i for i, k in enumerate(BST)}
