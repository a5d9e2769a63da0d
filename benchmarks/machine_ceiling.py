"""The most any 2-thread code can gain on this machine right now.

Two threads each running an independent arithmetic loop (no memory traffic, no
synchronisation) against one thread running both loops in turn. On a dedicated
2-core machine this is 2.0; on a VM whose two vCPUs share one physical core (SMT
siblings) or lose clock speed when both run, it is less, and it changes with what
the host runs. The DEM benchmarks print it next to their speed-ups, measured in the
same run, so that a speed-up can be read against what the machine allowed.

Usage::

    python benchmarks/machine_ceiling.py [--memory [--items 640]]
"""

from __future__ import annotations

import time

import numba
import numpy as np
from numba import njit, prange


@njit(parallel=True, cache=True)
def _spin(n, nth):
    out = np.zeros(nth)
    for c in prange(nth):
        x = 0.0
        for k in range(n):
            x += 1e-9 * k
        out[c] = x
    return out


def parallel_ceiling(threads: int = 2, seconds: float = 0.5, repeats: int = 3) -> float:
    """Throughput of ``threads`` threads over one thread on independent compute loops
    (best of ``repeats`` each, interleaved); the machine's own speed-up ceiling."""
    n = 20_000_000
    _spin(10, threads)
    t0 = time.perf_counter()
    _spin(n, 1)
    n = max(10_000, int(n * seconds / max(time.perf_counter() - t0, 1e-6)))
    best1 = best2 = np.inf
    real = numba.get_num_threads()
    try:
        for _ in range(repeats):
            numba.set_num_threads(1)
            t0 = time.perf_counter()
            _spin(n, threads)  # one thread runs all the loops
            best1 = min(best1, time.perf_counter() - t0)
            numba.set_num_threads(threads)
            t0 = time.perf_counter()
            _spin(n, threads)
            best2 = min(best2, time.perf_counter() - t0)
    finally:
        numba.set_num_threads(real)
    return best1 / best2


@njit(parallel=True, cache=True)
def _stream(reps, a, b, lo, hi):
    # thread c: b[i] = 0.999 a[i] + b[i] over its range, reps times (loads and stores)
    for c in prange(lo.shape[0]):
        for _ in range(reps):
            for i in range(lo[c], hi[c]):
                b[i] = a[i] * 0.999 + b[i]


def memory_ceilings(items: int = 640, repeats: int = 5) -> dict[str, float]:
    """2-thread over 1-thread throughput of a load/store loop over ``items`` float64 per
    thread, each thread on its own range: ranges far apart in memory (independent), and
    the two halves of one array, back to back or 32 items (4 cache lines) apart.

    The DEM's thread chunks are the back-to-back case: with short ranges the hardware
    prefetchers fetch lines of the other thread's range near the boundary.
    """
    reps = max(1, int(4e8 / items))
    real = numba.get_num_threads()
    out = {}
    layouts = {"separate (2 MiB apart)": 2**18, "halves, back to back": 0,
               "halves, 4 lines apart": 32}
    a = np.random.default_rng(0).random(2 * items + 2**18)
    b = a.copy()
    try:
        for name, gap in layouts.items():
            lo = np.array([0, items + gap], dtype=np.int64)
            hi = lo + items
            _stream(1, a, b, lo, hi)
            best1 = best2 = np.inf
            for _ in range(repeats):
                numba.set_num_threads(1)
                t0 = time.perf_counter()
                _stream(reps, a, b, lo, hi)
                best1 = min(best1, time.perf_counter() - t0)
                numba.set_num_threads(2)
                t0 = time.perf_counter()
                _stream(reps, a, b, lo, hi)
                best2 = min(best2, time.perf_counter() - t0)
            out[name] = best1 / best2
    finally:
        numba.set_num_threads(real)
    return out


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--memory", action="store_true",
                    help="also a load/store loop: ranges far apart vs halves of one array")
    ap.add_argument("--items", type=int, default=640, help="float64 per thread (--memory)")
    args = ap.parse_args()
    print(f"2-thread ceiling (independent compute loops): {parallel_ceiling():.2f}")
    if args.memory:
        for name, v in memory_ceilings(args.items).items():
            print(f"load/store loop, {args.items} items per thread, {name}: {v:.2f}")
