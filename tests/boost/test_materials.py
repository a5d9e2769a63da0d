"""Material closed forms: paper values and the spring-dashpot contact law."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from boost.materials import (
    contact_time,
    damping_ratio_from_restitution,
    dashpot_coefficient,
    p_wave_speed,
    restitution_from_damping_ratio,
    rock_mass_ucs,
)


def test_p_wave_speed_zhao_2018():
    v = p_wave_speed(1.67e9, 0.25, 0.41, 2650.0)
    assert round(v) == 1132  # the quoted four digits
    assert v == pytest.approx(np.sqrt(1.67e9 / (0.59 * 2650.0) * 1.2), rel=1e-15)


def test_rock_mass_ucs_tangjia():
    ucs = rock_mass_ucs(108.9e6, 0.001)
    assert round(ucs / 1e6, 2) == 3.44
    assert ucs == pytest.approx(3.4437e6, rel=1e-4)
    assert rock_mass_ucs(108.9e6, 1.0) == 108.9e6


def test_damping_limits():
    assert damping_ratio_from_restitution(1.0) == 0.0
    assert np.signbit(damping_ratio_from_restitution(1.0)) == np.False_
    assert damping_ratio_from_restitution(1e-300) == pytest.approx(1.0, abs=2e-5)
    assert restitution_from_damping_ratio(0.0) == 1.0
    assert restitution_from_damping_ratio(0.999999) < 1e-300 * 1e10


@given(st.floats(1e-6, 1.0))
def test_restitution_damping_round_trip(e):
    z = damping_ratio_from_restitution(e)
    assert 0.0 <= z < 1.0
    assert restitution_from_damping_ratio(z) == pytest.approx(e, rel=1e-12)


@given(st.floats(0.0, 0.99))
def test_damping_restitution_round_trip(z):
    assert damping_ratio_from_restitution(restitution_from_damping_ratio(z)) == pytest.approx(
        z, rel=1e-12, abs=1e-15
    )


def test_restitution_of_simulated_dashpot_contact():
    # integrate m x'' = -k x - c x' for x >= 0 from x = 0, v = -1 (exact solution): e = v_out/v_in
    k, m, e = 1e6, 2.0, 0.6
    c = dashpot_coefficient(k, m, e)
    tc = contact_time(k, m, e)
    w0 = np.sqrt(k / m)
    z = c / (2 * np.sqrt(m * k))
    wd = w0 * np.sqrt(1 - z**2)
    assert tc == pytest.approx(np.pi / np.sqrt(k / m - (c / (2 * m)) ** 2), rel=1e-13)
    assert tc == pytest.approx(np.pi / wd, rel=1e-14)
    # x(t) = -(1/wd) e^{-z w0 t} sin(wd t): back at x = 0 at t = pi/wd with speed e^{-z w0 pi/wd}
    v_out = np.exp(-z * w0 * tc)
    assert v_out == pytest.approx(e, rel=1e-12)


def test_contact_time_undamped_and_arrays():
    assert contact_time(4.0, 1.0) == pytest.approx(np.pi / 2, rel=1e-15)
    out = contact_time(np.array([1.0, 4.0]), 1.0, np.array([[1.0], [0.5]]))
    assert out.shape == (2, 2)
    assert np.all(out[1] > out[0])  # damping lengthens the contact


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: p_wave_speed(0.0, 0.25, 0.4, 2650), "young_modulus"),
        (lambda: p_wave_speed(1e9, 0.5, 0.4, 2650), "poisson"),
        (lambda: p_wave_speed(1e9, -1.0, 0.4, 2650), "poisson"),
        (lambda: p_wave_speed(1e9, 0.25, 1.0, 2650), "porosity"),
        (lambda: p_wave_speed(1e9, 0.25, -0.1, 2650), "porosity"),
        (lambda: p_wave_speed(1e9, 0.25, 0.4, 0.0), "grain_density"),
        (lambda: rock_mass_ucs(-1.0, 0.1), "intact_ucs"),
        (lambda: rock_mass_ucs(1e8, 1.5), "hoek_brown_s"),
        (lambda: damping_ratio_from_restitution(0.0), "restitution"),
        (lambda: damping_ratio_from_restitution(1.1), "restitution"),
        (lambda: restitution_from_damping_ratio(1.0), "damping_ratio"),
        (lambda: restitution_from_damping_ratio(-0.1), "damping_ratio"),
        (lambda: contact_time(0.0, 1.0), "stiffness"),
        (lambda: contact_time(1.0, 0.0), "effective_mass"),
        (lambda: dashpot_coefficient(1.0, 1.0, 0.0), "restitution"),
    ],
)
def test_bad_inputs(call, name):
    with pytest.raises(ValueError, match=name):
        call()
