"""Drop a module's Numba cache when a module compiled into it has changed.

Numba checks a cached function against its own source file only; a function that has
another module's ``@njit`` functions or constants compiled in (``dem.lists_parallel``
has :mod:`dem.neighbours`', :mod:`dem.terrain_geometry` the columns of
:mod:`dem.tables`) would go on running the old code after an edit or upgrade of that
module.  :func:`forget_stale` keeps a hash of those modules' source beside the cache and
flushes the cache when it differs.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from pathlib import Path
from types import ModuleType
from typing import Any


def source_stamp(modules: Iterable[ModuleType]) -> str:
    """A hash of the source files of ``modules``, in order.

    Examples
    --------
    >>> import dem.tables
    >>> len(source_stamp([dem.tables]))
    16
    """
    h = hashlib.sha256()
    for mod in modules:
        h.update(Path(str(mod.__file__)).read_bytes())
    return h.hexdigest()[:16]


def forget_stale(funcs: Iterable[Any], modules: Iterable[ModuleType], name: str) -> bool:
    """Flush the Numba cache of ``funcs`` unless the file ``name`` beside it holds the
    :func:`source_stamp` of ``modules``; then write it.  Returns True when it flushed.
    Without an on-disk cache (e.g. ``NUMBA_DISABLE_JIT``) or with an unwritable one it
    does nothing.

    Examples
    --------
    >>> import dem.tables
    >>> from dem.terrain_geometry import wall_contact
    >>> forget_stale([wall_contact], [dem.tables], "terrain_geometry.tables-stamp")
    False
    """
    stamp = source_stamp(modules)
    caches = [getattr(f, "_cache", None) for f in funcs]
    if not caches or any(not hasattr(c, "_cache_path") for c in caches):
        return False  # no on-disk cache: nothing can be stale
    mark = Path(caches[0]._cache_path) / name
    try:
        if mark.read_text() == stamp:
            return False
    except OSError:
        pass
    try:
        for c in caches:
            c.flush()
        mark.write_text(stamp)
    except OSError:
        return False  # an unwritable cache: Numba will not save there either
    return True
