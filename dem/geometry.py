"""Geometry generators: terrain polylines and particle sets.

Conventions (docs/model.md#geometry): SI units; the kink is at the origin; the slope rises to
the upper left at ``slope_deg`` above the horizontal, direction t = (−cos β, sin β),
outward normal n = (sin β, cos β); the floor runs along +x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dem.effects.base import SceneError


# ---------------------------------------------------------------------------------
# terrain
@dataclass
class TerrainPart:
    """One polyline of the terrain with a tag and optional material overrides.

    ``points`` is an (n, 2) array of vertices (m); ``tag`` is "slope", "floor" or
    "other"; ``material`` may hold ``stiffness``, ``restitution``, ``friction``.
    """

    name: str
    points: np.ndarray
    tag: str = "other"
    material: dict[str, float] = field(default_factory=dict)


def kink_terrain(slope_deg: float, slope_length: float, floor_length: float,
                 arc_radius: float = 0.0, arc_segments: int = 16) -> list[TerrainPart]:
    """Slope of angle ``slope_deg`` meeting a horizontal floor at the origin.

    With ``arc_radius`` > 0 the corner is replaced by a circular arc tangent to
    both (a part "arc", a chain of ``arc_segments`` segments tagged "other") — the Lin
    et al. (2022) curved transition; the floor starts where the arc ends.

    Examples
    --------
    >>> parts = kink_terrain(60.0, 10.0, 20.0)
    >>> [p.name for p in parts], parts[1].points.tolist()
    (['slope', 'floor'], [[0.0, 0.0], [20.0, 0.0]])
    """
    b = math.radians(slope_deg)
    top = np.array([-slope_length * math.cos(b), slope_length * math.sin(b)])
    if arc_radius <= 0.0:
        slope = np.array([top, [0.0, 0.0]])
        floor = np.array([[0.0, 0.0], [floor_length, 0.0]])
        return [TerrainPart("slope", slope, "slope"), TerrainPart("floor", floor, "floor")]
    # tangent points at distance a = R tan(β/2) from the corner
    a = arc_radius * math.tan(b / 2.0)
    if a >= slope_length or a >= floor_length:
        raise SceneError(
            f"terrain.arc_radius = {arc_radius}: the arc does not fit (tangent length {a:g} m "
            f"must be below slope_length and floor_length)"
        )
    p_slope = np.array([-a * math.cos(b), a * math.sin(b)])
    centre = np.array([a, arc_radius])
    # arc from angle (-pi/2 - b) to -pi/2 around the centre
    ang = np.linspace(-math.pi / 2 - b, -math.pi / 2, arc_segments + 1)
    arc = centre + arc_radius * np.column_stack([np.cos(ang), np.sin(ang)])
    arc[0] = p_slope
    arc[-1] = [a, 0.0]
    slope = np.array([top, p_slope])
    floor = np.array([[a, 0.0], [floor_length, 0.0]])
    return [TerrainPart("slope", slope, "slope"), TerrainPart("arc", arc, "other"),
            TerrainPart("floor", floor, "floor")]


# ---------------------------------------------------------------------------------
# particles
@dataclass
class Particles:
    """Arrays of a particle set (SI)."""

    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    omega: np.ndarray
    density: np.ndarray
    mobile: np.ndarray
    group: np.ndarray
    bondable: np.ndarray

    @property
    def n(self) -> int:
        return int(self.x.shape[0])

    @staticmethod
    def concat(sets: list[Particles]) -> Particles:
        if not sets:
            z = np.zeros(0)
            return Particles(z, z, z, z, z, z, z, np.zeros(0, bool), np.zeros(0, np.int64),
                             np.zeros(0, bool))
        return Particles(*[np.concatenate([getattr(s, f) for s in sets]) for f in
                           ("x", "y", "radius", "vx", "vy", "omega", "density", "mobile",
                            "group", "bondable")])


def hex_lattice_block(n_particles: int, radius: float, aspect: float,
                      polydispersity: float, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """A hex-packed rectangular block in its own frame (rows along +u, stacked along +v).

    Returns (u, v, r) with u ∈ [0, length], v ∈ [0, thickness] measured from the
    block's bottom-front corner; the bottom row touches v = 0 and the front disk
    touches u = 0.  ``aspect`` is length/thickness.  With ``polydispersity`` p > 0
    radii are drawn uniformly in [r(1 − p), r] on the lattice of the largest
    radius, so that the packing never overlaps.

    Examples
    --------
    >>> u, v, r = hex_lattice_block(10, 1.0, 2.0, 0.0, np.random.default_rng(0))
    >>> len(u), float(v.min()), float(u.min())
    (10, 1.0, 1.0)
    """
    row_h = math.sqrt(3.0) * radius
    # choose rows so that length/thickness ~ aspect: n ≈ cols*rows, cols*2r ≈ aspect*rows*row_h
    rows = max(1, int(round(math.sqrt(n_particles * 2.0 * radius / (aspect * row_h)))))
    cols = int(math.ceil(n_particles / rows))
    u, v = [], []
    for jrow in range(rows):
        shift = radius if jrow % 2 else 0.0
        for icol in range(cols):
            if len(u) == n_particles:
                break
            u.append(radius + shift + 2.0 * radius * icol)
            v.append(radius + row_h * jrow)
    r = np.full(len(u), radius)
    if polydispersity > 0.0:
        r = radius * (1.0 - polydispersity * rng.random(len(u)))
    return np.array(u), np.array(v), r


def place_on_slope(u: np.ndarray, v: np.ndarray, r: np.ndarray, slope_deg: float,
                   front_distance: float, gap: float) -> tuple[np.ndarray, np.ndarray]:
    """Map block coordinates onto the slope of a kink terrain.

    ``u`` runs up the slope from the block front, which sits ``front_distance`` (m,
    along the slope) above the kink; ``v`` runs along the outward normal; ``gap``
    lifts the whole block off the slope (m).

    Examples
    --------
    >>> x, y = place_on_slope(np.array([1.0]), np.array([1.0]), np.array([1.0]), 90.0, 5.0, 0.0)
    >>> round(float(x[0]), 12), round(float(y[0]), 12)
    (1.0, 6.0)
    """
    b = math.radians(slope_deg)
    tx, ty = -math.cos(b), math.sin(b)
    nx, ny = math.sin(b), math.cos(b)
    s = front_distance + u
    x = s * tx + (v + gap) * nx
    y = s * ty + (v + gap) * ny
    return x, y


def burst_at_kink(n_particles: int, radius: float, slope_deg: float, speed: float,
                  base_velocity: tuple[float, float], directions: str,
                  rng: np.random.Generator, placement: str = "corner") -> tuple[np.ndarray, ...]:
    """Disks released at the kink with isotropic velocities of ``speed`` plus a base.

    Direction γ_k is ``2π(k + ½)/n`` ("even") or uniform random ("random").
    ``placement``:

    * ``"corner"`` — every disk starts where it touches both the slope and the floor
      (the physical burst at the kink; a disk moving into the corner meets both);
    * ``"sectors"`` — the idealisation of the SI's sector construction: a disk whose
      lab velocity points into [0, 3π/2) starts touching the slope two radii above the
      kink (so it meets the slope only), one pointing into [3π/2, 2π) starts on the
      floor two radii past the kink (so it meets the floor only).

    Examples
    --------
    >>> x, y, vx, vy = burst_at_kink(4, 0.1, 90.0, 1.0, (0.0, 0.0), "even", np.random.default_rng(0))
    >>> round(float(x[0]), 12), round(float(y[0]), 12)
    (0.1, 0.1)
    """
    b = math.radians(slope_deg)
    if directions == "even":
        g = 2.0 * math.pi * (np.arange(n_particles) + 0.5) / n_particles
    else:
        g = rng.uniform(0.0, 2.0 * math.pi, n_particles)
    vx = base_velocity[0] + speed * np.cos(g)
    vy = base_velocity[1] + speed * np.sin(g)
    if placement == "corner":
        # centre on the bisector of the free wedge (interior angle pi - b), r from both
        half = (math.pi - b) / 2.0
        d = radius / math.sin(half)
        x = np.full(n_particles, d * math.cos(half))
        y = np.full(n_particles, d * math.sin(half))
        return x, y, vx, vy
    # "sectors": by the direction of the lab velocity
    lab = np.mod(np.arctan2(vy, vx), 2.0 * math.pi)
    on_floor = lab >= 1.5 * math.pi
    s0 = 2.0 * radius
    sx = -s0 * math.cos(b) + radius * math.sin(b)
    sy = s0 * math.sin(b) + radius * math.cos(b)
    x = np.where(on_floor, 2.0 * radius, sx)
    y = np.where(on_floor, radius, sy)
    return x, y, vx, vy


def lammps_bench_block(n_target: int) -> tuple[np.ndarray, np.ndarray, dict[str, float]]:
    """The particles and geometry of ``shared/bench/lammps/in.kink2d``, computed in numpy.

    Reproduces the input's variables (hex lattice of spacing a = 0.9999 with rows
    parallel to a 30° incline, block between two planes, x and y cuts) and returns
    positions in rockboost's frame (kink at x = 0) plus the geometry: the incline's
    top end ``x_left`` (LAMMPS x = 0), the right side wall ``x_right`` and the
    incline height ``h0`` at ``x_left``.

    Examples
    --------
    >>> x, y, g = lammps_bench_block(1000)
    >>> len(x) > 900, round(g["slope_deg"], 6)
    (True, 30.0)
    """
    th = math.radians(30.0)
    a = 0.9999
    hrow = a * math.sqrt(3.0) / 2.0
    nx, ny = math.sin(th), math.cos(th)
    L = math.sqrt(0.866 * n_target)
    j0 = math.ceil(((L + 1.0) * nx + 0.5001) / hrow)
    c = j0 * hrow - 0.5001
    xk = c / nx
    h0 = c / ny
    W = xk + 2.0 * L
    H = h0 + L + 2.0
    T = L * ny
    cb = c + 0.5
    ct = c + 0.5001 + T
    a1 = a * np.array([0.8660254037844386, -0.5])
    a2 = a * np.array([0.8660254037844386, 0.5])
    # lattice points p = i a1 + j a2 covering the block's bounding box [0, xk] x [0, H]:
    # (i, j) ranges from the inverse map of the box corners, then row by row
    inv = np.linalg.inv(np.column_stack([a1, a2]))
    corners = inv @ np.array([[0.0, xk, 0.0, xk], [0.0, 0.0, H, H]])
    i_lo, i_hi = int(math.floor(corners[0].min())) - 1, int(math.ceil(corners[0].max())) + 1
    j_lo, j_hi = int(math.floor(corners[1].min())) - 1, int(math.ceil(corners[1].max())) + 1
    ii = np.arange(i_lo, i_hi + 1)
    xs, ys = [], []
    for j in range(j_lo, j_hi + 1):
        px = ii * a1[0] + j * a2[0]
        py = ii * a1[1] + j * a2[1]
        proj = nx * px + ny * py
        keep = (proj >= cb) & (proj <= ct) & (px >= 0.5001) & (px <= xk) & (py >= 0.5001) & (py <= H)
        xs.append(px[keep])
        ys.append(py[keep])
    px, py = np.concatenate(xs), np.concatenate(ys)
    order = np.lexsort((px, py))
    px, py = px[order] - xk, py[order]
    geo = {"slope_deg": 30.0, "x_left": -xk, "x_right": W - xk, "h0": h0, "height": H,
           "spacing": a}
    return px, py, geo
