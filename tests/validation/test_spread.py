"""validation.spread: mean ± sample sd over seeds, and when a difference is resolved."""

import math

import pytest

from validation.spread import Spread, difference, spread


def test_spread_counts_runs_without_a_value():
    s = spread([1.0, 3.0, float("nan")])
    assert (s.mean, s.n, s.total) == (2.0, 2, 3)
    assert s.sd == pytest.approx(math.sqrt(2.0))        # sample sd, ddof = 1
    assert s.text(3, "m/s") == "2 ± 1.41 m/s (n = 2/3)"


def test_one_value_has_no_sd_and_none_has_no_mean():
    assert math.isnan(spread([5.0]).sd) and spread([5.0]).mean == 5.0
    s = spread([float("nan")] * 3)
    assert math.isnan(s.mean) and s.text() == "none (n = 0/3)"


@pytest.mark.parametrize("bad, match", [([], "empty"), ([1.0, math.inf], "finite or NaN")])
def test_bad_values_are_refused(bad, match):
    with pytest.raises(ValueError, match=match):
        spread(bad)


def test_a_difference_below_the_combined_spread_is_not_resolved():
    a, b = Spread(0.69, 0.10, 3, 3), Spread(0.64, 0.09, 3, 3)
    d = difference(a, b)
    assert d.spread == pytest.approx(math.hypot(0.10, 0.09)) and not d.resolved
    assert "not resolved" in d.text(2)
    assert difference(Spread(0.69, 0.10, 3, 3), Spread(0.40, 0.03, 3, 3)).resolved


def test_a_difference_without_spread_is_not_resolved():
    assert not difference(spread([1.0]), spread([5.0, 6.0])).resolved
