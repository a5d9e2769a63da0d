"""Symbolic vs numeric: the sympy derivations of :mod:`boost.symbolic` against the numeric code.

Each expression is lambdified and evaluated at random points (seeded) and compared with the
numeric function of :mod:`boost`.  Tolerance: relative 1e-11 — both sides evaluate the same
closed form in double precision, so only rounding (a few 1e-16 per operation, amplified by
mild cancellation) may differ.  The power-law moment is also checked exactly at s = 0, where the
sympy result is its logarithmic branch and the numeric code has no branch at all.

An expression that :mod:`boost.symbolic` does not provide (yet) is an *error* row naming it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import sympy as sp

import boost
from validation.core import Case, Outcome, fmt, rng

NAME = "deblasio2015_formulas_symbolic"
RTOL = 1e-11
POINTS = {"fast": 200, "full": 5000}

Sampler = Callable[[np.random.Generator, int], dict[str, np.ndarray]]


def _sym(name: str) -> Callable[[], sp.Expr]:
    def get() -> sp.Expr:
        fn = getattr(boost.symbolic, name, None)
        if fn is None:
            raise AttributeError(f"boost.symbolic has no {name}() yet")
        return fn()

    return get


def _moment_points(g: np.random.Generator, k: int) -> dict[str, np.ndarray]:
    c = 10 ** g.uniform(-3, 1, k)
    return {"n": g.choice([0.0, 1.0, 2.0], k), "K": g.uniform(0.1, 10, k), "alpha": g.uniform(-0.5, 2.5, k),
            "A": g.uniform(0.5, 30, k), "gamma": g.uniform(0.0, 0.5, k), "c": c, "C": c * 10 ** g.uniform(0.5, 6, k)}


def _moment_numeric(p: Mapping[str, np.ndarray]) -> np.ndarray:
    return np.asarray(boost.powerlaw_moment(p["n"], p["K"], p["alpha"], p["A"], p["gamma"], p["c"], p["C"]))


def _k_points(g: np.random.Generator, k: int) -> dict[str, np.ndarray]:
    beta = np.deg2rad(g.uniform(30, 85, k))
    U, M = g.uniform(1, 40, k), g.uniform(1e3, 1e7, k)
    f = 0.5 * M * U**2 * np.tan(beta) ** 2 * g.uniform(0.0, 0.9, k)  # above the critical angle
    return {"beta": beta, "U": U, "M": M, "M_2": M * g.uniform(0.01, 1.0, k), "f": f}


def _k_numeric(p: Mapping[str, np.ndarray]) -> np.ndarray:
    r = boost.two_clast(np.rad2deg(p["beta"]), p["U"], p["M"], p["M_2"], p["f"], 0.5)
    return np.asarray(r.K)


def _runout_points(g: np.random.Generator, k: int) -> dict[str, np.ndarray]:
    return {"F": g.uniform(-0.9, 5.0, k)}


def _runout_numeric(p: Mapping[str, np.ndarray]) -> np.ndarray:
    return np.asarray(boost.runout_increase(p["F"]))


#: (label, sympy expression getter, sampler of named inputs, numeric counterpart)
CHECKS: tuple[tuple[str, Callable[[], sp.Expr], Sampler, Callable[[Mapping[str, np.ndarray]], np.ndarray]], ...] = (
    ("power-law moment I_n (SI 11-13) vs boost.powerlaw_moment", _sym("powerlaw_moment_piecewise"),
     _moment_points, _moment_numeric),
    ("two-clast K (SI 5) vs boost.two_clast().K", _sym("two_clast_K_expr"), _k_points, _k_numeric),
    ("Delta R/R (SI 16) vs boost.runout_increase", _sym("runout_increase_expr"), _runout_points, _runout_numeric),
)


def spot_check(expr: sp.Expr, points: Mapping[str, np.ndarray], numeric: np.ndarray) -> float:
    """Max relative difference between ``expr`` lambdified at ``points`` and ``numeric``.

    Examples
    --------
    >>> x = sp.Symbol("x")
    >>> spot_check(x**2 + 1, {"x": np.array([1.0, 2.0])}, np.array([2.0, 5.0]))
    0.0
    """
    syms = sorted(expr.free_symbols, key=lambda s: s.name)
    missing = [s.name for s in syms if s.name not in points]
    if missing:
        raise KeyError(f"spot_check: no sample values for symbols {missing} of {expr}")
    f = sp.lambdify(syms, expr, modules="numpy")
    with np.errstate(all="ignore"):  # Piecewise -> numpy.select evaluates every branch
        sym_vals = np.asarray(f(*[points[s.name] for s in syms]), dtype=float)
    num = np.asarray(numeric, dtype=float)
    return float(np.max(np.abs(sym_vals - num) / np.maximum(np.abs(num), np.finfo(float).tiny)))


def evaluate(results: Mapping[Any, Any], tier: str) -> list[Outcome]:
    """Spot-check each expression at random points, plus the moment at s = 0 exactly.

    Examples
    --------
    >>> all(o.verdict == "agrees" for o in evaluate({}, "fast"))
    True
    """
    rows = []
    k = POINTS[tier]
    for label, get, sample, numeric in CHECKS:
        try:
            expr = get()
            pts = sample(rng(f"{NAME}:{label}"), k)
            err = spot_check(expr, pts, numeric(pts))
            ok = err <= RTOL
            rows.append(Outcome(NAME, label, err, 0.0, "-", "agrees" if ok else "disagrees",
                                f"max rel difference over {k} random points {'<=' if ok else '>'} {RTOL:g} "
                                "(same closed form, double precision: rounding only)"))
        except Exception as exc:
            rows.append(Outcome(NAME, label, None, 0.0, "-", "error", f"{type(exc).__name__}: {exc}"))
    # exactly at s = 1 - alpha - n gamma = 0: the logarithmic branch
    try:
        expr = boost.symbolic.powerlaw_moment_piecewise()
        p = {"n": np.array([1.0]), "K": np.array([2.0]), "alpha": np.array([0.5]), "A": np.array([3.0]),
             "gamma": np.array([0.5]), "c": np.array([1.0]), "C": np.array([1e18])}
        err = spot_check(expr, p, _moment_numeric(p))
        ok = err <= RTOL
        rows.append(Outcome(NAME, "I_1 at s = 0 exactly, C/c = 1e18 (log branch)", err, 0.0, "-",
                            "agrees" if ok else "disagrees",
                            f"rel difference {fmt(err, 2)} {'<=' if ok else '>'} {RTOL:g}; exact value "
                            f"K A ln(C/c) = {fmt(2.0 * 3.0 * math.log(1e18), 8)}"))
    except Exception as exc:
        rows.append(Outcome(NAME, "I_1 at s = 0 exactly", None, 0.0, "-", "error", f"{type(exc).__name__}: {exc}"))
    return rows


CASES = [
    Case(
        name=NAME,
        claim="The numeric closed forms equal the sympy derivations of boost.symbolic to rounding.",
        compares="symbolic vs numeric",
        evaluate=evaluate,
        expected_to_agree=True,
        source="internal",
        citation="sympy derivations of boost.symbolic vs the numeric functions of boost (our code "
        "on both sides)",
    )
]
