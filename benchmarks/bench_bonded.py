"""Throughput of the bonded-particle DEM on the S2 study scene, 1 and 2 threads.

Builds ``s2_zhao2017_study`` (~21,000 bonded disks, ~46,000 bonds; contact, friction,
terrain, bonds, local damping, gravity), advances it through the start of the impact,
and times warm ``Engine.advance`` calls for 1 and 2 threads, interleaved, best of
``--repeats``; also reports the engine's memory per particle.  Usage::

    python benchmarks/bench_bonded.py [--steps 2000] [--repeats 3] [--scene s2_zhao2017_study]
"""

from __future__ import annotations

import argparse
import os
import time

import dem


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default="s2_zhao2017_study")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    scene = dem.load_scene(a.scene)
    engines = {th: dem.Engine(scene, threads=th) for th in (1, 2)}
    for eng in engines.values():
        eng.advance(20)
    best = {1: 0.0, 2: 0.0}
    for _ in range(a.repeats):
        for th, eng in engines.items():
            t0 = time.perf_counter()
            eng.advance(a.steps)
            best[th] = max(best[th], scene.n_particles * a.steps / (time.perf_counter() - t0))
    eng = engines[1]
    data = sum(v.nbytes for v in eng.state.values()) + eng.bprm.nbytes + eng.bnd_i.nbytes * 2
    print(f"{a.scene}: {scene.n_particles} disks, {scene.bonds.n} bonds, {os.cpu_count()} cores, "
          f"{a.steps} steps x best of {a.repeats}")
    print(f"  1 thread : {best[1]:.3e} particle-steps/s")
    print(f"  2 threads: {best[2]:.3e} particle-steps/s  (speed-up {best[2] / best[1]:.2f})")
    print(f"  state arrays: {data / scene.n_particles:.0f} B per particle (bonds included)")


if __name__ == "__main__":
    main()
