"""The stress proxy of De Blasio & Crosta (SI Eq. 3) and its running maximum."""

from __future__ import annotations

import pytest

import dem


def _resting(output_interval: float) -> dem.Scene:
    return dem.load_scene({
        "scene": {"name": "rest", "thickness": 2.0},
        "particles": {"d": {"generator": "list", "x": [0.0], "y": [2.0], "radius": 2.0,
                            "density": 2650.0}},
        "terrain": {"generator": "polyline", "points": [[-10.0, 0.0], [10.0, 0.0]]},
        "effects": {"gravity": {"g": 9.81}, "contact": {"stiffness": 5e9, "restitution": 0.3},
                    "terrain": {"stiffness": 5e9, "restitution": 0.3},
                    "stress_proxy": {}},
        "run": {"duration": 1.0, "output_interval": output_interval},
    })


def test_disk_at_rest_on_the_floor_carries_its_weight():
    """A single disk settled on the floor: sigma = |Z| / (2 R T) = m g / (2 R T) to 1e-6."""
    scene = _resting(0.05)
    res = dem.run(scene, progress=False)
    m = scene.mass[0]
    assert res.series["stress_proxy_max"][-1] == pytest.approx(m * 9.81 / (2 * 2.0 * 2.0),
                                                              rel=1e-6)


def test_running_maximum_is_tracked_every_step():
    """The peak of the run does not depend on the output cadence: it is updated at every
    step inside the kernel, not only at the samples."""
    a = dem.run(_resting(0.2), progress=False).stress_peak()
    b = dem.run(_resting(0.001), progress=False).stress_peak()
    assert a["sigma"] == b["sigma"] and a["t"] == b["t"]
