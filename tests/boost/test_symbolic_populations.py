"""Symbolic (sympy) derivations vs the numeric code, at >= 200 random points each."""

import numpy as np
import pytest
import sympy as sp

import boost.symbolic
from boost.powerlaw import (
    fragment_count,
    mass_normalisation,
    population_boost_ratio,
    powerlaw_moment,
    speed_normalisation,
    truncated_power_integral,
)
from boost.runout import runout_increase
from boost.symbolic import populations as P
from boost.symbolic.populations import (
    D_E,
    K2,
    M2,
    A,
    C,
    E_kin,
    F,
    K,
    M,
    M_f,
    U,
    U_x,
    alpha,
    beta,
    c,
    d,
    eps,
    f_frag,
    g,
    gamma,
    k_d,
    m,
    mu,
    n,
    s,
)  # fmt: skip
from boost.two_clast import critical_slope_deg, two_clast

NPTS = 200
RTOL = 1e-12


def rel_diff(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.abs(a - b) / np.abs(b)


@pytest.fixture
def rng():
    return np.random.default_rng(2015)


def _population(rng, n_order):
    """Random population parameters with |s| >= 0.05 (away from the removable singularity)."""
    cc = 10.0 ** rng.uniform(-1, 1, NPTS)
    CC = cc * 10.0 ** rng.uniform(0.2, 4, NPTS)
    Kv, Av = rng.uniform(0.1, 10, NPTS), rng.uniform(0.1, 10, NPTS)
    gv = rng.uniform(-0.5, 1.0, NPTS)
    sv = rng.choice([-1, 1], NPTS) * rng.uniform(0.05, 1.5, NPTS)
    av = 1.0 - sv - n_order * gv
    return cc, CC, Kv, Av, av, gv


@pytest.mark.parametrize("order", [0, 1, 2])
def test_moment_expr_vs_numeric(rng, order):
    f = sp.lambdify((K, A, alpha, gamma, c, C), P.powerlaw_moment_expr().subs(n, order), "numpy")
    cc, CC, Kv, Av, av, gv = _population(rng, order)
    sym = f(Kv, Av, av, gv, cc, CC)
    num = powerlaw_moment(order, Kv, av, Av, gv, cc, CC)
    assert np.max(rel_diff(num, sym)) <= RTOL


def test_moment_s0_limit_vs_numeric(rng):
    lim = P.powerlaw_moment_s0_limit()
    assert sp.simplify(lim - K * A**n * sp.log(C / c)) == 0
    assert sp.simplify(P.powerlaw_moment_piecewise().args[1][0] - lim) == 0  # integrate agrees
    f = sp.lambdify((K, A, n, c, C), lim, "numpy")
    cc = 10.0 ** rng.uniform(-3, 3, NPTS)
    CC = cc * 10.0 ** rng.uniform(0.01, 18, NPTS)
    Kv, Av = rng.uniform(0.1, 10, NPTS), rng.uniform(0.1, 10, NPTS)
    for order, gv in ((0, 0.0), (1, 1.0), (2, 0.5)):  # alpha = 1 - n gamma exactly
        av = 1.0 - order * gv
        num = powerlaw_moment(order, Kv, av, Av, gv, cc, CC)
        assert np.max(rel_diff(num, f(Kv, Av, order, cc, CC))) <= RTOL


def test_kernel_expr_branches_vs_numeric(rng):
    J = P.powerlaw_kernel_expr()
    f_s = sp.lambdify((s, c, C), J.args[0][0], "numpy")
    f_0 = sp.lambdify((c, C), J.args[1][0], "numpy")
    cc = 10.0 ** rng.uniform(-1, 1, NPTS)
    CC = cc * 10.0 ** rng.uniform(0.2, 4, NPTS)
    sv = rng.choice([-1, 1], NPTS) * rng.uniform(0.05, 2, NPTS)
    assert np.max(rel_diff(truncated_power_integral(sv, cc, CC), f_s(sv, cc, CC))) <= RTOL
    assert np.max(rel_diff(truncated_power_integral(0.0, cc, CC), f_0(cc, CC))) <= RTOL


def test_fragment_count_expr_vs_numeric(rng):
    expr = P.fragment_count_expr()
    f = sp.lambdify((K, alpha, c, C), expr.args[0][0], "numpy")
    f0 = sp.lambdify((K, c, C), expr.args[1][0], "numpy")
    cc = 10.0 ** rng.uniform(-1, 1, NPTS)
    CC = cc * 10.0 ** rng.uniform(0.2, 4, NPTS)
    Kv = rng.uniform(0.1, 10, NPTS)
    av = rng.choice([-1, 1], NPTS) * rng.uniform(0.05, 2.5, NPTS)
    assert np.max(rel_diff(fragment_count(Kv, av, cc, CC), f(Kv, av, cc, CC))) <= RTOL
    assert np.max(rel_diff(fragment_count(Kv, 0.0, cc, CC), f0(Kv, cc, CC))) <= RTOL


def test_normalisation_exprs_vs_numeric(rng):
    fK = sp.lambdify((M_f, alpha, c, C), P.mass_normalisation_expr(), "numpy")
    fA = sp.lambdify((E_kin, K, alpha, gamma, c, C), P.speed_normalisation_expr(), "numpy")
    cc, CC, Kv, _, _, gv = _population(rng, 2)
    av = 1.0 - rng.choice([-1, 1], NPTS) * rng.uniform(0.05, 1.5, NPTS)  # 1 - alpha != 0
    gv = np.where(np.abs(1 - av - 2 * gv) < 0.05, gv + 0.1, gv)  # 1 - alpha - 2 gamma != 0
    Mf, E = 10.0 ** rng.uniform(0, 8, NPTS), 10.0 ** rng.uniform(0, 10, NPTS)
    assert np.max(rel_diff(mass_normalisation(Mf, av, cc, CC), fK(Mf, av, cc, CC))) <= RTOL
    num_A = speed_normalisation(E, Kv, av, gv, cc, CC)
    assert np.max(rel_diff(num_A, fA(E, Kv, av, gv, cc, CC))) <= RTOL


def test_population_boost_expr_vs_numeric(rng):
    f = sp.lambdify((eps, beta, M, U_x, K, A, alpha, gamma, c, C), P.population_boost_expr(),
                    "numpy")
    cc, CC, Kv, Av, av, gv = _population(rng, 1)
    bdeg = rng.uniform(1, 89, NPTS)
    ev, Mv, Uv = rng.uniform(0, 1, NPTS), 10.0 ** rng.uniform(0, 6, NPTS), rng.uniform(1, 50, NPTS)
    num = population_boost_ratio(bdeg, Uv, Mv, Kv, av, Av, gv, cc, CC, restitution=ev)
    sym = f(ev, np.radians(bdeg), Mv, Uv, Kv, Av, av, gv, cc, CC)
    assert np.max(rel_diff(num, sym)) <= RTOL


def test_two_clast_exprs_vs_numeric(rng):
    fK = sp.lambdify((beta, M, M2, U, f_frag), P.two_clast_K_expr(), "numpy")
    fR = sp.lambdify((K2, U, mu, g), P.two_clast_stretching_expr(), "numpy")
    ft2 = sp.lambdify((f_frag, M, U), P.two_clast_critical_tan2_expr(), "numpy")
    bdeg = rng.uniform(20, 85, NPTS)
    Mv = 10.0 ** rng.uniform(0, 6, NPTS)
    M2v = Mv * rng.uniform(0.01, 1, NPTS)
    Uv = rng.uniform(1, 50, NPTS)
    # fragmentation energy at most half the available energy: well above the critical angle
    fv = rng.uniform(0, 0.5, NPTS) * 0.5 * Mv * Uv**2 * np.tan(np.radians(bdeg)) ** 2
    muv, gv = rng.uniform(0.1, 1, NPTS), rng.uniform(1, 20, NPTS)
    r = two_clast(bdeg, Uv, Mv, M2v, fv, muv, gravity=gv)
    assert np.all(r.fragmented)
    K_sym = fK(np.radians(bdeg), Mv, M2v, Uv, fv)
    assert np.max(rel_diff(r.K, K_sym)) <= RTOL
    assert np.max(rel_diff(r.stretching, fR(K_sym, Uv, muv, gv))) <= RTOL
    tan_c = np.tan(np.radians(critical_slope_deg(Uv, Mv, fv)))
    ok = fv > 0
    assert np.max(rel_diff(tan_c[ok] ** 2, ft2(fv, Mv, Uv)[ok])) <= 1e-11


def test_runout_expr_vs_numeric(rng):
    expr = P.runout_increase_expr()
    assert sp.expand(expr - (F**2 + 2 * F)) == 0
    f = sp.lambdify(F, expr, "numpy")
    Fv = rng.uniform(0.01, 5, NPTS)
    assert np.max(rel_diff(runout_increase(Fv), f(Fv))) <= RTOL


def test_fractal_derivation():
    assert sp.simplify(P.fractal_dimension() - D_E * alpha) == 0
    slope = P.fractal_log_slope_expr()
    mm = k_d * d**D_E
    assert sp.simplify(slope - D_E * alpha / (1 - (mm / C) ** alpha)) == 0
    assert sp.simplify(P.fractal_dimension_number_density_reading() - D_E * (alpha - 1)) == 0


def test_cumulative_number_expr_vs_fragment_count(rng):
    f = sp.lambdify((K, alpha, k_d, D_E, C, d), P.cumulative_number_expr(), "numpy")
    Kv, kd = rng.uniform(0.1, 10, NPTS), rng.uniform(0.5, 2, NPTS)
    DE = rng.choice([2.0, 3.0], NPTS)
    av = rng.choice([-1, 1], NPTS) * rng.uniform(0.05, 2, NPTS)
    dv = rng.uniform(0.5, 2, NPTS)
    mm = kd * dv**DE
    CC = mm * 10.0 ** rng.uniform(0.2, 6, NPTS)
    num = fragment_count(Kv, av, mm, CC)  # N(>m) = integral_m^C f/m dm
    assert np.max(rel_diff(num, f(Kv, av, kd, DE, CC, dv))) <= RTOL


def test_symbols_and_exports():
    assert P.pop_symbols.alpha is alpha and P.pop_symbols.m is m
    for name in P.__all__:
        assert getattr(boost.symbolic, name) is getattr(P, name)
    assert "alpha" not in P.__all__  # symbols live in pop_symbols (see module docstring)
