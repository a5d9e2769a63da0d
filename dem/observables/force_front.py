"""Force front through a block: its speed from per-disk arrival times (docs/model.md#force-front).

Arrival rule of :func:`force_front_speed`: first (linearly interpolated) time the signal of a
disk rises above ``baseline + threshold (peak - baseline)``; :func:`arrival_front_speed` takes
the arrival times the ``stress_proxy`` effect records (each disk's first time above a
stress: the arrival of the force-wave front of Zhao et al. 2018).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import stats

import boost
from dem.observables._checks import finite as _finite
from dem.observables._checks import vector as _vector

__all__ = ["FrontFit", "ArrivalFit", "front_inputs", "force_front_speed", "arrival_front_speed",
           "packing_p_wave_speed", "peak_stress_profile"]

def front_inputs(
    snapshots: Sequence[Mapping[str, Any]],
    impact_point: tuple[float, float] = (0.0, 0.0),
    *,
    key: str = "stress_proxy",
    select: ArrayLike | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stack snapshots into the ``(times, distances, signal)`` of :func:`force_front_speed`.

    Parameters
    ----------
    snapshots : sequence of mapping
        Snapshots with ``t``, ``x``, ``y`` and ``key`` (same particles in every snapshot).
    impact_point : (float, float), optional
        Point of first impact (m); distances are from it to the particle positions in the
        *first* snapshot passed.
    key : str, optional
        Per-particle signal (default ``"stress_proxy"``, Pa; any force or stress magnitude).
    select : array_like of bool, optional
        Particles to keep (e.g. the block's).

    Returns
    -------
    times : ndarray (n_t,)
    distances : ndarray (n_p,)
    signal : ndarray (n_t, n_p)

    Examples
    --------
    >>> import numpy as np
    >>> snaps = [{"t": t, "x": np.array([1.0, 2.0]), "y": np.zeros(2),
    ...           "stress_proxy": np.array([t, 0.0])} for t in (0.0, 1.0)]
    >>> t, d, s = front_inputs(snaps)
    >>> t.tolist(), d.tolist(), s.shape
    ([0.0, 1.0], [1.0, 2.0], (2, 2))
    """
    if len(snapshots) < 2:
        raise ValueError(f"snapshots must hold at least 2 snapshots; got {len(snapshots)}")
    if key not in snapshots[0]:
        raise ValueError(f"key {key!r} is not in the snapshots (have: {', '.join(snapshots[0])})")
    times = np.array([float(np.asarray(s["t"])) for s in snapshots])
    sig = np.stack([np.asarray(s[key], dtype=float) for s in snapshots])
    x0 = np.asarray(snapshots[0]["x"], dtype=float)
    y0 = np.asarray(snapshots[0]["y"], dtype=float)
    d = np.hypot(x0 - impact_point[0], y0 - impact_point[1])
    if select is not None:
        sel = _vector("select", select, d.size, dtype=bool)
        d, sig = d[sel], sig[:, sel]
    return times, d, sig


@dataclass(frozen=True)
class FrontFit:
    """Force-front fit ``distance = speed (t - t0)`` (see :func:`force_front_speed`).

    Attributes
    ----------
    speed : float
        Front speed (m/s).
    speed_low, speed_high : float
        95 % confidence bounds of the speed (m/s).
    t0 : float
        Time at which the front leaves distance 0 (s).
    intercept : float
        Distance at ``t = 0`` (m), ``-speed t0``.
    r_squared : float
        ``1 - SS_res/SS_tot`` of the fitted line for the distances.
    n : int
        Particles used (those whose signal crossed the threshold).
    arrival : ndarray
        Arrival time per used particle (s).
    distance : ndarray
        Distance per used particle (m).
    used : ndarray of bool
        Which of the input particles were used.
    method : str
        ``"theilsen"`` or ``"linregress"``.
    """

    speed: float
    speed_low: float
    speed_high: float
    t0: float
    intercept: float
    r_squared: float
    n: int
    arrival: NDArray[np.float64]
    distance: NDArray[np.float64]
    used: NDArray[np.bool_]
    method: str


def force_front_speed(
    times: ArrayLike,
    distances: ArrayLike,
    signal: ArrayLike,
    threshold: float = 0.5,
    *,
    relative: bool = True,
    t_start: float | None = None,
    method: Literal["theilsen", "linregress"] = "theilsen",
    max_points: int = 2000,
) -> FrontFit:
    """Speed of a force front through a block from per-particle arrival times.

    Arrival rule: for each particle, the signal over the snapshots from ``t_start`` on (default
    all) is compared with a level — ``baseline + threshold (peak - baseline)`` when ``relative``
    (``baseline`` = its value at the first snapshot used, ``peak`` its maximum; ``threshold`` in
    (0, 1]), or ``threshold`` itself when not ``relative``.  The arrival time is the first time
    the signal reaches the level, linearly interpolated between the two snapshots that bracket
    the crossing.  Particles whose signal never rises above its baseline (relative) or never
    reaches the level (absolute), or is already at it at the first snapshot, are not used.
    Then ``distance = a + b t`` is fitted robustly (Theil-Sen, :func:`scipy.stats.theilslopes`,
    on at most ``max_points`` particles evenly spread in distance) or by least squares
    (:func:`scipy.stats.linregress`): ``speed = b``, ``t0 = -a/b``.

    Parameters
    ----------
    times : array_like (n_t,)
        Snapshot times (s), increasing.
    distances : array_like (n_p,)
        Distance of every particle from the impact point (m).
    signal : array_like (n_t, n_p)
        Contact-force magnitude (N) or stress proxy (Pa) per snapshot and particle.
    threshold : float, optional
        Relative level in (0, 1] (default 0.5) or an absolute level (signal units).
    relative : bool, optional
        Whether ``threshold`` is relative to each particle's rise (default True).
    t_start : float, optional
        Ignore snapshots before this time (s), e.g. the first floor contact.
    method : {"theilsen", "linregress"}, optional
        Line fit (default robust Theil-Sen).
    max_points : int, optional
        Largest number of particles given to Theil-Sen (its cost grows as n²).

    Returns
    -------
    FrontFit

    Examples
    --------
    A front at 1000 m/s sampled every 10 µs:

    >>> import numpy as np
    >>> t = np.arange(0, 2e-3, 1e-5)
    >>> d = np.linspace(0.0, 1.0, 50)
    >>> sig = 1.0 / (1.0 + np.exp(-(t[:, None] - 2e-4 - d / 1000.0) / 5e-6))
    >>> fit = force_front_speed(t, d, sig, 0.5)
    >>> round(fit.speed), round(fit.t0 * 1e6)
    (1000, 200)
    """
    ta = _finite("times", _vector("times", times), units="s")
    if ta.size < 2 or np.any(np.diff(ta) <= 0):
        raise ValueError("times must hold at least 2 strictly increasing values (s)")
    d = _finite("distances", _vector("distances", distances), lower=0.0, units="m")
    s = np.asarray(signal, dtype=float)
    if s.shape != (ta.size, d.size):
        raise ValueError(f"signal must have shape (len(times), len(distances)) = "
                         f"{(ta.size, d.size)}; got {s.shape}")
    _finite("signal", s)
    thr = float(threshold)
    if not math.isfinite(thr) or (relative and not 0.0 < thr <= 1.0):
        raise ValueError(f"threshold must be in (0, 1] when relative; got {threshold!r}")
    if method not in ("theilsen", "linregress"):
        raise ValueError(f"method must be 'theilsen' or 'linregress'; got {method!r}")
    if t_start is not None:
        keep = ta >= float(t_start)
        if keep.sum() < 2:
            raise ValueError(f"t_start leaves fewer than 2 snapshots; got {t_start!r}")
        ta, s = ta[keep], s[keep]

    base = s[0]
    peak = s.max(axis=0)
    level = base + thr * (peak - base) if relative else np.full(d.size, thr)
    above = s >= level
    if relative:
        above &= (peak > base)[None, :]
    k = np.argmax(above, axis=0)  # first snapshot at/above the level
    used = above.any(axis=0) & (k > 0)
    kk = k[used]
    cols = np.flatnonzero(used)
    s1, s0 = s[kk, cols], s[kk - 1, cols]
    t1, t0s = ta[kk], ta[kk - 1]
    lv = level[cols]
    frac = np.where(s1 > s0, (lv - s0) / np.where(s1 > s0, s1 - s0, 1.0), 1.0)
    arrival = t0s + np.clip(frac, 0.0, 1.0) * (t1 - t0s)
    dist = d[used]
    n = int(dist.size)
    if n < 3 or np.ptp(arrival) == 0:
        raise ValueError(f"signal: fewer than 3 particles with distinct arrival times crossed "
                         f"the threshold (got {n}); lower threshold or check the signal")

    if method == "theilsen":
        idx = np.arange(n)
        if n > max_points:
            idx = np.argsort(dist, kind="stable")[np.linspace(0, n - 1, max_points).astype(int)]
        res = stats.theilslopes(dist[idx], arrival[idx], alpha=0.95)
        slope, icpt = float(res.slope), float(res.intercept)
        lo, hi = float(res.low_slope), float(res.high_slope)
    else:
        lr = stats.linregress(arrival, dist)
        slope, icpt = float(lr.slope), float(lr.intercept)
        q = float(stats.t.ppf(0.975, n - 2)) * float(lr.stderr)
        lo, hi = slope - q, slope + q
    pred = icpt + slope * arrival
    ss_tot = float(np.sum((dist - dist.mean()) ** 2))
    r2 = 1.0 - float(np.sum((dist - pred) ** 2)) / ss_tot if ss_tot > 0 else 0.0
    t0 = -icpt / slope if slope != 0 else math.inf
    return FrontFit(speed=slope, speed_low=lo, speed_high=hi, t0=t0, intercept=icpt,
                    r_squared=r2, n=n, arrival=arrival, distance=dist, used=used, method=method)


@dataclass(frozen=True)
class ArrivalFit:
    """Speed of a front from per-disk arrival times (see :func:`arrival_front_speed`)."""

    speed: float
    speed_low: float
    speed_high: float
    n: int
    origin: tuple[float, float]


def arrival_front_speed(x: ArrayLike, y: ArrayLike, arrival: ArrayLike, *,
                        origin: tuple[float, float] | None = None,
                        max_distance: float | None = None) -> ArrivalFit:
    """Front speed (m/s) from the first-arrival time of each disk (0 = never arrived).

    The distance of each arrived disk from ``origin`` (default: the earliest arrival) is
    fitted against its arrival time by Theil–Sen (robust to the scatter of a granular
    front); ``max_distance`` keeps only the disks within that distance (m).  The arrival
    times are those the ``stress_proxy`` effect records, each disk's first time above a
    stress (the arrival of the force-wave front, Zhao et al. 2018).

    Parameters
    ----------
    x, y : array_like
        Disk positions (m) from which the distances are measured (e.g. at the first floor
        contact).
    arrival : array_like
        First-arrival time of each disk (s); 0 for a disk the front never reached.
    origin : (float, float), optional
        Point (m) the distances are measured from; default the disk that arrived first.
    max_distance : float, optional
        Keep only the disks within this distance of ``origin`` (m).

    Returns
    -------
    ArrivalFit
        ``speed`` and its 95 % bounds ``speed_low``, ``speed_high`` (m/s), the number ``n``
        of disks used and the ``origin`` (m).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.linspace(0.0, 0.1, 50); t = 1e-5 + x / 1000.0
    >>> round(arrival_front_speed(x, np.zeros(50), t).speed, 6)
    1000.0
    """
    x = _vector("x", x)
    y = _vector("y", y, x.shape[0])
    t = _vector("arrival", arrival, x.shape[0])
    ok = t > 0
    if np.count_nonzero(ok) < 3:
        raise ValueError(f"arrival: needs at least 3 disks with an arrival time; got "
                         f"{int(np.count_nonzero(ok))}")
    if origin is None:
        k = int(np.flatnonzero(ok)[np.argmin(t[ok])])
        origin = (float(x[k]), float(y[k]))
    d = np.hypot(x - origin[0], y - origin[1])
    if max_distance is not None:
        ok &= d <= max_distance
    from scipy.stats import theilslopes

    slope, _, lo, hi = theilslopes(d[ok], t[ok])
    return ArrivalFit(float(slope), float(lo), float(hi), int(np.count_nonzero(ok)), origin)


def packing_p_wave_speed(scene: Any, frame: str = "block", poisson_ratio: float = 0.25) -> float:
    """P-wave speed (m/s) of a bonded packing (Zhao et al. 2018, Eqs. 2–3).

    ``v_p = sqrt(E_b/ρ_b (1−ν)/((1+ν)(1−2ν)))`` with ``ρ_b = ρ (1 − n)``
    (:func:`boost.p_wave_speed`): the bond modulus ``E_b`` of the scene's ``bonds`` effect,
    the grain density ``ρ`` and the porosity ``n`` of the packing of ``frame`` as generated.

    Parameters
    ----------
    scene : dem.Scene
        A loaded bonded scene (:func:`dem.load_scene`).
    frame : str, optional
        Particle group of the packing (default ``"block"``).
    poisson_ratio : float, optional
        ν of the bonded material (default 0.25, Zhao et al. 2018; the DEM itself has no ν).

    Returns
    -------
    float

    Examples
    --------
    >>> import dem
    >>> round(packing_p_wave_speed(dem.load_scene("s3_zhao2018")))
    832
    """
    young = float(scene.effects["bonds"].values["young_modulus"])
    density = float(scene.raw["particles"][frame]["density"])
    porosity = float(scene.frames[frame]["porosity"])
    return float(boost.p_wave_speed(young, poisson_ratio, porosity, density))


def peak_stress_profile(snapshots: Sequence[Mapping[str, Any]],
                        bin_width: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Largest stress proxy over all snapshots per x-bin: where the stress peaks along x.

    Parameters
    ----------
    snapshots : sequence of mapping
        Snapshots with ``x`` (m), ``stress_proxy`` (Pa) and ``radius`` (m).
    bin_width : float, optional
        Bin width (m); default one disk diameter (the largest of the first snapshot).

    Returns
    -------
    (ndarray, ndarray)
        Bin centres (m) and the largest σ in each bin (Pa; NaN for an empty bin).

    Examples
    --------
    >>> import numpy as np
    >>> snaps = [{"x": np.array([0.1, 0.2, 1.5]), "radius": np.full(3, 0.5),
    ...           "stress_proxy": np.array([1.0, 3.0, 2.0])}]
    >>> xc, smax = peak_stress_profile(snaps)
    >>> xc.tolist(), smax.tolist()
    ([0.5, 1.5, 2.5], [3.0, 2.0, nan])
    """
    xs = np.concatenate([np.asarray(s["x"], float) for s in snapshots])
    sg = np.concatenate([np.asarray(s["stress_proxy"], float) for s in snapshots])
    if bin_width is None:
        bin_width = 2.0 * float(np.max(snapshots[0]["radius"]))
    lo = np.floor(xs.min() / bin_width) * bin_width
    hi = np.ceil(xs.max() / bin_width) * bin_width + bin_width
    edges = np.arange(lo, hi + 0.5 * bin_width, bin_width)
    idx = np.clip(np.digitize(xs, edges) - 1, 0, edges.size - 2)
    out = np.full(edges.size - 1, -np.inf)
    np.maximum.at(out, idx, sg)
    out[~np.isfinite(out)] = np.nan
    return 0.5 * (edges[1:] + edges[:-1]), out
