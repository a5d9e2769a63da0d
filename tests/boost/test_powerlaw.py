"""Power-law moments: stability vs mpmath, continuity through s = 0, sampling, normalisation."""

import warnings

import mpmath as mp
import numpy as np
import pytest
from scipy import integrate, stats

from boost.powerlaw import (
    fragment_count,
    fragment_mass_cdf,
    mass_normalisation,
    population_boost_ratio,
    powerlaw_moment,
    sample_fragment_masses,
    speed_normalisation,
    truncated_power_integral,
)

S_GRID = [0.0] + [sign * v for v in (1e-16, 1e-12, 1e-8, 1e-4, 0.5) for sign in (1, -1)]
RATIOS = [10.0, 1e6, 1e18]
M_MINS = [1.0, 1e-3, 37.0]


def mp_kernel(s, c, C):
    """(C^s - c^s)/s at 50 digits from the exact binary values of the float inputs."""
    with mp.workdps(50):
        s, c, C = mp.mpf(s), mp.mpf(c), mp.mpf(C)
        L = mp.log(C / c)
        return L if s == 0 else c**s * mp.expm1(s * L) / s


def rel(a, b):
    with mp.workdps(50):
        return float(abs((mp.mpf(a) - b) / b))


@pytest.mark.parametrize("ratio", RATIOS)
@pytest.mark.parametrize("c", M_MINS)
def test_kernel_matches_mpmath_on_grid(c, ratio):
    C = c * ratio
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for s in S_GRID:
            assert rel(truncated_power_integral(s, c, C), mp_kernel(s, c, C)) <= 1e-12, s


@pytest.mark.parametrize("ratio", RATIOS)
@pytest.mark.parametrize("s_target", S_GRID)
def test_moment_matches_mpmath_on_grid(s_target, ratio):
    c, C = 2.0, 2.0 * ratio
    K, A = 3.5, 1.7
    cases = [(0.0, 1.0 - s_target, 0.0), (2.0, 0.5 - s_target, 0.25), (1.0, -s_target, 1.0)]
    for n, alpha, gamma in cases:
        got = powerlaw_moment(n, K, alpha, A, gamma, c, C)
        with mp.workdps(50):
            s = 1 - mp.mpf(alpha) - mp.mpf(n) * mp.mpf(gamma)
            ref = mp.mpf(K) * mp.mpf(A) ** int(n) * mp_kernel(s, c, C)
        assert rel(got, ref) <= 1e-12, (n, alpha, gamma)


def test_kernel_wide_random_points_vs_mpmath():
    rng = np.random.default_rng(11)
    s = rng.uniform(-3, 3, 200) * 10.0 ** rng.uniform(-18, 0, 200)
    c = 10.0 ** rng.uniform(-6, 6, 200)
    C = c * 10.0 ** rng.uniform(0.01, 18, 200)
    got = truncated_power_integral(s, c, C)
    for gi, si, ci, Ci in zip(got, s, c, C, strict=True):
        assert rel(gi, mp_kernel(si, ci, Ci)) <= 1e-12


@pytest.mark.parametrize("ratio", RATIOS)
def test_continuous_through_zero(ratio):
    c, C = 1.0, ratio
    J0 = truncated_power_integral(0.0, c, C)
    assert J0 == pytest.approx(np.log(ratio), rel=1e-15)
    for s in (1e-16, -1e-16, 1e-300, -1e-300):
        assert abs(truncated_power_integral(s, c, C) / J0 - 1.0) <= 1e-14
    # a fine grid straddling 0: monotone (dJ/ds > 0 for c >= 1) and matching mpmath -- no jump
    s = np.arange(-50, 51) * 1e-14
    J = truncated_power_integral(s, c, C)
    assert np.all(np.diff(J) > 0)
    for si, Ji in zip(s[::10], J[::10], strict=True):
        assert rel(Ji, mp_kernel(si, c, C)) <= 1e-14


def test_no_warnings_extreme_arguments():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        v = truncated_power_integral([-30.0, -1e-20, 0.0, 1e-20, 15.0], 1e-6, 1e12)
    assert np.all(np.isfinite(v)) and np.all(v > 0)
    # ratio close to 1: ln(C/c) via log1p
    assert truncated_power_integral(0.0, 1.0, 1.0 + 1e-12) == pytest.approx(1e-12, rel=1e-4)


def test_broadcasting_and_scalar_type():
    out = powerlaw_moment(np.array([0, 1, 2])[:, None], 1.0, np.array([0.5, 1.0, 1.5]), 2.0,
                          0.5, 1.0, 100.0)
    assert out.shape == (3, 3)
    assert isinstance(powerlaw_moment(1, 1.0, 0.5, 1.0, 0.5, 1.0, 10.0), float)


def test_moment_against_quadrature():
    K, alpha, A, gamma, c, C = 2.0, 1.3, 4.0, 0.2, 0.5, 50.0
    for n in (0, 1, 2):
        ref, _ = integrate.quad(lambda m, n=n: K * m**-alpha * (A * m**-gamma) ** n, c, C,
                                epsabs=0, epsrel=1e-13, limit=200)
        assert powerlaw_moment(n, K, alpha, A, gamma, c, C) == pytest.approx(ref, rel=1e-11)


def test_fragment_count_against_quadrature_and_alpha0():
    K, c, C = 3.0, 1e-2, 1e3
    for alpha in (-0.5, 0.7, 1.0, 2.2):
        ref, _ = integrate.quad(lambda m, a=alpha: K * m ** (-a - 1.0), c, C, epsrel=1e-12,
                                limit=400, points=[1e-1, 1, 10, 100])
        assert fragment_count(K, alpha, c, C) == pytest.approx(ref, rel=1e-9)
    assert fragment_count(K, 0.0, c, C) == pytest.approx(K * np.log(C / c), rel=1e-15)


def test_normalisations_round_trip():
    Mf, E, c, C = 5e6, 2e8, 1e-2, 1e7
    for alpha, gamma in [(0.8, 0.1), (1.0, 0.0), (1.2, 0.1), (0.5, 0.25)]:
        K = mass_normalisation(Mf, alpha, c, C)
        assert powerlaw_moment(0, K, alpha, 1.0, gamma, c, C) == pytest.approx(Mf, rel=1e-13)
        A = speed_normalisation(E, K, alpha, gamma, c, C)
        assert 0.5 * powerlaw_moment(2, K, alpha, A, gamma, c, C) == pytest.approx(E, rel=1e-13)


def test_population_boost_single_speed_class_matches_sector_formula():
    # gamma = 0: every fragment at speed A; F = (M_f/M)(v/U_x)(1+e) sin b (1+sin b)/(2 pi)
    Mf, M, v, Ux, e = 300.0, 1000.0, 12.0, 7.0, 0.4
    for beta in (0.0, 30.0, 70.0, 90.0):
        K = mass_normalisation(Mf, 1.4, 1.0, 1e4)
        got = population_boost_ratio(beta, Ux, M, K, 1.4, v, 0.0, 1.0, 1e4, restitution=e)
        sb = np.sin(np.radians(beta))
        assert got == pytest.approx(Mf / M * v / Ux * (1 + e) * sb * (1 + sb) / (2 * np.pi),
                                    rel=1e-13, abs=1e-300)


# --- sampling -------------------------------------------------------------------------------
def _moment_ratio(p, k, c, C):
    """E[m^k] for density ~ m^(p-1) on [c, C]."""
    return truncated_power_integral(p + k, c, C) / truncated_power_integral(p, c, C)


@pytest.mark.parametrize("weight", ["number", "mass"])
@pytest.mark.parametrize("alpha", [-0.5, 0.0, 1e-10, -1e-10, 0.6, 1.0, 1 + 1e-10, 1 - 1e-10, 1.8])
def test_sampling_moments_and_ks(alpha, weight):
    c, C, n = 1.0, 1e3, 20000
    m = sample_fragment_masses(n, alpha, c, C, rng=12345, weight=weight)
    assert m.shape == (n,) and np.all((m >= c) & (m <= C))
    p = -alpha if weight == "number" else 1.0 - alpha
    for k in (0.5, 1.0):
        mean = _moment_ratio(p, k, c, C)
        var = _moment_ratio(p, 2 * k, c, C) - mean**2
        assert abs(np.mean(m**k) - mean) < 5 * np.sqrt(var / n)
    ks = stats.kstest(m, lambda x: fragment_mass_cdf(x, alpha, c, C, weight=weight))
    assert ks.pvalue > 1e-3


def test_sampling_continuous_in_alpha_near_special_points():
    for a0, weight in ((1.0, "mass"), (0.0, "number")):
        base = sample_fragment_masses(1000, a0, 1.0, 1e18, rng=7, weight=weight)
        for da in (1e-10, -1e-10):
            near = sample_fragment_masses(1000, a0 + da, 1.0, 1e18, rng=7, weight=weight)
            # t = ln(m/c) moves by O(da L^2): a smooth change, no jump
            assert np.max(np.abs(np.log(near / base))) < 1e-6


def test_sampling_log_uniform_is_exact():
    u = np.random.default_rng(3).random(50)
    m = sample_fragment_masses(50, 1.0, 1.0, 1e6, rng=3, weight="mass")
    np.testing.assert_allclose(m, 1e6**u, rtol=1e-13)


def test_sampled_population_reproduces_mass_density():
    # number-weighted draws: sum of m per log-bin should follow f(m) dm ~ m^(1-alpha) d ln m
    alpha, c, C, n = 0.5, 1.0, 1e4, 200000
    m = sample_fragment_masses(n, alpha, c, C, rng=5)
    edges = np.logspace(0, 4, 9)
    mass_in_bin, _ = np.histogram(m, bins=edges, weights=m)
    expected = [truncated_power_integral(1 - alpha, lo, hi) for lo, hi in
                zip(edges[:-1], edges[1:], strict=True)]
    expected = np.array(expected) / sum(expected) * m.sum()
    np.testing.assert_allclose(mass_in_bin, expected, rtol=0.05)


def test_cdf_endpoints():
    assert fragment_mass_cdf(1.0, 1.7, 1.0, 10.0) == 0.0
    assert fragment_mass_cdf(10.0, 1.7, 1.0, 10.0) == pytest.approx(1.0, rel=1e-15)
    assert fragment_mass_cdf([0.1, 100.0], 1.7, 1.0, 10.0).tolist() == pytest.approx([0, 1])


# --- bad inputs -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(m_min=0.0), "m_min"),
        (dict(m_min=-1.0), "m_min"),
        (dict(m_max=0.5), "m_max"),
        (dict(m_max=np.inf), "m_max"),
        (dict(K=0.0), "K"),
        (dict(A=-1.0), "A"),
        (dict(alpha=np.nan), "alpha"),
        (dict(n=np.inf), "n"),
    ],
)
def test_moment_bad_inputs(kwargs, name):
    args = dict(n=1, K=1.0, alpha=0.5, A=1.0, gamma=0.5, m_min=1.0, m_max=10.0) | kwargs
    with pytest.raises(ValueError, match=name):
        powerlaw_moment(**args)


def test_other_bad_inputs():
    with pytest.raises(ValueError, match="weight"):
        sample_fragment_masses(3, 1.0, 1.0, 2.0, weight="volume")
    with pytest.raises(ValueError, match="n must be"):
        sample_fragment_masses(-1, 1.0, 1.0, 2.0)
    with pytest.raises(ValueError, match="m_max / m_min"):
        truncated_power_integral(0.0, 1e-200, 1e200)
    with pytest.raises(ValueError, match="fragment_mass"):
        mass_normalisation(0.0, 1.0, 1.0, 2.0)
    with pytest.raises(ValueError, match="kinetic_energy"):
        speed_normalisation(-1.0, 1.0, 1.0, 0.0, 1.0, 2.0)
    with pytest.raises(ValueError, match="horizontal_speed"):
        population_boost_ratio(70, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 1.0, 2.0)
    with pytest.raises(ValueError, match="slope_deg"):
        population_boost_ratio(91, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 1.0, 2.0)
    with pytest.raises(ValueError, match="restitution"):
        population_boost_ratio(70, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 1.0, 2.0, restitution=1.5)


def mp_cdf(m, alpha, c, C, weight):
    """CDF (m**p - c**p)/(C**p - c**p) of the density ~ m**(p-1), at 50 digits."""
    with mp.workdps(50):
        m, a, c, C = (mp.mpf(float(x)) for x in (m, alpha, c, C))
        p = -a if weight == "number" else 1 - a
        m = min(max(m, c), C)
        if p == 0:
            return mp.log(m / c) / mp.log(C / c)
        return (m**p - c**p) / (C**p - c**p)


CDF_ALPHAS = [-200.0, -50.0, -20.5, -5.0, -1.0, -1e-9, 0.0, 1e-9, 1.0, 1.0 + 1e-9, 5.0, 20.0,
              50.0, 200.0]


@pytest.mark.parametrize("weight", ["number", "mass"])
@pytest.mark.parametrize("alpha", CDF_ALPHAS)
def test_cdf_matches_mpmath_large_exponents_wide_ranges(alpha, weight):
    """Finite, in [0, 1] and within 16 eps (1 + |p| L) relative of a 50-digit reference.

    |alpha| up to 200 and mass ranges C/c up to 1e12 (the former formula, a ratio of two
    power integrals, overflowed to inf/inf = NaN there).  ``16 eps |p| L`` is the conditioning of
    ``exp(p ln m)`` itself; no tolerance is looser than that.
    """
    p = -alpha if weight == "number" else 1.0 - alpha
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for c in (1e-6, 1.0, 1e3):
            for ratio in (1.0 + 1e-9, 10.0, 1e6, 1e12):
                C = c * ratio
                m = np.concatenate([[c, c * (1 + 1e-15), np.nextafter(C, 0.0), C],
                                    c * ratio ** np.linspace(0.0, 1.0, 9)])
                got = fragment_mass_cdf(m, alpha, c, C, weight=weight)
                assert np.all(np.isfinite(got)) and np.all((got >= 0) & (got <= 1))
                tol_rel = 16 * np.finfo(float).eps * (1 + abs(p) * np.log(ratio))
                for mi, gi in zip(m, got, strict=True):
                    ref = mp_cdf(mi, alpha, c, C, weight)
                    assert abs(mp.mpf(float(gi)) - ref) <= tol_rel * ref + 1e-300, (c, ratio, mi)


def test_cdf_extreme_exponents_finite_and_monotone():
    m = np.geomspace(1e-12, 1.0, 50)
    for alpha in (-1e300, -1e6, 1e6, 1e300):
        for weight in ("number", "mass"):
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                F = fragment_mass_cdf(m, alpha, 1e-12, 1.0, weight=weight)
            assert np.all(np.isfinite(F)) and np.all(np.diff(F) >= 0)
            assert F[0] == 0.0 and F[-1] == 1.0


@pytest.mark.parametrize("call, name", [
    (lambda: truncated_power_integral(200.0, 1.0, 1e12), "truncated_power_integral"),
    (lambda: powerlaw_moment(0, 1.0, -300.0, 1.0, 0.0, 1.0, 1e6), "powerlaw_moment"),
    (lambda: fragment_count(1.0, 200.0, 1e-12, 1.0), "fragment_count"),
])
def test_overflowing_results_refused(call, name):
    """A value beyond 1.8e308 is a clear ValueError, not inf (nor NaN downstream)."""
    with pytest.raises(ValueError, match=name):
        call()
