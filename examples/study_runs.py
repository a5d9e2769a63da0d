"""Run the study-size S2 / S3 / S4 scenes one by one and tabulate their observables.

A study run takes 20–40 min on one core here (≈ 2e10 particle-steps), so the runs are made
one at a time, each saved as soon as it ends, and the table is (re)built from whatever runs
the output folder holds.  Two processes on a 2-core machine (``--values`` split between them)
give more runs per hour than one 2-thread process (bonded scenes: 2 × 9.3e6 vs 1.3e7
particle-steps/s).

Usage::

    python examples/study_runs.py run s2 --values 40 50 --out study_out      # one core
    python examples/study_runs.py run s2 --values 60 80 90 --out study_out   # the other
    python examples/study_runs.py run s3 --values T1 TJ1 --out study_out --threads 2
    python examples/study_runs.py table s2 --out study_out                   # print + save
    python examples/study_runs.py run s2 --values 40 --tier ci --out ci_out  # CI-size scene
    python examples/study_runs.py adopt s2 --values 70 --from RUN_DIR --commit abc1234 --out study_out
    python examples/study_runs.py reobserve s4 --out study_out   # observables from result.npz again

Layout: ``OUT/<scene>/<value>/`` holds the run (``result.npz``, ``scene.json``,
``meta.json``, see :func:`dem.run`) and ``observables.json`` (this script's measures, the
wall time, the thread count and the git commit of the code that ran it).  ``table`` writes
``OUT/<family>_table.md`` and ``OUT/<family>_table.csv``.

Observables (SI; fractions are of E_0 = the block's kinetic + potential energy above the
floor at release, as in :meth:`dem.observe.Result.energy_balance`):

* all: boost Δp_h/p_h0 (docs/model.md#momentum-boost-dem), final damage ratio, fragments of ≥ 10
  disks, mass-weighted Weibull fit of their nominal sizes (d_c, ν, R²), E_frag/E_0, E_diss/E_0,
  runouts L_s, L95, L_c and H/L, the largest energy-balance residual;
* S3 also: the force-front speed inside the block after impact and the per-layer damage;
* S4 also: front / rear sub-block velocity and kinetic-energy changes across the arc, at the
  interpolated moment the front sub-block leaves it
  (``dem.observables.sub_blocks.transition_changes``; the first-snapshot values are kept as
  ``sub_blocks_snapshot``).

S2 rows stand next to Zhao et al. 2017's (3D) values from ``validation/reference``; S3 and S4
results are reported without published values (docs/scenes.md: withheld on purpose).
"""

from __future__ import annotations

import argparse
import csv
import functools
import json
import math
import subprocess
import time
from pathlib import Path
from typing import Any

import dem
from boost.fragments import fit_weibull
from validation.reference import load_table, ref

FAMILIES = {
    "s2": {"study": "s2_zhao2017_study", "ci": "s2_zhao2017", "key": "slope_deg", "cast": float,
           "values": ("40", "50", "60", "70", "80", "90")},
    "s3": {"study": "s3_zhao2018_study", "ci": "s3_zhao2018", "key": "config", "cast": str,
           "values": ("T1", "T2", "T3", "T4", "T5", "T6", "TJ1", "TJ2", "TJ3", "TJ4", "TJ5", "TJ6")},
    "s4": {"study": "s4_lin2022_study", "ci": "s4_lin2022", "key": "config", "cast": str,
           "values": ("T1", "T2", "T3", "T4", "T5", "T6")},
}


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              cwd=Path(__file__).resolve().parent, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def common_observables(result: Any) -> dict[str, Any]:
    """Observables shared by S2–S4 (see the module docstring)."""
    eb = result.energy_balance()
    e0 = float(eb["e0"][0])
    s = result.series
    frags = result.fragments()
    fit = (fit_weibull(frags.size, masses=frags.mass) if len(frags) >= 3 else None)
    out: dict[str, Any] = {
        "n_particles": int(result.meta.get("n_particles", len(result.snapshots[0]["x"]))),
        "boost": float(result.momentum_boost()),
        "damage": float(s["damage"][-1]),
        "fragments": len(frags),
        "weibull_d_c": fit.d_c if fit else math.nan,
        "weibull_nu": fit.nu if fit else math.nan,
        "weibull_r2": fit.r_squared if fit else math.nan,
        "E_frag_over_E0": float(s["fragmentation_energy"][-1]) / e0,
        "E_diss_over_E0": float(s["dissipated"][-1]) / e0,
        "residual": float(max(abs(float(v)) for v in eb["residual"])),
    }
    out.update({k: float(v) for k, v in result.runout().items()})
    return out


def family_observables(family: str, result: Any, value: str) -> dict[str, Any]:
    """:func:`common_observables` plus the family's own (S3 front speed, S4 sub-blocks)."""
    out = common_observables(result)
    if family == "s3":
        from validation.cases.zhao2018_s3_dem import observe
        o = observe(result)
        out.update(front_speed=o["front_speed"], front_speed_ci=list(o["front_speed_ci"]),
                   damage_layers=o["damage_layers"], boost_fragments=o["boost_fragments"])
    elif family == "s4":
        from dem.observables.sub_blocks import transition_changes
        o = transition_changes(result)
        out["sub_blocks"] = {str(g): {k: float(v) for k, v in ch.as_dict().items()}
                             for g, ch in o["changes"].items()}
        out["sub_blocks_snapshot"] = {str(g): {k: float(v) for k, v in ch.as_dict().items()}
                                      for g, ch in o["changes_snapshot"].items()}
        out.update(t_before=o["t_before"], t_after=o["t_after"],
                   t_after_snapshot=o["t_after_snapshot"],
                   whole_phi_v_series=o["whole_phi_v_series"])
    return out


def record(folder: Path, family: str, result: Any, value: str, **meta: Any) -> dict[str, Any]:
    """Write ``folder/observables.json``: the family's observables of ``result``, its scene,
    value and step count, and ``meta`` (threads, wall time, commit, …); returns it."""
    obs = family_observables(family, result, value)
    obs.update(scene=str(result.param("scene__name")), value=value,
               steps=int(result.meta.get("steps", 0)), **meta)
    (folder / "observables.json").write_text(json.dumps(obs, indent=1, default=float))
    return obs


#: samples between checkpoints of a study run (~1,500 samples per run): an interrupted run
#: (session end, reboot) resumes from the last one, bit-identical on one thread
CHECKPOINT_EVERY = 50


def run_one(family: str, value: str, out: Path, tier: str, threads: int, progress: bool,
            checkpoint_every: int = CHECKPOINT_EVERY) -> Path:
    """Run one configuration unless ``OUT/<scene>/<value>/observables.json`` exists; resume
    it from ``OUT/<scene>/<value>/checkpoint.npz`` when an earlier process left one."""
    fam = FAMILIES[family]
    name = fam[tier]
    folder = out / name / value
    if (folder / "observables.json").exists():
        print(f"{name} {fam['key']}={value}: already done ({folder})", flush=True)
        return folder
    scene = dem.load_scene(name, **{fam["key"]: fam["cast"](value)})
    resume = (folder / "checkpoint.npz").exists()
    if resume:
        print(f"{name} {fam['key']}={value}: resuming from {folder / 'checkpoint.npz'}", flush=True)
    t0 = time.perf_counter()
    result = dem.run(scene, out=folder, progress=progress, threads=threads,
                     checkpoint_every=checkpoint_every, resume=resume)
    wall = time.perf_counter() - t0
    # wall_s of a resumed run counts only this process's part
    obs = record(folder, family, result, value, threads=threads, wall_s=wall, commit=_commit(),
                 resumed=resume)
    print(f"{name} {fam['key']}={value}: done in {wall / 60:.1f} min; boost {obs['boost']:.3g}, "
          f"damage {obs['damage']:.3g}, fragments {obs['fragments']}", flush=True)
    return folder


def _numbers_as_float(tree: Any) -> Any:
    """``tree`` with every int (not bool) as float: 70 and 70.0 are the same override."""
    if isinstance(tree, dict):
        return {k: _numbers_as_float(v) for k, v in tree.items()}
    if isinstance(tree, (list, tuple)):
        return [_numbers_as_float(v) for v in tree]
    if isinstance(tree, int) and not isinstance(tree, bool):
        return float(tree)
    return tree


def adopt(family: str, value: str, source: Path, out: Path, tier: str, commit: str) -> Path:
    """Take a run made elsewhere with ``dem.run(scene, out=source)`` into the layout.

    The scene recorded in ``source/result.npz`` must be the family's scene with the
    value's override (the same scene tree, numbers compared as floats); wall time and threads come from the
    run's ``meta.json``.
    """
    import shutil

    from dem.observe import load_result

    fam = FAMILIES[family]
    name = fam[tier]
    result = load_result(source / "result.npz")
    expect = dem.load_scene(name, **{fam["key"]: fam["cast"](value)}).to_dict()
    if _numbers_as_float(result.scene) != _numbers_as_float(expect):
        raise SystemExit(f"{source}: its scene is not {name} with {fam['key']}={value}")
    folder = out / name / value
    folder.mkdir(parents=True, exist_ok=True)
    for f in ("result.npz", "scene.json", "meta.json"):
        if (source / f).exists():
            shutil.copy2(source / f, folder / f)
    record(folder, family, result, value, threads=int(result.meta.get("threads", 1)),
           wall_s=float(result.meta.get("timing", {}).get("run_s", math.nan)), commit=commit,
           adopted_from=str(source))
    print(f"{name} {fam['key']}={value}: adopted from {source}")
    return folder


def reobserve(family: str, value: str, out: Path, tier: str) -> Path:
    """Recompute ``observables.json`` of a finished run from its ``result.npz`` with the
    current analysis code (after a change of an observable's definition), keeping what the
    run recorded about itself (threads, wall time, commit, resumed).  The run is not
    repeated: analysis reads results, it never reaches back into the engine."""
    from dem.observe import load_result

    fam = FAMILIES[family]
    folder = out / fam[tier] / value
    old = json.loads((folder / "observables.json").read_text())
    result = load_result(folder / "result.npz")
    keep = {k: old[k] for k in ("threads", "wall_s", "commit", "resumed", "adopted_from")
            if k in old}
    record(folder, family, result, value, **keep)
    print(f"{fam[tier]} {fam['key']}={value}: observables recomputed from {folder / 'result.npz'}")
    return folder


def _g(v: Any, d: int = 3) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "inf" if isinstance(v, float) and math.isinf(v) else "-"
    return f"{v:.{d}g}" if isinstance(v, float) else str(v)


def table_rows(family: str, out: Path, tier: str = "study") -> list[dict[str, str]]:
    """One row per finished run of ``family`` under ``out`` (strings, ready to print)."""
    fam = FAMILIES[family]
    rows = []
    paper_boost = {}
    if family == "s2":
        paper_boost = {float(r["slope_deg"]): float(r["dem_ratio"])
                       for r in load_table("zhao2017_table2_momentum_boost").rows}
    for value in fam["values"]:
        f = out / fam[tier] / value / "observables.json"
        if not f.exists():
            continue
        o = json.loads(f.read_text())
        row = {fam["key"]: value, "disks": str(o["n_particles"]), "boost": _g(o["boost"])}
        if family == "s2":
            row["boost 3D (Zhao T2)"] = _g(paper_boost.get(float(value)))
        row.update({"damage": _g(o["damage"]), "fragments": str(o["fragments"]),
                    "Weibull d_c": _g(o["weibull_d_c"]), "Weibull nu": _g(o["weibull_nu"]),
                    "Weibull R2": _g(o["weibull_r2"]), "E_frag/E0": _g(o["E_frag_over_E0"]),
                    "E_diss/E0": _g(o["E_diss_over_E0"]), "L_s (m)": _g(o["L_s"]),
                    "H/L": _g(o["H_over_L"])})
        if family == "s3":
            lo, hi = o["front_speed_ci"]
            row["front speed (m/s)"] = f"{_g(o['front_speed'])} [{_g(lo)}, {_g(hi)}]"
            vp = p_wave_of_packing(fam[tier])
            row["v_p (m/s)"] = _g(vp)
            row["front / v_p"] = _g(o["front_speed"] / vp, 2)
            row["damage by layer (1 = bottom front)"] = " ".join(_g(d, 2) for d in o["damage_layers"])
        if family == "s4":
            # T4-T6 have two joints and a middle sub-block; "-" where there is none
            for g in ("front", "middle", "rear"):
                sb = o["sub_blocks"].get(g, {})
                if not sb:
                    row.update({f"{g} v before -> after (m/s)": "-", f"{g} phi_v": "-",
                                f"{g} phi_E": "-"})
                    continue
                row[f"{g} v before -> after (m/s)"] = f"{_g(sb.get('v_before'))} -> {_g(sb.get('v_after'))}"
                row[f"{g} phi_v"] = _g(sb.get("phi_v"))
                row[f"{g} phi_E"] = _g(sb.get("phi_e"))
            whole = o["sub_blocks"].get("whole", {})
            snap = o.get("sub_blocks_snapshot", {}).get("whole", {})
            row["t_x (ms)"] = _g(1e3 * o["t_after"]) if "t_after" in o else "-"
            row["whole phi_v (px series at t_x)"] = (
                f"{_g(whole.get('phi_v'))} ({_g(o.get('whole_phi_v_series'))})")
            row["whole phi_v at first snapshot past (t, ms)"] = (
                f"{_g(snap.get('phi_v'))} ({_g(1e3 * o['t_after_snapshot'])})"
                if snap and "t_after_snapshot" in o else "-")
        # a resumed run's wall time is that of its last part only
        wall = _g(o["wall_s"] / 60, 3) + (" (last part, resumed)" if o.get("resumed") else "")
        row.update({"balance residual": _g(o["residual"], 2), "wall (min)": wall,
                    "threads": str(o["threads"]), "commit": o["commit"]})
        rows.append(row)
    return rows


@functools.cache
def p_wave_of_packing(scene_name: str) -> float:
    """P-wave speed (m/s) of the S3 block's bonded packing, Zhao et al. 2018 Eqs. 2-3
    (:func:`dem.observables.force_front.packing_p_wave_speed`: the scene's bond modulus and
    grain density, the 2D packing's own porosity).

    One value per scene: the packing is generated before the configuration's joints are
    cut (``dem.scene``, generator ``bonded_block``), so every configuration has the same
    disks and porosity; the scene is loaded once instead of once per table row."""
    import dem
    from dem.observables.force_front import packing_p_wave_speed

    return packing_p_wave_speed(dem.load_scene(scene_name))


def _order(value: float, reference: float) -> str:
    ratio = value / reference
    # three digits: a ratio just above 2 must not print as "2" next to "differs"
    return f"2D/3D = {ratio:.3g} ({'same order' if 0.5 <= ratio <= 2.0 else 'differs'})"


def s2_comparison(out: Path, tier: str = "study") -> list[str]:
    """Sentences comparing the finished S2 runs with Zhao et al. 2017 (what agrees, what not)."""
    fam = FAMILIES["s2"]
    obs = {}
    for v in fam["values"]:
        f = out / fam[tier] / v / "observables.json"
        if f.exists():
            obs[float(v)] = json.loads(f.read_text())
    rv = "zhao2017_reported_values"
    lines = []
    paper = {float(r["slope_deg"]): float(r["dem_ratio"])
             for r in load_table("zhao2017_table2_momentum_boost").rows}
    mid = [b for b in sorted(obs) if 50.0 <= b <= 80.0]
    if len(mid) >= 2:
        bs = [obs[b]["boost"] for b in mid]
        rising = all(b2 > b1 for b1, b2 in zip(bs, bs[1:], strict=False))
        lines.append(f"- boost vs slope over {', '.join(f'{b:g}' for b in mid)} deg: "
                     f"{' : '.join(f'{x:.3g}' for x in bs)} (3D: "
                     f"{' : '.join(f'{paper[b]:.3g}' for b in mid)}) -> "
                     f"{'rises with the slope like the 3D row: trend agrees' if rising else 'does not rise monotonically: trend differs'}")
    for b in mid:
        lines.append(f"- boost at {b:g} deg: {obs[b]['boost']:.3g} vs {paper[b]:.3g}, "
                     + _order(obs[b]["boost"], paper[b]))
    if 90.0 in obs:
        lines.append(f"- boost at 90 deg: {obs[90.0]['boost']:.3g} (3D: inf, p_h0 = 0 before impact)")
    above = [b for b in sorted(obs) if obs[b]["boost"] > 0.05]
    if above:
        crit = ref(rv, "critical_slope_for_boost_min_deg").value
        lines.append(f"- smallest finished slope with a boost > 5 %: {min(above):g} deg (3D: from ~{crit:g} deg;"
                     f" finished slopes {', '.join(f'{b:g}' for b in sorted(obs))})")
    for b in (40.0, 90.0):
        if b in obs:
            z = ref(rv, "damage_ratio", condition=f"slope {b:g} deg").value
            lines.append(f"- damage ratio at {b:g} deg: {obs[b]['damage']:.3g} vs {z:.3g}, "
                         + _order(obs[b]["damage"], z))
    if 70.0 in obs:
        z = ref(rv, "fragmentation_energy_fraction").value
        lines.append(f"- E_frag/E0 at 70 deg: {obs[70.0]['E_frag_over_E0']:.3g} vs {z:.3g}, "
                     + _order(obs[70.0]["E_frag_over_E0"], z))
        z = ref(rv, "dissipated_energy_fraction_min").value
        d = obs[70.0]["E_diss_over_E0"]
        lines.append(f"- E_diss/E0 at 70 deg: {d:.3g} vs >= {z:.2g}: "
                     f"{'agrees' if d >= z else 'below the 3D value'}")
    missing = [v for v in fam["values"] if float(v) not in obs]
    if missing:
        lines.append(f"- not run yet: {', '.join(missing)} deg")
    return lines


def write_table(family: str, out: Path, tier: str = "study") -> str:
    """Print and save the table of ``family`` (markdown and CSV); returns the markdown."""
    rows = table_rows(family, out, tier)
    if not rows:
        raise SystemExit(f"no finished {family} runs under {out} (run them first)")
    cols = list(rows[0])
    md = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    md += ["| " + " | ".join(r.get(c, "-") for c in cols) + " |" for r in rows]
    if family == "s2":
        md += ["", "2D (this table) vs Zhao et al. 2017 (3D DEM; `validation/reference`): trends and "
               "orders of magnitude (same order = within a factor 2):", *s2_comparison(out, tier)]
    text = "\n".join(md) + "\n"
    (out / f"{family}_table.md").write_text(text)
    with (out / f"{family}_table.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)
    print(text)
    return text


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("action", choices=("run", "table", "adopt", "reobserve"))
    p.add_argument("family", choices=tuple(FAMILIES))
    p.add_argument("--values", nargs="+", help="slopes (s2) or configs (s3, s4); default: all")
    p.add_argument("--out", type=Path, default=Path("study_out"))
    p.add_argument("--tier", choices=("study", "ci"), default="study")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--from", dest="source", type=Path,
                   help="adopt: the folder of a finished dem.run (result.npz, meta.json)")
    p.add_argument("--commit", default="unknown", help="adopt: the commit that made that run")
    a = p.parse_args(argv)
    fam = FAMILIES[a.family]
    values = a.values or list(fam["values"])
    bad = [v for v in values if v not in fam["values"]]
    if bad:
        p.error(f"--values {bad}: valid for {a.family} are {list(fam['values'])}")
    if a.action == "adopt":
        if a.source is None or len(values) != 1:
            p.error("adopt needs --from DIR and exactly one --values")
        adopt(a.family, values[0], a.source, a.out, a.tier, a.commit)
    if a.action == "run":
        for v in values:
            run_one(a.family, v, a.out, a.tier, a.threads, not a.quiet)
    if a.action == "reobserve":
        for v in values:
            if (a.out / fam[a.tier] / v / "result.npz").is_file():
                reobserve(a.family, v, a.out, a.tier)
    write_table(a.family, a.out, a.tier)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
