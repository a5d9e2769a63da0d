"""DEM S4 (Lin et al. 2022, jointed block through a curved transition), with spreads.

Lin's published φ values are withheld (README of the reference): every row here is what the
2D DEM gives, ``measured`` (or an internal check), never compared with the paper.  Numbers
compared between configurations are the mean ± sample standard deviation over the packing
seeds ``SEEDS`` at CI size (:mod:`validation.spread`; ``ENSEMBLE`` names the configurations
run over all seeds in each tier); a difference smaller than the combined spread is reported
as "not resolved".

**The paper's measure** (:func:`dem.observables.separation.separation`): the separation
event is the first time from which a pair of monitoring particles facing each other across
the (front) joint differ in speed by ≥ 0.05 √(2 g' H) for ≥ 0.1 ms — Lin's "S2 is the time
when the velocities of particles P3 and P6 bifurcated"; *before* is that event and *after*
the event plus Lin's transient cracking stage, 0.00257 (2H/g')^½ = 28.4 µs (§3.1).  Per
configuration: the separation time, φ_v = (v_af − v_be)/v_be of the whole block and of the
front and rear sub-blocks (with two joints "rear" is everything behind the front joint),
φ_E the same for the kinetic energy, and whether the joint cracks (the bonded pieces of the
front and rear sub-blocks part within the run; counted over the seeds).  A run without an
event within its 8 ms gives no φ (counted in n).

**The earlier measure** (:func:`dem.observables.sub_blocks.transition_changes`, kept as a
named row): from the last snapshot before any disk reaches the arc to the moment t_x the
front sub-block's mass centre passes the end of the arc (interpolated between snapshots).
That window holds the whole arc friction, so it gives φ_v an order of magnitude larger than
the 28.4 µs window at the separation: the measure depends on its window far more than on the
joints, and no uncertainty of it is claimed beyond the seed spread.  Its interpolation is
checked against the whole block's momentum series (sampled 25× more often): that check
bounds the interpolation, not the measure.

Checks: the energy balance closes (≤ 1 % of E_0) in every run — expected to agree.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from validation.cases._dem import BONDED_DEM
from validation.core import Case, Outcome, RunSpec, fmt
from validation.spread import Spread, difference, spread

NAME = "lin2022_s4_dem"
SCENE = {"fast": "s4_lin2022", "full": "s4_lin2022_study"}
#: the CI scene (8 ms: T1's separation comes as late as ~6 ms, T3's crack ~7 ms)
CI_SCENE = "s4_lin2022"
CONFIGS = {"fast": ("T1", "T3", "T4", "T6"), "full": ("T1", "T2", "T3", "T4", "T5", "T6")}
#: packing seeds of every ensemble (the scene's ``seed`` override)
SEEDS = (1, 2, 3)
#: configurations run over all of ``SEEDS`` at CI size; the others of the tier with seed 1
ENSEMBLE = {"fast": ("T1", "T3"), "full": ("T1", "T2", "T3", "T4", "T5", "T6")}
#: largest accepted difference between the whole block's φ_v at t_x from the interpolated
#: snapshots and from its momentum series (absolute; the effect removed is 0.04–0.14)
INTERP_TOL = 0.02


def runs(tier: str) -> list[RunSpec]:
    """The runs of a tier: at CI size every configuration of ``ENSEMBLE`` with each seed of
    ``SEEDS`` and the tier's other configurations with seed 1; ``--full`` adds one
    study-size run per configuration.

    Examples
    --------
    >>> [(s.overrides["config"], s.overrides["seed"]) for s in runs("fast")]
    [('T1', 1), ('T1', 2), ('T1', 3), ('T3', 1), ('T3', 2), ('T3', 3), ('T4', 1), ('T6', 1)]
    """
    out = []
    for c in CONFIGS[tier]:
        for s in (SEEDS if c in ENSEMBLE[tier] else SEEDS[:1]):
            out.append(RunSpec(CI_SCENE, {"config": c, "seed": s}))
    if tier == "full":
        out += [RunSpec(SCENE["full"], {"config": c}) for c in CONFIGS["full"]]
    return out


#: joints per configuration (Lin 2022: T1–T3 one joint, T4–T6 two)
N_JOINTS = {"T1": 1, "T2": 1, "T3": 1, "T4": 2, "T5": 2, "T6": 2}
#: configurations whose joints are bonds of reduced cohesion (the others are debonded)
BONDED_JOINTS = ("T2", "T3", "T5", "T6")
#: the parts whose φ are reported (two joints: "behind" = middle + rear, as "rear")
PARTS = ("whole", "front", "rear")


def observe(result: Any, config: str) -> dict[str, Any]:
    """The separation measure and the arc-window measure of one run (module docstring).

    Parameters
    ----------
    result : dem.Result
        A run of ``s4_lin2022`` or ``s4_lin2022_study`` with configuration ``config``.
    config : str
        T1–T6 (its number of joints picks the sub-blocks).

    Returns
    -------
    dict
        ``t_sep`` (s), ``cracked``, ``t_complete``, ``t_first_break``, ``window`` (s),
        ``late``, ``phi_v <part>`` and ``phi_E <part>`` at the separation event and
        ``arc phi_v <part>``, ``arc phi_E <part>`` over the arc window (part: whole, front,
        rear; with two joints rear = middle + rear), ``arc`` and ``residual``.

    Examples
    --------
    >>> sorted(N_JOINTS) == ["T1", "T2", "T3", "T4", "T5", "T6"]  # the configurations
    True
    """
    from dem.observables.separation import separation
    from dem.observables.sub_blocks import transition_changes

    sep = separation(result, n_joints=N_JOINTS[config])
    arc = transition_changes(result)
    ch = dict(sep.changes)
    if "behind" in ch:
        ch["rear"] = ch["behind"]
    nan = float("nan")
    out: dict[str, Any] = {
        "t_sep": sep.t_separation, "cracked": sep.cracked, "t_complete": sep.t_complete,
        "t_first_break": sep.t_first_break, "window": sep.window,
        "late": bool(sep.extra.get("window_past_end", False)),
        "arc": arc, "residual": float(arc["residual"]),
    }
    for part in PARTS:
        g = ch.get(part)
        out[f"phi_v {part}"] = g.phi_v if g is not None else nan
        out[f"phi_E {part}"] = g.phi_e if g is not None else nan
        a = arc["changes"].get(part)
        out[f"arc phi_v {part}"] = a.phi_v if a is not None else nan
        out[f"arc phi_E {part}"] = a.phi_e if a is not None else nan
    return out


def _row(quantity: str, s: Spread, unit: str, why: str, digits: int = 3) -> Outcome:
    return Outcome(NAME, quantity, s.mean, "-", unit, "measured",
                   f"mean ± sd over seeds {SEEDS}: {s.text(digits, unit)}; {why}",
                   expected_to_agree=False, source="internal", citation="our DEM")


def _ensemble_rows(c: str, obs: list[dict[str, Any]]) -> list[Outcome]:
    rows = []
    win = fmt(1e6 * obs[0]["window"], 3)
    nj = "front joint" if N_JOINTS[c] == 2 else "joint"
    rows.append(_row(f"{c}: separation time (monitoring speeds split across the {nj})",
                     spread(1e3 * o["t_sep"] for o in obs), "ms",
                     "first pair of monitoring particles (2 mean diameters either side) whose "
                     "speeds differ by >= 0.05 sqrt(2 g' H) for >= 0.1 ms; a run without one "
                     "within 8 ms is counted in n; Lin's published values withheld"))
    for q in ("phi_v", "phi_E"):
        for part in PARTS:
            rows.append(_row(f"{c}: {q} {part}, separation window ({win} µs)",
                             spread(o[f"{q} {part}"] for o in obs), "-",
                             "before = the separation event, after = it + Lin's cracking stage "
                             "0.00257 (2H/g')^0.5; not compared (Lin's values withheld)"))
    if c in BONDED_JOINTS:
        n_cr = sum(bool(o["cracked"]) for o in obs)
        tc = spread(1e3 * o["t_complete"] for o in obs)
        tb = spread(1e3 * o["t_first_break"] for o in obs)
        rows.append(Outcome(
            NAME, f"{c}: the {nj} cracks within the run (seeds)", f"{n_cr} of {len(obs)}", "-",
            "-", "measured",
            f"complete fracture (the bonded pieces of the front and rear sub-blocks part) in "
            f"{n_cr} of {len(obs)} seeds {SEEDS}, at {tc.text(3, 'ms')}; first broken bond "
            f"across it at {tb.text(3, 'ms')}", expected_to_agree=False, source="internal",
            citation="our DEM"))
    arc = spread(o["arc phi_v whole"] for o in obs)
    sep = spread(o["phi_v whole"] for o in obs)
    rows.append(_row(
        f"{c}: phi_v whole, earlier arc-window measure", arc, "-",
        "before = the last snapshot above the arc, after = the front sub-block's centre leaves "
        f"the arc (t_x, {spread(1e3 * o['arc']['t_after'] for o in obs).text(3, 'ms')}); the "
        f"window holds the whole arc friction: the separation window gives {sep.text(2)}, "
        f"{fmt(abs(arc.mean) / abs(sep.mean) if sep.mean else math.inf, 2)} times less: the window, not the joint, sets phi"))
    return rows


def _difference_rows(a: str, b: str, obs: Mapping[str, list[dict[str, Any]]]) -> list[Outcome]:
    rows = []
    for part in PARTS:
        sa = spread(o[f"phi_v {part}"] for o in obs[a])
        sb = spread(o[f"phi_v {part}"] for o in obs[b])
        d = difference(sa, sb)
        rows.append(Outcome(
            NAME, f"{a} - {b}: phi_v {part}, separation window", d.value, 0.0, "-", "measured",
            f"{a} {sa.text(2)}, {b} {sb.text(2)}; difference {d.text(2)}: resolved only when "
            "larger than the combined spread sqrt(sd_a^2 + sd_b^2)", expected_to_agree=False,
            source="internal", citation="our DEM"))
    return rows


def _table_rows(c: str, label: str, obs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    def sp(key: str, scale: float = 1.0) -> str:
        return spread(scale * float(o[key]) for o in obs).text(3)

    row = {"config": c, "runs": label, "t_sep (ms)": sp("t_sep", 1e3),
           "joint cracks": (f"{sum(bool(o['cracked']) for o in obs)} of {len(obs)}"
                            if c in BONDED_JOINTS else "debonded")}
    for q in ("phi_v", "phi_E"):
        for part in PARTS:
            row[f"{q} {part}"] = sp(f"{q} {part}")
    for part in PARTS:
        row[f"arc-window phi_v {part}"] = sp(f"arc phi_v {part}")
    row["arc-window t_x (ms)"] = spread(1e3 * o["arc"]["t_after"] for o in obs).text(3)
    return [row]


def _check_rows(c: str, label: str, o: Mapping[str, Any]) -> list[Outcome]:
    rows = []
    arc = o["arc"]
    w_int, w_ser = arc["changes"]["whole"].phi_v, arc["whole_phi_v_series"]
    if np.isfinite(w_ser):
        rows.append(Outcome(
            NAME, f"{c}{label}: whole-block phi_v at t_x, snapshots interpolated vs px series",
            w_int, w_ser, "-", "agrees" if abs(w_int - w_ser) <= INTERP_TOL else "disagrees",
            f"|difference| <= {INTERP_TOL} (the snapshot-to-snapshot change is 0.04-0.14): "
            "bounds the interpolation of the arc-window measure, not its dependence on the window",
            expected_to_agree=True, source="internal", citation="the run's momentum series"))
    return rows


def evaluate(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    """Energy balances, the separation measure with spreads, the arc-window measure and the
    reported sub-block table (module docstring).

    Examples
    --------
    >>> evaluate({}, "fast")  # doctest: +SKIP
    """
    rows: list[Outcome] = []
    table: list[dict[str, Any]] = []
    obs: dict[str, list[dict[str, Any]]] = {}
    for c in CONFIGS[tier]:
        seeds = SEEDS if c in ENSEMBLE[tier] else SEEDS[:1]
        obs[c] = [observe(results[RunSpec(CI_SCENE, {"config": c, "seed": s})].payload, c)
                  for s in seeds]
        res = max(o["residual"] for o in obs[c])
        rows.append(Outcome(NAME, f"{c}: energy balance residual (largest over seeds)", res, 0.0,
                            "E0", "agrees" if res <= 0.01 else "disagrees",
                            "E_0 = E_p + E_k + E_el + E_frag + E_diss; tolerance 1 % of E_0 in "
                            f"every run (seeds {seeds})", expected_to_agree=True,
                            source="internal", citation="energy balance of the run"))
        rows += _check_rows(c, "", obs[c][0])
        if c in ENSEMBLE[tier]:
            rows += _ensemble_rows(c, obs[c])
        table += _table_rows(c, f"CI, seeds {','.join(map(str, seeds))}"
                             + ("" if len(seeds) > 1 else " (one run: no spread)"), obs[c])
    ens = [c for c in CONFIGS[tier] if c in ENSEMBLE[tier]]
    for b in ens[1:]:
        rows += _difference_rows(b, ens[0], obs)
    if tier == "full":
        for c in CONFIGS["full"]:
            o = observe(results[RunSpec(SCENE["full"], {"config": c})].payload, c)
            rows.append(Outcome(NAME, f"{c}: energy balance residual (study size)", o["residual"],
                                0.0, "E0", "agrees" if o["residual"] <= 0.01 else "disagrees",
                                "tolerance 1 % of E_0", expected_to_agree=True,
                                source="internal", citation="energy balance of the run"))
            rows += _check_rows(c, " (study size)", o)
            table += _table_rows(c, "study size, one run (seed 1): no spread", [o])
    rows.append(Outcome(NAME, "front/rear sub-block velocity and energy changes (reported)",
                        f"{len(CONFIGS[tier])} configurations", "-", "-", "measured",
                        "see the table: what the 2D DEM gives (per metre of width, T = 1 m), "
                        "both measures", table=table, expected_to_agree=False,
                        source="internal", citation="our DEM",
                        caption="mean ± sample sd over seeds (n = runs with a value / runs); "
                        "phi: separation window (28.4 µs at the event) unless named arc-window"))
    return rows


CASES = [
    Case(
        name=NAME,
        claim="The jointed-block DEM of S4 closes its energy balance; the sub-blocks' velocity "
        "and energy changes at the separation event (Lin's stage window) and through the arc "
        "(the earlier window) are given with their spreads over seeds.",
        compares="DEM reported (no published values)",
        evaluate=evaluate,
        runs=runs,
        requires=(BONDED_DEM,),
        expected_to_agree=True,
        citation="our DEM",
    )
]
