"""Writing the report: ``report.md``, ``cases.json``, PNG plots, and the table on stdout.

``cases.json`` is a JSON list with one object per row of the case table::

    {"name": str, "quantity": str, "value": number|string|null, "reference": number|string|null,
     "unit": str, "verdict": "agrees"|"trend agrees"|"consistent"|"measured"|"disagrees"|"error"
     |"not run", "source": "published"|"peer_code"|"closed_form"|"internal", "citation": str,
     "reason": str, "seconds": number|null, "expected_to_agree": bool}

Strict JSON has no infinities or NaN: ``inf``, ``-inf`` and ``NaN`` are written as the strings
``"inf"``, ``"-inf"``, ``"nan"``; a value that was not computed (error, not run) is ``null``;
non-numeric values (e.g. a list of ratios ``"1 : 1.54 : 2.53"``) are strings.

``report.md`` opens with the counts per source × verdict (what agrees with the papers, at a
glance), then the disagreements with papers, each with its reason; the case table follows,
then each case's captioned tables and figures, a DEM figure section (momentum, energy budget
and deposit of the DEM runs the cases hold), the DEM runs, the accuracy-cost study.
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
from validation.core import (
    SOURCE_LABELS,
    SOURCES,
    VERDICTS,
    Case,
    Outcome,
    failing,
    fmt,
    wall_text,
)
from validation.sweep import RunRecord

__all__ = ["JSON_KEYS", "Report", "dem_figure", "environment", "glance", "markdown_table",
           "source_counts", "text_table", "write_report"]

JSON_KEYS = ("name", "quantity", "value", "reference", "unit", "verdict", "source", "citation",
             "reason", "seconds")
#: Width of the stdout table (characters).
TABLE_WIDTH = 120
_PLURAL = {"agrees": "agree", "trend agrees": "trend agree", "disagrees": "disagree"}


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


# --------------------------------------------------------------------------------------------
# The first screen: counts per source and verdict, the disagreements with papers
# --------------------------------------------------------------------------------------------
def source_counts(outcomes: Sequence[Outcome]) -> dict[str, Counter[str]]:
    """Rows per source (:data:`validation.core.SOURCES`, in that order) and verdict.

    Examples
    --------
    >>> rows = [Outcome("a", "x", 1, 1, "-", "agrees", "r", source="published"),
    ...         Outcome("a", "y", 1, 2, "-", "disagrees", "r", source="published"),
    ...         Outcome("b", "z", 1, 1, "-", "agrees", "r", source="internal")]
    >>> c = source_counts(rows)
    >>> dict(c["published"]), dict(c["internal"]), sum(c["peer_code"].values())
    ({'agrees': 1, 'disagrees': 1}, {'consistent': 1}, 0)
    """
    out: dict[str, Counter[str]] = {s: Counter() for s in SOURCES}
    for o in outcomes:
        out.setdefault(o.source or "internal", Counter())[o.verdict] += 1
    return out


def _count_text(c: Counter[str]) -> str:
    parts = [f"{c[v]} {_PLURAL.get(v, v)}" for v in VERDICTS if c.get(v)]
    return ", ".join(parts) if parts else "none"


def glance(outcomes: Sequence[Outcome]) -> list[str]:
    """The report's first lines: one sentence per source, then the source × verdict table.

    Examples
    --------
    >>> rows = [Outcome("a", "x", 1, 1, "-", "agrees", "r", source="published"),
    ...         Outcome("b", "z", 1, 1, "-", "agrees", "r", source="internal")]
    >>> print(glance(rows)[0])
    **Against published values: 1 agree** (1 rows). Closed forms: none. Peer code: none. Internal checks (not comparisons): 1 consistent.
    """
    c = source_counts(outcomes)
    pub = c["published"]
    lines = [f"**Against published values: {_count_text(pub)}** ({sum(pub.values())} rows). "
             f"Closed forms: {_count_text(c['closed_form'])}. Peer code: {_count_text(c['peer_code'])}. "
             f"Internal checks (not comparisons): {_count_text(c['internal'])}.", ""]
    shown = [v for v in VERDICTS if any(c[s].get(v) for s in c)] or ["agrees"]
    rows = [{"source": SOURCE_LABELS.get(s, s), "rows": sum(c[s].values()),
             **{v: c[s].get(v, 0) for v in shown}} for s in c]
    lines.append(markdown_table(rows))
    return lines


def _disagreements(outcomes: Sequence[Outcome]) -> list[Outcome]:
    return [o for o in outcomes if o.source == "published" and o.verdict == "disagrees"]


# --------------------------------------------------------------------------------------------
# The stdout table
# --------------------------------------------------------------------------------------------
_SHORT_SOURCE = {"published": "paper", "peer_code": "peer code", "closed_form": "formula",
                 "internal": "internal", "": "internal"}


def _cut(text: str, width: int) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= width else text[: max(width - 1, 0)] + "…"


def text_table(outcomes: Sequence[Outcome], width: int = TABLE_WIDTH) -> str:
    """The case table as fixed-width text (stdout), at most ``width`` characters a line.

    Rows are grouped under their case's name.  Column 1: ``!`` the row fails the job
    (expected to agree and does not, or an error); ``~`` a known difference (not expected to
    agree; documented, does not fail the job).  Rows that do not pass get their reason on the
    next line, cut with "…" to the width (the full text is in ``report.md``).  Times are the
    case's wall time.

    Examples
    --------
    >>> from validation.core import Outcome
    >>> rows = [Outcome("a", "q", 1.0, 1.0, "m", "agrees", "exact", 0.1, True, source="closed_form"),
    ...         Outcome("a", "p", 2.0, 1.0, "m", "disagrees", "off by 2", 850.0, False,
    ...                 source="published")]
    >>> print(text_table(rows))  # doctest: +NORMALIZE_WHITESPACE
      quantity value reference unit verdict   source  time
    a
      q        1     1         m    agrees    formula 0.1 s
    ~ p        2     1         m    disagrees paper   850 s
          off by 2
    <BLANKLINE>
    ! fails the job (expected to agree, or an error); ~ known difference (not expected to agree)
    """
    head = [" ", "quantity", "value", "reference", "unit", "verdict", "source", "time"]
    limits = [1, 46, 11, 11, 7, 12, 9, 7]
    body: list[tuple[str, list[str] | None, str]] = []
    last = None
    for o in outcomes:
        if o.name != last:
            body.append((o.name, None, ""))
            last = o.name
        fails = o.verdict == "error" or (o.expected_to_agree and not o.passed)
        mark = "!" if fails else ("~" if not o.expected_to_agree else " ")
        cells = [mark, o.quantity, fmt(o.value), fmt(o.reference), o.unit, o.verdict,
                 _SHORT_SOURCE.get(o.source, o.source), wall_text(o.seconds)]
        cells = [_cut(c, w) for c, w in zip(cells, limits, strict=True)]
        note = "" if o.passed else o.reason
        body.append(("", cells, note))
    grid = [head] + [c for _, c, _ in body if c is not None]
    widths = [max(len(r[i]) for r in grid) for i in range(len(head))]
    lines = [" ".join(c.ljust(w) for c, w in zip(head, widths, strict=True)).rstrip()]
    for name, cells, note in body:
        if cells is None:
            lines.append(_cut(name, width))
            continue
        lines.append(" ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True)).rstrip())
        if note:
            lines.append("      " + _cut(note, width - 6))
    lines += ["", "! fails the job (expected to agree, or an error); ~ known difference (not expected "
              "to agree)"]
    return "\n".join(line[:width] for line in lines)


def _case_rows(outcomes: Sequence[Outcome]) -> list[dict[str, Any]]:
    return [
        {
            "case": o.name, "quantity": o.quantity, "value": fmt(o.value), "reference": fmt(o.reference),
            "unit": o.unit, "verdict": o.verdict + ("" if o.expected_to_agree else " (not expected)"),
            "source": SOURCE_LABELS.get(o.source, o.source), "citation": o.citation,
            "reason": o.reason, "time": wall_text(o.seconds),
        }
        for o in outcomes
    ]


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_")[:60]


# --------------------------------------------------------------------------------------------
# The DEM figures (drawn from the Result objects the cases already hold; nothing measured)
# --------------------------------------------------------------------------------------------
def _results_of(case: Case, report: Report) -> list[tuple[str, Any]]:
    """(label, dem.Result) of the case's runs that finished (results with series)."""
    try:
        specs = list(case.runs(report.tier))
    except Exception:
        return []
    out = []
    for spec in specs:
        rec = report.runs.get(spec)
        if rec is None or not rec.ok:
            continue
        try:
            res = rec.payload
        except Exception:
            continue
        series = getattr(res, "series", None)
        if not isinstance(series, dict) or "t" not in series or "px" not in series:
            continue
        label = ", ".join(f"{k}={v}" for k, v in spec.overrides.items()
                          if not isinstance(v, (list, dict))) or spec.scene
        out.append((label, res))
    return out


def dem_figure(case_name: str, results: Sequence[tuple[str, Any]], path: str | Path,
               max_runs: int = 6) -> Path:
    """Momentum vs time, energy budget and deposit of a DEM case's runs, in one PNG.

    Left: p_x(t) / |p_x| at its largest, of up to ``max_runs`` runs (evenly picked), labelled
    by their overrides.  Middle: the energy budget of the first run — E_p − E_p(0), E_k, E_el,
    E_frag, dissipated, W_ext (J per metre of thickness for a 2D run) against time.  Right:
    the disk centres of the first run's last snapshot (its deposit), coloured by speed.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> class R:
    ...     series = {"t": np.linspace(0, 1, 5), "px": np.linspace(1, 2, 5),
    ...               "kinetic": np.ones(5), "potential": -np.arange(5.0)}
    ...     snapshots = [{"x": np.zeros(2), "y": np.ones(2), "radius": np.ones(2),
    ...                   "vx": np.zeros(2), "vy": np.zeros(2)}]
    >>> dem_figure("demo", [("a=1", R())], Path(tempfile.mkdtemp()) / "d.png").suffix
    '.png'
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    path = Path(path)
    picked = list(results)
    if len(picked) > max_runs:
        idx = np.unique(np.linspace(0, len(picked) - 1, max_runs).round().astype(int))
        picked = [picked[i] for i in idx]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    ax = axes[0]
    for label, res in picked:
        t, px = np.asarray(res.series["t"]), np.asarray(res.series["px"], float)
        scale = float(np.max(np.abs(px))) or 1.0
        ax.plot(t, px / scale, lw=1.0, label=label[:40])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("p_x / max |p_x| (-)")
    ax.set_title("horizontal momentum", fontsize=9)
    ax.legend(fontsize=6)
    label0, res0 = picked[0]
    s = res0.series
    t = np.asarray(s["t"])
    ax = axes[1]
    terms = (("potential", "E_p - E_p(0)"), ("kinetic", "E_k"), ("elastic", "E_el"),
             ("fragmentation_energy", "E_frag"), ("dissipated", "dissipated"), ("w_ext", "W_ext"))
    for key, lab in terms:
        if key in s:
            y = np.asarray(s[key], float)
            ax.plot(t, y - y[0] if key == "potential" else y, lw=1.0, label=lab)
    ax.axhline(0.0, color="0.6", lw=0.5)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("energy (J)")
    ax.set_title(f"energy budget, {label0[:40]}", fontsize=9)
    ax.legend(fontsize=6)
    ax = axes[2]
    snaps = getattr(res0, "snapshots", None) or []
    if snaps and all(k in snaps[-1] for k in ("x", "y", "radius")):
        last = snaps[-1]
        x, y, r = (np.asarray(last[k], float) for k in ("x", "y", "radius"))
        speed = (np.hypot(np.asarray(last["vx"]), np.asarray(last["vy"]))
                 if "vx" in last and "vy" in last else np.zeros_like(x))
        order = np.argsort(speed)
        sc = ax.scatter(x[order], y[order], c=speed[order], s=4, cmap="viridis", linewidths=0)
        fig.colorbar(sc, ax=ax, label="speed (m/s)", shrink=0.8)
        span_x, span_y = float(np.ptp(x)) or 1.0, float(np.ptp(y)) or 1.0
        if span_x > 4 * span_y or span_y > 4 * span_x:
            ax.text(0.02, 0.95, "axes not to scale", transform=ax.transAxes, fontsize=7, va="top")
        ax.set_title(f"deposit (last snapshot), t = {fmt(float(last.get('t', t[-1])), 3)} s", fontsize=9)
    else:
        ax.text(0.5, 0.5, "no snapshot kept", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.suptitle(case_name, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# --------------------------------------------------------------------------------------------
# report.md
# --------------------------------------------------------------------------------------------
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
    ...            outcomes=[Outcome("a", "q", 1.0, 1.0, "m", "agrees", "exact", 0.1, True,
    ...                              source="closed_form", citation="q = 1")])
    >>> write_report(r, d).name, json.loads((d / "cases.json").read_text())[0]["source"]
    ('report.md', 'closed_form')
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
    dem_plots: list[tuple[str, str]] = []
    for c in report.cases:
        results = _results_of(c, report)
        if not results:
            continue
        try:
            dem_figure(c.name, results, plots / f"dem_{_slug(c.name)}.png")
            dem_plots.append((c.name, f"plots/dem_{_slug(c.name)}.png"))
        except Exception as exc:
            dem_plots.append((c.name, f"(plot failed: {type(exc).__name__}: {exc})"))
    ac_plot = None
    if any(s.ok for s in report.studies):
        try:
            pareto_plot(report.studies, plots / "accuracy_cost.png",
                        title=f"accuracy vs cost on this machine ({env['cpu count']} CPUs, tier {report.tier})")
            ac_plot = "plots/accuracy_cost.png"
        except Exception as exc:
            ac_plot = f"(plot failed: {type(exc).__name__}: {exc})"

    fails = failing(outcomes)
    status = (f"Exit status 1: {len(fails)} row(s) expected to agree do not (listed below)." if fails
              else "Exit status 0: every row expected to agree does.")
    L: list[str] = []
    L.append("# rockboost validation report\n")
    L.append(f"Generated {_dt.datetime.now(_dt.UTC).isoformat(timespec='seconds')} by `{report.command}` "
             f"(tier **{report.tier}**, seed {report.seed}, {wall_text(report.seconds)}). {status}\n")
    L += glance(outcomes)
    L.append("")
    dis = _disagreements(outcomes)
    L.append(f"## Disagreements with papers ({len(dis)})\n")
    if dis:
        L += [f"- `{o.name}` — {o.quantity}: ours {fmt(o.value)}, paper {fmt(o.reference)}"
              f"{'' if o.unit in ('-', '') else ' ' + o.unit} ({o.citation or 'published'}"
              f"{'' if o.expected_to_agree else '; a known difference'}). {o.reason}" for o in dis]
    else:
        L.append("None.")
    L.append("")
    if fails:
        L.append(f"## Rows that fail the job ({len(fails)})\n")
        L += [f"- `{o.name}` — {o.quantity}: {o.verdict} ({o.reason})" for o in fails]
        L.append("")
    L.append("## How to read it\n")
    L.append("Sources: *published values* — a number, table, figure or trend printed in a paper "
             "(the citation names table, figure or equation); *peer code* — another code on the "
             "same problem (e.g. LAMMPS); *closed form* — a formula evaluated independently of "
             "the code under test; *internal* — a self-consistency check (Monte Carlo or symbolic "
             "evaluation of our own formulas, energy balance, a finer run of our own DEM) or a "
             "value we measure with no reference.\n")
    L.append("Verdicts: *agrees* — within the stated tolerance of an independent value (published, "
             "peer code or closed form) — never used for an internal row; *trend agrees* — the "
             "paper gives a trend (or 2D is compared with 3D) and it is reproduced; *consistent* — "
             "an internal check passes; *measured* — reported, nothing to compare with; "
             "*disagrees* — outside the tolerance, the reason says by how much and, where known, "
             "why; *error* — the case or its run raised (always fails the job); *not run* — a "
             "declared prerequisite is missing. Rows marked *(not expected)* document known "
             "differences and do not fail the job. A \"fit interval\" is the interval of a fit "
             "within one run, not a spread over runs.\n")
    L.append("## Cases\n")
    L.append(markdown_table(_case_rows(outcomes)) + "\n")
    L.append("## What each case claims\n")
    n_table = 0
    for c in report.cases:
        L.append(f"### `{c.name}` — {c.compares}\n")
        L.append(f"{c.claim} Source: {SOURCE_LABELS.get(c.source, c.source)}"
                 + (f" ({c.citation})" if c.citation else "")
                 + f". Tier: {c.tier}; expected to agree: {'yes' if c.expected_to_agree else 'no'}."
                 + (f" {c.note}" if c.note else "") + "\n")
        for o in outcomes:
            if o.name == c.name and o.table:
                n_table += 1
                L.append(f"**Table {n_table}.** {o.caption or o.quantity + '.'}\n")
                L.append(markdown_table(o.table) + "\n")
        for p in case_plots.get(c.name, []):
            L.append(f"![{c.name}]({p})\n" if p.startswith("plots/") else p + "\n")
    L.append("## DEM figures\n")
    if dem_plots:
        L.append("Per DEM case that ran: horizontal momentum against time (up to six runs, "
                 "labelled by their settings), the energy budget of its first run and that run's "
                 "deposit (disks of the last snapshot, coloured by speed). Drawn from the results "
                 "the cases evaluated; nothing is measured here.\n")
        for name, p in dem_plots:
            L.append(f"![{name}]({p})\n" if p.startswith("plots/") else f"{name}: {p}\n")
    else:
        L.append("No DEM case ran.\n")
    L.append("## DEM runs\n")
    if report.runs:
        L.append(markdown_table([
            {"run": r.spec.label(), "cache key": r.key or "—", "cached": r.cached,
             "wall time": wall_text(r.seconds), "error": r.error or ""} for r in report.runs.values()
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

