"""The kernels with the 16 per-disk arrays laid out as one (n, 16) block (bench_kink).

An experiment, not the engine's layout: ``bench_kick_layout.py`` shows that two threads
kicking their ranges of the kernel's 16 separate arrays pay ~1.3 ns per disk more than one
thread (at each of the 16 chunk boundaries the other core's prefetchers take lines), and
that a block of rows ``D[i, 0:16]`` does not. Here the generated kernels are rewritten
the same way — every ``x[i]``, ``vx[j]``, ``inv_m[i]`` … of the stepping functions
(``advance``, ``team_chunk``) becomes ``D_[i, k]`` on one C-contiguous (n, 16) block
whose columns the engine's arrays then are views of — and compared with the kernels as
they are, in interleaved rounds:

- ``serial``: the serial kernel, arrays and block (wall time per step);
- ``team``: the team kernel (2 threads), arrays, block, and block with the boundary
  lines prefetched (``prefetchw`` of the rows of chunk c that chunk c - 1 reached in the
  last force phase, at the start of chunk c's kick; a read prefetch of those rows at
  the start of chunk c - 1's force phase), with cycle counters on each thread's kick,
  forces and barrier waits as in ``profile_team_phases.py``.

The results of the block kernels are checked to be those of the kernels as they are,
bit for bit. ``docs/scaling.md`` (session 8) quotes this script.

Usage::

    python benchmarks/profile_block_layout.py [--n 1000] [--steps 3000] [--rounds 4]
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import profile_team_phases as ptp  # noqa: E402

#: the block's columns: the per-disk arrays the kick and the force phase index
COLUMNS = ("x", "y", "vx", "vy", "w", "fx", "fy", "tq", "r", "m", "inv_m", "inv_I",
           "ref_x", "ref_y", "wref_x", "wref_y")
_ENGINE_ATTRS = ("r", "m", "inv_m", "inv_I")  # Engine attributes; the rest are state
_INDEXED = re.compile(r"(?<![\w.])(" + "|".join(COLUMNS) + r")\[([^\[\]]+?)\]")

_PREFETCH = '''
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.extending import intrinsic


def _prefetch(rw):
    @intrinsic
    def prefetch_row(typingctx, arr, i):
        """llvm.prefetch of the line of arr[i, 0] (rw = 1: for writing)."""
        def codegen(context, builder, signature, args):
            aryty = signature.args[0]
            ary = context.make_array(aryty)(context, builder, args[0])
            idx = context.cast(builder, args[1], signature.args[1], types.intp)
            ptr = cgutils.get_item_pointer(context, builder, aryty, ary,
                                           [idx, context.get_constant(types.intp, 0)])
            i32 = ir.IntType(32)
            fnty = ir.FunctionType(ir.VoidType(), [ptr.type, i32, i32, i32])
            fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0")
            builder.call(fn, [ptr, ir.Constant(i32, rw), ir.Constant(i32, 3),
                              ir.Constant(i32, 1)])
            return context.get_dummy_value()
        return types.void(arr, i), codegen
    return prefetch_row


prefetch_w = _prefetch(1)
prefetch_r = _prefetch(0)
'''

# (text in team_chunk after ptp._PATCHES, replacement)
_PREFETCH_PATCHES = (
    ("            dm_ = 0.0\n",
     "            if c > 0:\n"
     "                for i_ in range(pb[c], min(wr[c - 1, 1], pb[c + 1])):\n"
     "                    prefetch_w(D_, np.uint64(i_))\n"
     "            dm_ = 0.0\n"),
    ("        sp_hi_ = np.uint64(0)\n",
     "        sp_hi_ = np.uint64(0)\n"
     "        if c + 1 < nch:\n"
     "            for i_ in range(pb[c + 1], min(wr[c, 1], n)):\n"
     "                prefetch_r(D_, np.uint64(i_))\n"),
)


def block_indexing(src: str) -> str:
    """``src`` with every ``name[index]`` of a block column (``COLUMNS``) as
    ``D_[index, column]``; indexes that hold brackets themselves are left as they are
    (they still address the same memory, through the column views)."""
    return _INDEXED.sub(lambda mo: f"D_[{mo.group(2)}, {COLUMNS.index(mo.group(1))}]", src)


def to_block(eng) -> np.ndarray:
    """Move ``eng``'s per-disk arrays into one (n, 16) block; they become its columns."""
    s = eng.state
    block = np.zeros((s["x"].shape[0], len(COLUMNS)))
    for k, name in enumerate(COLUMNS):
        block[:, k] = getattr(eng, name) if name in _ENGINE_ATTRS else s[name]
        if name in _ENGINE_ATTRS:
            setattr(eng, name, block[:, k])
        else:
            s[name] = block[:, k]
    return block


def _variant(path: str, folder: Path, name: str, block: bool, prefetch: bool):
    """The kernel module with team_chunk profiled (``tw`` first) and, with ``block``,
    ``advance`` and ``team_chunk`` on the block ``D_`` (their first argument)."""
    src = Path(path).read_text()
    a, b = src.index("def team_chunk("), src.index("def advance_team(")
    body = ptp.apply_patches(src[a:b], ptp._PATCHES, "team_chunk")
    if prefetch:
        body = ptp.apply_patches(body, _PREFETCH_PATCHES, "team_chunk")
    lead = "D_, tw, " if block else "tw, "
    if block:
        body = block_indexing(body)
    body = body.replace("def team_chunk(c,", f"def team_chunk({lead}c,")
    rest = (src[b:].replace("def advance_team(bar,", f"def advance_team({lead}bar,")
            .replace("team_chunk(c, first,", f"team_chunk({lead}c, first,"))
    src = src[:a] + body + rest
    if block:
        a, b = src.index("def advance("), src.index("def advance_parallel(")
        src = (src[:a] + block_indexing(src[a:b]).replace("def advance(n_steps,",
                                                            "def advance(D_, n_steps,")
               + src[b:])
    (folder / "rb_prefetch.py").write_text(_PREFETCH)
    return ptp.load_profiled("from rb_prefetch import prefetch_r, prefetch_w\n" + src,
                             folder, name)


def _store(eng, out, steps: int) -> None:
    s = eng.state
    s["nl_start"], s["nl_j"], s["nl_xi"], s["wl_start"], s["wl_seg"], s["wl_xi"] = out
    eng.step += steps
    eng.t = eng.step * eng.dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--rounds", type=int, default=4)
    a = ap.parse_args()
    import numba

    import dem

    scene = dem.load_scene("bench_kink", n_particles=a.n, n_steps=10**7)
    numba.set_num_threads(2)
    folder = Path(tempfile.mkdtemp())
    calls, counters, engines = {}, {}, {}
    for name, block, prefetch in (("arrays", False, False), ("block", True, False),
                                  ("block + prefetch", True, True)):
        eng = dem.Engine(scene, threads=2, sync="team")
        mod, rdtsc = _variant(eng.kernel_path, folder, f"rb_block_{len(calls)}", block,
                              prefetch)
        tw = np.zeros((2, 8), dtype=np.int64)
        lead = (to_block(eng), tw) if block else (tw,)

        def call(k, mod=mod, eng=eng, lead=lead):
            out = mod.advance_team(*lead, *eng._team, *eng._advance_args(k), 2, *eng._buf)
            _store(eng, out, int(eng.state["status"][5]))

        calls[name], counters[name], engines[name] = call, tw, eng
        if name == "block":
            ser = dem.Engine(scene)
            ser_block = dem.Engine(scene)
            blk = to_block(ser_block)

            def call_block(k, mod=mod, eng=ser_block, blk=blk):
                _store(eng, mod.advance(blk, *eng._advance_args(k)), k)

    serial = {"arrays": ser.advance, "block": call_block}
    for c in list(calls.values()) + list(serial.values()):
        c(20)
    hz = ptp.tsc_hz(rdtsc)
    print(f"N = {scene.n_particles}, bench_kink, best of 3 x {a.steps} steps per round "
          "(us/step); team: per chunk kick, wait, forces, wait")
    for rnd in range(a.rounds):
        line = []
        for name, c in serial.items():
            best = np.inf
            for _ in range(3):
                t0 = time.perf_counter()
                c(a.steps)
                best = min(best, time.perf_counter() - t0)
            line.append(f"{name} {best / a.steps * 1e6:.2f}")
        print(f"round {rnd + 1}: serial " + ", ".join(line))
        for name, c in calls.items():
            best, tw = ptp.best_of(c, counters[name], a.steps, 3)
            us = tw / hz / a.steps * 1e6
            phases = " | ".join(f"c{k} {us[k, 0]:.2f} {us[k, 1]:.2f} {us[k, 2]:.2f} "
                                f"{us[k, 3]:.2f}" for k in range(2))
            print(f"  team, {name:16s} {best / a.steps * 1e6:6.2f}   {phases}")
    same = all(np.array_equal(engines["arrays"].state[k], e.state[k])
               for e in engines.values() for k in ("x", "y", "vx", "vy", "w"))
    same_serial = all(np.array_equal(ser.state[k], ser_block.state[k])
                      for k in ("x", "y", "vx", "vy", "w"))
    print(f"block kernels bit-identical to the kernels as they are: team {same}, "
          f"serial {same_serial}")


if __name__ == "__main__":
    main()
