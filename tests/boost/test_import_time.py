"""``import boost`` stays light: SymPy and SciPy are imported only when a function needs them.

What is asserted is *which* modules a bare ``import boost`` loads (a time limit would fail on a
busy machine for no fault of the code); the wall time is measured and printed (``pytest -s``).
"""

import json
import subprocess
import sys
import time

HEAVY = ("sympy", "scipy", "scipy.stats", "scipy.optimize", "scipy.integrate", "scipy.special",
         "numba", "matplotlib")

_PROBE = (
    "import sys, json, boost\n"
    f"print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))\n"
)


def _run(code: str) -> str:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, timeout=120).stdout


def test_import_boost_loads_no_heavy_module(capsys):
    """No heavy module after ``import boost``; the best of 3 wall times is printed."""
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        loaded = json.loads(_run(_PROBE))
        times.append(time.perf_counter() - t0)
        assert loaded == [], f"import boost loaded {loaded}"
    with capsys.disabled():
        print(f"\n[python -c 'import boost': best of 3 = {min(times):.3f} s]")


def test_public_api_still_reachable_lazily():
    code = (
        "import sys, boost\n"
        "assert callable(boost.boost_ratio) and callable(boost.lab_frame_boost_ratio)\n"
        "assert 'sympy' not in sys.modules\n"
        "sym = boost.symbolic\n"
        "assert 'sympy' in sys.modules and sym.__name__ == 'boost.symbolic'\n"
        "assert 'symbolic' in dir(boost) and set(boost.__all__) <= set(dir(boost))\n"
        "from boost import symbolic\n"
        "assert symbolic is sym\n"
        "print('ok')\n"
    )
    assert _run(code).strip() == "ok"


def test_unknown_attribute_is_attribute_error():
    import boost

    try:
        boost.no_such_thing  # noqa: B018
    except AttributeError as exc:
        assert "no_such_thing" in str(exc)
    else:
        raise AssertionError("boost.no_such_thing did not raise AttributeError")
