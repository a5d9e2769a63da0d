"""Sympy derivations for power-law populations, the two-clast model, runout and the fractal
dimension (De Blasio & Crosta 2015, SI Texts S3, S5, S6; docs/model.md#two-clast to #runout).

Every function *derives* its result (``sympy.integrate``, ``sympy.solve``, ``sympy.limit``) and
returns a sympy expression in the module's symbols; the numeric modules are tested against the
lambdified expressions.

The symbols are module attributes (``boost.symbolic.populations.alpha`` ...) and are collected
in the namespace :data:`pop_symbols`.  Only the functions and ``pop_symbols`` are listed in
``__all__`` so that ``from boost.symbolic import *`` does not clobber same-named symbols of
:mod:`boost.symbolic.sectors` (``beta``, ``M`` ...), which may carry other assumptions.

Fractal dimension: result of the derivation
-------------------------------------------
With ``f(m) = K m**(-alpha)`` the **mass** per unit fragment mass, the number density is
``f/m`` and ``N(>m) = integral_m^C K m'**(-alpha-1) dm' = K (m**(-alpha) - C**(-alpha))/alpha``.
With ``m = k d**D_E`` the local log-slope is

``-d ln N / d ln d = D_E alpha / (1 - (m/C)**alpha)``,

which tends to ``D_E alpha`` for ``alpha > 0`` and ``m << C`` (:func:`fractal_dimension`):
The line ``D = D_E alpha`` of docs/model.md#fractal-dimension is **confirmed**, with three
qualifications the line does not state: (i) it holds only for ``alpha > 0`` (for ``alpha <= 0`` the
count is dominated by the upper cut-off, ``N(>d)`` is not a power law of ``d``; at ``alpha = 0`` it is logarithmic,
``K ln(C/m)``); (ii) the finite cut-off ``C`` steepens the law near the largest fragments;
(iii) it depends on reading ``f`` as a *mass* density -- read as a *number* density the same
derivation gives ``D = D_E (alpha - 1)`` (:func:`fractal_dimension_number_density_reading`).
Consistency check: the cumulative mass ``M(<d) ~ d**(D_E (1 - alpha)) = d**(D_E - D)``, the
classic Turcotte relation ``M(<r) ~ r**(3 - D)``.
"""

from __future__ import annotations

from types import SimpleNamespace

import sympy as sp

__all__ = [
    "pop_symbols",
    "powerlaw_moment_expr",
    "powerlaw_moment_piecewise",
    "powerlaw_moment_s0_limit",
    "powerlaw_kernel_expr",
    "fragment_count_expr",
    "mass_normalisation_expr",
    "speed_normalisation_expr",
    "population_boost_expr",
    "two_clast_K_expr",
    "two_clast_stretching_expr",
    "two_clast_critical_tan2_expr",
    "runout_increase_expr",
    "cumulative_number_expr",
    "fractal_log_slope_expr",
    "fractal_dimension",
    "fractal_dimension_number_density_reading",
]

# --- symbols ---------------------------------------------------------------------------------
m, c, C, K, A = sp.symbols("m c C K A", positive=True)
alpha, gamma, n, s = sp.symbols("alpha gamma n s", real=True)
M, M2, U, f_frag, mu, g, M_f, E_kin = sp.symbols("M M_2 U f mu g M_f E_kin", positive=True)
beta = sp.Symbol("beta", positive=True)  # slope angle, radians, 0 < beta < pi/2
K2 = sp.Symbol("K_2", real=True)  # unknown of the two-clast energy balance (the SI's K)
eps = sp.Symbol("epsilon", nonnegative=True)  # restitution
U_x, R, dR, dU, F = sp.symbols("U_x R Delta_R Delta_U F", real=True)
d, k_d, D_E = sp.symbols("d k_d D_E", positive=True)

pop_symbols = SimpleNamespace(
    m=m, c=c, C=C, K=K, A=A, alpha=alpha, gamma=gamma, n=n, s=s,
    M=M, M2=M2, U=U, f=f_frag, mu=mu, g=g, M_f=M_f, E_kin=E_kin, beta=beta, K2=K2,
    epsilon=eps, U_x=U_x, R=R, dR=dR, dU=dU, F=F, d=d, k_d=k_d, D_E=D_E,
)  # fmt: skip


def _integrand(order: sp.Expr = n) -> sp.Expr:
    raw = K * m ** (-alpha) * (A * m ** (-gamma)) ** order
    return sp.powsimp(sp.expand_power_base(raw, force=True), force=True)


def powerlaw_moment_piecewise() -> sp.Piecewise:
    """``I_n = integral_c^C K m**-alpha (A m**-gamma)**n dm`` as sympy integrates it.

    Returns
    -------
    sympy.Piecewise
        ``K A**n (C**s - c**s)/s`` for ``alpha + n gamma != 1`` and ``K A**n ln(C/c)``
        otherwise, with ``s = 1 - alpha - n gamma``.

    Examples
    --------
    >>> powerlaw_moment_piecewise().args[1][0]
    A**n*K*log(C) - A**n*K*log(c)
    """
    return sp.integrate(_integrand(), (m, c, C))


def powerlaw_moment_expr() -> sp.Expr:
    """The ``s != 0`` branch of :func:`powerlaw_moment_piecewise` (SI 11-13).

    Returns
    -------
    sympy.Expr
        ``K A**n (C**s - c**s)/s``, in ``alpha, gamma, n``.

    Examples
    --------
    >>> sp.simplify(powerlaw_moment_expr().subs({n: 0, alpha: 0}) - (C - c) * K)
    0
    """
    return powerlaw_moment_piecewise().args[0][0]


def powerlaw_moment_s0_limit() -> sp.Expr:
    """Limit of the ``s != 0`` branch as ``s = 1 - alpha - n gamma -> 0`` (``sympy.limit``).

    Returns
    -------
    sympy.Expr
        ``K A**n ln(C/c)`` -- the case the SI does not state.

    Examples
    --------
    >>> sp.simplify(powerlaw_moment_s0_limit() - K * A**n * sp.log(C / c))
    0
    """
    branch = powerlaw_moment_expr().subs(alpha, 1 - n * gamma - s)
    return sp.limit(branch, s, 0)


def powerlaw_kernel_expr() -> sp.Piecewise:
    """Kernel ``J(s) = integral_c^C m**(s-1) dm`` (what :func:`boost.powerlaw.truncated_power_integral` evaluates).

    Returns
    -------
    sympy.Piecewise
        ``(C**s - c**s)/s`` for ``s != 0``, ``ln C - ln c`` at ``s = 0``.

    Examples
    --------
    >>> powerlaw_kernel_expr().args[0][0]
    C**s/s - c**s/s
    """
    return sp.integrate(m ** (s - 1), (m, c, C))


def fragment_count_expr() -> sp.Piecewise:
    """Number of fragments ``N = integral_c^C f(m)/m dm`` (``f`` is a mass density).

    Returns
    -------
    sympy.Piecewise
        ``K (C**-alpha - c**-alpha)/(-alpha)``, and ``K ln(C/c)`` at ``alpha = 0``.

    Examples
    --------
    >>> sp.simplify(fragment_count_expr().args[0][0].subs(alpha, 1) - K * (1 / c - 1 / C))
    0
    """
    return sp.integrate(sp.powsimp(K * m ** (-alpha) / m), (m, c, C))


def mass_normalisation_expr() -> sp.Expr:
    """``K`` from ``I_0 = M_f`` (``sympy.solve``; ``s = 1 - alpha != 0`` branch).

    Returns
    -------
    sympy.Expr
        ``K = M_f (1 - alpha)/(C**(1-alpha) - c**(1-alpha))``.

    Examples
    --------
    >>> sp.simplify(mass_normalisation_expr().subs(alpha, 0) - M_f / (C - c))
    0
    """
    I0 = powerlaw_moment_expr().subs(n, 0)
    (sol,) = sp.solve(sp.Eq(I0, M_f), K)
    return sol


def speed_normalisation_expr() -> sp.Expr:
    """``A`` from ``I_2 / 2 = E_kin`` (positive root, ``s = 1 - alpha - 2 gamma != 0``).

    Returns
    -------
    sympy.Expr
        ``A = sqrt(2 E_kin s / (K (C**s - c**s)))``.

    Examples
    --------
    >>> e = speed_normalisation_expr().subs({alpha: 0, gamma: 0, K: 1, c: 1, C: 2, E_kin: 50})
    >>> sp.simplify(e)
    10
    """
    I2 = powerlaw_moment_expr().subs(n, 2)
    sols = sp.solve(sp.Eq(I2 / 2, E_kin), A)
    (pos,) = [x for x in sols if x.subs({alpha: 0, gamma: 0, c: 1, C: 2, K: 1, E_kin: 1}) > 0]
    return pos


def population_boost_expr() -> sp.Expr:
    """Population boost ``F = (1 + eps) sin b (1 + sin b) I_1 / (2 pi M U_x)`` (docs/model.md#power-law-populations).

    Returns
    -------
    sympy.Expr
        In ``epsilon, beta, M, U_x`` and the population symbols (``s != 0`` branch of ``I_1``).

    Examples
    --------
    >>> population_boost_expr().has(sp.sin(beta))
    True
    """
    I1 = powerlaw_moment_expr().subs(n, 1)
    return (1 + eps) * sp.sin(beta) * (1 + sp.sin(beta)) * I1 / (2 * sp.pi * M * U_x)


def two_clast_K_expr() -> sp.Expr:
    """Solve ``1/2 M2 (K U)**2 = 1/2 M U**2 tan(b)**2 - f`` for ``K`` (positive root, SI 5).

    Returns
    -------
    sympy.Expr
        ``K = sqrt((M/M2)(tan(b)**2 - 2 f/(M U**2)))`` (real above the critical angle).

    Examples
    --------
    >>> e = two_clast_K_expr()
    >>> sp.simplify(e**2 - (M / M2) * (sp.tan(beta)**2 - 2 * f_frag / (M * U**2)))
    0
    """
    balance = sp.Eq(sp.Rational(1, 2) * M2 * (K2 * U) ** 2,
                    sp.Rational(1, 2) * M * U**2 * sp.tan(beta) ** 2 - f_frag)
    sols = sp.solve(balance, K2)
    probe = {M: 2, M2: 1, U: 1, f_frag: 0, beta: sp.pi / 4}
    (pos,) = [x for x in sols if x.subs(probe) > 0]
    return pos


def two_clast_stretching_expr() -> sp.Expr:
    """Deposit stretching ``R2 - R1`` with ``R_i = U_i**2/(2 mu g)``, ``U_1 = U``, ``U_2 = U(1+K)``.

    Returns
    -------
    sympy.Expr
        ``U**2 (K**2 + 2K)/(2 mu g)`` in the symbol ``K_2`` for ``K`` (SI 4).

    Examples
    --------
    >>> sp.simplify(two_clast_stretching_expr() - U**2 * (K2**2 + 2 * K2) / (2 * mu * g))
    0
    """
    R1 = U**2 / (2 * mu * g)
    R2 = (U * (1 + K2)) ** 2 / (2 * mu * g)
    return sp.factor(sp.expand(R2 - R1))


def two_clast_critical_tan2_expr() -> sp.Expr:
    """``tan(b_c)**2`` at which the excess energy of the two-clast balance vanishes.

    Returns
    -------
    sympy.Expr
        ``2 f/(M U**2)``.

    Examples
    --------
    >>> two_clast_critical_tan2_expr()
    2*f/(M*U**2)
    """
    t2 = sp.Symbol("t2", positive=True)
    excess = (two_clast_K_expr() ** 2).subs(sp.tan(beta) ** 2, t2)
    (sol,) = sp.solve(sp.Eq(excess, 0), t2)
    return sol


def runout_increase_expr() -> sp.Expr:
    """``Delta R / R`` from ``mu g R = U_x**2/2`` and ``mu g (R + Delta R) = (U_x + Delta U)**2/2``.

    Returns
    -------
    sympy.Expr
        ``F**2 + 2F`` with ``F = Delta U / U_x`` (SI 16).

    Examples
    --------
    >>> runout_increase_expr()
    F**2 + 2*F
    """
    R0 = sp.solve(sp.Eq(mu * g * R, U_x**2 / 2), R)[0]
    dR_sol = sp.solve(sp.Eq(mu * g * (R0 + dR), (U_x + dU) ** 2 / 2), dR)[0]
    ratio = sp.simplify(dR_sol / R0)
    return sp.expand(ratio.subs(dU, F * U_x))


def cumulative_number_expr() -> sp.Expr:
    """``N(>d)`` for mass density ``K m**-alpha`` on ``[c, C]`` and ``m = k_d d**D_E``.

    Number density ``f/m``; ``N(>m) = integral_m^C f(m')/m' dm'`` (``alpha != 0`` branch).

    Returns
    -------
    sympy.Expr
        ``K ((k_d d**D_E)**-alpha - C**-alpha)/alpha``.

    Examples
    --------
    >>> e = cumulative_number_expr().subs({K: 1, alpha: 1, k_d: 1, D_E: 3, C: 8})
    >>> sp.simplify(e - (d**-3 - sp.Rational(1, 8)))
    0
    """
    mp_ = sp.Symbol("m_prime", positive=True)
    N_m = sp.integrate(K * mp_ ** (-alpha) / mp_, (mp_, m, C))
    branch = N_m.args[0][0] if isinstance(N_m, sp.Piecewise) else N_m
    return sp.simplify(branch.subs(m, k_d * d**D_E))


def fractal_log_slope_expr() -> sp.Expr:
    """Local exponent ``-d ln N(>d) / d ln d`` of :func:`cumulative_number_expr`.

    Returns
    -------
    sympy.Expr
        ``D_E alpha / (1 - (m/C)**alpha)`` with ``m = k_d d**D_E``.

    Examples
    --------
    >>> e = fractal_log_slope_expr().subs({alpha: 1, D_E: 3, k_d: 1, C: 8, d: 1})
    >>> sp.nsimplify(e)
    24/7
    """
    N = cumulative_number_expr()
    return sp.simplify(-sp.diff(sp.log(N), d) * d)


def fractal_dimension() -> sp.Expr:
    """Fractal dimension ``D`` of ``N(>d) ~ d**-D``: the log-slope for ``C -> oo`` (``alpha > 0``).

    Returns
    -------
    sympy.Expr
        ``D_E alpha`` -- ``D = D_E alpha`` (docs/model.md#fractal-dimension) confirmed (module
        docstring for the conditions).

    Examples
    --------
    >>> fractal_dimension()
    D_E*alpha
    """
    a_pos = sp.Symbol("alpha_pos", positive=True)
    slope = fractal_log_slope_expr().subs(alpha, a_pos)
    return sp.limit(slope, C, sp.oo).subs(a_pos, alpha)


def fractal_dimension_number_density_reading() -> sp.Expr:
    """``D`` if ``K m**-alpha`` were read as a *number* density (for contrast; ``alpha > 1``).

    Returns
    -------
    sympy.Expr
        ``D_E (alpha - 1)``.

    Examples
    --------
    >>> sp.factor(fractal_dimension_number_density_reading())
    D_E*(alpha - 1)
    """
    a_big = sp.Symbol("alpha_big", positive=True)
    mp_ = sp.Symbol("m_prime", positive=True)
    N_m = sp.integrate(K * mp_ ** (-(a_big + 1)), (mp_, m, sp.oo))  # converges for alpha > 0
    N_d = N_m.subs(m, k_d * d**D_E).subs(a_big, alpha - 1)
    return sp.simplify(-sp.diff(sp.log(N_d), d) * d)
