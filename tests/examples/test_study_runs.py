"""examples/study_runs.py: the table and the Zhao 2017 comparison built from finished runs."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import pytest

SPEC = importlib.util.spec_from_file_location(
    "study_runs", Path(__file__).resolve().parents[2] / "examples" / "study_runs.py")
study_runs = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(study_runs)


def _obs(boost: float, damage: float, frag: float = 0.02, diss: float = 0.95) -> dict:
    return {"n_particles": 21345, "boost": boost, "damage": damage, "fragments": 40,
            "weibull_d_c": 0.3, "weibull_nu": 2.0, "weibull_r2": 0.95, "E_frag_over_E0": frag,
            "E_diss_over_E0": diss, "residual": 3e-4, "L_s": 0.9, "L95": 0.7, "L_c": 0.25,
            "H_over_L": 0.2, "wall_s": 3600.0, "threads": 1, "commit": "abc1234"}


def _write(out: Path, value: str, obs: dict) -> None:
    d = out / "s2_zhao2017_study" / value
    d.mkdir(parents=True)
    (d / "observables.json").write_text(json.dumps(obs))


def test_s2_table_rows_and_comparison(tmp_path: Path) -> None:
    _write(tmp_path, "40", _obs(0.01, 0.30))
    _write(tmp_path, "60", _obs(0.19, 0.35))
    _write(tmp_path, "70", _obs(0.52, 0.48, frag=0.0188))
    _write(tmp_path, "90", _obs(math.inf, 0.70))
    rows = study_runs.table_rows("s2", tmp_path)
    assert [r["slope_deg"] for r in rows] == ["40", "60", "70", "90"]
    assert rows[1]["boost 3D (Zhao T2)"] == "0.091" and rows[3]["boost"] == "inf"
    text = "\n".join(study_runs.s2_comparison(tmp_path))
    assert "trend agrees" in text
    assert "boost at 60 deg: 0.19 vs 0.091, 2D/3D = 2.09 (differs)" in text
    assert "damage ratio at 40 deg: 0.3 vs 0.396, 2D/3D = 0.758 (same order)" in text
    assert "E_frag/E0 at 70 deg: 0.0188 vs 0.0395, 2D/3D = 0.476 (differs)" in text
    assert "not run yet: 50, 80 deg" in text
    md = study_runs.write_table("s2", tmp_path)
    assert (tmp_path / "s2_table.md").read_text() == md
    assert (tmp_path / "s2_table.csv").read_text().count("\n") == 5


def test_falling_boost_is_reported_as_a_differing_trend(tmp_path: Path) -> None:
    _write(tmp_path, "60", _obs(0.5, 0.35))
    _write(tmp_path, "70", _obs(0.2, 0.48))
    assert "trend differs" in "\n".join(study_runs.s2_comparison(tmp_path))


def test_table_without_runs_and_bad_values_are_refused(tmp_path: Path) -> None:
    with pytest.raises(SystemExit, match="no finished s2 runs"):
        study_runs.write_table("s2", tmp_path)
    with pytest.raises(SystemExit):
        study_runs.main(["run", "s2", "--values", "45", "--out", str(tmp_path)])


def test_override_numbers_compare_as_floats() -> None:
    assert study_runs._numbers_as_float({"a": [70, True], "b": 1.5}) == {"a": [70.0, True], "b": 1.5}


def test_s3_table_compares_the_front_speed_with_the_p_wave_speed(tmp_path: Path) -> None:
    import boost
    import dem

    obs = _obs(0.5, 0.49) | {"front_speed": 900.0, "front_speed_ci": [880.0, 920.0],
                             "damage_layers": [1.0, 0.9, 0.6, 0.3, 0.1, 0.05]}
    d = tmp_path / "s3_zhao2018" / "T2"
    d.mkdir(parents=True)
    (d / "observables.json").write_text(json.dumps(obs))
    (row,) = study_runs.table_rows("s3", tmp_path, tier="ci")
    porosity = dem.load_scene("s3_zhao2018", config="T2").frames["block"]["porosity"]
    vp = float(boost.p_wave_speed(1.25e9, 0.25, porosity, 2650.0))
    assert row["config"] == "T2" and row["front speed (m/s)"] == "900 [880, 920]"
    assert float(row["v_p (m/s)"]) == pytest.approx(vp, rel=5e-3)
    assert float(row["front / v_p"]) == pytest.approx(900.0 / vp, rel=5e-2)


def test_an_interrupted_run_resumes_from_its_checkpoint(tmp_path: Path) -> None:
    """A study run left unfinished (session end) resumes from its checkpoint and gives the
    observables of an uninterrupted run (one thread: bit-identical)."""
    import dem

    whole = study_runs.run_one("s2", "60", tmp_path / "whole", "ci", 1, False, checkpoint_every=5)
    part = tmp_path / "part" / "s2_zhao2017" / "60"
    scene = dem.load_scene("s2_zhao2017", slope_deg=60.0)
    dem.run(scene, out=part, progress=False, checkpoint_every=5, stop_after=40)
    assert (part / "checkpoint.npz").exists() and not (part / "observables.json").exists()
    folder = study_runs.run_one("s2", "60", tmp_path / "part", "ci", 1, False, checkpoint_every=5)
    a = json.loads((whole / "observables.json").read_text())
    b = json.loads((folder / "observables.json").read_text())
    assert b["resumed"] is True and a["resumed"] is False
    for k in ("boost", "damage", "fragments", "E_frag_over_E0", "E_diss_over_E0", "L_s"):
        assert a[k] == b[k], k


def test_reobserve_recomputes_the_observables_and_keeps_the_run_record(tmp_path: Path) -> None:
    """`reobserve` derives observables.json again from result.npz (after a change of an
    observable's definition) without rerunning, keeping the run's own record."""
    folder = study_runs.run_one("s2", "60", tmp_path, "ci", 1, False)
    f = folder / "observables.json"
    first = json.loads(f.read_text())
    stale = dict(first, boost=123.0, commit="older", wall_s=42.0, resumed=True)
    f.write_text(json.dumps(stale))
    study_runs.main(["reobserve", "s2", "--values", "60", "--tier", "ci", "--out", str(tmp_path)])
    again = json.loads(f.read_text())
    assert again["boost"] == first["boost"] != 123.0
    assert (again["commit"], again["wall_s"], again["resumed"]) == ("older", 42.0, True)
    assert (tmp_path / "s2_table.md").exists()
