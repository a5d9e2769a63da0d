"""Two-clast model and sliding runout: the formulas against independent computations.

Analytic self-checks (docs/model.md#two-clast, docs/model.md#runout), each against a route that
does not reuse the formula:

* the energy identity ½ M₂ (K U)² = ½ M U² tan²β − f, evaluated from the returned K;
* the pair boost (M₂/M) K against the momentum of the two clasts (from their speeds);
* the stretching R₂ − R₁ against two :func:`boost.sliding_runout` calls;
* the critical angle against a root of the energy balance found by ``scipy.optimize.brentq``,
  and an explicit "not fragmented, zero boost, no NaN" result just below it;
* ΔR/R = F² + 2F against the ratio of two sliding runouts;
* R = U²/(2 μ g) against a numerical integration of the sliding ODE (``solve_ivp``).

Tolerances: rounding-level (relative 1e-12) for identities computed in floating point, 1e-9
for the root finder and the ODE integration (their stated tolerances).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import boost
from validation.core import Case, Outcome, compare

NAME = "deblasio2015_twoclast_analytic"
ROUND = 1e-12
WHY_ROUND = "an algebraic identity: only floating-point rounding may differ"

# An illustrative field-scale block (inputs, not outputs): beta, U (m/s), M, M2 (kg), f (J), mu, g.
SLOPE_DEG, U, M, M2, F_ENERGY, MU, G = 60.0, 12.0, 1.0e6, 2.0e5, 2.0e7, 0.577, 9.81


def ode_runout(speed: float, friction: float, gravity: float) -> float:
    """Sliding distance of a block decelerated by μ g from ``speed`` (m/s), by ODE integration (m).

    Examples
    --------
    >>> round(ode_runout(10.0, 0.5, 10.0), 6)
    10.0
    """
    if speed <= 0 or friction <= 0 or gravity <= 0:
        raise ValueError(f"ode_runout: need speed, friction, gravity > 0, got {speed}, {friction}, {gravity}")

    def rhs(t: float, y: np.ndarray) -> list[float]:
        return [y[1], -friction * gravity]

    def stop(t: float, y: np.ndarray) -> float:
        return y[1]

    stop.terminal = True  # type: ignore[attr-defined]
    t_end = 2.0 * speed / (friction * gravity)
    sol = solve_ivp(rhs, (0.0, t_end), [0.0, speed], events=stop, rtol=1e-12, atol=1e-12)
    return float(sol.y_events[0][0][0])


def evaluate(results: Mapping[Any, Any], tier: str) -> list[Outcome]:
    """Run the self-checks of the two-clast model and of the runout relations.

    Examples
    --------
    >>> all(o.verdict == "agrees" for o in evaluate({}, "fast"))
    True
    """
    rows: list[Outcome] = []
    r = boost.two_clast(SLOPE_DEG, U, M, M2, F_ENERGY, MU, gravity=G)
    K = float(r.K)
    lhs = 0.5 * M2 * (K * U) ** 2
    rhs = 0.5 * M * U**2 * math.tan(math.radians(SLOPE_DEG)) ** 2 - F_ENERGY
    rows.append(compare(NAME, "two-clast energy identity: 1/2 M2 (K U)^2", lhs, rhs, "J",
                        rtol=ROUND, why=WHY_ROUND + " (vs 1/2 M U^2 tan^2 beta - f)"))
    u1, u2 = (float(x) for x in r.clast_speeds)
    p_gain = ((M - M2) * u1 + M2 * u2 - M * U) / (M * U)
    rows.append(compare(NAME, "pair boost (M2/M) K vs momentum of the two clasts", float(r.boost),
                        p_gain, "-", rtol=ROUND, why=WHY_ROUND))
    stretch = float(boost.sliding_runout(u2, MU, gravity=G) - boost.sliding_runout(u1, MU, gravity=G))
    rows.append(compare(NAME, "deposit stretching R2 - R1 vs two sliding runouts", float(r.stretching),
                        stretch, "m", rtol=1e-10, why=WHY_ROUND + "; R2 - R1 cancels ~1 digit"))

    # critical angle: the root of the energy balance 1/2 M U^2 tan^2 b - f = 0
    bc = float(boost.critical_slope_deg(U, M, F_ENERGY))
    root = brentq(lambda b: 0.5 * M * U**2 * math.tan(math.radians(b)) ** 2 - F_ENERGY,
                  1e-9, 89.999, xtol=1e-12, rtol=1e-14)
    rows.append(compare(NAME, "critical angle beta_c vs root of the energy balance", bc, root, "deg",
                        rtol=1e-9, why="brentq tolerance 1e-12 deg"))
    below = boost.two_clast(bc * (1 - 1e-6), U, M, M2, F_ENERGY, MU, gravity=G)
    above = boost.two_clast(bc * (1 + 1e-6), U, M, M2, F_ENERGY, MU, gravity=G)
    vals = [float(below.boost), float(below.K)]
    explicit = (not bool(below.fragmented)) and all(v == 0.0 for v in vals) and bool(above.fragmented)
    rows.append(
        Outcome(
            NAME, "below beta_c: explicit no-fragmentation result (boost)", vals[0], 0.0, "-",
            "agrees" if explicit else "disagrees",
            f"at beta_c(1-1e-6): fragmented={bool(below.fragmented)}, K={vals[1]!r}, boost={vals[0]!r}; "
            f"at beta_c(1+1e-6): fragmented={bool(above.fragmented)}. Required: flag off, zero "
            "boost, never NaN (docs/model.md#two-clast)",
        )
    )

    # runout: Delta R / R = F^2 + 2F against the ratio of two sliding runouts
    for F in (0.05, 0.5, 2.0):
        ratio = float(boost.sliding_runout(U * (1 + F), MU, gravity=G) / boost.sliding_runout(U, MU, gravity=G)) - 1
        rows.append(compare(NAME, f"Delta R/R = F^2 + 2F at F = {F:g}", float(boost.runout_increase(F)),
                            ratio, "-", rtol=ROUND * 10, why=WHY_ROUND + " (ratio route loses ~1 digit)"))
    # sliding runout vs the sliding ODE
    R = float(boost.sliding_runout(U, MU, gravity=G))
    rows.append(compare(NAME, f"sliding runout U^2/(2 mu g) at U={U:g} m/s, mu={MU:g}", R,
                        ode_runout(U, MU, G), "m", rtol=1e-9,
                        why="ODE integrated with rtol = atol = 1e-12; stop event located to ~1e-10"))
    return rows


CASES = [
    Case(
        name=NAME,
        claim="The two-clast model obeys its energy balance and critical angle, and the sliding-runout "
        "relations hold.",
        compares="analytic vs analytic",
        evaluate=evaluate,
        expected_to_agree=True,
        source="internal",
        citation="our two-clast and runout formulas vs independent routes to the same result "
        "(identities, brentq, solve_ivp)",
    )
]
