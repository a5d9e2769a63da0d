"""Granular temperature and solid fraction of a disk assembly (Tangjia 2020).

Definitions: docs/model.md#granular-temperature.

Granular temperature
--------------------
For every disk i the *neighbourhood* is the set of disks whose centres lie within a circle of
diameter ``neighbourhood`` × d₅₀ (default 5 d₅₀, i.e. radius 2.5 d₅₀) about its centre, i itself
included; d₅₀ is the median disk **diameter**.  The fluctuations are

* translational: v_i' = v_i − v_ref(x_i), T_v,i = ½ |v_i'|² (m²/s², i.e. J/kg);
* rotational: ω_i' = ω_i − ω̄, T_R,i = ω_i'² (1/s²), ω̄ the mean spin of the neighbourhood
  weighted by the disks' moments of inertia ½ m r².

The reference velocity v_ref (``reference``):

``"rigid"`` (default)
    the least-squares **local rigid-body motion** of the neighbourhood, mass-weighted:
    v_ref(x) = V + Ω ẑ × (x − x_c) with x_c, V the neighbourhood's centre of mass and its
    velocity and Ω = Σ m_j (r_j × v_j) / Σ m_j |r_j|² (r_j = x_j − x_c; V and Ω decouple
    because Σ m_j r_j = 0).  A rigidly translating **or rotating** assembly then has
    T_v = T_R = 0 exactly.
``"mean"``
    the mass-weighted mean velocity V of the neighbourhood — the literal reading of
    "fluctuation about the mean of the neighbours".  For a rigid rotation at Ω this leaves
    v_i' = Ω ẑ × (x_i − x_c), which is zero only where a disk sits at its neighbourhood's
    centre of mass (in the bulk of a uniform packing roughly, never at a free edge): the
    mean-flow shear is counted as temperature.  That is why ``"rigid"`` is the default.

Neither removes the *strain* part of a mean velocity gradient (a local affine fit would);
in a shear flow part of T_v is the mean shear across the neighbourhood.

Finite neighbourhoods bias the fluctuation low: for a white-noise velocity field of
variance σ² per component the expected |v_i'|² is c_i · 2σ², c_i < 1, because the reference
is estimated from the same few disks (for the plain mean c_i = 1 − 2w_i + Σ w_j², w = m/M).
With ``unbiased=True`` (default) T_v,i and T_R,i are divided by their c_i (a Bessel-type
correction computed exactly from the weights and positions), so that the temperature of a
random velocity field equals its variance; a disk whose neighbourhood cannot measure a
fluctuation (c_i ≈ 0: alone, or two disks for the rigid fit) gets T = 0.  ``unbiased=False``
returns the raw fluctuations.

Solid fraction
--------------
:func:`solid_fraction_field` gives the area fraction covered by disks in the cells of a
regular grid, by **point sampling**: each cell is divided into ``samples`` × ``samples``
sub-cells with one sample point each, placed at a deterministic low-discrepancy offset (so the
points do not alias with a lattice of disks), and the fraction of points inside any disk is
reported (overlaps counted once; the default spacing r_min / 5 gives errors of ~1 % on a
cell of a few disk diameters), or by the **centre rule**
(``method="centre"``): the whole area π r² of a disk is given to the cell holding its centre
(cheap; a fraction can exceed 1 in a cell smaller than a few disks).

Examples
--------
>>> import numpy as np
>>> x, y = np.meshgrid(np.arange(10.0), np.arange(10.0))
>>> x, y = x.ravel(), y.ravel()
>>> r = np.full(x.size, 0.5)
>>> gt = granular_temperature(x, y, np.full(x.size, 3.0), np.zeros(x.size), np.zeros(x.size), r)
>>> bool(gt.mean_T_v < 1e-20), float(gt.mean_T_R)
(True, 0.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

__all__ = [
    "GranularTemperature",
    "SolidFractionField",
    "granular_temperature",
    "solid_fraction_field",
]


def _vec(name: str, a: ArrayLike, n: int | None = None) -> NDArray[np.float64]:
    out = np.asarray(a, dtype=float)
    if out.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array; got shape {out.shape}")
    if n is not None and out.size != n:
        raise ValueError(f"{name} must have length {n} (one per disk); got {out.size}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name} has non-finite values")
    return out


def _positive(name: str, v: float, unit: str) -> float:
    v = float(v)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} = {v!r} {unit}: must be finite and > 0 (valid range (0, inf))")
    return v


@dataclass(frozen=True)
class GranularTemperature:
    """Per-disk granular temperatures and their mass-weighted means.

    Attributes
    ----------
    T_v : ndarray
        Translational temperature ½|v'|² of every disk (m²/s²).
    T_R : ndarray
        Rotational temperature ω'² of every disk (1/s²).
    n_neighbours : ndarray of int
        Disks in each neighbourhood (the disk itself included).
    mean_T_v, mean_T_R : float
        Mass-weighted means Σ m T / Σ m (m²/s², 1/s²).
    d50 : float
        Median diameter used (m).
    radius : float
        Neighbourhood radius ``neighbourhood`` × d50 / 2 (m).
    reference : str
        ``"rigid"`` or ``"mean"`` (see the module docstring).
    """

    T_v: NDArray[np.float64]
    T_R: NDArray[np.float64]
    n_neighbours: NDArray[np.int64]
    mean_T_v: float
    mean_T_R: float
    d50: float
    radius: float
    reference: str


def granular_temperature(
    x: ArrayLike,
    y: ArrayLike,
    vx: ArrayLike,
    vy: ArrayLike,
    omega: ArrayLike,
    radius: ArrayLike,
    d50: float | None = None,
    neighbourhood: float = 5.0,
    *,
    mass: ArrayLike | None = None,
    reference: Literal["rigid", "mean"] = "rigid",
    unbiased: bool = True,
) -> GranularTemperature:
    """Translational and rotational granular temperature (see the module docstring).

    Parameters
    ----------
    x, y : array_like
        Disk centres (m).
    vx, vy : array_like
        Disk velocities (m/s).
    omega : array_like
        Disk angular velocities (rad/s).
    radius : array_like
        Disk radii (m, > 0).
    d50 : float, optional
        Median disk diameter (m); default ``2 × median(radius)``.
    neighbourhood : float, optional
        Neighbourhood **diameter** in units of d50 (default 5: the Tangjia study's 2r = 5 d₅₀).
    mass : array_like, optional
        Disk masses (kg); default ∝ r² (equal density and thickness).
    reference : {"rigid", "mean"}, optional
        Reference velocity: local rigid-body fit (default) or plain mean.
    unbiased : bool, optional
        Divide by the expected retained fraction of a white-noise variance (default True).

    Returns
    -------
    GranularTemperature

    Raises
    ------
    ValueError
        Arrays of unequal length or with non-finite values, a radius ≤ 0, ``d50`` or
        ``neighbourhood`` ≤ 0, an unknown ``reference``.

    Examples
    --------
    A rigid rotation at 2 rad/s has no temperature about the local rigid-body fit:

    >>> import numpy as np
    >>> g = np.arange(-5.0, 6.0)
    >>> x, y = (a.ravel() for a in np.meshgrid(g, g))
    >>> w = 2.0
    >>> gt = granular_temperature(x, y, -w * y, w * x, np.full(x.size, w), np.full(x.size, 0.5))
    >>> bool(gt.T_v.max() < 1e-20), bool(gt.T_R.max() < 1e-20)
    (True, True)
    """
    x = _vec("x", x)
    n = x.size
    y, vx, vy, w, r = (_vec(k, a, n) for k, a in (("y", y), ("vx", vx), ("vy", vy),
                                                     ("omega", omega), ("radius", radius)))
    if n and r.min() <= 0:
        raise ValueError(f"radius must be > 0 (m); got min {r.min()!r}")
    m = r**2 if mass is None else _vec("mass", mass, n)
    if n and m.min() <= 0:
        raise ValueError(f"mass must be > 0 (kg); got min {m.min()!r}")
    if reference not in ("rigid", "mean"):
        raise ValueError(f"reference = {reference!r}: valid values: rigid, mean")
    nb = _positive("neighbourhood", neighbourhood, "x d50")
    if n == 0:
        z = np.zeros(0)
        return GranularTemperature(z, z, np.zeros(0, np.int64), 0.0, 0.0, float("nan"),
                                   float("nan"), reference)
    d = 2.0 * float(np.median(r)) if d50 is None else _positive("d50", d50, "m")
    rad = 0.5 * nb * d

    # neighbour lists as flat (owner, member) pairs, the disk itself included
    tree = cKDTree(np.column_stack([x, y]))
    lists = tree.query_ball_point(np.column_stack([x, y]), rad)
    cnt = np.fromiter((len(a) for a in lists), dtype=np.int64, count=n)
    own = np.repeat(np.arange(n), cnt)
    mem = np.fromiter((j for a in lists for j in a), dtype=np.int64, count=int(cnt.sum()))

    def per(v: np.ndarray) -> np.ndarray:
        return np.bincount(own, weights=v, minlength=n)

    mm = m[mem]
    msum = per(mm)
    wgt = mm / msum[own]                      # w_j within the owner's neighbourhood
    xc, yc = per(mm * x[mem]) / msum, per(mm * y[mem]) / msum
    vxc, vyc = per(mm * vx[mem]) / msum, per(mm * vy[mem]) / msum
    fx, fy = vxc.copy(), vyc.copy()           # reference velocity at the owner
    self_w = np.where(mem == own, wgt, 0.0)   # w_i of the owner itself
    wi = per(self_w)
    sum_w2 = per(wgt**2)
    if reference == "rigid":
        rx, ry = x[mem] - xc[own], y[mem] - yc[own]
        jm = per(mm * (rx**2 + ry**2))
        lm = per(mm * (rx * vy[mem] - ry * vx[mem]))
        has = jm > 0
        om = np.where(has, lm / np.where(has, jm, 1.0), 0.0)
        px, py = x - xc, y - yc               # owner's offset from its neighbourhood centre
        fx = fx - om * py
        fy = fy + om * px
    dvx, dvy = vx - fx, vy - fy
    tv = 0.5 * (dvx**2 + dvy**2)

    mi = 0.5 * m * r**2
    ii = mi[mem]
    isum = per(ii)
    wr = ii / isum[own]
    wbar = per(ii * w[mem]) / isum
    tr = (w - wbar) ** 2

    if unbiased:
        # expected retained fraction c_i of a white-noise variance (see module docstring)
        c_r = 1.0 - 2.0 * per(np.where(mem == own, wr, 0.0)) + per(wr**2)
        if reference == "mean":
            c_v = 1.0 - 2.0 * wi + sum_w2
        else:
            # fitted_i = sum_j A_ij v_j, A_ij = w_j I + (m_j / J) [[py*ry, -py*rx],
            # [-px*ry, px*rx]] (owner offset p, member offset r); c_i = ½ Σ_j ||δ_ij I − A_ij||²
            jj = np.where(has, jm, 1.0)[own]
            k = np.where(has[own], mm / jj, 0.0)
            pxo, pyo = px[own], py[own]
            axx = wgt + k * pyo * ry
            axy = -k * pyo * rx
            ayx = -k * pxo * ry
            ayy = wgt + k * pxo * rx
            delta = (mem == own).astype(float)
            c_v = 0.5 * per((delta - axx) ** 2 + axy**2 + ayx**2 + (delta - ayy) ** 2)
        tiny = 1e-9
        tv = np.where(c_v > tiny, tv / np.where(c_v > tiny, c_v, 1.0), 0.0)
        tr = np.where(c_r > tiny, tr / np.where(c_r > tiny, c_r, 1.0), 0.0)
    mt = float(m.sum())
    return GranularTemperature(T_v=tv, T_R=tr, n_neighbours=cnt,
                               mean_T_v=float(np.sum(m * tv) / mt),
                               mean_T_R=float(np.sum(m * tr) / mt), d50=d, radius=rad,
                               reference=reference)


_R2 = (0.7548776662466927, 0.5698402909980532)  # 1/g, 1/g², g the plastic number


def _jitter(i: np.ndarray, j: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Deterministic low-discrepancy offsets in [0, 1) of the sample point of sub-cell (i, j)
    (R2 sequence in i and j): a regular lattice of points would alias with a lattice of disks."""
    u = np.mod(0.5 + _R2[0] * i + _R2[1] * j, 1.0)
    v = np.mod(0.5 + _R2[1] * i + _R2[0] * j, 1.0)
    return u, v


@dataclass(frozen=True)
class SolidFractionField:
    """Area fraction of disks per cell of a regular grid.

    Attributes
    ----------
    x_edges, y_edges : ndarray
        Cell edges (m); ``fraction[k, l]`` is the cell [y_edges[k], y_edges[k+1]] ×
        [x_edges[l], x_edges[l+1]].
    fraction : ndarray, shape (ny, nx)
        Solid (area) fraction, dimensionless.
    cell : float
        Cell size (m).
    method : str
        ``"sample"`` or ``"centre"``.
    """

    x_edges: NDArray[np.float64]
    y_edges: NDArray[np.float64]
    fraction: NDArray[np.float64]
    cell: float
    method: str

    def at(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """Solid fraction of the cell containing each point (0 outside the grid).

        Examples
        --------
        >>> import math
        >>> f = solid_fraction_field([0.5], [0.5], [0.5], 1.0, bounds=(0.0, 1.0, 0.0, 1.0))
        >>> bool(abs(f.at([0.5], [0.5])[0] - math.pi / 4) < 0.02), float(f.at([3.0], [0.5])[0])
        (True, 0.0)
        """
        xa, ya = np.asarray(x, float), np.asarray(y, float)
        ix = np.floor((xa - self.x_edges[0]) / self.cell).astype(np.int64)
        iy = np.floor((ya - self.y_edges[0]) / self.cell).astype(np.int64)
        ny, nx = self.fraction.shape
        ok = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
        out = np.zeros(xa.shape)
        out[ok] = self.fraction[iy[ok], ix[ok]]
        return out


def solid_fraction_field(
    x: ArrayLike,
    y: ArrayLike,
    radius: ArrayLike,
    cell: float,
    *,
    bounds: tuple[float, float, float, float] | None = None,
    method: Literal["sample", "centre"] = "sample",
    samples: int | None = None,
) -> SolidFractionField:
    """Solid (area) fraction of disks on a grid of square cells of side ``cell``.

    Parameters
    ----------
    x, y, radius : array_like
        Disk centres and radii (m).
    cell : float
        Cell side (m, > 0).
    bounds : (xmin, xmax, ymin, ymax), optional
        Grid extent (m); default: the disks' bounding box snapped outward to multiples of
        ``cell``.
    method : {"sample", "centre"}, optional
        Point sampling (default) or the centre rule (see the module docstring).
    samples : int, optional
        Sample points per cell side for ``"sample"`` (≥ 1).  Default: the smallest number
        that makes the spacing ``cell / samples`` at most r_min / 5 (r_min the smallest
        radius), so that a disk holds ≳ 75 points; a spacing comparable to the radii gives
        large errors (a sample lattice commensurate with a disk lattice, worst of all).

    Returns
    -------
    SolidFractionField

    Raises
    ------
    ValueError
        Bad arrays, ``cell`` ≤ 0, ``samples`` < 1, empty ``bounds``, unknown ``method``.

    Examples
    --------
    A square lattice of touching unit-diameter disks covers π/4 ≈ 0.785 of the plane:

    >>> import numpy as np
    >>> g = np.arange(0.5, 20.0) + 0.0123
    >>> x, y = (a.ravel() for a in np.meshgrid(g, g))
    >>> f = solid_fraction_field(x, y, np.full(x.size, 0.5), 4.0, bounds=(0, 20, 0, 20))
    >>> f.fraction.shape, bool(abs(f.fraction.mean() - np.pi / 4) < 0.01)
    ((5, 5), True)
    >>> c = solid_fraction_field(x, y, np.full(x.size, 0.5), 4.0, bounds=(0, 20, 0, 20),
    ...                          method="centre")
    >>> round(float(c.fraction.mean()), 4)
    0.7854
    """
    x = _vec("x", x)
    n = x.size
    y, r = _vec("y", y, n), _vec("radius", radius, n)
    if n and r.min() <= 0:
        raise ValueError(f"radius must be > 0 (m); got min {r.min()!r}")
    h = _positive("cell", cell, "m")
    if method not in ("sample", "centre"):
        raise ValueError(f"method = {method!r}: valid values: sample, centre")
    if samples is not None and (isinstance(samples, bool)
                                or not isinstance(samples, int | np.integer) or samples < 1):
        raise ValueError(f"samples = {samples!r}: expected an integer >= 1 (or None)")
    if bounds is None:
        if n == 0:
            raise ValueError("no disks and no bounds: give bounds=(xmin, xmax, ymin, ymax) in m")
        x0 = math.floor(float((x - r).min()) / h) * h
        y0 = math.floor(float((y - r).min()) / h) * h
        x1 = math.ceil(float((x + r).max()) / h) * h
        y1 = math.ceil(float((y + r).max()) / h) * h
    else:
        x0, x1, y0, y1 = (float(b) for b in bounds)
        if not (x1 > x0 and y1 > y0):
            raise ValueError(f"bounds = {bounds!r}: need xmin < xmax and ymin < ymax (m)")
    nx = max(1, int(math.ceil((x1 - x0) / h - 1e-9)))
    ny = max(1, int(math.ceil((y1 - y0) / h - 1e-9)))
    xe, ye = x0 + h * np.arange(nx + 1), y0 + h * np.arange(ny + 1)
    frac = np.zeros((ny, nx))
    if n == 0:
        return SolidFractionField(xe, ye, frac, h, method)
    if method == "centre":
        ix = np.floor((x - x0) / h).astype(np.int64)
        iy = np.floor((y - y0) / h).astype(np.int64)
        ok = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
        np.add.at(frac, (iy[ok], ix[ok]), math.pi * r[ok] ** 2 / h**2)
        return SolidFractionField(xe, ye, frac, h, method)
    k = int(samples) if samples is not None else max(1, math.ceil(h / (0.2 * float(r.min()))))
    s = h / k                                  # sub-cell side; one sample point per sub-cell
    gx, gy = nx * k, ny * k
    i0 = np.clip(np.floor((x - r - x0) / s), 0, gx).astype(np.int64)
    i1 = np.clip(np.floor((x + r - x0) / s), -1, gx - 1).astype(np.int64)
    j0 = np.clip(np.floor((y - r - y0) / s), 0, gy).astype(np.int64)
    j1 = np.clip(np.floor((y + r - y0) / s), -1, gy - 1).astype(np.int64)
    cx, cy = np.maximum(i1 - i0 + 1, 0), np.maximum(j1 - j0 + 1, 0)
    tot = cx * cy
    disk = np.repeat(np.arange(n), tot)
    off = np.arange(int(tot.sum())) - np.repeat(np.cumsum(tot) - tot, tot)
    pi_ = i0[disk] + off % np.maximum(cx[disk], 1)
    pj = j0[disk] + off // np.maximum(cx[disk], 1)
    ux, uy = _jitter(pi_, pj)
    px, py = x0 + (pi_ + ux) * s, y0 + (pj + uy) * s
    inside = (px - x[disk]) ** 2 + (py - y[disk]) ** 2 < r[disk] ** 2
    lin = np.unique(pj[inside] * gx + pi_[inside])
    cells = (lin // gx) // k * nx + (lin % gx) // k
    frac = (np.bincount(cells, minlength=nx * ny) / k**2).reshape(ny, nx)
    return SolidFractionField(xe, ye, frac, h, method)
