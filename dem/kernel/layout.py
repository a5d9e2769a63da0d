"""The kernel's layout: every integer name that the generated source and the engine share.

The fixed slots (status, team control, motion block) and the shared tables of
:mod:`dem.tables` are defined here once; a scene's own columns (scratch fields,
accumulators, parameters, contact history) come from its effects (:func:`layout_for`).
:meth:`KernelLayout.constants` is the one table of them all, and every generated kernel
declares exactly that table (:meth:`KernelLayout.constants_source`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from dem.tables import BP, BS, SEG, TAGS

#: slots of the int64 array ``status`` (error code, step and disk of an error, rebuild
#: counts, the step of the first floor contact, steps done by the last call)
ST_CODE, ST_STEP, ST_PART, ST_REBUILDS, ST_FIRST_FLOOR_STEP, ST_STEPS_DONE, ST_WALL_REBUILDS = (
    range(7))
#: values of ``status[ST_CODE]``
STATUS_OK, STATUS_NAN, STATUS_OVERLAP = range(3)
#: team control slots (``ctl``): steps done when the region closed, whether it closed
#: for a neighbour rebuild, whether the threads failed to meet (``rendezvous``)
CTL_IT, CTL_REBUILD, CTL_FAILED = range(3)
CTL_SIZE = 4

#: the constants above by name (each is written once, above)
FIXED_CONSTANTS = {name: value for name, value in dict(globals()).items()
                   if name.startswith(("ST_", "STATUS_", "CTL_")) and isinstance(value, int)}

#: the per-disk values the team kernel's threads write in their step loop, in the order
#: of the columns of its motion block ``mblock_`` (one 64-byte row per disk; the engine's
#: arrays of these names are then views of its columns)
MOTION_COLUMNS = ("x", "y", "vx", "vy", "w", "fx", "fy", "tq")

#: accumulators always present
BASE_ACC = ("first_floor_px", "first_floor_py", "first_floor_t")


def _named(prefix: str, table: dict[str, int]) -> dict[str, int]:
    return {f"{prefix}{k}": v for k, v in table.items()}


@dataclass(frozen=True)
class KernelLayout:
    """Index maps shared between the generated kernel and the engine.

    ``pf`` the columns of the per-disk scratch ``pf``, ``acc`` the run accumulators,
    ``prm`` the kernel parameters (``P_<effect>_<key>``); ``pair_history``/``wall_history``
    name the columns of the per-contact history arrays (``nl_xi``, ``wl_xi``): ``"fd"``
    the previous dashpot force (contact/terrain), ``"xi"`` the tangential spring
    (friction); only the columns of declared effects exist.

    Examples
    --------
    >>> lay = KernelLayout(pf={}, acc={"e": 0}, prm={"P_g_g": 0}, pair_friction=False,
    ...                    wall_friction=False, pair_history={"fd": 0}, wall_history={"fd": 0})
    >>> lay.constants()["ACC_e"], lay.constants()["ST_CODE"], lay.bind_source()
    (0, 0, '    P_g_g = prm[0]\\n')
    """

    pf: dict[str, int]
    acc: dict[str, int]
    prm: dict[str, int]
    pair_friction: bool
    wall_friction: bool
    pair_history: dict[str, int]
    wall_history: dict[str, int]

    def constants(self) -> dict[str, int]:
        """Every integer constant the kernel's source names, by name: the fixed slots,
        the motion block's columns (``MB_``), the terrain tags (``TAG_``), the segment,
        bond-parameter and bond-state columns (``SEG_``, ``BP_``, ``BS_``) and this
        layout's scratch fields, accumulators and history columns (``PF_``, ``ACC_``,
        ``H_``, ``HW_``)."""
        return {
            **FIXED_CONSTANTS,
            **_named("MB_", {name: k for k, name in enumerate(MOTION_COLUMNS)}),
            **_named("TAG_", {k.upper(): v for k, v in TAGS.items()}),
            **_named("PF_", self.pf), **_named("ACC_", self.acc), **_named("SEG_", SEG),
            **_named("H_", self.pair_history), **_named("HW_", self.wall_history),
            **_named("BP_", BP), **_named("BS_", BS),
        }

    def constants_source(self) -> str:
        """:meth:`constants` as module-level assignments of the generated source."""
        return "".join(f"{name} = {value}\n" for name, value in self.constants().items())

    def bind_source(self) -> str:
        """The lines binding each kernel parameter ``P_<effect>_<key>`` from ``prm``."""
        return "".join(f"    {name} = prm[{idx}]\n" for name, idx in self.prm.items())


def scene_has_wall_friction(scene: Any) -> bool:
    """Whether the scene's terrain has friction on any segment.

    Examples
    --------
    >>> import dem
    >>> scene_has_wall_friction(dem.load_scene("free_fall"))
    False
    """
    terrain = scene.effects.get("terrain")
    return terrain is not None and terrain.has_friction(scene)


def uses_pair_list(effects: list[Any]) -> bool:
    """Whether a kernel for ``effects`` reads the disk pair list (disk–disk ``contact``).

    Examples
    --------
    >>> import dem
    >>> uses_pair_list(dem.load_scene("burst_kink").effect_list())
    False
    >>> uses_pair_list(dem.load_scene("s1_kink").effect_list())
    True
    """
    return "contact" in {e.name for e in effects}


def layout_for(effects: list[Any], scene: Any) -> KernelLayout:
    """Assign scratch columns, accumulator slots and parameter slots for ``effects``.

    Examples
    --------
    >>> import dem
    >>> scene = dem.load_scene("free_fall")
    >>> layout_for(scene.effect_list(), scene).acc["first_floor_t"]
    2
    """
    pf: dict[str, int] = {}
    acc: dict[str, int] = {name: i for i, name in enumerate(BASE_ACC)}
    prm: dict[str, int] = {}
    for eff in effects:
        for col in getattr(eff, "particle_fields", ()):
            pf.setdefault(col, len(pf))
        for name in getattr(eff, "accumulators", ()):
            acc.setdefault(name, len(acc))
        for key in eff.kernel_params(scene):
            prm[f"P_{eff.name}_{key}"] = len(prm)
    names = {e.name for e in effects}
    wall_friction = "terrain" in names and scene_has_wall_friction(scene)
    pair_history = {"fd": 0, "xi": 1} if "friction" in names else {"fd": 0}
    wall_history = {"fd": 0, "xi": 1} if wall_friction else {"fd": 0}
    return KernelLayout(
        pf=pf, acc=acc, prm=prm,
        pair_friction="friction" in names,
        wall_friction=wall_friction,
        pair_history=pair_history, wall_history=wall_history,
    )
