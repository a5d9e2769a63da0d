"""Sympy derivations for the sector boost and the lab-frame ejection model (docs/model.md#sector-boost).

Every function *derives* its result with sympy (``sympy.integrate``, ``sympy.solve``) and
returns expressions in this module's symbols; :mod:`boost.sectors` is tested against the
lambdified expressions at random points.

Symbols (module attributes, also collected in :data:`sector_symbols`):

===================  ==========================================================  ===========
``beta``             slope angle above the horizontal (radians here)              rad
``gamma``            ejection angle from ``+x``                                   rad
``v``                fragment ejection speed                                      m/s
``U``                speed of the mass along the slope at impact                  m/s
``eps``              normal restitution of the fragment-slope bounce              --
``mass_fraction``    fragment mass fraction ``M_f / M``                           --
``fragment_mass``    fragment mass ``M_f``                                        kg
===================  ==========================================================  ===========

``U_x = U cos(beta)`` is the expression :data:`U_x`.  Only the functions and
``sector_symbols`` are listed in ``__all__`` so that ``from boost.symbolic import *`` does not
clobber same-named symbols of :mod:`boost.symbolic.populations` (``gamma`` there is the
exponent of ``v(m)``).

Examples
--------
>>> from boost.symbolic.sectors import mean_ejection_vx, sector_symbols as S
>>> mean_ejection_vx()
v*(eps + 1)*(sin(beta) + 1)*sin(beta)/(2*pi)
"""

from __future__ import annotations

import functools
from types import SimpleNamespace

import sympy as sp

__all__ = [
    "sector_symbols",
    "slope_normal",
    "slope_tangent",
    "bounce_vx",
    "sector_f",
    "sector_integrands",
    "mean_ejection_vx",
    "momentum_gain_expr",
    "boost_ratio_expr",
    "lab_frame_velocity",
    "lab_frame_conditions",
    "lab_frame_post_bounce_vx",
    "lab_frame_sector_boundaries",
    "lab_frame_gain_expr",
    "lab_frame_boost_ratio_expr",
]

beta = sp.Symbol("beta", positive=True)
gamma = sp.Symbol("gamma", real=True)
v = sp.Symbol("v", positive=True)
U = sp.Symbol("U", positive=True)
eps = sp.Symbol("eps", nonnegative=True)
mass_fraction = sp.Symbol("mass_fraction", nonnegative=True)
fragment_mass = sp.Symbol("M_f", positive=True)
#: horizontal velocity of the mass at impact
U_x = U * sp.cos(beta)

sector_symbols = SimpleNamespace(beta=beta, gamma=gamma, v=v, U=U, eps=eps,
                                 mass_fraction=mass_fraction, fragment_mass=fragment_mass,
                                 U_x=U_x)


def slope_normal() -> sp.Matrix:
    """Outward unit normal of the slope, ``n = (sin beta, cos beta)``.

    Examples
    --------
    >>> slope_normal().T
    Matrix([[sin(beta), cos(beta)]])
    """
    return sp.Matrix([sp.sin(beta), sp.cos(beta)])


def slope_tangent() -> sp.Matrix:
    """Unit vector up the slope surface, ``t = (-cos beta, sin beta)``.

    Examples
    --------
    >>> slope_tangent().T
    Matrix([[-cos(beta), sin(beta)]])
    """
    return sp.Matrix([-sp.cos(beta), sp.sin(beta)])


def bounce_vx(velocity: sp.Matrix) -> sp.Expr:
    """x-velocity after a bounce on the slope: keep the tangential part, reverse the normal
    part with restitution ``eps``: ``u' = u - (1 + eps) (u . n) n``.

    Parameters
    ----------
    velocity : sympy.Matrix
        Incoming velocity (2-vector, m/s).

    Returns
    -------
    sympy.Expr
        ``u_x - (1 + eps) (u . n) sin(beta)``.

    Examples
    --------
    >>> bounce_vx(sp.Matrix([v * sp.cos(gamma), v * sp.sin(gamma)]))
    v*cos(gamma) - (eps + 1)*(v*sin(beta)*cos(gamma) + v*sin(gamma)*cos(beta))*sin(beta)
    """
    n = slope_normal()
    un = (velocity.T * n)[0]
    return velocity[0] - (1 + eps) * un * n[0]


def sector_f() -> sp.Expr:
    """The SI's ``f(gamma)`` (Text S4, ``eps = 0``, per unit ``v``), derived from the bounce.

    Examples
    --------
    >>> sp.expand(sector_f())
    -sin(beta)**2*cos(gamma) - sin(beta)*sin(gamma)*cos(beta) + cos(gamma)
    """
    b = bounce_vx(sp.Matrix([sp.cos(gamma), sp.sin(gamma)])).subs(eps, 0)
    return sp.expand(b)


@functools.cache
def sector_integrands() -> dict[str, tuple[sp.Expr, sp.Expr, sp.Expr]]:
    """The three angular sectors of SI Eq. 4: ``{name: (v_x(gamma), gamma_lo, gamma_hi)}``.

    A: free flight on ``[0, pi - beta)``; B: bounce on the slope on ``[pi - beta, 3 pi/2)``;
    C: floor on ``[3 pi/2, 2 pi)`` (x part kept).

    Examples
    --------
    >>> s = sector_integrands()
    >>> s["A"]
    (v*cos(gamma), 0, pi - beta)
    >>> s["B"][1:], s["C"][1:]
    ((pi - beta, 3*pi/2), (3*pi/2, 2*pi))
    """
    u = sp.Matrix([v * sp.cos(gamma), v * sp.sin(gamma)])
    free = u[0]
    return {
        "A": (free, sp.Integer(0), sp.pi - beta),
        "B": (bounce_vx(u), sp.pi - beta, 3 * sp.pi / 2),
        "C": (free, 3 * sp.pi / 2, 2 * sp.pi),
    }


@functools.cache
def mean_ejection_vx() -> sp.Expr:
    """Mean x-velocity of the ejected fragments, ``<v_x> = (1/2pi) (A + B + C)`` (SI 5-6).

    Derived with ``sympy.integrate`` over the three sectors.

    Examples
    --------
    >>> mean_ejection_vx()
    v*(eps + 1)*(sin(beta) + 1)*sin(beta)/(2*pi)
    """
    total = sum(sp.integrate(f, (gamma, lo, hi)) for f, lo, hi in sector_integrands().values())
    return sp.factor(sp.simplify(total / (2 * sp.pi)))


def momentum_gain_expr() -> sp.Expr:
    """``dP_x = M_f <v_x>`` (kg m/s).

    Examples
    --------
    >>> momentum_gain_expr()
    M_f*v*(eps + 1)*(sin(beta) + 1)*sin(beta)/(2*pi)
    """
    return fragment_mass * mean_ejection_vx()


def boost_ratio_expr() -> sp.Expr:
    """``F = (M_f/M) <v_x> / U_x`` with ``U_x = U cos(beta)`` (SI Eq. 7).

    Examples
    --------
    >>> boost_ratio_expr()
    mass_fraction*v*(eps + 1)*(sin(beta) + 1)*sin(beta)/(2*pi*U*cos(beta))
    """
    return mass_fraction * mean_ejection_vx() / U_x


# --------------------------------------------------------------------------------------------
# lab-frame ejection model (ours)
# --------------------------------------------------------------------------------------------
def lab_frame_velocity() -> sp.Matrix:
    """Lab velocity of a fragment ejected at ``gamma`` in the frame moving at ``U_x``:
    ``w = (U_x + v cos gamma, v sin gamma)`` (lab-frame model, ours).

    Examples
    --------
    >>> lab_frame_velocity().T
    Matrix([[U*cos(beta) + v*cos(gamma), v*sin(gamma)]])
    """
    return sp.Matrix([U_x + v * sp.cos(gamma), v * sp.sin(gamma)])


@functools.cache
def lab_frame_conditions() -> dict[str, sp.Basic]:
    """Quantities and conditions deciding whether a fragment meets the slope (ours).

    Returns
    -------
    dict
        ``"w_x"``, ``"w_dot_n"``, ``"w_dot_t"`` (expressions, m/s); ``"direction"`` (the angle
        of ``w`` in ``[0, 2 pi)``); ``"in_slope_sector"`` (``pi - beta <= direction < 3pi/2``);
        ``"interacts"`` = ``in_slope_sector & (w . n < 0)`` as stated in
        docs/model.md#lab-frame-model; and
        ``"interacts_simple"`` = ``(w_x < 0) & (w . n < 0)``, equivalent for
        ``0 <= beta <= pi/2`` (directions strictly inside the sector have ``w . n < 0``;
        the boundary rays ``pi - beta`` and ``3 pi/2`` have ``w . n = 0`` and ``w_x = 0``).

    Examples
    --------
    >>> c = lab_frame_conditions()
    >>> sp.expand(c["w_dot_n"])
    U*sin(beta)*cos(beta) + v*sin(beta)*cos(gamma) + v*sin(gamma)*cos(beta)
    >>> c["interacts_simple"]
    (U*cos(beta) + v*cos(gamma) < 0) & (U*sin(beta)*cos(beta) + v*sin(beta)*cos(gamma) + v*sin(gamma)*cos(beta) < 0)
    """
    w = lab_frame_velocity()
    wn = sp.expand((w.T * slope_normal())[0])
    wt = sp.expand((w.T * slope_tangent())[0])
    direction = sp.Mod(sp.atan2(w[1], w[0]), 2 * sp.pi)
    in_sector = sp.And(direction >= sp.pi - beta, direction < 3 * sp.pi / 2)
    return {
        "w_x": w[0],
        "w_dot_n": wn,
        "w_dot_t": wt,
        "direction": direction,
        "in_slope_sector": in_sector,
        "interacts": sp.And(in_sector, wn < 0),
        "interacts_simple": sp.And(w[0] < 0, wn < 0),
    }


def lab_frame_post_bounce_vx() -> sp.Piecewise:
    """Lab x-velocity after meeting the terrain, as a ``Piecewise`` in ``gamma`` (ours).

    ``w_x - (1 + eps) (w . n) sin(beta)`` where the fragment meets the slope, else ``w_x``.

    Examples
    --------
    >>> f = sp.lambdify((beta, v, U, eps, gamma), lab_frame_post_bounce_vx(), "math")
    >>> round(f(1.0, 10.0, 20.0, 0.0, 3.5), 10)  # v < U_x: no bounce, w_x = U_x + v cos(gamma)
    1.4414792445
    """
    c = lab_frame_conditions()
    w = lab_frame_velocity()
    return sp.Piecewise((bounce_vx(w), c["interacts_simple"]), (w[0], True))


def _pick(cands: list[sp.Expr], positive: sp.Expr, sample: dict) -> sp.Expr:
    """The candidate, shifted by a multiple of 2 pi into [0, 2 pi) at ``sample``, at which
    ``positive`` evaluates > 0 there (the branch selection of a ``solve``)."""
    picked = []
    for g in cands:
        turns = sp.floor(g.subs(sample) / (2 * sp.pi))
        g = g - 2 * sp.pi * turns
        if float(positive.subs(gamma, g).subs(sample)) > 0:
            picked.append(g)
    if len(picked) != 1:  # pragma: no cover - a derivation failure
        raise RuntimeError(f"expected one branch, found {picked}")
    return picked[0]


@functools.cache
def lab_frame_sector_boundaries() -> tuple[sp.Expr, sp.Expr]:
    """Closed-form boundaries ``(gamma_B, gamma_C)`` of the interacting sector (ours).

    Solved with ``sympy.solve``: ``gamma_B`` from ``w . n = 0`` on the branch with
    ``w . t > 0`` (``w`` along the slope surface: direction ``pi - beta``), ``gamma_C`` from
    ``w_x = 0`` on the branch with ``w_y < 0`` (direction ``3 pi/2``).  Valid for
    ``v > U_x``; a fragment interacts iff ``gamma_B < gamma < gamma_C``.

    Examples
    --------
    >>> gb, gc = lab_frame_sector_boundaries()
    >>> gb
    -beta + asin(U*sin(2*beta)/(2*v)) + pi
    >>> gc
    -acos(-U*cos(beta)/v) + 2*pi
    """
    c = lab_frame_conditions()
    phi = sp.Symbol("phi", real=True)
    # w . n = U_x sin(beta) + v sin(gamma + beta): solve in phi = gamma + beta
    wn_phi = sp.expand_trig(U_x * sp.sin(beta)) + v * sp.sin(phi)
    cands_b = [s - beta for s in sp.solve(wn_phi, phi)]
    cands_c = sp.solve(c["w_x"], gamma)
    sample = {beta: sp.pi / 3, U: 1, v: 2}
    gb = _pick(cands_b, c["w_dot_t"], sample)
    gc = _pick(cands_c, -lab_frame_velocity()[1], sample)
    return gb, gc


@functools.cache
def lab_frame_gain_expr() -> sp.Expr:
    """``<w_x'> - U_x`` of the lab-frame model for ``v > U_x`` (m/s, ours).

    ``(1/2pi) * integral over (gamma_B, gamma_C) of (w_x' - w_x) d gamma``; the free part
    integrates to ``U_x`` exactly over a full turn, so only the bounce excess remains.

    Examples
    --------
    >>> g = sp.lambdify((beta, v, U, eps), lab_frame_gain_expr(), "math")
    >>> round(g(1.0, 40.0, 20.0, 0.0), 10)
    6.2566804945
    """
    gb, gc = lab_frame_sector_boundaries()
    w = lab_frame_velocity()
    excess = sp.expand(bounce_vx(w) - w[0])
    return sp.integrate(excess, (gamma, gb, gc)) / (2 * sp.pi)


def lab_frame_boost_ratio_expr() -> sp.Piecewise:
    """Lab-frame boost ratio ``(M_f/M) (<w_x'> - U_x) / U_x`` (ours), zero for ``v <= U_x``.

    Examples
    --------
    >>> B = sp.lambdify((beta, v, U, eps, mass_fraction), lab_frame_boost_ratio_expr(), "math")
    >>> round(B(1.0, 40.0, 20.0, 0.0, 1.0), 10), B(1.0, 10.0, 20.0, 0.0, 1.0)
    (0.57899813, 0)
    """
    return sp.Piecewise((mass_fraction * lab_frame_gain_expr() / U_x, v > U_x), (0, True))
