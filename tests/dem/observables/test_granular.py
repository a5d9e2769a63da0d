"""Granular temperature and solid fraction (dem.observables.granular)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dem.observables import granular_temperature, solid_fraction_field


def _packing(n_side: int = 30, seed: int = 0) -> tuple[np.ndarray, ...]:
    """A jittered square packing of polydisperse disks (x, y, r)."""
    rng = np.random.default_rng(seed)
    g = np.arange(n_side, dtype=float) * 1.4
    x, y = (a.ravel() for a in np.meshgrid(g, g))
    x = x + rng.uniform(-0.05, 0.05, x.size)
    y = y + rng.uniform(-0.05, 0.05, y.size)
    r = rng.uniform(0.4, 0.66, x.size)
    return x, y, r


@pytest.mark.parametrize("reference", ["rigid", "mean"])
def test_rigid_translation_has_zero_temperature(reference: str) -> None:
    x, y, r = _packing()
    n = x.size
    gt = granular_temperature(x, y, np.full(n, 12.0), np.full(n, -3.0), np.full(n, 0.7), r,
                              reference=reference)
    assert gt.T_v.max() < 1e-20 and gt.T_R.max() < 1e-20
    assert gt.mean_T_v < 1e-20 and gt.mean_T_R < 1e-20


def test_rigid_rotation_has_zero_temperature_about_the_local_rigid_fit() -> None:
    x, y, r = _packing()
    w, xc, yc = 0.8, 20.0, 15.0
    vx, vy = 5.0 - w * (y - yc), 1.0 + w * (x - xc)      # v = V + w z x (x - x_c)
    om = np.full(x.size, w)                              # disks spin with the body
    gt = granular_temperature(x, y, vx, vy, om, r, mass=2600 * np.pi * r**2)
    assert gt.T_v.max() < 1e-18 * (w * 40) ** 2
    assert gt.T_R.max() < 1e-20
    # the plain neighbourhood mean counts the rotation as temperature where a disk is off its
    # neighbourhood's centre of mass (at the free edges most): documented behaviour
    gm = granular_temperature(x, y, vx, vy, om, r, reference="mean")
    edge = (x < 1.0) | (y < 1.0)
    assert gm.T_v[edge].min() > 0.1 * w**2 and gm.T_R.max() < 1e-20


@pytest.mark.parametrize("reference", ["rigid", "mean"])
def test_random_velocity_field_temperature_equals_its_variance(reference: str) -> None:
    rng = np.random.default_rng(42)
    n = 30000
    x, y = rng.uniform(0, 170, n), rng.uniform(0, 170, n)
    r = rng.uniform(0.5, 0.83, n)
    sv, sw = 1.7, 0.3
    vx, vy = 4.0 + rng.normal(0, sv, n), -2.0 + rng.normal(0, sv, n)
    om = 1.0 + rng.normal(0, sw, n)
    gt = granular_temperature(x, y, vx, vy, om, r, reference=reference)
    # T_v = ½ (v_x'² + v_y'²) has expectation σ² per component; per-disk values are ~
    # exponential (std σ²), so the mean over 30,000 disks has a relative error ~ 0.6 %
    # (neighbourhoods share disks: allow 3 %)
    assert gt.mean_T_v == pytest.approx(sv**2, rel=0.03)
    assert gt.mean_T_R == pytest.approx(sw**2, rel=0.03)
    raw = granular_temperature(x, y, vx, vy, om, r, reference=reference, unbiased=False)
    # without the finite-neighbourhood correction the estimate is low by ~ 1/N (plain mean:
    # 1 - 1/N for equal weights; the rigid fit removes one more degree of freedom)
    n_nb = float(np.mean(gt.n_neighbours))
    ratio = raw.mean_T_v / gt.mean_T_v
    assert 1 - 3.0 / n_nb < ratio < 1 - 0.5 / n_nb


def test_neighbourhood_is_five_median_diameters() -> None:
    x, y, r = _packing()
    gt = granular_temperature(x, y, np.zeros(x.size), np.zeros(x.size), np.zeros(x.size), r)
    assert gt.d50 == pytest.approx(2 * np.median(r))
    assert gt.radius == pytest.approx(2.5 * gt.d50)
    far = granular_temperature(x, y, np.zeros(x.size), np.zeros(x.size), np.zeros(x.size), r,
                               d50=1.0, neighbourhood=10.0)
    assert far.radius == 5.0 and far.n_neighbours.mean() > gt.n_neighbours.mean()


def test_isolated_disk_has_no_measurable_temperature() -> None:
    gt = granular_temperature([0.0, 100.0], [0.0, 0.0], [1.0, -1.0], [0.0, 2.0], [3.0, 0.0],
                              [0.5, 0.5])
    assert gt.T_v.tolist() == [0.0, 0.0] and gt.T_R.tolist() == [0.0, 0.0]
    assert gt.n_neighbours.tolist() == [1, 1]


@pytest.mark.parametrize(("kw", "match"), [
    ({"reference": "affine"}, "reference"),
    ({"d50": -1.0}, "d50"),
    ({"neighbourhood": 0.0}, "neighbourhood"),
    ({"mass": [1.0]}, "mass must have length"),
])
def test_granular_temperature_errors(kw: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        granular_temperature([0.0, 1.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0],
                             [0.5, 0.5], **kw)
    with pytest.raises(ValueError, match="radius"):
        granular_temperature([0.0], [0.0], [0.0], [0.0], [0.0], [-1.0])


# ------------------------------------------------------------------------- solid fraction
def test_solid_fraction_of_a_square_lattice_is_pi_over_4() -> None:
    g = np.arange(0.5, 40.0) + 0.0123
    x, y = (a.ravel() for a in np.meshgrid(g, g))
    r = np.full(x.size, 0.5)
    f = solid_fraction_field(x, y, r, 5.0, bounds=(0, 40, 0, 40))
    assert f.fraction.shape == (8, 8)
    assert np.abs(f.fraction - math.pi / 4).max() < 0.01
    c = solid_fraction_field(x, y, r, 5.0, bounds=(0, 40, 0, 40), method="centre")
    assert np.allclose(c.fraction, math.pi / 4)
    assert f.x_edges[0] == 0.0 and f.x_edges[-1] == 40.0


def test_solid_fraction_of_a_random_packing_matches_the_disk_area() -> None:
    rng = np.random.default_rng(3)
    x, y = rng.uniform(2, 98, 400), rng.uniform(2, 98, 400)
    keep = np.ones(400, bool)
    for i in range(400):                              # drop overlapping disks
        d = np.hypot(x[:i] - x[i], y[:i] - y[i])
        keep[i] = not np.any(d[keep[:i]] < 2.0)
    x, y = x[keep], y[keep]
    r = np.full(x.size, 0.9)
    f = solid_fraction_field(x, y, r, 10.0, bounds=(0, 100, 0, 100))
    assert f.fraction.sum() * 100.0 == pytest.approx(np.sum(np.pi * r**2), rel=0.01)
    assert np.all(f.at(x, y) > 0) and f.at([-5.0], [50.0])[0] == 0.0


def test_solid_fraction_defaults_and_errors() -> None:
    f = solid_fraction_field([3.2], [7.7], [0.5], 2.0)
    assert f.x_edges[0] == 2.0 and f.y_edges[0] == 6.0        # snapped to the cell grid
    assert f.fraction.sum() * 4.0 == pytest.approx(math.pi * 0.25, rel=0.02)
    with pytest.raises(ValueError, match="cell"):
        solid_fraction_field([0.0], [0.0], [1.0], 0.0)
    with pytest.raises(ValueError, match="samples"):
        solid_fraction_field([0.0], [0.0], [1.0], 1.0, samples=0)
    with pytest.raises(ValueError, match="bounds"):
        solid_fraction_field([0.0], [0.0], [1.0], 1.0, bounds=(1, 0, 0, 1))
    with pytest.raises(ValueError, match="method"):
        solid_fraction_field([0.0], [0.0], [1.0], 1.0, method="exact")
    with pytest.raises(ValueError, match="no disks"):
        solid_fraction_field([], [], [], 1.0)
    e = solid_fraction_field([], [], [], 1.0, bounds=(0, 2, 0, 1))
    assert e.fraction.shape == (1, 2) and e.fraction.sum() == 0.0
