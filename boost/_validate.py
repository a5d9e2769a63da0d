"""Input validation shared by the numeric modules of :mod:`boost` (private).

Every public function of :mod:`boost` validates its inputs with these helpers, so that a
bad input fails early with a :class:`ValueError` whose message names the parameter, the
offending value and the valid range, e.g.::

    slope_deg must be in [0, 90] (deg); got 95.0 (at index 1)

The helpers accept scalars and array-likes and return float ndarrays (0-d for scalars),
ready for broadcasting.  NaN is always rejected; infinities are rejected unless the range
explicitly includes them (``hi=math.inf`` with ``hi_open=False``).

Examples
--------
>>> from boost._validate import check_range
>>> check_range("restitution", 0.5, 0.0, 1.0)
array(0.5)
>>> check_range("restitution", [0.2, 1.5], 0.0, 1.0)
Traceback (most recent call last):
...
ValueError: restitution must be in [0, 1]; got 1.5 (at index 1)
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["as_float_array", "check_range", "check_nonnegative", "check_choice", "scalar_or_array",
           "check_where", "finite_array", "finite_result", "plain"]


def _fmt_bound(x: float) -> str:
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:g}"


def _fmt_range(lo: float, hi: float, lo_open: bool, hi_open: bool) -> str:
    left = "(" if lo_open or math.isinf(lo) else "["
    right = ")" if hi_open or math.isinf(hi) else "]"
    return f"{left}{_fmt_bound(lo)}, {_fmt_bound(hi)}{right}"


def _where(arr: NDArray[np.float64], bad: NDArray[np.bool_]) -> tuple[float, str]:
    """First offending value and a location suffix for the message."""
    if arr.ndim == 0:
        return float(arr), ""
    idx = np.unravel_index(int(np.argmax(bad)), arr.shape)
    loc = idx[0] if len(idx) == 1 else tuple(int(i) for i in idx)
    return float(arr[idx]), f" (at index {loc})"


def as_float_array(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """Convert ``value`` to a float64 ndarray, rejecting non-numeric input and NaN.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : array_like
        Scalar or array of real numbers.

    Returns
    -------
    numpy.ndarray
        ``float64`` array (0-d for a scalar).

    Raises
    ------
    ValueError
        If ``value`` is not convertible to real floats, or contains NaN.

    Examples
    --------
    >>> as_float_array("ejection_speed", [1, 2])
    array([1., 2.])
    """
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real number or array of real numbers; "
                         f"got {value!r}") from exc
    nan = np.isnan(arr)
    if nan.any():
        _, loc = _where(arr, nan)
        raise ValueError(f"{name} must not be NaN; got nan{loc}")
    return arr


def check_range(
    name: str,
    value: ArrayLike,
    lo: float,
    hi: float,
    lo_open: bool = False,
    hi_open: bool = False,
    units: str = "",
) -> NDArray[np.float64]:
    """Validate that every element of ``value`` lies in the interval from ``lo`` to ``hi``.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : array_like
        Scalar or array to check.
    lo, hi : float
        Interval bounds (may be ``-inf``/``inf``; infinite bounds are always open).
    lo_open, hi_open : bool, optional
        Whether the bound itself is excluded.
    units : str, optional
        Units shown next to the range in the message, e.g. ``"deg"``.

    Returns
    -------
    numpy.ndarray
        ``value`` as a ``float64`` array (0-d for a scalar).

    Raises
    ------
    ValueError
        ``"<name> must be in <range>; got <value>"`` for the first offending element,
        or a NaN message.

    Examples
    --------
    >>> check_range("slope_deg", [10, 80], 0.0, 90.0, units="deg")
    array([10., 80.])
    >>> check_range("ejection_speed", -1.0, 0.0, float("inf"))
    Traceback (most recent call last):
    ...
    ValueError: ejection_speed must be in [0, inf); got -1.0
    """
    arr = as_float_array(name, value)
    lo_bad = arr <= lo if lo_open or math.isinf(lo) else arr < lo
    hi_bad = arr >= hi if hi_open or math.isinf(hi) else arr > hi
    bad = lo_bad | hi_bad
    if bad.any():
        got, loc = _where(arr, bad)
        rng = _fmt_range(lo, hi, lo_open, hi_open)
        unit = f" ({units})" if units else ""
        raise ValueError(f"{name} must be in {rng}{unit}; got {got!r}{loc}")
    return np.asarray(arr + 0.0)   # -0.0 -> +0.0: a signed zero must not turn inf into -inf


def check_nonnegative(name: str, value: ArrayLike, units: str = "") -> NDArray[np.float64]:
    """Validate a finite, non-negative quantity (speeds, masses, lengths).

    Examples
    --------
    >>> check_nonnegative("fragment_mass", 2.0, units="kg")
    array(2.)
    """
    return check_range(name, value, 0.0, math.inf, units=units)


def check_choice(name: str, value: Any, choices: Iterable[str]) -> str:
    """Validate that ``value`` is one of ``choices`` (exact string match).

    Examples
    --------
    >>> check_choice("method", "quad", ("exact", "quad", "mc"))
    'quad'
    >>> check_choice("method", "simpson", ("exact", "quad", "mc"))
    Traceback (most recent call last):
    ...
    ValueError: method must be one of 'exact', 'quad', 'mc'; got 'simpson'
    """
    choices = tuple(choices)
    if not isinstance(value, str) or value not in choices:
        opts = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{name} must be one of {opts}; got {value!r}")
    return value


def scalar_or_array(x: NDArray[np.float64]) -> np.float64 | NDArray[np.float64]:
    """Return a NumPy scalar for a 0-d array, else the array itself.

    Examples
    --------
    >>> type(scalar_or_array(np.asarray(1.0))).__name__
    'float64'
    """
    return x[()] if x.ndim == 0 else x


def check_where(name: str, value: ArrayLike, ok: ArrayLike, valid: str) -> None:
    """Raise ``ValueError`` naming ``name``, the first value where ``ok`` is False and
    the valid range ``valid`` (text).

    Examples
    --------
    >>> check_where("mass", [1.0, -2.0], [True, False], "> 0 (kg)")
    Traceback (most recent call last):
    ...
    ValueError: mass must be > 0 (kg); got -2.0
    """
    ok_arr, val = np.broadcast_arrays(np.asarray(ok, dtype=bool), np.asarray(value, dtype=float))
    if not ok_arr.all():
        first = float(val[~ok_arr].ravel()[0])
        raise ValueError(f"{name} must be {valid}; got {first!r}")


def finite_array(name: str, x: ArrayLike) -> NDArray[np.float64]:
    """``x`` as a float array, refusing NaN and infinities with an error naming ``name``.

    Examples
    --------
    >>> finite_array("speed", [1, 2]).tolist()
    [1.0, 2.0]
    """
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real number or array of real numbers; "
                         f"got {x!r}") from exc
    check_where(name, a, np.isfinite(a), "finite")
    return np.asarray(a + 0.0)   # -0.0 -> +0.0 (see check_range)


def finite_result(what: str, value: ArrayLike, depends_on: str) -> NDArray[Any]:
    """Return ``value`` if it is finite everywhere, else raise a one-line ValueError.

    For results that overflow the float64 range (``|x| > 1.8e308``) although every input is
    valid: the message names the quantity and the parameters it grows with, instead of
    returning ``inf`` (or a NaN computed from it).  Callers compute ``value`` under
    ``np.errstate(over="ignore", ...)`` so that no RuntimeWarning precedes the error.

    Examples
    --------
    >>> finite_result("runout R", [1.0, 2.0], "horizontal_speed**2 / friction").tolist()
    [1.0, 2.0]
    >>> finite_result("runout R", float("inf"), "horizontal_speed**2 / friction")
    Traceback (most recent call last):
    ...
    ValueError: runout R overflows float64 (|R| > 1.8e308) for these inputs; it grows with horizontal_speed**2 / friction
    """
    arr = np.asarray(value)
    if not np.all(np.isfinite(arr)):
        symbol = what.split()[-1]
        raise ValueError(f"{what} overflows float64 (|{symbol}| > 1.8e308) for these inputs; "
                         f"it grows with {depends_on}")
    return arr


def plain(x: ArrayLike) -> float | bool | NDArray[Any]:
    """A 0-d result as a Python float (bool for booleans); arrays unchanged.

    Examples
    --------
    >>> plain(np.float64(2.0)), plain(np.array(True)), plain(np.zeros(2)).shape
    (2.0, True, (2,))
    """
    x = np.asarray(x)
    if x.ndim:
        return x
    return bool(x) if x.dtype == bool else float(x)
