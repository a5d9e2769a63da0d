"""DEM S2 (2D bonded block) vs Zhao et al. 2017 (3D): boost vs β, damage, energies.

Scene ``s2_zhao2017`` (fast tier: the paper's disk radii, ~530 disks) or
``s2_zhao2017_study`` (full tier: radii / 6.5, ~21,000 disks); overrides ``slope_deg``.
A 2D disk model of a 3D bonded block cannot be expected to give the same numbers (the
2D packing, coordination and the mapping of the 3D parameters differ: see the scene
file), so the rows compare **trends and orders of magnitude**:

* boost vs β — *trend agrees* when the 2D boost rises with β over 50–80° like Table 2's
  DEM row (expected to agree); per angle the 2D/3D ratio is reported (not expected to
  agree: a finding);
* critical angle — the paper: a boost above 5 % appears from about 45°;
* damage ratio at 40° and 90°, fragmentation-energy fraction and dissipated fraction at
  70° — *trend agrees* when within a factor of 2 of the 3D value (the order of magnitude
  agrees), reported as findings (not expected to agree).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from validation.cases._dem import BONDED_DEM
from validation.core import Case, Declared, Outcome, RunSpec, fmt
from validation.reference import load_table, ref

NAME = "zhao2017_s2_dem"
REPORTED = "zhao2017_reported_values"
TABLE2 = "zhao2017_table2_momentum_boost"
SCENE = {"fast": "s2_zhao2017", "full": "s2_zhao2017_study"}
SLOPES = (40.0, 50.0, 60.0, 70.0, 80.0, 90.0)
FACTOR = 2.0  # "same order of magnitude" for 2D vs 3D values


def _declared() -> tuple[Declared, ...]:
    rows = [
        Declared(f"DEM boost at {r['slope_deg']} deg (Table 2 DEM row, 3D)", ref(TABLE2, slope_deg=r["slope_deg"],
                 column="dem_ratio").value, "-")
        for r in load_table(TABLE2).rows
    ]
    for q, cond in (
        ("damage_ratio", "slope 40 deg"),
        ("damage_ratio", "slope 90 deg"),
        ("fragmentation_energy_fraction", "slope 70 deg"),
        ("dissipated_energy_fraction_min", "slope 70 deg"),
        ("critical_slope_for_boost_min_deg", ""),
    ):
        v = ref(REPORTED, q, condition=cond)
        rows.append(Declared(f"{q.replace('_', ' ')} ({v.row['condition'].split(';')[0]}) [{v.row['where']}]",
                             v.value, v.unit))
    return tuple(rows)


def runs(tier: str) -> list[RunSpec]:
    """One run per slope angle.

    Examples
    --------
    >>> [s.overrides["slope_deg"] for s in runs("fast")][:2]
    [40.0, 50.0]
    """
    return [RunSpec(SCENE[tier], {"slope_deg": b}) for b in SLOPES]


def measures(result: Any) -> dict[str, float]:
    """Boost, final damage ratio and energy fractions (of E_0) of one run."""
    eb = result.energy_balance()
    e0 = float(eb["e0"][0])
    s = result.series
    return {"boost": float(result.momentum_boost()), "damage": float(s["damage"][-1]),
            "frag": float(s["fragmentation_energy"][-1]) / e0,
            "diss": float(s["dissipated"][-1]) / e0,
            "fragments": float(len(result.fragments()))}


def _order(name: str, quantity: str, value: float, reference: float, why: str) -> Outcome:
    ratio = value / reference if reference else math.inf
    ok = 1.0 / FACTOR <= ratio <= FACTOR
    return Outcome(NAME, quantity, value, reference, "-", "trend agrees" if ok else "disagrees",
                   f"2D/3D ratio {fmt(ratio, 3)} (same order when within a factor {FACTOR:g}); {why}",
                   expected_to_agree=False)


def evaluate(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    """Trend and order-of-magnitude rows (see the module docstring).

    Examples
    --------
    >>> evaluate({}, "fast")  # doctest: +SKIP
    """
    m = {s.overrides["slope_deg"]: measures(results[s].payload) for s in runs(tier)}
    paper = {int(r["slope_deg"]): float(r["dem_ratio"]) for r in load_table(TABLE2).rows}
    rows = []
    mid = [b for b in SLOPES if 50.0 <= b <= 80.0]
    boosts = [m[b]["boost"] for b in mid]
    rising = all(b2 > b1 for b1, b2 in zip(boosts, boosts[1:], strict=False))
    rows.append(Outcome(
        NAME, "boost rises with slope over 50-80 deg (Table 2 DEM row, 3D)",
        " : ".join(fmt(b, 3) for b in boosts),
        " : ".join(fmt(float(paper[int(b)]), 3) for b in mid), "-",
        "trend agrees" if rising else "disagrees",
        "2D bonded DEM vs the paper's 3D DEM: the trend is compared; per-angle ratios below",
        table=[{"slope (deg)": b, "boost 2D": fmt(m[b]["boost"]), "boost 3D (Table 2)":
                fmt(float(paper[int(b)])) if int(b) in paper else "-",
                "damage": fmt(m[b]["damage"]), "E_frag/E0": fmt(m[b]["frag"]),
                "E_diss/E0": fmt(m[b]["diss"]), "fragments (>= 10 disks)": int(m[b]["fragments"])}
               for b in SLOPES],
        caption="S2 bonded DEM (2D) per slope angle: boost, final damage ratio, fragmentation and "
        "dissipated energy as fractions of E0, fragments of >= 10 disks; 3D boost from Zhao 2017 "
        "Table 2 (DEM row).",
        expected_to_agree=True))
    for b in mid:
        rows.append(_order(NAME, f"boost at {b:g} deg vs Table 2 DEM row", m[b]["boost"],
                           float(paper[int(b)]), "3D block of 78,327 spheres vs ~"
                           f"{'530' if tier == 'fast' else '21,000'} disks"))
    inf90 = math.isinf(m[90.0]["boost"]) or m[90.0]["boost"] > 10 * max(boosts)
    rows.append(Outcome(NAME, "boost at 90 deg", m[90.0]["boost"], math.inf, "-",
                        "agrees" if inf90 else "disagrees",
                        "no horizontal momentum before impact on a vertical slope: p_h0 = 0",
                        expected_to_agree=True, source="closed_form",
                        citation="p_x(0) = 0 on a vertical slope: the ratio is infinite"))
    crit = ref(REPORTED, "critical_slope_for_boost_min_deg").value
    above = [b for b in SLOPES if m[b]["boost"] > 0.05]
    first = min(above) if above else math.nan
    rows.append(Outcome(
        NAME, "smallest slope with a boost > 5 %", first, crit, "deg",
        "trend agrees" if above and all(m[b]["boost"] > 0.05 for b in SLOPES if b >= first) else "disagrees",
        f"Zhao et al.: a boost above 5 % appears at >= {crit:g} deg; 2D boosts "
        + ", ".join(f"{fmt(m[b]['boost'], 2)} at {b:g}" for b in SLOPES), expected_to_agree=False))
    for q, cond, val in (("damage_ratio", "slope 40 deg", m[40.0]["damage"]),
                         ("damage_ratio", "slope 90 deg", m[90.0]["damage"]),
                         ("fragmentation_energy_fraction", "slope 70 deg", m[70.0]["frag"]),
                         ("dissipated_energy_fraction_min", "slope 70 deg", m[70.0]["diss"])):
        v = ref(REPORTED, q, condition=cond)
        rows.append(_order(NAME, f"{q.replace('_', ' ')} ({cond}) [{v.row['where']}]", val,
                           v.value, v.row["condition"]))
    return rows


CASES = [
    Case(
        name=NAME,
        claim="The 2D bonded DEM of S2 reproduces Zhao et al. 2017's trends: boost rising with slope above "
        "a critical angle near 45 deg, damage ratio 0.40-0.65, fragmentation ~4 % and dissipation >= 90 % of E0.",
        compares="DEM vs paper",
        evaluate=evaluate,
        runs=runs,
        requires=(BONDED_DEM,),
        declared=_declared(),
        expected_to_agree=True,
        source="published",
        citation="Zhao 2017 Table 2 (DEM row), Sec. 3.2 / Fig. 6 and text",
    )
]
