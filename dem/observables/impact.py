"""Impact measures of a block hitting the floor: strain rate and fracture stress.

Definitions: docs/model.md#impact-measures.

Both are the measures of Zhao et al. (2017): the impact strain rate ``|v_v| / l`` and the
fracture stress ``F_v sin β / A``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from dem.observables._checks import finite as _finite
from dem.observables._checks import scalar_or_array as _out

__all__ = ["impact_strain_rate", "fracture_stress"]

def impact_strain_rate(v_vertical: ArrayLike, block_length: ArrayLike) -> float | np.ndarray:
    """Impact strain rate ``|v_v| / l`` (s⁻¹; docs/model.md#impact-measures, Zhao et al. 2017).

    Parameters
    ----------
    v_vertical : array_like
        Vertical impact speed ``v_v`` (m/s), e.g. ``sqrt(2 g H) sin β``; its sign is ignored.
    block_length : array_like
        Block length ``l > 0`` along the slope (m).

    Returns
    -------
    float or ndarray
        Strain rate (1/s).

    Examples
    --------
    >>> import math
    >>> v_v = math.sqrt(2 * 1962.0 * 0.425) * math.sin(math.radians(70.0))
    >>> round(impact_strain_rate(v_v, 0.095))   # Zhao 2017 quote 275-428 1/s for 40-90 deg
    404
    """
    v = np.abs(np.asarray(v_vertical, dtype=float))
    _finite("v_vertical", v, units="m/s")
    ell = np.asarray(block_length, dtype=float)
    _finite("block_length", ell, lower=0.0, strict=True, units="m")
    return _out(v / ell)


def fracture_stress(
    vertical_force: ArrayLike, area: ArrayLike, slope_deg: ArrayLike
) -> float | np.ndarray:
    """Fracture stress ``F_v / (A / sin β)`` (Pa; docs/model.md#impact-measures, Zhao et al. 2017).

    Parameters
    ----------
    vertical_force : array_like
        Vertical force on the block at impact ``F_v`` (N), e.g. the peak of the series
        ``terrain_fy``; its sign is ignored.
    area : array_like
        Area ``A > 0`` of the contact face (m²).  In 2D, ``A = l T``: the block length ``l``
        along the slope times the disk thickness ``T`` (``Result.scene["scene"]["thickness"]``).
    slope_deg : array_like
        Slope angle β in (0, 90] (degrees).

    Returns
    -------
    float or ndarray
        ``|F_v| sin β / A`` (Pa).

    Examples
    --------
    >>> round(fracture_stress(1.0e6, 0.095 * 0.01, 90.0) / 1e6, 3)   # MPa
    1052.632
    """
    F = np.abs(np.asarray(vertical_force, dtype=float))
    _finite("vertical_force", F, units="N")
    A = np.asarray(area, dtype=float)
    _finite("area", A, lower=0.0, strict=True, units="m^2")
    b = np.asarray(slope_deg, dtype=float)
    if not np.all(np.isfinite(b) & (b > 0) & (b <= 90)):
        raise ValueError(f"slope_deg must be in (0, 90] (degrees); got {slope_deg!r}")
    return _out(F * np.sin(np.radians(b)) / A)
