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

from dem.effects.base import SceneError  # noqa: E402
from dem.engine import Engine, SimulationError, run  # noqa: E402
from dem.observe import ObservableError, Result, load_result  # noqa: E402
from dem.scene import Scene, load_scene, scene_names  # noqa: E402

__all__ = ["Engine", "ObservableError", "Result", "Scene", "SceneError", "SimulationError",
           "load_result", "load_scene", "run", "scene_names"]
