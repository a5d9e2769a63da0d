"""rockboost vs LAMMPS on the same scene (bench_kink), both timed in one run.

For each N (default 1e4 with 5000 steps and 1e5 with 1000 steps) the scene is exported
once (``dem.lammps.export``); then, interleaved and repeated (best of ``--repeats``):

* LAMMPS, 1 rank, and 2 ranks with ``-var bal 1`` (static + dynamic balancing): the
  "Loop time" of the run (setup excluded) → particle-steps/s = N·S/T;
* rockboost with ``NUMBA_NUM_THREADS=1`` (serial kernel) and 2 threads (the engine's
  parallel kernel), each in a fresh worker process: ``Engine(scene)``, a warm-up
  ``advance(200)`` (compile or cache load excluded), then the timed ``advance(S)``.

Cold start (N = 1e4): the first ``Engine`` + ``advance(1)`` in a process with an empty
kernel cache (Numba compile included) vs a second process that finds the cache.

At the end, the two 2-thread ceilings of the host in those minutes: independent compute
loops (``machine_ceiling.py``) and two independent serial DEM runs of the first size at
once (``workload_ceiling.py``, at most 5,000 disks), the most a 2-thread kernel could gain.

Run: ``python benchmarks/bench_vs_lammps.py [--sizes 10000 100000] [--steps 5000 1000]
[--repeats 3] [--json out.json]``.  Needs ``lmp`` (and ``mpirun`` for 2 ranks).

Examples
--------
>>> _ratio(2.0e7, 1.0e7)
2.0
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

WARMUP = 200


def _ratio(a: float, b: float) -> float:
    return a / b if b else float("nan")


def worker(n: int, steps: int, threads: int, cold: bool) -> dict[str, Any]:
    """Time rockboost in this process (called through ``--worker``)."""
    t0 = time.perf_counter()
    import dem

    scene = dem.load_scene("bench_kink", n_particles=n, n_steps=steps + WARMUP)
    t1 = time.perf_counter()
    eng = dem.Engine(scene, threads=threads) if threads > 1 else dem.Engine(scene)
    eng.advance(1)
    t2 = time.perf_counter()
    out: dict[str, Any] = {"n": scene.n_particles, "threads": threads, "sync": eng.sync,
                           "import_load_s": t1 - t0, "first_call_s": t2 - t1}
    if cold:
        return out
    eng.advance(WARMUP - 1)
    t3 = time.perf_counter()
    done = eng.advance(steps)
    t4 = time.perf_counter()
    eng.check_status()
    out.update(steps=done, seconds=t4 - t3, rate=scene.n_particles * done / (t4 - t3))
    return out


def _spawn(n: int, steps: int, threads: int, cold: bool = False,
           cache: str | None = None) -> dict[str, Any]:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(max(threads, 1)),
               NUMBA_THREADING_LAYER="omp", OMP_NUM_THREADS="1")
    if cache is not None:
        env["ROCKBOOST_KERNEL_CACHE"] = cache
    cmd = [sys.executable, __file__, "--worker", "--n", str(n), "--steps", str(steps),
           "--threads", str(threads)] + (["--cold"] if cold else [])
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise RuntimeError(f"worker failed: {' '.join(cmd)}\n{res.stderr[-3000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark (module docstring); returns 0, or 2 without LAMMPS."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10000, 100000])
    ap.add_argument("--steps", type=int, nargs="+", default=[5000, 1000])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cores", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--json", default=None)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--cold", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--n", type=int, default=0, help=argparse.SUPPRESS)
    ap.add_argument("--threads", type=int, default=1, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(args.n, args.steps[0], args.threads, args.cold)))
        return 0

    import numpy as np
    from machine_ceiling import parallel_ceiling
    from workload_ceiling import workload_ceiling

    import dem
    from dem.lammps.compare import machine
    from dem.lammps.export import export_scene
    from dem.lammps.runner import INSTALL_HINT, find_lmp, run_lammps

    if find_lmp() is None:
        print(f"LAMMPS not found: {INSTALL_HINT}", file=sys.stderr)
        return 2
    if len(args.steps) != len(args.sizes):
        ap.error("--steps needs one value per --sizes value")
    mach = machine()
    print(f"machine: {mach['cpu']}, {mach['cores']} logical cores; {mach['platform']}")
    print(f"rockboost: warm Engine.advance after {WARMUP} warm-up steps, fresh process per "
          "measurement; LAMMPS: Loop time (setup excluded); best of "
          f"{args.repeats}, interleaved")
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="rb_vs_lmp_") as tmp:
        for n_target, steps in zip(args.sizes, args.steps, strict=True):
            scene = dem.load_scene("bench_kink", n_particles=n_target, n_steps=steps)
            d = Path(tmp) / f"n{n_target}"
            export_scene(scene, d, quiet=True)
            best: dict[tuple[str, int], float] = {}
            for rep in range(args.repeats):
                for cores in args.cores:
                    run = run_lammps(d / "in.scene", {"nsteps": steps,
                                                      "bal": 1 if cores > 1 else 0},
                                     np=cores, cwd=d, timeout=3600)
                    lr = run.particle_steps_per_second
                    rb = _spawn(n_target, steps, cores)
                    best[("lammps", cores)] = max(best.get(("lammps", cores), 0.0), lr)
                    best[("rockboost", cores)] = max(best.get(("rockboost", cores), 0.0),
                                                     rb["rate"])
                    print(f"  N={scene.n_particles} S={steps} cores={cores} rep={rep}: LAMMPS "
                          f"{lr:.3e}, rockboost {rb['rate']:.3e} particle-steps/s", flush=True)
            for cores in args.cores:
                lr, rr = best[("lammps", cores)], best[("rockboost", cores)]
                rows.append({"n": scene.n_particles, "steps": steps, "cores": cores,
                             "lammps": lr, "rockboost": rr, "ratio": _ratio(rr, lr)})
        cache = str(Path(tmp) / "kernel_cache")
        n0 = args.sizes[0]
        cold = _spawn(n0, 1, 1, cold=True, cache=cache)
        warm = _spawn(n0, 1, 1, cold=True, cache=cache)
    ceiling = parallel_ceiling()
    step_ceiling = workload_ceiling(n=min(args.sizes[0], 5000), steps=2000, rounds=10)
    print()
    print(f"2-thread ceiling of this machine at the end of the run (independent compute "
          f"loops, benchmarks/machine_ceiling.py): {ceiling:.2f}")
    q = np.percentile(step_ceiling["rounds"], [25, 75])
    print(f"2-thread ceiling of the DEM step at N = {step_ceiling['n_disks']} (two independent "
          f"serial runs at once, benchmarks/workload_ceiling.py): median "
          f"{step_ceiling['ceiling']:.2f} (quartiles {q[0]:.2f}, {q[1]:.2f})")
    print("| N | steps | cores | LAMMPS (particle-steps/s) | rockboost | rockboost/LAMMPS |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        lab = (f"{r['cores']} (LAMMPS {r['cores']} rank{'s' if r['cores'] > 1 else ''}"
               f"{', bal' if r['cores'] > 1 else ''}; rockboost {r['cores']} thread"
               f"{'s' if r['cores'] > 1 else ''})")
        print(f"| {r['n']} | {r['steps']} | {lab} | {r['lammps']:.3e} | {r['rockboost']:.3e} | "
              f"{r['ratio']:.2f} |")
    print(f"\ncold start (N = {cold['n']}, 1 thread): first Engine + advance(1) "
          f"{cold['first_call_s']:.2f} s with an empty kernel cache (Numba compile), "
          f"{warm['first_call_s']:.2f} s in a second process with the cache; import + scene "
          f"{warm['import_load_s']:.2f} s")
    if args.json:
        Path(args.json).write_text(json.dumps({"machine": mach, "rows": rows,
                                               "cold": cold, "cached": warm,
                                               "ceiling_2_threads": ceiling,
                                               "ceiling_dem_step": step_ceiling}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
