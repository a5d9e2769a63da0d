"""DEM S3 (Zhao et al. 2018, jointed blocks at 70°): what the 2D DEM gives, reported blind.

The paper's results are withheld on purpose (README of the reference): this case reports
the DEM's observables per joint configuration — final damage, damage per subdomain (six
layers from the bottom front to the top rear), boost of all solids and of fragments only,
fragment count and Weibull fit, kinetic-energy density per fragment, runouts L95 and L_c,
and the force-front speed inside the block — and checks what can be checked:

* the energy balance closes (≤ 1 % of E_0) in every run — expected to agree;
* the force front travels at the order of the P-wave speed of a bonded packing,
  v_p = sqrt(E_b/ρ_b (1−ν)/((1+ν)(1−2ν))) with the packing's own porosity (Zhao 2018
  Eqs. 2–3; a factor 2 is the "order"): expected to agree;
* the initial damage D_ini of each configuration vs the paper's Table 2 (an input of the
  paper, not a result): reported, not expected to agree (2D sections of 3D joints).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from validation.cases._dem import BONDED_DEM
from validation.core import Case, Outcome, RunSpec, fmt
from validation.reference import load_table

NAME = "zhao2018_s3_dem"
SCENE = {"fast": "s3_zhao2018", "full": "s3_zhao2018_study"}
CONFIGS = {"fast": ("T1", "T2", "T4", "TJ1"),
           "full": ("T1", "T2", "T3", "T4", "T5", "T6", "TJ1", "TJ2", "TJ3", "TJ4", "TJ5", "TJ6")}
FACTOR = 2.0


def runs(tier: str) -> list[RunSpec]:
    """One run per joint configuration.

    Examples
    --------
    >>> [s.overrides["config"] for s in runs("fast")]
    ['T1', 'T2', 'T4', 'TJ1']
    """
    return [RunSpec(SCENE[tier], {"config": c}) for c in CONFIGS[tier]]


def observe(result: Any) -> dict[str, Any]:
    """The S3 observables of one run (SI units; see the module docstring), from
    :mod:`dem.observables` (block frame and slope of the run's own scene)."""
    from dem.observables import arrival_front_speed, block_frame, damage_by_subdomain
    from dem.observables.momentum import fragment_boost

    s = result.series
    first, last = result.snapshots[0], result.snapshots[-1]
    frame = block_frame(first["x"], first["y"], float(result.param("terrain__slope_deg")),
                        first["radius"])
    sub = damage_by_subdomain(frame.u, frame.v, last["bond_broken"], result.bonds["i"],
                              result.bonds["j"], frame.length, frame.height)
    frags = result.fragments()
    at = result.snapshot_at(result.first_floor_contact()["t"])
    front = arrival_front_speed(at["x"], at["y"], last["stress_arrival_time"])
    boost_fragments, t_fragments = fragment_boost(result)
    runout = result.runout()
    eb = result.energy_balance()
    return {
        "boost": result.momentum_boost(), "t_fragments": t_fragments,
        "boost_fragments": boost_fragments,
        "damage": float(s["damage"][-1]), "damage_layers": [float(d) for d in sub.damage],
        "fragments": len(frags),
        "ke_density_mean": float(np.mean(frags.ke_density)) if len(frags) else float("nan"),
        "L95": runout["L95"], "L_c": runout["L_c"], "front_speed": front.speed,
        "front_speed_ci": (front.speed_low, front.speed_high),
        "residual": float(np.max(np.abs(eb["residual"]))),
    }


def evaluate(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    """Energy balance, front speed vs v_p, D_ini vs Table 2, and the observables table.

    Examples
    --------
    >>> evaluate({}, "fast")  # doctest: +SKIP
    """
    import dem
    from dem.observables.force_front import packing_p_wave_speed

    table2 = {r["test"]: r for r in load_table("zhao2018_table2_joint_configurations").rows}
    rows, detail = [], []
    for spec in runs(tier):
        c = spec.overrides["config"]
        obs = observe(results[spec].payload)
        scene = dem.load_scene(spec.scene, **dict(spec.overrides))
        joints = scene.frames["block"]["joints"]
        vp = packing_p_wave_speed(scene)
        detail.append({
            "config": c, "D_ini": fmt(joints["initial_damage"], 3), "D_ini paper": table2[c]["D_ini"],
            "pieces (>= 10 disks)": joints["n_fragments"], "N paper": table2[c]["N"],
            "D final": fmt(obs["damage"], 3),
            "D per layer (front-bottom -> rear-top)": " ".join(fmt(d, 2) for d in obs["damage_layers"]),
            "boost all": fmt(obs["boost"], 3), "boost fragments": fmt(obs["boost_fragments"], 3),
            "fragments measured at (s after impact)": fmt(obs["t_fragments"], 2),
            "fragments": obs["fragments"], "KE density (J/m^2)": fmt(obs["ke_density_mean"], 3),
            "L95 (m)": fmt(obs["L95"], 3), "L_c (m)": fmt(obs["L_c"], 3),
            "front speed (m/s)": fmt(obs["front_speed"], 4)})
        rows.append(Outcome(NAME, f"{c}: energy balance residual", obs["residual"], 0.0, "E0",
                            "agrees" if obs["residual"] <= 0.01 else "disagrees",
                            "E_0 = E_p + E_k + E_el + E_frag + E_diss, dissipation accumulated "
                            "directly; tolerance 1 % of E_0", expected_to_agree=True))
        ratio = obs["front_speed"] / vp
        rows.append(Outcome(
            NAME, f"{c}: force-front speed vs the P-wave speed of the packing", obs["front_speed"], vp,
            "m/s", "trend agrees" if 1 / FACTOR <= ratio <= FACTOR else "disagrees",
            f"front fitted (Theil-Sen) to each disk's first time with sigma > 5 MPa, 95 % CI "
            f"{fmt(obs['front_speed_ci'][0], 3)}-{fmt(obs['front_speed_ci'][1], 3)} m/s; v_p with the "
            f"2D packing's porosity {fmt(scene.frames['block']['porosity'], 3)}; ratio {fmt(ratio, 3)} "
            f"(same order within a factor {FACTOR:g})", expected_to_agree=True))
        rows.append(Outcome(
            NAME, f"{c}: initial damage D_ini vs Zhao 2018 Table 2", joints["initial_damage"],
            float(table2[c]["D_ini"]), "-", "agrees" if abs(joints["initial_damage"] - float(table2[c]["D_ini"]))
            <= 0.5 * max(float(table2[c]["D_ini"]), 0.02) else "disagrees",
            "an input of the paper (its 3D joints); ours are 2D sections with 3 mm bands "
            "(and one TJ spacing rule for every set), so the bonded fraction a joint removes differs",
            expected_to_agree=False))
    rows.append(Outcome(NAME, "observables per configuration (reported, no published values given)",
                        f"{len(detail)} configurations", "-", "-", "agrees",
                        "see the table: what the 2D DEM gives, for comparison elsewhere",
                        table=detail, expected_to_agree=False))
    return rows


CASES = [
    Case(
        name=NAME,
        claim="The jointed-block DEM of S3 closes its energy balance and carries a force front at the "
        "P-wave speed of the packing; its observables per configuration are reported.",
        compares="DEM reported (no published values)",
        evaluate=evaluate,
        runs=runs,
        requires=(BONDED_DEM,),
        expected_to_agree=True,
    )
]
