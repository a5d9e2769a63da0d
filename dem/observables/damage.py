"""Damage of a bonded block: the damage ratio and its distribution over layers.

Definitions: docs/model.md#damage-ratio.

* **Damage ratio** (:func:`damage_ratio`): broken bonds over the initial bonds.
* **Subdomains** (:func:`damage_by_subdomain`, Zhao et al. 2018 "six layers from the bottom
  front to the top rear"): each bond is placed at its midpoint in the block frame
  (:func:`dem.observables.block_frame.block_frame`) and given the diagonal coordinate
  ``s = (u/length + v/height) / 2`` in [0, 1]; layer ``k`` holds ``k/n <= s < (k+1)/n``.
  Layer 0 is the bottom-front corner, layer ``n-1`` the top-rear corner; the layers are bands
  parallel to the top-front/bottom-rear diagonal (equal width in ``s``, so the two corner
  layers are smaller).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dem.observables._checks import bonds as _bonds
from dem.observables._checks import finite as _finite
from dem.observables._checks import positive as _positive
from dem.observables._checks import scalar_or_array as _out
from dem.observables._checks import vector as _vector

__all__ = ["SubdomainDamage", "damage_ratio", "damage_by_subdomain"]

def damage_ratio(broken: ArrayLike) -> float | np.ndarray:
    """Damage ratio ``D = broken bonds / initial bonds`` (docs/model.md#damage-ratio).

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
    from the front along the length, ``v`` from the base across it;
    :func:`dem.observables.block_frame.block_frame`).  Its diagonal coordinate
    ``s = (u_mid/length + v_mid/height) / 2`` is clipped to [0, 1] and binned into
    ``n_layers`` equal bins, ``layer = min(floor(s n_layers), n_layers - 1)``.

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
