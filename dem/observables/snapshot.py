"""The per-snapshot observables of a bonded run, in one dict (docs/scenes.md#s5-tangjia).

Gathers the measures of the other modules for one snapshot: damage, fragments and their size
fits (:mod:`dem.observables.fragments`), granular temperatures and the solid fraction
(:mod:`dem.observables.granular`), and the position and speed of the mass.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from dem.observables.fragments import fit_size_distribution, snapshot_fragments
from dem.observables.granular import granular_temperature, solid_fraction_field

__all__ = ["snapshot_observables"]


def snapshot_observables(result: Any, snap: Mapping[str, Any], *, cell: float | None = None,
                         fits: bool = True) -> dict[str, Any]:
    """Observables of one snapshot of a bonded run (SI units; Tangjia 2020 scene).

    Damage ratio (from the snapshot's ``bond_broken``), fragmentation energy (series value at
    the snapshot time, J), fragments of ≥ 10 disks (count, F_D, Weibull d_c and ν, fractal D;
    None where a fit cannot be made), mass-weighted granular temperatures T_v (m²/s²) and T_R
    (1/s²) about the local rigid-body motion in neighbourhoods of 5 d₅₀, the bulk solid
    fraction (the solid fraction of each disk's cell, mass-weighted, cells of ``cell`` m,
    default 5 d₅₀), the mass centre x, the front (99th mass percentile of x, m) and the mean
    speed (m/s).

    Parameters
    ----------
    result : dem.Result
        A bonded run (``bonds``, ``series``, first snapshot for the reference area A_0).
    snap : mapping
        One of its snapshots (``t, x, y, vx, vy, omega, radius, mass``, ``bond_broken``).
    cell : float, optional
        Cell side (m) of the solid-fraction grid; default 5 d₅₀.
    fits : bool, optional
        Whether to fit the fragment sizes (F_D, Weibull, fractal; default True).

    Returns
    -------
    dict
        ``t`` (s), ``damage``, ``fragmentation_energy`` (J), ``n_fragments``,
        ``largest_fragment_fraction``, (with ``fits``) ``F_D``, ``weibull_d_c``,
        ``weibull_nu``, ``fractal_D``, ``T_v`` (m²/s²), ``T_R`` (1/s²), ``solid_fraction``,
        ``x_centre``, ``x_front`` (m) and ``mean_speed`` (m/s).

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("s2_zhao2017", duration=2e-4), progress=False)
    >>> o = snapshot_observables(r, r.snapshots[-1], fits=False)
    >>> sorted(o)[:3], o["n_fragments"]
    (['T_R', 'T_v', 'damage'], 1)
    """
    t = float(snap["t"])
    s = result.series
    x, y, vx, vy, w, r = (np.asarray(snap[k], float) for k in ("x", "y", "vx", "vy", "omega",
                                                               "radius"))
    m = np.asarray(snap["mass"], float)
    broken = np.asarray(snap.get("bond_broken", np.zeros(0, bool)), bool)
    out: dict[str, Any] = {"t": t, "damage": float(broken.mean()) if broken.size else 0.0}
    if "fragmentation_energy" in s:
        out["fragmentation_energy"] = float(np.interp(t, s["t"], s["fragmentation_energy"]))
    a0 = float(np.sum(np.pi * np.asarray(result.snapshots[0]["radius"]) ** 2))
    tab = snapshot_fragments(snap, result.bonds, reference_area=a0)
    out["n_fragments"] = len(tab)
    out["largest_fragment_fraction"] = tab.largest_fragment_mass / tab.total_mass
    if fits:
        try:
            fit = fit_size_distribution(tab)
        except ValueError:
            # dem.observables.fragments sums the largest fragment's mass in another order than
            # the total:
            # an intact block (one fragment, no debris) can give m_max > M by rounding, which
            # boost.fragmentation_degree refuses.  That is F_D = 1 and no size fits.
            if len(tab) != 1 or not math.isclose(tab.largest_fragment_mass, tab.total_mass,
                                                  rel_tol=1e-9):
                raise
            fit = None
        out["F_D"] = fit.fragmentation_degree if fit is not None else 1.0
        wb = fit.weibull if fit is not None else None
        fr = fit.fractal if fit is not None else None
        out["weibull_d_c"] = wb.d_c if wb is not None else None
        out["weibull_nu"] = wb.nu if wb is not None else None
        out["fractal_D"] = fr.D if fr is not None else None
    gt = granular_temperature(x, y, vx, vy, w, r, mass=m)
    out["T_v"], out["T_R"] = gt.mean_T_v, gt.mean_T_R
    c = 5.0 * gt.d50 if cell is None else float(cell)
    field = solid_fraction_field(x, y, r, c)
    out["solid_fraction"] = float(np.sum(m * field.at(x, y)) / np.sum(m))
    order = np.argsort(x)
    cm = np.cumsum(m[order]) / np.sum(m)
    out["x_centre"] = float(np.sum(m * x) / np.sum(m))
    out["x_front"] = float(x[order][np.searchsorted(cm, 0.99)])
    out["mean_speed"] = float(np.sum(m * np.hypot(vx, vy)) / np.sum(m))
    return out
