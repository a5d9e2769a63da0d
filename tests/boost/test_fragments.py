"""Fragment size statistics: parameter recovery from synthetic samples, errors, F_D."""

import numpy as np
import pytest

from boost.fragments import (
    FractalFit,
    WeibullFit,
    fit_fractal,
    fit_weibull,
    fragmentation_degree,
    weibull_mass_fraction,
)
from boost.powerlaw import sample_fragment_masses


@pytest.mark.parametrize("nu, d_c", [(0.8, 0.05), (1.5, 2.0), (3.0, 10.0)])
def test_weibull_mle_recovers_parameters_number_weighted(nu, d_c):
    d = d_c * np.random.default_rng(int(nu * 10)).weibull(nu, 3000)
    fit = fit_weibull(d, masses=np.ones_like(d))
    assert isinstance(fit, WeibullFit) and fit.n == 3000 and fit.method == "mle"
    assert abs(fit.nu - nu) < 4 * fit.nu_stderr
    assert abs(fit.d_c - d_c) < 4 * fit.d_c_stderr
    assert fit.r_squared > 0.99
    # the standard error is of the Fisher-information size (nu: about 0.78 nu / sqrt(n))
    assert fit.nu_stderr == pytest.approx(0.78 * nu / np.sqrt(3000), rel=0.15)


def test_weibull_mle_with_unequal_masses():
    # masses independent of size: the mass fraction is the same Weibull; sandwich errors widen
    rng = np.random.default_rng(4)
    d = 1.5 * rng.weibull(1.2, 4000)
    w = rng.exponential(1.0, 4000) ** 3
    fit = fit_weibull(d, masses=w)
    assert abs(fit.nu - 1.2) < 4 * fit.nu_stderr
    assert abs(fit.d_c - 1.5) < 4 * fit.d_c_stderr
    equal = fit_weibull(d, masses=np.ones_like(d))
    assert fit.nu_stderr > equal.nu_stderr


def test_weibull_stderr_coverage():
    # the MLE standard errors are honest: ~95 % of 2-sigma intervals cover the truth
    rng = np.random.default_rng(99)
    hits_nu = hits_dc = 0
    reps = 200
    for _ in range(reps):
        d = 3.0 * rng.weibull(2.0, 200)
        fit = fit_weibull(d, masses=np.ones_like(d))
        hits_nu += abs(fit.nu - 2.0) < 2 * fit.nu_stderr
        hits_dc += abs(fit.d_c - 3.0) < 2 * fit.d_c_stderr
    assert 0.89 < hits_nu / reps < 0.995
    assert 0.89 < hits_dc / reps < 0.995


def test_weibull_default_masses_are_volumes():
    d = np.random.default_rng(8).weibull(1.3, 500) + 0.01
    a = fit_weibull(d)
    b = fit_weibull(d, masses=d**3)
    assert (a.d_c, a.nu) == pytest.approx((b.d_c, b.nu), rel=1e-12)
    c2 = fit_weibull(d, dimension=2)
    e2 = fit_weibull(d, masses=d**2)
    assert (c2.d_c, c2.nu) == pytest.approx((e2.d_c, e2.nu), rel=1e-12)


def test_weibull_lsq_method():
    d = 2.0 * np.random.default_rng(21).weibull(1.5, 3000)
    fit = fit_weibull(d, masses=np.ones_like(d), method="lsq")
    assert fit.method == "lsq"
    assert fit.nu == pytest.approx(1.5, rel=0.06)
    assert fit.d_c == pytest.approx(2.0, rel=0.04)
    assert fit.r_squared > 0.999


def test_weibull_mass_fraction_values():
    assert weibull_mass_fraction(0.0, 1.0, 2.0) == 0.0
    assert weibull_mass_fraction(1.0, 1.0, 2.0) == pytest.approx(1 - np.exp(-1), rel=1e-15)


def test_fractal_fit_pareto_sample():
    D, dmin, n = 2.5, 0.1, 20000
    d = dmin * (1.0 + np.random.default_rng(6).pareto(D, n))
    lin = fit_fractal(d)
    assert isinstance(lin, FractalFit) and lin.method == "linregress" and lin.n == n
    assert lin.D == pytest.approx(D, rel=0.05)
    assert lin.r_squared > 0.98
    mle = fit_fractal(d, method="mle")
    assert abs(mle.D - D) < 4 * mle.D_stderr
    assert mle.C == pytest.approx(n * dmin**D, rel=0.1)


def test_fractal_dimension_of_sampled_power_law_population():
    # boost.powerlaw population, m ~ d^3, alpha = 0.8 (mass density): D = D_E alpha = 2.4
    alpha = 0.8
    m = sample_fragment_masses(20000, alpha, 1.0, 1e15, rng=10)
    d = m ** (1.0 / 3.0)
    fit = fit_fractal(d, method="mle")
    assert abs(fit.D - 3 * alpha) < 4 * fit.D_stderr


def test_exact_power_law_sizes():
    # sizes placed exactly at N(>=d_i) = i for N = C d^-D: linregress is exact
    D, C = 1.7, 50.0
    i = np.arange(1, 40)
    d = (C / i) ** (1 / D)
    fit = fit_fractal(d)
    assert fit.D == pytest.approx(D, rel=1e-12)
    assert fit.C == pytest.approx(C, rel=1e-10)
    assert fit.r_squared == pytest.approx(1.0, abs=1e-12)


def test_fragmentation_degree():
    assert fragmentation_degree(1000.0, 250.0) == 4.0
    assert fragmentation_degree(1.0, 1.0) == 1.0
    assert fragmentation_degree(np.array([10.0, 20.0]), 2.0).tolist() == [5.0, 10.0]


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: fit_weibull([1.0, 2.0]), "at least 3"),
        (lambda: fit_fractal([1.0, 2.0]), "at least 3"),
        (lambda: fit_weibull([1.0, 0.0, 2.0]), "sizes"),
        (lambda: fit_fractal([1.0, -1.0, 2.0]), "sizes"),
        (lambda: fit_fractal([1.0, np.nan, 2.0]), "sizes"),
        (lambda: fit_fractal([2.0, 2.0, 2.0]), "equal"),
        (lambda: fit_weibull(np.ones((3, 2))), "1-D"),
        (lambda: fit_weibull([1.0, 2.0, 3.0], masses=[1.0, 2.0]), "masses"),
        (lambda: fit_weibull([1.0, 2.0, 3.0], masses=[1.0, -2.0, 1.0]), "masses"),
        (lambda: fit_weibull([1.0, 2.0, 3.0], dimension=4), "dimension"),
        (lambda: fit_weibull([1.0, 2.0, 3.0], method="ls"), "method"),
        (lambda: fit_fractal([1.0, 2.0, 3.0], method="ls"), "method"),
        (lambda: fragmentation_degree(1.0, 2.0), "largest_fragment_mass"),
        (lambda: fragmentation_degree(0.0, 0.0), "total_mass"),
        (lambda: weibull_mass_fraction(1.0, 0.0, 1.0), "d_c"),
    ],
)
def test_bad_inputs(call, match):
    with pytest.raises(ValueError, match=match):
        call()
