"""Fragments of a bonded-disk block: connected components of intact bonds.

Definitions: docs/model.md#fragment-definition.

A *fragment* is a connected set of at least ``min_particles`` (default 10) particles joined by
intact bonds.  Particles in smaller components (single disks included) are *debris*: they count
in the total mass but belong to no fragment (label ``-1``).

Definitions (SI units; ours where docs/model.md#fragment-statistics leaves them open)
-----------------------------------------------------------
* fragment area ``A_f = Σ π r_i²`` (m², in-plane area of its disks);
* nominal size ``d = sqrt(A_f / A_0)`` (dimensionless), ``A_0`` the in-plane area of the intact
  block (default: ``Σ π r_i²`` over all particles passed in);
* centre of mass ``(Σ m_i x_i, Σ m_i y_i) / Σ m_i`` (m) and its velocity (m/s);
* kinetic energy ``E_k = ½ Σ m_i |v_i|²`` (J): the translational kinetic energy of the fragment's
  particles in the lab frame (rotation of the disks about their own centres is not included);
* kinetic-energy density ``E_k / A_f`` (J/m², per unit in-plane disk area; divide by the disk
  thickness T for J/m³).

Everything here is a pure function of arrays; nothing imports the engine, so the functions work
equally on a live :class:`dem.Result` and on a saved one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import sparse
from scipy.sparse import csgraph

import boost
from boost.fragments import FractalFit, WeibullFit
from dem.observables._checks import bonds as _bonds
from dem.observables._checks import finite as _finite
from dem.observables._checks import vector as _vector

__all__ = [
    "FragmentTable",
    "SizeDistribution",
    "SizeFit",
    "fragments",
    "snapshot_fragments",
    "particle_mass",
    "size_distribution",
    "fit_size_distribution",
]


# ---------------------------------------------------------------------------- table
@dataclass(frozen=True)
class FragmentTable:
    """Fragments of one configuration, sorted by decreasing mass (``id`` = rank, 0 = largest).

    Per-fragment arrays (length ``len(table)``)
    -------------------------------------------
    id : int array
        Fragment id, ``0 .. n_fragments - 1`` (0 is the most massive; ties by lowest particle).
    n_particles : int array
        Number of particles.
    mass : float array
        Mass (kg).
    area : float array
        In-plane area ``Σ π r²`` (m²).
    size : float array
        Nominal size ``d = sqrt(area / reference_area)`` (dimensionless).
    x, y : float array
        Centre of mass (m).
    vx, vy : float array
        Velocity of the centre of mass (m/s).
    kinetic_energy : float array
        ``½ Σ m v²`` of its particles (J, translational).
    ke_density : float array
        ``kinetic_energy / area`` (J/m²).

    Whole-configuration attributes
    ------------------------------
    labels : int array
        Fragment id of every particle passed in, ``-1`` for debris and unselected particles.
    total_mass : float
        Mass of all (selected) particles (kg), fragments and debris.
    debris_mass : float
        Mass of the (selected) particles in no fragment (kg).
    reference_area : float
        ``A_0`` used for the nominal size (m²).
    min_particles : int
        Smallest component counted as a fragment.
    """

    id: NDArray[np.int64]
    n_particles: NDArray[np.int64]
    mass: NDArray[np.float64]
    area: NDArray[np.float64]
    size: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    vx: NDArray[np.float64]
    vy: NDArray[np.float64]
    kinetic_energy: NDArray[np.float64]
    ke_density: NDArray[np.float64]
    labels: NDArray[np.int64]
    total_mass: float
    debris_mass: float
    reference_area: float
    min_particles: int

    #: names of the per-fragment columns, in :meth:`as_rows` order
    COLUMNS = ("id", "n_particles", "mass", "area", "size", "x", "y", "vx", "vy",
               "kinetic_energy", "ke_density")

    def __len__(self) -> int:
        return int(self.id.size)

    @property
    def largest_fragment_mass(self) -> float:
        """Mass of the most massive fragment (kg); 0.0 when there is no fragment."""
        return float(self.mass[0]) if len(self) else 0.0

    @property
    def fragment_mass(self) -> float:
        """Total mass in fragments (kg): ``total_mass - debris_mass``."""
        return float(self.mass.sum())

    def as_rows(self) -> list[dict[str, float | int]]:
        """One ``dict`` per fragment with the :attr:`COLUMNS` as Python scalars.

        Examples
        --------
        >>> import numpy as np
        >>> n = 10
        >>> t = fragments(np.arange(n) * 2.0, np.zeros(n), np.ones(n), np.zeros(n),
        ...               np.ones(n), np.ones(n), np.arange(n - 1), np.arange(1, n),
        ...               np.ones(n - 1, bool))
        >>> row = t.as_rows()[0]
        >>> row["n_particles"], row["x"], row["size"], row["ke_density"] == 5.0 / (10 * np.pi)
        (10, 9.0, 1.0, True)
        """
        cols = [getattr(self, c) for c in self.COLUMNS]
        return [{c: v[k].item() for c, v in zip(self.COLUMNS, cols, strict=True)}
                for k in range(len(self))]

    def __repr__(self) -> str:
        return (f"FragmentTable({len(self)} fragments ≥ {self.min_particles} particles, "
                f"total_mass={self.total_mass:.6g} kg, debris_mass={self.debris_mass:.6g} kg)")


def fragments(
    x: ArrayLike,
    y: ArrayLike,
    vx: ArrayLike,
    vy: ArrayLike,
    radius: ArrayLike,
    mass: ArrayLike,
    bond_i: ArrayLike,
    bond_j: ArrayLike,
    intact: ArrayLike,
    *,
    min_particles: int = 10,
    reference_area: float | None = None,
    select: ArrayLike | None = None,
) -> FragmentTable:
    """Fragments = connected components of the intact-bond graph with ``>= min_particles`` disks.

    Components come from :func:`scipy.sparse.csgraph.connected_components` on the (undirected)
    sparse adjacency of the intact bonds.  See the module docstring for the definitions.

    Parameters
    ----------
    x, y : array_like
        Particle positions (m), length ``n``.
    vx, vy : array_like
        Particle velocities (m/s), length ``n``.
    radius : array_like
        Disk radii ``> 0`` (m), length ``n``.
    mass : array_like
        Particle masses ``>= 0`` (kg), length ``n`` (``ρ π r² T``; see :func:`particle_mass`).
    bond_i, bond_j : array_like of int
        End particles of every bond of the initial bond list (length ``n_bonds``).
    intact : array_like of bool
        ``True`` where the bond is intact (``~snapshot["bond_broken"]``), length ``n_bonds``.
    min_particles : int, optional
        Smallest component counted as a fragment (default 10, docs/model.md#fragment-definition).
    reference_area : float, optional
        ``A_0 > 0`` for the nominal size (m²); default ``Σ π r²`` of the selected particles.
    select : array_like of bool, optional
        Particles that make up the block (e.g. ``group == "block"``); the others (fixed floor
        disks, other bodies) get label ``-1`` and count in no mass.  Bonds touching an
        unselected particle are ignored.  Default: all particles.

    Returns
    -------
    FragmentTable
        Fragments sorted by decreasing mass, per-particle ``labels``, ``total_mass`` and
        ``debris_mass``.

    Raises
    ------
    ValueError
        Naming the parameter: mismatched lengths, negative or non-finite masses, radii ``<= 0``,
        bond indices out of range, ``min_particles < 1``, ``reference_area <= 0``.

    Examples
    --------
    A chain of 25 disks with bond 11 (particles 11-12) broken gives fragments of 13 and 12:

    >>> import numpy as np
    >>> n = 25
    >>> intact = np.ones(n - 1, bool); intact[11] = False
    >>> t = fragments(np.arange(n) * 2e-3, np.zeros(n), np.full(n, 3.0), np.zeros(n),
    ...               np.full(n, 1e-3), np.full(n, 2e-5), np.arange(n - 1), np.arange(1, n),
    ...               intact)
    >>> len(t), t.n_particles.tolist(), t.vx.round(12).tolist(), t.labels[[0, 24]].tolist()
    (2, [13, 12], [3.0, 3.0], [1, 0])
    >>> bool(np.isclose(t.size[0], np.sqrt(13 / 25)))
    True
    """
    xa = _finite("x", _vector("x", x), units="m")
    n = xa.size
    ya = _finite("y", _vector("y", y, n), units="m")
    vxa = _finite("vx", _vector("vx", vx, n), units="m/s")
    vya = _finite("vy", _vector("vy", vy, n), units="m/s")
    r = _finite("radius", _vector("radius", radius, n), lower=0.0, strict=True, units="m")
    m = _finite("mass", _vector("mass", mass, n), lower=0.0, units="kg")
    bi, bj = _bonds(bond_i, bond_j, n)
    ok = _vector("intact", intact, bi.size, dtype=bool)
    if isinstance(min_particles, bool) or int(min_particles) != min_particles or min_particles < 1:
        raise ValueError(f"min_particles must be an integer >= 1; got {min_particles!r}")
    min_particles = int(min_particles)
    sel = np.ones(n, bool) if select is None else _vector("select", select, n, dtype=bool)
    if not sel.any():
        raise ValueError("select must keep at least one particle (x must not be empty)")

    area_p = math.pi * r * r
    if reference_area is None:
        a0 = float(area_p[sel].sum())
    else:
        a0 = float(reference_area)
        if not (math.isfinite(a0) and a0 > 0):
            raise ValueError(f"reference_area must be finite and > 0 (m^2); got {reference_area!r}")

    use = ok & sel[bi] & sel[bj]
    adj = sparse.coo_matrix((np.ones(int(use.sum()), np.int8), (bi[use], bj[use])), shape=(n, n))
    _, comp = csgraph.connected_components(adj.tocsr(), directed=False)

    c = comp[sel]  # component of every selected particle
    nc = int(comp.max()) + 1 if n else 0
    counts = np.bincount(c, minlength=nc)
    big = np.flatnonzero(counts >= min_particles)  # components that are fragments
    nf = big.size
    ms, area_s = m[sel], area_p[sel]
    mass_c = np.bincount(c, weights=ms, minlength=nc)
    # centre-of-mass weights: the masses; the areas for a (degenerate) massless component
    w = np.where(mass_c[c] > 0, ms, area_s)

    def csum(q: np.ndarray) -> np.ndarray:
        return np.bincount(c, weights=q, minlength=nc)[big]

    mass_f = mass_c[big]
    area_f = csum(area_s)
    wsum = csum(w)
    xc, yc = csum(w * xa[sel]) / wsum, csum(w * ya[sel]) / wsum
    vxc, vyc = csum(w * vxa[sel]) / wsum, csum(w * vya[sel]) / wsum
    vs2 = vxa[sel] ** 2 + vya[sel] ** 2
    ke = csum(0.5 * ms * vs2)
    first = np.full(nc, n, np.int64)
    np.minimum.at(first, c, np.flatnonzero(sel))
    order = np.lexsort((first[big], -mass_f))  # decreasing mass, ties by lowest particle index
    rank = np.empty(nf, np.int64)
    rank[order] = np.arange(nf)

    labels = np.full(n, -1, np.int64)
    comp_to_id = np.full(nc, -1, np.int64)
    comp_to_id[big] = rank
    labels[sel] = comp_to_id[c]

    total = float(m[sel].sum())
    frag_mass = float(mass_f.sum())

    def o(a: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(a[order])

    return FragmentTable(
        id=np.arange(nf, dtype=np.int64),
        n_particles=o(counts[big]).astype(np.int64),
        mass=o(mass_f),
        area=o(area_f),
        size=o(np.sqrt(area_f / a0)),
        x=o(xc), y=o(yc), vx=o(vxc), vy=o(vyc),
        kinetic_energy=o(ke),
        ke_density=o(ke / area_f),
        labels=labels,
        total_mass=total,
        debris_mass=max(total - frag_mass, 0.0),
        reference_area=a0,
        min_particles=min_particles,
    )


# ---------------------------------------------------------------------------- snapshots
def particle_mass(
    snapshot: Mapping[str, Any],
    *,
    thickness: float | None = None,
    density: ArrayLike | None = None,
) -> np.ndarray:
    """Particle masses (kg) of a snapshot: its ``mass`` array, else ``ρ π r² T``, else ``π r²``.

    Parameters
    ----------
    snapshot : mapping
        A :attr:`dem.Result.snapshots` entry (``radius`` and optionally ``mass``).
    thickness : float, optional
        Disk thickness ``T`` (m), ``Result.scene["scene"]["thickness"]``.
    density : float or array_like, optional
        Particle density ``ρ`` (kg/m³), scalar or per particle.

    Returns
    -------
    ndarray
        ``snapshot["mass"]`` when present; ``ρ π r² T`` when both ``density`` and ``thickness``
        are given; otherwise the disk areas ``π r²`` (m²) as *relative* masses — then every
        mass-weighted quantity (centres, fractions, F_D, nominal sizes) is right for a uniform
        density, while masses and energies are per unit areal density ``ρ T``.

    Examples
    --------
    >>> import numpy as np
    >>> snap = {"radius": np.array([1.0, 2.0])}
    >>> particle_mass(snap, thickness=1.0, density=1.0 / np.pi).tolist()
    [1.0, 4.0]
    >>> particle_mass({"radius": np.ones(2), "mass": np.array([3.0, 5.0])}).tolist()
    [3.0, 5.0]
    """
    if "mass" in snapshot and snapshot["mass"] is not None:
        return np.asarray(snapshot["mass"], dtype=float)
    r = np.asarray(snapshot["radius"], dtype=float)
    area = math.pi * r * r
    if density is not None and thickness is not None:
        return np.asarray(density, dtype=float) * area * float(thickness)
    return area


def snapshot_fragments(
    snapshot: Mapping[str, Any],
    bonds: Mapping[str, ArrayLike],
    *,
    thickness: float | None = None,
    density: ArrayLike | None = None,
    min_particles: int = 10,
    reference_area: float | None = None,
    select: ArrayLike | None = None,
) -> FragmentTable:
    """:func:`fragments` of one snapshot dict, with bonds ``{"i": ..., "j": ...}``.

    Intact bonds are ``~snapshot["bond_broken"]`` (all intact when the snapshot carries no
    ``bond_broken``); masses come from :func:`particle_mass`.

    Parameters
    ----------
    snapshot : mapping
        Per-particle arrays ``x, y, vx, vy, radius`` (+ ``mass``, ``bond_broken``).
    bonds : mapping
        The initial bond list, ``Result.meta["bonds"]`` (lists or arrays).
    thickness, density : optional
        Passed to :func:`particle_mass` when the snapshot has no ``mass``.
    min_particles, reference_area, select : optional
        As in :func:`fragments`.

    Returns
    -------
    FragmentTable

    Examples
    --------
    >>> import numpy as np
    >>> n = 12
    >>> snap = {"x": np.arange(n) * 2.0, "y": np.zeros(n), "vx": np.ones(n), "vy": np.zeros(n),
    ...         "radius": np.ones(n), "bond_broken": np.zeros(n - 1, bool)}
    >>> t = snapshot_fragments(snap, {"i": list(range(n - 1)), "j": list(range(1, n))})
    >>> len(t), float(t.size[0])
    (1, 1.0)
    """
    bi = np.asarray(bonds["i"], dtype=np.int64).ravel()
    bj = np.asarray(bonds["j"], dtype=np.int64).ravel()
    broken = snapshot.get("bond_broken")
    intact = np.ones(bi.size, bool) if broken is None else ~np.asarray(broken, dtype=bool)
    return fragments(
        snapshot["x"], snapshot["y"], snapshot["vx"], snapshot["vy"], snapshot["radius"],
        particle_mass(snapshot, thickness=thickness, density=density), bi, bj, intact,
        min_particles=min_particles, reference_area=reference_area, select=select,
    )


# ---------------------------------------------------------------------------- statistics
@dataclass(frozen=True)
class SizeDistribution:
    """Fragment sizes (ascending) and the cumulative mass fraction passing ``P(d)``.

    ``passing[k]`` is the mass of the fragments with size ``<= size[k]`` over the total
    *fragment* mass (debris excluded), so ``passing[-1] == 1``.
    """

    size: NDArray[np.float64]
    passing: NDArray[np.float64]
    mass: NDArray[np.float64]


def size_distribution(table: FragmentTable) -> SizeDistribution:
    """Cumulative mass-fraction-passing curve ``P(d)`` of the fragments of ``table``.

    Parameters
    ----------
    table : FragmentTable
        From :func:`fragments`.

    Returns
    -------
    SizeDistribution
        ``size`` (nominal sizes, ascending, stable for ties), ``passing`` (dimensionless, in
        (0, 1], empty when there are no fragments) and the matching ``mass`` (kg).

    Examples
    --------
    >>> import numpy as np
    >>> n = 30
    >>> intact = np.ones(n - 1, bool); intact[[9, 19]] = False
    >>> t = fragments(np.arange(n) * 2.0, np.zeros(n), np.zeros(n), np.zeros(n), np.ones(n),
    ...               np.ones(n), np.arange(n - 1), np.arange(1, n), intact)
    >>> size_distribution(t).passing.round(4).tolist()
    [0.3333, 0.6667, 1.0]
    """
    order = np.argsort(table.size, kind="stable")
    m = table.mass[order]
    tot = float(m.sum())
    passing = np.cumsum(m) / tot if tot > 0 else np.zeros_like(m)
    if passing.size:
        passing[-1] = 1.0 if tot > 0 else 0.0
    return SizeDistribution(size=table.size[order].copy(), passing=passing, mass=m)


@dataclass(frozen=True)
class SizeFit:
    """Result of :func:`fit_size_distribution`.

    Attributes
    ----------
    n_fragments : int
        Number of fragments in the table.
    weibull : boost.fragments.WeibullFit or None
        Rosin-Rammler fit of the mass fraction (``d_c`` dimensionless, ``nu``, errors, R²);
        None when it could not be made (see ``reason``).
    fractal : boost.fragments.FractalFit or None
        Fractal number-size fit ``N(>d) = C d**(-D)``; None when it could not be made.
    fragmentation_degree : float or None
        ``F_D = M / m_max`` (``M`` = ``total_mass`` including debris); None without fragments.
    total_mass, largest_fragment_mass : float
        ``M`` and ``m_max`` (kg).
    reason : str or None
        Why a fit (or F_D) is None; None when everything was computed.
    """

    n_fragments: int
    weibull: WeibullFit | None
    fractal: FractalFit | None
    fragmentation_degree: float | None
    total_mass: float
    largest_fragment_mass: float
    reason: str | None

    def as_dict(self) -> dict[str, Any]:
        """Flat ``dict`` (``weibull_d_c``, ``weibull_nu``, ``fractal_D``, ... ; None if absent)."""
        out: dict[str, Any] = {"n_fragments": self.n_fragments,
                               "fragmentation_degree": self.fragmentation_degree,
                               "total_mass": self.total_mass,
                               "largest_fragment_mass": self.largest_fragment_mass}
        for prefix, fit, cls in (("weibull", self.weibull, WeibullFit),
                                 ("fractal", self.fractal, FractalFit)):
            for f in fields(cls):
                out[f"{prefix}_{f.name}"] = None if fit is None else getattr(fit, f.name)
        out["reason"] = self.reason
        return out


def fit_size_distribution(
    table: FragmentTable,
    *,
    weibull_method: Literal["mle", "lsq"] = "mle",
    fractal_method: Literal["linregress", "mle"] = "linregress",
) -> SizeFit:
    """Weibull and fractal fits of the fragment sizes and the degree of fragmentation F_D.

    Delegates to :func:`boost.fit_weibull` (``dimension=2``, weighted by the fragment masses),
    :func:`boost.fit_fractal` and :func:`boost.fragmentation_degree`.  Fits need at least three
    fragments of not all equal size; otherwise they are None and ``reason`` says why (no NaN).

    Parameters
    ----------
    table : FragmentTable
        From :func:`fragments`.
    weibull_method : {"mle", "lsq"}, optional
        Passed to :func:`boost.fit_weibull`.
    fractal_method : {"linregress", "mle"}, optional
        Passed to :func:`boost.fit_fractal`.

    Returns
    -------
    SizeFit

    Examples
    --------
    >>> import numpy as np
    >>> n = 12
    >>> t = fragments(np.arange(n) * 2.0, np.zeros(n), np.zeros(n), np.zeros(n), np.ones(n),
    ...               np.ones(n), np.arange(n - 1), np.arange(1, n), np.ones(n - 1, bool))
    >>> fit = fit_size_distribution(t)
    >>> fit.weibull is None, fit.fragmentation_degree, fit.reason
    (True, 1.0, 'fits need at least 3 fragments; got 1')
    """
    nf = len(table)
    reasons: list[str] = []
    fd: float | None = None
    if nf == 0:
        reasons.append("no fragment (no component reaches min_particles); F_D undefined")
    else:
        # the two masses are sums over the same disks in different orders: clip rounding only
        largest = table.largest_fragment_mass
        if largest > table.total_mass * (1.0 + 1e-12):
            raise ValueError(f"largest fragment mass {largest!r} kg exceeds the total mass "
                             f"{table.total_mass!r} kg")
        fd = float(boost.fragmentation_degree(table.total_mass, min(largest, table.total_mass)))
    wfit: WeibullFit | None = None
    ffit: FractalFit | None = None
    if nf < 3:
        reasons.append(f"fits need at least 3 fragments; got {nf}")
    else:
        try:
            wfit = boost.fit_weibull(table.size, table.mass, dimension=2, method=weibull_method)
        except (ValueError, RuntimeError, np.linalg.LinAlgError) as e:
            reasons.append(f"weibull fit failed: {e}")
        try:
            ffit = boost.fit_fractal(table.size, method=fractal_method)
        except (ValueError, RuntimeError, ZeroDivisionError) as e:
            reasons.append(f"fractal fit failed: {e}")
        for name, fit in (("weibull", wfit), ("fractal", ffit)):
            if fit is not None and not all(
                    math.isfinite(getattr(fit, f.name)) for f in fields(fit)
                    if isinstance(getattr(fit, f.name), float)):
                reasons.append(f"{name} fit has non-finite values: {fit}")
    return SizeFit(
        n_fragments=nf,
        weibull=wfit,
        fractal=ffit,
        fragmentation_degree=fd,
        total_mass=table.total_mass,
        largest_fragment_mass=table.largest_fragment_mass,
        reason="; ".join(reasons) if reasons else None,
    )
