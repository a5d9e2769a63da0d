"""Tests of paper_figures: every figure on tiny inputs, the CLI, unavailable figures."""

from __future__ import annotations

from pathlib import Path

import pytest

import paper_figures
from paper_figures import FigureUnavailable, cli, core
from paper_figures.synthetic import kink_result

ANALYTIC = ["boost_vs_slope", "sector_construction", "two_clast_stretching", "powerlaw_continuity",
            "runout_increase"]


def _check_outputs(paths: list[Path], name: str) -> None:
    names = {p.name for p in paths}
    assert f"{name}.png" in names and f"{name}.txt" in names, names
    assert f"{name}.pdf" in names, names
    for p in paths:
        assert p.is_file() and p.stat().st_size > 0, p
    caption = (paths[0].parent / f"{name}.txt").read_text()
    assert caption.startswith(f"{name}: ")
    assert "Command (data and figure): python -m paper_figures" in caption
    assert f" {name}\n" in caption  # the command names this figure


@pytest.fixture(scope="module")
def s1_data() -> dict[float, object]:
    return {b: kink_result(b, n=9, n_snapshots=40) for b in (40.0, 80.0)}


@pytest.fixture(scope="module")
def s2_data() -> dict[float, object]:
    return {b: kink_result(b, n=60, bonded=True, seed=int(b), drop_height=0.425, radius=1e-3)
            for b in (50.0, 90.0)}


def test_names_and_modules_consistent() -> None:
    required = {"boost_vs_slope", "sector_construction", "two_clast_stretching",
                "powerlaw_continuity", "runout_increase", "s1_stress_snapshots", "momentum_vs_time",
                "energy_budget", "deposits", "fragment_sizes", "damage_vs_strain_rate",
                "jointed_deposits", "lin_velocity_change", "accuracy_cost", "impact_animation"}
    assert required <= set(paper_figures.names())
    for name in paper_figures.names():
        mod = paper_figures.module(name)
        assert callable(mod.make), name
        assert mod.NAME == name


@pytest.mark.parametrize("name", ANALYTIC)
def test_analytic_figures(name: str, tmp_path: Path) -> None:
    _check_outputs(paper_figures.make(name, tmp_path), name)


def test_unknown_tier_rejected(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="tier"):
        paper_figures.make("runout_increase", tmp_path, tier="huge")


def test_s1_figures_on_synthetic_results(tmp_path: Path, s1_data: dict, s2_data: dict) -> None:
    for name in ("momentum_vs_time", "deposits"):
        _check_outputs(paper_figures.make(name, tmp_path, data={"s1_kink": s1_data,
                                                                "s2_zhao2017": s2_data}), name)
        assert "injected" in (tmp_path / f"{name}.txt").read_text()
    _check_outputs(paper_figures.make("s1_stress_snapshots", tmp_path, data=s1_data[40.0]),
                   "s1_stress_snapshots")
    _check_outputs(paper_figures.make("energy_budget", tmp_path, data=s1_data), "energy_budget")


def test_animation_on_synthetic_result(tmp_path: Path) -> None:
    paths = paper_figures.make("impact_animation", tmp_path,
                               data=kink_result(60.0, n=6, n_snapshots=40))
    _check_outputs(paths, "impact_animation")
    assert any(p.suffix in (".gif", ".mp4") for p in paths)


@pytest.mark.parametrize("name", ["fragment_sizes", "damage_vs_strain_rate"])
def test_s2_figures_on_synthetic_bonded_results(name: str, tmp_path: Path, s2_data: dict) -> None:
    _check_outputs(paper_figures.make(name, tmp_path, data=s2_data), name)


def test_s3_s4_figures_on_synthetic_bonded_results(tmp_path: Path) -> None:
    s3 = {c: kink_result(70.0, n=60, bonded=True, seed=k, config=c) for k, c in enumerate(("T1", "TJ1"))}
    _check_outputs(paper_figures.make("jointed_deposits", tmp_path, data=s3), "jointed_deposits")
    s4 = {c: kink_result(30.0, n=30, bonded=True, seed=k, config=c)
          for k, c in enumerate(("T1", "T3", "T4", "T6"))}
    _check_outputs(paper_figures.make("lin_velocity_change", tmp_path, data=s4), "lin_velocity_change")


def test_accuracy_cost_injected_and_from_json(tmp_path: Path) -> None:
    from validation.accuracy_cost import CostPoint, StudyResult

    data = [StudyResult("m", "d.", [CostPoint("m", "n=10", 10, 0.05, 1e-3),
                                   CostPoint("m", "n=100", 100, 0.0, 1e-2)]),
            StudyResult("dem", "d.", [], "not run: needs the DEM")]
    _check_outputs(paper_figures.make("accuracy_cost", tmp_path / "a", data=data), "accuracy_cost")
    # the main job's accuracy_cost.json next to the cache is read when present
    cache = tmp_path / "vout" / ".rockboost_cache"
    cache.mkdir(parents=True)
    (cache.parent / "accuracy_cost.json").write_text(
        '[{"study": "s", "problem": null, "points": [{"method": "s", "setting": "n=1", "param": 1, '
        '"error": 0.1, "seconds": 0.01, "reference": "x"}]}]')
    paths = paper_figures.make("accuracy_cost", tmp_path / "b", cache=cache)
    assert "read from" in (tmp_path / "b" / "accuracy_cost.txt").read_text()
    _check_outputs(paths, "accuracy_cost")


def test_accuracy_cost_without_json_measures_the_dem_series(tmp_path: Path, monkeypatch) -> None:
    # no accuracy_cost.json: the figure measures every study itself, the DEM series from their
    # runs in the shared cache (computed and stored on the first call, read back on the second)
    import validation.accuracy_cost as ac
    from validation.core import RunSpec

    spec = RunSpec("free_fall", {})

    def measure(results, tier):
        rec = results[spec]
        return [ac.CostPoint("dem demo", "n=1", 1, 0.01, rec.seconds)]

    study = ac.CostStudy("dem demo", "d.", measure, runs=lambda tier: [spec])
    monkeypatch.setattr(ac, "STUDIES", [study])
    cache = tmp_path / "vout" / ".rockboost_cache"
    for k, how in enumerate(("computed now", "read from the cache")):
        out = tmp_path / f"f{k}"
        _check_outputs(paper_figures.make("accuracy_cost", out, cache=cache), "accuracy_cost")
        cap = " ".join((out / "accuracy_cost.txt").read_text().split())
        assert "not found: the studies were computed now" in cap
        assert "free_fall" in cap and how in cap
        assert "Studies without points" not in cap
    assert any(cache.iterdir())


@pytest.mark.parametrize("name,scene", [("fragment_sizes", "s2_zhao2017"),
                                        ("damage_vs_strain_rate", "s2_zhao2017"),
                                        ("jointed_deposits", "s3_zhao2018"),
                                        ("lin_velocity_change", "s4_lin2022")])
def test_missing_scene_raises_figure_unavailable(name: str, scene: str, tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(core, "scene_available", lambda s: s not in core.BONDED_SCENES)
    with pytest.raises(FigureUnavailable, match=rf"needs scene '{scene}' \(the bonded DEM\)"):
        paper_figures.make(name, tmp_path, cache=tmp_path / "cache")
    assert not list(tmp_path.glob(f"{name}.*"))


def test_missing_module_raises_figure_unavailable() -> None:
    with pytest.raises(FigureUnavailable, match="needs module"):
        core.require_module("dem.no_such_module_here")


def test_cli_list(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["--list"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in out] == paper_figures.names()
    assert all(len(line.split()) > 2 for line in out)  # a description on every line
    assert not any("(needs" in line for line in out)  # the DEM scenes ship with the package


def test_cli_unknown_name(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert cli.main(["--out", str(tmp_path), "no_such_figure"]) == 2
    err = capsys.readouterr().err
    assert "unknown figure(s): no_such_figure" in err and "boost_vs_slope" in err
    assert not any(tmp_path.iterdir())


def test_cli_makes_named_and_reports_skipped(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(core, "scene_available", lambda s: s not in core.BONDED_SCENES)
    rc = cli.main(["--out", str(tmp_path), "--cache", str(tmp_path / "cache"),
                   "runout_increase", "fragment_sizes"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "[1/2] runout_increase" in out and "made: runout_increase.png" in out
    assert "skipped: needs scene 's2_zhao2017' (the bonded DEM)" in out
    assert "1 made, 1 skipped, 0 failed" in out
    assert (tmp_path / "runout_increase.png").is_file()


def test_cli_reports_failure(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                             monkeypatch: pytest.MonkeyPatch) -> None:
    def boom(*a: object, **k: object) -> list[Path]:
        raise RuntimeError("boom")

    monkeypatch.setattr(paper_figures.module("runout_increase"), "make", boom)
    assert cli.main(["--out", str(tmp_path), "runout_increase"]) == 1
    assert "FAILED: RuntimeError: boom" in capsys.readouterr().out


def test_real_short_dem_run_is_cached_and_plotted(tmp_path: Path) -> None:
    """One very short real S1 run through the validation sweep: computed once, then cached."""
    from validation.core import RunSpec

    spec = RunSpec("s1_kink", {"n_particles": 12, "drop_height": 5.0, "run__duration": 2.5,
                               "run__snapshot_interval": 0.1})
    cache = tmp_path / "cache"
    log1 = core.RunLog()
    res = core.load_runs([spec], cache, log1)[spec]
    log2 = core.RunLog()
    core.load_runs([spec], cache, log2)
    assert [c for _, c, _ in log1.entries] == [False] and [c for _, c, _ in log2.entries] == [True]
    assert "1 from the cache" in log2.summary()
    _check_outputs(paper_figures.make("energy_budget", tmp_path / "f", data=res), "energy_budget")
    _check_outputs(paper_figures.make("s1_stress_snapshots", tmp_path / "f", data=res),
                   "s1_stress_snapshots")
