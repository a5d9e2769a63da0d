"""The team kernel with its per-disk arrays in blocks of rows or separate (bench_kink).

``bench_kick_layout.py`` shows that two threads kicking their ranges of the kernel's
separate per-disk arrays pay ~1.3 ns per disk more than one thread (at each array's chunk
boundary the other core's prefetchers take lines), and that a block of rows does not. The
team kernel therefore reads and writes the values its threads write (x, y, vx, vy, w, fx,
fy, tq) in one (n, 8) *motion block* (``dem.kernel.MOTION_COLUMNS``). This script
measures that choice against the alternatives, with the generated source rewritten:

- ``team, arrays``: every ``mblock_[i, MB_x]`` back to ``x[i]`` (the kernel without the block);
- ``team, motion block``: the kernel as it is;
- ``team, 16-column block``: all 16 per-disk arrays of the kick and the force phase
  (the motion block's 8 and r, m, inv_m, inv_I, ref_x, ref_y, wref_x, wref_y) in one
  (n, 16) block;
- ``serial``: the serial kernel as it is (separate arrays) and rewritten onto a motion
  block (why the serial kernel keeps its arrays).

Interleaved rounds, best of 3 per round (wall time per step), with cycle counters on each
team thread's kick, wait, forces and wait as in ``profile_team_phases.py``. The results
of all the variants are checked to be the same, bit for bit. ``docs/scaling.md``
(session 8) quotes this script.

Usage::

    python benchmarks/profile_block_layout.py [--n 1000] [--steps 3000] [--rounds 4] [--ab 30]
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

from dem.kernel import MOTION_COLUMNS, block_indexing  # noqa: E402

#: the 16-column variant: the motion block's columns, then the read-only per-disk arrays
WIDE_COLUMNS = MOTION_COLUMNS + ("r", "m", "inv_m", "inv_I", "ref_x", "ref_y", "wref_x",
                                 "wref_y")
_ENGINE_ATTRS = ("r", "m", "inv_m", "inv_I")  # Engine attributes; the rest are state
_IN_BLOCK = re.compile(r"mblock_\[([^\[\]]+), MB_(\w+)\]")


def to_arrays(src: str) -> str:
    """``src`` with every ``mblock_[index, MB_name]`` written ``name[index]``."""
    return _IN_BLOCK.sub(lambda mo: f"{mo.group(2)}[{mo.group(1)}]", src)


def to_block(src: str, columns: tuple[str, ...]) -> str:
    """``src`` with every ``name[index]`` of ``columns`` written ``wb[index, k]``."""
    return block_indexing(src, columns, "wb")


def block_of(eng, columns: tuple[str, ...]) -> np.ndarray:
    """A C-contiguous block of ``eng``'s arrays ``columns``, which become its columns."""
    s = eng.state
    block = np.zeros((s["x"].shape[0], len(columns)))
    for k, name in enumerate(columns):
        block[:, k] = getattr(eng, name) if name in _ENGINE_ATTRS else s[name]
        if name in _ENGINE_ATTRS:
            setattr(eng, name, block[:, k])
        else:
            s[name] = block[:, k]
    return block


def _variant(path: str, folder: Path, name: str, layout: str):
    """The kernel module with ``team_chunk`` profiled (``tw`` its first argument) in
    ``layout`` ("arrays", "motion", "wide": also ``wb`` first) and ``advance`` on a
    motion block ``wb`` (its first argument)."""
    src = Path(path).read_text()
    a, b = src.index("def team_chunk("), src.index("def advance_team(")
    body = ptp.apply_patches(src[a:b], ptp._PATCHES, "team_chunk")
    lead = "tw, "
    if layout != "motion":
        body = to_arrays(body)
    if layout == "wide":
        body = to_block(body, WIDE_COLUMNS)
        lead = "wb, tw, "
    body = body.replace("def team_chunk(c,", f"def team_chunk({lead}c,")
    rest = (src[b:].replace("def advance_team(bar,", f"def advance_team({lead}bar,")
            .replace("team_chunk(c, first,", f"team_chunk({lead}c, first,"))
    src = src[:a] + body + rest
    a, b = src.index("def advance("), src.index("def advance_parallel(")
    src = (src[:a] + to_block(src[a:b], MOTION_COLUMNS).replace("def advance(n_steps,",
                                                                 "def advance(wb, n_steps,")
           + src[b:])
    return ptp.load_profiled(src, folder, name)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--ab", type=int, default=0, metavar="ROUNDS",
                    help="then ROUNDS short rounds (1,000 steps, one call each) of the serial "
                         "kernel and the team kernel with arrays and with the motion block: "
                         "min / median, and how often the motion block won")
    a = ap.parse_args()
    import numba

    import dem

    scene = dem.load_scene("bench_kink", n_particles=a.n, n_steps=10**7)
    numba.set_num_threads(2)
    folder = Path(tempfile.mkdtemp())
    calls, counters, engines = {}, {}, {}
    for name, layout in (("arrays", "arrays"), ("motion block", "motion"),
                         ("16-column block", "wide")):
        eng = dem.Engine(scene, threads=2, sync="team")
        mod, rdtsc = _variant(eng.kernel_path, folder, f"rb_block_{layout}", layout)
        tw = np.zeros((2, 8), dtype=np.int64)
        if layout == "arrays":  # contiguous arrays again, not the motion block's columns
            for col in MOTION_COLUMNS:
                eng.state[col] = eng.state[col].copy()
        lead = (block_of(eng, WIDE_COLUMNS), tw) if layout == "wide" else (tw,)
        calls[name], counters[name], engines[name] = ptp.team_caller(mod, eng, *lead), tw, eng
        if layout == "motion":
            ser = dem.Engine(scene)
            ser_block = dem.Engine(scene)
            call_block = ptp.serial_caller(mod, ser_block, block_of(ser_block, MOTION_COLUMNS))

    serial = {"arrays": ser.advance, "motion block": call_block}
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
    print(f"all variants bit-identical: team {same}, serial {same_serial}")
    if a.ab:
        _ab(a.ab, {"serial": ser.advance, "arrays": calls["arrays"],
                   "motion block": calls["motion block"]})


def _ab(rounds: int, calls) -> None:
    """Many short interleaved rounds: on a host whose speed changes from minute to minute
    the per-round ratio of two variants is steadier than either one's time."""
    steps = 1000
    times, _ = ptp.interleaved_rounds(calls, rounds, steps)
    print(f"{rounds} interleaved rounds of {steps} steps (us/step):")
    for k, v in times.items():
        print(f"  {k:12s} min {np.min(v):6.2f}, median {np.median(v):6.2f}")
    ratio = np.array(times["arrays"]) / np.array(times["motion block"])
    print(f"  team arrays / motion block per round: median {np.median(ratio):.3f} (quartiles "
          f"{np.percentile(ratio, 25):.3f}, {np.percentile(ratio, 75):.3f}); the motion "
          f"block faster in {int(np.sum(ratio > 1))} of {rounds}")
    for q in (np.min, np.median):
        s = q(times["serial"])
        print(f"  speed-up over serial ({q.__name__}): arrays {s / q(times['arrays']):.2f}, "
              f"motion block {s / q(times['motion block']):.2f}")


if __name__ == "__main__":
    main()
