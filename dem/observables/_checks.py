"""Checks of the array arguments of the observables (private to :mod:`dem.observables`).

Each check raises ``ValueError`` with one line naming the argument, the bad value and the
valid range, so that bad input never reaches the measures as NaN.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike


def vector(name: str, value: ArrayLike, n: int | None = None, dtype: Any = float) -> np.ndarray:
    """1-D array named ``name``, optionally of length ``n``; ``ValueError`` naming it."""
    a = np.asarray(value, dtype=dtype)
    if a.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array; got shape {a.shape}")
    if n is not None and a.size != n:
        raise ValueError(f"{name} must have length {n} (one per entry); got {a.size}")
    return a


def finite(name: str, a: np.ndarray, *, lower: float | None = None, strict: bool = False,
            units: str = "") -> np.ndarray:
    """Check that ``a`` is finite (and ``>= lower`` / ``> lower``); name the first bad value."""
    ok = np.isfinite(a)
    what = "finite"
    if lower is not None:
        ok &= (a > lower) if strict else (a >= lower)
        what += f" and {'>' if strict else '>='} {lower:g}"
    if not ok.all():
        k = int(np.flatnonzero(~np.asarray(ok).ravel())[0])
        unit = f" ({units})" if units else ""
        raise ValueError(f"{name} must be {what}{unit}; got {a.ravel()[k]!r} at index {k}")
    return a


def bonds(bond_i: ArrayLike, bond_j: ArrayLike, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The bond list as two int64 arrays; ``ValueError`` for bad shapes, indices, self-bonds."""
    bi = np.asarray(bond_i)
    bj = np.asarray(bond_j)
    for name, b in (("bond_i", bi), ("bond_j", bj)):
        if b.ndim != 1:
            raise ValueError(f"{name} must be a 1-D array; got shape {b.shape}")
        if b.size and not np.issubdtype(b.dtype, np.integer):
            if not np.all(np.asarray(b, dtype=float) == np.round(np.asarray(b, dtype=float))):
                raise ValueError(f"{name} must hold integer particle indices")
    if bi.size != bj.size:
        raise ValueError(f"bond_j must have the length of bond_i ({bi.size}); got {bj.size}")
    bi = bi.astype(np.int64)
    bj = bj.astype(np.int64)
    for name, b in (("bond_i", bi), ("bond_j", bj)):
        bad = (b < 0) | (b >= n)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ValueError(f"{name} must index particles 0..{n - 1}; got {int(b[k])} at bond {k}")
    if np.any(bi == bj):
        k = int(np.flatnonzero(bi == bj)[0])
        raise ValueError(f"bond_j must differ from bond_i (no self-bonds); bond {k} joins "
                         f"particle {int(bi[k])} to itself")
    return bi, bj


def positive(name: str, value: float, units: str) -> float:
    """``value`` as a float; ``ValueError`` naming it unless finite and > 0."""
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be finite and > 0 ({units}); got {value!r}")
    return v


def scalar_or_array(a: np.ndarray) -> float | np.ndarray:
    """A 0-d result as a Python float, any other as the array."""
    a = np.asarray(a)
    return float(a) if a.ndim == 0 else a
