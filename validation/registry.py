"""Discovery of the validation cases: every module of :mod:`validation.cases` with a ``CASES`` list.

A case module that fails to import does not vanish: it becomes a case whose single row has
verdict ``"error"`` and the import error as reason (expected to agree, so the job fails).

Examples
--------
>>> names = [c.name for c in all_cases()]
>>> "multipaper_closedforms_analytic" in names and len(names) == len(set(names))
True
"""

from __future__ import annotations

import fnmatch
import importlib
import pkgutil
from collections.abc import Iterable, Sequence

from validation.core import Case, Outcome

__all__ = ["all_cases", "select"]


def _import_error_case(modname: str, exc: BaseException) -> Case:
    msg = f"case module validation.cases.{modname} failed to import: {type(exc).__name__}: {exc}"

    def evaluate(results: object, tier: str) -> list[Outcome]:
        raise RuntimeError(msg)

    return Case(
        name=modname,
        claim=f"(module validation.cases.{modname})",
        compares="analytic vs paper",
        evaluate=evaluate,
        expected_to_agree=True,
    )


def all_cases(package: str = "validation.cases") -> list[Case]:
    """All cases of ``package``, in module order then declaration order.

    Parameters
    ----------
    package : str
        Package whose modules define ``CASES: list[Case]``.

    Returns
    -------
    list of Case

    Raises
    ------
    ValueError
        If two cases share a name.

    Examples
    --------
    >>> all(isinstance(c, Case) for c in all_cases())
    True
    """
    pkg = importlib.import_module(package)
    cases: list[Case] = []
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        try:
            mod = importlib.import_module(f"{package}.{info.name}")
            cases.extend(getattr(mod, "CASES", []))
        except Exception as exc:
            cases.append(_import_error_case(info.name, exc))
    names = [c.name for c in cases]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"duplicate case names: {dup}")
    return cases


def select(cases: Sequence[Case], patterns: Iterable[str] | None, tier: str) -> list[Case]:
    """Cases matching any of ``patterns`` (exact names or shell globs), else all in ``tier``.

    A case named explicitly runs whatever its tier.

    Raises
    ------
    KeyError
        If a pattern matches no case; the message lists the valid names.

    Examples
    --------
    >>> cs = all_cases()
    >>> [c.name for c in select(cs, ["multipaper_closedforms_analytic"], "fast")]
    ['multipaper_closedforms_analytic']
    >>> select(cs, ["nope"], "fast")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    KeyError: "unknown case 'nope'; valid names: ..."
    """
    pats = list(patterns or [])
    if not pats:
        return [c for c in cases if c.in_tier(tier)]
    out: list[Case] = []
    for p in pats:
        hits = [c for c in cases if c.name == p or fnmatch.fnmatchcase(c.name, p)]
        if not hits:
            valid = ", ".join(c.name for c in cases)
            raise KeyError(f"unknown case {p!r}; valid names: {valid}")
        out.extend(c for c in hits if c not in out)
    return out
