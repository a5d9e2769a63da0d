"""Where the team kernel's time goes between its parallel regions (bench_kink, 2 threads).

``advance_team`` opens one parallel region per neighbour rebuild: the threads step inside it
until a list must be rebuilt, leave, the lists are rebuilt (on the threads, ``dem.lists_parallel``), and a new
region starts.
This script copies the generated ``advance_team``, adds cycle-counter reads around each
region and around each rebuild between them, and prints per call of ``--steps`` steps: the wall
time per step, the time inside the regions, the rebuilds between them, and the number of regions.
Together with ``profile_team_phases.py`` (the threads' own step loops) it shows how much of
a step is spent entering and leaving the regions.

Usage::

    python benchmarks/profile_team_rebuilds.py [--n 1080] [--steps 4000] [--repeats 3]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

import dem

sys.path.insert(0, str(Path(__file__).resolve().parent))
import profile_team_phases as ptp  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("--n", type=int, default=1080)
ap.add_argument("--steps", type=int, default=4000)
ap.add_argument("--repeats", type=int, default=3)
args_ = ap.parse_args()

scene = dem.load_scene("bench_kink", n_particles=args_.n, n_steps=10**7)
eng = dem.Engine(scene, threads=2, sync="team")
src = Path(eng.kernel_path).read_text()
a = src.index("def advance_team(")
b = src.index("    return nl_start", a)
body = src[a:b]
body = body.replace("        for c in prange(nch):\n            team_chunk(", "        t0_ = rdtsc()\n        for c in prange(nch):\n            team_chunk(", 1)
body = body.replace("        if ctl[CTL_FAILED] != 0:\n", "        ow[0] += rdtsc() - t0_\n        ow[2] += 1\n        if ctl[CTL_FAILED] != 0:\n", 1)
body = body.replace("        it = ctl[CTL_IT]\n", "        it = ctl[CTL_IT]\n        t1_ = rdtsc()\n", 1)
body = body.replace("        pending = True\n", "        pending = True\n        ow[1] += rdtsc() - t1_\n", 1)
body = body.replace("def advance_team(bar,", "def advance_team(ow, bar,")
mod, rdtsc = ptp.load_profiled(src[:a] + body + src[b:], Path(tempfile.mkdtemp()), "rb_outer")
numba.set_num_threads(2)
ow = np.zeros(3, dtype=np.int64)
call = ptp.team_caller(mod, eng, ow)
call(20)
hz = ptp.tsc_hz(rdtsc)
S = args_.steps
print(f"N = {scene.n_particles}, 2 threads (team kernel), {S} steps per call")
for _ in range(args_.repeats):
    ow[:] = 0
    t = time.perf_counter()
    call(S)
    dt = time.perf_counter() - t
    n = int(ow[2])
    print(f"  wall {dt / S * 1e6:.2f} us/step; {n} regions; inside them {ow[0] / hz / S * 1e6:.2f} "
          f"us/step; rebuilds between the regions {ow[1] / hz / S * 1e6:.2f} us/step "
          f"({ow[1] / hz * 1e6 / max(n - 1, 1):.0f} us each)")
