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


def _labels(pts: list[Any], ys: list[float]) -> list[tuple[float, float, str]]:
    """One label per cluster of points closer than 0.15 decades (settings joined)."""
    import math

    out: list[tuple[float, float, str]] = []
    for p, y in zip(pts, ys, strict=True):
        lab = p.setting.split("=")[-1]
        if out:
            x0, y0, l0 = out[-1]
            if (abs(math.log10(p.seconds / x0)) < 0.15 and abs(math.log10(y / y0)) < 0.15):
                out[-1] = (x0, y0, f"{l0}, {lab}")
                continue
        out.append((p.seconds, y, lab))
    return out


def plot(results: list[Any], paths: list[Path], title: str) -> list[Path]:
    """House-style Pareto plot (``validation.accuracy_cost.pareto_front``), overlapping labels merged.

    Examples
    --------
    >>> import tempfile
    >>> from validation.accuracy_cost import CostPoint, StudyResult
    >>> r = [StudyResult("m", "d.", [CostPoint("m", "n=10", 10, 0.05, 1e-3)])]
    >>> [p.suffix for p in plot(r, [Path(tempfile.mkdtemp()) / "a.png"], "t")]
    ['.png']
    """
    from validation.accuracy_cost import TARGETS, pareto_front

    all_pts = [p for r in results if r.ok for p in r.points]
    positive = [p.error for p in all_pts if p.error > 0]
    floor = min(positive) / 10 if positive else 1e-16
    with style.figure_style():
        fig, ax = style.subplots(1, 1, width=style.DOUBLE_COLUMN, height=3.6)
        for k, method in enumerate(dict.fromkeys(p.method for p in all_pts)):
            pts = sorted((p for p in all_pts if p.method == method), key=lambda p: p.seconds)
            ys = [p.error if p.error > 0 else floor for p in pts]
            c = style.COLORS[k % len(style.COLORS)]
            ax.plot([p.seconds for p in pts], ys, "o-", color=c, label=method)
            for p, y in zip(pts, ys, strict=True):
                if p.error <= 0:
                    ax.plot([p.seconds], [y], "v", color=c, ms=8)
            for x, y, lab in _labels(pts, ys):
                ax.annotate(lab, (x, y), fontsize=5.5, xytext=(3, 4), textcoords="offset points",
                            color=c)
        front = pareto_front([p for p in all_pts if p.error > 0])
        if front:
            ax.plot([p.seconds for p in front], [p.error for p in front], "k--", lw=0.8,
                    label="Pareto front")
        for t in TARGETS:
            ax.axhline(t, color="0.5", lw=0.6, ls=":")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.margins(x=0.08)
        ax.set_xlabel("wall time per evaluation (s)")
        ax.set_ylabel("relative error (–)")
        ax.set_title(title, fontsize=8)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        for path in paths:
            fig.savefig(path)
        import matplotlib.pyplot as plt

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
