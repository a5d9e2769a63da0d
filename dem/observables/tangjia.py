"""Measures of the Tangjia study (S5): equilibrium before the shaking, phases of motion, stop
time, speeds, bond breakage after the shaking, and the energy partition.

Definitions (Tangjia 2020, the paper's sections named in each function):

* **equilibrium check** (Sect. "Earthquake Loading and Boundary Conditions": "After the primary
  stress field is generated due to gravity, seismic motion is applied"): at the start of the
  shaking, the mean unbalanced force ratio mean |F_net| / mean m g (PFC's average ratio, with
  gravity the only applied load) and the kinetic energy per unit mass E_k / M are below stated
  tolerances (:func:`equilibrium_check`);
* **three phases of motion** (Sect. "Kinematics of the Rock Avalanche"): "(1) early
  acceleration (t < 10 s) with low seismic shaking intensity; (2) high-speed long-runout with
  intense seismic shakings (10 s < t < 45 s); (3) final, low-speed deposition under gravity
  only (t > 45 s)", t counted from the start of the shaking (:func:`motion_phases`);
* **maximum and average velocity**: V_max = max_i |v_i| over the disks at a time (the paper's
  definition) and the average velocity, which the paper does not define by a formula: here
  the arithmetic mean of |v_i| over the disks, the same population as V_max
  (:func:`speed_history`);
* **stop time**: the first time after which the average velocity stays below ``v_stop``
  (default 0.1 m/s, ours) to the end of the run, counted from the start of the shaking
  (:func:`stop_time`);
* **bond breakage after the shaking** (Sect. "Energy Regime and Rock Damage": "The subsequent
  sliding and collision of fragments in the low-speed deposition phase leads to an
  additional [...] of bond breakage"): bonds broken during the settle phase, the shaking and
  after it, with the damage ratio D = broken / bonds intact "at initial static state"
  (:func:`bond_breakage`);
* **energy partition** (Sect. "Energy Regime and Rock Damage", Eq. 8: "energy is mainly
  dissipated through frictional sliding and viscous damping"; "all the total energy E_0 is
  dissipated by friction [...] and by collisions"): the dissipation since the start of the
  shaking split into friction (E_μ: disk–disk and disk–terrain), dashpots — the paper's
  viscous damping E_β, its "collisions" (disk–disk and disk–terrain) — and any other damping
  (local damping), each also separately, with shares of the total dissipated energy
  (:func:`energy_partition_tangjia`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "EquilibriumCheck",
    "MotionPhase",
    "PAPER_PHASE_BOUNDS",
    "bond_breakage",
    "energy_partition_tangjia",
    "equilibrium_check",
    "equilibrium_from_series",
    "motion_phases",
    "runout_front",
    "shaking_window",
    "speed_history",
    "stop_time",
]

#: the paper's phase boundaries, seconds after the start of the shaking
PAPER_PHASE_BOUNDS = (10.0, 45.0)
#: tolerances of the equilibrium check (ours): mean unbalanced force ratio, E_k / M (J/kg)
RATIO_TOL = 1e-3
EK_PER_MASS_TOL = 1e-4


def _finite_nonneg(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v) or v < 0.0:
        raise ValueError(f"{name} = {value!r}: expected a finite number >= 0")
    return v


@dataclass(frozen=True)
class EquilibriumCheck:
    """The state at the start of the shaking and whether it is in equilibrium.

    Attributes
    ----------
    t : float
        Time of the sample checked (s).
    ratio_mean, ratio_max : float
        mean |F_net| / mean m g and max |F_net| / mean m g of the mobile disks (-).
    kinetic_per_mass : float
        E_k / M (J/kg).
    ratio_tol, ek_tol : float
        The tolerances (-, J/kg).
    ok : bool
        ``ratio_mean <= ratio_tol`` and ``kinetic_per_mass <= ek_tol``.
    """

    t: float
    ratio_mean: float
    ratio_max: float
    kinetic_per_mass: float
    ratio_tol: float
    ek_tol: float

    @property
    def ok(self) -> bool:
        """Whether both tolerances hold."""
        return bool(self.ratio_mean <= self.ratio_tol and self.kinetic_per_mass <= self.ek_tol)


def equilibrium_from_series(t: ArrayLike, ratio_mean: ArrayLike, ratio_max: ArrayLike,
                            kinetic: ArrayLike, mass: float, t_check: float, *,
                            ratio_tol: float = RATIO_TOL,
                            ek_tol: float = EK_PER_MASS_TOL) -> EquilibriumCheck:
    """Equilibrium check at the last sample at or before ``t_check`` (see the module doc).

    Parameters
    ----------
    t, ratio_mean, ratio_max, kinetic : array_like
        Sample times (s), the unbalanced force ratios (-) and the kinetic energy (J).
    mass : float
        Total mass of the mobile disks (kg, > 0).
    t_check : float
        Time of the check (s), e.g. the start of the shaking.
    ratio_tol, ek_tol : float
        Tolerances on the mean ratio (-) and on E_k / M (J/kg).

    Examples
    --------
    >>> c = equilibrium_from_series([0, 1, 2], [1.0, 1e-2, 1e-4], [2.0, 1e-1, 1e-3],
    ...                             [5.0, 1.0, 1e-3], 100.0, 2.0)
    >>> c.t, c.ratio_mean, c.ok
    (2.0, 0.0001, True)
    """
    t = np.asarray(t, float)
    if t.size == 0:
        raise ValueError("t: no samples")
    if not (math.isfinite(mass) and mass > 0):
        raise ValueError(f"mass = {mass!r}: expected a finite number > 0 (kg)")
    k = int(np.searchsorted(t, float(t_check) + 1e-9 * max(1.0, abs(t_check)), side="right")) - 1
    if k < 0:
        raise ValueError(f"t_check = {t_check!r}: before the first sample t = {t[0]:g} s")
    return EquilibriumCheck(float(t[k]), float(np.asarray(ratio_mean, float)[k]),
                            float(np.asarray(ratio_max, float)[k]),
                            float(np.asarray(kinetic, float)[k]) / mass,
                            _finite_nonneg("ratio_tol", ratio_tol),
                            _finite_nonneg("ek_tol", ek_tol))


def shaking_window(result: Any) -> tuple[float, float]:
    """Start and end of the shaking in simulation time (s), from the run's ``shaking_window``
    event (:mod:`dem.effects.base_shaking`).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> shaking_window(SimpleNamespace(meta={"shaking_window": {"start": 10.0, "end": 55.0}}))
    (10.0, 55.0)
    """
    w = (getattr(result, "meta", None) or {}).get("shaking_window")
    if not w:
        raise ValueError("result: no 'shaking_window' event (a run with effects.base_shaking)")
    return float(w["start"]), float(w["end"])


def _mobile_mass(result: Any) -> float:
    snap = result.snapshots[0]
    return float(np.sum(snap["mass"]))


def equilibrium_check(result: Any, t_check: float | None = None, *,
                      ratio_tol: float = RATIO_TOL,
                      ek_tol: float = EK_PER_MASS_TOL) -> EquilibriumCheck:
    """Equilibrium check of a run at the start of its shaking (or at ``t_check``, s).

    Needs the series ``unbalanced_force_ratio``, ``unbalanced_force_ratio_max`` and
    ``kinetic`` (a run with :mod:`dem.effects.base_shaking` and gravity).  Tolerances (ours,
    stated before the runs): mean ratio ≤ 1e-3 (PFC's default ``solve ratio`` is 1e-5; the
    paper's dashpots alone reach 1e-3 only slowly, hence the S5 scenes' settle damping,
    ``effects.local_damping.until``) and E_k / M ≤ 1e-4 J/kg (an rms speed of 1.4 cm/s).

    Examples
    --------
    >>> equilibrium_check(None)  # doctest: +SKIP
    """
    s = result.series
    for key in ("unbalanced_force_ratio", "unbalanced_force_ratio_max", "kinetic"):
        if key not in s:
            raise ValueError(f"result: series {key!r} is missing (a run with "
                             "effects.base_shaking and effects.gravity)")
    if t_check is None:
        t_check = shaking_window(result)[0]
    return equilibrium_from_series(s["t"], s["unbalanced_force_ratio"],
                                   s["unbalanced_force_ratio_max"], s["kinetic"],
                                   _mobile_mass(result), t_check, ratio_tol=ratio_tol,
                                   ek_tol=ek_tol)


def speed_history(snapshots: Sequence[Mapping[str, Any]]) -> dict[str, np.ndarray]:
    """Average and maximum disk speed at every snapshot.

    Returns ``t`` (s), ``mean`` (arithmetic mean of |v_i| over the disks, m/s) and ``max``
    (the paper's V_max = max_i |v_i|, m/s).

    Examples
    --------
    >>> import numpy as np
    >>> h = speed_history([{"t": 0.0, "vx": np.array([3.0, 0.0]), "vy": np.array([4.0, 0.0])}])
    >>> float(h["mean"][0]), float(h["max"][0])
    (2.5, 5.0)
    """
    if not snapshots:
        raise ValueError("snapshots: none given")
    t, mean, mx = [], [], []
    for sn in snapshots:
        sp = np.hypot(np.asarray(sn["vx"], float), np.asarray(sn["vy"], float))
        t.append(float(sn["t"]))
        mean.append(float(sp.mean()) if sp.size else math.nan)
        mx.append(float(sp.max()) if sp.size else math.nan)
    return {"t": np.array(t), "mean": np.array(mean), "max": np.array(mx)}


@dataclass(frozen=True)
class MotionPhase:
    """One phase of motion: its window (s after the start of the shaking) and its speeds.

    Attributes
    ----------
    name : str
        ``"early acceleration"``, ``"high-speed runout"`` or ``"deposition"``.
    t0, t1 : float
        Window, seconds after the start of the shaking (``t1`` may be ``inf``).
    mean_speed : float
        Time average of the average velocity over the samples in the window (m/s).
    peak_mean_speed, peak_max_speed : float
        Largest average velocity and largest V_max in the window (m/s).
    t_peak : float
        Time of ``peak_mean_speed`` (s after the start of the shaking).
    n_samples : int
        Samples in the window (0: NaN speeds).
    """

    name: str
    t0: float
    t1: float
    mean_speed: float
    peak_mean_speed: float
    peak_max_speed: float
    t_peak: float
    n_samples: int


_PHASE_NAMES = ("early acceleration", "high-speed runout", "deposition")


def motion_phases(t: ArrayLike, mean_speed: ArrayLike, max_speed: ArrayLike,
                  t_start: float,
                  bounds: tuple[float, float] = PAPER_PHASE_BOUNDS) -> list[MotionPhase]:
    """The paper's three phases of motion with the speeds in each.

    Phase 1 "early acceleration" is 0 ≤ t' < ``bounds[0]``, phase 2 "high-speed runout"
    ``bounds[0]`` ≤ t' < ``bounds[1]``, phase 3 "deposition" t' ≥ ``bounds[1]``, with
    t' = t − ``t_start`` the time since the start of the shaking.  The paper's bounds are
    10 s (end of the low-intensity shaking of its record) and 45 s (end of the record).

    Parameters
    ----------
    t, mean_speed, max_speed : array_like
        Sample times (s) and the average and maximum disk speeds (m/s), e.g. from
        :func:`speed_history`.
    t_start : float
        Start of the shaking (s).
    bounds : (float, float)
        Phase boundaries, s after ``t_start`` (0 < b1 < b2).

    Examples
    --------
    >>> ph = motion_phases([0, 5, 20, 50, 60], [0, 1, 8, 2, 0.0], [0, 2, 15, 5, 0.0], 0.0)
    >>> [(p.name, p.peak_mean_speed) for p in ph]
    [('early acceleration', 1.0), ('high-speed runout', 8.0), ('deposition', 2.0)]
    """
    t = np.asarray(t, float)
    vm = np.asarray(mean_speed, float)
    vx = np.asarray(max_speed, float)
    if not (t.shape == vm.shape == vx.shape):
        raise ValueError(f"t, mean_speed, max_speed: shapes {t.shape}, {vm.shape}, {vx.shape} "
                         "differ")
    b1, b2 = (float(b) for b in bounds)
    if not (0.0 < b1 < b2):
        raise ValueError(f"bounds = {bounds!r}: expected 0 < b1 < b2 (s)")
    tr = t - float(t_start)
    out = []
    for name, lo, hi in zip(_PHASE_NAMES, (0.0, b1, b2), (b1, b2, math.inf), strict=True):
        sel = (tr >= lo) & (tr < hi)
        n = int(sel.sum())
        if n == 0:
            out.append(MotionPhase(name, lo, hi, math.nan, math.nan, math.nan, math.nan, 0))
            continue
        ts, ms = tr[sel], vm[sel]
        avg = float(np.trapezoid(ms, ts) / (ts[-1] - ts[0])) if n > 1 else float(ms[0])
        k = int(np.argmax(ms))
        out.append(MotionPhase(name, lo, hi, avg, float(ms[k]), float(vx[sel].max()),
                               float(ts[k]), n))
    return out


def stop_time(t: ArrayLike, mean_speed: ArrayLike, t_start: float = 0.0,
              v_stop: float = 0.1) -> float:
    """First time after which the average velocity stays below ``v_stop`` to the end.

    Returned in seconds after ``t_start`` (the start of the shaking); NaN if the mass is
    still moving at the last sample (or was never above ``v_stop``: then 0 is not a stop
    time of a motion, NaN as well).

    Parameters
    ----------
    t, mean_speed : array_like
        Sample times (s) and the average disk speed (m/s).
    t_start : float
        Start of the shaking (s); samples before it are ignored.
    v_stop : float
        Threshold speed (m/s, > 0; ours: 0.1 m/s).

    Examples
    --------
    >>> stop_time([0, 1, 2, 3, 4], [0, 5, 0.05, 0.2, 0.01], v_stop=0.1)
    4.0
    >>> import math
    >>> math.isnan(stop_time([0, 1, 2], [0, 5, 3.0]))
    True
    """
    t = np.asarray(t, float)
    v = np.asarray(mean_speed, float)
    if t.shape != v.shape or t.size == 0:
        raise ValueError(f"t, mean_speed: shapes {t.shape} and {v.shape}: need equal, non-empty")
    if not (math.isfinite(v_stop) and v_stop > 0):
        raise ValueError(f"v_stop = {v_stop!r}: expected a finite speed > 0 (m/s)")
    sel = t >= float(t_start)
    t, v = t[sel], v[sel]
    if t.size == 0 or v[-1] >= v_stop or not np.any(v >= v_stop):
        return math.nan
    last_moving = int(np.flatnonzero(v >= v_stop)[-1])
    return float(t[last_moving + 1] - t_start)


def _snapshot_at(snapshots: Sequence[Mapping[str, Any]], t: float) -> Mapping[str, Any]:
    ts = np.array([float(s["t"]) for s in snapshots])
    k = int(np.searchsorted(ts, t + 1e-9 * max(1.0, abs(t)), side="right")) - 1
    return snapshots[max(k, 0)]


def bond_breakage(result: Any) -> dict[str, float]:
    """Bonds broken in the settle phase, during the shaking and after it.

    The damage ratio D is the paper's: "the ratio of the number of broken bonds under the
    combined effect of gravity and seismic forces to the total number of bonds at initial
    static state" — here the bonds intact at the start of the shaking (the debonded joints
    and anything broken while settling excluded).  Counts from the snapshots at (or last
    before) the start and the end of the shaking and the last snapshot.

    Returns
    -------
    dict
        ``bonds_static`` (intact at the start of the shaking), ``broken_settle``,
        ``broken_shaking``, ``broken_after_shaking`` (counts), ``damage_end_shaking``,
        ``damage_end`` (D, -), ``t_end`` (time of the last snapshot, s).

    Examples
    --------
    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> snaps = [{"t": t, "bond_broken": np.array(b)} for t, b in
    ...          [(0.0, [1, 0, 0, 0]), (1.0, [1, 0, 0, 0]), (2.0, [1, 1, 0, 0]),
    ...           (3.0, [1, 1, 1, 0])]]
    >>> r = SimpleNamespace(snapshots=snaps, meta={"shaking_window": {"start": 1.0, "end": 2.0}})
    >>> b = bond_breakage(r)
    >>> b["bonds_static"], b["broken_shaking"], b["broken_after_shaking"], b["damage_end"]
    (3, 1, 1, 0.6666666666666666)
    """
    snaps = result.snapshots
    if not snaps or "bond_broken" not in snaps[0]:
        raise ValueError("result: snapshots with 'bond_broken' needed (a bonded run)")
    t0, t1 = shaking_window(result)
    b_init = np.asarray(snaps[0]["bond_broken"], bool)
    b_start = np.asarray(_snapshot_at(snaps, t0)["bond_broken"], bool)
    b_end_sh = np.asarray(_snapshot_at(snaps, t1)["bond_broken"], bool)
    b_last = np.asarray(snaps[-1]["bond_broken"], bool)
    static = int((~b_start).sum())
    n_sh = int((b_end_sh & ~b_start).sum())
    n_after = int((b_last & ~b_end_sh).sum())
    return {
        "bonds_static": static,
        "broken_settle": int((b_start & ~b_init).sum()),
        "broken_shaking": n_sh,
        "broken_after_shaking": n_after,
        "damage_end_shaking": n_sh / static if static else math.nan,
        "damage_end": (n_sh + n_after) / static if static else math.nan,
        "t_end": float(snaps[-1]["t"]),
    }


#: the dissipation series of the engine, by the part of the partition they belong to
DISSIPATION_TERMS = {
    "friction_pairs": ("friction", "dissipated_friction_pairs"),
    "friction_terrain": ("friction", "dissipated_friction_terrain"),
    "dashpot_pairs": ("collisions", "dissipated_dashpot_pairs"),
    "dashpot_terrain": ("collisions", "dissipated_dashpot_terrain"),
    "local_damping": ("other damping", "dissipated_local_damping"),
}


def energy_partition_tangjia(series: Mapping[str, ArrayLike],
                             t_start: float = 0.0) -> dict[str, float]:
    """Dissipation since ``t_start`` split as the paper splits it (J and shares).

    Friction E_μ = disk–disk + disk–terrain friction (the disk–disk tangential dashpot's
    work, when one is declared, is inside the disk–disk friction term: the engine's friction
    accumulator holds both); collisions = the paper's viscous damping E_β = disk–disk +
    disk–terrain normal dashpots; other damping = local damping (absent from the paper).
    ``total`` is the engine's ``dissipated`` series over the same window, so
    ``friction + collisions + other_damping == total`` up to rounding when every
    dissipation term is one of these (``unlisted`` holds the rest, 0 for the S5 scenes).
    The released bond strain energy (``fragmentation``, series ``fragmentation_energy``)
    and the work of the moving terrain (``w_ext``) are reported beside, not in the shares.

    Parameters
    ----------
    series : mapping
        A run's series (``t`` and the ``dissipated_*`` terms; missing terms count 0).
    t_start : float
        Start of the window (s): the start of the shaking, so that the settle phase is
        left out ("before the earthquake wave propagates [...] no energy is dissipated").

    Returns
    -------
    dict
        The five terms, ``friction``, ``collisions``, ``other_damping``, ``total``,
        ``unlisted``, ``fragmentation``, ``w_ext`` (J), and ``friction_share``,
        ``collision_share``, ``other_damping_share`` (of ``total``, -).

    Examples
    --------
    >>> import numpy as np
    >>> s = {"t": np.array([0.0, 1.0]), "dissipated": np.array([0.0, 10.0]),
    ...      "dissipated_friction_pairs": np.array([0.0, 4.0]),
    ...      "dissipated_dashpot_terrain": np.array([0.0, 6.0])}
    >>> p = energy_partition_tangjia(s)
    >>> p["friction_share"], p["collision_share"], p["unlisted"]
    (0.4, 0.6, 0.0)
    """
    t = np.asarray(series["t"], float)
    if t.size == 0:
        raise ValueError("series: no samples")
    k0 = max(int(np.searchsorted(t, float(t_start) + 1e-9 * max(1.0, abs(t_start)),
                                 side="right")) - 1, 0)

    def delta(key: str) -> float:
        if key not in series:
            return 0.0
        a = np.asarray(series[key], float)
        return float(a[-1] - a[k0])

    out: dict[str, float] = {}
    parts = {"friction": 0.0, "collisions": 0.0, "other damping": 0.0}
    for term, (part, key) in DISSIPATION_TERMS.items():
        out[term] = delta(key)
        parts[part] += out[term]
    out["friction"] = parts["friction"]
    out["collisions"] = parts["collisions"]
    out["other_damping"] = parts["other damping"]
    out["total"] = delta("dissipated") if "dissipated" in series else sum(parts.values())
    out["unlisted"] = out["total"] - sum(parts.values())
    out["fragmentation"] = delta("fragmentation_energy")
    out["w_ext"] = delta("w_ext")
    tot = out["total"]
    for name, key in (("friction", "friction_share"), ("collisions", "collision_share"),
                      ("other_damping", "other_damping_share")):
        out[key] = out[name] / tot if tot else math.nan
    return out


def runout_front(snap0: Mapping[str, Any], snap1: Mapping[str, Any],
                 quantile: float = 0.95) -> float:
    """Runout (m): the mass-weighted ``quantile`` of x at ``snap1`` less the largest disk
    x of ``snap0`` (the source mass's front before the shaking) — ours; the paper does not
    state how it measures the runout.

    Examples
    --------
    >>> import numpy as np
    >>> s0 = {"x": np.array([0.0, 1.0]), "mass": np.ones(2)}
    >>> s1 = {"x": np.array([10.0, 30.0]), "mass": np.ones(2)}
    >>> runout_front(s0, s1, 0.5)
    9.0
    """
    q = float(quantile)
    if not 0.0 < q <= 1.0:
        raise ValueError(f"quantile = {quantile!r}: expected a number in (0, 1]")
    x1 = np.asarray(snap1["x"], float)
    m1 = np.asarray(snap1["mass"], float)
    order = np.argsort(x1)
    cum = np.cumsum(m1[order]) / m1.sum()
    xq = float(x1[order][int(np.searchsorted(cum, q - 1e-12))])
    return xq - float(np.max(np.asarray(snap0["x"], float)))
