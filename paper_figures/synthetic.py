"""Tiny synthetic ``dem.Result`` objects for tests and examples (no DEM run).

:func:`kink_result` builds a real :class:`dem.Result` whose disks slide down a slope of
angle β as a rigid block, hit the floor at the kink and slide on: kinematics, not physics,
but every field the figures read is there (series, snapshots with stress proxy and masses,
first floor contact, stress peak, and, with ``bonded=True``, bonds that break after impact).

Examples
--------
>>> r = kink_result(60.0, n=12)
>>> r.momentum_boost() >= 0, len(r.snapshots[0]["x"])
(True, 12)
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["kink_result"]


def kink_result(slope_deg: float = 60.0, *, n: int = 24, n_snapshots: int = 30, bonded: bool = False,
                drop_height: float = 40.0, radius: float = 2.0, gravity: float = 9.81,
                scene_name: str | None = None, config: str | None = None, seed: int = 0) -> object:
    """A synthetic kink run (see the module docstring).

    Parameters
    ----------
    slope_deg : float
        Slope angle β (deg), in (0, 90].
    n : int
        Number of disks (a block of ``ceil(n/3)`` × 3).
    n_snapshots : int
        Number of snapshots (evenly spaced).
    bonded : bool
        Add bonds between neighbours, ``bond_broken`` per snapshot and the ``damage`` and
        ``fragmentation_energy`` series.
    drop_height, radius, gravity : float
        m, m, m/s².
    scene_name, config : str, optional
        Stored in the scene table / meta.
    seed : int

    Returns
    -------
    dem.Result

    Examples
    --------
    >>> r = kink_result(70.0, n=9, bonded=True)
    >>> sorted(r.bonds), "damage" in r.series
    (['i', 'j'], True)
    """
    from dem.observe import Result, new_series

    rng = np.random.default_rng(seed)
    b = math.radians(slope_deg)
    cb, sb = math.cos(b), math.sin(b)
    ncol = 3
    nrow = int(math.ceil(n / ncol))
    ij = [(k // ncol, k % ncol) for k in range(n)]
    # block frame: u along the slope (upslope), v normal to it
    u0 = np.array([2 * radius * a for a, _ in ij])
    v0 = np.array([radius + 2 * radius * c for _, c in ij])
    m = np.full(n, 2650.0 * math.pi * radius**2 * 2.0)
    M = float(m.sum())
    L = drop_height / sb  # distance of the front along the slope
    t_c = math.sqrt(2 * L / (gravity * sb))
    U = gravity * sb * t_c
    mu = 0.3
    t_end = t_c + 1.2 * U / (mu * gravity)
    t = np.linspace(0.0, t_end, 400)

    def state(tt: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        tt = np.asarray(tt, float)
        on = tt < t_c
        s_front = 0.5 * gravity * sb * np.minimum(tt, t_c) ** 2  # along-slope distance travelled
        v_slope = gravity * sb * np.minimum(tt, t_c)
        ta = np.maximum(tt - t_c, 0.0)
        vx_floor = np.maximum(U * cb * (1.2) - mu * gravity * ta, 0.0)
        x_floor = np.where(vx_floor > 0, U * cb * 1.2 * ta - 0.5 * mu * gravity * ta**2,
                           (U * cb * 1.2) ** 2 / (2 * mu * gravity))
        vx = np.where(on, v_slope * cb, vx_floor)
        vy = np.where(on, -v_slope * sb, 0.0)
        xs = np.where(on, -(L - s_front) * cb, x_floor)
        ys = np.where(on, (L - s_front) * sb, 0.0)
        return xs, ys, vx, vy

    xs, ys, vx, vy = state(t)
    series = new_series(scene_name or "synthetic_kink",
                        ("gravity", "contact", "terrain", "stress_proxy") + (("bonds",) if bonded else ()))
    series["t"] = t
    series["px"] = M * vx
    series["py"] = M * vy
    series["px_mass"] = M * vx
    series["py_mass"] = M * vy
    kin = 0.5 * M * (vx**2 + vy**2)
    pot = M * gravity * (ys + nrow * radius)
    e0 = float(pot[0] + kin[0])
    elastic = np.where(np.abs(t - t_c) < 0.3, 0.01 * e0, 0.0)
    frag = np.where(t > t_c, 0.02 * e0 * np.minimum((t - t_c) / 0.5, 1.0), 0.0) if bonded else 0 * t
    series["kinetic"] = kin
    series["kinetic_rot"] = 0.0 * kin
    series["potential"] = pot
    series["elastic"] = elastic
    series["dissipated"] = e0 - pot - kin - elastic - frag + 1e-6 * e0 * np.sin(t)
    series["dissipated_damping"] = 0.5 * series["dissipated"]
    series["dissipated_friction"] = 0.5 * series["dissipated"]
    series["stress_proxy_max"] = 1e5 + 5e7 * np.exp(-((t - t_c) / 0.2) ** 2)
    series["terrain_fx"] = 0.0 * t
    series["terrain_fy"] = M * gravity + 0.0 * t
    bi = bj = np.zeros(0, np.int64)
    if bonded:
        pairs = [(a, c) for a in range(n) for c in range(a + 1, n)
                 if abs(u0[a] - u0[c]) + abs(v0[a] - v0[c]) <= 2 * radius + 1e-9]
        bi = np.array([p[0] for p in pairs], np.int64)
        bj = np.array([p[1] for p in pairs], np.int64)
        brk_t = t_c + rng.uniform(0.0, 0.6, bi.size)
        brk_t[rng.uniform(size=bi.size) < 0.4] = np.inf  # 40 % never break
        damage = np.array([np.mean(brk_t <= tt) for tt in t]) if bi.size else 0 * t
        series["damage"] = damage
        series["fragmentation_energy"] = frag
    snaps = []
    ts = np.linspace(0.0, t_end, n_snapshots)
    sx, sy, svx, svy = state(ts)
    for k, tt in enumerate(ts):
        on = tt < t_c
        if on:
            x = sx[k] - u0 * cb + v0 * sb
            y = sy[k] + (u0 * sb + v0 * cb)
        else:
            spread = 1.0 + 0.3 * min((tt - t_c) / 1.0, 1.0)
            x = sx[k] - (u0 * spread) + rng.normal(0, 0.05 * radius, n)
            y = radius + 2 * radius * np.array([c for _, c in ij]) * 0.6
        prox = 1e5 + 5e7 * math.exp(-((tt - t_c) / 0.3) ** 2) * np.exp(-np.abs(x) / 10.0)
        snap = {"t": np.array(tt), "x": x, "y": y, "vx": np.full(n, svx[k]), "vy": np.full(n, svy[k]),
                "omega": np.zeros(n), "radius": np.full(n, radius), "group": np.zeros(n, np.int64),
                "stress_proxy": prox, "mass": m.copy()}
        if bonded:
            snap["bond_broken"] = brk_t <= tt
        snaps.append(snap)
    k_c = max(int(np.searchsorted(t, t_c)) - 1, 0)
    peak_k = int(np.argmax(series["stress_proxy_max"]))
    scene: dict[str, object] = {
        "scene": {"name": scene_name or "synthetic_kink"},
        "terrain": {"generator": "kink", "slope_deg": float(slope_deg)},
        "particles": {"mass": {"n_particles": n, "radius": radius, "drop_height": drop_height}},
        "effects": {"gravity": {"g": gravity}},
    }
    if config is not None:
        scene["particles"]["mass"]["config"] = config  # type: ignore[index]
    meta = {"scene_name": scene_name or "synthetic_kink", "effects": list(series.effects),
            "first_floor_contact": {"step": k_c, "t": float(t[k_c]), "px": float(series["px"][k_c]),
                                    "py": float(series["py"][k_c])},
            "stress_proxy_peak": {"sigma": float(series["stress_proxy_max"][peak_k]), "x": 1.0,
                                  "y": radius, "t": float(t[peak_k])},
            "n_bonds": int(bi.size), "synthetic": True}
    return Result(series=series, snapshots=snaps, scene=scene, meta=meta,
                  bonds={"i": bi, "j": bj} if bonded else {})
