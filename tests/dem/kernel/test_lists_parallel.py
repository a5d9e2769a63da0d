"""The parallel kernels' rebuild functions (dem.lists_parallel) return exactly the lists of
their serial twins (dem.neighbours), for any split of the disks into thread ranges."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dem.lists_parallel import (
    KICK_SHIFT,
    build_pair_list_parallel,
    build_wall_list_parallel,
    check_bounds,
    even_bounds,
    kick_bounds,
    split_cost_parallel,
    transfer_history_parallel,
)
from dem.neighbours import (
    ROOM_PER_DISK,
    build_pair_list,
    build_wall_list,
    split_cost,
    transfer_history,
)


def _bounds(rng: np.random.Generator, n: int, nch: int) -> np.ndarray:
    """Random thread ranges (some may be empty) covering 0..n."""
    cuts = np.sort(rng.integers(0, n + 1, nch - 1))
    return np.concatenate([[0], cuts, [n]]).astype(np.int64)


def _segments(rng: np.random.Generator, ns: int) -> np.ndarray:
    seg = np.zeros((ns, 14))
    p = rng.uniform(-5.0, 5.0, (ns, 4))
    d = p[:, 2:] - p[:, :2] + 1e-3
    length = np.hypot(d[:, 0], d[:, 1])
    seg[:, 0:4] = p
    seg[:, 2:4] = p[:, :2] + d
    seg[:, 4] = d[:, 0] / length
    seg[:, 5] = d[:, 1] / length
    seg[:, 6] = length
    return seg


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(0, 150), nch=st.integers(1, 4),
       spread=st.sampled_from([0.5, 3.0, 20.0]), skin=st.sampled_from([0.0, 0.1, 1.5]))
def test_parallel_rebuild_equals_serial(seed, n, nch, spread, skin):
    """Pair list, history transfer, wall list and cost split: bit-identical to serial."""
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-spread, spread, (2, n))
    r = rng.uniform(0.1, 0.5, n)
    b = _bounds(rng, n, nch)
    s0, j0 = build_pair_list(x, y, r, skin)
    s1, j1 = build_pair_list_parallel(x, y, r, skin, b)
    assert np.array_equal(s0, s1) and np.array_equal(j0, j1)
    # history carried from a list built at moved positions
    x2 = x + rng.normal(0.0, 0.3, n)
    s2, j2 = build_pair_list(x2, y, r, skin)
    hist = rng.normal(size=(j2.shape[0], 2))
    assert np.array_equal(transfer_history(s2, j2, hist, s0, j0),
                          transfer_history_parallel(s2, j2, hist, s0, j0, b))
    seg = _segments(rng, 5)
    w0 = build_wall_list(x, y, r, skin, seg)
    w1 = build_wall_list_parallel(x, y, r, skin, seg, b)
    assert np.array_equal(w0[0], w1[0]) and np.array_equal(w0[1], w1[1])
    assert np.array_equal(split_cost(s0, j0, x, y, r, nch, w0[0]),
                          split_cost_parallel(s0, j0, x, y, r, w0[0], b))


def test_pair_list_parallel_retries_when_a_range_overflows():
    """A range holding more pairs than its first buffer (ROOM_PER_DISK per disk) is built
    again with more room, not truncated: here every disk overlaps every other."""
    n = 4 * ROOM_PER_DISK
    rng = np.random.default_rng(3)
    x, y = rng.uniform(0.0, 0.1, (2, n))
    r = np.full(n, 1.0)
    s0, j0 = build_pair_list(x, y, r, 0.0)
    assert j0.shape[0] == n * (n - 1) // 2 > ROOM_PER_DISK * n
    s1, j1 = build_pair_list_parallel(x, y, r, 0.0, even_bounds(n, 2))
    assert np.array_equal(s0, s1) and np.array_equal(j0, j1)


def test_even_bounds():
    assert even_bounds(0, 2).tolist() == [0, 0, 0]
    assert even_bounds(7, 2).tolist() == [0, 3, 7]


@pytest.mark.parametrize("bounds", [[1, 5], [0, 4], [0, 3, 2, 5], [5]])
def test_bad_bounds_are_refused(bounds):
    """Ranges that do not cover the disks once, in order, raise a ValueError naming
    ``bounds`` (instead of lists with holes or rows built twice)."""
    x = np.arange(5.0)
    r = np.full(5, 0.6)
    b = np.array(bounds, dtype=np.int64)
    with pytest.raises(ValueError, match="bounds"):
        build_pair_list_parallel(x, np.zeros(5), r, 0.1, b)
    with pytest.raises(ValueError, match="bounds"):
        build_wall_list_parallel(x, np.zeros(5), r, 0.1, np.zeros((0, 14)), b)


@settings(deadline=None)  # the first example compiles kick_bounds
@given(n=st.integers(0, 5000), cuts=st.lists(st.floats(0, 1), min_size=0, max_size=3),
       num=st.integers(0, 7))
def test_kick_bounds_lie_between_the_force_split_and_equal_counts(n, cuts, num):
    # any force split: the kick ranges cover the disks once, in order, each bound between
    # the force split's and the even split's (rounded down), at both ends of the shift
    pb = np.array([0, *sorted(int(f * n) for f in cuts), n], dtype=np.int64)
    nch = pb.shape[0] - 1
    even = even_bounds(n, nch)
    kb = kick_bounds(pb, n, num, 7)
    check_bounds(kb, n)
    assert np.all(kb >= np.minimum(pb, even)) and np.all(kb <= np.maximum(pb, even))
    assert kick_bounds(pb, n, 0, 7).tolist() == pb.tolist()
    assert kick_bounds(pb, n, 7, 7).tolist() == even.tolist()
    assert kick_bounds(pb, n).tolist() == kick_bounds(pb, n, *KICK_SHIFT).tolist()


@pytest.mark.parametrize("num, den", [(-1, 5), (6, 5), (0, 0)])
def test_kick_bounds_refuse_a_shift_outside_0_1(num, den):
    with pytest.raises(ValueError, match="num / den must lie in"):
        kick_bounds(np.array([0, 3, 10]), 10, num, den)


def test_cache_compiled_against_another_neighbours_module_is_dropped():
    """The functions here have dem.neighbours compiled in, which Numba's cache does not
    check: a stamp of its source beside the cache makes a stale cache recompile."""
    import hashlib
    from pathlib import Path

    import dem.lists_parallel as lp
    import dem.neighbours as nb

    mark = Path(lp.build_pair_list_parallel._cache._cache_path) / lp.NEIGHBOURS_STAMP
    if not mark.parent.is_dir():
        pytest.skip("no writable Numba cache directory")
    want = hashlib.sha256(Path(nb.__file__).read_bytes()).hexdigest()[:16]
    assert mark.read_text() == want  # written at import
    assert lp.forget_stale_cache() is False
    mark.write_text("0" * 16)  # as if compiled against an older dem.neighbours
    assert lp.forget_stale_cache() is True
    assert mark.read_text() == want
    # the index is emptied: the next process compiles and caches again
    assert lp.build_pair_list_parallel._cache._cache_file._load_index() == {}
