"""The S3 and S4 cases: their run plans (seed ensembles, short front runs) and helpers."""

import pytest

import validation.cases.lin2022_s4_dem as s4
import validation.cases.zhao2018_s3_dem as s3


def test_s3_runs_every_config_over_the_seeds_and_short_front_runs():
    specs = s3.runs("fast")
    whole = [s for s in specs if "front_cadence" not in s.overrides]
    front = [s for s in specs if "front_cadence" in s.overrides]
    assert {(s.overrides["config"], s.overrides["seed"]) for s in whole} == {
        (c, k) for c in s3.CONFIGS["fast"] for k in s3.SEEDS}
    assert len(s3.SEEDS) >= 3
    assert {s.overrides["config"] for s in front} == {"T1", "T2"}
    assert all(s.overrides["duration"] == 6e-4 and s.overrides["front_cadence"] <= 5e-6
               for s in front)
    assert all(s.scene == s3.CI_SCENE for s in specs)
    full = s3.runs("full")
    assert sum(s.scene == s3.SCENE["full"] for s in full) == len(s3.CONFIGS["full"])


def test_s4_fast_tier_has_three_seeds_of_t1_and_t3():
    pairs = [(s.overrides["config"], s.overrides["seed"]) for s in s4.runs("fast")]
    for c in ("T1", "T3"):
        assert sorted(k for cc, k in pairs if cc == c) == list(s4.SEEDS)
    assert len(s4.SEEDS) >= 3 and len(pairs) == len(set(pairs))
    full = s4.runs("full")
    assert {(s.overrides["config"], s.overrides["seed"]) for s in full if s.scene == s4.CI_SCENE} \
        == {(c, k) for c in s4.CONFIGS["full"] for k in s4.SEEDS}


def test_chain_wave_speed_is_independent_of_disk_size_and_refuses_bad_input():
    assert s3.chain_wave_speed(5e9, 1.25e9, 2650.0) == pytest.approx(1733.0, abs=0.5)
    assert s3.chain_wave_speed(5e9, 0.0, 2650.0) < s3.chain_wave_speed(5e9, 1e9, 2650.0)
    with pytest.raises(ValueError, match="rho > 0"):
        s3.chain_wave_speed(5e9, 1.25e9, 0.0)


def test_initial_damage_prefers_the_gouge_count():
    assert s3.initial_damage({"joints": {"initial_damage": 0.01},
                              "gouge": {"initial_damage": 0.42}}) == 0.42
    assert s3.initial_damage({"joints": {"initial_damage": 0.05}}) == 0.05
    assert s3.initial_damage({"joints": {"initial_damage": 0.05},
                              "gouge": {"initial_damage": float("nan")}}) == 0.05
