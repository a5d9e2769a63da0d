"""Resolution extrapolation (dem.observables.convergence) on synthetic data with known q0, p."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dem.observables.convergence import extrapolate, fit_power_law, size_stats


@pytest.mark.parametrize("p", [0.5, 1.0, 1.5, 3.0])
@pytest.mark.parametrize("h", [(1.0, 0.5, 0.25), (0.9, 0.6, 0.4), (2.0, 1.3, 0.7)])
def test_three_sizes_recover_q0_and_order_exactly(p, h):
    h = np.array(h)
    q = 0.7 - 0.4 * h**p
    fit = fit_power_law(h, q)
    assert fit.q0 == pytest.approx(0.7, abs=1e-8)
    assert fit.p == pytest.approx(p, rel=1e-6)
    assert fit.c == pytest.approx(-0.4, rel=1e-6)
    assert fit.dof == 0 and not fit.p_at_bound


def test_three_sizes_in_a_constant_ratio_give_richardsons_order():
    h = np.array([1.0, 0.5, 0.25])
    q = np.array([1.31, 1.12, 1.05])  # any three monotone, converging values
    r = 2.0
    p = math.log((q[0] - q[1]) / (q[1] - q[2])) / math.log(r)
    q0 = q[2] - (q[1] - q[2]) / (r**p - 1)
    fit = fit_power_law(h, q)
    assert fit.p == pytest.approx(p, rel=1e-7) and fit.q0 == pytest.approx(q0, rel=1e-9)


def test_more_sizes_least_squares_and_fixed_order():
    h = np.array([1.0, 0.8, 0.6, 0.45, 0.3])
    q = 2.0 + 0.8 * h**1.7
    fit = fit_power_law(h, q)
    assert fit.q0 == pytest.approx(2.0, abs=1e-8) and fit.p == pytest.approx(1.7, rel=1e-6)
    assert fit.dof == 2 and fit.chi2 < 1e-18
    lin = fit_power_law(h, 5.0 - h, p=1.0)
    assert lin.q0 == pytest.approx(5.0, abs=1e-12) and lin.p_fixed and lin.dof == 3
    # the fixed-order fit is ordinary least squares on [1, h^p]
    a = np.stack([np.ones_like(h), h**1.0], axis=1)
    q0_ls = np.linalg.lstsq(a, q, rcond=None)[0][0]
    assert fit_power_law(h, q, p=1.0).q0 == pytest.approx(q0_ls, rel=1e-12)


def test_weights_follow_the_standard_errors():
    h = np.array([1.0, 0.75, 0.5, 0.35])
    q = 1.0 + 0.5 * h
    q_bad = q.copy()
    q_bad[0] += 0.3  # off, but declared very uncertain
    sigma = np.array([100.0, 1e-3, 1e-3, 1e-3])
    assert fit_power_law(h, q_bad, sigma, p=1.0).q0 == pytest.approx(1.0, abs=1e-6)
    assert abs(fit_power_law(h, q_bad, p=1.0).q0 - 1.0) > 0.05  # unweighted: pulled away


def test_size_stats():
    vals = [[1.0, 2.0, 4.0], [3.0, 3.5]]
    s = size_stats([1.0, 0.5], vals)
    assert s.mean.tolist() == [7 / 3, 3.25]
    assert s.std[0] == pytest.approx(np.std(vals[0], ddof=1))
    assert s.sem[1] == pytest.approx(np.std(vals[1], ddof=1) / math.sqrt(2))
    assert s.n.tolist() == [3, 2]


def test_bootstrap_matches_the_linear_fits_standard_error_for_a_fixed_order():
    """With p fixed the estimator of q0 is linear in the means: its standard error is exact,
    (AᵀWA)⁻¹₀₀^½ with W = 1/sem², and the bootstrap must reproduce it."""
    rng = np.random.default_rng(5)
    h = np.array([1.0, 0.7, 0.5, 0.35])
    vals = [3.0 + 2.0 * x + 0.05 * rng.standard_normal(4) for x in h]
    e = extrapolate(h, vals, p=1.0, n_boot=20000, seed=3)
    s = size_stats(h, vals)
    a = np.stack([np.ones_like(h), h], axis=1)
    cov = np.linalg.inv(a.T @ (a / s.sem[:, None] ** 2))
    assert e.u_stat / e.birge == pytest.approx(math.sqrt(cov[0, 0]), rel=0.03)
    chi2 = np.sum(((s.mean - a @ (cov @ a.T @ (s.mean / s.sem**2))) / s.sem) ** 2)
    assert e.birge == pytest.approx(max(1.0, math.sqrt(chi2 / 2)), rel=1e-9)
    assert e.u_model == pytest.approx(0.0, abs=1e-12)  # the fit is the p_ref fit


def test_model_uncertainty_is_the_difference_to_the_first_order_fit():
    h = np.array([1.0, 0.6, 0.35])
    vals = [[1.0 + 0.3 * x**2] for x in h]  # one seed: no statistical part
    e = extrapolate(h, vals)
    q0_lin = fit_power_law(h, [v[0] for v in vals], p=1.0).q0
    assert e.q0 == pytest.approx(1.0, abs=1e-8) and e.fit.p == pytest.approx(2.0, rel=1e-6)
    assert e.u_stat == 0.0 and e.u_model == pytest.approx(abs(1.0 - q0_lin), rel=1e-9)
    assert e.uncertainty == pytest.approx(e.u_model)


def test_combined_uncertainty_covers_the_true_value():
    """200 synthetic studies (3 sizes x 3 seeds, p = 1.5): |q0_hat - q0| <= u for about the
    share a standard uncertainty covers (the model term only widens it)."""
    rng = np.random.default_rng(11)
    h = np.array([1.0, 0.75, 0.5])
    hits_stat = hits = 0
    n = 200
    for i in range(n):
        vals = [0.6 + 0.3 * x**1.5 + 0.004 * rng.standard_normal(3) for x in h]
        e = extrapolate(h, vals, n_boot=1000, seed=i)
        err = abs(e.q0 - 0.6)
        hits_stat += err <= e.u_stat
        hits += err <= e.uncertainty
        assert e.interval95[0] <= e.q0 <= e.interval95[1] or e.fit.p_at_bound
    assert 0.5 <= hits_stat / n <= 0.9, hits_stat
    assert hits / n >= hits_stat / n and hits / n >= 0.75, hits


def test_non_converging_values_flag_the_order_at_its_bound():
    fit = fit_power_law([1.0, 0.5, 0.25], [1.0, 1.2, 1.0])  # up, then down: no power law
    assert fit.p_at_bound


@pytest.mark.parametrize("call, message", [
    (lambda: fit_power_law([1.0, 0.5], [1.0, 2.0]), "need at least 3 disk sizes"),
    (lambda: fit_power_law([1.0, -0.5, 0.2], [1.0, 2.0, 3.0]), "must be finite and > 0"),
    (lambda: fit_power_law([1.0, 0.5, 0.5], [1.0, 2.0, 3.0]), "must be distinct"),
    (lambda: fit_power_law([1.0, 0.5, 0.2], [1.0, np.nan, 3.0]), "need one finite value"),
    (lambda: fit_power_law([1.0, 0.5, 0.2], [1.0, 2.0, 3.0], p=0.0), "p = 0.0"),
    (lambda: fit_power_law([1.0, 0.5, 0.2], [1, 2, 3], sigma=[1, -1, 1]), "sigma ="),
    (lambda: fit_power_law([1.0, 0.5, 0.2], [1, 2, 3], p_bounds=(2.0, 1.0)), "p_bounds"),
    (lambda: size_stats([1.0, 0.5], [[1.0]]), "values has 1 rows for 2 disk sizes"),
    (lambda: size_stats([1.0], [[]]), "values[0] = []"),
    (lambda: extrapolate([1.0, 0.5, 0.2], [[1.0]] * 3, n_boot=10), "n_boot = 10"),
])
def test_bad_input_is_refused_in_one_line(call, message):
    with pytest.raises(ValueError) as err:
        call()
    assert message in str(err.value) and "\n" not in str(err.value)


def test_a_fit_worse_than_its_errors_widens_the_statistical_uncertainty():
    """χ²/dof > 1: the bootstrap's standard error times the Birge ratio √(χ²/dof)."""
    rng = np.random.default_rng(2)
    h = np.array([1.0, 0.7, 0.5, 0.35])
    wiggle = np.array([0.05, -0.05, 0.05, -0.05])  # off the model, far beyond the noise
    vals = [3.0 + 2.0 * x + d + 0.01 * rng.standard_normal(3) for x, d in zip(h, wiggle, strict=True)]
    e = extrapolate(h, vals, p=1.0, n_boot=20000, seed=1)
    s = size_stats(h, vals)
    a = np.stack([np.ones_like(h), h], axis=1)
    cov = np.linalg.inv(a.T @ (a / s.sem[:, None] ** 2))
    chi2 = np.sum(((s.mean - a @ (cov @ a.T @ (s.mean / s.sem**2))) / s.sem) ** 2)
    assert e.birge == pytest.approx(math.sqrt(chi2 / 2), rel=1e-9) and e.birge > 3
    assert e.u_stat == pytest.approx(e.birge * math.sqrt(cov[0, 0]), rel=0.03)
