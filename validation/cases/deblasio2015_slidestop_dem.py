"""DEM "slide and stop": a block sliding on a flat floor with friction μ stops at U²/(2 μ g).

Scenes ``slide_and_stop`` (~400 bonded disks) and, in the full tier, ``slide_and_stop_study``
(~20,500 disks); overrides ``speed`` (m/s, initial horizontal speed), ``friction`` (floor μ).
The runout
is measured from the guaranteed series alone: the centre-of-mass displacement is
∫ p_x dt / M with M = p_x(0)/U.  The reference is :func:`boost.sliding_runout`; gravity is read
from the resolved scene (``[effects.gravity] g``, its magnitude).  *Agrees* when the finest run is
within :data:`RTOL` (the start/stop transients of the contacts last a few contact times).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

import boost
from validation.cases._dem import BONDED_DEM, DEM_ENGINE, scene_requirement, scene_value
from validation.core import Case, Outcome, RunSpec, fmt

NAME = "deblasio2015_slidestop_dem"
SCENE = "slide_and_stop"
SCENES = {"fast": ("slide_and_stop",), "full": ("slide_and_stop", "slide_and_stop_study")}
SPEED, FRICTION = 2.0, 0.5
RTOL = 0.02


def runs(tier: str) -> list[RunSpec]:
    """One run per block resolution.

    Examples
    --------
    >>> [s.scene for s in runs("full")]
    ['slide_and_stop', 'slide_and_stop_study']
    """
    return [RunSpec(name, {"speed": SPEED, "friction": FRICTION}) for name in SCENES[tier]]


def evaluate(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    """Finest-run runout vs U²/(2 μ g), with errors per resolution.

    Examples
    --------
    >>> evaluate({}, "fast")  # doctest: +SKIP
    """
    from dem.observables.runout import runout_from_momentum

    specs = runs(tier)
    g = float(np.linalg.norm(np.atleast_1d(
        scene_value(SCENE, dict(specs[0].overrides), "effects__gravity__g"))))
    ref = float(boost.sliding_runout(SPEED, FRICTION, gravity=g))
    vals = [runout_from_momentum(results[s].payload.series, SPEED) for s in specs]
    errs = [abs(v - ref) / ref for v in vals]
    return [
        Outcome(
            NAME, f"runout of {specs[-1].scene} (U={SPEED:g} m/s, mu={FRICTION:g})", vals[-1], ref,
            "m", "agrees" if errs[-1] <= RTOL else "disagrees",
            f"rel error {fmt(errs[-1], 3)} vs tol {RTOL:g} (contact start/stop transients); errors "
            f"{', '.join(fmt(e, 2) for e in errs)} for {', '.join(s.scene for s in specs)}",
        )
    ]


CASES = [
    Case(
        name=NAME,
        claim="A DEM block sliding on a frictional floor stops after U^2/(2 mu g).",
        compares="DEM vs analytic",
        evaluate=evaluate,
        runs=runs,
        requires=(DEM_ENGINE, BONDED_DEM, scene_requirement(SCENE)),
        expected_to_agree=True,
        source="closed_form",
        citation="sliding runout U^2/(2 mu g) (boost.sliding_runout)",
    )
]
