"""``python -m validation``: run the cases (and their DEM runs), the accuracy-cost study, the report.

Steps: select the cases (tier, ``--case``); check their requirements; collect the runs of
the runnable cases and of the accuracy-cost studies; execute them with the sweep runner
(dask LocalCluster by default, cached under ``OUT/.rockboost_cache`` or ``--cache``);
evaluate each case (never raising: failures are *error* rows); measure the accuracy-cost
studies; write ``OUT/report.md``, ``OUT/cases.json`` and plots; print the case table.

Exit status: 0 when every row expected to agree agrees and no row is an error, 1 otherwise,
2 for a usage error (e.g. an unknown ``--case``, an unwritable ``--out``, an unreachable
``--scheduler``: all checked before any run starts), 130 when interrupted.  Errors are one
line on stderr (:mod:`dem.cli_errors`).

``python -m validation study FAMILY ...`` runs a study (values × seeds × disk sizes) instead:
:mod:`validation.study`.
"""

from __future__ import annotations

import argparse
import re
import shlex
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from dem.cli_args import add_version
from dem.cli_errors import UsageError, guarded
from validation.accuracy_cost import STUDIES, CostStudy, StudyResult, run_studies
from validation.core import (
    DEFAULT_SEED,
    Case,
    Outcome,
    RunSpec,
    failing,
    reset_seed,
    rows_for_unavailable,
    run_case,
    set_seed,
)
from validation.progress import Progress, estimate_seconds
from validation.registry import all_cases, select
from validation.report import Report, text_table, write_report
from validation.sweep import Runner, RunRecord, check_scheduler, dem_runner, sweep

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser.

    Examples
    --------
    >>> build_parser().parse_args(["--full", "--case", "multipaper_closedforms_analytic"]).case
    ['multipaper_closedforms_analytic']
    """
    p = argparse.ArgumentParser(prog="python -m validation", description=__doc__.split("\n\n")[0],
                                epilog="study runs (values x seeds x disk sizes): "
                                       "python -m validation study --help")
    add_version(p)
    p.add_argument("--out", default="validation_out", help="output folder (default validation_out/)")
    p.add_argument("--full", action="store_true", help="run the study-size tier (default: fast)")
    p.add_argument("--case", action="append", metavar="NAME",
                   help="run only this case (name or shell glob; repeatable)")
    p.add_argument("--list", action="store_true", help="print the case names and exit")
    p.add_argument("--cache", default=None, help="run cache folder (default OUT/.rockboost_cache)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="dask scheduler address (default: a LocalCluster on this machine)")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes (1 thread each)")
    p.add_argument("--no-dask", action="store_true", help="run DEM runs sequentially in-process (debugging)")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help=f"base random seed (default {DEFAULT_SEED})")
    p.add_argument("--no-accuracy-cost", action="store_true", help="skip the accuracy-cost study")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no table on stdout")
    return p


def _gather_runs(cases: Sequence[Case], studies: Sequence[CostStudy], tier: str) -> tuple[
        dict[str, list[RunSpec]], dict[str, str]]:
    """Runs per case/study name; and the names whose ``runs()`` raised (with the message)."""
    runs: dict[str, list[RunSpec]] = {}
    broken: dict[str, str] = {}
    for item in [*cases, *studies]:
        if any(r.missing() is not None for r in item.requires):
            continue
        try:
            runs[item.name] = list(item.runs(tier))
        except Exception as exc:
            broken[item.name] = f"runs({tier!r}) raised {type(exc).__name__}: {exc}"
    return runs, broken


def main(
    argv: Sequence[str] | None = None,
    *,
    cases: Sequence[Case] | None = None,
    studies: Sequence[CostStudy] | None = None,
    runner: Runner | None = None,
) -> int:
    """Run the validation job; return the exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        Command-line arguments (default ``sys.argv[1:]``).
    cases : sequence of Case, optional
        Cases to choose from (default: every case of :mod:`validation.cases`).
    studies : sequence of CostStudy, optional
        Accuracy-cost studies (default :data:`validation.accuracy_cost.STUDIES`).
    runner : Runner, optional
        How DEM runs are executed (default :func:`validation.sweep.dem_runner`); tests pass a fake.

    Returns
    -------
    int
        0: every row expected to agree agrees; 1: one does not; 2: usage error.

    Examples
    --------
    >>> main(["--list"])  # doctest: +ELLIPSIS, +NORMALIZE_WHITESPACE
    deblasio2015_burst_dem DEM "burst at the kink" vs the sector formula and the lab-frame model.
    ...
    0
    """
    words = list(sys.argv[1:] if argv is None else argv)
    if words[:1] == ["study"]:  # python -m validation study ... (validation.study)
        from validation.study import main as study_main

        return study_main(words[1:])
    args = build_parser().parse_args(argv)
    return guarded("python -m validation",
                   lambda: _main(args, argv, cases, studies, runner))


def case_description(case: Case) -> str:
    """One line on ``case``: the first docstring line of its module in
    :mod:`validation.cases`, else the first line of its claim; ``(--full only)`` when it runs
    only in the full tier.

    Examples
    --------
    >>> from validation.registry import all_cases
    >>> case_description(all_cases()[0])
    'DEM "burst at the kink" vs the sector formula and the lab-frame model.'
    """
    module = sys.modules.get(getattr(case.evaluate, "__module__", None) or "")
    doc = (module.__doc__ or "").strip() if module is not None else ""
    if not (module is not None and module.__name__.startswith("validation.cases.") and doc):
        doc = case.claim.strip()
    line = doc.splitlines()[0] if doc else ""
    line = re.sub(r"(?::\w+:)?`+([^`]*)`+", r"\1", line)  # reST roles and literals as plain text
    return f"{line} (--full only)" if case.tier == "full" else line


def cases_text(cases: Sequence[Case]) -> str:
    """The ``--list`` output: one case a line, its name and :func:`case_description`.

    Examples
    --------
    >>> from validation.registry import all_cases
    >>> cases_text(all_cases()).splitlines()[0].split()[0]
    'deblasio2015_burst_dem'
    """
    w = max((len(c.name) for c in cases), default=0)
    return "\n".join(f"{c.name:<{w}}  {case_description(c)}".rstrip() for c in cases)


def _main(args: argparse.Namespace, argv: Sequence[str] | None, cases: Sequence[Case] | None,
          studies: Sequence[CostStudy] | None, runner: Runner | None) -> int:
    from dem.io import OutputError, check_out_dir

    all_ = list(cases) if cases is not None else all_cases()
    if args.list:
        print(cases_text(all_))
        return 0
    tier = "full" if args.full else "fast"
    try:
        chosen = select(all_, args.case, tier)
    except KeyError as exc:
        print(f"python -m validation: error: {exc.args[0]}", file=sys.stderr)
        return 2
    if args.workers < 1:
        print(f"python -m validation: error: --workers must be >= 1, got {args.workers}", file=sys.stderr)
        return 2
    out = Path(args.out)
    cache = Path(args.cache) if args.cache else out / ".rockboost_cache"
    for flag, folder in (("--out", out), ("--cache", cache)):
        try:
            check_out_dir(folder)
        except OutputError as err:
            raise UsageError(str(err).replace("--out", flag, 1)) from None
    if args.scheduler and not args.no_dask:
        check_scheduler(args.scheduler)
    t_start = time.perf_counter()
    token = set_seed(args.seed)
    try:
        if args.no_accuracy_cost:
            chosen_studies: list[CostStudy] = []
            note = "Accuracy-cost study not run (--no-accuracy-cost)."
        elif args.case:
            chosen_studies = []
            note = "Accuracy-cost study not run (--case selects single cases)."
        else:
            chosen_studies = list(studies if studies is not None else STUDIES)
            note = ""

        runs_by, broken = _gather_runs(chosen, chosen_studies, tier)
        all_specs = [s for specs in runs_by.values() for s in specs]
        records: dict[RunSpec, RunRecord] = {}
        prog = None if args.quiet else Progress(workers=1 if args.no_dask else args.workers)
        if all_specs:
            records = sweep(
                all_specs, runner or dem_runner(), cache, use_dask=not args.no_dask, scheduler=args.scheduler,
                n_workers=args.workers, progress=False,
                on_plan=None if prog is None else
                (lambda todo, cached: prog.plan([(s, estimate_seconds(s)) for s in todo], cached)),
                on_done=None if prog is None else prog.finished,
            )

        outcomes: list[Outcome] = []
        for c in chosen:
            if c.name in broken:
                outcomes += rows_for_unavailable(c, "error", broken[c.name])
                continue
            specs = runs_by.get(c.name, [])
            failed = [records[s] for s in specs if not records[s].ok]
            if failed:
                msg = f"{len(failed)} of {len(specs)} DEM run(s) failed; first: {failed[0].spec.label()}: {failed[0].error}"
                outcomes += rows_for_unavailable(c, "error", msg, sum(records[s].seconds for s in specs))
                continue
            mine = {s: records[s] for s in specs}
            if prog is not None:
                prog.stage(f"evaluating {c.name}")
            outcomes += run_case(c, mine, tier, run_seconds=sum(r.seconds for r in mine.values() if not r.cached))

        study_results: list[StudyResult] = []
        if prog is not None and chosen_studies:
            prog.stage(f"accuracy-cost study ({len(chosen_studies)} series)")
        for st in chosen_studies:
            if st.name in broken:
                study_results.append(StudyResult(st.name, st.describe, [], f"error: {broken[st.name]}"))
            else:
                study_results += run_studies([st], records, tier)

        report = Report(
            tier=tier, seed=args.seed,
            command=" ".join(["python -m validation", shlex.join(sys.argv[1:] if argv is None else argv)]).strip(),
            cases=chosen, outcomes=outcomes, runs=records, studies=study_results, studies_note=note,
            seconds=time.perf_counter() - t_start,
        )
        if prog is not None:
            prog.stage(f"writing the report and its figures into {out}")
        path = write_report(report, out)
    finally:
        reset_seed(token)
    if not args.quiet:
        print(text_table(outcomes))
        n_fail = len(failing(outcomes))
        print(f"\n{len(outcomes)} rows; {n_fail} fail the job (expected to agree but do not, or error).\n"
              f"Report: {path}")
    return report.exit_status
