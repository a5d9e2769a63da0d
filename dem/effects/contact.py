"""Normal contact between disks: linear spring plus a dashpot set by a restitution.

F_n = k_n δ + c_n δ̇ with c_n = 2 ζ sqrt(m* k_n), ζ = −ln e / sqrt(π² + ln² e)
(docs/model.md#damping-from-restitution), clamped at F_n ≥ 0 so that the dashpot never pulls at the
end of a contact.  The dashpot work work is accumulated as dissipation with the
force of each step weighted by the overlap rates of the two half-steps it acts over,
½ dt δ̇_{n+½} (F_d,n + F_d,n+1) — second order, so the energy balance closes to the
integrator's accuracy (the previous dashpot force is kept in the contact history).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from dem.effects.base import Effect, Output, Param, accumulated, restitution_from_damping_key
from dem.laws import contact_time, damping_ratio


class Contact(Effect):
    """Disk–disk normal contact (linear spring–dashpot, never attractive).

    Parameters (``[effects.contact]``): ``stiffness`` k_n (N/m, > 0), ``restitution``
    e (in (0, 1]).  Stable time scale: the contact time of the lightest pair.

    Examples
    --------
    >>> c = Contact.from_table({"stiffness": 1e5, "restitution": 0.5})
    >>> round(c.kernel_params(None)["zeta"], 4)
    0.2553
    """

    name: ClassVar[str] = "contact"
    params: ClassVar[dict[str, Param]] = {
        "stiffness": Param("N/m", "normal spring stiffness k_n", lo=0.0, lo_open=True),
        "restitution": Param("-", "normal coefficient of restitution e", lo=0.0, hi=1.0,
                             lo_open=True),
    }
    outputs: ClassVar[tuple[Output, ...]] = (
        Output("e_damp", "accumulator", "J", "work of the disk-disk dashpots",
               dissipation="damping"),
        Output("dissipated_dashpot_pairs", "series", "J",
               "energy dissipated by the disk-disk dashpots", accumulated("e_damp")),
    )
    doc: ClassVar[str] = __doc__ or ""

    @classmethod
    def preprocess(cls, table: dict[str, Any]) -> dict[str, Any]:
        return restitution_from_damping_key("contact", table)

    def kernel_params(self, scene: Any) -> dict[str, float]:
        return {"kn": self.values["stiffness"], "zeta": damping_ratio(self.values["restitution"])}

    def dt_limit(self, scene: Any) -> float:
        m = np.sort(scene.mass[scene.particles.mobile]) if scene.n_particles else []
        if len(m) < 2:
            return math.inf
        meff = m[0] * m[1] / (m[0] + m[1])
        return contact_time(self.values["stiffness"], meff, self.values["restitution"])

    def code(self, scene: Any) -> dict[str, str]:
        return {
            "pair": (
                "sqmk = np.sqrt(meff * P_contact_kn)\n"
                "fn = P_contact_kn * delta + 2.0 * P_contact_zeta * sqmk * ddot\n"
                "if fn < 0.0:\n    fn = 0.0\n"
                "fd = fn - P_contact_kn * delta\n"
                "acc[ACC_e_damp] += 0.5 * dt * ddot * (nl_xi[k, H_fd] + fd)\n"
                "nl_xi[k, H_fd] = fd\n"
            ),
            "pair_apart": (
                "if nl_xi[k, H_fd] != 0.0:\n"
                "    acc[ACC_e_damp] -= (0.5 * dt * nl_xi[k, H_fd] * ((vx[i] - vx[j]) * dx\n"
                "                        + (vy[i] - vy[j]) * dy) / np.sqrt(dsq))\n"
                "    nl_xi[k, H_fd] = 0.0\n"
            ),
            "elastic_pair": "e += 0.5 * P_contact_kn * delta * delta\n",
        }
