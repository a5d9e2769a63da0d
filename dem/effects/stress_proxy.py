"""The De Blasio–Crosta stress proxy (SI Eq. 3).

σ_i = (Σ_j |T_ij| + |Z_i|) / (2 R_i T): the sum of the magnitudes of the contact
forces T_ij on disk i plus the magnitude of its total terrain force Z_i, divided by
the disk's diametral section 2 R T (T the disk thickness).  The SI's literal formula
puts Z_i inside the sum over j; we read it as added once (our choice, docs/model.md#stress-proxy).
The running maximum over the run, with its position and time, is tracked.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from dem.effects.base import Effect, Output, Param, View


def _peak(v: View, eff: Effect) -> dict[str, float]:
    return {"sigma": float(v.acc("sigma_max")), "x": float(v.acc("sigma_max_x")),
            "y": float(v.acc("sigma_max_y")), "t": float(v.acc("sigma_max_t"))}


class StressProxy(Effect):
    """Per-disk stress proxy σ_i (Pa) and its running maximum.

    Parameter ``arrival_threshold`` (Pa, default 0 = off): when set, each disk's first
    time with σ_i above it is kept (snapshot field ``stress_arrival_time``; 0 = not yet),
    from which the speed of a force front can be fitted (:mod:`dem.observables.force_front`).

    Examples
    --------
    >>> StressProxy.from_table({}).name
    'stress_proxy'
    """

    name: ClassVar[str] = "stress_proxy"
    params: ClassVar[dict[str, Param]] = {
        "arrival_threshold": Param("Pa", "record each disk's first time with sigma above this "
                                   "(0 = off); gives the arrival of a force front", default=0.0,
                                   lo=0.0),
    }
    needs: ClassVar[tuple[str, ...]] = ("contact",)
    particle_fields: ClassVar[tuple[str, ...]] = ("sp_sum", "zx", "zy", "sigma", "t_arrival")
    outputs: ClassVar[tuple[Output, ...]] = (
        Output("sigma_max", "accumulator", "Pa", "largest sigma_i so far"),
        Output("sigma_max_x", "accumulator", "m", "x of the disk where it was reached"),
        Output("sigma_max_y", "accumulator", "m", "y of the disk where it was reached"),
        Output("sigma_max_t", "accumulator", "s", "time it was reached"),
        Output("stress_proxy_max", "series", "Pa", "largest stress proxy sigma_i at the sample",
               lambda v, e: float(np.max(v.pf("sigma"), initial=0.0))),
        Output("stress_proxy", "snapshot", "Pa", "stress proxy sigma_i of each disk",
               lambda v, e: v.pf("sigma").copy()),
        Output("stress_arrival_time", "snapshot", "s", "first time sigma_i exceeded "
               "arrival_threshold (0 = not yet)", lambda v, e: v.pf("t_arrival").copy(),
               when=lambda e: e.values["arrival_threshold"] > 0),
        Output("stress_proxy_peak", "event", "", "largest sigma_i of the run (sigma, Pa) with "
               "its position x, y (m) and time t (s)", _peak),
    )
    doc: ClassVar[str] = __doc__ or ""

    def kernel_params(self, scene: Any) -> dict[str, float]:
        return {"thickness": scene.thickness, "threshold": self.values["arrival_threshold"]}

    def code(self, scene: Any) -> dict[str, str]:
        return {
            "reset": (
                "pf[i, PF_sp_sum] = 0.0\npf[i, PF_zx] = 0.0\npf[i, PF_zy] = 0.0\n"
            ),
            "pair_after": (
                "fmag = np.sqrt(fxp * fxp + fyp * fyp)\n"
                "pf[i, PF_sp_sum] += fmag\npf[j, PF_sp_sum] += fmag\n"
            ),
            "wall_after": "pf[i, PF_zx] += fxw\npf[i, PF_zy] += fyw\n",
            "post": (
                "for i in range(n):\n"
                "    sig = (pf[i, PF_sp_sum] + np.sqrt(pf[i, PF_zx] ** 2 + pf[i, PF_zy] ** 2))"
                " / (2.0 * r[i] * P_stress_proxy_thickness)\n"
                "    pf[i, PF_sigma] = sig\n"
                "    if sig > acc[ACC_sigma_max]:\n"
                "        acc[ACC_sigma_max] = sig\n"
                "        acc[ACC_sigma_max_x] = x[i]\n"
                "        acc[ACC_sigma_max_y] = y[i]\n"
                "        acc[ACC_sigma_max_t] = t\n"
                + ("    if sig > P_stress_proxy_threshold and pf[i, PF_t_arrival] == 0.0:\n"
                   "        pf[i, PF_t_arrival] = t\n" if self.values["arrival_threshold"] > 0 else "")
            ),
        }
