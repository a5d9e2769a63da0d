"""Front/rear sub-blocks of a jointed block: velocity and energy changes (Lin et al. 2022).

The measures of Lin et al. (2022, Eqs. 6–7) for a block cut by joints passing a curved transition:
the mass-weighted mean horizontal velocity and the kinetic energy of each sub-block before and
after, and their relative changes φ_v and φ_e (:func:`velocity_change`).

Operational definitions of :func:`transition_changes` (ours: the paper's results are withheld):
*sub-blocks* are the disks on either side of the joints in the block frame at t = 0 (joints
equally dividing the block length, :data:`dem.joints.LIN2022_CONFIGS`); *before* is the last
snapshot before any disk reaches the arc; *after* is the moment t_x at which the front
sub-block's mass centre passes the end of the arc, found by linear interpolation between the
two snapshots that bracket it, with every disk's velocity interpolated the same way
(:func:`crossing`).  Definitions: docs/model.md#sub-block-changes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from dem.observables._checks import finite as _finite
from dem.observables._checks import vector as _vector

__all__ = ["GroupChange", "velocity_change", "transition_ends", "crossing", "sub_block_groups",
           "transition_changes"]

@dataclass(frozen=True)
class GroupChange:
    """Velocity and kinetic-energy change of one particle group (see :func:`velocity_change`).

    ``v_before``/``v_after``: mass-weighted mean horizontal velocity (m/s); ``E_before``/
    ``E_after``: kinetic energy (J); ``phi_v``, ``phi_e``: relative changes (NaN when the
    before-value is 0); ``mass`` (kg), ``n`` particles.
    """

    v_before: float
    v_after: float
    phi_v: float
    E_before: float
    E_after: float
    phi_e: float
    mass: float
    n: int

    def as_dict(self) -> dict[str, float | int]:
        """The fields as a ``dict``."""
        return asdict(self)


def velocity_change(
    vx_before: ArrayLike,
    vx_after: ArrayLike,
    mass: ArrayLike,
    groups: ArrayLike,
    *,
    vy_before: ArrayLike | None = None,
    vy_after: ArrayLike | None = None,
    whole: str | None = "whole",
) -> dict[Any, GroupChange]:
    """Front/rear sub-block changes across a joint separation (Lin et al. 2022).

    For each group ``g``: ``v = Σ m vx / Σ m`` (mean horizontal velocity, m/s) and
    ``E = ½ Σ m |v|²`` (J) before and after, ``φ_v = (v_af - v_be)/v_be`` and
    ``φ_e = (E_af - E_be)/E_be``.  ``E`` uses ``vx`` only (horizontal kinetic energy) unless
    ``vy_before`` and ``vy_after`` are given (then the full translational kinetic energy).

    Parameters
    ----------
    vx_before, vx_after : array_like
        Particle horizontal velocities (m/s) before and after the separation.
    mass : array_like
        Particle masses ``>= 0`` (kg).
    groups : array_like
        Group label per particle (e.g. ``"front"``/``"rear"`` or fragment ids).
    vy_before, vy_after : array_like, optional
        Vertical velocities (m/s) for the full kinetic energy.
    whole : str or None, optional
        Key of an extra entry over all particles (default ``"whole"``; None: no such entry).

    Returns
    -------
    dict
        Group label → :class:`GroupChange`, labels in sorted order, then ``whole``.

    Examples
    --------
    >>> import numpy as np
    >>> out = velocity_change([2.0, 2.0], [3.0, 1.0], [1.0, 1.0], ["front", "rear"])
    >>> out["front"].phi_v, out["rear"].phi_v, out["whole"].phi_v, out["whole"].phi_e
    (0.5, -0.5, 0.0, 0.25)
    """
    vb = _finite("vx_before", _vector("vx_before", vx_before), units="m/s")
    n = vb.size
    va = _finite("vx_after", _vector("vx_after", vx_after, n), units="m/s")
    m = _finite("mass", _vector("mass", mass, n), lower=0.0, units="kg")
    g = np.asarray(groups)
    if g.ndim != 1 or g.size != n:
        raise ValueError(f"groups must be a 1-D array of length {n}; got shape {g.shape}")
    if (vy_before is None) != (vy_after is None):
        raise ValueError("vy_before and vy_after must be given together")
    e2b, e2a = vb * vb, va * va
    if vy_before is not None:
        e2b = e2b + _finite("vy_before", _vector("vy_before", vy_before, n), units="m/s") ** 2
        e2a = e2a + _finite("vy_after", _vector("vy_after", vy_after, n), units="m/s") ** 2

    def one(mask: np.ndarray) -> GroupChange:
        mm = m[mask]
        M = float(mm.sum())
        if not M > 0:
            raise ValueError("mass of a group must be > 0 (kg)")
        v_b = float(np.dot(mm, vb[mask]) / M)
        v_a = float(np.dot(mm, va[mask]) / M)
        E_b = float(0.5 * np.dot(mm, e2b[mask]))
        E_a = float(0.5 * np.dot(mm, e2a[mask]))
        return GroupChange(
            v_before=v_b, v_after=v_a, phi_v=(v_a - v_b) / v_b if v_b != 0 else math.nan,
            E_before=E_b, E_after=E_a, phi_e=(E_a - E_b) / E_b if E_b != 0 else math.nan,
            mass=M, n=int(mask.sum()))

    out: dict[Any, GroupChange] = {}
    for lab in np.unique(g):
        out[lab.item() if hasattr(lab, "item") else lab] = one(g == lab)
    if whole is not None:
        out[whole] = one(np.ones(n, bool))
    return out


def transition_ends(scene_table: Mapping[str, Any]) -> tuple[float, float]:
    """x (m) where the curved transition of a kink terrain starts and ends.

    The tangent points lie at ``a = R tan(β/2)`` from the corner
    (:func:`dem.geometry.kink_terrain`); the kink (0, 0) without an arc.

    Parameters
    ----------
    scene_table : mapping
        The scene table of a run, :attr:`dem.Result.scene` (``terrain.slope_deg`` in
        degrees and ``terrain.arc_radius`` in m, 0 or absent for a sharp kink).

    Returns
    -------
    (float, float)
        Abscissae (m) of the arc's start (on the slope) and end (on the floor).

    Examples
    --------
    >>> [round(v, 6) for v in transition_ends({"terrain": {"slope_deg": 90.0, "arc_radius": 1.0}})]
    [-0.0, 1.0]
    """
    t = scene_table.get("terrain") or {}
    radius = float(t.get("arc_radius", 0.0))
    if radius <= 0.0:
        return 0.0, 0.0
    b = np.radians(float(t["slope_deg"]))
    a = radius * np.tan(b / 2.0)
    return float(-a * np.cos(b)), float(a)


def crossing(times: ArrayLike, values: ArrayLike, level: float) -> tuple[int, float, float]:
    """First upward crossing of ``level`` by a sampled ``values(t)``.

    Parameters
    ----------
    times : array_like
        Sample times (s), increasing.
    values : array_like
        Sampled values (any unit), one per time.
    level : float
        Level to cross (units of ``values``).

    Returns
    -------
    (int, float, float)
        ``(k, a, t_x)``: ``values`` passes ``level`` between samples ``k - 1`` and ``k``,
        ``a`` in (0, 1] is the linear-interpolation weight of sample ``k`` and ``t_x`` the
        interpolated time (s).  ``k = 0, a = 1`` if the first sample is already past;
        ``(-1, 1.0, times[-1])`` if it is never passed (the caller then uses the last sample).

    Examples
    --------
    >>> crossing([0.0, 1.0, 2.0], [0.0, 2.0, 4.0], 3.0)
    (2, 0.5, 1.5)
    >>> crossing([0.0, 1.0], [0.0, 1.0], 5.0)
    (-1, 1.0, 1.0)
    """
    t = np.asarray(times, dtype=float)
    v = np.asarray(values, dtype=float)
    past = np.flatnonzero(v > level)
    if past.size == 0:
        return -1, 1.0, float(t[-1])
    k = int(past[0])
    if k == 0:
        return 0, 1.0, float(t[0])
    a = float((level - v[k - 1]) / (v[k] - v[k - 1]))
    return k, a, float(t[k - 1] + a * (t[k] - t[k - 1]))


def sub_block_groups(u: ArrayLike, length: float, n_joints: int) -> np.ndarray:
    """Sub-block label of every disk of a block cut by ``n_joints`` equally spaced joints.

    Parameters
    ----------
    u : array_like
        Block-frame coordinate of each disk along the block from its front (m,
        :func:`dem.observables.block_frame.block_frame`).
    length : float
        Block length (m).
    n_joints : int
        1 (front, rear) or 2 (front, middle, rear).

    Returns
    -------
    ndarray of str
        ``"front"`` (nearest the kink), ``"middle"`` (two joints only) or ``"rear"``.

    Examples
    --------
    >>> sub_block_groups([0.1, 0.5, 0.9], 1.0, 2).tolist()
    ['front', 'middle', 'rear']
    """
    if n_joints not in (1, 2):
        raise ValueError(f"n_joints = {n_joints!r}: valid values are 1 and 2")
    edges = np.linspace(0.0, float(length), n_joints + 2)[1:-1]
    part = np.digitize(np.asarray(u, dtype=float), edges)  # 0 = front, n_joints = rear
    names = {0: "front", n_joints: "rear"}
    if n_joints == 2:
        names[1] = "middle"
    return np.array([names[int(p)] for p in part])


def transition_changes(result: Any, *, n_joints: int | None = None,
                       slope_deg: float | None = None) -> dict[str, Any]:
    """Sub-block velocity and energy changes through a curved transition (Lin et al. 2022).

    See the module docstring for *before*, *after* (t_x) and the sub-blocks.

    Parameters
    ----------
    result : dem.Result
        A run of a Lin 2022 scene (snapshots with ``x, y, vx, vy, radius, mass``; series with
        the energy terms, ``damage`` and optionally ``px_block``).
    n_joints : int, optional
        1 or 2; default from the run's joint configuration ``particles.block.joints``
        (:data:`dem.joints.LIN2022_CONFIGS`).
    slope_deg : float, optional
        Slope angle β (degrees) of the block frame; default the run's ``terrain.slope_deg``.

    Returns
    -------
    dict
        ``t_before``, ``t_after`` (= t_x), ``t_after_snapshot`` (s); ``changes`` (group →
        :class:`GroupChange` at t_x, plus ``"whole"``) and ``changes_snapshot`` (the same at
        the first snapshot past the arc); ``whole_phi_v_series``, the whole block's φ_v at
        t_x from its momentum series (NaN without ``px_block``); ``elastic``, ``slip``,
        ``dashpot`` (J/m) and ``broken`` (bond count) at the sample nearest t_x;
        ``residual``, the largest relative energy-balance residual.

    Examples
    --------
    A run too short to reach the arc (T1: one joint) measures *after* at its last snapshot:

    >>> import dem
    >>> r = dem.run(dem.load_scene("s4_lin2022", duration=2e-4), progress=False)
    >>> o = transition_changes(r)
    >>> sorted(o["changes"]), o["t_after"] == o["t_after_snapshot"] == float(r.snapshots[-1]["t"])
    (['front', 'rear', 'whole'], True)
    """
    from dem.joints import LIN2022_CONFIGS
    from dem.observables.block_frame import block_frame

    if n_joints is None:
        config = str(result.param("particles__block__joints"))
        if config.upper() not in LIN2022_CONFIGS:
            raise ValueError(f"particles.block.joints = {config!r}: valid Lin 2022 "
                             f"configurations are {', '.join(LIN2022_CONFIGS)}")
        n_joints = LIN2022_CONFIGS[config.upper()][0]
    if slope_deg is None:
        slope_deg = float(result.param("terrain__slope_deg"))
    x_in, x_out = transition_ends(result.scene)
    snaps = result.snapshots
    first = snaps[0]
    frame = block_frame(first["x"], first["y"], slope_deg, first["radius"])
    groups = sub_block_groups(frame.u, frame.length, n_joints)
    before = next((s for s in reversed(snaps) if np.all(s["x"] + s["radius"] < x_in)), first)
    front = groups == "front"
    m = first["mass"]

    def front_x(sn: Mapping[str, Any]) -> float:
        return float(np.sum(m[front] * sn["x"][front]) / np.sum(m[front]))

    times = [float(sn["t"]) for sn in snaps]
    k, a, t_x = crossing(times, [front_x(sn) for sn in snaps], x_out)
    after = snaps[k] if k >= 0 else snaps[-1]          # first snapshot past the arc
    prev = snaps[k - 1] if k > 0 else after
    # every disk's velocity at t_x, interpolated between the bracketing snapshots
    vx_x = (1.0 - a) * prev["vx"] + a * after["vx"]
    vy_x = (1.0 - a) * prev["vy"] + a * after["vy"]
    ch = velocity_change(before["vx"], vx_x, first["mass"], groups,
                         vy_before=before["vy"], vy_after=vy_x)
    ch_snap = velocity_change(before["vx"], after["vx"], first["mass"], groups,
                              vy_before=before["vy"], vy_after=after["vy"])
    s = result.series
    k_after = int(np.argmin(np.abs(s["t"] - t_x)))
    whole_series = float("nan")
    if "px_block" in s:
        # the same whole-block change from the block's momentum series (output cadence)
        px_b = np.asarray(s["px_block"], dtype=float)
        t_s = np.asarray(s["t"], dtype=float)
        p_be = float(np.interp(float(before["t"]), t_s, px_b))
        if p_be != 0.0:
            whole_series = float(np.interp(t_x, t_s, px_b)) / p_be - 1.0
    eb = result.energy_balance()
    return {
        "t_before": float(before["t"]), "t_after": t_x, "t_after_snapshot": float(after["t"]),
        "changes": ch, "changes_snapshot": ch_snap, "whole_phi_v_series": whole_series,
        "elastic": float(s["elastic"][k_after]),
        "slip": float(s["dissipated_friction"][k_after]),
        "dashpot": float(s["dissipated_damping"][k_after]),
        "broken": int(round(float(s["damage"][k_after]) * result.meta["n_bonds"])),
        "residual": float(np.max(np.abs(eb["residual"]))),
    }
