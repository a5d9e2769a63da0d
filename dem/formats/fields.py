"""What the outputs of a result are: units and one-line descriptions of its series and
snapshot fields (taken from the declarations, :func:`dem.effects.series_info`), and the
names of its particle sets.

Examples
--------
>>> snapshot_fields()["x"]
('m', 'disk centre x')
"""

from __future__ import annotations

from typing import Any

from dem.effects import REGISTRY, series_info
from dem.effects.base_outputs import BASE_OUTPUTS


def snapshot_fields() -> dict[str, tuple[str, str]]:
    """Every declared snapshot field: name → (units, one-line description).

    Examples
    --------
    >>> snapshot_fields()["stress_proxy"][0]
    'Pa'
    """
    out = {o.name: (o.units, o.doc) for o in BASE_OUTPUTS if o.kind == "snapshot"}
    for cls in REGISTRY.values():
        for o in cls.outputs_of("snapshot"):
            out[o.name] = (o.units, o.doc)
    return out


def group_names(result: Any) -> list[str]:
    """Names of the result's particle sets, in the order of their index (the snapshots'
    ``group`` field).

    Examples
    --------
    >>> import dem
    >>> group_names(dem.run(dem.load_scene("free_fall"), progress=False))
    ['ball']
    """
    return list((result.scene or {}).get("particles", {}))


def per_group_series(result: Any) -> dict[str, dict[str, str]]:
    """The per-set series of a result grouped by their declaration: pattern (e.g.
    ``px_<group>``) → {group name → series name}.

    Examples
    --------
    >>> import dem
    >>> per_group_series(dem.run(dem.load_scene("free_fall"), progress=False))
    {'px_<group>': {'ball': 'px_ball'}, 'py_<group>': {'ball': 'py_ball'}}
    """
    out: dict[str, dict[str, str]] = {}
    for pattern in series_info():
        head, sep, tail = pattern.partition("<group>")
        if not sep:
            continue
        found = {g: f"{head}{g}{tail}" for g in group_names(result)
                 if f"{head}{g}{tail}" in result.series}
        if found:
            out[pattern] = found
    return out


def series_doc(name: str) -> str:
    """One-line description of the series ``name`` (``px_<set>`` included; "" if no
    declaration has it).

    Examples
    --------
    >>> series_doc("kinetic")
    'kinetic energy of the mobile disks, translation + rotation'
    """
    info = series_info()
    if name in info:
        return info[name].doc
    for pattern, i in info.items():
        head, sep, tail = pattern.partition("<group>")
        if sep and name.startswith(head) and name.endswith(tail) and len(name) > len(head + tail):
            return i.doc
    return ""
