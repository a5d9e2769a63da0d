"""validation.study: study points, cache key, resume of a killed run, tables, CLI errors."""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import pytest

import dem
from validation import study
from validation.study import PointResult, study_points
from validation.sweep import cache_key, dem_runner

#: a small S2 scene: CI block, 10 ms (the boost is set within ~0.3 ms of the first contact)
SHORT = {"duration": 0.01}


# ------------------------------------------------------------------------------- points, keys
def test_points_cover_values_seeds_sizes_seed_major() -> None:
    pts = study_points("s3", ["t1", "TJ1"], 2, [1.0, 0.5], "ci")
    assert [(p.seed, p.value, p.size) for p in pts][:4] == [
        (1, "T1", 1.0), (1, "T1", 0.5), (1, "TJ1", 1.0), (1, "TJ1", 0.5)]
    assert {p.seed for p in pts[4:]} == {2}
    half = pts[1].spec.overrides
    assert half["particles__block__r_min"] == pytest.approx(0.375e-3)
    assert half["particles__block__r_max"] == pytest.approx(1.125e-3)
    assert "seed" not in pts[0].spec.overrides and pts[4].spec.overrides["seed"] == 2
    boost = study_points("s2", ["70"], 1, [1.0], "ci", boost_only=True)[0]
    assert boost.spec.overrides["run__stop"] == study.BOOST_STOP


def test_cache_key_is_the_sweeps_content_hash_key(tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    """Key = sweep.cache_key(scene content hash, DEM code version): the seed and the disk
    size change it, an explicit default seed does not, and the entry is the validation
    job's (its runner gives the same key); the hashes are remembered under the cache, so
    a rerun builds no packing to find its runs."""
    runner = study.study_runner(tmp_path)
    a, b = study_points("s2", ["70"], 2, [1.0], "ci")
    (half,) = study_points("s2", ["70"], 1, [0.5], "ci")
    keys = [study._key(runner, p.spec) for p in (a, b, half)]
    assert len(set(keys)) == 3
    expect = cache_key(dem.load_scene("s2_zhao2017", slope_deg=70.0, seed=2).content_hash(),
                       dem_runner().code_version)
    assert keys[1] == expect
    same = study._key(runner, study.RunSpec("s2_zhao2017", {"slope_deg": 70.0, "seed": 1}))
    assert same == keys[0]

    def no_packing(*args: object, **kw: object) -> None:
        raise AssertionError("a remembered hash was computed again")

    monkeypatch.setattr(dem, "load_scene", no_packing)
    # a new runner of the same code version reads the index from disk
    again = dataclasses.replace(runner, scene_hash=study._IndexedHash(str(tmp_path.resolve()),
                                                                      runner.code_version))
    assert [study._key(again, p.spec) for p in (a, b, half)] == keys


# -------------------------------------------------------------------------------------- tables
def _fake(points: list, values: dict) -> list[PointResult]:
    return [PointResult(p, None if values.get(i) is None else
                        {"boost": values[i], "n_particles": 500 if p.size == 1.0 else 2000},
                        "done" if values.get(i) is not None else "not run")
            for i, p in enumerate(points)]


def test_table_from_finished_and_unfinished_runs(tmp_path: Path) -> None:
    pts = study_points("s2", ["70", "90"], 3, [1.0, 0.5], "ci")
    # order: seed-major, then value, then size -> indices per (seed, value, size)
    idx = {(p.seed, p.value, p.size): i for i, p in enumerate(pts)}
    vals = {idx[(1, "70", 1.0)]: 0.5, idx[(2, "70", 1.0)]: 0.7, idx[(3, "70", 1.0)]: 0.6,
            idx[(1, "70", 0.5)]: 0.4, idx[(1, "90", 1.0)]: math.inf}
    res = _fake(pts, vals)
    rows = {(r["value"], r["size"]): r for r in study.stats_rows(res, ["boost"])}
    r = rows[("70", 1.0)]
    assert (r["n"], r["n_asked"], r["disks"]) == (3, 3, 500)
    assert r["mean"] == pytest.approx(0.6) and r["sd"] == pytest.approx(0.1)
    assert (r["min"], r["max"]) == (0.5, 0.7)
    one = rows[("70", 0.5)]
    assert one["n"] == 1 and one["mean"] == 0.4 and math.isnan(one["sd"])
    assert rows[("90", 1.0)]["mean"] == math.inf
    assert rows[("90", 0.5)]["n"] == 0 and rows[("90", 0.5)]["disks"] is None
    md = study.write_tables("s2", res, tmp_path, ["boost"])
    assert "5 of 12 runs finished" in md
    assert "| 70 | 1 | 1.5 | 500 | 3 / 3 | 0.6 | 0.1 | 0.5 – 0.7 | 0.341 |" in md
    assert "| 90 | 0.5 | 0.75 | - | 0 / 3 | - | - | - – - |" in md
    assert (tmp_path / "s2_study.csv").read_text().count("\n") == 5
    runs = (tmp_path / "s2_runs.csv").read_text().splitlines()
    assert len(runs) == 13 and sum(",not run," in line for line in runs) == 7


def test_s2_comparison_with_zhao2017() -> None:
    text = "\n".join(study.s2_comparison({
        40.0: {"boost": 0.01, "damage": 0.30}, 60.0: {"boost": 0.19},
        70.0: {"boost": 0.52, "E_frag_over_E0": 0.0188}, 90.0: {"boost": math.inf}}))
    assert "trend agrees" in text
    assert "boost at 60 deg: 0.19 vs 0.091, 2D/3D = 2.09 (differs)" in text
    assert "damage ratio at 40 deg: 0.3 vs 0.396, 2D/3D = 0.758 (same order)" in text
    assert "E_frag/E0 at 70 deg: 0.0188 vs 0.0395, 2D/3D = 0.476 (differs)" in text
    assert "boost at 90 deg: inf" in text
    falling = "\n".join(study.s2_comparison({60.0: {"boost": 0.5}, 70.0: {"boost": 0.2}}))
    assert "trend differs" in falling


# -------------------------------------------------------------------- resume of a killed run
def test_a_killed_run_is_resumed_from_its_checkpoint_not_restarted(tmp_path: Path) -> None:
    """A worker killed mid-run leaves CACHE/.work-<key>/checkpoint.npz; the next study
    resumes it there (steps run < steps) and gives the uninterrupted run's observables
    (one thread: bit-identical); the work folder goes once the run is in the cache."""
    (pt,) = study_points("s2", ["70"], 1, [1.0], "ci", extra=SHORT)
    cache = tmp_path / "cache"
    runner = study.study_runner(cache, checkpoint_every=5)
    work = study.work_dir(cache.resolve(), study._key(runner, pt.spec))
    code = (f"import dem; dem.run(dem.load_scene('s2_zhao2017', **{dict(pt.spec.overrides)!r}),"
            f" out={str(work)!r}, progress=False, checkpoint_every=5)")
    proc = subprocess.Popen([sys.executable, "-c", code])
    try:
        deadline = time.monotonic() + 60
        while not (work / "checkpoint.npz").is_file() and proc.poll() is None:
            assert time.monotonic() < deadline, "no checkpoint within 60 s"
            time.sleep(0.02)
    finally:
        proc.kill()
        proc.wait()
    assert not (work / "result.npz").exists(), "the run ended before it was killed"
    (got,) = study.finished_points([pt], runner, cache)
    assert got.status == "in progress (checkpoint)"

    # the same runner: its code version (a hash of dem/) is the one of the checkpoint's key
    (res,) = study.run_study([pt], cache, runner=runner, use_dask=False, progress=False)
    assert res.status == "done" and res.obs["resumed"] is True
    assert not work.exists()
    result = dem.load_result(res.path / "result.npz")
    assert 0 < result.meta["timing"]["steps_run"] < result.meta["steps"]

    (fresh,) = study.run_study([pt], tmp_path / "fresh", use_dask=False, progress=False)
    assert fresh.obs["resumed"] is False
    for k in ("boost", "damage", "fragments", "E_diss_over_E0", "L_s", "steps"):
        assert res.obs[k] == fresh.obs[k], k

    # cached now; observables of another analysis version are derived again, run kept
    f = res.path / "observables.json"
    stale = dict(json.loads(f.read_text()), boost=123.0, analysis_version="older")
    f.write_text(json.dumps(stale))
    (again,) = study.run_study([pt], cache, runner=runner, use_dask=False, progress=False)
    assert again.status == "cached" and again.obs["boost"] == fresh.obs["boost"]
    assert again.obs["resumed"] is True and again.obs["analysis_version"] != "older"


# ------------------------------------------------------------------------------------ the CLI
def _cli(argv: list[str]) -> tuple[int, str]:
    from validation.cli import main

    with contextlib.redirect_stderr(io.StringIO()) as err, contextlib.redirect_stdout(io.StringIO()):
        status = main(["study", *argv])
    return status, err.getvalue()


@pytest.mark.parametrize(("argv", "says"), [
    (["s9"], "study 's9' is not known: valid studies are s2 s3 s4 s5"),
    (["s2", "--values", "45"], "--values 45: valid slope_deg values are 40 50 60 70 80 90"),
    (["s3", "--values", "T9"], "--values T9: valid config values are T1"),
    (["s2", "--values", "70", "--sizes", "-1"], "--sizes -1.0: valid range (0, 10]"),
    (["s2", "--values", "70", "--seeds", "0"], "--seeds 0: valid range [1, 1000]"),
    (["s2", "--values", "70", "--workers", "0"], "--workers 0: valid range [1, 1024]"),
    (["s2", "--values", "70", "--scheduler", "tcp://127.0.0.1:1"],
     "--scheduler tcp://127.0.0.1:1 is not reachable within"),
    (["s2", "--values", "70", "--scheduler", "nonsense"], "expected tcp://HOST:PORT"),
    (["s2", "--boost-only", "--observables", "damage"],
     "--observables damage: valid for s2 --boost-only are boost t_end steps"),
])
def test_cli_errors_are_one_line(tmp_path: Path, argv: list[str], says: str) -> None:
    status, err = _cli([*argv, "--out", str(tmp_path)])
    assert status == 2
    assert err.count("\n") == 1 and err.startswith("python -m validation study: error: ")
    assert says in err


def test_cli_table_only_runs_nothing(tmp_path: Path) -> None:
    status, _ = _cli(["s2", "--values", "70", "--seeds", "2", "--tier", "ci", "--table-only",
                      "--out", str(tmp_path)])
    assert status == 1  # nothing finished
    assert "0 of 2 runs finished" in (tmp_path / "s2_study.md").read_text()
    assert not any((tmp_path / ".rockboost_cache").glob(".work-*"))


def test_runs_of_the_shipped_scene_are_linked_in_the_figures_layout(tmp_path: Path) -> None:
    """OUT/<scene>/<value> -> the cache entry of the run of the scene as shipped (seed 1,
    size 1): what `python -m paper_figures --study OUT` reads; other runs are not linked,
    a real folder already there is kept."""
    pts = study_points("s2", ["60", "70"], 2, [1.0, 0.5], "ci")
    entries = []
    for i, _ in enumerate(pts):
        e = tmp_path / "out" / ".rockboost_cache" / f"k{i}"
        e.mkdir(parents=True)
        (e / "result.npz").write_text(str(i))
        entries.append(e)
    res = [PointResult(p, {"boost": 0.1}, "done", e) for p, e in zip(pts, entries, strict=True)]
    (tmp_path / "out" / "s2_zhao2017" / "60").mkdir(parents=True)  # an older real run folder
    made = study.link_runs(res, tmp_path / "out")
    link = tmp_path / "out" / "s2_zhao2017" / "70"
    assert made == [link] and link.is_symlink()
    i70 = next(i for i, p in enumerate(pts) if (p.value, p.seed, p.size) == ("70", 1, 1.0))
    assert (link / "result.npz").read_text() == str(i70)
    assert not (tmp_path / "out" / "s2_zhao2017" / "60").is_symlink()


def test_three_sizes_are_extrapolated_with_the_convergence_model(tmp_path: Path) -> None:
    """≥ 3 sizes with finished seeds: q0 ± u of dem.observables.convergence.extrapolate on
    the mean disk radii; a value with only 2 finished sizes is not extrapolated."""
    from dem.observables.convergence import extrapolate

    pts = study_points("s2", ["60", "70"], 3, [1.0, 0.8, 0.64], "ci")
    q = {1.0: 0.70, 0.8: 0.62, 0.64: 0.57}
    res = [PointResult(p, None if (p.value == "60" and p.size == 0.64) else
                       {"boost": q[p.size] + 0.01 * (p.seed - 2) * p.size}, "done")
           for p in pts]
    res = [r if r.obs is not None else PointResult(r.point, None, "not run") for r in res]
    (row,) = study.extrapolated_rows(res, ["boost"])
    assert row["value"] == "70" and (row["n_sizes"], row["n_runs"]) == (3, 9)
    hs = sorted({p.h for p in pts}, reverse=True)
    assert hs[0] == pytest.approx(1.5e-3)  # mean radius of the CI block (0.75-2.25 mm)
    vals = [[q[f] + 0.01 * (s - 2) * f for s in (1, 2, 3)] for f in (1.0, 0.8, 0.64)]
    e = extrapolate(hs, vals)
    assert row["q0"] == pytest.approx(e.q0) and row["u"] == pytest.approx(e.uncertainty)
    md = study.write_tables("s2", res, tmp_path, ["boost"])
    assert "Extrapolated to zero disk size" in md and "- slope_deg 70: boost(h -> 0) = " in md
    assert (tmp_path / "s2_extrapolated.csv").read_text().count("\n") == 2


# ------------------------------------------------------------------ measures of a study run
def test_front_points_are_the_cases_short_front_runs() -> None:
    """``--front``: the S3 case's front run (0.6 ms, 2 μs snapshots) for every point; other
    families and --boost-only with it are refused."""
    from validation.cases.zhao2018_s3_dem import FRONT_RUN

    pts = study_points("s3", ["T1", "T2"], 2, [1.0], "ci", front=True)
    assert all(p.spec.overrides["duration"] == FRONT_RUN["duration"]
               and p.spec.overrides["front_cadence"] == FRONT_RUN["front_cadence"] for p in pts)
    with pytest.raises(ValueError, match="valid for s3 only"):
        study_points("s4", ["T1"], 1, [1.0], "ci", front=True)
    with pytest.raises(ValueError, match="give one of them"):
        study_points("s3", ["T1"], 1, [1.0], "ci", front=True, boost_only=True)


@pytest.mark.parametrize("config", ["T1", "T2", "T4", "TJ1"])
def test_front_observables_are_the_paper_front_of_the_run(config: str) -> None:
    """The study's front observables are dem's paper_front of the run with the
    configuration's joint cuts: one subdomain more than joints, the Eq. 2 ratio over the
    paper's 1132 m/s, and the threshold sensitivity computed (not copied from 5 N)."""
    from dem.observables.force_front_paper import paper_front
    from validation.cases.zhao2018_s3_dem import FRONT_RUN

    r = dem.run(dem.load_scene("s3_zhao2018", config=config, seed=1,
                               **{**FRONT_RUN, "duration": 2.5e-4}), progress=False)
    o = study.observables(r)
    assert "boost" not in o                      # 0.25 ms: the boost is not set
    assert o["n_cuts"] == {"T1": 0, "T2": 1}.get(config, o["n_cuts"])
    if config == "TJ1":  # random sets drawn from the scene's seed, as the scene drew them
        assert o["n_cuts"] >= 2
        return  # at CI size the first subdomain holds < 2 curves: no near-field line
    if config == "T1":                           # no joint: no cut
        assert o["wave_speed"] == pytest.approx(paper_front(r).near_field_speed)
    if config == "T4":  # one longitudinal joint: two layers, each read on its own disks
        from dem.observables.force_front_paper import paper_front_layers, run_joint_layers

        fl = paper_front_layers(r, run_joint_layers(r), cut_width=3e-3)
        assert o["n_layers"] == 2 and o["n_cuts"] == 0
        assert [o["wave_speed_layer1"], o["wave_speed_layer2"]] == pytest.approx(
            [f.near_field_speed for f in fl], nan_ok=True)
        assert math.isfinite(o["wave_speed_layer1"])
    else:
        assert "n_layers" not in o
    assert o["wave_speed_over_eq2"] == pytest.approx(o["wave_speed"] / 1132.0, rel=2e-3)
    assert "wave_speed_sub2" in o if config == "T2" else "wave_speed_sub2" not in o
    assert math.isfinite(o["wave_speed"]) and o["wave_speed"] > 0
    assert o["wave_speed_2.5N"] != o["wave_speed_10N"]


def test_summary_table_has_plain_columns_and_spreads(tmp_path: Path) -> None:
    """One row per value × size; the labels of LABELS; "mean ± sd (n)" cells that a
    changed run would change."""
    pts = study_points("s4", ["T1", "T3"], 2, [1.0], "ci")
    vals = {("T1", 1): -0.02, ("T1", 2): -0.04, ("T3", 1): 0.01, ("T3", 2): 0.03}
    res = [PointResult(p, {"front_phi_v": vals[(p.value, p.seed)], "n_particles": 1900},
                       "done") for p in pts]
    study.write_tables("s4", res, tmp_path, ["front_phi_v", "whole_phi_E"])
    md = (tmp_path / "s4_summary.md").read_text()
    assert "| config | size | disks | front phi_v |" in md and "whole phi_E" not in md
    assert "| T1 | 1 | 1900 | -0.03 ± 0.014 (2) |" in md
    assert "| T3 | 1 | 1900 | 0.02 ± 0.014 (2) |" in md
    import csv
    rows = list(csv.DictReader((tmp_path / "s4_summary.csv").open()))
    assert [r["config"] for r in rows] == ["T1", "T3"]
    assert float(rows[0]["front phi_v mean"]) == pytest.approx(-0.03)
    assert rows[1]["front phi_v n"] == "2"


def test_s4_observables_are_the_separation_and_arc_measures(monkeypatch: pytest.MonkeyPatch
                                                             ) -> None:
    """S4 rows: Lin's separation-event changes under plain names beside the arc window's
    ``sub_blocks.*``; the configuration read from the run's own scene."""
    import types

    import validation.cases.lin2022_s4_dem as s4

    seen = {}
    ch = types.SimpleNamespace(as_dict=lambda: {"phi_v": -0.3, "phi_e": -0.5})

    def fake(result: object, config: str) -> dict:
        seen["config"] = config
        out = {"t_sep": 3.1e-3, "cracked": True, "t_first_break": 3.0e-3, "window": 2.8e-5,
               "late": False, "arc": {"changes": {"front": ch}, "t_before": 1e-3,
                                      "t_after": 4e-3}}
        for k, part in enumerate(("whole", "front", "rear")):
            out[f"phi_v {part}"], out[f"phi_E {part}"] = -0.01 * (k + 1), -0.02 * (k + 1)
        return out

    monkeypatch.setattr(s4, "observe", fake)
    r = dem.run(dem.load_scene("s4_lin2022", config="T3", duration=2e-5), progress=False)
    monkeypatch.setattr(type(r), "momentum_boost", lambda self: 0.0)  # 20 us: no floor yet
    o = study.observables(r)
    assert seen["config"] == "T3"
    assert (o["whole_phi_v"], o["front_phi_v"], o["rear_phi_E"]) == (-0.01, -0.02, -0.06)
    assert o["t_separation"] == 3.1e-3 and o["cracked"] == 1.0
    assert o["sub_blocks.front.phi_v"] == -0.3 and o["t_after"] == 4e-3


@pytest.mark.slow
def test_s5_observables_of_a_short_run() -> None:
    """S5 rows from a run through the settle phase and 10 s of shaking: shares of the
    dissipation that sum to one with nothing unlisted, the equilibrium check's ratio,
    a boost-free row."""
    r = dem.run(dem.load_scene("s5_tangjia_ci", duration=40.0), progress=False)
    o = study.observables(r)
    assert "boost" not in o
    shares = o["friction_share"] + o["collision_share"] + o["other_damping_share"]
    assert shares == pytest.approx(1.0, abs=1e-9)
    assert o["t_shaking_start"] == pytest.approx(30.0)
    # the settle damping brings the mass to equilibrium before the shaking (scene header)
    assert 0.0 < o["equilibrium_ratio"] < 1e-3 and o["equilibrium_ok"] == 1.0
    assert o["other_damping_share"] == 0.0  # the settle damping is off during the shaking
    assert math.isfinite(o["mean_speed_phase1"]) and o["broken_after_shaking"] == 0.0
