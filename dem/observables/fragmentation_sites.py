"""When and where bonds break, placed on a terrain profile (docs/scenes.md#s5-tangjia).

A bond that is intact at one snapshot and broken at the next broke in between; it is placed
at the mean of its two disks' centres over the two snapshots and classified by the gradient
of the terrain below it: the source slope (steeper than 30°), the slope break (10.5–30°) and
the valley (≤ 10.5°), and by its initial height above the sliding surface (the lower quarter
of the initial mass is its base).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["terrain_profile", "local_gradient_deg", "fragmentation_sites"]

#: gradient bounds (deg) of the profile zones: valley <= 10.5 < break <= 30 < source slope
VALLEY_MAX_DEG, BREAK_MAX_DEG = 10.5, 30.0


def terrain_profile(scene_table: Mapping[str, Any]) -> np.ndarray:
    """The (x, z) points (m) of a run's polyline terrain, rows in order.

    Parameters
    ----------
    scene_table : mapping
        The scene table of a run (:attr:`dem.Result.scene`): ``terrain.generator =
        "polyline"`` with ``terrain.points`` or ``terrain.file`` (an x,z CSV file; it takes
        precedence, as in :func:`dem.load_scene`).

    Returns
    -------
    ndarray, shape (n, 2)

    Examples
    --------
    >>> terrain_profile({"terrain": {"generator": "polyline", "points": [[0, 10], [5, 0]]}})
    array([[ 0., 10.],
           [ 5.,  0.]])
    """
    t = scene_table.get("terrain") or {}
    if t.get("generator") != "polyline":
        raise ValueError(f"terrain.generator = {t.get('generator')!r}: a terrain profile needs "
                         f"the 'polyline' generator")
    if t.get("file") is not None:
        pts = np.loadtxt(str(t["file"]), delimiter=",", comments="#", ndmin=2)
    elif t.get("points") is not None:
        pts = np.asarray(t["points"], dtype=float)
    else:
        raise ValueError("terrain: give 'points' ([[x, z], ...] in m) or 'file'")
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2:
        raise ValueError(f"terrain.points: expected at least two [x, z] pairs; got shape "
                         f"{pts.shape}")
    return pts


def local_gradient_deg(x: ArrayLike, profile: ArrayLike) -> np.ndarray:
    """Downhill gradient (deg) of the profile segment below each x (m); ends extrapolated.

    Parameters
    ----------
    x : array_like
        Abscissae (m).
    profile : array_like, shape (n, 2)
        Profile points (x, z) in m, x increasing (:func:`terrain_profile`).

    Returns
    -------
    ndarray
        ``atan2(-Δz, Δx)`` of the segment holding each x (degrees; > 0 downhill in +x).

    Examples
    --------
    >>> local_gradient_deg([5.0, 15.0], [[0.0, 10.0], [10.0, 0.0], [20.0, 1.0]]).round(2).tolist()
    [45.0, -5.71]
    """
    p = np.asarray(profile, float)
    seg = np.clip(np.searchsorted(p[:, 0], np.asarray(x, float)) - 1, 0, len(p) - 2)
    dx, dz = p[seg + 1, 0] - p[seg, 0], p[seg + 1, 1] - p[seg, 1]
    return np.degrees(np.arctan2(-dz, dx))


def fragmentation_sites(result: Any, profile: ArrayLike | None = None) -> list[dict[str, Any]]:
    """When and where bonds break: one row per snapshot interval with new breaks.

    Parameters
    ----------
    result : dem.Result
        A bonded run with snapshots carrying ``bond_broken``.
    profile : array_like, shape (n, 2), optional
        Terrain profile (x, z) in m; default the run's own (:func:`terrain_profile`).

    Returns
    -------
    list of dict
        Per interval: ``t0``, ``t1`` (s), ``new_breaks``, their median x and its 10–90 %
        range ``x_median``, ``x_p10``, ``x_p90`` (m), the fractions of them on the source
        slope (> 30°), on the break (10.5–30°) and on the valley (≤ 10.5°), and the fraction
        in the lower quarter of the initial mass (by the bond's initial distance from the
        sliding surface), ``in_base_quarter``.

    Examples
    --------
    Two disks bonded over a 45° slope, the bond breaking between the two snapshots:

    >>> import numpy as np
    >>> class Run:
    ...     bonds = {"i": [0], "j": [1]}
    ...     snapshots = [{"t": 0.0, "x": np.array([1.0, 2.0]), "y": np.array([10.0, 9.0]),
    ...                   "bond_broken": np.array([False])},
    ...                  {"t": 1.0, "x": np.array([1.0, 2.0]), "y": np.array([10.0, 9.0]),
    ...                   "bond_broken": np.array([True])}]
    >>> rows = fragmentation_sites(Run(), [[0.0, 10.0], [10.0, 0.0], [20.0, 0.0]])
    >>> rows[0]["new_breaks"], rows[0]["x_median"], rows[0]["on_source_slope"]
    (1, 1.5, 1.0)
    """
    snaps = result.snapshots
    bi, bj = np.asarray(result.bonds["i"]), np.asarray(result.bonds["j"])
    p = terrain_profile(result.scene) if profile is None else np.asarray(profile, float)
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
            "on_source_slope": float(np.mean(grad > BREAK_MAX_DEG)),
            "on_break": float(np.mean((grad > VALLEY_MAX_DEG) & (grad <= BREAK_MAX_DEG))),
            "on_valley": float(np.mean(grad <= VALLEY_MAX_DEG)),
            "in_base_quarter": float(np.mean(base[new])),
        })
    return rows
