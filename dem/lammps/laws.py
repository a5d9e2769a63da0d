"""Contact-law conversions between rockboost and LAMMPS granular styles.

rockboost (docs/model.md#damping-from-restitution) sets a linear normal spring ``k_n`` and a normal
dashpot ``c_n = 2 ζ sqrt(m* k_n)`` from a restitution ``e`` through
``ζ = −ln e / sqrt(π² + ln² e)``, and **clamps** the normal force at ``F_n ≥ 0``.
LAMMPS writes the same linear law with its own parameters and conventions:

``pair_style gran/hooke`` and ``gran/hooke/history`` (``Kn Kt gamma_n gamma_t xmu dampflag [limit_damping]``)
    ``F_n = k_n δ − m_eff γ_n v_n`` (source: ``damp = meff*gamman*vnnr*rsqinv;
    ccel = kn*(radsum-r)*rinv - damp``), so ``k_n`` is force/distance and ``γ_n`` is
    1/time: ``γ_n = c_n / m_eff = 2 ζ sqrt(k_n / m_eff)``.  ``m_eff = m_i m_j / (m_i + m_j)``
    for a particle pair (rigid-body masses replace particle masses; a frozen partner gives
    the other mass).  ``Kt = NULL`` means ``k_t = 2/7 k_n``; ``gamma_t = NULL`` means
    ``γ_t = γ_n / 2``; ``dampflag = 0`` sets ``γ_t = 0``.  The tangential force of
    ``gran/hooke`` is ``−min(μ|F_n|, m_eff γ_t |v_t|) t̂`` (viscous, no spring, ``k_t``
    unused); ``gran/hooke/history`` adds the spring ``−k_t ξ`` on the accumulated
    tangential displacement ξ and truncates ξ on the Coulomb limit.  The Coulomb limit
    uses ``μ |F_n|`` *including the damping term* (``fn = xmu*fabs(ccel*r)``).
    **By default the normal force is not clamped**: at the end of a collision the dashpot
    makes it attractive.  The ``limit_damping`` keyword (accepted by LAMMPS 29 Sep 2021,
    the Debian build) zeroes an attractive total normal force, as rockboost does.
``fix wall/gran hooke[/history]`` and ``fix wall/gran/region``
    Same law and arguments (``limit_damping`` goes right after ``dampflag``, before the
    wall style); the wall has infinite mass, so ``m_eff = m_i`` (the particle's mass).
    With one ``γ_n`` for pairs and walls, the wall restitution is therefore *lower* than
    the pair restitution (for equal masses the wall sees twice the effective mass).
``pair_style granular`` with ``pair_coeff * * hooke k_n η_n0 ... damping MODEL``
    ``F_n = k_n δ − η_n v_n`` with ``η_n = η_n0`` (``velocity``, mass/time: ``η_n0 = c_n``),
    ``η_n = η_n0 m_eff`` (``mass_velocity``, 1/time: ``η_n0 = γ_n``; reproduces
    ``gran/hooke`` exactly), ``η_n = η_n0 a m_eff`` (``viscoelastic``, the default, with
    the contact radius ``a`` -- *not* a linear dashpot), ``tsuji`` (takes a restitution,
    but its polynomial is fitted for Hertz; with ``hooke`` it gives e.g. 0.58 for e = 0.5)
    and, in LAMMPS releases newer than 29 Sep 2021, ``coeff_restitution`` which takes
    ``e`` itself and, for ``hooke``, sets ``η_n = 2 ζ(e) sqrt(m_eff k_n)`` per contact:
    exactly rockboost's law, polydisperse included.  Tangential damping is
    ``η_t = x_γ,t η_n`` (``x_γ,t = γ_t / γ_n`` reproduces ``gran/hooke``).

The restitution of a clamped contact differs from the textbook value
``exp(−ζπ/sqrt(1−ζ²))`` (which holds for the unclamped force).  With ``F_n ≥ 0`` the
contact ends when the force, not the overlap, returns to zero; solving the damped
oscillator gives ``e = exp(−2ζ arccos(ζ) / sqrt(1−ζ²))`` (``arccosh`` for ζ > 1; Thornton
et al. 2013), computed here both in closed form and by integrating the ODE
(:func:`restitution_with_clamp`).  For e = 0.5 set with the textbook ζ
(docs/model.md#damping-from-restitution), a clamped contact
rebounds with 0.550, 10 % above e; :func:`damping_ratio_for_clamped_restitution` gives the
ζ that a clamped law needs to reproduce e.

Examples
--------
>>> from dem.lammps import laws
>>> round(float(laws.gamma_n_from_restitution(0.5, 1.0e5, 0.5)), 3)  # pair of unit masses
192.708
>>> round(float(laws.restitution_from_gamma_n(200.0, 1.0e5, 1.0)), 4)  # in.kink2d, wall
0.3509
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from dem import laws as _dem_laws

__all__ = [
    "damping_ratio_from_restitution",
    "restitution_from_damping_ratio",
    "restitution_with_clamp",
    "damping_ratio_for_clamped_restitution",
    "clamped_contact_duration",
    "effective_mass",
    "damping_coefficient_from_restitution",
    "gamma_n_from_restitution",
    "restitution_from_gamma_n",
    "contact_time",
    "hooke_tangential_defaults",
    "gran_hooke_args",
    "granular_damping_coefficient",
    "granular_hooke_pair_coeff",
]


# ----------------------------------------------------------------------------- helpers


def _as_array(name: str, value: ArrayLike) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real number or array of numbers, got {value!r}") from exc
    if np.isnan(arr).any():
        raise ValueError(f"{name} must not be NaN, got {value!r}")
    return arr


def _check(name: str, arr: np.ndarray, ok: np.ndarray, valid: str) -> None:
    if not np.all(ok):
        bad = arr[~ok] if arr.ndim else arr
        shown = np.atleast_1d(bad)[:5].tolist()
        raise ValueError(f"{name} must be {valid}; got {shown[0] if arr.ndim == 0 else shown}")


def _positive(name: str, value: ArrayLike, *, finite: bool = True) -> np.ndarray:
    arr = _as_array(name, value)
    ok = arr > 0
    if finite:
        ok &= np.isfinite(arr)
    _check(name, arr, ok, "> 0 and finite" if finite else "> 0")
    return arr


def _nonnegative(name: str, value: ArrayLike) -> np.ndarray:
    arr = _as_array(name, value)
    _check(name, arr, (arr >= 0) & np.isfinite(arr), ">= 0 and finite")
    return arr


def _restitution(value: ArrayLike, name: str = "restitution") -> np.ndarray:
    arr = _as_array(name, value)
    _check(name, arr, (arr > 0) & (arr <= 1), "in (0, 1]")
    return arr


def _out(arr: np.ndarray) -> float | np.ndarray:
    return float(arr) if np.ndim(arr) == 0 else arr


# ------------------------------------------------------------------ damping ratio <-> e


def damping_ratio_from_restitution(restitution: ArrayLike) -> float | np.ndarray:
    """Damping ratio ζ of a linear spring-dashpot from its (unclamped) restitution.

    ``ζ = −ln e / sqrt(π² + ln² e)``, the inverse of ``e = exp(−ζπ/sqrt(1−ζ²))``
    (docs/model.md#damping-from-restitution).  Valid for the *unclamped* force; see
    :func:`damping_ratio_for_clamped_restitution` for a force clamped at ``F_n ≥ 0``.

    Parameters
    ----------
    restitution : array_like
        Coefficient of restitution e, in (0, 1].

    Returns
    -------
    float or ndarray
        ζ in [0, 1).

    Raises
    ------
    ValueError
        If ``restitution`` is outside (0, 1] or NaN.

    Examples
    --------
    >>> round(damping_ratio_from_restitution(0.5), 6)
    0.215454
    >>> damping_ratio_from_restitution([1.0, 0.5]).round(4).tolist()
    [0.0, 0.2155]
    """
    e = _restitution(restitution)
    ln_e = np.log(e)
    return _out(np.abs(ln_e) / np.sqrt(np.pi**2 + ln_e**2))


def restitution_from_damping_ratio(
    zeta: ArrayLike, *, clamp: bool = False
) -> float | np.ndarray:
    """Restitution of a linear spring-dashpot collision with damping ratio ζ.

    Parameters
    ----------
    zeta : array_like
        Damping ratio ζ = c / (2 sqrt(m* k)), >= 0.
    clamp : bool, optional
        False (default): the total normal force may become attractive at the end of the
        contact (LAMMPS ``gran/hooke`` without ``limit_damping``); ``e = exp(−ζπ/sqrt(1−ζ²))``
        for ζ < 1 and 0 for ζ >= 1 (the overlap never returns to zero).  True: the force
        is clamped at >= 0 (rockboost, LAMMPS ``limit_damping``); see
        :func:`restitution_with_clamp`.

    Returns
    -------
    float or ndarray
        Restitution e in [0, 1].

    Raises
    ------
    ValueError
        If ``zeta`` is negative, infinite or NaN.

    Examples
    --------
    >>> round(restitution_from_damping_ratio(0.2154537), 6)
    0.5
    >>> round(restitution_from_damping_ratio(0.2154537, clamp=True), 4)
    0.5503
    """
    if clamp:
        return restitution_with_clamp(zeta)
    z = _nonnegative("zeta", zeta)
    under = z < 1.0
    zs = np.where(under, z, 0.0)
    e = np.where(under, np.exp(-zs * np.pi / np.sqrt(1.0 - zs**2)), 0.0)
    return _out(e)


def _clamped_exponent(z: np.ndarray) -> np.ndarray:
    """g(ζ) = 2ζ·arccos(ζ)/sqrt(1−ζ²) (arccosh/sqrt(ζ²−1) for ζ > 1), so that e = exp(−g)."""
    g = np.empty_like(z)
    under = z < 1.0
    phi = np.arccos(np.clip(z[under], -1.0, 1.0))  # in (0, π/2]
    # phi / sin(phi) written through sinc so that phi -> 0 (ζ -> 1) is exact
    g[under] = 2.0 * z[under] / np.sinc(phi / np.pi)
    over = ~under
    psi = np.arccosh(z[over])
    # psi / sinh(psi), overflow-free for large psi and exact (1) at psi -> 0
    safe = np.where(psi > 1e-8, psi, 1.0)
    ratio = np.where(psi > 1e-8, 2.0 * safe * np.exp(-safe) / -np.expm1(-2.0 * safe), 1.0)
    g[over] = 2.0 * z[over] * ratio
    return g


def _clamped_ode(zeta: float, rtol: float) -> tuple[float, float]:
    """Integrate x'' + 2ζx' + x = 0, x(0)=0, x'(0)=1 until x + 2ζx' = 0 (force zero)."""

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        return [y[1], -y[0] - 2.0 * zeta * y[1]]

    def force_zero(_t: float, y: np.ndarray) -> float:
        return y[0] + 2.0 * zeta * y[1]

    force_zero.terminal = True  # type: ignore[attr-defined]
    force_zero.direction = -1  # type: ignore[attr-defined]
    # the force starts at 2ζ > 0; for ζ = 0 it is the overlap, which starts at 0
    if zeta == 0.0:
        return 1.0, math.pi
    t_end = 2.0 * math.pi  # t* <= π for every ζ >= 0
    from scipy.integrate import solve_ivp  # ~0.5 s to import: only when the ODE is solved

    sol = solve_ivp(
        rhs, (0.0, t_end), [0.0, 1.0], method="DOP853", rtol=rtol, atol=rtol * 1e-3,
        events=force_zero, dense_output=False,
    )
    if sol.status != 1 or not sol.t_events[0].size:  # pragma: no cover - defensive
        raise RuntimeError(f"clamped-contact ODE did not reach F_n = 0 for zeta={zeta}")
    return float(-sol.y_events[0][0][1]), float(sol.t_events[0][0])


def restitution_with_clamp(
    zeta: ArrayLike, *, method: Literal["analytic", "ode"] = "analytic", rtol: float = 1e-12
) -> float | np.ndarray:
    """Restitution of a linear spring-dashpot whose normal force is clamped at ``F_n >= 0``.

    With ``F = k δ + c δ'`` clamped at zero, the contact ends when the force (not the
    overlap) first returns to zero, with the overlap still positive; after that the
    bodies separate freely.  In units ``ω0 = sqrt(k/m*) = 1`` and unit approach speed the
    overlap obeys ``x'' + 2ζx' + x = 0``, ``x(0) = 0``, ``x'(0) = 1``, and the force
    ``x + 2ζx'`` vanishes at ``t* = 2 arccos(ζ)/sqrt(1−ζ²)``, where ``x' = −exp(−ζ t*)``:

    ``e = exp(−2ζ arccos(ζ) / sqrt(1−ζ²))`` (ζ < 1), ``exp(−2)`` (ζ = 1),
    ``exp(−2ζ arccosh(ζ) / sqrt(ζ²−1))`` (ζ > 1).

    Compared with the unclamped ``exp(−ζπ/sqrt(1−ζ²))``, π becomes ``2 arccos ζ < π``: the
    clamped contact loses less energy, and it still rebounds when overdamped.

    Parameters
    ----------
    zeta : array_like
        Damping ratio ζ >= 0.
    method : {"analytic", "ode"}, optional
        "analytic" (default) evaluates the closed form above; "ode" integrates the
        collision ODE with :func:`scipy.integrate.solve_ivp` (DOP853, terminal event at
        F = 0) -- an independent check; the two agree to ~1e-10.
    rtol : float, optional
        Relative tolerance of the ODE integration (``method="ode"`` only).

    Returns
    -------
    float or ndarray
        Restitution e in (0, 1].

    Raises
    ------
    ValueError
        If ``zeta`` is negative, infinite or NaN, or ``method`` is unknown.

    Examples
    --------
    >>> round(restitution_with_clamp(0.2), 6)
    0.57174
    >>> round(restitution_with_clamp(0.2, method="ode"), 6)
    0.57174
    >>> round(restitution_with_clamp(1.0), 6) == round(float(__import__("math").exp(-2)), 6)
    True
    """
    z = _nonnegative("zeta", zeta)
    if method == "analytic":
        return _out(np.exp(-_clamped_exponent(np.atleast_1d(z)).reshape(z.shape)))
    if method == "ode":
        flat = np.atleast_1d(z).ravel()
        out = np.array([_clamped_ode(float(zi), rtol)[0] for zi in flat]).reshape(z.shape)
        return _out(out)
    raise ValueError(f"method must be 'analytic' or 'ode', got {method!r}")


def clamped_contact_duration(zeta: ArrayLike) -> float | np.ndarray:
    """Duration of a clamped contact in units of ``1/ω0 = sqrt(m*/k)``.

    ``t* ω0 = 2 arccos(ζ)/sqrt(1−ζ²)`` (ζ < 1; ``2`` at ζ = 1; ``2 arccosh(ζ)/sqrt(ζ²−1)``
    for ζ > 1), shorter than the unclamped ``π/sqrt(1−ζ²)``.

    Parameters
    ----------
    zeta : array_like
        Damping ratio ζ >= 0.

    Returns
    -------
    float or ndarray
        Dimensionless contact duration.

    Raises
    ------
    ValueError
        If ``zeta`` is negative, infinite or NaN.

    Examples
    --------
    >>> round(clamped_contact_duration(0.0), 12) == round(__import__("math").pi, 12)
    True
    >>> clamped_contact_duration(1.0)
    2.0
    """
    z = _nonnegative("zeta", zeta)
    zz = np.atleast_1d(z)
    g = _clamped_exponent(zz)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(zz > 0, g / np.where(zz > 0, zz, 1.0), np.pi)
    return _out(t.reshape(z.shape))


def damping_ratio_for_clamped_restitution(restitution: ArrayLike) -> float | np.ndarray:
    """Damping ratio a *clamped* linear contact needs to rebound with restitution e.

    Inverts :func:`restitution_with_clamp` (root of ``2ζ arccos(ζ)/sqrt(1−ζ²) = −ln e``,
    monotone in ζ).  Unlike the unclamped law, any e in (0, 1] is reachable, with ζ > 1
    for e < exp(−2) ≈ 0.135.

    Parameters
    ----------
    restitution : array_like
        Target restitution e in (0, 1].

    Returns
    -------
    float or ndarray
        ζ >= 0.

    Raises
    ------
    ValueError
        If ``restitution`` is outside (0, 1] or NaN.

    Examples
    --------
    >>> z = damping_ratio_for_clamped_restitution(0.5)
    >>> round(z, 6), round(restitution_with_clamp(z), 12)
    (0.255276, 0.5)
    """
    e = _restitution(restitution)
    # one implementation of the clamped law: rockboost's own (dem.laws)
    out = np.array([_dem_laws.damping_ratio(float(v)) for v in np.atleast_1d(e).ravel()])
    return _out(out.reshape(e.shape))


# --------------------------------------------------------------- masses and parameters


def effective_mass(mass_i: ArrayLike, mass_j: ArrayLike | None = None) -> float | np.ndarray:
    """Effective mass as LAMMPS uses it for granular damping.

    ``m_eff = m_i m_j / (m_i + m_j)`` for a pair; for a wall (``fix wall/gran``,
    ``fix wall/gran/region``), pass ``mass_j=None`` or ``inf``: ``m_eff = m_i``.

    Parameters
    ----------
    mass_i : array_like
        Mass of the particle, > 0.
    mass_j : array_like or None, optional
        Mass of the partner, > 0 (``inf`` or None for a wall).

    Returns
    -------
    float or ndarray
        The effective mass.

    Raises
    ------
    ValueError
        If a mass is not positive or is NaN.

    Examples
    --------
    >>> effective_mass(1.0, 1.0), effective_mass(1.0)
    (0.5, 1.0)
    """
    mi = _positive("mass_i", mass_i)
    if mass_j is None:
        return _out(mi)
    mj = _positive("mass_j", mass_j, finite=False)
    with np.errstate(invalid="ignore"):
        m = np.where(np.isinf(mj), mi, mi * mj / (mi + np.where(np.isinf(mj), 0.0, mj)))
    return _out(m)


def _zeta_of(restitution: ArrayLike, clamp: bool) -> np.ndarray:
    if clamp:
        return np.asarray(damping_ratio_for_clamped_restitution(restitution))
    return np.asarray(damping_ratio_from_restitution(restitution))


def damping_coefficient_from_restitution(
    restitution: ArrayLike, stiffness: ArrayLike, effective_mass: ArrayLike, *,
    clamp: bool = False,
) -> float | np.ndarray:
    """Normal dashpot ``c_n = 2 ζ sqrt(m* k_n)`` for a restitution e, mass/time.

    ``ζ = ζ(e) = −ln e / sqrt(π² + ln² e)`` (docs/model.md#damping-from-restitution, e is the
    unclamped law's) or, with ``clamp=True``, :func:`damping_ratio_for_clamped_restitution` (e is
    what the clamped contact rebounds with -- rockboost's ``dem.laws`` convention).  This is also
    LAMMPS ``pair granular ... damping velocity``'s ``η_n0``.

    Parameters
    ----------
    restitution : array_like
        Restitution e in (0, 1].
    stiffness : array_like
        Normal stiffness k_n, force/distance, > 0.
    effective_mass : array_like
        m* (see :func:`effective_mass`), > 0.
    clamp : bool, optional
        Whether e is the restitution of a contact clamped at F_n >= 0.

    Returns
    -------
    float or ndarray
        c_n.

    Raises
    ------
    ValueError
        On a parameter out of range (the message names it).

    Examples
    --------
    >>> round(damping_coefficient_from_restitution(0.5, 1.0e5, 0.5), 3)
    96.354
    >>> round(damping_coefficient_from_restitution(0.5, 1.0e5, 0.5, clamp=True), 3)
    114.163
    """
    zeta = _zeta_of(restitution, clamp)
    k = _positive("stiffness", stiffness)
    m = _positive("effective_mass", effective_mass)
    return _out(2.0 * zeta * np.sqrt(m * k))


def gamma_n_from_restitution(
    restitution: ArrayLike, stiffness: ArrayLike, effective_mass: ArrayLike, *,
    clamp: bool = False,
) -> float | np.ndarray:
    """LAMMPS ``gran/hooke[/history]`` / ``wall/gran hooke`` ``gamma_n`` for a restitution e.

    LAMMPS's damping force is ``m_eff γ_n v_n``, so ``γ_n = c_n / m_eff = 2 ζ(e)
    sqrt(k_n / m_eff)`` (1/time), with ``ζ(e) = −ln e / sqrt(π² + ln² e)``.  ``γ_n`` is one
    global number in ``gran/hooke``: it reproduces e only for the ``m_eff`` it was computed
    for (pairs of equal masses m: ``m_eff = m/2``; walls: ``m_eff = m``).  The restitution
    is reproduced by LAMMPS's default, unclamped force; with ``limit_damping`` the contact
    rebounds with :func:`restitution_with_clamp` of the same ζ.  ``clamp=True`` treats e as
    the clamped contact's restitution (rockboost's ``dem.laws``): ζ from
    :func:`damping_ratio_for_clamped_restitution`, to be run with ``limit_damping``.

    Parameters
    ----------
    restitution : array_like
        Restitution e in (0, 1].
    stiffness : array_like
        ``Kn``, force/distance, > 0.
    effective_mass : array_like
        ``m_eff``, > 0 (see :func:`effective_mass`).
    clamp : bool, optional
        Whether e is the restitution of a contact clamped at F_n >= 0.

    Returns
    -------
    float or ndarray
        ``gamma_n`` in 1/time.

    Raises
    ------
    ValueError
        On a parameter out of range (the message names it).

    Examples
    --------
    >>> round(gamma_n_from_restitution(0.5, 1.0e5, 0.5), 4)
    192.7077
    >>> gamma_n_from_restitution([0.5, 0.9], 1.0e5, 1.0).round(3).tolist()
    [136.265, 21.199]
    >>> round(gamma_n_from_restitution(0.5, 1.0e5, 0.5, clamp=True), 4)  # with limit_damping
    228.3255
    """
    zeta = _zeta_of(restitution, clamp)
    k = _positive("stiffness", stiffness)
    m = _positive("effective_mass", effective_mass)
    return _out(2.0 * zeta * np.sqrt(k / m))


def restitution_from_gamma_n(
    gamma_n: ArrayLike, stiffness: ArrayLike, effective_mass: ArrayLike, *, clamp: bool = False
) -> float | np.ndarray:
    """Restitution that a LAMMPS ``gran/hooke`` contact with ``gamma_n`` produces.

    Inverse of :func:`gamma_n_from_restitution`: ``ζ = γ_n / (2 sqrt(k_n / m_eff))``, then
    ``e(ζ)`` -- unclamped (LAMMPS default) or clamped (``limit_damping``, rockboost).

    Parameters
    ----------
    gamma_n : array_like
        ``gamma_n`` in 1/time, >= 0.
    stiffness : array_like
        ``Kn``, force/distance, > 0.
    effective_mass : array_like
        ``m_eff``, > 0: ``m_i m_j/(m_i+m_j)`` for a pair, ``m_i`` for a wall.
    clamp : bool, optional
        Whether the normal force is clamped at >= 0 (``limit_damping``).

    Returns
    -------
    float or ndarray
        Restitution e.

    Raises
    ------
    ValueError
        On a parameter out of range (the message names it).

    Examples
    --------
    in.kink2d (k_n = 1e5, γ_n = 200, unit masses): pairs and walls differ.

    >>> round(restitution_from_gamma_n(200.0, 1.0e5, 0.5), 4)
    0.4864
    >>> round(restitution_from_gamma_n(200.0, 1.0e5, 1.0), 4)
    0.3509
    >>> round(restitution_from_gamma_n(200.0, 1.0e5, 0.5, clamp=True), 4)
    0.5394
    """
    g = _nonnegative("gamma_n", gamma_n)
    k = _positive("stiffness", stiffness)
    m = _positive("effective_mass", effective_mass)
    zeta = g / (2.0 * np.sqrt(k / m))
    return restitution_from_damping_ratio(zeta, clamp=clamp)


def contact_time(
    stiffness: ArrayLike,
    effective_mass: ArrayLike,
    restitution: ArrayLike,
    *,
    clamp: bool = False,
) -> float | np.ndarray:
    """Duration of a linear spring-dashpot contact, ``t_c = π / sqrt(k/m* − (c/2m*)²)``.

    ``c = 2 ζ(e) sqrt(m* k)`` as in docs/model.md#damping-from-restitution, so ``t_c = π / (ω0
    sqrt(1 − ζ²))`` with ``ω0 = sqrt(k/m*)``: the time for the overlap to return to zero (unclamped
    force, e the unclamped law's restitution).  With ``clamp=True``, e is the restitution of a contact
    clamped at F_n >= 0 (ζ from :func:`damping_ratio_for_clamped_restitution`, as
    ``dem.laws``) and the result is the time until the clamped force returns to zero,
    :func:`clamped_contact_duration` ``/ ω0``.  (``boost.materials.contact_time`` is the
    analytics package's unclamped version; ``dem`` does not import ``boost``.)

    Parameters
    ----------
    stiffness : array_like
        k_n, > 0.
    effective_mass : array_like
        m*, > 0.
    restitution : array_like
        e in (0, 1], through which the dashpot was set.
    clamp : bool, optional
        e is a clamped contact's restitution; the contact ends when the force vanishes.

    Returns
    -------
    float or ndarray
        Contact time.

    Raises
    ------
    ValueError
        On a parameter out of range (the message names it).

    Examples
    --------
    >>> round(contact_time(1.0e5, 0.5, 1.0), 8)  # undamped: π sqrt(m*/k)
    0.00702481
    >>> round(contact_time(1.0e5, 0.5, 0.5), 8)
    0.00719377
    >>> round(contact_time(1.0e5, 0.5, 0.5, clamp=True), 8)
    0.00607157
    """
    k = _positive("stiffness", stiffness)
    m = _positive("effective_mass", effective_mass)
    zeta = _zeta_of(restitution, clamp)
    omega0 = np.sqrt(k / m)
    if clamp:
        return _out(np.asarray(clamped_contact_duration(zeta)) / omega0)
    c = 2.0 * zeta * np.sqrt(m * k)
    return _out(np.pi / np.sqrt(k / m - (c / (2.0 * m)) ** 2))


# ------------------------------------------------------------------- LAMMPS arguments


def hooke_tangential_defaults(
    kn: float, gamma_n: float, *, dampflag: int = 1
) -> tuple[float, float]:
    """``(Kt, gamma_t)`` that LAMMPS substitutes for ``NULL`` in ``gran/hooke*``.

    ``Kt = 2/7 Kn``, ``gamma_t = gamma_n / 2``; ``dampflag = 0`` forces ``gamma_t = 0``
    (``settings()`` of ``pair_gran_hooke_history.cpp``; same in ``fix wall/gran``).

    Parameters
    ----------
    kn : float
        Normal stiffness, > 0.
    gamma_n : float
        Normal damping, 1/time, >= 0.
    dampflag : int, optional
        0 or 1 (tangential damping excluded/included).

    Returns
    -------
    tuple of float
        ``(Kt, gamma_t)``.

    Raises
    ------
    ValueError
        On a parameter out of range (the message names it).

    Examples
    --------
    >>> hooke_tangential_defaults(1.0e5, 200.0)
    (28571.428571428572, 100.0)
    >>> hooke_tangential_defaults(1.0e5, 200.0, dampflag=0)
    (28571.428571428572, 0.0)
    """
    k = float(_positive("kn", kn))
    g = float(_nonnegative("gamma_n", gamma_n))
    if dampflag not in (0, 1):
        raise ValueError(f"dampflag must be 0 or 1, got {dampflag!r}")
    return k * 2.0 / 7.0, (0.5 * g if dampflag else 0.0)


def _fmt(x: float) -> str:
    return repr(float(x))


def gran_hooke_args(
    kn: float,
    gamma_n: float,
    xmu: float,
    *,
    kt: float | None = None,
    gamma_t: float | None = None,
    dampflag: int = 1,
    limit_damping: bool = False,
) -> str:
    """Argument string ``Kn Kt gamma_n gamma_t xmu dampflag [limit_damping]``.

    The same string follows ``pair_style gran/hooke``, ``pair_style gran/hooke/history``,
    ``fix ID group wall/gran hooke[/history]`` and ``fix ... wall/gran/region
    hooke[/history]`` (for the fixes the wall style and its arguments come after it).
    ``None`` for ``kt``/``gamma_t`` writes ``NULL`` (LAMMPS defaults: see
    :func:`hooke_tangential_defaults`).

    Parameters
    ----------
    kn, gamma_n, xmu : float
        Normal stiffness (> 0), normal damping in 1/time (>= 0, see
        :func:`gamma_n_from_restitution`), Coulomb coefficient (0 <= xmu <= 1e4).
    kt, gamma_t : float or None, optional
        Tangential stiffness and damping, or None for NULL.
    dampflag : int, optional
        0 or 1.
    limit_damping : bool, optional
        Append ``limit_damping`` (clamp F_n >= 0 as rockboost does).

    Returns
    -------
    str
        The arguments, numbers written with ``repr`` (round-trip precision).

    Raises
    ------
    ValueError
        On a parameter out of range (the message names it).

    Examples
    --------
    >>> gran_hooke_args(1.0e5, 200.0, 0.5)
    '100000.0 NULL 200.0 NULL 0.5 1'
    >>> gran_hooke_args(1.0e5, 200.0, 0.5, kt=2.0e4, limit_damping=True)
    '100000.0 20000.0 200.0 NULL 0.5 1 limit_damping'
    """
    _positive("kn", kn)
    _nonnegative("gamma_n", gamma_n)
    mu = _nonnegative("xmu", xmu)
    _check("xmu", mu, mu <= 1.0e4, "in [0, 1e4]")
    if kt is not None:
        _nonnegative("kt", kt)
    if gamma_t is not None:
        _nonnegative("gamma_t", gamma_t)
    if dampflag not in (0, 1):
        raise ValueError(f"dampflag must be 0 or 1, got {dampflag!r}")
    parts = [
        _fmt(kn),
        "NULL" if kt is None else _fmt(kt),
        _fmt(gamma_n),
        "NULL" if gamma_t is None else _fmt(gamma_t),
        _fmt(xmu),
        str(dampflag),
    ]
    if limit_damping:
        parts.append("limit_damping")
    return " ".join(parts)


GranularDamping = Literal["velocity", "mass_velocity", "coeff_restitution"]


def granular_damping_coefficient(
    damping: GranularDamping,
    restitution: ArrayLike,
    stiffness: ArrayLike,
    effective_mass: ArrayLike | None = None,
    *,
    clamp: bool = False,
) -> float | np.ndarray:
    """``η_n0`` for ``pair_coeff ... hooke k_n η_n0 ... damping MODEL`` (``pair_style granular``).

    ``velocity``: ``η_n0 = c_n = 2ζ sqrt(m* k)`` (mass/time, needs ``effective_mass``);
    ``mass_velocity``: ``η_n0 = γ_n = 2ζ sqrt(k/m*)`` (1/time, needs ``effective_mass``);
    ``coeff_restitution``: ``η_n0 = e`` (LAMMPS newer than 29 Sep 2021; ``m_eff`` is taken
    per contact, so ``effective_mass`` is not needed).  ``viscoelastic`` (LAMMPS's default)
    and ``tsuji`` are not linear dashpots and are refused.

    ``clamp=True``: e is the restitution of the clamped contact (run LAMMPS with
    ``limit_damping``).  For ``coeff_restitution`` LAMMPS converts e with the unclamped
    formula, so the value returned is the *unclamped-equivalent* restitution
    ``exp(−ζ_c π / sqrt(1 − ζ_c²))`` of the clamped law's ζ_c (refused when ζ_c >= 1,
    i.e. e < exp(−2), which LAMMPS's formula cannot express).

    Parameters
    ----------
    damping : {"velocity", "mass_velocity", "coeff_restitution"}
        LAMMPS damping model.
    restitution : array_like
        e in (0, 1] (unclamped convention, as LAMMPS's).
    stiffness : array_like
        k_n, > 0.
    effective_mass : array_like or None
        m*, > 0; required for ``velocity`` and ``mass_velocity``.
    clamp : bool, optional
        Whether e is the restitution of a contact clamped at F_n >= 0.

    Returns
    -------
    float or ndarray
        η_n0.

    Raises
    ------
    ValueError
        For an unknown or non-equivalent damping model, or a parameter out of range.

    Examples
    --------
    >>> round(granular_damping_coefficient("mass_velocity", 0.5, 1.0e5, 0.5), 4)
    192.7077
    >>> granular_damping_coefficient("coeff_restitution", 0.5, 1.0e5)
    0.5
    >>> round(granular_damping_coefficient("coeff_restitution", 0.5, 1.0e5, clamp=True), 6)
    0.436288
    """
    if damping == "coeff_restitution":
        e = _restitution(restitution)
        _positive("stiffness", stiffness)
        if not clamp:
            return _out(e)
        zc = np.asarray(damping_ratio_for_clamped_restitution(e))
        _check("restitution", e, zc < 1.0,
               "> exp(-2) for coeff_restitution with clamp=True (LAMMPS's formula has no "
               "rebound for an overdamped contact); use mass_velocity")
        return restitution_from_damping_ratio(zc)
    if damping in ("velocity", "mass_velocity"):
        if effective_mass is None:
            raise ValueError(f"effective_mass is required for damping {damping!r}")
        if damping == "velocity":
            return damping_coefficient_from_restitution(
                restitution, stiffness, effective_mass, clamp=clamp)
        return gamma_n_from_restitution(restitution, stiffness, effective_mass, clamp=clamp)
    if damping in ("viscoelastic", "tsuji"):
        raise ValueError(
            f"damping {damping!r} is not a linear dashpot (viscoelastic scales with the contact "
            "radius; tsuji's polynomial is fitted for Hertz) and cannot reproduce rockboost's "
            "law; use 'mass_velocity', 'velocity' or 'coeff_restitution'"
        )
    raise ValueError(
        f"damping must be 'velocity', 'mass_velocity' or 'coeff_restitution', got {damping!r}"
    )


def granular_hooke_pair_coeff(
    kn: float,
    restitution: float,
    xmu: float,
    *,
    effective_mass: float | None = None,
    kt: float | None = None,
    x_gamma_t: float = 0.5,
    history: bool = True,
    damping: GranularDamping = "mass_velocity",
    limit_damping: bool = True,
) -> str:
    """Model string for ``pair_coeff * * ...`` / ``fix wall/gran granular ...`` (hooke law).

    ``hooke k_n η_n0 tangential linear_history k_t x_γ,t μ damping MODEL [limit_damping]``
    (``linear_nohistory x_γ,t μ`` with ``history=False``).  ``kt=None`` uses ``2/7 k_n``
    (gran/hooke's default); ``x_γ,t = 0.5`` matches gran/hooke's ``gamma_t = NULL``.
    With ``limit_damping`` (the default) ``restitution`` is the clamped contact's, as in
    rockboost, and the damping is set so that LAMMPS's clamped contact rebounds with it.

    Parameters
    ----------
    kn : float
        Normal stiffness, > 0.
    restitution : float
        e in (0, 1].
    xmu : float
        Coulomb coefficient, >= 0.
    effective_mass : float or None, optional
        m* for ``velocity``/``mass_velocity`` damping.
    kt : float or None, optional
        Tangential stiffness (None: 2/7 kn).
    x_gamma_t : float, optional
        Tangential damping as a fraction of the normal damping, >= 0.
    history : bool, optional
        ``linear_history`` (spring + Coulomb) or ``linear_nohistory`` (viscous + Coulomb).
    damping : {"mass_velocity", "velocity", "coeff_restitution"}, optional
        Damping model (``coeff_restitution`` needs LAMMPS newer than 29 Sep 2021).
    limit_damping : bool, optional
        Append ``limit_damping`` (no attractive normal force), default True as in rockboost.

    Returns
    -------
    str
        The model string.

    Raises
    ------
    ValueError
        On a parameter out of range (the message names it).

    Examples
    --------
    >>> granular_hooke_pair_coeff(1.0e5, 0.5, 0.5, damping="coeff_restitution",
    ...                           limit_damping=False)
    'hooke 100000.0 0.5 tangential linear_history 28571.428571428572 0.5 0.5 damping coeff_restitution'
    """
    eta = granular_damping_coefficient(damping, restitution, kn, effective_mass,
                                       clamp=limit_damping)
    _nonnegative("xmu", xmu)
    _nonnegative("x_gamma_t", x_gamma_t)
    k_t = float(kn) * 2.0 / 7.0 if kt is None else float(_nonnegative("kt", kt))
    if history:
        tang = f"tangential linear_history {_fmt(k_t)} {_fmt(x_gamma_t)} {_fmt(xmu)}"
    else:
        tang = f"tangential linear_nohistory {_fmt(x_gamma_t)} {_fmt(xmu)}"
    s = f"hooke {_fmt(kn)} {_fmt(float(eta))} {tang} damping {damping}"
    return s + (" limit_damping" if limit_damping else "")
