"""Where a disk touches the terrain: the one contact geometry of force, energy and export.

The terrain is a set of polylines of straight segments (the table ``seg``, columns
:data:`dem.tables.SEG_COLUMNS`).  A disk touches segment ``s`` at the nearest point of
``s`` to its centre, with one rule for a vertex shared by two joined segments: the
vertex belongs to the segment that *ends* there, and only when the centre also lies
before the start of the next segment (the wedge outside a convex break).  So a disk
pressed into a convex vertex has one contact, not one per segment, and a disk near a
concave (valley) vertex touches each face at its own foot point.  An open end (no
joined segment) is a vertex of its one segment.

The generated kernel calls :func:`wall_contact` in its force loop and in
``elastic_energy``, and :mod:`dem.lammps.export` its array form :func:`wall_offsets`,
so the three cannot disagree about a contact.
"""

from __future__ import annotations

import numpy as np
from numba import njit

import dem.tables
from dem.cache_stamp import forget_stale
from dem.tables import SEG

_X0, _Y0, _UX, _UY = SEG["x0"], SEG["y0"], SEG["ux"], SEG["uy"]
_LENGTH, _NEXT, _PREV = SEG["length"], SEG["next"], SEG["prev"]


@njit(cache=True)
def wall_contact(px, py, r, seg, s):
    """Contact of a disk (centre ``px, py``, radius ``r``, m) with terrain segment ``s``.

    Parameters
    ----------
    px, py, r : float
        Centre and radius of the disk (m), in the terrain's frame.
    seg : ndarray, shape (n_segments, len(SEG_COLUMNS))
        The segment table.
    s : int
        The segment.

    Returns
    -------
    touch : bool
        Whether the disk overlaps ``s`` at a point that ``s`` owns (vertex rule in the
        module docstring) and its centre is not on the segment itself.
    delta : float
        Overlap r − distance (m); 0 without contact.
    nx, ny : float
        Unit normal from the terrain to the centre; 0 without contact.
    dx, dy, dsq : float
        Offset from the nearest point of ``s`` to the centre (m) and its square (m²),
        with or without contact.

    Examples
    --------
    >>> import numpy as np
    >>> from dem.tables import SEG, SEG_COLUMNS
    >>> seg = np.zeros((1, len(SEG_COLUMNS)))
    >>> seg[0, [SEG["x1"], SEG["ux"], SEG["length"]]] = 1.0
    >>> seg[0, [SEG["next"], SEG["prev"]]] = -1.0
    >>> touch, delta, nx, ny, dx, dy, dsq = wall_contact(0.5, 0.1, 0.25, seg, 0)
    >>> bool(touch), round(delta, 12), ny
    (True, 0.15, 1.0)
    """
    ex = px - seg[s, _X0]
    ey = py - seg[s, _Y0]
    lam = ex * seg[s, _UX] + ey * seg[s, _UY]
    length = seg[s, _LENGTH]
    owned = True
    if lam <= 0.0:
        # the start vertex is the previous segment's, when there is one
        owned = seg[s, _PREV] < 0.0
        lam = 0.0
    elif lam >= length:
        nxt = int(seg[s, _NEXT])
        if nxt >= 0:
            # the end vertex is this segment's only beyond the next one's start
            lam_next = ((px - seg[nxt, _X0]) * seg[nxt, _UX]
                        + (py - seg[nxt, _Y0]) * seg[nxt, _UY])
            owned = lam_next <= 0.0
        lam = length
    dx = px - (seg[s, _X0] + lam * seg[s, _UX])
    dy = py - (seg[s, _Y0] + lam * seg[s, _UY])
    dsq = dx * dx + dy * dy
    if owned and dsq < r * r and dsq > 0.0:
        dist = np.sqrt(dsq)
        inv = 1.0 / dist
        return True, r - dist, dx * inv, dy * inv, dx, dy, dsq
    return False, 0.0, 0.0, 0.0, dx, dy, dsq


@njit(cache=True)
def wall_offsets(x, y, seg, s):
    """Offsets (m) from the nearest point of segment ``s`` to each centre ``x, y`` (m):
    :func:`wall_contact`'s ``dx, dy`` for every disk.

    Examples
    --------
    >>> import numpy as np
    >>> from dem.tables import SEG, SEG_COLUMNS
    >>> seg = np.zeros((1, len(SEG_COLUMNS)))
    >>> seg[0, [SEG["x1"], SEG["ux"], SEG["length"]]] = 1.0
    >>> seg[0, [SEG["next"], SEG["prev"]]] = -1.0
    >>> dx, dy = wall_offsets(np.array([0.5, 2.0]), np.array([-0.5, 0.0]), seg, 0)
    >>> dx.tolist(), dy.tolist()
    ([0.0, 1.0], [-0.5, 0.0])
    """
    n = x.shape[0]
    dx = np.empty(n)
    dy = np.empty(n)
    for i in range(n):
        out = wall_contact(x[i], y[i], 0.0, seg, s)
        dx[i] = out[4]
        dy[i] = out[5]
    return dx, dy


#: the file beside this module's Numba cache that records which :mod:`dem.tables` (whose
#: columns are compiled in) the cached functions were compiled against
TABLES_STAMP = "terrain_geometry.tables-stamp"
forget_stale((wall_contact, wall_offsets), [dem.tables], TABLES_STAMP)
