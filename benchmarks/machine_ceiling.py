"""The most any 2-thread code can gain on this machine right now.

Two threads each running an independent arithmetic loop (no memory traffic, no
synchronisation) against one thread running both loops in turn. On a dedicated
2-core machine this is 2.0; on a VM whose two vCPUs share one physical core (SMT
siblings) or lose clock speed when both run, it is less, and it changes with what
the host runs. The DEM benchmarks print it next to their speed-ups, measured in the
same run, so that a speed-up can be read against what the machine allowed.

Usage::

    python benchmarks/machine_ceiling.py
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


if __name__ == "__main__":
    print(f"2-thread ceiling (independent compute loops): {parallel_ceiling():.2f}")
