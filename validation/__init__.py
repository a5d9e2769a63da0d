"""validation: rockboost's main job — analytics vs DEM vs the papers, and what accuracy costs.

``python -m validation`` runs every case of :mod:`validation.cases`, executes their DEM runs
with the cached dask sweep runner (:mod:`validation.sweep`), measures the accuracy-cost study
(:mod:`validation.accuracy_cost`) and writes ``report.md`` and ``cases.json``
(:mod:`validation.report`).  The building blocks are in :mod:`validation.core`:
:class:`Case`, :class:`RunSpec`, :class:`Outcome`, :class:`Requirement`.

Examples
--------
>>> from validation import Outcome, compare
>>> compare("demo", "x", 1.0, 1.0, "m", atol=0.0, why="exact").verdict
'agrees'
"""

from validation.core import (
    Case,
    Declared,
    Outcome,
    Requirement,
    RunSpec,
    compare,
    failing,
    rounding_tolerance,
    run_case,
)

__all__ = [
    "Case",
    "Declared",
    "Outcome",
    "Requirement",
    "RunSpec",
    "compare",
    "failing",
    "rounding_tolerance",
    "run_case",
]
