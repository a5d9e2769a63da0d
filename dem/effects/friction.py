"""Coulomb friction between disks with a tangential spring history (Cundall–Strack).

The tangential displacement ξ of each contact is integrated from the relative
tangential velocity (including rotation), F_t = −k_t ξ − c_t v_t, capped at
|F_t| ≤ μ F_n; when the cap binds the spring is reset to ξ = −(F_t + c_t v_t)/k_t.
Dissipation is accumulated directly as the work of the tangential force (trapezoidal
in the force, so an elastic stick phase dissipates nothing) less Δ(½ k_t ξ²); the energy left
in a spring when its contact opens is counted as dissipated.
"""

from __future__ import annotations

from typing import Any, ClassVar

from dem.effects.base import Effect, Output, Param, accumulated


class Friction(Effect):
    """Disk–disk tangential spring + Coulomb limit.

    Parameters (``[effects.friction]``): ``mu`` (≥ 0), ``stiffness_ratio`` k_t/k_n
    (default 2/7, LAMMPS's default), ``damping_ratio`` ζ_t of a tangential dashpot
    c_t = 2 ζ_t sqrt(m* k_t) (default 0).

    Examples
    --------
    >>> Friction.from_table({"mu": 0.5}).values["stiffness_ratio"]
    0.2857142857142857
    """

    name: ClassVar[str] = "friction"
    params: ClassVar[dict[str, Param]] = {
        "mu": Param("-", "Coulomb friction coefficient", lo=0.0),
        "stiffness_ratio": Param("-", "tangential/normal stiffness k_t/k_n", default=2.0 / 7.0,
                                 lo=0.0, lo_open=True, hi=10.0),
        "damping_ratio": Param("-", "tangential dashpot damping ratio", default=0.0, lo=0.0,
                               hi=1.0, hi_open=True),
    }
    needs: ClassVar[tuple[str, ...]] = ("contact",)
    outputs: ClassVar[tuple[Output, ...]] = (
        Output("e_fric", "accumulator", "J", "work of disk-disk friction less the change "
               "of its spring energy", dissipation="friction"),
        Output("dissipated_friction_pairs", "series", "J",
               "energy dissipated by disk-disk friction", accumulated("e_fric")),
    )
    doc: ClassVar[str] = __doc__ or ""

    def kernel_params(self, scene: Any) -> dict[str, float]:
        kn = scene.effects["contact"].values["stiffness"]
        # c_t = 2 zeta_t sqrt(m* k_t) = [2 zeta_t sqrt(k_t/k_n)] sqrt(m* k_n): the bracket is
        # constant and sqrt(m* k_n) is already computed by the contact effect (sqmk)
        return {
            "mu": self.values["mu"],
            "kt": self.values["stiffness_ratio"] * kn,
            "ctf": 2.0 * self.values["damping_ratio"] * self.values["stiffness_ratio"] ** 0.5,
        }

    def code(self, scene: Any) -> dict[str, str]:
        damp = self.values["damping_ratio"] > 0.0
        ct = "ct = P_friction_ctf * sqmk\n" if damp else "ct = 0.0\n"
        return {
            "pair": (
                "xi0 = nl_xi[k, H_xi]\n"
                "xit = xi0 + vt * dt\n"
                + ct +
                "ft = -P_friction_kt * xit - ct * vt\n"
                "fmax = P_friction_mu * fn\n"
                "if ft > fmax:\n"
                "    ft = fmax\n"
                "    xit = -(ft + ct * vt) / P_friction_kt\n"
                "elif ft < -fmax:\n"
                "    ft = -fmax\n"
                "    xit = -(ft + ct * vt) / P_friction_kt\n"
                "nl_xi[k, H_xi] = xit\n"
                "acc[ACC_e_fric] += (-0.5 * (ft - P_friction_kt * xi0 - ct * vt) * vt * dt\n"
                "                    - 0.5 * P_friction_kt * (xit * xit - xi0 * xi0))\n"
            ),
            "pair_apart": (
                "if nl_xi[k, H_xi] != 0.0:\n"
                "    acc[ACC_e_fric] += 0.5 * P_friction_kt * nl_xi[k, H_xi] * nl_xi[k, H_xi]\n"
                "    nl_xi[k, H_xi] = 0.0\n"
            ),
            "elastic_pair": "e += 0.5 * P_friction_kt * nl_xi[k, H_xi] * nl_xi[k, H_xi]\n",
        }
