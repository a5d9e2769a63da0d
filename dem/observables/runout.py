"""Runouts of a deposit from the kink and its mobility H/L (docs/model.md#runout-measures).

``L_s`` the most distal point of any fragment, ``L95`` the 95th mass-percentile of ``x``,
``L_c`` the mass-centre ``x``, all from the kink ``x = kink_x``; the mobility ``H/L`` uses the
horizontal travel ``L`` of the mass centre from its release position.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

import boost
from dem.observables._checks import finite as _finite
from dem.observables._checks import vector as _vector

__all__ = ["Runout", "runouts", "runout_from_momentum", "mass_passing"]

@dataclass(frozen=True)
class Runout:
    """Runouts (m, from the kink) and mobility of a deposit (see :func:`runouts`)."""

    L_s: float
    L95: float
    L_c: float
    H_over_L: float | None
    travel_angle_deg: float | None
    travel: float | None
    L_s_from_fragments: bool

    def as_dict(self) -> dict[str, Any]:
        """The fields as a ``dict``."""
        return asdict(self)


def _weighted_quantile(x: np.ndarray, w: np.ndarray, q: float) -> float:
    """Smallest ``x_k`` whose cumulative weight fraction (ascending x) reaches ``q``."""
    order = np.argsort(x, kind="stable")
    cw = np.cumsum(w[order])
    k = int(np.searchsorted(cw, q * cw[-1] * (1.0 - 1e-12), side="left"))
    return float(x[order][min(k, x.size - 1)])


def runouts(
    x: ArrayLike,
    radius: ArrayLike,
    mass: ArrayLike,
    fragment_labels: ArrayLike | None = None,
    *,
    kink_x: float = 0.0,
    height: float | None = None,
    release_x: float | None = None,
    fraction: float = 0.95,
) -> Runout:
    """Runout distances of a deposit from the kink, and the mobility ``H/L``.

    Definitions (ours where the papers leave them open):

    * ``L_s`` — most distal fragment: ``max(x_i + r_i) - kink_x`` over the particles of
      fragments (``fragment_labels >= 0``, i.e. components of >= 10 bonded particles); over all
      particles when no label is given or no particle is in a fragment (``L_s_from_fragments``
      says which).  The leading *edge* ``x + r`` is used, not the centre.
    * ``L95`` — ``x`` reached by the front of ``fraction`` (95 %) of the mass: the smallest
      particle-centre ``x`` below which (inclusive) at least 95 % of the mass lies, minus
      ``kink_x``.
    * ``L_c`` — mass-centre ``Σ m x / Σ m - kink_x``.
    * ``H_over_L`` — ``height / travel`` (:func:`boost.mobility_ratio`) with ``travel = (L_c +
      kink_x) - release_x``, the horizontal travel of the mass centre from its release position
      ``release_x`` (absolute ``x`` of the initial mass centre, e.g. of the first snapshot), and
      ``height`` the drop height ``H`` given by the scene (e.g. the mass centre's fall height);
      ``travel_angle_deg = atan(H/L)`` (:func:`boost.fahrboschung_deg`).  None when ``height``
      is not given.

    Parameters
    ----------
    x : array_like
        Particle-centre abscissae (m), lab frame (the kink at ``kink_x``).
    radius : array_like
        Disk radii (m).
    mass : array_like
        Particle masses ``>= 0`` (kg), not all zero.
    fragment_labels : array_like of int, optional
        :attr:`dem.observables.FragmentTable.labels` (``-1`` = debris).
    kink_x : float, optional
        Abscissa of the kink (m), default 0.
    height : float, optional
        Drop height ``H >= 0`` (m) for the mobility.
    release_x : float, optional
        Initial mass-centre abscissa (m); required with ``height``.
    fraction : float, optional
        Mass fraction for ``L95`` (default 0.95).

    Returns
    -------
    Runout
        ``L_s``, ``L95``, ``L_c`` (m), ``H_over_L``, ``travel_angle_deg``, ``travel`` (m).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.arange(100.0)          # 100 equal disks at x = 0..99 m
    >>> r = runouts(x, np.full(100, 0.5), np.ones(100), height=10.0, release_x=-50.5)
    >>> r.L_s, r.L95, r.L_c, r.H_over_L, r.travel
    (99.5, 94.0, 49.5, 0.1, 100.0)
    """
    xa = _finite("x", _vector("x", x), units="m")
    n = xa.size
    if n == 0:
        raise ValueError("x must hold at least one particle")
    r = _finite("radius", _vector("radius", radius, n), lower=0.0, units="m")
    m = _finite("mass", _vector("mass", mass, n), lower=0.0, units="kg")
    mt = float(m.sum())
    if not mt > 0:
        raise ValueError("mass must not be all zero (kg)")
    fr = float(fraction)
    if not 0.0 < fr <= 1.0:
        raise ValueError(f"fraction must be in (0, 1]; got {fraction!r}")
    k0 = float(kink_x)
    if fragment_labels is None:
        in_frag = np.zeros(n, bool)
    else:
        in_frag = _vector("fragment_labels", fragment_labels, n, dtype=np.int64) >= 0
    from_frag = bool(in_frag.any())
    front = (xa + r)[in_frag] if from_frag else xa + r
    L_s = float(front.max()) - k0
    L95 = _weighted_quantile(xa, m, fr) - k0
    xc = float(np.dot(m, xa) / mt)
    L_c = xc - k0
    hl = angle = travel = None
    if height is not None:
        if release_x is None:
            raise ValueError("release_x (initial mass-centre x, m) is needed with height")
        travel = xc - float(release_x)
        if not travel > 0:
            raise ValueError(f"release_x must lie behind the final mass centre x = {xc:g} m "
                             f"(travel > 0); got {release_x!r}")
        hl = float(boost.mobility_ratio(height, travel))
        angle = float(boost.fahrboschung_deg(height, travel))
    return Runout(L_s=L_s, L95=L95, L_c=L_c, H_over_L=hl, travel_angle_deg=angle, travel=travel,
                  L_s_from_fragments=from_frag)


def runout_from_momentum(series: Mapping[str, ArrayLike], speed: float) -> float:
    """Centre-of-mass displacement ``∫ p_x dt / M`` (m) of a mass released at ``speed``.

    ``M = p_x(0) / U``: the mass follows from the initial momentum of a mass moving at
    ``U``; the integral is the trapezoidal sum over the samples.

    Parameters
    ----------
    series : mapping
        ``t`` (s) and ``px`` (kg m/s), e.g. :attr:`dem.Result.series`.
    speed : float
        Initial speed ``U`` (m/s) of the whole mass, ``!= 0``.

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 1001)
    >>> s = {"t": t, "px": 2.0 * np.maximum(1.0 - t, 0.0)}  # M = 2 kg, U = 1 m/s, stops at 1 s
    >>> round(runout_from_momentum(s, 1.0), 6)
    0.5
    """
    t, px = np.asarray(series["t"], float), np.asarray(series["px"], float)
    mass = px[0] / speed
    return float(np.sum(0.5 * (px[1:] + px[:-1]) * np.diff(t)) / mass)


def mass_passing(x: ArrayLike, mass: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Sorted x (m) and the mass fraction at or behind each x (dimensionless).

    Parameters
    ----------
    x : array_like
        Particle abscissae (m).
    mass : array_like
        Particle masses (kg), not all zero.

    Returns
    -------
    (ndarray, ndarray)
        ``x`` ascending and the cumulative mass fraction, ending at 1.

    Examples
    --------
    >>> import numpy as np
    >>> xs, P = mass_passing(np.array([3.0, 1.0]), np.array([1.0, 3.0]))
    >>> xs.tolist(), P.tolist()
    ([1.0, 3.0], [0.75, 1.0])
    """
    xa, m = np.asarray(x, float), np.asarray(mass, float)
    o = np.argsort(xa)
    return xa[o], np.cumsum(m[o]) / float(np.sum(m))
