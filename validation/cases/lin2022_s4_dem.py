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
same way; sub-blocks are the disks on either side of the joints in the block frame at
t = 0.  The block decelerates fast there (φ_v of the whole block moves by 0.04–0.14
between snapshots 0.5 ms apart), so the first snapshot past the arc — still reported as
``changes_snapshot`` — depends on where the snapshot grid falls; the interpolation is
checked against the whole block's momentum series, sampled 25× more often
(``whole_phi_v_series``; they agree within 0.01 at study size).

The measures are :func:`dem.observables.sub_blocks.transition_changes`.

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


def evaluate(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    """Energy balance per configuration and the reported sub-block table.

    Examples
    --------
    >>> evaluate({}, "fast")  # doctest: +SKIP
    """
    from dem.observables.sub_blocks import transition_changes

    rows, detail = [], []
    for spec in runs(tier):
        c = spec.overrides["config"]
        obs = transition_changes(results[spec].payload)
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
