"""The framework's verdict logic: tolerances, errors, requirements, JSON safety."""

from __future__ import annotations

import json
import math

import pytest

from validation.core import (
    Case,
    Declared,
    Outcome,
    Requirement,
    RunSpec,
    compare,
    failing,
    json_safe,
    rounding_tolerance,
    run_case,
)


def _case(evaluate, expected=True, **kw):
    return Case("t", "A claim.", "analytic vs paper", evaluate, expected_to_agree=expected, **kw)


def test_wrong_value_disagrees():
    good = compare("t", "v_p", 1132.1, 1132.0, "m/s", atol=rounding_tolerance("1132"), why="rounding")
    bad = compare("t", "v_p", 1140.0, 1132.0, "m/s", atol=rounding_tolerance("1132"), why="rounding",
                  explain="deliberately wrong")
    assert good.verdict == "agrees"
    assert bad.verdict == "disagrees"
    assert "deliberately wrong" in bad.reason and "rounding" in bad.reason


def test_wrong_value_through_a_case_fails_the_job():
    rows = run_case(_case(lambda r, t: [compare("t", "x", 2.0, 1.0, "-", rtol=0.01, why="1 %")]), {}, "fast")
    assert [o.verdict for o in rows] == ["disagrees"]
    assert rows[0].expected_to_agree is True and failing(rows) == rows
    # the same row, not expected to agree, does not fail
    rows = run_case(_case(lambda r, t: [compare("t", "x", 2.0, 1.0, "-", rtol=0.01, why="1 %")], expected=False),
                    {}, "fast")
    assert failing(rows) == []


def test_infinite_and_nan_comparisons():
    assert compare("t", "F", math.inf, math.inf, "-", rtol=0.1, why="both inf").verdict == "agrees"
    assert compare("t", "F", 1e300, math.inf, "-", rtol=0.1, why="finite is not inf").verdict == "disagrees"
    assert compare("t", "F", math.nan, 1.0, "-", rtol=0.1, why="nan").verdict == "disagrees"


@pytest.mark.parametrize(("text", "tol"), [("40.8", 0.05), ("0.077", 0.0005), ("3.45e6", 5000.0), ("1132", 0.5)])
def test_rounding_tolerance(text, tol):
    assert rounding_tolerance(text) == pytest.approx(tol)


def test_rounding_tolerance_rejects_text():
    with pytest.raises(ValueError, match="'abc'"):
        rounding_tolerance("abc")


def test_compare_needs_a_tolerance():
    with pytest.raises(ValueError, match="rtol and/or atol"):
        compare("t", "x", 1.0, 1.0, "-", why="none")


def test_raising_case_is_an_error_row_with_message():
    def boom(results, tier):
        raise ZeroDivisionError("no way")

    rows = run_case(_case(boom), {}, "fast")
    assert rows[0].verdict == "error" and "ZeroDivisionError: no way" in rows[0].reason
    assert failing(rows) == rows


def test_empty_or_wrong_return_is_an_error():
    assert run_case(_case(lambda r, t: []), {}, "fast")[0].verdict == "error"
    assert run_case(_case(lambda r, t: [42]), {}, "fast")[0].verdict == "error"


def test_missing_requirement_lists_declared_rows():
    req = Requirement("the bonded DEM", lambda: "not yet", "the bonded DEM")
    c = _case(lambda r, t: pytest.fail("must not be evaluated"), expected=False, requires=(req,),
              declared=(Declared("damage ratio", 0.396, "-"), Declared("boost", 0.019, "-")))
    rows = run_case(c, {}, "fast")
    assert [o.verdict for o in rows] == ["not run", "not run"]
    assert [o.reference for o in rows] == [0.396, 0.019]
    assert "needs the bonded DEM (the bonded DEM): not yet" in rows[0].reason
    err = Requirement("dem engine", lambda: "dem lacks run", "the DEM engine", missing_verdict="error")
    rows = run_case(_case(lambda r, t: [], requires=(err,)), {}, "fast")
    assert rows[0].verdict == "error" and "dem lacks run" in rows[0].reason and failing(rows)


def test_outcome_rejects_unknown_verdict():
    with pytest.raises(ValueError, match="verdict"):
        Outcome("t", "x", 1, 1, "-", "fine", "r")


def test_case_validates_tier_and_compares():
    with pytest.raises(ValueError, match="tier"):
        Case("t", "c", "analytic vs paper", lambda r, t: [], tier="slow")
    with pytest.raises(ValueError, match="compares"):
        Case("t", "c", "vibes", lambda r, t: [])


def test_runspec_is_hashable_and_canonical():
    a, b = RunSpec("s", {"b": 2, "a": 1}), RunSpec("s", {"a": 1, "b": 2})
    assert a == b and hash(a) == hash(b) and a.canonical() == b.canonical()
    with pytest.raises(TypeError):
        a.overrides["a"] = 3  # type: ignore[index]
    with pytest.raises(ValueError, match="JSON"):
        RunSpec("s", {"f": object()})


def test_json_safe_is_strict_json():
    o = Outcome("t", "x", math.inf, math.nan, "-", "agrees", "r", seconds=None, expected_to_agree=True)
    text = json.dumps(o.to_json(), allow_nan=False)
    back = json.loads(text)
    assert back["value"] == "inf" and back["reference"] == "nan" and back["seconds"] is None
    assert json_safe(-math.inf) == "-inf"


def test_internal_rows_never_agree():
    assert Outcome("t", "x", 1, 1, "-", "agrees", "r", source="internal").verdict == "consistent"
    assert compare("t", "x", 1.0, 1.0, "-", atol=0.0, why="exact", source="internal").verdict == "consistent"
    assert compare("t", "x", 1.0, 1.0, "-", atol=0.0, why="exact", source="published").verdict == "agrees"
    assert compare("t", "x", 2.0, 1.0, "-", rtol=0.1, why="10 %", source="internal").verdict == "disagrees"
    # a row that leaves its source to the case gets it (and the rule) from run_case
    rows = run_case(_case(lambda r, t: [compare("t", "x", 1.0, 1.0, "-", atol=0.0, why="exact")],
                          source="internal", citation="our identity"), {}, "fast")
    assert [(o.source, o.citation, o.verdict) for o in rows] == [("internal", "our identity", "consistent")]
    rows = run_case(_case(lambda r, t: [compare("t", "x", 1.0, 1.0, "-", atol=0.0, why="exact")],
                          source="closed_form"), {}, "fast")
    assert rows[0].verdict == "agrees" and rows[0].passed


def test_source_must_be_known():
    with pytest.raises(ValueError, match="source"):
        Outcome("t", "x", 1, 1, "-", "agrees", "r", source="vibes")
    with pytest.raises(ValueError, match="source"):
        _case(lambda r, t: [], source="a blog")
    assert Case("t", "c", "analytic vs paper", lambda r, t: []).source == "internal"  # never claims agreement


def test_unavailable_rows_carry_the_case_source():
    req = Requirement("x", lambda: "no x", "elsewhere")
    c = _case(lambda r, t: [], requires=(req,), source="published", citation="Paper 2017 Table 2")
    row = run_case(c, {}, "fast")[0]
    assert (row.verdict, row.source, row.citation) == ("not run", "published", "Paper 2017 Table 2")
    assert row.to_json()["source"] == "published"
