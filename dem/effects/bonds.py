"""Parallel bonds between initially touching disks (Potyondy & Cundall 2004, in 2D).

A bond between disks i and j is a cemented strip of half-width R̄ = λ min(R_i, R_j)
and thickness T: area A = 2 R̄ T, second moment I = (2R̄)³ T / 12.  Its normal and shear
stiffnesses per unit area are k̄_n = E_b / (R_i + R_j) and k̄_s = k̄_n / (k_n/k_s), so
the bond springs are k_n = k̄_n A, k_s = k̄_s A and the bending spring k_m = k̄_n I.

Forces are updated **incrementally** from the relative motion of the two disks each
step: F_n += k_n δ̇ dt (compression positive), F_s −= k_s v_t dt (force on i along the
tangent), M −= k_m (ω_i − ω_j) dt (moment on i); they act on the disks in parallel with
any contact law.  A bond breaks when

* ``criterion = "pc2004"`` (default): the tensile stress −F_n/A + |M| R̄/I reaches the
  tensile strength σ_t, or the shear stress |F_s|/A reaches c + (F_n/A) tan φ (compression
  strengthens); or
* ``criterion = "linearpbond"`` (PFC's linear parallel bond model, which carries the bond
  friction angle): as ``"pc2004"`` but the shear strength c − σ tan φ, σ = −F_n/A (tension
  positive), falls in tension as well as rising in compression, so a bond whose mean tensile
  stress reaches c / tan φ breaks whatever its shear (a Mohr–Coulomb envelope with the
  tension cut-off σ_t); or
* ``criterion = "summed"`` (Zhao et al. 2017, ESyS-Particle): F_t/F_t,max + |F_s|/F_s,max
  + |M|/M_max ≥ 1 with F_t = max(−F_n, 0), F_t,max = σ_t A, F_s,max = c A, M_max = σ_t I/R̄
  (the 3D torsion term has no 2D counterpart).

Breaks found during a step are applied after it (the bond's force still acts in the
step in which it broke).  The elastic energy F_n²/2k_n + F_s²/2k_s + M²/2k_m of each
bond enters the elastic energy while it is intact and the **fragmentation energy** at
the step it breaks, so the energy balance closes with bonds too.

Joints (planes of debonded or weakened bonds) are applied when the scene is built;
their bonds start broken (counted in the damage ratio as initial damage, as Zhao et
al. 2018's D_ini) or carry their own strength.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from dem.effects.base import Effect, Output, Param, SceneError, View, accumulated, take_table
from dem.tables import BP, BPRM, BS, BST, KERNEL_BPRM


def kernel_table(prm: np.ndarray) -> np.ndarray:
    """The kernel's per-bond table: ``prm`` (columns :data:`BPRM`) and the reciprocals
    1/(σ_t A), 1/(c A), R̄/(σ_t I), 1/A and R̄/I (columns :data:`KERNEL_BPRM`; SI).

    Computed when an engine is made, after joints have set their strengths.

    Examples
    --------
    >>> p = np.zeros((1, len(BPRM)))
    >>> p[0, [BP["area"], BP["inertia"], BP["rbar"], BP["sigma_t"], BP["cohesion"]]] = [
    ...     2.0, 4.0, 1.0, 0.5, 0.25]
    >>> kernel_table(p)[0, len(BPRM):].tolist()
    [1.0, 2.0, 0.5, 0.5, 0.25]
    """
    prm = np.asarray(prm, dtype=np.float64)
    out = np.zeros((prm.shape[0], len(KERNEL_BPRM)))
    out[:, :len(BPRM)] = prm
    area, inertia, rbar = prm[:, BP["area"]], prm[:, BP["inertia"]], prm[:, BP["rbar"]]
    sig, coh = prm[:, BP["sigma_t"]], prm[:, BP["cohesion"]]
    out[:, BP["inv_ft_max"]] = 1.0 / (sig * area)
    out[:, BP["inv_fs_max"]] = 1.0 / (coh * area)
    out[:, BP["inv_m_max"]] = rbar / (sig * inertia)
    out[:, BP["inv_area"]] = 1.0 / area
    out[:, BP["rbar_over_i"]] = rbar / inertia
    return out


@dataclass
class BondSet:
    """The bonds of a scene: pairs, static parameters, initial state.

    Attributes
    ----------
    i, j : ndarray of int64
        Bonded disks (i < j), sorted by (i, j).
    prm : ndarray, shape (nb, len(BPRM))
        Static parameters (columns :data:`BPRM`; SI).
    broken0 : ndarray of bool
        Bonds broken at t = 0 (debonded joints).
    """

    i: np.ndarray
    j: np.ndarray
    prm: np.ndarray
    broken0: np.ndarray

    def __post_init__(self) -> None:
        # the 2-thread kernels give each thread the bonds of its disks by a binary search
        # of ``i`` (dem.kernel, ``bs = np.searchsorted(bnd_i, pb)``): the order is required
        i, j = np.asarray(self.i), np.asarray(self.j)
        if i.ndim != 1 or i.shape != j.shape:
            raise ValueError(f"bonds: i and j must be 1-D of one length; got shapes "
                             f"{i.shape} and {j.shape}")
        if i.size and (i.min() < 0 or np.any(i >= j)):
            k = int(np.flatnonzero((i < 0) | (i >= j))[0])
            raise ValueError(f"bonds: bond {k} joins i = {int(i[k])} and j = {int(j[k])}; "
                             "valid: 0 <= i < j")
        if i.size > 1:
            bad = (i[1:] < i[:-1]) | ((i[1:] == i[:-1]) & (j[1:] <= j[:-1]))
            if bad.any():
                k = int(np.flatnonzero(bad)[0]) + 1
                raise ValueError(
                    f"bonds: bond {k} ({int(i[k])}, {int(j[k])}) follows "
                    f"({int(i[k - 1])}, {int(j[k - 1])}); bonds must be sorted by (i, j) "
                    "without repeats (np.lexsort((j, i)) gives the order)")
        if self.prm.shape[0] != i.size or self.broken0.shape != i.shape:
            raise ValueError(f"bonds: prm has {self.prm.shape[0]} rows and broken0 "
                             f"{self.broken0.shape[0]} entries for {i.size} bonds")

    @property
    def n(self) -> int:
        return int(self.i.shape[0])


def _damage(v: View, eff: Effect) -> float:
    bst = v.state["bst"]
    nb = bst.shape[0]
    return float(np.count_nonzero(bst[:, BS["broken"]])) / nb if nb else 0.0


def _bond_broken(v: View, eff: Effect) -> np.ndarray | None:
    bst = v.state["bst"]
    return bst[:, BS["broken"]] != 0.0 if bst.shape[0] else None


class Bonds(Effect):
    """Parallel bonds (see module docstring).

    Parameters (``[effects.bonds]``): ``young_modulus`` E_b (Pa, > 0),
    ``stiffness_ratio`` k_n/k_s (> 0), ``radius_multiplier`` λ (default 1),
    ``tensile_strength`` σ_t (Pa, > 0), ``cohesion`` c (Pa, > 0),
    ``friction_angle_deg`` φ (default 0), ``gap`` (bonds form where the surface gap is
    at most ``gap`` × the smaller radius; default 0.1); option ``criterion``
    ("pc2004" or "summed").

    Examples
    --------
    >>> b = Bonds.from_table({"young_modulus": 1e9, "stiffness_ratio": 2.5,
    ...                       "tensile_strength": 1e6, "cohesion": 1e6})
    >>> b.options.get("criterion", "pc2004")
    'pc2004'
    """

    name: ClassVar[str] = "bonds"
    params: ClassVar[dict[str, Param]] = {
        "young_modulus": Param("Pa", "bond Young's modulus E_b", lo=0.0, lo_open=True),
        "stiffness_ratio": Param("-", "bond normal/shear stiffness ratio k_n/k_s", lo=0.0,
                                 lo_open=True),
        "radius_multiplier": Param("-", "bond half-width / smaller radius", default=1.0,
                                   lo=0.0, lo_open=True, hi=1.0),
        "tensile_strength": Param("Pa", "bond tensile strength", lo=0.0, lo_open=True),
        "cohesion": Param("Pa", "bond cohesion (shear strength at zero normal stress)",
                          lo=0.0, lo_open=True),
        "friction_angle_deg": Param("deg", "bond friction angle", default=0.0, lo=0.0,
                                    hi=90.0, hi_open=True),
        "gap": Param("-", "largest surface gap that is bonded, x smaller radius", default=0.1,
                     lo=0.0),
    }
    outputs: ClassVar[tuple[Output, ...]] = (
        Output("e_frag", "accumulator", "J", "elastic energy of the bonds at the step they "
               "broke"),
        Output("n_broken", "accumulator", "-", "bonds broken during the run"),
        Output("damage", "series", "-", "fraction of the bonds broken (initial damage "
               "included)", _damage),
        Output("fragmentation_energy", "series", "J", "elastic energy released by broken "
               "bonds", accumulated("e_frag")),
        Output("bond_broken", "snapshot", "-", "whether each bond (Result.bonds i, j) is "
               "broken; absent without bonds", _bond_broken),
    )
    options_allowed: ClassVar[tuple[str, ...]] = ("criterion",)
    doc: ClassVar[str] = __doc__ or ""

    def validate_options(self) -> None:
        crit = self.options.get("criterion", "pc2004")
        if crit not in ("pc2004", "linearpbond", "summed"):
            raise SceneError(
                f"effects.bonds.criterion = {crit!r}: valid values: pc2004, linearpbond, summed"
            )

    def build(self, x: np.ndarray, y: np.ndarray, r: np.ndarray, group: np.ndarray,
              bondable: np.ndarray, thickness: float) -> BondSet:
        """Bonds between touching bondable disks of the same group, with their springs."""
        from dem.neighbours import build_pair_list

        v = self.values
        rmin = float(r[bondable].min()) if bondable.any() else 0.0
        start, nbr = build_pair_list(x, y, r, v["gap"] * rmin)
        i = np.repeat(np.arange(x.shape[0]), np.diff(start))
        j = nbr
        gap = np.hypot(x[i] - x[j], y[i] - y[j]) - r[i] - r[j]
        keep = (gap <= v["gap"] * np.minimum(r[i], r[j])) & bondable[i] & bondable[j] & (
            group[i] == group[j])
        i, j = i[keep], j[keep]
        order = np.lexsort((j, i))
        i, j = i[order].astype(np.int64), j[order].astype(np.int64)
        rbar = v["radius_multiplier"] * np.minimum(r[i], r[j])
        area = 2.0 * rbar * thickness
        inertia = (2.0 * rbar) ** 3 * thickness / 12.0
        kbar_n = v["young_modulus"] / (r[i] + r[j])
        prm = np.zeros((i.shape[0], len(BPRM)))
        prm[:, BP["kn"]] = kbar_n * area
        prm[:, BP["ks"]] = kbar_n / v["stiffness_ratio"] * area
        prm[:, BP["km"]] = kbar_n * inertia
        prm[:, BP["area"]] = area
        prm[:, BP["inertia"]] = inertia
        prm[:, BP["rbar"]] = rbar
        prm[:, BP["sigma_t"]] = v["tensile_strength"]
        prm[:, BP["cohesion"]] = v["cohesion"]
        prm[:, BP["tan_phi"]] = math.tan(math.radians(v["friction_angle_deg"]))
        return BondSet(i=i, j=j, prm=prm, broken0=np.zeros(i.shape[0], bool))

    def setup_scene(self, scene: Any) -> None:
        """Find the bonds (``scene.bonds``, a :class:`BondSet`), then cut or weaken them
        along each particle set's declared joints."""
        p = scene.particles
        scene.bonds = self.build(p.x, p.y, p.radius, p.group, p.bondable, scene.thickness)
        for gname, ptable in (scene.raw.get("particles") or {}).items():
            _apply_joints(scene, gname, ptable)

    def engine_arrays(self, scene: Any) -> dict[str, np.ndarray]:
        bonds, n = scene.bonds, scene.n_particles
        if bonds.n and int(bonds.j.max()) >= n:
            raise ValueError(f"bonds: a bond joins disk j = {int(bonds.j.max())}; valid "
                             f"range [0, {n - 1}] for this scene's {n} disks")
        bst = np.zeros((bonds.n, len(BST)))
        bst[:, BS["broken"]] = bonds.broken0
        return {"bnd_i": bonds.i, "bnd_j": bonds.j, "bprm": kernel_table(bonds.prm),
                "bst": bst}

    @classmethod
    def placeholder_arrays(cls) -> dict[str, np.ndarray]:
        none = np.zeros(0, dtype=np.int64)
        return {"bnd_i": none, "bnd_j": none, "bprm": np.zeros((0, len(KERNEL_BPRM))),
                "bst": np.zeros((0, len(BST)))}

    def dt_limit(self, scene: Any) -> float:
        bonds = scene.bonds
        if bonds is None or bonds.n == 0:
            return math.inf
        m = scene.mass
        r = scene.particles.radius
        mi, mj = m[bonds.i], m[bonds.j]
        meff = mi * mj / (mi + mj)
        ii, ij = 0.5 * mi * r[bonds.i] ** 2, 0.5 * mj * r[bonds.j] ** 2
        ieff = ii * ij / (ii + ij)
        kn = bonds.prm[:, BP["kn"]]
        km = bonds.prm[:, BP["km"]]
        # the shear spring also loads rotation through the lever arm r: k_s r^2 / I
        ks = bonds.prm[:, BP["ks"]]
        w2 = np.maximum.reduce([kn / meff, km / ieff, ks / meff + ks * r[bonds.i] ** 2 / ii])
        return float(np.pi / np.sqrt(w2.max()))

    def kernel_params(self, scene: Any) -> dict[str, float]:
        return {}

    def code(self, scene: Any) -> dict[str, str]:
        summed = self.options.get("criterion", "pc2004") == "summed"
        if summed:
            crit = (
                "ftn = -fnb if fnb < 0.0 else 0.0\n"
                "brk = (ftn * bprm[b, BP_inv_ft_max] + abs(fsb) * bprm[b, BP_inv_fs_max]\n"
                "       + abs(mb) * bprm[b, BP_inv_m_max]) >= 1.0\n"
            )
        else:
            friction = "tau_max += fnb * bprm[b, BP_inv_area] * bprm[b, BP_tan_phi]\n"
            if self.options.get("criterion", "pc2004") == "pc2004":
                friction = "if fnb > 0.0:\n    " + friction  # compression only
            crit = (
                "sig = -fnb * bprm[b, BP_inv_area] + abs(mb) * bprm[b, BP_rbar_over_i]\n"
                "tau = abs(fsb) * bprm[b, BP_inv_area]\n"
                "tau_max = bprm[b, BP_cohesion]\n"
                + friction
                + "brk = sig >= bprm[b, BP_sigma_t] or tau >= tau_max\n"
            )
        loop = (
            "for b in range(nb):\n"
            "    if bst[b, BS_broken] != 0.0:\n"
            "        continue\n"
            "    i = np.uint64(bnd_i[b])\n    j = np.uint64(bnd_j[b])\n"
            "    dx = x[i] - x[j]\n    dy = y[i] - y[j]\n"
            "    inv = 1.0 / np.sqrt(dx * dx + dy * dy)\n"
            "    nx = dx * inv\n    ny = dy * inv\n    tx = -ny\n    ty = nx\n"
            "    dvx = vx[i] - vx[j]\n    dvy = vy[i] - vy[j]\n"
            "    ddot = -(dvx * nx + dvy * ny)\n"
            "    vt = dvx * tx + dvy * ty - (r[i] * w[i] + r[j] * w[j])\n"
            "    fnb = bst[b, BS_fn] + bprm[b, BP_kn] * ddot * dt\n"
            "    fsb = bst[b, BS_fs] - bprm[b, BP_ks] * vt * dt\n"
            "    mb = bst[b, BS_m] - bprm[b, BP_km] * (w[i] - w[j]) * dt\n"
            "    bst[b, BS_fn] = fnb\n    bst[b, BS_fs] = fsb\n    bst[b, BS_m] = mb\n"
            "    fxb_ = fnb * nx + fsb * tx\n    fyb_ = fnb * ny + fsb * ty\n"
            "    fx[i] += fxb_\n    fy[i] += fyb_\n    tq[i] += -r[i] * fsb + mb\n"
            "    fx[j] -= fxb_\n    fy[j] -= fyb_\n    tq[j] += -r[j] * fsb - mb\n"
            + "".join("    " + ln + "\n" for ln in crit.strip("\n").split("\n"))
            + "    if brk:\n"
            "        bst[b, BS_broken] = 1.0\n"
            "        acc[ACC_n_broken] += 1.0\n"
            "        acc[ACC_e_frag] += (0.5 * fnb * fnb / bprm[b, BP_kn] + 0.5 * fsb * fsb / bprm[b, BP_ks]\n"
            "                            + 0.5 * mb * mb / bprm[b, BP_km])\n"
        )
        return {
            "bond_loop": loop,
            "elastic_bonds": (
                "for b in range(bnd_i.shape[0]):\n"
                "    if bst[b, BS_broken] == 0.0:\n"
                "        e += (0.5 * bst[b, BS_fn] ** 2 / bprm[b, BP_kn] + 0.5 * bst[b, BS_fs] ** 2 / bprm[b, BP_ks]\n"
                "              + 0.5 * bst[b, BS_m] ** 2 / bprm[b, BP_km])\n"
            ),
        }


def _apply_joints(scene: Any, gname: str, ptable: dict[str, Any]) -> None:
    """Cut or weaken the bonds of particle set ``gname`` along its declared joints.

    ``joints`` is a named pattern — ``"zhao2018:T1"`` … ``"zhao2018:TJ6"`` (docs/scenes.md#s3-zhao2018;
    ``joint_spacing`` sets the spacing of the TJ sets) or ``"lin2022:T1"`` … ``"T6"`` (S4;
    ``joint_construction`` picks the construction of :func:`dem.joints.lin2022_joints`)
    — or a list of tables ``{point = [u, v], dip = "65W", width = 3e-3, strength = 1e6}``
    in the block frame (u along the length from the front, v up from the base; dip from
    the block normal, E/W toward the front/rear; no strength = debonded; see
    :mod:`dem.joints`).  Debonded bonds start broken (initial damage); weakened ones get
    the joint's tensile strength and cohesion.  TJ phases use their own random stream
    (seed, 1), so declaring joints does not change the packing.
    """
    spec = ptable.get("joints")
    if spec is None:
        return
    where = f"particles.{gname}.joints"
    from dem.joints import Joint, apply_joints, lin2022_joints, zhao2018_joints, zhao2018_rng

    frame = scene.frames.get(gname)
    if frame is None:
        raise SceneError(f"{where}: joints need a bonded_block particle set")
    length, height = frame["length"], frame["height"]
    try:
        if isinstance(spec, str):
            family, _, config = spec.partition(":")
            if not config and ptable.get("joint_family"):
                family, config = str(ptable["joint_family"]), spec
            if family == "zhao2018":
                rng = zhao2018_rng(scene.run.seed)
                joints = zhao2018_joints(config, length, height, rng=rng,
                                         spacing=ptable.get("joint_spacing"))
            elif family == "lin2022":
                joints = lin2022_joints(config, length, height, **(
                    {"construction": str(ptable["joint_construction"])}
                    if ptable.get("joint_construction") else {}))
            else:
                raise ValueError(f"{spec!r}: valid patterns zhao2018:T1..T6, zhao2018:TJ1..TJ6, "
                                 "lin2022:T1..T6, or a list of joint tables")
        else:
            joints = []
            for k, jt in enumerate(spec):
                jt = take_table(jt, {"point": ..., "dip": ..., "width": 3e-3, "strength": None,
                                "cohesion": None, "length": None}, f"{where}[{k}]")
                base = Joint.from_notation(str(jt["dip"]), tuple(float(c) for c in jt["point"]))
                joints.append(Joint(base.point, base.dip_deg, base.dip_dir, float(jt["width"]),
                                    jt["strength"], jt["cohesion"], jt["length"]))
    except ValueError as err:
        raise SceneError(f"{where} = {spec!r}: {err}") from None
    gid = scene.groups[gname]
    members = np.flatnonzero(scene.particles.group == gid)
    b = scene.bonds
    sel = np.flatnonzero(np.isin(b.i, members) & np.isin(b.j, members))
    li = np.searchsorted(members, b.i[sel])
    lj = np.searchsorted(members, b.j[sel])
    res = apply_joints(frame["u"], frame["v"], li, lj, joints, r=scene.particles.radius[members])
    b.broken0[sel] |= res.debonded
    st = ~np.isnan(res.strength_override)
    b.prm[sel[st], BP["sigma_t"]] = res.strength_override[st]
    co = ~np.isnan(res.cohesion_override)
    b.prm[sel[co], BP["cohesion"]] = res.cohesion_override[co]
    frame["joints"] = {"pattern": spec if isinstance(spec, str) else "custom",
                       "n_joints": len(joints), "n_pieces": int(res.n_pieces),
                       "n_fragments": int(res.n_fragments),
                       "initial_damage": float(res.initial_damage)}
