"""DEM S5 (Tangjia Valley 2013, 2D field scale): self-consistency of the settled, shaken DEM.

The scene (``s5_tangjia_ci``, docs/scenes.md#s5-tangjia) is built as the paper builds it: the
jointed mass settles under gravity until the base shaking starts (``start`` = 30 s), is
shaken for 45 s and left under gravity for 45 s.  There are **no published results of the
Tangjia study to compare with** (they are withheld on purpose) and our profile and record are
synthetic, so this case checks what can be checked without them and reports the rest:

internal checks (``consistent`` when they pass):

* the equilibrium check at the start of the shaking (:func:`dem.observables.tangjia.
  equilibrium_check`, the tolerances the scene states: mean unbalanced force ratio ≤ 1e-3,
  E_k / M ≤ 1e-4 J/kg), one row per seed;
* the energy balance E_p + E_k + E_el + E_frag + E_diss − W_ext between the start of the
  shaking and the end of the run closes to ≤ 1 % of the energy converted in that window,
  ΔE_p + W_ext;
* the partition identity: friction + collisions + other damping equals the engine's total
  dissipation since the start of the shaking (:func:`dem.observables.tangjia.
  energy_partition_tangjia`);
* the work of the moving terrain where it is the only input (gravity off, the mass set down
  on the bench, the shaking from t = 0, a strong 2 s record): the balance closes to ≤ 1 % of
  W_ext, and the kernel's accumulator agrees within 2 % with an independent estimate
  Σ F_terrain · u̇ Δt from the sampled terrain force and the prescribed terrain velocity;

measured (no reference): the shares of friction, collisions and other damping in the
dissipation since the start of the shaking, the mean disk speed in the paper's phases, the
stop time, the bonds broken during and after the shaking, the runout and front advance —
mean ± sample standard deviation over the packing seeds ``SEEDS`` in the ``--full`` tier
(120 s runs); the fast tier runs one seed through the settle phase and the first 10 s of the
shaking (phase 1 only: no stop time, no "after the shaking").
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from validation.cases._dem import BONDED_DEM, scene_requirement
from validation.core import Case, Declared, Outcome, RunSpec, compare, fmt
from validation.spread import spread

NAME = "tangjia2020_s5_dem"
CI_SCENE = "s5_tangjia_ci"
#: packing seeds of the full tier (``run.seed``: the packing; the record is the same)
SEEDS = (1, 2, 3)
#: fast tier: the scene's settle phase (30 s) and the first 10 s of the shaking (phase 1)
FAST = RunSpec(CI_SCENE, {"duration": 40.0})
#: full tier: the scene's 120 s run (settle, 45 s shaking, 45 s under gravity) per seed
FULL = tuple(RunSpec(CI_SCENE, {"run__seed": s}) for s in SEEDS)
#: gravity off, the mass set down on the bench (the scene's 1 mm gap removed: origin
#: [95.9478, 1479.001] -> [95.9478, 1479.0]), the shaking from t = 0 (no settle phase is
#: needed without gravity), a strong short record, fine sampling: W_ext is the only input
WEXT = RunSpec(CI_SCENE, {"duration": 2.0, "effects__gravity__g": 0.0, "pga": 10.0,
                          "start": 0.0, "effects__base_shaking__duration": 2.0,
                          "particles__mass__origin": [95.9478, 1479.0],
                          "run__output_interval": 0.001, "run__snapshot_interval": 0.0})
TOL = 0.01
#: the partition identity: sums of float64 accumulators, rounding only
IDENTITY_TOL = 1e-9


def runs(tier: str) -> list[RunSpec]:
    """The main run(s) of the tier and the W_ext-only run.

    Examples
    --------
    >>> [s.overrides.get("duration") for s in runs("fast")]
    [40.0, 2.0]
    >>> len(runs("full"))
    4
    """
    return [FAST, WEXT] if tier == "fast" else [*FULL, WEXT]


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


def _balance_since(series: Mapping[str, Any], t0: float) -> dict[str, float]:
    """Energy balance between the last sample at or before ``t0`` and the end (J, -)."""
    t = np.asarray(series["t"], float)
    k0 = max(int(np.searchsorted(t, t0 + 1e-9 * max(1.0, abs(t0)), side="right")) - 1, 0)

    def col(key: str) -> np.ndarray:
        return np.asarray(series[key], float) if key in series else np.zeros_like(t)

    total = (col("potential") + col("kinetic") + col("elastic") + col("fragmentation_energy")
             + col("dissipated") - col("w_ext"))
    released = float(col("potential")[k0] - col("potential")[-1])
    w_ext = float(col("w_ext")[-1] - col("w_ext")[k0])
    residual = float(total[-1] - total[k0])
    conv = released + w_ext
    return {"residual": residual, "released": released, "w_ext": w_ext,
            "relative": residual / conv if conv else math.nan}


def observe(result: Any) -> dict[str, Any]:
    """The S5 measures of one run (see the module doc).

    Parameters
    ----------
    result : dem.Result
        A run of ``s5_tangjia`` or ``s5_tangjia_ci`` that reached the shaking.

    Returns
    -------
    dict
        ``t_start``, ``t_end_shaking``, ``t_end`` (s), ``eq``
        (:class:`dem.observables.tangjia.EquilibriumCheck`), ``phases`` (three
        :class:`~dem.observables.tangjia.MotionPhase`), ``bonds``, ``partition``,
        ``balance``, ``stop_time`` (s after the start of the shaking), ``runout``,
        ``front_advance`` (m), ``peak_max_speed`` (m/s).

    Examples
    --------
    >>> FAST.overrides["duration"]  # the fast tier's run: settle + the first 10 s of shaking
    40.0
    """
    from dem.observables import tangjia as tj

    t0, t1 = tj.shaking_window(result)
    eq = tj.equilibrium_check(result)
    h = tj.speed_history(result.snapshots)
    phases = tj.motion_phases(h["t"], h["mean"], h["max"], t0)
    bonds = tj.bond_breakage(result)
    part = tj.energy_partition_tangjia(result.series, t0)
    s0 = [s for s in result.snapshots if float(s["t"]) <= t0 + 1e-9][-1]
    s1 = result.snapshots[-1]
    return {
        "t_start": t0, "t_end_shaking": t1, "t_end": float(s1["t"]), "eq": eq,
        "phases": phases, "bonds": bonds, "partition": part,
        "balance": _balance_since(result.series, t0),
        "stop_time": tj.stop_time(h["t"], h["mean"], t0),
        "runout": tj.runout_front(s0, s1),
        "front_advance": float(np.max(s1["x"]) - np.max(s0["x"])),
        "peak_max_speed": float(np.nanmax([p.peak_max_speed for p in phases])),
    }


def _measured(quantity: str, values: list[float], unit: str, seeds: tuple[int, ...],
              why: str) -> Outcome:
    s = spread(values)
    if len(seeds) > 1:
        how = f"mean ± sd over seeds {list(seeds)}: {s.text(3, unit)}"
    else:
        how = f"1 seed ({seeds[0]}): no spread"
    return Outcome(NAME, quantity, s.mean, "-", unit, "measured", f"{how}; {why}",
                   expected_to_agree=False, source="internal",
                   citation="our DEM (synthetic profile and record; the paper's values withheld)")


def evaluate(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    """Internal checks per seed and the measured observables (see the module doc).

    Examples
    --------
    >>> evaluate({}, "fast")  # doctest: +SKIP
    """
    from dem.observables.energy import energy_partition
    from dem.observables.tangjia import EK_PER_MASS_TOL, RATIO_TOL

    specs = [FAST] if tier == "fast" else list(FULL)
    seeds = SEEDS[:1] if tier == "fast" else SEEDS
    obs = [observe(results[sp].payload) for sp in specs]
    window = ("first 10 s of the shaking" if tier == "fast"
              else "from the start of the shaking to 120 s")
    rows: list[Outcome] = []
    for seed, o in zip(seeds, obs, strict=True):
        eq, bal, part = o["eq"], o["balance"], o["partition"]
        rows.append(compare(
            NAME, f"seed {seed}: mean unbalanced force ratio at the start of the shaking "
            f"(t = {fmt(eq.t, 4)} s)", eq.ratio_mean, 0.0, "-", atol=RATIO_TOL,
            why=f"the scene's equilibrium tolerance (mean |F_net| / mean m g, PFC's average "
                f"ratio; max ratio {fmt(eq.ratio_max, 3)}): the mass has settled under gravity "
                "before the shaking starts",
            explain="the 30 s settle phase did not bring this packing to the stated tolerance",
            source="internal", citation="dem.observables.tangjia.equilibrium_check"))
        rows.append(compare(
            NAME, f"seed {seed}: E_k / M at the start of the shaking", eq.kinetic_per_mass,
            0.0, "J/kg", atol=EK_PER_MASS_TOL,
            why="the scene's equilibrium tolerance (an rms speed of 1.4 cm/s)",
            explain="the mass is still moving when the shaking starts",
            source="internal", citation="dem.observables.tangjia.equilibrium_check"))
        rows.append(compare(
            NAME, f"seed {seed}: energy balance residual / (dE_p + W_ext), {window}",
            abs(bal["relative"]), 0.0, "-", atol=TOL,
            why=f"a 1 % closure on the energy converted in the window (dE_p = "
                f"{fmt(bal['released'], 3)} J, W_ext = {fmt(bal['w_ext'], 3)} J)",
            explain="the dissipation, fragmentation or W_ext accumulators miss energy",
            source="internal", citation="E_p + E_k + E_el + E_frag + E_diss - W_ext, series"))
        rows.append(compare(
            NAME, f"seed {seed}: partition identity |friction + collisions + other damping "
            "- total dissipated| / total", abs(part["unlisted"]) / part["total"], 0.0, "-",
            atol=IDENTITY_TOL,
            why=f"every dissipation term of the scene is in one of the three parts (total "
                f"{fmt(part['total'], 3)} J since the start of the shaking): rounding only",
            explain="a dissipation term of the engine is missing from the partition",
            source="internal", citation="dem.observables.tangjia.energy_partition_tangjia"))
    wx = results[WEXT].payload
    ew = energy_partition(wx, datum=0.0)
    rows.append(compare(
        NAME, "energy balance residual / W_ext, gravity off, 2 s strong shaking (PGA 10 m/s^2)",
        abs(ew["residual"] / ew["W_ext"]) if ew["W_ext"] else math.inf, 0.0, "-", atol=TOL,
        why=f"W_ext = {fmt(ew['W_ext'], 3)} J is the only energy input here: the balance tests "
            "the moving-terrain work directly", source="internal",
        citation="energy balance of the series"))
    indep = _wext_independent(wx)
    rows.append(compare(
        NAME, "W_ext: kernel accumulator vs sum of F_terrain . u_dot dt (sampled every 1 ms)",
        ew["W_ext"], indep, "J", rtol=0.02,
        why="the independent sum uses the terrain force sampled every 1 ms (~3 steps) against a "
            "record with content up to 10 Hz: trapezoidal sampling error of order 1 %",
        source="internal", citation="sum of the sampled terrain force times the prescribed "
        "terrain velocity"))

    def m(quantity: str, key: Any, unit: str, why: str) -> None:
        rows.append(_measured(quantity, [float(key(o)) for o in obs], unit, seeds, why))

    shares = "of the energy dissipated since the start of the shaking"
    m(f"friction share ({window})", lambda o: o["partition"]["friction_share"], "-",
      f"disk-disk (incl. the tangential dashpot) + disk-terrain friction, {shares}")
    m(f"collision share ({window})", lambda o: o["partition"]["collision_share"], "-",
      f"normal dashpots (the paper's viscous damping), {shares}")
    m(f"other damping share ({window})", lambda o: o["partition"]["other_damping_share"], "-",
      f"local damping, {shares} (the settle damping ends when the shaking starts: 0 by construction)")
    n_phases = 1 if tier == "fast" else 3
    for p in range(n_phases):
        ph = obs[0]["phases"][p]
        hi = "end" if math.isinf(ph.t1) else f"{fmt(ph.t1, 3)} s"
        m(f"mean disk speed, phase {p + 1} '{ph.name}' ({fmt(ph.t0, 3)} s - {hi} after the "
          "start of the shaking)", lambda o, p=p: o["phases"][p].mean_speed, "m/s",
          "time average of the arithmetic mean disk speed (snapshots every 0.5 s)")
    m(f"peak max disk speed ({window})", lambda o: o["peak_max_speed"], "m/s",
      "largest V_max = max_i |v_i| over the snapshots of the shaking and after")
    if tier != "fast":
        m("stop time (mean disk speed < 0.1 m/s to the end), s after the start of the shaking",
          lambda o: o["stop_time"], "s",
          "NaN (counted in n) = still moving at 120 s; under the default record this is the "
          "shaking-driven vibration dying down, not an avalanche stopping")
    m(f"bonds broken during the shaking ({window})",
      lambda o: o["bonds"]["broken_shaking"], "-",
      "counted from the start of the shaking (bonds intact then: "
      f"{obs[0]['bonds']['bonds_static']} for seed {seeds[0]})")
    if tier != "fast":
        m("bonds broken after the shaking (75 s - 120 s)",
          lambda o: o["bonds"]["broken_after_shaking"], "-",
          "the paper's additional breakage in the deposition phase")
    m("bonds broken in the settle phase", lambda o: o["bonds"]["broken_settle"], "-",
      "before the shaking: gravity alone")
    m(f"runout at t = {fmt(obs[0]['t_end'], 3)} s (x of 95 % of the mass - front at the start "
      "of the shaking)", lambda o: o["runout"], "m",
      "negative: the mass has not left the bench")
    m(f"front advance at t = {fmt(obs[0]['t_end'], 3)} s", lambda o: o["front_advance"], "m",
      "largest disk x at the end minus at the start of the shaking")
    rows[0].table = [{
        "seed": seed, "t check (s)": fmt(o["eq"].t, 4),
        "ratio mean": fmt(o["eq"].ratio_mean, 3), "ratio max": fmt(o["eq"].ratio_max, 3),
        "E_k/M (J/kg)": fmt(o["eq"].kinetic_per_mass, 3),
        "W_ext since start (J)": fmt(o["balance"]["w_ext"], 3),
        "dissipated since start (J)": fmt(o["partition"]["total"], 3),
        "friction share": fmt(o["partition"]["friction_share"], 3),
        "collision share": fmt(o["partition"]["collision_share"], 3),
        "broken bonds (shaking)": o["bonds"]["broken_shaking"],
        "runout (m)": fmt(o["runout"], 4), "stop time (s)": fmt(o["stop_time"], 3),
    } for seed, o in zip(seeds, obs, strict=True)]
    rows[0].caption = (f"S5 ({CI_SCENE}, {window}): the measures of each seed (our DEM; "
                       "no published values to compare with).")
    return rows


CASES = [
    Case(
        name=NAME,
        claim="The settled, shaken bonded DEM of the Tangjia scene starts the shaking in "
        "equilibrium, conserves energy including the work of the moving terrain, splits its "
        "dissipation exactly into friction, collisions and other damping, and reports the "
        "study's observables.",
        compares="DEM self-consistency",
        evaluate=evaluate,
        runs=runs,
        requires=(BONDED_DEM, scene_requirement(CI_SCENE, "the Tangjia scenes")),
        declared=(Declared("mean unbalanced force ratio at the start of the shaking", 0.0, "-"),
                  Declared("E_k / M at the start of the shaking", 0.0, "J/kg"),
                  Declared("energy balance residual / (dE_p + W_ext) since the shaking start",
                           0.0, "-"),
                  Declared("partition identity", 0.0, "-"),
                  Declared("energy balance residual / W_ext (gravity off)", 0.0, "-"),
                  Declared("W_ext accumulator vs sum F.u_dot dt", "independent sum", "J"),
                  Declared("friction / collision / other damping shares, speeds, stop time, "
                           "broken bonds, runout", "measured", "-")),
        expected_to_agree=True,
        source="internal",
        citation="equilibrium, energy balance and partition of our DEM, recomputed from the "
        "series",
        note="No published Tangjia results are given to rockboost: the checks are internal, the "
        "observables are measured. Profile and record are synthetic (see "
        "dem/scenes/s5_tangjia.toml); under the default record (PGA 2 m/s^2) the mass does not "
        "fail.",
    )
]
