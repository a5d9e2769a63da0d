"""rockboost's parallel bonds as LAMMPS BPM bonds (``bond_style bpm/rotational``).

:func:`bond_coefficients` turns a scene's :class:`~dem.effects.bonds.BondSet` into bond
types and ``bond_coeff`` rows, :func:`granular_pair_model` the contact law into ``pair_style
granular`` (the damping per contact from each pair's own m*, so exact for polydisperse
disks), and :func:`check_bonds` refuses what BPM cannot express.  Used by
:func:`dem.lammps.export.export_scene` for scenes that declare ``[effects.bonds]``.

Parameters matched (per bond, SI): ``K_r = k_n``, ``K_s = k_s``, ``K_b = k_m`` (the
bending spring k̄_n I), strengths ``F_rc = σ_t A``, ``F_sc = c A``, ``T_bc = σ_t I / R̄``;
twist (``K_t = k_m``, ``T_tc`` = 1e300 N m) has no 2D counterpart and stays zero; no bond
damping (rockboost's bonds have none); ``smooth no`` (no force softening before the break);
``overlay/pair yes`` with special weights 1 1 1: the contact law acts between bonded disks
too, as in rockboost.  Bonds that start broken (debonded joints) are not written.

Where the laws differ (:data:`LAW_DIFFERENCES`): BPM is a total-displacement model (forces
from the displacement since the bond was made, in the bond's frame from the disks'
quaternions), rockboost's bond incremental (forces integrated from relative velocities);
the two agree to first order in the bond's rotation.  BPM puts the shear lever arm at the
bond's midpoint (r/2 for both disks), rockboost at each disk's radius; equal for equal
disks.  BPM's break criterion ``F_r/F_rc + |F_s|/F_sc + |T_b|/T_bc ≥ 1`` counts a
compressive normal force as negative (compression delays the break), rockboost's "summed"
criterion counts tension only.  A bond breaks in BPM before its force acts in that step,
in rockboost after.  Only the ``summed`` criterion is exported: ``pc2004`` and
``linearpbond`` (separate tensile and Mohr–Coulomb shear limits) have no BPM equivalent and
are refused.

Examples
--------
>>> import dem
>>> scene = dem.load_scene("s2_zhao2017")
>>> bc = bond_coefficients(scene)
>>> bc.n_types == len(bc.coeffs), int(bc.types.min()), bc.max_deviation
(True, 1, 0.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dem.effects.base import SceneError
from dem.lammps.laws import restitution_from_damping_ratio
from dem.laws import damping_ratio
from dem.scene import Scene
from dem.tables import BP

__all__ = [
    "BOND_COEFF_COLUMNS",
    "BondCoefficients",
    "LAW_DIFFERENCES",
    "TWIST_LIMIT",
    "bond_coefficients",
    "check_bonds",
    "granular_pair_model",
    "granular_wall_model",
]

#: ``bond_coeff`` arguments of ``bpm/rotational`` after the type, in LAMMPS's order.
BOND_COEFF_COLUMNS = ("K_r", "K_s", "K_t", "K_b", "F_rc", "F_sc", "T_tc", "T_bc",
                      "gamma_n", "gamma_s", "gamma_r", "gamma_t")
#: Twist strength written (N m): twist stays zero in 2D, so it never counts.
TWIST_LIMIT = 1.0e300

#: Where LAMMPS's BPM + granular laws differ from rockboost's (export.json, docs/lammps.md).
LAW_DIFFERENCES = (
    "bond forces: BPM bpm/rotational is a total-displacement model (normal force "
    "K_r (r - r0), shear and bending from the bond's rotation since it was made, tracked "
    "with quaternions); rockboost integrates the bond forces incrementally from relative "
    "velocities; both start force-free and agree to first order in the bond's rotation",
    "shear lever arm: BPM takes the bond's midpoint (r/2 for both disks) for the shear "
    "displacement due to rotation and for the shear torque, rockboost each disk's radius "
    "R_i, R_j: equal for equal disks, different by (R_i - R_j)/2 for unequal ones",
    "break criterion: BPM breaks when F_r/F_rc + |F_s|/F_sc + |T_b|/T_bc >= 1 with F_r "
    "signed (compression is negative and delays the break); rockboost's summed criterion "
    "counts tension only, max(-F_n, 0)/F_t,max",
    "break timing: a BPM bond that breaks does not act in that step; rockboost's acts in the "
    "step in which it breaks and is removed after it",
    "contact torque: pair_style granular applies the tangential force at R_i - delta/2 from "
    "the centre, rockboost (and gran/hooke/history) at R_i: the torque differs by delta/(2R) "
    "(two equal disks, oblique impact with delta/R up to 2 %: final spin energy 1 % apart; "
    "gran/hooke/history agrees to 4e-7 but has one gamma_n for all masses)",
    "local damping: LAMMPS's fix damping/cundall damps a force component whose velocity "
    "component is exactly zero (sign taken as +1), rockboost's does not (sign 0): they differ "
    "only while a disk's velocity or spin component is exactly zero (e.g. spin at t = 0)",
)


@dataclass
class BondCoefficients:
    """Bond types and ``bond_coeff`` rows of a scene's intact bonds.

    Attributes
    ----------
    i, j : ndarray of int64
        The exported (intact at t = 0) bonds' disks (0-based).
    types : ndarray of int64
        Bond type (1-based) of each exported bond.
    coeffs : ndarray, shape (n_types, 12)
        Per type, the :data:`BOND_COEFF_COLUMNS` (SI).
    n_total : int
        All bonds of the scene, broken ones (debonded joints) included: the denominator
        of the damage ratio.
    max_deviation : float
        Largest relative difference between a bond's own coefficients and its type's (0
        when every distinct bond has its own type).
    """

    i: np.ndarray
    j: np.ndarray
    types: np.ndarray
    coeffs: np.ndarray
    n_total: int
    max_deviation: float

    @property
    def n_types(self) -> int:
        """Number of bond types."""
        return int(self.coeffs.shape[0])


def check_bonds(scene: Scene) -> None:
    """Refuse bonds that BPM cannot reproduce (one line naming the option and why).

    Raises
    ------
    SceneError
        For a criterion other than ``summed``.

    Examples
    --------
    >>> import dem
    >>> check_bonds(dem.load_scene("s2_zhao2017")) is None
    True
    """
    eff = scene.effects.get("bonds")
    if eff is None:
        return
    crit = eff.options.get("criterion", "pc2004")
    if crit != "summed":
        raise SceneError(
            f"effects.bonds.criterion = {crit!r} cannot be exported to LAMMPS: bond_style "
            "bpm/rotational breaks only on the summed criterion F_r/F_rc + |F_s|/F_sc + "
            "|T_b|/T_bc >= 1, and the separate tensile and Mohr-Coulomb shear limits of "
            f"{crit!r} have no BPM equivalent; use criterion = \"summed\" to export"
        )


def _per_bond(scene: Scene, keep: np.ndarray) -> np.ndarray:
    prm = scene.bonds.prm[keep]
    kn, ks, km = prm[:, BP["kn"]], prm[:, BP["ks"]], prm[:, BP["km"]]
    area, inertia, rbar = prm[:, BP["area"]], prm[:, BP["inertia"]], prm[:, BP["rbar"]]
    sig, coh = prm[:, BP["sigma_t"]], prm[:, BP["cohesion"]]
    zero = np.zeros_like(kn)
    return np.column_stack([kn, ks, km, km, sig * area, coh * area,
                            np.full_like(kn, TWIST_LIMIT), sig * inertia / rbar,
                            zero, zero, zero, zero])


def bond_coefficients(scene: Scene, max_types: int | None = None) -> BondCoefficients:
    """Bond types of the scene's intact bonds: one per distinct coefficient set, or
    ``max_types`` quantile bins (members' mean coefficients) when there are more.

    Parameters
    ----------
    scene : Scene
        A scene with bonds (``scene.bonds``).
    max_types : int, optional
        Largest number of bond types (``>= 1``); None: one type per distinct set (exact).
        Binning is on k x k quantiles of (K_r, K_b), k = floor(sqrt(max_types));
        ``max_deviation`` says what it costs.

    Returns
    -------
    BondCoefficients

    Raises
    ------
    SceneError
        If the scene has no bonds, or ``max_types < 1``.

    Examples
    --------
    >>> import dem
    >>> bc = bond_coefficients(dem.load_scene("s2_zhao2017"), max_types=64)
    >>> bc.n_types <= 64, 0.0 < bc.max_deviation < 1.0
    (True, True)
    """
    b = scene.bonds
    if b is None or b.n == 0:
        raise SceneError("the scene has no bonds: nothing for bond_style bpm/rotational")
    if max_types is not None and (int(max_types) != max_types or max_types < 1):
        raise SceneError(f"max_types = {max_types!r}: expected an integer >= 1 (or None)")
    keep = ~b.broken0
    rows = _per_bond(scene, keep)
    uniq, inv = np.unique(rows, axis=0, return_inverse=True)
    inv = np.asarray(inv).reshape(-1)
    if max_types is None or len(uniq) <= max_types:
        coeffs, types, dev = uniq, inv + 1, 0.0
    else:
        k = max(1, math.isqrt(int(max_types)))
        key = np.zeros(len(rows), np.int64)
        for col in (0, 3):  # K_r, K_b: with one material, functions of (R̄, R_i + R_j)
            edges = np.quantile(rows[:, col], np.linspace(0.0, 1.0, k + 1)[1:-1])
            key = key * k + np.searchsorted(edges, rows[:, col], side="right")
        _, types0 = np.unique(key, return_inverse=True)
        types0 = np.asarray(types0).reshape(-1)
        nt = int(types0.max()) + 1
        coeffs = np.zeros((nt, rows.shape[1]))
        for t in range(nt):
            coeffs[t] = rows[types0 == t].mean(axis=0)
        coeffs[:, 6] = TWIST_LIMIT
        types = types0 + 1
        nz = rows[:, :8] != 0
        dev = float(np.max(np.abs(coeffs[types0, :8] - rows[:, :8])[nz] / np.abs(rows[:, :8])[nz]))
    return BondCoefficients(i=b.i[keep], j=b.j[keep], types=types.astype(np.int64),
                            coeffs=coeffs, n_total=int(b.n), max_deviation=dev)


def _equivalent_restitution(zeta: float, where: str) -> float:
    """The unclamped restitution whose damping ratio is ``zeta`` (``coeff_restitution``)."""
    if not zeta < 1.0:
        raise SceneError(f"{where}: damping ratio {zeta:.6g} >= 1 (overdamped) cannot be given to "
                         "LAMMPS's damping coeff_restitution; use a restitution above exp(-2)")
    return float(restitution_from_damping_ratio(zeta))


def granular_pair_model(scene: Scene) -> dict[str, Any]:
    """``pair_coeff * *`` model of ``pair_style granular`` for the scene's contact law.

    Hooke ``k_n``, damping ``coeff_restitution`` with the restitution whose *unclamped*
    damping ratio is rockboost's ζ (so the dashpot ``2ζ sqrt(m* k_n)`` is rockboost's for
    every pair's own m*) and ``limit_damping`` (F_n >= 0); tangential ``linear_history``
    ``k_t``, ``x_γ,t = (ζ_t/ζ) sqrt(k_t/k_n)`` (the tangential dashpot ``2ζ_t sqrt(m* k_t)``
    as a fraction of the normal one), μ; no friction: ``linear_nohistory 0 0``.

    Returns
    -------
    dict
        ``model`` (the string), ``kn``, ``kt``, ``zeta``, ``zeta_t``, ``e_lammps``,
        ``x_gamma_t``, ``xmu``, ``restitution`` (rockboost's, clamped contact).

    Raises
    ------
    SceneError
        If ζ >= 1, or ζ_t > 0 with ζ = 0 (no normal dashpot to scale).

    Examples
    --------
    >>> import dem
    >>> law = granular_pair_model(dem.load_scene("s2_zhao2017"))
    >>> law["model"].split()[:1], law["model"].split()[-2:]
    (['hooke'], ['coeff_restitution', 'limit_damping'])
    """
    c = scene.effects["contact"].values
    kn, e = float(c["stiffness"]), float(c["restitution"])
    zeta = float(damping_ratio(e))
    e_l = _equivalent_restitution(zeta, "effects.contact")
    fr = scene.effects.get("friction")
    if fr is not None:
        kt = float(fr.values["stiffness_ratio"]) * kn
        zt, mu = float(fr.values["damping_ratio"]), float(fr.values["mu"])
        if zt > 0.0 and zeta == 0.0:
            raise SceneError("effects.friction.damping_ratio > 0 with an undamped contact "
                             "(restitution 1): pair_style granular scales the tangential "
                             "dashpot from the normal one, which is zero")
        xg = zt / zeta * math.sqrt(kt / kn) if zt > 0.0 else 0.0
        tang = f"linear_history {kt!r} {xg!r} {mu!r}"
    else:
        kt, zt, mu, xg = 2.0 / 7.0 * kn, 0.0, 0.0, 0.0
        tang = "linear_nohistory 0 0"
    model = (f"hooke {kn!r} {e_l!r} tangential {tang} damping coeff_restitution "
             "limit_damping")
    return {"model": model, "kn": kn, "kt": kt, "zeta": zeta, "zeta_t": zt, "e_lammps": e_l,
            "x_gamma_t": xg, "xmu": mu, "restitution": e}


def granular_wall_model(kn: float, zeta: float, kt: float, mu: float, where: str) -> str:
    """``fix wall/gran granular`` model with the damping of each disk's own mass.

    Hooke ``k_n``, ``coeff_restitution`` from ζ (the dashpot ``2ζ sqrt(m_i k_n)``),
    ``limit_damping``, tangential spring ``k_t`` with no dashpot and Coulomb cap μ
    (rockboost's terrain).

    Examples
    --------
    >>> granular_wall_model(1e7, 0.0, 2e6, 0.0, "terrain")
    'hooke 10000000.0 1.0 tangential linear_nohistory 0 0 damping coeff_restitution limit_damping'
    """
    e_l = _equivalent_restitution(zeta, where)
    tang = f"linear_history {kt!r} 0 {mu!r}" if mu > 0 else "linear_nohistory 0 0"
    return (f"hooke {float(kn)!r} {e_l!r} tangential {tang} damping coeff_restitution "
            "limit_damping")
