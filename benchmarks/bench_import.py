"""Import time of the packages: ``import boost``, ``import dem``, ``import validation``.

Each import runs in a fresh Python process (nothing imported before it, the operating
system's file cache warm after the first round), ``--repeats`` times, interleaved; the
script prints the best and median seconds of the ``import`` statement alone, the
process's whole wall time (interpreter start and exit included), and, from one run of
``python -X importtime``, the imported modules that took longest (cumulative time).

Usage::

    python benchmarks/bench_import.py [--modules boost dem] [--repeats 5] [--top 8]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

from _common import describe_machine

_TIMED = "import time; t0 = time.perf_counter(); import {m}; print(time.perf_counter() - t0)"


def import_seconds(module: str) -> tuple[float, float]:
    """(seconds of ``import module``, wall seconds of the whole fresh process)."""
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", _TIMED.format(m=module)], capture_output=True,
                         text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1]), time.perf_counter() - t0


def slowest_imports(module: str, top: int) -> list[tuple[float, str]]:
    """The ``top`` imported modules with the largest cumulative import time (s), from
    ``python -X importtime -c "import module"`` in a fresh process."""
    out = subprocess.run([sys.executable, "-X", "importtime", "-c", f"import {module}"],
                         capture_output=True, text=True, check=True)
    rows = []
    for line in out.stderr.splitlines():
        if not line.startswith("import time:") or "cumulative" in line:
            continue
        _self, cumulative, name = (part.strip() for part in line[12:].split("|"))
        rows.append((int(cumulative) * 1e-6, name))
    return sorted(rows, reverse=True)[1:top + 1]  # the first is the module itself


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--modules", nargs="+", default=["boost", "dem", "validation"])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--top", type=int, default=8, help="slowest imported modules to list")
    a = ap.parse_args(argv)
    print(describe_machine())
    times: dict[str, list[tuple[float, float]]] = {m: [] for m in a.modules}
    for m in a.modules:  # one untimed round: the file cache, Numba's index files
        import_seconds(m)
    for _ in range(a.repeats):
        for m in a.modules:
            times[m].append(import_seconds(m))
    print(f"fresh process per import, {a.repeats} interleaved rounds (seconds)")
    print(f"{'module':12s} {'import best':>11s} {'median':>7s} {'process best':>12s} "
          f"{'median':>7s}")
    for m, t in times.items():
        imp, proc = [x[0] for x in t], [x[1] for x in t]
        print(f"{m:12s} {min(imp):11.3f} {statistics.median(imp):7.3f} {min(proc):12.3f} "
              f"{statistics.median(proc):7.3f}")
    for m in a.modules:
        print(f"\nslowest imports under `import {m}` (cumulative, python -X importtime):")
        for sec, name in slowest_imports(m, a.top):
            print(f"  {sec:7.3f} s  {name}")


if __name__ == "__main__":
    main()
