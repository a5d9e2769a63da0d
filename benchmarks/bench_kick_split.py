"""Where the team kernel's threads should split their kicks (bench_kink, 2 threads).

The team kernel splits its force phases by cost (``pb``, equal shares of the estimated
pair work) and its kicks ``num / 5`` of the way from there to equal counts of disks
(``dem.lists_parallel.kick_bounds``, default ``KICK_SHIFT``). This script compiles the
team kernel once per shift (the generated source with ``kick_bounds(pb, n)`` given that
shift), then runs the serial kernel and every variant in interleaved rounds of 1,000
steps (the order rotated each round, ``profile_team_phases.round_order``). It prints min / median µs per step, the mean per-chunk phases of each variant
(kick, wait, forces, wait, from cycle counters as in ``profile_team_phases.py``), and
for each shift the per-round ratio of the force split's time to its own: the median,
the quartiles, and how many rounds it won. The results do not depend on the shift;
the script checks that all the variants end bit for bit the same.

Usage::

    python benchmarks/bench_kick_split.py [--n 1000] [--rounds 30] [--shifts 0 1 2 3 5]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import profile_team_phases as ptp  # noqa: E402


def _variant(path: str, folder: Path, num: int):
    src = Path(path).read_text()
    a, b = src.index("def team_chunk("), src.index("def advance_team(")
    body = ptp.apply_patches(src[a:b], ptp._PATCHES, "team_chunk")
    rest = src[b:]
    if rest.count("kick_bounds(pb, n)") != 2:
        raise RuntimeError("advance_team no longer calls kick_bounds(pb, n) twice: update")
    rest = (rest.replace("kick_bounds(pb, n)", f"kick_bounds(pb, n, {num}, 5)")
            .replace("def advance_team(bar,", "def advance_team(tw, bar,")
            .replace("team_chunk(c, first,", "team_chunk(tw, c, first,"))
    body = body.replace("def team_chunk(c,", "def team_chunk(tw, c,")
    return ptp.load_profiled(src[:a] + body + rest, folder, f"rb_kick_split_{num}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--shifts", type=int, nargs="+", default=[0, 1, 2, 3, 5],
                    help="numerators num of the shifts num / 5 (0: the force split)")
    a = ap.parse_args()
    import numba

    import dem
    from dem.lists_parallel import KICK_SHIFT

    if 0 not in a.shifts:
        a.shifts = [0, *a.shifts]
    scene = dem.load_scene("bench_kink", n_particles=a.n, n_steps=10**7)
    numba.set_num_threads(2)
    folder = Path(tempfile.mkdtemp())
    calls, counters, engines = {}, {}, {}
    for num in a.shifts:
        eng = dem.Engine(scene, threads=2, sync="team")
        mod, rdtsc = _variant(eng.kernel_path, folder, num)
        tw = np.zeros((2, 8), dtype=np.int64)

        call = ptp.team_caller(mod, eng, tw)
        calls[num], counters[num], engines[num] = call, tw, eng
    serial = dem.Engine(scene)
    serial.advance(20)
    for c in calls.values():
        c(20)
    hz = ptp.tsc_hz(rdtsc)
    steps = 1000
    times, phases = ptp.interleaved_rounds({"serial": serial.advance, **calls}, a.rounds,
                                           steps, counters, hz)
    print(f"N = {scene.n_particles}, bench_kink, {a.rounds} interleaved rounds of {steps} "
          f"steps; default shift {KICK_SHIFT[0]}/{KICK_SHIFT[1]}")
    print(f"  serial            min {np.min(times['serial']):6.2f}, median "
          f"{np.median(times['serial']):6.2f} us/step")
    base = np.array(times[0])
    for k in calls:
        v = np.array(times[k])
        u = phases[k]
        ph = " | ".join(f"c{c} {u[c, 0]:.2f} {u[c, 1]:.2f} {u[c, 2]:.2f} {u[c, 3]:.2f}"
                        for c in range(2))
        ratio = base / v
        print(f"  team, shift {k}/5  min {np.min(v):6.2f}, median {np.median(v):6.2f}; "
              f"speed-up over serial {np.median(times['serial']) / np.median(v):.2f} "
              f"(median); phases {ph}")
        if k != 0:
            print(f"      force split / this: median {np.median(ratio):.3f} (quartiles "
                  f"{np.percentile(ratio, 25):.3f}, {np.percentile(ratio, 75):.3f}), "
                  f"faster in {int(np.sum(ratio > 1))} of {a.rounds}")
    same = all(np.array_equal(engines[0].state[q], e.state[q])
               for e in engines.values() for q in ("x", "y", "vx", "vy", "w", "nl_xi"))
    print(f"  all shifts bit-identical: {same}")


if __name__ == "__main__":
    main()
