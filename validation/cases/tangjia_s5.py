"""DEM S5 (Tangjia Valley 2013, 2D field scale): self-consistency of the shaken bonded DEM.

There are **no published results of the Tangjia study to compare with** (they are withheld
on purpose, SCENES.md S5), so this case checks what can be checked without them and reports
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

The helpers :func:`energy_partition`, :func:`snapshot_observables` and
:func:`fragmentation_sites` are shared with ``examples/tangjia_run.py``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from importlib import resources
from typing import Any

import numpy as np

from validation.cases._dem import BONDED_DEM, scene_requirement
from validation.core import Case, Declared, Outcome, RunSpec, compare, fmt

NAME = "tangjia_s5"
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


def profile() -> np.ndarray:
    """The shipped synthetic profile ``dem/scenes/tangjia_profile.csv`` as rows (x, z) in m.

    Examples
    --------
    >>> p = profile()
    >>> p[0].tolist(), bool(np.all(np.diff(p[:, 0]) > 0))
    ([0.0, 1605.0], True)
    """
    text = (resources.files("dem.scenes") / "tangjia_profile.csv").read_text()
    return np.loadtxt(text.splitlines(), delimiter=",", comments="#", ndmin=2)


def local_gradient_deg(x: np.ndarray, prof: np.ndarray | None = None) -> np.ndarray:
    """Downhill gradient (deg) of the profile segment below each x (m); ends extrapolated.

    Examples
    --------
    >>> local_gradient_deg(np.array([50.0, 1000.0, 3000.0])).round(1).tolist()
    [53.0, 10.0, 8.0]
    """
    p = profile() if prof is None else np.asarray(prof, float)
    seg = np.clip(np.searchsorted(p[:, 0], np.asarray(x, float)) - 1, 0, len(p) - 2)
    dx, dz = p[seg + 1, 0] - p[seg, 0], p[seg + 1, 1] - p[seg, 1]
    return np.degrees(np.arctan2(-dz, dx))


def energy_partition(result: Any, datum: float | None = None) -> dict[str, float]:
    """Energy budget at the end of a run (J) and its residuals.

    Budget: ΔE_p + W_ext = E_k + ΔE_el + E_frag + E_diss,friction + E_diss,damping + residual,
    with ΔE_p = E_p(0) − E_p(end) the potential energy released.  ``dissipated_damping``
    lumps the normal dashpots (disk–disk and disk–terrain) and the local damping: the engine
    does not separate them.  Fractions are of ΔE_p + W_ext.  Residuals:

    * ``residual_converted`` = residual / (ΔE_p + W_ext) (strict);
    * ``residual_e0`` = residual / (E_0 + W_ext), E_0 with the engine's datum y = 0;
    * ``residual_datum`` = the same with E_p measured from ``datum`` (m; default the lowest
      point of the shipped profile);
    * ``residual_engine`` = :meth:`dem.Result.energy_balance`'s last relative residual.

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("free_fall"), progress=False)
    >>> abs(energy_partition(r, datum=0.0)["residual_converted"]) < 1e-3
    True
    """
    s = result.series
    g = float(((result.scene.get("effects") or {}).get("gravity") or {}).get("g", 9.81))
    ep, ek, el = s["potential"], s["kinetic"], s["elastic"]
    ef = s["fragmentation_energy"] if "fragmentation_energy" in s else np.zeros_like(ep)
    wx = s["w_ext"] if "w_ext" in s else np.zeros_like(ep)
    dfr, ddm = s["dissipated_friction"], s["dissipated_damping"]
    e0 = float(ep[0] + ek[0] + el[0] + ef[0] + dfr[0] + ddm[0])
    total = float(ep[-1] + ek[-1] + el[-1] + ef[-1] + dfr[-1] + ddm[-1])
    res = total - float(wx[-1]) - e0
    released = float(ep[0] - ep[-1])
    conv = released + float(wx[-1])
    if datum is None:
        datum = float(profile()[:, 1].min())
    mass = float(np.sum(result.snapshots[0]["mass"])) if result.snapshots else math.nan
    e0_datum = e0 - mass * g * datum if math.isfinite(mass) else math.nan

    def frac(v: float) -> float:
        return v / conv if conv else math.nan

    out = {
        "E0": e0, "E0_datum": e0_datum, "datum": float(datum),
        "released_potential": released, "W_ext": float(wx[-1]), "converted": conv,
        "kinetic": float(ek[-1]), "elastic_change": float(el[-1] - el[0]),
        "fragmentation": float(ef[-1]), "friction": float(dfr[-1] - dfr[0]),
        "damping": float(ddm[-1] - ddm[0]), "residual": res,
        "residual_converted": frac(res),
        "residual_e0": res / (abs(e0) + abs(float(wx[-1]))) if e0 or wx[-1] else math.nan,
        "residual_datum": res / (abs(e0_datum) + abs(float(wx[-1])))
        if math.isfinite(e0_datum) and (e0_datum or wx[-1]) else math.nan,
        "residual_engine": float(result.energy_balance()["residual"][-1]),
    }
    for k in ("kinetic", "elastic_change", "fragmentation", "friction", "damping"):
        out[f"{k}_fraction"] = frac(out[k])
    return out


def snapshot_observables(result: Any, snap: Mapping[str, Any], *, cell: float | None = None,
                         fits: bool = True) -> dict[str, Any]:
    """Observables of one snapshot of a bonded run.

    Damage ratio (from the snapshot's ``bond_broken``), fragmentation energy (series value at
    the snapshot time, J), fragments of ≥ 10 disks (count, F_D, Weibull d_c and ν, fractal D;
    None where a fit cannot be made), mass-weighted granular temperatures T_v (m²/s²) and T_R
    (1/s²) about the local rigid-body motion in neighbourhoods of 5 d₅₀, the bulk solid
    fraction (the solid fraction of each disk's cell, mass-weighted, cells of ``cell`` m,
    default 5 d₅₀), the mass centre x, the front (99th mass percentile of x, m) and the mean
    speed (m/s).

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("s2_zhao2017", duration=2e-4), progress=False)
    >>> o = snapshot_observables(r, r.snapshots[-1], fits=False)
    >>> sorted(o)[:3], o["n_fragments"]
    (['T_R', 'T_v', 'damage'], 1)
    """
    from dem.clusters import fit_size_distribution, snapshot_fragments
    from dem.granular import granular_temperature, solid_fraction_field

    t = float(snap["t"])
    s = result.series
    x, y, vx, vy, w, r = (np.asarray(snap[k], float) for k in ("x", "y", "vx", "vy", "omega",
                                                               "radius"))
    m = np.asarray(snap["mass"], float)
    broken = np.asarray(snap.get("bond_broken", np.zeros(0, bool)), bool)
    out: dict[str, Any] = {"t": t, "damage": float(broken.mean()) if broken.size else 0.0}
    if "fragmentation_energy" in s:
        out["fragmentation_energy"] = float(np.interp(t, s["t"], s["fragmentation_energy"]))
    a0 = float(np.sum(np.pi * np.asarray(result.snapshots[0]["radius"]) ** 2))
    tab = snapshot_fragments(snap, result.bonds, reference_area=a0)
    out["n_fragments"] = len(tab)
    out["largest_fragment_fraction"] = tab.largest_fragment_mass / tab.total_mass
    if fits:
        try:
            fit = fit_size_distribution(tab)
        except ValueError:
            # dem.clusters sums the largest fragment's mass in another order than the total:
            # an intact block (one fragment, no debris) can give m_max > M by rounding, which
            # boost.fragmentation_degree refuses.  That is F_D = 1 and no size fits.
            if len(tab) != 1 or not math.isclose(tab.largest_fragment_mass, tab.total_mass,
                                                  rel_tol=1e-9):
                raise
            fit = None
        out["F_D"] = fit.fragmentation_degree if fit is not None else 1.0
        wb = fit.weibull if fit is not None else None
        fr = fit.fractal if fit is not None else None
        out["weibull_d_c"] = wb.d_c if wb is not None else None
        out["weibull_nu"] = wb.nu if wb is not None else None
        out["fractal_D"] = fr.D if fr is not None else None
    gt = granular_temperature(x, y, vx, vy, w, r, mass=m)
    out["T_v"], out["T_R"] = gt.mean_T_v, gt.mean_T_R
    c = 5.0 * gt.d50 if cell is None else float(cell)
    field = solid_fraction_field(x, y, r, c)
    out["solid_fraction"] = float(np.sum(m * field.at(x, y)) / np.sum(m))
    order = np.argsort(x)
    cm = np.cumsum(m[order]) / np.sum(m)
    out["x_centre"] = float(np.sum(m * x) / np.sum(m))
    out["x_front"] = float(x[order][np.searchsorted(cm, 0.99)])
    out["mean_speed"] = float(np.sum(m * np.hypot(vx, vy)) / np.sum(m))
    return out


def fragmentation_sites(result: Any, prof: np.ndarray | None = None) -> list[dict[str, Any]]:
    """When and where bonds break: one row per snapshot interval with new breaks.

    A bond that is intact at one snapshot and broken at the next is placed at the mean of
    its two disks' centres over the two snapshots (the break happened in between).  Rows:
    interval (s), new breaks, their median x (m) and its range (10–90 %), the fraction of them
    on ground steeper than 30° (the source slope), on the break (10.5–30°) and on the valley
    (≤ 10.5°), and the fraction in the lower quarter of the initial mass (by the bond's
    initial distance from the sliding surface) — the base of the mass.

    Examples
    --------
    >>> fragmentation_sites.__name__
    'fragmentation_sites'
    """
    snaps = result.snapshots
    bi, bj = np.asarray(result.bonds["i"]), np.asarray(result.bonds["j"])
    p = profile() if prof is None else np.asarray(prof, float)
    s0 = snaps[0]
    # initial height above the sliding surface: distance from the profile line below x
    xm0 = 0.5 * (s0["x"][bi] + s0["x"][bj])
    ym0 = 0.5 * (s0["y"][bi] + s0["y"][bj])
    zg = np.interp(xm0, p[:, 0], p[:, 1])
    beta = np.radians(local_gradient_deg(xm0, p))
    h0 = (ym0 - zg) * np.cos(beta)
    base = h0 <= 0.25 * np.max(h0)
    rows = []
    for a, b in zip(snaps[:-1], snaps[1:], strict=False):
        new = np.asarray(b["bond_broken"], bool) & ~np.asarray(a["bond_broken"], bool)
        k = int(new.sum())
        if k == 0:
            continue
        xm = 0.25 * (a["x"][bi[new]] + a["x"][bj[new]] + b["x"][bi[new]] + b["x"][bj[new]])
        grad = local_gradient_deg(xm, p)
        rows.append({
            "t0": float(a["t"]), "t1": float(b["t"]), "new_breaks": k,
            "x_median": float(np.median(xm)), "x_p10": float(np.percentile(xm, 10)),
            "x_p90": float(np.percentile(xm, 90)),
            "on_source_slope": float(np.mean(grad > 30.0)),
            "on_break": float(np.mean((grad > 10.5) & (grad <= 30.0))),
            "on_valley": float(np.mean(grad <= 10.5)),
            "in_base_quarter": float(np.mean(base[new])),
        })
    return rows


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
