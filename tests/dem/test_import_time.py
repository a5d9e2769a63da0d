"""``import dem`` stays light: Numba, the engine and SciPy are imported only when used.

What is asserted is *which* modules a bare ``import dem`` (and ``python -m dem scenes``) loads
(a time limit would fail on a busy machine for no fault of the code); the import's wall time is
measured inside the subprocess and printed (``pytest -s``).  NumPy (~0.15 s) is the floor.
"""

import json
import subprocess
import sys

HEAVY = ("numba", "llvmlite", "scipy", "scipy.optimize", "scipy.sparse", "scipy.integrate",
         "matplotlib", "tqdm", "h5py", "meshio", "dem.engine", "dem.kernel", "dem.neighbours")

_PROBE = (
    "import sys, json, time\n"
    "t0 = time.perf_counter()\n"
    "import dem\n"
    "dt = time.perf_counter() - t0\n"
    f"print(json.dumps([dt, [m for m in {HEAVY!r} if m in sys.modules]]))\n"
)


def _run(code: str) -> str:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, timeout=120).stdout


def test_import_dem_loads_no_heavy_module(capsys):
    """No heavy module after ``import dem``; the best of 3 import times is printed."""
    times = []
    for _ in range(3):
        dt, loaded = json.loads(_run(_PROBE))
        times.append(dt)
        assert loaded == [], f"import dem loaded {loaded}"
    with capsys.disabled():
        print(f"\n[import dem: best of 3 = {min(times):.3f} s]")


def test_scene_list_command_loads_no_heavy_module():
    code = (
        "import contextlib, io, json, sys\n"
        "from dem.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()) as out:\n"
        "    assert main(['scenes']) == 0\n"
        f"print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))\n"
        "print(out.getvalue().splitlines()[0])\n"
    )
    loaded, first = _run(code).splitlines()
    assert json.loads(loaded) == []
    assert first.split()[0] == "bench_kink" and "LAMMPS" in first


def test_engine_names_are_reachable_lazily():
    code = (
        "import sys, dem\n"
        "assert 'numba' not in sys.modules and 'dem.engine' not in sys.modules\n"
        "import dem.engine\n"
        "assert dem.Engine is dem.engine.Engine and dem.run is dem.engine.run\n"
        "assert issubclass(dem.SimulationError, RuntimeError)\n"
        "from dem import Engine, SimulationError, run\n"
        "assert Engine is dem.engine.Engine and run is dem.run\n"
        "assert set(dem.__all__) <= set(dir(dem))\n"
        "assert 'numba' in sys.modules\n"
        "print('ok')\n"
    )
    assert _run(code).strip() == "ok"


def test_shake_state_is_compiled_on_first_use():
    code = (
        "import sys\n"
        "import numpy as np\n"
        "import dem.effects.base_shaking as bs\n"
        "assert 'numba' not in sys.modules\n"
        "table = np.array([[0.0, 0.0, 0.0, 0.0, 0.0], [1.0, 2.0, 0.0, 4.0, 0.0]])\n"
        "assert bs.shake_state(0.5, table) == bs._shake_state(0.5, table) == (1.0, 0.0, 2.0, 0.0)\n"
        "assert 'numba' in sys.modules and hasattr(bs.shake_state, 'py_func')\n"
        "print('ok')\n"
    )
    assert _run(code).strip() == "ok"


def test_unknown_attribute_is_attribute_error():
    import dem
    import dem.effects.base_shaking as bs

    for mod in (dem, bs):
        try:
            mod.no_such_thing  # noqa: B018
        except AttributeError as exc:
            assert "no_such_thing" in str(exc)
        else:
            raise AssertionError(f"{mod.__name__}.no_such_thing did not raise AttributeError")
