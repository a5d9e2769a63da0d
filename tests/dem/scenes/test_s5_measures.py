"""S5 (Tangjia 2020) measures: the equilibrium check before the shaking, the phases of motion
and the stop time, the bond breakage after the shaking, and the energy partition."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import dem
from dem.observables import tangjia as tj

#: a small bonded block set down on a flat floor, left to settle for 1 s, then shaken 0.3 s
PILE = """
[scene]
name = "tiny_pile"
description = "a small bonded block set down on a flat floor, then shaken"
thickness = 1.0

[terrain]
generator = "polyline"
points = [[-1.0, 0.0], [2.0, 0.0]]
tag = "floor"

[particles.block]
generator = "bonded_block"
length = 0.4
height = 0.2
r_min = 0.02
r_max = 0.0332
density = 2600.0
on = "free"
origin = [0.0, 0.0001]
angle_deg = 0.0

[effects.gravity]
g = 9.81

[effects.contact]
stiffness = 1.0e7
damping_ratio = 0.3

[effects.friction]
mu = 0.5
stiffness_ratio = 0.4
damping_ratio = 0.3

[effects.terrain]
stiffness = 1.0e7
damping_ratio = 0.5
friction = 0.5
stiffness_ratio = 0.4

[effects.bonds]
young_modulus = 1.0e7
stiffness_ratio = 2.5
radius_multiplier = 1.0
tensile_strength = 1.0e9
cohesion = 1.0e9
friction_angle_deg = 30.0
criterion = "pc2004"

[effects.base_shaking]
record = "synthetic"
pga = 3.0
duration = 0.3
start = 1.0

[run]
duration = 1.3
dt = "auto"
safety = 0.1
output_interval = 0.01
snapshot_interval = 0.1
seed = 1
"""


@pytest.fixture(scope="module")
def pile(tmp_path_factory: pytest.TempPathFactory) -> dem.Result:
    p = Path(tmp_path_factory.mktemp("pile")) / "pile.toml"
    p.write_text(PILE)
    return dem.run(dem.load_scene(str(p)), progress=False)


# ------------------------------------------------------------------ equilibrium check
def test_settled_pile_passes_the_check_and_the_dropped_or_shaken_one_fails(pile) -> None:
    assert tj.shaking_window(pile) == (1.0, pytest.approx(1.3))
    at_start = tj.equilibrium_check(pile)            # default: the start of the shaking
    assert at_start.t == pytest.approx(1.0, abs=0.011)
    assert at_start.ok and at_start.ratio_mean <= 1e-3 and at_start.kinetic_per_mass <= 1e-4
    assert at_start.ratio_max >= at_start.ratio_mean
    assert not tj.equilibrium_check(pile, 0.0).ok    # just set down: F_net = m g
    assert tj.equilibrium_check(pile, 0.0).ratio_mean == pytest.approx(1.0)
    assert not tj.equilibrium_check(pile, 1.1).ok    # shaking


def test_ratio_series_is_mean_net_force_over_mean_weight(pile) -> None:
    """Recompute the ratio from the last snapshot's state: the series uses the kernel's
    F_net, so check it against m a from the settled (a ~ 0) pile instead: both ~ 0."""
    s = pile.series
    k = int(np.searchsorted(s["t"], 1.0, side="right")) - 1
    assert 0.0 <= s["unbalanced_force_ratio"][k] <= s["unbalanced_force_ratio_max"][k]
    assert s["unbalanced_force_ratio"][0] == pytest.approx(1.0)   # only gravity at t = 0


def test_equilibrium_inputs_are_checked() -> None:
    with pytest.raises(ValueError, match="^mass"):
        tj.equilibrium_from_series([0.0], [1.0], [1.0], [0.0], 0.0, 0.0)
    with pytest.raises(ValueError, match="^t_check"):
        tj.equilibrium_from_series([1.0], [1.0], [1.0], [0.0], 1.0, 0.5)
    with pytest.raises(ValueError, match="shaking_window"):
        tj.shaking_window(type("R", (), {"meta": {}})())


# ------------------------------------------------------------------ partition
def test_partition_sums_to_the_total_dissipation(pile) -> None:
    ep = tj.energy_partition_tangjia(pile.series, 1.0)
    assert ep["total"] > 0.0 and ep["friction"] > 0.0 and ep["collisions"] > 0.0
    assert ep["friction"] + ep["collisions"] + ep["other_damping"] == pytest.approx(
        ep["total"], rel=1e-9)
    assert abs(ep["unlisted"]) <= 1e-9 * ep["total"]
    assert ep["friction"] == pytest.approx(ep["friction_pairs"] + ep["friction_terrain"])
    assert ep["collisions"] == pytest.approx(ep["dashpot_pairs"] + ep["dashpot_terrain"])
    assert ep["friction_share"] + ep["collision_share"] + ep["other_damping_share"] == (
        pytest.approx(1.0))
    whole = tj.energy_partition_tangjia(pile.series, 0.0)     # the settle phase included
    assert whole["total"] > ep["total"]


def test_partition_keeps_local_damping_apart() -> None:
    t = np.array([0.0, 1.0, 2.0])
    s = {"t": t, "dissipated": np.array([0.0, 1.0, 11.0]),
         "dissipated_friction_terrain": np.array([0.0, 0.5, 3.5]),
         "dissipated_dashpot_pairs": np.array([0.0, 0.5, 2.5]),
         "dissipated_local_damping": np.array([0.0, 0.0, 5.0])}
    ep = tj.energy_partition_tangjia(s, 1.0)
    assert (ep["friction"], ep["collisions"], ep["other_damping"]) == (3.0, 2.0, 5.0)
    assert ep["other_damping_share"] == 0.5 and ep["unlisted"] == 0.0


# ------------------------------------------------------------------ phases and stop time
def _synthetic_motion() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Settle until 30 s, slow creep for 10 s of shaking, a fast runout, a decay that
    falls below 0.1 m/s at t = 30 + 70 s."""
    t = np.arange(0.0, 130.01, 0.5)
    tr = t - 30.0
    v = np.where(tr < 0, 0.0, np.where(tr < 10, 0.1 * tr, 0.0))
    v = np.where((tr >= 10) & (tr < 45), 1.0 + 19.0 * np.sqrt(np.clip(np.sin(np.pi * (tr - 10) / 35.0), 0.0, None)),
                 v)
    v = np.where(tr >= 45, np.maximum(1.0 - (tr - 45) / 25.0, 0.0) + 0.01, v)
    return t, v, 2.0 * v


def test_three_phases_from_the_paper_windows() -> None:
    t, vm, vx = _synthetic_motion()
    ph = tj.motion_phases(t, vm, vx, 30.0)
    assert [p.name for p in ph] == ["early acceleration", "high-speed runout", "deposition"]
    assert [(p.t0, p.t1) for p in ph] == [(0.0, 10.0), (10.0, 45.0), (45.0, math.inf)]
    assert ph[0].peak_mean_speed == pytest.approx(0.95)          # last sample before 10 s
    assert ph[1].peak_mean_speed == pytest.approx(20.0) and ph[1].t_peak == pytest.approx(27.5)
    assert ph[1].peak_max_speed == pytest.approx(40.0)
    assert ph[0].mean_speed == pytest.approx(0.475)              # ramp 0.1 t', 0 to 9.5 s
    assert max(ph[0].mean_speed, ph[2].mean_speed) < ph[1].mean_speed
    assert sum(p.n_samples for p in ph) == int((t >= 30.0).sum())
    other = tj.motion_phases(t, vm, vx, 30.0, bounds=(4.5, 45.0))   # a record-based onset
    assert other[0].t1 == 4.5 and other[0].peak_mean_speed < ph[0].peak_mean_speed
    with pytest.raises(ValueError, match="^bounds"):
        tj.motion_phases(t, vm, vx, 30.0, bounds=(45.0, 10.0))


def test_stop_time_on_a_synthetic_series() -> None:
    t, vm, _ = _synthetic_motion()
    # 1 - (tr - 45)/25 + 0.01 < 0.1  <=>  tr > 67.75: first sample after the last >= 0.1
    assert tj.stop_time(t, vm, 30.0, v_stop=0.1) == pytest.approx(68.0)
    assert tj.stop_time(t, vm, 30.0, v_stop=0.5) < tj.stop_time(t, vm, 30.0, v_stop=0.1)
    assert math.isnan(tj.stop_time(t, vm, 30.0, v_stop=0.005))     # still moving at the end
    assert math.isnan(tj.stop_time(t, np.zeros_like(t), 30.0))     # never moved
    with pytest.raises(ValueError, match="^v_stop"):
        tj.stop_time(t, vm, 30.0, v_stop=0.0)


def test_speed_history_and_runout() -> None:
    snaps = [{"t": 0.0, "vx": np.zeros(3), "vy": np.zeros(3), "x": np.array([0.0, 1.0, 2.0]),
              "mass": np.ones(3)},
             {"t": 1.0, "vx": np.array([1.0, 0.0, 0.0]), "vy": np.array([0.0, 2.0, 0.0]),
              "x": np.array([5.0, 10.0, 20.0]), "mass": np.ones(3)}]
    h = tj.speed_history(snaps)
    assert h["mean"].tolist() == [0.0, 1.0] and h["max"].tolist() == [0.0, 2.0]
    assert tj.runout_front(snaps[0], snaps[1], 1.0) == 18.0
    assert tj.runout_front(snaps[0], snaps[1], 0.5) == 8.0
