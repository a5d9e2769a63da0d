"""The on-disk kernel cache: one generated module per source text, compiled once.

The generated source is written to a file under the kernel cache directory (default
``~/.cache/rockboost/kernels``, override with ``ROCKBOOST_KERNEL_CACHE``) named by the
hash of its text, imported as a module and compiled by Numba with ``cache=True``: a
second run of a scene with the same effects neither regenerates nor recompiles.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import os
import re
import sys
from pathlib import Path
from typing import Any

from dem.kernel.generate import generate_source
from dem.kernel.layout import KernelLayout

#: the kernel modules imported in this process, by module name
_LOADED: dict[str, Any] = {}
_IMPORT = re.compile(r"^from (dem[.\w]*) import ", re.M)


def cache_dir() -> Path:
    """The directory of the generated kernel files (created if missing).

    Examples
    --------
    >>> cache_dir().is_dir()
    True
    """
    root = os.environ.get("ROCKBOOST_KERNEL_CACHE")
    path = Path(root) if root else Path.home() / ".cache" / "rockboost" / "kernels"
    path.mkdir(parents=True, exist_ok=True)
    return path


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
    if not path.exists() or path.read_text() != src:
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(src)
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(modname, path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[modname] = mod
    spec.loader.exec_module(mod)
    _LOADED[modname] = mod
    return mod, lay, str(path)
