"""The team kernel: ``advance_team`` and its per-thread body ``team_chunk``.

The same chunks, in the same order, as ``advance_parallel`` (so a run is bit-identical
to it for the same number of chunks), but the region stays open over many steps: where
``advance_parallel`` closes a region, the team threads meet at a spin barrier
(:mod:`dem.spin_barrier`), two per step —

1. after the kick-drift of its disks every thread combines the chunks' skin
   accumulators (``skin_rows``) itself; if a list must be rebuilt, all of them leave the
   region, ``advance_team`` rebuilds it between regions (the rebuild of
   ``advance_parallel``, on the threads of :mod:`dem.lists_parallel`) and reopens the
   region with that step's forces pending;
2. after the force phase of its disks (``pb[c]`` ...) each thread votes whether it saw
   an error (``votes``, one row per barrier parity, so that a fast thread's next vote
   cannot overwrite what a slow thread still reads); chunk 0 adds the chunks' ``lacc``.

Every decision to leave is taken from values no thread can change before all have read
them, so the threads always leave together.

Unlike ``advance_parallel`` (equal counts), a team thread kicks mostly the disks whose
forces it computes: ``kb[c] <= i < kb[c + 1]``, part of the way from the force split
``pb`` to equal counts (:func:`dem.lists_parallel.kick_bounds`). On ``pb`` itself the
positions, velocities and forces would stay in one core's cache, but the chunk with
fewer disks would wait for the other's kick at every step; on equal counts the rows in
between would move between the cores twice per step. Per-disk updates and exact max/min
combinations do not depend on which thread makes them, so the results are still those
of ``advance_parallel``.

In the threads' step loop the values they write (``MOTION_COLUMNS``) are read and
written in the motion block ``mblock_`` (n, 8), whose columns the arrays ``x``, ``y`` ...
passed beside it are (:func:`dem.kernel.passes.motion_block_indexing`); the arithmetic
is the same, so are the results.
"""

from __future__ import annotations

import re
import textwrap

from dem.kernel.passes import apply_passes
from dem.kernel.signature import PARALLEL_ARGS, TEAM_ARGS, TEAM_CHUNK_ARGS, call_args, def_line
from dem.kernel.snippets import DRIFT_CENTRE, PAIR_STALE, SKIN_ACC, WALL_STALE, indent

_ACC_RESET = re.compile(r"^acc\[ACC_\w+\] = [-+0-9.e]+$")


def team_eligible(step_begin: str, post: str) -> bool:
    """Whether the team kernel can run these slots: no post slot (it needs the total
    forces between the force phase and the next kick, i.e. one more barrier), and a
    step-begin slot that only resets run accumulators (chunk 0 runs it while the other
    chunks compute forces, which write their own ``lacc`` row, never ``acc``).

    Examples
    --------
    >>> team_eligible("acc[ACC_wall_fx] = 0.0\\n", ""), team_eligible("", "fx[0] = 1.0")
    (True, False)
    """
    if post.strip():
        return False
    lines = [ln.strip() for ln in step_begin.splitlines()]
    return all(not ln or ln.startswith("#") or _ACC_RESET.match(ln) for ln in lines)


_TEAM_CHUNK = '''@njit(cache=True)
{team_chunk_def}    """Steps ``it0`` ... of thread chunk ``c`` inside the team region (``advance_team``)."""
{bind}    n = x.shape[0]
    nb = bnd_i.shape[0]
    half = 0.5 * dt
    lim = 0.5 * skin
    if not rendezvous(bar, nch, first):
        ctl[CTL_FAILED] = 1
        return
    gen = 0
    it = it0
    while it < n_steps:
        step = step0 + it + 1
        t = t0 + (it + 1) * dt
        kick = half if it == 0 else dt
{terrain_motion}        if pending:
            pending = False
        else:
{chunk_init}{reduce_first}            for i in range(kb[c], kb[c + 1]):
{kick_drift}{chunk_store}            gen = barrier(bar, nch, gen)
{skin_combine}{decide}{step_begin}        for q in range(lacc.shape[1]):
            lacc[c, q] = 0.0
        hi_ = np.uint64(pb[c + 1])
        spill_hi_ = np.uint64(0)
{force_phase}        votes[gen & 1, c] = 1 if status[ST_CODE] != STATUS_OK else 0
        gen = barrier(bar, nch, gen)
        err = False
        for b in range(nch):
            if votes[(gen - 1) & 1, b] != 0:
                err = True
        if c == 0:
{acc_reduce}            status[ST_STEPS_DONE] = it + 1
        it += 1
        if err:
            break
    if c == 0:
        ctl[CTL_IT] = it
        ctl[CTL_REBUILD] = 0


'''

_ADVANCE_TEAM = '''@njit(cache=True, parallel=True)
{advance_team_def}    """``advance_parallel`` with one parallel region per neighbour rebuild instead of two
    per step: the ``nch`` threads run the steps together, meeting at spin barriers
    (``team_chunk``). Requires ``nch`` concurrently running threads: when they do not
    meet on entry, it returns at once with nothing changed and ``ctl[CTL_FAILED] = 1``.
    ``mblock_`` is the motion block (n, 8) whose columns ``x``, ``y``, ``vx``, ``vy``, ``w``,
    ``fx``, ``fy``, ``tq`` are."""
{bind}    n = x.shape[0]
    nb = bnd_i.shape[0]
    half = 0.5 * dt
    lim = 0.5 * skin
    skin_rows = np.zeros((nch, {n_skin}))
    pb = split_cost_parallel(nl_start, nl_j, x, y, r, wl_start, even_bounds(n, nch))
    kb = kick_bounds(pb, n)
    spill = np.zeros((nch, 2), dtype=np.int64)
{bond_split}    it = 0
    pending = False
    first = True
    ctl[CTL_FAILED] = 0
    while True:
        for q in range(bar.shape[0]):
            bar[q] = 0
        ctl[CTL_REBUILD] = 0
        for c in prange(nch):
            team_chunk({chunk_call})
        if ctl[CTL_FAILED] != 0:
            # leave by the loop: a ``return`` here was seen to still apply the half
            # kick below (Numba 0.68, parallel=True; tests/dem/kernel/test_parallel_kernels.py)
            break
        first = False
        it = ctl[CTL_IT]
        if ctl[CTL_REBUILD] == 0:
            break
        step = step0 + it + 1
        t = t0 + (it + 1) * dt
{skin_combine_d}{rebuild}        if rebuilt:
            pb = split_cost_parallel(nl_start, nl_j, x, y, r, wl_start, pb)
            kb = kick_bounds(pb, n)
{bond_split_d}        pending = True
    if ctl[CTL_FAILED] == 0:
{reduce_last}{last_kick}    return nl_start, nl_j, nl_xi, wl_start, wl_seg, wl_xi


'''

#: a team thread's check after the kick-drift barrier: leave for a rebuild, or set the
#: next step's drift estimate
_TEAM_DECIDE = (
    "tdx, tdy = terrain_offset(t, shake)\n"
    f"if ({WALL_STALE}\n"
    f"        or {PAIR_STALE}):\n"
    "    # a list must be rebuilt: all threads leave, advance_team rebuilds it\n"
    "    if c == 0:\n"
    "        ctl[CTL_IT] = it\n"
    "        ctl[CTL_REBUILD] = 1\n"
    "    return\n"
    "if c == 0:\n"
    + textwrap.indent(DRIFT_CENTRE, "    ")
)


def team_source(*, bind: str, terrain_motion: str, chunk_init: str, reduce_first: str,
                reduce_last: str, kick_drift: str, chunk_store: str, skin_combine: str,
                rebuild: str, step_begin: str, force_phase: str, bond_split: str,
                acc_reduce: str, last_kick: str) -> str:
    """Source of ``team_chunk`` and ``advance_team`` from the pieces of
    ``advance_parallel`` (module docstring)."""
    chunk_args = TEAM_CHUNK_ARGS + (("bs",) if bond_split else ()) + PARALLEL_ARGS
    combine = apply_passes(skin_combine, ["team_combine_index"])
    chunk = _TEAM_CHUNK.format(
        team_chunk_def=def_line("team_chunk", chunk_args), bind=bind,
        terrain_motion=indent(terrain_motion, 8),
        chunk_init=indent(chunk_init, 12),
        reduce_first=indent(apply_passes(reduce_first, ["team_kick_range"]), 12),
        kick_drift=indent(kick_drift, 16), chunk_store=indent(chunk_store, 12),
        skin_combine=indent(combine, 12), decide=indent(_TEAM_DECIDE, 12),
        step_begin=(indent("if c == 0:\n" + indent(step_begin, 4), 8)
                    if step_begin.strip() else ""),
        force_phase=indent(force_phase, 8), acc_reduce=indent(acc_reduce, 12))
    team = _ADVANCE_TEAM.format(
        advance_team_def=def_line("advance_team", TEAM_ARGS + PARALLEL_ARGS), bind=bind,
        n_skin=len(SKIN_ACC), chunk_call=call_args(chunk_args, 23, it0="it"),
        bond_split=indent(bond_split, 4), bond_split_d=indent(bond_split, 12),
        skin_combine_d=indent(combine, 8), rebuild=indent(rebuild, 8),
        reduce_last=indent(reduce_last, 8), last_kick=indent(last_kick, 8))
    # the threads' step loop works on the motion block; advance_team's own code (the
    # rebuilds between regions, the closing half kick) on the column views
    return apply_passes(chunk, ["motion_block_indexing"]) + team
