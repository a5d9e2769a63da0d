"""DEM S1 (De Blasio & Crosta 2015): a granular mass at a kink — boost vs β and the stress peak.

Scene ``s1_kink`` (dem, issue 3; overrides ``slope_deg``, ``n_particles``).  The paper gives
trends, not numbers: the horizontal momentum boost grows with the slope angle, and the
stress proxy σ_i peaks at the kink.  Rows:

* boost vs β — *trend agrees* when ``Result.momentum_boost()`` increases with β over the
  sweep (2D granular vs the paper's 2D disks: a trend comparison);
* stress-peak location — per β, ``Result.stress_peak_x()`` (m, kink at x = 0) *agrees*
  when within :data:`PEAK_TOL_DIAMETERS` disk diameters (2R = 4 m in S1) of the kink.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from validation.cases._dem import DEM_ENGINE
from validation.core import Case, Outcome, RunSpec, fmt

NAME = "dem_s1_kink"
SCENE = "s1_kink"
SLOPES = {"fast": (40.0, 60.0, 80.0), "full": (30.0, 40.0, 50.0, 60.0, 70.0, 80.0)}
N_PARTICLES = {"fast": 100, "full": 400}
DISK_DIAMETER = 4.0  # m, R = 2 m (SCENES.md S1)
PEAK_TOL_DIAMETERS = 2.0


def runs(tier: str) -> list[RunSpec]:
    """One run per slope angle.

    Examples
    --------
    >>> [s.overrides["slope_deg"] for s in runs("fast")]
    [40.0, 60.0, 80.0]
    """
    return [RunSpec(SCENE, {"slope_deg": b, "n_particles": N_PARTICLES[tier]}) for b in SLOPES[tier]]


def evaluate(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    """Boost trend over β, and the stress-peak position per β.

    Examples
    --------
    >>> evaluate({}, "fast")  # doctest: +SKIP
    """
    specs = runs(tier)
    boosts = [float(results[s].payload.momentum_boost()) for s in specs]
    peaks = [float(results[s].payload.stress_peak_x()) for s in specs]
    rising = all(b > a for a, b in zip(boosts, boosts[1:], strict=False))
    rows = [
        Outcome(
            NAME, f"boost increases with slope ({', '.join(f'{b:g}' for b in SLOPES[tier])} deg)",
            " : ".join(fmt(b, 3) for b in boosts), "increasing", "-",
            "trend agrees" if rising else "disagrees",
            "De Blasio & Crosta 2015 give the trend only; boosts "
            + ", ".join(f"{fmt(b, 3)} at {s:g} deg" for b, s in zip(boosts, SLOPES[tier], strict=True)),
            table=[{"slope (deg)": s, "boost": fmt(b), "stress peak x (m)": fmt(p)}
                   for s, b, p in zip(SLOPES[tier], boosts, peaks, strict=True)],
        )
    ]
    tol = PEAK_TOL_DIAMETERS * DISK_DIAMETER
    for s, p in zip(SLOPES[tier], peaks, strict=True):
        rows.append(
            Outcome(
                NAME, f"stress-proxy peak position at {s:g} deg", p, 0.0, "m",
                "agrees" if abs(p) <= tol else "disagrees",
                f"|x_peak| = {fmt(abs(p), 3)} m vs tol {tol:g} m ({PEAK_TOL_DIAMETERS:g} disk "
                "diameters: the kink is resolved to the grain size); the paper: the maximum is at the kink",
            )
        )
    return rows


CASES = [
    Case(
        name=NAME,
        claim="In the S1 granular DEM the boost grows with slope angle and the stress proxy peaks at the kink.",
        compares="DEM vs paper",
        evaluate=evaluate,
        runs=runs,
        requires=(DEM_ENGINE,),
        expected_to_agree=True,
    )
]
