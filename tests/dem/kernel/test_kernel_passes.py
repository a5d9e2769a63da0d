"""The kernel's rewrite passes (:mod:`dem.kernel.passes`), each on a small input, their
order, and the declarations the generated source is written from."""

from __future__ import annotations

import pytest

import dem
from dem.kernel import generate_source
from dem.kernel import passes as P
from dem.kernel.signature import ADVANCE_ARGS, PARALLEL_ARGS, call_args, def_line
from dem.kernel.snippets import REBUILD_SRC

LOOP = (
    "for i in range(n - 1, -1, -1):\n"
    "    for k in range(a, b):\n"
    "        fx[j] -= fxp\n"
    "        tq[j] -= r[j] * ft\n"
    "        acc[ACC_e] += 2.0\n"
    "    fx[i] += fxi\n"
)


def test_pass_order():
    assert [p.name for p in P.PASSES] == [
        "without_pair_list", "parallel_list_builds", "chunk_loops", "split_j_writes",
        "localise_acc", "localise_acc_chunked", "team_combine_index", "team_kick_range",
        "motion_block_indexing", "unsigned_disk_loops",
    ]
    # every pass is a function of a module-level name, documented with an example
    for p in P.PASSES:
        assert getattr(P, p.name) is p.apply
        assert ">>>" in (p.apply.__doc__ or "")


def test_apply_passes_runs_in_list_order_and_rejects_unknown_names():
    a = P.apply_passes(LOOP, ["localise_acc_chunked", "split_j_writes", "chunk_loops"])
    b = P.localise_acc_chunked(P.split_j_writes(P.chunk_loops(LOOP)))
    assert a == b
    with pytest.raises(ValueError, match="unknown kernel passes"):
        P.apply_passes(LOOP, ["no_such_pass"])


def test_rebuild_passes():
    src = P.without_pair_list(REBUILD_SRC)
    assert "no_pair_list(x, y, r, skin)" in src and "build_pair_list(" not in src
    par = P.parallel_list_builds(REBUILD_SRC)
    assert "build_pair_list_parallel(x, y, r, skin, pb)" in par
    assert "build_wall_list_parallel(x - tdx, y - tdy, r, skin, seg, pb)" in par
    assert par.count("transfer_history_parallel(") == 2
    assert "transfer_history(" not in par
    # without disk contact the threads' rebuild keeps the empty pair list
    both = P.apply_passes(REBUILD_SRC, ["parallel_list_builds", "without_pair_list"])
    assert "no_pair_list(x, y, r, skin)" in both and "build_pair_list" not in both
    with pytest.raises(RuntimeError, match="no longer contains"):
        P.parallel_list_builds("nothing to rewrite")


def test_chunk_loops_rewrites_only_the_loop_header():
    out = P.chunk_loops(LOOP)
    assert out.splitlines()[0] == "for i in range(pb[c + 1] - 1, pb[c] - 1, -1):"
    assert out.splitlines()[1:] == LOOP.splitlines()[1:]
    assert P.chunk_loops("for b in range(nb):\n    x = 1\n").startswith(
        "for b in range(bs[c], bs[c + 1]):\n")
    with pytest.raises(ValueError, match="not a loop over all disks or bonds"):
        P.chunk_loops("for q in range(3):\n    pass\n")


def test_split_j_writes_branches_on_the_owner():
    out = P.split_j_writes(LOOP).splitlines()
    k = out.index("        if j < hi_:")
    assert out[k + 1:k + 3] == ["            fx[j] -= fxp", "            tq[j] -= r[j] * ft"]
    assert out[k + 3] == "        else:"
    assert out[k + 4:k + 6] == ["            fxb[c, j] -= fxp",
                                "            tqb[c, j] -= r[j] * ft"]
    assert out[k + 6:k + 8] == ["            if j > spill_hi_:", "                spill_hi_ = j"]
    assert "    fx[i] += fxi" in out  # writes on i are the chunk's own


def test_localise_passes():
    serial = P.localise_acc(LOOP)
    assert serial.startswith("la_e = 0.0\n") and serial.endswith("acc[ACC_e] += la_e\n")
    assert "        la_e += 2.0\n" in serial and "acc[ACC_e] += 2.0" not in serial
    chunked = P.localise_acc_chunked(LOOP)
    assert chunked.endswith("lacc[c, ACC_e] += la_e\n")
    assert P.localise_acc("x = 1\n") == "x = 1\n"   # nothing to localise


def test_team_passes():
    assert P.team_combine_index("for c in range(nch):\n    a = max(a, skin_rows[c, 1])\n") == (
        "for b_ in range(nch):\n    a = max(a, skin_rows[b_, 1])\n")
    assert P.team_kick_range("max(spill[b, 0], c * n // nch), min(spill[b, 1], (c + 1) * n // nch)"
                             ) == "max(spill[b, 0], kb[c]), min(spill[b, 1], kb[c + 1])"
    assert P.motion_block_indexing("x[i] = x[i] + dt * vx[i]; r[i]; tq[j]; x[nl_j[k]]") == (
        "mblock_[i, MB_x] = mblock_[i, MB_x] + dt * mblock_[i, MB_vx]; r[i]; "
        "mblock_[j, MB_tq]; x[nl_j[k]]")


def test_unsigned_disk_loops():
    src = "    for i in range(pb[c], pb[c + 1]):\n        k = a[i + 1]\n        if i < pb[1]:\n"
    out = P.unsigned_disk_loops(src)
    assert out == ("    for i_ in range(pb[c], pb[c + 1]):\n        i = np.uint64(i_)\n"
                   "        k = a[i_ + 1]\n        if i_ < pb[1]:\n")


def test_signatures_come_from_the_declarations():
    scene = dem.load_scene("bench_kink")
    src, lay = generate_source(scene.effect_list(), scene)
    assert def_line("advance", ADVANCE_ARGS) in src
    assert def_line("advance_parallel", PARALLEL_ARGS) in src
    assert "def advance_team(bar, votes, ctl, mblock_, n_steps," in src
    # the team threads get exactly advance_team's arguments after their own
    assert "team_chunk(" + call_args(("c", "first", "it0"), 0, it0="it") in src
    # every constant of the layout is declared once in the source
    for name, value in lay.constants().items():
        assert src.count(f"\n{name} = ") == 1 and f"\n{name} = {value}\n" in src
    compile(src, "kernel", "exec")
