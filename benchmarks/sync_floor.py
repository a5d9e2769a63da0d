"""What synchronising two threads as often as the team kernel does costs on this machine,
with perfectly balanced work and nothing shared but the barrier.

The team kernel's threads meet at two spin barriers per step (``dem.kernel``,
``advance_team``): after the kick (~3.4 µs of work per thread at N = 1,116) and after the
force phase (~11 µs). This script replaces the DEM work with a synthetic loop of the same
lengths (square roots and loads over a private 36 KB array per thread, throughput-bound
like the force loop) and times, in interleaved rounds with the order rotated:

- ``alone``: one thread runs both phases of the two threads' work, one after the other (what
  a serial kernel does);
- ``independent``: two threads each run their half with no barrier at all (the ceiling for
  this work, as ``workload_ceiling.py`` is for the DEM step);
- ``2 barriers`` / ``1 barrier``: the same, meeting at two barriers per step (the team
  kernel's pattern) or one.

The speed-ups ``alone / ...`` are what a kernel with no extra work, no imbalance and no
shared data could reach with that synchronisation, in the same minutes. The difference
between ``independent`` and ``2 barriers`` is the cost of the barriers themselves plus the
host's step-to-step jitter, which each barrier turns into waiting.

Usage::

    python benchmarks/sync_floor.py [--kick-us 3.4] [--force-us 11] [--steps 2000] [--rounds 20]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba import njit, prange

from dem.spin_barrier import BAR_SIZE, barrier, rendezvous

sys.path.insert(0, str(Path(__file__).resolve().parent))
import profile_team_phases as ptp  # noqa: E402

#: doubles in each thread's private array (36 KB: a chunk's motion rows at N = 1,116)
ROW = 4500


@njit(inline="always")
def _work(buf, units):
    """``units`` elements of ``buf``, cycling through it: a square root and a multiply-add
    each."""
    s = 0.0
    m = buf.shape[0]
    for _ in range(units // m):
        for i in range(m):
            s += np.sqrt(buf[i] * 1.000001 + 1.0)
    for i in range(units % m):
        s += np.sqrt(buf[i] * 1.000001 + 1.0)
    buf[0] = s * 1e-30 + 1.0
    return s


@njit
def _thread(c, nth, bar, bufs, steps, ua, ub, nbar, out):
    if nbar > 0 and not rendezvous(bar, nth, True):
        out[c] = -1.0
        return
    gen = 0
    s = 0.0
    for _ in range(steps):
        s += _work(bufs[c], ua)
        if nbar >= 2:
            gen = barrier(bar, nth, gen)
        s += _work(bufs[c], ub)
        if nbar >= 1:
            gen = barrier(bar, nth, gen)
    out[c] = s


@njit(parallel=True)
def two_threads(bar, bufs, steps, ua, ub, nbar, out):
    """Both threads' work at once, meeting at ``nbar`` barriers per step (0, 1 or 2)."""
    for c in prange(2):
        _thread(c, 2, bar, bufs, steps, ua, ub, nbar, out)


@njit
def alone(bufs, steps, ua, ub):
    """Both threads' work on this one thread, one after the other, step by step."""
    s = 0.0
    for _ in range(steps):
        for c in range(2):
            s += _work(bufs[c], ua)
        for c in range(2):
            s += _work(bufs[c], ub)
    return s


def units_for(us: float, bufs: np.ndarray) -> int:
    """Elements of work that take about ``us`` microseconds on one thread."""
    reps = 2000
    m = bufs.shape[1]
    alone(bufs, 10, m, m)
    t = min(_timed(lambda: alone(bufs, reps, m, m)) for _ in range(5))
    per_element = t / (reps * 4 * m)
    return max(1, round(us * 1e-6 / per_element))


def _timed(f) -> float:
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--kick-us", type=float, default=3.4, help="first phase per thread (µs)")
    ap.add_argument("--force-us", type=float, default=11.0, help="second phase per thread (µs)")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=20)
    a = ap.parse_args()
    numba.set_num_threads(2)
    bufs = np.random.default_rng(0).random((2, ROW))
    ua, ub = units_for(a.kick_us, bufs), units_for(a.force_us, bufs)
    bar = np.zeros(BAR_SIZE, dtype=np.int64)
    out = np.zeros(2)
    S = a.steps

    def run2(nbar):
        def f():
            bar[:] = 0
            two_threads(bar, bufs, S, ua, ub, nbar, out)
            if out.min() < 0:
                raise SystemExit("the two threads did not run concurrently")
        return f

    calls = {"alone": lambda: alone(bufs, S, ua, ub), "independent": run2(0),
             "2 barriers": run2(2), "1 barrier": run2(1)}
    for f in calls.values():
        f()
    times = {k: [] for k in calls}
    for rnd in range(a.rounds):
        for k in ptp.round_order(list(calls), rnd):
            times[k].append(_timed(calls[k]) / S * 1e6)
    t = {k: np.array(v) for k, v in times.items()}
    print(f"synthetic step: {ua} + {ub} elements of a private array of {ROW} doubles per thread "
          f"(~{a.kick_us} + {a.force_us} us alone), {a.rounds} rotated rounds of {S} steps")
    for k, v in t.items():
        print(f"  {k:12s} median {np.median(v):7.2f} us/step (min {v.min():7.2f})")
    for k in ("independent", "2 barriers", "1 barrier"):
        r = t["alone"] / t[k]
        q = np.percentile(r, [25, 75])
        print(f"  speed-up, {k:12s}: median {np.median(r):.3f} (quartiles {q[0]:.3f}, "
              f"{q[1]:.3f}), best round {r.max():.3f}")
    d = np.median(t["2 barriers"] - t["independent"])
    print(f"  2 barriers cost {d:.2f} us/step over no barrier (median of the rounds' differences)")


if __name__ == "__main__":
    main()
