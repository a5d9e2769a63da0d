"""Tests of dem.lammps.compare: series alignment and metrics (no LAMMPS), and
LAMMPS-backed cross-checks (marked ``lammps``, skipped when ``lmp`` is absent)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import dem
from dem.lammps.compare import (
    compare_lammps,
    compare_series,
    contacts_per_particle,
    lammps_series,
    series_difference,
)
from dem.lammps.runner import find_lmp, parse_dump, parse_log

needs_lmp = pytest.mark.skipif(
    find_lmp() is None,
    reason="LAMMPS binary lmp not found (pip install rockboost[lammps], or set ROCKBOOST_LMP)")


def _series(steps: np.ndarray, f: float = 1.0) -> dict[str, np.ndarray]:
    t = steps * 0.1
    return {"step": steps, "px": f * t, "py": -t, "ke": t**2, "ke_trans": t**2,
            "ke_rot": 0 * t}


def test_series_difference_normalised() -> None:
    assert series_difference(np.array([0.0, 1.1]), np.array([0.0, 1.0])) == pytest.approx(0.1)
    assert series_difference(np.zeros(3), np.zeros(3)) == 0.0


def test_compare_series_aligns_by_step() -> None:
    lm = _series(np.arange(0, 11))            # every step
    rb = _series(np.arange(0, 11, 2), 1.01)   # every other step, 1 % off in px
    out = compare_series(lm, rb, 0.1, t_impact=0.4)
    assert out["n_samples"] == 6
    assert out["px"]["full"] == pytest.approx(0.01 / 1.01, rel=1e-9)
    assert out["py"]["full"] == 0.0 and out["ke_rot"]["full"] == 0.0
    assert out["t_through"] == pytest.approx(1.0)  # px grows: its peak is at the end
    assert out["px"]["agree_until"] == pytest.approx(1.0)


def test_lammps_series_from_log() -> None:
    log = ("Step Time v_px v_py c_ke v_ker c_cavg Atoms\n"
           "0 0 1 2 3 4 5 10\n10 0.1 1 2 3 4 5 10\n"
           "Loop time of 0.1 on 1 procs for 10 steps with 10 atoms\n")
    s = lammps_series(parse_log(log))
    assert s["step"].tolist() == [0, 10] and s["ke"].tolist() == [7.0, 7.0]
    with pytest.raises(ValueError, match="thermo columns"):
        lammps_series(parse_log("Step Atoms\n0 1\nLoop time of 1 on 1 procs for 0 steps "
                                "with 1 atoms\n"))


def test_contacts_per_particle() -> None:
    x = np.array([0.0, 0.999, 1.998, 10.0])
    assert contacts_per_particle(x, np.zeros(4), np.full(4, 0.5)) == pytest.approx(1.0)


# ------------------------------------------------------------------ LAMMPS-backed


@pytest.mark.lammps
@needs_lmp
@pytest.mark.parametrize("e", [0.5, 0.9])
def test_head_on_rebound_matches(tmp_path: Path, e: float) -> None:
    """Two equal disks, head on: LAMMPS's rebound equals rockboost's to < 1 %."""
    scene = dem.load_scene("impact_normal", restitution=e)
    cmp = compare_lammps(scene, out=tmp_path)
    d = parse_dump((tmp_path / "final.dump").read_text())
    vl = d["vx"][np.argsort(d["id"])]
    from dem.lammps.compare import run_rockboost

    vr = run_rockboost(scene)["final"]["vx"]
    v0 = scene.particles.vx[0] - scene.particles.vx[1]
    e_l, e_r = (vl[1] - vl[0]) / v0, (vr[1] - vr[0]) / v0
    assert e_l == pytest.approx(e_r, rel=0.01)
    assert e_r == pytest.approx(e, rel=0.01)
    assert cmp.differences["ke"]["full"] < 0.01


@pytest.mark.lammps
@needs_lmp
def test_bench_kink_small_momentum_histories(tmp_path: Path) -> None:
    scene = dem.load_scene("bench_kink", n_particles=200, n_steps=2000)
    cmp = compare_lammps(scene, out=tmp_path)
    for name in ("px", "py", "ke_trans"):
        assert cmp.differences[name]["full"] < 1e-3, (name, cmp.differences[name])
    assert cmp.final["max_distance"] < 1e-3
    assert abs(cmp.contacts["lammps_final"] - cmp.contacts["rockboost_final"]) < 0.05
    assert (tmp_path / "compare.json").is_file()
    assert "particle-steps/s" in cmp.report()
