"""Arguments shared by the rockboost command lines: ``--set KEY=VALUE`` and ``--version``.

:mod:`dem.cli` and :mod:`dem.lammps.cli` both read scene overrides with :func:`parse_set`;
every command line (``python -m dem``, ``python -m validation``, ``python -m paper_figures``)
answers ``--version`` with :func:`add_version` (the text of :func:`boost.cli.version`, which
``python -m boost`` prints too).

Examples
--------
>>> parse_set(["slope_deg=70", "name=run a"])
{'slope_deg': 70, 'name': 'run a'}
"""

from __future__ import annotations

import argparse
import tomllib

from boost.cli import version
from dem.effects.base import SceneError

__all__ = ["SET_HELP", "add_set_option", "add_version", "parse_set"]

#: Help text of ``--set``.
SET_HELP = ("override (a scene shortcut such as slope_deg=70, or a key path such as "
            "effects__friction__mu=0.3)")


def parse_set(items: list[str]) -> dict[str, object]:
    """Scene overrides from ``--set KEY=VALUE`` items (VALUE in TOML syntax, else a string).

    Parameters
    ----------
    items : list of str
        ``KEY=VALUE`` strings; VALUE is read as a TOML value (``70``, ``0.3``, ``true``,
        ``[1, 2]``, ``"text"``); a VALUE that is not valid TOML is kept as the raw string.

    Returns
    -------
    dict
        ``{KEY: value}`` in the order given (a repeated KEY keeps the last value).

    Raises
    ------
    SceneError
        An item without ``=``.

    Examples
    --------
    >>> parse_set(["effects__friction__mu=0.3", "flags=[1, 2]"])
    {'effects__friction__mu': 0.3, 'flags': [1, 2]}
    >>> parse_set(["mu"])
    Traceback (most recent call last):
    ...
    dem.effects.base.SceneError: --set 'mu': expected KEY=VALUE (VALUE in TOML syntax)
    """
    out: dict[str, object] = {}
    for item in items:
        if "=" not in item:
            raise SceneError(f"--set {item!r}: expected KEY=VALUE (VALUE in TOML syntax)")
        key, val = item.split("=", 1)
        try:
            out[key.strip()] = tomllib.loads(f"v = {val}")["v"]
        except tomllib.TOMLDecodeError:
            out[key.strip()] = val
    return out


def add_set_option(parser: argparse.ArgumentParser) -> None:
    """Add the repeatable ``--set KEY=VALUE`` option (read it with :func:`parse_set`).

    Examples
    --------
    >>> p = argparse.ArgumentParser(); add_set_option(p)
    >>> parse_set(p.parse_args(["--set", "slope_deg=60"]).set)
    {'slope_deg': 60}
    """
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help=SET_HELP)


def add_version(parser: argparse.ArgumentParser) -> None:
    """Add ``--version``, which prints ``rockboost <version>`` (:func:`boost.cli.version`)
    and exits with status 0.

    Examples
    --------
    >>> p = argparse.ArgumentParser(); add_version(p)
    >>> p.parse_args(["--version"])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    SystemExit: 0
    """
    parser.add_argument("--version", action="version", version=version())
