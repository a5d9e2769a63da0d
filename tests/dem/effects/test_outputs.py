"""What a run reports comes from the declarations: series, snapshot fields, events, units,
the error for an absent effect's observable, and the scene parameters a result carries."""

from __future__ import annotations

import numpy as np
import pytest

import dem
from dem.effects import REGISTRY, outputs, series_info, series_units
from dem.effects.base_outputs import BASE_OUTPUTS
from dem.observe import ObservableError, Result, new_series


@pytest.fixture(scope="module")
def kink_run() -> Result:
    return dem.run(dem.load_scene("s1_kink", n_particles=20, duration=0.5), progress=False)


def test_series_are_exactly_the_declared_ones(kink_run):
    sc = dem.load_scene("s1_kink", n_particles=20)
    want = set()
    for out, _eff in outputs(sc, "series"):
        names = [out.name.replace("<group>", g) for g in sc.groups] if out.per_group else [
            out.name]
        want.update(names)
    assert set(kink_run.series) == want
    assert "terrain_fx" in want and "w_ext" not in want
    snap = kink_run.snapshots[-1] if kink_run.snapshots else dem.engine.Engine(sc).snapshot()
    assert set(snap) == {o.name for o, _ in outputs(sc, "snapshot")}


def test_every_series_has_units_and_a_doc():
    info = series_info()
    for name, i in info.items():
        assert i.units, name
        assert i.doc and "\n" not in i.doc, name
        assert i.effect is None or i.effect in REGISTRY
    base = {o.name for o in BASE_OUTPUTS if o.kind == "series"}
    assert {"t", "px", "kinetic", "potential", "dissipated"} <= base
    assert info["stress_proxy_max"] == ("Pa", info["stress_proxy_max"].doc, "stress_proxy")
    assert series_units("px_block") == "kg m/s" and series_units("px_") is None


def test_result_units_follow_the_series(kink_run, tmp_path):
    u = kink_run.units
    assert set(u) == set(kink_run.series)
    assert u["terrain_fx"] == "N" and u["elastic"] == "J" and u["t"] == "s"
    # a result read back (or written before units were recorded) still has them
    back = dem.load_result(kink_run.save(tmp_path / "r.npz"))
    assert back.units == u
    back.meta.pop("series_units")
    assert back.units == u


def test_absent_effect_error_names_the_effect(kink_run):
    with pytest.raises(ObservableError, match="needs effect 'base_shaking'"):
        kink_run.series["w_ext"]
    with pytest.raises(ObservableError, match="needs effect 'local_damping'"):
        kink_run.series["dissipated_local_damping"]
    with pytest.raises(ObservableError, match="no series 'nothing'"):
        kink_run.series["nothing"]


def test_dissipated_is_the_sum_of_its_declared_parts(kink_run):
    s = kink_run.series
    parts = [o for cls in REGISTRY.values() for o in cls.outputs_of("accumulator")
             if o.dissipation]
    assert {o.name for o in parts} == {"e_damp", "e_fric", "e_damp_wall", "e_fric_wall",
                                       "e_local"}
    np.testing.assert_array_equal(s["dissipated"], s["dissipated_damping"]
                                  + s["dissipated_friction"])
    np.testing.assert_allclose(s["dissipated_damping"], s["dissipated_dashpot_pairs"]
                               + s["dissipated_dashpot_terrain"], rtol=1e-14, atol=0)


def test_events_come_from_declarations(kink_run):
    peak = kink_run.meta["stress_proxy_peak"]
    assert set(peak) == {"sigma", "x", "y", "t"} and peak["sigma"] > 0
    assert kink_run.meta["neighbour_rebuilds"] == 0  # the block has not yet moved a skin
    # before the mass reaches the floor the event is not there yet
    assert "first_floor_contact" not in kink_run.meta
    burst = dem.run(dem.load_scene("burst_kink", n_particles=64), progress=False)
    assert burst.meta["first_floor_contact"]["step"] >= 0
    assert burst.meta["neighbour_rebuilds"] >= 1 and burst.meta["wall_rebuilds"] >= 1
    free = dem.run(dem.load_scene("free_fall", duration=0.05), progress=False)
    assert "first_floor_contact" not in free.meta and "stress_proxy_peak" not in free.meta


def test_param_resolves_the_load_scene_aliases(kink_run):
    sc = dem.load_scene("s1_kink", slope_deg=70, n_particles=20, restitution=0.4)
    r = Result(series=new_series(sc.name, tuple(sc.effects)), scene=sc.to_dict(),
               meta={"scene_name": sc.name, "dt": sc.dt})
    assert r.param("slope_deg") == 70
    assert r.param("n_particles") == 20
    # a shortcut setting several keys gives the first one's value
    assert r.param("restitution") == 0.4 == r.param("effects.terrain.restitution")
    assert r.param("effects__contact__stiffness") == sc.effects["contact"].values["stiffness"]
    # left out of the table: the declared default
    assert r.param("effects__friction__stiffness_ratio") == pytest.approx(2 / 7)
    assert r.param("dt") == sc.dt and r.param("seed") == 1
    assert kink_run.param("slope_deg") == 60.0
    with pytest.raises(ObservableError, match="not a parameter shortcut.*slope_deg"):
        r.param("slope")
    with pytest.raises(ObservableError, match="no 'effects.bonds.gap'"):
        r.param("effects__bonds__gap")
    assert r.param("slope", default=None) is None
