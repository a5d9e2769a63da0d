"""The Tangjia scenes (S5): profile, micro-parameters, placement, shaking input, energy balance."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import boost
import dem
from dem.effects.base import SceneError
from dem.effects.base_shaking import read_record
from dem.observables.energy import energy_partition
from dem.observables.fragmentation_sites import terrain_profile
from validation.reference import ref

TABLE = "tangjia2020_inputs"


def _shipped_profile() -> np.ndarray:
    """The shipped synthetic profile ``dem/scenes/tangjia_profile.csv``, rows (x, z) in m."""
    from importlib import resources

    text = (resources.files("dem.scenes") / "tangjia_profile.csv").read_text()
    return np.loadtxt(text.splitlines(), delimiter=",", comments="#", ndmin=2)


@pytest.fixture(scope="module")
def ci() -> dem.Scene:
    return dem.load_scene("s5_tangjia_ci")


@pytest.fixture(scope="module")
def study() -> dem.Scene:
    return dem.load_scene("s5_tangjia")


# ------------------------------------------------------------------------------ profile
def _grad_deg(p: np.ndarray, k: int) -> float:
    """Downhill gradient (deg) of segment k of a profile (negative: rising)."""
    return math.degrees(math.atan2(p[k, 1] - p[k + 1, 1], p[k + 1, 0] - p[k, 0]))


def test_profile_is_built_from_the_tabulated_source_geometry() -> None:
    p = _shipped_profile()
    head = ref(TABLE, "head_scarp_elevation", zone="S-Ia").value
    toe = ref(TABLE, "rupture_toe_elevation", zone="S-Ia").value
    beta = ref(TABLE, "source_mean_slope", zone="S-Ia").value
    assert p[0].tolist() == [0.0, head]
    assert head - toe == ref(TABLE, "height_difference", zone="S-Ia").value
    # the source slope at the mean slope above and below a horizontal bench (ours) that
    # holds the mass in equilibrium
    assert _grad_deg(p, 0) == pytest.approx(beta, abs=1e-4)
    assert _grad_deg(p, 1) == 0.0 and p[2, 0] - p[1, 0] == pytest.approx(332.0, abs=1e-3)
    assert _grad_deg(p, 2) == pytest.approx(beta, abs=1e-3)
    # the lower 53 deg face and the 10 deg valley line meet at the rupture toe
    t53, t10 = math.tan(math.radians(beta)), math.tan(math.radians(10.0))
    x_toe = p[2, 0] + (p[2, 1] - toe) / t53
    k10 = int(np.argmin([abs(_grad_deg(p, k) - 10.0) for k in range(len(p) - 1)]))
    assert _grad_deg(p, k10) == pytest.approx(10.0, abs=1e-3)
    assert p[k10, 1] + (p[k10, 0] - x_toe) * t10 == pytest.approx(toe, abs=1e-3)
    # a horizontal deposition zone at 1,170 m (the lower bound of D-IIIa), on which a mass
    # sliding with the wall friction 0.15 stops, then a rising bank
    mu_wall = ref(TABLE, "friction_ball_wall").value
    assert _grad_deg(p, len(p) - 3) == 0.0 and p[-2, 1] == 1170.0
    assert math.tan(math.radians(_grad_deg(p, len(p) - 3))) < mu_wall
    assert p[-2, 0] - p[-3, 0] == pytest.approx(1995.6, abs=0.1)
    assert _grad_deg(p, len(p) - 2) == pytest.approx(-30.0)
    grads = [_grad_deg(p, k) for k in range(2, len(p) - 2)]
    assert np.all(np.diff(grads) <= 1e-9)           # 53 deg -> arc -> 10 deg -> arc -> 0


# ------------------------------------------------------------------------------ scenes
def test_micro_parameters_match_the_study_in_both_scenes(ci: dem.Scene, study: dem.Scene) -> None:
    v = lambda q: ref(TABLE, q).value  # noqa: E731
    for sc in (ci, study):
        e = sc.effects
        assert sc.thickness == 1.0
        assert e["contact"].values["stiffness"] == v("effective_contact_modulus") * sc.thickness
        assert e["terrain"].values["stiffness"] == v("effective_contact_modulus") * sc.thickness
        assert e["friction"].values["mu"] == v("friction_ball_ball")
        assert e["terrain"].values["friction"] == v("friction_ball_wall")
        assert e["friction"].values["stiffness_ratio"] == pytest.approx(1 / v("kn_over_ks"))
        assert e["terrain"].values["stiffness_ratio"] == pytest.approx(1 / v("kn_over_ks"))
        b = e["bonds"].values
        assert b["young_modulus"] == v("bond_effective_modulus")
        assert b["stiffness_ratio"] == v("bond_kn_over_ks")
        assert b["radius_multiplier"] == v("radius_multiplier")
        assert b["friction_angle_deg"] == v("bond_friction_angle")
        ucs = boost.rock_mass_ucs(v("intact_sandstone_ucs"), v("hoek_brown_S"))
        assert b["tensile_strength"] == b["cohesion"] == v("bond_tensile_strength")
        assert b["tensile_strength"] == pytest.approx(ucs, rel=2e-3)
        assert float(np.unique(sc.particles.density)[0]) == v("particle_density")
        r = sc.particles.radius
        assert r.max() / r.min() == pytest.approx(v("rmax_over_rmin"), rel=0.01)
        s = e["base_shaking"].values
        assert s["duration"] == v("shaking_duration")
        assert e["base_shaking"].options.get("record", "synthetic") == "synthetic"
        assert sc.run.duration >= s["duration"]
    assert 2 * study.particles.radius.min() >= v("min_disk_diameter") - 1e-9
    assert study.n_particles == pytest.approx(v("disks_left_stream"), rel=0.02)
    assert ci.n_particles <= 2000
    # CI mapping: radii x 2.45, same block
    assert ci.raw["particles"]["mass"]["r_min"] == pytest.approx(
        2.45 * study.raw["particles"]["mass"]["r_min"])
    for k in ("length", "height", "origin", "angle_deg"):
        assert ci.raw["particles"]["mass"][k] == study.raw["particles"]["mass"][k]


def test_mass_stands_on_the_bench_without_overlap(ci: dem.Scene) -> None:
    p = ci.particles
    prof = _shipped_profile()
    z_bench, x_rear, x_edge = prof[1, 1], prof[1, 0], prof[2, 0]
    assert (p.y - p.radius).min() == pytest.approx(z_bench + 1e-3, abs=1e-6)
    assert (p.x - p.radius).min() == pytest.approx(x_rear + 1.0, abs=1e-6)
    assert (p.x + p.radius).max() == pytest.approx(x_edge - 1.0, abs=1e-6)
    assert (p.y + p.radius).max() < 1605.0
    assert ci.dt < ci.dt_critical() and ci.bonds.n > 2 * ci.n_particles


def test_joints_damping_and_phases_follow_the_paper(ci: dem.Scene, study: dem.Scene) -> None:
    for sc in (ci, study):
        joints = sc.raw["particles"]["mass"]["joints"]
        us = sorted(j["point"][0] for j in joints if j["dip"] == "0E")
        vs = sorted(j["point"][1] for j in joints if j["dip"] == "90E")
        assert len(us) + len(vs) == len(joints) == 19
        assert np.allclose(np.diff(us), 20.0) and np.allclose(np.diff(vs), 20.0)
        assert all(j["width"] == 0.0 for j in joints)
        info = sc.frames["mass"]["joints"]
        assert info["n_joints"] == 19 and info["n_fragments"] == 17 * 4
        e = sc.effects
        assert sc.raw["effects"]["contact"]["damping_ratio"] == 0.02
        assert sc.raw["effects"]["terrain"]["damping_ratio"] == 0.21
        assert e["friction"].values["damping_ratio"] == 0.02
        start = e["base_shaking"].values["start"]
        assert start > 0.0
        assert sc.run.duration == start + 45.0 + 45.0
        # the settle damping (ours: the paper does not say how it reached equilibrium) ends
        # when the shaking starts, and the override "start" moves both
        assert e["local_damping"].options["until"] == start
        moved = dem.load_scene(sc.raw, start=12.0).effects
        assert moved["local_damping"].options["until"] == moved["base_shaking"].values["start"] == 12.0


# ------------------------------------------------------------------------------ records
def _write(tmp: Path, name: str, text: str) -> Path:
    p = tmp / name
    p.write_text(text)
    return p


@pytest.mark.parametrize(("text", "match"), [
    ("t,ax,ay\n0,0,0\n0.01,1,1\n", "header"),
    ("time,ax\n0,0\n0.01,1\n", "header"),
    ("time,ax,ay\n0,0,0\n0.01,abc,1\n0.02,0,0\n", "not a number"),
    ("time,ax,ay\n0,0,0\n0.01,nan,1\n0.02,0,0\n", "non-finite"),
    ("time,ax,ay\n0,0,0\n0.01,1\n0.02,0,0\n", "expected 3 columns"),
    ("time,ax,ay\n0,0,0\n0.01,1,1\n0.03,0,0\n", "evenly spaced"),
    ("time,ax,ay\n0,0,0\n0.01,1,1\n0.01,0,0\n", "increase strictly"),
    ("time,ax,ay\n0,0,0\n", "at least two samples"),
    ("# only a comment\n", "at least two samples"),
])
def test_read_record_rejects_malformed_files(tmp_path: Path, text: str, match: str) -> None:
    p = _write(tmp_path, "rec.csv", text)
    with pytest.raises(SceneError, match=match) as err:
        read_record(p)
    assert "rec.csv" in str(err.value)


def test_read_record_three_components_need_the_azimuth(tmp_path: Path) -> None:
    p = _write(tmp_path, "rec3.csv", "time,a_ew,a_ns,a_v\n0,0,0,0\n0.01,1.0,2.0,0.5\n0.02,0,0,0\n")
    with pytest.raises(SceneError, match="azimuth_deg is missing"):
        read_record(p)
    t, ax, ay = read_record(p, azimuth_deg=30.0)
    th = math.radians(30.0)
    assert ax[1] == pytest.approx(1.0 * math.sin(th) + 2.0 * math.cos(th))
    assert ay.tolist() == [0.0, 0.5, 0.0]


def test_read_record_missing_file(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match="file not found"):
        read_record(tmp_path / "nope.csv")


def test_a_user_record_replaces_the_synthetic_one(tmp_path: Path) -> None:
    t = np.arange(0.0, 2.0001, 0.01)
    rows = "\n".join(f"{a:.2f},{math.sin(2 * math.pi * a):.6f},0" for a in t)
    p = _write(tmp_path, "station.csv", "# a two-component record\ntime,ax,ay\n" + rows + "\n")
    sc = dem.load_scene("s5_tangjia_ci", record=str(p), duration=0.1)
    tab = sc.effects["base_shaking"].table()
    start = sc.effects["base_shaking"].values["start"]            # after the settle phase
    assert tab[0, 0] == start and tab[-1, 0] == pytest.approx(start + 2.0)
    assert tab.shape[0] == t.size
    bad = _write(tmp_path, "bad.csv", "time,ax,ay\n0,0,0\n0.01,x,0\n0.02,0,0\n")
    with pytest.raises(SceneError, match="not a number"):
        dem.load_scene("s5_tangjia_ci", record=str(bad), duration=0.1)


# ------------------------------------------------------------------------------ energy
def test_energy_balance_with_w_ext_closes_on_the_ci_scene() -> None:
    """A shortened CI run with strong shaking (PGA 10 m/s², a 2 s record) for 1.5 s."""
    sc = dem.load_scene("s5_tangjia_ci", duration=1.5, pga=10.0, start=0.0,
                        effects__base_shaking__duration=2.0)
    r = dem.run(sc, progress=False)
    ep = energy_partition(r)
    assert abs(ep["W_ext"]) > 0.0
    assert abs(ep["residual_converted"]) <= 0.01        # strict: of dE_p + W_ext
    assert abs(ep["residual_e0"]) <= 0.01               # relative to E_0 + W_ext
    assert abs(r.energy_balance()["residual"][-1]) <= 0.01


def test_w_ext_alone_balances() -> None:
    """Gravity off, the mass set down on the bench: the moving terrain is the only input."""
    ov = {"duration": 1.0, "effects__gravity__g": 0.0, "pga": 10.0, "start": 0.0,
          "effects__base_shaking__duration": 2.0, "particles__mass__origin": [95.9478, 1479.0],
          "run__output_interval": 0.001, "run__snapshot_interval": 0.0}
    r = dem.run(dem.load_scene("s5_tangjia_ci", **ov), progress=False)
    ep = energy_partition(r, datum=0.0)
    assert ep["W_ext"] > 0.0
    assert abs(ep["residual"]) <= 0.01 * ep["W_ext"]


def test_inlined_profile_is_the_shipped_file_and_a_file_replaces_it(ci: dem.Scene) -> None:
    from importlib import resources

    p = _shipped_profile()
    assert np.allclose(np.asarray(ci.raw["terrain"]["points"]), p, atol=1e-4)
    assert np.array_equal(terrain_profile(ci.to_dict()), np.asarray(ci.raw["terrain"]["points"]))
    path = str(resources.files("dem.scenes") / "tangjia_profile.csv")
    again = dem.load_scene("s5_tangjia_ci", terrain__file=path)
    assert np.allclose(again.segment_table(), ci.segment_table(), atol=1e-4)


def test_validation_runs_cover_the_settle_and_the_shaking(ci: dem.Scene) -> None:
    """The case's fast run reaches 10 s into the shaking; its W_ext run sets the mass down on
    the bench without gravity and shakes from t = 0."""
    from validation.cases import tangjia2020_s5_dem as case

    start = ci.effects["base_shaking"].values["start"]
    assert case.FAST.overrides["duration"] == pytest.approx(start + 10.0)
    assert all("duration" not in s.overrides for s in case.FULL)        # the scene's 120 s
    sc = dem.load_scene(case.CI_SCENE, **dict(case.WEXT.overrides))
    p = sc.particles
    z_bench = _shipped_profile()[1, 1]
    assert (p.y - p.radius).min() == pytest.approx(z_bench, abs=1e-9)
    assert (p.x - p.radius).min() == pytest.approx((ci.particles.x - ci.particles.radius).min())
    tab = sc.effects["base_shaking"].table()
    assert tab[0, 0] == 0.0 and sc.effects["gravity"].values["g"] == 0.0
