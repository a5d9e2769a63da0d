"""Fixed pieces of kernel source: the neighbour-list checks and rebuilds, the kick and
drift, the reductions of the thread chunks' buffers.

The pieces that depend on a scene's effects (the pair and terrain loops, the elastic
energy) are written by :mod:`dem.kernel.loops`.
"""

from __future__ import annotations

import textwrap


def indent(src: str, n: int) -> str:
    """``src`` dedented, stripped of blank first and last lines and indented by ``n``
    columns, with a final newline ("" for blank ``src``).

    Examples
    --------
    >>> indent("\\n  a = 1\\n  b = 2\\n", 4)
    '    a = 1\\n    b = 2\\n'
    """
    return textwrap.indent(textwrap.dedent(src).strip("\n"), " " * n) + "\n" if src.strip() else ""


#: the reduction of the per-thread force buffers into the disks ``LO <= i < HI``, chunk
#: ``b`` by chunk in a fixed order; chunk ``b`` wrote only to ``spill[b, 0] <= i < spill[b, 1]``
#: (pair reactions spill just beyond its own disks; its bonds' disks), so only that
#: range is read and emptied again
PAR_REDUCE = (
    "for b in range(nch):\n"
    "    for i in range(max(spill[b, 0], {lo}), min(spill[b, 1], {hi})):\n"
    "        fx[i] += fxb[b, i]\n"
    "        fy[i] += fyb[b, i]\n"
    "        fxb[b, i] = 0.0\n"
    "        fyb[b, i] = 0.0\n"
    "{tq}{pf}"
)
PAR_REDUCE_TQ = "        tq[i] += tqb[b, i]\n        tqb[b, i] = 0.0\n"
PAR_REDUCE_PF = ("        for q in range(pfb.shape[2]):\n"
                 "            pf[i, q] += pfb[b, i, q]\n"
                 "            pfb[b, i, q] = 0.0\n")


def reduce_chunk(rotates: bool, fields: bool) -> str:
    """:data:`PAR_REDUCE` for thread chunk ``c``'s equal share of the disks, with the
    torques (``rotates``) and the scratch fields (``fields``)."""
    return PAR_REDUCE.format(lo="c * n // nch", hi="(c + 1) * n // nch",
                             tq=PAR_REDUCE_TQ if rotates else "",
                             pf=PAR_REDUCE_PF if fields else "")


#: the range of disks chunk c wrote to its buffers in this force evaluation: the
#: reactions that spilled beyond its last disk, pb[c + 1] <= j <= spill_hi_
CHUNK_WRITTEN = ("spill[c, 0] = pb[c + 1]\n"
                 "spill[c, 1] = pb[c + 1] if spill_hi_ == 0 else int(spill_hi_) + 1\n")

#: the sum of the chunks' run accumulators
ACC_REDUCE = ("for b in range(nch):\n"
              "    for q in range(acc.shape[0]):\n"
              "        acc[q] += lacc[b, q]\n")

#: the bonds of each chunk (bonds are sorted by their first disk)
BOND_SPLIT = "bs = np.searchsorted(bnd_i, pb)\n"


#: the neighbour-list checks and rebuilds of one step (serial and parallel kernels).
#: Pair list: a pair's distance changes by at most |(d_i - c) - (d_j - c)| for the disks'
#: displacements d since the build and *any* common vector c, so the list stays complete
#: while max_i |d_i - c| <= skin / 2.  c (``ref_c``) is the centre of the previous step's
#: bounding box of the d_i: a block that moves as a whole does not trigger a rebuild.
#: Wall list: the terrain does not move with the block, so its check uses each disk's
#: absolute displacement since the wall build plus the terrain's own. A disk's list holds
#: every segment within r_i + skin of its centre, and only the disk and the terrain move,
#: so a segment not in it can come into contact (distance < r_i) only after their
#: displacements add up to more than the whole skin: the list stays complete while
#: |d_i| + |terrain offset| <= skin (not skin / 2 as for pairs, where both disks move).
#: On bench_kink this halves the wall rebuilds (188 -> 94 in 24,000 steps at N = 1,116,
#: docs/performance.md). Serial results stay bit for bit the same, as for any
#: rebuild schedule; the 2-thread kernels' chunk split counts wall candidates, so theirs
#: move at rounding level.
#: when each list is stale (the accumulators of SKIN_ACC, ``tdx, tdy`` the terrain offset)
WALL_STALE = "np.sqrt(dwmax) + np.sqrt((tdx - ref_t[0]) ** 2 + (tdy - ref_t[1]) ** 2) > skin"
PAIR_STALE = "np.sqrt(dmax) > lim"
#: the next step's drift estimate when the pair list is kept
DRIFT_CENTRE = "ref_c[0] = 0.5 * (bx0 + bx1)\nref_c[1] = 0.5 * (by0 + by1)\n"

#: the rebuild of the serial kernel (the other kernels' are rewrites of it,
#: :func:`dem.kernel.passes.parallel_list_builds`, :func:`~dem.kernel.passes.without_pair_list`)
REBUILD_SRC = f"""        tdx, tdy = terrain_offset(t, shake)
        if {WALL_STALE}:
            new_ws, new_wseg = build_wall_list(x - tdx, y - tdy, r, skin, seg)
            wl_xi = transfer_history(wl_start, wl_seg, wl_xi, new_ws, new_wseg)
            wl_start = new_ws
            wl_seg = new_wseg
            for i in range(n):
                wref_x[i] = x[i]
                wref_y[i] = y[i]
            ref_t[0] = tdx
            ref_t[1] = tdy
            status[ST_WALL_REBUILDS] += 1
        if {PAIR_STALE}:
            new_start, new_j = build_pair_list(x, y, r, skin)
            nl_xi = transfer_history(nl_start, nl_j, nl_xi, new_start, new_j)
            nl_start = new_start
            nl_j = new_j
            for i in range(n):
                ref_x[i] = x[i]
                ref_y[i] = y[i]
            ref_c[0] = 0.0
            ref_c[1] = 0.0
            status[ST_REBUILDS] += 1
            rebuilt = True
        else:
{textwrap.indent(DRIFT_CENTRE, " " * 12)}            rebuilt = False"""

#: the skin checks' per-step accumulators (REBUILD_SRC): name -> (start value, how two
#: chunks' values combine, the name inside a thread chunk)
SKIN_ACC = {
    "dmax": ("0.0", "max", "dm_"),       # max |d_i - c|^2 (pair list)
    "dwmax": ("0.0", "max", "dw_"),      # max |x_i - wref_i|^2 (wall list)
    "bx0": ("np.inf", "min", "b0_"),     # bounding box of the d_i (next step's c)
    "bx1": ("-np.inf", "max", "b1_"),
    "by0": ("np.inf", "min", "b2_"),
    "by1": ("-np.inf", "max", "b3_"),
}
#: their start values (serial kernel)
SKIN_INIT = "".join(f"{k} = {v[0]}\n" for k, v in SKIN_ACC.items())
#: their start values inside a thread chunk, and where a chunk leaves them: its row of
#: ``skin_rows``, combined after the region (:data:`SKIN_COMBINE`)
CHUNK_SKIN_INIT = "".join(f"{v[2]} = {v[0]}\n" for v in SKIN_ACC.values())
CHUNK_SKIN_STORE = "".join(f"skin_rows[c, {q}] = {v[2]}\n" for q, v in enumerate(SKIN_ACC.values()))
SKIN_COMBINE = SKIN_INIT + "for c in range(nch):\n" + "".join(
    f"    {k} = {v[1]}({k}, skin_rows[c, {q}])\n" for q, (k, v) in enumerate(SKIN_ACC.items()))


def kick_drift(rotates: bool, chunked: bool) -> str:
    """The fused kick (second half of the last step + first half of this one), drift,
    NaN guard and skin check of disk ``i``; ``chunked``: with a thread chunk's names of
    the skin accumulators (:data:`SKIN_ACC`)."""
    names = {k: (v[2] if chunked else k) for k, v in SKIN_ACC.items()}
    return (
        "vx[i] += kick * fx[i] * inv_m[i]\n"
        "vy[i] += kick * fy[i] * inv_m[i]\n"
        + ("w[i] += kick * tq[i] * inv_I[i]\n" if rotates else "")
        + "x[i] += dt * vx[i]\n"
        "y[i] += dt * vy[i]\n"
        "if not np.isfinite(x[i] + y[i] + vx[i] + vy[i]):\n"
        "    if status[ST_CODE] == STATUS_OK:\n"
        "        status[ST_CODE] = STATUS_NAN\n"
        "        status[ST_STEP] = step\n"
        "        status[ST_PART] = i\n"
        "ddx = x[i] - ref_x[i]\n"
        "ddy = y[i] - ref_y[i]\n"
        "{bx0} = min({bx0}, ddx)\n"
        "{bx1} = max({bx1}, ddx)\n"
        "{by0} = min({by0}, ddy)\n"
        "{by1} = max({by1}, ddy)\n"
        "ddx -= ref_c[0]\n"
        "ddy -= ref_c[1]\n"
        "dd = ddx * ddx + ddy * ddy\n"
        "if dd > {dmax}:\n"
        "    {dmax} = dd\n"
        "ddx = x[i] - wref_x[i]\n"
        "ddy = y[i] - wref_y[i]\n"
        "dd = ddx * ddx + ddy * ddy\n"
        "if dd > {dwmax}:\n"
        "    {dwmax} = dd\n"
    ).format(**names)


def last_kick(rotates: bool) -> str:
    """The half kick closing every advance."""
    return ("for i in range(n):\n"
            "    vx[i] += half * fx[i] * inv_m[i]\n"
            "    vy[i] += half * fy[i] * inv_m[i]\n"
            + ("    w[i] += half * tq[i] * inv_I[i]\n" if rotates else ""))


#: the kernel module's imports (each effect may add its own)
IMPORTS = (
    "import numpy as np\n"
    "from numba import njit, prange\n"
    "from dem.lists_parallel import build_pair_list_parallel, build_wall_list_parallel, "
    "even_bounds, kick_bounds, split_cost_parallel, transfer_history_parallel\n"
    "from dem.neighbours import build_pair_list, build_wall_list, no_pair_list, "
    "transfer_history\n"
    "from dem.spin_barrier import barrier, rendezvous\n"
    "from dem.terrain_geometry import wall_contact\n"
)

#: the momentum and time at the first contact with a floor segment
RECORD_FLOOR = '''@njit(cache=True)
def record_floor_contact(m, vx, vy, acc, t):
    fpx = 0.0
    fpy = 0.0
    for q in range(m.shape[0]):
        fpx += m[q] * vx[q]
        fpy += m[q] * vy[q]
    acc[ACC_first_floor_px] = fpx
    acc[ACC_first_floor_py] = fpy
    acc[ACC_first_floor_t] = t
'''
