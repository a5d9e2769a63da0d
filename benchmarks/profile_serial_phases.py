"""Cycle counters around the phases of the serial kernel's step (bench_kink, 1 thread).

The serial counterpart of ``profile_team_phases.py``: copies the generated ``advance``,
adds ``llvm.readcyclecounter`` reads around the kick-drift loop and around the neighbour
rebuild section, and prints, per step (µs), the kick, the rebuilds and the rest (the
force pass), best of ``--repeats`` × ``--steps`` steps. Run it at N and at about N/2 to
compare a team thread's phases with the serial work of as many disks. The kernel itself
is not changed; the patched copy is compiled without caching into a temporary folder.

Usage::

    python benchmarks/profile_serial_phases.py [--n 1080] [--steps 4000] [--repeats 6]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import profile_team_phases as ptp  # noqa: E402

# (text in advance, replacement): tw[0] kick-drift loop, tw[1] rebuild section
_PATCHES = (
    ("        dmax = 0.0\n        dwmax = 0.0\n", "        t_k = rdtsc()\n        dmax = 0.0\n        dwmax = 0.0\n"),
    ("        # the terrain's displacement",
     "        t_r = rdtsc()\n        tw[0] += t_r - t_k\n        # the terrain's displacement"),
    ("            rebuilt = False\n", "            rebuilt = False\n        tw[1] += rdtsc() - t_r\n"),
    ("def advance(n_steps,", "def advance(tw, n_steps,"),
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1080)
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--repeats", type=int, default=6)
    a = ap.parse_args()
    import dem

    scene = dem.load_scene("bench_kink", n_particles=a.n, n_steps=10**7)
    eng = dem.Engine(scene)
    src = Path(eng.kernel_path).read_text()
    i0, i1 = src.index("def advance("), src.index("def advance_parallel(")
    body = ptp.apply_patches(src[i0:i1], _PATCHES, "advance")
    with tempfile.TemporaryDirectory() as tmp:
        mod, rdtsc = ptp.load_profiled(src[:i0] + body + src[i1:], Path(tmp), "rb_serial_profiled")
        tw = np.zeros(2, dtype=np.int64)
        s = eng.state

        call = ptp.serial_caller(mod, eng, tw)
        call(20)
        hz = ptp.tsc_hz(rdtsc)
        best, best_tw = ptp.best_of(call, tw, a.steps, a.repeats)
    us = best_tw / hz / a.steps * 1e6
    step = best / a.steps * 1e6
    print(f"N = {scene.n_particles}, serial kernel, best of {a.repeats} x {a.steps} steps: "
          f"{step:.2f} us/step; kick {us[0]:.2f} ({us[0] / scene.n_particles * 1e3:.2f} ns/disk), "
          f"rebuild section {us[1]:.2f}, rest (forces) {step - us.sum():.2f} us/step; "
          f"pair-list rebuilds in the run {int(s['status'][3])}")


if __name__ == "__main__":
    main()
