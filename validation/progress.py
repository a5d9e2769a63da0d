"""Progress of the main job on stderr: what runs, how long it should take, what has finished.

Before the DEM runs start, :class:`Progress` prints the plan: how many runs are to do (and
how many come from the cache), the expected wall time — from each scene's cost, particles ×
steps, at the serial rate of its kernel on one idle core (:func:`dem.cost.particle_steps_per_s`:
granular or bonded), divided over the workers — and the
longest runs by name.  Each finished run prints one line with its wall time, its estimate and
the remaining time (the estimate rescaled by how fast the finished runs actually went, so a
busy machine's slowdown shows after the first runs).  The post-processing stages (each case's
evaluation, the accuracy-cost study, the report) print one line each.

Examples
--------
>>> import io
>>> from validation.core import RunSpec
>>> buf = io.StringIO()
>>> p = Progress(workers=1, stream=buf)
>>> p.plan([(RunSpec("a"), 20.0), (RunSpec("b"), 40.0)], cached=1)
>>> print(buf.getvalue().splitlines()[0])
DEM runs: 2 to run (1 from the cache), expected ~60 s on 1 worker (serial rates per idle core: granular 2e+07, bonded 1.2e+07 particle-steps/s; a cold Numba cache adds ~30-60 s per kernel)
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterable
from typing import Any, TextIO

from dem.cost import BONDED_PARTICLE_STEPS_PER_S, GRANULAR_PARTICLE_STEPS_PER_S
from validation.core import RunSpec, wall_text

__all__ = ["Progress", "estimate_seconds"]

#: Fixed cost of a run (s): building the scene and its kernel from Numba's cache.  A cold
#: compile adds ~30 s to the first run of each kernel on a worker.
OVERHEAD_S = 0.5
#: Runs expected to take at least this long (s) set the pace of the remaining-time estimate
#: (shorter ones are dominated by compilation and start-up); the pace is kept within
#: :data:`PACE_RANGE` of the estimate.
PACE_MIN_EST_S = 10.0
PACE_RANGE = (0.3, 5.0)


def estimate_seconds(spec: RunSpec, rate: float | None = None) -> float | None:
    """Expected wall time of one DEM run (s): ``n_steps × n_particles / rate`` plus a fixed
    :data:`OVERHEAD_S`; ``None`` when the scene cannot be loaded (e.g. a test's fake scene).
    ``rate`` (particle-steps/s) defaults to the scene's kernel's serial rate
    (:func:`dem.cost.particle_steps_per_s`: granular or bonded, one idle core).  Small CI
    scenes and a busy machine run slower; :class:`Progress` rescales the remaining time by
    the runs that finished.

    Examples
    --------
    >>> round(estimate_seconds(RunSpec("s2_zhao2017", {"slope_deg": 70.0})))
    8
    >>> estimate_seconds(RunSpec("no_such_scene")) is None
    True
    """
    try:
        import dem
        from dem.cost import particle_steps, particle_steps_per_s

        sc = dem.load_scene(spec.scene, **dict(spec.overrides))
        return particle_steps(sc) / (rate if rate is not None else particle_steps_per_s(sc)) + OVERHEAD_S
    except Exception:
        return None


class Progress:
    """Plan, per-run and stage lines on ``stream`` (stderr by default).

    Parameters
    ----------
    workers : int
        Runs that go on at once (the LocalCluster's workers; 1 with ``--no-dask``).
    stream : file, optional
        Where the lines go (default ``sys.stderr``).

    Examples
    --------
    >>> import io
    >>> buf = io.StringIO()
    >>> p = Progress(workers=2, stream=buf)
    >>> p.stage("writing the report")
    >>> buf.getvalue().strip()
    '... writing the report'
    """

    def __init__(self, workers: int = 1, stream: TextIO | None = None) -> None:
        self.workers = max(int(workers), 1)
        self.stream = stream
        self.expected: dict[RunSpec, float | None] = {}
        self.done = 0
        self.spent_est = 0.0
        self.spent_real = 0.0
        self.finished_est = 0.0
        self.t0 = time.perf_counter()

    def _print(self, text: str) -> None:
        print(text, file=self.stream or sys.stderr, flush=True)

    def plan(self, todo: Iterable[tuple[RunSpec, float | None]], cached: int = 0) -> None:
        """Print what is to run and how long it should take (longest runs named)."""
        self.expected = dict(todo)
        est = [e for e in self.expected.values() if e is not None]
        total = sum(est) / self.workers
        w = "worker" if self.workers == 1 else "workers"
        self._print(f"DEM runs: {len(self.expected)} to run ({cached} from the cache), expected "
                    f"~{wall_text(total)} on {self.workers} {w} "
                    f"(serial rates per idle core: granular {GRANULAR_PARTICLE_STEPS_PER_S:.2g}, "
                    f"bonded {BONDED_PARTICLE_STEPS_PER_S:.2g} particle-steps/s; a cold Numba "
                    "cache adds ~30-60 s per kernel)")
        longest = sorted(((e, s) for s, e in self.expected.items() if e is not None),
                         key=lambda x: -x[0])[:3]
        if longest and len(self.expected) > 1:
            self._print("  longest: " + "; ".join(f"{s.label()[:48]} ~{wall_text(e)}"
                                                   for e, s in longest))
        self.t0 = time.perf_counter()

    def finished(self, record: Any) -> None:
        """One line for a finished run: its wall time, its estimate, the time remaining."""
        self.done += 1
        spec = record.spec
        est = self.expected.get(spec)
        if est is not None:
            self.finished_est += est
            if record.ok and est >= PACE_MIN_EST_S:
                self.spent_est += est
                self.spent_real += float(record.seconds)
        pace = self.spent_real / self.spent_est if self.spent_est > 0 else 1.0
        pace = min(max(pace, PACE_RANGE[0]), PACE_RANGE[1])
        left = sum(e for e in self.expected.values() if e is not None) - self.finished_est
        state = "" if record.ok else f" FAILED ({str(record.error)[:60]})"
        est_txt = f" (est. {wall_text(est)})" if est is not None else ""
        self._print(f"  [{self.done}/{len(self.expected)}] {wall_text(record.seconds)}{est_txt}, "
                    f"~{wall_text(max(left, 0.0) * pace / self.workers)} left: "
                    f"{spec.label()[:90]}{state}")

    def stage(self, text: str) -> None:
        """One line naming a post-processing stage."""
        self._print(f"... {text}")
