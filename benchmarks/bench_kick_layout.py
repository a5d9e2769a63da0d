"""How the memory layout of the per-disk arrays sets the cost of a 2-thread kick.

A stand-in for the team kernel's kick-drift (``dem.kernel``, ``team_chunk``) without the
rest of the step: the same loop (velocities, positions, NaN check, the six skin
reductions) over the kernel's 16 per-disk arrays (x, y, vx, vy, w, fx, fy, tq, r, m,
inv_m, inv_I, ref_x, ref_y, wref_x, wref_y), run by two threads on the bench_kink split
(476 and 640 of 1,116 disks) between spin barriers, and by one thread on all the disks.
Cycle counters time each thread's kick; the figures are ns per disk, best of 5 x
``--reps`` kicks. The layouts:

- ``one thread``: the serial cost per disk;
- ``arrays, back to back``: 16 arrays (rows of one array), each split at the same index
  between the threads, as in the kernel;
- ``arrays, G lines apart``: the same, with G cache lines between the threads' ranges;
- ``separate copies``: each thread its own 16 arrays (nothing shared at all);
- ``one (n, 16) block``: the 16 values of a disk side by side in one row, indexed
  ``D[i, k]``.

On this project's VM the back-to-back arrays cost 5.3-5.9 ns per disk on both threads
against 4.2-4.3 on one; the cost falls with the gap and is gone at 64 lines (4 KiB, a
page: the L2 streamer does not cross pages) and in the block layout, where the two
threads' ranges meet in one place instead of sixteen. See ``docs/scaling.md`` (session
8) and ``benchmarks/profile_block_layout.py`` for the same layouts in the real kernel.

Usage::

    python benchmarks/bench_kick_layout.py [--reps 20000]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import profile_team_phases as ptp  # noqa: E402
from profile_block_layout import WIDE_COLUMNS  # noqa: E402

from dem.kernel import block_indexing  # noqa: E402

#: the team kernel's kick loop over the per-disk arrays, by name (``WIDE_COLUMNS``)
_KICK_LOOP = '''
    dm_ = 0.0; dw_ = 0.0; b0_ = np.inf; b1_ = -np.inf; b2_ = np.inf; b3_ = -np.inf
    for i_ in range(lo, hi):
        i = np.uint64(i_)
        vx[i] += kk * fx[i] * inv_m[i]
        vy[i] += kk * fy[i] * inv_m[i]
        w[i] += kk * tq[i] * inv_I[i]
        x[i] += dt * vx[i]
        y[i] += dt * vy[i]
        if not np.isfinite(x[i] + y[i] + vx[i] + vy[i]):
            if status[0] == 0:
                status[0] = 1
                status[1] = i
        ddx = x[i] - ref_x[i]
        ddy = y[i] - ref_y[i]
        b0_ = min(b0_, ddx); b1_ = max(b1_, ddx); b2_ = min(b2_, ddy); b3_ = max(b3_, ddy)
        ddx -= ref_c[0]
        ddy -= ref_c[1]
        dd = ddx * ddx + ddy * ddy
        if dd > dm_:
            dm_ = dd
        ddx = x[i] - wref_x[i]
        ddy = y[i] - wref_y[i]
        dd = ddx * ddx + ddy * ddy
        if dd > dw_:
            dw_ = dd
    out[c, 0] = dm_; out[c, 1] = dw_; out[c, 2] = b0_; out[c, 3] = b1_
    out[c, 4] = b2_; out[c, 5] = b3_
'''

_SRC = '''
import numpy as np
from numba import njit, prange
from dem.spin_barrier import barrier, rendezvous


@njit
def kick(lo, hi, kk, dt, a, ref_c, status, out, c):
    # the kick over the rows a[k] of the arrays WIDE_COLUMNS[k]
''' + "".join(f"    {name} = a[{k}]\n" for k, name in enumerate(WIDE_COLUMNS)) + _KICK_LOOP + '''

@njit
def kick_block(lo, hi, kk, dt, D, ref_c, status, out, c):
    # the same loop on one (n, 16) block, D[i, k] for WIDE_COLUMNS[k]
''' + block_indexing(_KICK_LOOP, WIDE_COLUMNS, "D") + '''

@njit
def body(c, nth, bar, reps, lo, hi, a, block, ref_c, status, out, tw):
    # kicks ``reps`` times, meeting the other thread at a spin barrier after each
    if nth > 1 and not rendezvous(bar, nth, True):
        tw[c, 1] = -1
        return
    gen = 0
    for _ in range(reps):
        t0 = rdtsc()
        if block:
            kick_block(lo, hi, 1e-12, 1e-12, a, ref_c, status, out, c)
        else:
            kick(lo, hi, 1e-12, 1e-12, a, ref_c, status, out, c)
        tw[c, 0] += rdtsc() - t0
        if nth > 1:
            gen = barrier(bar, nth, gen)


@njit(parallel=True)
def run2(bar, reps, lo, hi, a0, a1, block, ref_c, status, out, tw):
    # thread c kicks rows lo[c] <= i < hi[c] of its arrays (a0 for thread 0, a1 for 1)
    for c in prange(2):
        body(c, 2, bar, reps, lo[c], hi[c], a0 if c == 0 else a1, block, ref_c[c],
             status[c], out, tw)


@njit
def run1(reps, lo, hi, a, block, ref_c, status, out, tw):
    body(0, 1, np.zeros(8, dtype=np.int64), reps, lo, hi, a, block, ref_c, status, out, tw)
'''


def _page_aligned(shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    """A C-contiguous float64 array of ``shape`` starting on a 4 KiB boundary, values in
    [1, 2) (finite, so the NaN branch is never taken)."""
    size = shape[0] * shape[1]
    buf = np.empty(size + 512)
    off = (-(buf.ctypes.data // 8)) % 512
    arr = buf[off:off + size].reshape(shape)
    arr[:] = rng.random(shape) + 1.0
    return arr


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reps", type=int, default=20000)
    args = ap.parse_args()
    from dem.spin_barrier import BAR_SIZE

    n, split = 1116, 476
    rng = np.random.default_rng(0)
    ref_c = np.zeros((2, 2))
    status = np.zeros((2, 4), dtype=np.int64)
    out = np.zeros((2, 8))
    with tempfile.TemporaryDirectory() as tmp:
        mod, rdtsc = ptp.load_profiled(_SRC, Path(tmp), "rb_kick_layout")
        hz = ptp.tsc_hz(rdtsc)
        numba.set_num_threads(2)

        def one(a, block):
            tw = np.zeros((2, 8), dtype=np.int64)
            mod.run1(10, 0, n, a, block, ref_c[0], status[0], out, tw)
            best = np.inf
            for _ in range(5):
                tw[:] = 0
                mod.run1(args.reps, 0, n, a, block, ref_c[0], status[0], out, tw)
                best = min(best, tw[0, 0] / hz / args.reps * 1e9 / n)
            return best

        def two(a0, a1, lo, hi, block):
            lo, hi = np.array(lo), np.array(hi)
            tw = np.zeros((2, 8), dtype=np.int64)
            bar = np.zeros(BAR_SIZE, dtype=np.int64)
            mod.run2(bar, 10, lo, hi, a0, a1, block, ref_c, status, out, tw)
            best = np.full(2, np.inf)
            for _ in range(5):
                tw[:] = 0
                bar[:] = 0
                mod.run2(bar, args.reps, lo, hi, a0, a1, block, ref_c, status, out, tw)
                if tw[:, 1].min() < 0:
                    raise SystemExit("the two threads did not run concurrently")
                best = np.minimum(best, tw[:, 0] / hz / args.reps * 1e9 / (hi - lo))
            return best

        rows = _page_aligned((16, n), rng)
        block = _page_aligned((n, 16), rng)
        print(f"kick of {n} disks (1 thread) or {split} + {n - split} (2 threads), "
              f"best of 5 x {args.reps}, ns per disk")
        for rnd in range(2):
            print(f"round {rnd + 1}")
            print(f"  one thread, arrays            {one(rows, False):5.2f}")
            print(f"  one thread, (n, 16) block     {one(block, True):5.2f}")
            t = two(rows, rows, [0, split], [split, n], False)
            print(f"  arrays, back to back          {t[0]:5.2f} / {t[1]:5.2f}")
            for gap in (8, 64):
                # each row: [thread 0's 476 | gap | thread 1's 640 | gap]
                s1 = split + 8 * gap
                gapped = _page_aligned((16, s1 + n - split + 8 * gap), rng)
                t = two(gapped, gapped, [0, s1], [split, s1 + n - split], False)
                print(f"  arrays, {gap:2d} lines apart        {t[0]:5.2f} / {t[1]:5.2f}")
            t = two(rows, _page_aligned((16, n), rng), [0, split], [split, n], False)
            print(f"  separate copies               {t[0]:5.2f} / {t[1]:5.2f}")
            t = two(block, block, [0, split], [split, n], True)
            print(f"  one (n, 16) block             {t[0]:5.2f} / {t[1]:5.2f}")


if __name__ == "__main__":
    main()
