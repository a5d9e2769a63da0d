"""Power-law fragment populations (De Blasio & Crosta 2015, SI Text S5, SI 8-13).

A fragment population is described by its **mass density** ``f(m) = K m**(-alpha)`` on
``[c, C] = [m_min, m_max]``: ``f(m) dm`` is the *mass* carried by fragments whose individual
mass lies in ``[m, m + dm]`` (docs/model.md#power-law-populations).  The *number* density of
fragments is therefore ``f(m) / m = K m**(-alpha - 1)``.  Fragments of mass ``m`` are ejected at
speed ``v(m) = A m**(-gamma)``.

Every integral here reduces to the kernel

``J(s; c, C) = integral_c^C m**(s - 1) dm = (C**s - c**s) / s``  (``= ln(C/c)`` at ``s = 0``),

which is evaluated by one formula, with no branch, that is accurate to a few ulps for every
real ``s`` (see :func:`truncated_power_integral`).  With ``L = ln(C/c)``:

``J = exp(max(s ln c, s ln C) + ln L + ln exprel(-|s| L))``,  ``exprel(x) = (e**x - 1)/x``.

It is the same function as ``c**s L exprel(s L)`` (for ``s <= 0``) and ``C**s L exprel(-s L)``
(for ``s >= 0``); both halves equal ``L`` at ``s = 0``, the argument of ``exprel`` is never
positive (so it never overflows) and ``exprel`` is accurate at tiny arguments, so the result is
continuous through ``s = 0`` to rounding.  The sum is exponentiated once, so ``J`` overflows only
where its value does; such results (``|J| > 1.8e308``, e.g. ``s = 200`` with ``C = 1e12`` kg) are
refused with a :class:`ValueError` rather than returned as ``inf``.  Mass ratios ``C/c`` up to
``1e300`` are supported.

The CDF (:func:`fragment_mass_cdf`) is a *ratio* of two such integrals and is evaluated as one,
``expm1(p t) / expm1(p L)`` with ``t = ln(m/c)`` (``p <= 0``), or
``exp(-p ln(C/m)) expm1(-p t) / expm1(-p L)`` (``p > 0``), so that no power of ``c``, ``C`` or
``m`` is ever formed: finite and in ``[0, 1]`` for every finite exponent and mass range.

All functions broadcast over numpy arrays and return a Python ``float`` for scalar inputs.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from boost._validate import check_where as _check
from boost._validate import finite_array as _as_float
from boost._validate import plain as _out

__all__ = [
    "truncated_power_integral",
    "powerlaw_moment",
    "fragment_count",
    "mass_normalisation",
    "speed_normalisation",
    "population_boost_ratio",
    "sample_fragment_masses",
    "fragment_mass_cdf",
]

Weight = Literal["number", "mass"]





def _check_bounds(m_min: ArrayLike, m_max: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    c = _as_float("m_min", m_min)
    C = np.asarray(m_max, dtype=float)
    _check("m_min", c, c > 0, "> 0 (kg)")
    _check("m_max", C, np.isfinite(C) & (C > 0), "finite and > 0 (kg)")
    cb, Cb = np.broadcast_arrays(c, C)
    _check("m_max", Cb, Cb > cb, "> m_min")
    with np.errstate(over="ignore"):
        ratio = Cb / cb
    _check("m_max / m_min", ratio, np.isfinite(ratio) & (ratio < 1e300), "< 1e300")
    return c, C


def _exprel(x: np.ndarray) -> np.ndarray:
    """``(e**x - 1)/x`` (1 at ``x = 0``) for ``x <= 0``, to a few ulps (``expm1`` is exact-ish)."""
    x = np.asarray(x, dtype=float)
    return np.divide(np.expm1(x), x, out=np.ones(x.shape), where=x != 0)


def _kernel(s: np.ndarray, c: np.ndarray, C: np.ndarray) -> np.ndarray:
    """(C**s - c**s)/s for validated inputs (0 < c < C, C/c < 1e300); see module docstring.

    Overflows to ``inf`` only where the value itself exceeds the float range (callers refuse it
    with :func:`_finite`); never NaN, never a warning.
    """
    L = np.log1p((C - c) / c)  # ln(C/c), accurate also when C/c is close to 1
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        log_dominant = np.maximum(s * np.log(c), s * np.log(C))  # ln max(c**s, C**s)
        log_j = log_dominant + np.log(L) + np.log(_exprel(-np.abs(s) * L))
        return np.exp(log_j)


def _finite(what: str, value: np.ndarray, hint: str) -> np.ndarray:
    """``value`` unchanged if finite everywhere, else one-line ValueError naming the cause."""
    value = np.asarray(value)
    if not np.all(np.isfinite(value)):
        raise ValueError(f"{what} exceeds the float64 range (1.8e308) for these inputs; {hint}")
    return value


_MOMENT_HINT = ("the moment grows like max(m_min, m_max)**s, s = 1 - alpha - n gamma: "
                "reduce |s| or the mass range")


def truncated_power_integral(s: ArrayLike, m_min: ArrayLike, m_max: ArrayLike) -> float | np.ndarray:
    """Integral of ``m**(s - 1)`` from ``m_min`` to ``m_max``: ``(C**s - c**s)/s``, stably.

    Parameters
    ----------
    s : array_like
        Exponent shift (dimensionless), any finite real; ``s = 0`` gives ``ln(C/c)``.
    m_min, m_max : array_like
        Integration bounds ``0 < c < C`` (kg), with ``C/c < 1e300``.

    Returns
    -------
    float or ndarray
        The integral, in kg**s.  One branch-free formula, accurate to a few ulps and
        continuous through ``s = 0`` (module docstring).

    Examples
    --------
    >>> round(truncated_power_integral(0.0, 1.0, 10.0), 12)  # ln 10
    2.302585092994
    >>> round(truncated_power_integral(1.0, 1.0, 10.0), 12)  # (10 - 1) / 1
    9.0
    >>> abs(truncated_power_integral(1e-16, 1.0, 1e18) / truncated_power_integral(0.0, 1.0, 1e18) - 1) < 1e-14
    True
    """
    s_arr = _as_float("s", s)
    c, C = _check_bounds(m_min, m_max)
    return _out(_finite("truncated_power_integral", _kernel(s_arr, c, C),
                        "it grows like max(m_min, m_max)**s: reduce |s| or the mass range"))


def powerlaw_moment(
    n: ArrayLike,
    K: ArrayLike,
    alpha: ArrayLike,
    A: ArrayLike,
    gamma: ArrayLike,
    m_min: ArrayLike,
    m_max: ArrayLike,
) -> float | np.ndarray:
    """Moment ``I_n = integral_c^C K m**(-alpha) (A m**(-gamma))**n dm`` (SI 11-13).

    ``I_n = K A**n (C**s - c**s)/s`` with ``s = 1 - alpha - n gamma``, and ``K A**n ln(C/c)`` at
    ``s = 0`` -- one formula for every ``s`` (:func:`truncated_power_integral`).

    Parameters
    ----------
    n : array_like
        Order of the moment (dimensionless, any real; usually 0, 1, 2).
    K : array_like
        Mass-density prefactor, ``> 0`` (kg**alpha).  ``f(m) = K m**(-alpha)`` is mass per unit
        fragment mass.
    alpha : array_like
        Exponent of the mass density (dimensionless, any real).
    A : array_like
        Speed prefactor of ``v(m) = A m**(-gamma)``, ``> 0`` (m/s kg**gamma).
    gamma : array_like
        Speed exponent (dimensionless, any real; ``> 0``: small fragments are faster).
    m_min, m_max : array_like
        Smallest and largest fragment mass ``c < C`` (kg).

    Returns
    -------
    float or ndarray
        ``I_n`` in kg (m/s)**n: ``I_0`` is the fragment mass, ``I_1`` the fragment momentum
        scale, ``I_2 / 2`` the fragment kinetic energy.

    Examples
    --------
    >>> round(powerlaw_moment(1, 2.0, 0.5, 3.0, 0.5, 1.0, 10.0), 12)  # s = 0: K A ln(C/c)
    13.815510557964
    >>> round(powerlaw_moment(0, 1.0, 0.0, 1.0, 0.0, 1.0, 10.0), 12)  # integral of 1 dm
    9.0
    """
    n_arr = _as_float("n", n)
    K_arr = _as_float("K", K)
    A_arr = _as_float("A", A)
    a = _as_float("alpha", alpha)
    g = _as_float("gamma", gamma)
    _check("K", K_arr, K_arr > 0, "> 0")
    _check("A", A_arr, A_arr > 0, "> 0 (m/s kg**gamma)")
    c, C = _check_bounds(m_min, m_max)
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):
        s = 1.0 - a - n_arr * g
        out = K_arr * A_arr**n_arr * _kernel(s, c, C)
    return _out(_finite("powerlaw_moment I_n", out, _MOMENT_HINT))


def fragment_count(
    K: ArrayLike, alpha: ArrayLike, m_min: ArrayLike, m_max: ArrayLike
) -> float | np.ndarray:
    """Number of fragments ``N = integral_c^C f(m)/m dm = K (C**-alpha - c**-alpha)/(-alpha)``.

    The number density is ``f/m`` because ``f`` is the mass density (module docstring); this is
    the kernel with ``s = -alpha`` (``K ln(C/c)`` at ``alpha = 0``).

    Parameters
    ----------
    K : array_like
        Mass-density prefactor, ``> 0`` (kg**alpha).
    alpha : array_like
        Mass-density exponent (dimensionless).
    m_min, m_max : array_like
        Fragment mass bounds ``c < C`` (kg).

    Returns
    -------
    float or ndarray
        Number of fragments (dimensionless, real-valued).

    Examples
    --------
    >>> fragment_count(1.0, 2.0, 1.0, 2.0)  # (1 - 1/4) / 2
    0.375
    """
    K_arr = _as_float("K", K)
    _check("K", K_arr, K_arr > 0, "> 0")
    a = _as_float("alpha", alpha)
    c, C = _check_bounds(m_min, m_max)
    with np.errstate(over="ignore", invalid="ignore"):
        out = K_arr * _kernel(-a, c, C)
    return _out(_finite("fragment_count", out, "it grows like m_min**-alpha: reduce alpha, "
                        "K or the mass range"))


def mass_normalisation(
    fragment_mass: ArrayLike, alpha: ArrayLike, m_min: ArrayLike, m_max: ArrayLike
) -> float | np.ndarray:
    """Prefactor ``K`` such that ``I_0 = integral_c^C K m**(-alpha) dm`` equals ``M_f``.

    Parameters
    ----------
    fragment_mass : array_like
        Total fragment mass ``M_f > 0`` (kg).
    alpha : array_like
        Mass-density exponent (dimensionless).
    m_min, m_max : array_like
        Fragment mass bounds ``c < C`` (kg).

    Returns
    -------
    float or ndarray
        ``K = M_f / J(1 - alpha)`` (kg**alpha).

    Examples
    --------
    >>> K = mass_normalisation(1000.0, 1.0, 1.0, 1e6)
    >>> round(powerlaw_moment(0, K, 1.0, 1.0, 0.0, 1.0, 1e6), 9)
    1000.0
    """
    Mf = _as_float("fragment_mass", fragment_mass)
    _check("fragment_mass", Mf, Mf > 0, "> 0 (kg)")
    a = _as_float("alpha", alpha)
    c, C = _check_bounds(m_min, m_max)
    J = _finite("integral of m**-alpha over [m_min, m_max]", _kernel(1.0 - a, c, C),
                "reduce |1 - alpha| or the mass range")
    with np.errstate(over="ignore", divide="ignore"):
        out = Mf / J
    return _out(_finite("mass_normalisation K", out, "the population integral underflows: "
                        "reduce |1 - alpha| or the mass range"))


def speed_normalisation(
    kinetic_energy: ArrayLike,
    K: ArrayLike,
    alpha: ArrayLike,
    gamma: ArrayLike,
    m_min: ArrayLike,
    m_max: ArrayLike,
) -> float | np.ndarray:
    """Prefactor ``A`` of ``v = A m**(-gamma)`` such that ``I_2 / 2`` equals the energy budget.

    Parameters
    ----------
    kinetic_energy : array_like
        Kinetic energy given to the fragments, ``> 0`` (J).
    K : array_like
        Mass-density prefactor, ``> 0`` (kg**alpha).
    alpha, gamma : array_like
        Mass-density and speed exponents (dimensionless).
    m_min, m_max : array_like
        Fragment mass bounds ``c < C`` (kg).

    Returns
    -------
    float or ndarray
        ``A = sqrt(2 E / (K J(1 - alpha - 2 gamma)))`` (m/s kg**gamma).

    Examples
    --------
    >>> A = speed_normalisation(50.0, 1.0, 0.0, 0.0, 1.0, 2.0)  # 1 kg of fragments at one speed
    >>> round(A, 12)
    10.0
    """
    E = _as_float("kinetic_energy", kinetic_energy)
    _check("kinetic_energy", E, E > 0, "> 0 (J)")
    K_arr = _as_float("K", K)
    _check("K", K_arr, K_arr > 0, "> 0")
    a = _as_float("alpha", alpha)
    g = _as_float("gamma", gamma)
    c, C = _check_bounds(m_min, m_max)
    with np.errstate(over="ignore", divide="ignore", invalid="ignore", under="ignore"):
        I2 = K_arr * _kernel(1.0 - a - 2.0 * g, c, C)
        out = np.sqrt(2.0 * E / I2)
    _finite("second moment K J(1 - alpha - 2 gamma)", I2, _MOMENT_HINT)
    return _out(_finite("speed_normalisation A", out, "the second moment underflows: "
                        "reduce |1 - alpha - 2 gamma|, raise K or narrow the mass range"))


def population_boost_ratio(
    slope_deg: ArrayLike,
    horizontal_speed: ArrayLike,
    mass: ArrayLike,
    K: ArrayLike,
    alpha: ArrayLike,
    A: ArrayLike,
    gamma: ArrayLike,
    m_min: ArrayLike,
    m_max: ArrayLike,
    restitution: ArrayLike = 0.0,
) -> float | np.ndarray:
    """Boost ratio of a power-law population, ``F = (1+e) sin b (1 + sin b) I_1 / (2 pi M U_x)``.

    Each fragment class ``m`` is ejected isotropically at ``v(m)`` and treated with the sector
    rule of docs/model.md#sector-boost; summing over the population replaces ``M_f v`` by ``I_1``.

    Parameters
    ----------
    slope_deg : array_like
        Slope angle ``beta`` in [0, 90] (degrees).
    horizontal_speed : array_like
        Horizontal velocity of the mass at impact, ``U_x = U cos beta > 0`` (m/s).
    mass : array_like
        Total mass ``M > 0`` (kg).
    K, alpha, A, gamma, m_min, m_max : array_like
        Population parameters, as in :func:`powerlaw_moment`.
    restitution : array_like, optional
        Normal restitution ``e`` in [0, 1] of fragments that hit the slope (default 0, SI 6).

    Returns
    -------
    float or ndarray
        ``F = Delta P_x / P_x`` (dimensionless).

    Examples
    --------
    >>> # one speed class (gamma = 0): reduces to (M_f/M)(v/U_x)(1+e) sin b (1+sin b)/(2 pi)
    >>> K = mass_normalisation(1.0, 0.0, 1.0, 2.0)
    >>> round(population_boost_ratio(70.0, 20 * 0.3420201433256687, 1.0, K, 0.0, 10.0, 0.0,
    ...                              1.0, 2.0), 4)
    0.4241
    """
    b = _as_float("slope_deg", slope_deg)
    _check("slope_deg", b, (b >= 0) & (b <= 90), "in [0, 90] (degrees)")
    Ux = _as_float("horizontal_speed", horizontal_speed)
    _check("horizontal_speed", Ux, Ux > 0, "> 0 (m/s); F is undefined at U_x = 0")
    M = _as_float("mass", mass)
    _check("mass", M, M > 0, "> 0 (kg)")
    e = _as_float("restitution", restitution)
    _check("restitution", e, (e >= 0) & (e <= 1), "in [0, 1]")
    I1 = np.asarray(powerlaw_moment(1.0, K, alpha, A, gamma, m_min, m_max))
    sb = np.sin(np.deg2rad(b))
    with np.errstate(over="ignore", under="ignore", divide="ignore", invalid="ignore"):
        F = (1.0 + e) * sb * (1.0 + sb) * I1 / (2.0 * np.pi) / M / Ux
    return _out(_finite("population_boost_ratio F", F,
                        "the first moment I_1 / (mass horizontal_speed) is too large"))


def _exponent(alpha: np.ndarray, weight: str) -> np.ndarray:
    """Sampled density is m**(p - 1): p = -alpha (number weighting) or 1 - alpha (mass)."""
    if weight == "number":
        return -alpha
    if weight == "mass":
        return 1.0 - alpha
    raise ValueError(f"weight must be 'number' or 'mass'; got {weight!r}")


def fragment_mass_cdf(
    m: ArrayLike,
    alpha: ArrayLike,
    m_min: ArrayLike,
    m_max: ArrayLike,
    weight: Weight = "number",
) -> float | np.ndarray:
    """Cumulative distribution of fragment mass for the population ``f(m) = K m**(-alpha)``.

    Parameters
    ----------
    m : array_like
        Fragment mass (kg); values outside ``[m_min, m_max]`` are clipped (CDF 0 or 1).
    alpha : array_like
        Mass-density exponent (dimensionless).
    m_min, m_max : array_like
        Fragment mass bounds ``c < C`` (kg).
    weight : {"number", "mass"}
        ``"number"``: fraction of fragments lighter than ``m`` (density ``f/m ~ m**(-alpha-1)``);
        ``"mass"``: fraction of the fragment *mass* in fragments lighter than ``m``
        (density ``f ~ m**(-alpha)``).

    Returns
    -------
    float or ndarray
        CDF in [0, 1] (dimensionless).

    Examples
    --------
    >>> round(fragment_mass_cdf(10.0, 1.0, 1.0, 100.0, weight="mass"), 12)  # log-uniform
    0.5
    """
    a = _as_float("alpha", alpha)
    c, C = _check_bounds(m_min, m_max)
    p = _exponent(a, weight)
    mm = np.clip(_as_float("m", m), c, C)
    return _out(_cdf(p, c, mm, C))


def _cdf(p: np.ndarray, c: np.ndarray, m: np.ndarray, C: np.ndarray) -> np.ndarray:
    """CDF of the density ~ m**(p-1) on [c, C] at c <= m <= C, as one ratio (module docstring).

    ``t = ln(m/c)``, ``u = ln(C/m)`` and ``L = ln(C/c)`` via ``log1p`` (full relative accuracy
    also for ``m`` next to ``c`` or ``C``); ``F = expm1(p t)/expm1(p L)`` for ``p < 0`` and
    ``exp(-p u) expm1(-p t)/expm1(-p L)`` for ``p > 0``: every ``exp`` argument is ``<= 0``.
    Below ``|p| = 1e-200`` the relative change from ``t/L`` (``p = 0``) is under ``1e-196``, so
    ``t/L`` is used there (it avoids ``p t`` losing digits as a subnormal).
    """
    p, c, m, C = np.broadcast_arrays(p, c, m, C)
    t = np.log1p((m - c) / c)
    u = np.log1p((C - m) / m)
    L = np.log1p((C - c) / c)
    small = np.abs(p) < 1e-200
    q = np.where(small, -1.0, -np.abs(p))          # q < 0 everywhere
    lo = p <= 0.0
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        num = np.expm1(q * t)                       # expm1(-|p| t), in [-1, 0]
        den = np.expm1(q * L)                       # in [-1, 0)
        upper = np.exp(q * u)                       # exp(-p u) for p > 0, in (0, 1]
        ratio = num / den
        out = np.where(lo, ratio, upper * ratio)
    return np.clip(np.where(small, t / L, out), 0.0, 1.0)


def _log1p_over(v: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``log1p(v expm1(y)) / y`` for y <= 0, v in [0, 1); its limit v at y = 0."""
    with np.errstate(divide="ignore"):  # v = 1 with expm1(y) = -1: -inf, i.e. m = c exactly
        num = np.log1p(v * np.expm1(y))
    return np.divide(num, y, out=np.array(v, dtype=float, copy=True), where=y != 0)


def sample_fragment_masses(
    n: int,
    alpha: float,
    m_min: float,
    m_max: float,
    rng: np.random.Generator | int | None = None,
    weight: Weight = "number",
) -> np.ndarray:
    """Draw fragment masses from the truncated power law on ``[m_min, m_max]`` by inverse CDF.

    ``alpha`` is the exponent of the **mass** density ``f(m) = K m**(-alpha)``
    (docs/model.md#power-law-populations).
    With ``weight="number"`` (default) the draws are *fragments*: their density is the number
    density ``f/m ~ m**(-alpha-1)``, so a histogram of ``sum(m_i)`` per mass bin follows ``f``.
    With ``weight="mass"`` the draws follow ``f`` itself (``~ m**(-alpha)``): the mass of the
    fragment that a randomly chosen unit of mass belongs to.

    The sampled density is ``~ m**(p - 1)`` (``p = -alpha`` or ``1 - alpha``).  With
    ``t = ln(m/c)``, ``L = ln(C/c)`` and a uniform variate ``u``, the exact inverse is
    ``t = L log1p(u expm1(pL)) / (pL)``, evaluated from the lower end for ``p <= 0`` and, for
    ``p > 0``, from the upper end as ``ln(C/m) = L log1p((1-u) expm1(-pL)) / (-pL)`` (the same
    function), so the argument of ``expm1`` is never positive.  Both forms equal ``t = u L`` at
    ``p = 0``: the map ``u -> m`` is the exact, monotone quantile function and is continuous in
    ``alpha`` -- the log-uniform case (``alpha = 1`` for mass weighting, ``alpha = 0`` for number
    weighting) and its neighbourhood need no special treatment.

    Parameters
    ----------
    n : int
        Number of draws, ``>= 0``.
    alpha : float
        Mass-density exponent (dimensionless, any finite real).
    m_min, m_max : float
        Bounds ``0 < c < C`` (kg).
    rng : numpy.random.Generator or int or None, optional
        Random generator or seed.
    weight : {"number", "mass"}
        Which density to sample (see above).

    Returns
    -------
    ndarray
        ``n`` masses in ``[m_min, m_max]`` (kg).

    Examples
    --------
    >>> m = sample_fragment_masses(5, 1.0, 1.0, 1e6, rng=0)
    >>> m.shape, bool(((m >= 1.0) & (m <= 1e6)).all())
    ((5,), True)
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
        raise ValueError(f"n must be an integer >= 0; got {n!r}")
    a = _as_float("alpha", alpha)
    c, C = _check_bounds(m_min, m_max)
    if a.ndim or c.ndim or C.ndim:
        raise ValueError("alpha, m_min and m_max must be scalars")
    p = float(_exponent(a, weight))
    u = np.random.default_rng(rng).random(int(n))  # multiples of 2**-53: 1 - u is exact
    return _quantile(u, p, float(c), float(C))


def _quantile(u: np.ndarray, p: float, c: float, C: float) -> np.ndarray:
    """Exact inverse CDF of the density ~ m**(p-1) on [c, C] (see sample_fragment_masses)."""
    L = float(np.log1p((C - c) / c))
    y = np.full_like(u, -abs(p) * L)
    if p <= 0:
        m = c * np.exp(L * _log1p_over(u, y))
    else:
        m = C * np.exp(-L * _log1p_over(1.0 - u, y))
    return np.clip(m, c, C)
