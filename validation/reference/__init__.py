"""The papers' tabulated and stated values, as package data, each with its source and unit.

The CSV files in this package are copies of ``shared/reference/tables/``.  Each starts with
``#`` lines naming its source (paper, table or section); the loader keeps them.  Read them
with :func:`load_table` (a whole table) or :func:`ref` (one value as a :class:`RefValue`).

Units: a table with a ``unit`` column gives each row's unit; for the tables without one the
column units are listed in :data:`COLUMN_UNITS` (taken from the column names and headers).
``inf`` in a table is read as ``float("inf")``.

Examples
--------
>>> from validation.reference import ref
>>> v = ref("derived_checks", "p_wave_speed_bonded_packing")
>>> v.value, v.unit, v.text
(1132.0, 'm/s', '1132')
>>> v.source
'Zhao et al. 2018 Eq. 2-3'
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import Any

__all__ = ["COLUMN_UNITS", "RefValue", "Table", "load_table", "ref", "table_names"]

#: Units of the value columns of tables that have no ``unit`` column.
COLUMN_UNITS: dict[str, dict[str, str]] = {
    "zhao2017_table2_momentum_boost": {
        "slope_deg": "deg",
        "dp_h_kg_m_per_s": "kg m/s",
        "dem_ratio": "-",
        "analytic_ratio": "-",
    },
    "zhao2018_table2_joint_configurations": {"D_ini": "-", "N": "-", "d": "-"},
}

#: Columns that carry a per-row source (appended to the table's header source).
_ROW_SOURCE_COLUMNS = ("source", "where")


@dataclass(frozen=True)
class RefValue:
    """One reference value with where it comes from.

    Attributes
    ----------
    value : float
        The number (``inf`` allowed).
    text : str
        The number exactly as printed in the table (used for rounding tolerances).
    unit : str
        SI unit, ``"-"`` when dimensionless (``"E0"``, ``"sqrt(2gH)"`` are fractions of those).
    source : str
        Paper and table/section (the row's source column, else the table's header).
    table : str
        Table file stem.
    row : dict
        The whole CSV row (conditions, inputs, ...).

    Examples
    --------
    >>> ref("zhao2017_table2_momentum_boost", slope_deg="50", column="analytic_ratio").value
    0.077
    """

    value: float
    text: str
    unit: str
    source: str
    table: str
    row: dict[str, str]

    def cite(self) -> str:
        """Short citation: source plus table file.

        Examples
        --------
        >>> ref("derived_checks", "rock_mass_ucs").cite()
        'Tangjia 2020 [derived_checks.csv]'
        """
        return f"{self.source} [{self.table}.csv]"


@dataclass(frozen=True)
class Table:
    """A reference table: its header lines (source), columns and rows (strings).

    Examples
    --------
    >>> t = load_table("zhao2017_table2_momentum_boost")
    >>> t.columns[:2], len(t.rows)
    (['slope_deg', 'dp_h_kg_m_per_s'], 5)
    >>> t.source.startswith("Zhao et al. 2017")
    True
    """

    name: str
    header: tuple[str, ...]
    columns: list[str]
    rows: list[dict[str, str]]

    @property
    def source(self) -> str:
        """The first header line (the paper and table).

        Examples
        --------
        >>> load_table("lin2022_table1_dem_parameters").source.split(":")[0]
        'Lin et al. 2022 (NHESS), Table 1'
        """
        return self.header[0] if self.header else self.name

    def unit(self, row: dict[str, str], column: str) -> str:
        """Unit of ``row[column]``.

        Examples
        --------
        >>> t = load_table("zhao2017_table2_momentum_boost")
        >>> t.unit(t.rows[0], "dp_h_kg_m_per_s")
        'kg m/s'
        """
        if "unit" in row and column == "value":
            return row["unit"]
        try:
            return COLUMN_UNITS[self.name][column]
        except KeyError:
            raise KeyError(
                f"table {self.name!r}: no unit known for column {column!r}; "
                f"add it to validation.reference.COLUMN_UNITS"
            ) from None


def table_names() -> list[str]:
    """Stems of the CSV tables shipped in this package.

    Examples
    --------
    >>> "derived_checks" in table_names()
    True
    """
    root = resources.files(__name__)
    return sorted(p.name[:-4] for p in root.iterdir() if p.name.endswith(".csv"))


@cache
def load_table(name: str) -> Table:
    """Read one reference table (package data, via :mod:`importlib.resources`).

    Parameters
    ----------
    name : str
        File stem, e.g. ``"zhao2017_table2_momentum_boost"`` (``.csv`` optional).

    Returns
    -------
    Table

    Raises
    ------
    KeyError
        If there is no such table (the message lists the valid names).

    Examples
    --------
    >>> load_table("derived_checks.csv").columns
    ['quantity', 'value', 'unit', 'inputs', 'source']
    """
    stem = name[:-4] if name.endswith(".csv") else name
    names = table_names()
    if stem not in names:
        raise KeyError(f"load_table: no reference table {name!r}; valid names: {names}")
    text = resources.files(__name__).joinpath(f"{stem}.csv").read_text(encoding="utf-8")
    header = tuple(
        line.lstrip("#").strip() for line in text.splitlines() if line.startswith("#")
    )
    body = "\n".join(line for line in text.splitlines() if not line.startswith("#"))
    reader = csv.DictReader(io.StringIO(body))
    rows = [dict(r) for r in reader]
    return Table(stem, header, list(reader.fieldnames or []), rows)


def _to_float(text: str) -> float:
    t = text.strip().lower()
    if t in ("inf", "+inf", "infinity"):
        return float("inf")
    if t in ("-inf", "-infinity"):
        return float("-inf")
    return float(t)


def ref(table: str, quantity: str | None = None, *, column: str = "value", **match: Any) -> RefValue:
    """Look one value up.

    Parameters
    ----------
    table : str
        Table stem (see :func:`table_names`).
    quantity : str, optional
        Matches the row's ``quantity`` (or ``parameter``) column.
    column : str
        Column holding the value (default ``"value"``).
    **match
        Further columns that must equal the given text exactly, except ``condition``, which
        must be a substring of the row's condition.

    Returns
    -------
    RefValue

    Raises
    ------
    LookupError
        If no row or more than one row matches (the message lists the candidates).

    Examples
    --------
    >>> ref("zhao2017_reported_values", "damage_ratio", condition="90 deg").value
    0.649
    >>> ref("zhao2017_table1_dem_parameters", "gravity").unit
    'm/s^2'
    """
    t = load_table(table)
    crit: dict[str, str] = {k: str(v) for k, v in match.items()}
    if quantity is not None:
        key = "quantity" if "quantity" in t.columns else "parameter"
        crit[key] = quantity

    def ok(row: dict[str, str]) -> bool:
        for k, v in crit.items():
            if k not in row:
                raise LookupError(f"ref: table {t.name!r} has no column {k!r}; columns: {t.columns}")
            if k == "condition":
                if v not in row[k]:
                    return False
            elif row[k] != v:
                return False
        return True

    hits = [r for r in t.rows if ok(r)]
    if len(hits) != 1:
        raise LookupError(
            f"ref: {len(hits)} rows of {t.name!r} match {crit}; rows: "
            + "; ".join(", ".join(f"{k}={v}" for k, v in r.items()) for r in t.rows[:30])
        )
    row = hits[0]
    if column not in row:
        raise LookupError(f"ref: table {t.name!r} has no column {column!r}; columns: {t.columns}")
    src_parts = [row[c] for c in _ROW_SOURCE_COLUMNS if c in row and row[c]]
    if "source" in row and row["source"]:
        source = row["source"]
    elif src_parts:
        source = f"{t.source.split(':')[0]}, {src_parts[0]}"
    else:
        source = t.source.split(":")[0]
    return RefValue(
        value=_to_float(row[column]),
        text=row[column].strip(),
        unit=t.unit(row, column),
        source=source,
        table=t.name,
        row=row,
    )
