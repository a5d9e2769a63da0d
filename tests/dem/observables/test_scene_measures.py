"""Observables that read their constants from the run's scene (not from Python constants)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dem
from dem.observables.energy import energy_partition
from dem.observables.force_front import packing_p_wave_speed
from dem.observables.fragmentation_sites import local_gradient_deg, terrain_profile
from dem.observables.sub_blocks import crossing, sub_block_groups, transition_ends


def test_p_wave_speed_follows_the_scene_bond_modulus_and_density() -> None:
    base = packing_p_wave_speed(dem.load_scene("s3_zhao2018"))
    stiff = packing_p_wave_speed(dem.load_scene("s3_zhao2018", effects__bonds__young_modulus=5e9))
    assert stiff / base == pytest.approx(2.0, rel=1e-12)            # v_p ∝ sqrt(E_b)
    heavy = packing_p_wave_speed(dem.load_scene("s3_zhao2018",
                                                 particles__block__density=4 * 2650.0))
    assert heavy / base == pytest.approx(0.5, rel=1e-12)            # v_p ∝ 1/sqrt(ρ)


def test_transition_ends_lie_on_the_tangent_points() -> None:
    x_in, x_out = transition_ends({"terrain": {"slope_deg": 30.0, "arc_radius": 0.1}})
    a = 0.1 * math.tan(math.radians(15.0))
    assert x_out == pytest.approx(a) and x_in == pytest.approx(-a * math.cos(math.radians(30.0)))
    assert transition_ends({"terrain": {"slope_deg": 30.0}}) == (0.0, 0.0)


def test_crossing_interpolates_and_reports_never() -> None:
    k, a, t = crossing([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 1.0, 3.0], 2.0)
    assert (k, a, t) == (3, 0.5, 2.5)
    assert crossing([0.0, 1.0], [5.0, 6.0], 1.0) == (0, 1.0, 0.0)


def test_sub_block_groups_split_the_length_evenly() -> None:
    u = np.linspace(0.0, 0.99, 100)
    g1 = sub_block_groups(u, 1.0, 1)
    assert (g1 == "front").sum() == 50    # u < 0.5 and set(g1) == {"front", "rear"}
    g2 = sub_block_groups(u, 1.0, 2)
    assert set(g2) == {"front", "middle", "rear"}
    with pytest.raises(ValueError, match="^n_joints"):
        sub_block_groups(u, 1.0, 3)


def test_terrain_profile_of_the_tangjia_scene_and_of_a_kink() -> None:
    p = terrain_profile(dem.load_scene("s5_tangjia_ci").to_dict())
    assert p.shape[1] == 2 and np.all(np.diff(p[:, 0]) > 0)
    assert local_gradient_deg([1.0], p)[0] > 30.0                   # the source slope
    with pytest.raises(ValueError, match="^terrain.generator"):
        terrain_profile(dem.load_scene("s1_kink").to_dict())


def test_energy_partition_datum_defaults_to_zero_off_a_profile() -> None:
    r = dem.run(dem.load_scene("free_fall"), progress=False)
    ep = energy_partition(r)
    assert ep["datum"] == 0.0
    assert abs(ep["residual_converted"]) < 1e-3
