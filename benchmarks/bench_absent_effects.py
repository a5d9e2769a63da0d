"""What an absent effect costs: generated kernel vs a hand-written one, same run.

The scene is S1 (``s1_kink``) with ``friction`` and ``stress_proxy`` removed and a
frictionless terrain, i.e. gravity + disk contact + terrain contact.  Three kernels
advance identical copies of its state, interleaved, best of ``--repeats``:

* **generated** — what ``dem`` builds for that scene (friction and the stress proxy
  are not declared, so no line of theirs is generated);
* **hand** — a kernel written by hand below for exactly gravity + normal contact
  (clamped spring–dashpot with its dissipation) + terrain normal contact, in which
  friction and the stress proxy were never written;
* **declared** — the generated kernel of the same scene with ``friction`` (μ = 0) and
  ``stress_proxy`` declared, to show what present-but-idle terms would cost.

The ratio generated/hand is the cost of absent terms (target ≤ 1.02).  Usage::

    python benchmarks/bench_absent_effects.py [--n 2000] [--steps 3000] [--repeats 5]
"""

from __future__ import annotations

import argparse

import numpy as np
from _common import describe_machine, interleaved
from numba import njit

import dem
from dem.engine import Engine
from dem.neighbours import build_pair_list, build_wall_list


@njit(cache=True)
def _carry(old_start, old_nbr, old_val, new_start, new_nbr):
    """Per-contact values carried across a rebuild by matching (i, j)."""
    out = np.zeros(new_nbr.shape[0])
    for i in range(new_start.shape[0] - 1):
        for k in range(new_start[i], new_start[i + 1]):
            for q in range(old_start[i], old_start[i + 1]):
                if old_nbr[q] == new_nbr[k]:
                    out[k] = old_val[q]
                    break
    return out


@njit(cache=True)
def hand_advance(n_steps, dt, x, y, vx, vy, fx, fy, r, m, inv_m, g, kn, zeta, seg, skin,
                 nl_start, nl_j, wl_start, wl_seg, ref_x, ref_y, wref_x, wref_y, ref_c, acc,
                 status, maxov, nl_fd, wl_fd):
    """Gravity + clamped linear spring-dashpot (disks and terrain), velocity Verlet,
    with the engine's services: NaN and overlap guards, shared-vertex rule, first
    floor contact, total terrain force, second-order dashpot work (previous dashpot
    force per contact, carried across rebuilds).  No friction, no stress proxy."""
    n = x.shape[0]
    # the engine's skin checks (dem.kernel.snippets.REBUILD_SRC): the pair list against the
    # displacement less a common drift c (the last step's bounding-box centre), the wall
    # list against the absolute displacement since its own build
    cx = ref_c[0]
    cy = ref_c[1]
    for it in range(n_steps):
        kick = 0.5 * dt if it == 0 else dt
        dmax = 0.0
        dwmax = 0.0
        bx0 = np.inf
        bx1 = -np.inf
        by0 = np.inf
        by1 = -np.inf
        for i in range(n):
            vx[i] += kick * fx[i] * inv_m[i]
            vy[i] += kick * fy[i] * inv_m[i]
            x[i] += dt * vx[i]
            y[i] += dt * vy[i]
            if not np.isfinite(x[i] + y[i] + vx[i] + vy[i]):
                status[0] = 1
            ddx = x[i] - ref_x[i]
            ddy = y[i] - ref_y[i]
            bx0 = min(bx0, ddx)
            bx1 = max(bx1, ddx)
            by0 = min(by0, ddy)
            by1 = max(by1, ddy)
            d = (ddx - cx) ** 2 + (ddy - cy) ** 2
            if d > dmax:
                dmax = d
            d = (x[i] - wref_x[i]) ** 2 + (y[i] - wref_y[i]) ** 2
            if d > dwmax:
                dwmax = d
        if np.sqrt(dwmax) > 0.5 * skin:
            w0, k0 = build_wall_list(x, y, r, skin, seg)
            wl_fd = _carry(wl_start, wl_seg, wl_fd, w0, k0)
            wl_start, wl_seg = w0, k0
            wref_x[:] = x
            wref_y[:] = y
        if np.sqrt(dmax) > 0.5 * skin:
            s0, j0 = build_pair_list(x, y, r, skin)
            nl_fd = _carry(nl_start, nl_j, nl_fd, s0, j0)
            nl_start, nl_j = s0, j0
            ref_x[:] = x
            ref_y[:] = y
            cx = 0.0
            cy = 0.0
        else:
            cx = 0.5 * (bx0 + bx1)
            cy = 0.5 * (by0 + by1)
        ref_c[0] = cx
        ref_c[1] = cy
        ew = 0.0
        wfx = 0.0
        wfy = 0.0
        ed = 0.0
        # descending order: disk i's forces are reset before any pair touches it
        for i in range(n - 1, -1, -1):
            fx[i] = 0.0
            fy[i] = -m[i] * g
            for kk in range(wl_start[i], wl_start[i + 1]):
                s = wl_seg[kk]
                ex = x[i] - seg[s, 0]
                ey = y[i] - seg[s, 1]
                lam = ex * seg[s, 4] + ey * seg[s, 5]
                use = True
                if lam <= 0.0:
                    use = seg[s, 9] < 0.0
                    lam = 0.0
                elif lam >= seg[s, 6]:
                    q = int(seg[s, 8])
                    if q >= 0:
                        use = (x[i] - seg[q, 0]) * seg[q, 4] + (y[i] - seg[q, 1]) * seg[q, 5] <= 0.0
                    lam = seg[s, 6]
                dx = ex - lam * seg[s, 4]
                dy = ey - lam * seg[s, 5]
                dsq = dx * dx + dy * dy
                if use and dsq < r[i] * r[i] and dsq > 0.0:
                    dist = np.sqrt(dsq)
                    delta = r[i] - dist
                    if delta > maxov * r[i]:
                        status[0] = 2
                    nx = dx / dist
                    ny = dy / dist
                    ddot = -(vx[i] * nx + vy[i] * ny)
                    kw = seg[s, 10]
                    fn = kw * delta + 2.0 * seg[s, 11] * np.sqrt(m[i] * kw) * ddot
                    if fn < 0.0:
                        fn = 0.0
                    fd = fn - kw * delta
                    ew += 0.5 * dt * ddot * (wl_fd[kk] + fd)
                    wl_fd[kk] = fd
                    fx[i] += fn * nx
                    fy[i] += fn * ny
                    wfx += fn * nx
                    wfy += fn * ny
                    if seg[s, 7] == 1.0 and status[4] < 0:
                        status[4] = it
                elif wl_fd[kk] != 0.0:
                    if dsq > 0.0:
                        ew -= 0.5 * dt * wl_fd[kk] * (vx[i] * dx + vy[i] * dy) / np.sqrt(dsq)
                    wl_fd[kk] = 0.0
            fxi = 0.0
            fyi = 0.0
            for k in range(np.uint64(nl_start[i]), np.uint64(nl_start[i + 1])):
                j = np.uint64(nl_j[k])  # unsigned: no negative-index wraparound (as generated)
                dx = x[i] - x[j]
                dy = y[i] - y[j]
                dsq = dx * dx + dy * dy
                rs = r[i] + r[j]
                if dsq < rs * rs:
                    dist = np.sqrt(dsq)
                    delta = rs - dist
                    if delta > maxov * min(r[i], r[j]):
                        status[0] = 2
                    inv = 1.0 / dist
                    nx = dx * inv
                    ny = dy * inv
                    ddot = -((vx[i] - vx[j]) * nx + (vy[i] - vy[j]) * ny)
                    meff = m[i] * m[j] / (m[i] + m[j])
                    fn = kn * delta + 2.0 * zeta * np.sqrt(meff * kn) * ddot
                    if fn < 0.0:
                        fn = 0.0
                    fd = fn - kn * delta
                    ed += 0.5 * dt * ddot * (nl_fd[k] + fd)
                    nl_fd[k] = fd
                    fxi += fn * nx
                    fyi += fn * ny
                    fx[j] -= fn * nx
                    fy[j] -= fn * ny
                elif nl_fd[k] != 0.0:
                    ed -= 0.5 * dt * nl_fd[k] * ((vx[i] - vx[j]) * dx + (vy[i] - vy[j]) * dy) / np.sqrt(dsq)
                    nl_fd[k] = 0.0
            fx[i] += fxi
            fy[i] += fyi
        acc[0] += ed
        acc[1] += ew
        acc[2] = wfx
        acc[3] = wfy
    for i in range(n):
        vx[i] += 0.5 * dt * fx[i] * inv_m[i]
        vy[i] += 0.5 * dt * fy[i] * inv_m[i]
    return nl_start, nl_j, wl_start, wl_seg, nl_fd, wl_fd


def _scene(n: int, declared: bool) -> dem.Scene:
    table = dem.load_scene("s1_kink", n_particles=n).to_dict()
    eff = table["effects"]
    eff.pop("stress_proxy")
    eff.pop("friction")
    eff["terrain"]["friction"] = 0.0
    if declared:
        eff["friction"] = {"mu": 0.0}
        eff["stress_proxy"] = {}
    # start just before impact so that contacts are busy: drop from 1 m
    table["particles"]["mass"]["drop_height"] = 1.0
    return dem.load_scene(table)


def run(n: int = 2000, steps: int = 3000, repeats: int = 5) -> dict[str, float]:
    """Best-of-``repeats`` wall time (s) per kernel for ``steps`` steps of ``n`` disks."""
    scene = _scene(n, declared=False)
    gen = Engine(scene)
    dec = Engine(_scene(n, declared=True))
    hand = Engine(scene)  # reuse its state arrays and lists
    st = hand.state
    kn = scene.effects["contact"].kernel_params(scene)["kn"]
    zeta = scene.effects["contact"].kernel_params(scene)["zeta"]
    g = scene.effects["gravity"].values["g"]
    lists = [st["nl_start"], st["nl_j"], st["wl_start"], st["wl_seg"],
             np.zeros(st["nl_j"].shape[0]), np.zeros(st["wl_seg"].shape[0])]
    acc = np.zeros(4)
    status = np.full(8, -1, dtype=np.int64)
    status[0] = 0

    def hand_step(k: int) -> None:
        out = hand_advance(k, hand.dt, st["x"], st["y"], st["vx"], st["vy"], st["fx"],
                           st["fy"], hand.r, hand.m, hand.inv_m, g, kn, zeta, hand.seg,
                           hand.skin, *lists[:4], st["ref_x"], st["ref_y"], st["wref_x"], st["wref_y"],
                           st["ref_c"], acc, status,
                           scene.run.max_overlap, *lists[4:])
        lists[:] = list(out)

    # warm up (compile) all three
    gen.advance(5)
    dec.advance(5)
    hand_step(5)
    times = interleaved({"generated": lambda: gen.advance(steps),
                         "hand": lambda: hand_step(steps),
                         "declared": lambda: dec.advance(steps)}, repeats)
    best: dict[str, float] = {name: min(t) for name, t in times.items()}
    best["n"] = scene.n_particles
    best["steps"] = steps
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    res = run(a.n, a.steps, a.repeats)
    print(describe_machine())
    print(f"N = {res['n']}, {res['steps']} steps, best of {a.repeats} interleaved rounds, "
          f"1 thread")
    for k in ("hand", "generated", "declared"):
        ps = res["n"] * res["steps"] / res[k]
        print(f"  {k:9s} {res[k]:8.4f} s  {ps:.3e} particle-steps/s  "
              f"ratio to hand {res[k] / res['hand']:.3f}")
    print(f"absent friction + stress proxy cost: {res['generated'] / res['hand'] - 1:+.1%} "
          f"(target <= +2 %); declaring them (mu = 0) costs "
          f"{res['declared'] / res['generated'] - 1:+.1%}")


if __name__ == "__main__":
    main()
