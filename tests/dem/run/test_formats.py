"""Outputs that other tools read: the xarray Dataset and ``series.nc``, the H5MD file, the
ParaView multiblock (disks, terrain, bonds, contacts), ``meta.json``'s provenance and
``run.log``."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import dem
from dem.formats import INSTALL_IO
from dem.formats.netcdf import cf_units
from dem.formats.provenance import PACKAGE_DIR, git_info
from dem.formats.runlog import RunLog

h5py = pytest.importorskip("h5py")
meshio = pytest.importorskip("meshio")


@pytest.fixture(scope="module")
def bonded_run(tmp_path_factory) -> tuple[dem.Result, Path]:
    """A short bonded run (3 snapshots, bonds breaking, contacts) in every format."""
    formats = ("npz", "h5", "vtk") + (("nc",) if _has("xarray") else ())
    out = tmp_path_factory.mktemp("s2")
    res = dem.run(dem.load_scene("s2_zhao2017", duration=0.002), out=out, progress=False,
                  formats=formats)
    return res, out


@pytest.fixture(scope="module")
def gas_run() -> dem.Result:
    return dem.run(dem.load_scene("elastic_gas"), progress=False)


def _has(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


# ------------------------------------------------------------------ xarray / netCDF
def _check_dataset(ds, res: dem.Result) -> None:
    units = res.units
    assert ds["time"].dims == ("time",)
    np.testing.assert_array_equal(ds["time"].values, res.series["t"])
    assert ds["time"].attrs["units"] == "s"
    groups = list(res.scene["particles"])
    seen = {"t"}
    for name, var in ds.data_vars.items():
        assert var.attrs["long_name"], name
        if "group" in var.dims:
            pattern = var.attrs["series_pattern"]
            for g in groups:
                series = pattern.replace("<group>", g)
                np.testing.assert_array_equal(var.sel(group=g).values, res.series[series])
                assert var.attrs["units"] == cf_units(units[series])
                seen.add(series)
        else:
            np.testing.assert_array_equal(var.values, res.series[name])
            assert var.attrs["units"] == cf_units(units[name]), name
            seen.add(name)
    assert seen == set(res.series)  # every series, nothing else
    assert ds.attrs["scene_name"] == res.meta["scene_name"]
    assert ds.attrs["scene_hash"] == res.meta["scene_hash"]
    assert float(ds.attrs["dt"]) == res.meta["dt"]
    assert json.loads(ds.attrs["scene_json"]) == json.loads(json.dumps(res.scene, default=str))


def test_to_xarray_holds_every_series_with_units(gas_run):
    pytest.importorskip("xarray")
    ds = gas_run.to_xarray()
    _check_dataset(ds, gas_run)
    assert ds["px_by_group"].dims == ("time", "group")
    assert list(ds["group"].values) == ["gas"]
    assert ds["kinetic"].attrs["units"] == "J" and ds["terrain_fx"].attrs["units"] == "N"
    assert ds.attrs["param_duration"] == gas_run.param("duration")


def test_dimensionless_series_are_cf_one(bonded_run):
    pytest.importorskip("xarray")
    res, _ = bonded_run
    ds = res.to_xarray()
    assert res.units["damage"] == "-" and ds["damage"].attrs["units"] == "1"


def test_netcdf_file_reads_back_with_xarray(bonded_run):
    xr = pytest.importorskip("xarray")
    res, out = bonded_run
    with xr.open_dataset(out / "series.nc") as ds:
        _check_dataset(ds, res)


def test_missing_xarray_gives_the_install_command(gas_run, monkeypatch):
    monkeypatch.setitem(sys.modules, "xarray", None)
    with pytest.raises(ImportError) as err:
        gas_run.to_xarray()
    assert INSTALL_IO in str(err.value) and "\n" not in str(err.value)


def test_format_nc_is_refused_before_the_run_without_xarray(monkeypatch):
    import importlib.util

    from dem import io

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "xarray" else real(name, *a))
    with pytest.raises(io.OutputError, match="needs xarray") as err:
        io.check_formats(("npz", "nc"))
    assert INSTALL_IO in str(err.value)


# ------------------------------------------------------------------------- H5MD
def test_h5md_layout_and_units_on_every_dataset(bonded_run):
    res, out = bonded_run
    n, f_snaps = res.meta["n_particles"], len(res.snapshots)
    missing = []
    with h5py.File(out / "trajectory.h5", "r") as f:
        assert f["h5md"].attrs["version"].tolist() == [1, 1]
        assert f["h5md/creator"].attrs["name"] == "rockboost"
        assert "name" in f["h5md/author"].attrs
        assert f["h5md/modules/units"].attrs["system"] == "SI"
        f.visititems(lambda name, obj: missing.append(name)
                     if isinstance(obj, h5py.Dataset) and "units" not in obj.attrs else None)
        pos = f["particles/disks/position"]
        assert pos["value"].shape == (f_snaps, n, 2) and pos["value"].attrs["units"] == "m"
        assert pos["time"].attrs["units"] == "s"
        np.testing.assert_array_equal(pos["step"][:], np.rint(pos["time"][:] / res.meta["dt"]))
        assert f["particles/disks/velocity/value"].attrs["units"] == "m/s"
        assert f["particles/disks/box"].attrs["dimension"] == 2
        assert f["particles/disks/radius"].attrs["units"] == "m"
        assert json.loads(f["particles/disks/species"].attrs["names"]) == ["block"]
        assert f["connectivity/bonds"].shape == (res.meta["n_bonds"], 2)
        assert f[f["connectivity/bonds"].attrs["particles_group"]].name == "/particles/disks"
        assert f["connectivity/bond_broken/value"].shape == (f_snaps, res.meta["n_bonds"])
        for name, units in res.units.items():
            if name != "t":
                obs = f[f"observables/{name}"]
                np.testing.assert_array_equal(obs["value"][:], res.series[name])
                np.testing.assert_array_equal(obs["time"][:], res.series["t"])
                assert obs["value"].attrs["units"] == cf_units(units)
        assert json.loads(f["parameters"].attrs["meta_json"])["scene_hash"] == \
            res.meta["scene_hash"]
    assert missing == []


def test_h5md_reads_back_without_loss(bonded_run):
    from dem.formats.h5md import read_h5md

    res, out = bonded_run
    back = read_h5md(out / "trajectory.h5")
    assert list(back.series) == list(res.series)
    for k, v in res.series.items():
        np.testing.assert_array_equal(back.series[k], v)
    assert len(back.snapshots) == len(res.snapshots) == 3
    for a, b in zip(res.snapshots, back.snapshots, strict=True):
        assert list(a) == list(b)
        for k in a:
            np.testing.assert_array_equal(b[k], a[k])
            assert np.asarray(b[k]).dtype == np.asarray(a[k]).dtype, k
    for k in ("i", "j"):
        np.testing.assert_array_equal(back.bonds[k], res.bonds[k])
    assert back.scene == json.loads(json.dumps(res.scene, default=str))
    assert back.momentum_boost() == res.momentum_boost()


# -------------------------------------------------------------------------- VTK
def _brute_contacts(snap) -> tuple[np.ndarray, np.ndarray]:
    x, y, r = snap["x"], snap["y"], snap["radius"]
    d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
    ov = r[:, None] + r[None, :] - d
    i, j = np.nonzero(np.triu(ov > 0, k=1))
    return np.column_stack([i, j]), ov[i, j]


def test_vtk_blocks_read_back_with_meshio(bonded_run):
    res, out = bonded_run
    folder = out / "vtk"
    scene = dem.load_scene("s2_zhao2017", duration=0.002)
    kn = scene.effects["contact"].values["stiffness"]
    n_segments = sum(len(p.points) - 1 for p in scene.terrain)
    pvd = ET.parse(folder / "series.pvd").getroot()
    entries = pvd.findall("./Collection/DataSet")
    assert len(entries) == len(res.snapshots)
    saw_contacts = False
    for k, (entry, snap) in enumerate(zip(entries, res.snapshots, strict=True)):
        assert float(entry.get("timestep")) == pytest.approx(float(snap["t"]), rel=1e-8)
        vtm = ET.parse(folder / entry.get("file")).getroot()
        blocks = {d.get("name"): folder / d.get("file") for d in vtm.iter("DataSet")}
        disks = meshio.read(blocks["disks"])
        assert len(disks.points) == len(snap["x"]) == res.meta["n_particles"]
        np.testing.assert_array_equal(disks.points[:, 0], snap["x"])
        np.testing.assert_array_equal(disks.point_data["radius"], snap["radius"])
        np.testing.assert_array_equal(disks.point_data["velocity"][:, 1], snap["vy"])
        assert {"group", "mass", "omega"} <= set(disks.point_data)
        terrain = meshio.read(blocks["terrain"])
        assert len(terrain.cells_dict["line"]) == n_segments == 2
        intact = np.flatnonzero(~snap["bond_broken"])
        if intact.size:
            bonds = meshio.read(blocks["bonds"])
            lines = bonds.cells_dict["line"]
            np.testing.assert_array_equal(lines[:, 0], res.bonds["i"][intact])
            np.testing.assert_array_equal(lines[:, 1], res.bonds["j"][intact])
        else:
            assert "bonds" not in blocks
        pairs, overlap = _brute_contacts(snap)
        if len(pairs):
            saw_contacts = True
            contacts = meshio.read(blocks["contacts"])
            lines = contacts.cells_dict["line"]
            assert len(lines) == len(pairs), k
            np.testing.assert_array_equal(lines, pairs)
            np.testing.assert_allclose(contacts.cell_data["normal_force"][0], kn * overlap,
                                       rtol=1e-12)
        else:
            assert "contacts" not in blocks
    assert saw_contacts
    assert res.snapshots[-1]["bond_broken"].sum() > res.snapshots[0]["bond_broken"].sum()


def test_vtk_terrain_moves_with_base_shaking():
    from dem.effects.base_shaking import shake_state
    from dem.formats.vtk import terrain_lines

    scene = dem.load_scene("s5_tangjia_ci")
    t = 0.5 * scene.run.duration
    ux, uy, _, _ = shake_state(t, scene.effects["base_shaking"].table())
    p0, _, _ = terrain_lines(scene, 0.0)
    p1, _, _ = terrain_lines(scene, t)
    assert abs(ux) + abs(uy) > 0
    np.testing.assert_allclose(p1[:, 0] - p0[:, 0], ux)
    np.testing.assert_allclose(p1[:, 1] - p0[:, 1], uy)


# --------------------------------------------------------------- meta.json, run.log
def test_meta_json_has_the_git_commit_and_version(bonded_run):
    res, out = bonded_run
    meta = json.loads((out / "meta.json").read_text())
    from importlib.metadata import version

    assert meta["rockboost_version"] == version("rockboost")
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=PACKAGE_DIR, capture_output=True,
                          text=True, check=False)
    if head.returncode != 0 or git_info() is None:
        assert "git" not in meta  # not a checkout: absent, not made up
        return
    assert meta["git"]["commit"] == head.stdout.strip()
    assert re.fullmatch(r"[0-9a-f]{40}", meta["git"]["commit"])
    assert isinstance(meta["git"]["dirty"], bool)


def test_git_info_is_absent_outside_a_checkout(tmp_path):
    (tmp_path / "dem").mkdir()
    assert git_info(tmp_path / "dem") is None


def test_run_log_names_the_run(bonded_run):
    res, out = bonded_run
    text = (out / "run.log").read_text()
    assert "run of scene s2_zhao2017" in text and res.meta["scene_hash"] in text
    assert "effects: gravity, contact, friction, terrain, bonds, local_damping" in text
    assert f"dt = {res.meta['dt']:.6g} s" in text
    assert f"steps: {res.meta['steps']} of {res.meta['steps']}" in text
    assert "stop: complete" in text and "wall time" in text


def test_run_log_records_warnings_and_early_stops(tmp_path):
    scene = dem.load_scene("free_fall")
    with pytest.warns(UserWarning, match="odd value"), RunLog(tmp_path, scene):
        warnings.warn("odd value", UserWarning, stacklevel=1)
    assert "WARNING UserWarning: odd value" in (tmp_path / "run.log").read_text()
    dem.run(scene, out=tmp_path, progress=False, stop_after=3)
    text = (tmp_path / "run.log").read_text()
    assert "stop: ended early at step" in text
    dem.run(scene, out=tmp_path, progress=False, resume=True)
    text = (tmp_path / "run.log").read_text()
    assert "resume of scene free_fall" in text and text.rstrip().endswith("stop: complete")


def test_no_out_folder_writes_no_log(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    dem.run(dem.load_scene("free_fall"), progress=False)
    assert not (tmp_path / "run.log").exists()


def test_cli_format_nc_writes_series_nc(tmp_path, capsys):
    xr = pytest.importorskip("xarray")
    from dem.cli import main

    assert main(["run", "free_fall", "--out", str(tmp_path), "--format", "npz,nc",
                 "--quiet"]) == 0
    with xr.open_dataset(tmp_path / "series.nc") as ds:
        assert ds.attrs["scene_name"] == "free_fall" and ds["py"].attrs["units"] == "kg m/s"
