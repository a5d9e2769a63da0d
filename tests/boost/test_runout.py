"""Runout: R = U^2/(2 mu g), Delta R/R = F^2 + 2F, H/L, Fahrboeschung."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from boost.runout import fahrboschung_deg, mobility_ratio, runout_increase, sliding_runout


def test_values():
    assert sliding_runout(20.0, 0.5, gravity=10.0) == pytest.approx(40.0, rel=1e-15)
    assert sliding_runout(0.0, 0.5) == 0.0
    assert runout_increase(0.0) == 0.0
    assert runout_increase(-1.0) == -1.0
    assert mobility_ratio(1.0, 4.0) == 0.25
    assert fahrboschung_deg(0.0, 1.0) == 0.0
    assert fahrboschung_deg(np.sqrt(3.0), 1.0) == pytest.approx(60.0, rel=1e-14)


@given(st.floats(0.01, 100.0), st.floats(-1.0, 5.0), st.floats(0.05, 1.5))
def test_runout_increase_consistent_with_sliding_runout(U, F, mu):
    R0 = sliding_runout(U, mu)
    R1 = sliding_runout(U * (1.0 + F), mu)
    assert (R1 - R0) / R0 == pytest.approx(runout_increase(F), rel=1e-9, abs=1e-12)


def test_arrays():
    out = sliding_runout(np.array([10.0, 20.0]), np.array([[0.5], [1.0]]))
    assert out.shape == (2, 2)
    assert fahrboschung_deg(np.array([1.0, 2.0]), 2.0).shape == (2,)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: sliding_runout(-1.0, 0.5), "horizontal_speed"),
        (lambda: sliding_runout(1.0, 0.0), "friction"),
        (lambda: sliding_runout(1.0, 0.5, gravity=0.0), "gravity"),
        (lambda: runout_increase(-1.5), "relative_speed_gain"),
        (lambda: runout_increase(np.nan), "relative_speed_gain"),
        (lambda: mobility_ratio(-1.0, 1.0), "height"),
        (lambda: mobility_ratio(1.0, 0.0), "length"),
        (lambda: fahrboschung_deg(1.0, -1.0), "length"),
    ],
)
def test_bad_inputs(call, name):
    with pytest.raises(ValueError, match=name):
        call()
