"""The sweep runner: execute the cases' independent DEM runs on dask.distributed, cached.

Every case declares the runs it needs as :class:`~validation.core.RunSpec` objects.
:func:`sweep` collects them, de-duplicates them, and executes those not already in the cache:

* on a dask ``LocalCluster`` on this machine by default (``n_workers`` processes × 1 thread),
  on an existing scheduler with ``scheduler="tcp://host:8786"`` (``--scheduler``; its workers
  must have rockboost installed and see ``cache_dir`` at the same path, e.g. a shared file
  system, because each worker writes its results there), or
  sequentially in this process with ``use_dask=False`` (``--no-dask``, for debugging);
* results are cached on disk under ``cache_dir`` keyed by :func:`cache_key` — a SHA-256 of
  the scene's content hash (``Scene.content_hash()``) and the code version (a hash of the
  ``dem`` sources) — so a rerun skips finished runs;
* each run is written by the worker into a temporary directory inside ``cache_dir`` which is
  then renamed atomically to ``cache_dir/<key>/``: an interrupted sweep loses only the runs in
  flight (their temporary directories are removed on the next sweep);
* a run that raises is recorded as failed (:attr:`RunRecord.error`) and not cached; the other
  runs go on.  Progress is shown with tqdm over ``as_completed``.

What a run *is* is injectable (:class:`Runner`): tests use a fake cheap runner and a fake
scene hash, and the DEM's runner is :func:`dem_runner`.

Cache layout::

    cache_dir/<key>/meta.json     spec, key, seconds, runner, versions, finished_at
    cache_dir/<key>/result...     written by Runner.save (pickle by default)
    cache_dir/.tmp-<key>-<uuid>/  a run in flight (removed when stale)
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import json
import os
import pickle
import shutil
import sys
import time
import traceback
import uuid
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from validation.core import RunSpec

__all__ = [
    "Runner",
    "RunRecord",
    "cache_key",
    "dem_available",
    "dem_code_version",
    "dem_runner",
    "dedupe",
    "execute_one",
    "sweep",
]

RESULT_STEM = "result"


def pickle_save(payload: Any, directory: Path) -> None:
    """Default :attr:`Runner.save`: pickle ``payload`` to ``directory/result.pkl``.

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp()); pickle_save({"x": 1}, d); pickle_load(d)
    {'x': 1}
    """
    with open(directory / f"{RESULT_STEM}.pkl", "wb") as fh:
        pickle.dump(payload, fh, protocol=pickle.HIGHEST_PROTOCOL)


def pickle_load(directory: Path) -> Any:
    """Default :attr:`Runner.load`: read what :func:`pickle_save` wrote.

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp()); pickle_save([1, 2], d); pickle_load(d)
    [1, 2]
    """
    with open(directory / f"{RESULT_STEM}.pkl", "rb") as fh:
        return pickle.load(fh)


@dataclass(frozen=True)
class Runner:
    """What executing a :class:`RunSpec` means (injectable; must be picklable for dask).

    Parameters
    ----------
    run : callable
        ``run(scene, overrides) -> payload``: executes one run (in a worker process).
    scene_hash : callable
        ``scene_hash(scene, overrides) -> str``: content hash of the fully resolved scene
        (for the DEM: ``dem.load_scene(scene, **overrides).content_hash()``).
    code_version : str
        Version of the code that produces results; part of the cache key.
    save : callable
        ``save(payload, directory)``: writes the payload into ``directory`` (file names
        starting with ``"result"``).
    load : callable
        ``load(directory) -> payload``.
    name : str
        Label stored in the cache metadata.

    Examples
    --------
    >>> r = Runner(run=lambda s, o: {"scene": s, **o}, scene_hash=lambda s, o: s,
    ...            code_version="test")
    >>> r.run("x", {"n": 1})
    {'scene': 'x', 'n': 1}
    """

    run: Callable[[str, Mapping[str, Any]], Any]
    scene_hash: Callable[[str, Mapping[str, Any]], str]
    code_version: str
    save: Callable[[Any, Path], None] = pickle_save
    load: Callable[[Path], Any] = pickle_load
    name: str = "custom"


@dataclass
class RunRecord:
    """The outcome of one run of a sweep.

    Attributes
    ----------
    spec : RunSpec
    key : str
        Cache key (directory name under the cache), ``""`` when it could not be computed.
    path : Path or None
        Cache directory of the finished run.
    seconds : float
        Wall time of the run itself (from its metadata when it came from the cache).
    cached : bool
        True when the run was found in the cache (not executed by this sweep).
    error : str or None
        Message when the run (or its hashing) raised; then ``path`` is ``None``.

    Examples
    --------
    >>> rec = RunRecord(RunSpec("x"), "k", None, 0.0, False, "boom")
    >>> rec.ok
    False
    """

    spec: RunSpec
    key: str
    path: Path | None
    seconds: float
    cached: bool
    error: str | None = None
    _loader: Callable[[Path], Any] | None = field(default=None, repr=False)
    _payload: Any = field(default=None, repr=False)
    _loaded: bool = field(default=False, repr=False)

    @property
    def ok(self) -> bool:
        """True when the run finished and its result is in the cache.

        Examples
        --------
        >>> RunRecord(RunSpec("x"), "k", Path("."), 1.0, True).ok
        True
        """
        return self.error is None and self.path is not None

    @property
    def payload(self) -> Any:
        """The run's result, loaded from the cache on first access.

        Raises
        ------
        RuntimeError
            If the run failed (the message names the run and its error).

        Examples
        --------
        >>> RunRecord(RunSpec("x"), "k", Path("."), 0.0, True, _payload=3, _loaded=True).payload
        3
        """
        if not self.ok:
            raise RuntimeError(f"run {self.spec.label()} failed: {self.error}")
        if not self._loaded:
            loader = self._loader or pickle_load
            self._payload = loader(self.path)  # type: ignore[arg-type]
            self._loaded = True
        return self._payload


def cache_key(scene_hash: str, code_version: str) -> str:
    """Cache key of a run: SHA-256 of the scene content hash and the code version (24 hex).

    Examples
    --------
    >>> cache_key("abc", "v1") == cache_key("abc", "v1"), cache_key("abc", "v1") == cache_key("abc", "v2")
    (True, False)
    >>> len(cache_key("abc", "v1"))
    24
    """
    if not isinstance(scene_hash, str) or not scene_hash:
        raise ValueError(f"cache_key: scene_hash must be a non-empty string, got {scene_hash!r}")
    return hashlib.sha256(f"{scene_hash}|{code_version}".encode()).hexdigest()[:24]


def dedupe(specs: Iterable[RunSpec]) -> list[RunSpec]:
    """Unique specs in first-seen order.

    Examples
    --------
    >>> dedupe([RunSpec("a", {"n": 1}), RunSpec("b"), RunSpec("a", {"n": 1})])
    [RunSpec(scene='a', overrides={'n': 1}), RunSpec(scene='b', overrides={})]
    """
    seen: dict[RunSpec, None] = {}
    for s in specs:
        if not isinstance(s, RunSpec):
            raise TypeError(f"dedupe: expected RunSpec, got {type(s).__name__}: {s!r}")
        seen.setdefault(s, None)
    return list(seen)


def _read_meta(directory: Path) -> dict[str, Any]:
    try:
        return json.loads((directory / "meta.json").read_text())
    except (OSError, ValueError):
        return {}


def execute_one(spec: RunSpec, key: str, cache_dir: str, runner: Runner) -> dict[str, Any]:
    """Execute one run and commit it to the cache atomically (runs in a dask worker).

    If ``cache_dir/key`` already exists the run is not executed.  Otherwise the payload is
    saved into ``cache_dir/.tmp-<key>-<uuid>/`` with its ``meta.json``, and that directory is
    renamed to ``cache_dir/<key>``.  Exceptions of the run propagate (the temporary directory
    is removed first).

    Parameters
    ----------
    spec : RunSpec
    key : str
        From :func:`cache_key`.
    cache_dir : str
        Cache directory (created if missing).
    runner : Runner

    Returns
    -------
    dict
        ``{"key", "path", "seconds", "cached"}``.

    Examples
    --------
    >>> import tempfile
    >>> r = Runner(run=lambda s, o: 42, scene_hash=lambda s, o: s, code_version="t")
    >>> d = tempfile.mkdtemp()
    >>> execute_one(RunSpec("x"), "k1", d, r)["cached"], execute_one(RunSpec("x"), "k1", d, r)["cached"]
    (False, True)
    """
    root = Path(cache_dir)
    final = root / key
    if final.is_dir():
        return {"key": key, "path": str(final), "seconds": _read_meta(final).get("seconds", 0.0), "cached": True}
    root.mkdir(parents=True, exist_ok=True)
    tmp = root / f".tmp-{key}-{uuid.uuid4().hex[:8]}"
    tmp.mkdir()
    try:
        t0 = time.perf_counter()
        payload = runner.run(spec.scene, dict(spec.overrides))
        seconds = time.perf_counter() - t0
        runner.save(payload, tmp)
        meta = {
            "spec": json.loads(spec.canonical()),
            "key": key,
            "seconds": seconds,
            "runner": runner.name,
            "code_version": runner.code_version,
            "python": sys.version.split()[0],
            "pid": os.getpid(),
            "finished_at": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        }
        (tmp / "meta.json").write_text(json.dumps(meta, indent=1, sort_keys=True))
        try:
            os.rename(tmp, final)  # atomic on one file system; fails if final exists
        except OSError:
            if not final.is_dir():
                raise
            shutil.rmtree(tmp, ignore_errors=True)  # someone else finished it first
        return {"key": key, "path": str(final), "seconds": seconds, "cached": False}
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _clean_stale(root: Path, max_age_s: float = 0.0) -> int:
    """Remove temporary directories of runs that were in flight when a sweep died."""
    n = 0
    if not root.is_dir():
        return 0
    now = time.time()
    for p in root.glob(".tmp-*"):
        with contextlib.suppress(OSError):
            if now - p.stat().st_mtime >= max_age_s:
                shutil.rmtree(p, ignore_errors=True)
                n += 1
    return n


def _error_text(exc: BaseException) -> str:
    tb = traceback.extract_tb(exc.__traceback__)
    where = f" (at {Path(tb[-1].filename).name}:{tb[-1].lineno})" if tb else ""
    return f"{type(exc).__name__}: {exc}{where}"


def sweep(
    specs: Iterable[RunSpec],
    runner: Runner,
    cache_dir: str | os.PathLike[str],
    *,
    use_dask: bool = True,
    scheduler: str | None = None,
    n_workers: int = 2,
    progress: bool = True,
    clean_stale_after_s: float = 6 * 3600.0,
) -> dict[RunSpec, RunRecord]:
    """Run every spec not yet cached; return a record per (unique) spec.

    Parameters
    ----------
    specs : iterable of RunSpec
        May contain duplicates (they are run once).
    runner : Runner
        What a run is (see :func:`dem_runner`; tests pass a fake).
    cache_dir : path
        Cache directory (created when needed).
    use_dask : bool
        False: run sequentially in this process (``--no-dask``).
    scheduler : str, optional
        Address of an existing dask scheduler; default: start a ``LocalCluster`` with
        ``n_workers`` worker processes of one thread each.
    n_workers : int
        Workers of the local cluster (ignored with ``scheduler``).
    progress : bool
        Show a tqdm bar (stderr).
    clean_stale_after_s : float
        Temporary directories older than this (s) are removed before the sweep (a run in
        flight in another sweep sharing the cache is younger; 0 removes them all).

    Returns
    -------
    dict
        ``RunSpec -> RunRecord``.  Failed runs have ``error`` set; the sweep never raises for
        a failing run (a ``KeyboardInterrupt`` in ``--no-dask`` mode does propagate, leaving
        the finished runs in the cache).

    Examples
    --------
    >>> import tempfile
    >>> fake = Runner(run=lambda s, o: o["n"] ** 2, scene_hash=lambda s, o: f"{s}{o['n']}",
    ...               code_version="doc")
    >>> d = tempfile.mkdtemp()
    >>> recs = sweep([RunSpec("sq", {"n": 3}), RunSpec("sq", {"n": 3})], fake, d,
    ...              use_dask=False, progress=False)
    >>> [(r.payload, r.cached) for r in recs.values()]
    [(9, False)]
    >>> [r.cached for r in sweep([RunSpec("sq", {"n": 3})], fake, d, use_dask=False,
    ...                          progress=False).values()]
    [True]
    """
    from tqdm import tqdm

    if n_workers < 1:
        raise ValueError(f"sweep: n_workers must be >= 1, got {n_workers}")
    root = Path(cache_dir)
    unique = dedupe(specs)
    records: dict[RunSpec, RunRecord] = {}
    todo: list[tuple[RunSpec, str]] = []
    for spec in unique:
        try:
            key = cache_key(runner.scene_hash(spec.scene, dict(spec.overrides)), runner.code_version)
        except Exception as exc:
            records[spec] = RunRecord(spec, "", None, 0.0, False, f"scene hash failed: {_error_text(exc)}")
            continue
        final = root / key
        if final.is_dir():
            records[spec] = RunRecord(
                spec, key, final, float(_read_meta(final).get("seconds", 0.0)), True, None, runner.load
            )
        else:
            todo.append((spec, key))
    if not todo:
        return {s: records[s] for s in unique}
    root.mkdir(parents=True, exist_ok=True)
    _clean_stale(root, clean_stale_after_s)

    # Two specs may resolve to the same scene (same key): run it once.
    by_key: dict[str, list[RunSpec]] = {}
    for spec, key in todo:
        by_key.setdefault(key, []).append(spec)

    def done(key: str, info: dict[str, Any] | None, err: str | None) -> None:
        for spec in by_key[key]:
            if err is None and info is not None:
                records[spec] = RunRecord(
                    spec, key, Path(info["path"]), float(info["seconds"]), bool(info["cached"]),
                    None, runner.load,
                )
            else:
                records[spec] = RunRecord(spec, key, None, 0.0, False, err)

    bar = tqdm(total=len(by_key), desc="DEM runs", unit="run", disable=not progress, file=sys.stderr)
    try:
        if not use_dask:
            for key, group in by_key.items():
                bar.set_postfix_str(group[0].label()[:40])
                try:
                    info = execute_one(group[0], key, str(root), runner)
                    done(key, info, None)
                except Exception as exc:
                    done(key, None, _error_text(exc))
                bar.update()
        else:
            _sweep_dask(by_key, runner, root, scheduler, n_workers, done, bar)
    finally:
        bar.close()
    return {s: records[s] for s in unique}


def _sweep_dask(
    by_key: dict[str, list[RunSpec]],
    runner: Runner,
    root: Path,
    scheduler: str | None,
    n_workers: int,
    done: Callable[[str, dict[str, Any] | None, str | None], None],
    bar: Any,
) -> None:
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise RuntimeError(
            "the sweep runs on dask.distributed, which is not installed: "
            "pip install 'rockboost[sweep]', or pass --no-dask to run in this process"
        ) from None

    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(
            n_workers=n_workers, threads_per_worker=1, processes=True,
            dashboard_address=None, silence_logs=40,
        )
        client = Client(cluster)
    try:
        futures = {}
        for key, group in by_key.items():
            fut = client.submit(execute_one, group[0], key, str(root), runner, key=f"run-{key}", pure=False)
            futures[fut] = key
        for fut in as_completed(futures):
            key = futures[fut]
            try:
                done(key, fut.result(), None)
            except Exception as exc:
                done(key, None, _error_text(exc))
            bar.update()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# --------------------------------------------------------------------------------------------
# The DEM runner (dem.load_scene / dem.run / Result.save / dem.load_result)
# --------------------------------------------------------------------------------------------
DEM_API = ("load_scene", "run", "load_result")


def dem_available() -> str | None:
    """``None`` when the ``dem`` engine API is importable, else why not.

    Checks ``dem.load_scene``, ``dem.run`` and ``dem.load_result``.

    Examples
    --------
    >>> dem_available() is None or dem_available().startswith("dem")
    True
    """
    try:
        import dem
    except Exception as exc:  # pragma: no cover - dem is part of the distribution
        return f"dem does not import: {type(exc).__name__}: {exc}"
    missing = [n for n in DEM_API if not callable(getattr(dem, n, None))]
    if missing:
        return f"dem engine not available (dem lacks {', '.join(missing)})"
    return None


def dem_code_version() -> str:
    """Version of the DEM code: package version plus a hash of every ``dem/**/*.py`` and scene file.

    Examples
    --------
    >>> dem_code_version().startswith("rockboost-")
    True
    """
    from importlib import metadata

    try:
        version = metadata.version("rockboost")
    except metadata.PackageNotFoundError:  # pragma: no cover
        version = "unknown"
    h = hashlib.sha256()
    try:
        import dem

        root = Path(dem.__file__).parent
        for p in sorted(root.rglob("*")):
            if p.is_file() and p.suffix in {".py", ".toml", ".csv", ".txt"} and "__pycache__" not in p.parts:
                h.update(str(p.relative_to(root)).encode())
                h.update(p.read_bytes())
    except Exception as exc:  # pragma: no cover
        h.update(repr(exc).encode())
    return f"rockboost-{version}-dem-{h.hexdigest()[:12]}"


def _dem_scene_hash(scene: str, overrides: Mapping[str, Any]) -> str:
    import dem

    return str(dem.load_scene(scene, **dict(overrides)).content_hash())


def _dem_run(scene: str, overrides: Mapping[str, Any]) -> Any:
    import dem

    return dem.run(dem.load_scene(scene, **dict(overrides)), progress=False)


def _dem_save(result: Any, directory: Path) -> None:
    result.save(directory / f"{RESULT_STEM}.npz")


def _dem_load(directory: Path) -> Any:
    import dem

    files = sorted(p for p in directory.iterdir() if p.name.startswith(RESULT_STEM))
    if len(files) != 1:
        raise RuntimeError(f"cache entry {directory} holds {len(files)} result files, expected 1")
    return dem.load_result(files[0])


def dem_runner() -> Runner:
    """The real runner: ``dem.run(dem.load_scene(scene, **overrides), progress=False)``.

    The cache key uses ``Scene.content_hash()`` and :func:`dem_code_version`; results are
    saved with ``Result.save`` and read with ``dem.load_result``.

    Examples
    --------
    >>> dem_runner().name
    'dem'
    """
    return Runner(
        run=_dem_run,
        scene_hash=_dem_scene_hash,
        code_version=dem_code_version(),
        save=_dem_save,
        load=_dem_load,
        name="dem",
    )
