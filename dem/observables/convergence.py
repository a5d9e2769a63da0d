"""Resolution series: an observable at several disk sizes, extrapolated to zero disk size.

Pure functions of arrays (no DEM run): give the disk size ``h`` of each resolution (any
length unit, e.g. the mean radius in m or the radius factor; the extrapolated value does
not depend on the unit) and the observable's values there, one per seed (packing).

**Model.**  ``q(h) = q0 + C h^p`` (:func:`fit_power_law`):

* per size, the seeds give a mean, a spread (sample standard deviation) and a standard
  error of the mean, ``sem = std / √n`` (:func:`size_stats`);
* with three sizes and ``p`` free the fit passes through the three means: Richardson
  extrapolation with the fitted order (for sizes in a constant ratio ``r``,
  ``p = ln[(q₃ − q₂)/(q₂ − q₁)] / ln r``); with more sizes it is a least-squares fit; when the
  means have standard errors it is weighted by ``1/sem²`` (χ² fit).  ``p`` is searched
  within ``p_bounds`` (default [0.25, 8]); a fit whose order ends at a bound says so
  (:attr:`PowerFit.p_at_bound`: the values do not converge like a power of ``h`` there);
* the **statistical uncertainty** of ``q0`` propagates the seed spread: a parametric
  bootstrap draws each size's mean from a normal law with its standard error, refits (same
  model) and takes half the central 68.3 % range of the refitted ``q0`` (a robust standard
  uncertainty; the central 95 % range is reported too); when a weighted fit with degrees
  of freedom left fits worse than its standard errors allow (χ²/dof > 1) this is multiplied
  by the Birge ratio ``√(χ²/dof)`` (the lack of fit counts as noise);
* the **model uncertainty** is ``|q0(p fitted) − q0(p = p_ref)|`` with ``p_ref = 1`` by
  default (the order of the convergence is not known beforehand; a first-order fit is the
  alternative model);
* the **combined uncertainty** is ``√(u_stat² + u_model²)`` (:func:`extrapolate`).

Examples
--------
>>> h = np.array([1.0, 0.5, 0.25])
>>> fit = fit_power_law(h, 2.0 + 3.0 * h**1.5)
>>> round(fit.q0, 9), round(fit.p, 6), round(fit.c, 6)
(2.0, 1.5, 3.0)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import minimize_scalar

__all__ = ["Extrapolation", "PowerFit", "SizeStats", "extrapolate", "fit_power_law",
           "size_stats"]

#: default search range of the fitted order p
P_BOUNDS = (0.25, 8.0)
_GRID = 481  # points of the log-spaced search grid over p_bounds


@dataclass(frozen=True)
class SizeStats:
    """The seeds at each disk size: mean, spread and standard error of the mean.

    Attributes
    ----------
    h : ndarray
        Disk size of each resolution (the caller's length unit).
    mean, std, sem : ndarray
        Mean over the seeds, sample standard deviation (ddof = 1; 0 for one seed) and
        standard error ``std / √n`` (units of the observable).
    n : ndarray
        Seeds per size.
    """

    h: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    sem: np.ndarray
    n: np.ndarray


def _sizes(h: ArrayLike, min_sizes: int) -> np.ndarray:
    h = np.asarray(h, dtype=float)
    if h.ndim != 1 or h.size < min_sizes:
        raise ValueError(f"h = {h.tolist()!r}: need at least {min_sizes} disk sizes")
    if not np.all(np.isfinite(h)) or np.any(h <= 0):
        raise ValueError(f"h = {h.tolist()!r}: disk sizes must be finite and > 0")
    if np.unique(h).size != h.size:
        raise ValueError(f"h = {h.tolist()!r}: disk sizes must be distinct")
    return h


def size_stats(h: ArrayLike, values: Sequence[ArrayLike] | np.ndarray) -> SizeStats:
    """Mean, spread and standard error of the seeds at each disk size.

    Parameters
    ----------
    h : array_like, shape (n_sizes,)
        Disk sizes (> 0, distinct).
    values : sequence of array_like
        ``values[i]``: the observable for each seed at size ``h[i]`` (finite; sizes may have
        different seed counts).

    Examples
    --------
    >>> s = size_stats([2.0, 1.0], [[1.0, 2.0, 3.0], [4.0]])
    >>> s.mean.tolist(), s.std.tolist(), s.n.tolist()
    ([2.0, 4.0], [1.0, 0.0], [3, 1])
    """
    h = _sizes(h, 1)
    rows = [np.atleast_1d(np.asarray(v, dtype=float)).ravel() for v in values]
    if len(rows) != h.size:
        raise ValueError(f"values has {len(rows)} rows for {h.size} disk sizes")
    for i, v in enumerate(rows):
        if v.size == 0 or not np.all(np.isfinite(v)):
            raise ValueError(f"values[{i}] = {v.tolist()!r}: need at least one finite value "
                             f"at h = {h[i]:g}")
    n = np.array([v.size for v in rows])
    mean = np.array([v.mean() for v in rows])
    std = np.array([v.std(ddof=1) if v.size > 1 else 0.0 for v in rows])
    return SizeStats(h=h, mean=mean, std=std, sem=std / np.sqrt(n), n=n)


@dataclass(frozen=True)
class PowerFit:
    """A fit ``q(h) = q0 + c h^p``.

    Attributes
    ----------
    q0 : float
        The value extrapolated to zero disk size (units of the observable).
    c : float
        Coefficient (observable units per h unit to the power p).
    p : float
        Order of convergence (fitted, or as given when :attr:`p_fixed`).
    p_fixed : bool
    chi2 : float
        Weighted sum of squared residuals ``Σ w_i r_i²`` (χ² when weighted by 1/sem²).
    dof : int
        Sizes minus fitted parameters.
    p_at_bound : bool
        The fitted order ended at a bound of the search range (not determined by the data).
    """

    q0: float
    c: float
    p: float
    p_fixed: bool
    chi2: float
    dof: int
    p_at_bound: bool = False

    def __call__(self, h: ArrayLike) -> np.ndarray:
        """The fitted value at disk size ``h``."""
        return self.q0 + self.c * np.asarray(h, dtype=float) ** self.p


def _weights(sigma: ArrayLike | None, n: int) -> np.ndarray:
    """Fit weights 1/σ² (σ = 0 takes the smallest positive σ; no σ: equal weights)."""
    if sigma is None:
        return np.ones(n)
    s = np.broadcast_to(np.asarray(sigma, dtype=float), (n,))
    if not np.all(np.isfinite(s)) or np.any(s < 0):
        raise ValueError(f"sigma = {s.tolist()!r}: standard errors must be finite and >= 0")
    if not np.any(s > 0):
        return np.ones(n)
    s = np.where(s > 0, s, s[s > 0].min())
    return 1.0 / s**2


def _linear(x: np.ndarray, q: np.ndarray, sw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weighted least squares of ``q ≈ a + b x`` for stacks: ``x`` (..., n), ``q`` (n, B).

    Returns the coefficients (..., 2, B) and the weighted residual sums (..., B).
    """
    a = np.stack([np.broadcast_to(sw, x.shape), sw * x], axis=-1)  # (..., n, 2)
    coef = np.linalg.pinv(a) @ (sw[:, None] * q)  # (..., 2, B)
    res = sw[:, None] * q - a @ coef
    return coef, np.sum(res**2, axis=-2)


def fit_power_law(h: ArrayLike, q: ArrayLike, sigma: ArrayLike | None = None,
                  p: float | None = None, p_bounds: tuple[float, float] = P_BOUNDS) -> PowerFit:
    """Fit ``q(h) = q0 + c h^p`` (weighted least squares; ``p`` fitted unless given).

    Parameters
    ----------
    h : array_like, shape (n,)
        Disk sizes (> 0, distinct); at least 3 with ``p`` free, 2 with ``p`` given.
    q : array_like, shape (n,)
        The observable at each size (e.g. the seed means).
    sigma : array_like, optional
        Standard errors of ``q`` (weights 1/σ²); equal weights when omitted.
    p : float, optional
        A fixed order (> 0); fitted within ``p_bounds`` when omitted.
    p_bounds : (float, float)
        Search range of the fitted order, ``0 < lo < hi``.

    Returns
    -------
    PowerFit

    Examples
    --------
    Three sizes, order fitted (Richardson): exact on exact data

    >>> h = np.array([0.9, 0.6, 0.4])
    >>> fit = fit_power_law(h, 0.5 - 0.2 * h)
    >>> round(fit.q0, 9), round(fit.p, 6), fit.dof
    (0.5, 1.0, 0)

    A fixed first-order fit of the same data

    >>> round(fit_power_law(h, 0.5 - 0.2 * h, p=1.0).q0, 12)
    0.5
    """
    need = 2 if p is not None else 3
    h = _sizes(h, need)
    q = np.asarray(q, dtype=float)
    if q.shape != h.shape or not np.all(np.isfinite(q)):
        raise ValueError(f"q = {q.tolist()!r}: need one finite value per disk size "
                         f"({h.size})")
    lo, hi = p_bounds
    if not (0 < lo < hi < np.inf):
        raise ValueError(f"p_bounds = {p_bounds!r}: need 0 < lo < hi < inf")
    sw = np.sqrt(_weights(sigma, h.size))
    hmax = float(h.max())
    u = h / hmax  # in (0, 1]: well-conditioned columns for any p in range
    qq = q[:, None]

    def chi2(pp: float) -> float:
        return float(_linear(u**pp, qq, sw)[1][0])

    at_bound = False
    if p is not None:
        if not (np.isfinite(p) and p > 0):
            raise ValueError(f"p = {p!r}: a fixed order must be finite and > 0")
        pp = float(p)
    else:
        lp = np.linspace(np.log(lo), np.log(hi), _GRID)
        grid = np.exp(lp)
        _, c2 = _linear(u[None, :] ** grid[:, None], qq, sw)
        k = int(np.argmin(c2[:, 0]))
        if k in (0, _GRID - 1):
            pp, at_bound = float(grid[k]), True
        else:
            best = minimize_scalar(lambda x: chi2(float(np.exp(x))),
                                   bounds=(lp[k - 1], lp[k + 1]), method="bounded",
                                   options={"xatol": 1e-12})
            pp = float(np.exp(best.x))
    coef, c2 = _linear(u**pp, qq, sw)
    q0, b = float(coef[0, 0]), float(coef[1, 0])
    return PowerFit(q0=q0, c=b / hmax**pp, p=pp, p_fixed=p is not None, chi2=float(c2[0]),
                    dof=h.size - (2 if p is not None else 3), p_at_bound=at_bound)


def _bootstrap_q0(h: np.ndarray, draws: np.ndarray, sw: np.ndarray, p: float | None,
                  p_bounds: tuple[float, float]) -> np.ndarray:
    """q0 refitted for each column of ``draws`` (n, B), vectorised over the replicates."""
    u = h / h.max()
    if p is not None:
        coef, _ = _linear(u**p, draws, sw)
        return coef[0]
    lp = np.linspace(np.log(p_bounds[0]), np.log(p_bounds[1]), _GRID)
    x = u[None, :] ** np.exp(lp)[:, None]  # (G, n)
    basis, _ = np.linalg.qr(np.stack([np.broadcast_to(sw, x.shape), sw * x], axis=-1))
    b = sw[:, None] * draws  # (n, B); residual = |b|² − |projection on the basis|²
    c2 = np.sum(b**2, axis=0) - np.sum((np.swapaxes(basis, -1, -2) @ b) ** 2, axis=-2)
    k = np.clip(np.argmin(c2, axis=0), 1, _GRID - 2)
    cols = np.arange(draws.shape[1])
    y0, y1, y2 = c2[k - 1, cols], c2[k, cols], c2[k + 1, cols]
    den = y0 - 2 * y1 + y2
    step = lp[1] - lp[0]
    shift = np.where(den > 0, 0.5 * (y0 - y2) / np.where(den > 0, den, 1.0), 0.0)
    best = lp[k] + np.clip(shift, -1.0, 1.0) * step  # parabolic vertex in log p
    x = u[None, :] ** np.exp(best)[:, None]  # (B, n)
    a = np.stack([np.broadcast_to(sw, x.shape), sw * x], axis=-1)  # (B, n, 2)
    coef = np.linalg.pinv(a) @ (sw[:, None] * draws).T[:, :, None]  # (B, 2, 1)
    return coef[:, 0, 0]


@dataclass(frozen=True)
class Extrapolation:
    """An observable extrapolated to zero disk size, with its uncertainty.

    Attributes
    ----------
    sizes : SizeStats
        Per-size mean, spread and standard error of the seeds.
    fit : PowerFit
        The fit of the per-size means (order fitted, or as given).
    reference_fit : PowerFit
        The fit with the order fixed at ``p_ref`` (the alternative model).
    u_stat : float
        Statistical standard uncertainty of ``q0`` from the seed spread (bootstrap, half the
        central 68.3 % range, times :attr:`birge`; 0 without seed spread).
    interval95 : (float, float)
        Central 95 % range of the bootstrap ``q0`` (``(q0, q0)`` without seed spread).
    u_model : float
        ``|fit.q0 − reference_fit.q0|``.
    n_boot : int
        Bootstrap replicates.
    birge : float
        ``max(1, √(χ²/dof))`` of a weighted fit with ``dof > 0``, else 1.
    """

    sizes: SizeStats
    fit: PowerFit
    reference_fit: PowerFit
    u_stat: float
    interval95: tuple[float, float]
    u_model: float
    n_boot: int
    birge: float = 1.0

    @property
    def q0(self) -> float:
        """The extrapolated value (units of the observable)."""
        return self.fit.q0

    @property
    def uncertainty(self) -> float:
        """Combined standard uncertainty ``√(u_stat² + u_model²)``."""
        return float(np.hypot(self.u_stat, self.u_model))

    def summary(self, name: str = "q", digits: int = 4) -> str:
        """One line: ``q0 ± u (stat, model), order p``.

        Examples
        --------
        >>> e = extrapolate([1.0, 0.5, 0.25], [[3.0], [2.25], [2.0625]])  # 2 + h², one seed
        >>> e.summary("boost")
        'boost(h -> 0) = 2 +- 0.3125 (stat 0, model 0.3125); fitted order p = 2; p = 1 fit: 1.688'
        """
        g = f".{digits}g"
        order = f"order p = {self.fit.p:{g}}" if self.fit.p_fixed else \
            f"fitted order p = {self.fit.p:{g}}" + (" (at a bound)" if self.fit.p_at_bound else "")
        return (f"{name}(h -> 0) = {self.q0:{g}} +- {self.uncertainty:{g}} (stat "
                f"{self.u_stat:{g}}, model {self.u_model:{g}}); {order}; "
                f"p = {self.reference_fit.p:g} fit: {self.reference_fit.q0:{g}}")


def extrapolate(h: ArrayLike, values: Sequence[ArrayLike] | np.ndarray, p: float | None = None,
                p_ref: float = 1.0, n_boot: int = 4000, seed: int = 0,
                p_bounds: tuple[float, float] = P_BOUNDS) -> Extrapolation:
    """Extrapolate an observable to zero disk size from seeds at several sizes.

    Parameters
    ----------
    h : array_like, shape (n_sizes,)
        Disk sizes (> 0, distinct; ≥ 3 with ``p`` free).
    values : sequence of array_like
        ``values[i]``: the observable for each seed at ``h[i]``.
    p : float, optional
        Fix the order instead of fitting it.
    p_ref : float
        Order of the alternative model for the model uncertainty (default 1).
    n_boot : int
        Parametric bootstrap replicates (≥ 100).
    seed : int
        Seed of the bootstrap's random numbers (the result is reproducible).
    p_bounds : (float, float)
        Search range of the fitted order.

    Returns
    -------
    Extrapolation
        ``q0``, ``u_stat``, ``u_model``, ``uncertainty`` and the fits (see the module
        docstring for the model).

    Examples
    --------
    Three sizes × three seeds of ``q = 1 + 0.5 h² + noise``:

    >>> rng = np.random.default_rng(1)
    >>> h = np.array([1.0, 0.7, 0.5])
    >>> vals = [1 + 0.5 * x**2 + 0.01 * rng.standard_normal(3) for x in h]
    >>> e = extrapolate(h, vals)
    >>> abs(e.q0 - 1.0) < 2 * e.uncertainty, e.u_stat > 0
    (True, True)
    """
    stats = size_stats(h, values)
    _sizes(stats.h, 2 if p is not None else 3)
    if not (isinstance(n_boot, int | np.integer) and n_boot >= 100):
        raise ValueError(f"n_boot = {n_boot!r}: need an integer >= 100")
    if not (np.isfinite(p_ref) and p_ref > 0):
        raise ValueError(f"p_ref = {p_ref!r}: the reference order must be finite and > 0")
    noisy = bool(np.any(stats.sem > 0))
    sigma = stats.sem if noisy else None
    fit = fit_power_law(stats.h, stats.mean, sigma, p=p, p_bounds=p_bounds)
    ref_fit = fit_power_law(stats.h, stats.mean, sigma, p=p_ref, p_bounds=p_bounds)
    if noisy:
        rng = np.random.default_rng(seed)
        draws = stats.mean[:, None] + stats.sem[:, None] * rng.standard_normal(
            (stats.h.size, n_boot))
        sw = np.sqrt(_weights(sigma, stats.h.size))
        q0s = _bootstrap_q0(stats.h, draws, sw, p, p_bounds)
        birge = max(1.0, float(np.sqrt(fit.chi2 / fit.dof))) if fit.dof > 0 else 1.0
        lo68, hi68, lo95, hi95 = np.percentile(q0s, [15.865, 84.135, 2.5, 97.5])
        u_stat, interval = 0.5 * float(hi68 - lo68) * birge, (float(lo95), float(hi95))
    else:
        birge, u_stat, interval = 1.0, 0.0, (fit.q0, fit.q0)
    return Extrapolation(sizes=stats, fit=fit, reference_fit=ref_fit, u_stat=u_stat,
                         interval95=interval, u_model=abs(fit.q0 - ref_fit.q0), n_boot=n_boot,
                         birge=birge)
