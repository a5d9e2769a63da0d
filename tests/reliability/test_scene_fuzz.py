"""Property-based fuzzing of scene overrides and scene tables (hypothesis).

Every drawn input is either refused with the project's own error type
(:class:`~dem.effects.base.SceneError`) and a one-line message, or it loads; a tiny scene
that loads is run (its kernel compiled once) and must complete with finite series and a
closed energy balance — or stop on a guard (:class:`dem.SimulationError`, one line).
Anything else (a TypeError, an OverflowError, a NaN passed on, a run that "completes"
without its steps) is a failure.  The fast tier draws a few dozen inputs per property;
``-m slow`` draws hundreds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dem
from dem.effects.base import SceneError

from .conftest import TALLY, tiny

FAST = settings(max_examples=40, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])
SLOW = settings(max_examples=400, deadline=None, database=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])

#: numbers a hostile user types: signs, zero, tiny, huge, non-finite
NUMBERS = st.one_of(
    st.sampled_from([0.0, -0.0, -1.0, 1.0, 1e-300, 1e-30, 1e30, 1e300, math.inf, -math.inf,
                     math.nan, 0.5, 2.0, 3, 0, -3, 10**20]),
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=1e-6, max_value=1e6),
    st.integers(min_value=-10**6, max_value=10**6),
)
#: anything a TOML value can be
VALUES = st.recursive(
    st.one_of(NUMBERS, st.booleans(), st.text(max_size=8)),
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.text(max_size=6), inner, max_size=3)),
    max_leaves=8)

#: the keys of the tiny scene an override may set (run control, effects, geometry)
PATHS = [
    "run.duration", "run.n_steps", "run.dt", "run.safety", "run.output_interval",
    "run.snapshot_interval", "run.seed", "run.skin", "run.max_overlap", "run.max_steps",
    "run.overlap_tolerance", "effects.contact.stiffness", "effects.contact.restitution",
    "effects.gravity.g", "effects.terrain.stiffness", "effects.terrain.friction",
    "effects.terrain.restitution", "particles.ball.radius", "particles.ball.x",
    "particles.ball.y", "particles.ball.vx", "particles.ball.density", "scene.thickness",
    "terrain.points",
]
#: plausible values per key (so that some draws load and run)
PLAUSIBLE = {
    "run.duration": st.floats(1e-3, 0.5), "run.n_steps": st.integers(1, 600),
    "run.dt": st.floats(1e-5, 5e-3), "run.safety": st.floats(0.005, 0.6),
    "run.output_interval": st.floats(1e-4, 0.05), "effects.contact.stiffness":
    st.floats(1e2, 1e8), "effects.contact.restitution": st.floats(0.05, 1.0),
    "effects.gravity.g": st.floats(0.0, 30.0), "particles.ball.radius": st.floats(0.01, 0.09),
    "effects.terrain.stiffness": st.floats(1e2, 1e8), "scene.thickness": st.floats(0.01, 1.0),
}


def _value(path: str) -> st.SearchStrategy:
    plausible = PLAUSIBLE.get(path)
    return st.one_of(plausible, NUMBERS, VALUES) if plausible is not None else \
        st.one_of(NUMBERS, VALUES)


OVERRIDES = st.lists(
    st.sampled_from(PATHS).flatmap(lambda p: st.tuples(st.just(p), _value(p))),
    min_size=1, max_size=3)


def _check(suite: str, table: dict, run: bool = True) -> None:
    """Load ``table``; refused in one line, or (``run``) run to a sound result."""
    TALLY[suite]["drawn"] += 1
    try:
        scene = dem.load_scene(table)
    except SceneError as err:
        msg = str(err)
        assert msg and "\n" not in msg, f"refusal is not one line: {msg!r}"
        TALLY[suite]["refused"] += 1
        return
    assert math.isfinite(scene.dt) and scene.dt > 0
    assert 1 <= scene.n_steps <= int(table.get("run", {}).get("max_steps", 10**8))
    assert scene.dt <= scene.dt_stable() * (1 + 1e-12)
    if not run or set(scene.effects) != set(tiny()["effects"]) or scene.n_particles > 50:
        TALLY[suite]["loaded"] += 1
        return
    try:
        res = dem.run(scene, progress=False)
    except dem.SimulationError as err:
        assert "\n" not in str(err)
        TALLY[suite]["guard"] += 1
        return
    assert res.meta["complete"] and res.meta["steps"] == scene.n_steps
    for k, v in res.series.items():
        assert np.all(np.isfinite(v)), f"series {k} is not finite"
    resid = float(np.max(np.abs(res.energy_balance()["residual"])))
    assert resid < 2e-2, f"energy balance does not close: residual {resid:.3g}"
    TALLY[suite]["ran"] += 1


def _apply(table: dict, changes: list) -> dict:
    for path, value in changes:
        keys = path.split(".")
        cur = table
        for k in keys[:-1]:
            cur = cur.setdefault(k, {}) if isinstance(cur, dict) else {}
        if isinstance(cur, dict):
            if keys[-1] in ("duration", "n_steps") and keys[0] == "run":
                for other in ("duration", "n_steps"):
                    cur.pop(other, None)
            cur[keys[-1]] = value
    return table


def _structure(table: dict, where: list, value: object) -> dict:
    """Replace the entry at the key path ``where`` (a section, a sub-table, a key)."""
    cur = table
    for k in where[:-1]:
        cur = cur[k]
    cur[where[-1]] = value
    return table


def _paths(t: dict, prefix: tuple = ()) -> list:
    out = []
    for k, v in t.items():
        out.append([*prefix, k])
        if isinstance(v, dict):
            out += _paths(v, (*prefix, k))
    return out


STRUCT_PATHS = _paths(tiny())
STRUCTS = st.tuples(st.sampled_from(STRUCT_PATHS), VALUES)


@FAST
@given(OVERRIDES)
def test_overrides_are_refused_in_one_line_or_run_soundly(warm_kernel, changes):
    _check("overrides", _apply(tiny(), changes))


@FAST
@given(st.lists(STRUCTS, min_size=1, max_size=2), st.dictionaries(
    st.sampled_from(["scene", "run", "effects", "particles", "terrain", "overrides", "bogus"]),
    VALUES, max_size=1))
def test_table_structures_are_refused_in_one_line_or_load(warm_kernel, changes, extra):
    table = tiny()
    for where, value in changes:
        try:
            table = _structure(table, where, value)
        except (KeyError, TypeError):
            pass  # an earlier change removed the parent
    table.update(extra)
    _check("structures", table, run=False)


@pytest.mark.parametrize("changes, fragment", [
    ({"run.dt": 1e30}, "run.dt"),
    ({"effects.contact.stiffness": math.inf}, "effects.contact.stiffness"),
    ({"run.duration": math.inf}, "run.duration"),
    ({"run.output_interval": math.inf}, "run.output_interval"),
    ({"run.duration": 1e30}, "run.max_steps"),
    ({"particles.ball.x": [math.nan, 0.0, 0.2]}, "particles.ball.x"),
    ({"particles.ball.radius": math.inf}, "particles.ball.radius"),
    ({"effects.contact.stiffness": 1.0, "effects.terrain.stiffness": 1.0},
     "run.output_interval"),
    ({"effects.gravity": 9.81}, "effects.gravity"),
    ({"particles": 3}, "particles"),
    ({"particles": {}}, "no disks"),
    ({"run.n_steps": 10}, "exactly one of run.duration"),
    ({"terrain.points": [[-1.0, 0.0], [math.inf, 0.0]]}, "terrain.points"),
    ({"run.seed": math.inf}, "run.seed"),
    # found by the fuzzing above (each once a traceback or a RuntimeWarning)
    ({"particles.ball.vx": 1e20}, "initial speed"),
    ({"terrain.points": {}}, "terrain.points"),
    ({"terrain.points": [0.0, []]}, "terrain.points"),
    ({"overrides": -1.0}, "overrides"),
    ({"particles.ball.radius": 1e300}, "mass"),
    ({"particles.ball.density": 1e300}, "mass"),
    ({"effects.terrain.restitution": 1e-30}, "too small for a linear dashpot"),
    ({"effects.contact.stiffness": 3e307}, "time step cannot be computed"),
    ({"scene": {"\n": 0.0}}, "\\n"),
])
def test_named_bad_inputs_are_refused(changes, fragment):
    with pytest.raises(SceneError) as info:
        dem.load_scene(tiny(**changes))
    assert fragment in str(info.value) and "\n" not in str(info.value)


def test_override_of_duration_or_n_steps_replaces_the_other():
    assert dem.load_scene(tiny(), n_steps=7).n_steps == 7
    by_steps = tiny()
    by_steps["run"].pop("duration")
    by_steps["run"]["n_steps"] = 7
    assert dem.load_scene(by_steps, duration=0.1).run.duration == 0.1


def test_step_ceiling_can_be_raised():
    with pytest.raises(SceneError, match="run.max_steps"):
        dem.load_scene(tiny(**{"run.duration": 10.0}))
    assert dem.load_scene(tiny(**{"run.duration": 10.0, "run.max_steps": 10**6})).n_steps > 3000


def test_a_run_at_the_printed_stable_bound_is_stable(warm_kernel):
    """dt = dt_stable(), the top of the printed range, on a packed block on a slope: the
    densest contacts, damping and the terrain together (the bound once ignored them)."""
    base = dem.load_scene("s1_kink", n_particles=30, n_steps=1)
    bound = base.dt_stable()
    assert f"(0, {bound:.4g}]" in base.info()
    scene = dem.load_scene("s1_kink", n_particles=30, dt=bound, n_steps=1500)
    res = dem.run(scene, progress=False)
    assert res.meta["complete"]
    with pytest.raises(SceneError, match="stable limit"):
        dem.load_scene("s1_kink", n_particles=30, dt=bound * 1.001, n_steps=10)


@pytest.mark.slow
@SLOW
@given(OVERRIDES)
def test_overrides_slow(warm_kernel, changes):
    _check("overrides (slow)", _apply(tiny(), changes))


@pytest.mark.slow
@SLOW
@given(st.lists(STRUCTS, min_size=1, max_size=3), st.dictionaries(
    st.sampled_from(["scene", "run", "effects", "particles", "terrain", "overrides", "bogus"]),
    VALUES, max_size=2))
def test_table_structures_slow(warm_kernel, changes, extra):
    table = tiny()
    for where, value in changes:
        try:
            table = _structure(table, where, value)
        except (KeyError, TypeError):
            pass
    table.update(extra)
    _check("structures (slow)", table, run=False)
