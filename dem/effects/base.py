"""What a physics term (an *effect*) declares, and the small vocabulary it uses.

An effect is a small module that declares

* its **parameters** with units, defaults and valid ranges (:class:`Param`);
* what it **needs** (other effects) and what it **produces**: the run accumulators
  its fragments write, the series, snapshot fields and events a run reports, each an
  :class:`Output` with units, a one-line doc and the small pure function that computes
  its value from the engine's state (a :class:`View`);
* its **stable time-step limit** for a given scene;
* its **set-up**: how it reads its scene table (:meth:`Effect.from_scene_table`), what
  it adds to a scene once the particles exist (:meth:`Effect.setup_scene`, e.g. the bond
  table) and the arrays it hands the engine and kernel (:meth:`Effect.engine_arrays`,
  e.g. the shake table);
* the **code fragments** that :mod:`dem.kernel` splices into the generated step
  function.  Only the fragments of the effects a scene names are generated, so an
  absent effect costs nothing at run time.

A new effect is one module: a subclass of :class:`Effect` handed to
:func:`dem.effects.register_effect`; the kernel, the engine and the result need no edit.

Code fragments are plain Python/Numba source using the kernel's local names
(documented in :mod:`dem.kernel`).  Parameters reach the kernel through the float64
array ``prm``; an effect's fragment refers to its parameter ``name`` as
``P_<effect>_<name>``, which the kernel binds once at the top of the generated
function.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np


class SceneError(ValueError):
    """A scene (TOML file or Python object) is invalid.

    The message names the key, the offending value and the valid range.
    """


@dataclass(frozen=True)
class Param:
    """One effect parameter.

    Parameters
    ----------
    units : str
        SI units of the value ("-" for dimensionless).
    doc : str
        One-line description.
    default : float or None
        Default value; ``None`` means the scene must give it.
    lo, hi : float
        Valid range; ``lo_open``/``hi_open`` make the bound exclusive.

    Examples
    --------
    >>> p = Param("N/m", "normal stiffness", lo=0.0, lo_open=True)
    >>> p.check("contact.stiffness", 1e6)
    1000000.0
    """

    units: str
    doc: str
    default: float | None = None
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False

    def range_text(self) -> str:
        """Human-readable valid range, e.g. ``(0, 1]``."""
        left = "(" if self.lo_open or self.lo == -math.inf else "["
        right = ")" if self.hi_open or self.hi == math.inf else "]"
        return f"{left}{_fmt(self.lo)}, {_fmt(self.hi)}{right}"

    def check(self, key: str, value: Any) -> float:
        """Return ``value`` as a finite float or raise :class:`SceneError` naming ``key``
        (NaN and ±inf are refused whatever the range)."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise SceneError(f"{key} = {value!r}: expected a number in {self.range_text()} {self.units}")
        v = float(value)
        bad = (
            not math.isfinite(v)
            or v < self.lo
            or v > self.hi
            or (self.lo_open and v == self.lo)
            or (self.hi_open and v == self.hi)
        )
        if bad:
            raise SceneError(
                f"{key} = {value!r} is out of range: valid range {self.range_text()} {self.units}"
            )
        return v


def _fmt(x: float) -> str:
    if x == math.inf:
        return "inf"
    if x == -math.inf:
        return "-inf"
    return f"{x:g}"


#: what an :class:`Output` can be
OUTPUT_KINDS = ("series", "snapshot", "event", "accumulator", "potential")
#: the parts of the dissipated energy an accumulator may add to (``dissipated_<part>``)
DISSIPATION_PARTS = ("damping", "friction")


@dataclass(frozen=True)
class View:
    """The engine's state at a sample, as an output's value function reads it.

    Value functions treat it as read-only; it is made afresh at every sample.

    Attributes
    ----------
    t : float
        Time (s).
    state : mapping
        The engine's state arrays by name (``x, y`` m, ``vx, vy`` m/s, ``w`` rad/s,
        ``pf``, ``acc``, ``status``, ``bst`` ...; :data:`dem.engine.STATE_ARRAYS`).
    layout : KernelLayout
        Accumulator slots (``layout.acc``) and per-disk field columns (``layout.pf``).
    m, r, inv_I : ndarray
        Mass (kg), radius (m) and inverse moment of inertia (1/(kg m²); 0 for fixed disks).
    mobile, group : ndarray
        Whether each disk moves; its particle-set index.
    scene : Scene
        The scene of the run.
    arrays : mapping
        The arrays effects handed the engine (:meth:`Effect.engine_arrays`).
    elastic : callable
        Returns the energy stored in all springs now (J; computed by the kernel).
    counters : mapping
        The kernel's counters: ``neighbour_rebuilds``, ``wall_rebuilds``,
        ``first_floor_step`` (step of the first floor contact, −1 before it).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> v = View(0.0, {"acc": np.array([2.5])}, SimpleNamespace(acc={"w": 0}, pf={}),
    ...          *[np.zeros(0)] * 5, None, {}, lambda: 0.0)
    >>> float(v.acc("w")), v.has_acc("e")
    (2.5, False)
    """

    t: float
    state: Mapping[str, np.ndarray]
    layout: Any
    m: np.ndarray
    r: np.ndarray
    inv_I: np.ndarray
    mobile: np.ndarray
    group: np.ndarray
    scene: Any
    arrays: Mapping[str, np.ndarray]
    elastic: Callable[[], float]
    counters: Mapping[str, int] = field(default_factory=dict)

    def acc(self, name: str) -> np.float64:
        """The run accumulator ``name`` now."""
        return self.state["acc"][self.layout.acc[name]]

    def has_acc(self, name: str) -> bool:
        """Whether the kernel keeps the accumulator ``name``."""
        return name in self.layout.acc

    def pf(self, name: str) -> np.ndarray:
        """The per-disk field ``name`` (a column of ``pf``; a view, not a copy)."""
        return self.state["pf"][:, self.layout.pf[name]]


#: an output's value function: (state view, the effect declaring it or None) -> value
ValueFn = Callable[[View, Any], Any]


@dataclass(frozen=True)
class Output:
    """One quantity an effect (or every run) produces, with its units.

    Parameters
    ----------
    name : str
        Key of the series, snapshot field or event, or the accumulator's slot name
        (``acc[ACC_<name>]`` in the fragments).  A series name containing ``<group>``
        is one series per particle set; its ``value`` then takes the set's selection
        (mobile disks of the set) as a third argument.
    kind : {"series", "snapshot", "event", "accumulator", "potential"}
        ``series``: one float per sample (:attr:`dem.observe.Result.series`);
        ``snapshot``: a per-disk array in each snapshot; ``event``: an entry of the
        result's ``meta``, taken at the end of the run (for these two a ``value`` of
        None omits the entry: an event that did not happen, an empty field);
        ``accumulator``: a run accumulator the effect's fragments write (the kernel
        allocates its slot); ``potential``: a potential-energy term summed into the
        series ``potential``.
    units : str
        SI units ("-" dimensionless, "" for a table of mixed units: see ``doc``).
    doc : str
        One-line description.
    value : callable, optional
        ``value(view, effect)`` → the value (float, array or dict); not for
        accumulators, which the kernel writes.
    dissipation : {"damping", "friction"}, optional
        Accumulators only: the accumulated work is dissipated energy (J), summed into
        the series ``dissipated_<dissipation>`` and ``dissipated``.
    when : callable, optional
        ``when(effect)`` → whether the output exists for these parameters (e.g. a
        snapshot field that a parameter switches on).

    Examples
    --------
    >>> o = Output("w_ext", "series", "J", "work of the moving terrain", accumulated("w_ext"))
    >>> o.kind, o.units
    ('series', 'J')
    """

    name: str
    kind: str
    units: str
    doc: str
    value: ValueFn | None = None
    dissipation: str | None = None
    when: Callable[[Any], bool] | None = None

    def __post_init__(self) -> None:
        where = f"output {self.name!r}"
        if self.kind not in OUTPUT_KINDS:
            raise ValueError(f"{where}: kind = {self.kind!r}; valid: {', '.join(OUTPUT_KINDS)}")
        if (self.value is None) != (self.kind == "accumulator"):
            raise ValueError(f"{where}: an accumulator has no value function, every other "
                             "kind needs one")
        if self.dissipation is not None and (self.kind != "accumulator"
                                             or self.dissipation not in DISSIPATION_PARTS):
            raise ValueError(f"{where}: dissipation = {self.dissipation!r}; valid on an "
                             f"accumulator: {', '.join(DISSIPATION_PARTS)}")

    @property
    def per_group(self) -> bool:
        """Whether this is a family of series, one per particle set."""
        return "<group>" in self.name

    def present(self, effect: Any) -> bool:
        """Whether the output exists for ``effect`` (always when no ``when`` is given)."""
        return self.when is None or bool(self.when(effect))


def accumulated(name: str) -> ValueFn:
    """Value function returning the run accumulator ``name`` as a float.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> v = View(0.0, {"acc": np.array([0.5])}, SimpleNamespace(acc={"e": 0}, pf={}),
    ...          *[np.zeros(0)] * 5, None, {}, lambda: 0.0)
    >>> accumulated("e")(v, None)
    0.5
    """

    def value(view: View, effect: Any) -> float:
        return float(view.acc(name))

    value.__name__ = value.__qualname__ = f"accumulated_{name}"
    return value


@dataclass
class Effect:
    """Base class of a physics term; subclasses fill the class attributes.

    Class attributes
    ----------------
    name : str
        The name a scene uses in ``[effects.<name>]``.
    params : dict[str, Param]
        Declared parameters.
    needs : tuple[str, ...]
        Names of other effects this one requires (checked when a scene is built).
    outputs : tuple[Output, ...]
        What it produces: accumulators, series, snapshot fields, events, potential-energy
        terms (:class:`Output`).  :func:`dem.effects.series_info` lists them all.
    accumulators : tuple[str, ...]
        Derived from ``outputs`` (the kernel allocates these slots, in this order).
    particle_fields : tuple[str, ...]
        Per-disk scratch columns of ``pf`` its fragments use (``pf[i, PF_<name>]``).
    doc : str
        One-paragraph description (physics, source, our choices).

    Instances hold validated parameter ``values`` (SI floats) and any extra
    non-numeric ``options``.
    """

    name: ClassVar[str] = ""
    params: ClassVar[dict[str, Param]] = {}
    needs: ClassVar[tuple[str, ...]] = ()
    outputs: ClassVar[tuple[Output, ...]] = ()
    accumulators: ClassVar[tuple[str, ...]] = ()
    particle_fields: ClassVar[tuple[str, ...]] = ()
    doc: ClassVar[str] = ""
    options_allowed: ClassVar[tuple[str, ...]] = ()

    values: dict[str, float] = field(default_factory=dict)
    options: dict[str, Any] = field(default_factory=dict)

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        seen: set[tuple[str, str]] = set()
        for out in cls.outputs:
            if not isinstance(out, Output):
                raise TypeError(f"effect {cls.name!r}: outputs must be Output, got {out!r}")
            key = (out.kind, out.name)
            if key in seen:
                raise ValueError(f"effect {cls.name!r} declares {out.kind} {out.name!r} twice")
            seen.add(key)
        cls.accumulators = tuple(o.name for o in cls.outputs if o.kind == "accumulator")

    @classmethod
    def outputs_of(cls, kind: str) -> tuple[Output, ...]:
        """The declared outputs of one ``kind`` (see :class:`Output`).

        Examples
        --------
        >>> from dem.effects import REGISTRY
        >>> [o.name for o in REGISTRY["bonds"].outputs_of("series")]
        ['damage', 'fragmentation_energy']
        """
        return tuple(o for o in cls.outputs if o.kind == kind)

    @classmethod
    def from_table(cls, table: dict[str, Any]) -> Effect:
        """Validate a scene's ``[effects.<name>]`` table and build the effect."""
        table = cls.preprocess(dict(table))
        values: dict[str, float] = {}
        options: dict[str, Any] = {}
        for key in list(table):
            if key in cls.options_allowed:
                options[key] = table.pop(key)
        unknown = sorted(set(table) - set(cls.params))
        if unknown:
            valid = sorted(set(cls.params) | set(cls.options_allowed))
            raise SceneError(
                f"effects.{cls.name}.{unknown[0]} is not a parameter of effect "
                f"'{cls.name}'; valid keys: {', '.join(valid) or '(none)'}"
            )
        for pname, p in cls.params.items():
            key = f"effects.{cls.name}.{pname}"
            if pname in table:
                values[pname] = p.check(key, table[pname])
            elif p.default is None:
                raise SceneError(
                    f"{key} is missing: give a value in {p.range_text()} {p.units} ({p.doc})"
                )
            else:
                values[pname] = float(p.default)
        eff = cls(values=values, options=options)
        eff.validate_options()
        return eff

    @classmethod
    def from_scene_table(cls, table: dict[str, Any], base_dir: str | None) -> Effect:
        """Build the effect from a scene's table; ``base_dir`` is the folder relative
        paths in the scene are read from (None for a scene given as a table).

        Override to use it (e.g. a record file); by default :meth:`from_table`.
        """
        return cls.from_table(table)

    @classmethod
    def preprocess(cls, table: dict[str, Any]) -> dict[str, Any]:
        """Rewrite alternative spellings of parameters (override in subclasses)."""
        return table

    def validate_options(self) -> None:
        """Check non-numeric options (override in subclasses)."""

    def to_table(self) -> dict[str, Any]:
        """The effect as a TOML-able table (values and options)."""
        out: dict[str, Any] = dict(self.values)
        out.update(self.options)
        return out

    def dt_limit(self, scene: Any) -> float:
        """Stable time-step limit of this term in the given scene (s); inf if none."""
        return math.inf

    # ---- set-up hooks --------------------------------------------------------------
    def setup_scene(self, scene: Any) -> None:
        """Complete ``scene`` once its particles and terrain exist (e.g. find the bonds);
        raise :class:`SceneError` for what the effect cannot work with.  Called in the
        canonical order, before the time step is chosen."""

    def hash_inputs(self) -> bytes:
        """External inputs (read from files, generated) that the scene table does not
        show; they enter :meth:`dem.scene.Scene.content_hash`."""
        return b""

    def engine_arrays(self, scene: Any) -> dict[str, np.ndarray]:
        """Arrays the engine passes to the kernel for this effect (e.g. the shake
        table), keyed by the kernel argument's name; state arrays (names in
        :data:`dem.engine.STATE_ARRAYS`) go to the engine's state and checkpoints."""
        return {}

    @classmethod
    def placeholder_arrays(cls) -> dict[str, np.ndarray]:
        """The empty form of :meth:`engine_arrays`, passed when the effect is absent
        (the kernel's arguments are always the same)."""
        return {}

    # ---- kernel code fragments (see dem.kernel for the local names) -------------
    def code(self, scene: Any) -> dict[str, str]:
        """Source fragments keyed by kernel slot name."""
        return {}

    def kernel_params(self, scene: Any) -> dict[str, float]:
        """Scalars bound as ``P_<effect>_<key>`` in the generated kernel."""
        return dict(self.values)


def take_table(table: dict[str, Any], allowed: dict[str, Any], where: str) -> dict[str, Any]:
    """Check ``table``'s keys against ``allowed`` (key → default, ``...`` = required) and
    return the table with defaults filled; :class:`SceneError` names a bad or missing key.

    Examples
    --------
    >>> take_table({"a": 1}, {"a": ..., "b": 2}, "run")
    {'a': 1, 'b': 2}
    """
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise SceneError(
            f"{where}.{unknown[0]} is not a valid key; valid keys: {', '.join(sorted(allowed))}"
        )
    out = {}
    for k, default in allowed.items():
        if k in table:
            out[k] = table[k]
        elif default is ...:
            raise SceneError(f"{where}.{k} is missing")
        else:
            out[k] = default
    return out


def restitution_from_damping_key(effect: str, table: dict[str, Any]) -> dict[str, Any]:
    """Accept ``damping_ratio`` ζ ≥ 0 instead of ``restitution`` (for matching codes that
    specify the dashpot directly); stores the restitution the clamped law gives."""
    if "damping_ratio" not in table:
        return table
    from dem.laws import restitution

    if "restitution" in table:
        raise SceneError(
            f"effects.{effect}: give restitution or damping_ratio, not both"
        )
    z = Param("-", "normal damping ratio", lo=0.0).check(
        f"effects.{effect}.damping_ratio", table.pop("damping_ratio"))
    table["restitution"] = restitution(z)
    return table
