"""DEM S4 (Lin et al. 2022, jointed block through a curved transition), reported blind.

Per configuration (T1–T6: one or two joints of strength 0, 4.39 or 8.61 MPa) the case
reports the mean horizontal velocity and kinetic energy of the front and rear sub-blocks
(and the middle one with two joints) and of the whole block **before** and **after** the
transition, their ratios φ_v = (v_af − v_be)/v_be and φ_e = (E_af − E_be)/E_be, the strain
(elastic) energy, slip and dashpot dissipation and the broken-bond count.  Our operational
definitions (the paper's results are withheld): *before* is the last snapshot before any
disk reaches the arc, *after* the first snapshot at which the front sub-block's mass
centre has passed the end of the arc (the front is on the floor; the last snapshot if
never); sub-blocks are the disks on either side of the joints in the block frame at t = 0.

Checks: the energy balance closes (≤ 1 % of E_0) — expected to agree; the rest is reported.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from validation.cases._dem import BONDED_DEM
from validation.core import Case, Outcome, RunSpec, fmt

NAME = "lin2022_s4_dem"
SCENE = {"fast": "s4_lin2022", "full": "s4_lin2022_study"}
CONFIGS = {"fast": ("T1", "T3", "T4", "T6"), "full": ("T1", "T2", "T3", "T4", "T5", "T6")}
SLOPE_DEG = 30.0


def runs(tier: str) -> list[RunSpec]:
    """One run per joint configuration.

    Examples
    --------
    >>> [s.overrides["config"] for s in runs("fast")]
    ['T1', 'T3', 'T4', 'T6']
    """
    return [RunSpec(SCENE[tier], {"config": c}) for c in CONFIGS[tier]]


def _arc_ends(scene_table: Mapping[str, Any]) -> tuple[float, float]:
    """x (m) where the curved transition starts and ends (tangent points at a = R tan(β/2)
    from the corner, :func:`dem.geometry.kink_terrain`); the kink (0, 0) without an arc.

    Examples
    --------
    >>> [round(v, 6) for v in _arc_ends({"terrain": {"slope_deg": 90.0, "arc_radius": 1.0}})]
    [-0.0, 1.0]
    """
    t = scene_table.get("terrain") or {}
    radius = float(t.get("arc_radius", 0.0))
    if radius <= 0.0:
        return 0.0, 0.0
    b = np.radians(float(t["slope_deg"]))
    a = radius * np.tan(b / 2.0)
    return float(-a * np.cos(b)), float(a)


def observe(result: Any, config: str) -> dict[str, Any]:
    """Sub-block velocity and energy changes and the energy terms of one run (SI)."""
    from dem.analysis import block_frame, velocity_change

    x_in, x_out = _arc_ends(result.scene)
    snaps = result.snapshots
    first = snaps[0]
    frame = block_frame(first["x"], first["y"], SLOPE_DEG, first["radius"])
    n_joints = 1 if config in ("T1", "T2", "T3") else 2
    edges = np.linspace(0.0, frame.length, n_joints + 2)[1:-1]
    part = np.digitize(frame.u, edges)  # 0 = front (nearest the kink), n_joints = rear
    names = {0: "front", n_joints: "rear"}
    if n_joints == 2:
        names[1] = "middle"
    groups = np.array([names[int(p)] for p in part])
    before = next((s for s in reversed(snaps) if np.all(s["x"] + s["radius"] < x_in)), first)
    front = groups == "front"
    m = first["mass"]

    def front_x(sn: Mapping[str, Any]) -> float:
        return float(np.sum(m[front] * sn["x"][front]) / np.sum(m[front]))

    after = next((s for s in snaps if front_x(s) > x_out), snaps[-1])
    ch = velocity_change(before["vx"], after["vx"], first["mass"], groups,
                         vy_before=before["vy"], vy_after=after["vy"])
    s = result.series
    k_after = int(np.argmin(np.abs(s["t"] - float(after["t"]))))
    eb = result.energy_balance()
    return {
        "t_before": float(before["t"]), "t_after": float(after["t"]), "changes": ch,
        "elastic": float(s["elastic"][k_after]),
        "slip": float(s["dissipated_friction"][k_after]),
        "dashpot": float(s["dissipated_damping"][k_after]),
        "broken": int(round(float(s["damage"][k_after]) * result.meta["n_bonds"])),
        "residual": float(np.max(np.abs(eb["residual"]))),
    }


def evaluate(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    """Energy balance per configuration and the reported sub-block table.

    Examples
    --------
    >>> evaluate({}, "fast")  # doctest: +SKIP
    """
    rows, detail = [], []
    for spec in runs(tier):
        c = spec.overrides["config"]
        obs = observe(results[spec].payload, c)
        for label, g in obs["changes"].items():
            detail.append({"config": c, "part": label, "v_before (m/s)": fmt(g.v_before, 4),
                           "v_after (m/s)": fmt(g.v_after, 4), "phi_v": fmt(g.phi_v, 3),
                           "E_before (J/m)": fmt(g.E_before, 4), "E_after (J/m)": fmt(g.E_after, 4),
                           "phi_e": fmt(g.phi_e, 3)})
        detail.append({"config": c, "part": "energies at 'after'",
                       "v_before (m/s)": f"t = {fmt(obs['t_before'], 3)} s",
                       "v_after (m/s)": f"t = {fmt(obs['t_after'], 3)} s",
                       "phi_v": f"strain {fmt(obs['elastic'], 3)} J/m",
                       "E_before (J/m)": f"slip {fmt(obs['slip'], 3)} J/m",
                       "E_after (J/m)": f"dashpot+local {fmt(obs['dashpot'], 3)} J/m",
                       "phi_e": f"broken bonds {obs['broken']}"})
        rows.append(Outcome(NAME, f"{c}: energy balance residual", obs["residual"], 0.0, "E0",
                            "agrees" if obs["residual"] <= 0.01 else "disagrees",
                            "E_0 = E_p + E_k + E_el + E_frag + E_diss; tolerance 1 % of E_0",
                            expected_to_agree=True))
    rows.append(Outcome(NAME, "front/rear sub-block velocity and energy changes (reported)",
                        f"{len(runs(tier))} configurations", "-", "-", "agrees",
                        "see the table: what the 2D DEM gives (per metre of width, T = 1 m)",
                        table=detail, expected_to_agree=False))
    return rows


CASES = [
    Case(
        name=NAME,
        claim="The jointed-block DEM of S4 closes its energy balance; its front/rear sub-block "
        "velocity and energy changes through the curved transition are reported.",
        compares="DEM reported (no published values)",
        evaluate=evaluate,
        runs=runs,
        requires=(BONDED_DEM,),
        expected_to_agree=True,
    )
]
