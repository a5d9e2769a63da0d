"""What it costs a thread's kick that the other thread read some of its disks (2 threads).

A stand-in for the team kernel's step without the physics: two threads kick-drift their
ranges of shared per-disk arrays (bench_kink sizes: 476 and 640 of 1,116 disks, the
kernel's 14 arrays), meet at a spin barrier, thread 0 then reads positions and
velocities of the first ``nread`` disks of thread 1's range (what its cross-boundary
pairs read in the force phase), both do private work, and they meet again. Cycle
counters time each thread's kick. Thread 1 must take those lines back from thread 0's
cache before it can write them in its next kick; the difference between ``nread = 0``
and 40 (about the disks with cross-boundary pairs at N = 1e3) is that cost.

Usage::

    python benchmarks/bench_boundary_sharing.py [--reps 20000]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import profile_team_phases as ptp  # noqa: E402

_SRC = '''
import numpy as np
from numba import njit, prange
from dem.spin_barrier import barrier, rendezvous


@njit
def kick(lo, hi, x, y, vx, vy, w, fx, fy, tq, inv_m, inv_I, ref_x, ref_y, wref_x, wref_y):
    dm = 0.0
    for i_ in range(lo, hi):
        i = np.uint64(i_)
        vx[i] += 1e-12 * fx[i] * inv_m[i]
        vy[i] += 1e-12 * fy[i] * inv_m[i]
        w[i] += 1e-12 * tq[i] * inv_I[i]
        x[i] += 1e-12 * vx[i]
        y[i] += 1e-12 * vy[i]
        ddx = x[i] - ref_x[i]
        ddy = y[i] - ref_y[i]
        dm = max(dm, ddx * ddx + ddy * ddy)
        ddx = x[i] - wref_x[i]
        ddy = y[i] - wref_y[i]
        dm = max(dm, ddx * ddx + ddy * ddy)
    return dm


@njit
def body(c, bar, reps, nread, bounds, a, scratch, tw):
    if not rendezvous(bar, 2, True):
        tw[c, 1] = -1
        return
    gen = 0
    s = 0.0
    for _ in range(reps):
        t0 = rdtsc()
        s += kick(bounds[c], bounds[c + 1], a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7],
                  a[8], a[9], a[10], a[11], a[12], a[13])
        tw[c, 0] += rdtsc() - t0
        gen = barrier(bar, 2, gen)
        if c == 0:
            for j in range(bounds[1], bounds[1] + nread):
                s += a[0, j] + a[1, j] + a[2, j] + a[3, j] + a[4, j]
        for _k in range(20):
            for q in range(scratch.shape[1]):
                scratch[c, q] = scratch[c, q] * 0.999 + 1e-9
        gen = barrier(bar, 2, gen)
    scratch[c, 0] += s * 1e-300


@njit(parallel=True)
def run(bar, reps, nread, bounds, a, scratch, tw):
    for c in prange(2):
        body(c, bar, reps, nread, bounds, a, scratch, tw)
'''


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reps", type=int, default=20000)
    args = ap.parse_args()
    from dem.spin_barrier import BAR_SIZE

    with tempfile.TemporaryDirectory() as tmp:
        mod, rdtsc = ptp.load_profiled(_SRC, Path(tmp), "rb_boundary_sharing")
        numba.set_num_threads(2)
        n, split = 1116, 476
        a = np.random.default_rng(0).random((14, n))
        bounds = np.array([0, split, n], dtype=np.int64)
        scratch = np.random.default_rng(1).random((2, 512))
        hz = ptp.tsc_hz(rdtsc)
        print(f"2 threads, kicks of {split} and {n - split} disks, best of 5 x {args.reps} steps")
        for nread in (0, 40, 80, 0, 40):
            bar = np.zeros(BAR_SIZE, dtype=np.int64)
            tw = np.zeros((2, 8), dtype=np.int64)
            mod.run(bar, 10, nread, bounds, a, scratch, tw)
            best, best_tw = np.inf, tw.copy()
            for _ in range(5):
                bar[:] = 0
                tw[:] = 0
                t0 = time.perf_counter()
                mod.run(bar, args.reps, nread, bounds, a, scratch, tw)
                dt = time.perf_counter() - t0
                if tw[:, 1].min() < 0:
                    raise SystemExit("the two threads did not run concurrently")
                if dt < best:
                    best, best_tw = dt, tw.copy()
            us = best_tw[:, 0] / hz / args.reps * 1e6
            print(f"  thread 0 reads {nread:3d} of thread 1's disks per step: kick of thread 0 "
                  f"{us[0]:.2f} us, of thread 1 {us[1]:.2f} us "
                  f"({us[1] / (n - split) * 1e3:.2f} ns/disk)")


if __name__ == "__main__":
    main()
