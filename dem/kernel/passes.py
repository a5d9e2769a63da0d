"""The rewrites that turn the serial loops' source into the other kernels' source.

Each pass is a named ``str -> str`` function; :data:`PASSES` lists them in the one order
in which they are applied, and :func:`apply_passes` applies any of them in that order,
so a kernel's source is its templates with named passes applied, never an ad-hoc edit.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from typing import NamedTuple

from dem.kernel.layout import MOTION_COLUMNS

# ---------------------------------------------------------------- neighbour rebuilds
#: the serial list builds and history transfers and the functions of the threads'
#: rebuild (:mod:`dem.lists_parallel`), which return the same lists
_PARALLEL_CALLS = {
    "build_wall_list(x - tdx, y - tdy, r, skin, seg)":
        "build_wall_list_parallel(x - tdx, y - tdy, r, skin, seg, pb)",
    "transfer_history(wl_start, wl_seg, wl_xi, new_ws, new_wseg)":
        "transfer_history_parallel(wl_start, wl_seg, wl_xi, new_ws, new_wseg, pb)",
    "transfer_history(nl_start, nl_j, nl_xi, new_start, new_j)":
        "transfer_history_parallel(nl_start, nl_j, nl_xi, new_start, new_j, pb)",
}
_PAIR_BUILD = "build_pair_list(x, y, r, skin)"


def _swap(src: str, old: str, new: str) -> str:
    if old not in src:
        raise RuntimeError(f"the rebuild source no longer contains {old!r}")
    return src.replace(old, new)


def without_pair_list(src: str) -> str:
    """The rebuild of a kernel that reads no pair list (no disk–disk contact): the empty
    list of ``no_pair_list``; the skin check and the bookkeeping stay the same.

    Examples
    --------
    >>> without_pair_list("a, b = build_pair_list(x, y, r, skin)")
    'a, b = no_pair_list(x, y, r, skin)'
    """
    return _swap(src, _PAIR_BUILD, "no_pair_list(x, y, r, skin)")


def parallel_list_builds(src: str) -> str:
    """The rebuild of the 2-thread kernels: the lists built and the histories carried
    over by the threads on the current chunk split ``pb``, each thread the rows it reads
    in the next force phases (:mod:`dem.lists_parallel`; the same lists).

    Examples
    --------
    >>> parallel_list_builds(
    ...     "a = build_wall_list(x - tdx, y - tdy, r, skin, seg)\\n"
    ...     "b = transfer_history(wl_start, wl_seg, wl_xi, new_ws, new_wseg)\\n"
    ...     "c = transfer_history(nl_start, nl_j, nl_xi, new_start, new_j)\\n"
    ...     "d = build_pair_list(x, y, r, skin)").split("\\n")[-1]
    'd = build_pair_list_parallel(x, y, r, skin, pb)'
    """
    for old, new in _PARALLEL_CALLS.items():
        src = _swap(src, old, new)
    # without disk contact there is no pair build (``without_pair_list`` ran first)
    return src.replace(_PAIR_BUILD, "build_pair_list_parallel(x, y, r, skin, pb)")


# ---------------------------------------------------------------- thread chunks
#: a serial loop's first line -> the same loop over thread chunk ``c``'s share: its disks
#: ``pb[c] <= i < pb[c + 1]`` (descending where the serial loop descends) and the bonds
#: ``bs[c] <= b < bs[c + 1]`` whose first disk it owns (bonds are sorted by ``i``)
_CHUNK_HEADERS = {
    "for i in range(n):": "for i in range(pb[c], pb[c + 1]):",
    "for i in range(n - 1, -1, -1):": "for i in range(pb[c + 1] - 1, pb[c] - 1, -1):",
    "for b in range(nb):": "for b in range(bs[c], bs[c + 1]):",
}


def chunk_loops(src: str) -> str:
    """A serial loop (its first line one of :data:`_CHUNK_HEADERS`) over thread chunk
    ``c``'s disks or bonds only: the owner-computes split of the 2-thread kernels.

    Chunk ``c`` owns the disks ``pb[c] <= i < pb[c + 1]`` (equal shares of the estimated
    cost, :func:`dem.neighbours.split_cost`); walking them as the serial kernel does, it
    computes their per-disk forces, their pairs ``(i, j > i)`` and the bonds of its disks.

    Examples
    --------
    >>> chunk_loops("for i in range(n):\\n    fx[i] = 0.0\\n")
    'for i in range(pb[c], pb[c + 1]):\\n    fx[i] = 0.0\\n'
    """
    head, sep, body = src.partition("\n")
    if head not in _CHUNK_HEADERS:
        raise ValueError(f"chunk_loops: {head!r} is not a loop over all disks or bonds "
                         f"(valid: {', '.join(map(repr, _CHUNK_HEADERS))})")
    return _CHUNK_HEADERS[head] + sep + body


_J_WRITE = re.compile(r"^( *)(fx|fy|tq|pf)\[j(, \w+)?\] ([-+]=) (.*)$", re.M)


def split_j_writes(src: str) -> str:
    """Reactions on ``j`` go to ``fx[j]`` ... when chunk ``c`` owns ``j`` (``j < hi_``) —
    no other thread touches it — else to its private buffer row ``fxb[c, j]`` ...,
    recording the highest such ``j`` in ``spill_hi_``; consecutive reactions (fx, fy, tq,
    ...) share one branch.  The buffers are added in a fixed order afterwards
    (:data:`dem.kernel.snippets.PAR_REDUCE`), so results do not depend on timing.

    Examples
    --------
    >>> print(split_j_writes("fx[j] -= a\\nfy[j] -= b"))
    if j < hi_:
        fx[j] -= a
        fy[j] -= b
    else:
        fxb[c, j] -= a
        fyb[c, j] -= b
        if j > spill_hi_:
            spill_hi_ = j
    """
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
        out += [f"{ind}    {m.group(2)}[j{m.group(3) or ''}] {m.group(4)} {m.group(5)}"
                for m in run]
        out.append(f"{ind}else:")
        out += [f"{ind}    {m.group(2)}b[c, j{m.group(3) or ''}] {m.group(4)} {m.group(5)}"
                for m in run]
        out.append(f"{ind}    if j > spill_hi_:")
        out.append(f"{ind}        spill_hi_ = j")
    return "\n".join(out)


# ---------------------------------------------------------------- run accumulators
_ACC_INC = re.compile(r"acc\[ACC_(\w+)\] ([+-])=")


def _localise(src: str, target: str) -> str:
    names = sorted({name for name, _ in _ACC_INC.findall(src)})
    if not names:
        return src
    body = _ACC_INC.sub(lambda mt: f"la_{mt.group(1)} {mt.group(2)}=", src)
    head = "".join(f"la_{k} = 0.0\n" for k in names)
    tail = "".join(f"{target.format(k=k)} += la_{k}\n" for k in names)
    return head + body + tail


def localise_acc(src: str) -> str:
    """A loop's ``acc[ACC_x] += ...`` (or ``-=``) summed in a local scalar, added to
    ``acc`` after the loop.

    Array elements written in a hot loop are reloaded and stored at every iteration
    (the compiler cannot rule out aliasing); a local scalar stays in a register.

    Examples
    --------
    >>> print(localise_acc("for i in range(n):\\n    acc[ACC_e] += v[i]\\n"), end="")
    la_e = 0.0
    for i in range(n):
        la_e += v[i]
    acc[ACC_e] += la_e
    """
    return _localise(src, "acc[ACC_{k}]")


def localise_acc_chunked(src: str) -> str:
    """:func:`localise_acc` for thread chunk ``c``: the partial sum goes to its row
    ``lacc[c, ACC_x]``, summed in a fixed order afterwards (results do not depend on
    timing).

    Examples
    --------
    >>> localise_acc_chunked("acc[ACC_e] -= 1.0\\n").splitlines()[-1]
    'lacc[c, ACC_e] += la_e'
    """
    return _localise(src, "lacc[c, ACC_{k}]")


# ---------------------------------------------------------------- team kernel
def team_combine_index(src: str) -> str:
    """The combination of the chunks' skin accumulators inside a team thread, where
    ``c`` is the thread's own chunk: the loop over the chunks gets its own index ``b_``.

    Examples
    --------
    >>> team_combine_index("for c in range(nch):\\n    d = max(d, skin_rows[c, 0])")
    'for b_ in range(nch):\\n    d = max(d, skin_rows[b_, 0])'
    """
    return src.replace("for c in range(nch):", "for b_ in range(nch):").replace(
        "skin_rows[c, ", "skin_rows[b_, ")


def team_kick_range(src: str) -> str:
    """The buffer reduction of a team thread over its kick range ``kb[c] <= i < kb[c + 1]``
    instead of the regions kernel's equal counts (:func:`dem.lists_parallel.kick_bounds`).

    Examples
    --------
    >>> team_kick_range("range(max(w, c * n // nch), min(v, (c + 1) * n // nch))")
    'range(max(w, kb[c]), min(v, kb[c + 1]))'
    """
    return src.replace("c * n // nch", "kb[c]").replace("(c + 1) * n // nch", "kb[c + 1]")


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
    (``docs/performance.md``). With the written values in one block the two
    ranges meet in one place; the read-only arrays (``r``, ``m``, ``inv_m`` ...) stay
    separate, which keeps the force phase's gathers dense.

    Examples
    --------
    >>> motion_block_indexing("vx[i] += kick * fx[i] * inv_m[i]")
    'mblock_[i, MB_vx] += kick * mblock_[i, MB_fx] * inv_m[i]'
    """
    return block_indexing(src, MOTION_COLUMNS, "mblock_", "MB_{name}")


# ---------------------------------------------------------------- threaded kernels
_DISK_LOOP = re.compile(r"^( *)for i in range\((.*)\):\n", re.M)


def unsigned_disk_loops(src: str) -> str:
    """Loops over disks with an unsigned index ``i`` (``i_`` the signed loop counter).

    A chunk's bounds (``pb[c]``, ``c * n // nch``) are not known to be non-negative, so
    with a signed ``i`` Numba keeps the negative-index wraparound on every ``x[i]``,
    ``vx[i]``, ``m[i]`` ... (several per contact); unsigned, they are plain loads.
    Measured on bench_kink, N = 1e4, one thread running both chunks: the chunked step
    went from 1.36x to 1.09x the serial one.

    Examples
    --------
    >>> print(unsigned_disk_loops("for i in range(pb[c], pb[c + 1]):\\n    s = a[i + 1]\\n"))
    for i_ in range(pb[c], pb[c + 1]):
        i = np.uint64(i_)
        s = a[i_ + 1]
    <BLANKLINE>
    """
    src = _DISK_LOOP.sub(lambda mt: f"{mt.group(1)}for i_ in range({mt.group(2)}):\n"
                                    f"{mt.group(1)}    i = np.uint64(i_)\n", src)
    return src.replace("[i + 1]", "[i_ + 1]").replace("if i < pb[", "if i_ < pb[")


# ---------------------------------------------------------------- the order
class Pass(NamedTuple):
    """A named rewrite of kernel source."""

    name: str
    apply: Callable[[str], str]


#: every rewrite, in the order in which they apply: the rebuild's variants, then the
#: thread chunks' loops (their headers, the reactions on other chunks' disks, then the
#: run accumulators, which must see the final loop), the team threads' edits, and
#: last the passes over whole kernels (the motion block, then the unsigned disk index)
PASSES: tuple[Pass, ...] = (
    Pass("without_pair_list", without_pair_list),
    Pass("parallel_list_builds", parallel_list_builds),
    Pass("chunk_loops", chunk_loops),
    Pass("split_j_writes", split_j_writes),
    Pass("localise_acc", localise_acc),
    Pass("localise_acc_chunked", localise_acc_chunked),
    Pass("team_combine_index", team_combine_index),
    Pass("team_kick_range", team_kick_range),
    Pass("motion_block_indexing", motion_block_indexing),
    Pass("unsigned_disk_loops", unsigned_disk_loops),
)


def apply_passes(src: str, names: Iterable[str]) -> str:
    """``src`` rewritten by the passes ``names``, in the order of :data:`PASSES` (not
    the order given).

    Examples
    --------
    >>> apply_passes("for i in range(n):\\n    acc[ACC_e] += 1.0\\n",
    ...              ["localise_acc_chunked", "chunk_loops"]).splitlines()[1]
    'for i in range(pb[c], pb[c + 1]):'
    """
    wanted = set(names)
    unknown = wanted - {p.name for p in PASSES}
    if unknown:
        raise ValueError(f"unknown kernel passes {sorted(unknown)}; valid: "
                         f"{', '.join(p.name for p in PASSES)}")
    for p in PASSES:
        if p.name in wanted:
            src = p.apply(src)
    return src
