"""The reference tables: package data, every value with a source and a unit."""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

import pytest

import validation.reference as reference
from validation.reference import load_table, ref, table_names

EXPECTED = {
    "derived_checks", "lin2022_table1_dem_parameters", "tangjia2020_inputs", "zhao2017_reported_values",
    "zhao2017_table1_dem_parameters", "zhao2017_table2_momentum_boost", "zhao2018_table2_joint_configurations",
}


def test_tables_are_package_data():
    assert EXPECTED <= set(table_names())
    root = Path(str(resources.files(reference)))
    assert root == Path(reference.__file__).parent  # read from the package, not ../shared
    assert "shared" not in root.parts


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_every_value_has_source_and_unit(name):
    t = load_table(name)
    assert t.header and t.source
    value_cols = ["value"] if "value" in t.columns else list(reference.COLUMN_UNITS.get(name, {}))
    assert value_cols, f"{name}: no value column and no COLUMN_UNITS entry"
    for row in t.rows:
        for col in value_cols:
            if col not in row or row[col] in ("", "-"):
                continue
            assert t.unit(row, col)


def test_ref_lookup_values():
    assert ref("zhao2017_table2_momentum_boost", slope_deg="80", column="analytic_ratio").value == 1.296
    assert math.isinf(ref("zhao2017_table2_momentum_boost", slope_deg="90", column="dem_ratio").value)
    v = ref("zhao2017_reported_values", "damage_ratio", condition="40 deg")
    assert (v.value, v.unit) == (0.396, "-") and "Zhao et al. 2017" in v.source and "Sec. 3.2" in v.source


def test_ref_errors_name_the_problem():
    with pytest.raises(LookupError, match="2 rows"):
        ref("zhao2017_reported_values", "damage_ratio")
    with pytest.raises(KeyError, match="valid names"):
        load_table("nope")
    with pytest.raises(LookupError, match="no column"):
        ref("derived_checks", "rock_mass_ucs", column="nope")
