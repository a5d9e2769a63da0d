"""Two-clast model of fragmentation at the kink (De Blasio & Crosta 2015, SI Text S3, SI 4-5).

A block of mass ``M`` arrives at the kink with **horizontal** velocity ``U``; its vertical
velocity ``U tan(beta)`` is destroyed at impact (docs/model.md#two-clast).  Part of that kinetic energy,
less the fragmentation energy ``f``, goes to a small clast of mass ``M2`` as extra horizontal
speed ``K U``::

    1/2 M2 (K U)**2 = 1/2 M U**2 tan(beta)**2 - f
    K = sqrt((M / M2) (tan(beta)**2 - 2 f / (M U**2)))

Clast 1 keeps ``U``, clast 2 leaves at ``U (1 + K)``; on a floor with friction ``mu`` the runouts
are ``R_i = U_i**2 / (2 mu g)`` and the deposit stretches by ``R2 - R1 = U**2 (K**2 + 2K)/(2 mu g)``.

Below the critical angle ``tan(beta_c)**2 = 2 f / (M U**2)`` the energy does not suffice: the
model returns ``fragmented = False`` with ``K = 0``, zero boost and zero stretching -- never NaN.
At exactly ``beta = beta_c`` -- the value :func:`critical_slope_deg` returns, to the last bit --
the excess energy is zero, ``K = 0`` and the block is reported as not fragmented; for every
``beta > beta_c`` it is fragmented with ``K > 0``.  The comparison is made in degrees, and the
excess ``tan(beta)**2 - tan(beta_c)**2`` is evaluated as
``sin(beta - beta_c) (tan beta + tan beta_c) / (cos beta cos beta_c)``, whose sign is that of
``beta - beta_c`` exactly (a plain difference of squares has either sign near the boundary, and
``sqrt(M / M2)`` turns that rounding into a visible ``K``).

``slope_deg = 90`` is refused: with a finite horizontal speed ``U`` the destroyed vertical speed
``U tan(beta)`` would be infinite (a vertical wall means ``U = 0`` and a different
parametrisation).  ``slope_deg`` therefore lies in ``[0, 90)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from boost._validate import check_where as _check
from boost._validate import finite_array as _arr
from boost._validate import finite_result as _finite
from boost._validate import plain as _out

__all__ = ["TwoClastResult", "two_clast", "critical_slope_deg"]





@dataclass(frozen=True)
class TwoClastResult:
    """Outcome of :func:`two_clast` (floats for scalar inputs, arrays otherwise).

    Attributes
    ----------
    K : float or ndarray
        Relative extra horizontal speed of clast 2 (dimensionless); 0 when not fragmented.
    clast_speeds : tuple
        ``(U, U (1 + K))``: horizontal speeds of clast 1 and clast 2 (m/s).
    stretching : float or ndarray
        Runout difference ``R2 - R1 = U**2 (K**2 + 2K)/(2 mu g)`` (m).
    boost : float or ndarray
        Momentum boost of the pair ``(M2/M) K`` (dimensionless).
    fragmented : bool or ndarray of bool
        Whether ``beta > beta_c`` (enough energy to break the block); always ``K > 0`` where
        True and ``K = 0`` where False (so also False in the float-underflow sliver
        ``0 < beta - beta_c < ~1e-320`` deg, where ``K`` rounds to 0).
    critical_slope_deg : float or ndarray
        ``beta_c = atan(sqrt(2 f/(M U**2)))`` (degrees), 90 where that tangent overflows.
    """

    K: float | np.ndarray
    clast_speeds: tuple[float | np.ndarray, float | np.ndarray]
    stretching: float | np.ndarray
    boost: float | np.ndarray
    fragmented: bool | np.ndarray
    critical_slope_deg: float | np.ndarray


def _critical_deg(U: np.ndarray, M: np.ndarray, f: np.ndarray) -> np.ndarray:
    """``beta_c = atan(sqrt(2 f / M) / U)`` in degrees, as ``atan2``: no ``U**2`` that could
    under- or overflow (a tiny ``U`` gives 90 deg, ``f = 0`` gives 0 deg, never NaN)."""
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        y = np.sqrt(2.0 * f) / np.sqrt(M)
    return np.rad2deg(np.arctan2(y, U))


def critical_slope_deg(
    horizontal_speed: ArrayLike, mass: ArrayLike, fragmentation_energy: ArrayLike
) -> float | np.ndarray:
    """Critical slope angle below which the block cannot fragment, ``tan^2 b_c = 2f/(M U^2)``.

    Parameters
    ----------
    horizontal_speed : array_like
        Horizontal velocity at impact ``U > 0`` (m/s).
    mass : array_like
        Block mass ``M > 0`` (kg).
    fragmentation_energy : array_like
        Energy consumed by fragmentation ``f >= 0`` (J).

    Returns
    -------
    float or ndarray
        ``beta_c`` in [0, 90) (degrees).

    Examples
    --------
    >>> round(critical_slope_deg(10.0, 2.0, 100.0), 9)  # 2f/(MU^2) = 1 -> 45 degrees
    45.0
    """
    U = _arr("horizontal_speed", horizontal_speed)
    _check("horizontal_speed", U, U > 0, "> 0 (m/s)")
    M = _arr("mass", mass)
    _check("mass", M, M > 0, "> 0 (kg)")
    f = _arr("fragmentation_energy", fragmentation_energy)
    _check("fragmentation_energy", f, f >= 0, ">= 0 (J)")
    return _out(_critical_deg(U, M, f))


def two_clast(
    slope_deg: ArrayLike,
    horizontal_speed: ArrayLike,
    mass: ArrayLike,
    clast_mass: ArrayLike,
    fragmentation_energy: ArrayLike,
    friction: ArrayLike,
    gravity: ArrayLike = 9.81,
) -> TwoClastResult:
    """Two-clast fragmentation at the kink: ``K``, clast speeds, deposit stretching, boost.

    Parameters
    ----------
    slope_deg : array_like
        Slope angle ``beta`` in [0, 90) (degrees); 90 is refused (module docstring).
    horizontal_speed : array_like
        Horizontal velocity ``U > 0`` of the block at impact (m/s); the vertical velocity
        destroyed at impact is ``U tan(beta)``.
    mass : array_like
        Block mass ``M > 0`` (kg).
    clast_mass : array_like
        Mass of the small, fast clast ``0 < M2 <= M`` (kg).
    fragmentation_energy : array_like
        Energy consumed by breaking the block ``f >= 0`` (J).
    friction : array_like
        Basal friction coefficient of the floor ``mu > 0`` (dimensionless).
    gravity : array_like, optional
        Gravitational acceleration ``g > 0`` (m/s^2), default 9.81.

    Returns
    -------
    TwoClastResult
        All inputs broadcast together; floats/bools for scalar inputs.

    Examples
    --------
    >>> r = two_clast(45.0, 10.0, 4.0, 1.0, 0.0, 0.5, gravity=10.0)
    >>> round(r.K, 12), round(r.boost, 12), r.fragmented  # K = sqrt(M/M2 tan^2 45) = 2
    (2.0, 0.5, True)
    >>> round(r.stretching, 9)  # U^2 (K^2 + 2K)/(2 mu g) = 100 * 8 / 10
    80.0
    >>> two_clast(10.0, 10.0, 2.0, 1.0, 100.0, 0.5).fragmented  # below beta_c = 45 degrees
    False
    """
    b = _arr("slope_deg", slope_deg)
    _check("slope_deg", b, (b >= 0) & (b < 90), "in [0, 90) (degrees); tan(90) is infinite")
    U = _arr("horizontal_speed", horizontal_speed)
    _check("horizontal_speed", U, U > 0, "> 0 (m/s)")
    M = _arr("mass", mass)
    _check("mass", M, M > 0, "> 0 (kg)")
    M2 = _arr("clast_mass", clast_mass)
    _check("clast_mass", M2, M2 > 0, "> 0 (kg)")
    Mb, M2b = np.broadcast_arrays(M, M2)
    _check("clast_mass", M2b, M2b <= Mb, "<= mass")
    f = _arr("fragmentation_energy", fragmentation_energy)
    _check("fragmentation_energy", f, f >= 0, ">= 0 (J)")
    mu = _arr("friction", friction)
    _check("friction", mu, mu > 0, "> 0")
    g = _arr("gravity", gravity)
    _check("gravity", g, g > 0, "> 0 (m/s^2)")

    # The boundary is the angle critical_slope_deg returns, compared in degrees, so that
    # beta = critical_slope_deg(U, M, f) is exactly "not fragmented, K = 0" (rounding of
    # tan(beta)**2 - 2f/(MU^2) otherwise gives either sign there, and sqrt(M/M2) amplifies it).
    # tan(b) - tan(b_c) = sin(b - b_c) / (cos b cos b_c) keeps the sign of b - b_c exactly.
    beta_c = _critical_deg(U, M, f)
    rad_b, rad_c = np.deg2rad(b), np.deg2rad(beta_c)
    with np.errstate(over="ignore", invalid="ignore", under="ignore", divide="ignore"):
        tan_diff = np.sin(np.deg2rad(b - beta_c)) / (np.cos(rad_b) * np.cos(rad_c))
        excess = tan_diff * (np.tan(rad_b) + np.tan(rad_c))     # tan(b)**2 - tan(b_c)**2
        K = np.sqrt(M) / np.sqrt(M2) * np.sqrt(np.maximum(excess, 0.0))
        # = (b > beta_c), except where b - beta_c < ~1e-320 deg makes K underflow to 0
        fragmented = K > 0.0
        stretching = U * U * K * (K + 2.0) / (2.0 * mu * g)
        boost = (M2 / M) * K
        speed2 = U * (1.0 + K)
    grows = "horizontal_speed, mass / clast_mass and 1 / (friction gravity)"
    for name, x in (("K", K), ("clast 2 speed U (1 + K)", speed2),
                    ("stretching R2 - R1", stretching), ("boost (M2/M) K", boost)):
        _finite(f"two_clast {name}", x, grows)
    shape = np.broadcast_shapes(b.shape, U.shape, M.shape, M2.shape, f.shape, mu.shape, g.shape)
    bc = lambda x: np.broadcast_to(x, shape).copy()  # noqa: E731
    return TwoClastResult(
        K=_out(bc(K)),
        clast_speeds=(_out(bc(U)), _out(bc(speed2))),
        stretching=_out(bc(stretching)),
        boost=_out(bc(boost)),
        fragmented=_out(bc(fragmented)),
        critical_slope_deg=_out(bc(beta_c)),
    )
