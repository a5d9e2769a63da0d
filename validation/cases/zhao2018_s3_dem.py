"""DEM S3 (Zhao et al. 2018, jointed blocks at 70°): what the 2D DEM gives, with spreads.

The paper's results are withheld on purpose (README of the reference).  Every DEM number
here is the mean ± sample standard deviation over the packing seeds ``SEEDS`` at CI size
(:mod:`validation.spread`); a difference between configurations smaller than the combined
spread is reported as "not resolved".  Rows:

* **the intact block's force front in the paper's reading** (T1;
  :func:`dem.observables.force_front_paper.paper_front`: a 5 N force-intensity front, curves
  every 10 μs, first wave only, near-field slope over the first half of the block) from a
  short run with snapshots every 2 μs (``FRONT_RUN``), compared with Zhao 2018 Eq. 2 from
  the paper's own constants (E_b = 1.67 GPa and n = 0.41 from §2, ν = 0.25 and
  ρ_s = 2650 kg/m³ from Table 1: 1132 m/s) under the tolerance ``EQ2_RTOL``; with the ratio
  to the long-wave speed of a straight chain of our bonded disks, 2 √((E + E_b)/(π ρ)), the
  measured reason for the gap (our 2D contact-stiffness mapping, E = k_n / T);
* the **earlier front measure** (each disk's first time above 5 MPa over the whole run and
  block, Theil–Sen; :func:`dem.observables.arrival_front_speed`), named and measured: it
  mixes the first wave with the later bulk loading and is not the paper's number;
* **T2's joint**: the time the first wave takes through the joint zone (the 3 mm band and
  one band width either side) and the intact block's time through the same zone, measured;
* **D_ini** vs the paper's Table 2 (an input of the paper): the gouge construction's count
  ``frames.block.gouge.initial_damage`` where the scene makes gouge (gouge disks form no
  bonds, so the bonds effect's own count is ≈ 0 there), else the joints' count;
* the **energy balance** of every run (≤ 1 % of E_0, internal);
* the **boost** difference of each jointed configuration from T1, and a table of the
  observables per configuration (damage, boosts, fragments, runouts) with their spreads.

The P-wave speed of our own packing (Eq. 2 with our bond modulus and 2D porosity) is a
property of the model, not an independent reference, and is not compared with.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from validation.cases._dem import BONDED_DEM
from validation.core import Case, Outcome, RunSpec, fmt
from validation.reference import load_table
from validation.spread import Spread, difference, spread

NAME = "zhao2018_s3_dem"
SCENE = {"fast": "s3_zhao2018", "full": "s3_zhao2018_study"}
#: the CI scene: every seed ensemble runs at this size
CI_SCENE = "s3_zhao2018"
CONFIGS = {"fast": ("T1", "T2", "T4", "TJ1"),
           "full": ("T1", "T2", "T3", "T4", "T5", "T6", "TJ1", "TJ2", "TJ3", "TJ4", "TJ5", "TJ6")}
#: packing seeds of every ensemble (the scene's ``seed`` override)
SEEDS = (1, 2, 3)
#: the short run of the paper's front measure: the first wave (~60 us after first contact)
#: with snapshots every 2 us (the measure needs <= half its 10 us curve spacing)
FRONT_RUN = {"duration": 6e-4, "front_cadence": 2e-6}
FRONT_CONFIGS = {"fast": ("T1", "T2"), "full": ("T1", "T2", "T3")}


def runs(tier: str) -> list[RunSpec]:
    """The runs of a tier: per configuration and seed a whole run of the CI scene, and
    short front runs (T1, T2; with ``--full`` also T3) per seed; ``--full`` adds one
    study-size run per configuration.

    Examples
    --------
    >>> specs = runs("fast")
    >>> len(specs), sorted({s.overrides["config"] for s in specs})
    (18, ['T1', 'T2', 'T4', 'TJ1'])
    >>> sum("front_cadence" in s.overrides for s in specs)
    6
    """
    out = [RunSpec(CI_SCENE, {"config": c, "seed": s}) for c in CONFIGS[tier] for s in SEEDS]
    out += [RunSpec(CI_SCENE, {"config": c, "seed": s, **FRONT_RUN})
            for c in FRONT_CONFIGS[tier] for s in SEEDS]
    if tier == "full":
        out += [RunSpec(SCENE["full"], {"config": c}) for c in CONFIGS["full"]]
    return out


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


#: Zhao 2018 Eq. 2 from the paper's constants: E_b, n (§2), ν, ρ_s (Table 1)
EQ2_CONSTANTS = (1.67e9, 0.25, 0.41, 2650.0)
EQ2_CITATION = "Zhao 2018 Eq. 2 (E_b, n from §2; ν, ρ from Table 1)"
#: accepted relative difference of the near-field speed from Eq. 2: the 5 N threshold's
#: per-contact mapping moves our speed by ±10 % for a factor 2 either way, and the paper
#: reads its speed from curves 10 μs apart (2–3 curves in the near field of our block)
EQ2_RTOL = 0.2
#: joint band width of the Zhao 2018 joints (m; its §2: "a 3 mm thickness")
JOINT_WIDTH = 3e-3


def _run(results: Mapping[RunSpec, Any], scene: str, overrides: Mapping[str, Any]) -> Any:
    return results[RunSpec(scene, dict(overrides))].payload


def chain_wave_speed(contact_modulus: float, bond_modulus: float, density: float) -> float:
    """Long-wave speed (m/s) of a straight chain of equal bonded disks, 2 √((E + E_b)/(π ρ)).

    A chain of disks of radius R and thickness T, each of mass ρ π R² T, joined by the
    contact spring k_n = E T and the bond spring E_b T in parallel, spaced 2R: its long-wave
    speed 2R √(k/m) = 2 √((E + E_b)/(π ρ)) depends on neither R nor T.

    Parameters
    ----------
    contact_modulus : float
        E = k_n / T (Pa, > 0).
    bond_modulus : float
        E_b (Pa, ≥ 0).
    density : float
        ρ (kg/m³, > 0).

    Returns
    -------
    float

    Examples
    --------
    >>> round(chain_wave_speed(5e9, 1.25e9, 2650.0))     # the S3 scenes
    1733
    """
    e, eb, rho = float(contact_modulus), float(bond_modulus), float(density)
    if not (math.isfinite(e) and e > 0 and math.isfinite(eb) and eb >= 0
            and math.isfinite(rho) and rho > 0):
        raise ValueError(f"chain_wave_speed: need E > 0, E_b >= 0, rho > 0 (Pa, Pa, kg/m^3); "
                         f"got {contact_modulus!r}, {bond_modulus!r}, {density!r}")
    return 2.0 * math.sqrt((e + eb) / (math.pi * rho))


def initial_damage(frames: Mapping[str, Any]) -> float:
    """D_ini of a block's frames: the gouge construction's count where the scene made gouge,
    else the joints' count (debonded / all bonds of the packing).

    Gouge disks form no bonds, so ``frames["joints"]["initial_damage"]`` (counted on the
    bonds the block has) is ≈ 0 with gouge; ``frames["gouge"]["initial_damage"]`` counts the
    debonded bonds on the packing before the gouge was made.

    Examples
    --------
    >>> initial_damage({"joints": {"initial_damage": 0.007},
    ...                 "gouge": {"initial_damage": 0.39}})
    0.39
    >>> initial_damage({"joints": {"initial_damage": 0.05}, "gouge": None})
    0.05
    """
    gouge = frames.get("gouge")
    if gouge and math.isfinite(float(gouge.get("initial_damage", math.nan))):
        return float(gouge["initial_damage"])
    joints = frames.get("joints") or {}
    return float(joints.get("initial_damage", 0.0))


def _front(result: Any, config: str) -> Any:
    """The paper's front measure of a run, with the joint cuts of ``config``."""
    from dem.observables.force_front_paper import paper_front, run_joint_cuts

    return paper_front(result, run_joint_cuts(result, config), cut_width=JOINT_WIDTH)


def _measured(quantity: str, s: Spread, unit: str, why: str, digits: int = 3,
              reference: float | str | None = "-") -> Outcome:
    return Outcome(NAME, quantity, s.mean, reference, unit, "measured",
                   f"mean ± sd over seeds {SEEDS}: {s.text(digits, unit)}; {why}",
                   expected_to_agree=False, source="internal", citation="our DEM")


def _front_rows(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    from dem.observables.force_front_paper import eq2_p_wave_speed

    rows: list[Outcome] = []
    t1 = [_run(results, CI_SCENE, {"config": "T1", "seed": s, **FRONT_RUN}) for s in SEEDS]
    near = spread(_front(r, "T1").near_field_speed for r in t1)
    v_eq2 = eq2_p_wave_speed(*EQ2_CONSTANTS)
    r0 = t1[0]
    table = r0.scene
    thick = float(table["thickness"] if "thickness" in table else table["scene"]["thickness"])
    e_c = float(r0.param("effects__contact__stiffness")) / thick
    e_b = float(r0.param("effects__bonds__young_modulus"))
    v_chain = chain_wave_speed(e_c, e_b, float(r0.param("particles__block__density")))
    ratio = near.mean / v_eq2
    ok = abs(near.mean - v_eq2) <= EQ2_RTOL * v_eq2
    rows.append(Outcome(
        NAME, "T1: near-field force-front speed (5 N, 10 μs, first wave) vs Zhao 2018 Eq. 2",
        near.mean, v_eq2, "m/s", "agrees" if ok else "disagrees",
        f"mean ± sd over seeds {SEEDS}: {near.text(4, 'm/s')}, ratio {fmt(ratio, 3)}; "
        f"tolerance rtol {EQ2_RTOL:g} (the threshold's per-contact mapping moves the speed "
        "±10 % for a factor 2 either way; the paper reads curves 10 μs apart)"
        + ("" if ok else
           f". Why faster: our 2D contact-stiffness mapping (k_n = E T, E = {fmt(e_c, 3)} Pa, "
           f"with bonds E_b = {fmt(e_b, 3)} Pa) gives a bonded disk chain the long-wave speed "
           f"2 sqrt((E + E_b)/(pi rho)) = {fmt(v_chain, 4)} m/s, and the first wave runs at "
           f"{fmt(near.mean / v_chain, 2)} of it; Eq. 2 takes the calibrated 3D sample's bulk "
           "modulus 1.67 GPa, which our 2D contacts do not reproduce"),
        expected_to_agree=False, source="published", citation=EQ2_CITATION))
    rows.append(_measured(
        "T1: near-field front speed / long-wave speed of a bonded disk chain",
        spread(_front(r, "T1").near_field_speed / v_chain for r in t1), "-",
        f"chain speed 2 sqrt((E + E_b)/(pi rho)) = {fmt(v_chain, 4)} m/s from the scene's "
        "contact and bond moduli (the reason the front outruns Eq. 2)", reference=v_chain))
    whole = [_run(results, CI_SCENE, {"config": "T1", "seed": s}) for s in SEEDS]
    old = spread(observe(r)["front_speed"] for r in whole)
    rows.append(_measured(
        "T1: force-front speed, earlier measure (first time above 5 MPa, whole run, Theil-Sen)",
        old, "m/s", "each disk's first time above a 5 MPa stress proxy over the whole 30 ms run "
        "and block; it mixes the first wave with the later bulk loading (slower than the first "
        f"wave by {fmt(1.0 - old.mean / near.mean, 2)} of it) and is not the paper's number", 4))
    for c in FRONT_CONFIGS[tier]:
        if c == "T1":
            continue
        jointed = [_front(_run(results, CI_SCENE, {"config": c, "seed": s, **FRONT_RUN}), c)
                   for s in SEEDS]
        intact = [_front(r, c) for r in t1]      # the intact block through the same zones
        for k in range(len(jointed[0].cuts)):
            cj = spread(1e6 * f.crossing_times[k] for f in jointed)
            ci = spread(1e6 * f.crossing_times[k] for f in intact)
            d = difference(cj, ci)
            rows.append(_measured(
                f"{c}: first-wave crossing time of joint {k + 1} (band ± one band width)", cj,
                "μs", f"the 5 N, 10 μs front interpolated between curves through the "
                f"{fmt(3e3 * JOINT_WIDTH, 2)} mm zone at u = {fmt(1e3 * jointed[0].cuts[k], 3)} mm; "
                f"the intact block (T1) through the same zone: {ci.text(3, 'μs')}; "
                f"difference {d.text(3, 'μs')}", reference=ci.mean))
            sub = [spread(f.segments[m].speed for f in jointed) for m in (k, k + 1)]
            rows.append(_measured(
                f"{c}: first-wave speed before / after joint {k + 1}", sub[0], "m/s",
                f"before {sub[0].text(4, 'm/s')}, after {sub[1].text(4, 'm/s')} (least squares "
                "over the 10 μs curves in each subdomain; few curves per subdomain at CI size)",
                4))
    return rows


def _obs_table(obs: Mapping[str, list[dict[str, Any]]], d_ini: Mapping[str, Spread],
               table2: Mapping[str, Any], label: str) -> list[dict[str, Any]]:
    out = []
    for c, runs_ in obs.items():
        def sp(key: str, digits: int = 3, runs_: list[dict[str, Any]] = runs_) -> str:
            return spread(float(o[key]) for o in runs_).text(digits)

        layers = np.mean([o["damage_layers"] for o in runs_], axis=0)
        out.append({
            "config": c, "runs": label, "D_ini": d_ini[c].text(3) if c in d_ini else "—",
            "D_ini paper": table2[c]["D_ini"], "D final": sp("damage"),
            "D per layer, mean (front-bottom -> rear-top)": " ".join(fmt(x, 2) for x in layers),
            "boost all": sp("boost"), "boost fragments": sp("boost_fragments"),
            "fragments": sp("fragments"), "KE density (J/m^2)": sp("ke_density_mean"),
            "L95 (m)": sp("L95"), "L_c (m)": sp("L_c"),
            "front speed, earlier measure (m/s)": sp("front_speed", 4)})
    return out


def evaluate(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    """The front vs Eq. 2, T2's joint crossing, D_ini vs Table 2, energy balances, boost
    differences and the observables table (module docstring).

    Examples
    --------
    >>> evaluate({}, "fast")  # doctest: +SKIP
    """
    import dem

    table2 = {r["test"]: r for r in load_table("zhao2018_table2_joint_configurations").rows}
    rows = _front_rows(results, tier)
    obs = {c: [observe(_run(results, CI_SCENE, {"config": c, "seed": s})) for s in SEEDS]
           for c in CONFIGS[tier]}
    d_ini = {c: spread(initial_damage(dem.load_scene(CI_SCENE, config=c, seed=s)
                                      .frames["block"]) for s in SEEDS) for c in CONFIGS[tier]}
    for c in CONFIGS[tier]:
        res = max(o["residual"] for o in obs[c])
        rows.append(Outcome(NAME, f"{c}: energy balance residual (largest over seeds)", res, 0.0,
                            "E0", "agrees" if res <= 0.01 else "disagrees",
                            "E_0 = E_p + E_k + E_el + E_frag + E_diss, dissipation accumulated "
                            f"directly; tolerance 1 % of E_0 in every run (seeds {SEEDS})",
                            expected_to_agree=True, source="internal",
                            citation="energy balance of the run"))
        if c == "T1":
            continue
        ref = float(table2[c]["D_ini"])
        s = d_ini[c]
        ok = abs(s.mean - ref) <= 0.5 * max(ref, 0.02)
        rows.append(Outcome(
            NAME, f"{c}: initial damage D_ini vs Zhao 2018 Table 2", s.mean, ref, "-",
            "agrees" if ok else "disagrees",
            f"mean ± sd over seeds {SEEDS}: {s.text(3)}; tolerance half the paper's value "
            "(at least 0.01); counted on the packing's bonds before the gouge is made. An input "
            "of the paper (its 3D joints); ours are 2D sections with 3 mm bands (and one TJ "
            "spacing rule for every set), so the bonded fraction a joint removes differs",
            expected_to_agree=False, source="published", citation="Zhao 2018 Table 2"))
    boost_t1 = spread(o["boost"] for o in obs["T1"])
    for c in CONFIGS[tier]:
        if c == "T1":
            continue
        b = spread(o["boost"] for o in obs[c])
        d = difference(b, boost_t1)
        rows.append(Outcome(
            NAME, f"{c} - T1: momentum boost difference", d.value, 0.0, "-", "measured",
            f"{c} {b.text(3)}, T1 {boost_t1.text(3)} (seeds {SEEDS}); difference "
            f"{d.text(3)}: resolved only when larger than the combined spread sqrt(sd_a^2 + sd_b^2)",
            expected_to_agree=False, source="internal", citation="our DEM"))
    table = _obs_table(obs, d_ini, table2, f"CI, seeds {','.join(map(str, SEEDS))}")
    if tier == "full":
        study = {c: [observe(_run(results, SCENE["full"], {"config": c}))] for c in CONFIGS["full"]}
        for c, (o,) in study.items():
            rows.append(Outcome(NAME, f"{c}: energy balance residual (study size)", o["residual"],
                                0.0, "E0", "agrees" if o["residual"] <= 0.01 else "disagrees",
                                "tolerance 1 % of E_0", expected_to_agree=True,
                                source="internal", citation="energy balance of the run"))
        table += _obs_table(study, {}, table2, "study size, one run (seed 1): no spread")
    rows.append(Outcome(NAME, "observables per configuration (reported, no published values given)",
                        f"{len(CONFIGS[tier])} configurations", "-", "-", "measured",
                        "see the table: mean ± sd over seeds of what the 2D DEM gives",
                        table=table, expected_to_agree=False, source="internal",
                        citation="our DEM",
                        caption="mean ± sample sd (n = runs with a value / runs) per "
                        "configuration; SI units"))
    return rows


CASES = [
    Case(
        name=NAME,
        claim="The jointed-block DEM of S3 closes its energy balance; its intact force front, "
        "read as the paper reads it, is compared with Zhao 2018 Eq. 2; its joint crossings, "
        "D_ini and observables per configuration are given with their spreads over seeds.",
        compares="DEM vs paper",
        evaluate=evaluate,
        runs=runs,
        requires=(BONDED_DEM,),
        expected_to_agree=True,
        citation="our DEM",
    )
]
