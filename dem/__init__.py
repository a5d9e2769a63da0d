"""rockboost DEM: a compact Numba 2D disk DEM whose scenes declare their effects.

A *scene* (TOML file, shipped name or Python table) declares geometry, materials and
the effects it needs; only those effects are compiled into its step function.

Examples
--------
>>> import dem
>>> scene = dem.load_scene("free_fall")
>>> result = dem.run(scene, progress=False)
>>> sorted(scene.effects)
['gravity']
"""

import os as _os

# Numba's TBB layer was 3-10x slower than OpenMP for short parallel loops on 2 cores
_os.environ.setdefault("NUMBA_THREADING_LAYER", "omp")

from typing import Any as _Any  # noqa: E402

from dem.effects.base import SceneError  # noqa: E402
from dem.observe import ObservableError, Result, load_result  # noqa: E402
from dem.scene import Scene, load_scene, scene_names  # noqa: E402

__all__ = ["Engine", "ObservableError", "Result", "Scene", "SceneError", "SimulationError",
           "load_result", "load_scene", "run", "scene_names"]

# The engine imports Numba (~0.5 s): it is imported on first use of these names, so that
# ``import dem`` (scenes, results, the command line) stays fast.
_ENGINE_NAMES = ("Engine", "SimulationError", "run")


def __getattr__(name: str) -> _Any:
    """``dem.Engine``, ``dem.run`` and ``dem.SimulationError``, imported from
    :mod:`dem.engine` on first use.

    Examples
    --------
    >>> import dem
    >>> dem.Engine.__module__
    'dem.engine'
    """
    if name in _ENGINE_NAMES:
        from dem import engine

        value = getattr(engine, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
