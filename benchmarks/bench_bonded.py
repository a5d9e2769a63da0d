"""Throughput of the bonded-particle DEM on the S2 study scene, 1 and 2 threads.

Builds ``s2_zhao2017_study`` (~21,000 bonded disks, ~46,000 bonds; contact, friction,
terrain, bonds, local damping, gravity), and times warm ``Engine.advance`` calls (after
20 warm-up steps) for 1 and 2 threads, interleaved, best of ``--repeats``; also reports the
engine's state arrays per particle.  Usage::

    python benchmarks/bench_bonded.py [--steps 2000] [--repeats 3] [--scene s2_zhao2017_study]
"""

from __future__ import annotations

import argparse

from _common import describe_machine, interleaved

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
    times = interleaved({th: (lambda e=eng: e.advance(a.steps)) for th, eng in engines.items()},
                        a.repeats)
    best = {th: scene.n_particles * a.steps / min(t) for th, t in times.items()}
    eng = engines[1]
    data = sum(v.nbytes for v in eng.state.values()) + eng.bprm.nbytes + eng.bnd_i.nbytes * 2
    print(describe_machine())
    print(f"{a.scene}: {scene.n_particles} disks, {scene.bonds.n} bonds, "
          f"{a.steps} steps x best of {a.repeats} interleaved rounds")
    print(f"  1 thread : {best[1]:.3e} particle-steps/s")
    print(f"  2 threads: {best[2]:.3e} particle-steps/s  (speed-up {best[2] / best[1]:.2f})")
    print(f"  state arrays: {data / scene.n_particles:.0f} B per particle (bonds included)")


if __name__ == "__main__":
    main()
