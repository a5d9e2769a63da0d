"""Stop rules (dem.stop_rules): a run ended by a rule is the same run cut at that step, bit
for bit; its checkpoint continues it bit-identically; bad rule tables are refused in one line;
the at-rest rule stops a sliding block when the closed form says it is at rest."""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

import dem
from dem.effects.base import SceneError
from dem.io import OutputError
from dem.stop_rules import AtRest, Settled, check_stop, parse_stop

AT_REST = {"rule": "at_rest", "kinetic_fraction": 1e-3, "hold": 0.02}
U, MU, G = 2.0, 0.5, 9.81  # slide_and_stop: launch speed, floor friction, gravity


def _same_result(a: dem.Result, b: dem.Result) -> None:
    assert sorted(a.series) == sorted(b.series)
    for k in a.series:
        assert np.array_equal(a.series[k], b.series[k]), k
    assert len(a.snapshots) == len(b.snapshots)
    for sa, sb in zip(a.snapshots, b.snapshots, strict=True):
        assert sorted(sa) == sorted(sb)
        for k in sa:
            assert np.array_equal(sa[k], sb[k]), k


def _state(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as z:
        return {k: z[k] for k in z.files if k.startswith("state/")}


@pytest.fixture(scope="module")
def stopped(tmp_path_factory: pytest.TempPathFactory) -> tuple[dem.Result, Path]:
    out = tmp_path_factory.mktemp("stopped")
    r = dem.run(dem.load_scene("slide_and_stop", run__stop=AT_REST), out=out, progress=False)
    return r, out


def test_stopped_run_equals_the_run_cut_at_its_step(stopped, tmp_path):
    r, out = stopped
    stop = r.meta["stop"]
    assert stop["rule"] == "at_rest" and r.meta["complete"]
    assert stop["step"] == r.meta["steps"] < dem.load_scene("slide_and_stop").n_steps
    assert math.isclose(stop["t"], r.series["t"][-1], rel_tol=0, abs_tol=1e-12)
    # the same scene without the rule, cut after as many samples: same series, snapshots, state
    cut = dem.run(dem.load_scene("slide_and_stop"), out=tmp_path, progress=False,
                  stop_after=len(r.series["t"]))
    assert cut.meta["steps"] == stop["step"] and not cut.meta["complete"]
    _same_result(r, cut)
    a, b = _state(out / "checkpoint.npz"), _state(tmp_path / "checkpoint.npz")
    assert sorted(a) == sorted(b)
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    # and a run given that many steps
    short = dem.run(dem.load_scene("slide_and_stop", n_steps=stop["step"]), progress=False)
    _same_result(r, short)


def test_stopped_run_resumes_and_extends_bit_identically(stopped, tmp_path):
    import shutil

    r, out = stopped
    folder = tmp_path / "run"
    shutil.copytree(out, folder)
    # the same rule, a longer cap: the rule holds on the restored samples, nothing more runs
    again = dem.run(dem.load_scene("slide_and_stop", run__stop=AT_REST, duration=0.8),
                    out=folder, resume=True, progress=False)
    assert again.meta["stop"] == r.meta["stop"] and again.meta["timing"]["steps_run"] == 0
    _same_result(r, again)
    # without the rule: on to the duration, as one uninterrupted run of that scene
    longer = dem.load_scene("slide_and_stop", duration=0.5)
    ext = dem.run(longer, out=folder, resume=True, progress=False)
    assert ext.meta["complete"] and "stop" not in ext.meta
    assert ext.meta["timing"]["steps_run"] == longer.n_steps - r.meta["steps"]
    _same_result(ext, dem.run(longer, progress=False))


def test_a_checkpoint_does_not_continue_another_scene(stopped, tmp_path):
    import shutil

    _, out = stopped
    shutil.copytree(out, tmp_path / "run")
    with pytest.raises(OutputError, match="different scene"):
        dem.run(dem.load_scene("slide_and_stop", friction=0.4), out=tmp_path / "run",
                resume=True, progress=False)


@pytest.mark.parametrize("fraction", [1e-2, 1e-3])
def test_at_rest_rule_stops_the_block_when_the_closed_form_says(fraction):
    """Uniform deceleration μ g from U: E_k / E_k(0) = (1 − t/t_s)², t_s = U/(μ g); the mass
    is below the fraction from t_s (1 − √fraction) on, and the rule ends the run ``hold``
    later (within one output interval)."""
    hold = 0.02
    scene = dem.load_scene("slide_and_stop", run__stop={"rule": "at_rest",
                                                        "kinetic_fraction": fraction, "hold": hold})
    r = dem.run(scene, progress=False)
    t_s = U / (MU * G)
    onset = t_s * (1.0 - math.sqrt(fraction))
    t_stop = r.meta["stop"]["t"]
    assert abs((t_stop - hold) - onset) <= 0.01 * t_s, (t_stop, onset)
    assert t_stop < scene.run.duration


def test_settled_boost_ends_a_boost_only_run_with_the_full_runs_boost():
    full = dem.run(dem.load_scene("s2_zhao2017", slope_deg=70.0), progress=False)
    rule = {"rule": "settled", "series": "boost", "rel_tol": 1e-3, "window": 5e-4}
    short = dem.run(dem.load_scene("s2_zhao2017", slope_deg=70.0, run__stop=rule),
                    progress=False)
    t_c = short.first_floor_contact()["t"]
    assert short.meta["stop"]["rule"] == "settled"
    assert short.meta["stop"]["t"] - t_c < 2e-3  # within 2 ms of first contact (run: 30 ms)
    assert short.momentum_boost() == full.momentum_boost()


def test_toml_form(tmp_path):
    text = (resources.files("dem.scenes") / "slide_and_stop.toml").read_text()
    text = text.replace("seed = 1", 'seed = 1\nstop = { rule = "at_rest", hold = 0.05 }')
    (tmp_path / "s.toml").write_text(text)
    (rule,) = dem.load_scene(tmp_path / "s.toml").run.stop
    assert isinstance(rule, AtRest) and rule.values == {"kinetic_fraction": 1e-3, "hold": 0.05}
    assert dem.load_scene("slide_and_stop").run.stop == ()


@pytest.mark.parametrize("stop, message", [
    ({"rule": "sleep"}, "run.stop.rule = 'sleep' is not a stop rule; valid: at_rest, settled"),
    ({"hold": 0.1}, "run.stop.rule = None is not a stop rule"),
    ({"rule": "at_rest"}, "run.stop.hold is missing"),
    ({"rule": "at_rest", "hold": -0.1}, "run.stop.hold = -0.1 is out of range: valid range [0, inf) s"),
    ({"rule": "at_rest", "hold": 0.1, "kinetic_fraction": 1.0},
     "run.stop.kinetic_fraction = 1.0 is out of range: valid range (0, 1) -"),
    ({"rule": "at_rest", "hold": "long"}, "run.stop.hold = 'long': expected a number"),
    ({"rule": "at_rest", "hold": 0.1, "window": 1.0},
     "run.stop.window is not a parameter of stop rule 'at_rest'"),
    ({"rule": "settled", "rel_tol": 1e-3, "window": 0.1}, "run.stop.series = None: expected"),
    ({"rule": "settled", "series": "stress_proxy_max", "rel_tol": 1e-3,
      "window": 0.1},
     "run.stop.series = 'stress_proxy_max' is not a series of this scene"),
    ({"rule": "settled", "series": "px", "rel_tol": 1e-3, "window": 1e-4},
     "run.stop.window = 0.0001 s is shorter than run.output_interval = 0.001 s"),
    ({"rule": "settled", "series": "px", "rel_tol": math.nan, "window": 0.1},
     "run.stop.rel_tol = nan is out of range"),
    ([], "run.stop = []: give a rule table"),
    ([AT_REST, "x"], "run.stop.1 = 'x': expected a rule table"),
    (3.0, "run.stop = 3.0: expected a rule table"),
])
def test_bad_stop_tables_are_refused_in_one_line(stop, message):
    with pytest.raises(SceneError) as err:
        dem.load_scene("slide_and_stop", run__stop=stop)
    assert str(err.value).startswith(message)
    assert "\n" not in str(err.value)


def test_at_rest_needs_energy_received():
    """A mass that starts at rest (E_in = 0) is not 'at rest' until it has moved."""
    rule = AtRest.from_table({"hold": 0.0})
    z = np.zeros(5)
    assert rule.check({"t": np.arange(5.0), "kinetic": z, "potential": z}, {}) is None
    ke = np.array([0.0, 1.0, 1e-4])
    pe = np.array([1.0, 0.0, 0.0])
    assert rule.check({"t": np.arange(3.0), "kinetic": ke, "potential": pe}, {}) is not None


def test_settled_needs_a_covered_window_and_checks_every_rule():
    rules = parse_stop([{"rule": "settled", "series": "px", "rel_tol": 0.01, "window": 2.0},
                        {"rule": "settled", "series": "py", "rel_tol": 0.01, "window": 1.0}])
    series = {"t": [0.0, 1.0], "px": [1.0, 1.0], "py": [1.0, 1.005]}
    hit = check_stop(rules, series, dict)
    assert hit is not None and hit[0] is rules[1]
    series["py"][1] = 1.02
    assert check_stop(rules, series, dict) is None
    assert Settled.from_table({"series": "px", "rel_tol": 0.0, "window": 1.0}).check(
        {"t": np.array([0.0, 1.0]), "px": np.array([1.0, 1.0])}, {}) is not None
