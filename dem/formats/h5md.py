"""``trajectory.h5`` in the H5MD 1.1 layout (HDF5 for molecular data), and its reader.

Layout (every dataset has a ``units`` attribute and the H5MD units module's ``unit``,
both the declared SI units, "1" for a dimensionless quantity)::

    h5md/                     version [1, 1]; author/ (name), creator/ (name, version),
                              modules/units/ (version [1, 0], system "SI")
    particles/disks/          the disks of all particle sets (only with snapshots)
        box/                  dimension 2, boundary ["none", "none"]
        position/             step [F], time [F] (s), value [F, N, 2] (m)
        velocity/             value [F, N, 2] (m/s)
        species               particle-set index of each disk (names: attribute
                              ``names``); constant fields are one dataset [N]
        mass, radius, omega, stress_proxy, ...
                              the other snapshot fields: a dataset [N] when constant
                              over the run, else a group step/time/value [F, N]
    connectivity/bonds        [n_bonds, 2] disk indices (attribute particles_group)
    connectivity/bond_broken/ step, time, value [F, n_bonds] (bonds effect)
    observables/<series>/     step [S], time [S] (s), value [S]: one per series
    parameters/               attributes scene_json, meta_json (the scene table and
                              the run's metadata), series_order, snapshot_fields

F is the number of snapshots, N of disks, S of samples; ``step`` is the time step of
the sample (t / dt rounded).  Nothing of the result is lost: :func:`read_h5md` gives
back the :class:`~dem.observe.Result` (series, snapshots, bonds, scene, meta).  Read it
with h5py (``f["observables/kinetic/value"][:]``) or any H5MD reader.  ``h5py`` (extra
``rockboost[io]``) is imported only when called.

Examples
--------
>>> import dem, tempfile, os
>>> r = dem.run(dem.load_scene("free_fall"), progress=False)
>>> p = write_h5md(r, os.path.join(tempfile.mkdtemp(), "t.h5"))
>>> bool((read_h5md(p).series["py"] == r.series["py"]).all())
True
"""

from __future__ import annotations

import getpass
import json
from pathlib import Path
from typing import Any

import numpy as np

from dem.formats import INSTALL_IO
from dem.formats.fields import group_names, snapshot_fields
from dem.formats.netcdf import cf_units

#: name of the H5MD particle group holding the disks
PARTICLES = "disks"
_VECTORS = {"position": ("x", "y"), "velocity": ("vx", "vy")}


def _h5py() -> Any:
    try:
        import h5py
    except ImportError:
        raise ImportError(f"HDF5 output needs h5py, which is not installed: {INSTALL_IO}") \
            from None
    return h5py


def _units(obj: Any, units: str | None) -> None:
    u = cf_units(units)
    obj.attrs["units"] = u
    obj.attrs["unit"] = u


def _json(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(type(o))


def _time_group(parent: Any, name: str, step: np.ndarray, time: np.ndarray,
                value: np.ndarray, units: str | None) -> Any:
    g = parent.create_group(name)
    _units(g.create_dataset("step", data=step), "1")
    _units(g.create_dataset("time", data=time), "s")
    _units(g.create_dataset("value", data=value), units)
    return g


def write_h5md(result: Any, path: str | Path, author: str | None = None) -> Path:
    """Write ``result`` to the HDF5 file ``path`` in the layout of the module docstring.

    ``author`` (H5MD ``h5md/author/name``) defaults to the login name.

    Examples
    --------
    >>> import dem, tempfile, os, h5py
    >>> r = dem.run(dem.load_scene("free_fall"), progress=False)
    >>> with h5py.File(write_h5md(r, os.path.join(tempfile.mkdtemp(), "t.h5"))) as f:
    ...     f["observables/kinetic/value"].attrs["units"], f["h5md"].attrs["version"].tolist()
    ('J', [1, 1])
    """
    h5py = _h5py()
    path = Path(path)
    meta, series = result.meta, result.series
    dt = float(meta.get("dt") or 0.0)

    def steps(t: np.ndarray) -> np.ndarray:
        return (np.rint(t / dt) if dt > 0 else np.arange(len(t))).astype(np.int64)

    fields = snapshot_fields()
    with h5py.File(path, "w") as f:
        h = f.create_group("h5md")
        h.attrs["version"] = np.array([1, 1], dtype=np.int32)
        if author is None:
            try:
                author = getpass.getuser()
            except (KeyError, OSError):  # pragma: no cover - no login name
                author = "unknown"
        h.create_group("author").attrs["name"] = author
        c = h.create_group("creator")
        c.attrs["name"] = "rockboost"
        c.attrs["version"] = str(meta.get("rockboost_version")
                                 or meta.get("versions", {}).get("rockboost", "unknown"))
        u = h.create_group("modules").create_group("units")
        u.attrs["version"] = np.array([1, 0], dtype=np.int32)
        u.attrs["system"] = "SI"

        par = f.create_group("parameters")
        par.attrs["scene_json"] = json.dumps(result.scene, default=_json)
        par.attrs["meta_json"] = json.dumps(meta, default=_json)
        par.attrs["series_order"] = json.dumps(list(series))
        snaps = result.snapshots
        par.attrs["snapshot_fields"] = json.dumps(list(snaps[0]) if snaps else [])

        obs = f.create_group("observables")
        t = np.asarray(series["t"], dtype=float)
        units = result.units
        for name, values in series.items():
            if name != "t":
                _time_group(obs, name, steps(t), t, np.asarray(values), units.get(name))

        if snaps:
            ts = np.array([float(s["t"]) for s in snaps])
            st = steps(ts)
            p = f.create_group("particles").create_group(PARTICLES)
            box = p.create_group("box")
            box.attrs["dimension"] = np.int32(2)
            box.attrs["boundary"] = np.array([b"none", b"none"])
            for name, (kx, ky) in _VECTORS.items():
                value = np.stack([np.column_stack([s[kx], s[ky]]) for s in snaps])
                _time_group(p, name, st, ts, value, fields[kx][0])
            for key in snaps[0]:
                if key in ("t", "x", "y", "vx", "vy", "bond_broken"):
                    continue
                stack = np.stack([np.asarray(s[key]) for s in snaps])
                name = "species" if key == "group" else key
                fu = fields.get(key, (None, ""))[0]
                if (stack == stack[0]).all():
                    obj = p.create_dataset(name, data=stack[0])
                    _units(obj, fu)
                else:
                    obj = _time_group(p, name, st, ts, stack, fu)
                obj.attrs["long_name"] = fields.get(key, ("", ""))[1]
            if "species" in p:
                p["species"].attrs["names"] = json.dumps(group_names(result))
            if result.bonds:
                con = f.create_group("connectivity")
                pairs = np.column_stack([result.bonds["i"], result.bonds["j"]])
                b = con.create_dataset("bonds", data=pairs)
                _units(b, "1")
                b.attrs["particles_group"] = p.ref
                if "bond_broken" in snaps[0]:
                    broken = np.stack([np.asarray(s["bond_broken"]) for s in snaps])
                    g = _time_group(con, "bond_broken", st, ts, broken, "1")
                    g.attrs["particles_group"] = p.ref
    return path


def read_h5md(path: str | Path) -> Any:
    """The :class:`~dem.observe.Result` stored by :func:`write_h5md` in ``path``.

    Examples
    --------
    >>> import dem, tempfile, os
    >>> r = dem.run(dem.load_scene("free_fall"), progress=False)
    >>> back = read_h5md(write_h5md(r, os.path.join(tempfile.mkdtemp(), "t.h5")))
    >>> list(back.series) == list(r.series), back.meta["scene_hash"] == r.meta["scene_hash"]
    (True, True)
    """
    from dem.observe import Result, new_series

    h5py = _h5py()
    with h5py.File(Path(path), "r") as f:
        par = f["parameters"].attrs
        meta, scene = json.loads(par["meta_json"]), json.loads(par["scene_json"])
        series = new_series(meta.get("scene_name", ""), tuple(meta.get("effects", ())))
        obs = f["observables"]
        for name in json.loads(par["series_order"]):
            if name == "t":
                first = next(iter(obs.values()), None)
                series["t"] = first["time"][:] if first is not None else np.zeros(0)
            else:
                series[name] = obs[name]["value"][:]
        snaps: list[dict[str, np.ndarray]] = []
        keys = json.loads(par["snapshot_fields"])
        bonds: dict[str, np.ndarray] = {}
        if "connectivity" in f and "bonds" in f["connectivity"]:
            pairs = f["connectivity/bonds"][:]
            bonds = {"i": pairs[:, 0].copy(), "j": pairs[:, 1].copy()}
        if keys:
            p = f["particles"][PARTICLES]
            ts = p["position/time"][:]
            pos, vel = p["position/value"][:], p["velocity/value"][:]
            for k in range(len(ts)):
                snap: dict[str, np.ndarray] = {}
                for key in keys:
                    if key == "t":
                        snap[key] = np.array(ts[k])
                    elif key in ("x", "y"):
                        snap[key] = pos[k, :, "xy".index(key)]
                    elif key in ("vx", "vy"):
                        snap[key] = vel[k, :, ("vx", "vy").index(key)]
                    elif key == "bond_broken":
                        snap[key] = f["connectivity/bond_broken/value"][k]
                    else:
                        obj = p["species" if key == "group" else key]
                        snap[key] = obj["value"][k] if isinstance(obj, h5py.Group) else obj[:]
                snaps.append(snap)
    return Result(series=series, snapshots=snaps, scene=scene, meta=meta, bonds=bonds)
