"""Run outputs: the result file, JSON metadata, HDF5 trajectory, VTK series.

Every output records the scene table, its content hash, the seed and the versions
(``meta.json`` and inside each file).  HDF5 (H5MD layout) needs ``h5py``, VTK needs
``meshio`` and netCDF (``series.nc``) needs ``xarray`` (extra ``rockboost[io]``;
writers in :mod:`dem.formats`); asking for a format whose library is missing raises an
error naming the extra instead of silently writing nothing (:func:`check_formats`, called
before a run starts).

Every file is written atomically: into a temporary file of a name unique to the process
(:func:`atomic_path`) that then replaces the target, so a reader sees the old or the new
file, never a half-written one.  A run folder is locked while a run writes into it
(:class:`RunLock`): a second run into the same folder is refused with :class:`OutputError`,
and the temporary files a killed writer left there are removed when the lock is taken.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import re
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from dem.observe import Result, _jsonable

FORMATS = ("npz", "h5", "vtk", "nc")
#: the library each optional format needs
FORMAT_LIBRARY = {"h5": "h5py", "vtk": "meshio", "nc": "xarray"}
#: how to install the optional output libraries in a source checkout
INSTALL_IO = 'python -m pip install -e ".[io]"'
#: name of the lock file of a run folder
LOCK_NAME = ".lock"
#: the names :func:`atomic_path` gives its temporary files
_TMP_NAME = re.compile(r"^\..+\.\d+-[0-9a-f]{8}\.tmp(\.\w+)?$")


class OutputError(RuntimeError):
    """An output folder or file cannot be used: not writable, locked by another run,
    damaged.  The message names the file and what to do."""


def check_formats(formats: tuple[str, ...]) -> tuple[str, ...]:
    """Check output formats before a run: known, and their library installed.

    Examples
    --------
    >>> check_formats(("npz",))
    ('npz',)
    >>> check_formats(("bogus",))
    Traceback (most recent call last):
    ...
    ValueError: --format 'bogus' is not an output format; valid: npz, h5, vtk, nc
    """
    import importlib.util

    for f in formats:
        if f not in FORMATS:
            raise ValueError(f"--format {f!r} is not an output format; valid: {', '.join(FORMATS)}")
        lib = FORMAT_LIBRARY.get(f)
        if lib is not None and importlib.util.find_spec(lib) is None:
            raise OutputError(f"--format {f} needs {lib}, which is not installed: {INSTALL_IO} "
                              "(or pip install 'rockboost[io]')")
    return tuple(formats)


def check_out_dir(outdir: str | Path) -> Path:
    """Check (before any work) that ``outdir`` is, or can be made, a writable folder.

    Examples
    --------
    >>> import tempfile
    >>> check_out_dir(tempfile.mkdtemp()).is_dir()
    True
    """
    outdir = Path(outdir)
    if outdir.exists() and not outdir.is_dir():
        raise OutputError(f"--out {str(outdir)!r} is a file, not a folder: give a folder")
    try:
        outdir.mkdir(parents=True, exist_ok=True)
        probe = outdir / f".probe-{os.getpid()}-{uuid.uuid4().hex[:8]}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as err:
        raise OutputError(f"--out {str(outdir)!r} is not writable: {err.strerror or err}") from None
    return outdir


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path (same folder, same suffix, unique to this process and call) to
    write ``path`` through; it replaces ``path`` when the block ends without error, and
    is removed otherwise.

    Examples
    --------
    >>> import tempfile
    >>> target = Path(tempfile.mkdtemp()) / "a.txt"
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("x")
    >>> target.read_text(), sorted(p.name for p in target.parent.iterdir())
    ('x', ['a.txt'])
    """
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}-{uuid.uuid4().hex[:8]}.tmp{path.suffix}")
    try:
        yield tmp
        try:
            with open(tmp, "rb") as fh:
                os.fsync(fh.fileno())
        except OSError:  # pragma: no cover - a file system without fsync
            pass
        os.replace(tmp, path)
    except OSError as err:
        with contextlib.suppress(OSError):
            tmp.unlink()
        if err.errno == errno.ENOSPC:
            raise OutputError(f"{path}: no space left on the device; nothing of it was "
                              "written (free space, then resume)") from None
        raise OutputError(f"{path}: cannot write: {err.strerror or err}") from None
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (:func:`atomic_path`).

    Examples
    --------
    >>> import tempfile
    >>> write_text_atomic(Path(tempfile.mkdtemp()) / "m.json", "{}").read_text()
    '{}'
    """
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)


class RunLock:
    """An exclusive lock on a run folder (``fcntl.flock`` on ``outdir/.lock``), held while
    a run writes there; a second run into the folder raises :class:`OutputError`.

    Examples
    --------
    >>> import tempfile
    >>> d = tempfile.mkdtemp()
    >>> with RunLock(d):
    ...     try:
    ...         RunLock(d).acquire()
    ...     except OutputError as err:
    ...         print(str(err).split(":")[0] == d)
    True
    """

    def __init__(self, outdir: str | Path):
        self.outdir = Path(outdir)
        self._fh: Any = None

    def acquire(self) -> RunLock:
        """Take the lock or raise :class:`OutputError` naming the folder."""
        self.outdir.mkdir(parents=True, exist_ok=True)
        fh = open(self.outdir / LOCK_NAME, "a+")  # noqa: SIM115 - held until release
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            owner = fh.read().strip() or "another process"
            fh.close()
            raise OutputError(f"{self.outdir}: another run ({owner}) is writing into this "
                              "folder; wait for it or give another --out") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()}")
        fh.flush()
        self._fh = fh
        # the folder is ours: temporary files in it are those of a writer that was killed
        for p in self.outdir.iterdir():
            if _TMP_NAME.match(p.name):
                with contextlib.suppress(OSError):
                    p.unlink()
        return self

    def release(self) -> None:
        """Release the lock (the lock file stays)."""
        if self._fh is not None:
            with contextlib.suppress(OSError):
                fcntl.flock(self._fh.fileno(), fcntl.LOCK_UN)
            self._fh.close()
            self._fh = None

    def __enter__(self) -> RunLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


def write_outputs(result: Result, outdir: str | Path, formats: tuple[str, ...] = ("npz",)) -> None:
    """Write ``result`` into ``outdir`` in the given ``formats`` (subset of npz, h5, vtk,
    nc; the writers: :mod:`dem.formats`).

    Examples
    --------
    >>> import dem, tempfile, os
    >>> d = tempfile.mkdtemp()
    >>> write_outputs(dem.run(dem.load_scene("free_fall"), progress=False), d)
    >>> sorted(os.listdir(d))
    ['meta.json', 'result.npz', 'scene.json']
    """
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        raise ValueError(f"formats = {bad[0]!r} is not an output format; valid: {', '.join(FORMATS)}")
    write_text_atomic(outdir / "scene.json", json.dumps(result.scene, indent=2,
                                                        default=_jsonable))
    write_text_atomic(outdir / "meta.json", json.dumps(result.meta, indent=2, default=_jsonable))
    if "npz" in formats:
        with atomic_path(outdir / "result.npz") as tmp:
            result.save(tmp)
    if "h5" in formats:
        from dem.formats.h5md import write_h5md

        with atomic_path(outdir / "trajectory.h5") as tmp:
            write_h5md(result, tmp)
    if "vtk" in formats:
        from dem.formats.vtk import write_vtk_series

        write_vtk_series(result, outdir / "vtk", atomic=atomic_path)
    if "nc" in formats:
        from dem.formats.netcdf import write_netcdf

        with atomic_path(outdir / "series.nc") as tmp:
            write_netcdf(result, tmp)

