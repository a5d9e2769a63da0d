"""What two threads can gain on this machine for the DEM step itself (bench_kink, serial kernel).

``machine_ceiling.py`` times a latency-bound arithmetic loop: it scales by 2.0 even when
the two vCPUs are SMT siblings of one physical core or one of them shares its core with
another tenant, because a chain of dependent additions leaves most of a core idle. The
DEM step is bound by throughput (loads, divisions, square roots), so it feels both.

This script runs two *independent* serial bench_kink runs — two engines, no shared
data, no synchronisation — on two Python threads at once (the serial kernel compiled
with ``nogil=True``), against the same two runs one after the other on one thread, in
interleaved rounds. The ratio is the most any 2-thread version of this step could gain
right now: a perfectly parallel kernel with no communication. The team kernel's
speed-up is to be read against it, measured in the same minutes.

Per round it also prints how long each of the two concurrent runs took against its own
time alone: on a host whose two vCPUs are equal both are near 1.0; a larger value for
one of them means that vCPU (or the thread the OS put there) is slower while both run.

Usage::

    python benchmarks/workload_ceiling.py [--n 1080] [--steps 2000] [--rounds 10]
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


def nogil_kernel(path: str, folder: Path):
    """The serial ``advance`` of the generated kernel at ``path``, compiled with
    ``nogil=True`` (uncached, in ``folder``), so that two threads can run it at once."""
    src = Path(path).read_text()
    old = "@njit(cache=True)\ndef advance("
    if old not in src:
        raise RuntimeError("the generated kernel no longer has " + old.replace("\n", " "))
    src = src.replace(old, "@njit(cache=True, nogil=True)\ndef advance(")
    mod, _ = ptp.load_profiled(src, folder, "rb_nogil_kernel")
    return mod


def workload_ceiling(n: int = 1080, steps: int = 2000, rounds: int = 10) -> dict[str, object]:
    """Interleaved rounds of two independent serial bench_kink runs of ``steps`` steps,
    one after the other and then at once on two threads.

    Returns
    -------
    dict
        ``ceiling`` (median over the rounds of sequential time / concurrent time),
        ``rounds`` (the per-round ratios), ``slowdown`` (per round, each run's time in
        the concurrent pass over its own time in the sequential pass), ``n_disks``.

    Examples
    --------
    >>> out = workload_ceiling(n=100, steps=50, rounds=1)  # doctest: +SKIP
    >>> 0.5 < out["ceiling"] < 2.5  # doctest: +SKIP
    True
    """
    import dem

    scene = dem.load_scene("bench_kink", n_particles=n, n_steps=10**8)
    engines = [dem.Engine(scene) for _ in range(2)]
    mod = nogil_kernel(engines[0].kernel_path, Path(tempfile.mkdtemp()))
    calls = [ptp.serial_caller(mod, e) for e in engines]
    for c in calls:
        c(20)

    def timed(call, out, k):
        t0 = time.perf_counter()
        call(steps)
        out[k] = time.perf_counter() - t0

    ratios, slow = [], []
    for _ in range(rounds):
        alone = [0.0, 0.0]
        for k, c in enumerate(calls):
            timed(c, alone, k)
        both = [0.0, 0.0]
        th = [threading.Thread(target=timed, args=(c, both, k)) for k, c in enumerate(calls)]
        t0 = time.perf_counter()
        for t in th:
            t.start()
        for t in th:
            t.join()
        wall = time.perf_counter() - t0
        ratios.append(sum(alone) / wall)
        slow.append((both[0] / alone[0], both[1] / alone[1]))
    return {"ceiling": float(np.median(ratios)), "rounds": ratios, "slowdown": slow,
            "n_disks": engines[0].state["x"].shape[0]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1080)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=10)
    a = ap.parse_args()
    out = workload_ceiling(a.n, a.steps, a.rounds)
    print(f"bench_kink, N = {out['n_disks']}, {a.rounds} interleaved rounds of 2 x {a.steps} "
          f"steps, serial kernel")
    for r, (s0, s1) in zip(out["rounds"], out["slowdown"], strict=True):
        print(f"  one after the other / at once: {r:.2f}   (each run at once / alone: "
              f"{s0:.2f}, {s1:.2f})")
    q = np.percentile(out["rounds"], [25, 75])
    print(f"2-thread ceiling of the DEM step (two independent runs): median "
          f"{out['ceiling']:.2f} (quartiles {q[0]:.2f}, {q[1]:.2f})")


if __name__ == "__main__":
    main()
