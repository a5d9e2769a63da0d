"""Contact between disks and the terrain (polyline segments, two-sided).

Same laws as the disk–disk contact — linear spring, dashpot from a restitution,
clamped at F_n ≥ 0, Coulomb friction with a tangential spring — with the terrain's
own parameters, which each terrain part may override (e.g. a frictionless slope and
a μ = 0.577 floor).  The contact point is the nearest point of a segment; a shared
vertex is handled once (by the segment that ends there, and only when the disk lies
beyond both neighbouring segments), so a disk on a convex break is not pushed twice.
The first contact with a segment tagged ``floor`` is recorded (time and momentum):
it defines p_h0 of the momentum boost (docs/model.md#momentum-boost-dem).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from dem.effects.base import (
    Effect,
    Output,
    Param,
    SceneError,
    View,
    accumulated,
    restitution_from_damping_key,
)
from dem.laws import contact_time
from dem.tables import SEG


def _first_floor_contact(v: View, eff: Effect) -> dict[str, float] | None:
    k = int(v.counters["first_floor_step"])
    if k < 0:
        return None
    return {"step": k, "t": float(v.acc("first_floor_t")), "px": float(v.acc("first_floor_px")),
            "py": float(v.acc("first_floor_py"))}


class Terrain(Effect):
    """Disk–terrain contact.

    Parameters (``[effects.terrain]``): ``stiffness`` (N/m, > 0), ``restitution``
    (in (0, 1]), ``friction`` μ (≥ 0, default 0), ``stiffness_ratio`` k_t/k_n
    (default 2/7).  Terrain parts may override ``stiffness``, ``restitution`` and
    ``friction``.

    Examples
    --------
    >>> Terrain.from_table({"stiffness": 1e5, "restitution": 0.5}).values["friction"]
    0.0
    """

    name: ClassVar[str] = "terrain"
    params: ClassVar[dict[str, Param]] = {
        "stiffness": Param("N/m", "terrain normal stiffness", lo=0.0, lo_open=True),
        "restitution": Param("-", "terrain restitution", lo=0.0, hi=1.0, lo_open=True),
        "friction": Param("-", "terrain Coulomb friction (default for all parts)", default=0.0,
                          lo=0.0),
        "stiffness_ratio": Param("-", "tangential/normal stiffness k_t/k_n", default=2.0 / 7.0,
                                 lo=0.0, lo_open=True, hi=10.0),
    }
    outputs: ClassVar[tuple[Output, ...]] = (
        Output("e_damp_wall", "accumulator", "J", "work of the disk-terrain dashpots",
               dissipation="damping"),
        Output("e_fric_wall", "accumulator", "J", "work of disk-terrain friction less the "
               "change of its spring energy", dissipation="friction"),
        Output("wall_fx", "accumulator", "N", "total terrain force on the disks, x (this step)"),
        Output("wall_fy", "accumulator", "N", "total terrain force on the disks, y (this step)"),
        Output("dissipated_dashpot_terrain", "series", "J",
               "energy dissipated by the disk-terrain dashpots", accumulated("e_damp_wall")),
        Output("dissipated_friction_terrain", "series", "J",
               "energy dissipated by disk-terrain friction", accumulated("e_fric_wall")),
        Output("terrain_fx", "series", "N", "total terrain force on the disks, x",
               accumulated("wall_fx")),
        Output("terrain_fy", "series", "N", "total terrain force on the disks, y",
               accumulated("wall_fy")),
        Output("first_floor_contact", "event", "",
               "first contact with a floor segment: step, t (s), px, py (kg m/s, all mobile "
               "disks, exact at that step)", _first_floor_contact),
    )
    doc: ClassVar[str] = __doc__ or ""

    def setup_scene(self, scene: Any) -> None:
        if not scene.terrain:
            raise SceneError("effects.terrain is declared but the scene has no [terrain]")

    def has_friction(self, scene: Any) -> bool:
        seg = scene.segment_table()
        return bool(np.any(seg[:, SEG["mu"]] > 0.0))

    @classmethod
    def preprocess(cls, table: dict[str, Any]) -> dict[str, Any]:
        return restitution_from_damping_key("terrain", table)

    def kernel_params(self, scene: Any) -> dict[str, float]:
        return {}

    def dt_limit(self, scene: Any) -> float:
        if scene.n_particles == 0 or scene.segment_table().shape[0] == 0:
            return math.inf
        seg = scene.segment_table()
        m = float(np.min(scene.mass[scene.particles.mobile], initial=np.inf))
        if not math.isfinite(m):
            return math.inf
        out = math.inf
        for kn, e in {(float(a), float(b)) for a, b in zip(seg[:, SEG["kn"]], scene.segment_restitution(), strict=True)}:
            out = min(out, contact_time(kn, m, e))
        return out

    def code(self, scene: Any) -> dict[str, str]:
        fric = self.has_friction(scene)
        out = {
            "step_begin": "acc[ACC_wall_fx] = 0.0\nacc[ACC_wall_fy] = 0.0\n",
            "wall_after": "acc[ACC_wall_fx] += fxw\nacc[ACC_wall_fy] += fyw\n",
            "wall": (
                "kw = seg[s, SEG_kn]\n"
                "fn = kw * delta + 2.0 * seg[s, SEG_zeta] * np.sqrt(m[i] * kw) * ddot\n"
                "if fn < 0.0:\n    fn = 0.0\n"
                "fd = fn - kw * delta\n"
                "acc[ACC_e_damp_wall] += 0.5 * dt * ddot * (wl_xi[kk, HW_fd] + fd)\n"
                "wl_xi[kk, HW_fd] = fd\n"
            ),
            "wall_apart": (
                "if wl_xi[kk, HW_fd] != 0.0:\n"
                "    if dsq > 0.0:\n"
                "        acc[ACC_e_damp_wall] -= (0.5 * dt * wl_xi[kk, HW_fd] * ((vx[i] - tvx) * dx\n"
                "                                 + (vy[i] - tvy) * dy) / np.sqrt(dsq))\n"
                "    wl_xi[kk, HW_fd] = 0.0\n"
            ),
            "elastic_wall": "e += 0.5 * seg[s, SEG_kn] * delta * delta\n",
        }
        if fric:
            out["wall"] += (
                "ktw = seg[s, SEG_kt]\n"
                "xi0 = wl_xi[kk, HW_xi]\n"
                "xit = xi0 + vt * dt\n"
                "ft = -ktw * xit\n"
                "fmax = seg[s, SEG_mu] * fn\n"
                "if ft > fmax:\n"
                "    ft = fmax\n"
                "    xit = -ft / ktw\n"
                "elif ft < -fmax:\n"
                "    ft = -fmax\n"
                "    xit = -ft / ktw\n"
                "wl_xi[kk, HW_xi] = xit\n"
                "acc[ACC_e_fric_wall] += (-0.5 * (ft - ktw * xi0) * vt * dt\n"
                "                         - 0.5 * ktw * (xit * xit - xi0 * xi0))\n"
            )
            out["wall_apart"] += (
                "if wl_xi[kk, HW_xi] != 0.0:\n"
                "    acc[ACC_e_fric_wall] += 0.5 * seg[s, SEG_kt] * wl_xi[kk, HW_xi] * wl_xi[kk, HW_xi]\n"
                "    wl_xi[kk, HW_xi] = 0.0\n"
            )
            out["elastic_wall"] += "e += 0.5 * seg[s, SEG_kt] * wl_xi[kk, HW_xi] * wl_xi[kk, HW_xi]\n"
        return out
