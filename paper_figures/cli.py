"""``python -m paper_figures``: make all (or the named) figures, one progress line each.

Usage::

    python -m paper_figures [--out DIR] [--tier fast|full] [--study DIR] [--cache DIR] [--list] [NAME ...]

A figure that needs something missing (a scene, pillow) is reported as
``skipped: <reason>``; a figure that fails is reported as ``FAILED`` with the error and makes
the exit status 1.  The summary lists the time per figure.

Examples
--------
>>> main(["--list"])  # doctest: +ELLIPSIS
boost_vs_slope ...
0
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import traceback
from collections.abc import Sequence
from pathlib import Path

from dem.cli_args import add_version
from dem.cli_errors import UsageError, guarded
from paper_figures import FIGURES, make
from paper_figures.core import DEFAULT_CACHE, FigureUnavailable

__all__ = ["main", "parser"]


def parser() -> argparse.ArgumentParser:
    """The argument parser.

    Examples
    --------
    >>> parser().parse_args([]).tier
    'fast'
    """
    p = argparse.ArgumentParser(
        prog="python -m paper_figures",
        description="Regenerate the rockboost paper figures (PNG + PDF + caption per figure).")
    add_version(p)
    p.add_argument("names", nargs="*", metavar="NAME", help="figures to make (default: all)")
    p.add_argument("--out", default="figures_out", help="output folder (default figures_out/)")
    p.add_argument("--tier", choices=("fast", "full"), default="fast",
                   help="run sizes: fast (CI-sized, default) or full (study-sized)")
    p.add_argument("--cache", default=str(DEFAULT_CACHE),
                   help=f"DEM run cache, shared with python -m validation (default {DEFAULT_CACHE})")
    p.add_argument("--study", default=None, metavar="DIR",
                   help="full tier: read study-size runs from DIR (the --out of python -m "
                        "validation study: DIR/<scene>/<value>/) instead of computing them; "
                        "values DIR lacks are left out")
    p.add_argument("--list", action="store_true", help="print the figure names and exit")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status (0 ok or skipped, 1 a figure failed, 2 usage).

    Examples
    --------
    >>> import tempfile
    >>> main(["--out", tempfile.mkdtemp(), "runout_increase"])  # doctest: +ELLIPSIS
    paper_figures: 1 figure(s) -> ...
    [1/1] runout_increase ...
          made: runout_increase.png, runout_increase.pdf, runout_increase.txt (...)
    ...
      total            1 made, 0 skipped, 0 failed in ...
    0
    """
    p = parser()
    args = p.parse_args(list(sys.argv[1:] if argv is None else argv))
    return guarded(p.prog, lambda: _main(p, args))


def _main(p: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    from dem.io import OutputError, check_out_dir

    if args.list:
        width = max(len(n) for n in FIGURES)
        for n, what in FIGURES.items():
            print(f"{n:<{width}}  {what}")
        return 0
    unknown = [n for n in args.names if n not in FIGURES]
    if unknown:
        p.print_usage(sys.stderr)
        print(f"{p.prog}: error: unknown figure(s): {', '.join(unknown)}; known: "
              f"{', '.join(FIGURES)} (see --list)", file=sys.stderr)
        return 2
    chosen = list(dict.fromkeys(args.names)) or list(FIGURES)
    if args.study is not None:
        if args.tier != "full":
            p.print_usage(sys.stderr)
            print(f"{p.prog}: error: --study {args.study} reads study-size runs: use it with "
                  "--tier full", file=sys.stderr)
            return 2
        from paper_figures.study_folder import use_study_folder

        try:
            use_study_folder(args.study)
        except FileNotFoundError as exc:
            print(f"{p.prog}: error: --study: {exc}", file=sys.stderr)
            return 2
    out = Path(args.out)
    cache = Path(args.cache)
    for flag, folder in (("--out", out), ("--cache", cache)):
        try:  # before any figure is made
            check_out_dir(folder)
        except OutputError as err:
            raise UsageError(str(err).replace("--out", flag, 1)) from None
    print(f"paper_figures: {len(chosen)} figure(s) -> {out}/ (tier {args.tier}, cache {cache})",
          flush=True)
    rows: list[tuple[str, str, float, str]] = []
    t_all = time.perf_counter()
    for k, name in enumerate(chosen, 1):
        print(f"[{k}/{len(chosen)}] {name} ...", flush=True)
        t0 = time.perf_counter()
        try:
            paths = make(name, out, tier=args.tier, cache=cache)
            status, note = "made", ", ".join(p.name for p in paths)
        except FigureUnavailable as exc:
            status, note = "skipped", str(exc)
        except Exception as exc:  # report, go on with the others
            status, note = "FAILED", f"{type(exc).__name__}: {' '.join(str(exc).split())}"
            if os.environ.get("ROCKBOOST_TRACEBACK"):
                traceback.print_exc(file=sys.stderr)
        dt = time.perf_counter() - t0
        rows.append((name, status, dt, note))
        shown = f"skipped: {note}" if status == "skipped" else f"{status}: {note}"
        print(f"      {shown} ({dt:.1f} s)", flush=True)
    total = time.perf_counter() - t_all
    width = max(len(r[0]) for r in rows)
    print(f"\nsummary ({out}/):")
    for name, status, dt, note in rows:
        extra = f"  {note}" if status != "made" else ""
        print(f"  {name:<{width}}  {status:<7} {dt:7.1f} s{extra}")
    n_made = sum(r[1] == "made" for r in rows)
    n_skip = sum(r[1] == "skipped" for r in rows)
    n_fail = sum(r[1] == "FAILED" for r in rows)
    print(f"  {'total':<{width}}  {n_made} made, {n_skip} skipped, {n_fail} failed in {total:.1f} s")
    if args.study is not None:
        from paper_figures.study_folder import use_study_folder

        use_study_folder(None)
    return 1 if n_fail else 0
