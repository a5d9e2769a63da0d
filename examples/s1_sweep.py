"""S1 (De Blasio & Crosta 2015 granular kink) at several slope angles.

Runs ``s1_kink`` at β = 45°, 60°, 70°, 80°, 90° (and optional seeds), prints a table of
the momentum boost (Zhao 2017 measure, docs/model.md#momentum-boost-dem), the impact time, the largest
stress proxy and where it occurred relative to the kink, and saves the table (CSV),
the momentum histories (NPZ) and a plot (PNG) into the output folder.

Usage::

    python examples/s1_sweep.py --out s1_out [--angles 45 60 70 80 90] [--seeds 1 2 3]
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import numpy as np

import dem


def run_sweep(angles: list[float], seeds: list[int], n_particles: int | None = None,
              progress: bool = False) -> list[dict]:
    """Run S1 for every (angle, seed); return one row per run (SI units)."""
    rows = []
    for beta in angles:
        for seed in seeds:
            over = {"slope_deg": beta, "seed": seed}
            if n_particles:
                over["n_particles"] = n_particles
            scene = dem.load_scene("s1_kink", **over)
            t0 = time.perf_counter()
            res = dem.run(scene, progress=progress)
            wall = time.perf_counter() - t0
            ev = res.first_floor_contact()
            peak = res.stress_peak()
            rows.append({
                "slope_deg": beta, "seed": seed, "n_particles": scene.n_particles,
                "boost": res.momentum_boost(), "t_impact_s": ev["t"], "px_impact": ev["px"],
                "px_peak": float(res.series["px"][res.series["t"] >= ev["t"]].max()),
                "stress_peak_pa": peak["sigma"], "stress_peak_x_m": peak["x"],
                "stress_peak_t_s": peak["t"],
                "energy_residual": float(np.abs(res.energy_balance()["residual"]).max()),
                "wall_s": wall, "_series": res.series,
            })
    return rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="s1_out")
    ap.add_argument("--angles", type=float, nargs="+", default=[45, 60, 70, 80, 90])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1])
    ap.add_argument("--n-particles", type=int, default=None)
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = run_sweep(args.angles, args.seeds, args.n_particles)
    keys = [k for k in rows[0] if not k.startswith("_")]
    with (out / "s1_sweep.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: r[k] for k in keys})
    np.savez(out / "s1_histories.npz", **{
        f"b{r['slope_deg']:g}_s{r['seed']}_{k}": r["_series"][k] for r in rows
        for k in ("t", "px", "py")})
    print(f"{'beta':>5} {'seed':>4} {'boost':>8} {'t_imp s':>8} {'sigma_max Pa':>13} "
          f"{'x(sigma_max) m':>14} {'E resid':>8} {'wall s':>7}")
    for r in rows:
        print(f"{r['slope_deg']:5.0f} {r['seed']:4d} {r['boost']:8.3f} {r['t_impact_s']:8.3f} "
              f"{r['stress_peak_pa']:13.4g} {r['stress_peak_x_m']:14.2f} "
              f"{r['energy_residual']:8.2%} {r['wall_s']:7.2f}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for r in rows:
        s = r["_series"]
        t = s["t"] - r["t_impact_s"]
        ax[0].plot(t, s["px"] / 1e6, label=f"β={r['slope_deg']:g}°")
        ax[1].plot(t, s["py"] / 1e6)
    ax[0].set(xlabel="time since first floor contact (s)", ylabel="p_x (10⁶ kg m/s)")
    ax[1].set(xlabel="time since first floor contact (s)", ylabel="p_y (10⁶ kg m/s)")
    ax[0].legend()
    fig.tight_layout()
    fig.savefig(out / "s1_momentum.png", dpi=120)
    print(f"saved {out / 's1_sweep.csv'}, {out / 's1_histories.npz'}, {out / 's1_momentum.png'}")


if __name__ == "__main__":
    main()
