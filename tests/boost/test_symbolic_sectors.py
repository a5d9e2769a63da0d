"""Symbolic (sympy) derivations of :mod:`boost.symbolic.sectors` vs the numeric code.

Numbers compared at random points; "rel" is |a/b - 1|.  The sympy expressions are evaluated
either with NumPy (lambdify) where that is well conditioned, or with mpmath at 50 digits on
the exact binary inputs (slope converted to radians in mpmath) where it is not.
"""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad

import boost
from boost.sectors import lab_frame_sector_boundaries
from boost.symbolic import sectors as sy
from boost.symbolic.sectors import U, beta, eps, gamma, mass_fraction, v

pytestmark = [pytest.mark.filterwarnings("error::RuntimeWarning"),
              pytest.mark.filterwarnings("error::UserWarning")]

N_POINTS = 250


def _mp_fn(expr, args):
    return sp.lambdify(args, expr, modules="mpmath")


def _mp_rad(slope_deg):
    return mp.mpf(slope_deg) * mp.pi / 180


def _points(n, seed, r_max=None):
    """Random (slope_deg, v, U, eps, mf); with r_max, v is chosen so that r = U_x/v <= r_max."""
    rng = np.random.default_rng(seed)
    b = rng.uniform(0.0, 90.0, n)
    b[:5] = [1e-9, 45.0, 89.9, 90.0 - 1e-9, 90.0 - 1e-12]
    u = rng.uniform(0.5, 60.0, n)
    if r_max is None:
        v = rng.uniform(0.0, 100.0, n)
    else:
        r = rng.uniform(0.0, r_max, n)
        r[:3] = [1e-8, r_max, 0.5 * r_max]
        v = u * np.sin(np.deg2rad(90.0 - b)) / r
    return b, v, u, rng.uniform(0.0, 1.0, n), rng.uniform(0.0, 1.0, n)


# --------------------------------------------------------------------------------------------
# sector formula
# --------------------------------------------------------------------------------------------
def test_mean_ejection_velocity_derived():
    want = v / (2 * sp.pi) * (1 + eps) * sp.sin(beta) * (1 + sp.sin(beta))
    assert sp.simplify(sy.mean_ejection_vx() - want) == 0
    # the SI's eps = 0 result, Eq. 6: (v / 2 pi)(sin^2 beta + sin beta)
    assert sp.simplify(sy.mean_ejection_vx().subs(eps, 0)
                       - v / (2 * sp.pi) * (sp.sin(beta) ** 2 + sp.sin(beta))) == 0


def test_sector_f_is_the_si_f_and_sector_b_integrand():
    si_f = sp.cos(gamma) - sp.sin(beta) ** 2 * sp.cos(gamma) \
        - sp.sin(beta) * sp.cos(beta) * sp.sin(gamma)
    assert sp.simplify(sy.sector_f() - si_f) == 0
    fb, lo, hi = sy.sector_integrands()["B"]
    assert sp.simplify(fb.subs(eps, 0) - v * si_f) == 0
    assert (lo, hi) == (sp.pi - beta, 3 * sp.pi / 2)
    # sectors tile [0, 2 pi)
    s = sy.sector_integrands()
    assert s["A"][1] == 0 and s["A"][2] == s["B"][1] and s["B"][2] == s["C"][1]
    assert s["C"][2] == 2 * sp.pi


def test_bounce_reverses_normal_keeps_tangential():
    ux, uy = sp.symbols("u_x u_y", real=True)
    u = sp.Matrix([ux, uy])
    n, t = sy.slope_normal(), sy.slope_tangent()
    out_x = sy.bounce_vx(u)
    # build the full bounced vector and check its normal/tangential parts
    un = (u.T * n)[0]
    bounced = u - (1 + eps) * un * n
    assert sp.simplify(bounced[0] - out_x) == 0
    assert sp.simplify((bounced.T * n)[0] + eps * un) == 0
    assert sp.simplify((bounced.T * t)[0] - (u.T * t)[0]) == 0
    assert sp.simplify((n.T * n)[0]) == 1 and sp.simplify((n.T * t)[0]) == 0


def test_boost_ratio_expr_matches_numeric_numpy():
    """NumPy-lambdified F vs boost_ratio at 250 points, beta <= 89 deg: rel <= 1e-12."""
    f = sp.lambdify((beta, v, U, eps, mass_fraction), sy.boost_ratio_expr(), "numpy")
    b, vv, u, e, mf = _points(N_POINTS, 1)
    b = np.minimum(b, 89.0)
    want = f(np.deg2rad(b), vv, u, e, mf)
    got = boost.boost_ratio(b, vv, u, mf, e)
    pos = want > 0
    assert pos.sum() >= 200
    assert np.max(np.abs(got[pos] / want[pos] - 1.0)) <= 1e-12
    assert np.all(got[~pos] == 0.0)


def test_boost_ratio_expr_matches_numeric_mpmath_up_to_vertical():
    """50-digit F (mpmath-lambdified) vs boost_ratio, including beta within 1e-12 of 90 deg."""
    f = _mp_fn(sy.boost_ratio_expr(), (beta, v, U, eps, mass_fraction))
    b, vv, u, e, mf = _points(N_POINTS, 2)
    got = boost.boost_ratio(b, vv, u, mf, e)
    with mp.workdps(50):
        for i in range(N_POINTS):
            want = f(_mp_rad(b[i]), mp.mpf(vv[i]), mp.mpf(u[i]), mp.mpf(e[i]), mp.mpf(mf[i]))
            assert abs(mp.mpf(float(got[i])) / want - 1) <= 1e-12


def test_momentum_gain_expr_matches_numeric():
    f = sp.lambdify((beta, v, sy.fragment_mass, eps), sy.momentum_gain_expr(), "numpy")
    b, vv, _, e, mf = _points(N_POINTS, 3)
    mass = 1e5 * mf
    np.testing.assert_allclose(boost.momentum_gain(b, vv, mass, e),
                               f(np.deg2rad(b), vv, mass, e), rtol=1e-13, atol=0.0)


# --------------------------------------------------------------------------------------------
# lab-frame model (ours)
# --------------------------------------------------------------------------------------------
def test_direction_condition_equivalent_to_simple_condition():
    """docs/model.md#lab-frame-model: 'direction in [pi - beta, 3pi/2) and w.n < 0' == 'w_x < 0 and w.n < 0'."""
    c = sy.lab_frame_conditions()
    args = (beta, v, U, gamma)
    full = sp.lambdify(args, c["interacts"], "numpy")
    simple = sp.lambdify(args, c["interacts_simple"], "numpy")
    sector_only = sp.lambdify(args, c["in_slope_sector"], "numpy")
    rng = np.random.default_rng(4)
    n = 200_000
    b = rng.uniform(0.0, np.pi / 2, n)
    vv = rng.uniform(0.0, 3.0, n)
    u = rng.uniform(0.0, 3.0, n)
    g = rng.uniform(0.0, 2 * np.pi, n)
    a, s, o = full(b, vv, u, g), simple(b, vv, u, g), sector_only(b, vv, u, g)
    assert np.array_equal(a, s)
    assert a.sum() > 10_000
    # and inside the slope sector w . n < 0 holds already (the second condition is redundant)
    assert np.array_equal(o, a)


def test_sector_boundaries_solved_by_sympy_match_numeric():
    """sympy-solved gamma_B, gamma_C (50 digits) vs lab_frame_sector_boundaries: abs <= 1e-12."""
    gb_e, gc_e = sy.lab_frame_sector_boundaries()
    fb, fc = _mp_fn(gb_e, (beta, v, U)), _mp_fn(gc_e, (beta, v, U))
    b, vv, u, _, _ = _points(N_POINTS, 5, r_max=0.999)
    gb, gc = lab_frame_sector_boundaries(b, vv, u)
    with mp.workdps(50):
        for i in range(N_POINTS):
            args = (_mp_rad(b[i]), mp.mpf(vv[i]), mp.mpf(u[i]))
            assert abs(fb(*args) - mp.mpf(float(gb[i]))) <= 1e-12
            assert abs(fc(*args) - mp.mpf(float(gc[i]))) <= 1e-12


def test_sector_boundaries_satisfy_their_defining_equations():
    gb_e, gc_e = sy.lab_frame_sector_boundaries()
    c = sy.lab_frame_conditions()
    w = sy.lab_frame_velocity()
    checks = {
        "wn_at_b": c["w_dot_n"].subs(gamma, gb_e), "wt_at_b": c["w_dot_t"].subs(gamma, gb_e),
        "wx_at_c": c["w_x"].subs(gamma, gc_e), "wy_at_c": w[1].subs(gamma, gc_e),
    }
    # symbolic: w_x(gamma_C) = 0 exactly
    assert sp.simplify(checks["wx_at_c"]) == 0
    fns = {k: _mp_fn(e, (beta, v, U)) for k, e in checks.items()}
    b, vv, u, _, _ = _points(60, 6, r_max=0.99)
    with mp.workdps(50):
        for i in range(60):
            a = (_mp_rad(b[i]), mp.mpf(vv[i]), mp.mpf(u[i]))
            assert abs(fns["wn_at_b"](*a)) <= mp.mpf(10) ** -40 * vv[i]
            assert fns["wt_at_b"](*a) > 0          # along +t: direction pi - beta
            assert fns["wy_at_c"](*a) < 0          # straight down: direction 3 pi / 2


def test_lab_frame_gain_reduces_to_sector_formula_when_mass_at_rest():
    gain = sy.lab_frame_gain_expr()
    assert sp.simplify(gain.subs(U, 0) - sy.mean_ejection_vx()) == 0


def test_lab_frame_boost_expr_matches_numeric_exact():
    """Sympy lab-frame ratio (mpmath, 50 digits) vs method='exact': rel <= 1e-12, r <= 0.999."""
    f = _mp_fn(sy.lab_frame_boost_ratio_expr(), (beta, v, U, eps, mass_fraction))
    b, vv, u, e, mf = _points(N_POINTS, 7, r_max=0.999)
    got = boost.lab_frame_boost_ratio(b, vv, u, e, mass_fraction=mf)
    with mp.workdps(50):
        for i in range(N_POINTS):
            want = f(_mp_rad(b[i]), mp.mpf(vv[i]), mp.mpf(u[i]), mp.mpf(e[i]), mp.mpf(mf[i]))
            assert want > 0
            assert abs(mp.mpf(float(got[i])) / want - 1) <= 1e-12


def test_lab_frame_boost_expr_zero_when_slow():
    f = sp.lambdify((beta, v, U, eps, mass_fraction), sy.lab_frame_boost_ratio_expr(), "math")
    for b, vv in [(0.3, 1.0), (1.0, 10.0), (1.5, 1.4)]:
        u = 20.0
        if vv <= u * math.cos(b):
            assert f(b, vv, u, 0.5, 1.0) == 0
            assert float(boost.lab_frame_boost_ratio(math.degrees(b), vv, u, 0.5)) == 0.0


def test_quadrature_of_sympy_piecewise_matches_numeric_exact():
    """<w_x'> - U_x from quad of the lambdified sympy Piecewise (free part included, so the
    full-turn cancellation is tested too) vs the numeric gain: abs <= 1e-10 v."""
    wpb = sp.lambdify((beta, v, U, eps, gamma), sy.lab_frame_post_bounce_vx(), "math")
    gb_e, gc_e = sy.lab_frame_sector_boundaries()
    fb, fc = (sp.lambdify((beta, v, U), x, "math") for x in (gb_e, gc_e))
    b, vv, u, e, _ = _points(45, 8, r_max=0.995)
    keep = (b >= 1e-3) & (b <= 90.0 - 1e-6)   # quad resolves the sector to ~1e-13 rad there
    b, vv, u, e = b[keep], vv[keep], u[keep], e[keep]
    assert b.size >= 40
    gain_num = boost.lab_frame_boost_ratio(b, vv, u, e) * u * np.sin(np.deg2rad(90.0 - b))
    for i in range(b.size):
        br = math.radians(b[i])
        pts = [fb(br, vv[i], u[i]), fc(br, vv[i], u[i])]
        val, _ = quad(lambda g, i=i, br=br: wpb(br, vv[i], u[i], e[i], g), 0.0, 2 * math.pi,
                      points=pts, epsabs=1e-13 * vv[i], epsrel=1e-13, limit=200)
        gain_quad = val / (2 * math.pi) - u[i] * math.cos(br)
        assert abs(gain_quad - gain_num[i]) <= 1e-10 * vv[i]
