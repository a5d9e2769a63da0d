"""Cycle counters around the phases of the team kernel's threads (bench_kink, 2 threads).

Copies the generated ``team_chunk`` of the scene's kernel, adds ``llvm.readcyclecounter``
reads around each thread's kick-drift, the two barriers, the skin decision between them,
its force phase, the end of the step and the rendezvous at each region entry, and runs ``--steps`` steps (best of ``--repeats``).
Prints, per chunk and per step, each of these in µs; what the wall time per step has
beyond their sum is spent outside the threads' step loop (neighbour rebuilds, which leave
the team region, and re-entering it). The kernel itself is not changed; the patched
copy is compiled without caching into a temporary folder.

Usage::

    python benchmarks/profile_team_phases.py [--n 1000] [--steps 4000] [--repeats 6] [--skin-factor 1]
                                             [--kicks-apart] [--swap-threads] [--one-chunk]

``--swap-threads`` lets the thread that runs prange iteration ``c`` run chunk ``1 - c``
(a chunk that is slow on either thread is the chunk's work; one that is slow only on
one of them is that thread or its vCPU). ``--one-chunk`` puts every disk in chunk 0
(chunk 1 only meets it at the barriers): its kick and forces, against
``profile_serial_phases.py``, are the team code's own cost on one thread, without the
other thread's traffic. Results do not depend on ``--swap-threads``; ``--one-chunk``
changes them at rounding level (no reactions go through the spill buffers).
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
# 3 wait after the forces, 4 skin decision (after the first barrier), 5 end of the step,
# 6 the rendezvous at each entry into a team region, 7 the number of entries
_PATCHES = (
    ("        if pending:\n            pending = False\n        else:\n",
     "        t_k = rdtsc()\n        t_a1 = t_k\n        if t_b2 != 0:\n            tw[c, 5] += t_k - t_b2\n"
     "        if pending:\n            pending = False\n        else:\n"),
    ("            gen = barrier(bar, nch, gen)\n",
     "            t_a = rdtsc()\n            tw[c, 0] += t_a - t_k\n"
     "            gen = barrier(bar, nch, gen)\n            t_a1 = rdtsc()\n            tw[c, 1] += t_a1 - t_a\n"),
    ("        for q in range(lacc.shape[1]):\n            lacc[c, q] = 0.0\n",
     "        t_f = rdtsc()\n        tw[c, 4] += t_f - t_a1\n        for q in range(lacc.shape[1]):\n            lacc[c, q] = 0.0\n"),
    ("        gen = barrier(bar, nch, gen)\n        err = False",
     "        t_b = rdtsc()\n        tw[c, 2] += t_b - t_f\n        gen = barrier(bar, nch, gen)\n"
     "        t_b2 = rdtsc()\n        tw[c, 3] += t_b2 - t_b\n        err = False"),
    ("    gen = 0\n    it = it0\n", "    gen = 0\n    it = it0\n    t_b2 = 0\n    t_a1 = 0\n"),
    ("    if not rendezvous(bar, nch, first):\n", "    t_r = rdtsc()\n    ok_ = rendezvous(bar, nch, first)\n    tw[c, 6] += rdtsc() - t_r\n    tw[c, 7] += 1\n    if not ok_:\n"),
)


# --kicks-apart (applied after _PATCHES): chunk 0 starts its kick only when chunk 1 has
# finished its own, so chunk 1's kick is timed with the other core idle (chunk 0's "kick"
# then includes that wait); two threads only
_KICKS_APART = (
    ("            for i_ in range(kb[c], kb[c + 1]):\n                i = np.uint64(i_)\n",
     "            if c == 0:\n                gen = barrier(bar, nch, gen)\n"
     "            for i_ in range(kb[c], kb[c + 1]):\n                i = np.uint64(i_)\n"),
    ("            dmc[c, 0] = dm_\n",
     "            if c == 1:\n                gen = barrier(bar, nch, gen)\n            dmc[c, 0] = dm_\n"),
)


def load_profiled(src: str, folder: Path, name: str):
    """Import a patched kernel source ``src`` (it may call ``rdtsc()``) from ``folder`` as
    module ``name``, uncached; returns the module and the ``rdtsc`` intrinsic."""
    src = "from rb_rdtsc import rdtsc\n" + src.replace("cache=True", "cache=False")
    (folder / "rb_rdtsc.py").write_text(_RDTSC)
    (folder / f"{name}.py").write_text(src)
    sys.path.insert(0, str(folder))
    spec = importlib.util.spec_from_file_location(name, folder / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    import rb_rdtsc
    return mod, rb_rdtsc.rdtsc


def _store(eng, out, steps: int) -> None:
    """Take a patched kernel's returned lists and ``steps`` steps into ``eng``."""
    s = eng.state
    s["nl_start"], s["nl_j"], s["nl_xi"], s["wl_start"], s["wl_seg"], s["wl_xi"] = out
    eng.step += steps
    eng.t = eng.step * eng.dt


def team_caller(mod, eng, *lead):
    """``call(k)``: ``k`` steps of ``eng`` through the patched ``mod.advance_team``, which
    takes the arrays ``lead`` (cycle counters ...) before its own arguments."""

    def call(k: int) -> None:
        out = mod.advance_team(*lead, *eng._team, *eng._advance_args(k), 2, *eng._buf)
        _store(eng, out, int(eng.state["status"][5]))

    return call


def regions_caller(mod, eng, *lead):
    """``call(k)``: ``k`` steps of ``eng`` (2 threads) through the patched regions kernel
    ``mod.advance_parallel``, which takes the arrays ``lead`` before its own arguments."""

    def call(k: int) -> None:
        out = mod.advance_parallel(*lead, *eng._advance_args(k), 2, *eng._buf)
        _store(eng, out, int(eng.state["status"][5]))

    return call


def serial_caller(mod, eng, *lead):
    """``call(k)``: ``k`` steps of ``eng`` through the patched serial ``mod.advance``, which
    takes the arrays ``lead`` before its own arguments."""

    def call(k: int) -> None:
        _store(eng, mod.advance(*lead, *eng._advance_args(k)), k)

    return call


def tsc_hz(rdtsc) -> float:
    """Cycle-counter ticks per second (0.2 s of wall time)."""
    import numba

    cyc = numba.njit(lambda: rdtsc())
    cyc()
    c0 = cyc()
    time.sleep(0.2)
    return (cyc() - c0) / 0.2


def apply_patches(body: str, patches, where: str) -> str:
    """``body`` with each ``(old, new)`` of ``patches`` replaced once; an ``old`` no longer
    in the generated source ``where`` is an error (the patches need updating)."""
    for old, new in patches:
        if old not in body:
            raise RuntimeError(f"{where} no longer contains {old.strip()!r}: update the patches")
        body = body.replace(old, new, 1)
    return body


def replace_exactly(src: str, old: str, new: str, count: int, where: str) -> str:
    """``src`` with the ``count`` occurrences of ``old`` replaced by ``new``; fewer or more
    in the generated source ``where`` is an error (the patch needs updating)."""
    if src.count(old) != count:
        raise RuntimeError(f"{where} no longer contains {old.strip()!r} {count} times: update")
    return src.replace(old, new)


def round_order(keys, rnd: int) -> list:
    """``keys`` rotated by ``rnd`` places, so that over the rounds of an interleaved A/B
    every variant runs in every position equally often.

    Why: on this project's VM the first team-kernel call of a round, right after a
    serial one, was 1.5-5 % slower than the same variant later in the round (two
    identical copies of one variant, 24 rounds; ``docs/scaling.md``, session 9): a fixed
    order favours whatever runs later.

    Examples
    --------
    >>> round_order(["a", "b", "c"], 4)
    ['b', 'c', 'a']
    """
    keys = list(keys)
    k = rnd % len(keys)
    return keys[k:] + keys[:k]


def interleaved_rounds(calls: dict, rounds: int, steps: int = 1000, counters: dict | None = None,
                       hz: float = 1.0) -> tuple[dict, dict]:
    """``rounds`` rounds in which every ``calls[k](steps)`` runs once, in the order of
    :func:`round_order`. Returns the µs per step of each call in each round, and for the
    keys of ``counters`` (cycle-counter arrays, zeroed before each call) their mean per
    round in µs per step (``hz``: counter ticks per second)."""
    counters = counters or {}
    times: dict = {k: [] for k in calls}
    phases = {k: np.zeros(counters[k].shape) for k in counters}
    for rnd in range(rounds):
        for k in round_order(calls, rnd):
            if k in counters:
                counters[k][:] = 0
            t0 = time.perf_counter()
            calls[k](steps)
            times[k].append((time.perf_counter() - t0) / steps * 1e6)
            if k in counters:
                phases[k] += counters[k] / hz / steps * 1e6 / rounds
    return times, phases


def best_of(call, counters: np.ndarray, steps: int, repeats: int) -> tuple[float, np.ndarray]:
    """Run ``call(steps)`` ``repeats`` times, zeroing ``counters`` before each; the
    shortest wall time (s) and a copy of the counters of that run."""
    best, best_c = np.inf, counters.copy()
    for _ in range(repeats):
        counters[:] = 0
        t0 = time.perf_counter()
        call(steps)
        dt = time.perf_counter() - t0
        if dt < best:
            best, best_c = dt, counters.copy()
    return best, best_c


# --one-chunk (in advance_team): both splits put every disk in chunk 0
_ONE_CHUNK = (
    ("    kb = kick_bounds(pb, n)\n", "    pb[1:] = n\n    kb = kick_bounds(pb, n, 0, 1)\n"),
    ("            kb = kick_bounds(pb, n)\n",
     "            pb[1:] = n\n            kb = kick_bounds(pb, n, 0, 1)\n"),
)


def _patched_kernel(path: str, folder: Path, kicks_apart: bool = False,
                    swap_threads: bool = False, one_chunk: bool = False,
                    prelude: str = "", advance_swaps=(), name: str = "rb_team_profiled"):
    """The team kernel at ``path`` with the cycle counters of ``_PATCHES`` (``tw``, its
    first argument) and the options of ``main``; ``prelude`` is source put before
    ``team_chunk``, and each ``(old, new, count)`` of ``advance_swaps`` replaces the
    ``count`` occurrences of ``old`` in ``advance_team`` (fewer or more is an error)."""
    src = Path(path).read_text()
    a, b = src.index("@njit(cache=True)\ndef team_chunk("), src.index("def advance_team(")
    body = apply_patches(src[a:b], _PATCHES + (_KICKS_APART if kicks_apart else ()),
                         "team_chunk")
    rest = src[b:]
    if one_chunk:
        rest = apply_patches(rest, _ONE_CHUNK, "advance_team")
    for old, new, count in advance_swaps:
        rest = replace_exactly(rest, old, new, count, "advance_team")
    chunk = "nch - 1 - c" if swap_threads else "c"
    src = (src[:a] + prelude + body.replace("def team_chunk(c,", "def team_chunk(tw, c,")
           + rest.replace("def advance_team(bar,", "def advance_team(tw, bar,")
           .replace("team_chunk(c, first,", f"team_chunk(tw, {chunk}, first,"))
    return load_profiled(src, folder, name)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--repeats", type=int, default=6)
    ap.add_argument("--skin-factor", type=float, default=1.0,
                    help="Verlet skin x this (fewer neighbour rebuilds; results do not change)")
    ap.add_argument("--kicks-apart", action="store_true",
                    help="chunk 0 kicks only after chunk 1 has kicked: chunk 1's kick timed "
                         "alone (chunk 0's kick then includes the wait)")
    ap.add_argument("--swap-threads", action="store_true",
                    help="the thread of prange iteration c runs chunk 1 - c")
    ap.add_argument("--one-chunk", action="store_true",
                    help="every disk in chunk 0; chunk 1 only meets it at the barriers")
    a = ap.parse_args()
    import numba

    import dem

    skin = dem.load_scene("bench_kink", n_particles=a.n).skin * a.skin_factor
    scene = dem.load_scene("bench_kink", n_particles=a.n, n_steps=10**7, run__skin=skin)
    eng = dem.Engine(scene, threads=2, sync="team")
    with tempfile.TemporaryDirectory() as tmp:
        mod, rdtsc = _patched_kernel(eng.kernel_path, Path(tmp), a.kicks_apart,
                                     a.swap_threads, a.one_chunk)
        tw = np.zeros((2, 8), dtype=np.int64)
        numba.set_num_threads(2)
        s = eng.state
        call = team_caller(mod, eng, tw)
        call(20)
        hz = tsc_hz(rdtsc)
        best, best_tw = best_of(call, tw, a.steps, a.repeats)
    us = best_tw / hz / a.steps * 1e6
    print(f"N = {scene.n_particles}, 2 threads, skin {skin:g} m, best of {a.repeats} x {a.steps} "
          f"steps: {best / a.steps * 1e6:.2f} us/step, threads' step loops "
          f"{best_tw[:, :6].sum(axis=1).max() / hz / a.steps * 1e6:.2f} us/step, pair-list rebuilds in "
          f"the run {int(s['status'][3])}")
    for c in range(2):
        on = f" (run by the thread of prange iteration {1 - c})" if a.swap_threads else ""
        print(f"  chunk {c}{on}: kick {us[c, 0]:.2f}, wait {us[c, 1]:.2f}, skin decision {us[c, 4]:.2f}, "
              f"forces {us[c, 2]:.2f}, wait {us[c, 3]:.2f}, step end {us[c, 5]:.2f} us/step; "
              f"rendezvous at region entry {us[c, 6]:.2f} us/step "
              f"({best_tw[c, 6] / hz * 1e6 / max(best_tw[c, 7], 1):.0f} us x {best_tw[c, 7]})")


if __name__ == "__main__":
    main()
