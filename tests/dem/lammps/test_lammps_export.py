"""Tests of dem.lammps.export and the export-lammps CLI (no LAMMPS needed)."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

import dem
from dem.cli import main
from dem.effects.base import SceneError
from dem.lammps.export import export_scene, lammps_density, pair_law, terrain_planes
from dem.laws import damping_ratio, restitution


def _read_data(path: Path) -> dict[str, np.ndarray]:
    """Parse the Atoms and Velocities sections of a data.disks file."""
    text = path.read_text().splitlines()
    out: dict[str, list[list[float]]] = {"Atoms": [], "Velocities": []}
    sec = None
    for line in text[1:]:
        s = line.strip()
        if not s:
            continue
        head = s.split("#")[0].strip()
        if head in out:
            sec = head
            continue
        if sec:
            out[sec].append([float(v) for v in s.split()])
    a, v = np.array(out["Atoms"]), np.array(out["Velocities"])
    return {"id": a[:, 0], "type": a[:, 1], "diameter": a[:, 2], "density": a[:, 3],
            "x": a[:, 4], "y": a[:, 5], "z": a[:, 6], "vid": v[:, 0], "vx": v[:, 1],
            "vy": v[:, 2], "wz": v[:, 6]}


def _args(line: str) -> list[str]:
    return line.split()


@pytest.fixture(scope="module")
def bench(tmp_path_factory: pytest.TempPathFactory) -> tuple[dem.Scene, Path]:
    d = tmp_path_factory.mktemp("bench")
    scene = dem.load_scene("bench_kink", n_particles=100)
    export_scene(scene, d, quiet=True)
    return scene, d


def test_data_file_masses_positions_velocities(tmp_path: Path) -> None:
    scene = dem.load_scene("s1_kink", n_particles=30, slope_deg=70)
    scene.particles.omega[:] = np.linspace(-1.0, 1.0, scene.n_particles)
    export_scene(scene, tmp_path, quiet=True)
    d = _read_data(tmp_path / "data.disks")
    p = scene.particles
    assert d["id"].tolist() == list(range(1, p.n + 1))
    np.testing.assert_array_equal(d["diameter"], 2 * p.radius)
    # read_data's sphere mass 4/3 pi R^3 rho_L must equal rockboost's disk mass rho pi R^2 T
    m_lammps = 4.0 / 3.0 * math.pi * (d["diameter"] / 2) ** 3 * d["density"]
    np.testing.assert_allclose(m_lammps, scene.mass, rtol=1e-14)
    np.testing.assert_array_equal(d["x"], p.x)
    np.testing.assert_array_equal(d["y"], p.y)
    np.testing.assert_array_equal(d["z"], 0.0)
    np.testing.assert_array_equal(d["vx"], p.vx)
    np.testing.assert_array_equal(d["wz"], p.omega)


def test_lammps_density_unit_conversion() -> None:
    # unit disk of the LAMMPS benchmark: m = 1, R = 0.5 -> rho_L = 6/pi
    assert lammps_density(np.array([1.0]), np.array([0.5]))[0] == pytest.approx(6 / math.pi,
                                                                               rel=1e-15)


def test_pair_law_round_trips_lammps_gamma(bench: tuple[dem.Scene, Path]) -> None:
    """bench_kink was defined from LAMMPS's gamma_n = 200: the export gives it back."""
    scene, d = bench
    text = (d / "in.scene").read_text()
    line = next(s for s in text.splitlines() if s.startswith("pair_style"))
    a = _args(line)
    assert a[1] == "gran/hooke/history" and a[-1] == "limit_damping"
    kn, kt, gn, gt, xmu, flag = (float(v) for v in a[2:8])
    assert kn == 1e5 and kt == pytest.approx(2 / 7 * 1e5, rel=1e-15)
    assert gn == pytest.approx(200.0, rel=1e-12)
    # LAMMPS gamma_t = gamma_n / 2 in in.kink2d: bench_kink's tangential damping ratio
    assert gt == pytest.approx(100.0, rel=1e-12) and xmu == 0.5 and flag == 1
    walls = [s for s in text.splitlines() if "wall/gran/region" in s]
    assert len(walls) == 4
    for w in walls:
        b = _args(w)
        assert b[4:6] == ["granular", "hooke"] and float(b[6]) == 1e5
        assert float(b[7]) == pytest.approx(200.0, rel=1e-12)  # m_eff = m_i = 1
        # tangential spring k_t, no tangential dashpot, mu; the dashpot m_i gamma_n v_n clamped
        assert b[8:10] == ["tangential", "linear_history"] and float(b[11]) == 0.0
        assert float(b[12]) == 0.5
        assert b[13:16] == ["damping", "mass_velocity", "limit_damping"]


@pytest.mark.parametrize("e", [0.1, 0.25, 0.5, 0.9, 1.0])
def test_gamma_n_gives_our_restitution(e: float) -> None:
    scene = dem.load_scene("impact_normal", restitution=e)
    law = pair_law(scene)
    m_eff = scene.mass[0] / 2
    zeta = law["gamma_n"] / (2 * math.sqrt(law["kn"] / m_eff))
    assert zeta == pytest.approx(damping_ratio(e), rel=1e-12, abs=1e-15)
    assert restitution(zeta) == pytest.approx(e, rel=1e-10)
    assert law["style"] == "gran/hooke" and law["xmu"] == 0.0
    # the dem.lammps.laws conversion agrees
    from dem.lammps.laws import gamma_n_from_restitution

    assert law["gamma_n"] == pytest.approx(
        gamma_n_from_restitution(e, law["kn"], m_eff, clamp=True), rel=1e-9, abs=1e-12)


def test_input_script_settings(bench: tuple[dem.Scene, Path]) -> None:
    scene, d = bench
    text = (d / "in.scene").read_text()
    for needle in ("dimension 2", "atom_style sphere", "comm_modify vel yes",
                   "nve/sphere disc", "fix       e2d all enforce2d", "read_data data.disks",
                   "units     si"):
        assert needle in text
    assert re.search(r"^timestep\s+(\S+)", text, re.M).group(1) == repr(scene.dt) or \
        float(re.search(r"^timestep\s+(\S+)", text, re.M).group(1)) == scene.dt
    assert float(re.search(r"^neighbor\s+(\S+)", text, re.M).group(1)) == scene.skin
    assert int(re.search(r"variable\s+nsteps index (\d+)", text).group(1)) == scene.n_steps
    assert int(re.search(r"^thermo\s+(\d+)", text, re.M).group(1)) == 1000  # 0.2 s / 2e-4
    assert "gravity 1 vector 0 -1 0" in text


def test_manifest(bench: tuple[dem.Scene, Path]) -> None:
    scene, d = bench
    man = json.loads((d / "export.json").read_text())
    assert man["n_particles"] == scene.n_particles
    assert man["mass"]["equal"] and man["warnings"] == []
    assert "mass" in man["units"] and "gamma_n" in man["units"]
    assert any("open end" in n for n in man["terrain_notes"])
    assert man["not_exported"] == []


def test_stress_proxy_listed_not_dropped(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    export_scene(dem.load_scene("s1_kink", n_particles=20), tmp_path)
    man = json.loads((tmp_path / "export.json").read_text())
    assert [x["effect"] for x in man["not_exported"]] == ["stress_proxy"]
    assert "NOT EXPORTED: stress_proxy" in capsys.readouterr().out


def test_base_shaking_refused(tmp_path: Path) -> None:
    scene = dem.load_scene("s1_kink", n_particles=20, effects__base_shaking={"duration": 1.0})
    with pytest.raises(SceneError, match="base_shaking.*moves the terrain"):
        export_scene(scene, tmp_path)
    assert not (tmp_path / "in.scene").exists()


def _polyline_scene(points: list[list[float]]) -> dem.Scene:
    return dem.Scene.from_dict({
        "scene": {"name": "poly", "thickness": 1.0},
        "terrain": {"generator": "polyline", "points": points},
        "particles": {"b": {"generator": "list", "x": [0.0, 3.0], "y": [0.6, 0.6],
                            "radius": 0.5, "density": 1.0}},
        "effects": {"gravity": {"g": 1.0}, "contact": {"stiffness": 1e4, "restitution": 0.5},
                    "terrain": {"stiffness": 1e4, "restitution": 0.5}},
        "run": {"duration": 0.1, "output_interval": 0.01}})


def test_convex_break_refused(tmp_path: Path) -> None:
    hill = _polyline_scene([[-5.0, 0.0], [1.5, 0.0], [6.0, -2.0]])
    with pytest.raises(SceneError, match="convex break"):
        export_scene(hill, tmp_path)


def test_faceted_arc_refused(tmp_path: Path) -> None:
    scene = dem.load_scene("s1_kink", n_particles=20, terrain__arc_radius=20.0)
    with pytest.raises(SceneError, match="faceted arc"):
        export_scene(scene, tmp_path)


def test_collinear_segments_merged() -> None:
    planes, _ = terrain_planes(_polyline_scene([[-5.0, 0.0], [1.0, 0.0], [8.0, 0.0]]))
    assert len(planes) == 1 and planes[0]["segments"] == [0, 1]
    assert planes[0]["normal"] == [0.0, 1.0]


def test_polydisperse_warns(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    scene = dem.load_scene("s1_kink", n_particles=40, particles__mass__polydispersity=0.3)
    ex = export_scene(scene, tmp_path)
    out = capsys.readouterr().out
    assert "POLYDISPERSE" in out and ex.warnings
    lo, hi = ex.manifest["pair"]["restitution_range"]
    assert lo < 0.25 < hi or lo <= 0.25 <= hi


def test_cli_export(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    rc = main(["export-lammps", "s1_kink", "--out", str(tmp_path), "--set", "slope_deg=80",
               "--set", "n_particles=20"])
    assert rc == 0
    assert {p.name for p in tmp_path.iterdir()} >= {"data.disks", "in.scene", "export.json"}
    assert json.loads((tmp_path / "export.json").read_text())["n_particles"] == 20


def test_cli_export_refusal_exit_2(tmp_path: Path) -> None:
    assert main(["export-lammps", "s1_kink", "--out", str(tmp_path),
                 "--set", "terrain__arc_radius=20.0"]) == 2


def test_cli_compare_without_lammps(monkeypatch: pytest.MonkeyPatch,
                                    capsys: pytest.CaptureFixture) -> None:
    monkeypatch.setenv("ROCKBOOST_LMP", "/nonexistent/lmp")
    assert main(["compare-lammps", "bench_kink", "--set", "n_particles=20"]) == 2
    assert "not installed" in capsys.readouterr().err
