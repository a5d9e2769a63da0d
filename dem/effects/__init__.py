"""The physics terms a scene can name, one module each.

``REGISTRY`` maps the name used in ``[effects.<name>]`` to the effect class, in the
canonical order in which the kernel splices their code (independent of the order
in a scene file, so that equal scenes share one compiled kernel).

Examples
--------
>>> list(REGISTRY)[:3]
['gravity', 'contact', 'friction']
"""

from dem.effects.base import Effect, Param, SceneError
from dem.effects.base_shaking import BaseShaking
from dem.effects.bonds import Bonds
from dem.effects.contact import Contact
from dem.effects.friction import Friction
from dem.effects.gravity import Gravity
from dem.effects.local_damping import LocalDamping
from dem.effects.stress_proxy import StressProxy
from dem.effects.terrain import Terrain

REGISTRY: dict[str, type[Effect]] = {
    cls.name: cls
    for cls in (Gravity, Contact, Friction, BaseShaking, Terrain, Bonds, StressProxy,
                LocalDamping)
}

__all__ = ["REGISTRY", "Effect", "Param", "SceneError"]
