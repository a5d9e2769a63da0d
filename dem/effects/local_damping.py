"""Local (Cundall) non-viscous damping, as in PFC and many bonded-particle studies.

Each force and torque component of a disk is reduced by a fraction α of its own
magnitude against the direction of motion: F_d = −α |F| sign(v) (and likewise for the
torque with ω).  It removes energy from quasi-static oscillations without a velocity
scale; α is dimensionless (Lin et al. 2022 use 0.06).  The damping work is accumulated
as ½ dt v_{n+½}·(F_d,n + F_d,n+1), second order like the dashpot's (the previous
damping force is kept per disk).

With the option ``until`` (s) the damping acts only while t < until: a settle stage with
its own damping, as PFC users form an initial stress field under gravity with local
damping and then switch it off for the dynamic stage (the S5 scene settles so before its
shaking starts).  Without ``until`` it acts for the whole run.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

from dem.effects.base import Effect, Output, Param, accumulated


class LocalDamping(Effect):
    """Cundall local damping.

    Parameters (``[effects.local_damping]``): ``alpha`` (in [0, 1), default 0.06); option
    ``until`` (s, ≥ 0): the damping acts only while t < until (absent: the whole run).

    Examples
    --------
    >>> LocalDamping.from_table({"alpha": 0.06}).values["alpha"]
    0.06
    >>> LocalDamping.from_table({"alpha": 0.7, "until": 30.0}).kernel_params(None)["until"]
    30.0
    """

    name: ClassVar[str] = "local_damping"
    params: ClassVar[dict[str, Param]] = {
        "alpha": Param("-", "local damping coefficient", default=0.06, lo=0.0, hi=1.0,
                       hi_open=True),
    }
    particle_fields: ClassVar[tuple[str, ...]] = ("ld_fx", "ld_fy", "ld_tq")
    outputs: ClassVar[tuple[Output, ...]] = (
        Output("e_local", "accumulator", "J", "work of the local damping forces",
               dissipation="damping"),
        Output("dissipated_local_damping", "series", "J",
               "energy dissipated by local damping", accumulated("e_local")),
    )
    # ``until`` is an option, not a parameter: absent means "no end" (a parameter must be
    # finite), and a scene without it keeps its table and hash
    options_allowed: ClassVar[tuple[str, ...]] = ("until",)
    doc: ClassVar[str] = __doc__ or ""

    def validate_options(self) -> None:
        if "until" in self.options:
            self.options["until"] = Param("s", "end of the local damping", lo=0.0).check(
                "effects.local_damping.until", self.options["until"])

    def kernel_params(self, scene: Any) -> dict[str, float]:
        return {**self.values, "until": float(self.options.get("until", math.inf))}

    def code(self, scene: Any) -> dict[str, str]:
        return {
            "post": (
                "for i in range(n if t < P_local_damping_until else 0):\n"
                "    fdx = -P_local_damping_alpha * abs(fx[i]) * np.sign(vx[i])\n"
                "    fdy = -P_local_damping_alpha * abs(fy[i]) * np.sign(vy[i])\n"
                "    fdt = -P_local_damping_alpha * abs(tq[i]) * np.sign(w[i])\n"
                "    acc[ACC_e_local] -= 0.5 * dt * (vx[i] * (pf[i, PF_ld_fx] + fdx)\n"
                "                               + vy[i] * (pf[i, PF_ld_fy] + fdy)\n"
                "                               + w[i] * (pf[i, PF_ld_tq] + fdt))\n"
                "    pf[i, PF_ld_fx] = fdx\n    pf[i, PF_ld_fy] = fdy\n    pf[i, PF_ld_tq] = fdt\n"
                "    fx[i] += fdx\n    fy[i] += fdy\n    tq[i] += fdt\n"
            ),
        }
