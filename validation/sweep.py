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
  ``dem`` sources that make a run, :func:`dem_code_version`; the analysis, file formats and
  command lines are left out) — so a rerun skips finished runs;
* each run is written by the worker into a temporary directory inside ``cache_dir`` which is
  then renamed atomically to ``cache_dir/<key>/``: an interrupted sweep loses only the runs in
  flight (their temporary directories are removed on the next sweep: those of processes of
  this host that are gone, and any older than ``clean_stale_after_s``);
* a cached entry is verified before it is trusted (:attr:`Runner.verify`; for the DEM: its
  ``meta.json`` and the CRCs of its ``result.npz``): a damaged one is moved aside to
  ``cache_dir/.bad-<key>-<uuid>/`` with a warning naming it, and run again;
* a run that raises is recorded as failed (:attr:`RunRecord.error`) and not cached; the other
  runs go on.  Progress is shown with tqdm over ``as_completed``.

What a run *is* is injectable (:class:`Runner`): tests use a fake cheap runner and a fake
scene hash, and the DEM's runner is :func:`dem_runner`.

Cache layout::

    cache_dir/<key>/meta.json     spec, key, seconds, runner, versions, finished_at
    cache_dir/<key>/result...     written by Runner.save (pickle by default)
    cache_dir/.tmp-<key>-<pid>@<host>-<uuid>/  a run in flight (removed when stale)
    cache_dir/.bad-<key>-<uuid>/  a damaged entry, moved aside (kept for inspection)
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import json
import os
import pickle
import shutil
import socket
import sys
import time
import traceback
import uuid
import warnings
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from validation.core import RunSpec

__all__ = [
    "Runner",
    "RunRecord",
    "cache_key",
    "check_scheduler",
    "dem_available",
    "dem_code_version",
    "dem_analysis_sources",
    "ANALYSIS_ONLY",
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
    verify : callable, optional
        ``verify(directory)`` raises when a cached entry is damaged; default: ``load`` it.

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
    verify: Callable[[Path], None] | None = None

    def check_entry(self, directory: Path) -> None:
        """Raise when the cache entry ``directory`` is damaged (:attr:`verify`, else a
        full :attr:`load`); its ``meta.json`` must be readable JSON.

        Examples
        --------
        >>> import tempfile
        >>> r = Runner(run=lambda s, o: 1, scene_hash=lambda s, o: s, code_version="t")
        >>> d = Path(tempfile.mkdtemp())
        >>> r.check_entry(d)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        FileNotFoundError: [Errno 2] No such file or directory: '...meta.json'
        """
        json.loads((directory / "meta.json").read_text())
        if self.verify is not None:
            self.verify(directory)
        else:
            self.load(directory)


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
            try:
                self._payload = loader(self.path)  # type: ignore[arg-type]
            except Exception as exc:
                raise RuntimeError(f"run {self.spec.label()}: cache entry {self.path} is "
                                   f"damaged ({type(exc).__name__}: {exc}); delete it and "
                                   "rerun") from None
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
    tmp = root / f".tmp-{key}-{os.getpid()}@{socket.gethostname()}-{uuid.uuid4().hex[:8]}"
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


def _owner_gone(name: str) -> bool:
    """True when the temporary directory ``name`` (``.tmp-<key>-<pid>@<host>-<uuid>``) was
    made by a process of this host that no longer runs."""
    try:
        owner = name[len(".tmp-"):].split("-", 1)[1].rsplit("-", 1)[0]
        pid_text, host = owner.split("@", 1)
        pid = int(pid_text)
    except (IndexError, ValueError):
        return False  # another layout: only its age counts
    if host != socket.gethostname():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except OSError:
        return False
    return False


def _clean_stale(root: Path, max_age_s: float = 0.0) -> int:
    """Remove temporary directories of runs that were in flight when a sweep died: those
    whose process (on this host) is gone, and those older than ``max_age_s``.

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp()); (d / ".tmp-k-999999999@nohost-ab").mkdir()
    >>> _clean_stale(d, 0.0), sorted(d.iterdir())
    (1, [])
    """
    n = 0
    if not root.is_dir():
        return 0
    now = time.time()
    for p in root.glob(".tmp-*"):
        with contextlib.suppress(OSError):
            if _owner_gone(p.name) or now - p.stat().st_mtime >= max_age_s:
                shutil.rmtree(p, ignore_errors=True)
                n += 1
    return n


def _healthy_entry(final: Path, runner: Runner) -> bool:
    """True when the cache entry ``final`` passes :meth:`Runner.check_entry`; a damaged
    one is moved aside to ``.bad-<key>-<uuid>`` with a warning naming it."""
    try:
        runner.check_entry(final)
        return True
    except Exception as exc:
        aside = final.with_name(f".bad-{final.name}-{uuid.uuid4().hex[:8]}")
        try:
            os.rename(final, aside)
            where = f"moved aside to {aside}"
        except OSError as err:
            where = f"could not be moved aside ({err.strerror}); recomputed all the same"
        warnings.warn(f"cache entry {final} is damaged ({type(exc).__name__}: "
                      f"{' '.join(str(exc).split())}); {where}; running it again",
                      RuntimeWarning, stacklevel=3)
        return False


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
    on_done: Callable[[RunRecord], None] | None = None,
    on_plan: Callable[[list[RunSpec], int], None] | None = None,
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
    on_done : callable, optional
        ``on_done(record)`` after each executed run finishes (or fails), e.g. a progress
        line (:class:`validation.progress.Progress`).
    on_plan : callable, optional
        ``on_plan(specs_to_run, n_cached)`` once, before any run starts.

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
        if final.is_dir() and _healthy_entry(final, runner):
            records[spec] = RunRecord(
                spec, key, final, float(_read_meta(final).get("seconds", 0.0)), True, None, runner.load
            )
        else:
            todo.append((spec, key))
    _clean_stale(root, clean_stale_after_s)
    if on_plan is not None:
        on_plan([spec for spec, _ in todo], len(records))
    if not todo:
        return {s: records[s] for s in unique}
    root.mkdir(parents=True, exist_ok=True)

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
        if on_done is not None:
            on_done(records[by_key[key][0]])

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
        check_scheduler(scheduler)
        client = Client(scheduler, timeout="10s")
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


#: files of ``dem/`` that read or write runs but cannot change a run's numbers (analysis,
#: file formats, the LAMMPS export, command lines, the cost estimate): left out of
#: :func:`dem_code_version`, so editing them keeps the cached runs; the analysis parts are in
#: :func:`dem_analysis_sources` instead, whose hash versions cached observables
ANALYSIS_ONLY = ("observables/", "formats/", "lammps/", "cli.py", "cli_args.py",
                 "cli_errors.py", "cost.py", "__main__.py")


def _dem_root() -> Path:
    import dem

    return Path(dem.__file__).parent


def _dem_files(root: Path) -> list[Path]:
    return [p for p in sorted(root.rglob("*"))
            if p.is_file() and p.suffix in {".py", ".toml", ".csv", ".txt"}
            and "__pycache__" not in p.parts]


def _analysis_only(rel: str) -> bool:
    return any(rel.startswith(a) if a.endswith("/") else rel == a for a in ANALYSIS_ONLY)


def dem_code_version(root: str | os.PathLike[str] | None = None) -> str:
    """Version of the DEM code that makes a run: the package version plus a hash of every
    ``dem/**/*.py`` and scene file except :data:`ANALYSIS_ONLY`.

    Parameters
    ----------
    root : path, optional
        The ``dem`` package folder (default: the imported one).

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
        base = Path(root) if root is not None else _dem_root()
        for p in _dem_files(base):
            rel = p.relative_to(base).as_posix()
            if not _analysis_only(rel):
                h.update(rel.encode())
                h.update(p.read_bytes())
    except Exception as exc:  # pragma: no cover
        h.update(repr(exc).encode())
    return f"rockboost-{version}-dem-{h.hexdigest()[:12]}"


def dem_analysis_sources(root: str | os.PathLike[str] | None = None) -> list[Path]:
    """The ``dem`` files that measure a finished run: ``observe.py`` (:class:`dem.Result`)
    and ``observables/``; a change there re-derives cached observables
    (:func:`validation.study.analysis_version`) without making the runs again.

    Examples
    --------
    >>> any(p.name == "separation.py" for p in dem_analysis_sources())
    True
    """
    base = Path(root) if root is not None else _dem_root()
    return [p for p in _dem_files(base) if p.suffix == ".py"
            and (p.relative_to(base).as_posix().startswith("observables/")
                 or p.relative_to(base).as_posix() == "observe.py")]


def _dem_scene_hash(scene: str, overrides: Mapping[str, Any]) -> str:
    import dem

    return str(dem.load_scene(scene, **dict(overrides)).content_hash())


def _dem_run(scene: str, overrides: Mapping[str, Any]) -> Any:
    import dem

    return dem.run(dem.load_scene(scene, **dict(overrides)), progress=False)


def _dem_save(result: Any, directory: Path) -> None:
    result.save(directory / f"{RESULT_STEM}.npz")


def _dem_verify(directory: Path) -> None:
    """Check a cached DEM run without loading it: one ``result*`` file, a zip whose
    members' CRCs hold, with the result's metadata."""
    import zipfile

    files = sorted(p for p in directory.iterdir() if p.name.startswith(RESULT_STEM))
    if len(files) != 1:
        raise RuntimeError(f"cache entry {directory} holds {len(files)} result files, expected 1")
    with zipfile.ZipFile(files[0]) as zf:
        bad = zf.testzip()
        if bad is not None:
            raise zipfile.BadZipFile(f"{files[0]}: member {bad} fails its CRC")
        if "meta_json.npy" not in zf.namelist():
            raise zipfile.BadZipFile(f"{files[0]}: no meta_json (not a saved result)")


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
        verify=_dem_verify,
    )


def check_scheduler(address: str, timeout_s: float = 5.0) -> str:
    """Check that a dask scheduler answers at ``address`` (``tcp://host:port``) within
    ``timeout_s``; raise :class:`ValueError` naming it otherwise.

    Examples
    --------
    >>> check_scheduler("tcp://127.0.0.1:1", 0.5)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: --scheduler tcp://127.0.0.1:1 is not reachable within 0.5 s (...); start the scheduler or leave --scheduler out
    """
    text = address.split("://", 1)[-1]
    host, _, port = text.rpartition(":")
    try:
        port_n = int(port)
    except ValueError:
        raise ValueError(f"--scheduler {address}: expected tcp://HOST:PORT") from None
    try:
        with socket.create_connection((host.strip("[]") or "127.0.0.1", port_n),
                                      timeout=timeout_s):
            pass
    except OSError as err:
        why = err.strerror or type(err).__name__
        raise ValueError(f"--scheduler {address} is not reachable within {timeout_s:g} s "
                         f"({why}); start the scheduler or leave --scheduler out") from None
    return address
