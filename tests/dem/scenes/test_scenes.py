"""Every shipped scene loads, describes itself and round-trips through its table."""

from __future__ import annotations

import pytest

import dem

NAMES = dem.scene_names()
VERIFICATION = ["impact_normal", "impact_wall", "rolling_disk", "settle_packing", "elastic_gas"]


def test_verification_scenes_are_shipped():
    assert set(VERIFICATION) <= set(NAMES)
    assert {"s1_kink", "free_fall", "burst_kink", "bench_kink"} <= set(NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_scene_loads_and_describes_itself(name):
    scene = dem.load_scene(name)
    assert scene.n_particles > 0 and scene.effects
    assert scene.dt > 0 and scene.n_steps >= 1
    info = scene.info()
    assert info.startswith(f"scene {scene.name}")
    for eff in scene.effects:
        assert eff in info
    assert f"steps = {scene.n_steps}" in info


def test_scene_list_gives_each_description():
    from dem.cli import scenes_text

    lines = scenes_text().splitlines()
    assert [line.split()[0] for line in lines] == NAMES
    for name in ("free_fall", "s1_kink"):
        line = lines[NAMES.index(name)]
        assert line[len(name):].strip() == dem.load_scene(name).description != ""


@pytest.mark.parametrize("name", ["s1_kink", "s2_zhao2017"])
def test_info_gives_units_and_expected_wall_time(name):
    """Every parameter with its units and meaning; the wall time from the kernel's rate."""
    from dem import cost

    scene = dem.load_scene(name)
    info = scene.info()
    for eff in scene.effects.values():
        for key, value in eff.values.items():
            p = eff.params[key]
            shown = f"{key} = {value:g}" + ("" if p.units == "-" else f" {p.units}")
            assert any(line.split(shown)[0].strip() == "" and p.doc in line
                       for line in info.splitlines() if shown in line), (key, shown)
    bonded = "bonds" in scene.effects
    rate = cost.BONDED_PARTICLE_STEPS_PER_S if bonded else cost.GRANULAR_PARTICLE_STEPS_PER_S
    assert cost.wall_seconds(scene) == scene.n_steps * scene.n_particles / rate
    wall = [line for line in info.splitlines() if line.startswith("  expected wall time:")]
    assert len(wall) == 1 and "on one core" in wall[0] and f"at {rate:.2g} particle-steps/s" in wall[0]
    assert ("bonded kernel" in wall[0]) == bonded


@pytest.mark.parametrize("name", NAMES)
def test_scene_round_trips_through_its_table(name):
    """to_dict() -> load_scene(dict) gives the same scene (equal content hash, same
    particles, dt and effects)."""
    scene = dem.load_scene(name)
    again = dem.load_scene(scene.to_dict())
    assert again.content_hash() == scene.content_hash()
    assert again.dt == scene.dt and again.n_steps == scene.n_steps
    assert list(again.effects) == list(scene.effects)
    for f in ("x", "y", "radius", "vx", "vy", "omega", "density"):
        assert (getattr(again.particles, f) == getattr(scene.particles, f)).all(), f
    assert (again.segment_table() == scene.segment_table()).all()


@pytest.mark.parametrize("name", NAMES)
def test_content_hash_sees_an_override(name):
    scene = dem.load_scene(name)
    assert dem.load_scene(name, seed=scene.run.seed + 1).content_hash() != scene.content_hash()


@pytest.mark.parametrize(("name", "overrides"), [
    ("impact_normal", {"restitution": 0.3, "speed": 2.0, "stiffness": 2e6}),
    ("impact_wall", {"angle_deg": -45.0, "speed": 2.0, "friction": 0.4, "restitution": 0.7,
                     "stiffness": 2e6}),
    ("rolling_disk", {"speed": 4.0, "friction": 0.2}),
    ("settle_packing", {"n_particles": 20, "friction": 0.3, "restitution": 0.3}),
    ("elastic_gas", {"stiffness": 2e5}),
])
def test_verification_overrides(name, overrides):
    """The declared [overrides] of the verification scenes reach their targets."""
    scene = dem.load_scene(name, **overrides)
    raw = scene.raw
    for key, value in overrides.items():
        paths = raw["overrides"][key]
        for path in [paths] if isinstance(paths, str) else paths:
            cur = raw
            for k in path.split("."):
                cur = cur[k]
            assert cur == value, (key, path)


@pytest.mark.parametrize("name", ["s2_zhao2017_study", "s3_zhao2018_study", "s4_lin2022_study",
                                  "slide_and_stop_study", "two_clasts_study"])
def test_study_scenes_have_at_least_20000_disks(name):
    """The study resolution of every bonded scene: >= 20,000 disks."""
    assert dem.load_scene(name).n_particles >= 20_000
