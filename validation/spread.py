"""Spreads of DEM numbers over seeds, and whether a difference between two ensembles is resolved.

A DEM number that is compared with a paper, or between configurations, is given as the mean
and the sample standard deviation (``ddof = 1``) of its values over an ensemble of runs that
differ only in their seed (packing and perturbation): :func:`spread`.  Runs that give no
value (NaN: e.g. no separation event within the run) are counted, not dropped silently:
``n`` of ``total``.  A difference between two ensembles is *resolved* when its magnitude
exceeds the combined spread ``sqrt(sd_a² + sd_b²)`` (:func:`difference`); otherwise it is
reported as "not resolved".

Examples
--------
>>> s = spread([1.0, 2.0, 3.0, float("nan")])
>>> s.text(3, "m/s")
'2 ± 1 m/s (n = 3/4)'
>>> difference(spread([10.0, 11.0, 12.0]), s).text(3)
'9 ± 1.41 (resolved)'
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from validation.core import fmt

__all__ = ["Difference", "Spread", "difference", "spread"]


@dataclass(frozen=True)
class Spread:
    """Mean and sample standard deviation of an ensemble's finite values.

    Attributes
    ----------
    mean : float
        Mean of the finite values (NaN when there is none).
    sd : float
        Sample standard deviation (``ddof = 1``; NaN with fewer than 2 values).
    n : int
        Number of finite values.
    total : int
        Number of runs (finite or not).
    """

    mean: float
    sd: float
    n: int
    total: int

    def text(self, digits: int = 3, unit: str = "") -> str:
        """``"mean ± sd unit (n = n/total)"`` with ``digits`` significant digits.

        Examples
        --------
        >>> Spread(1572.4, 115.2, 3, 3).text(4, "m/s")
        '1572 ± 115.2 m/s (n = 3/3)'
        >>> Spread(float("nan"), float("nan"), 0, 3).text()
        'none (n = 0/3)'
        """
        if self.n == 0:
            return f"none (n = 0/{self.total})"
        u = f" {unit}" if unit and unit != "-" else ""
        sd = fmt(self.sd, digits) if math.isfinite(self.sd) else "—"
        return f"{fmt(self.mean, digits)} ± {sd}{u} (n = {self.n}/{self.total})"


@dataclass(frozen=True)
class Difference:
    """``a.mean − b.mean`` with the combined spread ``sqrt(sd_a² + sd_b²)``.

    Attributes
    ----------
    value : float
        The difference of the means.
    spread : float
        The combined spread (NaN when either ensemble has fewer than 2 values).
    resolved : bool
        ``|value| > spread`` (False when the spread is NaN).
    """

    value: float
    spread: float
    resolved: bool

    def text(self, digits: int = 3, unit: str = "") -> str:
        """``"value ± spread unit (resolved | not resolved)"``.

        Examples
        --------
        >>> Difference(0.01, 0.05, False).text(2)
        '0.01 ± 0.05 (not resolved)'
        """
        u = f" {unit}" if unit and unit != "-" else ""
        word = "resolved" if self.resolved else "not resolved"
        return f"{fmt(self.value, digits)} ± {fmt(self.spread, digits)}{u} ({word})"


def spread(values: Iterable[float]) -> Spread:
    """The :class:`Spread` of ``values`` (NaN values are counted in ``total`` only).

    Parameters
    ----------
    values : iterable of float
        One value per run of the ensemble (NaN: the run gave none).

    Returns
    -------
    Spread

    Raises
    ------
    ValueError
        If ``values`` is empty or holds an infinite value.

    Examples
    --------
    >>> spread([0.5, 0.7, 0.6]).sd
    0.09999999999999998
    >>> spread([])
    Traceback (most recent call last):
    ...
    ValueError: spread: values is empty; give one value per run (NaN for a run without one)
    """
    v = np.asarray([float(x) for x in values], dtype=float)
    if v.size == 0:
        raise ValueError("spread: values is empty; give one value per run (NaN for a run "
                         "without one)")
    if np.any(np.isinf(v)):
        raise ValueError(f"spread: values must be finite or NaN; got {v.tolist()}")
    ok = v[np.isfinite(v)]
    mean = float(np.mean(ok)) if ok.size else math.nan
    sd = float(np.std(ok, ddof=1)) if ok.size > 1 else math.nan
    return Spread(mean=mean, sd=sd, n=int(ok.size), total=int(v.size))


def difference(a: Spread, b: Spread) -> Difference:
    """``a − b`` with the combined spread; resolved when it exceeds that spread.

    Parameters
    ----------
    a, b : Spread
        Two ensembles (e.g. two joint configurations over the same seeds).

    Returns
    -------
    Difference

    Examples
    --------
    >>> d = difference(Spread(0.69, 0.10, 3, 3), Spread(0.64, 0.09, 3, 3))
    >>> round(d.value, 3), round(d.spread, 3), d.resolved
    (0.05, 0.135, False)
    """
    value = a.mean - b.mean
    comb = math.hypot(a.sd, b.sd) if math.isfinite(a.sd) and math.isfinite(b.sd) else math.nan
    return Difference(value=value, spread=comb,
                      resolved=bool(math.isfinite(comb) and math.isfinite(value)
                                    and abs(value) > comb))
