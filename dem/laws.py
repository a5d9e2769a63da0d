"""The DEM's linear spring–dashpot law with the no-attraction clamp, in closed form.

The normal force F = k δ + c δ̇ is clamped at F ≥ 0 (docs/model.md#normal-contact), so a contact
ends when F reaches 0 — before the overlap closes — and the disks then separate
freely.  The clamp raises the restitution above the textbook unclamped value
e = exp(−ζπ/sqrt(1 − ζ²)) (e.g. ζ = 0.2155 gives e = 0.500 unclamped but 0.550
clamped).  **Our choice:** a scene's restitution e is the restitution the clamped
law actually produces: :func:`damping_ratio` inverts the clamped closed form
(Schwager & Pöschel 2007, derived below), so a normal impact rebounds with e.

With β = ζω₀ and the overlap δ(t) of a free two-body impact at speed v₀:

* ζ < 1, ω = ω₀ sqrt(1 − ζ²): the force vanishes at ωt* = π − atan2(2βω, ω² − β²) and
  e = e^{−βt*} (−cos ωt* + (β/ω) sin ωt*);
* ζ = 1: t* = 2/ω₀ and e = e^{−2};
* ζ > 1, roots r₁,₂ = −β ± sqrt(β² − ω₀²): t* = 2 ln(r₂/r₁)/(r₁ − r₂) and
  e = −(r₁ e^{r₁t*} − r₂ e^{r₂t*})/(r₁ − r₂).

Examples
--------
>>> round(restitution(damping_ratio(0.5)), 12)
0.5
"""

from __future__ import annotations

import math

__all__ = ["contact_time", "damping_ratio", "restitution"]


def _clamped(zeta: float) -> tuple[float, float]:
    """(restitution, ω₀ t*) of the clamped law for damping ratio ``zeta`` (ω₀ = 1)."""
    if zeta == 0.0:
        return 1.0, math.pi
    if abs(zeta - 1.0) < 1e-9:
        return math.exp(-2.0), 2.0
    b = zeta
    if zeta < 1.0:
        w = math.sqrt(1.0 - b * b)
        th = math.pi - math.atan2(2.0 * b * w, w * w - b * b)
        t = th / w
        return math.exp(-b * t) * (-math.cos(th) + (b / w) * math.sin(th)), t
    s = math.sqrt(b * b - 1.0)
    r1, r2 = -b + s, -b - s
    t = 2.0 * math.log(r2 / r1) / (r1 - r2)
    return -(r1 * math.exp(r1 * t) - r2 * math.exp(r2 * t)) / (r1 - r2), t


def restitution(zeta: float) -> float:
    """Restitution of the clamped linear spring–dashpot with damping ratio ``zeta`` ≥ 0.

    Examples
    --------
    >>> restitution(0.0), round(restitution(1.0), 12) == round(math.exp(-2), 12)
    (1.0, True)
    """
    if not (zeta >= 0.0 and math.isfinite(zeta)):
        raise ValueError(f"zeta = {zeta!r} is out of range: valid range [0, inf)")
    return _clamped(zeta)[0]


def damping_ratio(restitution_: float) -> float:
    """Damping ratio ζ whose *clamped* contact rebounds with restitution e ∈ (0, 1].

    Examples
    --------
    >>> damping_ratio(1.0)
    0.0
    >>> round(damping_ratio(0.5), 4)
    0.2553
    """
    e = restitution_
    if not (0.0 < e <= 1.0):
        raise ValueError(f"restitution = {e!r} is out of range: valid range (0, 1]")
    if e == 1.0:
        return 0.0
    hi = 1.0
    while _clamped(hi)[0] > e:
        hi *= 2.0
        if hi > 1e7:  # beyond, the overdamped roots cancel to zero in floating point
            raise ValueError(f"restitution = {e!r} is too small for a linear dashpot: "
                             f"valid range [{_clamped(1e7)[0]:.1e}, 1]")
    from scipy.optimize import brentq  # scipy.optimize costs ~0.5 s: import it when needed

    return brentq(lambda z: _clamped(z)[0] - e, 0.0, hi, xtol=1e-15, rtol=1e-15)


def contact_time(stiffness: float, effective_mass: float, restitution_: float = 1.0) -> float:
    """Duration (s) of a clamped contact with restitution e: t* of the module docstring.

    Examples
    --------
    >>> round(contact_time(1e5, 0.5), 6)  # undamped: pi / omega_0
    0.007025
    """
    if not (stiffness > 0 and effective_mass > 0):
        raise ValueError(
            f"stiffness = {stiffness!r}, effective_mass = {effective_mass!r}: both must be > 0"
        )
    w0 = math.sqrt(stiffness / effective_mass)
    return _clamped(damping_ratio(restitution_))[1] / w0
