"""Neighbour search: cell/hash lists against brute force, wall lists, history transfer,
and the engine's rebuild rule when a disk moves more than the skin in one step."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dem
from dem.neighbours import (
    build_pair_list,
    build_pair_list_brute,
    build_wall_list,
    cell_sort,
    transfer_history,
)


def _pairs(start: np.ndarray, nbr: np.ndarray) -> set[tuple[int, int]]:
    out = set()
    for i in range(len(start) - 1):
        row = nbr[start[i]:start[i + 1]].tolist()
        assert len(row) == len(set(row)), f"duplicate neighbour in row {i}"
        for j in row:
            assert j > i, "half list: neighbours j > i only"
            out.add((i, int(j)))
    return out


def _config(seed: int, n: int, mode: str, scale: float, poly: float):
    """Random disk configurations: uniform, clustered (several tight clumps plus a few
    strays), far-flung (huge coordinates, a few disks far from the rest)."""
    rng = np.random.default_rng(seed)
    r0 = 0.5
    r = r0 * (1.0 - poly * rng.random(n))
    if mode == "uniform":
        x, y = rng.uniform(-scale, scale, (2, n))
    elif mode == "clustered":
        k = max(1, n // 10)
        centres = rng.uniform(-scale, scale, (k, 2))
        c = rng.integers(0, k, n)
        x = centres[c, 0] + rng.normal(0.0, r0, n)
        y = centres[c, 1] + rng.normal(0.0, r0, n)
    else:  # far-flung
        x, y = rng.uniform(-3.0, 3.0, (2, n))
        far = rng.random(n) < 0.3
        x[far] = rng.choice([-1.0, 1.0], far.sum()) * 10.0 ** rng.uniform(3, 9, far.sum())
        y[far] = rng.uniform(-1e6, 1e6, far.sum())
    return x, y, r


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(0, 120),
       mode=st.sampled_from(["uniform", "clustered", "far"]),
       scale=st.sampled_from([1.0, 5.0, 30.0, 1e4]), poly=st.floats(0.0, 0.9),
       skin_frac=st.sampled_from([0.0, 0.01, 0.2, 1.0]))
def test_pair_list_matches_brute_force(seed, n, mode, scale, poly, skin_frac):
    """Same set of pairs as the O(n^2) reference (set equality, any ordering)."""
    x, y, r = _config(seed, n, mode, scale, poly)
    skin = skin_frac * 0.5
    bs, bn = build_pair_list_brute(x, y, r, skin)
    lists = []
    # the default cell layout, then always hashed (0) and dense up to a million cells
    for max_cells in (-1, 0, 10**6):
        start, nbr = build_pair_list(x, y, r, skin, max_cells)
        assert start.shape == (n + 1,) and start[0] == 0 and np.all(np.diff(start) >= 0)
        assert _pairs(start, nbr) == _pairs(bs, bn)
        lists.append((start, nbr))
    # dense and hashed cells give the same CSR arrays, not only the same pairs
    for start, nbr in lists[1:]:
        assert np.array_equal(start, lists[0][0]) and np.array_equal(nbr, lists[0][1])


def test_cell_layout_choice():
    """A compact packing gets the dense grid; one disk thrown far away makes the grid
    too large for the disks, and the cells are hashed (O(n) memory either way)."""
    xs, ys = np.meshgrid(np.arange(30.0), np.arange(30.0))
    x, y = xs.ravel(), ys.ravel()
    r = np.full(x.size, 0.5)
    dense = cell_sort(x, y, r, 0.1)
    assert dense[0] and dense[1] * dense[2] == dense[3] and dense[3] <= 8 * x.size + 64
    x[0] = 1e6
    hashed = cell_sort(x, y, r, 0.1)
    assert not hashed[0] and hashed[3] < 4 * x.size and hashed[11].shape == (x.size,)
    assert np.array_equal(build_pair_list(x, y, r, 0.1)[1], build_pair_list_brute(x, y, r, 0.1)[1])


def test_pair_list_cases():
    """Touching disks, coincident centres and exactly-at-cutoff pairs."""
    r = np.full(3, 0.5)
    # overlapping, coincident, far
    s, j = build_pair_list(np.array([0.0, 0.0, 10.0]), np.zeros(3), r, 0.0)
    assert _pairs(s, j) == {(0, 1)}
    # exactly at r_i + r_j + skin: strictly less-than, so not listed (as the brute force)
    s, j = build_pair_list(np.array([0.0, 1.1]), np.zeros(2), r[:2], 0.1)
    sb, jb = build_pair_list_brute(np.array([0.0, 1.1]), np.zeros(2), r[:2], 0.1)
    assert _pairs(s, j) == _pairs(sb, jb)
    # a dense lattice: every disk has its 6 hex neighbours (within skin)
    xs, ys = np.meshgrid(np.arange(10.0), np.arange(10.0) * math.sqrt(3) / 2)
    xs = xs + 0.5 * (np.arange(10)[:, None] % 2)
    s, j = build_pair_list(xs.ravel(), ys.ravel(), np.full(100, 0.5), 0.05)
    sb, jb = build_pair_list_brute(xs.ravel(), ys.ravel(), np.full(100, 0.5), 0.05)
    assert _pairs(s, j) == _pairs(sb, jb) and len(_pairs(s, j)) == 9 * 10 + 10 * 9 * 2 - 9


def _seg_table(segs: np.ndarray) -> np.ndarray:
    seg = np.zeros((len(segs), 14))
    for k, (x0, y0, x1, y1) in enumerate(segs):
        L = math.hypot(x1 - x0, y1 - y0)
        seg[k, :7] = [x0, y0, x1, y1, (x1 - x0) / L, (y1 - y0) / L, L]
    return seg


def _point_segment_distance(px, py, x0, y0, x1, y1):
    dx, dy = x1 - x0, y1 - y0
    lam = np.clip(((px - x0) * dx + (py - y0) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
    return np.hypot(px - (x0 + lam * dx), py - (y0 + lam * dy))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(0, 60), ns=st.integers(1, 12),
       skin=st.sampled_from([0.0, 0.05, 0.5]))
def test_wall_list_matches_brute_force(seed, n, ns, skin):
    """Disk i lists segment s iff its centre is within r_i + skin of the segment."""
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-5.0, 5.0, (ns, 4))
    pts[:, 2:] += 0.1 * np.sign(pts[:, 2:] - pts[:, :2] + 1e-9)  # no zero-length segment
    seg = _seg_table(pts)
    x, y = rng.uniform(-6.0, 6.0, (2, n))
    r = rng.uniform(0.05, 1.0, n)
    start, lst = build_wall_list(x, y, r, skin, seg)
    got = {(i, int(s)) for i in range(n) for s in lst[start[i]:start[i + 1]]}
    want = {(i, s) for i in range(n) for s in range(ns)
            if _point_segment_distance(x[i], y[i], *pts[s]) < r[i] + skin}
    assert got == want


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 80), move=st.floats(0.0, 1.5))
def test_transfer_history_keeps_surviving_pairs(seed, n, move):
    """After a rebuild, each pair present before keeps its value; new pairs start at 0."""
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(0.0, 6.0, (2, n))
    r = rng.uniform(0.3, 0.5, n)
    s0, j0 = build_pair_list(x, y, r, 0.2)
    hist = rng.normal(size=(j0.shape[0], 2))  # rows: (tangential spring, dashpot force)
    old = {(i, int(j0[k])): tuple(hist[k]) for i in range(n) for k in range(s0[i], s0[i + 1])}
    x2 = x + rng.normal(0.0, move, n)
    y2 = y + rng.normal(0.0, move, n)
    s1, j1 = build_pair_list(x2, y2, r, 0.2)
    new = transfer_history(s0, j0, hist, s1, j1)
    assert new.shape == (j1.shape[0], 2)
    for i in range(n):
        for k in range(s1[i], s1[i + 1]):
            assert tuple(new[k]) == old.get((i, int(j1[k])), (0.0, 0.0))


def test_transfer_history_empty():
    s = np.zeros(4, dtype=np.int64)
    out = transfer_history(s, np.zeros(0, np.int64), np.zeros((0, 2)), np.array([0, 1, 1, 1]),
                           np.array([2]))
    assert out.tolist() == [[0.0, 0.0]]


# ----------------------------------------------------------------- skin violation
# impact_normal: striker at 5 m/s, dt = 0.02 t_c ~ 5e-5 s, i.e. 2.6e-4 m per step.  A skin
# of 1e-6 m (and one of about half the step displacement) is violated at every step: the
# engine must rebuild the lists whenever a disk has moved more than skin/2 and so still
# see the contact.  The collision must then be the same as with the default skin (0.2 R):
# the same pair enters the force loop at the same step, so the results are bit-identical.
@pytest.mark.parametrize("skin_per_step", [0.004, 0.5, 1.0])
def test_fast_disk_violating_the_skin_still_collides(skin_per_step):
    speed = 5.0
    base = dem.load_scene("impact_normal", speed=speed, restitution=1.0, duration=0.04)
    skin = skin_per_step * speed * base.dt
    fast = dem.load_scene("impact_normal", speed=speed, restitution=1.0, duration=0.04,
                          run__skin=skin)
    assert fast.skin == pytest.approx(skin) and fast.skin <= speed * fast.dt * (1 + 1e-12)
    ref = dem.run(base, progress=False)
    res = dem.run(fast, progress=False)
    m = fast.mass
    # elastic head-on impact of equal disks: the velocities are exchanged
    assert res.series["px_target"][-1] / m[1] == pytest.approx(speed, rel=1e-3)
    assert abs(res.series["px_striker"][-1] / m[0]) < 1e-3 * speed
    for k in ("px_striker", "px_target", "kinetic", "elastic"):
        assert np.array_equal(res.series[k], ref.series[k]), k
    # the striker moves speed*dt > skin/2 per step before the impact: one rebuild per step
    steps_before = int(0.1 / speed / fast.dt)
    assert res.meta["neighbour_rebuilds"] >= steps_before
    assert ref.meta["neighbour_rebuilds"] < steps_before / 4  # default skin: ~1 in 19 steps


# impact_wall: a disk at 5 m/s hits the floor obliquely, 3.9e-4 m per step. The wall list
# holds the segments within r + skin and only the disk moves, so it must be rebuilt when
# the disk has moved more than the whole skin (dem.kernel.snippets.WALL_STALE): with a skin of
# half a step's displacement or less, at every step before the impact. The impact must be
# the one of the default skin, bit for bit.
@pytest.mark.parametrize("skin_per_step", [0.004, 0.5])
def test_fast_disk_violating_the_wall_skin_still_hits_the_floor(skin_per_step):
    speed = 5.0
    base = dem.load_scene("impact_wall", speed=speed, duration=0.1)
    fast = dem.load_scene("impact_wall", speed=speed, duration=0.1,
                          run__skin=skin_per_step * speed * base.dt)
    ref = dem.run(base, progress=False)
    res = dem.run(fast, progress=False)
    assert ref.series["py"][-1] > 0.0  # it bounced
    for k in ("px", "py", "kinetic", "elastic", "dissipated", "terrain_fy"):
        assert np.array_equal(res.series[k], ref.series[k]), k
    n_steps = round(0.1 / fast.dt)
    assert res.meta["wall_rebuilds"] >= n_steps - 1  # it moves > skin every step
    assert ref.meta["wall_rebuilds"] < n_steps / 20


def test_wall_list_is_rebuilt_only_after_a_whole_skin():
    # free fall, no contacts: the wall list is stale once a disk has fallen more than the
    # whole skin since the last build (the segments do not move), so the rebuilds come
    # every skin of fall (plus at most one step's overshoot), not every half skin
    scene = dem.load_scene("free_fall")
    res = dem.run(scene, progress=False)
    g = scene.effects["gravity"].values["g"]
    t = scene.run.duration
    fall = 0.5 * g * t**2  # from rest
    overshoot = g * t * scene.dt  # the most a disk moves in one step
    assert fall / (scene.skin + overshoot) - 1 <= res.meta["wall_rebuilds"]
    assert res.meta["wall_rebuilds"] <= fall / scene.skin + 1 < 2 * fall / scene.skin - 1


# ----------------------------------------------------------------- rebuild schedule
def test_sorted_rows():
    rng = np.random.default_rng(3)
    x, y = rng.random(400), rng.random(400)
    s, j = build_pair_list(x, y, np.full(400, 0.02), 0.01)
    for i in range(400):
        row = j[s[i]:s[i + 1]]
        assert np.all(np.diff(row) > 0), f"row {i} not ascending"


@pytest.mark.parametrize("name, kw", [
    ("bench_kink", {"n_particles": 300, "n_steps": 30000}),  # friction, terrain
    ("s2_zhao2017", {"duration": 0.004}),                    # bonds, local damping
])
def test_results_do_not_depend_on_the_skin(name, kw):
    """Rows are sorted by neighbour index and entries out of contact carry no history,
    so a serial run is the same bit for bit whatever the skin, i.e. whenever the lists
    are rebuilt; here the two skins differ 8-fold (rebuild counts ~8x apart), which also
    checks that the drift-corrected pair check and the wall check never miss a contact."""
    base = dem.load_scene(name, **kw)
    runs = [dem.run(dem.load_scene(name, **kw, run__skin=base.skin * f), progress=False)
            for f in (0.25, 2.0)]
    a, b = runs
    assert a.meta["neighbour_rebuilds"] > 4 * b.meta["neighbour_rebuilds"] > 0
    assert a.meta["wall_rebuilds"] > 4 * b.meta["wall_rebuilds"] > 0
    for k in ("px", "py", "kinetic", "elastic", "dissipated"):
        assert np.array_equal(a.series[k], b.series[k]), k
    for sa, sb in zip(a.snapshots, b.snapshots, strict=True):
        assert np.array_equal(sa["x"], sb["x"]) and np.array_equal(sa["y"], sb["y"])


def test_pair_check_ignores_a_common_drift():
    """A block translating as a whole does not rebuild its pair list (only the wall list
    follows it), and its contacts are unaffected."""
    scene = dem.load_scene("free_fall")
    res = dem.run(scene, progress=False)
    # free fall: every disk moves the same way, so the drift-corrected displacement is 0
    assert res.meta["neighbour_rebuilds"] == 0
    assert res.meta["wall_rebuilds"] > 0


def test_split_cost_counts_wall_contacts():
    """Chunks are balanced by estimated cost; disks touching the terrain cost more."""
    from dem.neighbours import COST_CONTACT, COST_DISK, split_cost

    n = 10
    x = np.arange(n, dtype=float) * 10.0  # far apart: no pairs
    start = np.zeros(n + 1, dtype=np.int64)
    nbr = np.zeros(0, dtype=np.int64)
    r = np.ones(n)
    no_walls = np.zeros(n + 1, dtype=np.int64)
    assert split_cost(start, nbr, x, np.zeros(n), r, 2, no_walls).tolist() == [0, 5, 10]
    # disks 0-2 each on one segment: they weigh COST_DISK + COST_CONTACT
    wstart = np.concatenate([[0], np.minimum(np.arange(1, n + 1), 3)]).astype(np.int64)
    b = split_cost(start, nbr, x, np.zeros(n), r, 2, wstart)
    total = n * COST_DISK + 3 * COST_CONTACT
    cum = np.cumsum([COST_DISK + (COST_CONTACT if i < 3 else 0.0) for i in range(n)])
    assert b[0] == 0 and b[2] == n
    assert cum[b[1] - 1] >= total / 2 > (cum[b[1] - 2] if b[1] > 1 else 0.0)
    assert b[1] < 5  # the terrain disks pull the split toward them


def test_no_pair_list_without_disk_contact():
    """A scene without the ``contact`` effect never builds a pair list: the burst scene
    starts every disk at one point (all pairs overlap), where a pair list would hold
    n(n-1)/2 entries and cost O(n²) at every rebuild; its kernel calls no_pair_list, the
    list stays empty through the rebuilds, and a scene with contact still builds one."""
    from dem.engine import Engine
    from dem.kernel import ST_REBUILDS

    scene = dem.load_scene("burst_kink", n_particles=400, placement="corner", mass_speed=20.0)
    eng = Engine(scene)
    src = open(eng.kernel_path).read()
    assert "no_pair_list(x, y, r, skin)" in src and "build_pair_list(x, y, r, skin)" not in src
    assert eng.state["nl_j"].shape == (0,)
    eng.advance(2000)
    assert eng.state["status"][ST_REBUILDS] > 0            # it did rebuild
    assert eng.state["nl_j"].shape == (0,)
    assert np.all(eng.state["nl_start"] == 0)
    with_contact = Engine(dem.load_scene("bench_kink", n_particles=200))
    assert with_contact.state["nl_j"].shape[0] > 0
    assert "build_pair_list(x, y, r, skin)" in open(with_contact.kernel_path).read()
