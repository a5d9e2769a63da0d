"""The team kernel's force split by estimated cost, under both thread-to-chunk mappings.

The team kernel splits the disks between its two threads so that the estimated force
work is even (``dem.neighbours.disk_costs``: ``COST_DISK`` per disk, ``COST_CONTACT`` per
contact and wall-list entry, ``COST_ENTRY`` per other pair-list entry). When one chunk's
force phase is slower than the other's, the faster thread waits at the barrier. On a
shared VM part of that is the *thread*: one vCPU can be slower than the other for
minutes. Only the rest is the *chunk's* work, which a cost weight could correct.

This script separates the two. For each ``--cost-disk`` value it compiles the team
kernel with that ``COST_DISK`` (the split functions' own source, the constant
substituted), once as it is and once with the threads swapped (prange iteration ``c``
runs chunk ``1 - c``; the results do not change, which the script checks). It runs them
and the serial kernel in interleaved rounds of 1,000 steps (the order rotated each
round, ``profile_team_phases.round_order``), and prints:
- per variant the median µs per step, the speed-up over serial and the mean phases;
- per weight the mean of the two mappings' medians;
- chunk 1's force phase minus chunk 0's, split into the chunk's part (the mean of the
  two mappings) and the thread's part (half their difference).

With ``--regions`` it times the regions kernel instead (``sync="regions"``, used above
5,000 disks), which splits its force phases the same way; it has neither the phase
counters nor the swapped mapping, so it prints the medians only.

Usage::

    python benchmarks/bench_cost_split.py [--n 1080] [--rounds 30] [--cost-disk 4 6]
    python benchmarks/bench_cost_split.py --regions --n 10000 --rounds 20
"""

from __future__ import annotations

import argparse
import inspect
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import profile_team_phases as ptp  # noqa: E402


def split_source(cost_disk: float) -> str:
    """Source of ``split_cost_w``: ``dem.lists_parallel.split_cost_parallel`` with its
    ``disk_costs`` taking ``COST_DISK = cost_disk`` (the other weights unchanged)."""
    from dem import lists_parallel, neighbours

    costs = inspect.getsource(neighbours.disk_costs)
    if "COST_DISK" not in costs:
        raise RuntimeError("disk_costs no longer uses COST_DISK: update this script")
    costs = (costs.replace("def disk_costs(", "def disk_costs_w(")
             .replace("COST_DISK", repr(float(cost_disk))))
    split = inspect.getsource(lists_parallel.split_cost_parallel)
    split = (split.replace("def split_cost_parallel(", "def split_cost_w(")
             .replace("disk_costs(", "disk_costs_w("))
    head = ("from numba import prange\n"
            "from dem.neighbours import COST_CONTACT, COST_ENTRY, split_by_costs\n"
            "from dem.lists_parallel import check_bounds\n")
    return head + costs + "\n\n" + split + "\n\n"


def variant(path: str, folder: Path, name: str, cost_disk: float, swap: bool):
    """The team kernel at ``path`` with ``COST_DISK = cost_disk`` and, with ``swap``,
    prange iteration ``c`` running chunk ``1 - c``; cycle counters as in
    ``profile_team_phases.py``."""
    return ptp._patched_kernel(path, folder, swap_threads=swap,
                               prelude=split_source(cost_disk),
                               advance_swaps=(("split_cost_parallel(", "split_cost_w(", 2),),
                               name=name)


def regions_variant(path: str, folder: Path, name: str, cost_disk: float):
    """The regions kernel (``advance_parallel``) at ``path`` with ``COST_DISK = cost_disk``."""
    src = Path(path).read_text()
    a = src.index("@njit(cache=True, parallel=True)\ndef advance_parallel(")
    b = src.find("\nCTL_IT, CTL_REBUILD, CTL_FAILED", a)  # the team kernel's section
    if b < 0:
        b = src.index("@njit(cache=True)\ndef elastic_energy", a)
    body = src[a:b]
    if body.count("split_cost_parallel(") != 2:
        raise RuntimeError("advance_parallel no longer calls split_cost_parallel twice: update")
    body = body.replace("split_cost_parallel(", "split_cost_w(")
    return ptp.load_profiled(src[:a] + split_source(cost_disk) + body + src[b:], folder, name)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1080)
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--cost-disk", type=float, nargs="+", default=[4.0, 6.0])
    ap.add_argument("--regions", action="store_true",
                    help="the regions kernel instead of the team kernel (no swap, no phases)")
    a = ap.parse_args()
    import numba

    import dem
    from dem.neighbours import COST_DISK

    scene = dem.load_scene("bench_kink", n_particles=a.n, n_steps=10**7)
    numba.set_num_threads(2)
    folder = Path(tempfile.mkdtemp())
    calls, counters, engines = {}, {}, {}
    mappings = (False,) if a.regions else (False, True)
    for k, w in enumerate(a.cost_disk):
        if a.regions:
            eng = dem.Engine(scene, threads=2, sync="regions")
            mod, rdtsc = regions_variant(eng.kernel_path, folder, f"rb_cost_split_r{k}", w)
            calls[(w, False)], engines[(w, False)] = ptp.regions_caller(mod, eng), eng
            continue
        for swap in mappings:
            eng = dem.Engine(scene, threads=2, sync="team")
            mod, rdtsc = variant(eng.kernel_path, folder, f"rb_cost_split_{k}_{int(swap)}",
                                 w, swap)
            tw = np.zeros((2, 8), dtype=np.int64)
            key = (w, swap)
            calls[key], counters[key], engines[key] = ptp.team_caller(mod, eng, tw), tw, eng
    serial = dem.Engine(scene)
    serial.advance(20)
    for c in calls.values():
        c(20)
    hz = ptp.tsc_hz(rdtsc)
    steps = 1000 if scene.n_particles <= 5000 else 100
    times, phases = ptp.interleaved_rounds({"serial": serial.advance, **calls}, a.rounds,
                                           steps, counters, hz)
    ser = float(np.median(times["serial"]))
    print(f"N = {scene.n_particles}, bench_kink, {a.rounds} interleaved rounds of {steps} "
          f"steps; the package's COST_DISK = {COST_DISK:g}; serial median {ser:.2f} us/step")
    if a.regions:
        base = np.array(times[(a.cost_disk[0], False)])
        for w in a.cost_disk:
            v = np.array(times[(w, False)])
            print(f"  regions kernel, COST_DISK {w:g}: median {np.median(v):.2f} us/step, "
                  f"speed-up {ser / np.median(v):.2f}; COST_DISK {a.cost_disk[0]:g} / this per "
                  f"round: median {np.median(base / v):.3f}, faster in "
                  f"{int(np.sum(base / v > 1))} of {a.rounds}")
        return
    for w in a.cost_disk:
        med, mean = [], []
        for swap in mappings:
            v, u = np.array(times[(w, swap)]), phases[(w, swap)]
            med.append(float(np.median(v)))
            mean.append(float(np.mean(v)))
            ph = " | ".join(f"chunk {c}: kick {u[c, 0]:.2f} wait {u[c, 1]:.2f} forces "
                            f"{u[c, 2]:.2f} wait {u[c, 3]:.2f}" for c in range(2))
            print(f"  COST_DISK {w:g}, threads {'swapped' if swap else 'as they are'}: "
                  f"median {med[-1]:.2f} us/step, speed-up {ser / med[-1]:.2f}; {ph}")
        dn = phases[(w, False)][1, 2] - phases[(w, False)][0, 2]
        ds = phases[(w, True)][1, 2] - phases[(w, True)][0, 2]
        print(f"  COST_DISK {w:g}: mean of the two mappings {np.mean(med):.2f} us/step "
              f"(speed-up {ser / np.mean(med):.2f}; over the whole run, mean of the rounds: "
              f"{np.mean(mean):.2f} us/step, speed-up {np.mean(times['serial']) / np.mean(mean):.2f}); "
              f"chunk 1's forces minus chunk 0's: "
              f"{dn:+.2f} / {ds:+.2f} us/step, of which the chunk's {(dn + ds) / 2:+.2f}, "
              f"the thread's {(dn - ds) / 2:+.2f}")
    same = all(np.array_equal(engines[(w, False)].state[q], engines[(w, True)].state[q])
               for w in a.cost_disk for q in ("x", "y", "vx", "vy", "w", "nl_xi"))
    print(f"  swapped threads bit-identical to unswapped (each weight): {same}")


if __name__ == "__main__":
    main()
