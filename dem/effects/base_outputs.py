"""The outputs every run has, whatever its effects: time, momentum, energies, rebuilds.

Declared once here with the same :class:`~dem.effects.base.Output` type the effects
use; :func:`dem.effects.series_info` lists them together with the effects' outputs.
The energy series sum what the effects declare: ``potential`` their potential-energy
terms (zero without gravity), ``dissipated_damping`` / ``dissipated_friction`` their
accumulators marked with that ``dissipation`` part, ``dissipated`` both.

Examples
--------
>>> [o.name for o in BASE_OUTPUTS if o.kind == "series"][:4]
['t', 'px', 'py', 'kinetic']
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dem.effects.base import Output, View


def _px(v: View, eff: Any) -> float:
    mob = v.mobile
    return float(np.sum(v.m[mob] * v.state["vx"][mob]))


def _py(v: View, eff: Any) -> float:
    mob = v.mobile
    return float(np.sum(v.m[mob] * v.state["vy"][mob]))


def _kinetic_rot(v: View, eff: Any) -> float:
    mob = v.mobile
    return 0.5 * float(np.sum(v.state["w"][mob] ** 2 / v.inv_I[mob])) if mob.any() else 0.0


def _kinetic(v: View, eff: Any) -> float:
    mob, vx, vy = v.mobile, v.state["vx"], v.state["vy"]
    return 0.5 * float(np.sum(v.m[mob] * (vx[mob] ** 2 + vy[mob] ** 2))) + _kinetic_rot(v, eff)


def _potential(v: View, eff: Any) -> float:
    terms = [o.value(v, e) for e in v.scene.effect_list() for o in e.outputs_of("potential")
             if o.present(e)]
    return sum(terms, 0.0)


def _dissipated(v: View, part: str) -> Any:
    """Sum of the accumulators marked ``dissipation = part``, in the canonical effect order
    (J)."""
    return sum(v.acc(o.name) for e in v.scene.effect_list() for o in e.outputs_of("accumulator")
               if o.dissipation == part)


def _group_px(v: View, eff: Any, sel: np.ndarray) -> float:
    return float(np.sum(v.m[sel] * v.state["vx"][sel]))


def _group_py(v: View, eff: Any, sel: np.ndarray) -> float:
    return float(np.sum(v.m[sel] * v.state["vy"][sel]))


def _copy(key: str) -> Any:
    def value(v: View, eff: Any) -> np.ndarray:
        return v.state[key].copy()

    return value


#: what every run produces (series in sample order, snapshot fields, events)
BASE_OUTPUTS: tuple[Output, ...] = (
    Output("t", "series", "s", "time of the sample", lambda v, e: v.t),
    Output("px", "series", "kg m/s", "total x momentum of the mobile disks", _px),
    Output("py", "series", "kg m/s", "total y momentum of the mobile disks", _py),
    Output("kinetic", "series", "J", "kinetic energy of the mobile disks, translation + "
           "rotation", _kinetic),
    Output("kinetic_rot", "series", "J", "rotational kinetic energy of the mobile disks",
           _kinetic_rot),
    Output("potential", "series", "J", "potential energy: sum of the effects' terms (m g y "
           "with gravity; zero without)", _potential),
    Output("elastic", "series", "J", "energy stored in the springs of contacts and bonds",
           lambda v, e: float(v.elastic())),
    Output("dissipated_damping", "series", "J", "energy dissipated by dashpots and damping "
           "(accumulated directly)", lambda v, e: float(_dissipated(v, "damping"))),
    Output("dissipated_friction", "series", "J", "energy dissipated by friction "
           "(accumulated directly)", lambda v, e: float(_dissipated(v, "friction"))),
    Output("dissipated", "series", "J", "all dissipated energy: dissipated_damping + "
           "dissipated_friction", lambda v, e: float(_dissipated(v, "damping")
                                                       + _dissipated(v, "friction"))),
    Output("px_<group>", "series", "kg m/s", "x momentum of the mobile disks of one particle "
           "set", _group_px),
    Output("py_<group>", "series", "kg m/s", "y momentum of the mobile disks of one particle "
           "set", _group_py),
    Output("t", "snapshot", "s", "time of the snapshot", lambda v, e: np.array(v.t)),
    Output("x", "snapshot", "m", "disk centre x", _copy("x")),
    Output("y", "snapshot", "m", "disk centre y", _copy("y")),
    Output("vx", "snapshot", "m/s", "disk velocity x", _copy("vx")),
    Output("vy", "snapshot", "m/s", "disk velocity y", _copy("vy")),
    Output("omega", "snapshot", "rad/s", "disk angular velocity", _copy("w")),
    Output("radius", "snapshot", "m", "disk radius", lambda v, e: v.r.copy()),
    Output("group", "snapshot", "-", "particle-set index of each disk",
           lambda v, e: v.group.copy()),
    Output("mass", "snapshot", "kg", "disk mass", lambda v, e: v.m.copy()),
    Output("neighbour_rebuilds", "event", "-", "rebuilds of the disk pair list",
           lambda v, e: int(v.counters["neighbour_rebuilds"])),
    Output("wall_rebuilds", "event", "-", "rebuilds of the disk-terrain list",
           lambda v, e: int(v.counters["wall_rebuilds"])),
)
