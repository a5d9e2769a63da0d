"""Where the code of a run came from: the package version and, when the package runs
from a git checkout, the commit and whether the tree had uncommitted changes.

Examples
--------
>>> info = provenance()
>>> isinstance(info["rockboost_version"], str)
True
"""

from __future__ import annotations

import functools
import subprocess
from pathlib import Path
from typing import Any

#: the folder of the ``dem`` package (its parent is the checkout's root in a clone)
PACKAGE_DIR = Path(__file__).resolve().parent.parent


def _git(args: list[str], cwd: Path) -> str | None:
    try:
        done = subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True,
                              timeout=10, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip() if done.returncode == 0 else None


def git_info(package_dir: str | Path = PACKAGE_DIR) -> dict[str, Any] | None:
    """``{"commit": sha, "dirty": bool}`` of the checkout holding ``package_dir``; None when
    the package is not inside a git work tree of its own (an installed wheel, no git).

    ``dirty`` is True when tracked files differ from the commit (untracked files do not
    count).  A work tree counts only when ``package_dir`` sits directly in its root (so a
    virtual environment inside some other repository is not taken for a checkout).  git
    is asked once per process: the code a process runs is the code it imported.

    Examples
    --------
    >>> import tempfile
    >>> git_info(tempfile.mkdtemp()) is None
    True
    """
    info = _git_info(str(Path(package_dir).resolve()))
    return dict(info) if info is not None else None


@functools.lru_cache(maxsize=8)
def _git_info(package_dir: str) -> dict[str, Any] | None:
    """:func:`git_info`, cached per folder."""
    pkg = Path(package_dir)
    top = _git(["rev-parse", "--show-toplevel"], pkg)
    if not top or Path(top).resolve() != pkg.parent:
        return None
    commit = _git(["rev-parse", "HEAD"], pkg)
    if not commit:
        return None
    status = _git(["status", "--porcelain", "--untracked-files=no"], pkg)
    return {"commit": commit, "dirty": bool(status)}


def package_version() -> str:
    """Version of the installed ``rockboost`` distribution ("unknown" when not installed).

    Examples
    --------
    >>> package_version() != ""
    True
    """
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("rockboost")
    except PackageNotFoundError:  # pragma: no cover - depends on the install
        return "unknown"


def provenance() -> dict[str, Any]:
    """What :func:`dem.run` records in ``meta``: ``rockboost_version`` and, from a
    checkout, ``git`` (:func:`git_info`).

    Examples
    --------
    >>> sorted(provenance())[-1]
    'rockboost_version'
    """
    out: dict[str, Any] = {}
    git = git_info()
    if git is not None:
        out["git"] = git
    out["rockboost_version"] = package_version()
    return out
