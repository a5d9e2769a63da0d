"""Sub-block separation of a jointed block at the separation event (Lin et al. 2022, §3.1–3.2).

The measures as the paper defines them, for a block cut by one or two transversal joints:

* **Monitoring particles** (:func:`monitoring_particles`): "six monitoring particles near the
  joint [...] symmetrically distributed along both sides of the joint and [...] equally spaced
  in the vertical direction [...]. The distance between the joint and monitoring particles is
  approximately twice the mean particle size."  Here: P1–P3 on the rear side, P4–P6 on the
  front side, each trio top to bottom at the heights (k + ½) h / 3 of the block (k = 2, 1, 0),
  the disk nearest to the point 2 mean diameters from the joint's centre line, outside the
  joint band; the pairs P1/P4, P2/P5, P3/P6 face each other across the joint at one height.
  The inset of the paper's Fig. 4a that shows its numbering is not in its text, so which
  height its P3/P6 pair sits at is not known.
* **Separation event** (:func:`bifurcation_time`): "S2 is the time when the velocities of
  particles P3 and P6 bifurcated. Then, the joint entered the transient cracking stage": the
  P3/P6 split starts the stage, so it is the first pair to split.  Since the numbering is not
  known, the event is the first split of any of the three pairs (``pair=None``; a level can
  be named).  Of the three candidate events — the first broken bond
  across the joint, the joint completely fractured, the monitoring velocities bifurcating —
  only the last is defined for a debonded joint (T1, T4: no bond crosses it, it is
  "fractured" from the start), and it is the one the paper times (S2 of T1 and S3 of T3, "the
  velocities of particles P3 and P6 separated [...], similar to S2T1").  The two bond events
  are reported alongside (:class:`Separation` ``t_first_break``, ``t_complete``).  A
  bifurcation is the first time from which |V_a − V_b| of a pair stays at or above a threshold
  ΔV = ``threshold`` √(2 g' H) for at least ``hold`` s.  Defaults: ``threshold`` 0.05 (1.1 m/s
  in S4), ``hold`` 0.1 ms.  While the joint holds, the two disks of a pair (≈ 4 mean
  diameters apart) differ in speed only by the block's strain rate times that distance and
  its elastic ringing: in S4's CI scene with an intact joint (T3) the difference never exceeds
  0.01 √(2 g' H), while sub-blocks that have parted reach 0.15–0.3; 0.05 lies between, well
  above the first.  ``hold`` (≈ 5 transits of a P wave along the block, L / c_p ≈ 20 µs) asks that
  the split persist.  The sensitivity to both is a check of the definition, not a knob to tune.
* **Before / after** (:func:`separation`): the mass-weighted mean horizontal velocity (Eq. 6)
  and kinetic energy (Eq. 7, both components) of the whole block and of the front and rear
  sub-blocks at ``t_be`` = the event and at ``t_af`` = the event + the paper's transient
  cracking stage: "the joint entered the transient cracking stage (with a duration time of
  0.00257 s) and completely fractured" (T1; the "s" is printed for the normalised time
  t' = t / (2H/g')^½, as the stage times t' = 1.585 → 1.587 show).  With the scene's own H and
  g' (S4: 0.12 m, 1962 m/s²) the window is 0.00257 × (2H/g')^½ = 28.4 µs (:func:`stage_window`);
  φ_v = (v_af − v_be)/v_be, φ_E = (E_af − E_be)/E_be (:func:`dem.observables.sub_blocks.
  velocity_change`).  Velocities between snapshots are interpolated linearly, so the snapshot
  cadence must resolve the window (S4 scenes: 10 µs).

The earlier measure, from the last snapshot above the arc to the moment the front sub-block
leaves it (the arc window), is :func:`dem.observables.sub_blocks.transition_changes`; it is
not replaced here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from dem.observables._checks import finite as _finite
from dem.observables._checks import vector as _vector
from dem.observables.block_frame import block_frame
from dem.observables.sub_blocks import GroupChange, velocity_change

__all__ = [
    "CRACKING_STAGE_T1",
    "CRACKING_STAGE_T3",
    "Monitors",
    "Separation",
    "bifurcation_time",
    "monitoring_particles",
    "separation",
    "stage_window",
]

#: duration of T1's transient cracking stage, normalised by (2H/g')^½ (Lin 2022, §3.1)
CRACKING_STAGE_T1 = 0.00257
#: duration of T3's cracking stage S3T3, normalised by (2H/g')^½ (Lin 2022, §3.1)
CRACKING_STAGE_T3 = 0.00154


def stage_window(drop_height: float, gravity: float,
                 normalised: float = CRACKING_STAGE_T1) -> float:
    """A normalised stage duration t' in seconds: t = t' (2 H / g')^½.

    Parameters
    ----------
    drop_height : float
        H (m, > 0).
    gravity : float
        g' (m/s², > 0).
    normalised : float
        t' (≥ 0; default the T1 cracking stage 0.00257).

    Returns
    -------
    float
        The duration (s).

    Examples
    --------
    >>> round(stage_window(0.12, 1962.0) * 1e6, 1)    # S4: the cracking stage in µs
    28.4
    """
    h = _scalar("drop_height", drop_height, strict=True, units="m")
    g = _scalar("gravity", gravity, strict=True, units="m/s^2")
    tn = _scalar("normalised", normalised, units="-")
    return tn * math.sqrt(2.0 * h / g)


def _scalar(name: str, value: Any, *, strict: bool = False, units: str = "") -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r}: expected a number ({units})") from None
    if not math.isfinite(x) or x < 0.0 or (strict and x == 0.0):
        raise ValueError(f"{name} = {value!r}: must be finite and {'>' if strict else '>='} 0 "
                         f"({units})")
    return x


@dataclass(frozen=True)
class Monitors:
    """Monitoring particles of one joint (see :func:`monitoring_particles`).

    ``index``: particle indices of P1…P6 (P1–P3 rear side, P4–P6 front side, each top to
    bottom); ``level``: their target heights v (m); ``distance``: target distance from the
    joint's centre line (m); ``joint_u``: the joint's position along the block (m).
    """

    index: NDArray[np.int64]
    level: NDArray[np.float64]
    distance: float
    joint_u: float

    def pair(self, k: int) -> tuple[int, int]:
        """The (rear, front) pair at level k (0 = top: P1/P4 … 2 = bottom: P3/P6)."""
        return int(self.index[k]), int(self.index[3 + k])


def monitoring_particles(u: ArrayLike, v: ArrayLike, radius: ArrayLike, joint_u: float,
                         height: float, *, half_width: float = 0.0,
                         offset_sizes: float = 2.0) -> Monitors:
    """The six monitoring particles of a transversal joint at ``u = joint_u`` (block frame).

    For each side (rear: u > joint_u, front: u < joint_u) and each height
    v_k = (k + ½) h / 3 (top to bottom), the disk nearest to the point at distance
    ``offset_sizes`` × the mean diameter from the joint's centre line, among the disks lying
    wholly outside the band (|u − joint_u| ≥ ``half_width`` + r).

    Parameters
    ----------
    u, v : array_like
        Block-frame positions (m) at t = 0 (:func:`dem.observables.block_frame`).
    radius : array_like
        Disk radii (m, > 0).
    joint_u : float
        Joint centre line (m).
    height : float
        Block height h (m, > 0).
    half_width : float
        Half the joint band width (m, ≥ 0).
    offset_sizes : float
        Distance from the centre line in mean diameters (> 0; the paper's "approximately
        twice the mean particle size").

    Returns
    -------
    Monitors

    Examples
    --------
    >>> import numpy as np
    >>> uu, vv = np.meshgrid(np.arange(11.0), np.arange(7.0))     # unit disks, joint at 5
    >>> m = monitoring_particles(uu.ravel(), vv.ravel(), np.full(77, 0.5), 5.0, 6.0)
    >>> [(float(uu.ravel()[i]), float(vv.ravel()[i])) for i in m.index]
    [(7.0, 5.0), (7.0, 3.0), (7.0, 1.0), (3.0, 5.0), (3.0, 3.0), (3.0, 1.0)]
    """
    ua = _finite("u", _vector("u", u), units="m")
    n = ua.size
    va = _finite("v", _vector("v", v, n), units="m")
    r = _finite("radius", _vector("radius", radius, n), lower=0.0, strict=True, units="m")
    ju = _scalar("joint_u", joint_u, units="m")
    h = _scalar("height", height, strict=True, units="m")
    hw = _scalar("half_width", half_width, units="m")
    k_off = _scalar("offset_sizes", offset_sizes, strict=True, units="mean diameters")
    dist = k_off * 2.0 * float(np.mean(r))
    levels = (np.array([2, 1, 0]) + 0.5) * h / 3.0
    s = ua - ju
    out = []
    for side in (1.0, -1.0):                      # rear, then front
        ok = (side * s >= hw + r)
        if not ok.any():
            raise ValueError(f"joint_u = {ju!r}: no disk lies wholly on the "
                             f"{'rear' if side > 0 else 'front'} side of the band")
        cand = np.flatnonzero(ok)
        for lev in levels:
            d2 = (ua[cand] - (ju + side * dist)) ** 2 + (va[cand] - lev) ** 2
            out.append(int(cand[int(np.argmin(d2))]))
    return Monitors(index=np.array(out, dtype=np.int64), level=levels, distance=dist,
                    joint_u=ju)


def bifurcation_time(t: ArrayLike, va: ArrayLike, vb: ArrayLike, threshold: float,
                     hold: float) -> float:
    """First time from which |va − vb| stays ≥ ``threshold`` for at least ``hold`` s.

    The first sample k such that every sample in [t_k, t_k + ``hold``] is at or above
    ``threshold`` (and the samples reach t_k + ``hold``); the time returned is the linear
    interpolation of |va − vb| to ``threshold`` between samples k − 1 and k (sample 0's
    time when the first sample already exceeds it).  NaN when there is none.

    Parameters
    ----------
    t : array_like
        Sample times (s), increasing.
    va, vb : array_like
        The two velocities (m/s) at those times.
    threshold : float
        ΔV (m/s, > 0).
    hold : float
        Least duration (s, ≥ 0).

    Returns
    -------
    float
        The bifurcation time (s) or NaN.

    Examples
    --------
    >>> t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    >>> bifurcation_time(t, [0, 3, 0, 0, 4, 6, 6], [0] * 7, 2.0, 1.5)  # the first: not held
    3.5
    """
    ta = _finite("t", _vector("t", t), units="s")
    n = ta.size
    if n > 1 and np.any(np.diff(ta) <= 0.0):
        raise ValueError("t must be strictly increasing (s)")
    d = np.abs(_finite("va", _vector("va", va, n), units="m/s")
               - _finite("vb", _vector("vb", vb, n), units="m/s"))
    thr = _scalar("threshold", threshold, strict=True, units="m/s")
    hd = _scalar("hold", hold, units="s")
    above = d >= thr
    k = 0
    while k < n:
        if not above[k]:
            k += 1
            continue
        e = k
        while e + 1 < n and above[e + 1]:
            e += 1
        if ta[e] - ta[k] >= hd:
            if k == 0:
                return float(ta[0])
            a = (thr - d[k - 1]) / (d[k] - d[k - 1])
            return float(ta[k - 1] + a * (ta[k] - ta[k - 1]))
        k = e + 1
    return math.nan


@dataclass(frozen=True)
class Separation:
    """Outcome of :func:`separation` (SI units).

    Attributes
    ----------
    t_separation : float
        The separation event (s): the first monitoring pair's bifurcation (or the named
        pair's); NaN if none in the run.
    t_before, t_after : float
        The window (s): the event and the event + ``window`` (NaN with no event).
    changes : dict
        ``"whole"``, ``"front"``, ``"rear"`` (with two joints also ``"middle"`` and
        ``"behind"`` = middle + rear, see :func:`separation`) →
        :class:`~dem.observables.sub_blocks.GroupChange`; empty with no event, or when the
        window ends after the last snapshot (``extra["window_past_end"]``).
    monitors : Monitors
        P1…P6.
    pair_times : tuple of float
        Bifurcation time of each level's pair (P1/P4, P2/P5, P3/P6; s, NaN if none).
    t_first_break : float
        First snapshot time with a broken bond across the joint that was intact at t = 0
        (s; NaN if none, and for a debonded joint).
    t_complete : float
        First snapshot time at which the largest pieces of intact bonds of the front and
        of the rear sub-block differ: the joint completely fractured (s; the first
        snapshot's time for a debonded joint; NaN if it never is).
    threshold, hold, window : float
        The definition's parameters (m/s, s, s).
    """

    t_separation: float
    t_before: float
    t_after: float
    changes: dict[str, GroupChange]
    monitors: Monitors
    pair_times: tuple[float, float, float]
    t_first_break: float
    t_complete: float
    threshold: float
    hold: float
    window: float
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def cracked(self) -> bool:
        """True when the joint is completely fractured at some snapshot."""
        return bool(np.isfinite(self.t_complete))


def _interp_fields(snaps: Sequence[Mapping[str, Any]], times: NDArray[np.float64],
                   t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    k = int(np.searchsorted(times, t, side="right"))
    if k <= 0:
        return np.asarray(snaps[0]["vx"], float), np.asarray(snaps[0]["vy"], float)
    if k >= len(snaps):
        raise ValueError(f"time {t:g} s lies past the last snapshot ({times[-1]:g} s): the "
                         "run is too short for the window")
    a = (t - times[k - 1]) / (times[k] - times[k - 1])
    s0, s1 = snaps[k - 1], snaps[k]
    vx = (1.0 - a) * np.asarray(s0["vx"], float) + a * np.asarray(s1["vx"], float)
    vy = (1.0 - a) * np.asarray(s0["vy"], float) + a * np.asarray(s1["vy"], float)
    return vx, vy


def _joined(bi: NDArray[np.int64], bj: NDArray[np.int64], intact: NDArray[np.bool_], n: int,
            front: NDArray[np.bool_]) -> bool:
    """Whether the largest bonded pieces of the front and of the rear sub-block are one."""
    g = coo_matrix((np.ones(int(intact.sum())), (bi[intact], bj[intact])), shape=(n, n))
    _, lab = connected_components(g, directed=False)
    return bool(np.argmax(np.bincount(lab[front])) == np.argmax(np.bincount(lab[~front])))


def separation(result: Any, *, n_joints: int = 1, threshold: float = 0.05,
               hold: float = 1e-4, window: float = CRACKING_STAGE_T1,
               component: str = "speed", offset_sizes: float = 2.0,
               joint_width: float | None = None, pair: int | None = None) -> Separation:
    """Before/after changes of the whole block and its sub-blocks at the separation event.

    See the module docstring for the definitions.  The joint is the front one (u = L/3
    with two joints, L/2 with one), as the paper reports "only the incremental velocity
    ratio of the front joint separation" for two joints; the sub-blocks are the disks in
    front of and behind its centre line in the block frame at t = 0 (with two joints
    ``"middle"`` and ``"rear"`` split at 2L/3 as well, ``"behind"`` both together).

    Parameters
    ----------
    result : dem.Result
        A run of a jointed-block scene with snapshots (positions and velocities), e.g.
        ``s4_lin2022``; its ``scene`` table gives the slope angle, the drop height H
        (``particles.block.release_height``), g' (``effects.gravity.g``) and the joint width.
    n_joints : int
        1 or 2 (the configuration's number of joints).
    threshold : float
        ΔV in units of √(2 g' H) (> 0; default 0.05).
    hold : float
        Least duration of the split (s, ≥ 0; default 1e-4).
    window : float
        The after-window in normalised time t' (≥ 0; default the T1 cracking stage 0.00257).
    component : {"speed", "x"}
        The monitoring velocity compared: the speed |v| or the horizontal component.
    offset_sizes : float
        Monitoring distance from the joint in mean diameters (default 2).
    joint_width : float, optional
        Band width (m); default the scene's ``particles.block.joint_width`` or 1.5e-3.
    pair : {None, 0, 1, 2}
        The monitoring pair whose split is the event: None (default) the first to split,
        0 = P1/P4 (top) … 2 = P3/P6 (bottom).

    Returns
    -------
    Separation

    Examples
    --------
    >>> import numpy as np
    >>> from dem.observe import Result
    >>> u = np.repeat(np.arange(8) * 1e-3 + 0.5e-3, 6); v = np.tile(np.arange(6) * 1e-3 + 0.5e-3, 8)
    >>> t = np.arange(0.0, 1e-3, 1e-5)                # the front speeds up from 0.3 ms
    >>> vx = lambda tt: np.where(u > 4e-3, 10.0, 10.0 + 1e5 * max(tt - 3e-4, 0.0))
    >>> snaps = [{"t": tt, "x": -u, "y": v, "vx": vx(tt), "vy": 0 * u, "radius": 0 * u + 5e-4,
    ...           "mass": 0 * u + 1.0} for tt in t]
    >>> scene = {"terrain": {"slope_deg": 0.0}, "effects": {"gravity": {"g": 10.0}},
    ...          "particles": {"block": {"release_height": 5.0}}}
    >>> out = separation(Result(series={}, snapshots=snaps, scene=scene, meta={}),
    ...                  threshold=0.25, hold=1e-4, window=0.0, joint_width=0.0)
    >>> round(out.t_separation * 1e6, 3), round(out.changes["front"].v_before, 9)
    (325.0, 12.5)
    """
    snaps = list(result.snapshots)
    if len(snaps) < 2:
        raise ValueError(f"result has {len(snaps)} snapshots; the separation needs at least 2 "
                         "(set run.snapshot_interval)")
    if n_joints not in (1, 2):
        raise ValueError(f"n_joints = {n_joints!r}: valid values 1 or 2")
    if component not in ("speed", "x"):
        raise ValueError(f"component = {component!r}: valid values 'speed' or 'x'")
    scene = result.scene or {}
    block = (scene.get("particles") or {}).get("block") or {}
    h_drop = block.get("release_height") or block.get("drop_height")
    try:
        g = float(scene["effects"]["gravity"]["g"])
        slope = float(scene["terrain"]["slope_deg"])
    except (KeyError, TypeError):
        raise ValueError("result.scene: needs terrain.slope_deg and effects.gravity.g") from None
    if h_drop is None:
        raise ValueError("result.scene: needs particles.block.release_height (H, m)")
    v_scale = math.sqrt(2.0 * g * _scalar("release_height", h_drop, strict=True, units="m"))
    dt_win = stage_window(float(h_drop), g, window)
    width = float(block.get("joint_width", 1.5e-3)) if joint_width is None else float(joint_width)
    first = snaps[0]
    frame = block_frame(first["x"], first["y"], slope, first["radius"])
    edges = frame.length * np.arange(1, n_joints + 1) / (n_joints + 1)
    ju = float(edges[0])
    mon = monitoring_particles(frame.u, frame.v, first["radius"], ju, frame.height,
                               half_width=0.5 * width, offset_sizes=offset_sizes)
    times = np.array([float(s["t"]) for s in snaps])

    def vel(i: int) -> NDArray[np.float64]:
        vx = np.array([float(s["vx"][i]) for s in snaps])
        if component == "x":
            return vx
        vy = np.array([float(s["vy"][i]) for s in snaps])
        return np.hypot(vx, vy)

    thr = _scalar("threshold", threshold, strict=True, units="sqrt(2 g' H)") * v_scale
    pair_times = tuple(bifurcation_time(times, vel(a), vel(b), thr, hold)
                       for a, b in (mon.pair(k) for k in range(3)))
    if pair is None:
        finite = [x for x in pair_times if np.isfinite(x)]
        t_sep = min(finite) if finite else math.nan
    elif pair in (0, 1, 2):
        t_sep = pair_times[pair]
    else:
        raise ValueError(f"pair = {pair!r}: valid values None (the first to split), 0, 1, 2")
    # bond events across the joint
    t_first, t_complete = math.nan, math.nan
    bonds = getattr(result, "bonds", None) or {}
    if "i" in bonds and "bond_broken" in first:
        bi = np.asarray(bonds["i"], np.int64)
        bj = np.asarray(bonds["j"], np.int64)
        across = (frame.u[bi] - ju) * (frame.u[bj] - ju) <= 0.0
        across &= ~np.asarray(first["bond_broken"], bool)
        if across.any():
            hit = [k for k, s in enumerate(snaps) if np.any(np.asarray(s["bond_broken"])[across])]
            t_first = float(times[hit[0]]) if hit else math.nan
        n = frame.u.size
        front_side = frame.u < ju

        def joined(k: int) -> bool:
            return _joined(bi, bj, ~np.asarray(snaps[k]["bond_broken"], bool), n, front_side)

        if not joined(len(snaps) - 1):                     # bonds never heal: bisect
            lo, hi = -1, len(snaps) - 1
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if joined(mid):
                    lo = mid
                else:
                    hi = mid
            t_complete = float(times[hi])
    changes: dict[str, GroupChange] = {}
    t_be = t_af = math.nan
    late = bool(np.isfinite(t_sep) and t_sep + dt_win > times[-1])
    if np.isfinite(t_sep) and not late:
        t_be, t_af = t_sep, t_sep + dt_win
        vxb, vyb = _interp_fields(snaps, times, t_be)
        vxa, vya = _interp_fields(snaps, times, t_af)
        part = np.digitize(frame.u, edges)
        names = np.array(["front", "middle", "rear"] if n_joints == 2 else ["front", "rear"])
        groups = names[part]
        m = np.asarray(first["mass"], float)
        changes = velocity_change(vxb, vxa, m, groups, vy_before=vyb, vy_after=vya)
        if n_joints == 2:
            behind = np.where(part > 0, "behind", "front")
            changes["behind"] = velocity_change(vxb, vxa, m, behind, vy_before=vyb,
                                                vy_after=vya, whole=None)["behind"]
    return Separation(t_separation=t_sep, t_before=t_be, t_after=t_af, changes=changes,
                      monitors=mon, pair_times=pair_times, t_first_break=t_first,
                      t_complete=t_complete, threshold=thr, hold=float(hold), window=dt_win,
                      extra={"v_scale": v_scale, "t_scale": math.sqrt(2.0 * float(h_drop) / g),
                             "window_past_end": late})
