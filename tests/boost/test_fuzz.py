"""Property-based fuzzing of the public API of :mod:`boost` over (and beyond) its declared domains.

Every argument is drawn from a mixture: values inside the documented range, special values
(0, -0, subnormals, 1e-300, 90 deg, 1e300, the largest float, negatives, inf, NaN) and any float
at all.  Each call must either

* return finite numbers only -- ``inf`` is accepted solely where the docstring promises it (a
  boost *ratio* with ``U_x = 0``, as the library computes ``U_x``), NaN never; or
* raise a one-line :class:`ValueError` that names one of the function's parameters and says what
  it must be (``must be``/``must not``/``must hold``) or that the result overflows float64;

and never emit a RuntimeWarning or raise anything else.  The fast tier (default) draws a few
dozen inputs per function; ``pytest -m slow`` draws 1500 per function.  Half the draws keep
every argument inside its declared range.  The counts (drawn, refused with a ValueError) are
printed at the end of the module (``pytest -s``).
"""

from __future__ import annotations

import collections
import math
import re
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import boost
from boost import materials, powerlaw, sectors

FAST_EXAMPLES = 30
SLOW_EXAMPLES = 1500

SPECIAL = [0.0, -0.0, 5e-324, 1e-300, 1e-150, 1e-20, 1e-8, 0.5, 1.0, 2.0, 30.0, 45.0, 60.0,
           89.999999, 90.0, 1e3, 1e8, 1e20, 1e150, 1e300, 1.7976931348623157e308, -1.0, -1e300,
           math.inf, -math.inf, math.nan]

STATS: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)


class arg:  # noqa: N801 - reads as a declaration in the table below
    """A float parameter: its declared range ``[lo, hi]`` (log-uniform too when wide)."""

    def __init__(self, lo: float, hi: float) -> None:
        inside = st.floats(lo, hi)
        if lo > 0 and hi / lo > 1e3:
            inside = st.one_of(inside, st.floats(math.log(lo), math.log(hi)).map(math.exp))
        self.inside = inside
        # in range, special value, or any float (NaN and infinities included)
        self.wild = st.one_of(inside, st.sampled_from(SPECIAL), st.floats())


def _inside(s):
    return s.inside if isinstance(s, arg) else s


def _wild(s):
    return s.wild if isinstance(s, arg) else s


def _inputs(params: dict) -> st.SearchStrategy[dict]:
    """Half the draws with every argument in its declared range, half mixed with wild values."""
    return st.one_of(st.fixed_dictionaries({k: _inside(v) for k, v in params.items()}),
                     st.fixed_dictionaries({k: _wild(v) for k, v in params.items()}))


def _ux_zero(kw: dict) -> bool:
    """U_x = U cos(slope) is 0 as the library computes it (the documented inf case)."""
    s = float(kw["slope_deg"])
    u = float(kw["impact_speed"])
    if not (0.0 <= s <= 90.0 and 0.0 <= u < math.inf):
        return False
    return u * float(sectors._slope_trig(np.asarray(s))[1]) == 0.0


def _sizes(n_max: int = 8) -> st.SearchStrategy[list[float]]:
    return st.one_of(st.lists(st.floats(1e-3, 10.0), min_size=3, max_size=n_max),
                     st.lists(st.one_of(st.floats(1e-3, 10.0), st.sampled_from(SPECIAL)),
                              min_size=0, max_size=n_max))


SLOPE = (0.0, 90.0)
SPEED = (1e-3, 1e3)
UNIT = (0.0, 1.0)
MASS = (1.0, 1e9)
MMIN = (1e-6, 1.0)
MMAX = (1.0, 1e12)

# name -> (callable taking the drawn keywords, {parameter: strategy}, inf allowed?)
CASES: dict[str, tuple] = {
    "boost_ratio": (boost.boost_ratio, dict(
        slope_deg=arg(*SLOPE), ejection_speed=arg(*SPEED), impact_speed=arg(*SPEED),
        mass_fraction=arg(*UNIT), restitution=arg(*UNIT)), _ux_zero),
    "boost_ratio_numba_path": (
        lambda **kw: boost.boost_ratio(np.full(4096, kw["slope_deg"]), kw["ejection_speed"],
                                       kw["impact_speed"], kw["mass_fraction"],
                                       kw["restitution"]),
        dict(slope_deg=arg(*SLOPE), ejection_speed=arg(*SPEED), impact_speed=arg(*SPEED),
             mass_fraction=arg(*UNIT), restitution=arg(*UNIT)), _ux_zero),
    "momentum_gain": (boost.momentum_gain, dict(
        slope_deg=arg(*SLOPE), ejection_speed=arg(*SPEED), fragment_mass=arg(*MASS),
        restitution=arg(*UNIT)), None),
    **{f"lab_frame_boost_ratio_{m}": (
        lambda m=m, **kw: boost.lab_frame_boost_ratio(**kw, method=m, n_samples=64, rng=0,
                                                      return_error=True),
        dict(slope_deg=arg(*SLOPE), ejection_speed=arg(*SPEED), impact_speed=arg(*SPEED),
             restitution=arg(*UNIT), mass_fraction=arg(*UNIT)), _ux_zero)
       for m in ("exact", "quad", "mc")},
    "lab_frame_sector_boundaries": (sectors.lab_frame_sector_boundaries, dict(
        slope_deg=arg(*SLOPE), ejection_speed=arg(*SPEED), impact_speed=arg(*SPEED)), None),
    "two_clast": (boost.two_clast, dict(
        slope_deg=arg(0.0, 89.9), horizontal_speed=arg(0.1, 200.0), mass=arg(*MASS),
        clast_mass=arg(1e-3, 1.0), fragmentation_energy=arg(0.0, 1e9), friction=arg(0.01, 2.0),
        gravity=arg(1.0, 30.0)), None),
    "critical_slope_deg": (boost.critical_slope_deg, dict(
        horizontal_speed=arg(0.1, 200.0), mass=arg(*MASS), fragmentation_energy=arg(0.0, 1e9)),
        None),
    "powerlaw_moment": (boost.powerlaw_moment, dict(
        n=arg(0.0, 2.0), K=arg(1e-3, 1e3), alpha=arg(-3.0, 3.0), A=arg(1e-2, 1e2),
        gamma=arg(-1.0, 1.0), m_min=arg(*MMIN), m_max=arg(*MMAX)), None),
    "truncated_power_integral": (powerlaw.truncated_power_integral, dict(
        s=arg(-5.0, 5.0), m_min=arg(*MMIN), m_max=arg(*MMAX)), None),
    "fragment_count": (boost.fragment_count, dict(
        K=arg(1e-3, 1e3), alpha=arg(-3.0, 3.0), m_min=arg(*MMIN), m_max=arg(*MMAX)), None),
    "mass_normalisation": (powerlaw.mass_normalisation, dict(
        fragment_mass=arg(*MASS), alpha=arg(-3.0, 3.0), m_min=arg(*MMIN), m_max=arg(*MMAX)),
        None),
    "speed_normalisation": (powerlaw.speed_normalisation, dict(
        kinetic_energy=arg(1.0, 1e12), K=arg(1e-3, 1e3), alpha=arg(-3.0, 3.0),
        gamma=arg(-1.0, 1.0), m_min=arg(*MMIN), m_max=arg(*MMAX)), None),
    "population_boost_ratio": (boost.population_boost_ratio, dict(
        slope_deg=arg(*SLOPE), horizontal_speed=arg(0.1, 100.0), mass=arg(*MASS),
        K=arg(1e-3, 1e3), alpha=arg(-3.0, 3.0), A=arg(1e-2, 1e2), gamma=arg(-1.0, 1.0),
        m_min=arg(*MMIN), m_max=arg(*MMAX), restitution=arg(*UNIT)), None),
    "fragment_mass_cdf": (powerlaw.fragment_mass_cdf, dict(
        m=arg(1e-6, 1e12), alpha=arg(-200.0, 200.0), m_min=arg(*MMIN), m_max=arg(*MMAX),
        weight=st.sampled_from(["number", "mass"])), None),
    "sample_fragment_masses": (
        lambda **kw: boost.sample_fragment_masses(16, rng=0, **kw),
        dict(alpha=arg(-200.0, 200.0), m_min=arg(*MMIN), m_max=arg(*MMAX),
             weight=st.sampled_from(["number", "mass"])), None),
    "sliding_runout": (boost.sliding_runout, dict(
        horizontal_speed=arg(0.0, 100.0), friction=arg(0.01, 2.0), gravity=arg(1.0, 30.0)), None),
    "runout_increase": (boost.runout_increase, dict(relative_speed_gain=arg(-1.0, 10.0)), None),
    "mobility_ratio": (boost.mobility_ratio, dict(height=arg(0.0, 1e4), length=arg(1.0, 1e5)),
                       None),
    "fahrboschung_deg": (boost.fahrboschung_deg, dict(height=arg(0.0, 1e4),
                                                      length=arg(1.0, 1e5)), None),
    "fragmentation_degree": (boost.fragmentation_degree, dict(
        total_mass=arg(*MASS), largest_fragment_mass=arg(1e-3, 1.0)), None),
    "p_wave_speed": (boost.p_wave_speed, dict(
        young_modulus=arg(1e6, 1e11), poisson=arg(-0.9, 0.49), porosity=arg(0.0, 0.9),
        grain_density=arg(1e3, 5e3)), None),
    "rock_mass_ucs": (boost.rock_mass_ucs, dict(intact_ucs=arg(1e6, 3e8),
                                                hoek_brown_s=arg(*UNIT)), None),
    "contact_time": (boost.contact_time, dict(
        stiffness=arg(1e3, 1e10), effective_mass=arg(1e-3, 1e6), restitution=arg(0.01, 1.0)),
        None),
    "dashpot_coefficient": (materials.dashpot_coefficient, dict(
        stiffness=arg(1e3, 1e10), effective_mass=arg(1e-3, 1e6), restitution=arg(0.01, 1.0)),
        None),
    "damping_ratio_from_restitution": (boost.damping_ratio_from_restitution,
                                       dict(restitution=arg(0.01, 1.0)), None),
    "restitution_from_damping_ratio": (boost.restitution_from_damping_ratio,
                                       dict(damping_ratio=arg(0.0, 0.99)), None),
    "fit_weibull": (lambda **kw: boost.fit_weibull(kw["sizes"], method=kw["method"]),
                    dict(sizes=_sizes(), method=st.sampled_from(["mle", "lsq"])), None),
    "fit_fractal": (lambda **kw: boost.fit_fractal(kw["sizes"], method=kw["method"]),
                    dict(sizes=_sizes(), method=st.sampled_from(["linregress", "mle"])), None),
}

_MESSAGE = re.compile(r"must be|must not|must hold|overflows|exceeds|does not converge")


def _leaves(x):
    if isinstance(x, tuple):
        for y in x:
            yield from _leaves(y)
    elif hasattr(x, "__dataclass_fields__"):
        for f in x.__dataclass_fields__:
            v = getattr(x, f)
            if not isinstance(v, str):
                yield from _leaves(v)
    else:
        yield np.asarray(x, dtype=float)


def _check_call(name: str, fn, params: dict, inf_ok, kw: dict) -> None:
    STATS[name]["drawn"] += 1
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            out = fn(**kw)
    except ValueError as exc:
        msg = str(exc)
        assert "\n" not in msg, msg
        assert any(re.search(rf"\b{re.escape(p)}\b", msg) for p in params), msg
        assert _MESSAGE.search(msg), msg
        STATS[name]["refused"] += 1
        return
    values = np.concatenate([v.ravel() for v in _leaves(out)])
    assert not np.isnan(values).any(), (kw, out)
    if np.isinf(values).any():
        assert inf_ok is not None and inf_ok(kw), (kw, out)
        STATS[name]["inf (U_x = 0)"] += 1


def _run(name: str, n: int, derandomize: bool) -> None:
    fn, params, inf_ok = CASES[name]

    @settings(max_examples=n, deadline=None, derandomize=derandomize, database=None,
              suppress_health_check=list(HealthCheck))
    @given(_inputs(params))
    def inner(kw):
        _check_call(name, fn, params, inf_ok, kw)

    inner()


@pytest.fixture(scope="module", autouse=True)
def _report(request):
    yield
    reporter = request.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is None or not STATS:
        return
    drawn = sum(c["drawn"] for c in STATS.values())
    refused = sum(c["refused"] for c in STATS.values())
    reporter.write_line(f"\n[boost fuzz: {len(STATS)} functions, {drawn} inputs drawn, "
                        f"{refused} refused with a ValueError, "
                        f"{sum(c['inf (U_x = 0)'] for c in STATS.values())} documented inf]")


@pytest.mark.parametrize("name", sorted(CASES))
def test_fuzz_fast(name):
    _run(name, FAST_EXAMPLES, derandomize=True)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CASES))
def test_fuzz_slow(name):
    _run(name, SLOW_EXAMPLES, derandomize=False)
