"""Stop rules: a run that ends on an event (the mass at rest, an observable settled).

A scene may end its run on an event instead of at ``run.duration``: the ``[run]`` key
``stop`` holds one rule table or a list of them (the first that holds ends the run; the
duration stays the cap)::

    [run]
    duration = 0.7
    stop = { rule = "at_rest", kinetic_fraction = 1e-3, hold = 0.05 }

    # or: the momentum boost has not changed by more than 0.1 % for 0.5 ms
    stop = { rule = "settled", series = "boost", rel_tol = 1e-3, window = 5e-4 }

The rules (:data:`RULES`) are small classes that declare their parameters (units, valid
ranges: :class:`~dem.effects.base.Param`) and a pure check on the samples so far
(:meth:`StopRule.check`).  The engine checks them at the output cadence, on the samples
recorded up to the end of each output interval, so a run stopped by a rule is the same run
as one given ``run.n_steps`` equal to the step it stopped at, bit for bit.  The result
records the stop: ``meta["stop"] = {"rule", "t", "step", "reason"}``; ``meta["complete"]``
is true.

**Continuing a stopped run.**  A run stopped by a rule leaves ``checkpoint.npz`` in its
output folder.  ``dem.run(scene, out=..., resume=True)`` continues it under ``scene``,
which may differ from the stopped run's scene in its run length and stop rules only
(``run.duration``, ``run.n_steps``, ``run.max_steps``, ``run.stop``:
:func:`continuation_hash`): the continued run is bit-identical to an uninterrupted run of
``scene``.  Its rules are checked on the restored samples first, so a rule that holds there
ends the continued run at once (the same result); to run on, remove or change the rule, or
lengthen the duration under another rule.

**E₀ of the at-rest rule.**  The energy the motion has received up to the sample at ``t``,
``E_in(t) = E_k(0) + [E_p(0) − E_p(t)] + W_ext(t)`` (J): the initial kinetic energy, the
potential energy released so far and the work of a moving terrain.  It is known during the
run (unlike the final potential) and at rest it is the initial kinetic energy plus the drop
of potential energy.  The mass is at rest at a sample when ``E_k ≤ kinetic_fraction ×
E_in`` with ``E_in > 0``; the rule holds once every sample of the last ``hold`` seconds is
at rest.  For a block decelerated uniformly from speed U, ``E_k / E_in = (1 − t/t_s)²``
with ``t_s = U / (μ g)``, so the mass is "at rest" from ``t_s (1 − √kinetic_fraction)``.

Examples
--------
>>> rules = parse_stop({"rule": "at_rest", "kinetic_fraction": 1e-3, "hold": 0.05})
>>> rules[0].rule, rules[0].values["hold"]
('at_rest', 0.05)
>>> parse_stop({"rule": "at_rest", "hold": -1.0})
Traceback (most recent call last):
...
dem.effects.base.SceneError: run.stop.hold = -1.0 is out of range: valid range [0, inf) s
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from dem.effects.base import Param, SceneError

__all__ = ["AtRest", "DERIVED", "RULES", "Settled", "StopRule", "check_rules", "check_stop",
           "continuation_hash", "derived_boost", "parse_stop"]

#: ``[run]`` keys a continued run may change (they do not change the trajectory)
CONTINUATION_KEYS = ("duration", "n_steps", "max_steps", "stop")


class StopRule:
    """One stop rule: its declared parameters and a pure check on the samples so far.

    Subclasses set :attr:`rule` (the TOML name), :attr:`params` (name →
    :class:`~dem.effects.base.Param`; a ``None`` default means the scene must give it),
    :attr:`names` (text keys, e.g. the series to watch; a ``None`` default means
    required) and implement :meth:`check`.

    Parameters
    ----------
    values : dict
        The numeric parameters, validated (SI units as :attr:`params` state).
    texts : dict
        The text parameters.
    """

    rule: ClassVar[str] = ""
    doc: ClassVar[str] = ""
    params: ClassVar[dict[str, Param]] = {}
    names: ClassVar[dict[str, str | None]] = {}

    def __init__(self, values: dict[str, float], texts: dict[str, str] | None = None):
        self.values = dict(values)
        self.texts = dict(texts or {})

    @classmethod
    def from_table(cls, table: Mapping[str, Any], where: str = "run.stop") -> StopRule:
        """Validate a rule table (without its ``rule`` key); :class:`SceneError` names a bad key.

        Examples
        --------
        >>> AtRest.from_table({"hold": 0.1}).values
        {'kinetic_fraction': 0.001, 'hold': 0.1}
        """
        allowed = set(cls.params) | set(cls.names)
        for key in table:
            if key not in allowed:
                raise SceneError(f"{where}.{key} is not a parameter of stop rule {cls.rule!r}; "
                                 f"valid: rule, {', '.join(sorted(allowed))}")
        values: dict[str, float] = {}
        for key, p in cls.params.items():
            if key not in table and p.default is None:
                raise SceneError(f"{where}.{key} is missing (stop rule {cls.rule!r}: "
                                 f"{p.doc}, {p.units}, valid range {p.range_text()})")
            values[key] = p.check(f"{where}.{key}", table.get(key, p.default))
        texts: dict[str, str] = {}
        for key, default in cls.names.items():
            val = table.get(key, default)
            if not isinstance(val, str) or not val:
                raise SceneError(f"{where}.{key} = {val!r}: expected the name of a series "
                                 f"(stop rule {cls.rule!r})")
            texts[key] = val
        return cls(values, texts)

    def needs(self) -> tuple[str, ...]:
        """Series names :meth:`check` reads (base series ``t`` included)."""
        return ("t",)

    def uses_events(self) -> bool:
        """Whether :meth:`check` reads the run's events (computed only then)."""
        return False

    def check_scene(self, series_names: Sequence[str], output_interval: float,
                    where: str = "run.stop") -> None:
        """Refuse (:class:`SceneError`) a rule the scene cannot evaluate."""

    def check(self, series: Mapping[str, np.ndarray], events: Mapping[str, Any]) -> str | None:
        """The reason the run stops now, or ``None`` to go on.

        Parameters
        ----------
        series : mapping
            The samples so far (arrays of equal length, :meth:`needs` at least), the last
            one taken at the end of the output interval just run.
        events : mapping
            The run's events so far (``meta`` entries, e.g. ``first_floor_contact``); empty
            unless :meth:`uses_events`.
        """
        raise NotImplementedError

    def to_dict(self) -> dict[str, Any]:
        """The rule as its scene table.

        Examples
        --------
        >>> AtRest.from_table({"hold": 0.1}).to_dict()
        {'rule': 'at_rest', 'kinetic_fraction': 0.001, 'hold': 0.1}
        """
        return {"rule": self.rule, **self.texts, **self.values}

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.to_dict()!r})"


class AtRest(StopRule):
    """The mass has come to rest: ``E_k ≤ kinetic_fraction × E_in`` for ``hold`` seconds.

    ``E_in(t) = E_k(0) + E_p(0) − E_p(t) + W_ext(t)`` is the energy the motion has received
    so far (see the module docstring); a sample with ``E_in ≤ 0`` is not at rest.

    Examples
    --------
    >>> r = AtRest.from_table({"kinetic_fraction": 0.01, "hold": 0.2})
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> s = {"t": t, "kinetic": np.maximum(1.0 - 2 * t, 0.0) ** 2, "potential": 0 * t}
    >>> r.check({k: v[:7] for k, v in s.items()}, {})   # at rest from t = 0.5 to 0.6 only
    >>> r.check({k: v[:9] for k, v in s.items()}, {})
    'kinetic energy 0 J <= 0.01 x E_in (1 J) since t = 0.5 s, for 0.3 s >= hold 0.2 s'
    """

    rule = "at_rest"
    doc = "the kinetic energy stays below a fraction of the energy received for a time"
    params = {
        "kinetic_fraction": Param("-", "E_k / E_in at or below which the mass is at rest",
                                  default=1e-3, lo=0.0, lo_open=True, hi=1.0, hi_open=True),
        "hold": Param("s", "how long the mass must stay at rest", lo=0.0),
    }

    def needs(self) -> tuple[str, ...]:
        return ("t", "kinetic", "potential", "w_ext")

    def check(self, series: Mapping[str, np.ndarray], events: Mapping[str, Any]) -> str | None:
        t, ke, pe = series["t"], series["kinetic"], series["potential"]
        w = series.get("w_ext")
        e_in = ke[0] + (pe[0] - pe)
        if w is not None and len(w):
            e_in = e_in + (w - w[0])
        rest = (e_in > 0) & (ke <= self.values["kinetic_fraction"] * e_in)
        if not rest[-1]:
            return None
        moving = np.flatnonzero(~rest)
        since = int(moving[-1]) + 1 if moving.size else 0
        held = float(t[-1] - t[since])
        hold = self.values["hold"]
        if held < hold * (1 - 1e-9):
            return None
        return (f"kinetic energy {ke[-1]:.4g} J <= {self.values['kinetic_fraction']:g} x E_in "
                f"({e_in[-1]:.4g} J) since t = {t[since]:.6g} s, for {held:.4g} s >= hold "
                f"{hold:g} s")


def derived_boost(series: Mapping[str, np.ndarray],
                  events: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray] | None:
    """The momentum boost as it stands at each sample after the first floor contact.

    ``B_k = (max(p_h0, max_{t_c ≤ t_i ≤ t_k} p_x,i) − p_h0) / |p_h0|`` — what
    :meth:`dem.Result.momentum_boost` returns for the run cut at sample ``k``; ``None``
    before the first floor contact, and ``inf`` values when ``p_h0`` vanishes (vertical
    slope), which never settle.

    Returns
    -------
    (t, B) : (ndarray, ndarray) or None
        Sample times (s) from the first contact on and the boost there (dimensionless).

    Examples
    --------
    >>> s = {"t": np.array([0.0, 1.0, 2.0, 3.0]), "px": np.array([1.0, 1.0, 1.5, 1.2])}
    >>> ev = {"first_floor_contact": {"t": 0.5, "px": 1.0, "py": -1.0}}
    >>> derived_boost(s, ev)[1].tolist()
    [0.0, 0.5, 0.5]
    """
    ev = events.get("first_floor_contact")
    if not ev:
        return None
    t, px = series["t"], series["px"]
    after = t >= ev["t"]
    if not np.any(after):
        return None
    p0 = float(ev["px"])
    peak = np.maximum(np.maximum.accumulate(px[after]), p0)
    if abs(p0) <= 1e-9 * math.hypot(p0, float(ev["py"])):
        return t[after], np.full(peak.shape, math.inf)
    return t[after], (peak - p0) / abs(p0)


#: observables a ``settled`` rule may watch besides the recorded series: name →
#: (series read, function of (series, events) giving (t, value) or None)
DERIVED: dict[str, tuple[tuple[str, ...], Callable[..., tuple[np.ndarray, np.ndarray] | None]]] = {
    "boost": (("t", "px"), derived_boost),
}


class Settled(StopRule):
    """A series (or a derived observable, :data:`DERIVED`) has settled over a window.

    Settled when the samples of the last ``window`` seconds span at most ``rel_tol ×
    max|value| + abs_tol``; the window must be covered by samples (from the run's start,
    or for ``boost`` from the first floor contact).  ``boost`` is the running momentum
    boost (:func:`derived_boost`): a boost-only study need not run the deposition.

    Examples
    --------
    >>> r = Settled.from_table({"series": "px", "rel_tol": 1e-3, "window": 0.3})
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> px = np.minimum(t, 0.5)
    >>> r.check({"t": t[:8], "px": px[:8]}, {}) is None, r.check({"t": t, "px": px}, {})[:23]
    (True, 'px varied by 0 (0 rel.)')
    """

    rule = "settled"
    doc = "a series or derived observable has stayed within a tolerance over a window"
    params = {
        "rel_tol": Param("-", "largest spread over the window, relative to max |value|",
                         lo=0.0, hi=1.0, hi_open=True),
        "window": Param("s", "length of the window the value must stay settled over",
                        lo=0.0, lo_open=True),
        "abs_tol": Param("series units", "spread allowed in addition (for values near zero)",
                         default=0.0, lo=0.0),
    }
    names = {"series": None}

    def needs(self) -> tuple[str, ...]:
        name = self.texts["series"]
        return DERIVED[name][0] if name in DERIVED else ("t", name)

    def uses_events(self) -> bool:
        return self.texts["series"] in DERIVED

    def check_scene(self, series_names: Sequence[str], output_interval: float,
                    where: str = "run.stop") -> None:
        name = self.texts["series"]
        if name not in DERIVED and name not in series_names:
            raise SceneError(f"{where}.series = {name!r} is not a series of this scene; valid: "
                             f"{', '.join(sorted({*series_names, *DERIVED}))}")
        if self.values["window"] < output_interval * (1 - 1e-9):
            raise SceneError(f"{where}.window = {self.values['window']:g} s is shorter than "
                             f"run.output_interval = {output_interval:g} s: valid range "
                             f"[{output_interval:g}, inf) s")

    def check(self, series: Mapping[str, np.ndarray], events: Mapping[str, Any]) -> str | None:
        name = self.texts["series"]
        if name in DERIVED:
            got = DERIVED[name][1](series, events)
            if got is None:
                return None
            t, q = got
        else:
            t, q = series["t"], series[name]
        window = self.values["window"]
        if t.size < 2 or t[-1] - t[0] < window * (1 - 1e-9):
            return None
        sel = q[t >= t[-1] - window * (1 + 1e-9)]
        if not np.all(np.isfinite(sel)):
            return None
        spread = float(sel.max() - sel.min())
        scale = float(np.max(np.abs(sel)))
        if spread > self.values["rel_tol"] * scale + self.values["abs_tol"]:
            return None
        rel = spread / scale if scale > 0 else 0.0
        return (f"{name} varied by {spread:.4g} ({rel:.3g} rel.) over the last {window:g} s "
                f"(rel_tol {self.values['rel_tol']:g}); {name} = {q[-1]:.6g}")


#: the stop rules by their TOML name
RULES: dict[str, type[StopRule]] = {cls.rule: cls for cls in (AtRest, Settled)}


def parse_stop(value: Any, where: str = "run.stop") -> tuple[StopRule, ...]:
    """The rules of a ``run.stop`` value: a rule table, a list of them, or None (no rule).

    Examples
    --------
    >>> [r.rule for r in parse_stop([{"rule": "at_rest", "hold": 0.1},
    ...                              {"rule": "settled", "series": "px", "rel_tol": 0.01,
    ...                               "window": 0.1}])]
    ['at_rest', 'settled']
    >>> parse_stop({"rule": "sleep"})
    Traceback (most recent call last):
    ...
    dem.effects.base.SceneError: run.stop.rule = 'sleep' is not a stop rule; valid: at_rest, settled
    """
    if value is None:
        return ()
    tables = value if isinstance(value, list) else [value]
    if not tables:
        raise SceneError(f"{where} = []: give a rule table, e.g. "
                         "{ rule = \"at_rest\", hold = 0.05 }, or leave the key out")
    rules = []
    for i, table in enumerate(tables):
        w = where if not isinstance(value, list) else f"{where}.{i}"
        if not isinstance(table, dict):
            raise SceneError(f"{w} = {table!r}: expected a rule table, e.g. "
                             "{ rule = \"at_rest\", hold = 0.05 }")
        name = table.get("rule")
        if name not in RULES:
            raise SceneError(f"{w}.rule = {name!r} is not a stop rule; valid: "
                             f"{', '.join(RULES)}")
        rules.append(RULES[name].from_table({k: v for k, v in table.items() if k != "rule"}, w))
    return tuple(rules)


def check_rules(rules: Sequence[StopRule], scene: Any) -> None:
    """Refuse (:class:`SceneError`) rules that the built ``scene`` cannot evaluate.

    Examples
    --------
    >>> import dem
    >>> dem.load_scene("free_fall", run__stop={"rule": "settled", "series": "damage",
    ...                                        "rel_tol": 0.1, "window": 0.1})
    Traceback (most recent call last):
    ...
    dem.effects.base.SceneError: run.stop.series = 'damage' is not a series of this scene; valid: boost, dissipated, dissipated_damping, dissipated_friction, elastic, kinetic, kinetic_rot, potential, px, px_ball, py, py_ball, t
    """
    from dem.effects import outputs

    names = []
    for out, _eff in outputs(scene, "series"):
        if out.per_group:
            names += [out.name.replace("<group>", g) for g in scene.groups]
        else:
            names.append(out.name)
    for i, rule in enumerate(rules):
        rule.check_scene(names, scene.run.output_interval,
                         "run.stop" if len(rules) == 1 else f"run.stop.{i}")


def check_stop(rules: Sequence[StopRule], series: Mapping[str, Sequence[float]],
               events: Callable[[], Mapping[str, Any]]) -> tuple[StopRule, str] | None:
    """The first rule that holds on the samples so far and its reason, or ``None``.

    Parameters
    ----------
    rules : sequence of StopRule
    series : mapping
        The samples so far (lists or arrays; only the series the rules need are read).
    events : callable
        Returns the run's events; called only when a rule reads them.

    Examples
    --------
    >>> rules = parse_stop({"rule": "settled", "series": "px", "rel_tol": 0.0, "window": 1.0})
    >>> check_stop(rules, {"t": [0.0, 1.0], "px": [2.0, 2.0]}, dict)[1]
    'px varied by 0 (0 rel.) over the last 1 s (rel_tol 0); px = 2'
    """
    ev: Mapping[str, Any] | None = None
    for rule in rules:
        if rule.uses_events() and ev is None:
            ev = events()
        arrays = {k: np.asarray(series[k], dtype=float) for k in rule.needs() if k in series}
        reason = rule.check(arrays, ev or {})
        if reason is not None:
            return rule, reason
    return None


def continuation_hash(scene: Any) -> str:
    """SHA-256 (hex) of what a run's trajectory depends on: the scene without its run length
    and stop rules (:data:`CONTINUATION_KEYS`), and the effects' external inputs.

    A checkpoint of one scene continues under another scene with the same continuation
    hash: a stopped run extended to a longer duration or without its rule.

    Examples
    --------
    >>> import dem
    >>> a = dem.load_scene("free_fall")
    >>> b = dem.load_scene("free_fall", duration=0.2,
    ...                    run__stop={"rule": "at_rest", "hold": 0.01})
    >>> continuation_hash(a) == continuation_hash(b), a.content_hash() == b.content_hash()
    (True, False)
    """
    table = copy.deepcopy(scene.to_dict())
    for key in CONTINUATION_KEYS:
        (table.get("run") or {}).pop(key, None)
    payload = json.dumps(table, sort_keys=True, default=_plain)
    h = hashlib.sha256(payload.encode())
    for eff in scene.effects.values():
        h.update(eff.hash_inputs())
    return h.hexdigest()


def _plain(o: Any) -> Any:
    """numpy values as plain JSON (as :meth:`dem.scene.Scene.content_hash` writes them)."""
    if isinstance(o, np.ndarray | np.generic):
        return o.tolist()
    raise TypeError(f"not serialisable: {type(o)}")
