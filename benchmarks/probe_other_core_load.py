"""Does a busy second core slow the serial DEM step on this machine?

Steps bench_kink (``--n`` disks) with the serial kernel in rounds; in each round the step
time is taken three times, with the other core idle, running an ALU loop and streaming a
64 MB array (a ``nogil`` Numba function on a Python thread). Prints the minimum and median
step time of each over the rounds and their ratios to the idle case. Run it with
``NUMBA_NUM_THREADS=1`` on an otherwise idle 2-core machine (pause other jobs). On this
project's VM (session 5) the host's own scatter (min to median 25-40 %) was larger than any
effect of the other core's load (``docs/scaling.md``).

Usage::

    NUMBA_NUM_THREADS=1 python benchmarks/probe_other_core_load.py [--n 1080] [--rounds 20]
"""

from __future__ import annotations

import argparse
import threading
import time

import numpy as np
from numba import njit


@njit(nogil=True, cache=True)
def _alu(n: int) -> float:
    a, b = 1.0, 0.0
    for _ in range(n):
        a = a * 1.0000001 + 1e-9
        b += a
    return b


@njit(nogil=True, cache=True)
def _stream(buf: np.ndarray) -> float:
    s = 0.0
    for i in range(0, buf.shape[0], 8):  # one load and store per cache line
        s += buf[i]
        buf[i] = s * 1e-12
    return s


def probe(n: int, rounds: int) -> dict[str, list[float]]:
    """Serial step times (s) per round with the other core idle / ``alu`` / ``stream``."""
    import dem

    steps = max(200, int(1e6 / n))
    eng = dem.Engine(dem.load_scene("bench_kink", n_particles=n, n_steps=10**7))
    eng.advance(300)
    _alu(10)
    _stream(np.ones(16))
    stop = threading.Event()
    buf = np.ones(2**23)

    def load(kind: str) -> None:
        while not stop.is_set():
            _alu(20_000_000) if kind == "alu" else _stream(buf)

    times: dict[str, list[float]] = {"idle": [], "alu": [], "stream": []}
    for _ in range(rounds):
        for kind, out in times.items():
            th = None
            if kind != "idle":
                stop.clear()
                th = threading.Thread(target=load, args=(kind,))
                th.start()
                time.sleep(0.05)
            t0 = time.perf_counter()
            eng.advance(steps)
            out.append((time.perf_counter() - t0) / steps)
            if th is not None:
                stop.set()
                th.join()
    return times


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1080)
    ap.add_argument("--rounds", type=int, default=20)
    a = ap.parse_args()
    t = probe(a.n, a.rounds)
    for kind, v in t.items():
        print(f"N={a.n} other core {kind:6s}: min {min(v) * 1e6:8.2f} us, median "
              f"{np.median(v) * 1e6:8.2f} us (ratios to idle: min {min(v) / min(t['idle']):.3f}, "
              f"median {np.median(v) / np.median(t['idle']):.3f})")


if __name__ == "__main__":
    main()
