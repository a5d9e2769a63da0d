"""Scenes: geometry + materials + effects + run control, from TOML or Python.

A scene is a TOML table (a file, a shipped name, or a Python ``dict`` of the same
shape) with the sections ``[scene]``, ``[terrain]``, ``[particles.<set>]``,
``[effects.<name>]``, ``[run]`` and optional ``[overrides]``.  Every key is
validated: unknown keys, unknown effect names, missing parameters and values out
of range are refused with a :class:`~dem.effects.base.SceneError` naming the key,
the value and the valid range; numbers must be finite.  Derived settings are checked
too: ``[run]`` gives exactly one of ``duration`` (s) or ``n_steps`` (an override of one
replaces the other); the time step lies within :meth:`Scene.dt_stable`; dt ≤
``output_interval`` ≤ ``duration``; the run has at most ``run.max_steps`` steps (default
10⁸, raise it to run longer); a scene has at least one disk, of finite mass, none moving
more than half the smallest radius per step.  See ``dem/scenes/*.toml`` for documented
examples and :func:`load_scene` for overrides.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from dem.effects import REGISTRY, Effect
from dem.effects.base import Param, SceneError, take_table
from dem.geometry import (
    Particles,
    TerrainPart,
    burst_at_kink,
    hex_lattice_block,
    kink_terrain,
    lammps_bench_block,
    place_on_slope,
)
from dem.laws import damping_ratio
from dem.stop_rules import StopRule, check_rules, parse_stop
from dem.tables import SEG, SEG_COLUMNS, TAG_FLOOR, TAG_OTHER, TAG_SLOPE

TOP_KEYS = {"scene", "terrain", "particles", "effects", "run", "overrides"}
TAGS = {"slope": TAG_SLOPE, "floor": TAG_FLOOR, "other": TAG_OTHER}
POS = Param("m", "length", lo=0.0, lo_open=True)


def _num(key: str, value: Any, p: Param) -> float:
    return p.check(key, value)


def _int(key: str, value: Any, lo: int, hi: int = 10**9) -> int:
    if (isinstance(value, bool) or not isinstance(value, int | float)
            or not math.isfinite(value) or int(value) != value):
        raise SceneError(f"{key} = {value!r}: expected an integer in [{lo}, {hi}]")
    if not lo <= int(value) <= hi:
        raise SceneError(f"{key} = {value!r} is out of range: valid range [{lo}, {hi}]")
    return int(value)


@dataclass
class RunControl:
    """Run control: durations in s, lengths in m."""

    duration: float
    dt: float | str
    safety: float
    output_interval: float
    snapshot_interval: float
    seed: int
    skin: float | str
    max_overlap: float
    overlap_tolerance: float
    #: rules that end the run on an event (:mod:`dem.stop_rules`); () = at the duration
    stop: tuple[StopRule, ...] = ()


RUN_KEYS: dict[str, Any] = {
    "duration": None, "dt": "auto", "safety": 0.02, "output_interval": ...,
    "snapshot_interval": 0.0, "seed": 1, "skin": "auto", "max_overlap": 0.5,
    "overlap_tolerance": 0.01, "n_steps": None, "max_steps": 10**8,
    "stop": None,
}

#: the ``[run]`` keys that set the length of a run: a scene gives exactly one of them
RUN_LENGTH_KEYS = ("duration", "n_steps")


def _table(key: str, value: Any) -> dict[str, Any]:
    """``value`` if it is a table, else a :class:`SceneError` naming ``key``."""
    if not isinstance(value, dict):
        raise SceneError(f"{key} = {value!r}: expected a table ([{key}] with keys)")
    return value


@dataclass
class Scene:
    """A validated scene.  Build with :func:`load_scene` or :meth:`Scene.from_dict`.

    Attributes
    ----------
    name, description : str
    thickness : float
        Disk thickness T (m); disk mass ρ π R² T, moment of inertia ½ m R².
    particles : Particles
    terrain : list[TerrainPart]
    effects : dict[str, Effect]
        In the canonical (registry) order.
    run : RunControl
    raw : dict
        The complete input table after overrides (what :meth:`to_dict` returns).
    bonds : BondSet or None
        The bonds, found by the bonds effect's :meth:`~dem.effects.base.Effect.setup_scene`
        (each effect completes the scene in such a hook once its particles exist).
    """

    name: str
    description: str
    thickness: float
    particles: Particles
    terrain: list[TerrainPart]
    effects: dict[str, Effect]
    run: RunControl
    raw: dict[str, Any]
    groups: dict[str, int] = field(default_factory=dict)
    base_dir: str | None = None
    frames: dict[str, Any] = field(default_factory=dict)
    bonds: Any = None

    # ---------------------------------------------------------------- construction
    @classmethod
    def from_dict(cls, table: dict[str, Any], base_dir: str | Path | None = None) -> Scene:
        """Validate a scene table (the parsed TOML) and build the scene.

        Examples
        --------
        >>> s = Scene.from_dict({
        ...     "scene": {"name": "drop", "thickness": 1.0},
        ...     "particles": {"ball": {"generator": "list", "x": [0.0], "y": [1.0],
        ...                            "radius": 0.1, "density": 1000.0}},
        ...     "effects": {"gravity": {}},
        ...     "run": {"duration": 0.1, "dt": 1e-3, "output_interval": 0.01}})
        >>> s.n_particles, s.dt
        (1, 0.001)
        """
        where = ["scene table"]  # the part being read, named when a value is of a wrong type
        try:
            return cls._from_dict(table, base_dir, where)
        except SceneError as err:
            text = str(err)
            if "\n" in text or "\r" in text:  # a key or value with a line break, quoted raw
                raise SceneError(text.replace("\r", "\\r").replace("\n", "\\n")) from None
            raise
        except (TypeError, AttributeError, IndexError, KeyError) as err:
            raise SceneError(f"{where[-1]}: a value of the wrong type or shape "
                             f"({' '.join(str(err).split())})") from None
        except (ValueError, ArithmeticError) as err:
            if isinstance(err, SceneError):
                raise
            raise SceneError(f"{' '.join(str(err).split())} (in {where[-1]})") from None
        except RuntimeWarning as err:
            raise SceneError(f"{where[-1]}: the time step cannot be computed from these values "
                             f"({err}): check stiffnesses, masses and sizes for absurd "
                             "magnitudes") from None

    @classmethod
    def _from_dict(cls, table: dict[str, Any], base_dir: str | Path | None,
                   where: list[str]) -> Scene:
        raw = copy.deepcopy(_table("scene table", table))
        unknown = sorted(set(raw) - TOP_KEYS)
        if unknown:
            raise SceneError(
                f"{unknown[0]} is not a scene section; valid sections: {', '.join(sorted(TOP_KEYS))}"
            )
        for sec in TOP_KEYS & set(raw):
            _table(sec, raw[sec])
        for sec in ("particles", "effects"):
            for name, sub in raw.get(sec, {}).items():
                _table(f"{sec}.{name}", {} if sub is None else sub)
        if not raw.get("particles"):
            raise SceneError("particles: the scene has no disks; give at least one "
                             "[particles.<set>] table")
        head = take_table(raw.get("scene", {}), {"name": "unnamed", "description": "",
                                            "thickness": 1.0}, "scene")
        thickness = _num("scene.thickness", head["thickness"], POS)
        where.append("terrain")
        terrain = _terrain(raw.get("terrain"), base_dir)
        rng = np.random.default_rng(_int("run.seed", raw.get("run", {}).get("seed", 1), 0, 2**63))
        psets, groups, frames = [], {}, {}
        for gname, ptable in (raw.get("particles") or {}).items():
            if not isinstance(ptable, dict):
                raise SceneError(f"particles.{gname} must be a table")
            groups[gname] = len(groups)
            where.append(f"particles.{gname}")
            psets.append(_particles(gname, ptable, groups[gname], terrain, raw, rng, base_dir,
                                    frames))
        particles = Particles.concat(psets)
        effects: dict[str, Effect] = {}
        etable = raw.get("effects") or {}
        for ename in etable:
            if ename not in REGISTRY:
                raise SceneError(
                    f"effects.{ename} is not a known effect; known effects: {', '.join(REGISTRY)}"
                )
        for ename, ecls in REGISTRY.items():
            if ename in etable:
                where.append(f"effects.{ename}")
                effects[ename] = ecls.from_scene_table(
                    dict(etable[ename] or {}), str(base_dir) if base_dir is not None else None)
        for ename, eff in effects.items():
            for need in eff.needs:
                if need not in effects:
                    raise SceneError(
                        f"effects.{ename} needs effects.{need}, which the scene does not declare"
                    )
        where.append("run")
        rt = take_table(raw.get("run", {}), RUN_KEYS, "run")
        given = [k for k in RUN_LENGTH_KEYS if rt[k] is not None]
        if not given:
            raise SceneError("run.duration is missing: give run.duration (s) or run.n_steps")
        if len(given) != 1:
            raise SceneError(
                "run: give exactly one of run.duration (s) or run.n_steps (steps), got "
                f"{' and '.join(given) if given else 'neither'}")
        run = RunControl(
            duration=(1.0 if rt["duration"] is None else
                      _num("run.duration", rt["duration"], Param("s", "", lo=0.0, lo_open=True))),
            dt=rt["dt"],
            safety=_num("run.safety", rt["safety"],
                        Param("-", "", lo=0.0, lo_open=True, hi=2.0 / math.pi)),
            output_interval=_num("run.output_interval", rt["output_interval"],
                                 Param("s", "", lo=0.0, lo_open=True)),
            snapshot_interval=_num("run.snapshot_interval", rt["snapshot_interval"],
                                   Param("s", "", lo=0.0)),
            seed=_int("run.seed", rt["seed"], 0, 2**63),
            skin=rt["skin"],
            max_overlap=_num("run.max_overlap", rt["max_overlap"],
                             Param("-", "", lo=0.0, lo_open=True, hi=1.0)),
            overlap_tolerance=_num("run.overlap_tolerance", rt["overlap_tolerance"],
                                   Param("-", "", lo=0.0, hi=1.0)),
            stop=parse_stop(rt["stop"]),
        )
        scene = cls(name=str(head["name"]), description=str(head["description"]),
                    thickness=thickness, particles=particles, terrain=terrain, effects=effects,
                    run=run, raw=raw, groups=groups,
                    base_dir=str(base_dir) if base_dir is not None else None, frames=frames)
        for eff in effects.values():
            eff.setup_scene(scene)
        if particles.n == 0:
            raise SceneError("particles: the scene has no disks (every particle set is empty)")
        with np.errstate(all="ignore"):
            m = scene.mass
            inv_i = 2.0 / (m * particles.radius**2)
        bad = ~((m > 1e-100) & (m < 1e100) & np.isfinite(inv_i))
        if bad.any():
            k = int(np.argmax(bad))
            gname = next((g for g, i in groups.items() if i == particles.group[k]), "?")
            raise SceneError(
                f"particles.{gname}: disk {k}'s mass rho pi R^2 T = {m[k]:.3g} kg (radius "
                f"{particles.radius[k]:.3g} m, density {particles.density[k]:.3g} kg/m^3, "
                f"thickness {thickness:.3g} m) or its moment of inertia is not a usable "
                "number: valid masses (1e-100, 1e100) kg")
        import warnings

        with warnings.catch_warnings():  # an overflow in the derived settings is an error
            warnings.simplefilter("error", RuntimeWarning)
            scene._validate_run(rt.get("n_steps"),
                                _int("run.max_steps", rt["max_steps"], 1, 10**15))
        scene._check_overlaps()
        check_rules(scene.run.stop, scene)
        return scene

    def _validate_run(self, n_steps: Any, max_steps: int) -> None:
        dt = self.run.dt
        crit = self.dt_critical()
        stable = self.dt_stable()
        if isinstance(dt, str):
            if dt != "auto":
                raise SceneError(f"run.dt = {dt!r}: expected 'auto' or a time step in s")
            if not math.isfinite(crit):
                raise SceneError(
                    "run.dt = 'auto' but no declared effect limits the time step "
                    "(no contact or terrain): give run.dt in s"
                )
            self._dt = self.run.safety * crit
            if self._dt > stable:
                raise SceneError(
                    f"run.safety = {self.run.safety:g} gives dt = {self._dt:.4g} s, above the "
                    f"stable limit {stable:.4g} s: valid range (0, {stable / crit:.4g}]")
        else:
            v = _num("run.dt", dt, Param("s", "", lo=0.0, lo_open=True))
            if v > stable:
                raise SceneError(
                    f"run.dt = {v:g} s is above the stable limit of this scene's contacts: "
                    f"valid range (0, {stable:.4g}] s (`python -m dem info` explains it)"
                )
            self._dt = v
        if n_steps is not None:
            self.run.duration = _int("run.n_steps", n_steps, 1, max_steps) * self._dt
        if self._dt > self.run.output_interval:
            raise SceneError(
                f"run.output_interval = {self.run.output_interval:g} s is shorter than the time "
                f"step dt = {self._dt:.4g} s: valid range [{self._dt:.4g}, "
                f"{self.run.duration:g}] s (or a smaller run.dt / stiffer contacts)")
        # a run given as n_steps may be shorter than one interval (a test, a benchmark):
        # its one sample is its end
        if n_steps is None and self.run.output_interval > self.run.duration * (1 + 1e-9):
            raise SceneError(
                f"run.output_interval = {self.run.output_interval:g} s is longer than the run "
                f"(run.duration = {self.run.duration:g} s): valid range [{self._dt:.4g}, "
                f"{self.run.duration:g}] s")
        p = self.particles
        with np.errstate(over="ignore"):
            reach = np.hypot(p.vx, p.vy) * self._dt / float(p.radius.min())
        if reach.size and not reach.max() <= 0.5:  # a disk would jump through its contacts
            k = int(np.argmax(reach))
            gname = next((g for g, i in self.groups.items() if i == p.group[k]), "?")
            vmax = 0.5 * float(p.radius.min()) / self._dt
            raise SceneError(
                f"particles.{gname}: disk {k}'s initial speed {math.hypot(p.vx[k], p.vy[k]):.4g}"
                f" m/s moves it {reach[k]:.3g} x the smallest radius per step (dt = "
                f"{self._dt:.4g} s): valid speeds [0, {vmax:.4g}] m/s")
        steps = self.run.duration / self._dt
        if steps > max_steps:
            raise SceneError(
                f"run.duration = {self.run.duration:g} s at dt = {self._dt:.4g} s is "
                f"{steps:.3g} steps, above run.max_steps = {max_steps}: shorten the run or "
                "raise run.max_steps (--set run__max_steps=N)")
        skin = self.run.skin
        rmax = float(self.particles.radius.max()) if self.n_particles else 0.0
        if isinstance(skin, str):
            if skin != "auto":
                raise SceneError(f"run.skin = {skin!r}: expected 'auto' or a length in m")
            self._skin = 0.2 * rmax if rmax > 0 else 0.1
        else:
            self._skin = _num("run.skin", skin, POS)

    def _check_overlaps(self) -> None:
        from dem.neighbours import build_pair_list

        p = self.particles
        if p.n < 2 or "contact" not in self.effects:
            return
        start, nbr = build_pair_list(p.x, p.y, p.radius, 0.0)
        i = np.repeat(np.arange(p.n), np.diff(start))
        d = np.hypot(p.x[i] - p.x[nbr], p.y[i] - p.y[nbr])
        rel = (p.radius[i] + p.radius[nbr] - d) / np.minimum(p.radius[i], p.radius[nbr])
        if rel.size and rel.max() > self.run.overlap_tolerance:
            k = int(np.argmax(rel))
            raise SceneError(
                f"initial overlap of particles {int(i[k])} and {int(nbr[k])} is {rel[k]:.3g} "
                f"x the smaller radius, above run.overlap_tolerance = "
                f"{self.run.overlap_tolerance} (valid range [0, 1]); relax the packing first"
            )

    # ---------------------------------------------------------------- derived data
    @property
    def n_particles(self) -> int:
        """Number of disks."""
        return self.particles.n

    @property
    def mass(self) -> np.ndarray:
        """Disk masses ρ π R² T (kg)."""
        p = self.particles
        return p.density * math.pi * p.radius**2 * self.thickness

    @property
    def dt(self) -> float:
        """The time step (s)."""
        return self._dt

    @property
    def skin(self) -> float:
        """Verlet skin (m)."""
        return self._skin

    @property
    def n_steps(self) -> int:
        """Number of steps of the run."""
        return int(math.ceil(self.run.duration / self._dt - 1e-9))

    def dt_limits(self) -> dict[str, float]:
        """Contact time t_c (s) of each effect that limits the step."""
        out = {}
        for name, eff in self.effects.items():
            lim = eff.dt_limit(self)
            if math.isfinite(lim):
                out[name] = lim
        return out

    def dt_critical(self) -> float:
        """Shortest contact time over the declared effects (s); inf if none."""
        return min(self.dt_limits().values(), default=math.inf)

    def dt_stable(self) -> float:
        """Largest time step (s) for which the stepping is stable whatever the contacts.

        The kick-drift-kick step of a damped spring (frequency ω, damping ratio ζ, the
        dashpot fed the half-step velocity) is stable for ω dt ≤ 2 (√(1+ζ²) − ζ).  Each
        disk i may touch at most z_i others (z_i = ⌊π / asin(r_min/(r_i+r_min))⌋, 6 for
        equal disks), two terrain segments and its bonds; its highest frequency is
        bounded (Gershgorin) by ω_i² ≤ Σ over those springs of k (1/m_i + 1/√(m_i m_j)),
        the tangential spring with rolling counting 3 k_t.  The bound is the smallest
        such dt over the disks, with the largest damping ratio of the scene; inf when
        nothing limits the step.  A time step at this bound is stable (tests run at it);
        the contact time :meth:`dt_critical` is what ``dt = "auto"`` scales.

        Examples
        --------
        >>> import dem
        >>> s = dem.load_scene("s1_kink", n_particles=20, n_steps=1)
        >>> 0 < s.dt_stable() < 2 / math.pi * s.dt_critical()
        True
        """
        from dem.laws import damping_ratio

        p = self.particles
        mob = p.mobile
        if p.n == 0 or not mob.any():
            return math.inf
        m = self.mass
        r = p.radius
        mi, ri = m[mob], r[mob]
        mmin = float(mi.min())
        rmin = float(r.min())
        w2 = np.zeros(mi.shape[0])
        zeta = 0.0
        fr = self.effects.get("friction")
        if "contact" in self.effects and p.n > 1:
            con = self.effects["contact"].values
            kt = fr.values["stiffness_ratio"] * con["stiffness"] if fr is not None else 0.0
            k = max(con["stiffness"], 3.0 * kt)
            z = np.floor(math.pi / np.arcsin(rmin / (ri + rmin)) + 1e-9)
            w2 += z * k * (1.0 / mi + 1.0 / np.sqrt(mi * mmin))
            zeta = max(zeta, damping_ratio(con["restitution"]))
            if fr is not None:
                zeta = max(zeta, fr.values.get("damping_ratio", 0.0))
        seg = self.segment_table()
        if "terrain" in self.effects and seg.shape[0]:
            kw = float(np.max(np.maximum(seg[:, SEG["kn"]], 3.0 * seg[:, SEG["kt"]])))
            w2 += 2.0 * kw / mi
            zeta = max(zeta, float(seg[:, SEG["zeta"]].max()))
        bonds = self.bonds
        if "bonds" in self.effects and bonds is not None and bonds.n:
            wb = np.zeros(p.n)
            lim = self.effects["bonds"].dt_limit(self)  # pi / omega of the stiffest bond
            wmax2 = (math.pi / lim) ** 2 if math.isfinite(lim) else 0.0
            np.add.at(wb, bonds.i, 1.0)
            np.add.at(wb, bonds.j, 1.0)
            w2 += 2.0 * wb[mob] * wmax2
        w2max = float(w2.max())
        if w2max <= 0.0:
            return math.inf
        return 2.0 / math.sqrt(w2max) * (math.sqrt(1.0 + zeta * zeta) - zeta)

    def effect_list(self) -> list[Effect]:
        """Declared effects in canonical order."""
        return list(self.effects.values())

    def segment_table(self) -> np.ndarray:
        """Terrain segments as the kernel's table (columns :data:`dem.tables.SEG_COLUMNS`)."""
        cached = getattr(self, "_seg", None)
        if cached is not None:
            return cached
        rows = []
        rest = []
        ter = self.effects.get("terrain")
        base = ter.values if ter is not None else {"stiffness": 1.0, "restitution": 1.0,
                                                    "friction": 0.0, "stiffness_ratio": 2 / 7}
        for part in self.terrain:
            mat = {**base, **part.material}
            pts = part.points
            first = len(rows)
            for a in range(len(pts) - 1):
                (x0, y0), (x1, y1) = pts[a], pts[a + 1]
                length = math.hypot(x1 - x0, y1 - y0)
                row = np.zeros(len(SEG_COLUMNS))
                row[:7] = [x0, y0, x1, y1, (x1 - x0) / length, (y1 - y0) / length, length]
                row[SEG["tag"]] = TAGS[part.tag]
                row[SEG["next"]] = len(rows) + 1 if a < len(pts) - 2 else -1
                row[SEG["prev"]] = len(rows) - 1 if a > 0 else -1
                row[SEG["kn"]] = mat["stiffness"]
                row[SEG["zeta"]] = damping_ratio(mat["restitution"])
                row[SEG["mu"]] = mat["friction"]
                row[SEG["kt"]] = mat["stiffness_ratio"] * mat["stiffness"]
                rows.append(row)
                rest.append(mat["restitution"])
            del first
        # join consecutive parts that share an end point (e.g. slope -> floor at the kink)
        seg = np.array(rows) if rows else np.zeros((0, len(SEG_COLUMNS)))
        for s in range(len(seg)):
            if seg[s, SEG["next"]] < 0:
                for q in range(len(seg)):
                    if q != s and seg[q, SEG["prev"]] < 0 and np.allclose(seg[s, 2:4], seg[q, 0:2]):
                        seg[s, SEG["next"]] = q
                        seg[q, SEG["prev"]] = s
                        break
        self._seg = seg
        self._seg_rest = np.array(rest)
        return seg

    def segment_restitution(self) -> np.ndarray:
        """Restitution of each terrain segment."""
        self.segment_table()
        return self._seg_rest

    # ---------------------------------------------------------------- serialisation
    def to_dict(self) -> dict[str, Any]:
        """The complete scene table (JSON/TOML-able) after overrides.

        Examples
        --------
        >>> import dem
        >>> dem.load_scene("free_fall").to_dict()["scene"]["name"]
        'free_fall'
        """
        return copy.deepcopy(self.raw)

    def content_hash(self) -> str:
        """SHA-256 (hex) of the canonical JSON of :meth:`to_dict` and of external inputs.

        Examples
        --------
        >>> import dem
        >>> a = dem.load_scene("free_fall"); b = dem.load_scene("free_fall", duration=0.2)
        >>> a.content_hash() == b.content_hash()
        False
        """
        payload = json.dumps(self.to_dict(), sort_keys=True, default=_json_default)
        h = hashlib.sha256(payload.encode())
        for eff in self.effects.values():
            h.update(eff.hash_inputs())
        return h.hexdigest()

    def info(self) -> str:
        """Human-readable summary: effects with their parameters (value, units, meaning), dt,
        particle count, cost and expected wall time (:mod:`dem.cost`).

        Examples
        --------
        >>> print(load_scene("free_fall").info().splitlines()[5])
              g = 9.81 m/s^2  gravitational acceleration along -y
        """
        from dem.cost import particle_steps, wall_text

        lines = [f"scene {self.name}: {self.description}".rstrip(": ")]
        lines.append(f"  particles: {self.n_particles} in groups {list(self.groups)}")
        lines.append(f"  terrain segments: {self.segment_table().shape[0]}")
        lines.append("  effects:")
        for name, eff in self.effects.items():
            lines.append(f"    {name}")
            vals = [(k, f"{v:g}" + ("" if eff.params[k].units == "-" else
                                    f" {eff.params[k].units}"), eff.params[k].doc)
                    for k, v in eff.values.items()]
            w = max((len(f"{k} = {v}") for k, v, _ in vals), default=0)
            lines += [f"      {f'{k} = {v}':<{w}}  {doc}" for k, v, doc in vals]
            lines += [f"      {k} = {v!r}" for k, v in eff.options.items()
                      if k != "base_dir"]  # base_dir: where its files are read from
        lim = self.dt_limits()
        crit = self.dt_critical()
        for name, t in lim.items():
            lines.append(f"  contact time from {name}: {t:.4g} s")
        ratio = f"{self.dt / crit:.4g}" if math.isfinite(crit) else "n/a"
        lines.append(f"  dt = {self.dt:.4g} s, dt/t_c = {ratio}, steps = {self.n_steps}")
        stable = self.dt_stable()
        if math.isfinite(stable):
            lines.append(f"  stable dt range (0, {stable:.4g}] s (every disk's densest contacts, "
                         "damped)")
        lines.append(f"  cost estimate: {particle_steps(self):.3g} particle-steps")
        lines.append(f"  expected wall time: {wall_text(self)}")
        return "\n".join(lines)


def _json_default(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"not serialisable: {type(o)}")


# ------------------------------------------------------------------------- terrain
def _terrain(table: dict[str, Any] | None, base_dir: str | Path | None) -> list[TerrainPart]:
    if not table:
        return []
    table = dict(table)
    gen = table.get("generator", "kink")
    parts: list[TerrainPart] = []
    mats = {k: table.pop(k) for k in ("slope", "arc", "floor") if isinstance(table.get(k), dict)}
    walls = table.pop("walls", [])
    if gen == "kink":
        t = take_table(table, {"generator": "kink", "slope_deg": ..., "slope_length": ...,
                          "floor_length": ..., "arc_radius": 0.0, "arc_segments": 16}, "terrain")
        beta = _num("terrain.slope_deg", t["slope_deg"], Param("deg", "", lo=0.0, hi=90.0,
                                                                 lo_open=True))
        parts = kink_terrain(
            beta,
            _num("terrain.slope_length", t["slope_length"], POS),
            _num("terrain.floor_length", t["floor_length"], POS),
            _num("terrain.arc_radius", t["arc_radius"], Param("m", "", lo=0.0)),
            _int("terrain.arc_segments", t["arc_segments"], 1, 10000),
        )
    elif gen == "polyline":
        t = take_table(table, {"generator": "polyline", "points": None, "file": None,
                          "tag": "floor"}, "terrain")
        pts = _points("terrain", t["points"], t["file"], base_dir)
        parts = [TerrainPart("profile", pts, _tag("terrain.tag", t["tag"]))]
    elif gen == "lammps_bench":
        t = take_table(table, {"generator": "lammps_bench", "n_particles": ...}, "terrain")
        _x, _y, geo = lammps_bench_block(_int("terrain.n_particles", t["n_particles"], 10, 10**8))
        b = math.radians(geo["slope_deg"])
        parts = kink_terrain(geo["slope_deg"], -geo["x_left"] / math.cos(b), geo["x_right"])
        for name, xw in (("left_wall", geo["x_left"]), ("right_wall", geo["x_right"])):
            parts.append(TerrainPart(name, np.array([[xw, 0.0], [xw, geo["height"] + 10.0]])))
    elif gen == "none":
        take_table(table, {"generator": "none"}, "terrain")
    else:
        raise SceneError(
            f"terrain.generator = {gen!r}: valid generators: kink, polyline, lammps_bench, none"
        )
    for name, mat in mats.items():
        part = next((p for p in parts if p.name == name), None)
        if part is None:
            raise SceneError(f"terrain.{name}: this terrain has no part named {name!r}")
        part.material = _material(f"terrain.{name}", mat)
    for k, w in enumerate(walls):
        where = f"terrain.walls[{k}]"
        w = take_table(w, {"name": f"wall{k}", "points": ..., "tag": "other", "stiffness": None,
                      "restitution": None, "friction": None}, where)
        mat = {m: w[m] for m in ("stiffness", "restitution", "friction") if w[m] is not None}
        parts.append(TerrainPart(str(w["name"]), _points(where, w["points"], None, base_dir),
                                 _tag(f"{where}.tag", w["tag"]), _material(where, mat)))
    return parts


def _tag(key: str, tag: Any) -> str:
    if tag not in TAGS:
        raise SceneError(f"{key} = {tag!r}: valid tags: {', '.join(TAGS)}")
    return str(tag)


def _material(where: str, table: dict[str, Any]) -> dict[str, float]:
    params = {
        "stiffness": Param("N/m", "", lo=0.0, lo_open=True),
        "restitution": Param("-", "", lo=0.0, hi=1.0, lo_open=True),
        "friction": Param("-", "", lo=0.0),
    }
    out = {}
    for k, v in table.items():
        if k not in params:
            raise SceneError(f"{where}.{k} is not a valid key; valid keys: {', '.join(params)}")
        out[k] = params[k].check(f"{where}.{k}", v)
    return out


def _points(where: str, points: Any, file: Any, base_dir: str | Path | None) -> np.ndarray:
    if file is not None:
        path = Path(file)
        if not path.is_absolute() and base_dir is not None:
            path = Path(base_dir) / path
        if not path.is_file():
            raise SceneError(f"{where}.file = {str(file)!r}: file not found")
        try:
            pts = np.loadtxt(path, delimiter=",", comments="#", ndmin=2)
        except ValueError as err:
            raise SceneError(f"{where}.file = {str(file)!r}: not a two-column x,z file ({err})") from None
    elif points is not None:
        try:
            pts = np.asarray(points, dtype=float)
        except (TypeError, ValueError):
            raise SceneError(f"{where}.points = {points!r}: expected [[x, z], ...] in m") from None
    else:
        raise SceneError(f"{where}: give 'points' ([[x, z], ...] in m) or 'file'")
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2:
        raise SceneError(f"{where}.points: expected at least two [x, z] pairs, got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise SceneError(f"{where}.points: non-finite coordinate")
    if np.any(np.hypot(*np.diff(pts, axis=0).T) == 0):
        raise SceneError(f"{where}.points: repeated point (zero-length segment)")
    return pts


# ----------------------------------------------------------------------- particles
def _slope_of(terrain: list[TerrainPart], raw: dict[str, Any], where: str) -> float:
    t = raw.get("terrain") or {}
    if t.get("generator", "kink") != "kink" or "slope_deg" not in t:
        raise SceneError(f"{where}.on = 'slope' needs a kink terrain with terrain.slope_deg")
    return float(t["slope_deg"])


def _place_block(where: str, t: dict[str, Any], u: np.ndarray, v: np.ndarray, r: np.ndarray,
                 raw: dict[str, Any], terrain: list[TerrainPart]) -> tuple[np.ndarray, ...]:
    """Place a block given in its own frame (u along the length from the front, v up from
    its base): on the slope of a kink terrain, or free at ``origin`` rotated by
    ``angle_deg``.  Returns x, y, vx, vy.

    On the slope the block moves down-slope at ``speed``, or — with ``release_height`` H —
    at the speed it would have after sliding without friction from rest with its front at
    height H: U = sqrt(2 g (H − s₀ sin β)), s₀ the front's distance along the slope (our
    shortcut for the frictionless slopes of Zhao et al.: the pre-impact slide is skipped,
    the impact is the same).
    """
    speed = _num(f"{where}.speed", t["speed"], Param("m/s", "", lo=0.0))
    if t["on"] == "slope":
        beta = _slope_of(terrain, raw, where)
        if (t["front_distance"] is None) == (t["drop_height"] is None):
            raise SceneError(f"{where}: give exactly one of front_distance or drop_height (m)")
        if t["front_distance"] is not None:
            s0 = _num(f"{where}.front_distance", t["front_distance"], Param("m", "", lo=0.0))
        else:
            h = _num(f"{where}.drop_height", t["drop_height"], Param("m", "", lo=0.0))
            s0 = h / math.sin(math.radians(beta))
        gap = _num(f"{where}.gap", t["gap"], Param("m", "", lo=0.0))
        b = math.radians(beta)
        if t.get("release_height") is not None:
            hr = _num(f"{where}.release_height", t["release_height"], Param("m", "", lo=0.0))
            g = float(((raw.get("effects") or {}).get("gravity") or {}).get(
                "g", REGISTRY["gravity"].params["g"].default))
            drop = hr - s0 * math.sin(b)
            if drop < 0:
                raise SceneError(
                    f"{where}.release_height = {hr:g} m is below the block front's height "
                    f"{s0 * math.sin(b):g} m: valid range [{s0 * math.sin(b):g}, inf)")
            speed = math.sqrt(2.0 * g * drop)
        # the block's front edge lies front_distance up the slope, its bottom row on it
        x, y = place_on_slope(u, v, r, beta, s0, gap)
        vx = np.full(len(u), speed * math.cos(b))
        vy = np.full(len(u), -speed * math.sin(b))
    elif t["on"] == "free":
        if t["origin"] is None:
            raise SceneError(f"{where}.origin is missing: give [x, y] in m for on = 'free'")
        ox, oy = (float(c) for c in t["origin"])
        a = math.radians(float(t["angle_deg"]))
        x = ox + u * math.cos(a) - v * math.sin(a)
        y = oy + u * math.sin(a) + v * math.cos(a)
        vx = np.full(len(u), speed * math.cos(a))
        vy = np.full(len(u), speed * math.sin(a))
    else:
        raise SceneError(f"{where}.on = {t['on']!r}: valid values: slope, free")
    return x, y, vx, vy


def _particles(gname: str, table: dict[str, Any], gid: int, terrain: list[TerrainPart],
               raw: dict[str, Any], rng: np.random.Generator,
               base_dir: str | Path | None, frames: dict[str, Any]) -> Particles:
    where = f"particles.{gname}"
    gen = table.get("generator")
    dens = Param("kg/m^3", "", lo=0.0, lo_open=True)
    if gen == "list":
        t = take_table(table, {"generator": "list", "x": ..., "y": ..., "radius": ..., "vx": 0.0,
                          "vy": 0.0, "omega": 0.0, "density": ..., "mobile": True,
                          "bonded": True}, where)
        try:
            x = np.atleast_1d(np.asarray(t["x"], dtype=float))
        except (TypeError, ValueError):
            raise SceneError(f"{where}.x = {t['x']!r}: expected a list of numbers (m)") from None
        if x.ndim != 1 or x.shape[0] == 0:
            raise SceneError(f"{where}.x: expected a non-empty list of numbers (m)")
        n = x.shape[0]

        def col(k: str, p: Param | None = None) -> np.ndarray:
            try:
                a = np.broadcast_to(np.asarray(t[k], dtype=float), (n,)).copy()
            except (TypeError, ValueError):
                raise SceneError(f"{where}.{k} = {t[k]!r}: expected a number or a list of "
                                 f"{n} numbers") from None
            if not np.all(np.isfinite(a)):
                raise SceneError(f"{where}.{k} = {t[k]!r}: non-finite value; valid: finite "
                                 "numbers")
            if p is not None:
                for v in a:
                    p.check(f"{where}.{k}", float(v))
            return a

        x = col("x")
        y, r = col("y"), col("radius", POS)
        vx, vy, w, rho = col("vx"), col("vy"), col("omega"), col("density", dens)
        mobile = np.broadcast_to(np.asarray(t["mobile"], dtype=bool), (n,)).copy()
    elif gen == "hex_block":
        t = take_table(table, {"generator": "hex_block", "n_particles": ..., "radius": ...,
                          "polydispersity": 0.0, "density": ..., "aspect": 2.0, "on": "slope",
                          "front_distance": None, "drop_height": None, "gap": 0.0,
                          "speed": 0.0, "origin": None, "angle_deg": 0.0, "bonded": True}, where)
        n = _int(f"{where}.n_particles", t["n_particles"], 1, 10**8)
        r0 = _num(f"{where}.radius", t["radius"], POS)
        poly = _num(f"{where}.polydispersity", t["polydispersity"], Param("-", "", lo=0.0, hi=0.9))
        aspect = _num(f"{where}.aspect", t["aspect"], Param("-", "", lo=0.0, lo_open=True))
        u, v, r = hex_lattice_block(n, r0, aspect, poly, rng)
        t.setdefault("release_height", None)
        x, y, vx, vy = _place_block(where, t, u, v, r, raw, terrain)
        n = len(x)
        w = np.zeros(n)
        rho = np.full(n, _num(f"{where}.density", t["density"], dens))
        mobile = np.ones(n, bool)
    elif gen == "bonded_block":
        from dem.packing import dense_block

        t = take_table(table, {"generator": "bonded_block", "length": ..., "height": ...,
                          "r_min": ..., "r_max": ..., "density": ..., "method": "tangency",
                          "on": "slope", "front_distance": None, "drop_height": None,
                          "release_height": None, "gap": 0.0, "speed": 0.0, "origin": None,
                          "angle_deg": 0.0, "bonded": True, "joints": None,
                          "joint_spacing": None, "joint_family": None,
                          "joint_construction": None, "joint_gouge_porosity": None}, where)
        length = _num(f"{where}.length", t["length"], POS)
        height = _num(f"{where}.height", t["height"], POS)
        rmin = _num(f"{where}.r_min", t["r_min"], POS)
        rmax = _num(f"{where}.r_max", t["r_max"], POS)
        if rmin > rmax:
            raise SceneError(f"{where}.r_min = {rmin:g} exceeds {where}.r_max = {rmax:g} (m)")
        try:
            pk = dense_block(length, height, rmin, rmax, rng=rng, method=str(t["method"]))
        except ValueError as err:
            raise SceneError(f"{where}: {err}") from None
        u, v, r = pk.u, pk.v, pk.r
        gouge = None
        if t["joint_gouge_porosity"] is not None:  # loose gouge in the joint bands
            from dem.joint_bands import gouge_from_table

            try:
                gouge = gouge_from_table(t, u, v, r, length, height,
                                         int(raw.get("run", {}).get("seed", 1)))
            except ValueError as err:
                raise SceneError(f"{where}: {err}") from None
            r = gouge.radius
        x, y, vx, vy = _place_block(where, t, u, v, r, raw, terrain)
        n = len(x)
        w = np.zeros(n)
        rho = np.full(n, _num(f"{where}.density", t["density"], dens))
        mobile = np.ones(n, bool)
        frames[gname] = {"u": u, "v": v, "length": length, "height": height,
                         "porosity": pk.porosity}
        if gouge is not None:
            frames[gname]["gouge"] = gouge.summary()
    elif gen == "burst":
        t = take_table(table, {"generator": "burst", "n_particles": ..., "radius": ...,
                          "density": ..., "ejection_speed": ..., "mass_speed": 0.0,
                          "directions": "even", "placement": "corner"}, where)
        n = _int(f"{where}.n_particles", t["n_particles"], 1, 10**8)
        r0 = _num(f"{where}.radius", t["radius"], POS)
        beta = _slope_of(terrain, raw, where)
        vej = _num(f"{where}.ejection_speed", t["ejection_speed"], Param("m/s", "", lo=0.0))
        u_mass = _num(f"{where}.mass_speed", t["mass_speed"], Param("m/s", "", lo=0.0))
        if t["directions"] not in ("even", "random"):
            raise SceneError(f"{where}.directions = {t['directions']!r}: valid values: even, random")
        if t["placement"] not in ("corner", "sectors"):
            raise SceneError(f"{where}.placement = {t['placement']!r}: valid values: corner, sectors")
        ux = u_mass * math.cos(math.radians(beta))
        x, y, vx, vy = burst_at_kink(n, r0, beta, vej, (ux, 0.0), t["directions"], rng,
                                     t["placement"])
        r = np.full(n, r0)
        w = np.zeros(n)
        rho = np.full(n, _num(f"{where}.density", t["density"], dens))
        mobile = np.ones(n, bool)
    elif gen == "lammps_bench":
        t = take_table(table, {"generator": "lammps_bench", "n_particles": ...,
                          "density": 4.0 / math.pi}, where)
        n_t = _int(f"{where}.n_particles", t["n_particles"], 10, 10**8)
        x, y, _geo = lammps_bench_block(n_t)
        n = len(x)
        r = np.full(n, 0.5)
        vx, vy, w = np.zeros(n), np.zeros(n), np.zeros(n)
        rho = np.full(n, _num(f"{where}.density", t["density"], dens))
        mobile = np.ones(n, bool)
    else:
        raise SceneError(
            f"{where}.generator = {gen!r}: valid generators: list, hex_block, bonded_block, burst, "
            "lammps_bench"
        )
    bonded = t.get("bonded", False)
    if not isinstance(bonded, bool):
        raise SceneError(f"{where}.bonded = {bonded!r}: expected true or false")
    return Particles(x=np.asarray(x, float), y=np.asarray(y, float), radius=np.asarray(r, float),
                     vx=np.asarray(vx, float), vy=np.asarray(vy, float),
                     omega=np.asarray(w, float), density=np.asarray(rho, float),
                     mobile=np.asarray(mobile, bool), group=np.full(len(x), gid, np.int64),
                     bondable=np.full(len(x), bonded, bool))


# -------------------------------------------------------------------- named scenes
def scene_names() -> list[str]:
    """Names of the scenes shipped with rockboost (``dem/scenes/*.toml``).

    Examples
    --------
    >>> "s1_kink" in scene_names()
    True
    """
    return sorted(p.name[:-5] for p in resources.files("dem.scenes").iterdir()
                  if p.name.endswith(".toml"))


def _set_path(table: dict[str, Any], path: str, value: Any) -> None:
    """Set ``table[a][b]... = value`` for ``path = "a.b..."``; integer keys index lists."""
    keys = path.split(".")
    cur: Any = table
    for k in keys[:-1]:
        if isinstance(cur, list) and k.isdigit() and int(k) < len(cur):
            cur = cur[int(k)]
            continue
        nxt = cur.get(k) if isinstance(cur, dict) else None
        if not isinstance(nxt, dict | list):
            raise SceneError(f"override {path!r}: the scene has no table {k!r}")
        cur = nxt
    if isinstance(cur, list):
        cur[int(keys[-1])] = value
    else:
        cur[keys[-1]] = value


def _drop_other_length(table: dict[str, Any], path: str) -> None:
    """An override of ``run.duration`` or ``run.n_steps`` replaces the other one."""
    keys = path.split(".")
    run = table.get("run")
    if len(keys) == 2 and keys[0] == "run" and keys[1] in RUN_LENGTH_KEYS and isinstance(run, dict):
        for other in RUN_LENGTH_KEYS:
            if other != keys[1]:
                run.pop(other, None)


def override_aliases(table: dict[str, Any]) -> dict[str, str | list[str]]:
    """The shortcuts :func:`load_scene` accepts for a scene table: its ``[overrides]``
    (name → key path or list of paths) and ``duration``, ``dt``, ``seed``, ``n_steps``.

    Examples
    --------
    >>> override_aliases({"overrides": {"slope_deg": "terrain.slope_deg"}})["slope_deg"]
    'terrain.slope_deg'
    """
    declared = table.get("overrides") or {}
    if not isinstance(declared, dict):
        raise SceneError(f"overrides = {declared!r}: expected a table of name = key path")
    for name, paths in declared.items():
        if not (isinstance(paths, str) or (isinstance(paths, list) and paths
                                           and all(isinstance(q, str) for q in paths))):
            raise SceneError(f"overrides.{name} = {paths!r}: expected a key path such as "
                             "'terrain.slope_deg' or a list of them")
    aliases = dict(declared)
    aliases.setdefault("duration", "run.duration")
    aliases.setdefault("dt", "run.dt")
    aliases.setdefault("seed", "run.seed")
    aliases.setdefault("n_steps", "run.n_steps")
    return aliases


_NOT_SET = object()


def _get_path(table: Any, path: str) -> Any:
    cur = table
    for k in path.split("."):
        if isinstance(cur, list) and k.isdigit() and int(k) < len(cur):
            cur = cur[int(k)]
        elif isinstance(cur, dict) and k in cur:
            cur = cur[k]
        else:
            return _NOT_SET
    return cur


def scene_value(table: dict[str, Any], name: str) -> Any:
    """The value of a scene parameter, named as :func:`load_scene` overrides name it.

    ``name`` is a shortcut of the scene (:func:`override_aliases`; a shortcut that sets
    several keys gives the first one's value) or a key path with dots or double
    underscores (``effects__friction__mu``).  A key the table leaves out gives its
    declared default (an effect parameter's :class:`~dem.effects.base.Param` default,
    a ``[run]`` default); ``run.dt = "auto"`` stays ``"auto"`` (the step a run used is in
    its ``meta["dt"]``).  Raises :class:`KeyError` naming the valid shortcuts otherwise.

    Examples
    --------
    >>> t = {"overrides": {"slope_deg": "terrain.slope_deg"},
    ...      "terrain": {"slope_deg": 60.0}, "effects": {"friction": {}}}
    >>> scene_value(t, "slope_deg"), scene_value(t, "effects__friction__stiffness_ratio")
    (60.0, 0.2857142857142857)
    """
    aliases = override_aliases(table)
    if name in aliases:
        paths = aliases[name]
        path = paths if isinstance(paths, str) else paths[0]
    elif "__" in name or "." in name:
        path = name.replace("__", ".")
    else:
        raise KeyError(f"{name!r} is not a parameter shortcut of this scene; valid: "
                       f"{', '.join(sorted(aliases))} (or a key path such as "
                       "effects__friction__mu)")
    val = _get_path(table, path)
    if val is not _NOT_SET:
        return val
    keys = path.split(".")
    if (len(keys) == 3 and keys[0] == "effects" and keys[1] in REGISTRY
            and keys[1] in (table.get("effects") or {})):
        p = REGISTRY[keys[1]].params.get(keys[2])
        if p is not None and p.default is not None:
            return p.default
    if len(keys) == 2 and keys[0] == "run" and RUN_KEYS.get(keys[1], ...) not in (..., None):
        return RUN_KEYS[keys[1]]
    raise KeyError(f"{name!r}: the scene has no {path!r} and it has no default")


def load_scene(path_or_name: str | Path | dict[str, Any], **overrides: Any) -> Scene:
    """Load and validate a scene: a TOML path, a shipped scene name, or a table.

    Overrides are either the scene's declared shortcuts (its ``[overrides]`` table,
    e.g. ``slope_deg=70`` or ``n_particles=400``), ``duration``/``dt``/``seed``
    (run control), or any key path written with double underscores
    (``effects__friction__mu=0.3``).

    Examples
    --------
    >>> import dem
    >>> s = dem.load_scene("s1_kink", slope_deg=70, n_particles=50)
    >>> s.n_particles, s.raw["terrain"]["slope_deg"]
    (50, 70)
    """
    base_dir: Path | None = None
    if isinstance(path_or_name, dict):
        table = copy.deepcopy(path_or_name)
    else:
        p = Path(path_or_name)
        if p.suffix == ".toml" or p.exists():
            if not p.is_file():
                raise SceneError(f"scene file {str(p)!r} not found")
            base_dir = p.resolve().parent
            text = p.read_text()
        else:
            name = str(path_or_name)
            if name not in scene_names():
                raise SceneError(
                    f"scene {name!r} is neither a file nor a shipped scene; shipped scenes: "
                    f"{', '.join(scene_names())}"
                )
            res = resources.files("dem.scenes") / f"{name}.toml"
            text = res.read_text()
            base_dir = Path(str(resources.files("dem.scenes")))
        try:
            table = tomllib.loads(text)
        except tomllib.TOMLDecodeError as err:
            raise SceneError(f"scene {str(path_or_name)!r}: invalid TOML: {err}") from None
    aliases = override_aliases(table)
    for key, value in overrides.items():
        if key in aliases:
            paths = aliases[key]
            paths = [paths] if isinstance(paths, str) else paths
        elif "__" in key:
            paths = [key.replace("__", ".")]
        else:
            paths = None
        if paths is not None:
            for path in paths:
                _drop_other_length(table, path)
                _set_path(table, path, value)
        else:
            raise SceneError(
                f"override {key}={value!r} is not known for this scene; valid overrides: "
                f"{', '.join(sorted(aliases))} (or a key path such as effects__friction__mu)"
            )
    return Scene.from_dict(table, base_dir=base_dir)
