"""Resolution series (validation.resolution): the runs' overrides scale the disks, not the body."""

from __future__ import annotations

import numpy as np
import pytest

import dem
from validation.resolution import resolution_runs, resolution_study, size_overrides


def test_runs_scale_the_radii_and_keep_the_block():
    runs = resolution_runs("s2_zhao2017", [1.0, 0.7, 0.5], [4, 5, 6],
                           overrides={"slope_deg": 70.0})
    assert [(r.factor, r.seed) for r in runs[:4]] == [(1.0, 4), (1.0, 5), (1.0, 6), (0.7, 4)]
    ref = dem.load_scene("s2_zhao2017", slope_deg=70.0)
    fine = dem.load_scene(runs[-1].spec.scene, **dict(runs[-1].spec.overrides))
    blk, fblk = ref.raw["particles"]["block"], fine.raw["particles"]["block"]
    assert fblk["r_min"] == pytest.approx(0.5 * blk["r_min"])
    assert fblk["r_max"] == pytest.approx(0.5 * blk["r_max"])
    assert (fblk["length"], fblk["height"]) == (blk["length"], blk["height"])
    assert fine.run.seed == 6 and fine.raw["terrain"]["slope_deg"] == 70.0
    # about four times the disks at half the radius, the same block area
    assert 3.5 < fine.n_particles / ref.n_particles < 4.5
    assert runs[-1].h == pytest.approx(0.5 * 0.5 * (blk["r_min"] + blk["r_max"]))


def test_bad_series_are_refused_in_one_line():
    for call, msg in [
        (lambda: size_overrides("free_fall", 0.5), "no bonded_block particle set"),
        (lambda: size_overrides("slide_and_stop", 0.0), "size factor 0.0"),
        (lambda: resolution_runs("slide_and_stop", [1.0, 1.0], [1]), "distinct size factors"),
        (lambda: resolution_runs("slide_and_stop", [1.0], [1, 1]), "distinct integer seeds"),
    ]:
        with pytest.raises(ValueError) as err:
            call()
        assert msg in str(err.value) and "\n" not in str(err.value)


def test_study_measures_each_run_and_reuses_the_cache(tmp_path):
    def mass(r):
        return float(r.series["px"][0]) / 2.0  # slide_and_stop starts at U = 2 m/s

    kw = dict(overrides={"n_steps": 10}, use_dask=False)
    st = resolution_study("slide_and_stop", [1.0, 0.8, 0.6], [1, 2, 3], mass, tmp_path, **kw)
    assert st.values.shape == (3, 3) and st.cached == 0
    one = dem.run(dem.load_scene(st.runs[4].spec.scene, **dict(st.runs[4].spec.overrides)),
                  progress=False)
    assert st.values[1, 1] == mass(one)
    np.testing.assert_allclose(st.extrapolation.sizes.mean, st.values.mean(axis=1))
    again = resolution_study("slide_and_stop", [1.0, 0.8, 0.6], [1, 2, 3], mass, tmp_path, **kw)
    assert again.cached == 9 and np.array_equal(again.values, st.values)
    assert again.extrapolation.q0 == st.extrapolation.q0
