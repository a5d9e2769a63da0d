"""The on-disk kernel cache: one generated module per source text, compiled once.

The generated source is written to a file under the kernel cache directory (default
``~/.cache/rockboost/kernels``, override with ``ROCKBOOST_KERNEL_CACHE``) named by the
hash of its text, imported as a module and compiled by Numba with ``cache=True``: a
second run of a scene with the same effects neither regenerates nor recompiles.

The cache heals itself: before a kernel module is imported, Numba's cache files of it
(``__pycache__/<module>.*.nbi|nbc``) are read back (:func:`verify_numba_cache`); a damaged
one (a truncated or garbled pickle) is moved aside to ``<cache>/damaged/`` with a warning
naming it, and the kernel is compiled again.  A cache directory that cannot be written
is replaced, with one warning, by a temporary directory of this process (the kernels are
then compiled in each process).
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import os
import pickle
import re
import shutil
import sys
import tempfile
import uuid
import warnings
from pathlib import Path
from typing import Any

from dem.kernel.generate import generate_source
from dem.kernel.layout import KernelLayout

#: the kernel modules imported in this process, by module name
_LOADED: dict[str, Any] = {}
_IMPORT = re.compile(r"^from (dem[.\w]*) import ", re.M)


#: the stand-in for an unwritable cache directory, by the directory it stands in for
_FALLBACK: dict[str, Path] = {}


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".probe-{os.getpid()}-{uuid.uuid4().hex[:8]}"
        probe.write_bytes(b"")
        probe.unlink()
        (path / "__pycache__").mkdir(exist_ok=True)
        return os.access(path / "__pycache__", os.W_OK)
    except OSError:
        return False


def cache_dir() -> Path:
    """The directory of the generated kernel files (created if missing).

    When it cannot be written, a temporary directory of this process stands in for it
    (one warning per process): the kernels are then compiled afresh in each process.

    Examples
    --------
    >>> cache_dir().is_dir()
    True
    """
    root = os.environ.get("ROCKBOOST_KERNEL_CACHE")
    path = Path(root) if root else Path.home() / ".cache" / "rockboost" / "kernels"
    key = str(path)
    if key in _FALLBACK:
        return _FALLBACK[key]
    if _writable(path):
        return path
    tmp = Path(tempfile.mkdtemp(prefix="rockboost-kernels-"))
    _FALLBACK[key] = tmp
    warnings.warn(f"kernel cache {path} is not writable: compiling into {tmp} for this "
                  "process (set ROCKBOOST_KERNEL_CACHE to a writable folder to keep kernels)",
                  RuntimeWarning, stacklevel=2)
    return tmp


def _pickles_intact(data: bytes, count: int) -> None:
    """Walk the opcodes of ``count`` consecutive pickles filling ``data`` (Numba's index
    file holds its version and its table, a data file one pickle) without building any
    object (which would import the kernel module itself); raise when they are cut short,
    garbled or followed by stray bytes."""
    import io
    import pickletools

    fh = io.BytesIO(data)
    for _ in range(count):
        for _op in pickletools.genops(fh):
            pass
    if fh.tell() != len(data):
        raise pickle.UnpicklingError(f"{len(data) - fh.tell()} stray bytes after the pickle")


def verify_numba_cache(module_path: Path) -> list[Path]:
    """Read back Numba's cache files of the kernel module at ``module_path``; move the
    damaged ones (and the rest of that function's entries) aside to ``damaged/`` with a
    warning naming them, so that Numba compiles the kernel again.  Returns what was moved.

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp()); (d / "__pycache__").mkdir()
    >>> _ = (d / "__pycache__" / "k.advance-1.py311.1.nbc").write_bytes(b"\\x80\\x04trunc")
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     moved = verify_numba_cache(d / "k.py")
    >>> [p.parent.name for p in moved], "damaged" in str(w[0].message)
    (['damaged'], True)
    """
    cache = module_path.parent / "__pycache__"
    if not cache.is_dir():
        return []
    stem = module_path.stem
    bad: dict[str, str] = {}
    for f in sorted(cache.glob(f"{stem}.*.nb[ic]")):
        try:
            _pickles_intact(f.read_bytes(), 2 if f.suffix == ".nbi" else 1)
        except Exception as exc:  # a damaged pickle raises many kinds of errors
            func = f.name[len(stem) + 1:].split(".", 1)[0]  # e.g. "advance-109"
            bad.setdefault(func, f"{f.name}: {type(exc).__name__}: {exc}")
    moved: list[Path] = []
    if not bad:
        return moved
    aside = module_path.parent / "damaged"
    aside.mkdir(exist_ok=True)
    for func, why in bad.items():
        for f in sorted(cache.glob(f"{stem}.{func}.*")):
            target = aside / f"{f.name}.{uuid.uuid4().hex[:8]}"
            try:
                shutil.move(str(f), target)
                moved.append(target)
            except OSError:
                try:
                    f.unlink()
                except OSError:
                    continue
        warnings.warn(f"kernel cache file {cache / why.split(':', 1)[0]} is damaged "
                      f"({why.split(': ', 1)[1]}); moved aside to {aside}, compiling the "
                      "kernel again", RuntimeWarning, stacklevel=3)
    return moved


@functools.cache
def _module_hash(mod: str) -> str:
    """Hash of a module's source file, read once per process (the imported module, which
    the kernel uses, does not change while the process runs)."""
    spec = importlib.util.find_spec(mod)
    origin = spec.origin if spec is not None else None
    text = Path(origin).read_bytes() if origin else b""
    return hashlib.sha256(text).hexdigest()[:16]


def dependency_stamp(src: str) -> str:
    """A trailing comment with the hashes of the rockboost modules the kernel imports.

    Numba's cache checks only the kernel file itself, not the ``@njit`` functions it
    calls from other modules (``dem.neighbours`` ...): with their source in the kernel's
    text (and so in its file name), a change there compiles a new kernel instead of
    loading one linked against the old functions.

    Examples
    --------
    >>> print(dependency_stamp("import numpy as np\\n").strip())
    # source of the imported modules (see dem.kernel.cache.dependency_stamp):
    """
    parts = [f"# {mod} {_module_hash(mod)}\n" for mod in sorted(set(_IMPORT.findall(src)))]
    return ("\n# source of the imported modules (see dem.kernel.cache.dependency_stamp):\n"
            + "".join(parts))


def build_kernel(effects: list[Any], scene: Any) -> tuple[Any, KernelLayout, str]:
    """Generate (or reuse) the kernel module for ``effects``.

    Returns the imported module (with ``advance``, ``compute_forces``,
    ``elastic_energy``), its layout and the path of the generated source.

    Examples
    --------
    >>> import dem
    >>> scene = dem.load_scene("free_fall")
    >>> mod, layout, path = build_kernel(scene.effect_list(), scene)
    >>> hasattr(mod, "advance"), "friction" in open(path).read()
    (True, False)
    """
    src, lay = generate_source(effects, scene)
    src += dependency_stamp(src)
    digest = hashlib.sha256(src.encode()).hexdigest()[:16]
    modname = f"rockboost_kernel_{digest}"
    path = cache_dir() / f"{modname}.py"
    if modname in _LOADED:
        # the file it was imported from (the cache directory may have changed since)
        return _LOADED[modname], lay, str(_LOADED[modname].__file__)
    try:
        current = path.read_text() if path.exists() else None
    except (OSError, UnicodeDecodeError):
        current = None
    if current != src:
        tmp = path.with_suffix(f".tmp{os.getpid()}-{uuid.uuid4().hex[:8]}")
        tmp.write_text(src)
        os.replace(tmp, path)
    verify_numba_cache(path)
    spec = importlib.util.spec_from_file_location(modname, path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[modname] = mod
    spec.loader.exec_module(mod)
    _LOADED[modname] = mod
    return mod, lay, str(path)
