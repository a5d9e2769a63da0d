"""Assemble one step function specialised to exactly the effects of a scene.

The generated source is written to a file under the kernel cache directory (default
``~/.cache/rockboost/kernels``, override with ``ROCKBOOST_KERNEL_CACHE``) named by the
hash of its text, imported as a module and compiled by Numba with ``cache=True``: a
second run of a scene with the same effects neither regenerates nor recompiles.

Composition happens at code-generation time, not at run time: an effect that a scene
does not name contributes no source line, so it costs nothing in the hot loop.

Local names available to effect fragments
-----------------------------------------
Per particle ``i``: ``x, y, vx, vy, w`` (position m, velocity m/s, angular velocity
rad/s), ``fx, fy, tq`` (force N, torque N m being accumulated), ``r, m`` (radius m,
mass kg), ``inv_m, inv_I``, ``pf`` (per-particle scratch fields, columns named by the
effects, e.g. ``pf[i, PF_sigma]``), ``acc`` (run accumulators, e.g. ``acc[ACC_e_damp]``),
``t`` (time at the end of the step, s), ``dt``, ``step`` (global step index).

Pair slot (inside ``if delta > 0.0``): ``i, j, k`` (list entry), ``nx, ny`` (unit
normal from j to i), ``tx, ty`` (tangent, ``(-ny, nx)``), ``delta`` (overlap, m),
``ddot`` (overlap rate, m/s), ``vt`` (tangential relative velocity of i w.r.t. j at
the contact, m/s, only if an effect declares it needs it), ``meff`` (kg), ``fn`` (normal
force on i along n, set by the contact effect), ``ft`` (tangential force on i along
t, set by the friction effect), ``nl_xi[k, H_xi]`` (tangential spring history, m)
and ``nl_xi[k, H_fd]`` (the previous step's dashpot force, N).

Terrain slot (inside ``if delta > 0.0``): ``i, s`` (segment), ``kk`` (wall-list
entry), ``nx, ny`` (unit normal from the terrain to the particle), ``tx, ty``,
``delta``, ``ddot``, ``vt``, ``fn``, ``ft``, ``wl_xi[kk, HW_*]``, ``seg[s, SEG_*]``
(segment geometry and material), ``tux, tuy, tvx, tvy`` (terrain displacement and
velocity, zero unless a terrain-motion effect is present).
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import os
import re
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: columns of the segment table ``seg``
SEG_COLUMNS = (
    "x0", "y0", "x1", "y1", "ux", "uy", "length", "tag", "next", "prev",
    "kn", "zeta", "mu", "kt",
)
SEG = {name: i for i, name in enumerate(SEG_COLUMNS)}

#: the terrain tags
TAG_SLOPE = 0
TAG_FLOOR = 1
TAG_OTHER = 2

#: status slots
ST_CODE, ST_STEP, ST_PART, ST_REBUILDS, ST_FIRST_FLOOR_STEP, ST_STEPS_DONE, ST_WALL_REBUILDS = range(7)
STATUS_OK, STATUS_NAN, STATUS_OVERLAP = 0, 1, 2

#: the reduction of the per-thread force buffers into the disks ``LO <= i < HI``, chunk
#: ``b`` by chunk in a fixed order; chunk ``b`` wrote only to ``wr[b, 0] <= i < wr[b, 1]``
#: (pair reactions spill just beyond its own disks; its bonds' disks), so only that
#: range is read and emptied again
PAR_REDUCE = (
    "for b in range(nch):\n"
    "    for i in range(max(wr[b, 0], {lo}), min(wr[b, 1], {hi})):\n"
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
#: benchmarks/bench_team_changes.py). Serial results stay bit for bit the same, as for any
#: rebuild schedule; the 2-thread kernels' chunk split counts wall candidates, so theirs
#: move at rounding level.
#: when each list is stale (the accumulators of SKIN_ACC, ``tdx, tdy`` the terrain offset)
WALL_STALE = "np.sqrt(dwmax) + np.sqrt((tdx - ref_t[0]) ** 2 + (tdy - ref_t[1]) ** 2) > skin"
PAIR_STALE = "np.sqrt(dmax) > lim"
#: the next step's drift estimate when the pair list is kept
DRIFT_CENTRE = "ref_c[0] = 0.5 * (bx0 + bx1)\nref_c[1] = 0.5 * (by0 + by1)\n"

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

def _rebuild_source(pairs: bool, parallel: bool) -> str:
    """``REBUILD_SRC`` for a kernel: with ``parallel`` the list builds and history
    transfers of :mod:`dem.lists_parallel` (the same lists, built by the threads on the
    current chunk split ``pb``, each thread the rows it reads in the next force phases);
    without ``pairs`` (no disk–disk contact: nothing reads the pair list) the empty list
    of ``no_pair_list``, the skin check and the rebuild bookkeeping staying the same."""
    swaps = []
    if parallel:
        swaps += [("build_wall_list(x - tdx, y - tdy, r, skin, seg)",
                   "build_wall_list_parallel(x - tdx, y - tdy, r, skin, seg, pb)"),
                  ("transfer_history(wl_start, wl_seg, wl_xi, new_ws, new_wseg)",
                   "transfer_history_parallel(wl_start, wl_seg, wl_xi, new_ws, new_wseg, pb)"),
                  ("transfer_history(nl_start, nl_j, nl_xi, new_start, new_j)",
                   "transfer_history_parallel(nl_start, nl_j, nl_xi, new_start, new_j, pb)")]
    build = "build_pair_list(x, y, r, skin)"
    if not pairs:
        swaps.append((build, "no_pair_list(x, y, r, skin)"))
    elif parallel:
        swaps.append((build, "build_pair_list_parallel(x, y, r, skin, pb)"))
    src = REBUILD_SRC
    for old, new in swaps:
        if old not in src:
            raise RuntimeError(f"REBUILD_SRC no longer contains {old!r}")
        src = src.replace(old, new)
    return src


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

#: accumulators always present
BASE_ACC = ("first_floor_px", "first_floor_py", "first_floor_t")


@dataclass(frozen=True)
class KernelLayout:
    """Index maps shared between the generated kernel and the engine.

    ``pair_history``/``wall_history`` name the columns of the per-contact history arrays
    (``nl_xi``, ``wl_xi``): ``"fd"`` the previous dashpot force (contact/terrain), ``"xi"``
    the tangential spring (friction); only the columns of declared effects exist.
    """

    pf: dict[str, int]
    acc: dict[str, int]
    prm: dict[str, int]
    pair_friction: bool
    wall_friction: bool
    pair_history: dict[str, int]
    wall_history: dict[str, int]


def _cache_dir() -> Path:
    root = os.environ.get("ROCKBOOST_KERNEL_CACHE")
    path = Path(root) if root else Path.home() / ".cache" / "rockboost" / "kernels"
    path.mkdir(parents=True, exist_ok=True)
    return path


def layout_for(effects: list[Any], scene: Any) -> KernelLayout:
    """Assign scratch columns, accumulator slots and parameter slots for ``effects``."""
    pf: dict[str, int] = {}
    acc: dict[str, int] = {name: i for i, name in enumerate(BASE_ACC)}
    prm: dict[str, int] = {}
    for eff in effects:
        for col in getattr(eff, "particle_fields", ()):
            pf.setdefault(col, len(pf))
        for name in getattr(eff, "accumulators", ()):
            acc.setdefault(name, len(acc))
        for key in eff.kernel_params(scene):
            prm[f"P_{eff.name}_{key}"] = len(prm)
    names = {e.name for e in effects}
    wall_friction = "terrain" in names and scene_has_wall_friction(scene)
    pair_history = {"fd": 0, "xi": 1} if "friction" in names else {"fd": 0}
    wall_history = {"fd": 0, "xi": 1} if wall_friction else {"fd": 0}
    return KernelLayout(
        pf=pf, acc=acc, prm=prm,
        pair_friction="friction" in names,
        wall_friction=wall_friction,
        pair_history=pair_history, wall_history=wall_history,
    )


def scene_has_wall_friction(scene: Any) -> bool:
    terrain = scene.effects.get("terrain")
    return terrain is not None and terrain.has_friction(scene)


def _indent(src: str, n: int) -> str:
    return textwrap.indent(textwrap.dedent(src).strip("\n"), " " * n) + "\n" if src.strip() else ""


def _slot(effects: list[Any], scene: Any, slot: str, depth: int) -> str:
    parts = []
    for eff in effects:
        frag = eff.code(scene).get(slot, "")
        if frag.strip():
            parts.append(_indent(f"# -- {eff.name}\n" + textwrap.dedent(frag), depth))
    return "".join(parts)


_ACC_INC = re.compile(r"acc\[ACC_(\w+)\] ([+-])=")


def _localise(src: str, chunked: bool = False) -> str:
    """Wrap a loop so that ``acc[ACC_x] += ...`` (or ``-=``) accumulates in a local scalar.

    Array elements written in a hot loop are reloaded and stored at every iteration
    (the compiler cannot rule out aliasing); a local scalar stays in a register.
    With ``chunked`` the partial sum goes to ``lacc[c, ACC_x]`` (one row per thread
    chunk, summed in a fixed order afterwards, so results do not depend on timing).
    """
    names = sorted({name for name, _ in _ACC_INC.findall(src)})
    if not names:
        return src
    body = _ACC_INC.sub(lambda mt: f"la_{mt.group(1)} {mt.group(2)}=", src)
    head = "".join(f"la_{k} = 0.0\n" for k in names)
    if chunked:
        tail = "".join(f"lacc[c, ACC_{k}] += la_{k}\n" for k in names)
    else:
        tail = "".join(f"acc[ACC_{k}] += la_{k}\n" for k in names)
    return head + body + tail


def _chunked_bonds(bond_src: str) -> str:
    """The bond loop of thread chunk ``c``: the bonds ``bs[c] <= b < bs[c + 1]`` whose
    first disk ``i`` the chunk owns (bonds are sorted by ``i``), owner computes as for
    pairs (:func:`_chunked_pairs`): ``i`` is written directly, ``j`` when owned."""
    src = bond_src.replace("for b in range(nb):", "for b in range(bs[c], bs[c + 1]):", 1)
    return _split_j_writes(src)


def _split_j_writes(src: str) -> str:
    """Reactions on ``j`` go to ``fx[j]`` ... when chunk ``c`` owns ``j`` (``j < hi_``),
    else to its buffer row ``fxb[c, j]`` ..., recording the highest such ``j`` in
    ``sp_hi_``; consecutive reactions (fx, fy, tq, ...) share one branch."""
    out: list[str] = []
    lines = src.split("\n")
    k = 0
    while k < len(lines):
        mt = _J_WRITE.match(lines[k])
        if not mt:
            out.append(lines[k])
            k += 1
            continue
        ind = mt.group(1)
        run = []
        while k < len(lines) and (m2 := _J_WRITE.match(lines[k])) and m2.group(1) == ind:
            run.append(m2)
            k += 1
        out.append(f"{ind}if j < hi_:")
        out += [f"{ind}    {m.group(2)}[j{m.group(3) or ''}] {m.group(4)} {m.group(5)}" for m in run]
        out.append(f"{ind}else:")
        out += [f"{ind}    {m.group(2)}b[c, j{m.group(3) or ''}] {m.group(4)} {m.group(5)}"
                for m in run]
        out.append(f"{ind}    if j > sp_hi_:")
        out.append(f"{ind}        sp_hi_ = j")
    return "\n".join(out)


_J_WRITE = re.compile(r"^( *)(fx|fy|tq|pf)\[j(, \w+)?\] ([-+]=) (.*)$", re.M)


def _chunked_pairs(pair_src: str, per_i: str) -> str:
    """The fused per-disk and pair loop of thread chunk ``c`` (owner computes).

    Chunk ``c`` owns the disks ``pb[c] <= i < pb[c + 1]`` (equal shares of the estimated
    cost, :func:`dem.neighbours.split_cost`): walking them in descending order it resets
    and computes their per-disk forces and then their pairs ``(i, j > i)``, exactly as the
    serial kernel does.  A pair's reaction on ``j`` goes straight to ``fx[j]`` (and ``fy``,
    ``tq``, ``pf``) when ``j`` is owned by the same chunk — no other thread touches it —
    and to the chunk's private buffer row otherwise (``j`` beyond the chunk's last disk);
    the buffers are added in a fixed order afterwards (:data:`PAR_REDUCE`).  ``sp_hi_``
    is the highest disk a reaction spilled to (0: none; a spill goes beyond disk 0).
    """
    src = pair_src.replace(
        "for i in range(n):\n",
        "for i in range(pb[c + 1] - 1, pb[c] - 1, -1):\n"
        + _indent(per_i, 4), 1)

    return _split_j_writes(src)


_DISK_LOOP = re.compile(r"^( *)for i in range\((.*)\):\n", re.M)


def _unsigned_disk_loops(src: str) -> str:
    """Loops over disks with an unsigned index ``i`` (``i_`` the signed loop counter).

    A chunk's bounds (``pb[c]``, ``c * n // nch``) are not known to be non-negative, so
    with a signed ``i`` Numba keeps the negative-index wraparound on every ``x[i]``,
    ``vx[i]``, ``m[i]`` ... (several per contact); unsigned, they are plain loads.
    Measured on bench_kink, N = 1e4, one thread running both chunks: the chunked step
    went from 1.36x to 1.09x the serial one.
    """
    src = _DISK_LOOP.sub(lambda mt: f"{mt.group(1)}for i_ in range({mt.group(2)}):\n"
                                    f"{mt.group(1)}    i = np.uint64(i_)\n", src)
    return src.replace("[i + 1]", "[i_ + 1]").replace("if i < pb[", "if i_ < pb[")


def uses_pair_list(effects: list[Any]) -> bool:
    """Whether a kernel for ``effects`` reads the disk pair list (disk–disk ``contact``).

    Examples
    --------
    >>> import dem
    >>> uses_pair_list(dem.load_scene("burst_kink").effect_list())
    False
    >>> uses_pair_list(dem.load_scene("s1_kink").effect_list())
    True
    """
    return "contact" in {e.name for e in effects}


def _pair_loop(effects: list[Any], scene: Any, lay: KernelLayout) -> str:
    """Source of the loop over the half pair list (all disk–disk contact effects)."""
    if not uses_pair_list(effects):
        return ""
    vt_src = "vt = dvx * tx + dvy * ty - (ri_ * w[i] + r[j] * w[j])\n" if lay.pair_friction else ""
    apart = _slot(effects, scene, "pair_apart", 4)
    else_src = "else:\n" + apart if apart else ""
    return (
        "for i in range(n):\n"
        "    xi_ = x[i]\n    yi_ = y[i]\n    ri_ = r[i]\n"
        "    fxi = 0.0\n    fyi = 0.0\n    tqi = 0.0\n"
        "    for k in range(np.uint64(nl_start[i]), np.uint64(nl_start[i + 1])):\n"
        "        j = np.uint64(nl_j[k])\n"
        "        dx = xi_ - x[j]\n        dy = yi_ - y[j]\n"
        "        dsq = dx * dx + dy * dy\n"
        "        rs = ri_ + r[j]\n"
        "        if dsq < rs * rs:\n"
        "            dist = np.sqrt(dsq)\n"
        "            delta = rs - dist\n"
        "            if delta > max_overlap_frac * min(ri_, r[j]):\n"
        "                status[ST_CODE] = STATUS_OVERLAP\n"
        "                status[ST_STEP] = step\n"
        "                status[ST_PART] = i\n"
        "            inv = 1.0 / dist\n"
        "            nx = dx * inv\n            ny = dy * inv\n"
        "            tx = -ny\n            ty = nx\n"
        "            dvx = vx[i] - vx[j]\n            dvy = vy[i] - vy[j]\n"
        "            ddot = -(dvx * nx + dvy * ny)\n"
        "            meff = m[i] * m[j] / (m[i] + m[j])\n"
        + _indent(vt_src, 12)
        + "            fn = 0.0\n            ft = 0.0\n"
        + _slot(effects, scene, "pair", 12)
        # without friction ft is 0: 0.0 * tx cannot be folded away (IEEE), so do not write it
        + ("            fxp = fn * nx + ft * tx\n            fyp = fn * ny + ft * ty\n"
           if lay.pair_friction else "            fxp = fn * nx\n            fyp = fn * ny\n")
        + "            fxi += fxp\n            fyi += fyp\n"
        + ("            tqi -= ri_ * ft\n" if lay.pair_friction else "")
        + "            fx[j] -= fxp\n            fy[j] -= fyp\n"
        + ("            tq[j] -= r[j] * ft\n" if lay.pair_friction else "")
        + _slot(effects, scene, "pair_after", 12)
        + _indent(else_src, 8)
        + "    fx[i] += fxi\n    fy[i] += fyi\n"
        + ("    tq[i] += tqi\n" if lay.pair_friction else "")
    )


def _particle_forces(effects: list[Any], scene: Any, lay: KernelLayout, moving: bool) -> str:
    """Per-disk part of a force evaluation for disk ``i``: reset, body forces, terrain."""
    torque = lay.pair_friction or lay.wall_friction or "bonds" in {e.name for e in effects}
    src = "fx[i] = 0.0\nfy[i] = 0.0\n" + ("tq[i] = 0.0\n" if torque else "")
    src += _slot(effects, scene, "reset", 0) + _slot(effects, scene, "body_i", 0)
    if "terrain" not in {e.name for e in effects}:
        return src
    vt_src = "vt = dvx * tx + dvy * ty - r[i] * w[i]\n" if lay.wall_friction else ""
    apart = _slot(effects, scene, "wall_apart", 4)
    else_src = "else:\n" + apart if apart else ""
    src += (
        "px_ = x[i] - tux\npy_ = y[i] - tuy\n"
        "for kk in range(wl_start[i], wl_start[i + 1]):\n"
        "    s = wl_seg[kk]\n"
        "    ex = px_ - seg[s, SEG_x0]\n    ey = py_ - seg[s, SEG_y0]\n"
        "    lam = ex * seg[s, SEG_ux] + ey * seg[s, SEG_uy]\n"
        "    L = seg[s, SEG_length]\n"
        "    use = True\n"
        "    if lam <= 0.0:\n"
        "        use = seg[s, SEG_prev] < 0.0\n"
        "        lam = 0.0\n"
        "    elif lam >= L:\n"
        "        nxt = int(seg[s, SEG_next])\n"
        "        if nxt >= 0:\n"
        "            lam2 = (px_ - seg[nxt, SEG_x0]) * seg[nxt, SEG_ux] + (py_ - seg[nxt, SEG_y0]) * seg[nxt, SEG_uy]\n"
        "            use = lam2 <= 0.0\n"
        "        lam = L\n"
        "    dx = px_ - (seg[s, SEG_x0] + lam * seg[s, SEG_ux])\n"
        "    dy = py_ - (seg[s, SEG_y0] + lam * seg[s, SEG_uy])\n"
        "    dsq = dx * dx + dy * dy\n"
        "    if use and dsq < r[i] * r[i] and dsq > 0.0:\n"
        "        dist = np.sqrt(dsq)\n"
        "        delta = r[i] - dist\n"
        "        if delta > max_overlap_frac * r[i]:\n"
        "            status[ST_CODE] = STATUS_OVERLAP\n"
        "            status[ST_STEP] = step\n"
        "            status[ST_PART] = i\n"
        "        inv = 1.0 / dist\n"
        "        nx = dx * inv\n        ny = dy * inv\n"
        "        tx = -ny\n        ty = nx\n"
        "        dvx = vx[i] - tvx\n        dvy = vy[i] - tvy\n"
        "        ddot = -(dvx * nx + dvy * ny)\n"
        + _indent(vt_src, 8)
        + "        fn = 0.0\n        ft = 0.0\n"
        + _slot(effects, scene, "wall", 8)
        + ("        fxw = fn * nx + ft * tx\n        fyw = fn * ny + ft * ty\n"
           if lay.wall_friction else "        fxw = fn * nx\n        fyw = fn * ny\n")
        + "        fx[i] += fxw\n        fy[i] += fyw\n"
        + ("        tq[i] -= r[i] * ft\n" if lay.wall_friction else "")
        + ("        acc[ACC_w_ext] += (fxw * tvx + fyw * tvy) * dt\n" if moving else "")
        + _slot(effects, scene, "wall_after", 8)
        + "        if seg[s, SEG_tag] == 1.0 and status[ST_FIRST_FLOOR_STEP] < 0:\n"
        "            status[ST_FIRST_FLOOR_STEP] = step\n"
        "            record_floor_contact(m, vx, vy, acc, t)\n"
        + _indent(else_src, 4)
    )
    return src


#: the arguments of ``advance_parallel``, also those of ``advance_team`` and ``team_chunk``
#: after their own (one list, so that the three signatures cannot drift apart)
_PAR_ARGS = (
    "n_steps, step0, t0, dt, x, y, vx, vy, w, fx, fy, tq, r, m, inv_m, inv_I,\n"
    "mobile, pf, nl_start, nl_j, nl_xi, ref_x, ref_y, ref_t, wref_x, wref_y, ref_c, skin,\n"
    "seg, wl_start, wl_seg, wl_xi, acc, prm, status, shake, max_overlap_frac,\n"
    "bnd_i, bnd_j, bprm, bst, nch, fxb, fyb, tqb, pfb, lacc")

#: team control slots (``ctl``): steps done when the region closed, whether it closed
#: for a neighbour rebuild, whether the threads failed to meet (``rendezvous``)
CTL_IT, CTL_REBUILD, CTL_FAILED = range(3)
CTL_SIZE = 4

_ACC_RESET = re.compile(r"^acc\[ACC_\w+\] = [-+0-9.e]+$")


def _team_eligible(step_begin: str, post: str) -> bool:
    """Whether the team kernel can run these slots: no post slot (it needs the total
    forces between the force phase and the next kick, i.e. one more barrier), and a
    step-begin slot that only resets run accumulators (chunk 0 runs it while the other
    chunks compute forces, which write their own ``lacc`` row, never ``acc``)."""
    if post.strip():
        return False
    lines = [ln.strip() for ln in step_begin.splitlines()]
    return all(not ln or ln.startswith("#") or _ACC_RESET.match(ln) for ln in lines)


#: the per-disk values the team kernel's threads write in their step loop, in the order
#: of the columns of its motion block ``mblock_`` (one 64-byte row per disk; the engine's
#: arrays of these names are then views of its columns)
MOTION_COLUMNS = ("x", "y", "vx", "vy", "w", "fx", "fy", "tq")


def block_indexing(src: str, columns: tuple[str, ...], block: str, column: str = "{k}") -> str:
    """``src`` with each ``name[index]`` of an array named in ``columns`` written
    ``block[index, column]``, ``column`` formatted with the array's ``name`` and its
    position ``k`` in ``columns`` (an index holding brackets itself is left as it is).

    Examples
    --------
    >>> block_indexing("x[i] + r[j] * y[i]", ("x", "y"), "D")
    'D[i, 0] + r[j] * D[i, 1]'
    """
    pat = re.compile(r"(?<![\w.])(" + "|".join(columns) + r")\[([^\[\]]+)\]")
    return pat.sub(lambda mo: f"{block}[{mo.group(2)}, "
                              f"{column.format(name=mo.group(1), k=columns.index(mo.group(1)))}]",
                   src)


def motion_block_indexing(src: str) -> str:
    """``src`` with each ``name[index]`` of a :data:`MOTION_COLUMNS` array written
    ``mblock_[index, MB_name]`` (an index holding brackets itself is left as it is: it
    addresses the same memory through the column view).

    Why: with 16 separate per-disk arrays split at the same index between the threads,
    the hardware prefetchers of each core fetch lines of the other thread's range at
    each of the arrays' chunk boundaries, and those lines must come back before they
    can be written: a 2-thread kick cost 5.5 ns per disk against 4.2 on one thread
    (``benchmarks/bench_kick_layout.py``). With the written values in one block the two
    ranges meet in one place; the read-only arrays (``r``, ``m``, ``inv_m`` ...) stay
    separate, which keeps the force phase's gathers dense (``docs/scaling.md``, session 8).

    Examples
    --------
    >>> motion_block_indexing("vx[i] += kick * fx[i] * inv_m[i]")
    'mblock_[i, MB_vx] += kick * mblock_[i, MB_fx] * inv_m[i]'
    """
    return block_indexing(src, MOTION_COLUMNS, "mblock_", "MB_{name}")


_TEAM_TEMPLATE = '''CTL_IT, CTL_REBUILD, CTL_FAILED = {CTL_IT}, {CTL_REBUILD}, {CTL_FAILED}
{MB_CONSTS}

@njit(cache=True)
def team_chunk(c, first, it0, pending, bar, votes, ctl, mblock_, dmc, pb, kb, wr{extra},
               {targs}):
    """Steps ``it0`` ... of thread chunk ``c`` inside the team region (``advance_team``)."""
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
        sp_hi_ = np.uint64(0)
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


@njit(cache=True, parallel=True)
def advance_team(bar, votes, ctl, mblock_,
                 {args}):
    """``advance_parallel`` with one parallel region per neighbour rebuild instead of two
    per step: the ``nch`` threads run the steps together, meeting at spin barriers
    (``team_chunk``). Requires ``nch`` concurrently running threads: when they do not
    meet on entry, it returns at once with nothing changed and ``ctl[CTL_FAILED] = 1``.
    ``mblock_`` is the motion block (n, 8) whose columns ``x``, ``y``, ``vx``, ``vy``, ``w``,
    ``fx``, ``fy``, ``tq`` are."""
{bind}    n = x.shape[0]
    nb = bnd_i.shape[0]
    half = 0.5 * dt
    lim = 0.5 * skin
    dmc = np.zeros((nch, {n_skin}))
    pb = split_cost_parallel(nl_start, nl_j, x, y, r, wl_start, even_bounds(n, nch))
    kb = kick_bounds(pb, n)
    wr = np.zeros((nch, 2), dtype=np.int64)
{bond_split}    it = 0
    pending = False
    first = True
    ctl[CTL_FAILED] = 0
    while True:
        for q in range(bar.shape[0]):
            bar[q] = 0
        ctl[CTL_REBUILD] = 0
        for c in prange(nch):
            team_chunk(c, first, it, pending, bar, votes, ctl, mblock_, dmc, pb, kb, wr{extra},
                       {pass_args})
        if ctl[CTL_FAILED] != 0:
            # leave by the loop: a ``return`` here was seen to still apply the half
            # kick below (Numba 0.68, parallel=True; tests/dem/test_parallel_kernels.py)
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


def _team_source(*, bind: str, terrain_motion: str, chunk_init: str, reduce_first: str,
                 reduce_last: str, kick_drift: str, chunk_store: str, skin_combine: str,
                 rebuild: str, step_begin: str, force_phase: str, bond_split: str,
                 n_skin: int, acc_reduce: str, last_kick: str) -> str:
    """Source of ``advance_team`` and its per-thread body ``team_chunk``.

    The same chunks, in the same order, as ``advance_parallel`` (so a run is
    bit-identical to it for the same number of chunks), but the region stays open over
    many steps: where ``advance_parallel`` closes a region, the team threads meet at a
    spin barrier (:mod:`dem.spin_barrier`), two per step —

    1. after the kick-drift of its disks every thread combines the
       chunks' skin accumulators (``dmc``) itself; if a list must be rebuilt, all of them
       leave the region, ``advance_team`` rebuilds it between regions (``REBUILD_SRC`` with the
       functions of :mod:`dem.lists_parallel`, on the threads) and
       reopens the region with that step's forces pending;
    2. after the force phase of its disks (``pb[c]`` ...) each thread votes whether it saw
       an error (``votes``, one row per barrier parity, so that a fast thread's next vote
       cannot overwrite what a slow thread still reads); chunk 0 adds the chunks' ``lacc``.

    Every decision to leave is taken from values no thread can change before all have
    read them, so the threads always leave together.

    Unlike ``advance_parallel`` (equal counts), a team thread kicks mostly the disks whose
    forces it computes: ``kb[c] <= i < kb[c + 1]``, part of the way from the force split
    ``pb`` to equal counts (:func:`dem.lists_parallel.kick_bounds`). On ``pb`` itself the
    positions, velocities and forces would stay in one core's cache, but the chunk with
    fewer disks would wait for the other's kick at every step; on equal counts the rows
    in between would move between the cores twice per step. Per-disk updates and exact
    max/min combinations do not depend on which thread makes them, so the results are
    still those of ``advance_parallel``.

    In the threads' step loop the values they write (:data:`MOTION_COLUMNS`) are read
    and written in the motion block ``mblock_`` (n, 8), whose columns the arrays ``x``, ``y``
    ... passed beside it are (:func:`motion_block_indexing`); the arithmetic is the same,
    so are the results.
    """
    flat = " ".join(_PAR_ARGS.split())
    # inside a thread ``c`` is its chunk: the combination loop gets its own index
    skin_combine = skin_combine.replace("for c in range(nch):", "for b_ in range(nch):")
    skin_combine = skin_combine.replace("dmc[c, ", "dmc[b_, ")
    src = _TEAM_TEMPLATE.format(
        CTL_IT=CTL_IT, CTL_REBUILD=CTL_REBUILD, CTL_FAILED=CTL_FAILED,
        MB_CONSTS="".join(f"MB_{name} = {k}\n" for k, name in enumerate(MOTION_COLUMNS)),
        extra=", bs" if bond_split else "",
        targs=_PAR_ARGS.replace("\n", "\n               "),
        args=_PAR_ARGS.replace("\n", "\n                 "),
        pass_args=flat, bind=bind, n_skin=n_skin,
        terrain_motion=_indent(terrain_motion, 8),
        chunk_init=_indent(chunk_init, 12),
        reduce_first=_indent(reduce_first.replace("c * n // nch", "kb[c]").replace(
            "(c + 1) * n // nch", "kb[c + 1]"), 12),
        kick_drift=_indent(kick_drift, 16), chunk_store=_indent(chunk_store, 12),
        skin_combine=_indent(skin_combine, 12), decide=_indent(_TEAM_DECIDE, 12),
        step_begin=(_indent("if c == 0:\n" + _indent(step_begin, 4), 8)
                    if step_begin.strip() else ""),
        force_phase=_indent(force_phase, 8),
        bond_split=bond_split, bond_split_d=_indent(bond_split, 12),
        skin_combine_d=_indent(skin_combine, 8), rebuild=_indent(rebuild, 8),
        reduce_last=_indent(reduce_last, 8), acc_reduce=_indent(acc_reduce, 12),
        last_kick=_indent(last_kick, 8))
    # the threads' step loop works on the motion block; advance_team's own code (the
    # rebuilds between regions, the closing half kick) on the column views
    cut = src.index("@njit(cache=True, parallel=True)\ndef advance_team(")
    return motion_block_indexing(src[:cut]) + src[cut:]


def generate_source(effects: list[Any], scene: Any) -> tuple[str, KernelLayout]:
    """Return the kernel module source for ``effects`` and its layout.

    One step of ``advance`` is a pass over the disks (kick — the second half kick
    of the previous step fused with the first of this one — drift, displacement and
    NaN check), an optional neighbour rebuild, a pass computing the per-disk forces
    (reset, body forces, terrain contacts), the pair loop and the post slot.
    Velocities are at half steps inside a chunk; the last half kick closes
    ``advance``.
    """
    lay = layout_for(effects, scene)
    names = {e.name for e in effects}
    moving = any(getattr(e, "moves_terrain", False) for e in effects)

    consts = [f"PF_{k} = {v}" for k, v in lay.pf.items()]
    consts += [f"ACC_{k} = {v}" for k, v in lay.acc.items()]
    consts += [f"SEG_{k} = {v}" for k, v in SEG.items()]
    consts += [f"H_{k} = {v}" for k, v in lay.pair_history.items()]
    consts += [f"HW_{k} = {v}" for k, v in lay.wall_history.items()]
    from dem.effects.bonds import BP, BS

    consts += [f"BP_{k} = {v}" for k, v in BP.items()] + [f"BS_{k} = {v}" for k, v in BS.items()]
    bind = "".join(f"    {name} = prm[{idx}]\n" for name, idx in lay.prm.items())
    terrain_motion = _slot(effects, scene, "terrain_motion", 4)
    if not terrain_motion:
        terrain_motion = "    tux = 0.0\n    tuy = 0.0\n    tvx = 0.0\n    tvy = 0.0\n"
    imports = "".join(sorted({e.code(scene).get("imports", "") for e in effects}))
    # without friction or bonds no torque acts: w is constant and is not integrated
    rotates = lay.pair_friction or lay.wall_friction or "bonds" in names
    per_i = _particle_forces(effects, scene, lay, moving)
    pair_raw = _pair_loop(effects, scene, lay)
    if pair_raw:
        # serial kernels fuse the per-disk forces into the pair loop: walking the disks in
        # descending order, no pair (i' < i, i) has touched disk i yet when its forces are
        # reset and its body and terrain forces added, and every j > i is already done
        fused = pair_raw.replace("for i in range(n):\n",
                                 "for i in range(n - 1, -1, -1):\n" + _indent(per_i, 4), 1)
        disk_loop, pair = "", _localise(fused)
    else:
        disk_loop, pair = _localise("for i in range(n):\n" + _indent(per_i, 4)), ""
    par_pairs = _localise(_chunked_pairs(pair_raw, per_i), chunked=True) if pair_raw else ""
    bond_raw = "".join(e.code(scene).get("bond_loop", "") for e in effects)
    bond = _localise(bond_raw)
    par_bonds = _localise(_chunked_bonds(bond_raw), chunked=True) if bond_raw else ""
    # with a pair loop the per-disk forces are fused into each chunk's pair loop
    par_disks = "" if pair_raw else _localise(
        "for i in range(pb[c], pb[c + 1]):\n" + _indent(per_i, 4), chunked=True)
    step_begin = _slot(effects, scene, "step_begin", 4)
    post = _slot(effects, scene, "post", 4)
    terrain_offset = _slot(effects, scene, "terrain_offset", 4) or "    return 0.0, 0.0\n"
    rebuild = _rebuild_source(bool(pair_raw), parallel=False)
    rebuild_par = _rebuild_source(bool(pair_raw), parallel=True)
    # the fused kick (second half of the last step + first half of this one), drift,
    # NaN guard and skin check of disk i, shared by the serial and parallel kernels
    kick_drift = (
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
    )
    # the half kick closing every advance, and the sum of the chunks' run accumulators
    last_kick = ("for i in range(n):\n"
                 "    vx[i] += half * fx[i] * inv_m[i]\n"
                 "    vy[i] += half * fy[i] * inv_m[i]\n"
                 + ("    w[i] += half * tq[i] * inv_I[i]\n" if rotates else ""))
    acc_reduce = ("for b in range(nch):\n"
                  "    for q in range(acc.shape[0]):\n"
                  "        acc[q] += lacc[b, q]\n")
    par_args = _PAR_ARGS.replace("\n", "\n                     ")
    serial_names = {k: k for k in SKIN_ACC}
    chunk_names = {k: v[2] for k, v in SKIN_ACC.items()}
    # their start values; in the parallel kernel each chunk's values go to its row of dmc
    # and are combined after the region
    skin_init = "".join(f"{k} = {v[0]}\n" for k, v in SKIN_ACC.items())
    chunk_init = "".join(f"{v[2]} = {v[0]}\n" for v in SKIN_ACC.values())
    chunk_store = "".join(f"dmc[c, {q}] = {v[2]}\n" for q, v in enumerate(SKIN_ACC.values()))
    skin_combine = skin_init + "for c in range(nch):\n" + "".join(
        f"    {k} = {v[1]}({k}, dmc[c, {q}])\n" for q, (k, v) in enumerate(SKIN_ACC.items()))
    # the reduction of the thread buffers into fx (and pf): right after the force regions
    # when a post slot needs the total forces, otherwise deferred into the next step's
    # kick region (one parallel region less per step) and once more before the last kick
    red_kw = dict(tq=PAR_REDUCE_TQ if rotates else "", pf=PAR_REDUCE_PF if lay.pf else "")
    chunk_lo, chunk_hi = "c * n // nch", "(c + 1) * n // nch"
    reduce_chunk = PAR_REDUCE.format(lo=chunk_lo, hi=chunk_hi, **red_kw)
    # the range of disks chunk c wrote to its buffers in this force evaluation: the
    # reactions that spilled beyond its last disk, pb[c + 1] <= j <= sp_hi_
    written = ("wr[c, 0] = pb[c + 1]\n"
               "wr[c, 1] = pb[c + 1] if sp_hi_ == 0 else int(sp_hi_) + 1\n")
    if post.strip():
        reduce_here = ("        for c in prange(nch):\n" + _indent(reduce_chunk, 12))
        reduce_first = reduce_last = ""
    else:
        reduce_here = ""
        reduce_first = _indent(reduce_chunk, 12)
        reduce_last = "    for c in prange(nch):\n" + _indent(reduce_chunk, 8)
    # the bonds of each chunk (bonds are sorted by their first disk)
    bond_split = "    bs = np.searchsorted(bnd_i, pb)\n" if bond_raw else ""

    src = f'''"""Generated by dem.kernel for effects: {", ".join(sorted(names)) or "(none)"}. Do not edit."""
import numpy as np
from numba import njit, prange
from dem.lists_parallel import build_pair_list_parallel, build_wall_list_parallel, even_bounds, kick_bounds, split_cost_parallel, transfer_history_parallel
from dem.neighbours import build_pair_list, build_wall_list, no_pair_list, transfer_history
from dem.spin_barrier import barrier, rendezvous
{imports}
ST_CODE, ST_STEP, ST_PART, ST_REBUILDS, ST_FIRST_FLOOR_STEP, ST_STEPS_DONE, ST_WALL_REBUILDS = range(7)
STATUS_OK, STATUS_NAN, STATUS_OVERLAP = 0, 1, 2
{chr(10).join(consts)}


@njit(cache=True)
def record_floor_contact(m, vx, vy, acc, t):
    fpx = 0.0
    fpy = 0.0
    for q in range(m.shape[0]):
        fpx += m[q] * vx[q]
        fpy += m[q] * vy[q]
    acc[ACC_first_floor_px] = fpx
    acc[ACC_first_floor_py] = fpy
    acc[ACC_first_floor_t] = t


@njit(cache=True)
def terrain_offset(t, shake):
{terrain_offset}

@njit(cache=True)
def compute_forces(n, step, t, dt, x, y, vx, vy, w, fx, fy, tq, r, m, pf,
                   nl_start, nl_j, nl_xi, seg, wl_start, wl_seg, wl_xi,
                   acc, prm, status, shake, max_overlap_frac, bnd_i, bnd_j, bprm, bst):
    """One complete force evaluation at the current positions and velocities."""
{bind}    nb = bnd_i.shape[0]
{terrain_motion}{step_begin}{_indent(disk_loop, 4)}{_indent(pair, 4)}{_indent(bond, 4)}{post}    return 0


@njit(cache=True)
def advance(n_steps, step0, t0, dt, x, y, vx, vy, w, fx, fy, tq, r, m, inv_m, inv_I, mobile, pf,
            nl_start, nl_j, nl_xi, ref_x, ref_y, ref_t, wref_x, wref_y, ref_c, skin,
            seg, wl_start, wl_seg, wl_xi, acc, prm, status, shake, max_overlap_frac,
            bnd_i, bnd_j, bprm, bst):
{bind}    n = x.shape[0]
    nb = bnd_i.shape[0]
    half = 0.5 * dt
    lim = 0.5 * skin
    for it in range(n_steps):
        step = step0 + it + 1
        t = t0 + (it + 1) * dt
        kick = half if it == 0 else dt
{_indent(terrain_motion, 8)}{_indent(skin_init, 8)}        for i in range(n):
{_indent(kick_drift.format(**serial_names), 12)}        # the terrain's displacement since the last wall build counts toward the wall skin
{rebuild}
{_indent(step_begin, 8)}{_indent(disk_loop, 8)}{_indent(pair, 8)}{_indent(bond, 8)}{_indent(post, 8)}        status[ST_STEPS_DONE] = it + 1
        if status[ST_CODE] != STATUS_OK:
            break
{_indent(last_kick, 4)}    return nl_start, nl_j, nl_xi, wl_start, wl_seg, wl_xi


@njit(cache=True, parallel=True)
def advance_parallel({par_args}):
    """``advance`` split into ``nch`` thread chunks (prange): disks, their pairs and their
    bonds by equal shares of the estimated cost (``split_cost``); reactions on another
    chunk's disks go to per-chunk buffers reduced in a fixed order, so a run is
    reproducible for a given ``nch``."""
{bind}    n = x.shape[0]
    nb = bnd_i.shape[0]
    half = 0.5 * dt
    lim = 0.5 * skin
    dmc = np.zeros((nch, {len(SKIN_ACC)}))
    pb = split_cost_parallel(nl_start, nl_j, x, y, r, wl_start, even_bounds(n, nch))
    # wr[c]: the disks chunk c has written to its buffers (none yet: they are empty)
    wr = np.zeros((nch, 2), dtype=np.int64)
{bond_split}    for it in range(n_steps):
        step = step0 + it + 1
        t = t0 + (it + 1) * dt
        kick = half if it == 0 else dt
{_indent(terrain_motion, 8)}        for c in prange(nch):
{_indent(chunk_init, 12)}{reduce_first}            for i in range(c * n // nch, (c + 1) * n // nch):
{_indent(kick_drift.format(**chunk_names), 16)}{_indent(chunk_store, 12)}{_indent(skin_combine, 8)}{rebuild_par}
        if rebuilt:
            pb = split_cost_parallel(nl_start, nl_j, x, y, r, wl_start, pb)
{_indent(bond_split, 8)}{_indent(step_begin, 8)}        # one parallel region: each chunk resets and computes the per-disk forces of its
        # disks, the pairs and then the bonds of those disks (owner computes, see
        # _chunked_pairs and _chunked_bonds: reactions on another chunk's disks go to its
        # private buffer row, which the next reduction empties again)
        for c in prange(nch):
            # (zeroed here: ``lacc[:, :] = 0.0`` would be a parallel region of its own)
            for q in range(lacc.shape[1]):
                lacc[c, q] = 0.0
            hi_ = np.uint64(pb[c + 1])
            sp_hi_ = np.uint64(0)
{_indent(par_disks, 12)}{_indent(par_pairs, 12)}{_indent(par_bonds, 12)}{_indent(written, 12)}{reduce_here}{_indent(acc_reduce, 8)}{_indent(post, 8)}        status[ST_STEPS_DONE] = it + 1
        if status[ST_CODE] != STATUS_OK:
            break
{reduce_last}{_indent(last_kick, 4)}    return nl_start, nl_j, nl_xi, wl_start, wl_seg, wl_xi


@njit(cache=True)
def elastic_energy(x, y, r, m, nl_start, nl_j, nl_xi, seg, wl_start, wl_seg, wl_xi, prm, shake, t,
                   bnd_i, bnd_j, bprm, bst):
    """Energy stored in contact springs (normal + tangential) and intact bonds, J."""
{bind}    e = 0.0
    n = x.shape[0]
    tux, tuy = terrain_offset(t, shake)
{_indent(_elastic_pairs(effects, scene), 4)}{_indent(_elastic_walls(effects, scene), 4)}{_slot(effects, scene, "elastic_bonds", 4)}    return e
'''
    if _team_eligible(step_begin, post):
        team = _team_source(
            bind=bind, terrain_motion=terrain_motion, chunk_init=chunk_init,
            reduce_first=reduce_first, reduce_last=reduce_last,
            kick_drift=kick_drift.format(**chunk_names), chunk_store=chunk_store,
            skin_combine=skin_combine, rebuild=rebuild_par, step_begin=step_begin,
            force_phase="".join(_indent(part, 0) for part in (par_disks, par_pairs, par_bonds,
                                                               written)),
            bond_split=bond_split, n_skin=len(SKIN_ACC), acc_reduce=acc_reduce,
            last_kick=last_kick)
        cut = src.index("@njit(cache=True)\ndef elastic_energy")
        src = src[:cut] + team + src[cut:]
    a = src.index("def advance_parallel(")
    b = src.index("@njit(cache=True)\ndef elastic_energy")
    src = src[:a] + _unsigned_disk_loops(src[a:b]) + src[b:]
    return src, lay


def _elastic_pairs(effects: list[Any], scene: Any) -> str:
    frag = "".join(e.code(scene).get("elastic_pair", "") for e in effects)
    if not frag.strip():
        return ""
    return (
        "for i in range(n):\n"
        "    for k in range(np.uint64(nl_start[i]), np.uint64(nl_start[i + 1])):\n"
        "        j = np.uint64(nl_j[k])\n"
        "        dx = x[i] - x[j]\n        dy = y[i] - y[j]\n"
        "        rs = r[i] + r[j]\n"
        "        dsq = dx * dx + dy * dy\n"
        "        if dsq < rs * rs:\n"
        "            delta = rs - np.sqrt(dsq)\n"
        "            meff = m[i] * m[j] / (m[i] + m[j])\n"
        + _indent(frag, 12)
    )


def _elastic_walls(effects: list[Any], scene: Any) -> str:
    frag = "".join(e.code(scene).get("elastic_wall", "") for e in effects)
    if not frag.strip():
        return ""
    return (
        "for i in range(n):\n"
        "    px_ = x[i] - tux\n    py_ = y[i] - tuy\n"
        "    for kk in range(wl_start[i], wl_start[i + 1]):\n"
        "        s = wl_seg[kk]\n"
        "        ex = px_ - seg[s, SEG_x0]\n        ey = py_ - seg[s, SEG_y0]\n"
        "        lam = min(max(ex * seg[s, SEG_ux] + ey * seg[s, SEG_uy], 0.0), seg[s, SEG_length])\n"
        "        dx = px_ - (seg[s, SEG_x0] + lam * seg[s, SEG_ux])\n"
        "        dy = py_ - (seg[s, SEG_y0] + lam * seg[s, SEG_uy])\n"
        "        dsq = dx * dx + dy * dy\n"
        "        if dsq < r[i] * r[i] and dsq > 0.0:\n"
        "            delta = r[i] - np.sqrt(dsq)\n"
        + _indent(frag, 12)
    )


_LOADED: dict[str, Any] = {}
_IMPORT = re.compile(r"^from (dem[.\w]*) import ", re.M)


@functools.cache
def _module_hash(mod: str) -> str:
    """Hash of a module's source file, read once per process (the imported module, which
    the kernel uses, does not change while the process runs)."""
    spec = importlib.util.find_spec(mod)
    origin = spec.origin if spec is not None else None
    text = Path(origin).read_bytes() if origin else b""
    return hashlib.sha256(text).hexdigest()[:16]


def _dependency_stamp(src: str) -> str:
    """A trailing comment with the hashes of the rockboost modules the kernel imports.

    Numba's cache checks only the kernel file itself, not the ``@njit`` functions it
    calls from other modules (``dem.neighbours`` ...): with their source in the kernel's
    text (and so in its file name), a change there compiles a new kernel instead of
    loading one linked against the old functions.
    """
    parts = [f"# {mod} {_module_hash(mod)}\n" for mod in sorted(set(_IMPORT.findall(src)))]
    return "\n# source of the imported modules (see dem.kernel._dependency_stamp):\n" + "".join(parts)


def build_kernel(effects: list[Any], scene: Any) -> tuple[Any, KernelLayout, str]:
    """Generate (or reuse) the kernel module for ``effects``.

    Returns the imported module (with ``advance``, ``compute_forces``,
    ``elastic_energy``), its layout and the path of the generated source.

    Examples
    --------
    >>> import dem
    >>> from dem.kernel import build_kernel
    >>> scene = dem.load_scene("free_fall")
    >>> mod, layout, path = build_kernel(scene.effect_list(), scene)
    >>> hasattr(mod, "advance"), "friction" in open(path).read()
    (True, False)
    """
    src, lay = generate_source(effects, scene)
    src += _dependency_stamp(src)
    digest = hashlib.sha256(src.encode()).hexdigest()[:16]
    modname = f"rockboost_kernel_{digest}"
    path = _cache_dir() / f"{modname}.py"
    if modname in _LOADED:
        # the file it was imported from (the cache directory may have changed since)
        return _LOADED[modname], lay, str(_LOADED[modname].__file__)
    if not path.exists() or path.read_text() != src:
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(src)
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(modname, path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[modname] = mod
    spec.loader.exec_module(mod)
    _LOADED[modname] = mod
    return mod, lay, str(path)
