"""Runout of a frictional slider and its increase by a boost (SI Text S6, SI 14-16).

Frictional sliding on the floor: ``mu g R = U_x**2 / 2``.  A speed gain ``Delta U_x`` gives
``Delta R / R = (Delta U_x/U_x)**2 + 2 Delta U_x/U_x``; at constant mass ``Delta U_x/U_x`` is the
boost ratio ``F``, so ``Delta R/R = F**2 + 2F ~ 2F``.  Mobility is measured by ``H/L`` and by the
Fahrboeschung ``atan(H/L)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from boost._validate import check_where as _check
from boost._validate import finite_array as _arr
from boost._validate import finite_result as _finite
from boost._validate import plain as _out

__all__ = ["sliding_runout", "runout_increase", "mobility_ratio", "fahrboschung_deg"]





def sliding_runout(
    horizontal_speed: ArrayLike, friction: ArrayLike, gravity: ArrayLike = 9.81
) -> float | np.ndarray:
    """Runout of a frictional slider on a horizontal floor, ``R = U_x**2 / (2 mu g)`` (SI 14).

    Parameters
    ----------
    horizontal_speed : array_like
        Horizontal speed at the start of the floor ``U_x >= 0`` (m/s).
    friction : array_like
        Friction coefficient ``mu > 0`` (dimensionless).
    gravity : array_like, optional
        Gravitational acceleration ``g > 0`` (m/s^2), default 9.81.

    Returns
    -------
    float or ndarray
        Runout ``R`` (m).

    Examples
    --------
    >>> round(sliding_runout(20.0, 0.5, gravity=10.0), 12)
    40.0
    """
    U = _arr("horizontal_speed", horizontal_speed)
    _check("horizontal_speed", U, U >= 0, ">= 0 (m/s)")
    mu = _arr("friction", friction)
    _check("friction", mu, mu > 0, "> 0")
    g = _arr("gravity", gravity)
    _check("gravity", g, g > 0, "> 0 (m/s^2)")
    with np.errstate(over="ignore", divide="ignore", under="ignore", invalid="ignore"):
        R = U * U / (2.0 * mu * g)
    return _out(_finite("sliding_runout R", R, "horizontal_speed**2 / (friction gravity)"))


def runout_increase(relative_speed_gain: ArrayLike) -> float | np.ndarray:
    """Relative runout increase ``Delta R / R = F**2 + 2F`` for a relative speed gain ``F`` (SI 16).

    Parameters
    ----------
    relative_speed_gain : array_like
        ``F = Delta U_x / U_x >= -1`` (dimensionless); at constant mass this is the boost ratio.

    Returns
    -------
    float or ndarray
        ``Delta R / R`` (dimensionless), computed as ``F (F + 2)``.

    Examples
    --------
    >>> round(runout_increase(0.1), 12)
    0.21
    """
    F = _arr("relative_speed_gain", relative_speed_gain)
    _check("relative_speed_gain", F, F >= -1, ">= -1 (speed cannot become negative)")
    with np.errstate(over="ignore"):
        out = F * (F + 2.0)
    return _out(_finite("runout_increase Delta R / R", out, "relative_speed_gain**2"))


def mobility_ratio(height: ArrayLike, length: ArrayLike) -> float | np.ndarray:
    """Mobility ``H / L``: fall height over horizontal travel distance.

    Parameters
    ----------
    height : array_like
        Fall height ``H >= 0`` (m).
    length : array_like
        Horizontal travel distance ``L > 0`` (m).

    Returns
    -------
    float or ndarray
        ``H / L`` (dimensionless).

    Examples
    --------
    >>> mobility_ratio(500.0, 2000.0)
    0.25
    """
    H = _arr("height", height)
    _check("height", H, H >= 0, ">= 0 (m)")
    L = _arr("length", length)
    _check("length", L, L > 0, "> 0 (m)")
    with np.errstate(over="ignore", under="ignore"):
        out = H / L
    return _out(_finite("mobility_ratio H/L", out, "height / length"))


def fahrboschung_deg(height: ArrayLike, length: ArrayLike) -> float | np.ndarray:
    """Fahrboeschung (travel angle) ``atan(H / L)`` in degrees.

    Parameters
    ----------
    height : array_like
        Fall height ``H >= 0`` (m).
    length : array_like
        Horizontal travel distance ``L > 0`` (m).

    Returns
    -------
    float or ndarray
        Travel angle (degrees).

    Examples
    --------
    >>> round(fahrboschung_deg(1000.0, 1000.0), 12)
    45.0
    """
    H = _arr("height", height)
    _check("height", H, H >= 0, ">= 0 (m)")
    L = _arr("length", length)
    _check("length", L, L > 0, "> 0 (m)")
    return _out(np.rad2deg(np.arctan2(H, L)))
