"""A team step with one barrier instead of two (bench_kink, 2 threads), against the team
kernel as it is: what removing the second barrier is worth once the data it protects are
dealt with some other way.

The team kernel (``dem.kernel``, ``advance_team``) meets at two spin barriers per step:
after the kick-drift (the force phase reads the other chunk's new positions) and after the
force phase (the next kick needs the reactions chunk 0 wrote into ``fxb[0]`` for chunk 1's
disks, and every thread must see the error votes). This script patches the generated
source into a variant with one barrier per step, after the kick-drift (session 11):

- **mirrored cross pairs**: chunk 1 computes the pairs of chunk 0's rows whose partner is
  one of its disks a second time, with its own copy of their history (``xm``, taken from
  ``nl_xi`` at each region entry), and adds their reactions into ``fxb[0]`` itself, in
  chunk 0's order. Chunk 0 no longer writes ``fxb``. No thread then needs the other's
  force phase before its next kick;
- **parity ghosts**: after its kick each chunk copies the rows the other chunk reads (its
  boundary rows) into ``gh[step & 1]``, which the other reads in its force phase, so that
  a thread's next kick cannot overwrite what the other is still reading;
- the skin partials (``dmc2``), the accumulators (``lacc2``) and the error votes are kept
  by step parity, ``ref_c`` is kept by each thread, and the kick split is the force split
  (with one barrier only the sum of a thread's kick and forces has to balance);
  ``--shifts`` moves the split that fraction of the way to equal counts.

Every addition is the one the team kernel makes, in the same order, so with no shift the
final states are bit for bit those of the kernel as it is: the script checks it. Timing
only: the error stop comes one kick-drift later, and the first-floor-contact record reads
velocities the other thread may be updating (its ``acc`` slots can differ; the
printout says whether they do).

All variants (and the serial kernel, for the speed-up) run in interleaved rounds of
``--steps`` steps with the order rotated (``profile_team_phases.interleaved_rounds``), two
copies of the kernel as it is as a control.

Usage::

    python benchmarks/bench_one_barrier.py [--n 1080] [--rounds 30] [--steps 1000] [--shifts 0]
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import profile_team_phases as ptp  # noqa: E402

_HELPERS = '''
@njit
def cross_data(nl_start, nl_j, pb):
    """Chunk 0's list entries whose partner is in chunk 1, in chunk 0's order (rows
    descending), their rows, and the ranges of boundary rows: [g0lo, pb[1]) read by
    chunk 1, [pb[1], g1hi) read by chunk 0."""
    p1 = pb[1]
    cnt = 0
    for i in range(p1 - 1, -1, -1):
        for k in range(nl_start[i], nl_start[i + 1]):
            if nl_j[k] >= p1:
                cnt += 1
    xk = np.empty(cnt, dtype=np.int64)
    xr = np.empty(cnt, dtype=np.int64)
    q = 0
    g0lo = p1
    g1hi = p1
    for i in range(p1 - 1, -1, -1):
        for k in range(nl_start[i], nl_start[i + 1]):
            j = nl_j[k]
            if j >= p1:
                xk[q] = k
                xr[q] = i
                q += 1
                g0lo = min(g0lo, i)
                g1hi = max(g1hi, j + 1)
    return xk, xr, g0lo, g1hi

'''

_PUBLISH = ("for i_ in range(glo, ghi):\n"
            "    gh[p_, i_, 0] = mblock_[i_, MB_x]\n    gh[p_, i_, 1] = mblock_[i_, MB_y]\n"
            "    gh[p_, i_, 2] = mblock_[i_, MB_vx]\n    gh[p_, i_, 3] = mblock_[i_, MB_vy]\n"
            "    gh[p_, i_, 4] = mblock_[i_, MB_w]\n")
_EXTRA = "gh, lacc2, dmc2, xk, xr, xm, g0lo, g1hi"
_TC = "team_chunk"


def _ind(src: str, n: int) -> str:
    return "".join(" " * n + ln if ln.strip() else ln for ln in src.splitlines(True))


def _team_chunk(tc: str) -> str:
    rx = ptp.replace_exactly
    tail = "bnd_i, bnd_j, bprm, bst, nch, fxb, fyb, tqb, pfb, lacc"
    tc = rx(tc, tail + "):", f"{tail}, {_EXTRA}):", 1, _TC)
    tc = rx(tc, "                ddx -= ref_c[0]\n                ddy -= ref_c[1]\n",
            "                ddx -= rc0_\n                ddy -= rc1_\n", 1, _TC)
    tc = rx(tc, "            if c == 0:\n                ref_c[0] = 0.5 * (bx0 + bx1)\n"
                "                ref_c[1] = 0.5 * (by0 + by1)\n",
            "            rc0_ = 0.5 * (bx0 + bx1)\n            rc1_ = 0.5 * (by0 + by1)\n"
            "            if c == 0:\n                ref_c[0] = rc0_\n                ref_c[1] = rc1_\n",
            1, _TC)
    tc = rx(tc, "    gen = 0\n    it = it0\n",
            "    gen = 0\n    it = it0\n    have_prev = False\n    rc0_ = ref_c[0]\n"
            "    rc1_ = ref_c[1]\n    glo = g0lo if c == 0 else pb[1]\n"
            "    ghi = pb[1] if c == 0 else g1hi\n", 1, _TC)
    tc = rx(tc, "        if pending:\n            pending = False\n",
            "        p_ = it & 1\n        if pending:\n            pending = False\n"
            + _ind(_PUBLISH, 12) + "            gen = barrier(bar, nch, gen)\n", 1, _TC)
    dmc = "".join(f"            dmc[c, {q}] = {v}\n"
                  for q, v in enumerate(("dm_", "dw_", "b0_", "b1_", "b2_", "b3_")))
    tc = rx(tc, dmc + "            gen = barrier(bar, nch, gen)\n",
            _ind(_PUBLISH, 12) + dmc.replace("dmc[c, ", "dmc2[p_, c, ")
            + "            votes[p_, c] = 1 if status[ST_CODE] != STATUS_OK else 0\n"
            "            gen = barrier(bar, nch, gen)\n"
            "            err = False\n            for b in range(nch):\n"
            "                if votes[p_, b] != 0:\n                    err = True\n"
            "            if err:\n                break\n"
            "            if c == 0 and have_prev:\n"
            "                acc[ACC_wall_fx] = 0.0\n                acc[ACC_wall_fy] = 0.0\n"
            "                for b in range(nch):\n                    for q in range(acc.shape[0]):\n"
            "                        acc[q] += lacc2[1 - p_, b, q]\n"
            "            have_prev = False\n", 1, _TC)
    tc = rx(tc, "dmc[b_, ", "dmc2[p_, b_, ", 6, _TC)
    tc = rx(tc, "        if c == 0:\n            # -- terrain\n            acc[ACC_wall_fx] = 0.0\n"
                "            acc[ACC_wall_fy] = 0.0\n", "", 1, _TC)
    a = tc.index("            for k in range(np.uint64(nl_start[i]), np.uint64(nl_start[i_ + 1])):\n")
    b = tc.index("            mblock_[i, MB_fx] += fxi\n")
    pair = tc[a:b]
    spill = ("                        fxb[c, j] -= fxp\n                        fyb[c, j] -= fyp\n"
             "                        tqb[c, j] -= r[j] * ft\n                        if j > sp_hi_:\n"
             "                            sp_hi_ = j\n")
    # chunk 0's own pass: the partner's values from the ghost when it is chunk 1's
    own = rx(pair, "                j = np.uint64(nl_j[k])\n                dx = xi_ - mblock_[j, MB_x]\n"
                   "                dy = yi_ - mblock_[j, MB_y]\n",
             "                j = np.uint64(nl_j[k])\n                if j < hi_:\n"
             + "".join(f"                    {v}j_ = mblock_[j, MB_{v}]\n"
                       for v in ("x", "y", "vx", "vy", "w"))
             + "                else:\n"
             + "".join(f"                    {v}j_ = gh[p_, j, {q}]\n"
                       for q, v in enumerate(("x", "y", "vx", "vy", "w")))
             + "                dx = xi_ - xj_\n                dy = yi_ - yj_\n", 1, _TC)
    own = re.sub(r"(?<!= )mblock_\[j, MB_(vx|vy|w)\]", r"\1j_", own)
    own = rx(own, spill, "                        pass\n", 1, _TC)
    # chunk 1's mirror pass over chunk 0's cross entries: same arithmetic, own history copy,
    # reactions into fxb[0] in chunk 0's order, no energy (chunk 0 counts it)
    mir = rx(pair, "            for k in range(np.uint64(nl_start[i]), np.uint64(nl_start[i_ + 1])):\n"
                   "                j = np.uint64(nl_j[k])\n",
             "            for q_ in range(xk.shape[0]):\n                k = np.uint64(xk[q_])\n"
             "                i = np.uint64(xr[q_])\n                j = np.uint64(nl_j[k])\n"
             "                xi_ = gh[p_, i, 0]\n                yi_ = gh[p_, i, 1]\n"
             "                ri_ = r[i]\n", 1, _TC)
    for q, v in ((2, "vx"), (3, "vy"), (4, "w")):
        mir = mir.replace(f"mblock_[i, MB_{v}]", f"gh[p_, i, {q}]")
    mir = mir.replace("nl_xi[k, ", "xm[q_, ")
    mir = re.sub(r"\bla_e_(damp|fric)\b", "mirror_energy_", mir)
    mir = rx(mir, "                    fxi += fxp\n                    fyi += fyp\n"
                  "                    tqi -= ri_ * ft\n", "", 1, _TC)
    mir = rx(mir, "                    if j < hi_:\n                        mblock_[j, MB_fx] -= fxp\n"
                  "                        mblock_[j, MB_fy] -= fyp\n"
                  "                        mblock_[j, MB_tq] -= r[j] * ft\n                    else:\n"
             + spill, "                    fxb[0, j] -= fxp\n                    fyb[0, j] -= fyp\n"
                      "                    tqb[0, j] -= r[j] * ft\n", 1, _TC)
    if "mblock_[i," in mir:
        raise RuntimeError("the mirror pass still reads chunk 0's rows directly: update")
    tc = tc[:a] + own + tc[b:]
    rows = ("        for i_ in range(pb[c + 1] - 1, pb[c] - 1, -1):\n            i = np.uint64(i_)\n"
            "            mblock_[i, MB_fx] = 0.0\n")
    tc = rx(tc, rows, "        mirror_energy_ = 0.0\n        if c == 1:\n" + mir + rows, 1, _TC)
    tc = rx(tc, "        for q in range(lacc.shape[1]):\n            lacc[c, q] = 0.0\n",
            "        for q in range(lacc2.shape[2]):\n            lacc2[p_, c, q] = 0.0\n", 1, _TC)
    tc = tc.replace("        lacc[c, ACC_", "        lacc2[p_, c, ACC_")
    tc = rx(tc, "        wr[c, 0] = pb[c + 1]\n"
                "        wr[c, 1] = pb[c + 1] if sp_hi_ == 0 else int(sp_hi_) + 1\n", "", 1, _TC)
    s0 = tc.index("        votes[gen & 1, c] = 1 if status[ST_CODE] != STATUS_OK else 0\n")
    end = "        it += 1\n        if err:\n            break\n"
    s1 = tc.index(end) + len(end)
    tc = (tc[:s0] + "        have_prev = True\n        if c == 0:\n"
          "            status[ST_STEPS_DONE] = it + 1\n        it += 1\n" + tc[s1:])
    return rx(tc, "        ctl[CTL_REBUILD] = 0\n\n",
              "        ctl[CTL_REBUILD] = 0\n        ctl[3] = 1 if have_prev else 0\n\n", 1, _TC)


def _advance_team(at: str, shift: float) -> str:
    rx = ptp.replace_exactly
    w = "advance_team"
    tail = "bnd_i, bnd_j, bprm, bst, nch, fxb, fyb, tqb, pfb, lacc"
    at = rx(at, tail + "):", tail + ", gh, lacc2):", 1, w)
    split = f"pb[1] = pb[1] + int({shift!r} * (n // 2 - pb[1]))\n"
    at = rx(at, "            kb = kick_bounds(pb, n)\n", "            " + split
            + "            kb = pb.copy()\n", 1, w)
    at = rx(at, "\n    kb = kick_bounds(pb, n)\n", "\n    " + split + "    kb = pb.copy()\n"
            "    dmc2 = np.zeros((2, nch, 6))\n", 1, w)
    at = rx(at, "        ctl[CTL_REBUILD] = 0\n        for c in prange(nch):\n",
            "        ctl[CTL_REBUILD] = 0\n        ctl[3] = 0\n"
            "        xk, xr, g0lo, g1hi = cross_data(nl_start, nl_j, pb)\n"
            "        xm = np.empty((xk.shape[0], nl_xi.shape[1]))\n"
            "        for q_ in range(xk.shape[0]):\n            for h_ in range(nl_xi.shape[1]):\n"
            "                xm[q_, h_] = nl_xi[xk[q_], h_]\n"
            "        wr[0, 0] = pb[1]\n        wr[0, 1] = g1hi\n        wr[1, 0] = n\n        wr[1, 1] = n\n"
            "        for c in prange(nch):\n", 1, w)
    at = rx(at, tail + ")\n        if ctl[CTL_FAILED]", f"{tail}, {_EXTRA})\n        if ctl[CTL_FAILED]",
            1, w)
    at = rx(at, "dmc[b_, ", "dmc2[(it & 1), b_, ", 6, w)
    return rx(at, "    if ctl[CTL_FAILED] == 0:\n",
              "    if ctl[CTL_FAILED] == 0 and ctl[3] == 1:\n"
              "        acc[ACC_wall_fx] = 0.0\n        acc[ACC_wall_fy] = 0.0\n"
              "        for b in range(nch):\n            for q in range(acc.shape[0]):\n"
              "                acc[q] += lacc2[(it - 1) & 1, b, q]\n"
              "    if ctl[CTL_FAILED] == 0:\n", 1, w)


def one_barrier_source(src: str, shift: float = 0.0) -> str:
    """The generated kernel source ``src`` with ``team_chunk`` and ``advance_team`` made into
    the one-barrier variant (2 chunks); ``shift`` moves the split that fraction of the way
    from the force split to equal counts."""
    a = src.index("@njit(cache=True)\ndef team_chunk(")
    b = src.index("@njit(cache=True, parallel=True)\ndef advance_team(")
    e = src.index("@njit(cache=True)\ndef elastic_energy")
    return (src[:a] + _HELPERS + _team_chunk(src[a:b]) + _advance_team(src[b:e], shift)
            + src[e:])


def _one_barrier_caller(mod, eng):
    n = eng.state["x"].shape[0]
    gh = np.zeros((2, n, 5))
    lacc2 = np.zeros((2, 2, eng._buf[4].shape[1]))

    def call(k: int) -> None:
        out = mod.advance_team(*eng._team, *eng._advance_args(k), 2, *eng._buf, gh, lacc2)
        if eng._team[2][2]:
            raise SystemExit("the two team threads did not run concurrently")
        ptp._store(eng, out, int(eng.state["status"][5]))

    return call


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1080)
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--shifts", type=float, nargs="+", default=[0.0])
    a = ap.parse_args()

    import numba

    import dem

    scene = dem.load_scene("bench_kink", n_particles=a.n, n_steps=10**8)
    numba.set_num_threads(2)
    folder = Path(tempfile.mkdtemp())
    # the one-barrier variants by name, with their shift
    shifts = {f"one barrier, shift {s:g}": s for s in a.shifts}
    names = ["serial", "team, as is", "team, as is (copy)", *shifts]
    calls, engines = {}, {}
    for k, name in enumerate(names):
        threads = 1 if name == "serial" else 2
        eng = dem.Engine(scene, threads=threads, sync="team" if threads == 2 else "auto")
        src = Path(eng.kernel_path).read_text()
        if name in shifts:
            src = one_barrier_source(src, shifts[name])
        mod, _ = ptp.load_profiled(src, folder, f"rb_one_barrier_{k}")
        if name == "serial":
            calls[name] = ptp.serial_caller(mod, eng)
        elif name in shifts:
            calls[name] = _one_barrier_caller(mod, eng)
        else:
            calls[name] = ptp.team_caller(mod, eng)
        engines[name] = eng
    for c in calls.values():
        c(200)
    times, _ = ptp.interleaved_rounds(calls, a.rounds, a.steps)
    ref = engines["team, as is"]
    print(f"N = {ref.state['x'].shape[0]}, bench_kink, {a.rounds} interleaved rounds of "
          f"{a.steps} steps")
    for k, v in times.items():
        e = engines[k]
        same = all(np.array_equal(e.state[q], ref.state[q])
                   for q in ("x", "y", "vx", "vy", "w", "nl_xi"))
        print(f"  {k:26s} min {np.min(v):6.2f}, median {np.median(v):6.2f} us/step; pair "
              f"rebuilds {int(e.state['status'][3])}; final state as the team kernel's: {same}, "
              f"acc: {np.array_equal(e.state['acc'], ref.state['acc'])}")
    serial = np.array(times["serial"])
    as_is = (np.array(times["team, as is"]) + np.array(times["team, as is (copy)"])) / 2
    for k in names[1:]:
        sp = serial / np.array(times[k])
        line = f"  {k:26s} speed-up over serial: median {np.median(sp):.3f}"
        if k in shifts or k.endswith("(copy)"):
            r = as_is / np.array(times[k])
            line += (f"; as is / this: median {np.median(r):.3f} (quartiles "
                     f"{np.percentile(r, 25):.3f}, {np.percentile(r, 75):.3f}), this faster in "
                     f"{int(np.sum(r > 1))} of {a.rounds}")
        print(line)


if __name__ == "__main__":
    main()
