"""``run.log`` of a run folder: what ran, when, with which scene, effects, dt and steps,
how long it took, why it stopped, and the warnings raised on the way.

One log per folder, appended to (a resumed run adds its lines after the first run's).
Written through :mod:`logging` with a :class:`logging.FileHandler` on a logger of the run
alone (nothing is printed; warnings still reach the screen as before).

Examples
--------
>>> import dem, tempfile, os
>>> d = tempfile.mkdtemp()
>>> _ = dem.run(dem.load_scene("free_fall"), out=d, progress=False)
>>> text = open(os.path.join(d, "run.log")).read()
>>> "scene free_fall" in text, "stop: complete" in text
(True, True)
"""

from __future__ import annotations

import logging
import shlex
import sys
import time
import warnings
from pathlib import Path
from types import TracebackType
from typing import Any

#: file name of the log in a run folder
LOG_NAME = "run.log"


class _UTCFormatter(logging.Formatter):
    converter = time.gmtime

    def formatTime(self, record: logging.LogRecord, datefmt: str | None = None) -> str:  # noqa: N802
        return time.strftime("%Y-%m-%dT%H:%M:%S", self.converter(record.created)) + \
            f".{int(record.msecs):03d}Z"


def _command() -> str:
    """The command line of this process, ``python -m pkg`` for a package's ``__main__``."""
    argv = list(sys.argv)
    if argv and argv[0].endswith("__main__.py"):
        argv[0] = f"python -m {Path(argv[0]).parent.name}"
        return argv[0] + (" " + shlex.join(argv[1:]) if argv[1:] else "")
    return shlex.join(argv)


class RunLog:
    """Context manager that logs one run into ``outdir/run.log`` (nothing when ``outdir``
    is None).

    Parameters
    ----------
    outdir : path or None
        The run folder.
    scene : Scene
        The scene being run.
    resume : bool
        Whether the run continues from a checkpoint.
    formats : tuple of str
        The output formats asked for.
    threads : int
        Threads of the step.

    Examples
    --------
    >>> import dem, tempfile, os
    >>> d = tempfile.mkdtemp()
    >>> with RunLog(d, dem.load_scene("free_fall")) as log:
    ...     log.info("hello")
    >>> "hello" in open(os.path.join(d, "run.log")).read()
    True
    """

    def __init__(self, outdir: str | Path | None, scene: Any, *, resume: bool = False,
                 formats: tuple[str, ...] = ("npz",), threads: int = 1):
        self.path = Path(outdir) / LOG_NAME if outdir is not None else None
        self.scene, self.resume, self.formats, self.threads = scene, resume, formats, threads
        self._logger: logging.Logger | None = None
        self._handler: logging.Handler | None = None
        self._showwarning: Any = None
        self._t0 = 0.0

    def info(self, message: str) -> None:
        """Add one line to the log."""
        if self._logger is not None:
            self._logger.info(message)

    def __enter__(self) -> RunLog:
        if self.path is None:
            return self
        from dem.formats.provenance import git_info, package_version

        logger = logging.Logger(f"dem.run.{self.scene.name}")  # of this run only
        handler = logging.FileHandler(self.path, mode="a", encoding="utf-8")
        handler.setFormatter(_UTCFormatter("%(asctime)s %(levelname)s %(message)s"))
        logger.addHandler(handler)
        self._logger, self._handler, self._t0 = logger, handler, time.perf_counter()
        sc = self.scene
        crit = sc.dt_critical()
        ratio = f"{sc.dt / crit:.3g}" if crit > 0 and crit != float("inf") else "n/a"
        git = git_info()
        logger.info(f"{'resume' if self.resume else 'run'} of scene {sc.name} "
                    f"(hash {sc.content_hash()})")
        logger.info(f"command: {_command()}")
        logger.info(f"rockboost {package_version()}"
                    + (f", git {git['commit']}{' (dirty)' if git['dirty'] else ''}" if git
                       else ""))
        logger.info(f"effects: {', '.join(e.name for e in sc.effect_list())}")
        logger.info(f"{sc.n_particles} disks; dt = {sc.dt:.6g} s (dt/t_c = {ratio}); "
                    f"{sc.n_steps} steps to t = {sc.run.duration:.6g} s; output every "
                    f"{sc.run.output_interval:.6g} s, snapshots every "
                    f"{sc.run.snapshot_interval:.6g} s; seed {sc.run.seed}")
        logger.info(f"formats: {', '.join(self.formats)}; threads: {self.threads}")
        self._showwarning = warnings.showwarning

        def show(message: Any, category: type[Warning], filename: str, lineno: int,
                 file: Any = None, line: str | None = None) -> None:
            logger.warning(f"{category.__name__}: {message} ({filename}:{lineno})")
            self._showwarning(message, category, filename, lineno, file, line)

        warnings.showwarning = show
        return self

    def finished(self, result: Any) -> Any:
        """Log the end of a run that returned ``result`` (steps, wall time, stop reason);
        returns ``result``."""
        if self._logger is None:
            return result
        meta = result.meta
        tim = meta.get("timing", {})
        self._logger.info(f"steps: {meta.get('steps')} of {self.scene.n_steps} "
                          f"({tim.get('steps_run', 0)} in this run); wall time with outputs "
                          f"{time.perf_counter() - self._t0:.3f} s (build "
                          f"{tim.get('build_s', float('nan')):.3f} s, stepping "
                          f"{tim.get('run_s', float('nan')):.3f} s)")
        rule = meta.get("stop")
        if rule:
            self._logger.info(f"stop: stop rule {rule.get('rule')} at t = {rule.get('t'):.6g} s "
                              f"(step {rule.get('step')}): {rule.get('reason')}")
        elif meta.get("complete"):
            self._logger.info("stop: complete")
        else:
            self._logger.info(f"stop: ended early at step {meta.get('steps')} of "
                              f"{self.scene.n_steps} (a checkpoint was written)")
        return result

    def __exit__(self, kind: type[BaseException] | None, err: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self._logger is None:
            return
        if err is not None:
            where = getattr(err, "checkpoint", None)
            what = "interrupted" if isinstance(err, KeyboardInterrupt) else "stopped on an error"
            self._logger.error(f"stop: {what}: {type(err).__name__}: {err}"
                               + (f"; checkpoint {where}" if where else ""))
            self._logger.info(f"wall time {time.perf_counter() - self._t0:.3f} s")
        warnings.showwarning = self._showwarning
        if self._handler is not None:
            self._logger.removeHandler(self._handler)
            self._handler.close()
        self._logger = None
