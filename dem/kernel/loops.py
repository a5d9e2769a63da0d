"""The loops a scene's effects fill: per-disk forces with the terrain contacts, the pair
loop, and the elastic energy of contacts.

Each builder returns the *serial* loop; the thread chunks' loops are rewrites of it
(:mod:`dem.kernel.passes`).  The terrain contact geometry is
:func:`dem.terrain_geometry.wall_contact` in the force loop and the energy alike.
"""

from __future__ import annotations

import textwrap
from typing import Any

from dem.kernel.layout import KernelLayout, uses_pair_list
from dem.kernel.snippets import indent


def slot(effects: list[Any], scene: Any, name: str, depth: int) -> str:
    """The fragments of all ``effects`` for slot ``name``, each headed by the effect's
    name, indented by ``depth`` columns ("" when none has one).

    Examples
    --------
    >>> import dem
    >>> scene = dem.load_scene("free_fall")
    >>> slot(scene.effect_list(), scene, "no_such_slot", 4)
    ''
    """
    parts = []
    for eff in effects:
        frag = eff.code(scene).get(name, "")
        if frag.strip():
            parts.append(indent(f"# -- {eff.name}\n" + textwrap.dedent(frag), depth))
    return "".join(parts)


def pair_loop(effects: list[Any], scene: Any, lay: KernelLayout) -> str:
    """Source of the loop over the half pair list (all disk–disk contact effects).

    Examples
    --------
    >>> import dem
    >>> scene = dem.load_scene("s1_kink")
    >>> effects = scene.effect_list()
    >>> from dem.kernel.layout import layout_for
    >>> pair_loop(effects, scene, layout_for(effects, scene)).splitlines()[0]
    'for i in range(n):'
    """
    if not uses_pair_list(effects):
        return ""
    vt_src = ("vt = dvx * tx + dvy * ty - (ri_ * w[i] + r[j] * w[j])\n"
              if lay.pair_friction else "")
    apart = slot(effects, scene, "pair_apart", 4)
    else_src = "else:\n" + apart if apart else ""
    return (
        "for i in range(n):\n"
        "    xi_ = x[i]\n    yi_ = y[i]\n    ri_ = r[i]\n"
        "    fxi = 0.0\n    fyi = 0.0\n    tqi = 0.0\n"
        "    for k in range(np.uint64(nl_start[i]), np.uint64(nl_start[i + 1])):\n"
        "        j = np.uint64(nl_j[k])\n"
        "        dx = xi_ - x[j]\n        dy = yi_ - y[j]\n"
        "        dsq = dx * dx + dy * dy\n"
        "        rs = ri_ + r[j]\n"
        "        if dsq < rs * rs:\n"
        "            dist = np.sqrt(dsq)\n"
        "            delta = rs - dist\n"
        "            if delta > max_overlap_frac * min(ri_, r[j]):\n"
        "                status[ST_CODE] = STATUS_OVERLAP\n"
        "                status[ST_STEP] = step\n"
        "                status[ST_PART] = i\n"
        "            inv = 1.0 / dist\n"
        "            nx = dx * inv\n            ny = dy * inv\n"
        "            tx = -ny\n            ty = nx\n"
        "            dvx = vx[i] - vx[j]\n            dvy = vy[i] - vy[j]\n"
        "            ddot = -(dvx * nx + dvy * ny)\n"
        "            meff = m[i] * m[j] / (m[i] + m[j])\n"
        + indent(vt_src, 12)
        + "            fn = 0.0\n            ft = 0.0\n"
        + slot(effects, scene, "pair", 12)
        # without friction ft is 0: 0.0 * tx cannot be folded away (IEEE), so do not write it
        + ("            fxp = fn * nx + ft * tx\n            fyp = fn * ny + ft * ty\n"
           if lay.pair_friction else "            fxp = fn * nx\n            fyp = fn * ny\n")
        + "            fxi += fxp\n            fyi += fyp\n"
        + ("            tqi -= ri_ * ft\n" if lay.pair_friction else "")
        + "            fx[j] -= fxp\n            fy[j] -= fyp\n"
        + ("            tq[j] -= r[j] * ft\n" if lay.pair_friction else "")
        + slot(effects, scene, "pair_after", 12)
        + indent(else_src, 8)
        + "    fx[i] += fxi\n    fy[i] += fyi\n"
        + ("    tq[i] += tqi\n" if lay.pair_friction else "")
    )


#: the loop over disk ``i``'s wall-list entries ``kk`` (segment ``s``) with the contact
#: geometry of :func:`dem.terrain_geometry.wall_contact`; ``cx_, cy_`` the centre in the
#: terrain's frame (``tux, tuy`` its displacement)
_WALL_ENTRIES = (
    "cx_ = x[i] - tux\ncy_ = y[i] - tuy\n"
    "for kk in range(wl_start[i], wl_start[i + 1]):\n"
    "    s = wl_seg[kk]\n"
    "    touch, delta, nx, ny, dx, dy, dsq = wall_contact(cx_, cy_, r[i], seg, s)\n"
)


def particle_forces(effects: list[Any], scene: Any, lay: KernelLayout, moving: bool) -> str:
    """Per-disk part of a force evaluation for disk ``i``: reset, body forces, terrain.

    Examples
    --------
    >>> import dem
    >>> scene = dem.load_scene("s1_kink")
    >>> effects = scene.effect_list()
    >>> from dem.kernel.layout import layout_for
    >>> src = particle_forces(effects, scene, layout_for(effects, scene), False)
    >>> src.splitlines()[:2], "wall_contact(" in src
    (['fx[i] = 0.0', 'fy[i] = 0.0'], True)
    """
    names = {e.name for e in effects}
    torque = lay.pair_friction or lay.wall_friction or "bonds" in names
    src = "fx[i] = 0.0\nfy[i] = 0.0\n" + ("tq[i] = 0.0\n" if torque else "")
    src += slot(effects, scene, "reset", 0) + slot(effects, scene, "body_i", 0)
    if "terrain" not in names:
        return src
    vt_src = "vt = dvx * tx + dvy * ty - r[i] * w[i]\n" if lay.wall_friction else ""
    apart = slot(effects, scene, "wall_apart", 4)
    else_src = "else:\n" + apart if apart else ""
    src += (
        _WALL_ENTRIES
        + "    if touch:\n"
        "        if delta > max_overlap_frac * r[i]:\n"
        "            status[ST_CODE] = STATUS_OVERLAP\n"
        "            status[ST_STEP] = step\n"
        "            status[ST_PART] = i\n"
        "        tx = -ny\n        ty = nx\n"
        "        dvx = vx[i] - tvx\n        dvy = vy[i] - tvy\n"
        "        ddot = -(dvx * nx + dvy * ny)\n"
        + indent(vt_src, 8)
        + "        fn = 0.0\n        ft = 0.0\n"
        + slot(effects, scene, "wall", 8)
        + ("        fxw = fn * nx + ft * tx\n        fyw = fn * ny + ft * ty\n"
           if lay.wall_friction else "        fxw = fn * nx\n        fyw = fn * ny\n")
        + "        fx[i] += fxw\n        fy[i] += fyw\n"
        + ("        tq[i] -= r[i] * ft\n" if lay.wall_friction else "")
        + ("        acc[ACC_w_ext] += (fxw * tvx + fyw * tvy) * dt\n" if moving else "")
        + slot(effects, scene, "wall_after", 8)
        + "        if seg[s, SEG_tag] == TAG_FLOOR and status[ST_FIRST_FLOOR_STEP] < 0:\n"
        "            status[ST_FIRST_FLOOR_STEP] = step\n"
        "            record_floor_contact(m, vx, vy, acc, t)\n"
        + indent(else_src, 4)
    )
    return src


def elastic_pairs(effects: list[Any], scene: Any) -> str:
    """The energy of the pair contacts' springs (``e +=`` of the ``elastic_pair`` slot)."""
    frag = "".join(e.code(scene).get("elastic_pair", "") for e in effects)
    if not frag.strip():
        return ""
    return (
        "for i in range(n):\n"
        "    for k in range(np.uint64(nl_start[i]), np.uint64(nl_start[i + 1])):\n"
        "        j = np.uint64(nl_j[k])\n"
        "        dx = x[i] - x[j]\n        dy = y[i] - y[j]\n"
        "        rs = r[i] + r[j]\n"
        "        dsq = dx * dx + dy * dy\n"
        "        if dsq < rs * rs:\n"
        "            delta = rs - np.sqrt(dsq)\n"
        "            meff = m[i] * m[j] / (m[i] + m[j])\n"
        + indent(frag, 12)
    )


def elastic_walls(effects: list[Any], scene: Any) -> str:
    """The energy of the terrain contacts' springs (``elastic_wall`` slot), at exactly
    the contacts of the force loop (:func:`particle_forces`)."""
    frag = "".join(e.code(scene).get("elastic_wall", "") for e in effects)
    if not frag.strip():
        return ""
    return ("for i in range(n):\n"
            + indent(_WALL_ENTRIES + "    if touch:\n", 4)
            + indent(frag, 12))
