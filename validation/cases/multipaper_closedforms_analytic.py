"""Closed forms stated in the papers: v_p of a bonded packing, rock-mass UCS, impact speed.

Tolerance: these are numbers the papers print, so ours *agrees* when it rounds to the printed
value — a tolerance of half a unit in the last printed digit
(:func:`validation.core.rounding_tolerance`).  Inputs come from the reference tables.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import boost
from validation.core import Case, Outcome, compare, fmt, rounding_tolerance
from validation.reference import ref

NAME = "multipaper_closedforms_analytic"
ROUNDING = "ours must round to the printed value (half a unit in its last digit)"


def _impact_speed(gravity: float, height: float) -> float:
    """Free-fall speed after a drop ``height`` (m) under ``gravity`` (m/s^2): sqrt(2 g H) (m/s).

    Examples
    --------
    >>> round(_impact_speed(1962.0, 0.425), 3)
    40.837
    """
    if gravity <= 0 or height < 0:
        raise ValueError(f"_impact_speed: need gravity > 0 and height >= 0, got {gravity}, {height}")
    return math.sqrt(2.0 * gravity * height)


def evaluate(results: Mapping[Any, Any], tier: str) -> list[Outcome]:
    """Compute the three closed forms from the tables' inputs and compare with the papers.

    Examples
    --------
    >>> rows = evaluate({}, "fast")
    >>> rows[0].quantity, rows[0].verdict
    ('P-wave speed of the bonded packing v_p', 'agrees')
    """
    rows: list[Outcome] = []

    # --- P-wave speed (Zhao et al. 2018 Eqs. 2-3) ---
    E = ref("zhao2017_reported_values", "quasi_static_young_modulus")
    nu = ref("zhao2017_table1_dem_parameters", "particle_poisson_ratio")
    n = ref("zhao2017_table1_dem_parameters", "packing_porosity")
    rho = ref("zhao2017_table1_dem_parameters", "density")
    vp_ref = ref("derived_checks", "p_wave_speed_bonded_packing")
    vp = float(boost.p_wave_speed(E.value, nu.value, n.value, rho.value))
    rows.append(
        compare(
            NAME, "P-wave speed of the bonded packing v_p", vp, vp_ref.value, vp_ref.unit,
            atol=rounding_tolerance(vp_ref.text),
            why=f"{ROUNDING}; inputs E_b={E.text} Pa, nu={nu.text}, n={n.text}, "
            f"rho_s={rho.text} kg/m^3; ref {vp_ref.cite()}", citation="Zhao 2018 Eqs. 2-3 (printed value)",
        )
    )

    # --- Rock-mass UCS (Hoek-Brown, Tangjia 2020) ---
    ucs_r = ref("tangjia2020_inputs", "intact_sandstone_ucs")
    S = ref("tangjia2020_inputs", "hoek_brown_S")
    ucs = float(boost.rock_mass_ucs(ucs_r.value, S.value))
    bond = ref("tangjia2020_inputs", "bond_tensile_strength")
    text = ref("derived_checks", "rock_mass_ucs")
    rows.append(
        compare(
            NAME, "rock-mass UCS sqrt(S) UCS_r vs the bond strength it sets", ucs, bond.value,
            bond.unit, atol=rounding_tolerance(bond.text),
            why=f"{ROUNDING}; UCS_r={ucs_r.text} Pa, S={S.text}; ref {bond.cite()} "
            "(bond tensile strength = rock-mass UCS)", citation="Tangjia 2020 (bond strength)",
        )
    )
    # The range of UCS_r that would print as the text's 3.45 MPa (linear in UCS_r):
    half = rounding_tolerance(text.text)
    per_pa = float(boost.rock_mass_ucs(1.0, S.value))
    lo, hi = (text.value - half) / per_pa, (text.value + half) / per_pa
    rows.append(
        compare(
            NAME, "rock-mass UCS vs the value printed in the text", ucs, text.value, text.unit,
            atol=half, why=f"{ROUNDING}; ref {text.cite()}", citation="Tangjia 2020 (text)",
            explain=(
                f"sqrt({S.text}) x {ucs_r.text} Pa = {fmt(ucs, 5)} Pa rounds to 3.44 MPa, which the "
                "same paper uses as bond strength; printing 3.45 MPa would need UCS_r in "
                f"[{fmt(lo / 1e6, 5)}, {fmt(hi / 1e6, 5)}] MPa. A rounding slip in the text, "
                "not a model error (not expected to agree)"
            ),
            expected_to_agree=False,
        )
    )

    # --- Impact speed on the frictionless slope (Zhao et al. 2017) ---
    g = ref("zhao2017_table1_dem_parameters", "gravity")
    H = ref("zhao2017_table1_dem_parameters", "slope_height_H")
    v_ref = ref("derived_checks", "impact_speed_frictionless_slope")
    v = _impact_speed(g.value, H.value)
    rows.append(
        compare(
            NAME, "impact speed sqrt(2 g H) on the frictionless slope", v, v_ref.value, v_ref.unit,
            atol=rounding_tolerance(v_ref.text),
            why=f"{ROUNDING}; g={g.text} m/s^2, H={H.text} m; ref {v_ref.cite()}",
            citation="Zhao 2017 (impact speed, text)",
        )
    )
    # The 40.5 m/s quoted at 70 degrees, and the paper's own velocity components (Fig. 5a).
    v70 = ref("zhao2017_reported_values", "impact_velocity")
    vv = ref("zhao2017_reported_values", "vertical_velocity_before_impact")
    vh = ref("zhao2017_reported_values", "horizontal_velocity_before_impact")
    frac = math.hypot(vv.value, vh.value)
    h_eff = v70.value**2 / (2.0 * g.value)
    rows.append(
        compare(
            NAME, "sqrt(2 g H) vs the impact speed quoted at 70 deg", v, v70.value, v70.unit,
            atol=rounding_tolerance(v70.text), why=f"{ROUNDING}; ref {v70.cite()}",
            citation="Zhao 2017 (40.5 m/s at 70 deg, text)",
            explain=(
                f"40.5 m/s is the DEM block's measured speed, not the closed form: the paper's Fig. 5a "
                f"components ({vv.text}, {vh.text}) x sqrt(2gH) give |v| = {fmt(frac, 3)} sqrt(2gH) "
                f"= {fmt(frac * v, 3)} m/s. It corresponds to a drop of {fmt(h_eff * 1e3, 3)} mm, "
                f"{fmt((H.value - h_eff) * 1e3, 2)} mm less than H: the slope is frictionless, so "
                "slope friction cannot explain it; viscous damping (0.01), block rotation/elastic "
                "energy, and where the block's centre of mass starts relative to the rough floor "
                "layer (4.5 mm particles) can. We do not fudge g or H (not expected to agree)"
            ),
            expected_to_agree=False,
        )
    )
    comp_tol = math.hypot(rounding_tolerance(vv.text), rounding_tolerance(vh.text)) * v
    rows.append(
        compare(
            NAME, "|v| from the paper's Fig. 5a components vs its quoted 40.5", frac * v,
            v70.value, v70.unit, atol=comp_tol + rounding_tolerance(v70.text),
            why="paper-internal consistency; tolerance = rounding of the two printed components "
            "(±0.005 sqrt(2gH) each, in quadrature) plus that of 40.5",
            citation="Zhao 2017 Fig. 5a and text",
        )
    )
    return rows


CASES = [
    Case(
        name=NAME,
        claim="rockboost's closed forms reproduce the v_p, rock-mass UCS and impact speed the papers print.",
        compares="analytic vs paper",
        evaluate=evaluate,
        expected_to_agree=True,
        source="published",
        citation="values printed in Zhao 2017, Zhao 2018 and Tangjia 2020",
        note="Two rows (UCS 3.45 MPa in the text, 40.5 m/s at 70 deg) are not expected to agree: "
        "each reason says why.",
    )
]
