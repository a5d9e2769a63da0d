"""``python -m paper_figures --tier full --study DIR``: finished study runs replace the cache,
missing values are left out and said so, and the caption's command reproduces it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import dem
from paper_figures.cli import main
from paper_figures.core import RunLog, command_line
from paper_figures.dem_data import scene_runs
from paper_figures.study_folder import STUDY_FOLDER, use_study_folder
from validation.core import RunSpec


@pytest.fixture()
def study(tmp_path: Path):
    run = tmp_path / "s2_zhao2017_study" / "70"
    dem.run(dem.load_scene("free_fall"), out=run, progress=False)
    (run / "observables.json").write_text(json.dumps({"wall_s": 12.0}))
    use_study_folder(tmp_path)
    yield tmp_path
    use_study_folder(None)


def test_study_runs_replace_the_cache_and_missing_ones_are_left_out(study: Path) -> None:
    specs = [RunSpec("s2_zhao2017_study", {"slope_deg": b}) for b in (40.0, 70.0)]
    log = RunLog()
    runs = scene_runs("s2_zhao2017", specs, None, None, log, tier="full")
    assert list(runs) == [70.0]
    assert hasattr(runs[70.0], "series")
    assert [s[0] for s in log.study] == ["s2_zhao2017_study(slope_deg=70.0)"]
    assert log.missing == ["s2_zhao2017_study(slope_deg=40.0)"]
    text = log.text()
    assert "read from the study folder" in text and "left out of this figure" in text
    assert "--study" in command_line("deposits", "full", None, "out")
    assert "--study" not in command_line("deposits", "fast", None, "out")


def test_study_folder_without_any_wanted_run_is_unavailable(study: Path) -> None:
    from paper_figures.core import FigureUnavailable

    specs = [RunSpec("s2_zhao2017_study", {"slope_deg": 40.0})]
    with pytest.raises(FigureUnavailable, match="no run of 's2_zhao2017'"):
        scene_runs("s2_zhao2017", specs, None, None, RunLog(), tier="full")


def test_cli_refuses_study_without_full_tier_or_missing_folder(tmp_path: Path, capsys) -> None:
    assert main(["--out", str(tmp_path), "--study", str(tmp_path), "energy_budget"]) == 2
    assert "--tier full" in capsys.readouterr().err
    assert main(["--out", str(tmp_path), "--tier", "full", "--study", str(tmp_path / "nope"),
                 "energy_budget"]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert STUDY_FOLDER == []
