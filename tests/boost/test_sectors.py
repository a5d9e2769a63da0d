"""Tests of :mod:`boost.sectors`: sector formula and the lab-frame ejection model (ours).

Tolerances are stated where used; "rel" is |a/b - 1|.  Runtime and user warnings (numpy
floating-point warnings, scipy's IntegrationWarning) are errors in every test.
"""

from __future__ import annotations

import math
import warnings

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import boost
from boost import sectors
from boost.sectors import BoostEstimate, lab_frame_sector_boundaries

# RuntimeWarning is an error project-wide; here also UserWarning (scipy's IntegrationWarning)
pytestmark = [pytest.mark.filterwarnings("error::RuntimeWarning"),
              pytest.mark.filterwarnings("error::UserWarning")]

slopes = st.floats(0.0, 90.0)
# no subnormal inputs where results would be subnormal (or overflow): a float limit, not physics
normal_slopes = st.one_of(st.just(0.0), st.floats(1e-50, 90.0))
normal_speeds = st.one_of(st.just(0.0), st.floats(1e-100, 1e3))
inner_slopes = st.floats(1e-6, 90.0 - 1e-6)
speeds = st.floats(1e-3, 1e3)
# subnormal (or underflowing) mass fractions lose relative precision by construction: excluded
fractions = st.one_of(st.just(0.0), st.floats(1e-100, 1.0))
restitutions = st.floats(0.0, 1.0)


def _cos_deg(slope):
    """cos(beta) exactly as boost.sectors computes it."""
    return sectors._slope_trig(np.asarray(slope, float))[1]


def mp_boost_ratio(slope, v, u, mf=1.0, eps=0.0, dps=50):
    """Sector-formula F at ``dps`` digits for the exact binary inputs."""
    with mp.workdps(dps):
        b = mp.mpf(slope) * mp.pi / 180
        s = mp.sin(b)
        return (mp.mpf(mf) * mp.mpf(v) * (1 + mp.mpf(eps)) * s * (1 + s)
                / (2 * mp.pi * mp.mpf(u) * mp.cos(b)))


def mp_lab_integral(slope, r, dps=50):
    """I(r, beta) = cos a - cos b - r s (b - a), a = asin(r s), b = acos r + beta."""
    with mp.workdps(dps):
        b = mp.mpf(slope) * mp.pi / 180
        s = mp.sin(b)
        r = mp.mpf(r)
        a = mp.asin(r * s)
        bb = mp.acos(r) + b
        return mp.cos(a) - mp.cos(bb) - r * s * (bb - a)


def mp_lab_boost(slope, v, u, eps=0.0, mf=1.0, dps=50):
    with mp.workdps(dps):
        b = mp.mpf(slope) * mp.pi / 180
        ux = mp.mpf(u) * mp.cos(b)
        if mp.mpf(v) <= ux:
            return mp.mpf(0)
        r = ux / mp.mpf(v)
        s = mp.sin(b)
        return mp.mpf(mf) * (1 + mp.mpf(eps)) * s * mp_lab_integral(slope, r, dps) / (2 * mp.pi * r)


# --------------------------------------------------------------------------------------------
# sector formula
# --------------------------------------------------------------------------------------------
def test_known_values():
    # F = (v/U_x) sin(beta)(1 + sin(beta))/(2 pi), hand-evaluated
    b = math.radians(70.0)
    want = 10.0 / (20.0 * math.cos(b)) * math.sin(b) * (1 + math.sin(b)) / (2 * math.pi)
    assert float(boost.boost_ratio(70.0, 10.0, 20.0)) == pytest.approx(want, rel=1e-14)
    assert round(float(boost.boost_ratio(70.0, 10.0, 20.0)), 4) == 0.4241
    # restitution enters as (1 + eps), the mass fraction linearly
    assert float(boost.boost_ratio(70.0, 10.0, 20.0, 0.5, 1.0)) == pytest.approx(want, rel=1e-14)


@given(inner_slopes, st.floats(1e-10, 1e-2), speeds, speeds, st.floats(1e-3, 1.0), restitutions)
@settings(deadline=None)
def test_increases_with_slope(b1, frac, v, u, mf, eps):
    b2 = min(b1 * (1.0 + frac) + 1e-9, 90.0 - 1e-7)
    if b2 <= b1 * (1.0 + 1e-10):
        return
    assert boost.boost_ratio(b2, v, u, mf, eps) > boost.boost_ratio(b1, v, u, mf, eps)


@given(normal_slopes.filter(lambda b: b < 90.0), speeds, speeds, fractions, restitutions,
       st.floats(1e-3, 1e3))
@settings(deadline=None)
def test_linear_in_speed_and_mass_fraction(b, v, u, mf, eps, lam):
    f = float(boost.boost_ratio(b, v, u, mf, eps))
    assert float(boost.boost_ratio(b, lam * v, u, mf, eps)) == pytest.approx(lam * f, rel=1e-14,
                                                                             abs=0.0)
    half = float(boost.boost_ratio(b, v, u, 0.5 * mf, eps))
    assert half == 0.5 * f  # power-of-two scaling is exact
    assert float(boost.boost_ratio(b, v, u, 0.0, eps)) == 0.0
    # and inversely proportional to U
    assert float(boost.boost_ratio(b, v, lam * u, mf, eps)) == pytest.approx(f / lam, rel=1e-14)


def test_tends_to_zero_at_zero_slope():
    v, u, mf, eps = 10.0, 20.0, 0.7, 0.3
    assert float(boost.boost_ratio(0.0, v, u, mf, eps)) == 0.0
    k = mf * v * (1 + eps) / (2 * math.pi * u)
    prev = math.inf
    for e in range(1, 13):
        b = 10.0 ** -e
        f = float(boost.boost_ratio(b, v, u, mf, eps))
        brad = math.radians(b)
        # sin b (1 + sin b)/cos b = b + b^2 + O(b^3)
        assert abs(f / (k * brad) - 1.0) <= 2.0 * brad
        assert 0.0 < f < prev
        prev = f


@given(st.floats(1e-14, 1e-12), speeds, speeds, st.floats(1e-3, 1.0), restitutions)
@settings(max_examples=60, deadline=None)
def test_near_vertical_matches_mpmath(delta, v, u, mf, eps):
    b = 90.0 - delta
    f = float(boost.boost_ratio(b, v, u, mf, eps))
    assert math.isfinite(f) and f > 0.0
    assert abs(f / float(mp_boost_ratio(b, v, u, mf, eps)) - 1.0) <= 1e-12
    # the same through the fused kernel (large arrays)
    fk = boost.boost_ratio(np.full(5000, b), v, u, mf, eps)
    assert np.all(np.abs(fk / float(mp_boost_ratio(b, v, u, mf, eps)) - 1.0) <= 1e-12)


@given(normal_slopes, normal_speeds, normal_speeds, fractions, restitutions)
@settings(max_examples=60, deadline=None)
def test_matches_mpmath_everywhere(b, v, u, mf, eps):
    f = float(boost.boost_ratio(b, v, u, mf, eps))
    gain = mf * v * math.sin(math.radians(b))
    if gain == 0.0:
        assert f == 0.0
    elif u * float(_cos_deg(b)) == 0.0:
        assert f == math.inf
    else:
        assert abs(f / float(mp_boost_ratio(b, v, u, mf, eps)) - 1.0) <= 1e-13


@pytest.mark.parametrize("n", [1, 10, 5000])  # numpy path and fused kernel path
def test_vertical_and_zero_speed_limits_without_warnings(n):
    ones = np.ones(n)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.all(boost.boost_ratio(90.0 * ones, 10.0, 20.0) == np.inf)
        assert np.all(boost.boost_ratio(30.0 * ones, 10.0, 0.0) == np.inf)
        # zero gain is zero boost, even with U_x = 0 (no 0/0 NaN)
        assert np.all(boost.boost_ratio(90.0 * ones, 0.0, 20.0) == 0.0)
        assert np.all(boost.boost_ratio(90.0 * ones, 10.0, 20.0, 0.0) == 0.0)
        assert np.all(boost.boost_ratio(0.0 * ones, 10.0, 0.0) == 0.0)
        assert np.all(boost.momentum_gain(90.0 * ones, 10.0, 3.0) == 3.0 * 10.0 * 2 / (2 * np.pi))


def test_kernel_and_numpy_paths_agree():
    rng = np.random.default_rng(1)
    n = 200_000
    b = rng.uniform(0, 90, n)
    b[:6] = [0.0, 45.0, 90.0, 90.0 - 1e-12, 1e-300, 44.999999999]
    v = rng.uniform(0, 50, n)
    u = rng.uniform(0, 50, n)
    u[6] = 0.0
    mf = rng.uniform(0, 1, n)
    eps = rng.uniform(0, 1, n)
    fast = boost.boost_ratio(b, v, u, mf, eps)
    ref = sectors._boost_ratio_numpy(b, v, u, mf, eps)
    fin = np.isfinite(ref) & (ref > 0)
    assert np.array_equal(np.isinf(fast), np.isinf(ref))
    assert np.array_equal(fast == 0.0, ref == 0.0)
    assert np.max(np.abs(fast[fin] / ref[fin] - 1.0)) <= 2e-15


def test_momentum_gain_consistent_with_boost_ratio():
    rng = np.random.default_rng(2)
    b = rng.uniform(0, 89, 300)
    v, u, mf, eps = rng.uniform(0, 50, 300), rng.uniform(1, 50, 300), rng.uniform(0, 1, 300), \
        rng.uniform(0, 1, 300)
    mass = 1.0e6
    dpx = boost.momentum_gain(b, v, mf * mass, eps)
    px = mass * u * np.cos(np.deg2rad(b))
    np.testing.assert_allclose(dpx / px, boost.boost_ratio(b, v, u, mf, eps), rtol=1e-13)
    assert float(boost.momentum_gain(90.0, 10.0, 1000.0)) == pytest.approx(2 * 10.0 * 1000.0
                                                                           / (2 * math.pi),
                                                                           rel=1e-15)


def test_broadcasting_and_scalar_types():
    out = boost.boost_ratio(np.array([[30.0], [60.0]]), np.array([1.0, 2.0, 4.0]), 20.0)
    assert out.shape == (2, 3)
    np.testing.assert_allclose(out[:, 2], 4.0 * out[:, 0], rtol=1e-15)
    assert isinstance(boost.boost_ratio(30.0, 1.0, 2.0), np.floating)
    assert boost.momentum_gain([10.0, 20.0], 1.0, [[1.0], [2.0]]).shape == (2, 2)
    assert boost.lab_frame_boost_ratio([[30.0], [60.0]], [10.0, 40.0, 80.0], 20.0).shape == (2, 3)
    for m in ("quad", "mc"):
        est = boost.lab_frame_boost_ratio([[30.0], [60.0]], [10.0, 40.0, 80.0], 20.0,
                                          [0.0, 0.5, 1.0], method=m, n_samples=50, rng=0,
                                          return_error=True)
        assert est.value.shape == est.error.shape == (2, 3)


# --------------------------------------------------------------------------------------------
# input validation
# --------------------------------------------------------------------------------------------
BAD = [
    ("slope_deg", -1.0, "[0, 90]"), ("slope_deg", 90.5, "[0, 90]"), ("slope_deg", np.nan, "NaN"),
    ("ejection_speed", -2.0, "[0, inf)"), ("ejection_speed", np.inf, "[0, inf)"),
    ("ejection_speed", np.nan, "NaN"), ("impact_speed", -3.0, "[0, inf)"),
    ("mass_fraction", -0.25, "[0, 1]"), ("mass_fraction", 1.5, "[0, 1]"),
    ("restitution", -0.5, "[0, 1]"), ("restitution", 1.25, "[0, 1]"),
    ("restitution", np.nan, "NaN"),
]
GOOD = {"slope_deg": 60.0, "ejection_speed": 10.0, "impact_speed": 20.0, "mass_fraction": 0.5,
        "restitution": 0.2}


@pytest.mark.parametrize("size", [1, 6000])
@pytest.mark.parametrize(("name", "value", "hint"), BAD)
def test_boost_ratio_rejects_bad_input(name, value, hint, size):
    kw = dict(GOOD)
    arr = np.full(size, GOOD[name])
    arr[-1] = value
    kw[name] = arr if size > 1 else value
    with pytest.raises(ValueError, match=name) as exc:
        boost.boost_ratio(**kw)
    msg = str(exc.value)
    assert hint in msg
    assert ("nan" in msg) if np.isnan(value) else (repr(float(value)) in msg)


@pytest.mark.parametrize(("name", "value", "hint"), BAD)
@pytest.mark.parametrize("method", ["exact", "quad", "mc"])
def test_lab_frame_rejects_bad_input(name, value, hint, method):
    kw = dict(GOOD)
    kw[name] = value
    with pytest.raises(ValueError, match=name) as exc:
        boost.lab_frame_boost_ratio(**kw, method=method, n_samples=10)
    assert hint in str(exc.value)


@pytest.mark.parametrize(("kw", "name"), [
    ({"method": "simpson"}, "method"), ({"method": None}, "method"),
    ({"method": "mc", "n_samples": 0}, "n_samples"), ({"method": "mc", "n_samples": 2.5},
                                                       "n_samples"),
    ({"method": "quad", "rtol": 0.0}, "rtol"), ({"method": "quad", "rtol": 2.0}, "rtol"),
])
def test_lab_frame_rejects_bad_options(kw, name):
    with pytest.raises(ValueError, match=name):
        boost.lab_frame_boost_ratio(60.0, 10.0, 20.0, **kw)


@pytest.mark.parametrize(("args", "name"), [
    ((-1.0, 1.0, 1.0), "slope_deg"), ((10.0, -1.0, 1.0), "ejection_speed"),
    ((10.0, 1.0, -1.0), "fragment_mass"), ((10.0, 1.0, np.nan), "fragment_mass"),
    ((10.0, 1.0, 1.0, 2.0), "restitution"),
])
def test_momentum_gain_rejects_bad_input(args, name):
    with pytest.raises(ValueError, match=name):
        boost.momentum_gain(*args)


def test_non_numeric_input_names_parameter():
    with pytest.raises(ValueError, match="impact_speed"):
        boost.boost_ratio(30.0, 1.0, "fast")
    with pytest.raises(ValueError, match="slope_deg"):
        lab_frame_sector_boundaries("steep", 1.0, 1.0)


# --------------------------------------------------------------------------------------------
# lab-frame model (ours)
# --------------------------------------------------------------------------------------------
@given(slopes, st.floats(0.0, 1.0), st.floats(0.0, 1e3), restitutions, fractions)
@settings(max_examples=60, deadline=None)
def test_lab_frame_zero_when_ejection_slower_than_mass(b, lam, u, eps, mf):
    v = float(u * _cos_deg(b)) * lam          # v <= U_x as computed internally
    for m in ("exact", "quad", "mc"):
        est = boost.lab_frame_boost_ratio(b, v, u, eps, method=m, mass_fraction=mf,
                                          n_samples=64, rng=0, return_error=True)
        assert est.value == 0.0 and est.error == 0.0


def _lab_cases():
    """(slope, v, U) with v > U_x, covering r = U_x/v from 1e-6 to 1 - 1e-8 and steep slopes."""
    rng = np.random.default_rng(3)
    b = np.concatenate([rng.uniform(0.5, 89.5, 60), 90.0 - 10.0 ** rng.uniform(-10, 0, 10),
                        10.0 ** rng.uniform(-6, 0, 5)])
    r = np.concatenate([rng.uniform(0.0, 1.0, 45), 1.0 - 10.0 ** rng.uniform(-8, -1, 20),
                        10.0 ** rng.uniform(-6, -1, 10)])
    u = rng.uniform(1.0, 50.0, b.size)
    v = u * _cos_deg(b) / r
    return b, v, u


def test_lab_frame_exact_equals_quad():
    """exact vs quad: relative difference <= 1e-10 at every case (quad run with rtol=1e-12).

    Cases with 1 - r < 1e-5 are left out: quad sees r = U_x/v only through its rounded value
    (and evaluates r s + sin(gamma + beta) with ~1e-16 absolute rounding), which moves I by
    ~1e-16/(1 - r) relative -- a limit of the check, not of the exact method (tested below).
    """
    b, v, u = _lab_cases()
    r = u * _cos_deg(b) / v
    keep = r <= 1.0 - 1e-5
    b, v, u = b[keep], v[keep], u[keep]
    eps = np.linspace(0.0, 1.0, b.size)
    ex = boost.lab_frame_boost_ratio(b, v, u, eps)
    q = boost.lab_frame_boost_ratio(b, v, u, eps, method="quad", return_error=True)
    assert np.all(ex > 0)
    assert np.max(np.abs(q.value / ex - 1.0)) <= 1e-10
    assert np.all(q.error <= 1e-10 * ex)


@given(inner_slopes, st.floats(1e-4, 0.9999), st.floats(1.0, 50.0), restitutions)
@settings(max_examples=40, deadline=None)
def test_lab_frame_exact_equals_quad_property(b, r, u, eps):
    v = float(u * _cos_deg(b)) / r
    ex = float(boost.lab_frame_boost_ratio(b, v, u, eps))
    q = float(boost.lab_frame_boost_ratio(b, v, u, eps, method="quad"))
    assert ex > 0
    assert abs(q / ex - 1.0) <= 1e-10   # relative


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=15, derandomize=True, deadline=None)
def test_lab_frame_exact_within_4_sigma_of_mc(seed):
    rng = np.random.default_rng(seed)
    b = rng.uniform(1.0, 89.0)
    r = rng.uniform(0.0, 0.98)
    u = rng.uniform(1.0, 50.0)
    v = u * float(_cos_deg(b)) / r
    eps = rng.uniform(0.0, 1.0)
    ex = float(boost.lab_frame_boost_ratio(b, v, u, eps))
    est = boost.lab_frame_boost_ratio(b, v, u, eps, method="mc", n_samples=20_000, rng=rng,
                                      return_error=True)
    assert est.error > 0
    assert abs(est.value - ex) <= 4.0 * est.error


def test_lab_frame_mc_errors_are_calibrated():
    """Over 300 independent points z = (mc - exact)/se is ~N(0, 1): mean z^2 near 1, no outlier."""
    b, v, u = _lab_cases()
    keep = u * _cos_deg(b) / v <= 0.9   # the sector is wide enough to be sampled by 4000 draws
    b, v, u = np.tile(b[keep], 6), np.tile(v[keep], 6), np.tile(u[keep], 6)
    ex = boost.lab_frame_boost_ratio(b, v, u, 0.3)
    est = boost.lab_frame_boost_ratio(b, v, u, 0.3, method="mc", n_samples=4000, rng=12345,
                                      return_error=True)
    z = (est.value - ex) / est.error
    assert 0.8 <= np.mean(z * z) <= 1.2
    assert np.max(np.abs(z)) <= 4.5
    # more samples, smaller error (1/sqrt(n))
    est4 = boost.lab_frame_boost_ratio(b, v, u, 0.3, method="mc", n_samples=16000, rng=1,
                                       return_error=True)
    assert np.median(est4.error / est.error) == pytest.approx(0.5, rel=0.05)


def test_lab_frame_mc_reproducible():
    a = boost.lab_frame_boost_ratio(60.0, 40.0, 20.0, method="mc", n_samples=1000, rng=7)
    b = boost.lab_frame_boost_ratio(60.0, 40.0, 20.0, method="mc", n_samples=1000,
                                    rng=np.random.default_rng(7))
    assert a == b


def test_lab_frame_exact_matches_mpmath():
    """End to end, 50-digit reference at the same binary inputs: rel <= 1e-12 for r <= 0.999.

    Closer to r = 1 the *problem* is ill-conditioned in U_x (I ~ cos(beta) (1 - r), condition
    number ~ 1/(1 - r)): the rounding of U_x = U cos(beta) alone moves the answer; the algorithm
    itself is checked there below.
    """
    b, v, u = _lab_cases()
    r = u * _cos_deg(b) / v
    keep = r <= 0.999
    eps = np.linspace(0.0, 1.0, b.size)
    ex = boost.lab_frame_boost_ratio(b, v, u, eps)
    for bi, vi, ui, ei, xi in zip(b[keep], v[keep], u[keep], eps[keep], ex[keep], strict=True):
        ref = mp_lab_boost(bi, vi, ui, ei)
        assert abs(mp.mpf(float(xi)) / ref - 1) <= 1e-12


@pytest.mark.parametrize("slope", [1e-8, 3.0, 30.0, 60.0, 89.0, 90.0 - 1e-6, 90.0 - 1e-11])
def test_lab_frame_integral_stable_as_sector_closes(slope):
    """The closed-form integral I(r, beta) keeps full relative accuracy as r -> 1 (and r -> 0)."""
    d = 2.0 ** -np.arange(1, 45, 3)
    r = np.concatenate([1.0 - d, d])          # exact binary r and 1 - r
    sl = np.full(r.size, slope)
    s, c = sectors._slope_trig(sl)
    one_m_s = 2.0 * np.sin(np.deg2rad(0.5 * (90.0 - sl))) ** 2
    one_m_r = np.concatenate([d, 1.0 - d])
    got = sectors._integral_exact(r, s, c, one_m_r, one_m_s, sl)
    for gi, ri in zip(got, r, strict=True):
        ref = mp_lab_integral(slope, ri, dps=80)
        assert abs(mp.mpf(float(gi)) / ref - 1) <= 1e-13


@given(inner_slopes, st.floats(1e-3, 0.999), speeds, restitutions, fractions)
@settings(max_examples=60, deadline=None)
def test_lab_frame_below_sector_formula_and_monotone(b, r, u, eps, mf):
    v = float(u * _cos_deg(b)) / r
    lab = float(boost.lab_frame_boost_ratio(b, v, u, eps, mass_fraction=mf))
    sec = float(boost.boost_ratio(b, v, u, mf, eps))
    if mf == 0.0:
        assert lab == 0.0
        return
    assert 0.0 < lab < sec
    # faster ejection, larger boost
    assert float(boost.lab_frame_boost_ratio(b, 1.01 * v, u, eps, mass_fraction=mf)) > lab


def test_lab_frame_tends_to_sector_formula():
    for b in (10.0, 45.0, 80.0):
        u = 20.0
        for k in range(2, 9):
            v = u * 10.0 ** k
            lab = float(boost.lab_frame_boost_ratio(b, v, u, 0.4))
            sec = float(boost.boost_ratio(b, v, u, 1.0, 0.4))
            r = u * math.cos(math.radians(b)) / v
            # I = (1 + s) - r (cos b + s (b + pi/2)) + O(r^2): relative gap ~ r
            assert 0.0 < 1.0 - lab / sec <= 3.0 * r


@pytest.mark.parametrize("method", ["exact", "quad", "mc"])
def test_lab_frame_vertical_consistent_with_boost_ratio(method):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        kw = {"method": method, "n_samples": 10_000, "rng": 0}
        assert float(boost.lab_frame_boost_ratio(90.0, 10.0, 20.0, **kw)) == math.inf
        assert float(boost.lab_frame_boost_ratio(40.0, 10.0, 0.0, **kw)) == math.inf
        assert float(boost.lab_frame_boost_ratio(90.0, 10.0, 20.0, mass_fraction=0.0,
                                                 **kw)) == 0.0
        assert float(boost.lab_frame_boost_ratio(0.0, 10.0, 0.0, **kw)) == 0.0
        assert float(boost.lab_frame_boost_ratio(90.0, 0.0, 20.0, **kw)) == 0.0
        assert float(boost.boost_ratio(90.0, 10.0, 20.0)) == math.inf
        # just below vertical: finite, and equal to the sector formula to O(r)
        b = 90.0 - 1e-12
        lab, err = boost.lab_frame_boost_ratio(b, 10.0, 20.0, **kw, return_error=True)
        assert math.isfinite(lab)
        sec = float(boost.boost_ratio(b, 10.0, 20.0))
        if method == "mc":
            assert abs(lab - sec) <= 4.0 * err
        else:   # r = U_x / v ~ 3.5e-14: the models coincide to O(r)
            assert lab == pytest.approx(sec, rel=1e-12)


def test_lab_frame_mass_fraction_linear():
    a = boost.lab_frame_boost_ratio([30.0, 60.0], 40.0, 20.0, 0.2, mass_fraction=0.25)
    b = boost.lab_frame_boost_ratio([30.0, 60.0], 40.0, 20.0, 0.2)
    assert np.array_equal(a, 0.25 * b)


def test_return_error_structure():
    ex = boost.lab_frame_boost_ratio(60.0, 40.0, 20.0, return_error=True)
    # exact: only the propagated rounding of the inputs, a few ulps far from r = 1
    assert isinstance(ex, BoostEstimate) and 0.0 < ex.error <= 1e-14 * ex.value
    value, err = boost.lab_frame_boost_ratio(60.0, 40.0, 20.0, method="quad", return_error=True)
    assert value == pytest.approx(float(ex.value), rel=1e-12) and 0.0 <= err < 1e-12


def _closing_sector_grid():
    """(slope, v, U) with 1 - r from 0.5 down to 1e-15, slopes from 1e-3 to 90 - 1e-9 deg."""
    out = []
    for b in (1e-3, 3.0, 30.0, 45.0, 60.0, 70.0, 85.0, 89.9, 90.0 - 1e-9):
        u = 20.0
        ux = u * float(_cos_deg(b))
        for d in (0.5, 1e-1, 1e-3, 1e-5, 1e-7, 1e-9, 1e-11, 1e-13, 1e-15):
            v = ux * (1.0 + d)
            if v > ux:
                out.append((b, v, u))
    return out


@pytest.mark.parametrize("method, points", [("exact", True), ("quad", True), ("quad", False)])
def test_reported_error_bounds_actual_error_as_sector_closes(method, points):
    """|value - B| <= error against a 50-digit B at the same float inputs, for 1 - r -> 1e-15.

    quad's own estimate was ~1e-14 relative there while its actual error reached 1e-3 (the
    rounding of U_x = U cos(beta) alone, amplified by ~1/(1 - r)); with quad_points=False it can
    also miss the thin sector entirely.  The bound is also not vacuous: far from r = 1 it is
    below 1e-12 relative (quad with its points).
    """
    for b, v, u in _closing_sector_grid():
        est = boost.lab_frame_boost_ratio(b, v, u, 0.3, method=method, quad_points=points,
                                          return_error=True)
        ref = mp_lab_boost(b, v, u, eps=0.3)
        actual = abs(mp.mpf(float(est.value)) - ref)
        assert actual <= est.error, (b, v, u, float(actual), float(est.error))
        r = u * float(_cos_deg(b)) / v
        if points and r < 0.7:
            assert est.error <= 1e-12 * float(ref)


def test_exact_zero_at_sixty_degrees():
    """v = U cos(60 deg) = U/2 holds exactly: B = 0 exactly (was 1.2242e-17, from
    sin(deg2rad(30)) = 0.49999999999999994); by Niven's theorem 0, 30, 60, 90 deg are the only
    angles with rational sine/cosine, i.e. the only ones where such an equality can hold."""
    for method in ("exact", "quad", "mc"):
        assert float(boost.lab_frame_boost_ratio(60.0, 10.0, 20.0, method=method, rng=0)) == 0.0
    s, c = sectors._slope_trig(np.array([0.0, 30.0, 60.0, 90.0]))
    assert (s[0], s[1], s[3]) == (0.0, 0.5, 1.0) and (c[0], c[2], c[3]) == (1.0, 0.5, 0.0)
    assert float(sectors._one_minus_sin(np.asarray(30.0))) == 0.5
    # the Numba kernel (large inputs) uses the same exact values
    big = np.full(5000, 60.0)
    assert boost.boost_ratio(big, 10.0, 20.0) == pytest.approx(
        float(boost.boost_ratio(60.0, 10.0, 20.0)), rel=4e-16)
    assert np.all(boost.lab_frame_boost_ratio(big, 10.0, 20.0) == 0.0)
    assert float(boost.boost_ratio(60.0, 10.0, 20.0)) == pytest.approx(
        float(mp_boost_ratio(60.0, 10.0, 20.0)), rel=2e-16)
    assert isinstance(boost.lab_frame_boost_ratio(60.0, 40.0, 20.0, method="mc", n_samples=10),
                      np.floating)


@given(inner_slopes, st.one_of(st.just(0.0), st.floats(1e-6, 0.999)), st.floats(1.0, 50.0),
       st.floats(0.0, 2 * math.pi, exclude_max=True))
@settings(max_examples=300, deadline=None)
def test_sector_boundaries_bound_the_interacting_angles(b, r, u, g):
    v = float(u * _cos_deg(b)) / r if r > 0 else 1.0
    u = u if r > 0 else 0.0
    gb, gc = (float(x) for x in lab_frame_sector_boundaries(b, v, u))
    assert math.pi / 2 <= gb < gc <= 1.5 * math.pi + 1e-15
    beta = math.radians(b)
    ux = u * math.cos(beta)
    wx, wy = ux + v * math.cos(g), v * math.sin(g)
    wn = wx * math.sin(beta) + wy * math.cos(beta)
    if min(abs(g - gb), abs(g - gc)) < 1e-9:
        return
    # docs/model.md#lab-frame-model definition: direction of w in [pi - beta, 3 pi/2) and w . n < 0
    phi = math.atan2(wy, wx) % (2 * math.pi)
    hits = (math.pi - beta <= phi < 1.5 * math.pi) and wn < 0
    assert hits == (gb < g < gc)


def test_sector_boundaries_empty_when_slow():
    gb, gc = lab_frame_sector_boundaries(60.0, 5.0, 20.0)   # v < U_x = 10
    assert gb == gc == math.pi      # empty sector: the common limit as r -> 1, not NaN


def test_quad_without_points_runs_quietly():
    """Adaptive quad (boundaries not passed) must find the jump itself: no warning, finite, and
    at a wide sector close to exact; with points it is accurate to rounding."""
    b, v, u = 60.0, 40.0, 20.0                  # r = 0.25
    ex = float(boost.lab_frame_boost_ratio(b, v, u))
    adaptive = boost.lab_frame_boost_ratio(b, v, u, method="quad", quad_points=False,
                                           rtol=1e-8, return_error=True)
    assert math.isfinite(adaptive.value) and adaptive.error >= 0.0
    assert abs(adaptive.value / ex - 1.0) <= 1e-3
    with_pts = float(boost.lab_frame_boost_ratio(b, v, u, method="quad"))
    assert abs(with_pts / ex - 1.0) <= 1e-13


def test_validate_helper_messages():
    from boost._validate import check_choice, check_range

    with pytest.raises(ValueError, match=r"x must be in \(0, 1\); got 0.0"):
        check_range("x", 0.0, 0.0, 1.0, lo_open=True, hi_open=True)
    with pytest.raises(ValueError, match=r"x must be in \[0, 1\] \(kg\); got 2.0 \(at index \(1, 0\)\)"):
        check_range("x", [[0.5], [2.0]], 0.0, 1.0, units="kg")
    with pytest.raises(ValueError, match="x must not be NaN"):
        check_range("x", [0.5, np.nan], 0.0, 1.0)
    assert check_range("x", 1.0, 0.0, 1.0).dtype == np.float64
    with pytest.raises(ValueError, match="method must be one of 'a', 'b'; got 3"):
        check_choice("method", 3, ("a", "b"))
