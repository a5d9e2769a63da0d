"""Joint bands with loose gouge: the debonded zone of a joint made as Zhao et al. (2018) made it.

Zhao et al. (2018, §2): "The joints in a zone are here defined by debonding particles along
the joint plane with a 3 mm thickness (≈ the mean particle diameter). As a result, a certain
amount of debonded particles will be dispersed in the joint gaps, representing the gouge
material in a real jointed rock mass. These dispersed particles interact with each other via
the linear elastic spring-dashpot contact model."  Their packing has porosity n = 0.41.

Why debonding alone is not that joint in our packing: our 2D blocks are dense (porosity
≈ 0.18, :mod:`dem.packing`), so the disks of a debonded band stay jammed against both faces
and the contact spring (k_n = E T) is several times the bond spring — a band of debonded
but touching disks keeps most of the block's compressive stiffness.  The paper's debonded
particles are *dispersed in gaps*: unbonded particles at n = 0.41 are a loose assembly that
must be compacted before it carries load.

Construction (ours, from that text): the disks whose centres lie in a joint band (width w,
:class:`dem.joints.Joint`) are the gouge; their radii are scaled by one factor
``f = sqrt((1 − n_gouge) / (1 − n_band))`` so that the band's porosity — 1 − Σ π r² of the
disks centred in the band / the band's area inside the block — becomes ``n_gouge``.  Each
gouge disk keeps its centre and shrinks, so it ends with a gap to every neighbour (no
overlaps are created), forms no bonds, and the band's mass drops by the same factor f².
The joints themselves (debonding every bond that meets the band) stay :mod:`dem.joints`'
rule.  The shipped S3 scenes set ``n_gouge`` to the paper's packing porosity 0.41 (the
porosity at which the paper's debonded particles are "dispersed"); it is an input taken
from the paper, not fitted.  The total gap across a band is ≈ w (1 − f), independent of the
disk size, so the joint's closure does not depend on the resolution.  Radii of gouge disks
fall below the block's r_min by the factor f (0.85 for 0.18 → 0.41).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dem.joints import Joint

__all__ = ["GougeBands", "band_mask", "band_area", "gouge_bands", "gouge_from_table"]


def _arr(name: str, a: ArrayLike, n: int | None = None) -> np.ndarray:
    x = np.asarray(a, dtype=float)
    if x.ndim != 1 or (n is not None and x.size != n):
        raise ValueError(f"{name}: expected a 1-D array" + (f" of length {n}" if n else "")
                         + f"; got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name}: must be finite (m)")
    return x


def _offset(u: np.ndarray, v: np.ndarray, j: Joint) -> tuple[np.ndarray, np.ndarray]:
    c, s = j.direction
    du, dv = u - j.point[0], v - j.point[1]
    return du * (-s) + dv * c, du * c + dv * s


def band_mask(u: ArrayLike, v: ArrayLike, joints: Sequence[Joint]) -> NDArray[np.bool_]:
    """Which points (disk centres, block frame, m) lie in any joint's band (closed).

    Examples
    --------
    >>> from dem.joints import Joint
    >>> band_mask([0.0, 0.9, 1.05, 2.0], [0.0] * 4, [Joint((1.0, 0.0), 0.0, width=0.2)]).tolist()
    [False, True, True, False]
    """
    ua = _arr("u", u)
    va = _arr("v", v, ua.size)
    out = np.zeros(ua.size, bool)
    for j in joints:
        if not isinstance(j, Joint):
            raise ValueError(f"joints: expected dem.joints.Joint items; got {j!r}")
        off, along = _offset(ua, va, j)
        m = np.abs(off) <= 0.5 * j.width
        if j.length is not None:
            m &= np.abs(along) <= 0.5 * j.length
        out |= m
    return out


def band_area(joints: Sequence[Joint], length: float, height: float,
              resolution: float | None = None) -> float:
    """Area (m²) of the union of the joints' bands inside the block [0, length] × [0, height].

    Midpoint rule on a grid of cell ``resolution`` (default width/16 of the narrowest band);
    exact to that grid for crossing bands.

    Examples
    --------
    >>> from dem.joints import Joint
    >>> round(band_area([Joint((0.5, 0.5), 0.0, width=0.1)], 1.0, 1.0), 4)
    0.1
    """
    L, H = float(length), float(height)
    if not (L > 0 and H > 0):
        raise ValueError(f"length, height = {length!r}, {height!r}: must be > 0 (m)")
    ws = [j.width for j in joints if j.width > 0]
    if not ws:
        return 0.0
    h = min(ws) / 16.0 if resolution is None else float(resolution)
    nu_, nv_ = max(1, int(math.ceil(L / h))), max(1, int(math.ceil(H / h)))
    gu = (np.arange(nu_) + 0.5) * (L / nu_)
    total = 0
    for gv in (np.arange(nv_) + 0.5) * (H / nv_):  # row by row: memory stays O(nu)
        total += int(band_mask(gu, np.full(nu_, gv), joints).sum())
    return total * (L / nu_) * (H / nv_)


@dataclass(frozen=True)
class GougeBands:
    """Outcome of :func:`gouge_bands`.

    Attributes
    ----------
    radius : ndarray (n,)
        Radii after the gouge is made (m).
    in_band : ndarray of bool (n,)
        The gouge disks (centre in a band).
    factor : float
        Radius factor f applied to them (1 when the band was already at least as loose).
    band_porosity_before, band_porosity : float
        Porosity of the bands before and after.
    block_porosity : float
        Porosity of the block outside the bands.
    band_area : float
        Area of the bands inside the block (m²).
    initial_damage : float
        Zhao 2018's D_ini: bonds of the *intact* packing (surface gap ≤ ``bond_gap`` × the
        smaller radius, the bonds effect's rule) that the joints remove, over all of them.
        Gouge disks form no bonds, so the bonds effect's own count misses the bonds they
        would have had; this is the number to compare with Table 2 (the same bonds the
        debonding-only construction cuts).
    """

    radius: NDArray[np.float64]
    in_band: NDArray[np.bool_]
    factor: float
    band_porosity_before: float
    band_porosity: float
    block_porosity: float
    band_area: float
    initial_damage: float = math.nan

    def summary(self) -> dict[str, float]:
        """The scalar fields, for a scene's frame record."""
        return {"gouge_disks": int(self.in_band.sum()), "factor": self.factor,
                "band_porosity_before": self.band_porosity_before,
                "band_porosity": self.band_porosity, "block_porosity": self.block_porosity,
                "band_area": self.band_area, "initial_damage": self.initial_damage}


def _intact_damage(u: np.ndarray, v: np.ndarray, r: np.ndarray, joints: Sequence[Joint],
                   gap: float) -> float:
    from scipy.spatial import cKDTree

    from dem.joints import apply_joints

    pairs = cKDTree(np.column_stack([u, v])).query_pairs(2.0 * float(r.max()) * (1.0 + gap),
                                                         output_type="ndarray")
    if not len(pairs) or not joints:
        return 0.0
    i, j = pairs[:, 0], pairs[:, 1]
    keep = np.hypot(u[i] - u[j], v[i] - v[j]) - r[i] - r[j] <= gap * np.minimum(r[i], r[j])
    return float(apply_joints(u, v, i[keep], j[keep], list(joints), r=r).initial_damage)


def gouge_bands(u: ArrayLike, v: ArrayLike, r: ArrayLike, joints: Sequence[Joint],
                length: float, height: float, *, porosity: float = 0.41,
                bond_gap: float = 0.1) -> GougeBands:
    """Turn the disks of the joints' bands into loose gouge of the given porosity.

    Parameters
    ----------
    u, v : array_like (n,)
        Disk centres in the block frame (m).
    r : array_like (n,)
        Radii (m, > 0).
    joints : sequence of dem.joints.Joint
        The joints (their bands: ``width``, ``length``).
    length, height : float
        Block size (m).
    porosity : float, optional
        Porosity of the gouge bands, in (0, 1) (default 0.41, Zhao et al. 2018's packing).
    bond_gap : float, optional
        Bonding gap of the intact packing, × the smaller radius (default 0.1, the bonds
        effect's default), for ``initial_damage``.

    Returns
    -------
    GougeBands

    Examples
    --------
    >>> import numpy as np
    >>> from dem.packing import dense_block
    >>> from dem.joints import zhao2018_joints
    >>> pk = dense_block(0.095, 0.0475, 0.75e-3, 2.25e-3, rng=1)
    >>> g = gouge_bands(pk.u, pk.v, pk.r, zhao2018_joints("T2", 0.095, 0.0475), 0.095, 0.0475)
    >>> round(g.band_porosity, 3), bool(g.factor < 1.0), bool(g.block_porosity < 0.25)
    (0.41, True, True)
    """
    ua = _arr("u", u)
    va = _arr("v", v, ua.size)
    ra = _arr("r", r, ua.size)
    if np.any(ra <= 0):
        raise ValueError("r: radii must be > 0 (m)")
    n_t = float(porosity)
    if not 0.0 < n_t < 1.0:
        raise ValueError(f"porosity = {porosity!r}: valid range (0, 1)")
    inb = band_mask(ua, va, joints)
    area = band_area(joints, length, height)
    total = float(length) * float(height)
    solid = math.pi * ra * ra
    if area <= 0.0 or not inb.any():
        out = 1.0 - float(solid.sum()) / total
        return GougeBands(ra.copy(), inb, 1.0, math.nan, math.nan, out, area,
                          _intact_damage(ua, va, ra, joints, bond_gap))
    n_before = 1.0 - float(solid[inb].sum()) / area
    f = math.sqrt((1.0 - n_t) / (1.0 - n_before)) if n_before < n_t else 1.0
    rn = ra.copy()
    rn[inb] *= f
    n_after = 1.0 - float(math.pi * np.sum(rn[inb] ** 2)) / area
    outside = 1.0 - float(solid[~inb].sum()) / (total - area) if total > area else math.nan
    return GougeBands(rn, inb, f, n_before, n_after, outside, area,
                      _intact_damage(ua, va, ra, joints, bond_gap))


def gouge_from_table(table: Mapping[str, Any], u: np.ndarray, v: np.ndarray, r: np.ndarray,
                     length: float, height: float, seed: int) -> GougeBands:
    """The gouge of a ``bonded_block`` particle table (``joint_gouge_porosity`` set).

    Builds the same joints as the bonds effect will cut (``joints``, ``joint_family``,
    ``joint_spacing``; TJ phases from the random stream (seed, 1)) and applies
    :func:`gouge_bands` with ``porosity = joint_gouge_porosity``.

    Examples
    --------
    >>> from dem.packing import dense_block
    >>> pk = dense_block(0.095, 0.0475, 0.75e-3, 2.25e-3, rng=1)
    >>> t = {"joints": "T1", "joint_family": "zhao2018", "joint_gouge_porosity": 0.41}
    >>> int(gouge_from_table(t, pk.u, pk.v, pk.r, 0.095, 0.0475, 1).in_band.sum())
    0
    """
    from dem.joints import zhao2018_joints, zhao2018_rng

    spec = table.get("joints")
    fam = table.get("joint_family")
    n_t = table.get("joint_gouge_porosity")
    if not isinstance(spec, str):
        raise ValueError(f"joint_gouge_porosity = {n_t!r} needs a named joint pattern "
                         f"(joints = 'zhao2018:T2' or joint_family = 'zhao2018'); got {spec!r}")
    family, _, config = spec.partition(":")
    if not config and fam:
        family, config = str(fam), spec
    if family != "zhao2018":
        raise ValueError(f"joint_gouge_porosity: gouge bands are made for the zhao2018 joint "
                         f"family; got {spec!r}")
    rng = zhao2018_rng(int(seed))
    joints = zhao2018_joints(config, length, height, rng=rng, spacing=table.get("joint_spacing"))
    return gouge_bands(u, v, r, joints, length, height, porosity=float(n_t))
