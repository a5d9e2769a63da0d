"""Spin barriers for the team kernel (``dem.kernel``, ``advance_team``).

A Numba ``prange`` region costs about 1.4–2.2 µs to start and join on two threads
(on a 2-vCPU Xeon, ``docs/performance.md``); the
parallel kernel needs two per step, a large share of a ~25 µs step at N ≈ 1e3. The team
kernel instead opens *one* region in which each thread runs many steps of its chunk,
meeting the others at a spin barrier (~0.3 µs) where the parallel kernel would end a
region (two per step).

The primitives are Numba intrinsics emitting LLVM atomics on elements of an ``int64``
array (sequentially consistent read-modify-write, acquire loads), so the kernel that
uses them stays cacheable (no ``ctypes`` pointers): ``sched_yield`` is called by symbol.

Barrier state ``bar`` (``int64``, length :data:`BAR_SIZE`, zeroed before each region),
three slots a cache line (8 elements) apart: ``bar[ARRIVALS]`` the arrivals at all the
barriers so far, ``bar[GENERATION]`` the barriers completed, ``bar[ARRIVED]`` the threads
that have arrived in the region (:func:`rendezvous`, ``-1`` once abandoned). With the
arrivals and the generation on one line, the last thread to arrive had to take that line
back from the threads polling it for each of its writes. Apart, and with the arrivals
counted on instead of reset, a barrier costs 0.23–0.26 µs instead of 0.31–0.38. In the
team kernel's whole step the gain is within the host's scatter (``docs/performance.md``).
"""

from __future__ import annotations

import platform

from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.core.extending import intrinsic

#: the slots of a barrier state array (one cache line apart) and its length
ARRIVALS, GENERATION, ARRIVED = 0, 8, 16
BAR_SIZE = 24
#: pause-instruction spins before a waiting thread starts yielding its core
SPINS_BEFORE_YIELD = 2000
#: yields after which :func:`rendezvous` gives up (the threads do not run concurrently)
RENDEZVOUS_YIELDS = 200_000

_X86 = platform.machine().lower() in ("x86_64", "amd64", "i386", "i686")


def _element_ptr(context, builder, aryty, ary_val, idx):
    ary = context.make_array(aryty)(context, builder, ary_val)
    return cgutils.get_item_pointer(context, builder, aryty, ary, [idx])


@intrinsic
def atomic_add(typingctx, arr, idx, val):
    """``arr[idx] += val`` atomically (sequentially consistent); returns the old value.

    Numba intrinsic: callable inside ``@njit`` code only.

    Examples
    --------
    >>> import numpy as np
    >>> from numba import njit
    >>> bump = njit(lambda a: atomic_add(a, 0, 2))
    >>> a = np.zeros(1, dtype=np.int64)
    >>> int(bump(a)), int(a[0])
    (0, 2)
    """
    sig = types.int64(arr, types.intp, types.int64)

    def codegen(context, builder, signature, args):
        idx = context.cast(builder, args[1], signature.args[1], types.intp)
        ptr = _element_ptr(context, builder, signature.args[0], args[0], idx)
        return builder.atomic_rmw("add", ptr, args[2], "seq_cst")

    return sig, codegen


@intrinsic
def atomic_cas(typingctx, arr, idx, expected, new):
    """Set ``arr[idx] = new`` if it equals ``expected`` (atomically); True on success.

    Numba intrinsic: callable inside ``@njit`` code only.

    Examples
    --------
    >>> import numpy as np
    >>> from numba import njit
    >>> cas = njit(lambda a, e, v: atomic_cas(a, 0, e, v))
    >>> a = np.zeros(1, dtype=np.int64)
    >>> bool(cas(a, 0, 5)), bool(cas(a, 0, 7)), int(a[0])
    (True, False, 5)
    """
    sig = types.boolean(arr, types.intp, types.int64, types.int64)

    def codegen(context, builder, signature, args):
        idx = context.cast(builder, args[1], signature.args[1], types.intp)
        ptr = _element_ptr(context, builder, signature.args[0], args[0], idx)
        res = builder.cmpxchg(ptr, args[2], args[3], "seq_cst", "seq_cst")
        return builder.extract_value(res, 1)

    return sig, codegen


@intrinsic
def atomic_load(typingctx, arr, idx):
    """``arr[idx]`` read with acquire ordering (never hoisted out of a spin loop).

    Numba intrinsic: callable inside ``@njit`` code only.

    Examples
    --------
    >>> import numpy as np
    >>> from numba import njit
    >>> int(njit(lambda a: atomic_load(a, 1))(np.array([3, 4])))
    4
    """
    sig = types.int64(arr, types.intp)

    def codegen(context, builder, signature, args):
        idx = context.cast(builder, args[1], signature.args[1], types.intp)
        ptr = _element_ptr(context, builder, signature.args[0], args[0], idx)
        return builder.load_atomic(ptr, "acquire", 8)

    return sig, codegen


@intrinsic
def cpu_relax(typingctx):
    """The x86 ``pause`` hint inside a spin loop (nothing elsewhere).

    Numba intrinsic: callable inside ``@njit`` code only.

    Examples
    --------
    >>> from numba import njit
    >>> njit(lambda: cpu_relax())()
    """
    sig = types.void()

    def codegen(context, builder, signature, args):
        if _X86:
            fn = cgutils.get_or_insert_function(
                builder.module, ir.FunctionType(ir.VoidType(), []), "llvm.x86.sse2.pause")
            builder.call(fn, [])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def sched_yield(typingctx):
    """POSIX ``sched_yield()``: let another runnable thread have this core.

    Numba intrinsic: callable inside ``@njit`` code only; returns 0 on success.

    Examples
    --------
    >>> from numba import njit
    >>> int(njit(lambda: sched_yield())())
    0
    """
    sig = types.int32()

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(32), [])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "sched_yield")
        return builder.call(fn, [])

    return sig, codegen


@njit(cache=True, inline="always")
def _wait_while_equal(bar, slot, value):
    spins = 0
    while atomic_load(bar, slot) == value:
        if spins < SPINS_BEFORE_YIELD:
            cpu_relax()
            spins += 1
        else:
            sched_yield()


@njit(cache=True)
def barrier(bar, nth, gen):
    """Wait until all ``nth`` threads have called ``barrier`` for generation ``gen``.

    Every thread counts its barriers in ``gen`` (start 0) and passes the returned value
    to the next call. Writes a thread made before the barrier are visible to every
    thread after it.

    Examples
    --------
    >>> import numpy as np
    >>> bar = np.zeros(BAR_SIZE, dtype=np.int64)
    >>> barrier(bar, 1, 0)   # one thread: returns at once
    1
    """
    if (atomic_add(bar, ARRIVALS, 1) + 1) % nth == 0:
        # the last to arrive releases all (the arrivals count on: nothing to reset)
        atomic_add(bar, GENERATION, 1)
    else:
        _wait_while_equal(bar, GENERATION, gen)
    return gen + 1


@njit(cache=True)
def rendezvous(bar, nth, limited):
    """Arrive in a team region and wait for the other ``nth - 1`` threads.

    With ``limited``, returns False when they do not come (the region's iterations are
    not running on ``nth`` concurrent threads, e.g. one thread runs them in turn): the
    first thread to have waited :data:`RENDEZVOUS_YIELDS` yields abandons the region,
    and a thread that arrives later finds it abandoned. Every thread of a region
    returns the same value. Without ``limited`` it waits as long as it takes (a region
    reopened after the threads have met once).

    Examples
    --------
    >>> import numpy as np
    >>> bar = np.zeros(BAR_SIZE, dtype=np.int64)
    >>> bool(rendezvous(bar, 1, True))
    True
    """
    while True:
        v = atomic_load(bar, ARRIVED)
        if v < 0:
            return False
        if atomic_cas(bar, ARRIVED, v, v + 1):
            break
    spins = 0
    yields = 0
    while True:
        v = atomic_load(bar, ARRIVED)
        if v == nth:
            return True
        if v < 0:
            return False
        if spins < SPINS_BEFORE_YIELD:
            cpu_relax()
            spins += 1
        elif not limited or yields < RENDEZVOUS_YIELDS:
            sched_yield()
            yields += 1
        elif atomic_cas(bar, ARRIVED, v, -1):
            return False
