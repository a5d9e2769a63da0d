"""Observables of a run and the :class:`Result` that carries them.

The engine samples the series at the output cadence; this module defines what is
sampled and how derived measures (momentum boost, stress-proxy peak) are computed
from the samples.  Functions here read arrays only: analysis never reaches back
into the engine.

Series (SI units)
-----------------
Every series is declared, with its units and a one-line doc, by the outputs every run
has (:data:`dem.effects.base_outputs.BASE_OUTPUTS`: ``t``, ``px``, ``py``, ``kinetic``,
``potential``, ``elastic``, ``dissipated`` and its parts, ``px_<group>`` ...) or by the
effect that produces it (e.g. ``w_ext`` by ``base_shaking``, ``damage`` by ``bonds``).
:func:`dem.effects.series_info` lists them (name → units, doc, effect),
:func:`dem.effects.series_table` prints them, and :attr:`Result.units` gives the units
of a result's series.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dem.effects import declared_by, series_info, series_units
from dem.scene import scene_value


class ObservableError(KeyError):
    """An observable was asked of a run whose scene does not provide it."""

    def __str__(self) -> str:  # KeyError quotes its message; keep it readable
        return str(self.args[0])


class Series(dict):
    """``dict`` of series that explains which effect an absent observable needs."""

    scene_name: str = ""
    effects: tuple[str, ...] = ()

    def __missing__(self, key: str) -> np.ndarray:
        info = series_info().get(key)
        need = info.effect if info is not None else None
        if need is not None and need not in self.effects:
            raise ObservableError(
                f"series {key!r} needs effect '{need}', which scene {self.scene_name!r} does not "
                f"declare (declared: {', '.join(self.effects)})"
            )
        raise ObservableError(f"no series {key!r}; available: {', '.join(sorted(self))}")


_REQUIRED = object()


@dataclass
class Result:
    """Outcome of :func:`dem.run`: sampled series, snapshots, derived measures.

    Attributes
    ----------
    series : Series
        Name → array sampled at the output cadence (see module docstring).
    snapshots : list[dict]
        Per-particle fields: the declared snapshot outputs (``t``, ``x``, ``y``, ``vx``,
        ``vy``, ``omega``, ``radius``, ``group``, ``mass`` and the effects' own, e.g.
        ``stress_proxy``; :func:`dem.effects.outputs`).
    scene : dict
        The scene table that produced the run.
    meta : dict
        Versions, seed, scene hash, timing, the declared events (rebuilds, first floor
        contact, stress-proxy maximum ...) and ``series_units`` (name → units).
    bonds : dict
        ``{"i": ..., "j": ...}``: the bonded pairs (i < j) whose state the snapshots'
        ``bond_broken`` arrays give; empty without the bonds effect.
    """

    series: Series
    snapshots: list[dict[str, np.ndarray]] = field(default_factory=list)
    scene: dict[str, Any] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    bonds: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def effects(self) -> tuple[str, ...]:
        """Names of the scene's effects."""
        return tuple(self.meta.get("effects", ()))

    @property
    def units(self) -> dict[str, str | None]:
        """SI units of each series (name → units; None for a series no effect declares).

        Recorded in ``meta["series_units"]`` by the run; for older results, looked up
        in the declarations (:func:`dem.effects.series_info`).

        Examples
        --------
        >>> import dem
        >>> r = dem.run(dem.load_scene("free_fall"), progress=False)
        >>> r.units["kinetic"], r.units["px"]
        ('J', 'kg m/s')
        """
        saved = self.meta.get("series_units") or {}
        return {k: saved.get(k, series_units(k)) for k in self.series}

    def param(self, name: str, default: Any = _REQUIRED) -> Any:
        """A parameter of the run's scene, named as :func:`dem.load_scene` overrides name it.

        ``name`` is one of the scene's shortcuts (its ``[overrides]``, e.g. ``slope_deg``,
        ``n_particles``, ``restitution``, and ``duration``, ``seed``) or a key path
        (``effects__friction__mu`` or ``effects.friction.mu``); a key the scene left
        out gives its declared default.  ``dt`` is the time step the run used (s), also
        where the scene said ``"auto"``.  Values keep the scene's units (SI, angles in
        degrees where the key says ``_deg``).

        Raises :class:`ObservableError` naming the scene's shortcuts when ``name`` is
        unknown, unless a ``default`` is given.

        Examples
        --------
        >>> import dem
        >>> r = dem.run(dem.load_scene("free_fall"), progress=False)
        >>> r.param("duration"), r.param("dt") == r.meta["dt"]
        (0.5, True)
        >>> r.param("slope_deg", default=None) is None
        True
        """
        if name == "dt" and "dt" in self.meta:
            return self.meta["dt"]
        try:
            return scene_value(self.scene, name)
        except KeyError as err:
            if default is not _REQUIRED:
                return default
            raise ObservableError(f"scene {self.meta.get('scene_name')!r}: {err.args[0]}") from None

    def _need(self, effect: str | None, what: str) -> None:
        if effect is not None and effect not in self.effects:
            raise ObservableError(
                f"{what} needs effect '{effect}', which scene {self.meta.get('scene_name')!r} "
                f"does not declare (declared: {', '.join(self.effects)})"
            )

    def first_floor_contact(self) -> dict[str, float]:
        """Time (s) and total momentum (kg m/s) at the first contact with a floor segment.

        Raises :class:`ObservableError` when no disk touched the floor.
        """
        self._need(declared_by("event", "first_floor_contact"), "first_floor_contact()")
        ev = self.meta.get("first_floor_contact")
        if not ev:
            raise ObservableError("no disk touched a floor segment during the run")
        return dict(ev)

    def momentum_boost(self) -> float:
        """Zhao et al. (2017) boost (p_peak − p_h0)/p_h0 (docs/model.md#momentum-boost-dem).

        p_h0 is the horizontal momentum of all mobile disks at the step of the first
        floor contact (recorded exactly by the kernel), p_peak the largest sampled
        horizontal momentum after it.  Returns ``inf`` when p_h0 vanishes — |p_h0| below
        1e-9 of the total momentum |p| at that step, i.e. rounding on a vertical slope —
        and the peak is positive.  For a long mass this measure also contains the
        acceleration of the part still on the slope after the first contact.

        Examples
        --------
        >>> import dem
        >>> r = dem.run(dem.load_scene("burst_kink", n_particles=64), progress=False)
        >>> r.momentum_boost() > 0
        True
        """
        ev = self.first_floor_contact()
        p0 = ev["px"]
        t, px = self.series["t"], self.series["px"]
        after = px[t >= ev["t"]]
        peak = float(after.max()) if after.size else p0
        peak = max(peak, p0)
        if abs(p0) <= 1e-9 * math.hypot(p0, ev["py"]):
            return math.inf if peak > abs(p0) else 0.0
        return (peak - p0) / abs(p0)

    def stress_peak_x(self) -> float:
        """x (m, kink at 0) where the stress proxy reached its largest value in the run.

        Raises :class:`ObservableError` when the scene does not declare ``stress_proxy``.
        """
        self._need(declared_by("event", "stress_proxy_peak"), "stress_peak_x()")
        return float(self.meta["stress_proxy_peak"]["x"])

    def stress_peak(self) -> dict[str, float]:
        """Largest stress proxy of the run (Pa) with its time (s) and position (m)."""
        self._need(declared_by("event", "stress_proxy_peak"), "stress_peak()")
        return dict(self.meta["stress_proxy_peak"])

    def energy_balance(self) -> dict[str, np.ndarray]:
        """Terms of E_0 + W_ext = E_p + E_k + E_el + E_frag + E_diss and the relative residual
        (E_frag counts only with the bonds effect).

        ``residual`` is (E_p + E_k + E_el + E_diss − W_ext − E_0) / E_scale with E_scale
        = |E_0| + max|W_ext| + max E_k (so a scene starting at rest is still scaled).
        """
        s = self.series
        total = s["potential"] + s["kinetic"] + s["elastic"] + s["dissipated"]
        if "fragmentation_energy" in s:
            total = total + s["fragmentation_energy"]
        wext = s["w_ext"] if "w_ext" in s else np.zeros_like(total)
        e0 = total[0] - wext[0]
        scale = abs(e0) + float(np.max(np.abs(wext))) + float(np.max(s["kinetic"]))
        return {"total": total, "w_ext": wext, "e0": np.full_like(total, e0),
                "residual": (total - wext - e0) / (scale if scale > 0 else 1.0)}

    def snapshot_at(self, time: float | None = None) -> dict[str, np.ndarray]:
        """The snapshot nearest to ``time`` (s); the last one when ``time`` is None."""
        if not self.snapshots:
            raise ObservableError(
                "the run kept no snapshots: set run.snapshot_interval > 0 in the scene"
            )
        if time is None:
            return self.snapshots[-1]
        ts = np.array([float(s["t"]) for s in self.snapshots])
        return self.snapshots[int(np.argmin(np.abs(ts - time)))]

    def fragments(self, time: float | None = None, min_particles: int = 10) -> Any:
        """Fragments at the snapshot nearest to ``time`` (last by default).

        Fragments are connected sets of at least ``min_particles`` disks joined by intact
        bonds (docs/model.md#fragment-definition), as a :class:`dem.observables.FragmentTable`
        (mass kg, area m², nominal size sqrt(A_f/A_0), centre m, velocity m/s, kinetic energy J,
        per-disk labels).  Needs the ``bonds`` effect.
        """
        from dem.observables.fragments import snapshot_fragments

        self._need(declared_by("snapshot", "bond_broken"), "fragments()")
        return snapshot_fragments(self.snapshot_at(time), self.bonds,
                                  min_particles=min_particles,
                                  reference_area=float(np.sum(np.pi * self.snapshots[0]["radius"] ** 2)))

    def runout(self, time: float | None = None) -> dict[str, float]:
        """Runouts of the deposit (m, from the kink at x = 0) and the mobility H/L.

        ``L_s`` most distal fragment (all disks without bonds), ``L95`` reached by 95 % of
        the mass, ``L_c`` mass centre; ``H_over_L`` = fall / travel of the mass centre
        between the first snapshot and the one at ``time`` (last by default).
        """
        from dem.observables.runout import runouts

        first, snap = self.snapshots[0] if self.snapshots else None, self.snapshot_at(time)
        m = np.asarray(snap["mass"])
        labels = self.fragments(time).labels if "bonds" in self.effects else None
        x0 = float(np.sum(m * first["x"]) / np.sum(m))
        h = float(np.sum(m * first["y"]) / np.sum(m) - np.sum(m * snap["y"]) / np.sum(m))
        out = runouts(snap["x"], snap["radius"], m, labels, kink_x=0.0,
                      height=h if h > 0 else None, release_x=x0 if h > 0 else None)
        return {"L_s": float(out.L_s), "L95": float(out.L95), "L_c": float(out.L_c),
                "H_over_L": float(out.H_over_L) if out.H_over_L is not None else float("nan")}

    # ------------------------------------------------------------------ files
    def to_xarray(self) -> Any:
        """The series as an :class:`xarray.Dataset`: ``time`` (s) as the coordinate, the
        per-set series on a ``group`` dimension, CF ``units`` and ``long_name`` on every
        variable, scene name, hash and parameters as global attributes
        (:mod:`dem.formats.netcdf`).  Needs xarray (``python -m pip install -e ".[io]"``).

        Examples
        --------
        >>> import dem
        >>> ds = dem.run(dem.load_scene("free_fall"), progress=False).to_xarray()
        >>> ds["kinetic"].attrs["units"], ds.attrs["scene_name"]
        ('J', 'free_fall')
        """
        from dem.formats.netcdf import to_dataset

        return to_dataset(self)

    def save(self, path: str | Path) -> Path:
        """Write the result to one ``.npz`` file (series, snapshots, scene, meta).

        Examples
        --------
        >>> import dem, tempfile, os
        >>> r = dem.run(dem.load_scene("free_fall"), progress=False)
        >>> p = r.save(os.path.join(tempfile.mkdtemp(), "r.npz"))
        >>> float(dem.load_result(p).series["t"][-1]) == float(r.series["t"][-1])
        True
        """
        path = Path(path)
        arrays: dict[str, np.ndarray] = {f"series/{k}": v for k, v in self.series.items()}
        for i, snap in enumerate(self.snapshots):
            for k, v in snap.items():
                arrays[f"snap{i:06d}/{k}"] = np.asarray(v)
        for k, v in self.bonds.items():
            arrays[f"bonds/{k}"] = np.asarray(v)
        arrays["scene_json"] = np.array(json.dumps(self.scene, default=_jsonable))
        arrays["meta_json"] = np.array(json.dumps(self.meta, default=_jsonable))
        tmp = path.with_name(path.name + ".tmp.npz")
        np.savez_compressed(tmp, **arrays)
        tmp.replace(path)
        return path


def _jsonable(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(type(o))


def load_result(path: str | Path) -> Result:
    """Read a :class:`Result` written by :meth:`Result.save`.

    Examples
    --------
    >>> import dem, tempfile, os
    >>> p = dem.run(dem.load_scene("free_fall"), progress=False).save(
    ...     os.path.join(tempfile.mkdtemp(), "r.npz"))
    >>> "px" in dem.load_result(p).series
    True
    """
    with np.load(Path(path), allow_pickle=False) as z:
        meta = json.loads(str(z["meta_json"]))
        scene = json.loads(str(z["scene_json"]))
        series = Series()
        series.scene_name = meta.get("scene_name", "")
        series.effects = tuple(meta.get("effects", ()))
        snaps: dict[str, dict[str, np.ndarray]] = {}
        bonds: dict[str, np.ndarray] = {}
        for key in z.files:
            if key.startswith("bonds/"):
                bonds[key[6:]] = z[key]
            elif key.startswith("series/"):
                series[key[7:]] = z[key]
            elif key.startswith("snap"):
                head, name = key.split("/", 1)
                snaps.setdefault(head, {})[name] = z[key]
    return Result(series=series, snapshots=[snaps[k] for k in sorted(snaps)], scene=scene,
                  meta=meta, bonds=bonds)


def new_series(scene_name: str, effects: tuple[str, ...]) -> Series:
    """An empty :class:`Series` tagged with the scene's effects."""
    s = Series()
    s.scene_name = scene_name
    s.effects = effects
    return s
