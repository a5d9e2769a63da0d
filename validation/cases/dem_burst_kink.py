"""DEM "burst at the kink": the measured boost converges to the analytic models as disks are added.

Scene ``burst_kink`` (dem, issue 3): n free disks released where a disk touches both the slope
and the floor, with velocities of speed ``ejection_speed`` in evenly spaced directions on top
of the mass velocity (U_x, 0), U_x = ``mass_speed`` cos β (``mass_speed`` is U along the slope),
slope restitution ``restitution`` (the scene requires it in (0, 1]).  Two set-ups:

* ``mass_speed = 0`` — the SI sector formula: the x-momentum gained per unit fragment mass
  and speed must converge to ⟨v_x⟩/v = (1+ε) sin β (1+sin β)/(2π)
  (``boost.momentum_gain(β, v, 1, ε) / v``).  Measured from the series alone:
  M_f = 2 E_k(0)/v² (free disks, no spin), gain = p_x(end) v / (2 E_k(0)).
* ``mass_speed = U > 0`` — the lab-frame model (ours): the boost p_x(end)/p_x(0) − 1 must
  converge to ``boost.lab_frame_boost_ratio(β, v, U, ε)``.

The slope angle is read from the resolved scene (``Scene.to_dict()``, key ``slope_deg``).
Verdict per set-up: *agrees* when the finest run is within :data:`RTOL` of the model, *trend
agrees* when it is not but the error decreases monotonically with n at least like n^-1/2
(fitted order ≤ :data:`MIN_ORDER`), *disagrees* otherwise.  Lead: adjust :data:`N_PARTICLES` / overrides to the scene you ship.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

import boost
from validation.cases._dem import DEM_ENGINE, convergence_order, scene_value
from validation.core import Case, Outcome, RunSpec, fmt

NAME = "dem_burst_kink"
SCENE = "burst_kink"
N_PARTICLES = {"fast": (64, 256, 1024), "full": (64, 256, 1024, 4096, 16384)}
RTOL = {"fast": 0.05, "full": 0.01}
MIN_ORDER = -0.5  # "trend agrees" needs the error to fall at least like n^-1/2
V, U, SLOPE_DEG = 20.0, 20.0, 60.0  # ejection speed, mass speed along the slope (m/s), beta (deg)
SETUPS: dict[str, dict[str, float]] = {
    "sector formula (mass at rest), eps=0.5": {"ejection_speed": V, "mass_speed": 0.0, "restitution": 0.5},
    "sector formula (mass at rest), eps=1": {"ejection_speed": V, "mass_speed": 0.0, "restitution": 1.0},
    "lab-frame model, eps=0.5": {"ejection_speed": V, "mass_speed": U, "restitution": 0.5},
}


def runs(tier: str) -> list[RunSpec]:
    """One run per set-up and particle count.

    Examples
    --------
    >>> len(runs("fast"))
    9
    """
    return [RunSpec(SCENE, {**o, "slope_deg": SLOPE_DEG, "n_particles": n})
            for o in SETUPS.values() for n in N_PARTICLES[tier]]


def measured(payload: Any, overrides: Mapping[str, Any]) -> float:
    """The measured quantity of one run (see the module docstring).

    Examples
    --------
    >>> class R:  # a fake Result: M_f = 1 kg at v = 2 m/s (E_k = 2 J), final p_x = 0.5 kg m/s
    ...     series = {"kinetic": np.array([2.0, 1.0]), "px": np.array([0.0, 0.5])}
    >>> measured(R(), {"mass_speed": 0.0, "ejection_speed": 2.0})
    0.25
    >>> R.series = {"kinetic": np.array([2.0, 2.0]), "px": np.array([4.0, 5.0])}
    >>> measured(R(), {"mass_speed": 3.0, "ejection_speed": 2.0})
    0.25
    """
    s = payload.series
    px = np.asarray(s["px"], float)
    if overrides["mass_speed"] == 0:
        ek0 = float(np.asarray(s["kinetic"])[0])
        return float(px[-1]) * overrides["ejection_speed"] / (2.0 * ek0)
    return float(px[-1] / px[0] - 1.0)


def model(overrides: Mapping[str, Any], slope_deg: float) -> float:
    """The analytic value the set-up converges to.

    Examples
    --------
    >>> round(model({"mass_speed": 0.0, "ejection_speed": 20.0, "restitution": 1.0}, 90.0), 6)
    0.63662
    """
    v, u, eps = overrides["ejection_speed"], overrides["mass_speed"], overrides["restitution"]
    if u == 0:
        return float(boost.momentum_gain(slope_deg, v, 1.0, restitution=eps)) / v
    return float(boost.lab_frame_boost_ratio(slope_deg, v, u, restitution=eps, method="exact"))


def evaluate(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    """Per set-up: finest run vs the model, with the error at each n and the convergence order.

    Examples
    --------
    >>> evaluate({}, "fast")  # doctest: +SKIP
    """
    rows = []
    for label, o in SETUPS.items():
        specs = [RunSpec(SCENE, {**o, "slope_deg": SLOPE_DEG, "n_particles": n}) for n in N_PARTICLES[tier]]
        slope = float(scene_value(SCENE, dict(specs[0].overrides), "slope_deg"))
        ref = model(o, slope)
        vals = [measured(results[s].payload, s.overrides) for s in specs]
        errs = [abs(v - ref) / abs(ref) for v in vals]
        order = convergence_order(N_PARTICLES[tier], errs)
        ok = errs[-1] <= RTOL[tier]
        trend = all(b <= a for a, b in zip(errs, errs[1:], strict=False)) and order <= MIN_ORDER
        verdict = "agrees" if ok else ("trend agrees" if trend else "disagrees")
        why_not = "" if ok or trend else (
            f". The error does not fall with n (order {fmt(order, 2)} > {MIN_ORDER:g}): the DEM converges to "
            "another value. Likely cause (to check): the disks start touching both slope and floor, so "
            "directions into the corner meet both surfaces at once, whereas the formula's point fragment "
            "at the kink meets only the slope for pi-beta <= gamma < 3pi/2")
        table = [{"n_particles": n, "measured": fmt(v), "model": fmt(ref), "rel error": fmt(e, 3)}
                 for n, v, e in zip(N_PARTICLES[tier], vals, errs, strict=True)]
        rows.append(
            Outcome(
                NAME, f"{label}: boost at n={N_PARTICLES[tier][-1]} (slope {slope:g} deg)",
                vals[-1], ref, "-", verdict,
                f"rel error {fmt(errs[-1], 3)} vs tol {RTOL[tier]:g} (finite-n sampling of the "
                f"isotropic directions); errors {', '.join(fmt(e, 2) for e in errs)} at n = "
                f"{', '.join(map(str, N_PARTICLES[tier]))}; convergence order {fmt(order, 2)}" + why_not,
                table=table,
            )
        )
    return rows


CASES = [
    Case(
        name=NAME,
        claim="Disks burst isotropically at the kink gain the x-momentum of the sector formula (and of "
        "the lab-frame model when the mass moves), converging as disks are added.",
        compares="DEM vs analytic",
        evaluate=evaluate,
        runs=runs,
        requires=(DEM_ENGINE,),
        expected_to_agree=True,
    )
]
