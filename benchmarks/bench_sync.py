"""What one synchronisation of the 2-thread kernels costs on this machine.

* a Numba ``prange`` region over the threads with (almost) empty bodies, passing 1 and
  40 arrays (the regions kernel, ``advance_parallel``, opens two per step and passes ~45);
* one spin barrier of :mod:`dem.spin_barrier` inside one open region (the team kernel,
  ``advance_team``, meets at two per step), and two alternatives: the barrier as it was
  before session 8, with the arrivals and the generation on one cache line and the
  arrivals reset by the last thread to arrive; and a *flag* barrier (session 11), in which
  each thread only stores its own generation on its own cache line (a release store, no
  read-modify-write) and waits for every other thread's line to reach it;
* the work the chunked kernel adds: bench_kink (``--n`` disks) stepped by the serial
  kernel and by the regions kernel with two chunks run on *one* thread.

Usage::

    python benchmarks/bench_sync.py [--threads 2] [--reps 200000] [--n 1000]
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np
from numba import njit, prange, types
from numba.core.extending import intrinsic

from dem.spin_barrier import (
    BAR_SIZE,
    SPINS_BEFORE_YIELD,
    atomic_add,
    atomic_load,
    barrier,
    cpu_relax,
    rendezvous,
    sched_yield,
)
from dem.spin_barrier import _element_ptr as element_ptr
from dem.spin_barrier import _wait_while_equal as wait_while_equal

#: first slot of the flag barrier's per-thread lines, after those of :mod:`dem.spin_barrier`
FLAGS = BAR_SIZE

_NAMES = [f"a{k}" for k in range(40)]
_SRC = f"""
@njit(parallel=True)
def regions40({", ".join(_NAMES)}, reps, nth):
    for _ in range(reps):
        for c in prange(nth):
{chr(10).join(f"            {nm}[c] += 1.0" for nm in _NAMES)}
"""
_ns: dict = {"njit": njit, "prange": prange}
exec(_SRC, _ns)  # one function with 40 array arguments, written out
regions40 = _ns["regions40"]


@njit(parallel=True)
def regions1(a, reps, nth):
    for _ in range(reps):
        for c in prange(nth):
            a[c] += 1.0


@njit
def _team_body(c, nth, bar, a, reps, barrier_fn):
    if not rendezvous(bar, nth, True):
        a[c] = -1.0
        return
    gen = 0
    for _ in range(reps):
        a[c] += 1.0
        gen = barrier_fn(bar, nth, gen, c)


@njit(parallel=True)
def team(a, reps, bar, nth, barrier_fn):
    for c in prange(nth):
        _team_body(c, nth, bar, a, reps, barrier_fn)


@njit
def spin_barrier(bar, nth, gen, c):
    """:func:`dem.spin_barrier.barrier` with the thread index the timing loop passes (unused)."""
    return barrier(bar, nth, gen)


@njit
def barrier_one_line(bar, nth, gen, c=0):
    """The barrier before session 8: arrivals ``bar[0]`` and generation ``bar[1]`` on one
    cache line (a 16-byte aligned array keeps them together), the arrivals reset by the
    last thread to arrive (``c``, the thread's index, unused)."""
    if atomic_add(bar, 0, 1) == nth - 1:
        bar[0] = 0
        atomic_add(bar, 1, 1)
    else:
        wait_while_equal(bar, 1, gen)
    return gen + 1


@intrinsic
def atomic_store(typingctx, arr, idx, val):
    """``arr[idx] = val`` as a release store (no read-modify-write; inside ``@njit`` only)."""
    sig = types.void(arr, types.intp, types.int64)

    def codegen(context, builder, signature, args):
        i = context.cast(builder, args[1], signature.args[1], types.intp)
        builder.store_atomic(args[2], element_ptr(context, builder, signature.args[0], args[0], i),
                             "release", 8)
        return context.get_dummy_value()

    return sig, codegen


def flag_state(nth: int) -> np.ndarray:
    """A zeroed state array for :func:`barrier_flags` with ``nth`` threads (it also holds
    :mod:`dem.spin_barrier`'s slots, so :func:`rendezvous` works on it)."""
    return np.zeros(FLAGS + 8 * nth, dtype=np.int64)


@njit
def barrier_flags(bar, nth, gen, c):
    """A barrier without read-modify-writes: thread ``c`` stores ``gen + 1`` on its own cache
    line ``bar[FLAGS + 8 c]`` (release) and waits until every other thread's line holds at
    least that (acquire loads). The last thread to arrive takes no line from the others
    (the current barrier takes two), and the others see it after one transfer. The same
    contract as :func:`dem.spin_barrier.barrier` plus the thread's index ``c``."""
    g = gen + 1
    atomic_store(bar, FLAGS + 8 * c, g)
    for b in range(nth):
        if b != c:
            spins = 0
            while atomic_load(bar, FLAGS + 8 * b) < g:
                if spins < SPINS_BEFORE_YIELD:
                    cpu_relax()
                    spins += 1
                else:
                    sched_yield()
    return g


def chunk_overhead(n: int, steps: int = 4000, repeats: int = 5) -> tuple[float, float]:
    """Seconds per step of bench_kink (``n`` disks): serial kernel, and two chunks of the
    regions kernel run on one thread (the work of a 2-thread step without the threads)."""
    import dem

    scene = dem.load_scene("bench_kink", n_particles=n, n_steps=steps)
    ser = dem.Engine(scene)
    par = dem.Engine(scene, threads=2, sync="regions")
    real = numba.set_num_threads
    best = [np.inf, np.inf]
    try:
        numba.set_num_threads = lambda k: real(1)  # the engine asks for 2: give it 1
        for eng in (ser, par):
            eng.advance(20)
        for _ in range(repeats):
            for q, eng in enumerate((ser, par)):
                t0 = time.perf_counter()
                eng.advance(steps)
                best[q] = min(best[q], (time.perf_counter() - t0) / steps)
    finally:
        numba.set_num_threads = real
    return best[0], best[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--reps", type=int, default=200_000)
    ap.add_argument("--n", type=int, default=1000, help="disks for the chunk-overhead part")
    a = ap.parse_args()
    nth, reps = a.threads, a.reps
    numba.set_num_threads(nth)
    arrs = [np.zeros(nth) for _ in _NAMES]
    bar = flag_state(nth)
    regions1(arrs[0], 10, nth)
    regions40(*arrs, 10, nth)
    team(arrs[0], 10, bar, nth, spin_barrier)
    bar[:] = 0
    team(arrs[0], 10, bar, nth, barrier_one_line)
    bar[:] = 0
    team(arrs[0], 10, bar, nth, barrier_flags)
    res: dict[str, float] = {}
    for _ in range(3):
        for name, fn in (("region, 1 array", lambda: regions1(arrs[0], reps, nth)),
                         ("region, 40 arrays", lambda: regions40(*arrs, reps, nth)),
                         ("spin barrier", lambda: team(arrs[0], reps, bar, nth, spin_barrier)),
                         ("  one-line slots",
                          lambda: team(arrs[0], reps, bar, nth, barrier_one_line)),
                         ("  flags", lambda: team(arrs[0], reps, bar, nth, barrier_flags))):
            bar[:] = 0
            t0 = time.perf_counter()
            fn()
            dt = (time.perf_counter() - t0) / reps
            res[name] = min(res.get(name, np.inf), dt)
    if arrs[0][0] < 0:
        raise SystemExit("the team threads did not run concurrently")
    print(f"{nth} threads, {reps} repetitions, best of 3 "
          f"(threading layer {numba.threading_layer()}):")
    for name, dt in res.items():
        print(f"  {name:18s} {dt * 1e6:6.2f} us")
    ser, chunked = chunk_overhead(a.n)
    numba.set_num_threads(nth)
    print(f"bench_kink, N ~ {a.n}: serial step {ser * 1e6:.2f} us, two chunks on one thread "
          f"{chunked * 1e6:.2f} us ({chunked / ser:.3f}x)")


if __name__ == "__main__":
    main()
