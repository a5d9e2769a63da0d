"""The `python -m validation` job: --list, --case, exit status, cases.json, report, DEM cases via a fake runner."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from validation.accuracy_cost import CostPoint, CostStudy
from validation.cli import main
from validation.core import PASSING, SOURCES, VERDICTS, Case, Outcome, RunSpec, compare
from validation.registry import all_cases
from validation.report import JSON_KEYS
from validation.testing import count_calls, fake_runner

ANALYTIC = ["multipaper_closedforms_analytic", "deblasio2015_powerlaw_montecarlo", "deblasio2015_twoclast_analytic", "zhao2017_table2_analytic", "deblasio2015_formulas_symbolic"]


def _ok_case(name="ok"):
    return Case(name, "One is one.", "analytic vs analytic",
                lambda r, t: [compare(name, "one", 1.0, 1.0, "-", atol=0.0, why="exact")],
                source="closed_form", citation="1 = 1")


def _wrong_case(name="wrong", expected=True):
    return Case(name, "Deliberately wrong.", "analytic vs paper",
                lambda r, t: [compare(name, "x", 1.1, 1.0, "-", rtol=0.01, why="1 %")], expected_to_agree=expected)


def _dem_case():
    def runs(tier):
        return [RunSpec("fake", {"x": float(x)}) for x in (1, 2, 3)]

    def evaluate(results, tier):
        vals = [results[s].payload["value"] for s in runs(tier)]
        return [compare("fake_dem", "sum of squares", sum(vals), 14.0, "-", rtol=1e-12, why="exact")]

    return Case("fake_dem", "Fake runs add up.", "DEM vs analytic", evaluate, runs=runs)


def _cheap_study():
    return CostStudy("fake study", "a fake series.", lambda r, t: [CostPoint("fake", "n=1", 1, 0.05, 1e-3),
                                                                  CostPoint("fake", "n=10", 10, 0.005, 1e-2)])


def _run(tmp_path, argv, **kw):
    kw.setdefault("studies", [_cheap_study()])
    return main(["--out", str(tmp_path / "out"), "--no-dask", "--quiet", *argv], **kw)


def test_list_prints_every_case_name(capsys):
    assert main(["--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    printed = [line.split()[0] for line in lines]
    assert printed == [c.name for c in all_cases()]
    # each name comes with its one-line description (the case module's first docstring line)
    assert all(len(line.split()) > 1 for line in lines)
    assert "symbolic vs numeric: the sympy derivations of boost.symbolic" in "\n".join(lines).lower()
    for name in ["multipaper_closedforms_analytic", "zhao2017_table2_analytic", "deblasio2015_burst_dem", "zhao2017_s2_dem"]:
        assert name in printed


def test_unknown_case_names_the_valid_ones(capsys):
    assert main(["--case", "no_such_case"]) == 2
    err = capsys.readouterr().err
    assert "no_such_case" in err and "multipaper_closedforms_analytic" in err


def test_exit_status_zero_when_all_agree(tmp_path):
    assert _run(tmp_path, [], cases=[_ok_case()]) == 0


def test_expected_failure_makes_exit_status_nonzero(tmp_path):
    assert _run(tmp_path, [], cases=[_ok_case(), _wrong_case()]) == 1
    rows = json.loads((tmp_path / "out" / "cases.json").read_text())
    assert [r["verdict"] for r in rows] == ["agrees", "disagrees"]


def test_unexpected_disagreement_does_not_fail(tmp_path):
    assert _run(tmp_path, [], cases=[_ok_case(), _wrong_case(expected=False)]) == 0


def test_raising_case_is_reported_not_crashing(tmp_path):
    def boom(r, t):
        raise RuntimeError("kaput")

    c = Case("boom", "Raises.", "analytic vs paper", boom)
    assert _run(tmp_path, [], cases=[_ok_case(), c]) == 1
    rows = json.loads((tmp_path / "out" / "cases.json").read_text())
    assert rows[1]["verdict"] == "error" and "kaput" in rows[1]["reason"]


def test_cases_json_schema_and_report(tmp_path):
    inf_case = Case("inf", "Infinite.", "analytic vs paper",
                    lambda r, t: [Outcome("inf", "F at 90", float("inf"), float("inf"), "-", "agrees", "both inf")])
    assert _run(tmp_path, [], cases=[_ok_case(), inf_case]) == 0
    out = tmp_path / "out"
    text = (out / "cases.json").read_text()
    rows = json.loads(text)
    assert isinstance(rows, list) and rows
    for r in rows:
        assert set(JSON_KEYS) <= set(r)
        assert isinstance(r["name"], str) and isinstance(r["reason"], str)
        assert r["verdict"] in set(VERDICTS)
        assert r["source"] in SOURCES and isinstance(r["citation"], str)
        assert r["seconds"] is None or isinstance(r["seconds"], float)
        for k in ("value", "reference"):
            assert r[k] is None or isinstance(r[k], (int, float, str))
    assert rows[1]["value"] == "inf"
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-strict JSON constant {c}"))
    report = (out / "report.md").read_text()
    for needle in ("## Cases", "## Accuracy versus cost", "numpy", "numba", "cpu count", "seed",
                   "plots/accuracy_cost.png", "fake: 10 % error: n=1"):
        assert needle in report
    assert (out / "plots" / "accuracy_cost.png").stat().st_size > 1000


def test_dem_case_through_the_sweep_and_cache(tmp_path):
    calls = tmp_path / "calls"
    runner = fake_runner(calls)
    assert _run(tmp_path, [], cases=[_dem_case()], runner=runner) == 0
    assert count_calls(calls) == 3
    assert _run(tmp_path, [], cases=[_dem_case()], runner=runner) == 0  # rerun: all cached
    assert count_calls(calls) == 3
    assert "## DEM runs" in (tmp_path / "out" / "report.md").read_text()


def test_failed_dem_run_is_an_error_row(tmp_path):
    runner = fake_runner(tmp_path / "calls", fail_after=1)
    assert _run(tmp_path, [], cases=[_dem_case()], runner=runner) == 1
    row = json.loads((tmp_path / "out" / "cases.json").read_text())[0]
    assert row["verdict"] == "error" and "simulated crash" in row["reason"]


def test_dem_cases_without_engine_are_errors_not_crashes(tmp_path, monkeypatch):
    import dem

    # as before the engine landed (dem.run is imported lazily: shadow it, not delete it)
    monkeypatch.setattr(dem, "run", None, raising=False)
    status = _run(tmp_path, ["--case", "deblasio2015_*_dem", "--case", "zhao2017_s2_dem"])
    rows = json.loads((tmp_path / "out" / "cases.json").read_text())
    dem_rows = [r for r in rows if r["name"].startswith("deblasio2015_")]
    assert dem_rows and all(r["verdict"] == "error" and "dem engine not available" in r["reason"] for r in dem_rows)
    assert {r["verdict"] for r in rows if r["name"] == "zhao2017_s2_dem"} == {"not run"}
    assert status == 1


def test_analytic_cases_end_to_end(tmp_path):
    status = _run(tmp_path, [a for n in ANALYTIC for a in ("--case", n)], studies=None)
    rows = json.loads((tmp_path / "out" / "cases.json").read_text())
    by = {}
    for r in rows:
        by.setdefault(r["name"], []).append(r)
    assert set(by) == set(ANALYTIC)
    bad = [r for r in rows if r["verdict"] == "error"
           or (r["expected_to_agree"] and r["verdict"] not in PASSING)]
    assert all(r["source"] in SOURCES and r["citation"] for r in rows)
    assert not [r for r in rows if r["source"] == "internal" and r["verdict"] == "agrees"]
    assert not bad, bad
    assert status == 0
    # the known finding: Table 2's analytic row is not reproduced, and says so with numbers
    z = [r for r in by["zhao2017_table2_analytic"] if not r["expected_to_agree"] and "sector" in r["quantity"]]
    assert len(z) == 6 and {r["verdict"] for r in z} == {"disagrees"}
    shape = [r for r in z if "shape" in r["quantity"]][0]
    assert "1 : 1.54 : 2.53 : 5.35" in shape["reason"] and "1 : 2.32 : 5.87 : 16.8" in shape["reason"]


def test_module_entry_point_lists_cases():
    out = subprocess.run([sys.executable, "-m", "validation", "--list"], capture_output=True, text=True, check=True)
    assert "multipaper_closedforms_analytic" in out.stdout.split()


def _mixed_cases():
    pub = Case("pub", "Paper values.", "analytic vs paper",
               lambda r, t: [compare("pub", "a", 1.0, 1.0, "-", atol=0.0, why="exact"),
                             compare("pub", "b " + "long words " * 20, 2.0, 1.0, "-", rtol=0.01,
                                     why="1 % " + "and a very long reason " * 10,
                                     expected_to_agree=False)],
               source="published", citation="Paper 2020 Table 1")
    internal = Case("self", "Self-consistent.", "analytic vs analytic",
                    lambda r, t: [compare("self", "c", 1.0, 1.0, "-", atol=0.0, why="exact")],
                    source="internal", citation="our own identity")
    return [pub, internal, _ok_case()]


def test_report_first_lines_give_counts_per_source(tmp_path):
    assert _run(tmp_path, [], cases=_mixed_cases()) == 0
    head = (tmp_path / "out" / "report.md").read_text().splitlines()[:14]
    text = "\n".join(head)
    assert "Against published values: 1 agree, 1 disagree" in text
    for label in ("| published values |", "| peer code |", "| closed form |", "| internal |"):
        assert any(line.startswith(label) for line in head), label
    internal = next(line for line in head if line.startswith("| internal |"))
    assert internal.split("|")[2].strip() == "1"
    report = (tmp_path / "out" / "report.md").read_text()
    dis = report.split("## Disagreements with papers (1)")[1].split("##")[0]
    assert "`pub`" in dis and "Paper 2020 Table 1" in dis and "and a very long reason " * 10 in dis
    rows = json.loads((tmp_path / "out" / "cases.json").read_text())
    assert [(r["name"], r["source"], r["verdict"]) for r in rows] == [
        ("pub", "published", "agrees"), ("pub", "published", "disagrees"),
        ("self", "internal", "consistent"), ("ok", "closed_form", "agrees")]


def test_stdout_table_fits_120_columns(tmp_path, capsys):
    main(["--out", str(tmp_path / "out"), "--no-dask"], cases=_mixed_cases(), studies=[_cheap_study()])
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines and max(len(line) for line in lines) <= 120
    assert any("…" in line for line in lines)  # the long quantity and reason are cut on stdout
    assert "~ known difference (not expected to agree)" in out
    assert "e+0" not in out  # times as "0.1 s", "850 s", "14 min"


def test_progress_names_runs_and_stages(tmp_path, capsys):
    runner = fake_runner(tmp_path / "calls")
    main(["--out", str(tmp_path / "out"), "--no-dask"], cases=[_dem_case()], runner=runner,
         studies=[_cheap_study()])
    err = capsys.readouterr().err
    assert "DEM runs: 3 to run (0 from the cache)" in err
    assert err.count(" left: fake(x=") == 3
    for stage in ("... evaluating fake_dem", "... accuracy-cost study", "... writing the report"):
        assert stage in err
