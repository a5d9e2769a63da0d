"""rockboost vs LAMMPS's BPM package on the S2 study block, both timed in one run.

The scene (default ``s2_zhao2017_study``: ~21,000 bonded disks, ~46,000 bonds, contact,
friction, terrain, local damping, gravity) is exported once by ``dem.lammps.export``:
``bond_style bpm/rotational`` with rockboost's per-bond springs and strengths in
``--bond-types`` bins (default 64; 0 = one type per distinct bond), ``pair_style
granular`` (Hooke, ``coeff_restitution``, linear history), ``fix wall/gran/region
granular`` for the slope and the floor, ``fix damping/cundall``; the same dt and skin
(docs/lammps.md lists where the laws differ).  Then, interleaved and repeated
(``_common.interleaved``: the order rotates each round), for each core count:

* LAMMPS from t = 0 for ``--steps`` steps (1 rank; 2 ranks with static and dynamic
  balancing): the "Loop time" (setup excluded) → particle-steps/s = N·S/T;
* rockboost in a fresh worker process (``NUMBA_NUM_THREADS`` = cores): an engine that
  loads or compiles the kernel, then a second ``Engine(scene)`` timed over the same
  ``--steps`` steps from t = 0 (``advance``; engine building excluded, as LAMMPS's setup).

Best of ``--repeats`` per code and core count; the ratio rockboost/LAMMPS, N, the bonds,
the machine, the host's load (``os.getloadavg``, before and after) and the LAMMPS build
are printed and, with the default options, written to
``docs/benchmarks/bench_vs_lammps_bonded.json`` (other options write only to an explicit
``--json PATH``).  On a shared host identical LAMMPS repeats move by tens of percent: quote
a ratio only from a run with a low load.

Run: ``python benchmarks/bench_vs_lammps_bonded.py [--scene s2_zhao2017_study]
[--steps 2000] [--repeats 3] [--cores 1 2] [--bond-types 64] [--json PATH | --no-json]``.
Needs LAMMPS with the BPM package (``pip install rockboost[lammps]``); without it the
script says so in one line and exits.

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
from typing import Any

from _common import RESULTS_DIR, add_json_option, describe_machine, interleaved, machine, write_json

DEFAULTS = {"scene": "s2_zhao2017_study", "steps": 2000, "repeats": 3, "cores": [1, 2],
            "bond_types": 64}


def _ratio(a: float, b: float) -> float:
    return a / b if b else float("nan")


def worker(scene_name: str, steps: int, threads: int) -> dict[str, Any]:
    """Time rockboost in this process (called through ``--worker``)."""
    import dem

    scene = dem.load_scene(scene_name)
    warm = dem.Engine(scene, threads=threads) if threads > 1 else dem.Engine(scene)
    warm.advance(2)  # kernel compiled or loaded from the cache
    del warm
    eng = dem.Engine(scene, threads=threads) if threads > 1 else dem.Engine(scene)
    t0 = time.perf_counter()
    done = eng.advance(steps)
    sec = time.perf_counter() - t0
    eng.check_status()
    return {"n": scene.n_particles, "bonds": scene.bonds.n, "threads": threads, "steps": done,
            "seconds": sec, "rate": scene.n_particles * done / sec}


def _spawn(scene_name: str, steps: int, threads: int) -> dict[str, Any]:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(max(threads, 1)),
               NUMBA_THREADING_LAYER="omp", OMP_NUM_THREADS="1")
    cmd = [sys.executable, __file__, "--worker", "--scene", scene_name, "--steps", str(steps),
           "--threads", str(threads)]
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise RuntimeError(f"worker failed: {' '.join(cmd)}\n{res.stderr[-3000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def _load() -> list[float]:
    return [round(v, 2) for v in os.getloadavg()]


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark (module docstring); returns 0 (also when LAMMPS is absent)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default=DEFAULTS["scene"],
                    help="bonded scene (default s2_zhao2017_study; s2_zhao2017 for a quick run)")
    ap.add_argument("--steps", type=int, default=DEFAULTS["steps"])
    ap.add_argument("--repeats", type=int, default=DEFAULTS["repeats"])
    ap.add_argument("--cores", type=int, nargs="+", default=DEFAULTS["cores"])
    ap.add_argument("--bond-types", type=int, default=DEFAULTS["bond_types"],
                    help="LAMMPS bond types (quantile bins; 0: one per distinct bond)")
    add_json_option(ap, "bench_vs_lammps_bonded")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--threads", type=int, default=1, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(args.scene, args.steps, args.threads)))
        return 0

    from dem.lammps.runner import (
        INSTALL_HINT,
        find_lmp,
        find_mpirun,
        lammps_packages,
        run_lammps,
    )

    lmp = find_lmp()
    if lmp is None:
        print(f"LAMMPS not found, nothing to compare: {INSTALL_HINT}")
        return 0
    packages, version = lammps_packages(lmp)
    if "BPM" not in packages.split():
        print(f"LAMMPS at {lmp} ({version}) has no BPM package, nothing to compare: "
              "pip install rockboost[lammps]")
        return 0
    if any(c > 1 for c in args.cores) and find_mpirun(lmp) is None:
        print("mpirun not found: LAMMPS and rockboost on 1 core only")
        args.cores = [c for c in args.cores if c == 1]

    import dem
    from dem.lammps.export import export_scene

    mach = machine()
    load0 = _load()
    print(describe_machine(mach))
    print(f"LAMMPS {version} ({lmp}); load average (1, 5, 15 min) at the start: {load0}")
    scene = dem.load_scene(args.scene)
    n, nb = scene.n_particles, scene.bonds.n if scene.bonds is not None else 0
    rates: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory(prefix="rb_vs_bpm_") as tmp:
        ex = export_scene(scene, tmp, quiet=True, bond_types=args.bond_types or None)
        bonds = ex.manifest["bonds"]
        print(f"{args.scene}: N = {n} disks, {nb} bonds ({bonds['n_types']} LAMMPS bond types, "
              f"largest coefficient deviation {bonds['max_coefficient_deviation']:.3g}), "
              f"{args.steps} steps of dt = {scene.dt:.6g} s from t = 0; best of "
              f"{args.repeats}, interleaved")

        def lammps(cores: int) -> None:
            run = run_lammps(ex.input_path, {"nsteps": args.steps, "bal": int(cores > 1)},
                             np=cores, cwd=tmp, timeout=3600, lmp=lmp)
            rate = run.particle_steps_per_second
            rates.setdefault(f"lammps_{cores}", []).append(rate)
            print(f"  LAMMPS    {cores} core(s): {rate:.3e} particle-steps/s", flush=True)

        def rockboost(cores: int) -> None:
            rate = _spawn(args.scene, args.steps, cores)["rate"]
            rates.setdefault(f"rockboost_{cores}", []).append(rate)
            print(f"  rockboost {cores} core(s): {rate:.3e} particle-steps/s", flush=True)

        variants = {}
        for cores in args.cores:
            variants[f"lammps_{cores}"] = lambda c=cores: lammps(c)
            variants[f"rockboost_{cores}"] = lambda c=cores: rockboost(c)
        interleaved(variants, args.repeats)
    load1 = _load()
    rows = []
    for cores in args.cores:
        lr, rr = max(rates[f"lammps_{cores}"]), max(rates[f"rockboost_{cores}"])
        rows.append({"cores": cores, "lammps": lr, "rockboost": rr, "ratio": _ratio(rr, lr),
                     "lammps_all": rates[f"lammps_{cores}"],
                     "rockboost_all": rates[f"rockboost_{cores}"]})
    print()
    print(f"N = {n}, bonds = {nb}, steps = {args.steps}; load average at the end: {load1}")
    print("| cores | LAMMPS BPM (particle-steps/s) | rockboost | rockboost/LAMMPS |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| {r['cores']} | {r['lammps']:.3e} | {r['rockboost']:.3e} | {r['ratio']:.2f} |")
    payload = {"scene": args.scene, "n": n, "bonds": nb, "steps": args.steps,
               "repeats": args.repeats, "bond_types": bonds["n_types"],
               "bond_coefficient_deviation": bonds["max_coefficient_deviation"],
               "lammps_version": version, "load_average_start": load0,
               "load_average_end": load1, "rows": rows}
    chosen = {"scene": args.scene, "steps": args.steps, "repeats": args.repeats,
              "cores": args.cores, "bond_types": args.bond_types}
    if chosen != DEFAULTS and args.json == RESULTS_DIR / "bench_vs_lammps_bonded.json":
        print("(options other than the defaults: no JSON written; give --json PATH to keep it)")
    else:
        write_json(args, payload, mach)
    return 0


if __name__ == "__main__":
    sys.exit(main())
