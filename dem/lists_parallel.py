"""The neighbour-list rebuild of the parallel kernels, split over the threads.

Each function returns exactly what its serial twin in :mod:`dem.neighbours` returns, bit
for bit: the threads run the same per-disk code (:func:`dem.neighbours.pair_rows`,
:func:`~dem.neighbours.transfer_rows`, :func:`~dem.neighbours.wall_counts` /
:func:`~dem.neighbours.wall_fill`, :func:`~dem.neighbours.disk_costs`) on contiguous
ranges of disks, ``bounds[c] <= i < bounds[c + 1]`` for thread ``c``; what is
sequential (the prefix sums, the cost split) stays serial. The parallel kernels
(``advance_parallel``, ``advance_team`` in :mod:`dem.kernel`) call them between their
parallel regions with their current chunk split as ``bounds``, so that each thread
builds the rows it will read in the next force phases; there the serial rebuild was an
Amdahl term of the 2-thread step (``docs/performance.md``).

Each call opens one or two Numba ``prange`` regions (~2 µs each on two threads), so for
a handful of disks the serial functions are faster; the results are the same.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

import dem.neighbours as _neighbours
from dem.cache_stamp import forget_stale
from dem.neighbours import (
    ROOM_PER_DISK,
    cell_sort,
    disk_costs,
    pair_rows,
    split_by_costs,
    transfer_rows,
    wall_counts,
    wall_fill,
)


@njit(cache=True)
def even_bounds(n, nch):
    """``nch`` ranges of (nearly) equal length over ``n`` disks, as ``bounds``.

    Examples
    --------
    >>> even_bounds(10, 3).tolist()
    [0, 3, 6, 10]
    """
    b = np.empty(nch + 1, dtype=np.int64)
    for c in range(nch + 1):
        b[c] = c * n // nch
    return b


#: where the team kernel's threads split their kicks: this fraction (numerator,
#: denominator) of the way from the force split ``pb`` to equal counts of disks
KICK_SHIFT = (2, 5)


@njit(cache=True)
def kick_bounds(pb, n, num=KICK_SHIFT[0], den=KICK_SHIFT[1]):
    """The team kernel's kick ranges: ``num / den`` (default :data:`KICK_SHIFT`) of the
    way from the force split ``pb`` to equal counts of the ``n`` disks, rounded down; the
    ranges still cover the disks once, in order (``0 <= num <= den``).

    ``pb`` balances the force phases, which cost per pair; a kick costs per disk, so on
    ``pb`` the chunk with the fewer, busier disks waits for the other's kick at every
    step (bench_kink, N = 1,116: 476 and 640 disks). Kicking on equal counts instead
    would move the rows between the threads' ranges to the other core and back at each
    step; part of the way is best. Measured (team kernel,
    bench_kink, N = 1,116, 30 interleaved rounds of 1,000 steps, median against ``pb``):
    1/5, 2/5, 3/5 and all of the way gave +2.6 %, +4.3 %, +3.0 % and −3.3 %
    (``docs/performance.md``; also for 400 and 4,000 disks). A disk's kick does
    not depend on the thread that makes it, so neither do the results.

    Examples
    --------
    >>> kick_bounds(np.array([0, 476, 1116]), 1116).tolist()
    [0, 508, 1116]
    >>> kick_bounds(np.array([0, 476, 1116]), 1116, 0, 1).tolist()  # the force split
    [0, 476, 1116]
    """
    if not (den > 0 and 0 <= num <= den):
        raise ValueError("kick_bounds: the shift num / den must lie in [0, 1] (den > 0)")
    nch = pb.shape[0] - 1
    kb = np.empty(nch + 1, dtype=np.int64)
    for c in range(nch + 1):
        kb[c] = ((den - num) * pb[c] + num * (c * n // nch)) // den
    return kb


@njit(cache=True)
def check_bounds(bounds, n):
    """Refuse thread ranges that do not cover the ``n`` disks once, in order.

    Examples
    --------
    >>> check_bounds(even_bounds(5, 2), 5)
    >>> check_bounds(np.array([0, 3, 2, 5]), 5)
    Traceback (most recent call last):
    ...
    ValueError: bounds: the thread ranges must start at 0, never decrease and end at n, the number of disks (rows)
    """
    ok = bounds.shape[0] >= 2 and bounds[0] == 0 and bounds[bounds.shape[0] - 1] == n
    for c in range(bounds.shape[0] - 1):
        if bounds[c + 1] < bounds[c]:
            ok = False
    if not ok:
        raise ValueError("bounds: the thread ranges must start at 0, never decrease and end "
                         "at n, the number of disks (rows)")


@njit(cache=True, parallel=True)
def build_pair_list_parallel(x, y, r, skin, bounds):
    """:func:`dem.neighbours.build_pair_list` with the rows built by ``nch`` threads
    (``bounds``).

    Parameters
    ----------
    x, y : ndarray of float64, shape (n,)
        Disk centres (m).
    r : ndarray of float64, shape (n,)
        Radii (m).
    skin : float
        Verlet skin (m).
    bounds : ndarray of int64, shape (nch + 1,)
        The threads' ranges of disks: ``bounds[0] = 0``, non-decreasing,
        ``bounds[nch] = n``.

    Returns
    -------
    start, nbr : ndarray of int64
        The half list in CSR form, identical to ``build_pair_list(x, y, r, skin)``.

    Examples
    --------
    >>> s, j = build_pair_list_parallel(np.array([0.0, 1.0, 5.0]), np.zeros(3),
    ...                                 np.full(3, 0.5), 0.1, even_bounds(3, 2))
    >>> s.tolist(), j.tolist()
    ([0, 1, 1, 1], [1])
    """
    n = x.shape[0]
    check_bounds(bounds, n)
    nch = bounds.shape[0] - 1
    start = np.zeros(n + 1, dtype=np.int64)
    if n == 0:
        return start, np.zeros(0, dtype=np.int64)
    rows = 0
    for c in range(nch):
        rows = max(rows, bounds[c + 1] - bounds[c])
    cap = ROOM_PER_DISK * rows + 16
    cnt = np.zeros(nch, dtype=np.int64)
    while True:
        buf = np.empty((nch, cap), dtype=np.int64)
        for c in prange(nch):
            i0 = bounds[c]
            i1 = bounds[c + 1]
            # every thread sorts the disks into cells itself: the sort is ~1/5 of the
            # build, and one thread's sorted copies would have to move to the other
            # cores' caches, which costs more than sorting again
            cells = cell_sort(x, y, r, skin)
            cnt[c] = pair_rows(i0, i1, x, y, r, skin, cells, buf[c], start[i0 + 1:i1 + 1])
        if cnt.min() >= 0:
            break
        cap *= 2
    off = np.zeros(nch + 1, dtype=np.int64)
    for c in range(nch):
        off[c + 1] = off[c] + cnt[c]
    nbr = np.empty(off[nch], dtype=np.int64)
    for c in prange(nch):
        i0 = bounds[c]
        i1 = bounds[c + 1]
        for k in range(cnt[c]):
            nbr[off[c] + k] = buf[c, k]
        for i in range(i0 + 1, i1 + 1):
            start[i] += off[c]
    return start, nbr


@njit(cache=True, parallel=True)
def transfer_history_parallel(old_start, old_nbr, old_val, new_start, new_nbr, bounds):
    """:func:`dem.neighbours.transfer_history` on the threads' ranges of rows
    ``bounds``.

    Examples
    --------
    >>> v = transfer_history_parallel(np.array([0, 1, 1]), np.array([1]),
    ...                               np.array([[0.25, 2.0]]), np.array([0, 1, 1]),
    ...                               np.array([1]), even_bounds(2, 2))
    >>> v.tolist()
    [[0.25, 2.0]]
    """
    check_bounds(bounds, new_start.shape[0] - 1)
    out = np.zeros((new_nbr.shape[0], old_val.shape[1]), dtype=np.float64)
    if old_val.shape[0] == 0:
        return out
    for c in prange(bounds.shape[0] - 1):
        transfer_rows(bounds[c], bounds[c + 1], old_start, old_nbr, old_val,
                      new_start, new_nbr, out)
    return out


@njit(cache=True, parallel=True)
def build_wall_list_parallel(x, y, r, skin, seg, bounds):
    """:func:`dem.neighbours.build_wall_list` with both sweeps on the threads' ranges
    ``bounds``.

    Examples
    --------
    >>> seg = np.zeros((1, 14)); seg[0, :7] = [-5, 0, 5, 0, 1, 0, 10]
    >>> s, k = build_wall_list_parallel(np.zeros(2), np.array([0.55, 3.0]), np.full(2, 0.5),
    ...                                 0.1, seg, even_bounds(2, 2))
    >>> s.tolist(), k.tolist()
    ([0, 1, 1], [0])
    """
    n = x.shape[0]
    check_bounds(bounds, n)
    nch = bounds.shape[0] - 1
    start = np.zeros(n + 1, dtype=np.int64)
    for c in prange(nch):
        i0 = bounds[c]
        i1 = bounds[c + 1]
        wall_counts(i0, i1, x, y, r, skin, seg, start[i0 + 1:i1 + 1])
    for i in range(n):
        start[i + 1] += start[i]
    out = np.empty(start[n], dtype=np.int64)
    for c in prange(nch):
        wall_fill(bounds[c], bounds[c + 1], x, y, r, skin, seg, start, out)
    return start, out


@njit(cache=True, parallel=True)
def split_cost_parallel(start, nbr, x, y, r, wstart, bounds):
    """:func:`dem.neighbours.split_cost` into ``nch = len(bounds) - 1`` chunks, the
    disks' costs computed by the threads on the ranges ``bounds`` (the current split).

    The weights are :mod:`dem.neighbours`' (``COST_DISK``, ``COST_CONTACT``,
    ``COST_ENTRY``), compiled in: :func:`forget_stale_cache` recompiles after they
    change.

    Examples
    --------
    >>> x = np.array([0.0, 1.0, 2.0, 10.0, 11.0, 20.0])
    >>> start = np.array([0, 2, 3, 3, 4, 4, 4]); nbr = np.array([1, 2, 2, 4])
    >>> split_cost_parallel(start, nbr, x, np.zeros(6), np.full(6, 0.6),
    ...                     np.zeros(7, dtype=np.int64), even_bounds(6, 2)).tolist()
    [0, 3, 6]
    """
    n = start.shape[0] - 1
    check_bounds(bounds, n)
    nch = bounds.shape[0] - 1
    cost = np.empty(n)
    for c in prange(nch):
        disk_costs(bounds[c], bounds[c + 1], start, nbr, x, y, r, wstart, cost)
    return split_by_costs(cost, nch)


#: the file beside this module's Numba cache that records which ``dem.neighbours`` the
#: cached functions were compiled against
NEIGHBOURS_STAMP = "lists_parallel.neighbours-stamp"


def forget_stale_cache() -> bool:
    """Drop this module's Numba cache when it was compiled against another
    :mod:`dem.neighbours`.

    Numba checks a cached function against its own file only, but the functions here
    have :mod:`dem.neighbours`' functions and constants compiled in (``pair_rows``,
    ``COST_DISK`` ...): after an edit or upgrade of that module they would go on running
    the old code. A hash of its source is kept beside the cache (:data:`NEIGHBOURS_STAMP`);
    when it differs, the cache index of every function here is flushed (they compile
    again on first use) and the new hash is written. Called once at import; returns
    True when it flushed. An unwritable cache directory is left as Numba leaves it.

    Examples
    --------
    >>> forget_stale_cache()  # at import it has already run: nothing to do
    False
    """
    funcs = (even_bounds, kick_bounds, check_bounds, build_pair_list_parallel,
             transfer_history_parallel, build_wall_list_parallel, split_cost_parallel)
    return forget_stale(funcs, [_neighbours], NEIGHBOURS_STAMP)


forget_stale_cache()
