"""DEM "two clasts" vs the two-clast model (SI Text S3, docs/model.md#two-clast).

Scene ``two_clasts``: the S2 block with one weak transversal joint a quarter of the
length from the front.  One millisecond after the first floor contact (the clasts have
separated, floor friction has not yet slowed them much) the two largest fragments are
clast 1 (rear, M₁) and clast 2 (front, M₂); their mass-centre horizontal speeds are
compared with the model's U and U(1+K), K = sqrt((M/M₂)(tan²β − 2f/(MU²))), given the
DEM's own U (horizontal speed at the first floor contact), M, M₂ and fragmentation energy f
(the elastic energy of the bonds that broke).  The model gives the small clast all the
vertical kinetic energy less f; the DEM dissipates most of it in the collision (S2: ~90 %
of E_0), so the model is expected to overestimate K — a finding, not expected to agree.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

import boost
from validation.cases._dem import BONDED_DEM, scene_requirement
from validation.core import Case, Outcome, RunSpec, fmt

NAME = "deblasio2015_twoclast_dem"
SCENE = "two_clasts"
SLOPE_DEG, MU, G = 70.0, 0.577, 1962.0
DELAY = 1e-3  # s after the first floor contact


def runs(tier: str) -> list[RunSpec]:
    """The one run.

    Examples
    --------
    >>> runs("fast")[0].scene
    'two_clasts'
    """
    return [RunSpec(SCENE, {"slope_deg": SLOPE_DEG})]


def evaluate(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    """Clast speeds and K from the DEM vs the two-clast model.

    Examples
    --------
    >>> evaluate({}, "fast")  # doctest: +SKIP
    """
    res = results[runs(tier)[0]].payload
    ev = res.first_floor_contact()
    mass = float(np.sum(res.snapshots[0]["mass"]))
    u = ev["px"] / mass
    t = ev["t"] + DELAY
    frags = res.fragments(t)
    if len(frags) < 2:
        return [Outcome(NAME, "clasts after impact", len(frags), 2, "-", "disagrees",
                        "the weak joint did not separate two fragments of >= 10 disks")]
    m2 = float(frags.mass[1])
    v1, v2 = float(frags.vx[0]), float(frags.vx[1])
    f = float(np.interp(t, res.series["t"], res.series["fragmentation_energy"]))
    model = boost.two_clast(SLOPE_DEG, u, mass, m2, f, MU, gravity=G)
    k_dem = v2 / u - 1.0
    table = [{"quantity": "U (horizontal speed at first floor contact, m/s)", "DEM": fmt(u, 4), "model": "input"},
             {"quantity": "M, M2 (kg)", "DEM": f"{fmt(mass, 4)}, {fmt(m2, 4)}", "model": "input"},
             {"quantity": "fragmentation energy f (J)", "DEM": fmt(f, 4), "model": "input"},
             {"quantity": "clast 1 speed (m/s)", "DEM": fmt(v1, 4), "model": fmt(model.clast_speeds[0], 4)},
             {"quantity": "clast 2 speed (m/s)", "DEM": fmt(v2, 4), "model": fmt(model.clast_speeds[1], 4)},
             {"quantity": "K", "DEM": fmt(k_dem, 4), "model": fmt(model.K, 4)},
             {"quantity": "pair boost (M2/M) K", "DEM": fmt(m2 / mass * k_dem, 4), "model": fmt(model.boost, 4)}]
    ratio = k_dem / model.K if model.K else float("inf")
    return [
        Outcome(NAME, f"clast 2 extra speed K at {SLOPE_DEG:g} deg ({DELAY * 1e3:g} ms after impact)",
                k_dem, float(model.K), "-", "agrees" if abs(ratio - 1.0) <= 0.2 else "disagrees",
                f"DEM/model {fmt(ratio, 3)} (20 % would be agreement); the model gives clast 2 the whole "
                "destroyed vertical kinetic energy less f, the DEM dissipates most of it in the collision",
                table=table, expected_to_agree=False,
                caption=f"Two clasts {DELAY * 1e3:g} ms after the first floor contact: DEM values "
                "and the two-clast model given the DEM's U, M, M2 and f."),
        Outcome(NAME, "clast 1 keeps the pre-impact horizontal speed U", v1, u, "m/s",
                "agrees" if abs(v1 / u - 1.0) <= 0.2 else "disagrees",
                "the model's clast 1 keeps U exactly; 20 % would be agreement (the DEM's rear clast "
                "is pushed and braked by the floor collision)", expected_to_agree=False),
    ]


CASES = [
    Case(
        name=NAME,
        claim="A block with one weak joint splits at the kink into two clasts whose speeds the two-clast "
        "model predicts from the fragmentation energy.",
        compares="DEM vs analytic",
        evaluate=evaluate,
        runs=runs,
        requires=(BONDED_DEM, scene_requirement(SCENE)),
        expected_to_agree=False,
        source="closed_form",
        citation="two-clast model, De Blasio & Crosta 2015 SI Text S3 (boost.two_clast)",
    )
]
