"""Writing the report: ``report.md``, ``cases.json``, PNG plots, and the table on stdout.

``cases.json`` is a JSON list with one object per row of the case table::

    {"name": str, "quantity": str, "value": number|string|null, "reference": number|string|null,
     "unit": str, "verdict": "agrees"|"trend agrees"|"disagrees"|"error"|"not run",
     "reason": str, "seconds": number|null, "expected_to_agree": bool}

Strict JSON has no infinities or NaN: ``inf``, ``-inf`` and ``NaN`` are written as the strings
``"inf"``, ``"-inf"``, ``"nan"``; a value that was not computed (error, not run) is ``null``;
non-numeric values (e.g. a list of ratios ``"1 : 1.54 : 2.53"``) are strings.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
import re
import sys
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

from validation.accuracy_cost import StudyResult, pareto_plot, summary_sentences, table_rows
from validation.core import Case, Outcome, failing, fmt
from validation.sweep import RunRecord

__all__ = ["JSON_KEYS", "Report", "environment", "markdown_table", "text_table", "write_report"]

JSON_KEYS = ("name", "quantity", "value", "reference", "unit", "verdict", "reason", "seconds")


@dataclass
class Report:
    """Everything a report shows.

    Examples
    --------
    >>> Report(tier="fast", seed=1, command="python -m validation").exit_status
    0
    """

    tier: str
    seed: int
    command: str
    cases: list[Case] = field(default_factory=list)
    outcomes: list[Outcome] = field(default_factory=list)
    runs: dict[Any, RunRecord] = field(default_factory=dict)
    studies: list[StudyResult] = field(default_factory=list)
    studies_note: str = ""
    seconds: float = 0.0

    @property
    def exit_status(self) -> int:
        """1 when a row expected to agree does not (or any row is an error), else 0.

        Examples
        --------
        >>> from validation.core import Outcome
        >>> r = Report("fast", 1, "x", outcomes=[Outcome("a", "q", 1, 2, "-", "error", "boom",
        ...                                                expected_to_agree=True)])
        >>> r.exit_status
        1
        """
        return 1 if failing(self.outcomes) else 0


def environment() -> dict[str, str]:
    """Machine and versions: python, numpy, scipy, numba, sympy, matplotlib, dask, platform, CPUs.

    Examples
    --------
    >>> {"python", "numpy", "scipy", "numba", "platform", "cpu count"} <= set(environment())
    True
    """
    env = {"python": sys.version.split()[0], "platform": platform.platform(), "machine": platform.machine(),
           "processor": platform.processor() or "unknown", "cpu count": str(os.cpu_count())}
    for pkg in ("rockboost", "numpy", "scipy", "numba", "sympy", "matplotlib", "dask", "distributed"):
        try:
            env[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            env[pkg] = "not installed"
    return env


def _cell(x: Any) -> str:
    s = fmt(x) if not isinstance(x, str) else x
    return s.replace("|", "\\|").replace("\n", " ")


def markdown_table(rows: Sequence[dict[str, Any]]) -> str:
    """A GitHub-flavoured markdown table from dict rows (columns of the first row).

    Examples
    --------
    >>> print(markdown_table([{"a": 1, "b": "x|y"}]))
    | a | b |
    |---|---|
    | 1 | x\\|y |
    """
    if not rows:
        return "(none)\n"
    cols = list(rows[0])
    out = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    out += ["| " + " | ".join(_cell(r.get(c, "")) for c in cols) + " |" for r in rows]
    return "\n".join(out)


def _case_rows(outcomes: Sequence[Outcome]) -> list[dict[str, Any]]:
    return [
        {
            "case": o.name, "quantity": o.quantity, "value": fmt(o.value), "reference": fmt(o.reference),
            "unit": o.unit, "verdict": o.verdict + ("" if o.expected_to_agree else " (not expected)"),
            "reason": o.reason, "time (s)": fmt(o.seconds, 2),
        }
        for o in outcomes
    ]


def text_table(outcomes: Sequence[Outcome], reason_width: int = 70) -> str:
    """The case table as fixed-width text (stdout); reasons cut to ``reason_width`` characters.

    Rows marked ``!`` fail the job (expected to agree and do not, or error); ``~`` rows are not
    expected to agree.

    Examples
    --------
    >>> from validation.core import Outcome
    >>> print(text_table([Outcome("a", "q", 1.0, 1.0, "m", "agrees", "exact", 0.1, True)]))
      case quantity value reference unit verdict time(s) reason
      a    q        1     1         m    agrees  0.1     exact
    """
    head = ["case", "quantity", "value", "reference", "unit", "verdict", "time(s)", "reason"]
    body = []
    for o in outcomes:
        fails = o.verdict == "error" or (o.expected_to_agree and not o.passed)
        mark = "!" if fails else ("~" if not o.expected_to_agree else " ")
        reason = o.reason if len(o.reason) <= reason_width else o.reason[: reason_width - 1] + "…"
        q = o.quantity if len(o.quantity) <= 60 else o.quantity[:59] + "…"
        body.append([mark, o.name, q, fmt(o.value), fmt(o.reference), o.unit, o.verdict, fmt(o.seconds, 2), reason])
    rows = [[" "] + head] + body
    widths = [max(len(str(r[i])) for r in rows) for i in range(len(rows[0]))]
    lines = [" ".join(str(c).ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    return "\n".join(lines)


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_")[:60]


def write_report(report: Report, out: str | Path) -> Path:
    """Write ``report.md``, ``cases.json``, ``accuracy_cost.json`` and the PNG plots into ``out``.

    Returns
    -------
    Path
        The path of ``report.md``.

    Examples
    --------
    >>> import tempfile
    >>> from validation.core import Outcome
    >>> d = Path(tempfile.mkdtemp())
    >>> r = Report("fast", 1, "python -m validation",
    ...            outcomes=[Outcome("a", "q", 1.0, 1.0, "m", "agrees", "exact", 0.1, True)])
    >>> write_report(r, d).name, json.loads((d / "cases.json").read_text())[0]["verdict"]
    ('report.md', 'agrees')
    """
    out = Path(out)
    plots = out / "plots"
    plots.mkdir(parents=True, exist_ok=True)
    env = environment()
    outcomes = report.outcomes

    # machine-readable
    (out / "cases.json").write_text(json.dumps([o.to_json() for o in outcomes], indent=1) + "\n")
    (out / "accuracy_cost.json").write_text(json.dumps(
        [{"study": s.name, "problem": s.problem, "points": [
            {"method": p.method, "setting": p.setting, "param": p.param, "error": p.error,
             "seconds": p.seconds, "reference": p.reference} for p in s.points]} for s in report.studies],
        indent=1, default=str) + "\n")

    # plots of the cases
    case_plots: dict[str, list[str]] = {}
    for i, o in enumerate(outcomes):
        if o.plot is None:
            continue
        name = f"{_slug(o.name)}_{i}.png"
        try:
            o.plot(plots / name)
            case_plots.setdefault(o.name, []).append(f"plots/{name}")
        except Exception as exc:  # a failing plot must not lose the report
            case_plots.setdefault(o.name, []).append(f"(plot failed: {type(exc).__name__}: {exc})")
    ac_plot = None
    if any(s.ok for s in report.studies):
        try:
            pareto_plot(report.studies, plots / "accuracy_cost.png",
                        title=f"accuracy vs cost on this machine ({env['cpu count']} CPUs, tier {report.tier})")
            ac_plot = "plots/accuracy_cost.png"
        except Exception as exc:
            ac_plot = f"(plot failed: {type(exc).__name__}: {exc})"

    counts = Counter(o.verdict for o in outcomes)
    fails = failing(outcomes)
    L: list[str] = []
    L.append("# rockboost validation report\n")
    L.append(f"Generated {_dt.datetime.now(_dt.UTC).isoformat(timespec='seconds')} by `{report.command}` "
             f"(tier **{report.tier}**, seed {report.seed}, {report.seconds:.1f} s).\n")
    L.append("## Summary\n")
    L.append(", ".join(f"{counts.get(v, 0)} {v}" for v in ("agrees", "trend agrees", "disagrees", "error", "not run"))
             + f" — {len(outcomes)} rows from {len({o.name for o in outcomes})} cases.\n")
    if fails:
        L.append(f"**{len(fails)} row(s) expected to agree do not — exit status 1:**\n")
        L += [f"- `{o.name}` — {o.quantity}: {o.verdict} ({o.reason})" for o in fails]
        L.append("")
    else:
        L.append("Every row expected to agree agrees — exit status 0.\n")
    L.append("Verdicts: *agrees* — within the stated tolerance; *trend agrees* — the paper gives a trend "
             "(or 2D vs 3D) and it is reproduced; *disagrees* — outside it, the reason says why; *error* — "
             "the case or its run raised (message kept; always fails the job); *not run* — a declared prerequisite (another "
             "issue's feature) is missing. Rows marked *(not expected)* document known differences and "
             "do not fail the job.\n")
    L.append("## Cases\n")
    L.append(markdown_table(_case_rows(outcomes)) + "\n")
    L.append("## What each case claims\n")
    for c in report.cases:
        L.append(f"### `{c.name}` — {c.compares}\n")
        L.append(f"{c.claim} Tier: {c.tier}; expected to agree: {'yes' if c.expected_to_agree else 'no'}."
                 + (f" {c.note}" if c.note else "") + "\n")
        for o in outcomes:
            if o.name == c.name and o.table:
                L.append(markdown_table(o.table) + "\n")
        for p in case_plots.get(c.name, []):
            L.append(f"![{c.name}]({p})\n" if p.startswith("plots/") else p + "\n")
    L.append("## DEM runs\n")
    if report.runs:
        L.append(markdown_table([
            {"run": r.spec.label(), "cache key": r.key or "—", "cached": r.cached, "seconds": fmt(r.seconds, 3),
             "error": r.error or ""} for r in report.runs.values()
        ]) + "\n")
    else:
        L.append("No DEM run was executed (no selected case declared runs it could start).\n")
    L.append("## Accuracy versus cost\n")
    if report.studies_note:
        L.append(report.studies_note + "\n")
    for s in report.studies:
        L.append(f"- **{s.name}**: {s.describe}" + (f" — *{s.problem}*" if s.problem else ""))
    if report.studies:
        L.append("")
        L.append(markdown_table(table_rows(report.studies)) + "\n")
        L.append("Cheapest setting reaching each error target:\n")
        L += [f"- {s}" for s in summary_sentences(report.studies)]
        L.append("")
    if ac_plot:
        L.append(f"![accuracy vs cost]({ac_plot})\n" if ac_plot.startswith("plots/") else ac_plot + "\n")
    L.append("## Machine, versions, seed\n")
    L.append(markdown_table([{"item": k, "value": v} for k, v in {**env, "seed": str(report.seed)}.items()]) + "\n")
    L.append("## Files\n")
    L.append("- `cases.json` — the case table; keys " + ", ".join(f"`{k}`" for k in JSON_KEYS)
             + ", `expected_to_agree`; inf/-inf/NaN are written as the strings \"inf\", \"-inf\", \"nan\", a "
             "value not computed as null.\n- `accuracy_cost.json` — the accuracy-cost points.\n- `plots/` — figures.\n")
    path = out / "report.md"
    path.write_text("\n".join(L))
    return path
