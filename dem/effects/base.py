"""What a physics term (an *effect*) declares, and the small vocabulary it uses.

An effect is a small module that declares

* its **parameters** with units, defaults and valid ranges (:class:`Param`);
* what it **needs** (state fields or other effects) and what it **provides**
  (forces, accumulators, observables);
* its **stable time-step limit** for a given scene;
* the **code fragments** that :mod:`dem.kernel` splices into the generated step
  function.  Only the fragments of the effects a scene names are generated, so an
  absent effect costs nothing at run time.

Code fragments are plain Python/Numba source using the kernel's local names
(documented in :mod:`dem.kernel`).  Parameters reach the kernel through the float64
array ``prm``; an effect's fragment refers to its parameter ``name`` as
``P_<effect>_<name>``, which the kernel binds once at the top of the generated
function.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar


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
        """Return ``value`` as float or raise :class:`SceneError` naming ``key``."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise SceneError(f"{key} = {value!r}: expected a number in {self.range_text()} {self.units}")
        v = float(value)
        bad = (
            math.isnan(v)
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
    provides : tuple[str, ...]
        Quantities it adds (``"force"``, ``"series:<name>"``, ``"particle:<name>"``).
    doc : str
        One-paragraph description (physics, source, our choices).

    Instances hold validated parameter ``values`` (SI floats) and any extra
    non-numeric ``options``.
    """

    name: ClassVar[str] = ""
    params: ClassVar[dict[str, Param]] = {}
    needs: ClassVar[tuple[str, ...]] = ()
    provides: ClassVar[tuple[str, ...]] = ()
    doc: ClassVar[str] = ""
    options_allowed: ClassVar[tuple[str, ...]] = ()

    values: dict[str, float] = field(default_factory=dict)
    options: dict[str, Any] = field(default_factory=dict)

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

    # ---- kernel code fragments (see dem.kernel for the local names) -------------
    def code(self, scene: Any) -> dict[str, str]:
        """Source fragments keyed by kernel slot name."""
        return {}

    def kernel_params(self, scene: Any) -> dict[str, float]:
        """Scalars bound as ``P_<effect>_<key>`` in the generated kernel."""
        return dict(self.values)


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
