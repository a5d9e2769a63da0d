"""Two session-8 changes undone one at a time, and one session-11 alternative, against the
kernels as they are (bench_kink).

- ``wall check at skin / 2``: the wall list rebuilt when a disk's displacement plus the
  terrain's exceeds half the skin (before session 8) instead of the whole skin
  (``dem.kernel.WALL_STALE``), in the serial and the team kernel;
- ``barrier on one line``: the team kernel with the spin barrier of before session 8
  (arrivals and generation on one cache line, the arrivals reset by the last thread;
  ``bench_sync.barrier_one_line``);
- ``flag barrier``: the team kernel with ``bench_sync.barrier_flags`` (each thread stores its
  own generation on its own line, no read-modify-write; tried in session 11, not adopted).

Each variant is the generated source patched and compiled uncached; all run in
interleaved rounds of 1,000 steps, the order rotated each round
(``profile_team_phases.round_order``). Printed: min / median µs per step, the wall and pair
rebuilds, per-round ratios (variant / as is: above 1, the change helped), and whether the
variants end bit for bit where the kernels as they are do.

Usage::

    python benchmarks/bench_team_changes.py [--n 1000] [--rounds 24]
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import profile_team_phases as ptp  # noqa: E402

_BARRIER_IMPORT = "from dem.spin_barrier import barrier, rendezvous"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=24)
    a = ap.parse_args()

    import numba

    import dem
    from dem.kernel import WALL_STALE

    scene = dem.load_scene("bench_kink", n_particles=a.n, n_steps=10**7)
    numba.set_num_threads(2)
    folder = Path(tempfile.mkdtemp())
    shutil.copy(Path(__file__).resolve().parent / "bench_sync.py", folder / "bench_sync.py")
    half = WALL_STALE.replace("> skin", "> 0.5 * skin")
    calls, engines = {}, {}
    for name, threads, patch in (
            ("serial, as is", 1, None),
            ("serial, wall check at skin / 2", 1, (WALL_STALE, half)),
            ("team, as is", 2, None),
            ("team, wall check at skin / 2", 2, (WALL_STALE, half)),
            ("team, barrier on one line", 2,
             (_BARRIER_IMPORT, "from bench_sync import barrier_one_line as barrier\n"
                               "from dem.spin_barrier import rendezvous")),
            ("team, flag barrier", 2, "flags")):
        eng = dem.Engine(scene, threads=threads, sync="team" if threads == 2 else "auto")
        src = Path(eng.kernel_path).read_text()
        if patch == "flags":
            src = ptp.replace_exactly(src, "gen = barrier(bar, nch, gen)",
                                      "gen = barrier_flags(bar, nch, gen, c)", 2, "team_chunk")
            src = ptp.replace_exactly(src, _BARRIER_IMPORT, _BARRIER_IMPORT
                                      + "\nfrom bench_sync import barrier_flags", 1, "the kernel")
            from bench_sync import flag_state
            eng._team = (flag_state(2), *eng._team[1:])
        elif patch is not None:
            if patch[0] not in src:
                raise RuntimeError(f"the kernel no longer contains {patch[0]!r}: update")
            src = src.replace(patch[0], patch[1])
        mod, _ = ptp.load_profiled(src, folder, f"rb_changes_{len(calls)}")
        caller = ptp.serial_caller if threads == 1 else ptp.team_caller
        calls[name], engines[name] = caller(mod, eng), eng
    for c in calls.values():
        c(20)
    steps = 1000
    times, _ = ptp.interleaved_rounds(calls, a.rounds, steps)
    print(f"N = {scene.n_particles}, bench_kink, {a.rounds} interleaved rounds of {steps} steps")
    for k, v in times.items():
        st = engines[k].state["status"]
        print(f"  {k:32s} min {np.min(v):6.2f}, median {np.median(v):6.2f} us/step; "
              f"wall rebuilds {int(st[6])}, pair rebuilds {int(st[3])}")
    for k in calls:
        if "as is" in k:
            continue
        base = k.split(",")[0] + ", as is"
        ratio = np.array(times[k]) / np.array(times[base])
        same = all(np.array_equal(engines[k].state[q], engines[base].state[q])
                   for q in ("x", "y", "vx", "vy", "w", "nl_xi"))
        print(f"  {k} / as is: median {np.median(ratio):.3f} (quartiles "
              f"{np.percentile(ratio, 25):.3f}, {np.percentile(ratio, 75):.3f}), the kernel "
              f"as is faster in {int(np.sum(ratio > 1))} of {a.rounds}; bit-identical {same}")
    for q in (np.median,):
        print(f"  speed-up over serial ({q.__name__}): as is "
              f"{q(times['serial, as is']) / q(times['team, as is']):.2f}, both with the wall "
              f"check at skin / 2 {q(times['serial, wall check at skin / 2']) / q(times['team, wall check at skin / 2']):.2f}")


if __name__ == "__main__":
    main()
