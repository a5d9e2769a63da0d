"""The neighbour-rebuild functions of the parallel kernels (``dem.lists_parallel``, 2
threads) against the serial ones of ``dem.neighbours``.

Checks that they return exactly the serial lists on bench_kink snapshots (1, 2 and 3
ranges) and prints the time of each function, serial and on 2 threads, best of 5 x
``reps`` calls from Python; the serial pair list with the cells hashed
(``max_cells=0``) instead of on the dense grid; then the cell sort, and the pair rows on
two threads from one cell sort (made by one thread) against every thread sorting for
itself — the choice ``build_pair_list_parallel`` makes.

Usage::

    python benchmarks/bench_lists_parallel.py
"""

from __future__ import annotations

import time

import numba
import numpy as np
from numba import njit, prange

import dem
from dem.lists_parallel import (
    build_pair_list_parallel,
    build_wall_list_parallel,
    even_bounds,
    split_cost_parallel,
    transfer_history_parallel,
)
from dem.neighbours import (
    build_pair_list,
    build_wall_list,
    cell_sort,
    pair_rows,
    split_cost,
    transfer_history,
)


def best(f, reps: int) -> float:
    f()
    b = np.inf
    for _ in range(5):
        t = time.perf_counter()
        for _ in range(reps):
            f()
        b = min(b, (time.perf_counter() - t) / reps)
    return b * 1e6


@njit(parallel=True)
def _sort_and_rows(x, y, r, skin, nch, reps):
    """The cell sort (one thread) followed by the rows on ``nch`` ranges."""
    n = x.shape[0]
    tot = 0
    for _ in range(reps):
        start = np.zeros(n + 1, dtype=np.int64)
        cells = cell_sort(x, y, r, skin)
        buf = np.empty((nch, 8 * (n // nch + 1) + 16), dtype=np.int64)
        cnt = np.zeros(nch, dtype=np.int64)
        for c in prange(nch):
            i0 = c * n // nch
            i1 = (c + 1) * n // nch
            cnt[c] = pair_rows(i0, i1, x, y, r, skin, cells, buf[c], start[i0 + 1:i1 + 1])
        tot += cnt[0]
    return tot


@njit(parallel=True)
def _rows_only(x, y, r, skin, cells, buf, start, cnt, nch, reps):
    """The rows on ``nch`` ranges from one cell sort made before (in both caches)."""
    n = x.shape[0]
    for _ in range(reps):
        for c in prange(nch):
            i0 = c * n // nch
            i1 = (c + 1) * n // nch
            cnt[c] = pair_rows(i0, i1, x, y, r, skin, cells, buf[c], start[i0 + 1:i1 + 1])
    return cnt


def main() -> None:
    numba.set_num_threads(2)
    for n in (1080, 10000):
        measure(n)


def measure(n: int) -> None:
    """Check and time the rebuild functions on a bench_kink snapshot of ``n`` disks."""
    scene = dem.load_scene("bench_kink", n_particles=n, n_steps=10**7)
    eng = dem.Engine(scene)
    eng.advance(3000 if n < 5000 else 300)
    s = eng.state
    x, y, r, skin, seg = s["x"], s["y"], eng.r, eng.skin, eng.seg
    a = build_pair_list(x, y, r, skin)
    w = build_wall_list(x, y, r, skin, seg)
    h = np.random.default_rng(0).random((s["nl_j"].shape[0], 2))
    for nch in (1, 2, 3):
        eb = even_bounds(x.shape[0], nch)
        b = build_pair_list_parallel(x, y, r, skin, eb)
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
        assert np.array_equal(transfer_history(s["nl_start"], s["nl_j"], h, *a),
                              transfer_history_parallel(s["nl_start"], s["nl_j"], h, *a, eb))
        wp = build_wall_list_parallel(x, y, r, skin, seg, eb)
        assert np.array_equal(w[0], wp[0]) and np.array_equal(w[1], wp[1])
        assert np.array_equal(split_cost(*a, x, y, r, nch, w[0]),
                              split_cost_parallel(*a, x, y, r, w[0], eb))
    reps = 200 if n < 5000 else 20
    N = scene.n_particles
    e2 = even_bounds(N, 2)
    rows = [
        ("pair list", lambda: build_pair_list(x, y, r, skin),
         lambda: build_pair_list_parallel(x, y, r, skin, e2)),
        ("transfer", lambda: transfer_history(s["nl_start"], s["nl_j"], h, *a),
         lambda: transfer_history_parallel(s["nl_start"], s["nl_j"], h, *a, e2)),
        ("wall list", lambda: build_wall_list(x, y, r, skin, seg),
         lambda: build_wall_list_parallel(x, y, r, skin, seg, e2)),
        ("split_cost", lambda: split_cost(*a, x, y, r, 2, w[0]),
         lambda: split_cost_parallel(*a, x, y, r, w[0], e2)),
    ]
    print(f"N = {N} (identical lists for 1, 2, 3 ranges)")
    for name, f1, f2 in rows:
        print(f"  {name:10s} serial {best(f1, reps):8.1f} us, 2 threads {best(f2, reps):8.1f} us")
    hashed = best(lambda: build_pair_list(x, y, r, skin, 0), reps)
    layout = "dense" if cell_sort(x, y, r, skin)[0] else "hashed"
    print(f"  pair list  serial, cells hashed instead of the dense grid ({layout} by default "
          f"here) {hashed:8.1f} us")
    cells = cell_sort(x, y, r, skin)
    buf = np.empty((2, 8 * N + 16), dtype=np.int64)
    start = np.zeros(N + 1, dtype=np.int64)
    cnt = np.zeros(2, dtype=np.int64)
    print(f"  cell sort alone {best(lambda: cell_sort(x, y, r, skin), reps):.1f} us")
    for nth in (1, 2):
        numba.set_num_threads(nth)
        t1 = best(lambda: _sort_and_rows(x, y, r, skin, 2, 1), reps)
        t2 = best(lambda: _rows_only(x, y, r, skin, cells, buf, start, cnt, 2, 1), reps)
        t3 = best(lambda: build_pair_list_parallel(x, y, r, skin, e2), reps)
        print(f"  {nth} thread(s): one sort, then the rows {t1:.1f} us; each thread sorts "
              f"(build_pair_list_parallel) {t3:.1f} us; rows alone, from a sort already in "
              f"both caches {t2:.1f} us")
    numba.set_num_threads(2)


if __name__ == "__main__":
    main()
