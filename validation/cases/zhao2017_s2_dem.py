"""DEM S2 vs Zhao et al. 2017: boost vs β, damage ratio range, energy fractions, critical angle.

These need the bonded-particle DEM (issue 4).  **Mechanism** (see :class:`validation.core.Requirement`):
the case declares ``requires=(BONDED_DEM,)`` and lists every reference value it will compare as
:class:`~validation.core.Declared` rows (taken from the reference tables).  While the
requirement is missing the case is not evaluated and each declared row appears in the report
with verdict ``"not run"`` and the reason "needs the bonded-particle DEM (issue 4): ..." — visible,
never silently skipped.  ``expected_to_agree`` is False until issue 4 lands; whoever lands it
sets it to True (for the trend rows), declares the runs (:func:`runs`) and writes
:func:`evaluate`.  If the requirement is met but :func:`evaluate` is still unwritten, the rows
become ``"error"`` (NotImplementedError), which is also visible.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from validation.cases._dem import BONDED_DEM
from validation.core import Case, Declared, Outcome, RunSpec
from validation.reference import load_table, ref

NAME = "zhao2017_s2_dem"
REPORTED = "zhao2017_reported_values"
TABLE2 = "zhao2017_table2_momentum_boost"


def _declared() -> tuple[Declared, ...]:
    rows = [
        Declared(f"DEM boost at {r['slope_deg']} deg (Table 2 DEM row, 3D)", ref(TABLE2, slope_deg=r["slope_deg"],
                 column="dem_ratio").value, "-")
        for r in load_table(TABLE2).rows
    ]
    for q, cond in (
        ("damage_ratio", "slope 40 deg"),
        ("damage_ratio", "slope 90 deg"),
        ("fragmentation_energy_fraction", "slope 70 deg"),
        ("dissipated_energy_fraction_min", "slope 70 deg"),
        ("critical_slope_for_boost_min_deg", ""),
    ):
        v = ref(REPORTED, q, condition=cond)
        rows.append(Declared(f"{q.replace('_', ' ')} ({v.row['condition'].split(';')[0]}) [{v.row['where']}]",
                             v.value, v.unit))
    return tuple(rows)


def runs(tier: str) -> list[RunSpec]:
    """S2 runs over the slope angles (to be declared with issue 4's scene).

    Examples
    --------
    >>> runs("fast")
    []
    """
    return []


def evaluate(results: Mapping[RunSpec, Any], tier: str) -> list[Outcome]:
    """To be written with issue 4 (bonded DEM); raises until then.

    Examples
    --------
    >>> evaluate({}, "fast")
    Traceback (most recent call last):
    ...
    NotImplementedError: S2 evaluation is written with the bonded-particle DEM (issue 4)
    """
    raise NotImplementedError("S2 evaluation is written with the bonded-particle DEM (issue 4)")


CASES = [
    Case(
        name=NAME,
        claim="The 2D bonded DEM of S2 reproduces Zhao et al. 2017's trends: boost rising with slope above "
        "a critical angle >= 45 deg, damage ratio 0.40-0.65, fragmentation ~4 % and dissipation >= 90 % of E0.",
        compares="DEM vs paper",
        evaluate=evaluate,
        runs=runs,
        requires=(BONDED_DEM,),
        declared=_declared(),
        expected_to_agree=False,
        note="Pending issue 4: rows are 'not run' until the bonded-particle DEM exists.",
    )
]
