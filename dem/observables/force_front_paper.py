"""The force-wave front as Zhao et al. (2018, §3.1, Fig. 3, Table 3) read it.

The paper plots "a sequence of wave front curves at fixed time steps": "Each curve represents
the force wave front with a force intensity value of 5 N [...] The time interval between each
wave curve is 10 μs", and estimates "the velocity of the compressive force wave propagation
(v_p) within an intact/jointed rock block for each test" from them, "for each subdomain" of
the transversally jointed blocks (b/m/u).  It compares the intact value with Eq. 2 from its
material constants, "v_p is calculated as 1,132 m/s".  The paper does not say how a speed is
read from the curves; the reading here is ours and stated at each step.

Definitions (this module)
-------------------------
* **Force intensity of a disk** ``F_i = σ_i R_i T`` (N), with σ_i the stress proxy
  (docs/model.md#stress-proxy: ``σ_i = (Σ_j |F_ij| + |Z_i|) / (2 R_i T)``), i.e. half the
  summed contact-force magnitudes on the disk.  A disk inside a force chain carries the
  chain's force F through two contacts (Σ|F_ij| = 2F), so ``F_i`` is the force per contact
  of the chain.  Mapping to the paper's per-contact threshold: our disk of thickness
  T = 3 mm (the paper's mean particle diameter) stands for one particle of the 3D packing,
  and a 2D contact for one 3D contact, so the paper's 5 N is used unchanged as a threshold on
  ``F_i``.  For a disk with z loaded contacts of equal force F, ``F_i = z F / 2``: the
  threshold then corresponds to a per-contact force 2/z × 5 N, hence the sensitivity to the
  threshold is part of the measure (:func:`threshold_sensitivity`).
* **Front curve at time t_k** (``t_k = t_impact + k Δt``, Δt = 10 μs): the disks reached by the
  wave by t_k are those whose intensity was ≥ the threshold at some curve time ≤ t_k (the
  region behind the leading edge).  Positions are Lagrangian: the block-frame coordinates
  (u along the length from the front, v from the base) at the first floor contact.  The
  curve is the farthest reached u in each lateral band of v (one largest-disk diameter
  wide); the **front position** s_k is the median of the curve over the bands that the wave
  has reached.
* **First wave only**: the curves are used from the first one with a reached disk up to the
  first one whose front position is within ``end_margin`` of the block's far end (the
  front has crossed the block; later curves hold reflections and the bulk loading), and,
  beyond the last joint, up to the first curve after which the front advances by less than
  a quarter of the near-field advance per curve: the front rests a few mm before the
  stress-free rear face,
  where the reflected wave cancels the compression (at study size the intact block's front
  runs at ~1070 m/s to 86 mm of its 95 mm and then rests at 89 mm for 30 μs), and that
  rest is the boundary, not the wave.
* **Speed in a subdomain**: the least-squares slope of s_k against t_k over the curves whose
  front lies in one part of the block between joints (``cuts``: the joints' u positions),
  outside the joint zones — each band of width w and one band width either side, 1.5 w
  from the cut, where the front slows against a joint face (that time is the crossing
  time) — as the paper's b/m/u subdomains, and advanced both into that curve and out of it
  (a curve after which the front rests shows a position reached at an unknown time since
  the previous curve).  **Delay at a joint**: the time between the line of the
  subdomain before it and the line of the subdomain after it, both evaluated at the joint's
  position (time lost crossing it; 0 for an unhindered front).  **Crossing time**: the time
  the front takes through the joint zone — the band and one band width either side, where a
  front slows against a joint face — with the front position interpolated linearly between
  curves (3 w / v for an unhindered front); it does not rest on the subdomain lines, which
  a front slowing near a joint face bends.
* **Near-field speed**: the slope over the curves with the front within ``near_field`` of the
  impact end (default: the first subdomain up to the first joint zone, or the first half of
  the block when intact).
* **Per layer** (ours; joints along u, the paper's T4/T5): longitudinal joints split the
  block into layers that the wave runs along side by side, and a debonded or gouge-filled
  joint carries little force across, so each layer has its own front; the median over the
  bands of the whole block then mixes fronts at different positions.  The layer reading
  takes the disks of one layer — between the longitudinal joints' v positions at the
  block's mid-length, less each joint zone (1.5 w of a joint, as along u) — and reads the
  same curves, subdomains and near-field speed from them alone
  (:func:`front_curves_layers`, :func:`paper_front_layers`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

import boost
from dem.observables._checks import finite as _finite
from dem.observables._checks import vector as _vector

__all__ = ["PAPER_THRESHOLD_N", "PAPER_CURVE_SPACING_S", "FrontCurves", "SegmentFit",
           "PaperFront", "disk_force_intensity", "front_curves", "paper_front_speeds",
           "paper_front", "threshold_sensitivity", "eq2_p_wave_speed", "joint_cuts",
           "run_joint_cuts", "layer_cuts", "run_joint_layers", "front_curves_layers",
           "paper_front_layers"]

#: Zhao et al. (2018) Fig. 3: "a force intensity value of 5 N" (N)
PAPER_THRESHOLD_N = 5.0
#: Zhao et al. (2018) Fig. 3: "The time interval between each wave curve is 10 μs" (s)
PAPER_CURVE_SPACING_S = 10e-6


def disk_force_intensity(stress_proxy: ArrayLike, radius: ArrayLike, thickness: float
                         ) -> NDArray[np.float64]:
    """Force intensity ``F_i = σ_i R_i T`` (N): half the summed contact-force magnitudes.

    Parameters
    ----------
    stress_proxy : array_like
        σ_i (Pa), any shape whose last axis is the disks.
    radius : array_like (n,)
        Disk radii R_i (m).
    thickness : float
        Disk thickness T (m, > 0).

    Returns
    -------
    ndarray
        ``F_i`` (N), the shape of ``stress_proxy``.

    Examples
    --------
    >>> disk_force_intensity([1e6, 2e6], [1e-3, 1e-3], 3e-3).round(6).tolist()
    [3.0, 6.0]
    """
    r = _finite("radius", _vector("radius", radius), lower=0.0, strict=True, units="m")
    t = float(thickness)
    if not math.isfinite(t) or t <= 0.0:
        raise ValueError(f"thickness must be finite and > 0 (m); got {thickness!r}")
    s = np.asarray(stress_proxy, dtype=float)
    if s.shape[-1:] != r.shape:
        raise ValueError(f"stress_proxy's last axis must have length {r.size} (one per disk); "
                         f"got shape {s.shape}")
    _finite("stress_proxy", s)
    return s * r * t


def eq2_p_wave_speed(bulk_modulus: float, poisson: float, porosity: float,
                     grain_density: float) -> float:
    """Zhao et al. (2018) Eqs. 2–3 from a material's constants (m/s).

    ``v_p = sqrt(E_b/ρ_b (1−ν)/((1+ν)(1−2ν)))``, ``ρ_b = (1 − n) ρ_s``, with E_b "the bulk
    Young's modulus" of the calibrated rock (not a bond modulus) and n the sample porosity.
    Give the paper's constants (Zhao 2018 §2: E_b = 1.67 GPa, ν = 0.25, n = 0.41,
    ρ_s = 2650 kg/m³) to get the paper's theoretical value; no scene value is read here.

    Parameters
    ----------
    bulk_modulus : float
        E_b (Pa, > 0).
    poisson : float
        ν in (−1, 0.5).
    porosity : float
        n in [0, 1).
    grain_density : float
        ρ_s (kg/m³, > 0).

    Returns
    -------
    float

    Examples
    --------
    >>> round(eq2_p_wave_speed(1.67e9, 0.25, 0.41, 2650.0))
    1132
    """
    return float(boost.p_wave_speed(bulk_modulus, poisson, porosity, grain_density))


@dataclass(frozen=True)
class FrontCurves:
    """Front positions read at a fixed time spacing (see :func:`front_curves`).

    Attributes
    ----------
    times : ndarray (n_k,)
        Curve times (s), ``t_impact + k spacing``.
    position : ndarray (n_k,)
        Front position s_k (m, along u); NaN before the wave reaches any disk.
    first_wave : ndarray of bool (n_k,)
        Curves of the first wave (module docstring).
    curve_u : ndarray (n_k, n_bands)
        Farthest reached u per lateral band (NaN: band not reached yet).
    threshold : float
        Intensity threshold used (signal units, N by default).
    spacing : float
        Curve spacing (s).
    length : float
        Extent of the block along u (m).
    """

    times: NDArray[np.float64]
    position: NDArray[np.float64]
    first_wave: NDArray[np.bool_]
    curve_u: NDArray[np.float64]
    threshold: float
    spacing: float
    length: float


def front_curves(times: ArrayLike, u: ArrayLike, v: ArrayLike, intensity: ArrayLike, *,
                 threshold: float = PAPER_THRESHOLD_N, spacing: float = PAPER_CURVE_SPACING_S,
                 t_impact: float | None = None, band_width: float | None = None,
                 length: float | None = None, end_margin: float | None = None) -> FrontCurves:
    """Front curves every ``spacing`` from per-disk intensities (module docstring).

    Parameters
    ----------
    times : array_like (n_t,)
        Snapshot times (s), increasing; their spacing must be at most ``spacing / 2``
        (each curve is read at the snapshot nearest to its time, within ``spacing / 4``).
    u, v : array_like (n,)
        Lagrangian block-frame coordinates of the disks (m): u along the propagation
        direction (from the impact end), v across it.
    intensity : array_like (n_t, n)
        Force intensity per snapshot and disk (N, :func:`disk_force_intensity`).
    threshold : float, optional
        Intensity level of the front (default the paper's 5 N).
    spacing : float, optional
        Time between curves (default the paper's 10 μs).
    t_impact : float, optional
        Time of the first curve's origin (s; default the first snapshot time).
    band_width : float, optional
        Width of the lateral bands of v (m; default 1/20 of the extent of v).
    length : float, optional
        Extent of the block along u (m; default max u).
    end_margin : float, optional
        The first wave ends when the front is within this of ``length`` (m; default one
        band width).

    Returns
    -------
    FrontCurves

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 2e-4, 2e-6)
    >>> u = np.repeat(np.linspace(0.0, 0.1, 101), 5); v = np.tile(np.linspace(0, .05, 5), 101)
    >>> f = np.where(t[:, None] >= 1.5e-6 + u[None, :] / 1000.0, 10.0, 0.0)
    >>> c = front_curves(t, u, v, f, band_width=0.0125)
    >>> np.round(c.position[1:4], 4).tolist()
    [0.008, 0.018, 0.028]
    """
    ta = _finite("times", _vector("times", times), units="s")
    if ta.size < 2 or np.any(np.diff(ta) <= 0):
        raise ValueError("times must hold at least 2 strictly increasing values (s)")
    ua = _finite("u", _vector("u", u), units="m")
    va = _finite("v", _vector("v", v, ua.size), units="m")
    f = np.asarray(intensity, dtype=float)
    if f.shape != (ta.size, ua.size):
        raise ValueError(f"intensity must have shape (len(times), len(u)) = {(ta.size, ua.size)};"
                         f" got {f.shape}")
    _finite("intensity", f)
    for name, val in (("threshold", threshold), ("spacing", spacing)):
        if not math.isfinite(float(val)) or float(val) <= 0.0:
            raise ValueError(f"{name} must be finite and > 0; got {val!r}")
    dt = float(spacing)
    if float(np.max(np.diff(ta))) > 0.5 * dt * (1.0 + 1e-9):
        raise ValueError(f"times: snapshot spacing {float(np.max(np.diff(ta))):.3g} s exceeds "
                         f"half the curve spacing {dt:.3g} s; take snapshots more often "
                         "(run.snapshot_interval and run.output_interval)")
    t0 = float(ta[0]) if t_impact is None else float(t_impact)
    span_v = float(np.ptp(va)) if ua.size else 0.0
    bw = span_v / 20.0 if band_width is None else float(band_width)
    if not bw > 0.0:
        bw = 1.0
    ell = float(np.max(ua)) if length is None else float(length)
    margin = bw if end_margin is None else float(end_margin)
    kmax = int(math.floor((ta[-1] - t0) / dt + 1e-9))
    if kmax < 0:
        raise ValueError(f"t_impact = {t_impact!r} is after the last snapshot ({ta[-1]:g} s)")
    ct = t0 + dt * np.arange(kmax + 1)
    idx = np.clip(np.searchsorted(ta, ct), 0, ta.size - 1)
    prev = np.clip(idx - 1, 0, ta.size - 1)
    idx = np.where(np.abs(ta[prev] - ct) < np.abs(ta[idx] - ct), prev, idx)
    ok = np.abs(ta[idx] - ct) <= 0.25 * dt + 1e-12
    ct, idx = ct[ok], idx[ok]
    # first passage, evaluated on the snapshots (not only on the curves): a disk is reached
    # by t_k if its intensity was >= threshold at any snapshot up to the curve's snapshot
    reached_at = np.where((f >= float(threshold)).any(axis=0),
                          np.argmax(f >= float(threshold), axis=0), ta.size)
    vb = np.floor((va - float(np.min(va))) / bw).astype(np.int64)
    nb = int(vb.max()) + 1 if vb.size else 0
    curve = np.full((ct.size, nb), np.nan)
    for k, s_idx in enumerate(idx):
        hit = reached_at <= s_idx
        if hit.any():
            out = np.full(nb, -np.inf)
            np.maximum.at(out, vb[hit], ua[hit])
            out[~np.isfinite(out)] = np.nan
            curve[k] = out
    with np.errstate(all="ignore"):
        pos = np.array([np.nanmedian(c) if np.isfinite(c).any() else np.nan for c in curve])
    first = np.isfinite(pos)
    done = np.flatnonzero(first & (pos >= ell - margin))
    if done.size:
        first[done[0] + 1:] = False
    return FrontCurves(times=ct, position=pos, first_wave=first, curve_u=curve,
                       threshold=float(threshold), spacing=dt, length=ell)


@dataclass(frozen=True)
class SegmentFit:
    """Front line ``s = speed (t − t_enter) + lo`` in one subdomain ``[lo, hi)`` of u.

    ``speed`` is NaN when fewer than ``min_curves`` first-wave curves lie in the subdomain;
    ``n`` is the number used.
    """

    lo: float
    hi: float
    speed: float
    intercept: float
    n: int

    def time_at(self, s: float) -> float:
        """Time (s) at which the fitted line reaches position ``s`` (m)."""
        if not math.isfinite(self.speed) or self.speed == 0.0:
            return math.nan
        return (s - self.intercept) / self.speed


@dataclass(frozen=True)
class PaperFront:
    """Front speeds in the paper's reading (see :func:`paper_front_speeds`).

    Attributes
    ----------
    segments : list of SegmentFit
        One per subdomain between joints, from the impact end.
    delays : list of float
        Time lost (s) at each cut: line after minus line before at the cut's position.
    crossing_times : list of float
        Time (s) the front takes to cross each joint zone — the band and one band width on
        either side, 3 w in all (front positions interpolated linearly between curves; NaN
        when the first wave does not cross it).  An unhindered front crosses in 3 w / v.
    near_field_speed : float
        Slope (m/s) over the first-wave curves within ``near_field`` of the impact end.
    near_field : float
        That distance (m).
    curves : FrontCurves
    cuts : tuple of float
    """

    segments: list[SegmentFit]
    delays: list[float]
    near_field_speed: float
    near_field: float
    curves: FrontCurves
    cuts: tuple[float, ...] = field(default=())
    crossing_times: list[float] = field(default_factory=list)


def _line(t: np.ndarray, s: np.ndarray) -> tuple[float, float]:
    a = np.polyfit(t, s, 1)
    return float(a[0]), float(a[1])


def _masked_line(t: np.ndarray, s: np.ndarray, m: np.ndarray, min_curves: int
                 ) -> tuple[float, float]:
    """Slope and intercept of the curves ``m``; NaN when fewer than ``min_curves`` or all
    at one time."""
    if int(m.sum()) >= min_curves and np.ptp(t[m]) > 0:
        return _line(t[m], s[m])
    return math.nan, math.nan


def _first_time(t: np.ndarray, s: np.ndarray, level: float) -> float:
    """First time the (non-decreasing) front position reaches ``level``, interpolated."""
    k = np.flatnonzero(s >= level)
    if not k.size or k[0] == 0:
        return math.nan
    i = int(k[0])
    return float(t[i - 1] + (level - s[i - 1]) / (s[i] - s[i - 1]) * (t[i] - t[i - 1]))


def paper_front_speeds(curves: FrontCurves, cuts: Sequence[float] = (), *,
                       cut_width: float = 0.0, near_field: float | None = None,
                       min_curves: int = 2, stall_ratio: float = 0.25) -> PaperFront:
    """Speed per subdomain, delay at each joint and near-field speed (module docstring).

    Parameters
    ----------
    curves : FrontCurves
        From :func:`front_curves`.
    cuts : sequence of float, optional
        Joint positions along u (m), e.g. from :func:`joint_cuts`.
    cut_width : float, optional
        Joint band width w (m): curves with the front within the joint zone, 1.5 w of a
        cut (the band and one band width either side), are in no subdomain.
    near_field : float, optional
        Distance from the impact end (m) of the near-field fit; default the first cut less
        1.5 ``cut_width``, or half the block when there is no cut.
    min_curves : int, optional
        Curves needed for a line (≥ 2; default 2).
    stall_ratio : float, optional
        Beyond the last joint zone the first wave ends at the first curve after which the
        front advances by less than this fraction of the near-field advance per curve
        (near-field speed × spacing): the rest at the stress-free rear face (default 0.25,
        in (0, 1)).  A subdomain past the last joint that the front crosses at less than
        this fraction of the near-field speed then has no line (NaN), not a biased one.

    Returns
    -------
    PaperFront

    Examples
    --------
    A front at 1000 m/s that loses 20 μs at a joint at u = 0.05 m and goes on at 500 m/s:

    >>> import numpy as np
    >>> t = np.arange(0.0, 3e-4, 1e-6)
    >>> u = np.repeat(np.linspace(0.0, 0.1, 201), 3); v = np.tile([0.0, 0.01, 0.02], 201)
    >>> ta = np.where(u < 0.05, u / 1000.0, 5e-5 + 2e-5 + (u - 0.05) / 500.0)
    >>> f = np.where(t[:, None] >= ta[None, :], 10.0, 0.0)
    >>> pf = paper_front_speeds(front_curves(t, u, v, f, band_width=0.01), [0.05])
    >>> [round(s.speed, -1) for s in pf.segments], round(pf.delays[0] * 1e6)
    ([1000.0, 500.0], 20)
    >>> pw = paper_front_speeds(front_curves(t, u, v, f, band_width=0.01), [0.05],
    ...                         cut_width=0.004)
    >>> round(pw.crossing_times[0] * 1e6)   # 6 mm at 1000 m/s, 20 μs held, 6 mm at 500 m/s
    38
    """
    if min_curves < 2:
        raise ValueError(f"min_curves must be >= 2; got {min_curves!r}")
    if not 0.0 < float(stall_ratio) < 1.0:
        raise ValueError(f"stall_ratio = {stall_ratio!r}: expected a number in (0, 1)")
    cs = sorted(float(c) for c in cuts)
    hw = 0.5 * float(cut_width)
    edges = [-math.inf, *cs, math.inf]
    t = curves.times[curves.first_wave]
    s = curves.position[curves.first_wave]
    zone = hw + float(cut_width)  # the band and one band width either side
    crossing = [_first_time(t, s, c + zone) - _first_time(t, s, c - zone) for c in cs]
    # a front at rest (e.g. held at a joint face) has reached its position at the first
    # curve that shows it: keep only the curves where the front advanced
    # and a curve after which it stops (at a joint face or the block's end) shows a position
    # reached at an unknown time since the previous curve: keep the curves where the front
    # advanced into and out of them
    nf = (cs[0] - zone if cs else 0.5 * curves.length) if near_field is None else float(near_field)

    def advancing(t: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if not s.size:
            return t, s
        step = np.diff(s) > 0.0
        adv = np.concatenate([[True], step]) & np.concatenate([step, [False]])
        return t[adv], s[adv]

    ta, sa = advancing(t, s)
    nfs = _masked_line(ta, sa, sa <= nf, min_curves)[0]
    if s.size > 1 and math.isfinite(nfs) and nfs > 0.0:
        # the stress-free rear face: beyond the last joint zone the first wave ends at the
        # first curve after which the front advances by less than stall_ratio of the
        # near-field advance per curve (it rests where the reflection from the free face
        # cancels the compression; that rest is the boundary, not the wave's speed)
        last_zone = (cs[-1] + zone) if cs else -math.inf
        ref = float(stall_ratio) * nfs * curves.spacing
        d = np.diff(s)
        for k in range(d.size):
            if s[k] > last_zone and d[k] < ref:
                t, s = t[:k + 2], s[:k + 2]
                break
    t, s = advancing(t, s)
    segs: list[SegmentFit] = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        # a subdomain's line: the curves with the front outside the joint zones (the band and
        # one band width either side, where the front slows against a joint face: that time
        # is the crossing time, not the subdomain's speed)
        lo, hi = (a + zone if math.isfinite(a) else 0.0), (b - zone if math.isfinite(b)
                                                             else curves.length)
        m = (s >= lo) & (s < hi) if math.isfinite(b) else (s >= lo)
        sp, ic = _masked_line(t, s, m, min_curves)
        segs.append(SegmentFit(lo=lo, hi=hi, speed=sp, intercept=ic, n=int(m.sum())))
    delays = [segs[k + 1].time_at(c) - segs[k].time_at(c) for k, c in enumerate(cs)]
    return PaperFront(segments=segs, delays=delays, near_field_speed=nfs, near_field=nf,
                      curves=curves, cuts=tuple(cs), crossing_times=crossing)


def joint_cuts(joints: Sequence[Any], height: float) -> tuple[float, ...]:
    """u positions (m) where joints cross the block's mid-height line v = height/2.

    Longitudinal joints (parallel to u) cross it nowhere and are left out.

    Parameters
    ----------
    joints : sequence of dem.joints.Joint
        Joints in the block frame.
    height : float
        Block height (m).

    Returns
    -------
    tuple of float

    Examples
    --------
    >>> from dem.joints import zhao2018_joints
    >>> [round(c, 4) for c in joint_cuts(zhao2018_joints("T3", 0.095, 0.0475), 0.0475)]
    [0.0317, 0.0633]
    """
    out = []
    for j in joints:
        c, s = j.direction
        if abs(s) < 1e-12:
            continue
        out.append(j.point[0] + (0.5 * float(height) - j.point[1]) * c / s)
    return tuple(sorted(out))


def layer_cuts(joints: Sequence[Any]) -> tuple[float, ...]:
    """v positions (m) of the longitudinal joints (parallel to u): the boundaries of the
    layers (:func:`paper_front_layers`).

    Every other joint crosses the block's length and is a cut of :func:`joint_cuts`, so a
    joint is either a layer boundary or a cut, never both.

    Parameters
    ----------
    joints : sequence of dem.joints.Joint
        Joints in the block frame.

    Returns
    -------
    tuple of float

    Examples
    --------
    >>> from dem.joints import zhao2018_joints
    >>> [round(c, 4) for c in layer_cuts(zhao2018_joints("T5", 0.095, 0.0475))]
    [0.0158, 0.0317]
    >>> layer_cuts(zhao2018_joints("T2", 0.095, 0.0475))
    ()
    """
    return tuple(sorted(float(j.point[1]) for j in joints if abs(j.direction[1]) < 1e-12))


def _run_joints(result: Any, config: str | None) -> tuple[list[Any], float, float]:
    """The Zhao 2018 joints a run's scene drew, with the block's length and height (m)."""
    from dem.joints import zhao2018_joints, zhao2018_rng

    length = float(result.param("particles__block__length"))
    h = float(result.param("particles__block__height"))
    joints = zhao2018_joints(
        str(config if config is not None else result.param("particles__block__joints")),
        length, h, rng=zhao2018_rng(int(result.param("seed"))),
        spacing=result.param("particles__block__joint_spacing", default=None))
    return list(joints), length, h


def run_joint_layers(result: Any, config: str | None = None) -> tuple[float, ...]:
    """:func:`layer_cuts` of the Zhao 2018 joints a run's scene drew (as
    :func:`run_joint_cuts` finds them).

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("s3_zhao2018", config="T4", duration=1e-5),
    ...             progress=False)                                       # doctest: +SKIP
    >>> [round(c, 4) for c in run_joint_layers(r)]                        # doctest: +SKIP
    [0.0237]
    """
    joints, _, _ = _run_joints(result, config)
    return layer_cuts(joints)


def run_joint_cuts(result: Any, config: str | None = None) -> tuple[float, ...]:
    """:func:`joint_cuts` of the Zhao 2018 joints a run's scene drew: its configuration
    (``particles.block.joints``), block size, ``joint_spacing`` and, for the random TJ sets,
    the scene seed's generator (:func:`dem.joints.zhao2018_rng`, as the scene draws them).
    ``config`` names another configuration's joints on the same block (e.g. an intact run
    read through the zones of T2's joint).

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("s3_zhao2018", config="T3", duration=1e-5),
    ...             progress=False)                                       # doctest: +SKIP
    >>> [round(c, 4) for c in run_joint_cuts(r)]                          # doctest: +SKIP
    [0.0317, 0.0633]
    """
    joints, _, h = _run_joints(result, config)
    return joint_cuts(joints, h)


def _result_inputs(result: Any, threshold_key: str = "stress_proxy"
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float, Any]:
    from dem.observables.block_frame import block_frame

    t_imp = float(result.first_floor_contact()["t"])
    snaps: Sequence[Mapping[str, Any]] = result.snapshots
    ts = np.array([float(np.asarray(x["t"])) for x in snaps])
    k0 = int(np.argmin(np.abs(ts - t_imp)))
    at = snaps[k0]
    if threshold_key not in at:
        raise ValueError(f"the run's snapshots have no {threshold_key!r}; the scene needs the "
                         "stress_proxy effect")
    block = np.asarray(at["group"]) == np.asarray(at["group"])[np.argmax(at["radius"])]
    frame = block_frame(np.asarray(at["x"])[block], np.asarray(at["y"])[block],
                        float(result.param("terrain__slope_deg")),
                        np.asarray(at["radius"])[block])
    thick = float(result.scene["thickness"]) if "thickness" in result.scene else float(
        result.scene["scene"]["thickness"])
    sig = np.stack([np.asarray(x[threshold_key], float)[block] for x in snaps])
    f = disk_force_intensity(sig, np.asarray(at["radius"])[block], thick)
    return ts, frame.u, frame.v, f, t_imp, frame


def paper_front(result: Any, cuts: Sequence[float] = (), *, cut_width: float = 0.0,
                threshold: float = PAPER_THRESHOLD_N, spacing: float = PAPER_CURVE_SPACING_S,
                near_field: float | None = None) -> PaperFront:
    """The paper's front measure on a DEM run (module docstring).

    Disks of the block (the particle group of the largest disk), Lagrangian block frame at the
    snapshot nearest the first floor contact (:func:`dem.observables.block_frame`), intensity
    :func:`disk_force_intensity`, curves every ``spacing`` from the first floor contact.  The
    run needs snapshots at most ``spacing / 2`` apart over the first wave.

    Parameters
    ----------
    result : dem.Result
        A bonded-block run with the ``stress_proxy`` effect.
    cuts, cut_width, near_field
        See :func:`paper_front_speeds` (joint u positions and band width, m).
    threshold, spacing
        See :func:`front_curves` (default the paper's 5 N and 10 μs).

    Returns
    -------
    PaperFront

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("s3_zhao2018", duration=3e-4, front_cadence=2e-6),
    ...             progress=False)                                       # doctest: +SKIP
    >>> paper_front(r).near_field_speed > 0                               # doctest: +SKIP
    True
    """
    # no longitudinal joint: one layer, the whole block
    return paper_front_layers(result, (), cuts, cut_width=cut_width, threshold=threshold,
                              spacing=spacing, near_field=near_field)[0]


def threshold_sensitivity(result: Any, thresholds: Sequence[float] = (2.5, 5.0, 10.0, 20.0),
                          cuts: Sequence[float] = (), *, cut_width: float = 0.0,
                          spacing: float = PAPER_CURVE_SPACING_S) -> dict[float, PaperFront]:
    """:func:`paper_front` at several thresholds (N): the measure's dependence on the
    per-contact mapping of the paper's 5 N (module docstring).

    Examples
    --------
    >>> threshold_sensitivity  # doctest: +ELLIPSIS
    <function threshold_sensitivity at ...>
    """
    return {float(th): paper_front(result, cuts, cut_width=cut_width, threshold=th,
                                   spacing=spacing) for th in thresholds}


def front_curves_layers(times: ArrayLike, u: ArrayLike, v: ArrayLike, intensity: ArrayLike,
                        layers: Sequence[float], *, cut_width: float = 0.0,
                        **kwargs: Any) -> list[FrontCurves]:
    """:func:`front_curves` of each layer between the longitudinal joints (module docstring).

    Parameters
    ----------
    times, u, v, intensity
        As :func:`front_curves`.
    layers : sequence of float
        The joints' v positions (m, :func:`layer_cuts`); no joint gives one layer, the
        whole block.
    cut_width : float, optional
        Joint band width w (m): disks within 1.5 w of a joint's v are in no layer.
    **kwargs
        Passed to :func:`front_curves` (threshold, spacing, t_impact, band_width, length,
        end_margin).

    Returns
    -------
    list of FrontCurves
        From the base (smallest v) up.

    Raises
    ------
    ValueError
        A layer with no disk (joints closer than their zones).

    Examples
    --------
    Two layers, the upper one reached 20 μs later, both at 1000 m/s:

    >>> import numpy as np
    >>> t = np.arange(0.0, 2e-4, 2e-6)
    >>> u = np.repeat(np.linspace(0.0, 0.1, 101), 8); v = np.tile(np.linspace(0, .04, 8), 101)
    >>> f = np.where(t[:, None] >= u[None, :] / 1000.0 + 2e-5 * (v[None, :] > 0.02), 10.0, 0.0)
    >>> cs = front_curves_layers(t, u, v, f, [0.02], cut_width=0.002, band_width=0.005)
    >>> [round(paper_front_speeds(c).near_field_speed, -2) for c in cs]
    [1000.0, 1000.0]
    """
    va = _finite("v", _vector("v", v), units="m")
    zone = 1.5 * float(cut_width)
    edges = [-math.inf, *sorted(float(c) for c in layers), math.inf]
    out = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        m = (va >= lo + zone) & (va < hi - zone)
        if not m.any():
            raise ValueError(f"layer v in [{lo:g}, {hi:g}) m holds no disk outside the joint "
                             f"zones ({zone:g} m either side of a joint)")
        out.append(front_curves(times, np.asarray(u, dtype=float)[m], va[m],
                                np.asarray(intensity, dtype=float)[:, m], **kwargs))
    return out


def paper_front_layers(result: Any, layers: Sequence[float], cuts: Sequence[float] = (), *,
                       cut_width: float = 0.0, threshold: float = PAPER_THRESHOLD_N,
                       spacing: float = PAPER_CURVE_SPACING_S,
                       near_field: float | None = None) -> list[PaperFront]:
    """:func:`paper_front` read in each layer between longitudinal joints (module
    docstring): one :class:`PaperFront` per layer, from the base up.

    Parameters
    ----------
    result : dem.Result
        As :func:`paper_front`.
    layers : sequence of float
        The longitudinal joints' v positions (m, :func:`run_joint_layers`).
    cuts, cut_width, threshold, spacing, near_field
        As :func:`paper_front` (the transversal joints' u positions, the band width w).

    Returns
    -------
    list of PaperFront

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("s3_zhao2018", config="T4", duration=3e-4,
    ...                            front_cadence=2e-6), progress=False)  # doctest: +SKIP
    >>> len(paper_front_layers(r, run_joint_layers(r), cut_width=3e-3))  # doctest: +SKIP
    2
    """
    ts, u, v, f, t_imp, frame = _result_inputs(result)
    rmax = float(np.max(result.snapshots[0]["radius"]))
    curves = front_curves_layers(ts, u, v, f, layers, cut_width=cut_width,
                                 threshold=threshold, spacing=spacing, t_impact=t_imp,
                                 band_width=2.0 * rmax, length=float(frame.length))
    return [paper_front_speeds(c, cuts, cut_width=cut_width, near_field=near_field)
            for c in curves]
