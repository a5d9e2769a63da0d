"""Momentum boost from fragments ejected at the kink (De Blasio & Crosta 2015, SI Text S4).

Geometry (docs/model.md#geometry): the kink is at the origin, the slope rises to the upper left at angle
``beta`` (surface direction ``t = (-cos beta, sin beta)``, outward normal
``n = (sin beta, cos beta)``), the floor runs along ``+x``.  The mass arrives with speed ``U``
along the slope, i.e. horizontal velocity ``U_x = U cos beta``.

Two models live here:

* **Sector formula** (SI 4-7, :func:`boost_ratio`, :func:`momentum_gain`).  Fragments of mass
  ``M_f`` are ejected from the kink at speed ``v`` in directions ``gamma`` uniform on
  ``[0, 2 pi)``.  Those aimed into the slope, ``gamma in [pi - beta, 3 pi / 2)``, bounce with
  normal restitution ``eps``; the mean x-velocity is
  ``<v_x> = v (1 + eps) sin(beta) (1 + sin(beta)) / (2 pi)`` and the boost ratio
  ``F = (M_f / M) <v_x> / U_x``.
* **Lab-frame ejection model** ("ours", :func:`lab_frame_boost_ratio`).  Fragments are ejected
  isotropically in the frame of the unbroken mass, which moves at ``U_x``: lab velocity
  ``w = (U_x + v cos gamma, v sin gamma)``.  A fragment bounces off the slope iff ``w_x < 0``
  and ``w . n < 0`` (equivalent to "direction of ``w`` in ``[pi - beta, 3 pi / 2)`` and
  ``w . n < 0``": for ``beta <= 90 deg`` every direction strictly inside that sector already has
  ``w . n < 0``, so the second condition only removes the boundary ray).  The interacting
  ejection angles form one interval ``(gamma_B, gamma_C)`` with the closed forms
  (``r = U_x / v < 1``)::

      gamma_B = pi - beta + arcsin(r sin beta)      (w . n = 0, w along +t)
      gamma_C = pi + arccos(r)                      (w_x = 0, w pointing down)

  and for ``v <= U_x`` no fragment moves backwards: the boost is exactly zero.  For ``r -> 0``
  (``v >> U_x``, or ``beta -> 90 deg``) the model tends to the sector formula.

Conventions
-----------
* ``slope_deg`` in degrees, ``[0, 90]``; speeds in m/s, ``>= 0``; masses in kg, ``>= 0``;
  ``mass_fraction = M_f / M`` in ``[0, 1]``; ``restitution`` ``eps`` in ``[0, 1]``.  Bad input
  (including NaN) raises :class:`ValueError` naming the parameter, the value and the range.
* ``cos(beta)`` is computed as ``sin(90 deg - beta)`` (exact subtraction), so ``U_x`` keeps full
  relative accuracy as ``beta -> 90 deg``.
* Ratios with ``U_x = 0`` (``beta = 90 deg`` or ``U = 0``): ``inf`` where the momentum gain is
  positive, ``0`` where it is exactly zero (no fragments, ``v = 0``, or ``beta = 0``) -- the
  same rule in :func:`boost_ratio` and :func:`lab_frame_boost_ratio`; never NaN, no warnings.
* Inputs broadcast against each other (NumPy rules); a scalar result is a NumPy ``float64``.
* As the lab-frame sector closes (``r -> 1``) the integral ``I = cos(beta) (1 - r) + O((1 - r)**2)``
  is evaluated without cancellation (see :func:`_integral_exact`), but the *problem* becomes
  ill-conditioned in ``U_x``: a relative change ``d`` of ``U_x`` changes the result by
  ``kappa d`` with ``kappa = 1 + r (2 h sin(beta) + cos(beta)) / I ~ 1 / (1 - r)`` (from
  ``dI/dr = -(2 h sin(beta) + cos(beta))``, ``2 h`` the sector width).  The rounding of
  ``U_x = U cos(beta)`` alone is such a ``d`` (a few ulps); ``return_error=True`` reports it.

Finding (lab-frame model vs the sector formula)
-----------------------------------------------
The lab-frame boost is always below the sector formula (ratio ``-> 1`` as ``r -> 0``; at
``U = 20 m/s``, ``v = 2U``: 0.58, 0.66, 0.75, 0.87 of it at 50, 60, 70, 80 deg) and grows much
faster with ``beta`` because ``U_x = U cos(beta)`` both shrinks the denominator and opens the
interacting sector.  With ``v = U = 20 m/s``, ``M_f/M = 1``, ``eps = 0`` it gives 8.3 %, 19.0 %,
45.2 %, 133 % at 50-80 deg, shape 1 : 2.28 : 5.43 : 16.0 -- close to the "analytical" row of
Zhao et al. (2017, Table 2: 7.7, 17.9, 45.2, 129.6 %, shape 1 : 2.32 : 5.87 : 16.8) that the
sector formula (shape 1 : 1.54 : 2.53 : 5.35) cannot reproduce (docs/model.md#zhao2017-table2-question).
Nothing was fitted; this is an observation, not a calibration.
"""

from __future__ import annotations

import functools
import math
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from boost._validate import (
    check_choice,
    check_nonnegative,
    check_range,
    finite_result,
    scalar_or_array,
)

__all__ = [
    "boost_ratio",
    "momentum_gain",
    "lab_frame_boost_ratio",
    "lab_frame_sector_boundaries",
    "BoostEstimate",
    "LAB_FRAME_METHODS",
]

TWO_PI = 2.0 * math.pi
LAB_FRAME_METHODS = ("exact", "quad", "mc")

Float = np.float64 | NDArray[np.float64]


class BoostEstimate(NamedTuple):
    """Value of a lab-frame boost ratio and an estimate of its absolute error.

    ``error`` is a bound on ``|value - B|`` (``B`` the model's value at the given float inputs):
    the propagated rounding of the inputs, ``4 eps (kappa + 4) |B|`` (module docstring;
    ``kappa ~ 1/(1 - r)`` as the sector closes), plus the method's own error -- none for
    ``"exact"``; for ``"quad"`` quad's estimate plus the distance to the closed form; for
    ``"mc"`` the standard error (one sigma, so a statistical, not a strict, bound).  Both are
    dimensionless, with the shape of the broadcast inputs.
    """

    value: Float
    error: Float


# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------
def _slope_trig(slope: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(sin beta, cos beta)`` with ``cos beta = sin(90 deg - beta)`` (stable near 90 deg).

    Exact where the value is rational: by Niven's theorem the only angles in ``[0, 90]`` deg
    (every float is a rational number of degrees) with a rational sine or cosine are 0, 30, 60
    and 90 deg.  ``sin(deg2rad(30))`` rounds to ``0.49999999999999994``; it is set to ``0.5``
    here, so that e.g. ``v = U cos(60 deg)`` -- the only way ``v = U_x`` can hold exactly --
    gives a boost of exactly 0 instead of a rounding residue ``~1e-17``.
    """
    s = np.sin(np.deg2rad(slope))
    c = np.sin(np.deg2rad(90.0 - slope))
    s = np.where(slope == 30.0, 0.5, s)
    c = np.where(slope == 60.0, 0.5, c)
    return s, c


def _one_minus_sin(slope: NDArray[np.float64]) -> NDArray[np.float64]:
    """``1 - sin(beta) = 2 sin^2((90 deg - beta)/2)`` without cancellation; exact at 30 deg."""
    out = 2.0 * np.sin(np.deg2rad(0.5 * (90.0 - slope))) ** 2
    return np.where(slope == 30.0, 0.5, out)


def _ratio(gain: NDArray[np.float64], denom: NDArray[np.float64],
           what: str = "boost ratio") -> NDArray[np.float64]:
    """``gain / denom`` with the ``U_x = 0`` rule: inf where gain > 0, 0 where gain == 0.

    Where ``denom > 0`` the ratio must be finite: an overflow (e.g. ``v = 1e300`` m/s with
    ``U_x = 1e-10`` m/s) is refused with a ValueError rather than returned as ``inf``.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        out = np.divide(gain, denom)
    zero = gain == 0.0
    if zero.any():
        out = np.where(zero, 0.0, out)
    finite_result(what, np.where(denom > 0.0, out, 0.0),
                  "ejection_speed / (impact_speed cos(slope_deg))")
    return out


def _sin_minus_x(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """``sin(x) - x`` without cancellation for small ``x >= 0`` (Taylor series below 1)."""
    x2 = x * x
    series = 1.0 - x2 / 342.0
    for d in (272.0, 210.0, 156.0, 110.0, 72.0, 42.0, 20.0):
        series = 1.0 - x2 / d * series
    series = -x * x2 / 6.0 * series
    return np.where(x < 1.0, series, np.sin(x) - x)


def _validate_common(slope_deg: ArrayLike, ejection_speed: ArrayLike, impact_speed: ArrayLike,
                     restitution: ArrayLike, mass_fraction: ArrayLike):
    slope = check_range("slope_deg", slope_deg, 0.0, 90.0, units="deg")
    v = check_nonnegative("ejection_speed", ejection_speed, units="m/s")
    u = check_nonnegative("impact_speed", impact_speed, units="m/s")
    eps = check_range("restitution", restitution, 0.0, 1.0)
    mf = check_range("mass_fraction", mass_fraction, 0.0, 1.0)
    return slope, v, u, eps, mf


# --------------------------------------------------------------------------------------------
# sector formula
# --------------------------------------------------------------------------------------------
def boost_ratio(
    slope_deg: ArrayLike,
    ejection_speed: ArrayLike,
    impact_speed: ArrayLike,
    mass_fraction: ArrayLike = 1.0,
    restitution: ArrayLike = 0.0,
) -> Float:
    r"""Boost ratio ``F = dP_x / P_x`` of the sector formula (SI Eq. 7, docs/model.md#sector-boost).

    .. math::

        F = \frac{M_f}{M}\,\frac{v}{U\cos\beta}\,
            \frac{(1+\varepsilon)\sin\beta\,(1+\sin\beta)}{2\pi}

    Parameters
    ----------
    slope_deg : array_like
        Slope angle ``beta`` above the horizontal, degrees, in ``[0, 90]``.
    ejection_speed : array_like
        Fragment ejection speed ``v`` at the kink, m/s, ``>= 0``.
    impact_speed : array_like
        Speed ``U`` of the mass along the slope at impact, m/s, ``>= 0``; the horizontal
        velocity is ``U_x = U cos(beta)``.
    mass_fraction : array_like, optional
        Fragment mass fraction ``M_f / M`` in ``[0, 1]`` (default 1).
    restitution : array_like, optional
        Normal restitution ``eps`` of the fragment-slope bounce, ``[0, 1]`` (default 0).

    Returns
    -------
    numpy.float64 or numpy.ndarray
        ``F`` (dimensionless), broadcast shape of the inputs.  Where ``U_x = 0``
        (``beta = 90 deg`` or ``U = 0``) the result is ``inf`` if the momentum gain is
        positive and ``0`` if it is zero; no warning is emitted.  For ``beta`` just below
        90 deg the result is finite and accurate to rounding.

    Raises
    ------
    ValueError
        If an input is NaN or outside its range (the message names it).

    See Also
    --------
    momentum_gain : the numerator ``dP_x = M_f <v_x>``, finite at 90 deg.
    lab_frame_boost_ratio : lab-frame ejection model ("ours").

    Examples
    --------
    >>> import boost
    >>> round(float(boost.boost_ratio(70.0, 10.0, 20.0)), 4)
    0.4241
    >>> [round(float(f), 4) for f in boost.boost_ratio([50.0, 60.0, 70.0, 80.0], 20.0, 20.0)]
    [0.335, 0.5144, 0.8482, 1.7915]
    >>> float(boost.boost_ratio(90.0, 10.0, 20.0))
    inf
    """
    args = tuple(_as_float(n, x) for n, x in zip(
        ("slope_deg", "ejection_speed", "impact_speed", "mass_fraction", "restitution"),
        (slope_deg, ejection_speed, impact_speed, mass_fraction, restitution), strict=True))
    size = math.prod(np.broadcast_shapes(*(a.shape for a in args)))
    kernel = _boost_ratio_kernel() if size >= _KERNEL_MIN_SIZE else None
    if kernel is not None:
        # one fused pass; the kernel flags invalid input with NaN (F itself is never NaN)
        out = kernel(*args)
        if np.isnan(out).any():
            # invalid input or an overflowing ratio: the NumPy path raises the ValueError
            return scalar_or_array(_boost_ratio_numpy(*args))
        return out
    return scalar_or_array(_boost_ratio_numpy(*args))


def _as_float(name: str, x: ArrayLike) -> NDArray[np.float64]:
    try:
        return np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        return check_range(name, x, -math.inf, math.inf)   # raises with the parameter name


def _boost_ratio_numpy(slope_deg, ejection_speed, impact_speed, mass_fraction, restitution):
    """Reference NumPy implementation of :func:`boost_ratio` (validates its inputs)."""
    slope, v, u, eps, mf = _validate_common(slope_deg, ejection_speed, impact_speed,
                                            restitution, mass_fraction)
    s, c = _slope_trig(slope)
    # gain per unit total mass: (M_f/M) v (1+eps) s (1+s) / (2 pi); few temporaries
    k = (1.0 + eps) * mf * (1.0 / TWO_PI)
    with np.errstate(over="ignore", invalid="ignore"):
        num = (k * v) * (s * (s + 1.0))
    return _ratio(num, u * c, "boost_ratio F")


#: Inputs with at least this many (broadcast) elements go through the fused Numba kernel
#: (about 2x the NumPy path's throughput on 1e6 points); smaller ones use NumPy.
_KERNEL_MIN_SIZE = 4096


@functools.cache
def _boost_ratio_kernel():
    """Fused Numba ufunc for :func:`boost_ratio` (compiled on first use, cached on disk);
    ``None`` if Numba is unavailable (the NumPy path is then used for every size).

    Same formula and ``U_x = 0`` rule as :func:`_boost_ratio_numpy`; ``sin``/``cos`` of one
    reduced argument (``beta`` or ``90 deg - beta``, whichever is <= 45 deg) so that
    ``cos(beta)`` stays accurate near 90 deg, exact values at 30 and 60 deg as in
    :func:`_slope_trig`.  Invalid input (NaN, out of range) and an overflowing ratio give NaN.
    """
    try:
        import numba
    except ImportError:  # pragma: no cover - numba is a dependency
        return None

    deg = math.pi / 180.0
    inv2pi = 1.0 / TWO_PI
    inf = math.inf

    @numba.vectorize(["float64(float64, float64, float64, float64, float64)"],
                     nopython=True, cache=True)
    def kernel(slope, v, u, mf, eps):  # pragma: no cover - compiled
        if not (0.0 <= slope <= 90.0 and 0.0 <= v < inf and 0.0 <= u < inf
                and 0.0 <= mf <= 1.0 and 0.0 <= eps <= 1.0):
            return math.nan
        if slope <= 45.0:
            x = slope * deg
            s = 0.5 if slope == 30.0 else math.sin(x)     # exact at 30 deg (_slope_trig)
            c = math.cos(x)
        else:
            y = (90.0 - slope) * deg
            s = math.cos(y)
            c = 0.5 if slope == 60.0 else math.sin(y)     # exact at 60 deg
        gain = (1.0 + eps) * mf * inv2pi * v * s * (1.0 + s)
        if gain == 0.0:
            return 0.0
        den = u * c
        if den == 0.0:
            return inf
        res = gain / den
        return math.nan if res == inf else res   # overflow: the NumPy path raises

    return kernel


def momentum_gain(
    slope_deg: ArrayLike,
    ejection_speed: ArrayLike,
    fragment_mass: ArrayLike,
    restitution: ArrayLike = 0.0,
) -> Float:
    r"""Horizontal momentum gained by the fragments, ``dP_x = M_f <v_x>`` (SI Eq. 6).

    .. math::

        \Delta P_x = M_f\,\frac{v}{2\pi}\,(1+\varepsilon)\sin\beta\,(1+\sin\beta)

    Parameters
    ----------
    slope_deg : array_like
        Slope angle ``beta``, degrees, in ``[0, 90]`` (finite at 90 deg).
    ejection_speed : array_like
        Ejection speed ``v``, m/s, ``>= 0``.
    fragment_mass : array_like
        Total fragment mass ``M_f``, kg, ``>= 0``.
    restitution : array_like, optional
        Normal restitution ``eps`` in ``[0, 1]`` (default 0).

    Returns
    -------
    numpy.float64 or numpy.ndarray
        ``dP_x`` in kg m/s.

    Raises
    ------
    ValueError
        If an input is NaN or outside its range.

    Examples
    --------
    >>> import boost
    >>> round(float(boost.momentum_gain(90.0, 10.0, 1000.0)), 3)  # = 2 v M_f / (2 pi)
    3183.099
    >>> round(float(boost.momentum_gain(60.0, 10.0, 1000.0, restitution=0.5)), 2)
    3857.98
    """
    slope = check_range("slope_deg", slope_deg, 0.0, 90.0, units="deg")
    v = check_nonnegative("ejection_speed", ejection_speed, units="m/s")
    m = check_nonnegative("fragment_mass", fragment_mass, units="kg")
    eps = check_range("restitution", restitution, 0.0, 1.0)
    s, _ = _slope_trig(slope)
    with np.errstate(over="ignore", invalid="ignore"):
        out = m * v * (1.0 + eps) * s * (1.0 + s) / TWO_PI
    finite_result("momentum_gain dP_x", out, "fragment_mass * ejection_speed")
    return scalar_or_array(np.asarray(out, dtype=np.float64))


# --------------------------------------------------------------------------------------------
# lab-frame ejection model (ours)
# --------------------------------------------------------------------------------------------
def _boundaries(r, s, c, one_m_r, one_m_s, slope):
    """Sector boundaries and the stable pieces of the exact integral, for ``0 <= r < 1``.

    Returns ``(gamma_B, gamma_C, cos_a, h)`` where ``a = arcsin(r s)`` and
    ``2 h = gamma_C - gamma_B`` (the width of the interacting interval).
    """
    one_m_r2 = one_m_r * (1.0 + r)                      # 1 - r^2, accurate near r = 1
    acos_r = np.arctan2(np.sqrt(one_m_r2), r)            # arccos(r), accurate near r = 1
    rs = r * s
    cos_a = np.sqrt((one_m_r + r * one_m_s) * (1.0 + rs))  # sqrt(1 - r^2 s^2)
    # beta - a = arcsin(s (1 - r^2) / (cos a + r c))  (difference of arcsines, no cancellation)
    with np.errstate(divide="ignore", invalid="ignore"):
        q = np.divide(s * one_m_r2, cos_a + r * c)
    beta_m_a = np.arcsin(np.minimum(q, 1.0))
    beta = np.deg2rad(slope)
    gamma_b = math.pi - beta + np.arcsin(rs)
    gamma_c = math.pi + acos_r
    h = 0.5 * (acos_r + beta_m_a)
    return gamma_b, gamma_c, cos_a, h


def _lab_inputs(slope, v, u):
    """Broadcast and derive ``r = U_x / v`` etc.; ``active`` marks ``v > U_x``."""
    slope, v, u = np.broadcast_arrays(slope, v, u)
    s, c = _slope_trig(slope)
    ux = u * c
    active = v > ux
    v_safe = np.where(active, v, 1.0)
    r = np.where(active, ux / v_safe, 0.5)
    one_m_r = np.where(active, (v_safe - ux) / v_safe, 0.5)
    one_m_s = _one_minus_sin(slope)
    return slope, s, c, ux, active, r, one_m_r, one_m_s


def lab_frame_sector_boundaries(
    slope_deg: ArrayLike,
    ejection_speed: ArrayLike,
    impact_speed: ArrayLike,
) -> tuple[Float, Float]:
    """Ejection angles bounding the slope-interacting sector of the lab-frame model ("ours").

    With ``r = U_x / v = U cos(beta) / v < 1`` a fragment ejected at ``gamma`` (radians from
    ``+x`` in the frame moving at ``U_x``) hits the slope iff ``gamma_B < gamma < gamma_C``::

        gamma_B = pi - beta + arcsin(r sin beta)   (lab velocity along the slope, w . n = 0)
        gamma_C = pi + arccos(r)                   (lab velocity straight down, w_x = 0)

    Parameters
    ----------
    slope_deg : array_like
        Slope angle ``beta``, degrees, in ``[0, 90]``.
    ejection_speed : array_like
        Ejection speed ``v`` in the moving frame, m/s, ``>= 0``.
    impact_speed : array_like
        Speed ``U`` along the slope, m/s, ``>= 0``.

    Returns
    -------
    gamma_b, gamma_c : numpy.float64 or numpy.ndarray
        Radians, ``pi/2 <= gamma_B < gamma_C <= 3 pi / 2``.  Where ``v <= U_x`` no fragment
        interacts: the sector is empty and both are ``pi``, the limit of either boundary as
        ``r -> 1`` (never NaN).

    Examples
    --------
    >>> from boost.sectors import lab_frame_sector_boundaries
    >>> gb, gc = lab_frame_sector_boundaries(90.0, 5.0, 20.0)   # U_x = 0: the SI sector
    >>> round(float(gb), 6), round(float(gc), 6)
    (1.570796, 4.712389)
    >>> gb, gc = lab_frame_sector_boundaries(60.0, 20.0, 20.0)  # r = 1/2
    >>> round(float(gb), 6), round(float(gc), 6)
    (2.542227, 4.18879)
    """
    slope = check_range("slope_deg", slope_deg, 0.0, 90.0, units="deg")
    v = check_nonnegative("ejection_speed", ejection_speed, units="m/s")
    u = check_nonnegative("impact_speed", impact_speed, units="m/s")
    slope, s, c, _, active, r, one_m_r, one_m_s = _lab_inputs(slope, v, u)
    gb, gc, _, _ = _boundaries(r, s, c, one_m_r, one_m_s, slope)
    gb = np.where(active, gb, math.pi)
    gc = np.where(active, gc, math.pi)
    return scalar_or_array(gb), scalar_or_array(gc)


def _integral_exact(r, s, c, one_m_r, one_m_s, slope):
    """``I = int_{gamma_B}^{gamma_C} -(r s + sin(gamma + beta)) d gamma`` in closed form.

    With ``theta = gamma + beta - pi``, ``a = arcsin(r s)`` and ``2h`` the interval width,
    ``I = int_a^{a+2h} (sin theta - sin a) d theta = sin a (sin 2h - 2h) + 2 cos a sin^2 h``
    (the antiderivatives ``-cos theta - theta sin a`` at the two boundaries, regrouped so that
    nothing cancels as the sector closes, ``r -> 1``).
    """
    _, _, cos_a, h = _boundaries(r, s, c, one_m_r, one_m_s, slope)
    sh = np.sin(h)
    return r * s * _sin_minus_x(2.0 * h) + 2.0 * cos_a * sh * sh


def _excess_unit(gamma, r, s, beta):
    """Dimensionless bounce excess ``(w_x' - w_x) / ((1 + eps) v sin(beta))`` at ``gamma``.

    ``-(r s + sin(gamma + beta))`` where the fragment interacts (``w_x < 0`` and ``w . n < 0``),
    else 0.
    """
    wn = r * s + np.sin(gamma + beta)         # (w . n) / v
    hit = (r + np.cos(gamma) < 0.0) & (wn < 0.0)
    return np.where(hit, -wn, 0.0)


def _integral_quad(r, s, c, one_m_r, one_m_s, slope, rtol, use_points=True):
    from scipy.integrate import quad

    gb, gc, _, h = _boundaries(r, s, c, one_m_r, one_m_s, slope)
    beta = np.deg2rad(slope)
    val = np.empty(r.shape)
    err = np.empty(r.shape)
    eps_mach = np.finfo(float).eps
    epsrel = max(float(rtol), 50.0 * eps_mach)
    # the integrand carries an absolute rounding error ~eps (r s + sin(gamma + beta) is O(1)),
    # so over the sector width 2h no better absolute accuracy than ~eps * 2h is achievable
    epsabs = 16.0 * eps_mach * 2.0 * h
    for idx in np.ndindex(r.shape):
        ri, si, bi = float(r[idx]), float(s[idx]), float(beta[idx])

        def f(g, ri=ri, si=si, bi=bi):
            wn = ri * si + math.sin(g + bi)
            return -wn if (ri + math.cos(g) < 0.0 and wn < 0.0) else 0.0

        pts = sorted({float(gb[idx]), float(gc[idx])}) if use_points else None
        # full_output: quad reports trouble in its return value instead of warning; the
        # error estimate is returned to the caller (return_error=True)
        res = quad(f, 0.0, TWO_PI, points=pts, epsabs=float(epsabs[idx]), epsrel=epsrel,
                   limit=200, full_output=1)
        val[idx], err[idx] = res[0], res[1]
    return val, err


def _integral_mc(r, s, slope, n_samples, rng, chunk_elems=1 << 22):
    beta = np.deg2rad(slope).ravel()
    rr, ss = r.ravel(), s.ravel()
    npts = rr.size
    total = np.zeros(npts)
    total2 = np.zeros(npts)
    if npts:
        m = max(1, min(n_samples, chunk_elems // npts))
        done = 0
        while done < n_samples:
            k = min(m, n_samples - done)
            g = rng.random((npts, k)) * TWO_PI
            e = _excess_unit(g, rr[:, None], ss[:, None], beta[:, None])
            total += e.sum(axis=1)
            total2 += (e * e).sum(axis=1)
            done += k
    mean = total / n_samples
    if n_samples > 1:
        var = np.maximum(total2 - n_samples * mean * mean, 0.0) / (n_samples - 1)
    else:
        var = np.full(npts, np.inf)
    se = np.sqrt(var / n_samples)
    # mean of the excess over gamma ~ U[0, 2 pi) equals I / (2 pi)
    return (TWO_PI * mean).reshape(r.shape), (TWO_PI * se).reshape(r.shape)


def lab_frame_boost_ratio(
    slope_deg: ArrayLike,
    ejection_speed: ArrayLike,
    impact_speed: ArrayLike,
    restitution: ArrayLike = 0.0,
    method: Literal["exact", "quad", "mc"] = "exact",
    *,
    mass_fraction: ArrayLike = 1.0,
    n_samples: int = 100_000,
    rng: int | np.random.Generator | None = None,
    rtol: float = 1e-12,
    quad_points: bool = True,
    return_error: bool = False,
) -> Float | BoostEstimate:
    r"""Boost ratio of the lab-frame ejection model (**ours**, docs/model.md#lab-frame-model).

    Reduced-order generalisation of the sector formula: after impact the unbroken mass moves
    horizontally at ``U_x = U cos(beta)`` and fragments are ejected isotropically *in that
    moving frame* at speed ``v``, so a fragment's lab velocity is
    ``w = (U_x + v cos gamma, v sin gamma)`` with ``gamma`` uniform on ``[0, 2 pi)``.  A
    fragment whose direction lies in the slope sector ``[pi - beta, 3 pi / 2)`` with
    ``w . n < 0`` (``n = (sin beta, cos beta)``) keeps its slope-parallel velocity and has its
    normal velocity reversed with restitution ``eps``:
    ``w_x' = w_x - (1 + eps) (w . n) sin beta``; all others keep ``w_x``.  The ratio is

    .. math::

        B = \frac{M_f}{M}\,\frac{\langle w_x'\rangle - U_x}{U_x}
          = \frac{M_f}{M}\,\frac{(1+\varepsilon)\sin\beta}{2\pi r}\,I(r,\beta),
        \qquad r = U_x / v,

    with ``I = int_{gamma_B}^{gamma_C} -(r sin beta + sin(gamma + beta)) d gamma`` over the
    interacting sector (:func:`lab_frame_sector_boundaries`).  ``B = 0`` **exactly** for
    ``v <= U_x`` (no fragment moves backwards, whatever the method), and
    ``B -> boost_ratio(...)`` as ``r -> 0``; for ``0 < r < 1`` ``B`` is smaller than the
    sector formula.  Since ``int (w_x - U_x) d gamma = 0`` analytically, all methods integrate
    only the bounce excess ``w_x' - w_x`` (for Monte Carlo this is an exact control variate).

    Parameters
    ----------
    slope_deg : array_like
        Slope angle ``beta``, degrees, in ``[0, 90]``.
    ejection_speed : array_like
        Ejection speed ``v`` in the frame moving with the mass, m/s, ``>= 0``.
    impact_speed : array_like
        Speed ``U`` along the slope at impact, m/s, ``>= 0``.
    restitution : array_like, optional
        Normal restitution ``eps`` of the fragment-slope bounce, ``[0, 1]`` (default 0).
    method : {"exact", "quad", "mc"}, optional
        ``"exact"`` (default): piecewise-trigonometric integration -- antiderivatives evaluated
        at the closed-form sector boundaries, vectorised, no quadrature, accurate to rounding
        (also as the sector closes, ``r -> 1``).  ``"quad"``: :func:`scipy.integrate.quad`
        of the piecewise integrand over ``[0, 2 pi]`` with the two boundaries passed as
        ``points`` (a Python loop over the inputs; slow).  ``"mc"``: Monte Carlo with
        ``n_samples`` independent uniform ``gamma`` per input point.
    mass_fraction : array_like, optional
        Fragment mass fraction ``M_f / M`` in ``[0, 1]`` (keyword only, default 1).
    n_samples : int, optional
        Monte-Carlo samples per point (``method="mc"`` only), ``>= 1``.
    rng : int, numpy.random.Generator or None, optional
        Seed or generator for ``method="mc"``.
    rtol : float, optional
        Relative tolerance passed to ``quad`` as ``epsrel`` (``method="quad"`` only),
        in ``(0, 1)``; floored at ``50 * machine epsilon``.
    quad_points : bool, optional
        ``method="quad"`` only: pass the closed-form sector boundaries to ``quad`` as
        ``points`` (default).  With False quad must find the kink at ``gamma_B`` and the jump
        at ``gamma_C`` adaptively, and its accuracy then depends on ``rtol`` -- useful for
        accuracy-versus-cost studies, not for production.
    return_error : bool, optional
        If True, return a :class:`BoostEstimate` ``(value, error)``, ``error`` an honest bound
        on the absolute error (dimensionless): the propagated rounding of ``U_x = U cos(beta)``
        (grows like ``1/(1 - r)`` as the sector closes) plus, for ``"quad"``, quad's estimate
        and the distance to the closed form (quad's estimate alone is orders of magnitude too
        small near ``r -> 1``), for ``"mc"`` the standard error.  ``0`` where ``B = 0``
        exactly (``v <= U_x``) or at ``U_x = 0``.

    Returns
    -------
    numpy.float64 or numpy.ndarray or BoostEstimate
        ``B`` (dimensionless), broadcast shape of the inputs; a :class:`BoostEstimate` if
        ``return_error``.  Where ``U_x = 0`` (``beta = 90 deg`` or ``U = 0``) and ``v > 0``
        every fragment in ``[pi - beta, 3 pi/2)`` interacts, the gain equals the sector
        formula's, and the ratio is ``inf`` (``0`` if the gain is zero: ``M_f = 0`` or
        ``beta = 0``) -- the same rule as :func:`boost_ratio`; the error reported there is 0.

    Raises
    ------
    ValueError
        If an input is NaN or out of range, ``method`` is unknown, ``n_samples < 1`` or
        ``rtol`` is not in ``(0, 1)``.

    Examples
    --------
    >>> import boost
    >>> round(float(boost.lab_frame_boost_ratio(70.0, 40.0, 20.0)), 6)
    1.276114
    >>> round(float(boost.lab_frame_boost_ratio(70.0, 40.0, 20.0, method="quad")), 6)
    1.276114
    >>> round(float(boost.boost_ratio(70.0, 40.0, 20.0)), 6)   # sector formula, same inputs
    1.696357
    >>> est = boost.lab_frame_boost_ratio(70.0, 40.0, 20.0, method="mc", n_samples=200_000,
    ...                                   rng=1, return_error=True)
    >>> bool(abs(est.value - 1.276114) < 4 * est.error)
    True
    >>> float(boost.lab_frame_boost_ratio(70.0, 6.0, 20.0))   # v <= U_x = 6.84 m/s
    0.0
    """
    method = check_choice("method", method, LAB_FRAME_METHODS)
    slope, v, u, eps, mf = _validate_common(slope_deg, ejection_speed, impact_speed,
                                            restitution, mass_fraction)
    if method == "mc":
        if isinstance(n_samples, bool) or not isinstance(n_samples, int | np.integer) \
                or n_samples < 1:
            raise ValueError(f"n_samples must be an integer in [1, inf); got {n_samples!r}")
        n_samples = int(n_samples)
    if method == "quad":
        rtol_f = float(check_range("rtol", rtol, 0.0, 1.0, lo_open=True, hi_open=True))
    shape = np.broadcast_shapes(slope.shape, v.shape, u.shape, eps.shape, mf.shape)
    slope, s, c, ux, active, r, one_m_r, one_m_s = _lab_inputs(slope, v, u)

    exact_integral = _integral_exact(r, s, c, one_m_r, one_m_s, slope)
    if method == "exact":
        integral = exact_integral
        ierr = np.zeros(r.shape)
    else:
        # only points with v > U_x need integrating (the others are exactly zero)
        sel = active & (ux > 0.0)
        integral = np.zeros(r.shape)
        ierr = np.zeros(r.shape)
        args = (r[sel], s[sel], c[sel], one_m_r[sel], one_m_s[sel], slope[sel])
        if method == "quad":
            integral[sel], ierr[sel] = _integral_quad(*args, rtol_f, bool(quad_points))
            # quad's own estimate misses what its integrand's rounding and a missed sector do:
            # the distance to the closed form is part of its error (see ``return_error``)
            ierr[sel] += np.abs(integral[sel] - exact_integral[sel])
        else:
            integral[sel], ierr[sel] = _integral_mc(args[0], args[1], args[5], n_samples,
                                                    np.random.default_rng(rng))

    ux0 = active & (ux == 0.0)   # U_x = 0, v > 0: analytic limit I = 1 + sin(beta)
    integral = np.where(ux0, 1.0 + s, integral)
    ierr = np.where(ux0, 0.0, ierr)
    # B = mf (1 + eps) s I / (2 pi r); the factor v / U_x = 1 / r
    k = mf * (1.0 + eps) * s / TWO_PI
    gain = np.where(active, k * integral, 0.0)                # (<w_x'> - U_x) / v
    value = _ratio(gain, np.where(active, r, 1.0), "lab_frame_boost_ratio B")
    # U_x > 0 but r = U_x / v underflowed to 0: the ratio overflows (not the U_x = 0 rule)
    finite_result("lab_frame_boost_ratio B", np.where(active & (ux > 0.0), value, 0.0),
                  "ejection_speed / (impact_speed cos(slope_deg))")
    value = np.broadcast_to(value, shape)
    if not return_error:
        return scalar_or_array(np.array(value))
    fin = active & ~ux0
    with np.errstate(divide="ignore", invalid="ignore"):
        r_safe = np.where(fin, r, 1.0)
        method_err = np.where(fin, k * ierr / r_safe, 0.0)
        b_exact = np.where(fin, k * exact_integral / r_safe, 0.0)
        _, _, _, h = _boundaries(r, s, c, one_m_r, one_m_s, slope)
        i_safe = np.where(fin & (exact_integral > 0.0), exact_integral, 1.0)
        kappa = np.where(fin, 1.0 + r * (2.0 * h * s + c) / i_safe, 0.0)
        rounding = _ROUNDING_ULPS * np.finfo(float).eps * (kappa + 4.0) * b_exact
        error = np.where(fin, method_err + rounding, 0.0)
    error = np.broadcast_to(finite_result("lab_frame_boost_ratio error", error,
                                          "ejection_speed / (impact_speed cos(slope_deg))"),
                            shape)
    return BoostEstimate(scalar_or_array(np.array(value)), scalar_or_array(np.array(error)))


#: Safety factor of the propagated-rounding term of ``return_error``: over a 50-digit reference
#: grid (beta in [1e-8, 90 - 1e-10] deg, 1 - r down to 1e-15) the error of the exact method
#: never exceeded 0.8 eps kappa |B|; 4 leaves a margin of 5.
_ROUNDING_ULPS = 4.0
