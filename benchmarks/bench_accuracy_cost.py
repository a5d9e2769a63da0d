"""What accuracy costs in time: the accuracy-cost studies of the main job, on their own.

Runs the series of :mod:`validation.accuracy_cost` and prints, per series, every
(setting, error, seconds) point and the cheapest setting that reaches 10 %, 1 % and 0.1 %
error.  By default only the analytic series (the lab-frame boost by ``quad`` at several
tolerances and by Monte Carlo at several sample counts, against ``method="exact"``);
``--dem`` adds the DEM series (burst scene: particles per block, time-step safety factor,
stiffness), whose runs go through the main job's run cache (``--cache``, by default the
one ``python -m validation --out validation_out`` fills), so runs it already made are not
made again.  ``--plot PATH`` writes the log-log Pareto plot.

Usage::

    python benchmarks/bench_accuracy_cost.py [--full] [--dem [--cache DIR]] [--plot PATH]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from _common import describe_machine

from validation.accuracy_cost import (
    LAB_FRAME_MC,
    LAB_FRAME_QUAD,
    STUDIES,
    pareto_plot,
    run_studies,
    summary_sentences,
    table_rows,
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--full", action="store_true", help="the study-size tier's settings")
    ap.add_argument("--dem", action="store_true", help="also the DEM series (runs DEM scenes)")
    ap.add_argument("--cache", type=Path, default=Path("validation_out") / ".rockboost_cache",
                    help="run cache of the DEM series (default validation_out/.rockboost_cache)")
    ap.add_argument("--plot", type=Path, default=None, help="write the Pareto plot here")
    a = ap.parse_args(argv)
    tier = "full" if a.full else "fast"
    studies = list(STUDIES) if a.dem else [LAB_FRAME_QUAD, LAB_FRAME_MC]
    records = {}
    if a.dem:
        from validation.sweep import dem_runner, sweep

        specs = [s for st in studies for s in st.runs(tier)]
        records = sweep(specs, dem_runner(), a.cache, use_dask=False)
    print(describe_machine())
    print(f"tier {tier}; one process, one thread; seconds per evaluation")
    results = run_studies(studies, records, tier)
    rows = table_rows(results)
    if rows:
        cols = list(rows[0])
        widths = [max(len(c), *(len(str(r[c])) for r in rows)) for c in cols]
        print("  ".join(c.ljust(w) for c, w in zip(cols, widths, strict=True)).rstrip())
        for r in rows:
            print("  ".join(str(r[c]).ljust(w) for c, w in zip(cols, widths, strict=True)).rstrip())
    for res in results:
        if not res.ok:
            print(f"{res.name}: no points ({res.problem})")
    for line in summary_sentences(results):
        print(line)
    if a.plot is not None:
        print(f"wrote {pareto_plot(results, a.plot, title='accuracy vs cost')}")
    return 0 if all(r.ok for r in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
