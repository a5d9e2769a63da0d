"""Run the Tangjia Valley scene (S5) and print/save its observables over time.

Usage::

    python examples/tangjia_run.py                         # study size, the scene's 120 s
    python examples/tangjia_run.py --scene s5_tangjia_ci   # CI size (~2,000 disks)
    python examples/tangjia_run.py --scene s5_tangjia_ci --duration 40  # settle + 10 s shaking
    python examples/tangjia_run.py --scene s5_tangjia_ci --start 0 --duration 6  # shake at once
    python examples/tangjia_run.py --from-result out/result.npz   # analyse a saved run
    python examples/tangjia_run.py --record station.csv --azimuth 120  # a real record

Writes to ``--out`` (default ``tangjia_out/<scene>``): ``result.npz`` (the run),
``series.csv`` (every output sample: damage, fragmentation energy, W_ext, energies, friction
and damping dissipation), ``observables.csv`` (per snapshot: damage, fragmentation energy,
fragment count, F_D, Weibull d_c and ν, fractal D, granular temperatures T_v and T_R, bulk
solid fraction, mass centre, front, mean speed — F_D vs D is the pair of columns F_D,
damage), ``fragmentation_sites.csv`` (when and where bonds break), ``solid_fraction.npz``
(fields at a few times) and ``summary.json`` (cost, energy partition at the end, final fits).

The scene settles under gravity for 30 s (the base shaking's ``start``), is shaken for 45 s
and left under gravity for 45 s: a run shorter than 30 s shows the settle phase only.
``--start 0`` shakes the unsettled mass at once (quick looks, not the paper's sequence).  The
S5 measures (:mod:`dem.observables.tangjia`: equilibrium at the start of the shaking, the
paper's phases of motion, stop time, bonds broken during and after the shaking, the
dissipation split into friction / collisions / other damping) are printed and saved in
``summary.json`` ("tangjia").

The record: the scene's synthetic default (PGA 2.0 m/s², 45 s, 0.5–10 Hz, vertical 0.5 ×);
``--record FILE`` uses a CSV with columns ``time,ax,ay`` (m/s²; ax down the valley, +x) or
``time,a_ew,a_ns,a_v`` with ``--azimuth θ`` (sliding azimuth, deg clockwise from north):
a_H = a_EW sin θ + a_NS cos θ.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

import dem
from dem.observables import tangjia as tj
from dem.observables.energy import energy_partition
from dem.observables.fragmentation_sites import fragmentation_sites
from dem.observables.granular import solid_fraction_field
from dem.observables.snapshot import snapshot_observables

SERIES = ("t", "damage", "fragmentation_energy", "w_ext", "kinetic", "potential", "elastic",
          "dissipated_friction", "dissipated_damping")


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    if not rows:
        path.write_text("")
        return
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for row in rows:
            w.writerow({k: ("" if v is None else v) for k, v in row.items()})


def _f(v: Any, d: int = 3) -> str:
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{d}g}"


def analyse(result: Any, out: Path, every: int = 1) -> dict[str, Any]:
    """Compute, print and save the observables of a Tangjia run (see the module docstring)."""
    out.mkdir(parents=True, exist_ok=True)
    s = result.series
    _write_csv(out / "series.csv", [{k: float(s[k][i]) for k in SERIES if k in s}
                                    for i in range(len(s["t"]))])
    t0 = time.perf_counter()
    snaps = result.snapshots[::every]
    if snaps[-1] is not result.snapshots[-1]:
        snaps.append(result.snapshots[-1])
    obs = [snapshot_observables(result, sn) for sn in snaps]
    _write_csv(out / "observables.csv", obs)
    print(f"\nobservables over time ({len(obs)} snapshots, {time.perf_counter() - t0:.1f} s):")
    cols = ("t", "damage", "fragmentation_energy", "n_fragments", "F_D", "weibull_d_c",
            "weibull_nu", "fractal_D", "T_v", "T_R", "solid_fraction", "x_front", "mean_speed")
    print("  " + " ".join(f"{c[:11]:>11}" for c in cols))
    for o in obs:
        print("  " + " ".join(f"{_f(o.get(c)):>11}" for c in cols))
    sites = fragmentation_sites(result)
    _write_csv(out / "fragmentation_sites.csv", sites)
    print("\nwhere and when bonds break (per snapshot interval):")
    print("     t0-t1 (s)  breaks  x_median (m)  x 10-90 % (m)   slope  break  valley  base 1/4")
    for row in sites:
        print(f"  {row['t0']:5.1f}-{row['t1']:5.1f}  {row['new_breaks']:6d}  "
              f"{row['x_median']:12.0f}  {row['x_p10']:6.0f}-{row['x_p90']:<6.0f}  "
              f"{row['on_source_slope']:6.2f} {row['on_break']:6.2f} {row['on_valley']:7.2f}"
              f"  {row['in_base_quarter']:8.2f}")
    # solid-fraction fields at about five times
    idx = np.unique(np.linspace(0, len(result.snapshots) - 1, 5).round().astype(int))
    fields = {}
    for k in idx:
        sn = result.snapshots[k]
        cell = 5.0 * 2.0 * float(np.median(sn["radius"]))
        f = solid_fraction_field(sn["x"], sn["y"], sn["radius"], cell)
        fields[f"t{float(sn['t']):07.2f}_fraction"] = f.fraction
        fields[f"t{float(sn['t']):07.2f}_x_edges"] = f.x_edges
        fields[f"t{float(sn['t']):07.2f}_y_edges"] = f.y_edges
    np.savez_compressed(out / "solid_fraction.npz", **fields)
    ep = energy_partition(result)
    print("\nenergy at the end (J; fractions of the energy converted dE_p + W_ext):")
    print(f"  released potential dE_p = {ep['released_potential']:.4g}, W_ext = {ep['W_ext']:.4g}")
    for k in ("kinetic", "elastic_change", "fragmentation", "friction", "damping"):
        print(f"  {k:16s} {ep[k]:11.4g}  ({ep[k + '_fraction']:.4f})")
    print("  (damping = disk-disk and disk-terrain dashpots + local damping: the engine lumps them)")
    print(f"  residual {ep['residual']:.3g} J = {ep['residual_converted']:.2e} of dE_p + W_ext, "
          f"{ep['residual_e0']:.2e} of E_0 + W_ext (datum sea level), "
          f"{ep['residual_datum']:.2e} (datum {ep['datum']:.0f} m)")
    s5 = _tangjia_measures(result)
    meta = result.meta
    summary = {"tangjia": s5, "scene": meta.get("scene_name"), "n_particles": meta.get("n_particles"),
               "n_bonds": meta.get("n_bonds"), "dt": meta.get("dt"), "steps": meta.get("steps"),
               "complete": meta.get("complete"), "timing": meta.get("timing"),
               "threads": meta.get("threads"), "energy": ep, "final": obs[-1],
               "fragmentation_sites": sites}
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    tm = meta.get("timing", {})
    print(f"\n{meta.get('n_particles')} disks, {meta.get('n_bonds')} bonds, dt = "
          f"{meta.get('dt', math.nan):.4g} s, {meta.get('steps')} steps, run "
          f"{tm.get('run_s', math.nan):.0f} s, {tm.get('particle_steps_per_s', math.nan):.3g} "
          f"particle-steps/s; complete: {meta.get('complete')}")
    print(f"saved to {out}")
    return summary


def _tangjia_measures(result: Any) -> dict[str, Any]:
    """Print and return the S5 measures of :mod:`dem.observables.tangjia` (empty: no shaking)."""
    try:
        t0, t1 = tj.shaking_window(result)
    except ValueError:
        return {}
    eq = tj.equilibrium_check(result)
    h = tj.speed_history(result.snapshots)
    phases = tj.motion_phases(h["t"], h["mean"], h["max"], t0)
    bonds = tj.bond_breakage(result)
    part = tj.energy_partition_tangjia(result.series, t0)
    print(f"\nshaking {t0:g}-{t1:g} s; equilibrium at t = {eq.t:g} s: mean unbalanced force "
          f"ratio {eq.ratio_mean:.3g} (max {eq.ratio_max:.3g}), E_k/M {eq.kinetic_per_mass:.3g} "
          f"J/kg -> {'in' if eq.ok else 'NOT in'} equilibrium (tolerances {eq.ratio_tol:g}, "
          f"{eq.ek_tol:g} J/kg)")
    for ph in phases:
        print(f"  phase '{ph.name}' ({ph.t0:g}-{ph.t1:g} s after the start): mean speed "
              f"{_f(ph.mean_speed)} m/s, peak mean {_f(ph.peak_mean_speed)}, peak max "
              f"{_f(ph.peak_max_speed)} m/s ({ph.n_samples} snapshots)")
    st = tj.stop_time(h["t"], h["mean"], t0)
    print(f"  stop time (mean speed < 0.1 m/s to the end): {_f(st)} s after the start; bonds "
          f"broken: settle {bonds['broken_settle']}, shaking {bonds['broken_shaking']}, after "
          f"{bonds['broken_after_shaking']} (D at the end {_f(bonds['damage_end'])})")
    print(f"  dissipated since the start {part['total']:.4g} J: friction "
          f"{_f(part['friction_share'])}, collisions {_f(part['collision_share'])}, other "
          f"damping {_f(part['other_damping_share'])}; W_ext {part['w_ext']:.4g} J")
    return {"shaking_window": [t0, t1], "equilibrium": {**eq.__dict__, "ok": eq.ok},
            "phases": [ph.__dict__ for ph in phases], "stop_time": st, "bonds": bonds,
            "partition": part}


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--scene", default="s5_tangjia", help="s5_tangjia (default) or s5_tangjia_ci")
    p.add_argument("--duration", type=float, default=None, help="run time (s); default the scene's")
    p.add_argument("--start", type=float, default=None,
                   help="start of the shaking (s); default the scene's 30 s (after the settle)")
    p.add_argument("--out", default=None, help="output folder (default tangjia_out/<scene>)")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--record", default=None, help="acceleration record CSV (default synthetic)")
    p.add_argument("--azimuth", type=float, default=None, help="sliding azimuth (deg from N)")
    p.add_argument("--from-result", default=None, help="analyse a saved result.npz instead")
    p.add_argument("--every", type=int, default=1, help="analyse every k-th snapshot")
    a = p.parse_args(argv)
    out = Path(a.out or f"tangjia_out/{a.scene}")
    if a.from_result:
        result = dem.load_result(a.from_result)
    else:
        ov: dict[str, Any] = {}
        if a.duration is not None:
            ov["duration"] = a.duration
        if a.start is not None:
            ov["start"] = a.start
        if a.record is not None:
            ov["record"] = str(Path(a.record).resolve())
        if a.azimuth is not None:
            ov["azimuth_deg"] = a.azimuth
        scene = dem.load_scene(a.scene, **ov)
        print(scene.info())
        result = dem.run(scene, out=out, progress=True, threads=a.threads)
    analyse(result, out, every=max(1, a.every))


if __name__ == "__main__":
    main()
