"""Fragment size statistics (Zhao et al. 2017/2018, Tangjia 2020; docs/model.md#fragment-statistics).

* Weibull (Rosin-Rammler) cumulative **mass** fraction ``P(d) = 1 - exp(-(d/d_c)**nu)``;
* fractal number-size law ``N(>d) = C d**(-D)``;
* degree of fragmentation ``F_D = M / m_max``.

Fitting choices (ours)
----------------------
:func:`fit_weibull` estimates ``(d_c, nu)`` by default by **mass-weighted maximum likelihood**:
each fragment size is weighted by its mass, so that the weighted size distribution is the mass
fraction ``P(d)``.  The standard errors are the sandwich (robust) estimate for independent
fragments, which is honest also for the strongly unequal weights of mass weighting.  The two
options named in the brief were weighed and kept as ``method="lsq"`` (``curve_fit`` of ``P`` at
Hazen plotting positions): least squares on an empirical cumulative curve treats its strongly
correlated points as independent, so its ``pcov`` standard errors understate the sampling
uncertainty by a factor of order ``sqrt(n)``; its estimates are fine, its errors are not.  The
linearised fit of ``ln(-ln(1 - P))`` on ``ln d`` additionally over-weights the lower tail, and
only serves as the starting point.

:func:`fit_fractal` uses, as asked, a log-log least-squares fit of the empirical ``N(>=d)``
(``scipy.stats.linregress``); the same caveat applies to its ``stderr`` (it is the regression
error, smaller than the sampling error).  ``method="mle"`` gives the maximum-likelihood
(Hill) estimate for an untruncated power law above ``d_min = min(sizes)``,
``D = n / sum(ln(d_i/d_min))`` with the honest standard error ``D / sqrt(n)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from boost._validate import check_where as _check
from boost._validate import finite_result as _finite

__all__ = [
    "WeibullFit",
    "FractalFit",
    "fit_weibull",
    "fit_fractal",
    "fragmentation_degree",
    "weibull_mass_fraction",
]



def _sizes(sizes: ArrayLike, name: str = "sizes") -> np.ndarray:
    d = np.asarray(sizes, dtype=float)
    if d.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array; got shape {d.shape}")
    if d.size < 3:
        raise ValueError(f"{name} must hold at least 3 values; got {d.size}")
    _check(name, d, np.isfinite(d) & (d > 0), "finite and > 0 (m or dimensionless)")
    if np.ptp(d) == 0 or np.ptp(np.log(d)) == 0:   # the fits work on log sizes
        raise ValueError(f"{name} must not all be equal (also after taking logarithms); "
                         f"got {d[0]!r} for all")
    with np.errstate(over="ignore"):
        spread = d.max() / d.min()
    _check(f"max({name}) / min({name})", spread, np.isfinite(spread) & (spread < 1e300),
           "< 1e300")
    return d


@dataclass(frozen=True)
class WeibullFit:
    """Result of :func:`fit_weibull`.

    Attributes
    ----------
    d_c : float
        Characteristic size (units of ``sizes``): ``P(d_c) = 1 - 1/e``.
    nu : float
        Weibull (uniformity) exponent (dimensionless).
    d_c_stderr, nu_stderr : float
        Standard errors (see the module docstring for what they mean per method).
    r_squared : float
        Coefficient of determination of the fitted ``P`` against the empirical mass fraction at
        Hazen plotting positions.
    n : int
        Number of fragments.
    method : str
        ``"mle"`` or ``"lsq"``.
    """

    d_c: float
    nu: float
    d_c_stderr: float
    nu_stderr: float
    r_squared: float
    n: int
    method: str


@dataclass(frozen=True)
class FractalFit:
    """Result of :func:`fit_fractal`: ``N(>d) = C d**(-D)``.

    Attributes
    ----------
    D : float
        Fractal dimension (dimensionless).
    D_stderr : float
        Standard error of ``D`` (see the module docstring).
    C : float
        Prefactor (units of ``size**D``).
    r_squared : float
        ``r**2`` of the log-log fit of the empirical ``N(>=d)``.
    n : int
        Number of fragments.
    method : str
        ``"linregress"`` or ``"mle"``.
    """

    D: float
    D_stderr: float
    C: float
    r_squared: float
    n: int
    method: str


def weibull_mass_fraction(sizes: ArrayLike, d_c: float, nu: float) -> float | np.ndarray:
    """Rosin-Rammler cumulative mass fraction ``P(d) = 1 - exp(-(d/d_c)**nu)``.

    Parameters
    ----------
    sizes : array_like
        Fragment sizes ``d >= 0`` (any length unit, or dimensionless nominal size).
    d_c : float
        Characteristic size ``> 0`` (same unit).
    nu : float
        Exponent ``> 0`` (dimensionless).

    Returns
    -------
    float or ndarray
        ``P(d)`` (dimensionless).

    Examples
    --------
    >>> round(weibull_mass_fraction(2.0, 2.0, 1.5), 12)  # 1 - 1/e
    0.632120558829
    """
    d = np.asarray(sizes, dtype=float)
    _check("sizes", d, d >= 0, ">= 0")
    _check("d_c", d_c, np.isfinite(d_c) and d_c > 0, "> 0")
    _check("nu", nu, np.isfinite(nu) and nu > 0, "> 0")
    P = -np.expm1(-((d / d_c) ** nu))
    return float(P) if P.ndim == 0 else P


def _hazen(d: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sorted sizes and mid-step cumulative weight fractions (Hazen positions), in (0, 1)."""
    order = np.argsort(d, kind="stable")
    ds, ws = d[order], w[order] / w.sum()
    return ds, np.cumsum(ws) - 0.5 * ws


def _weibull_mle(d: np.ndarray, w: np.ndarray) -> tuple[float, float, np.ndarray]:
    """Weighted Weibull MLE (weights sum to 1) and its sandwich covariance of (d_c, nu)."""
    x = np.log(d) - np.sum(w * np.log(d))  # centred log sizes (scale invariance)
    xbar = np.sum(w * x)

    def score(nu: float) -> float:
        # d/dnu of the profile log-likelihood: 1/nu + <x> - <x z>/<z>, z = exp(nu x)
        z = np.exp(nu * (x - x.max()))
        return 1.0 / nu + xbar - np.sum(w * x * z) / np.sum(w * z)

    lo, hi = 1e-3, 1.0
    while score(hi) > 0:  # the profile score decreases in nu; bracket its root
        hi *= 2.0
        if hi > 1e6:
            raise ValueError("sizes: Weibull fit does not converge (sizes nearly all equal)")
    while score(lo) < 0:
        lo /= 2.0
        if lo < 1e-12:
            raise ValueError("sizes: Weibull fit does not converge")
    from scipy import optimize  # imported here: scipy costs ~0.5 s at `import boost`

    try:
        nu = optimize.brentq(score, lo, hi, xtol=1e-14, rtol=4 * np.finfo(float).eps)
    except ValueError as exc:  # a NaN score: degenerate weights
        raise ValueError(f"sizes: Weibull fit does not converge ({exc})") from None
    xm = x.max()
    log_dc_centred = xm + np.log(np.sum(w * np.exp(nu * (x - xm)))) / nu
    d_c = float(np.exp(log_dc_centred + np.sum(w * np.log(d))))

    # score and Hessian of ln p = ln nu - nu ln d_c + (nu - 1) ln d - (d/d_c)**nu
    t = np.log(d / d_c)
    z = np.exp(nu * t)
    psi = np.stack([(nu / d_c) * (z - 1.0), 1.0 / nu + t - z * t])  # (d_c, nu)
    h_cc = -(nu / d_c**2) * (z - 1.0 + nu * z)
    h_cn = (-1.0 + z + nu * z * t) / d_c
    h_nn = -1.0 / nu**2 - z * t * t
    H = np.array(
        [[np.sum(w * h_cc), np.sum(w * h_cn)], [np.sum(w * h_cn), np.sum(w * h_nn)]]
    )
    B = (psi * w**2) @ psi.T
    Hinv = np.linalg.inv(H)
    return d_c, float(nu), Hinv @ B @ Hinv


def fit_weibull(
    sizes: ArrayLike,
    masses: ArrayLike | None = None,
    *,
    dimension: int = 3,
    method: Literal["mle", "lsq"] = "mle",
) -> WeibullFit:
    """Fit the Rosin-Rammler cumulative mass fraction ``P(d) = 1 - exp(-(d/d_c)**nu)``.

    Parameters
    ----------
    sizes : array_like
        Fragment sizes ``d > 0``, one per fragment (e.g. nominal size ``(V_f/V_0)**(1/3)``).
    masses : array_like, optional
        Fragment masses ``> 0`` (kg), the weights of the mass fraction.  Default: ``d**dimension``
        (mass proportional to the nominal volume).  Pass ``np.ones(n)`` for a number fraction.
    dimension : int, optional
        ``D_E`` used when ``masses`` is None: 3 (3D, default) or 2 (2D).
    method : {"mle", "lsq"}, optional
        Mass-weighted maximum likelihood with sandwich standard errors (default), or
        ``scipy.optimize.curve_fit`` of ``P`` at Hazen positions (module docstring).

    Returns
    -------
    WeibullFit
        ``d_c`` (unit of ``sizes``), ``nu``, their standard errors, ``r_squared``, ``n``.

    Examples
    --------
    >>> import numpy as np
    >>> d = np.random.default_rng(1).weibull(1.5, 4000) * 2.0
    >>> fit = fit_weibull(d, masses=np.ones_like(d))
    >>> abs(fit.nu - 1.5) < 4 * fit.nu_stderr, abs(fit.d_c - 2.0) < 4 * fit.d_c_stderr
    (True, True)
    """
    d = _sizes(sizes)
    if masses is None:
        if dimension not in (2, 3):
            raise ValueError(f"dimension must be 2 or 3; got {dimension!r}")
        with np.errstate(under="ignore"):
            w = (d / d.max()) ** dimension     # scaled: no overflow of d**3, same weights
    else:
        w = np.asarray(masses, dtype=float)
        if w.shape != d.shape:
            raise ValueError(f"masses must have the shape of sizes {d.shape}; got {w.shape}")
        _check("masses", w, np.isfinite(w) & (w > 0), "finite and > 0 (kg)")
        w = w / w.max()
    w = w / w.sum()
    if method not in ("mle", "lsq"):
        raise ValueError(f"method must be 'mle' or 'lsq'; got {method!r}")
    import warnings

    from scipy.optimize import OptimizeWarning

    # degenerate samples (sizes spread over hundreds of decades, or nearly equal) end in a
    # non-finite estimate: refused below with one ValueError instead of warnings and inf/NaN
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", OptimizeWarning)
        fit = _fit_weibull(d, w, method)
    values = (fit.d_c, fit.nu, fit.d_c_stderr, fit.nu_stderr, fit.r_squared)
    if not all(np.isfinite(values)):
        raise ValueError("sizes must be spread so that the Weibull fit can resolve them; "
                         f"got a non-finite fit (d_c, nu, their errors, R^2) = {values}")
    return fit


def _fit_weibull(d: np.ndarray, w: np.ndarray, method: str) -> WeibullFit:
    """Body of :func:`fit_weibull` for validated sizes ``d`` and weights ``w`` (sum 1)."""
    ds, P = _hazen(d, w)

    if method == "mle":
        d_c, nu, cov = _weibull_mle(d, w)
        se_dc, se_nu = np.sqrt(np.diag(cov))
    else:
        from scipy import optimize, stats

        y = np.log(-np.log1p(-P))
        lin = stats.linregress(np.log(ds), y)
        nu0 = max(float(lin.slope), 1e-3)
        dc0 = float(np.exp(-lin.intercept / nu0))

        def model(x: np.ndarray, dc: float, nu_: float) -> np.ndarray:
            return -np.expm1(-((x / abs(dc)) ** abs(nu_)))

        try:
            popt, pcov = optimize.curve_fit(model, ds, P, p0=(dc0, nu0), maxfev=20000)
        except RuntimeError as exc:   # no convergence within maxfev
            raise ValueError(f"sizes: Weibull lsq fit does not converge ({exc})") from None
        d_c, nu = abs(float(popt[0])), abs(float(popt[1]))
        se_dc, se_nu = np.sqrt(np.diag(pcov))

    fitted = -np.expm1(-((ds / d_c) ** nu))
    ss_res = float(np.sum((P - fitted) ** 2))
    ss_tot = float(np.sum((P - P.mean()) ** 2))
    return WeibullFit(
        d_c=float(d_c),
        nu=float(nu),
        d_c_stderr=float(se_dc),
        nu_stderr=float(se_nu),
        r_squared=1.0 - ss_res / ss_tot,
        n=int(d.size),
        method=method,
    )


def fit_fractal(
    sizes: ArrayLike, *, method: Literal["linregress", "mle"] = "linregress"
) -> FractalFit:
    """Fit the fractal number-size law ``N(>d) = C d**(-D)``.

    Parameters
    ----------
    sizes : array_like
        Fragment sizes ``d > 0``, one per fragment.
    method : {"linregress", "mle"}, optional
        Log-log least squares of the empirical ``N(>=d_i)`` (rank in decreasing size) on ``d_i``
        via ``scipy.stats.linregress`` (default), or the maximum-likelihood (Hill) estimate for an
        untruncated power law above ``min(sizes)`` (module docstring).

    Returns
    -------
    FractalFit
        ``D``, its standard error, ``C``, ``r_squared`` (of the log-log fit), ``n``.

    Examples
    --------
    >>> import numpy as np
    >>> d = 0.1 * np.random.default_rng(2).pareto(2.5, 20000) + 0.1  # N(>d) ~ d**-2.5
    >>> fit = fit_fractal(d, method="mle")
    >>> abs(fit.D - 2.5) < 4 * fit.D_stderr
    True
    """
    d = _sizes(sizes)
    n = d.size
    ds = np.sort(d)[::-1]
    N = np.arange(1, n + 1, dtype=float)  # N(>= ds[i])
    from scipy import stats

    lin = stats.linregress(np.log(ds), np.log(N))
    r2 = float(lin.rvalue**2)
    if method == "linregress":
        with np.errstate(over="ignore"):
            C = float(np.exp(lin.intercept))
        _finite("fit_fractal C", C, "1 / the spread of sizes (nearly equal sizes: D -> inf)")
        return FractalFit(
            D=float(-lin.slope),
            D_stderr=float(lin.stderr),
            C=C,
            r_squared=r2,
            n=int(n),
            method=method,
        )
    if method == "mle":
        d_min = float(ds[-1])
        D = n / float(np.sum(np.log(d) - np.log(d_min)))   # log differences: no d/d_min overflow
        with np.errstate(over="ignore", under="ignore"):
            C = float(np.exp(np.log(n) + D * np.log(d_min)))
        _finite("fit_fractal C = n d_min**D", C, "the spread of sizes (D ln(min(sizes)))")
        return FractalFit(
            D=D, D_stderr=float(D / np.sqrt(n)), C=C, r_squared=r2, n=int(n), method=method,
        )
    raise ValueError(f"method must be 'linregress' or 'mle'; got {method!r}")


def fragmentation_degree(
    total_mass: ArrayLike, largest_fragment_mass: ArrayLike
) -> float | np.ndarray:
    """Degree of fragmentation ``F_D = M / m_max`` (1: intact; large: finely broken).

    Parameters
    ----------
    total_mass : array_like
        Total mass ``M > 0`` (kg).
    largest_fragment_mass : array_like
        Mass of the largest fragment ``0 < m_max <= M`` (kg).

    Returns
    -------
    float or ndarray
        ``F_D >= 1`` (dimensionless).

    Examples
    --------
    >>> fragmentation_degree(1000.0, 250.0)
    4.0
    """
    M = np.asarray(total_mass, dtype=float)
    m = np.asarray(largest_fragment_mass, dtype=float)
    _check("total_mass", M, np.isfinite(M) & (M > 0), "finite and > 0 (kg)")
    _check("largest_fragment_mass", m, np.isfinite(m) & (m > 0), "finite and > 0 (kg)")
    Mb, mb = np.broadcast_arrays(M, m)
    _check("largest_fragment_mass", mb, mb <= Mb, "<= total_mass")
    with np.errstate(over="ignore"):
        out = M / m
    _finite("fragmentation_degree F_D", out, "total_mass / largest_fragment_mass")
    return float(out) if np.ndim(out) == 0 else out
