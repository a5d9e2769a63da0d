"""dem.packing: dense polydisperse block packings and bonds between touching disks."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from dem.packing import Packing, coordination_number, dense_block, make_bonds


def _max_overlap(p: Packing) -> float:
    """Largest overlap between two disks, relative to the smaller radius."""
    pairs = cKDTree(np.c_[p.u, p.v]).query_pairs(2.0 * p.r.max(), output_type="ndarray")
    if len(pairs) == 0:
        return -np.inf
    i, j = pairs.T
    ov = p.r[i] + p.r[j] - np.hypot(p.u[i] - p.u[j], p.v[i] - p.v[j])
    return float(np.max(ov / np.minimum(p.r[i], p.r[j])))


def _block(n: int, r_min: float, r_max: float, aspect: float = 2.0) -> tuple[float, float]:
    mean_r2 = (r_min**2 + r_min * r_max + r_max**2) / 3.0
    h = math.sqrt(n * math.pi * mean_r2 / 0.84 / aspect)
    return aspect * h, h


CASES = [  # (length, height, r_min, r_max): Zhao CI block, Lin block, square, narrow range
    (0.095, 0.0475, 0.75e-3, 2.25e-3),
    (0.094, 0.045, 0.2e-3, 1.0e-3),
    (*_block(3000, 1.0, 3.0, aspect=1.0), 1.0, 3.0),
    (*_block(2000, 1.0, 1.5, aspect=4.0), 1.0, 1.5),
]


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("case", CASES)
def test_no_overlaps_inside_rectangle_radii_in_range(case, seed):
    length, height, a, b = case
    p = dense_block(length, height, a, b, rng=np.random.default_rng(seed))
    assert p.n > 100
    assert _max_overlap(p) <= 1e-6, "overlap above 1e-6 of the smaller radius"
    tol = 1e-9 * a
    assert np.all(p.u - p.r >= -tol) and np.all(p.u + p.r <= length + tol)
    assert np.all(p.v - p.r >= -tol) and np.all(p.v + p.r <= height + tol)
    assert p.r.min() >= a and p.r.max() <= b
    assert p.porosity == pytest.approx(1.0 - np.pi * np.sum(p.r**2) / (length * height))
    assert p.u.dtype == p.v.dtype == p.r.dtype == np.float64


@pytest.mark.parametrize("ratio, n", [(3.0, 1000), (3.0, 8000), (5.0, 1000), (5.0, 8000)])
def test_porosity_in_the_dense_random_band(ratio, n):
    """2D random packings of polydisperse disks: porosity ~0.13-0.2 (the packing
    fraction falls with the block size: the wall gaps weigh less)."""
    length, height = _block(n, 1.0, ratio)
    por = [dense_block(length, height, 1.0, ratio, rng=s).porosity for s in range(3)]
    assert all(0.12 <= x <= 0.20 for x in por), por
    assert np.ptp(por) < 0.01


def test_packing_is_disordered_and_radii_follow_the_distribution():
    length, height = _block(8000, 1.0, 3.0)
    p = dense_block(length, height, 1.0, 3.0, rng=5)
    # uniform in radius, except the r_min disks of the top fill (a thin top layer)
    at_min = p.r == 1.0
    assert at_min.mean() < 0.05
    assert np.all(p.v[at_min] > height - 0.25 * height)
    rr = p.r[~at_min]
    assert rr.mean() == pytest.approx(2.0, rel=0.02)
    hist, _ = np.histogram(rr, bins=4, range=(1.0, 3.0))
    assert hist.min() > 0.8 * hist.max()
    # no lattice order: the bond-angle distribution of touching pairs is broad
    bi, bj = make_bonds(p.u, p.v, p.r, 1e-9)
    ang = np.mod(np.arctan2(p.v[bj] - p.v[bi], p.u[bj] - p.u[bi]), np.pi / 3.0)
    hist, _ = np.histogram(ang, bins=6, range=(0, np.pi / 3.0))
    assert hist.min() > 0.5 * hist.max()


def test_uniform_area_distribution():
    p = dense_block(0.1, 0.05, 0.5e-3, 1.5e-3, rng=3, distribution="uniform_area")
    rr = p.r[p.r > 0.5e-3]
    # p(r) ∝ r on [a, b]: mean = 2(b³ − a³) / (3(b² − a²))
    a, b = 0.5e-3, 1.5e-3
    assert rr.mean() == pytest.approx(2 * (b**3 - a**3) / (3 * (b**2 - a**2)), rel=0.02)
    assert _max_overlap(p) <= 1e-6


def test_every_disk_touches_the_packing():
    """Each disk is placed tangent to two front elements, so the touching graph
    (gap ≤ 1e-9 r_min) is a single component: the block bonds into one piece."""
    for case in CASES[:2]:
        length, height, a, b = case
        p = dense_block(length, height, a, b, rng=11)
        bi, bj = make_bonds(p.u, p.v, p.r, 1e-9 * a)
        g = coo_matrix((np.ones(len(bi)), (bi, bj)), shape=(p.n, p.n))
        assert connected_components(g, directed=False)[0] == 1
        assert coordination_number(p.n, bi, bj) > 3.5


def test_reproducible_from_the_seed():
    args = (0.05, 0.025, 0.3e-3, 0.9e-3)
    p1 = dense_block(*args, rng=np.random.default_rng(42))
    p2 = dense_block(*args, rng=np.random.default_rng(42))
    p3 = dense_block(*args, rng=42)
    p4 = dense_block(*args, rng=np.random.default_rng(43))
    for p in (p2, p3):
        assert np.array_equal(p1.u, p.u) and np.array_equal(p1.v, p.v)
        assert np.array_equal(p1.r, p.r)
    assert p3.seed == 42 and p1.seed is None
    assert p4.n != p1.n or not np.array_equal(p1.u, p4.u)
    # the stored generator state reproduces it too
    g = np.random.default_rng()
    g.bit_generator.state = p1.rng_state
    assert np.array_equal(dense_block(*args, rng=g).u, p1.u)


def test_hex_method():
    p = dense_block(0.02, 0.01, 0.5e-3, 0.5e-3, rng=0, method="hex")
    assert p.method == "hex"
    assert _max_overlap(p) == pytest.approx(0.0, abs=1e-9)  # monodisperse: touching
    assert 0.08 < p.porosity < 0.2
    q = dense_block(0.02, 0.01, 0.4e-3, 0.5e-3, rng=0, method="hex")
    assert _max_overlap(q) < 0.0 and q.r.min() >= 0.4e-3
    assert np.array_equal(q.u, p.u)


@pytest.mark.parametrize("method, a, b, target", [("tangency", 0.5e-3, 1.5e-3, 0.3),
                                                  ("tangency", 0.5e-3, 1.5e-3, 0.45),
                                                  ("hex", 1.2e-3, 1.5e-3, 0.4)])
def test_target_porosity(method, a, b, target):
    p = dense_block(0.06, 0.03, a, b, rng=1, target_porosity=target, method=method)
    assert p.porosity == pytest.approx(target, abs=0.01)
    assert p.target_porosity == target
    assert p.r.min() >= a and p.r.max() <= b
    assert _max_overlap(p) < 0.0
    with pytest.raises(ValueError, match="hex lattice"):
        dense_block(0.06, 0.03, 0.5e-3, 1.5e-3, rng=1, target_porosity=0.3, method="hex")


def test_speed_2e4():
    length, height = _block(20_000, 1.0, 3.0)
    dense_block(length / 10, height / 10, 1.0, 3.0, rng=0)  # compile
    t0 = time.perf_counter()
    p = dense_block(length, height, 1.0, 3.0, rng=0)
    assert time.perf_counter() - t0 < 5.0
    assert p.n > 19_000


@pytest.mark.parametrize("kwargs, match", [
    (dict(length=0.1, height=0.05, r_min=2e-3, r_max=1e-3), "r_min"),
    (dict(length=-0.1, height=0.05, r_min=1e-3, r_max=2e-3), "length"),
    (dict(length=0.1, height=0.0, r_min=1e-3, r_max=2e-3), "height"),
    (dict(length=0.1, height=0.05, r_min=0.0, r_max=2e-3), "r_min"),
    (dict(length=0.1, height=0.05, r_min=1e-3, r_max=float("nan")), "r_max"),
    (dict(length=0.1, height=0.003, r_min=1e-3, r_max=2e-3), "2 r_max"),
    (dict(length=0.1, height=0.05, r_min=1e-3, r_max=2e-3, method="lattice"),
     "tangency, hex"),
    (dict(length=0.1, height=0.05, r_min=1e-3, r_max=2e-3, distribution="normal"),
     "uniform, uniform_area"),
    (dict(length=0.1, height=0.05, r_min=1e-3, r_max=2e-3, target_porosity=0.1),
     r"\[0.2, 0.9\)"),
])
def test_bad_input_raises(kwargs, match):
    with pytest.raises(ValueError, match=match):
        dense_block(rng=0, **kwargs)
    with pytest.raises(ValueError, match="rng"):
        dense_block(0.1, 0.05, 1e-3, 2e-3, rng="seed")


def _bonds_brute(x, y, r, tol):
    d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :]) - r[:, None] - r[None, :]
    i, j = np.nonzero(np.triu(d <= tol, k=1))
    return i, j


@pytest.mark.parametrize("seed", [0, 1])
def test_bonds_match_brute_force_gap_check(seed):
    p = dense_block(0.04, 0.02, 0.4e-3, 1.2e-3, rng=seed)
    rng = np.random.default_rng(seed)
    # perturb so that gaps span the tolerance
    x = p.u + rng.normal(0.0, 0.02e-3, p.n)
    y = p.v + rng.normal(0.0, 0.02e-3, p.n)
    for tol in (0.0, 0.04e-3, 0.2e-3):
        bi, bj = make_bonds(x, y, p.r, tol)
        ri, rj = _bonds_brute(x, y, p.r, tol)
        assert bi.dtype == bj.dtype == np.int64
        assert np.all(bi < bj)
        assert np.array_equal(np.lexsort((bj, bi)), np.arange(len(bi))), "sorted by (i, j)"
        assert set(zip(bi.tolist(), bj.tolist(), strict=True)) == set(
            zip(ri.tolist(), rj.tolist(), strict=True))


def test_make_bonds_edge_cases():
    bi, bj = make_bonds(np.zeros(1), np.zeros(1), np.ones(1), 0.1)
    assert bi.size == 0 and bj.size == 0 and bi.dtype == np.int64
    bi, bj = make_bonds(np.array([0.0, 2.1]), np.zeros(2), np.ones(2), 0.1)  # gap = tol
    assert bi.tolist() == [0]
    with pytest.raises(ValueError, match="gap_tolerance"):
        make_bonds(np.zeros(2), np.zeros(2), np.ones(2), -1.0)
    with pytest.raises(ValueError, match="shapes"):
        make_bonds(np.zeros(2), np.zeros(3), np.ones(2), 0.1)


def test_coordination_number():
    bi, bj = np.array([0, 0, 1]), np.array([1, 2, 2])
    assert coordination_number(4, bi, bj) == 1.5
    assert coordination_number(4, bi, bj, per_particle=True).tolist() == [2, 2, 2, 0]
    with pytest.raises(ValueError, match="n = 0"):
        coordination_number(0, bi, bj)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), r_min=st.floats(1e-4, 1.0), ratio=st.floats(1.0, 8.0),
       nl=st.floats(2.0, 40.0), nh=st.floats(2.0, 40.0))
def test_random_rectangles_never_overlap(seed, r_min, ratio, nl, nh):
    r_max = r_min * ratio
    p = dense_block(nl * r_max, nh * r_max, r_min, r_max, rng=seed)
    assert p.n >= 1
    if p.n > 1:
        assert _max_overlap(p) <= 1e-6
    tol = 1e-9 * r_min
    assert np.all(p.u - p.r >= -tol) and np.all(p.u + p.r <= p.length + tol)
    assert np.all(p.v - p.r >= -tol) and np.all(p.v + p.r <= p.height + tol)
