"""The accuracy-cost Pareto plot (as ``validation.accuracy_cost.pareto_plot``, house style).

Reads ``accuracy_cost.json`` of the main validation job (the folder above the cache, i.e.
``validation_out/accuracy_cost.json`` by default) when present, else measures every study
here as the validation job does: the analytic ones (lab-frame quadrature and Monte Carlo vs
the exact closed form) timed on this machine, the DEM series from their runs in the shared
cache (computed and stored when the cache lacks them).

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> from validation.accuracy_cost import CostPoint, StudyResult
>>> data = [StudyResult("m", "d.", [CostPoint("m", "n=10", 10, 0.05, 1e-3),
...                                CostPoint("m", "n=100", 100, 0.01, 1e-2)])]
>>> [p.suffix for p in make(Path(tempfile.mkdtemp()), data=data)]
['.png', '.pdf', '.txt']
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from paper_figures import style
from paper_figures.core import DEFAULT_CACHE, RunLog, check_tier, command_line, load_records

NAME = "accuracy_cost"


def load_json(path: Path) -> list[Any]:
    """``StudyResult`` list from an ``accuracy_cost.json`` written by ``validation.report``.

    Examples
    --------
    >>> import tempfile
    >>> p = Path(tempfile.mkdtemp()) / "a.json"
    >>> _ = p.write_text('[{"study": "m", "problem": null, "points": [{"method": "m", '
    ...                  '"setting": "n=1", "param": 1, "error": 0.1, "seconds": 0.01, "reference": "x"}]}]')
    >>> load_json(p)[0].points[0].error
    0.1
    """
    from validation.accuracy_cost import CostPoint, StudyResult

    rows = json.loads(Path(path).read_text())
    out = []
    for r in rows:
        pts = [CostPoint(p["method"], p["setting"], float(p["param"]), float(p["error"]),
                         float(p["seconds"]), p.get("reference", "")) for p in r.get("points", [])]
        out.append(StudyResult(r["study"], "", pts, r.get("problem")))
    return out


def plot(results: list[Any], paths: list[Path], title: str) -> list[Path]:
    """House-style accuracy-cost figure: ``validation.accuracy_cost.draw_panels`` (one panel
    per method family, cost on x, error on y, "exact" marked, y range limited).

    Examples
    --------
    >>> import tempfile
    >>> from validation.accuracy_cost import CostPoint, StudyResult
    >>> r = [StudyResult("m", "d.", [CostPoint("m", "n=10", 10, 0.05, 1e-3)])]
    >>> [p.suffix for p in plot(r, [Path(tempfile.mkdtemp()) / "a.png"], "t")]
    ['.png']
    """
    import matplotlib.pyplot as plt

    from validation.accuracy_cost import draw_panels, family

    n = max(len({family(p.method) for r in results if r.ok for p in r.points}), 1)
    with style.figure_style():
        fig = style.figure(width=max(style.DOUBLE_COLUMN, 3.4 * n), height=3.2)
        draw_panels(fig, results, colors=style.COLORS, fontsize=7.0)
        fig.suptitle(title, fontsize=8)
        for path in paths:
            fig.savefig(path)
        plt.close(fig)
    return paths


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Draw the Pareto plot; write PNG, PDF and caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
        Tier of the studies when they are measured here.
    cache : Path, optional
        The validation cache; ``cache.parent / "accuracy_cost.json"`` is read when present.
    data : list of validation.accuracy_cost.StudyResult, optional
        Use these instead (tests).

    Returns
    -------
    list of Path

    Examples
    --------
    >>> import tempfile
    >>> make(Path(tempfile.mkdtemp()))  # doctest: +SKIP
    """
    from validation.accuracy_cost import STUDIES, run_studies

    check_tier(tier)
    json_path = (Path(cache) if cache is not None else DEFAULT_CACHE).parent / "accuracy_cost.json"
    if data is not None:
        results, source = list(data), "injected by the caller (make(..., data=...))"
    elif json_path.is_file():
        results = load_json(json_path)
        source = f"read from {json_path} (written by python -m validation --out {json_path.parent})"
    else:
        # as python -m validation does: the DEM series' runs through the shared cache (read
        # back when there, computed and stored when not), then every study on this machine
        log = RunLog()
        specs = list(dict.fromkeys(sp for st in STUDIES if all(r.missing() is None for r in st.requires)
                                   for sp in st.runs(tier)))
        records = load_records(specs, cache, log, tier=tier) if specs else {}
        results = run_studies(STUDIES, records, tier)
        source = (f"{json_path} not found: the studies were computed now "
                  f"(validation.accuracy_cost.run_studies, tier {tier}; the analytic ones timed on "
                  f"this machine). DEM series: " + (log.text() if specs else "none (no DEM engine)"))
    title = "accuracy vs cost: " + ", ".join(r.name for r in results if r.ok)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = plot(results, [out_dir / f"{NAME}.png", out_dir / f"{NAME}.pdf"], title)
    skipped = [f"{r.name} ({r.problem})" for r in results if not r.ok]
    paths.append(style.write_caption(
        out_dir, NAME, title="accuracy-cost Pareto plot",
        shows=("Relative error (dimensionless, log) vs wall time per evaluation (s, log) of each "
               "method/setting of the accuracy-cost studies (the plot of validation.accuracy_cost.pareto_plot "
               "in the house style; its pareto_front): one series per method, labels = the setting "
               "(tolerance, samples, particles, dt; settings whose points coincide share one label); "
               "triangles at the bottom edge mark zero error (the reference itself); dashed black: "
               "the Pareto front; dotted grey: 10 %, 1 %, 0.1 % error. Times are machine-dependent."
               + (" Studies without points: " + "; ".join(skipped) + "." if skipped else "")),
        data=source,
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
