"""Cycle counters around the phases of the team kernel's threads (bench_kink, 2 threads).

Copies the generated ``team_chunk`` of the scene's kernel, adds ``llvm.readcyclecounter``
reads around each thread's kick-drift, its force phase and the two barriers, and runs
``--steps`` steps (best of ``--repeats``). Prints, per chunk and per step: kick, forces
and the waits at the two barriers, in µs. The kernel itself is not changed; the patched
copy is compiled without caching into a temporary folder.

Usage::

    python benchmarks/profile_team_phases.py [--n 1000] [--steps 4000] [--repeats 6]
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

_RDTSC = '''
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.extending import intrinsic


@intrinsic
def rdtsc(typingctx):
    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(64), [])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.readcyclecounter")
        return builder.call(fn, [])
    return types.int64(), codegen
'''

# (text in team_chunk, replacement): tw[c, 0] kick, 1 wait after the kick, 2 forces,
# 3 wait after the forces
_PATCHES = (
    ("        if pending:\n            pending = False\n        else:\n",
     "        t_k = rdtsc()\n        if pending:\n            pending = False\n        else:\n"),
    ("            gen = barrier(bar, nch, gen)\n",
     "            t_a = rdtsc()\n            tw[c, 0] += t_a - t_k\n"
     "            gen = barrier(bar, nch, gen)\n            tw[c, 1] += rdtsc() - t_a\n"),
    ("        for q in range(lacc.shape[1]):\n            lacc[c, q] = 0.0\n",
     "        t_f = rdtsc()\n        for q in range(lacc.shape[1]):\n            lacc[c, q] = 0.0\n"),
    ("        gen = barrier(bar, nch, gen)\n        err = False",
     "        t_b = rdtsc()\n        tw[c, 2] += t_b - t_f\n        gen = barrier(bar, nch, gen)\n"
     "        tw[c, 3] += rdtsc() - t_b\n        err = False"),
)


def _patched_kernel(path: str, folder: Path):
    src = Path(path).read_text()
    a, b = src.index("def team_chunk("), src.index("def advance_team(")
    body = src[a:b]
    for old, new in _PATCHES:
        if old not in body:
            raise RuntimeError(f"team_chunk no longer contains {old.strip()!r}: update the patches")
        body = body.replace(old, new, 1)
    src = (src[:a] + body.replace("def team_chunk(c,", "def team_chunk(tw, c,")
           + src[b:].replace("def advance_team(bar,", "def advance_team(tw, bar,")
           .replace("team_chunk(c, first,", "team_chunk(tw, c, first,"))
    src = "from rb_rdtsc import rdtsc\n" + src.replace("cache=True", "cache=False")
    (folder / "rb_rdtsc.py").write_text(_RDTSC)
    (folder / "rb_team_profiled.py").write_text(src)
    sys.path.insert(0, str(folder))
    spec = importlib.util.spec_from_file_location("rb_team_profiled", folder / "rb_team_profiled.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    import rb_rdtsc
    return mod, rb_rdtsc.rdtsc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--repeats", type=int, default=6)
    a = ap.parse_args()
    import numba

    import dem

    scene = dem.load_scene("bench_kink", n_particles=a.n, n_steps=10**7)
    eng = dem.Engine(scene, threads=2, sync="team")
    with tempfile.TemporaryDirectory() as tmp:
        mod, rdtsc = _patched_kernel(eng.kernel_path, Path(tmp))
        cyc = numba.njit(lambda: rdtsc())
        tw = np.zeros((2, 4), dtype=np.int64)
        numba.set_num_threads(2)
        s = eng.state

        def call(k: int) -> None:
            args = (k, eng.step, eng.t, eng.dt, s["x"], s["y"], s["vx"], s["vy"], s["w"],
                    s["fx"], s["fy"], s["tq"], eng.r, eng.m, eng.inv_m, eng.inv_I, eng.mobile,
                    s["pf"], s["nl_start"], s["nl_j"], s["nl_xi"], s["ref_x"], s["ref_y"],
                    s["ref_t"], s["wref_x"], s["wref_y"], s["ref_c"], eng.skin, eng.seg,
                    s["wl_start"], s["wl_seg"], s["wl_xi"], s["acc"], eng.prm, s["status"],
                    eng.shake, eng.scene.run.max_overlap, eng.bnd_i, eng.bnd_j, eng.bprm,
                    s["bst"])
            out = mod.advance_team(tw, *eng._team, *args, 2, *eng._buf)
            s["nl_start"], s["nl_j"], s["nl_xi"], s["wl_start"], s["wl_seg"], s["wl_xi"] = out
            eng.step += int(s["status"][5])
            eng.t = eng.step * eng.dt

        call(20)
        c0 = cyc()
        time.sleep(0.2)
        hz = (cyc() - c0) / 0.2
        best, best_tw = np.inf, tw.copy()
        for _ in range(a.repeats):
            tw[:] = 0
            t0 = time.perf_counter()
            call(a.steps)
            dt = time.perf_counter() - t0
            if dt < best:
                best, best_tw = dt, tw.copy()
    us = best_tw / hz / a.steps * 1e6
    print(f"N = {scene.n_particles}, 2 threads, best of {a.repeats} x {a.steps} steps: "
          f"{best / a.steps * 1e6:.2f} us/step")
    for c in range(2):
        print(f"  chunk {c}: kick {us[c, 0]:.2f}, wait {us[c, 1]:.2f}, forces {us[c, 2]:.2f}, "
              f"wait {us[c, 3]:.2f} us/step")


if __name__ == "__main__":
    main()
