"""DEM "burst at the kink" vs the sector formula and the lab-frame model.

Scene ``burst_kink``: n free disks with velocities of speed ``ejection_speed`` in evenly
spaced directions γ_k = 2π(k + ½)/n on top of the mass velocity (U_x, 0), U_x =
``mass_speed`` cos β; only terrain contact is declared (frictionless, restitution ε on the
slope; the floor keeps v_x whatever its restitution).  Set-ups:

* ``placement = "sectors"`` realises the SI's construction disk by disk: a disk heading into
  [0, 3π/2) starts touching the slope (it meets only the slope), one heading into [3π/2, 2π)
  starts on the floor.  With ``mass_speed = 0`` the x-momentum per unit fragment mass and
  speed must converge to ⟨v_x⟩/v = (1+ε) sin β (1+sin β)/(2π) (``boost.momentum_gain``); with
  ``mass_speed = U`` the boost p_x(end)/p_x(0) − 1 must converge to
  ``boost.lab_frame_boost_ratio``.  Tolerance 1 %, a priori: the contact is resolved in
  ~50 steps (dt = 0.02 t_c), which moves each rebound by ~0.1 %, and the angular sampling
  error at the finest n is far below that.
* ``placement = "corner"`` is the physical burst: every disk starts touching slope *and*
  floor, so a disk moving into the corner meets both at once.  Not expected to agree: the
  floor's push reduces the slope's normal impulse, a finding about the SI's idealisation.

The convergence in n is reported with its fitted order; a DEM-vs-DEM row halves dt.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import boost
from validation.cases._dem import DEM_ENGINE, convergence_order
from validation.core import Case, Outcome, RunSpec, fmt

NAME = "deblasio2015_burst_dem"
SCENE = "burst_kink"
N_PARTICLES = {"fast": (8, 32, 128, 512), "full": (8, 32, 128, 512, 2048, 8192)}
RTOL = 0.01
V, U, SLOPE_DEG = 20.0, 20.0, 60.0  # ejection speed, mass speed along the slope (m/s), beta (deg)
SETUPS: dict[str, dict[str, Any]] = {
    "sector formula, eps=0.5": {"mass_speed": 0.0, "restitution": 0.5, "placement": "sectors"},
    "sector formula, eps=1": {"mass_speed": 0.0, "restitution": 1.0, "placement": "sectors"},
    "lab-frame model, eps=0.5": {"mass_speed": U, "restitution": 0.5, "placement": "sectors"},
    "physical corner burst vs sector formula, eps=0.5": {"mass_speed": 0.0, "restitution": 0.5,
                                                         "placement": "corner"},
}
EXPECTED = {label: o["placement"] == "sectors" for label, o in SETUPS.items()}
DT_SAFETY = (0.04, 0.02, 0.01, 0.005)
DT_SETUP, DT_N = "sector formula, eps=0.5", 128
STIFFNESS = (3e7, 1e8, 1e9, 1e10)  # terrain k_n (N/m) of the accuracy-cost study


def spec(label: str, n: int, safety: float = 0.02, stiffness: float | None = None) -> RunSpec:
    """The run of one set-up at ``n`` disks, dt = ``safety`` × contact time and, if given,
    terrain stiffness ``stiffness`` (N/m; the scene's 1e9 otherwise)."""
    over = {**SETUPS[label], "ejection_speed": V, "slope_deg": SLOPE_DEG, "n_particles": n,
            "safety": safety}
    if stiffness is not None:
        over["stiffness"] = stiffness
    return RunSpec(SCENE, over)


def runs(tier: str) -> list[RunSpec]:
    """One run per set-up and particle count, plus the dt series.

    Examples
    --------
    >>> len(runs("fast"))
    20
    """
    out = [spec(label, n) for label in SETUPS for n in N_PARTICLES[tier]]
    return out + [spec(DT_SETUP, DT_N, s) for s in DT_SAFETY]


def measured(payload: Any, overrides: Mapping[str, Any]) -> float:
    """The measured quantity of one run (see the module docstring).

    With the mass at rest the gain per unit fragment mass and speed
    (:func:`dem.observables.momentum.momentum_gain_per_speed`); with the mass moving the
    boost (:func:`dem.observables.momentum.end_boost`).

    Examples
    --------
    >>> import numpy as np
    >>> class R:  # a fake Result: M_f = 1 kg at v = 2 m/s (E_k = 2 J), final p_x = 0.5 kg m/s
    ...     series = {"kinetic": np.array([2.0, 1.0]), "px": np.array([0.0, 0.5])}
    >>> measured(R(), {"mass_speed": 0.0, "ejection_speed": 2.0})
    0.25
    >>> R.series = {"kinetic": np.array([2.0, 2.0]), "px": np.array([4.0, 5.0])}
    >>> measured(R(), {"mass_speed": 3.0, "ejection_speed": 2.0})
    0.25
    """
    from dem.observables.momentum import end_boost, momentum_gain_per_speed

    if overrides["mass_speed"] == 0:
        return momentum_gain_per_speed(payload.series, overrides["ejection_speed"])
    return end_boost(payload.series)


def model(overrides: Mapping[str, Any], slope_deg: float) -> float:
    """The analytic value the set-up is compared with.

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
    """Per set-up: finest run vs the model, errors at each n and the fitted order; dt series.

    Examples
    --------
    >>> evaluate({}, "fast")  # doctest: +SKIP
    """
    rows = []
    ns = N_PARTICLES[tier]
    for label in SETUPS:
        specs = [spec(label, n) for n in ns]
        ref = model(specs[0].overrides, SLOPE_DEG)
        vals = [measured(results[s].payload, s.overrides) for s in specs]
        errs = [abs(v - ref) / abs(ref) for v in vals]
        order = convergence_order(ns, errs)
        ok = errs[-1] <= RTOL
        table = [{"n_particles": n, "measured": fmt(v), "model": fmt(ref), "rel error": fmt(e, 3)}
                 for n, v, e in zip(ns, vals, errs, strict=True)]
        why = (f"rel error {fmt(errs[-1], 3)} vs tol {RTOL:g} (contact resolved in ~50 steps); "
               f"errors {', '.join(fmt(e, 2) for e in errs)} at n = {', '.join(map(str, ns))}, "
               f"fitted order {fmt(order, 2)}")
        if not EXPECTED[label]:
            why += (f". Finding: the physical burst gives {fmt((vals[-1] - ref) / ref, 3)} relative to "
                    "the SI formula at every n: a disk moving into the corner is pushed by the floor "
                    "while it bounces off the slope, which lowers the slope's normal impulse; the SI's "
                    "sectors assume one bounce on one surface")
        rows.append(Outcome(
            NAME, f"{label}: measured boost at n={ns[-1]} (slope {SLOPE_DEG:g} deg, v = {V:g} m/s)",
            vals[-1], ref, "-", "agrees" if ok else "disagrees", why, table=table,
            caption=f"{label}: the DEM burst's measured value against the model by number of disks "
            f"(slope {SLOPE_DEG:g} deg, v = {V:g} m/s); rel error = |measured - model| / model.",
            expected_to_agree=EXPECTED[label]))
    # DEM vs DEM: dt refinement at fixed n
    dspecs = [spec(DT_SETUP, DT_N, s) for s in DT_SAFETY]
    ref = model(dspecs[0].overrides, SLOPE_DEG)
    derr = [abs(measured(results[s].payload, s.overrides) - ref) / abs(ref) for s in dspecs]
    dorder = convergence_order(DT_SAFETY, derr)
    falls = all(b < a for a, b in zip(derr, derr[1:], strict=False))
    rows.append(Outcome(
        NAME, f"{DT_SETUP}, n={DT_N}: error vs dt (safety {', '.join(map(str, DT_SAFETY))})",
        dorder, 1.0, "order in dt", "agrees" if falls and dorder > 0.5 else "disagrees",
        f"errors {', '.join(fmt(e, 2) for e in derr)}: must fall as dt is halved (fitted order "
        f"{fmt(dorder, 2)}, at least ~1 expected: the dashpot's discrete work is first order)",
        table=[{"safety": s, "rel error": fmt(e, 3)} for s, e in zip(DT_SAFETY, derr, strict=True)],
        caption=f"{DT_SETUP}, n = {DT_N}: relative error of the DEM x-momentum gain against the "
        "sector formula at four time steps (safety = dt / contact time).",
        expected_to_agree=True, source="internal",
        citation="the same DEM scene at four time steps (convergence order)"))
    return rows


CASES = [
    Case(
        name=NAME,
        claim="Disks burst isotropically at the kink gain the x-momentum of the sector formula (and of "
        "the lab-frame model when the mass moves) when each meets one surface, as the SI assumes; the "
        "physical corner burst gains less.",
        compares="DEM vs analytic",
        evaluate=evaluate,
        runs=runs,
        requires=(DEM_ENGINE,),
        expected_to_agree=True,
        source="closed_form",
        citation="De Blasio & Crosta 2015 SI Eq. 7, sector formula (boost.momentum_gain); "
        "lab-frame model (boost.lab_frame_boost_ratio, exact)",
    )
]
