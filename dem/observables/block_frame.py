"""The block frame: coordinates of a block's disks along and across it (docs/model.md#geometry).

``u`` runs along the block length from its front (downslope end) toward its rear, ``v``
across it from its base (the face on the slope) toward its top; for a block on a slope of
angle β, ``u`` runs along the upslope direction ``t = (-cos β, sin β)`` and ``v`` along the
outward normal ``n = (sin β, cos β)``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dem.observables._checks import finite as _finite
from dem.observables._checks import vector as _vector

__all__ = ["BlockFrame", "block_frame", "thickness_normal_to_slope"]

@dataclass(frozen=True)
class BlockFrame:
    """Block-frame coordinates of the particles (see :func:`block_frame`)."""

    u: NDArray[np.float64]
    v: NDArray[np.float64]
    length: float
    height: float


def block_frame(
    x: ArrayLike, y: ArrayLike, slope_deg: float, radius: ArrayLike | None = None
) -> BlockFrame:
    """Coordinates of a block resting on a slope of angle β, in the block frame.

    ``u = (p - p_0) · t`` with ``t = (-cos β, sin β)`` (upslope) and ``v = (p - p_0) · n`` with
    ``n = (sin β, cos β)`` (outward normal, docs/model.md#geometry), shifted so that the front edge
    (smallest ``u - r``) is at ``u = 0`` and the base (smallest ``v - r``) at ``v = 0``.

    Parameters
    ----------
    x, y : array_like
        Particle positions (m), usually of the first snapshot.
    slope_deg : float
        Slope angle β (degrees); 0 for a block on a horizontal floor (``u = -x``: front = +x end).
    radius : array_like, optional
        Disk radii (m) to measure the block's edges; default 0 (particle centres).

    Returns
    -------
    BlockFrame
        ``u``, ``v`` (m) per particle and the block ``length`` = max(u + r), ``height`` =
        max(v + r) (m).

    Examples
    --------
    >>> import numpy as np
    >>> f = block_frame([0.0, -2.0, 0.0, -2.0], [0.0, 0.0, 1.0, 1.0], 0.0)
    >>> f.u.tolist(), f.v.tolist(), f.length, f.height
    ([0.0, 2.0, 0.0, 2.0], [0.0, 0.0, 1.0, 1.0], 2.0, 1.0)
    """
    xa = _finite("x", _vector("x", x), units="m")
    ya = _finite("y", _vector("y", y, xa.size), units="m")
    if xa.size == 0:
        raise ValueError("x must hold at least one particle")
    r = (np.zeros_like(xa) if radius is None
         else _finite("radius", _vector("radius", radius, xa.size), lower=0.0, units="m"))
    b = math.radians(float(slope_deg))
    u = -xa * math.cos(b) + ya * math.sin(b)
    v = xa * math.sin(b) + ya * math.cos(b)
    u = u - float(np.min(u - r))
    v = v - float(np.min(v - r))
    return BlockFrame(u=u, v=v, length=float(np.max(u + r)), height=float(np.max(v + r)))


def thickness_normal_to_slope(snapshot: Mapping[str, Any], slope_deg: float) -> float:
    """Extent (m) of the disks along the slope normal n = (sin β, cos β), edge to edge.

    Parameters
    ----------
    snapshot : mapping
        ``x``, ``y`` (m) and ``radius`` (m) of the disks.
    slope_deg : float
        Slope angle β (degrees).

    Returns
    -------
    float
        ``max(v + r) - min(v - r)`` with ``v = x sin β + y cos β`` (m).

    Examples
    --------
    >>> import numpy as np
    >>> round(thickness_normal_to_slope({"x": np.array([0.0, 1.0]), "y": np.array([0.0, 0.0]),
    ...                                  "radius": np.array([0.5, 0.5])}, 90.0), 6)
    2.0
    """
    b = np.radians(slope_deg)
    v = np.asarray(snapshot["x"]) * np.sin(b) + np.asarray(snapshot["y"]) * np.cos(b)
    r = np.asarray(snapshot["radius"])
    return float((v + r).max() - (v - r).min())
