"""Benchmark of the block generator and the joint patterns (dem.packing, dem.joints).

Part 1 — packing: time (one core, after the Numba compile) and porosity of
``dense_block`` for about 1e3, 2e4 and 1e5 disks, for the Zhao 2017 radius ratio
(r_max/r_min = 3) and the Lin 2022 one (5), length/height = 2.

Part 2 — joints: initial number of pieces N (pieces of ≥ 10 particles) and initial
damage D_ini of the Zhao et al. (2018) configurations T1–T6 and TJ1–TJ6 on the S2/S3
block (95 mm × 47.5 mm) at the CI resolution (the paper's radii 0.75–2.25 mm) and the
study resolution (radii / 6.5), bonds with a gap tolerance 0.1 r_min, next to the
paper's Table 2 (3D) — a finding, not a fit; TJ values are means (min–max) over
seeds of the joint-set phases.  Also the Lin et al. (2022) T1–T6 pieces.

Run: ``python benchmarks/bench_packing.py [--quick] [--csv out.csv]``.
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from pathlib import Path

import numpy as np
from _common import describe_machine

from dem.joints import (
    ZHAO2018_CONFIGS,
    ZHAO2018_TJ_SPACING_FACTOR,
    apply_joints,
    lin2022_joints,
    zhao2018_joints,
)
from dem.packing import dense_block, make_bonds

# Zhao et al. 2018 Table 2 (3D): N, D_ini (tables/zhao2018_table2_joint_configurations.csv)
ZHAO2018_TABLE2 = {
    "T1": (1, 0.0), "T2": (2, 0.038), "T3": (3, 0.077), "T4": (2, 0.019), "T5": (3, 0.036),
    "T6": (4, 0.056), "TJ1": (38, 0.272), "TJ2": (38, 0.292), "TJ3": (44, 0.297),
    "TJ4": (86, 0.388), "TJ5": (55, 0.337), "TJ6": (100, 0.438),
}


def block_for(n: int, r_min: float, r_max: float, aspect: float = 2.0) -> tuple[float, float]:
    """Length and height of a block holding about ``n`` disks (porosity ~0.16)."""
    mean_r2 = (r_min * r_min + r_min * r_max + r_max * r_max) / 3.0
    area = n * math.pi * mean_r2 / 0.84
    height = math.sqrt(area / aspect)
    return aspect * height, height


def bench_packing(sizes: list[int]) -> list[dict[str, object]]:
    rows = []
    dense_block(20.0, 10.0, 1.0, 3.0, rng=0)  # compile
    for ratio, label in ((3.0, "Zhao 2017 (r_max/r_min = 3)"), (5.0, "Lin 2022 (r_max/r_min = 5)")):
        for n in sizes:
            length, height = block_for(n, 1.0, ratio)
            t0 = time.perf_counter()
            p = dense_block(length, height, 1.0, ratio, rng=np.random.default_rng(1))
            dt = time.perf_counter() - t0
            bi, bj = make_bonds(p.u, p.v, p.r, 0.1)
            rows.append({"radii": label, "n_target": n, "n": p.n, "porosity": p.porosity,
                         "time_s": dt, "coordination": 2.0 * len(bi) / p.n})
    return rows


def bench_joints(resolutions: dict[str, float], seeds: int) -> list[dict[str, object]]:
    length, height, width = 0.095, 0.0475, 3e-3
    rows = []
    for res_name, scale in resolutions.items():
        r_min, r_max = 0.75e-3 / scale, 2.25e-3 / scale
        p = dense_block(length, height, r_min, r_max, rng=np.random.default_rng(0))
        bi, bj = make_bonds(p.u, p.v, p.r, 0.1 * r_min)
        for cfg in ZHAO2018_CONFIGS:
            ns, ds, sz = [], [], []
            for s in range(seeds if cfg.startswith("TJ") else 1):
                js = zhao2018_joints(cfg, length, height, rng=np.random.default_rng(s),
                                     width=width)
                jr = apply_joints(p.u, p.v, bi, bj, js, r=p.r)
                ns.append(jr.n_fragments)
                ds.append(jr.initial_damage)
                sz.append(jr.mean_nominal_size)
            paper_n, paper_d = ZHAO2018_TABLE2[cfg]
            rows.append({"resolution": res_name, "n_disks": p.n, "n_bonds": len(bi),
                         "config": cfg, "orientation": "-".join(ZHAO2018_CONFIGS[cfg]) or "-",
                         "N": float(np.mean(ns)), "N_min": min(ns), "N_max": max(ns),
                         "D_ini": float(np.mean(ds)), "D_min": min(ds), "D_max": max(ds),
                         "d_2d": float(np.mean(sz)), "paper_N": paper_n, "paper_D_ini": paper_d})
    return rows


def bench_lin() -> list[dict[str, object]]:
    length, height = 0.094, 0.045
    p = dense_block(length, height, 0.1e-3, 0.5e-3, rng=np.random.default_rng(0))
    bi, bj = make_bonds(p.u, p.v, p.r, 0.01e-3)
    rows = []
    for cfg in ("T1", "T2", "T3", "T4", "T5", "T6"):
        jr = apply_joints(p.u, p.v, bi, bj, lin2022_joints(cfg, length, height))
        rows.append({"config": cfg, "n_disks": p.n, "n_bonds": len(bi),
                     "debonded": int(jr.debonded.sum()), "weakened": int(jr.weakened.sum()),
                     "pieces_ge10": jr.n_fragments, "D_ini": jr.initial_damage})
    return rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1e3 and 2e4 disks only, 2 seeds")
    ap.add_argument("--csv", type=Path, help="write the joint table here")
    args = ap.parse_args(argv)
    sizes = [1_000, 20_000] if args.quick else [1_000, 20_000, 100_000]
    print(describe_machine())

    print("dense_block (method 'tangency', one core, radii uniform in [r_min, r_max]):")
    print(f"{'radii':30s} {'n':>8s} {'porosity':>9s} {'time [s]':>9s} {'bonds/disk':>10s}")
    for row in bench_packing(sizes):
        print(f"{row['radii']:30s} {row['n']:8d} {row['porosity']:9.4f} {row['time_s']:9.2f} "
              f"{row['coordination']:10.2f}")

    seeds = 2 if args.quick else 10
    rows = bench_joints({"CI (r 0.75-2.25 mm)": 1.0, "study (r / 6.5)": 6.5}, seeds)
    print(f"\nZhao 2018 joints on a 95 mm x 47.5 mm block, 3 mm bands, TJ spacing "
          f"{ZHAO2018_TJ_SPACING_FACTOR:g} x width; N = pieces of >= 10 particles; "
          f"TJ: mean (min-max) over {seeds} phase seeds; d_2d = mean sqrt(A_f/A_0)")
    print(f"{'resolution':22s} {'cfg':4s} {'orientation':12s} {'N':>14s} {'paper N':>7s} "
          f"{'D_ini':>20s} {'paper D':>7s} {'d_2d':>6s}")
    for row in rows:
        n_txt = (f"{row['N']:.1f} ({row['N_min']}-{row['N_max']})" if row["config"].startswith("TJ")
                 else f"{row['N']:.0f}")
        d_txt = (f"{row['D_ini']:.3f} ({row['D_min']:.3f}-{row['D_max']:.3f})"
                 if row["config"].startswith("TJ") else f"{row['D_ini']:.3f}")
        print(f"{row['resolution'] + ' n=' + str(row['n_disks']):22s} {row['config']:4s} "
              f"{row['orientation']:12s} {n_txt:>14s} {row['paper_N']:7d} {d_txt:>20s} "
              f"{row['paper_D_ini']:7.3f} {row['d_2d']:6.3f}")
    if args.csv:
        with args.csv.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        print(f"wrote {args.csv}")

    print("\nLin 2022 joints (94 mm x 45 mm, r 0.1-0.5 mm, 1.5 mm bands, full height):")
    for row in bench_lin():
        print(f"  {row['config']}: {row['n_disks']} disks, {row['n_bonds']} bonds, "
              f"{row['debonded']} debonded, {row['weakened']} weakened, "
              f"{row['pieces_ge10']} pieces (>= 10 particles), D_ini {row['D_ini']:.4f}")


if __name__ == "__main__":
    main()
