"""DEM engine benchmark: throughput, 2-thread speed-up, cold/warm start, memory.

All on the LAMMPS reference scene ``bench_kink`` (hex block on a 30° incline, Hooke
contacts with tangential history, walls), measured in one run on this machine:

* particle-steps/s of the warm kernel (``Engine.advance``), 1 and 2 threads, for
  N ≈ 1e3, 1e4, 1e5 (best of ``--repeats``, interleaved), and the speed-up; 2 threads
  with the spin-barrier team kernel (``sync = "team"``) and with two Numba parallel
  regions per step (``sync = "regions"``), and which one ``sync = "auto"`` picks;
* the machine's own 2-thread ceiling (``_common.parallel_ceiling``), in the same run;
* cold start (a fresh process with an empty kernel cache: code generation + Numba
  compilation + the first steps) vs warm start (a second fresh process reusing the
  cache, ``cache=True``);
* memory per particle at N = 1e5: the growth of resident memory while the engine
  is built and run, and the exact size of its state arrays;
* the same cold/warm start and memory for the bonded S2 study scene
  (``s2_zhao2017_study``: 21,345 disks, 46,259 bonds; ``--bonded``, which measures only
  that).

The comparison with LAMMPS (same scene, same run) is ``benchmarks/bench_vs_lammps.py``.
Usage::

    python benchmarks/bench_dem.py [--sizes 1000 10000 100000] [--repeats 3] [--no-memory]
                                   [--json PATH | --no-json]
    python benchmarks/bench_dem.py --bonded [--json PATH | --no-json]

The figures go to ``docs/benchmarks/bench_dem.json`` (``--bonded``:
``docs/benchmarks/bench_dem_bonded.json``) unless ``--json PATH`` or ``--no-json``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from _common import add_json_option, describe_machine, interleaved, parallel_ceiling, write_json

STEPS = {1000: 4000, 10000: 1000, 100000: 150}

_CHILD = r"""
import json, resource, sys, time
import numpy as np
t0 = time.perf_counter()
import dem
n, steps, threads, name = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
t_import = time.perf_counter()
if name == "bench_kink":
    scene = dem.load_scene(name, n_particles=n, n_steps=steps)
else:
    scene = dem.load_scene(name)
t_scene = time.perf_counter()
def rss():
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * resource.getpagesize()
before = rss()
eng = dem.Engine(scene, threads=threads)
eng.advance(steps)
t1 = time.perf_counter()
arrays = {id(v): v for v in list(eng.state.values()) + list(vars(eng).values())
          if isinstance(v, np.ndarray)}
data = sum(a.nbytes for a in arrays.values())
n_bonds = int(len(scene.bonds.i)) if getattr(scene, "bonds", None) is not None else 0
print(json.dumps({"n": scene.n_particles, "n_bonds": n_bonds, "wall_s": t1 - t0,
                  "import_s": t_import - t0, "scene_s": t_scene - t_import,
                  "engine_s": t1 - t_scene, "rss_engine": rss() - before,
                  "data_bytes": data}))
"""


def _child(n: int, steps: int, threads: int, cache: str, scene: str = "bench_kink") -> dict:
    env = dict(os.environ, ROCKBOOST_KERNEL_CACHE=cache, NUMBA_CACHE_DIR=cache)
    out = subprocess.run([sys.executable, "-c", _CHILD, str(n), str(steps), str(threads),
                          scene], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def throughput(sizes: list[int], repeats: int) -> list[dict]:
    """Best-of-``repeats`` warm particle-steps/s, 1 and 2 threads, interleaved."""
    import dem

    rows = []
    for n in sizes:
        steps = STEPS.get(n, max(100, int(4e6 / n)))
        scene = dem.load_scene("bench_kink", n_particles=n, n_steps=steps)
        # 2 threads: the spin-barrier team kernel and two Numba regions per step; the
        # default (sync = "auto") picks one of them by size
        engines = {1: dem.Engine(scene, threads=1), 2: dem.Engine(scene, threads=2, sync="team"),
                   "2r": dem.Engine(scene, threads=2, sync="regions")}
        auto = dem.Engine(scene, threads=2).sync
        for eng in engines.values():
            eng.advance(20)  # compile / warm up
        calls = {th: (lambda e=eng, s=steps: e.advance(s)) for th, eng in engines.items()}
        times = interleaved(calls, repeats)
        best = {th: scene.n_particles * steps / min(t) for th, t in times.items()}
        rows.append({"n": scene.n_particles, "steps": steps, "ps_1": best[1], "ps_2": best[2],
                     "speedup": best[2] / best[1], "sync_2": engines[2].sync, "auto": auto,
                     "ps_2_regions": best["2r"], "speedup_regions": best["2r"] / best[1]})
    return rows


def start_times() -> dict:
    """Cold (empty cache) and warm (cached) start of a fresh process, N = 1e3, 10 steps."""
    with tempfile.TemporaryDirectory() as cache:
        cold = _child(1000, 10, 1, cache)
        warm = _child(1000, 10, 1, cache)
    return {"cold_s": cold["wall_s"], "warm_s": warm["wall_s"]}


def memory_per_particle() -> dict:
    """Memory of an engine per particle (bytes), N = 1e5, after its first steps: the
    growth of resident memory while the engine is built and run, and the exact size
    of its state arrays (positions, velocities, forces, lists with history, ...)."""
    with tempfile.TemporaryDirectory() as cache:
        _child(1000, 5, 1, cache)  # fill the cache so that compilation does not count
        big = _child(100000, 5, 1, cache)
    return {"rss_bytes_per_particle": big["rss_engine"] / big["n"],
            "data_bytes_per_particle": big["data_bytes"] / big["n"], "n": big["n"]}


def bonded_start_and_memory(scene: str = "s2_zhao2017_study", steps: int = 10) -> dict:
    """Cold and warm start and memory of the bonded study scene: a fresh process with an
    empty kernel cache, then a second one that finds it (import, scene with its packing
    and bonds, engine and ``steps`` steps), and the resident growth and array bytes of
    the engine per particle (bonds included)."""
    with tempfile.TemporaryDirectory() as cache:
        cold = _child(0, steps, 1, cache, scene)
        warm = _child(0, steps, 1, cache, scene)
    return {"scene": scene, "steps": steps, "n": warm["n"], "n_bonds": warm["n_bonds"],
            "cold_s": cold["wall_s"], "warm_s": warm["wall_s"],
            "cold_engine_s": cold["engine_s"], "warm_engine_s": warm["engine_s"],
            "scene_s": warm["scene_s"], "import_s": warm["import_s"],
            "rss_bytes_per_particle": warm["rss_engine"] / warm["n"],
            "data_bytes_per_particle": warm["data_bytes"] / warm["n"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 100000])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-memory", action="store_true",
                    help="skip the memory measurement (it builds N = 1e5)")
    ap.add_argument("--bonded", action="store_true",
                    help="only the cold/warm start and memory of the bonded S2 study scene")
    add_json_option(ap, "bench_dem")
    a = ap.parse_args()
    print(describe_machine())
    if a.bonded:
        b = bonded_start_and_memory()
        print(f"{b['scene']} ({b['n']} disks, {b['n_bonds']} bonds), fresh process, "
              f"{b['steps']} steps: "
              f"cold {b['cold_s']:.1f} s (engine {b['cold_engine_s']:.1f} s with an empty kernel "
              f"cache), warm {b['warm_s']:.1f} s (engine {b['warm_engine_s']:.2f} s; import "
              f"{b['import_s']:.2f} s, scene with packing and bonds {b['scene_s']:.1f} s)")
        print(f"memory: {b['rss_bytes_per_particle']:.0f} B per particle of resident growth "
              f"while building and running the engine, {b['data_bytes_per_particle']:.0f} B per "
              "particle in its arrays (bonds included)")
        if a.json is not None and Path(a.json).name == "bench_dem.json":
            a.json = Path(a.json).with_name("bench_dem_bonded.json")
        write_json(a, {"bonded": b})
        return
    rows = throughput(a.sizes, a.repeats)
    ceiling = parallel_ceiling()
    print(f"2-thread ceiling of this machine now (independent compute loops, "
          f"_common.parallel_ceiling): {ceiling:.2f}")
    print(f"{'N':>8} {'steps':>6} {'1 thread ps/s':>14} {'2 thr. team':>12} {'speed-up':>9}"
          f" {'2 thr. regions':>15} {'speed-up':>9} {'auto':>8}")
    for r in rows:
        print(f"{r['n']:8d} {r['steps']:6d} {r['ps_1']:14.3e} {r['ps_2']:12.3e} {r['speedup']:9.2f}"
              f" {r['ps_2_regions']:15.3e} {r['speedup_regions']:9.2f} {r['auto']:>8}")
    st = start_times()
    print(f"start (fresh process, N = 1e3, 10 steps): cold {st['cold_s']:.1f} s (empty "
          f"kernel cache: generate + compile), warm {st['warm_s']:.1f} s (cached)")
    mem = None if a.no_memory else memory_per_particle()
    if mem is not None:
        print(f"memory at N = {mem['n']}: {mem['rss_bytes_per_particle']:.0f} B per particle "
              f"(resident growth while building and running the engine), "
              f"{mem['data_bytes_per_particle']:.0f} B per particle in its state arrays")
    write_json(a, {"throughput": rows, "start": st, "memory": mem,
                   "ceiling_2_threads": ceiling})


if __name__ == "__main__":
    main()
