"""The two 2-thread kernels and the serial one on bench_kink, interleaved in rounds.

Each round advances a serial engine, a team-kernel engine and a regions-kernel engine by
the same number of steps; the minimum and the median step time over the rounds are
printed, so that a host whose speed changes from minute to minute (this project's VM)
still gives a fair comparison of the three. ``docs/scaling.md`` quotes it at N = 1,080.

Usage::

    python benchmarks/bench_team_vs_regions.py [--n 1000] [--rounds 30]
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def compare(n: int, rounds: int) -> dict[str, dict[str, float]]:
    """Step times (s) of the serial, team and regions kernels: min and median over rounds."""
    import dem

    steps = max(200, int(1e6 / n))
    scene = dem.load_scene("bench_kink", n_particles=n, n_steps=10**7)
    engines = {"serial": dem.Engine(scene), "team": dem.Engine(scene, threads=2, sync="team"),
               "regions": dem.Engine(scene, threads=2, sync="regions")}
    for eng in engines.values():
        eng.advance(200)  # compile / warm up
    times: dict[str, list[float]] = {k: [] for k in engines}
    for _ in range(rounds):
        for k, eng in engines.items():
            t0 = time.perf_counter()
            eng.advance(steps)
            times[k].append((time.perf_counter() - t0) / steps)
    return {k: {"min": float(np.min(v)), "median": float(np.median(v))} for k, v in times.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=30)
    a = ap.parse_args()
    r = compare(a.n, a.rounds)
    for k, v in r.items():
        print(f"{k:8s} min {v['min'] * 1e6:8.2f} us/step, median {v['median'] * 1e6:8.2f}")
    for q in ("min", "median"):
        s = r["serial"][q]
        print(f"speed-up ({q}): team {s / r['team'][q]:.2f}, regions {s / r['regions'][q]:.2f}, "
              f"team/regions {r['regions'][q] / r['team'][q]:.2f}")


if __name__ == "__main__":
    main()
