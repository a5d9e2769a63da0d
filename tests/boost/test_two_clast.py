"""Two-clast model: energy identity, no NaN, monotonicity, critical angle, validation."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from boost.two_clast import TwoClastResult, critical_slope_deg, two_clast

slopes = st.floats(0.0, 89.9)
speeds = st.floats(0.1, 200.0)
masses = st.floats(1.0, 1e8)
fractions = st.floats(1e-6, 1.0)
energies = st.floats(0.0, 1e9)
frictions = st.floats(0.01, 2.0)


@settings(max_examples=300, deadline=None)
@given(slopes, speeds, masses, fractions, energies, frictions)
def test_energy_identity_when_fragmented(beta, U, M, frac, f, mu):
    M2 = M * frac
    r = two_clast(beta, U, M, M2, f, mu)
    if r.fragmented:
        lhs = 0.5 * M2 * (r.K * U) ** 2
        available = 0.5 * M * U**2 * np.tan(np.radians(beta)) ** 2
        assert lhs == pytest.approx(available - f, rel=1e-9, abs=1e-9 * (available + f))
        assert r.K > 0 and r.boost > 0 and r.stretching > 0
    else:
        assert r.K == 0.0 and r.boost == 0.0 and r.stretching == 0.0
        assert r.clast_speeds == (U, U)


@settings(max_examples=300, deadline=None)
@given(slopes, speeds, masses, fractions, energies, frictions, st.floats(0.1, 30.0))
def test_never_nan_nor_warning(beta, U, M, frac, f, mu, g):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = two_clast(beta, U, M, M * frac, f, mu, gravity=g)
    for v in (r.K, *r.clast_speeds, r.stretching, r.boost, r.critical_slope_deg):
        assert np.isfinite(v)
    assert isinstance(r.fragmented, bool)
    assert r.fragmented == (beta > r.critical_slope_deg) or np.isclose(beta, r.critical_slope_deg)


@settings(max_examples=300, deadline=None)
@given(slopes, slopes, speeds, masses, fractions, energies)
def test_K_increases_with_slope(b1, b2, U, M, frac, f):
    lo, hi = sorted((b1, b2))
    r_lo = two_clast(lo, U, M, M * frac, f, 0.5)
    r_hi = two_clast(hi, U, M, M * frac, f, 0.5)
    assert r_lo.K <= r_hi.K
    if r_lo.fragmented and hi > lo:
        assert r_hi.K > r_lo.K


def test_known_values_and_stretching_formula():
    r = two_clast(60.0, 10.0, 4.0, 1.0, 100.0, 0.5, gravity=9.81)
    K = np.sqrt(4.0 * (3.0 - 2 * 100.0 / (4.0 * 100.0)))
    assert r.K == pytest.approx(K, rel=1e-14)
    U1, U2 = r.clast_speeds
    assert (U1, U2) == pytest.approx((10.0, 10.0 * (1 + K)), rel=1e-14)
    assert r.stretching == pytest.approx((U2**2 - U1**2) / (2 * 0.5 * 9.81), rel=1e-13)
    assert r.boost == pytest.approx(K / 4.0, rel=1e-14)
    assert r.critical_slope_deg == pytest.approx(np.degrees(np.arctan(np.sqrt(0.5))), rel=1e-14)
    assert isinstance(r, TwoClastResult)
    with pytest.raises(AttributeError):
        r.K = 1.0  # frozen


def test_critical_angle_boundary():
    U, M, f = 10.0, 2.0, 100.0  # tan^2 b_c = 1
    bc = critical_slope_deg(U, M, f)
    assert bc == pytest.approx(45.0, rel=1e-15)
    below = two_clast(np.nextafter(bc, 0), U, M, 1.0, f, 0.5)
    above = two_clast(45.001, U, M, 1.0, f, 0.5)
    assert not below.fragmented and below.K == 0.0
    assert above.fragmented and 0 < above.K < 0.02
    assert critical_slope_deg(U, M, 0.0) == 0.0
    assert two_clast(0.0, U, M, 1.0, 0.0, 0.5).fragmented is False  # nothing to destroy


def test_broadcasting_mixed_regimes():
    beta = np.array([5.0, 30.0, 60.0, 85.0])
    r = two_clast(beta, 10.0, 2.0, np.array([[1.0], [2.0]]), 50.0, 0.5)
    assert r.K.shape == (2, 4) and r.fragmented.shape == (2, 4)
    assert r.fragmented.dtype == bool
    assert np.all(r.K[:, :2] == 0) and np.all(r.K[:, 2:] > 0)  # beta_c = 35.26 deg
    assert r.clast_speeds[0].shape == (2, 4)
    assert np.all(np.isfinite(r.stretching))


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(slope_deg=90.0), "slope_deg"),
        (dict(slope_deg=-1.0), "slope_deg"),
        (dict(slope_deg=np.nan), "slope_deg"),
        (dict(horizontal_speed=0.0), "horizontal_speed"),
        (dict(mass=0.0), "mass"),
        (dict(clast_mass=0.0), "clast_mass"),
        (dict(clast_mass=3.0), "clast_mass"),
        (dict(fragmentation_energy=-1.0), "fragmentation_energy"),
        (dict(friction=0.0), "friction"),
        (dict(gravity=-9.81), "gravity"),
    ],
)
def test_bad_inputs(kwargs, name):
    args = dict(slope_deg=45.0, horizontal_speed=10.0, mass=2.0, clast_mass=1.0,
                fragmentation_energy=0.0, friction=0.5) | kwargs
    with pytest.raises(ValueError, match=name):
        two_clast(**args)


def test_critical_bad_inputs():
    with pytest.raises(ValueError, match="fragmentation_energy"):
        critical_slope_deg(1.0, 1.0, -1.0)
    with pytest.raises(ValueError, match="horizontal_speed"):
        critical_slope_deg(0.0, 1.0, 1.0)


def test_exactly_at_critical_angle_never_fragmented_huge_mass_ratio():
    """beta = critical_slope_deg(U, M, f) to the last bit: K = 0, not fragmented -- always.

    With M/M2 up to 1e15 the former difference tan(beta)^2 - 2f/(MU^2) had either sign at the
    boundary (rounding of the degree round trip) and sqrt(M/M2) made that a visible K in ~40 %
    of such cases.  One ulp above, the block fragments with K > 0.
    """
    rng = np.random.default_rng(2024)
    n = 2000
    U = 10.0 ** rng.uniform(-1, 2.5, n)
    M = 10.0 ** rng.uniform(0, 9, n)
    M2 = M * 10.0 ** rng.uniform(-15, 0, n)
    f = 10.0 ** rng.uniform(-4, 2, n) * 0.5 * M * U * U
    bc = critical_slope_deg(U, M, f)
    keep = bc < 90.0
    U, M, M2, f, bc = U[keep], M[keep], M2[keep], f[keep], bc[keep]
    at = two_clast(bc, U, M, M2, f, 0.5)
    assert not np.any(at.fragmented)
    assert np.all(at.K == 0.0) and np.all(at.boost == 0.0) and np.all(at.stretching == 0.0)
    assert np.array_equal(at.critical_slope_deg, bc)
    up = np.nextafter(bc, 90.0)
    above = two_clast(up, U, M, M2, f, 0.5)
    assert np.all(above.fragmented) and np.all(above.K > 0.0)
    below = two_clast(np.nextafter(bc, 0.0), U, M, M2, f, 0.5)
    assert not np.any(below.fragmented) and np.all(below.K == 0.0)


@settings(max_examples=200, deadline=None)
@given(st.floats(0.5, 89.5), speeds, masses, fractions, st.floats(1e-3, 30.0))
def test_K_matches_mpmath_away_from_boundary(beta, U, M, frac, tan_ratio):
    """K against a 50-digit evaluation of sqrt((M/M2)(tan^2 b - 2f/(MU^2))), rel <= 1e-9.

    f is chosen so that tan^2 b_c = tan^2 b / (1 + tan_ratio) is safely below tan^2 b.
    """
    import mpmath as mp

    t2 = np.tan(np.radians(beta)) ** 2
    f = 0.5 * M * U * U * t2 / (1.0 + tan_ratio)
    r = two_clast(beta, U, M, M * frac, f, 0.5)
    with mp.workdps(50):
        b = mp.mpf(beta) * mp.pi / 180
        ref = mp.sqrt(mp.mpf(M) / mp.mpf(M * frac)
                      * (mp.tan(b) ** 2 - 2 * mp.mpf(f) / (mp.mpf(M) * mp.mpf(U) ** 2)))
        assert r.fragmented
        assert abs(mp.mpf(r.K) / ref - 1) <= 1e-9
