"""The whole serial step with the pair list built on the dense cell grid (the default of
``dem.neighbours.cell_sort``) against the hashed cells it used before (``max_cells=0``).

bench_kink, serial kernel: the generated source patched to call
``build_pair_list(x, y, r, skin, 0)`` in its rebuild, compiled uncached; both variants run
in interleaved rounds with the order rotated (``profile_team_phases.interleaved_rounds``).
Serial results do not depend on how the list was found, so both must end bit for bit
equal: the script checks it. Printed per N: median µs per step of each, the per-round
ratio (hashed / dense: above 1, the dense grid is faster), the pair-list rebuilds, and
the pair-list build alone on the final state (best of 5 x 20 calls).

Usage::

    python benchmarks/bench_cell_grid.py [--sizes 1080 10000 100000] [--rounds 12] [--warm 0]
                                         [--steps STEPS]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import profile_team_phases as ptp  # noqa: E402
from bench_lists_parallel import best  # noqa: E402

_BUILD = "build_pair_list(x, y, r, skin)"


def measure(n: int, rounds: int, steps: int, folder: Path, warm: int = 0) -> None:
    """Interleave the two variants on bench_kink with ``n`` particles, after ``warm`` steps
    of both (the flow under way: more rebuilds), and print the result."""
    import dem
    from dem.neighbours import build_pair_list

    scene = dem.load_scene("bench_kink", n_particles=n, n_steps=10**8)
    calls, engines = {}, {}
    for name, patch in (("dense grid", None), ("hashed cells", (_BUILD, _BUILD[:-1] + ", 0)"))):
        eng = dem.Engine(scene)
        src = Path(eng.kernel_path).read_text()
        if patch is not None:
            src = ptp.replace_exactly(src, *patch, 1, "the serial kernel")
        mod, _ = ptp.load_profiled(src, folder, f"rb_cells_{n}_{len(calls)}")
        calls[name], engines[name] = ptp.serial_caller(mod, eng), eng
    for c in calls.values():
        c(20 + warm)
    times, _ = ptp.interleaved_rounds(calls, rounds, steps)
    a, b = (engines[k].state for k in calls)
    same = all(np.array_equal(a[q], b[q]) for q in ("x", "y", "vx", "vy", "w"))
    N = a["x"].shape[0]
    print(f"N = {N}, {rounds} rotated rounds of {steps} steps after {20 + warm}, serial kernel; "
          f"final states bit for bit equal: {same}")
    for k, v in times.items():
        print(f"  {k:13s} median {np.median(v):9.2f} us/step (min {np.min(v):9.2f}); "
              f"pair rebuilds {int(engines[k].state['status'][3])}")
    r = np.array(times["hashed cells"]) / np.array(times["dense grid"])
    print(f"  hashed / dense per round: median {np.median(r):.3f}, dense faster in "
          f"{int((r > 1).sum())} of {len(r)}")
    x, y, rr, skin = a["x"], a["y"], engines["dense grid"].r, engines["dense grid"].skin
    for label, mc in (("dense grid", -1), ("hashed cells", 0)):
        t = best(lambda mc=mc: build_pair_list(x, y, rr, skin, mc), 20)
        print(f"  pair list alone, {label:13s} {t:9.1f} us")
    if not same:
        raise SystemExit("the two variants diverged: the lists differ")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1080, 10000, 100000])
    ap.add_argument("--rounds", type=int, default=12)
    ap.add_argument("--warm", type=int, default=0,
                    help="steps both variants run before the rounds (bench_kink starts at rest)")
    ap.add_argument("--steps", type=int, default=0,
                    help="steps per round (default: 2e6 / N, between 20 and 1,000)")
    a = ap.parse_args()
    folder = Path(tempfile.mkdtemp())
    for n in a.sizes:
        steps = a.steps or max(20, min(1000, 2_000_000 // n))
        measure(n, a.rounds, steps, folder, a.warm)


if __name__ == "__main__":
    main()
