"""Every validation row names its source, and only an independent source can "agree"."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import validation.cases
from validation.core import INDEPENDENT, SOURCES, run_case
from validation.registry import all_cases

ANALYTIC = [c for c in all_cases() if not c.name.endswith("_dem")]
CASE_FILES = sorted(p for p in Path(validation.cases.__file__).parent.glob("*.py")
                    if not p.name.startswith("_"))


def test_every_case_declares_a_known_source_and_a_citation():
    cases = all_cases()
    assert cases
    for c in cases:
        assert c.source in SOURCES, c.name
        assert c.citation.strip(), f"{c.name} has no citation"


@pytest.mark.parametrize("path", CASE_FILES, ids=lambda p: p.stem)
def test_every_source_written_in_a_case_module_is_known(path):
    """Row-level ``source=`` arguments (of DEM rows too, which need runs to evaluate)."""
    tree = ast.parse(path.read_text())
    written = [kw.value.value for node in ast.walk(tree) if isinstance(node, ast.Call)
               for kw in node.keywords
               if kw.arg == "source" and isinstance(kw.value, ast.Constant)]
    assert written, f"{path.name} sets no source"
    assert set(written) <= set(SOURCES), written


@pytest.mark.parametrize("case", ANALYTIC, ids=lambda c: c.name)
def test_rows_of_the_analytic_cases_have_sources_and_internal_rows_never_agree(case):
    rows = run_case(case, {}, "fast")
    assert rows
    for o in rows:
        assert o.source in SOURCES and o.citation, o.quantity
        if o.verdict == "agrees":
            assert o.source in INDEPENDENT, o.quantity
        if o.source == "internal":
            assert o.verdict not in ("agrees", "trend agrees"), o.quantity


def test_the_s3_front_is_no_longer_compared_with_our_own_packing_as_a_paper_value():
    text = (Path(validation.cases.__file__).parent / "zhao2018_s3_dem.py").read_text()
    assert "Zhao 2018 Eq. 2" in text and "95 % CI" not in text
