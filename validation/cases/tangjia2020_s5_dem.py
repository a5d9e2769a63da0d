"""DEM S5 (Tangjia Valley 2013, 2D field scale): self-consistency of the shaken bonded DEM.

There are **no published results of the Tangjia study to compare with** (they are withheld
on purpose, docs/scenes.md#s5-tangjia), so this case checks what can be checked without them and reports
the observables as findings:

* the energy balance E_0 + W_ext = E_p + E_k + E_el + E_frag + E_diss closes on the CI scene
  ``s5_tangjia_ci`` (the first 10 s: release, the impact of the mass at the slope break and
  most of its fragmentation), to ≤ 1 % of the energy actually converted, ΔE_p + W_ext — a
  strict scale; relative to E_0 + W_ext with E_p measured from sea level (the engine's datum,
  elevations a.s.l.) the residual is ~10⁻⁶ and says little, and is reported as well;
* the work of the moving terrain W_ext, where it is the only energy input (the CI scene with
  gravity off, the mass set down on the slope and a strong 2 s synthetic record, PGA 10 m/s²): the balance closes to ≤ 1 %
  of W_ext, and the kernel's accumulator agrees within 2 % with an independent estimate
  Σ F_terrain · u̇ Δt from the sampled terrain force and the prescribed terrain velocity;
* the observables (damage ratio, fragmentation energy, fragment count, F_D, Weibull d_c and
  ν, fractal D, granular temperatures, solid fraction, energy partition) of the 10 s run, in
  the detail table of the first row — reported, not compared.

The measures are :func:`dem.observables.energy.energy_partition` and
:func:`dem.observables.snapshot.snapshot_observables`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from validation.cases._dem import BONDED_DEM, scene_requirement
from validation.core import Case, Declared, Outcome, RunSpec, compare, fmt

NAME = "tangjia2020_s5_dem"
CI_SCENE = "s5_tangjia_ci"
#: the 10 s CI run (fast tier and full tier alike: the study size is run by the example)
MAIN = RunSpec(CI_SCENE, {"duration": 10.0})
#: gravity off, the mass set down on the slope (the scene's 0.05 m lift removed: the origin
#: moved by -0.05 m along the slope normal), a strong short record, fine sampling: W_ext is
#: the only input
WEXT = RunSpec(CI_SCENE, {"duration": 2.0, "effects__gravity__g": 0.0, "pga": 10.0,
                          "effects__base_shaking__duration": 2.0,
                          "particles__mass__origin": [88.5393, 1487.5044],
                          "run__output_interval": 0.001, "run__snapshot_interval": 0.0})
TOL = 0.01


def runs(tier: str) -> list[RunSpec]:
    """The 10 s CI run and the W_ext-only run (both tiers).

    Examples
    --------
    >>> [s.scene for s in runs("fast")]
    ['s5_tangjia_ci', 's5_tangjia_ci']
    """
    return [MAIN, WEXT]


def _wext_independent(result: Any) -> float:
    """Σ F_terrain · u̇ Δt from the sampled series and the prescribed terrain velocity (J)."""
    import dem

    s = result.series
    sc = dem.load_scene(CI_SCENE, **dict(WEXT.overrides))
    tab = sc.effects["base_shaking"].table()
    t = s["t"]
    vx, vy = np.interp(t, tab[:, 0], tab[:, 3]), np.interp(t, tab[:, 0], tab[:, 4])
    p = s["terrain_fx"] * vx + s["terrain_fy"] * vy
    return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(t)))


def evaluate(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    """Energy-balance and W_ext rows; observables in the first row's table.

    Examples
    --------
    >>> evaluate({}, "fast")  # doctest: +SKIP
    """
    from dem.observables.energy import energy_partition
    from dem.observables.snapshot import snapshot_observables

    main = results[MAIN].payload
    wx = results[WEXT].payload
    ep = energy_partition(main)
    table = []
    for snap in main.snapshots[::4]:
        o = snapshot_observables(main, snap)
        table.append({k: (fmt(v, 3) if isinstance(v, float) else ("-" if v is None else v))
                      for k, v in o.items()})
    table.append({"t": "energy partition (fractions of dE_p + W_ext)",
                  **{k: fmt(ep[f"{k}_fraction"], 3) for k in
                     ("kinetic", "elastic_change", "fragmentation", "friction", "damping")},
                  "W_ext (J)": fmt(ep["W_ext"], 3)})
    rows = [compare(
        NAME, f"energy balance residual / (dE_p + W_ext), {CI_SCENE}, first 10 s",
        abs(ep["residual_converted"]), 0.0, "-", atol=TOL,
        why=(f"the issue's 1 % closure, on the strict scale of the energy converted "
             f"(dE_p = {fmt(ep['released_potential'], 3)} J, W_ext = {fmt(ep['W_ext'], 3)} J); "
             f"relative to E_0 + W_ext (datum sea level) it is {fmt(abs(ep['residual_e0']), 2)}, "
             f"with the datum at the profile's lowest point "
             f"{fmt(abs(ep['residual_datum']), 2)}. Observables in the table are reported, "
             "not compared: no published results are given"),
        explain="the dissipation, fragmentation or W_ext accumulators miss energy"),
    ]
    rows[0].table = table
    rows.append(compare(
        NAME, "energy balance residual / (E_0 + W_ext), sea-level datum, first 10 s",
        abs(ep["residual_e0"]), 0.0, "-", atol=TOL,
        why="the issue's wording; E_p from y = 0 with elevations a.s.l. makes E_0 ~ 10^3 x the "
            "energy converted, so this row is weak: the row above is the real check"))
    ew = energy_partition(wx, datum=0.0)
    rows.append(compare(
        NAME, "energy balance residual / W_ext, gravity off, 2 s strong shaking (PGA 10 m/s^2)",
        abs(ew["residual"] / ew["W_ext"]) if ew["W_ext"] else math.inf, 0.0, "-", atol=TOL,
        why=f"W_ext = {fmt(ew['W_ext'], 3)} J is the only energy input here: the balance tests "
            "the moving-terrain work directly"))
    indep = _wext_independent(wx)
    rows.append(compare(
        NAME, "W_ext: kernel accumulator vs sum of F_terrain . u_dot dt (sampled every 1 ms)",
        ew["W_ext"], indep, "J", rtol=0.02,
        why="the independent sum uses the terrain force sampled every 1 ms (~3 steps) against a "
            "record with content up to 10 Hz: trapezoidal sampling error of order 1 %"))
    return rows


CASES = [
    Case(
        name=NAME,
        claim="The shaken bonded DEM of the Tangjia scene conserves energy including the work "
        "of the moving terrain (E_0 + W_ext = E_p + E_k + E_el + E_frag + E_diss to 1 %), "
        "and reports the study's observables.",
        compares="DEM self-consistency",
        evaluate=evaluate,
        runs=runs,
        requires=(BONDED_DEM, scene_requirement(CI_SCENE, "issue 8")),
        declared=(Declared("energy balance residual / (dE_p + W_ext)", 0.0, "-"),
                  Declared("energy balance residual / W_ext (gravity off)", 0.0, "-"),
                  Declared("W_ext accumulator vs sum F.u_dot dt", "independent sum", "J")),
        expected_to_agree=True,
        note="No published Tangjia results are given to rockboost: the rows are conservation "
        "checks (the closed-form identity of energy conservation), and the observables are "
        "reported as findings. Profile and loading are synthetic (see dem/scenes/s5_tangjia.toml).",
    )
]
