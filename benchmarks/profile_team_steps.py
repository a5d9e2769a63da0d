"""Step by step: when each team thread reaches the barriers, and how uneven the steps are
(bench_kink, 2 threads), against the serial kernel's steps.

``profile_team_phases.py`` sums cycle counters over a run; this script keeps one time stamp
per thread and step: at the top of the step loop, at each of the two barriers (arrival and
departure). From them it prints, per call of ``--steps`` steps:

- the median step and the mean over the median (the slow steps: rebuilds, host stalls);
- the time of each thread's kick and force phase (median);
- at each barrier, the arrival of chunk 1 minus that of chunk 0: the mean (a systematic
  imbalance, which a better split could remove) and the mean absolute value E|d| (what
  the earlier thread waits on average; a step loses about E|d| / 2 against perfect
  balance), and the share of E|d| from the 10 % most uneven steps;
- for the serial kernel on the same scene, the same slow-step measure, so that the tails
  can be compared, and its slow steps (over twice the median) that contain no list
  rebuild: how many per second, how long, their share of the run, and how far apart the
  long ones (over 100 µs) are. Such a stall of one vCPU delays a serial run by its length,
  but both team threads (the other waits at the next barrier), and each of the two vCPUs
  has its own.

Usage::

    python benchmarks/profile_team_steps.py [--n 1080] [--steps 4000] [--calls 3]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import profile_team_phases as ptp  # noqa: E402

_TOP = "        kick = half if it == 0 else dt\n"
_B1 = "            gen = barrier(bar, nch, gen)\n            dmax = 0.0\n"
_B2 = ("        votes[gen & 1, c] = 1 if status[ST_CODE] != STATUS_OK else 0\n"
       "        gen = barrier(bar, nch, gen)\n")


def team_kernel(path: str, folder: Path):
    """The team kernel at ``path`` with time stamps ``ts[it, c, 0..4]`` (its first argument):
    loop top, arrival at and departure from barrier 1, arrival at and departure from
    barrier 2."""
    src = Path(path).read_text()
    a, b = src.index("def team_chunk("), src.index("def advance_team(")
    b1 = _B1.replace("\n            dmax", "\n            ts[it, c, 2] = rdtsc()\n            dmax")
    b2 = _B2.replace("        gen = barrier", "        ts[it, c, 3] = rdtsc()\n        gen = barrier")
    body = src[a:b]
    for old, new in ((_TOP, _TOP + "        ts[it, c, 0] = rdtsc()\n"),
                     (_B1, "            ts[it, c, 1] = rdtsc()\n" + b1),
                     (_B2, b2 + "        ts[it, c, 4] = rdtsc()\n")):
        body = ptp.replace_exactly(body, old, new, 1, "team_chunk")
    body = body.replace("def team_chunk(c,", "def team_chunk(ts, c,")
    rest = (src[b:].replace("def advance_team(bar,", "def advance_team(ts, bar,")
            .replace("team_chunk(c, first,", "team_chunk(ts, c, first,"))
    return ptp.load_profiled(src[:a] + body + rest, folder, "rb_team_steps")


def serial_kernel(path: str, folder: Path):
    """The serial ``advance`` at ``path`` with a time stamp ``ts[it]`` at each loop top and
    the rebuilds so far (pair and wall lists) in ``rb[it]``."""
    src = Path(path).read_text()
    a = src.index("def advance(")
    b = src.index("\n@njit", a)
    stamp = ("        ts[it] = rdtsc()\n"
             "        rb[it] = status[ST_REBUILDS] + status[ST_WALL_REBUILDS]\n")
    body = ptp.replace_exactly(src[a:b], _TOP, _TOP + stamp, 1, "advance")
    body = body.replace("def advance(n_steps,", "def advance(ts, rb, n_steps,")
    return ptp.load_profiled(src[:a] + body + src[b:], folder, "rb_serial_steps")


def tail(step: np.ndarray) -> tuple[float, float]:
    """Median step and mean / median of the step times ``step``."""
    med = float(np.median(step))
    return med, float(step.mean() / med)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1080)
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--calls", type=int, default=3)
    a = ap.parse_args()

    import dem

    scene = dem.load_scene("bench_kink", n_particles=a.n, n_steps=10**8)
    folder = Path(tempfile.mkdtemp())
    numba.set_num_threads(2)
    team = dem.Engine(scene, threads=2, sync="team")
    serial = dem.Engine(scene)
    tmod, rdtsc = team_kernel(team.kernel_path, folder)
    smod, _ = serial_kernel(serial.kernel_path, folder)
    S = a.steps
    ts = np.zeros((S, 2, 5), dtype=np.int64)
    ss = np.zeros(S, dtype=np.int64)
    rb = np.zeros(S, dtype=np.int64)
    tcall, scall = ptp.team_caller(tmod, team, ts), ptp.serial_caller(smod, serial, ss, rb)
    tcall(S)
    scall(S)
    us = 1e6 / ptp.tsc_hz(rdtsc)
    print(f"N = {scene.n_particles}, bench_kink, {a.calls} calls of {S} steps each, team "
          f"(2 threads) then serial, in turn; times in us")
    for k in range(a.calls):
        r0 = int(team.state["status"][3])
        tcall(S)
        rt = int(team.state["status"][3]) - r0
        r0 = int(serial.state["status"][3])
        scall(S)
        rs = int(serial.state["status"][3]) - r0
        t = ts.astype(float) * us
        med, ratio = tail(np.diff(t[:, 0, 0]))
        smed, sratio = tail(np.diff(ss.astype(float) * us))
        kick = t[:, :, 1] - t[:, :, 0]
        force = t[:, :, 3] - t[:, :, 2]
        print(f"call {k}: team step median {med:.2f}, mean / median {ratio:.3f} ({rt} pair "
              f"rebuilds); serial step median {smed:.2f}, mean / median {sratio:.3f} ({rs})")
        print(f"  kick c0 {np.median(kick[:, 0]):.2f}, c1 {np.median(kick[:, 1]):.2f}; force "
              f"phase (with the skin decision) c0 {np.median(force[:, 0]):.2f}, "
              f"c1 {np.median(force[:, 1]):.2f}")
        sst = np.diff(ss.astype(float) * us)
        slow = (sst > 2 * smed) & (np.diff(rb) == 0)
        at = (ss[:-1][slow] - ss[0]) * us * 1e-3
        long_at = at[sst[slow] > 100.0]
        gap = f"{np.median(np.diff(long_at)):.2f} ms" if long_at.size > 2 else "-"
        print(f"  serial slow steps without a rebuild: {slow.sum() / (sst.sum() * 1e-6):.0f} "
              f"per s, mean {sst[slow].mean() if slow.any() else 0:.0f} us, "
              f"{(sst[slow] - smed).sum() / sst.sum():.3f} of the run; those over 100 us "
              f"recur every {gap} (median)")
        for name, q in (("barrier 1", 1), ("barrier 2", 3)):
            d = t[:, 1, q] - t[:, 0, q]
            ad = np.sort(np.abs(d))[::-1]
            print(f"  {name}: arrival c1 - c0 mean {d.mean():+.2f}, median {np.median(d):+.2f}, "
                  f"E|d| {ad.mean():.2f}, share of E|d| from the 10 % most uneven steps "
                  f"{ad[:len(ad) // 10].sum() / ad.sum():.2f}")


if __name__ == "__main__":
    main()
