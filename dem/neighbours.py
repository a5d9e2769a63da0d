"""Neighbour search: hashed cell lists building Verlet (skin) lists in CSR form.

Pair lists are *half* lists: entry ``k`` in ``nl_start[i] <= k < nl_start[i + 1]``
holds a neighbour ``j > i`` whose surface lies within ``skin`` of disk ``i``'s
(``|x_i - x_j| < r_i + r_j + skin``), rows in ascending ``j``.  The engine rebuilds
the pair list when some disk's displacement since the last build, less a common drift
(the centre of the displacements' bounding box), exceeds ``skin / 2`` (both disks of a
pair move), and the wall list when some disk's absolute displacement plus the terrain's
own exceeds ``skin`` (a disk's wall list holds every segment within ``r_i + skin``, and
only the disk and the terrain move), so no contact can be missed between rebuilds
(:data:`dem.kernel.snippets.REBUILD_SRC`, :data:`dem.kernel.snippets.WALL_STALE`).  Because rows are
sorted and entries out of contact carry no history, *when* the lists are rebuilt does
not change a serial run by a single bit.

Cells form a dense grid over the disks' bounding box while it has at most ~8 cells per
disk; beyond that (a disk thrown far away would blow up the grid) they are hashed
(``(cx, cy)`` → slot of a table of size ~2N), where collisions only add candidates,
which the distance test removes (:func:`cell_sort`).  Work is O(N) for a bounded number
of disks per cell either way; the dense grid keeps neighbouring cells next to each other
in memory: bench_kink's pair list builds 2.5×, 3.4× and 3.6× faster than hashed for
1,116, 10,152 and 100,890 disks (``docs/performance.md``).

Contact history (the tangential spring of each pair or disk–segment contact) lives
in arrays aligned with the lists; :func:`transfer_history` carries it across a
rebuild by matching ``(i, j)``.

Each build is split into per-range helpers (:func:`cell_sort` and :func:`pair_rows`,
:func:`wall_counts` / :func:`wall_fill`, :func:`transfer_rows`, :func:`disk_costs`), which
the parallel kernels run on their threads (:mod:`dem.lists_parallel`, the same lists).
"""

from __future__ import annotations

import numpy as np
from numba import njit

_P1 = 73856093
_P2 = 19349663


@njit(cache=True)
def _hash(cx, cy, size):
    # size is a power of two: mix the bits, then mask (no integer division)
    h = (cx * _P1) ^ (cy * _P2)
    h ^= h >> 17
    h *= 0x2C1B3C6D
    h ^= h >> 15
    return h & (size - 1)


#: a dense grid of cells is used while it has at most this many cells per disk (plus
#: :data:`DENSE_MIN_CELLS`); a sparser one (a disk thrown far from the rest) is hashed
DENSE_CELLS_PER_DISK = 8
DENSE_MIN_CELLS = 64


@njit(cache=True)
def cell_sort(x, y, r, skin, max_cells=-1):
    """The disks sorted into cells of side ``2 max(r) + skin``.

    The first half of :func:`build_pair_list` (O(n), serial), shared with its parallel
    twin :func:`dem.lists_parallel.build_pair_list_parallel`. While the disks' bounding
    box holds at most ``max_cells`` cells (default, ``max_cells < 0``:
    ``DENSE_CELLS_PER_DISK * n + DENSE_MIN_CELLS``) the cells form a dense row-major grid
    (cell ``cy * nx + cx``): the three cells of a grid row next to a disk's are one
    contiguous run of the sorted disks. Otherwise (a disk far from the rest would make the
    grid huge) the cells are hashed into a table of ~2n slots, which keeps the work and the
    memory O(n) but scatters neighbouring cells over the table. Both give the same lists.

    Returns the tuple that :func:`pair_rows` reads: ``dense``, the grid's ``nx, ny`` (0 when
    hashed), the number of cells or slots ``size``, the slot starts ``counts``, each disk's
    cell ``(cx, cy)`` and the sorted copies ``sid, sx, sy, sr`` (a counting sort, stable:
    ascending disk index within a slot) and, when hashed, ``scx, scy`` (empty otherwise).
    ``n`` must be at least 1.

    Examples
    --------
    >>> x = np.array([0.0, 1.0, 5.0])
    >>> cells = cell_sort(x, np.zeros(3), np.full(3, 0.5), 0.1)
    >>> bool(cells[0]), cells[1], cells[2], cells[5].tolist()
    (True, 5, 1, [0, 0, 4])
    >>> bool(cell_sort(x, np.zeros(3), np.full(3, 0.5), 0.1, 0)[0])  # hashed
    False
    """
    n = x.shape[0]
    rmax = 0.0
    xmin = x[0]
    ymin = y[0]
    xmax = x[0]
    ymax = y[0]
    for i in range(n):
        rmax = max(rmax, r[i])
        xmin = min(xmin, x[i])
        ymin = min(ymin, y[i])
        xmax = max(xmax, x[i])
        ymax = max(ymax, y[i])
    cell = 2.0 * rmax + skin
    limit = DENSE_CELLS_PER_DISK * n + DENSE_MIN_CELLS if max_cells < 0 else max_cells
    # the grid's extent in floating point first: a far-flung disk must not overflow an int
    gx = np.floor((xmax - xmin) / cell) + 1.0
    gy = np.floor((ymax - ymin) / cell) + 1.0
    dense = gx * gy <= limit
    nx = 0
    ny = 0
    if dense:
        nx = int(gx)
        ny = int(gy)
        size = nx * ny
    else:
        size = 1
        while size < 2 * n:
            size *= 2
    cx = np.empty(n, dtype=np.int64)
    cy = np.empty(n, dtype=np.int64)
    slot = np.empty(n, dtype=np.int64)
    counts = np.zeros(size + 1, dtype=np.int64)
    for i in range(n):
        cx[i] = int(np.floor((x[i] - xmin) / cell))
        cy[i] = int(np.floor((y[i] - ymin) / cell))
        slot[i] = cy[i] * nx + cx[i] if dense else _hash(cx[i], cy[i], size)
        counts[slot[i] + 1] += 1
    for h in range(size):
        counts[h + 1] += counts[h]
    # the disks sorted by slot, with copies of what the distance test reads, so that a
    # slot's candidates are contiguous
    fill = counts[:-1].copy()
    sid = np.empty(n, dtype=np.int64)
    sx = np.empty(n)
    sy = np.empty(n)
    sr = np.empty(n)
    m = 0 if dense else n
    scx = np.empty(m, dtype=np.int64)
    scy = np.empty(m, dtype=np.int64)
    for i in range(n):
        q = fill[slot[i]]
        fill[slot[i]] += 1
        sid[q] = i
        sx[q] = x[i]
        sy[q] = y[i]
        sr[q] = r[i]
    if not dense:
        for q in range(n):
            scx[q] = cx[sid[q]]
            scy[q] = cy[sid[q]]
    return dense, nx, ny, size, counts, cx, cy, sid, sx, sy, sr, scx, scy


@njit(cache=True)
def _sort_row(out, s0, p):
    """Sort ``out[s0:p]`` in place (insertion sort: a row has a handful of entries)."""
    for a in range(s0 + 1, p):
        v = out[a]
        b = a - 1
        while b >= s0 and out[b] > v:
            out[b + 1] = out[b]
            b -= 1
        out[b + 1] = v


@njit(cache=True, inline="always")
def _in_reach(xi, yi, ri, xj, yj, rj, skin):
    """Whether two disks' surfaces are closer than ``skin`` (the pair-list test)."""
    dx = xi - xj
    dy = yi - yj
    cut = ri + rj + skin
    return dx * dx + dy * dy < cut * cut


@njit(cache=True)
def _dense_rows(i0, i1, x, y, r, skin, cells, out, ends):
    """:func:`pair_rows` on a dense grid: per disk three runs of three cells."""
    _, nx, ny, _, counts, cx, cy, sid, sx, sy, sr, _, _ = cells
    cap = out.shape[0]
    p = 0
    for i in range(i0, i1):
        xi = x[i]
        yi = y[i]
        ri = r[i]
        s0 = p
        c0 = max(cx[i] - 1, 0)
        c1 = min(cx[i] + 1, nx - 1)
        for row in range(max(cy[i] - 1, 0), min(cy[i] + 1, ny - 1) + 1):
            for q in range(counts[row * nx + c0], counts[row * nx + c1 + 1]):
                j = sid[q]
                if j > i and _in_reach(xi, yi, ri, sx[q], sy[q], sr[q], skin):
                    if p == cap:
                        return -1
                    out[p] = j
                    p += 1
        _sort_row(out, s0, p)
        ends[i - i0] = p
    return p


@njit(cache=True)
def _hashed_rows(i0, i1, x, y, r, skin, cells, out, ends):
    """:func:`pair_rows` on hashed cells: per disk the nine cells' slots."""
    _, _, _, size, counts, cx, cy, sid, sx, sy, sr, scx, scy = cells
    cap = out.shape[0]
    p = 0
    hs = np.empty(9, dtype=np.int64)
    for i in range(i0, i1):
        xi = x[i]
        yi = y[i]
        ri = r[i]
        cxi = cx[i]
        cyi = cy[i]
        s0 = p
        for a in range(9):
            hs[a] = _hash(cxi + a // 3 - 1, cyi + a % 3 - 1, size)
        for a in range(9):
            h = hs[a]
            # a slot reached from two offsets (hash collision) is visited once
            dup = False
            for b in range(a):
                if hs[b] == h:
                    dup = True
            if dup:
                continue
            # a slot holds its disks in ascending index: walk it down to the first j <= i
            for q in range(counts[h + 1] - 1, counts[h] - 1, -1):
                j = sid[q]
                if j <= i:
                    break
                # only the true neighbouring cells (the slot may hold others)
                if abs(scx[q] - cxi) > 1 or abs(scy[q] - cyi) > 1:
                    continue
                if _in_reach(xi, yi, ri, sx[q], sy[q], sr[q], skin):
                    if p == cap:
                        return -1
                    out[p] = j
                    p += 1
        _sort_row(out, s0, p)
        ends[i - i0] = p
    return p


@njit(cache=True)
def pair_rows(i0, i1, x, y, r, skin, cells, out, ends):
    """The pair-list rows of disks ``i0 <= i < i1`` (the second half of
    :func:`build_pair_list`), written one after the other into ``out``.

    ``ends[i - i0]`` receives the end of row ``i`` in ``out``. Returns the number of
    entries written, or -1 when ``out`` is too short (the caller retries with more room).
    Each row is sorted by neighbour index, so that the list (and the order in which a
    disk's contact forces are summed) does not depend on the cell layout, dense or hashed
    (:func:`cell_sort`).

    Examples
    --------
    >>> x = np.array([0.0, 1.0, 5.0]); r = np.full(3, 0.5)
    >>> out = np.empty(4, dtype=np.int64); ends = np.empty(3, dtype=np.int64)
    >>> p = pair_rows(0, 3, x, np.zeros(3), r, 0.1, cell_sort(x, np.zeros(3), r, 0.1), out, ends)
    >>> p, ends.tolist(), out[:p].tolist()
    (1, [1, 1, 1], [1])
    """
    if cells[0]:
        return _dense_rows(i0, i1, x, y, r, skin, cells, out, ends)
    return _hashed_rows(i0, i1, x, y, r, skin, cells, out, ends)


#: pair-list entries per disk that the first attempt of a build makes room for (a dense
#: 2D packing has ~3 per disk in a half list with the default skin; more only costs a retry)
ROOM_PER_DISK = 8


@njit(cache=True)
def build_pair_list(x, y, r, skin, max_cells=-1):
    """Half Verlet list of disk pairs closer than ``r_i + r_j + skin`` (CSR).

    Parameters
    ----------
    x, y : ndarray of float64, shape (n,)
        Disk centres (m).
    r : ndarray of float64, shape (n,)
        Radii (m).
    skin : float
        Verlet skin (m).
    max_cells : int, optional
        The most cells of a dense grid (:func:`cell_sort`); the default (-1) is
        ``DENSE_CELLS_PER_DISK * n + DENSE_MIN_CELLS``, 0 always hashes. The lists do
        not depend on it.

    Returns
    -------
    start : ndarray of int64, shape (n + 1,)
    nbr : ndarray of int64
        Neighbours ``j > i`` of disk ``i`` are ``nbr[start[i]:start[i + 1]]``, in
        ascending order.

    Examples
    --------
    >>> import numpy as np
    >>> s, j = build_pair_list(np.array([0.0, 1.0, 5.0]), np.zeros(3), np.full(3, 0.5), 0.1)
    >>> s.tolist(), j.tolist()
    ([0, 1, 1, 1], [1])
    >>> build_pair_list(np.array([0.0, 1.0, 5.0]), np.zeros(3), np.full(3, 0.5), 0.1, 0)[1].tolist()
    [1]
    """
    n = x.shape[0]
    start = np.zeros(n + 1, dtype=np.int64)
    if n == 0:
        return start, np.zeros(0, dtype=np.int64)
    cells = cell_sort(x, y, r, skin, max_cells)
    cap = ROOM_PER_DISK * n + 16
    while True:
        out = np.empty(cap, dtype=np.int64)
        p = pair_rows(0, n, x, y, r, skin, cells, out, start[1:])
        if p >= 0:
            return start, out[:p].copy()
        cap *= 2


@njit(cache=True)
def no_pair_list(x, y, r, skin):
    """The empty half list (same signature and types as :func:`build_pair_list`).

    Used in place of it by scenes without disk–disk contact (no ``contact`` effect):
    nothing reads their pair list, and building it would cost up to O(n²) when the disks
    overlap freely (e.g. a burst of free disks started at one point).

    Examples
    --------
    >>> s, j = no_pair_list(np.zeros(3), np.zeros(3), np.full(3, 0.5), 0.1)
    >>> s.tolist(), j.shape
    ([0, 0, 0, 0], (0,))
    """
    return np.zeros(x.shape[0] + 1, dtype=np.int64), np.empty(0, dtype=np.int64)


@njit(cache=True)
def build_pair_list_brute(x, y, r, skin):
    """All-pairs O(n²) reference for :func:`build_pair_list` (same ordering rules).

    Examples
    --------
    >>> import numpy as np
    >>> s, j = build_pair_list_brute(np.array([0.0, 1.0]), np.zeros(2), np.full(2, 0.5), 0.1)
    >>> j.tolist()
    [1]
    """
    n = x.shape[0]
    start = np.zeros(n + 1, dtype=np.int64)
    tmp = []
    for i in range(n):
        for j in range(i + 1, n):
            dx = x[i] - x[j]
            dy = y[i] - y[j]
            cut = r[i] + r[j] + skin
            if dx * dx + dy * dy < cut * cut:
                tmp.append(j)
        start[i + 1] = len(tmp)
    nbr = np.empty(len(tmp), dtype=np.int64)
    for k in range(len(tmp)):
        nbr[k] = tmp[k]
    return start, nbr


@njit(cache=True)
def _segment_distance_sq(px, py, seg, s):
    ex = px - seg[s, 0]
    ey = py - seg[s, 1]
    lam = ex * seg[s, 4] + ey * seg[s, 5]
    if lam < 0.0:
        lam = 0.0
    elif lam > seg[s, 6]:
        lam = seg[s, 6]
    dx = px - (seg[s, 0] + lam * seg[s, 4])
    dy = py - (seg[s, 1] + lam * seg[s, 5])
    return dx * dx + dy * dy


@njit(cache=True)
def wall_counts(i0, i1, x, y, r, skin, seg, counts):
    """``counts[i - i0]``: how many terrain segments lie within ``r_i + skin`` of disk
    ``i`` (``i0 <= i < i1``), the first sweep of :func:`build_wall_list`.

    Examples
    --------
    >>> seg = np.zeros((1, 14)); seg[0, :7] = [-5, 0, 5, 0, 1, 0, 10]
    >>> c = np.zeros(2, dtype=np.int64)
    >>> wall_counts(0, 2, np.zeros(2), np.array([0.55, 3.0]), np.full(2, 0.5), 0.1, seg, c)
    >>> c.tolist()
    [1, 0]
    """
    for i in range(i0, i1):
        cut = r[i] + skin
        k = 0
        for s in range(seg.shape[0]):
            if _segment_distance_sq(x[i], y[i], seg, s) < cut * cut:
                k += 1
        counts[i - i0] = k


@njit(cache=True)
def wall_fill(i0, i1, x, y, r, skin, seg, start, out):
    """The wall-list rows of disks ``i0 <= i < i1`` at ``out[start[i]:start[i + 1]]``,
    the second sweep of :func:`build_wall_list`.

    Examples
    --------
    >>> seg = np.zeros((1, 14)); seg[0, :7] = [-5, 0, 5, 0, 1, 0, 10]
    >>> out = np.zeros(1, dtype=np.int64)
    >>> wall_fill(0, 2, np.zeros(2), np.array([0.55, 3.0]), np.full(2, 0.5), 0.1, seg,
    ...           np.array([0, 1, 1]), out)
    >>> out.tolist()
    [0]
    """
    for i in range(i0, i1):
        cut = r[i] + skin
        p = start[i]
        for s in range(seg.shape[0]):
            if _segment_distance_sq(x[i], y[i], seg, s) < cut * cut:
                out[p] = s
                p += 1


@njit(cache=True)
def build_wall_list(x, y, r, skin, seg):
    """Per-disk list of terrain segments within ``r_i + skin`` (CSR).

    ``seg`` is the segment table of :mod:`dem.tables` (columns x0, y0, x1, y1, ux, uy,
    length, ...); positions are in the terrain's frame.

    Examples
    --------
    >>> import numpy as np
    >>> seg = np.zeros((1, 14)); seg[0, :7] = [-5, 0, 5, 0, 1, 0, 10]
    >>> s, k = build_wall_list(np.array([0.0, 0.0]), np.array([0.55, 3.0]), np.full(2, 0.5), 0.1, seg)
    >>> s.tolist(), k.tolist()
    ([0, 1, 1], [0])
    """
    n = x.shape[0]
    start = np.zeros(n + 1, dtype=np.int64)
    wall_counts(0, n, x, y, r, skin, seg, start[1:])
    for i in range(n):
        start[i + 1] += start[i]
    out = np.empty(start[n], dtype=np.int64)
    wall_fill(0, n, x, y, r, skin, seg, start, out)
    return start, out


@njit(cache=True)
def transfer_rows(i0, i1, old_start, old_nbr, old_val, new_start, new_nbr, out):
    """:func:`transfer_history` for the rows of disks ``i0 <= i < i1`` (into ``out``).

    Examples
    --------
    >>> out = np.zeros((1, 1))
    >>> transfer_rows(0, 2, np.array([0, 1, 1]), np.array([1]), np.array([[0.5]]),
    ...               np.array([0, 1, 1]), np.array([1]), out)
    >>> out.tolist()
    [[0.5]]
    """
    ncol = old_val.shape[1]
    for i in range(i0, i1):
        a0 = old_start[i]
        a1 = old_start[i + 1]
        for k in range(new_start[i], new_start[i + 1]):
            j = new_nbr[k]
            for q in range(a0, a1):
                if old_nbr[q] == j:
                    for c in range(ncol):
                        out[k, c] = old_val[q, c]
                    break


@njit(cache=True)
def transfer_history(old_start, old_nbr, old_val, new_start, new_nbr):
    """Carry per-contact history from an old list to a rebuilt one by matching ``(i, j)``.

    ``old_val`` has one row per contact (columns: the history variables).  Entries of
    the new list absent from the old one start at zero.

    Examples
    --------
    >>> import numpy as np
    >>> v = transfer_history(np.array([0, 1, 1]), np.array([1]), np.array([[0.25, 2.0]]),
    ...                      np.array([0, 1, 1]), np.array([1]))
    >>> v.tolist()
    [[0.25, 2.0]]
    """
    out = np.zeros((new_nbr.shape[0], old_val.shape[1]), dtype=np.float64)
    if old_val.shape[0] == 0:
        return out
    transfer_rows(0, new_start.shape[0] - 1, old_start, old_nbr, old_val, new_start, new_nbr, out)
    return out


#: relative cost of a list entry in contact and of one out of contact, the ratio measured
#: on bench_kink (N = 1e4): ~22 ns per contact, ~2 ns per entry not touching
COST_CONTACT, COST_ENTRY = 10.0, 1.0
#: relative cost of a disk's own force work (reset, body forces, loop set-up). Measured:
#: with 1.0 the force phases of the two team chunks at N = 1,080 took 9.7 and 10.8 µs per
#: step (the chunk with more disks the slower), with 4.0 9.6 and 9.8 µs. With
#: the motion block, each weight run under both thread-to-chunk mappings to take out the
#: thread's share of the difference: with 4.0 the chunk with more disks was again
#: 0.5-0.9 µs slower than its estimate at N = 1,116, with 6.0 ~0; the team step 2.3 %,
#: 5.8 % and 3.8 % shorter at 1,116, +1.8 % at 4,130, -0.2 % at 418, and the regions
#: kernel -0.8 % at 10,152 (within the scatter) (``docs/performance.md``)
COST_DISK = 6.0


@njit(cache=True)
def disk_costs(i0, i1, start, nbr, x, y, r, wstart, cost):
    """``cost[i]`` for ``i0 <= i < i1``: the estimated force work of disk ``i`` that
    :func:`split_cost` balances (``COST_DISK``, ``COST_CONTACT`` per overlapping pair and
    per wall-list entry, ``COST_ENTRY`` per other pair-list entry).

    Examples
    --------
    >>> c = np.zeros(2)
    >>> disk_costs(0, 2, np.array([0, 1, 1]), np.array([1]), np.array([0.0, 1.0]),
    ...            np.zeros(2), np.full(2, 0.6), np.zeros(3, dtype=np.int64), c)
    >>> c.tolist() == [COST_DISK + COST_CONTACT, COST_DISK]
    True
    """
    for i in range(i0, i1):
        c = COST_DISK + COST_CONTACT * (wstart[i + 1] - wstart[i])
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            dx = x[i] - x[j]
            dy = y[i] - y[j]
            rs = r[i] + r[j]
            c += COST_CONTACT if dx * dx + dy * dy < rs * rs else COST_ENTRY
        cost[i] = c


@njit(cache=True)
def split_by_costs(cost, nch):
    """Chunk boundaries (length ``nch + 1``) giving each chunk an equal share of the
    summed ``cost`` (see :func:`split_cost`).

    Examples
    --------
    >>> split_by_costs(np.array([1.0, 1.0, 1.0, 3.0]), 2).tolist()
    [0, 3, 4]
    """
    n = cost.shape[0]
    cum = np.empty(n + 1)
    cum[0] = 0.0
    for i in range(n):
        cum[i + 1] = cum[i] + cost[i]
    out = np.zeros(nch + 1, dtype=np.int64)
    out[nch] = n
    i = 0
    for c in range(1, nch):
        target = cum[n] * c / nch
        while i < n and cum[i] < target:
            i += 1
        out[c] = i
    return out


@njit(cache=True)
def split_cost(start, nbr, x, y, r, nch, wstart):
    """Chunk boundaries ``b`` (length ``nch + 1``) over disks, chunk ``c`` holding
    ``b[c] <= i < b[c + 1]``, balanced by estimated cost: each disk
    costs ``COST_DISK`` plus, per pair-list entry, ``COST_CONTACT`` when the pair overlaps
    now and ``COST_ENTRY`` otherwise (contacts dominate the pair loop), plus
    ``COST_CONTACT`` per wall-list entry (``wstart``, the wall list's CSR starts: at
    N = 1e3 the disks on the terrain are a large share of the work).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.array([0.0, 1.0, 2.0, 10.0, 11.0, 20.0])
    >>> r = np.full(6, 0.6)
    >>> start = np.array([0, 2, 3, 3, 4, 4, 4]); nbr = np.array([1, 2, 2, 4])
    >>> split_cost(start, nbr, x, np.zeros(6), r, 2, np.zeros(7, dtype=np.int64)).tolist()
    [0, 3, 6]
    """
    n = start.shape[0] - 1
    cost = np.empty(n)
    disk_costs(0, n, start, nbr, x, y, r, wstart, cost)
    return split_by_costs(cost, nch)
