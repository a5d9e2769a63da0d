"""LAMMPS reference benchmark: the 2D kink scene of ``in.kink2d`` timed through ``run_lammps``.

Runs the matrix N ∈ {1e3, 1e4, 1e5} × {gran/hooke, gran/hooke/history} × {1 rank, 2 ranks
with ``-var bal 1``} and prints atoms, timed steps, loop time, particle-steps/s, contacts
per particle and LAMMPS's timing breakdown.  :func:`measure` times one case; the DEM
benchmark calls it to time LAMMPS in the same run as rockboost (only ratios measured in
one run on one machine are meaningful)::

    python benchmarks/lammps_reference.py                 # the full matrix (~4-6 min, 2 cores)
    python benchmarks/lammps_reference.py --n 10000 --np 1 --styles gran/hooke/history
    python benchmarks/lammps_reference.py --quick         # N = 1e3 and 1e4, fewer steps

Examples
--------
>>> from benchmarks.lammps_reference import measure
>>> r = measure(1000, 2000, "gran/hooke/history")  # doctest: +SKIP
>>> r["natoms"], r["particle_steps_per_s"] > 1e6  # doctest: +SKIP
(1080, True)
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as _np  # `np` is measure()'s rank-count argument

if __package__ in (None, ""):  # run as a script: make the repository importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dem.lammps.runner import find_lmp, find_mpirun, kink2d_input, run_lammps  # noqa: E402

#: Timed steps per N in the reference matrix (as ../shared/bench/lammps/run_lammps.sh).
REFERENCE_STEPS: dict[int, int] = {1000: 20000, 10000: 5000, 100000: 2000}
PAIR_STYLES: tuple[str, ...] = ("gran/hooke", "gran/hooke/history")
SECTIONS: tuple[str, ...] = ("Pair", "Neigh", "Comm", "Modify", "Other")


def wall_style(pstyle: str) -> str:
    """``fix wall/gran`` style matching a pair style: ``gran/hooke/history`` -> ``hooke/history``.

    Examples
    --------
    >>> wall_style("gran/hooke"), wall_style("gran/hooke/history")
    ('hooke', 'hooke/history')
    """
    if pstyle not in PAIR_STYLES:
        raise ValueError(f"pstyle must be one of {PAIR_STYLES}, got {pstyle!r}")
    return pstyle.removeprefix("gran/")


def measure(
    n_particles: int,
    n_steps: int,
    pstyle: str = "gran/hooke/history",
    np: int = 1,
    bal: int = 0,
    *,
    nequil: int = 1000,
    limdamp: int = 0,
    log_path: str | os.PathLike[str] | None = None,
    timeout: float | None = 900.0,
    lmp: str | None = None,
) -> dict[str, Any]:
    """Time LAMMPS on the kink scene (``in.kink2d`` shipped in ``dem.lammps``).

    Parameters
    ----------
    n_particles : int
        Target N (``-var N``); LAMMPS builds slightly more (1,080 for 1,000).
    n_steps : int
        Timed steps (the second ``run``), after ``nequil`` untimed equilibration steps.
    pstyle : {"gran/hooke", "gran/hooke/history"}
        Pair style (history-free or with tangential history); the walls follow it.
    np : int
        MPI ranks (``mpirun ... --bind-to core`` when > 1); OMP_NUM_THREADS=1.
    bal : int
        1 = static + dynamic load balancing (``-var bal 1``; needed for 2 ranks to help).
    nequil : int, optional
        Equilibration steps before the timed run (reference: 1000).
    limdamp : int, optional
        1 = ``limit_damping`` (no attractive normal force, as rockboost).
    log_path : path, optional
        Keep the LAMMPS log there.
    timeout : float, optional
        Seconds.
    lmp : str, optional
        LAMMPS binary.

    Returns
    -------
    dict
        ``code, pstyle, wstyle, np, bal, limdamp, n_target, natoms, nsteps, nequil,
        loop_time_s, particle_steps_per_s, timesteps_per_s, avg_contacts`` (mean
        ``contact/atom`` count -- particle-particle contacts per particle, walls not
        counted -- at the last thermo line), ``avg_contacts_mean`` (over the timed run's
        thermo lines), ``timing_pct`` (section -> % of loop time), ``pair_pct, neigh_pct,
        comm_pct, modify_pct, other_pct``, ``cpu_pct``, ``lammps_version``, ``wall_s``
        (whole command incl. start-up), ``command``.

    Raises
    ------
    dem.lammps.runner.LammpsNotFound, dem.lammps.runner.LammpsError
        As :func:`dem.lammps.runner.run_lammps`.

    Examples
    --------
    >>> measure(1000, 1000, "gran/hooke")["natoms"]  # doctest: +SKIP
    1080
    """
    ws = wall_style(pstyle)
    variables = {"N": int(n_particles), "nsteps": int(n_steps), "nequil": int(nequil),
                 "pstyle": pstyle, "wstyle": ws, "bal": int(bal), "limdamp": int(limdamp)}
    with kink2d_input() as inp:
        run = run_lammps(inp, variables, np=np, log_path=log_path, timeout=timeout, lmp=lmp)
    last = run.last
    cav = last.thermo.get("c_cavg", _np.empty(0))
    pct = last.timing_percent
    return {
        "code": "lammps",
        "pstyle": pstyle,
        "wstyle": ws,
        "np": int(np),
        "bal": int(bal),
        "limdamp": int(limdamp),
        "n_target": int(n_particles),
        "natoms": last.natoms,
        "nsteps": last.nsteps,
        "nequil": int(nequil),
        "loop_time_s": last.loop_time,
        "particle_steps_per_s": last.particle_steps_per_second,
        "timesteps_per_s": last.timesteps_per_second,
        "avg_contacts": float(cav[-1]) if cav.size else float("nan"),
        "avg_contacts_mean": float(cav.mean()) if cav.size else float("nan"),
        "timing_pct": pct,
        **{f"{s.lower()}_pct": pct.get(s, float("nan")) for s in SECTIONS},
        "cpu_pct": last.cpu_percent,
        "lammps_version": run.version,
        "wall_s": run.wall_time,
        "command": " ".join(run.command or []),
    }


def reference_matrix(
    sizes: Sequence[int] = (1000, 10000, 100000),
    styles: Sequence[str] = PAIR_STYLES,
    ranks: Sequence[int] = (1, 2),
    *,
    steps: dict[int, int] | None = None,
    nequil: int = 1000,
    log_dir: str | os.PathLike[str] | None = None,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Run the matrix; 2+ ranks use ``bal = 1``.  Returns one :func:`measure` dict per case.

    Examples
    --------
    >>> rows = reference_matrix([1000], ranks=[1], steps={1000: 1000})  # doctest: +SKIP
    >>> len(rows)  # doctest: +SKIP
    2
    """
    steps = {**REFERENCE_STEPS, **(steps or {})}
    rows = []
    for n in sizes:
        s = steps.get(n, max(2000, int(2e7 / n)))
        for ps in styles:
            for r in ranks:
                log = None
                if log_dir is not None:
                    Path(log_dir).mkdir(parents=True, exist_ok=True)
                    log = Path(log_dir) / f"{ps.replace('/', '_')}_np{r}_N{n}.log"
                row = measure(n, s, ps, np=r, bal=int(r > 1), nequil=nequil, log_path=log)
                rows.append(row)
                if progress:
                    print(format_table([row], header=not rows[:-1]), flush=True)
    return rows


def format_table(rows: Sequence[dict[str, Any]], *, header: bool = True) -> str:
    """Fixed-width table of :func:`measure` results.

    Examples
    --------
    >>> row = {"pstyle": "gran/hooke", "np": 1, "bal": 0, "natoms": 1080, "nsteps": 20000,
    ...        "loop_time_s": 1.5, "particle_steps_per_s": 1.44e7, "avg_contacts": 2.7,
    ...        "pair_pct": 60.0, "neigh_pct": 1.0, "comm_pct": 0.1, "modify_pct": 37.0,
    ...        "other_pct": 1.9}
    >>> print(format_table([row]).splitlines()[1].split()[:6])
    ['gran/hooke', '1', '0', '1080', '20000', '1.500']
    """
    cols = ("pstyle", "np", "bal", "atoms", "steps", "loop_s", "part-steps/s", "contacts",
            "pair%", "neigh%", "comm%", "modify%", "other%")
    fmt = "{:<19} {:>2} {:>3} {:>7} {:>6} {:>8} {:>12} {:>8} {:>6} {:>6} {:>6} {:>7} {:>6}"
    lines = [fmt.format(*cols)] if header else []
    for r in rows:
        lines.append(fmt.format(
            r["pstyle"], r["np"], r["bal"], r["natoms"], r["nsteps"], f"{r['loop_time_s']:.3f}",
            f"{r['particle_steps_per_s']:.3e}", f"{r['avg_contacts']:.3f}",
            *(f"{r[f'{s.lower()}_pct']:.2f}" for s in SECTIONS),
        ))
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: run the matrix and print the table (``--json PATH`` saves the rows)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[1000, 10000, 100000],
                    help="target particle counts")
    ap.add_argument("--styles", nargs="+", default=list(PAIR_STYLES), choices=PAIR_STYLES)
    ap.add_argument("--np", type=int, nargs="+", default=[1, 2], help="MPI ranks (>1: bal 1)")
    ap.add_argument("--steps", type=str, default="",
                    help="override timed steps, e.g. '100000:1000,10000:2000'")
    ap.add_argument("--nequil", type=int, default=1000)
    ap.add_argument("--quick", action="store_true", help="N = 1e3, 1e4 with 1/4 of the steps")
    ap.add_argument("--log-dir", default=None, help="keep the LAMMPS logs there")
    ap.add_argument("--json", default=None, help="write the rows as JSON")
    a = ap.parse_args(argv)
    if find_lmp() is None:
        print("LAMMPS not found: apt-get install -y lammps (or set ROCKBOOST_LMP)",
              file=sys.stderr)
        return 2
    ranks = a.np
    if any(r > 1 for r in ranks) and find_mpirun() is None:
        print("mpirun not found: running 1 rank only", file=sys.stderr)
        ranks = [r for r in ranks if r == 1]
    steps = dict(REFERENCE_STEPS)
    sizes = a.n
    if a.quick:
        sizes = [n for n in sizes if n <= 10000] or [1000]
        steps = {n: s // 4 for n, s in steps.items()}
    for item in filter(None, a.steps.split(",")):
        n, s = item.split(":")
        steps[int(n)] = int(s)
    print(f"# LAMMPS kink2d reference: {find_lmp()}, OMP_NUM_THREADS=1, nequil={a.nequil}, "
          f"cpus={os.cpu_count()}", flush=True)
    t0 = time.perf_counter()
    rows = reference_matrix(sizes, a.styles, ranks, steps=steps, nequil=a.nequil,
                            log_dir=a.log_dir, progress=True)
    print(f"# version {rows[0]['lammps_version'] if rows else '?'}; "
          f"total wall {time.perf_counter() - t0:.1f} s")
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
