"""How much of a busy vCPU the host takes, alone and with both vCPUs busy, and what that
bounds a lock-step 2-thread kernel to.

One thread (then two at once, each on its vCPU) reads the cycle counter in a tight loop
for ``--seconds`` and records every gap longer than ``--gap-us``: time in which the thread
did not run (the host ran something else on that core, or the guest took an interrupt).
Per round it prints the share of time lost and the gaps per second, alone and for each
of the two threads together, and the *union* of the two threads' gaps (the time at least
one of them was stopped; the two counters are one clock, as the guest's TSC is
synchronised).

A kernel whose threads meet at a barrier several times per gap length waits for every
gap of either thread: its time is at least half the serial work over ``1 - union``, while
a serial run loses ``alone``. So no such kernel can get a 2-thread speed-up above
``2 (1 - union) / (1 - alone)`` from this host, whatever its code does (the printed bound).
It leaves out everything else, such as the two cores slowing each other down.

Usage::

    python benchmarks/host_stalls.py [--seconds 3] [--rounds 4] [--gap-us 5]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import profile_team_phases as ptp  # noqa: E402

_SCAN = '''
import numpy as np
from numba import njit


@njit(nogil=True)
def scan(t_start, t_end, gap, out):
    """Spin on the cycle counter from ``t_start`` to ``t_end``; rows of ``out`` get the
    (start, end) counter values of each jump longer than ``gap``. Returns their number."""
    while rdtsc() < t_start:
        pass
    last = rdtsc()
    k = 0
    while True:
        t = rdtsc()
        if t - last > gap and k < out.shape[0]:
            out[k, 0] = last
            out[k, 1] = t
            k += 1
        last = t
        if t > t_end:
            return k


@njit
def now():
    return rdtsc()
'''


def union_length(a: np.ndarray, b: np.ndarray) -> int:
    """Total length of the union of the intervals (rows ``start, end``) of ``a`` and ``b``.

    Examples
    --------
    >>> union_length(np.array([[0, 4], [10, 12]]), np.array([[2, 6]]))
    8
    """
    iv = np.vstack([a, b])
    if iv.shape[0] == 0:
        return 0
    iv = iv[np.argsort(iv[:, 0], kind="stable")]
    total, (cs, ce) = 0, iv[0]
    for s, e in iv[1:]:
        if s > ce:
            total += ce - cs
            cs, ce = s, e
        else:
            ce = max(ce, e)
    return int(total + ce - cs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--gap-us", type=float, default=5.0)
    a = ap.parse_args()
    mod, _ = ptp.load_profiled(_SCAN, Path(tempfile.mkdtemp()), "rb_host_stalls")
    c0, t0 = mod.now(), time.perf_counter()
    time.sleep(0.2)
    hz = (mod.now() - c0) / (time.perf_counter() - t0)
    gap = int(a.gap_us * 1e-6 * hz)
    mod.scan(0, 0, gap, np.zeros((1, 2), dtype=np.int64))

    def run(nthr: int) -> tuple[list[np.ndarray], int]:
        outs = [np.zeros((1_000_000, 2), dtype=np.int64) for _ in range(nthr)]
        ks = [0] * nthr
        ts = mod.now() + int(0.05 * hz)
        te = ts + int(a.seconds * hz)

        def body(q: int) -> None:
            ks[q] = mod.scan(ts, te, gap, outs[q])

        th = [threading.Thread(target=body, args=(q,)) for q in range(nthr)]
        for t in th:
            t.start()
        for t in th:
            t.join()
        return [o[:k] for o, k in zip(outs, ks, strict=True)], te - ts

    def lost(iv: np.ndarray, span: int) -> float:
        return float((iv[:, 1] - iv[:, 0]).sum()) / span

    print(f"gaps over {a.gap_us:g} us in {a.seconds:g} s of spinning on the cycle counter "
          f"({hz / 1e9:.2f} GHz), {a.rounds} rounds")
    bounds = []
    for _ in range(a.rounds):
        (one,), span1 = run(1)
        (g0, g1), span2 = run(2)
        fa = lost(one, span1)
        fu = union_length(g0, g1) / span2
        bounds.append(2 * (1 - fu) / (1 - fa))
        print(f"  alone {100 * fa:5.2f} % ({len(one) / a.seconds:4.0f}/s); both busy "
              f"{100 * lost(g0, span2):5.2f} % and {100 * lost(g1, span2):5.2f} % "
              f"({len(g0) / a.seconds:4.0f}/s, {len(g1) / a.seconds:4.0f}/s), union "
              f"{100 * fu:5.2f} %: lock-step bound {bounds[-1]:.3f}")
    print(f"lock-step 2-thread bound from the host's gaps: median {np.median(bounds):.3f}")


if __name__ == "__main__":
    main()
