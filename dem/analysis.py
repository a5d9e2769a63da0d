"""Analysis of bonded-block runs: damage, runouts, impact measures, force front (MODEL.md §5-7).

Pure functions of arrays (SI units): nothing here imports the engine, so they apply to a live
:class:`dem.Result` and to a saved one alike.  Conventions chosen here (ours where the papers
leave them open) are stated in each docstring and summarised below.

* **Block frame** (:func:`block_frame`): ``u`` along the block length measured from its front
  (downslope end) toward its rear, ``v`` across it from its base (the face on the slope) toward
  its top; for a block on a slope of angle β (MODEL.md §1), ``u`` runs along the upslope
  direction ``t = (-cos β, sin β)`` and ``v`` along the outward normal ``n = (sin β, cos β)``.
* **Subdomains** (:func:`damage_by_subdomain`, Zhao et al. 2018 "six layers from the bottom
  front to the top rear"): each bond is placed at its midpoint and given the diagonal coordinate
  ``s = (u/length + v/height) / 2`` in [0, 1]; layer ``k`` holds ``k/n <= s < (k+1)/n``.  Layer 0
  is the bottom-front corner, layer ``n-1`` the top-rear corner; the layers are bands parallel to
  the top-front/bottom-rear diagonal (equal width in ``s``, so the two corner layers are smaller).
* **Runouts** (:func:`runouts`) from the kink ``x = kink_x``: ``L_s`` the most distal point of any
  fragment, ``L95`` the 95th mass-percentile of ``x``, ``L_c`` the mass-centre ``x``; the
  mobility ``H/L`` uses the horizontal travel ``L`` of the mass centre from its release position.
* **Force-front arrival** (:func:`force_front_speed`): first (linearly interpolated) time the
  signal of a particle rises above ``baseline + threshold (peak - baseline)``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import stats

import boost
from dem.clusters import _bonds, _finite, _vector

__all__ = [
    "BlockFrame",
    "SubdomainDamage",
    "Runout",
    "FrontFit",
    "GroupChange",
    "damage_ratio",
    "block_frame",
    "damage_by_subdomain",
    "runouts",
    "impact_strain_rate",
    "fracture_stress",
    "front_inputs",
    "force_front_speed",
    "velocity_change",
]


def _positive(name: str, value: float, units: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be finite and > 0 ({units}); got {value!r}")
    return v


def _out(a: np.ndarray) -> float | np.ndarray:
    a = np.asarray(a)
    return float(a) if a.ndim == 0 else a


# ---------------------------------------------------------------------------- damage
def damage_ratio(broken: ArrayLike) -> float | np.ndarray:
    """Damage ratio ``D = broken bonds / initial bonds`` (MODEL.md §6).

    Parameters
    ----------
    broken : array_like of bool
        ``bond_broken`` over the initial bond list, shape ``(n_bonds,)``, or stacked over
        snapshots, shape ``(n_snapshots, n_bonds)``.  Initially debonded joints count as broken.

    Returns
    -------
    float or ndarray
        ``D`` in [0, 1] (dimensionless); one value per snapshot for 2-D input.

    Examples
    --------
    >>> damage_ratio([True, False, False, False])
    0.25
    >>> damage_ratio([[False, False], [True, False]]).tolist()
    [0.0, 0.5]
    """
    b = np.asarray(broken, dtype=bool)
    if b.ndim not in (1, 2):
        raise ValueError(f"broken must be 1-D (n_bonds) or 2-D (n_snapshots, n_bonds); "
                         f"got shape {b.shape}")
    if b.shape[-1] == 0:
        raise ValueError("broken must cover at least one bond (damage ratio of no bonds)")
    return _out(b.mean(axis=-1))


@dataclass(frozen=True)
class BlockFrame:
    """Block-frame coordinates of the particles (see :func:`block_frame`)."""

    u: NDArray[np.float64]
    v: NDArray[np.float64]
    length: float
    height: float


def block_frame(
    x: ArrayLike, y: ArrayLike, slope_deg: float, radius: ArrayLike | None = None
) -> BlockFrame:
    """Coordinates of a block resting on a slope of angle β, in the block frame.

    ``u = (p - p_0) · t`` with ``t = (-cos β, sin β)`` (upslope) and ``v = (p - p_0) · n`` with
    ``n = (sin β, cos β)`` (outward normal, MODEL.md §1), shifted so that the front edge
    (smallest ``u - r``) is at ``u = 0`` and the base (smallest ``v - r``) at ``v = 0``.

    Parameters
    ----------
    x, y : array_like
        Particle positions (m), usually of the first snapshot.
    slope_deg : float
        Slope angle β (degrees); 0 for a block on a horizontal floor (``u = -x``: front = +x end).
    radius : array_like, optional
        Disk radii (m) to measure the block's edges; default 0 (particle centres).

    Returns
    -------
    BlockFrame
        ``u``, ``v`` (m) per particle and the block ``length`` = max(u + r), ``height`` =
        max(v + r) (m).

    Examples
    --------
    >>> import numpy as np
    >>> f = block_frame([0.0, -2.0, 0.0, -2.0], [0.0, 0.0, 1.0, 1.0], 0.0)
    >>> f.u.tolist(), f.v.tolist(), f.length, f.height
    ([0.0, 2.0, 0.0, 2.0], [0.0, 0.0, 1.0, 1.0], 2.0, 1.0)
    """
    xa = _finite("x", _vector("x", x), units="m")
    ya = _finite("y", _vector("y", y, xa.size), units="m")
    if xa.size == 0:
        raise ValueError("x must hold at least one particle")
    r = (np.zeros_like(xa) if radius is None
         else _finite("radius", _vector("radius", radius, xa.size), lower=0.0, units="m"))
    b = math.radians(float(slope_deg))
    u = -xa * math.cos(b) + ya * math.sin(b)
    v = xa * math.sin(b) + ya * math.cos(b)
    u = u - float(np.min(u - r))
    v = v - float(np.min(v - r))
    return BlockFrame(u=u, v=v, length=float(np.max(u + r)), height=float(np.max(v + r)))


@dataclass(frozen=True)
class SubdomainDamage:
    """Damage per subdomain layer (see :func:`damage_by_subdomain`).

    Attributes
    ----------
    layer_of_bond : int array (n_bonds,)
        Layer index of every bond (0 = bottom front, ``n_layers - 1`` = top rear).
    n_bonds : int array (n_layers,)
        Initial bonds per layer.
    n_broken : int array (n_layers,) or (n_snapshots, n_layers)
        Broken bonds per layer.
    damage : float array, shape of ``n_broken``
        ``n_broken / n_bonds`` (NaN for a layer with no bonds, which ``n_bonds == 0`` shows).
    """

    layer_of_bond: NDArray[np.int64]
    n_bonds: NDArray[np.int64]
    n_broken: NDArray[np.int64]
    damage: NDArray[np.float64]


def damage_by_subdomain(
    u: ArrayLike,
    v: ArrayLike,
    broken: ArrayLike,
    bond_i: ArrayLike,
    bond_j: ArrayLike,
    length: float,
    height: float,
    n_layers: int = 6,
) -> SubdomainDamage:
    """Damage ratio in ``n_layers`` diagonal layers from the bottom front to the top rear.

    Each bond sits at the midpoint of its two particles in the *initial* block frame (``u``
    from the front along the length, ``v`` from the base across it; :func:`block_frame`).  Its
    diagonal coordinate ``s = (u_mid/length + v_mid/height) / 2`` is clipped to [0, 1] and
    binned into ``n_layers`` equal bins, ``layer = min(floor(s n_layers), n_layers - 1)``.

    Parameters
    ----------
    u, v : array_like
        Initial block-frame coordinates of the particles (m).
    broken : array_like of bool
        ``bond_broken``, shape ``(n_bonds,)`` or ``(n_snapshots, n_bonds)``.
    bond_i, bond_j : array_like of int
        The initial bond list.
    length, height : float
        Block length (along ``u``) and height (along ``v``) (m), ``> 0``.
    n_layers : int, optional
        Number of layers (default 6, Zhao et al. 2018).

    Returns
    -------
    SubdomainDamage

    Examples
    --------
    Four bonds centred in the quadrants of a 2 m × 1 m block (bottom front, bottom rear, top
    front, top rear), in 3 layers; the bottom-front bond is broken:

    >>> u = [0.25, 0.75, 1.25, 1.75, 0.25, 0.75, 1.25, 1.75]
    >>> v = [0.25, 0.25, 0.25, 0.25, 0.75, 0.75, 0.75, 0.75]
    >>> d = damage_by_subdomain(u, v, [True, False, False, False], [0, 2, 4, 6], [1, 3, 5, 7],
    ...                         2.0, 1.0, n_layers=3)
    >>> d.layer_of_bond.tolist(), d.n_bonds.tolist(), d.damage.tolist()
    ([0, 1, 1, 2], [1, 2, 1], [1.0, 0.0, 0.0])
    """
    ua = _finite("u", _vector("u", u), units="m")
    n = ua.size
    va = _finite("v", _vector("v", v, n), units="m")
    bi, bj = _bonds(bond_i, bond_j, n)
    b = np.asarray(broken, dtype=bool)
    if b.ndim not in (1, 2) or b.shape[-1] != bi.size:
        raise ValueError(f"broken must have shape (n_bonds,) or (n_snapshots, n_bonds) with "
                         f"n_bonds = {bi.size}; got {b.shape}")
    L = _positive("length", length, "m")
    H = _positive("height", height, "m")
    if isinstance(n_layers, bool) or int(n_layers) != n_layers or n_layers < 1:
        raise ValueError(f"n_layers must be an integer >= 1; got {n_layers!r}")
    k = int(n_layers)
    s = 0.5 * (0.5 * (ua[bi] + ua[bj]) / L + 0.5 * (va[bi] + va[bj]) / H)
    layer = np.minimum(np.floor(np.clip(s, 0.0, 1.0) * k), k - 1).astype(np.int64)
    n_b = np.bincount(layer, minlength=k).astype(np.int64)
    if b.ndim == 1:
        n_br = np.bincount(layer, weights=b, minlength=k).astype(np.int64)
    else:
        onehot = np.zeros((bi.size, k))
        onehot[np.arange(bi.size), layer] = 1.0
        n_br = np.rint(b.astype(float) @ onehot).astype(np.int64)
    with np.errstate(invalid="ignore", divide="ignore"):
        dmg = np.where(n_b > 0, n_br / np.maximum(n_b, 1), np.nan)
    return SubdomainDamage(layer_of_bond=layer, n_bonds=n_b, n_broken=n_br, damage=dmg)


# ---------------------------------------------------------------------------- runouts
@dataclass(frozen=True)
class Runout:
    """Runouts (m, from the kink) and mobility of a deposit (see :func:`runouts`)."""

    L_s: float
    L95: float
    L_c: float
    H_over_L: float | None
    travel_angle_deg: float | None
    travel: float | None
    L_s_from_fragments: bool

    def as_dict(self) -> dict[str, Any]:
        """The fields as a ``dict``."""
        return asdict(self)


def _weighted_quantile(x: np.ndarray, w: np.ndarray, q: float) -> float:
    """Smallest ``x_k`` whose cumulative weight fraction (ascending x) reaches ``q``."""
    order = np.argsort(x, kind="stable")
    cw = np.cumsum(w[order])
    k = int(np.searchsorted(cw, q * cw[-1] * (1.0 - 1e-12), side="left"))
    return float(x[order][min(k, x.size - 1)])


def runouts(
    x: ArrayLike,
    radius: ArrayLike,
    mass: ArrayLike,
    fragment_labels: ArrayLike | None = None,
    *,
    kink_x: float = 0.0,
    height: float | None = None,
    release_x: float | None = None,
    fraction: float = 0.95,
) -> Runout:
    """Runout distances of a deposit from the kink, and the mobility ``H/L``.

    Definitions (ours where the papers leave them open):

    * ``L_s`` — most distal fragment: ``max(x_i + r_i) - kink_x`` over the particles of
      fragments (``fragment_labels >= 0``, i.e. components of >= 10 bonded particles); over all
      particles when no label is given or no particle is in a fragment (``L_s_from_fragments``
      says which).  The leading *edge* ``x + r`` is used, not the centre.
    * ``L95`` — ``x`` reached by the front of ``fraction`` (95 %) of the mass: the smallest
      particle-centre ``x`` below which (inclusive) at least 95 % of the mass lies, minus
      ``kink_x``.
    * ``L_c`` — mass-centre ``Σ m x / Σ m - kink_x``.
    * ``H_over_L`` — ``height / travel`` (:func:`boost.mobility_ratio`) with ``travel = (L_c +
      kink_x) - release_x``, the horizontal travel of the mass centre from its release position
      ``release_x`` (absolute ``x`` of the initial mass centre, e.g. of the first snapshot), and
      ``height`` the drop height ``H`` given by the scene (e.g. the mass centre's fall height);
      ``travel_angle_deg = atan(H/L)`` (:func:`boost.fahrboschung_deg`).  None when ``height``
      is not given.

    Parameters
    ----------
    x : array_like
        Particle-centre abscissae (m), lab frame (the kink at ``kink_x``).
    radius : array_like
        Disk radii (m).
    mass : array_like
        Particle masses ``>= 0`` (kg), not all zero.
    fragment_labels : array_like of int, optional
        :attr:`FragmentTable.labels` (``-1`` = debris).
    kink_x : float, optional
        Abscissa of the kink (m), default 0.
    height : float, optional
        Drop height ``H >= 0`` (m) for the mobility.
    release_x : float, optional
        Initial mass-centre abscissa (m); required with ``height``.
    fraction : float, optional
        Mass fraction for ``L95`` (default 0.95).

    Returns
    -------
    Runout
        ``L_s``, ``L95``, ``L_c`` (m), ``H_over_L``, ``travel_angle_deg``, ``travel`` (m).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.arange(100.0)          # 100 equal disks at x = 0..99 m
    >>> r = runouts(x, np.full(100, 0.5), np.ones(100), height=10.0, release_x=-50.5)
    >>> r.L_s, r.L95, r.L_c, r.H_over_L, r.travel
    (99.5, 94.0, 49.5, 0.1, 100.0)
    """
    xa = _finite("x", _vector("x", x), units="m")
    n = xa.size
    if n == 0:
        raise ValueError("x must hold at least one particle")
    r = _finite("radius", _vector("radius", radius, n), lower=0.0, units="m")
    m = _finite("mass", _vector("mass", mass, n), lower=0.0, units="kg")
    mt = float(m.sum())
    if not mt > 0:
        raise ValueError("mass must not be all zero (kg)")
    fr = float(fraction)
    if not 0.0 < fr <= 1.0:
        raise ValueError(f"fraction must be in (0, 1]; got {fraction!r}")
    k0 = float(kink_x)
    if fragment_labels is None:
        in_frag = np.zeros(n, bool)
    else:
        in_frag = _vector("fragment_labels", fragment_labels, n, dtype=np.int64) >= 0
    from_frag = bool(in_frag.any())
    front = (xa + r)[in_frag] if from_frag else xa + r
    L_s = float(front.max()) - k0
    L95 = _weighted_quantile(xa, m, fr) - k0
    xc = float(np.dot(m, xa) / mt)
    L_c = xc - k0
    hl = angle = travel = None
    if height is not None:
        if release_x is None:
            raise ValueError("release_x (initial mass-centre x, m) is needed with height")
        travel = xc - float(release_x)
        if not travel > 0:
            raise ValueError(f"release_x must lie behind the final mass centre x = {xc:g} m "
                             f"(travel > 0); got {release_x!r}")
        hl = float(boost.mobility_ratio(height, travel))
        angle = float(boost.fahrboschung_deg(height, travel))
    return Runout(L_s=L_s, L95=L95, L_c=L_c, H_over_L=hl, travel_angle_deg=angle, travel=travel,
                  L_s_from_fragments=from_frag)


# ---------------------------------------------------------------------------- impact
def impact_strain_rate(v_vertical: ArrayLike, block_length: ArrayLike) -> float | np.ndarray:
    """Impact strain rate ``|v_v| / l`` (s⁻¹; MODEL.md §7, Zhao et al. 2017).

    Parameters
    ----------
    v_vertical : array_like
        Vertical impact speed ``v_v`` (m/s), e.g. ``sqrt(2 g H) sin β``; its sign is ignored.
    block_length : array_like
        Block length ``l > 0`` along the slope (m).

    Returns
    -------
    float or ndarray
        Strain rate (1/s).

    Examples
    --------
    >>> import math
    >>> v_v = math.sqrt(2 * 1962.0 * 0.425) * math.sin(math.radians(70.0))
    >>> round(impact_strain_rate(v_v, 0.095))   # Zhao 2017 quote 275-428 1/s for 40-90 deg
    404
    """
    v = np.abs(np.asarray(v_vertical, dtype=float))
    _finite("v_vertical", v, units="m/s")
    ell = np.asarray(block_length, dtype=float)
    _finite("block_length", ell, lower=0.0, strict=True, units="m")
    return _out(v / ell)


def fracture_stress(
    vertical_force: ArrayLike, area: ArrayLike, slope_deg: ArrayLike
) -> float | np.ndarray:
    """Fracture stress ``F_v / (A / sin β)`` (Pa; MODEL.md §7, Zhao et al. 2017).

    Parameters
    ----------
    vertical_force : array_like
        Vertical force on the block at impact ``F_v`` (N), e.g. the peak of the series
        ``terrain_fy``; its sign is ignored.
    area : array_like
        Area ``A > 0`` of the contact face (m²).  In 2D, ``A = l T``: the block length ``l``
        along the slope times the disk thickness ``T`` (``Result.scene["scene"]["thickness"]``).
    slope_deg : array_like
        Slope angle β in (0, 90] (degrees).

    Returns
    -------
    float or ndarray
        ``|F_v| sin β / A`` (Pa).

    Examples
    --------
    >>> round(fracture_stress(1.0e6, 0.095 * 0.01, 90.0) / 1e6, 3)   # MPa
    1052.632
    """
    F = np.abs(np.asarray(vertical_force, dtype=float))
    _finite("vertical_force", F, units="N")
    A = np.asarray(area, dtype=float)
    _finite("area", A, lower=0.0, strict=True, units="m^2")
    b = np.asarray(slope_deg, dtype=float)
    if not np.all(np.isfinite(b) & (b > 0) & (b <= 90)):
        raise ValueError(f"slope_deg must be in (0, 90] (degrees); got {slope_deg!r}")
    return _out(F * np.sin(np.radians(b)) / A)


# ---------------------------------------------------------------------------- force front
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


# ---------------------------------------------------------------------------- sub-blocks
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
    front); ``max_distance`` keeps only the disks within that distance (m).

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
