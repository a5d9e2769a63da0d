"""Local damping with an end time (``effects.local_damping.until``): a settle stage with
its own damping.  Reference: a disk falling under gravity with constant local damping has
the closed-form speed (1 − α) g t while t < until and gains g per second after it."""

import numpy as np
import pytest

import dem
from dem.scene import SceneError

G, ALPHA, V0 = 9.81, 0.5, -1.0


def _falling(until, duration=0.2):
    ld = {"alpha": ALPHA} if until is None else {"alpha": ALPHA, "until": until}
    return dem.load_scene({
        "scene": {"name": "ld_until", "thickness": 0.1},
        "particles": {"disks": {"generator": "list", "radius": 0.01, "density": 2650.0,
                                "x": [0.0], "y": [10.0], "vy": [V0]}},
        "effects": {"gravity": {"g": G}, "local_damping": ld},
        "run": {"duration": duration, "dt": 1e-4, "output_interval": 0.01,
                "snapshot_interval": 0.01},
    })


def _vy(res):
    return (np.array([s["vy"][0] for s in res.snapshots]),
            np.array([float(s["t"]) for s in res.snapshots]))


def test_damping_acts_until_then_stops():
    until = 0.1
    res = dem.run(_falling(until), progress=False)
    vy, t = _vy(res)
    ref = np.where(t < until, V0 - (1 - ALPHA) * G * t,
                   V0 - (1 - ALPHA) * G * until - G * (t - until))
    # the switch falls on a step boundary: at most one step of (alpha g dt) off
    assert np.max(np.abs(vy - ref)) < 2 * ALPHA * G * 1e-4
    e = res.series["dissipated_local_damping"]
    ts = res.series["t"]
    assert e[ts < until][-1] > 0.0
    assert np.all(e[ts > until + 1e-3] == e[-1])  # nothing dissipated after until


def test_without_until_the_damping_lasts_the_whole_run():
    res = dem.run(_falling(None), progress=False)
    vy, t = _vy(res)
    assert np.max(np.abs(vy - (V0 - (1 - ALPHA) * G * t))) < 1e-9 * G


def test_until_is_checked_and_kept_out_of_scenes_without_it():
    with pytest.raises(SceneError, match=r"effects\.local_damping\.until = -1"):
        _falling(-1.0)
    assert "until" not in _falling(None).to_dict()["effects"]["local_damping"]
    assert _falling(5.0).to_dict()["effects"]["local_damping"]["until"] == 5.0
