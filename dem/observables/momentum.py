"""Momentum gains: of free fragments, of a whole run, of its fragments alone.

Definitions: docs/model.md#momentum-boost-dem.

The boost of a whole run is :meth:`dem.Result.momentum_boost` (Zhao et al. 2017): the peak
horizontal momentum after the first floor contact over the horizontal momentum at it.  Here
the same change is measured for the disks that end in fragments (≥ 10 bonded disks), per
unit mass, so that debris flung ahead does not count (Zhao et al. 2018: the boost of all
solids versus fragments only).  For free disks burst at a kink (De Blasio & Crosta 2015,
Eq. 7, SI Text S4) the gain is the final x-momentum per unit fragment mass and ejection
speed (:func:`momentum_gain_per_speed`), or the change of the whole run's x-momentum from
start to end (:func:`end_boost`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["fragment_boost", "momentum_gain_per_speed", "end_boost"]


def fragment_boost(result: Any, min_particles: int = 10) -> tuple[float, float]:
    """Boost of the fragments only and the time after impact it is measured at.

    ``boost = (p_f / m_f) / (p_0 / M) - 1``: ``p_f / m_f`` the horizontal momentum per unit
    mass of the disks in fragments at the first snapshot at or after the peak of the whole
    mass's horizontal momentum (after the first floor contact), ``p_0 / M`` that of all disks
    at the first floor contact (the step the kernel records).

    Parameters
    ----------
    result : dem.Result
        A bonded run on a kink terrain (series ``t``, ``px``; snapshots with ``mass``, ``vx``).
    min_particles : int, optional
        Smallest fragment (default 10, docs/model.md#fragment-definition).

    Returns
    -------
    (float, float)
        The fragments' boost (dimensionless; NaN when no disk is in a fragment) and the
        snapshot time after the first floor contact at which it is measured (s).

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("s2_zhao2017", duration=2e-3), progress=False)
    >>> b, dt = fragment_boost(r)
    >>> round(b, 2), round(dt * 1e3, 2)   # boost, ms after the first floor contact
    (0.32, 0.94)
    """
    s = result.series
    first = result.snapshots[0]
    contact = result.first_floor_contact()
    tc = contact["t"]
    t = s["t"]
    t_peak = float(t[int(np.argmax(np.where(t >= tc, s["px"], -np.inf)))])
    ts = np.array([float(sn["t"]) for sn in result.snapshots])
    t_snap = float(ts[ts >= t_peak][0]) if np.any(ts >= t_peak) else float(ts[-1])
    snap_peak = result.snapshot_at(t_snap)
    in_frag = result.fragments(t_snap, min_particles=min_particles).labels >= 0
    p_frag = float(np.sum(snap_peak["mass"][in_frag] * snap_peak["vx"][in_frag]))
    m_frag = float(np.sum(snap_peak["mass"][in_frag]))
    m_all = float(np.sum(first["mass"]))
    boost = (p_frag / m_frag) / (contact["px"] / m_all) - 1.0 if m_frag > 0 else float("nan")
    return boost, t_snap - tc


def momentum_gain_per_speed(series: Mapping[str, ArrayLike], ejection_speed: float) -> float:
    """Final x-momentum per unit fragment mass and ejection speed, ``p_x(end) v / (2 E_k(0))``.

    For free disks (no spin) all launched at speed ``v`` from a mass at rest the fragment
    mass is ``M_f = 2 E_k(0) / v²``, so this is ``p_x(end) / (M_f v)`` (dimensionless), the
    quantity of the sector formula ⟨v_x⟩/v (De Blasio & Crosta 2015, Eq. 7, SI Text S4).

    Parameters
    ----------
    series : mapping
        ``kinetic`` (J) and ``px`` (kg m/s) samples, e.g. :attr:`dem.Result.series`.
    ejection_speed : float
        Launch speed ``v`` of every disk (m/s).

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np   # M_f = 1 kg at v = 2 m/s (E_k = 2 J), final p_x = 0.5 kg m/s
    >>> momentum_gain_per_speed({"kinetic": np.array([2.0, 1.0]), "px": np.array([0.0, 0.5])},
    ...                         2.0)
    0.25
    """
    px = np.asarray(series["px"], float)
    ek0 = float(np.asarray(series["kinetic"])[0])
    return float(px[-1]) * ejection_speed / (2.0 * ek0)


def end_boost(series: Mapping[str, ArrayLike]) -> float:
    """Relative gain of x-momentum from the first to the last sample, ``p_x(end)/p_x(0) − 1``.

    Parameters
    ----------
    series : mapping
        ``px`` samples (kg m/s), e.g. :attr:`dem.Result.series`; ``px[0] != 0``.

    Returns
    -------
    float
        Dimensionless.

    Examples
    --------
    >>> import numpy as np
    >>> end_boost({"px": np.array([4.0, 5.0])})
    0.25
    """
    px = np.asarray(series["px"], float)
    return float(px[-1] / px[0] - 1.0)
