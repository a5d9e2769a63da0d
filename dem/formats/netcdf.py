"""The series of a result as a labelled :class:`xarray.Dataset`, and ``series.nc``.

Layout (CF conventions where they apply):

* coordinate ``time`` (s) — the sample times; ``group`` — the particle-set names when
  the run has per-set series;
* one variable per series, on ``time``, with ``units`` (the declared SI units; "1" for
  a dimensionless one, as CF writes it) and ``long_name`` (the declared one-line doc);
* the per-set series (``px_<group>`` ...) as one variable each on ``(time, group)``,
  named ``px_by_group`` ...;
* global attributes: ``scene_name``, ``scene_hash``, ``effects``, ``dt`` (s), ``steps``,
  ``seed``, ``n_particles``, ``complete``, the scene's shortcut parameters as
  ``param_<name>``, the whole scene table as JSON (``scene_json``), the package
  version and, from a checkout, ``git_commit`` / ``git_dirty``.

``xarray`` is imported only when called (extra ``rockboost[io]``).  ``series.nc`` is
netCDF-4 written by the ``h5netcdf`` (or ``netCDF4``) engine, netCDF-3 by ``scipy``
where neither is installed.  Read it with ``xarray.open_dataset("series.nc")``.

Examples
--------
>>> import dem
>>> ds = to_dataset(dem.run(dem.load_scene("free_fall"), progress=False))
>>> ds["kinetic"].attrs["units"], ds["px_by_group"].dims
('J', ('time', 'group'))
"""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from dem.formats import INSTALL_IO
from dem.formats.fields import per_group_series, series_doc

#: netCDF engines of xarray in the order tried
ENGINES = ("h5netcdf", "netCDF4", "scipy")


def _xarray() -> Any:
    try:
        import xarray
    except ImportError:
        raise ImportError(f"the xarray output needs xarray, which is not installed: "
                          f"{INSTALL_IO}") from None
    return xarray


def cf_units(units: str | None) -> str:
    """Declared units as CF writes them ("-" → "1"; "" when unknown).

    Examples
    --------
    >>> cf_units("kg m/s"), cf_units("-"), cf_units(None)
    ('kg m/s', '1', '')
    """
    if units is None:
        return ""
    return "1" if units == "-" else units


def _attr(value: Any) -> Any:
    """A value netCDF can hold as an attribute (None → dropped by the caller)."""
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, int | float | str | np.integer | np.floating):
        return value
    arr = np.asarray(value) if isinstance(value, list | tuple) else None
    if arr is not None and arr.dtype.kind in "if" and arr.ndim == 1:
        return arr
    return json.dumps(value, default=str)


def global_attrs(result: Any) -> dict[str, Any]:
    """The global attributes of the dataset (see the module docstring).

    Examples
    --------
    >>> import dem
    >>> a = global_attrs(dem.run(dem.load_scene("free_fall"), progress=False))
    >>> a["scene_name"], a["param_duration"]
    ('free_fall', 0.5)
    """
    meta = result.meta
    attrs: dict[str, Any] = {
        "Conventions": "CF-1.10",
        "title": f"rockboost DEM run of scene {meta.get('scene_name', '')}",
        "source": f"rockboost {meta.get('rockboost_version') or meta.get('versions', {}).get('rockboost', 'unknown')}",
    }
    for key in ("scene_name", "scene_hash", "seed", "n_particles", "dt", "dt_critical",
                "steps", "complete", "threads"):
        if meta.get(key) is not None:
            attrs[key] = meta[key]
    attrs["effects"] = ", ".join(meta.get("effects", ()))
    git = meta.get("git")
    if git:
        attrs["git_commit"], attrs["git_dirty"] = git["commit"], git["dirty"]
    names = ["duration", "seed", *(result.scene.get("overrides") or {})]
    for name in dict.fromkeys(names):
        value = result.param(name, default=None)
        if value is not None:
            attrs[f"param_{name}"] = value
    attrs["scene_json"] = json.dumps(result.scene, default=str)
    out = {}
    for k, v in attrs.items():
        v = _attr(v)
        if isinstance(v, float) and not math.isfinite(v):
            v = str(v)
        out[k] = v
    return out


def to_dataset(result: Any) -> Any:
    """The series of ``result`` as an :class:`xarray.Dataset` (layout: module docstring).

    Raises :class:`ImportError` naming the install command when xarray is missing.

    Examples
    --------
    >>> import dem
    >>> ds = to_dataset(dem.run(dem.load_scene("free_fall"), progress=False))
    >>> ds["time"].attrs["units"], float(ds["time"][-1])
    ('s', 0.5)
    >>> ds["px_by_group"].sel(group="ball").attrs["units"]
    'kg m/s'
    """
    xr = _xarray()
    series, units = result.series, result.units
    t = np.asarray(series["t"], dtype=float)
    coords: dict[str, Any] = {"time": ("time", t, {"units": "s", "long_name": series_doc("t"),
                                                    "standard_name": "time", "axis": "T"})}
    grouped = per_group_series(result)
    in_groups = {name for found in grouped.values() for name in found.values()}
    data: dict[str, Any] = {}
    for name, values in series.items():
        if name == "t" or name in in_groups:
            continue
        data[name] = ("time", np.asarray(values),
                      {"units": cf_units(units.get(name)), "long_name": series_doc(name)})
    if grouped:
        groups = list(dict.fromkeys(g for found in grouped.values() for g in found))
        coords["group"] = ("group", np.array(groups, dtype=str),
                           {"long_name": "particle set (scene [particles.<name>])"})
        for pattern, found in grouped.items():
            block = np.full((t.size, len(groups)), np.nan)
            for k, g in enumerate(groups):
                if g in found:
                    block[:, k] = series[found[g]]
            first = next(iter(found.values()))
            name = pattern.replace("_<group>", "_by_group").replace("<group>", "by_group")
            data[name] = (("time", "group"), block,
                          {"units": cf_units(units.get(first)), "long_name": series_doc(first),
                           "series_pattern": pattern})
    return xr.Dataset(data, coords=coords, attrs=global_attrs(result))


def netcdf_engine() -> str:
    """The first installed engine of :data:`ENGINES` (scipy comes with rockboost).

    Examples
    --------
    >>> netcdf_engine() in ENGINES
    True
    """
    for engine in ENGINES:
        if importlib.util.find_spec(engine) is not None:
            return engine
    return "scipy"  # pragma: no cover - scipy is a dependency


def write_netcdf(result: Any, path: str | Path) -> Path:
    """Write :func:`to_dataset` of ``result`` to the netCDF file ``path``.

    Examples
    --------
    >>> import dem, tempfile, os, xarray
    >>> p = write_netcdf(dem.run(dem.load_scene("free_fall"), progress=False),
    ...                  os.path.join(tempfile.mkdtemp(), "series.nc"))
    >>> with xarray.open_dataset(p) as ds:
    ...     ds["potential"].attrs["units"], ds.attrs["scene_name"]
    ('J', 'free_fall')
    """
    path = Path(path)
    to_dataset(result).to_netcdf(path, engine=netcdf_engine())
    return path
