"""Energy partition at the end of a run: where the released energy went.

Definitions: docs/model.md#energy-partition.

Budget (J): ΔE_p + W_ext = E_k + ΔE_el + E_frag + E_diss,friction + E_diss,damping + residual,
with ΔE_p = E_p(0) − E_p(end) the potential energy released and W_ext the work of a moving
terrain (base shaking).  ``dissipated_damping`` lumps the normal dashpots (disk–disk and
disk–terrain) and the local damping; the engine also keeps each term apart (series
``dissipated_dashpot_pairs``, ``dissipated_dashpot_terrain``, ``dissipated_local_damping``,
``dissipated_friction_pairs``, ``dissipated_friction_terrain``), split as the Tangjia study
splits it by :func:`dem.observables.tangjia.energy_partition_tangjia`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dem.observables.fragmentation_sites import terrain_profile

__all__ = ["energy_partition"]


def _default_datum(scene: Any) -> float:
    """Lowest point of a polyline terrain (m), else the engine's datum y = 0."""
    t = (scene or {}).get("terrain") or {}
    if t.get("generator") != "polyline":
        return 0.0
    return float(terrain_profile(scene)[:, 1].min())


def energy_partition(result: Any, datum: float | None = None) -> dict[str, float]:
    """Energy budget at the end of a run (J), its fractions and its residuals.

    Fractions (``<term>_fraction``) are of the energy converted, ΔE_p + W_ext.  Residuals:

    * ``residual_converted`` = residual / (ΔE_p + W_ext) (strict);
    * ``residual_e0`` = residual / (E_0 + W_ext), E_0 with the engine's datum y = 0;
    * ``residual_datum`` = the same with E_p measured from ``datum``;
    * ``residual_engine`` = :meth:`dem.Result.energy_balance`'s last relative residual.

    Parameters
    ----------
    result : dem.Result
        A run whose series hold ``potential``, ``kinetic``, ``elastic``,
        ``dissipated_friction``, ``dissipated_damping`` (and optionally
        ``fragmentation_energy``, ``w_ext``), with at least one snapshot for the total mass.
    datum : float, optional
        Height (m) from which ``residual_datum`` measures E_p; default the lowest point of the
        run's polyline terrain (e.g. the valley floor of the Tangjia profile), 0 for any other
        terrain.

    Returns
    -------
    dict
        ``E0``, ``E0_datum``, ``released_potential``, ``W_ext``, ``converted``, ``kinetic``,
        ``elastic_change``, ``fragmentation``, ``friction``, ``damping``, ``residual`` (J),
        ``datum`` (m), the residuals and fractions above (dimensionless).

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("free_fall"), progress=False)
    >>> abs(energy_partition(r, datum=0.0)["residual_converted"]) < 1e-3
    True
    """
    s = result.series
    g = float(((result.scene.get("effects") or {}).get("gravity") or {}).get("g", 9.81))
    ep, ek, el = s["potential"], s["kinetic"], s["elastic"]
    ef = s["fragmentation_energy"] if "fragmentation_energy" in s else np.zeros_like(ep)
    wx = s["w_ext"] if "w_ext" in s else np.zeros_like(ep)
    dfr, ddm = s["dissipated_friction"], s["dissipated_damping"]
    e0 = float(ep[0] + ek[0] + el[0] + ef[0] + dfr[0] + ddm[0])
    total = float(ep[-1] + ek[-1] + el[-1] + ef[-1] + dfr[-1] + ddm[-1])
    res = total - float(wx[-1]) - e0
    released = float(ep[0] - ep[-1])
    conv = released + float(wx[-1])
    if datum is None:
        datum = _default_datum(result.scene)
    mass = float(np.sum(result.snapshots[0]["mass"])) if result.snapshots else math.nan
    e0_datum = e0 - mass * g * datum if math.isfinite(mass) else math.nan

    def frac(v: float) -> float:
        return v / conv if conv else math.nan

    out = {
        "E0": e0, "E0_datum": e0_datum, "datum": float(datum),
        "released_potential": released, "W_ext": float(wx[-1]), "converted": conv,
        "kinetic": float(ek[-1]), "elastic_change": float(el[-1] - el[0]),
        "fragmentation": float(ef[-1]), "friction": float(dfr[-1] - dfr[0]),
        "damping": float(ddm[-1] - ddm[0]), "residual": res,
        "residual_converted": frac(res),
        "residual_e0": res / (abs(e0) + abs(float(wx[-1]))) if e0 or wx[-1] else math.nan,
        "residual_datum": res / (abs(e0_datum) + abs(float(wx[-1])))
        if math.isfinite(e0_datum) and (e0_datum or wx[-1]) else math.nan,
        "residual_engine": float(result.energy_balance()["residual"][-1]),
    }
    for k in ("kinetic", "elastic_change", "fragmentation", "friction", "damping"):
        out[f"{k}_fraction"] = frac(out[k])
    return out
