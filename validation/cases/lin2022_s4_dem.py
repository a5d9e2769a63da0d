"""DEM S4 (Lin et al. 2022, jointed block through a curved transition), reported blind.

Per configuration (T1–T6: one or two joints of strength 0, 4.39 or 8.61 MPa) the case
reports the mean horizontal velocity and kinetic energy of the front and rear sub-blocks
(and the middle one with two joints) and of the whole block **before** and **after** the
transition, their ratios φ_v = (v_af − v_be)/v_be and φ_e = (E_af − E_be)/E_be, the strain
(elastic) energy, slip and dashpot dissipation and the broken-bond count.  Our operational
definitions (the paper's results are withheld): *before* is the last snapshot before any
disk reaches the arc; *after* is the moment t_x at which the front sub-block's mass centre
passes the end of the arc (the front is on the floor), found by linear interpolation
between the two snapshots that bracket it, with every disk's velocity interpolated the
same way (:func:`crossing`); sub-blocks are the disks on either side of the joints in the
block frame at t = 0.  The block decelerates fast there (φ_v of the whole block moves by
0.04–0.14 between snapshots 0.5 ms apart), so the first snapshot past the arc — the
definition used up to session 5, still reported as ``changes_snapshot`` — depended on where
the snapshot grid fell; the interpolation is checked against the whole block's momentum
series, sampled 25× more often (``whole_phi_v_series``; they agree within 0.01 at study size).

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
#: largest accepted difference between the whole block's φ_v at t_x from the interpolated
#: snapshots and from its momentum series (absolute; the effect removed is 0.04–0.14)
INTERP_TOL = 0.02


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


def crossing(times: Any, values: Any, level: float) -> tuple[int, float, float]:
    """First upward crossing of ``level`` by a sampled ``values(t)``: ``(k, a, t_x)`` with
    ``values`` passing ``level`` between samples ``k - 1`` and ``k``, ``a`` in (0, 1] the
    linear-interpolation weight of sample ``k`` and ``t_x`` the interpolated time (s).
    ``k = 0, a = 1`` if the first sample is already past; ``(-1, 1.0, times[-1])`` if
    it is never passed (the caller then uses the last sample).

    Examples
    --------
    >>> crossing([0.0, 1.0, 2.0], [0.0, 2.0, 4.0], 3.0)
    (2, 0.5, 1.5)
    >>> crossing([0.0, 1.0], [0.0, 1.0], 5.0)
    (-1, 1.0, 1.0)
    """
    t = np.asarray(times, dtype=float)
    v = np.asarray(values, dtype=float)
    past = np.flatnonzero(v > level)
    if past.size == 0:
        return -1, 1.0, float(t[-1])
    k = int(past[0])
    if k == 0:
        return 0, 1.0, float(t[0])
    a = float((level - v[k - 1]) / (v[k] - v[k - 1]))
    return k, a, float(t[k - 1] + a * (t[k] - t[k - 1]))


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

    times = [float(sn["t"]) for sn in snaps]
    k, a, t_x = crossing(times, [front_x(sn) for sn in snaps], x_out)
    after = snaps[k] if k >= 0 else snaps[-1]          # first snapshot past the arc
    prev = snaps[k - 1] if k > 0 else after
    # every disk's velocity at t_x, interpolated between the bracketing snapshots
    vx_x = (1.0 - a) * prev["vx"] + a * after["vx"]
    vy_x = (1.0 - a) * prev["vy"] + a * after["vy"]
    ch = velocity_change(before["vx"], vx_x, first["mass"], groups,
                         vy_before=before["vy"], vy_after=vy_x)
    ch_snap = velocity_change(before["vx"], after["vx"], first["mass"], groups,
                              vy_before=before["vy"], vy_after=after["vy"])
    s = result.series
    k_after = int(np.argmin(np.abs(s["t"] - t_x)))
    whole_series = float("nan")
    if "px_block" in s:
        # the same whole-block change from the block's momentum series (output cadence)
        px_b = np.asarray(s["px_block"], dtype=float)
        t_s = np.asarray(s["t"], dtype=float)
        p_be = float(np.interp(float(before["t"]), t_s, px_b))
        whole_series = float(np.interp(t_x, t_s, px_b)) / p_be - 1.0 if p_be != 0.0 else float("nan")
    eb = result.energy_balance()
    return {
        "t_before": float(before["t"]), "t_after": t_x, "t_after_snapshot": float(after["t"]),
        "changes": ch, "changes_snapshot": ch_snap, "whole_phi_v_series": whole_series,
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
        w_int, w_ser = obs["changes"]["whole"].phi_v, obs["whole_phi_v_series"]
        detail.append({"config": c, "part": "whole, check",
                       "v_before (m/s)": f"t_x = {fmt(obs['t_after'], 3)} s",
                       "v_after (m/s)": f"snapshot {fmt(obs['t_after_snapshot'], 3)} s",
                       "phi_v": f"series {fmt(w_ser, 3)}",
                       "E_before (J/m)": f"at snapshot: phi_v {fmt(obs['changes_snapshot']['whole'].phi_v, 3)}",
                       "E_after (J/m)": "", "phi_e": ""})
        if np.isfinite(w_ser):
            rows.append(Outcome(
                NAME, f"{c}: whole-block phi_v at t_x, snapshots interpolated vs px series",
                w_int, w_ser, "-", "agrees" if abs(w_int - w_ser) <= INTERP_TOL else "disagrees",
                f"|difference| <= {INTERP_TOL} (the snapshot-to-snapshot change is 0.04-0.14)",
                expected_to_agree=True))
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
        claim="The jointed-block DEM of S4 closes its energy balance; the whole block's velocity "
        "change at the moment the front leaves the arc, interpolated between snapshots, matches "
        "its momentum series; its front/rear sub-block velocity and energy changes through the "
        "curved transition are reported.",
        compares="DEM reported (no published values)",
        evaluate=evaluate,
        runs=runs,
        requires=(BONDED_DEM,),
        expected_to_agree=True,
    )
]
