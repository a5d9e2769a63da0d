"""Small material closed forms: P-wave speed of a packing, Hoek-Brown rock-mass strength, and
the linear spring-dashpot contact law (docs/model.md#damping-from-restitution).

Linear spring-dashpot contact of stiffness ``k`` between bodies of effective mass ``m*``:
``omega_0 = sqrt(k/m*)``, damping ratio ``zeta = c / (2 sqrt(m* k))``.  A coefficient of
restitution ``e`` corresponds to ``zeta = -ln e / sqrt(pi**2 + ln(e)**2)`` (inverse
``e = exp(-pi zeta / sqrt(1 - zeta**2))``) and the contact lasts
``t_c = pi / sqrt(k/m* - (c/(2 m*))**2) = pi / (omega_0 sqrt(1 - zeta**2))``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from boost._validate import check_where as _check
from boost._validate import finite_array as _arr
from boost._validate import finite_result as _finite
from boost._validate import plain as _out

__all__ = [
    "p_wave_speed",
    "rock_mass_ucs",
    "damping_ratio_from_restitution",
    "restitution_from_damping_ratio",
    "contact_time",
    "dashpot_coefficient",
]





def p_wave_speed(
    young_modulus: ArrayLike, poisson: ArrayLike, porosity: ArrayLike, grain_density: ArrayLike
) -> float | np.ndarray:
    """P-wave speed of a bonded packing (Zhao et al. 2018, Eqs. 2-3).

    ``v_p = sqrt(E_b/rho_b * (1 - nu)/((1 + nu)(1 - 2 nu)))`` with ``rho_b = (1 - n) rho_s``.

    Parameters
    ----------
    young_modulus : array_like
        Bulk Young's modulus of the packing ``E_b > 0`` (Pa).
    poisson : array_like
        Poisson's ratio ``nu`` in (-1, 0.5) (dimensionless).
    porosity : array_like
        Porosity ``n`` in [0, 1) (dimensionless).
    grain_density : array_like
        Density of the solid grains ``rho_s > 0`` (kg/m^3).

    Returns
    -------
    float or ndarray
        ``v_p`` (m/s).

    Examples
    --------
    >>> round(p_wave_speed(1.67e9, 0.25, 0.41, 2650.0))  # Zhao et al. 2018: 1,132 m/s
    1132
    """
    E = _arr("young_modulus", young_modulus)
    _check("young_modulus", E, E > 0, "> 0 (Pa)")
    nu = _arr("poisson", poisson)
    _check("poisson", nu, (nu > -1) & (nu < 0.5), "in (-1, 0.5)")
    n = _arr("porosity", porosity)
    _check("porosity", n, (n >= 0) & (n < 1), "in [0, 1)")
    rho_s = _arr("grain_density", grain_density)
    _check("grain_density", rho_s, rho_s > 0, "> 0 (kg/m^3)")
    rho_b = (1.0 - n) * rho_s
    with np.errstate(over="ignore", divide="ignore", under="ignore"):
        v = np.sqrt(E / rho_b) * np.sqrt((1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu)))
    return _out(_finite("p_wave_speed v_p", v, "young_modulus / ((1 - porosity) grain_density)"))


def rock_mass_ucs(intact_ucs: ArrayLike, hoek_brown_s: ArrayLike) -> float | np.ndarray:
    """Rock-mass uniaxial compressive strength (Hoek-Brown): ``UCS_m = sqrt(S) UCS_r``.

    Parameters
    ----------
    intact_ucs : array_like
        UCS of the intact rock ``UCS_r > 0`` (Pa).
    hoek_brown_s : array_like
        Hoek-Brown constant ``S`` in [0, 1] (dimensionless; 1 for intact rock).

    Returns
    -------
    float or ndarray
        ``UCS_m`` (Pa).

    Examples
    --------
    >>> round(rock_mass_ucs(108.9e6, 0.001) / 1e6, 2)  # Tangjia 2020: 3.44 MPa
    3.44
    """
    ucs = _arr("intact_ucs", intact_ucs)
    _check("intact_ucs", ucs, ucs > 0, "> 0 (Pa)")
    S = _arr("hoek_brown_s", hoek_brown_s)
    _check("hoek_brown_s", S, (S >= 0) & (S <= 1), "in [0, 1]")
    return _out(np.sqrt(S) * ucs)


def _restitution(e: ArrayLike) -> np.ndarray:
    ea = _arr("restitution", e)
    _check("restitution", ea, (ea > 0) & (ea <= 1), "in (0, 1]")
    return ea


def _zeta(e: np.ndarray) -> np.ndarray:
    ln_e = np.log(e)
    return -ln_e / np.hypot(np.pi, ln_e) + 0.0  # + 0.0 turns -0.0 (e = 1) into 0.0


def damping_ratio_from_restitution(restitution: ArrayLike) -> float | np.ndarray:
    """Damping ratio of a linear spring-dashpot giving restitution ``e``.

    ``zeta = -ln e / sqrt(pi**2 + ln(e)**2)``: ``e = 1`` gives 0, ``e -> 0`` gives ``zeta -> 1``.

    Parameters
    ----------
    restitution : array_like
        Coefficient of restitution ``e`` in (0, 1] (dimensionless).

    Returns
    -------
    float or ndarray
        ``zeta`` in [0, 1) (dimensionless).

    Examples
    --------
    >>> damping_ratio_from_restitution(1.0)
    0.0
    >>> round(damping_ratio_from_restitution(0.5), 6)
    0.215454
    """
    return _out(_zeta(_restitution(restitution)))


def restitution_from_damping_ratio(damping_ratio: ArrayLike) -> float | np.ndarray:
    """Restitution of a linear spring-dashpot with damping ratio ``zeta``.

    ``e = exp(-pi zeta / sqrt(1 - zeta**2))``, the inverse of
    :func:`damping_ratio_from_restitution`.

    Parameters
    ----------
    damping_ratio : array_like
        ``zeta`` in [0, 1) (dimensionless; 1 is critical damping, no rebound).

    Returns
    -------
    float or ndarray
        ``e`` in (0, 1] (dimensionless).

    Examples
    --------
    >>> restitution_from_damping_ratio(0.0)
    1.0
    >>> round(restitution_from_damping_ratio(damping_ratio_from_restitution(0.3)), 12)
    0.3
    """
    z = _arr("damping_ratio", damping_ratio)
    _check("damping_ratio", z, (z >= 0) & (z < 1), "in [0, 1)")
    return _out(np.exp(-np.pi * z / np.sqrt((1.0 - z) * (1.0 + z))))


def _spring(stiffness: ArrayLike, effective_mass: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    k = _arr("stiffness", stiffness)
    _check("stiffness", k, k > 0, "> 0 (N/m)")
    m = _arr("effective_mass", effective_mass)
    _check("effective_mass", m, m > 0, "> 0 (kg)")
    return k, m


def dashpot_coefficient(
    stiffness: ArrayLike, effective_mass: ArrayLike, restitution: ArrayLike
) -> float | np.ndarray:
    """Linear dashpot coefficient ``c = 2 zeta sqrt(m* k)`` giving restitution ``e``.

    Parameters
    ----------
    stiffness : array_like
        Contact stiffness ``k > 0`` (N/m).
    effective_mass : array_like
        Effective mass ``m* = m_i m_j/(m_i + m_j) > 0`` (kg; the body mass against a wall).
    restitution : array_like
        Coefficient of restitution ``e`` in (0, 1] (dimensionless).

    Returns
    -------
    float or ndarray
        ``c`` (N s/m).

    Examples
    --------
    >>> dashpot_coefficient(1e6, 1.0, 1.0)
    0.0
    >>> round(dashpot_coefficient(1e6, 1.0, 0.5), 3)  # 2 * 0.215454 * 1000
    430.908
    """
    k, m = _spring(stiffness, effective_mass)
    with np.errstate(over="ignore"):
        c = 2.0 * _zeta(_restitution(restitution)) * (np.sqrt(m) * np.sqrt(k))
    return _out(_finite("dashpot_coefficient c", c, "stiffness * effective_mass"))


def contact_time(
    stiffness: ArrayLike, effective_mass: ArrayLike, restitution: ArrayLike = 1.0
) -> float | np.ndarray:
    """Duration of a linear spring-dashpot contact, ``t_c = pi / (omega_0 sqrt(1 - zeta**2))``.

    Equal to ``pi / sqrt(k/m* - (c/(2 m*))**2)`` with ``c`` from :func:`dashpot_coefficient`.

    Parameters
    ----------
    stiffness : array_like
        Contact stiffness ``k > 0`` (N/m).
    effective_mass : array_like
        Effective mass ``m* > 0`` (kg).
    restitution : array_like, optional
        Coefficient of restitution ``e`` in (0, 1] (dimensionless), default 1 (undamped).

    Returns
    -------
    float or ndarray
        ``t_c`` (s).

    Examples
    --------
    >>> import math
    >>> math.isclose(contact_time(1.0, 1.0), math.pi)
    True
    """
    k, m = _spring(stiffness, effective_mass)
    z = _zeta(_restitution(restitution))
    with np.errstate(over="ignore", divide="ignore", under="ignore"):
        t_c = np.pi * (np.sqrt(m) / np.sqrt(k)) / np.sqrt((1.0 - z) * (1.0 + z))
    return _out(_finite("contact_time t_c", t_c, "effective_mass / stiffness"))
