"""What every benchmark script shares: the machine, timing, interleaved rounds, JSON output.

The benchmarks are plain scripts (``python benchmarks/bench_dem.py``); Python puts the
script's folder first on ``sys.path``, so each imports this module as ``_common``.

* :func:`machine` -- CPU model, logical cores, platform and library versions;
* :func:`best_time` -- best wall time of a callable over repeats;
* :func:`interleaved` -- several variants timed in rounds whose order rotates, so that no
  variant always runs first (a variant run right after another one is measurably slower
  on a busy host, by ~1.5 % on a 2-vCPU VM);
* :func:`parallel_ceiling` -- what two threads can gain on this machine right now on
  independent compute loops, printed next to the DEM speed-ups;
* :func:`write_json` / :func:`add_json_option` -- results with the machine description,
  by default into ``docs/benchmarks/<benchmark>.json`` (the figures ``docs/performance.md``
  quotes).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

#: Where the benchmarks' current results live (``docs/performance.md`` quotes them).
RESULTS_DIR = Path(__file__).resolve().parents[1] / "docs" / "benchmarks"


def cpu_model() -> str:
    """The CPU's model name from ``/proc/cpuinfo`` (else what ``platform`` knows)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> dict[str, Any]:
    """The machine and software a measurement was made on."""
    import numba

    return {"cpu": cpu_model(), "cores": os.cpu_count() or 1, "platform": platform.platform(),
            "python": platform.python_version(), "numpy": np.__version__,
            "numba": numba.__version__,
            "threading_layer": os.environ.get("NUMBA_THREADING_LAYER", "omp (rockboost default)")}


def describe_machine(m: Mapping[str, Any] | None = None) -> str:
    """One line for the top of a benchmark's output."""
    m = machine() if m is None else m
    return (f"machine: {m['cpu']}, {m['cores']} logical cores, {m['platform']}; python "
            f"{m['python']}, numpy {m['numpy']}, numba {m['numba']}")


def best_time(fn: Callable[[], Any], repeats: int, min_total_s: float = 0.0) -> float:
    """Best wall time (s) of ``fn()`` over at least ``repeats`` calls, and at least
    ``min_total_s`` seconds in all (at most 50 calls)."""
    best, total, n = math.inf, 0.0, 0
    while n < repeats or (total < min_total_s and n < 50):
        t0 = time.perf_counter()
        fn()
        dt = time.perf_counter() - t0
        best, total, n = min(best, dt), total + dt, n + 1
    return best


def interleaved(variants: Mapping[str, Callable[[], Any]], rounds: int) -> dict[str, list[float]]:
    """Wall times (s) of every variant in each of ``rounds`` rounds; round k runs the
    variants in the order rotated by k, so that each runs in every position equally often.

    Returns ``{name: [seconds per round]}``; take ``min`` for best-of, or the per-round
    ratios of two variants for an A/B.
    """
    names = list(variants)
    times: dict[str, list[float]] = {n: [] for n in names}
    for k in range(rounds):
        shift = k % len(names)
        for name in names[shift:] + names[:shift]:
            t0 = time.perf_counter()
            variants[name]()
            times[name].append(time.perf_counter() - t0)
    return times


def parallel_ceiling(threads: int = 2, seconds: float = 0.5, repeats: int = 3) -> float:
    """Throughput of ``threads`` threads over one thread on independent compute loops (no
    memory traffic, no synchronisation), best of ``repeats`` each: the most any
    ``threads``-thread code can gain on this machine in these minutes (2.0 on two idle
    cores; less where the vCPUs share a core or the host is busy)."""
    import numba

    spin = _spin_kernel()
    n = 20_000_000
    spin(10, threads)
    t0 = time.perf_counter()
    spin(n, 1)
    n = max(10_000, int(n * seconds / max(time.perf_counter() - t0, 1e-6)))
    best1 = best2 = math.inf
    real = numba.get_num_threads()
    try:
        for _ in range(repeats):
            numba.set_num_threads(1)
            best1 = min(best1, best_time(lambda: spin(n, threads), 1))
            numba.set_num_threads(threads)
            best2 = min(best2, best_time(lambda: spin(n, threads), 1))
    finally:
        numba.set_num_threads(real)
    return best1 / best2


_SPIN: list[Callable[[int, int], np.ndarray]] = []


def _spin_kernel() -> Callable[[int, int], np.ndarray]:
    if not _SPIN:
        from numba import njit, prange

        @njit(parallel=True, cache=True)
        def spin(n, nth):
            out = np.zeros(nth)
            for c in prange(nth):
                x = 0.0
                for k in range(n):
                    x += 1e-9 * k
                out[c] = x
            return out

        _SPIN.append(spin)
    return _SPIN[0]


def add_json_option(ap: argparse.ArgumentParser, name: str) -> None:
    """``--json PATH`` (default ``docs/benchmarks/<name>.json``) and ``--no-json``."""
    ap.add_argument("--json", type=Path, default=RESULTS_DIR / f"{name}.json",
                    help=f"write the figures here (default docs/benchmarks/{name}.json)")
    ap.add_argument("--no-json", action="store_true", help="print only, write no JSON")


def write_json(args: argparse.Namespace, payload: Mapping[str, Any],
               mach: Mapping[str, Any] | None = None) -> Path | None:
    """Write ``payload`` with the machine description and the command line to
    ``args.json`` unless ``args.no_json``; returns the path written (or None)."""
    if getattr(args, "no_json", False) or args.json is None:
        return None
    import sys

    path = Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    command = ["python", f"benchmarks/{Path(sys.argv[0]).name}", *sys.argv[1:]]
    doc = {"command": " ".join(command), "machine": dict(mach or machine()), **payload}
    path.write_text(json.dumps(doc, indent=2, default=float) + "\n")
    print(f"wrote {path}")
    return path
