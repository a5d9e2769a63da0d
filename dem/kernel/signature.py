"""The arguments of the generated kernel functions, declared once.

Every signature and every call between the generated functions is written from these
tuples (:func:`def_line`, :func:`call_args`), so that no two can drift apart.
"""

from __future__ import annotations

import textwrap

#: the arguments of the serial stepping kernel ``advance``, in order
ADVANCE_ARGS = (
    "n_steps", "step0", "t0", "dt", "x", "y", "vx", "vy", "w", "fx", "fy", "tq", "r", "m",
    "inv_m", "inv_I", "mobile", "pf", "nl_start", "nl_j", "nl_xi", "ref_x", "ref_y",
    "ref_t", "wref_x", "wref_y", "ref_c", "skin", "seg", "wl_start", "wl_seg", "wl_xi",
    "acc", "prm", "status", "shake", "max_overlap_frac", "bnd_i", "bnd_j", "bprm", "bst",
)
#: what the 2-thread kernels take after :data:`ADVANCE_ARGS`: the thread count and the
#: per-chunk buffers (forces, torques, scratch fields, run accumulators)
CHUNK_ARGS = ("nch", "fxb", "fyb", "tqb", "pfb", "lacc")
#: the arguments of ``advance_parallel``; ``advance_team`` and ``team_chunk`` take them
#: after their own
PARALLEL_ARGS = ADVANCE_ARGS + CHUNK_ARGS
#: ``advance_team``'s own arguments: the spin barrier, the error votes, the control
#: slots and the motion block
TEAM_ARGS = ("bar", "votes", "ctl", "mblock_")
#: ``team_chunk``'s own arguments (``bs``, the chunks' bond ranges, follows with bonds)
TEAM_CHUNK_ARGS = ("c", "first", "it0", "pending", "bar", "votes", "ctl", "mblock_", "skin_rows",
                   "pb", "kb", "spill")
#: the arguments of the single force evaluation ``compute_forces``
FORCES_ARGS = (
    "n", "step", "t", "dt", "x", "y", "vx", "vy", "w", "fx", "fy", "tq", "r", "m", "pf",
    "nl_start", "nl_j", "nl_xi", "seg", "wl_start", "wl_seg", "wl_xi", "acc", "prm",
    "status", "shake", "max_overlap_frac", "bnd_i", "bnd_j", "bprm", "bst",
)
#: the arguments of ``elastic_energy``
ENERGY_ARGS = (
    "x", "y", "r", "m", "nl_start", "nl_j", "nl_xi", "seg", "wl_start", "wl_seg", "wl_xi",
    "prm", "shake", "t", "bnd_i", "bnd_j", "bprm", "bst",
)


def def_line(name: str, args: tuple[str, ...]) -> str:
    """``def name(args):`` wrapped at 100 columns under its opening parenthesis.

    Examples
    --------
    >>> def_line("f", ("a", "b"))
    'def f(a, b):\\n'
    """
    head = f"def {name}("
    lines = textwrap.wrap(", ".join(args) + "):", width=100 - len(head),
                          break_long_words=False, break_on_hyphens=False)
    return head + ("\n" + " " * len(head)).join(lines) + "\n"


def call_args(args: tuple[str, ...], indent: int, **rename: str) -> str:
    """``args`` as the argument list of a call, lines continued at ``indent`` columns;
    ``rename`` passes another name in the place of an argument.

    Examples
    --------
    >>> call_args(("c", "it0", "x"), 4, it0="it")
    'c, it, x'
    """
    text = ", ".join(rename.get(a, a) for a in args)
    return ("\n" + " " * indent).join(textwrap.wrap(text, width=100 - indent,
                                                    break_long_words=False))
