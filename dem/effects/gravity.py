"""Gravity: a uniform body force −m g ŷ on every mobile disk."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from dem.effects.base import Effect, Output, Param, View


def _potential_energy(v: View, eff: Effect) -> float:
    """Σ m g y over the mobile disks (J)."""
    mob = v.mobile
    return eff.values["g"] * float(np.sum(v.m[mob] * v.state["y"][mob]))


class Gravity(Effect):
    """Uniform gravity along −y.

    Parameters (``[effects.gravity]``): ``g`` (m/s², default 9.81; ≥ 0).
    Provides the potential energy series Σ m g y.

    Examples
    --------
    >>> Gravity.from_table({"g": 1962.0}).values["g"]
    1962.0
    """

    name: ClassVar[str] = "gravity"
    params: ClassVar[dict[str, Param]] = {
        "g": Param("m/s^2", "gravitational acceleration along -y", default=9.81, lo=0.0),
    }
    outputs: ClassVar[tuple[Output, ...]] = (
        Output("gravity", "potential", "J", "gravitational potential energy sum(m g y) of "
               "the mobile disks", _potential_energy),
    )
    doc: ClassVar[str] = "Uniform gravity along -y; potential energy sum(m g y)."

    def code(self, scene: Any) -> dict[str, str]:
        return {"body_i": "fy[i] -= m[i] * P_gravity_g\n"}
