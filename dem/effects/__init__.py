"""The physics terms a scene can name, one module each, and what they produce.

``REGISTRY`` maps the name used in ``[effects.<name>]`` to the effect class, in the
canonical order in which the kernel splices their code (independent of the order
in a scene file, so that equal scenes share one compiled kernel).  A new effect is one
new module: a subclass of :class:`Effect` passed to :func:`register_effect`.

What a run reports is declared, not hard-coded: the outputs every run has
(:data:`~dem.effects.base_outputs.BASE_OUTPUTS`) and each effect's
:attr:`Effect.outputs`.  :func:`series_info` lists every series with its units, doc and
the effect it needs; the engine samples, snapshots and reports exactly these.

Examples
--------
>>> list(REGISTRY)[:3]
['gravity', 'contact', 'friction']
>>> series_info()["w_ext"]
SeriesInfo(units='J', doc='work done by the moving terrain on the disks', effect='base_shaking')
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, NamedTuple

from dem.effects.base import Effect, Output, Param, SceneError, View, accumulated
from dem.effects.base_outputs import BASE_OUTPUTS
from dem.effects.base_shaking import BaseShaking
from dem.effects.bonds import Bonds
from dem.effects.contact import Contact
from dem.effects.friction import Friction
from dem.effects.gravity import Gravity
from dem.effects.local_damping import LocalDamping
from dem.effects.stress_proxy import StressProxy
from dem.effects.terrain import Terrain

REGISTRY: dict[str, type[Effect]] = {
    cls.name: cls
    for cls in (Gravity, Contact, Friction, BaseShaking, Terrain, Bonds, StressProxy,
                LocalDamping)
}


class SeriesInfo(NamedTuple):
    """Units, one-line doc and the effect a series needs (None: every run has it)."""

    units: str
    doc: str
    effect: str | None


def register_effect(cls: type[Effect], *, replace: bool = False) -> type[Effect]:
    """Add an effect class to :data:`REGISTRY` (after the shipped ones), so that scenes may
    name it in ``[effects.<name>]``; returns ``cls`` (usable as a class decorator).

    Nothing else needs editing: the kernel splices its fragments and allocates its
    accumulators and per-disk fields, the engine samples its declared outputs.

    Raises :class:`ValueError` when the name is empty or already taken (unless
    ``replace``, which keeps the effect's place in the order), or when one of its
    series names is already declared by another effect.

    Examples
    --------
    >>> from typing import ClassVar
    >>> class Tag(Effect):
    ...     name: ClassVar[str] = "doc_tag"
    >>> register_effect(Tag) is Tag, "doc_tag" in REGISTRY
    (True, True)
    >>> del REGISTRY["doc_tag"]
    """
    if not (isinstance(cls, type) and issubclass(cls, Effect)):
        raise TypeError(f"register_effect: expected an Effect subclass, got {cls!r}")
    name = cls.name
    if not name or not name.isidentifier():
        raise ValueError(f"register_effect: effect name {name!r} must be a Python identifier")
    if name in REGISTRY and not replace:
        raise ValueError(f"register_effect: an effect {name!r} is already registered "
                         f"({REGISTRY[name].__module__}); pass replace=True to replace it")
    taken = {n: i.effect for n, i in series_info().items() if i.effect != name}
    for out in cls.outputs_of("series"):
        if out.name in taken:
            raise ValueError(f"register_effect: series {out.name!r} of effect {name!r} is "
                             f"already declared by {taken[out.name] or 'every run'}")
    REGISTRY[name] = cls
    return cls


def outputs(scene: Any, kind: str) -> Iterator[tuple[Output, Effect | None]]:
    """The outputs of one ``kind`` a run of ``scene`` has: (output, effect) pairs, the
    base ones first (effect None), then each declared effect's in canonical order.

    Examples
    --------
    >>> import dem
    >>> [o.name for o, e in outputs(dem.load_scene("free_fall"), "event")]
    ['neighbour_rebuilds', 'wall_rebuilds']
    """
    for out in BASE_OUTPUTS:
        if out.kind == kind:
            yield out, None
    for eff in scene.effect_list():
        for out in eff.outputs_of(kind):
            if out.present(eff):
                yield out, eff


def series_info() -> dict[str, SeriesInfo]:
    """Every declared series: name → :class:`SeriesInfo` (units, doc, effect needed).

    Names with ``<group>`` stand for one series per particle set (``px_<group>``).

    Examples
    --------
    >>> info = series_info()
    >>> info["kinetic"].units, info["damage"].effect
    ('J', 'bonds')
    """
    out = {o.name: SeriesInfo(o.units, o.doc, None) for o in BASE_OUTPUTS if o.kind == "series"}
    for name, cls in REGISTRY.items():
        for o in cls.outputs_of("series"):
            out[o.name] = SeriesInfo(o.units, o.doc, name)
    return out


def declared_by(kind: str, name: str) -> str | None:
    """The effect that declares the output ``name`` of ``kind`` (None: every run has it).

    Raises :class:`KeyError` when nothing declares it.

    Examples
    --------
    >>> declared_by("event", "stress_proxy_peak"), declared_by("snapshot", "x")
    ('stress_proxy', None)
    """
    if any(o.kind == kind and o.name == name for o in BASE_OUTPUTS):
        return None
    for ename, cls in REGISTRY.items():
        if any(o.name == name for o in cls.outputs_of(kind)):
            return ename
    raise KeyError(f"no effect declares the {kind} {name!r}")


def series_units(name: str) -> str | None:
    """Units of the series ``name`` (``px_<set>`` included); None if no effect declares it.

    Examples
    --------
    >>> series_units("px_mass"), series_units("stress_proxy_max"), series_units("nothing")
    ('kg m/s', 'Pa', None)
    """
    info = series_info()
    if name in info:
        return info[name].units
    for pattern, i in info.items():
        head, sep, tail = pattern.partition("<group>")
        if sep and name.startswith(head) and name.endswith(tail) and len(name) > len(head + tail):
            return i.units
    return None


def series_table() -> str:
    """The declared series as a reStructuredText table (name, units, effect, doc).

    Examples
    --------
    >>> series_table().splitlines()[1].split()
    ['series', 'units', 'needs', 'effect', 'description']
    """
    info = series_info()
    rows = [(f"``{n}``", i.units, i.effect or "-", i.doc) for n, i in info.items()]
    w = [max(len(r[k]) for r in [*rows, ("series", "units", "needs effect", "")])
         for k in range(3)]
    rule = " ".join("=" * x for x in w) + " " + "=" * 11
    head = f"{'series':<{w[0]}} {'units':<{w[1]}} {'needs effect':<{w[2]}} description"
    body = [f"{a:<{w[0]}} {b:<{w[1]}} {c:<{w[2]}} {d}" for a, b, c, d in rows]
    return "\n".join([rule, head, rule, *body, rule])


__all__ = ["REGISTRY", "Effect", "Output", "Param", "SceneError", "SeriesInfo", "View",
           "accumulated", "declared_by", "outputs", "register_effect", "series_info", "series_table",
           "series_units"]
