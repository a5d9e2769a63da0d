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

At the end, the host's 2-thread ceiling in those minutes (independent compute loops,
``_common.parallel_ceiling``), the most any 2-thread code could gain.

``--reference`` times LAMMPS alone on its own reference input (``in.kink2d``, shipped in
``dem.lammps``) for both pair styles, ``gran/hooke`` and ``gran/hooke/history``, on 1 and 2
ranks, with LAMMPS's breakdown of the loop time (Pair, Neigh, Comm, Modify, Other).

Run: ``python benchmarks/bench_vs_lammps.py [--sizes 10000 100000] [--steps 5000 1000]
[--repeats 3] [--json PATH | --no-json] [--reference]``.  Needs ``lmp`` (and ``mpirun``
for 2 ranks); without it the script says so in one line and exits.  The figures go to
``docs/benchmarks/bench_vs_lammps.json`` unless ``--json PATH`` or ``--no-json``.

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

from _common import RESULTS_DIR, add_json_option, machine, parallel_ceiling, write_json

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


def reference(sizes: list[int], steps: list[int], ranks: list[int]) -> list[dict[str, Any]]:
    """LAMMPS alone on ``in.kink2d``: one row per size, pair style and rank count (2+ ranks
    with static and dynamic balancing), 1,000 untimed equilibration steps first."""
    from dem.lammps.runner import kink2d_input, run_lammps

    rows = []
    for n, s in zip(sizes, steps, strict=True):
        for pstyle in ("gran/hooke", "gran/hooke/history"):
            for np_ in ranks:
                variables = {"N": n, "nsteps": s, "nequil": 1000, "pstyle": pstyle,
                             "wstyle": pstyle.removeprefix("gran/"), "bal": int(np_ > 1),
                             "limdamp": 0}
                with kink2d_input() as inp:
                    run = run_lammps(inp, variables, np=np_, timeout=3600)
                last = run.last
                pct = last.timing_percent
                row = {"pstyle": pstyle, "np": np_, "natoms": last.natoms, "steps": last.nsteps,
                       "loop_s": last.loop_time, "rate": last.particle_steps_per_second,
                       **{k.lower() + "_pct": pct.get(k, float("nan"))
                          for k in ("Pair", "Neigh", "Comm", "Modify", "Other")},
                       "version": run.version}
                rows.append(row)
                print(f"  {pstyle:19s} ranks={np_} N={row['natoms']:7d} S={row['steps']:6d} "
                      f"loop {row['loop_s']:8.3f} s  {row['rate']:.3e} particle-steps/s  "
                      f"pair {row['pair_pct']:.0f} % neigh {row['neigh_pct']:.0f} % "
                      f"comm {row['comm_pct']:.0f} % modify {row['modify_pct']:.0f} %",
                      flush=True)
    return rows


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark (module docstring); returns 0 (also when LAMMPS is absent)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10000, 100000])
    ap.add_argument("--steps", type=int, nargs="+", default=[5000, 1000])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cores", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--reference", action="store_true",
                    help="LAMMPS alone on in.kink2d, both pair styles (writes JSON only to "
                         "an explicit --json)")
    add_json_option(ap, "bench_vs_lammps")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--cold", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--n", type=int, default=0, help=argparse.SUPPRESS)
    ap.add_argument("--threads", type=int, default=1, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(args.n, args.steps[0], args.threads, args.cold)))
        return 0
    if len(args.steps) != len(args.sizes):
        ap.error("--steps needs one value per --sizes value")

    from dem.lammps.runner import INSTALL_HINT, find_lmp, find_mpirun, run_lammps

    if find_lmp() is None:
        print(f"LAMMPS not found, nothing to compare: {INSTALL_HINT}")
        return 0
    if any(c > 1 for c in args.cores) and find_mpirun() is None:
        print("mpirun not found: LAMMPS and rockboost on 1 core only")
        args.cores = [c for c in args.cores if c == 1]
    mach = machine()
    print(f"machine: {mach['cpu']}, {mach['cores']} logical cores; {mach['platform']}")
    if args.reference:
        rows = reference(args.sizes, args.steps, args.cores)
        if args.json != RESULTS_DIR / "bench_vs_lammps.json":
            write_json(args, {"reference": rows}, mach)
        return 0

    import dem
    from dem.lammps.export import export_scene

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
    print()
    print(f"2-thread ceiling of this machine at the end of the run (independent compute "
          f"loops): {ceiling:.2f}")
    print("| N | steps | cores | LAMMPS (particle-steps/s) | rockboost | rockboost/LAMMPS |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        lab = (f"{r['cores']} (LAMMPS {r['cores']} rank{'s' if r['cores'] > 1 else ''}"
               f"{', bal' if r['cores'] > 1 else ''}; rockboost {r['cores']} thread"
               f"{'s' if r['cores'] > 1 else ''})")
        print(f"| {r['n']} | {r['steps']} | {lab} | {r['lammps']:.3e} | {r['rockboost']:.3e} | "
              f"{r['ratio']:.2f} |")
    for n in sorted({r["n"] for r in rows}):
        by = {r["cores"]: r for r in rows if r["n"] == n}
        if 1 in by and 2 in by:
            print(f"2-core speed-up at N = {n}: rockboost "
                  f"{_ratio(by[2]['rockboost'], by[1]['rockboost']):.2f}, LAMMPS "
                  f"{_ratio(by[2]['lammps'], by[1]['lammps']):.2f}")
    print(f"\ncold start (N = {cold['n']}, 1 thread): first Engine + advance(1) "
          f"{cold['first_call_s']:.2f} s with an empty kernel cache (Numba compile), "
          f"{warm['first_call_s']:.2f} s in a second process with the cache; import + scene "
          f"{warm['import_load_s']:.2f} s")
    write_json(args, {"rows": rows, "cold": cold, "cached": warm,
                      "ceiling_2_threads": ceiling}, mach)
    return 0


if __name__ == "__main__":
    sys.exit(main())
